"""The picture of a fleet's run: every team in its own colour, the areas
its lanes may sweep (transport_fleet/reservation.py), the way its object
went, its start and goal footprints, and where it waited and for whom.

Frames and units: world frame, m. Pure matplotlib (no display needed).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from transport_common.drawing import draw_footprint, draw_workspace, polygon_patch, save_figure
from transport_common.fleet import Fleet
from transport_common.scenario import Configuration
from transport_fleet.traffic import Traffic
from transport_system.fleet_loop import FleetTrace

COLOURS = ('tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple', 'tab:brown',
           'tab:pink', 'tab:olive', 'tab:cyan', 'tab:gray')


def draw_fleet(fleet: Fleet, traffic: Traffic, trace: FleetTrace, path) -> None:
    """Write the fleet's run as a PNG to ``path``."""
    first = fleet.teams[0]
    minx, miny, maxx, maxy = first.workspace.free.bounds
    width = 12.0
    fig, ax = plt.subplots(figsize=(width, max(4.0, width * (maxy - miny) / (maxx - minx))))
    draw_workspace(ax, first)
    for k, (team, route, tt) in enumerate(zip(fleet.teams, traffic.routes, trace.teams)):
        colour = COLOURS[k % len(COLOURS)]
        for area in route.areas:
            for poly in getattr(area, 'geoms', [area]):
                ax.add_patch(polygon_patch(poly, facecolor=colour, edgecolor='none',
                                           alpha=0.08))
        draw_footprint(ax, team, Configuration(*team.start_object, joints=team.start_joints),
                       colour, alpha=0.5)
        draw_footprint(ax, team, Configuration(*team.goal_object, joints=team.start_joints),
                       colour, alpha=0.25)
        if tt.pose:
            xy = np.array(tt.pose)[:, :2]
            arrival = '-' if tt.goal_time is None else f'{tt.goal_time:.1f} s'
            ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.6,
                    label=f'{tt.name}: at the goal {arrival}, waited {tt.waiting:.1f} s')
        for t, x, y, other in tt.wait_starts:
            ax.plot([x], [y], marker='o', ms=7, mfc='white', mec=colour, mew=2)
            ax.annotate(f'waits for {other} ({t:.1f} s)', (x, y), textcoords='offset points',
                        xytext=(6, 6), fontsize=8, color=colour)
    ax.set_title(f'{fleet.name}: {len(fleet.teams)} teams, {trace.collisions} collisions, '
                 f'closest {trace.closest:.2f} m (shaded: the areas each team may sweep)')
    ax.legend(loc='upper right', fontsize=8)
    save_figure(fig, path)
