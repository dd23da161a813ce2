"""Harmonic map of a cell's planar region onto the unit disk, every hole
collapsed to a point (paper ref. [37]; docs/method.md).

The map T = (u, v) is harmonic in the region Ω, maps the outer boundary
homeomorphically onto the unit circle, is constant on each hole (an unknown
point, the *puncture*), and carries zero flux around each hole; such a map is
a diffeomorphism from the interior of Ω onto the disk minus the punctures.

Numerics (boundary element method, single-layer potential, docs/method.md):

* the region is normalised, x̃ = s (x - c), to fit in a disk of radius 0.5:
  the log kernel is singular at logarithmic capacity 1 (the degenerate scale),
  which warehouse cells of a few metres would otherwise sit near;
* every ring is split into straight elements of length about h, polygon
  vertices kept; u(x) = Σ_j σ_j W_j(x) with W_j(x) = ∫_{e_j} ln|x - y|² ds_y
  in closed form, so T is exactly harmonic off the boundary;
* collocation at element midpoints: cos φ, sin φ of the normalised arc length
  on the outer ring, u - u_k = 0 on hole k, and one length-weighted flux row
  per hole (∮ ∂u/∂n ds = 0, the one-sided self term 2π);
* one dense LU factorisation in float64 solves both right-hand sides.

Units: positions in m (world frame); T is dimensionless; the Jacobian is
in 1/m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient


@dataclass(frozen=True)
class Elements:
    """Boundary elements in normalised coordinates: start points ``a``, unit
    tangents ``t``, left (domain-side) normals ``n``, lengths ``length``,
    midpoints ``mid``; ``ring`` is 0 for the outer ring, k for hole k."""

    a: np.ndarray
    t: np.ndarray
    n: np.ndarray
    length: np.ndarray
    mid: np.ndarray
    ring: np.ndarray


def _split_ring(pts: np.ndarray, h: float) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for p, q in zip(pts, np.roll(pts, -1, axis=0)):
        if np.linalg.norm(q - p) <= 1e-12:   # a repeated vertex: no element
            continue
        m = max(1, int(math.ceil(np.linalg.norm(q - p) / h)))
        for i in range(m):
            out.append((p + (q - p) * i / m, p + (q - p) * (i + 1) / m))
    return out


def _elements(poly: Polygon, h: float) -> Elements:
    segs, ring_ids = [], []
    rings = [np.asarray(poly.exterior.coords)[:-1]] + \
        [np.asarray(r.coords)[:-1] for r in poly.interiors]
    for k, pts in enumerate(rings):
        s = _split_ring(pts, h)
        segs += s
        ring_ids += [k] * len(s)
    a = np.array([s[0] for s in segs])
    b = np.array([s[1] for s in segs])
    e = b - a
    length = np.linalg.norm(e, axis=1)
    t = e / length[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)  # left normal: into Ω (outer CCW, holes CW)
    return Elements(a=a, t=t, n=n, length=length, mid=0.5 * (a + b), ring=np.array(ring_ids))


def _local(el: Elements, x: np.ndarray):
    """Element-frame coordinates of points x (m, 2): ξ along t from the
    midpoint, η along the left normal; shapes (m, E)."""
    d = x[:, None, :] - el.mid[None, :, :]
    xi = np.einsum('mej,ej->me', d, el.t)
    eta = np.einsum('mej,ej->me', d, el.n)
    return xi, eta


def _F(u: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Antiderivative of ln(u² + η²) in u: u ln(u² + η²) - 2u + 2|η| atan(u/|η|)."""
    r2 = u * u + eta * eta
    ae = np.abs(eta)
    with np.errstate(divide='ignore', invalid='ignore'):
        log_term = np.where(r2 > 0.0, u * np.log(np.where(r2 > 0.0, r2, 1.0)), 0.0)
        atan_term = np.where(ae > 0.0, 2.0 * ae * np.arctan2(u, np.where(ae > 0, ae, 1.0)), 0.0)
    return log_term - 2.0 * u + atan_term


def kernel(el: Elements, x: np.ndarray) -> np.ndarray:
    """W_j(x) = ∫_{e_j} ln|x - y|² ds_y for points x (m, 2): (m, E)."""
    xi, eta = _local(el, x)
    half = 0.5 * el.length[None, :]
    return _F(xi + half, eta) - _F(xi - half, eta)


def kernel_gradient(el: Elements, x: np.ndarray, side: float = 0.0):
    """∇W_j at points x: two (m, E) arrays (d/dx, d/dy). On an element itself
    (η = 0, |ξ| < L/2) the normal derivative takes its limit from the domain
    side (2π) when ``side`` > 0."""
    xi, eta = _local(el, x)
    half = 0.5 * el.length[None, :]
    xp, xm = xi + half, xi - half
    with np.errstate(divide='ignore', invalid='ignore'):
        d_xi = np.log((eta * eta + xp * xp) / (eta * eta + xm * xm))
    on = (eta == 0.0) & (np.abs(xi) < half)
    eta_eval = np.where(on & (side > 0), 1e-300, eta)
    d_eta = 2.0 * (np.arctan2(eta_eval, xm) - np.arctan2(eta_eval, xp))
    gx = d_xi * el.t[None, :, 0] + d_eta * el.n[None, :, 0]
    gy = d_xi * el.t[None, :, 1] + d_eta * el.n[None, :, 1]
    return gx, gy


class HarmonicMap:
    """The harmonic map of one region (a shapely Polygon with holes, world
    frame, m). Build once per cell; then :meth:`value` and :meth:`jacobian`."""

    def __init__(self, region: Polygon, element_size: float = 0.05, max_elements: int = 1500):
        """``element_size``: boundary element length, m; the map is accurate at
        clearances above about one element (docs/method.md, h <= 1/3 of the
        clearance at which it is evaluated). Capped at ``max_elements``."""
        region = orient(region, 1.0)
        minx, miny, maxx, maxy = region.bounds
        self.center = np.array([0.5 * (minx + maxx), 0.5 * (miny + maxy)])
        radius = max(np.linalg.norm(np.asarray(region.exterior.coords) - self.center, axis=1))
        self.scale = 0.5 / radius                        # x̃ = s (x - c) fits in radius 0.5
        normalised = Polygon((np.asarray(region.exterior.coords) - self.center) * self.scale,
                             [(np.asarray(r.coords) - self.center) * self.scale
                              for r in region.interiors])
        perimeter = normalised.exterior.length + sum(r.length for r in normalised.interiors)
        h = max(element_size * self.scale, perimeter / max_elements)
        el = _elements(normalised, h)
        self.elements = el
        self.n_holes = len(region.interiors)
        E, H = len(el.length), self.n_holes

        W = kernel(el, el.mid)                           # collocation at midpoints
        gx, gy = kernel_gradient(el, el.mid, side=1.0)
        flux = gx * el.n[:, 0:1] + gy * el.n[:, 1:2]     # ∂W_j/∂n at midpoint i
        A = np.zeros((E + H, E + H))
        A[:E, :E] = W
        rhs = np.zeros((E + H, 2))
        outer = el.ring == 0
        # Boundary data on the outer ring: the normalised arc length of each midpoint.
        arc = np.cumsum(el.length * outer) - 0.5 * el.length
        phi = 2.0 * math.pi * arc[outer] / np.sum(el.length[outer])
        rhs[np.flatnonzero(outer), 0] = np.cos(phi)
        rhs[np.flatnonzero(outer), 1] = np.sin(phi)
        kappa = np.max(np.abs(W)) / max(np.max(np.abs(flux)), 1e-300)
        for k in range(1, H + 1):
            rows = np.flatnonzero(el.ring == k)
            A[rows, E + k - 1] = -1.0                    # u = u_k on hole k
            # Zero flux, length-weighted: Σ_i ℓ_i ∂u/∂n(c_i) = 0.
            A[E + k - 1, :E] = kappa * (el.length[rows] @ flux[rows])
        lu = scipy.linalg.lu_factor(A)
        sol = scipy.linalg.lu_solve(lu, rhs)
        self.sigma = sol[:E]                             # (E, 2): densities of u and v
        self.punctures = sol[E:]                         # (H, 2): image of each hole

    def _normalise(self, p) -> np.ndarray:
        return (np.atleast_2d(np.asarray(p, float)) - self.center) * self.scale

    def value(self, p) -> np.ndarray:
        """T(p) for points p (2,) or (m, 2): (2,) or (m, 2)."""
        x = self._normalise(p)
        out = kernel(self.elements, x) @ self.sigma
        return out[0] if np.ndim(p) == 1 else out

    def jacobian(self, p) -> np.ndarray:
        """dT/dp (1/m) at points p: (2, 2) or (m, 2, 2)."""
        x = self._normalise(p)
        gx, gy = kernel_gradient(self.elements, x)
        J = np.stack([np.stack([gx @ self.sigma[:, 0], gy @ self.sigma[:, 0]], -1),
                      np.stack([gx @ self.sigma[:, 1], gy @ self.sigma[:, 1]], -1)], -2)
        J = J * self.scale
        return J[0] if np.ndim(p) == 1 else J
