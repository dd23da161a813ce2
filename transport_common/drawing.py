"""Drawing helpers shared by the plan's picture and the run's plots
(matplotlib, no display needed)."""
from __future__ import annotations

import io

import matplotlib

matplotlib.use('Agg')
import numpy as np  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from transport_common.footprint import placed_polygons  # noqa: E402
from transport_common.plan import write_atomic  # noqa: E402
from transport_common.scenario import Configuration, Scenario  # noqa: E402


def polygon_patch(poly, **kw) -> PathPatch:
    """A matplotlib patch of a shapely polygon, holes included."""
    verts: list[np.ndarray] = []
    codes: list = []
    for ring in [poly.exterior, *poly.interiors]:
        pts = np.asarray(ring.coords)
        verts.extend(pts)
        codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(pts) - 2) + [MplPath.CLOSEPOLY])
    return PathPatch(MplPath(verts, codes), **kw)


def draw_footprint(ax, scenario: Scenario, config: Configuration, color,
                   label: str | None = None, alpha: float = 0.8) -> None:
    """The system's footprint (object, bases, links) at ``config``, in the
    matplotlib ``color`` (a name or an RGBA tuple)."""
    for k, poly in enumerate(placed_polygons(scenario, config).values()):
        ax.add_patch(polygon_patch(poly, facecolor=color, edgecolor='black', lw=0.5,
                                   alpha=alpha, label=label if k == 0 else None))


def draw_workspace(ax, scenario: Scenario, pad: float = 0.3) -> None:
    """The free workspace (obstacles as holes), axes in metres, equal aspect."""
    free = scenario.workspace.free
    ax.add_patch(polygon_patch(free, facecolor='#f4f4f4', edgecolor='black', lw=1.2))
    minx, miny, maxx, maxy = free.bounds
    ax.set_xlim(minx - pad, maxx + pad)
    ax.set_ylim(miny - pad, maxy + pad)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')


def save_figure(fig, path) -> None:
    """Write ``fig`` as PNG to ``path`` atomically and close it."""
    import matplotlib.pyplot as plt
    buf = io.BytesIO()
    fig.savefig(buf, format='png', dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
