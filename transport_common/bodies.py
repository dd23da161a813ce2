"""Rigid-body properties shared by the simulator's model and the controller's
dynamics (Pinocchio), so that both describe exactly the same robots.

The scenario gives each body a mass and a planar inertia. Their placement:

* the object's centre of mass is its frame origin (format); its inertia is
  about it;
* a base's centre of mass is its frame origin, the centre of rotation
  (format); its inertia is about it;
* a link's centre of mass is the centroid of its shape polygon (the format
  does not place it; a uniform plate is the natural reading), and its inertia
  is taken about that centre of mass.

All bodies are planar: they move in x, y and turn about z. Units: kg, m, kg m^2.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from transport_common.model import Link


@dataclass(frozen=True)
class PlanarInertia:
    """Mass (kg), centre of mass in the body frame (m), inertia about the
    centre of mass around z (kg m^2)."""

    mass: float
    com: tuple[float, float]
    izz: float


def link_inertia(link: Link) -> PlanarInertia:
    c = Polygon(link.shape).centroid
    return PlanarInertia(link.mass, (float(c.x), float(c.y)), link.inertia)


def origin_inertia(mass: float, inertia: float) -> PlanarInertia:
    return PlanarInertia(mass, (0.0, 0.0), inertia)


def spatial_inertia_diag(izz: float) -> np.ndarray:
    """A 3-D diagonal inertia for a planar body: izz about z; the x and y
    moments only need to be positive and consistent (triangle inequality),
    they never act in planar motion."""
    return np.array([0.5 * izz, 0.5 * izz, izz])
