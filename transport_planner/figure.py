"""The plan's picture: the workspace, the cells' regions, the start and goal
footprints, a table of the cells' intervals (like the paper's Table 1) and,
below the map, the room the object has along its way through the cells
(transport_common/way_room.py): where it is thin, the governor slows.
For an infeasible scenario, the region reachable from the start by over
cells is drawn, which is where the proof separates start from goal."""
from __future__ import annotations

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from transport_common.drawing import draw_footprint, draw_workspace, polygon_patch, save_figure  # noqa: E402
from transport_common.plan import CellPlan, PlanStatus, transition_points  # noqa: E402
from transport_common.scenario import Configuration, Scenario  # noqa: E402
from transport_common.way_room import leg_profile  # noqa: E402

# m: the room past which the governor is not held back by it with the
# shipped gains (GovernorGains.free_clearance), drawn for reference
FREE_ROOM = 0.17


def _goal_configuration(scenario: Scenario, plan: CellPlan) -> Configuration:
    """The goal pose with the joints in the middle of the last cell (or zero)."""
    if plan.cells:
        joints = tuple(tuple(0.5 * (lo + hi) for lo, hi in box) for box in plan.cells[-1].joints)
    else:
        joints = tuple(tuple(0.0 for _ in r.arm.joints) for r in scenario.robots)
    return Configuration(*scenario.goal_object, joints=joints)


def _draw_way_room(ax, plan: CellPlan, way: list) -> None:
    """The room along the way (m) against the distance travelled (m), cell
    boundaries dashed."""
    travelled = 0.0
    for k, cell in enumerate(plan.cells):
        s, _, room = leg_profile(cell.region, way[k], way[k + 1])
        ax.plot(travelled + s, room, color='tab:blue', lw=1.0)
        travelled += float(s[-1])
        ax.axvline(travelled, color='0.6', lw=0.5, ls='--')
    ax.axhline(FREE_ROOM, color='tab:red', lw=0.8, ls=':', label='the governor slows below')
    ax.set_xlabel('way through the cells [m]')
    ax.set_ylabel('room [m]')
    ax.set_xlim(0.0, max(travelled, 1e-3))
    ax.set_ylim(bottom=0.0)
    ax.legend(loc='upper right', fontsize=7)


def draw_plan(scenario: Scenario, plan: CellPlan, path: str, blocked=None) -> None:
    """Write the plan's figure (PNG) to ``path`` atomically."""
    n = len(plan.cells)
    fig = plt.figure(figsize=(13, 8))
    ax = fig.add_axes((0.05, 0.3, 0.5, 0.62))
    draw_workspace(ax, scenario)
    cmap = plt.get_cmap('viridis')
    for i, cell in enumerate(plan.cells):
        color = cmap(i / max(1, n - 1))
        for poly in cell.region.geoms:
            ax.add_patch(polygon_patch(poly, facecolor=color, edgecolor=color, alpha=0.25,
                                       lw=0.8))
        c = cell.region.representative_point()
        ax.annotate(str(i + 1), (c.x, c.y), fontsize=7, ha='center', va='center')
    if plan.cells:
        pts = [(scenario.start_object[0], scenario.start_object[1])]
        # Where the controller sends the object at each transition.
        pts += transition_points(plan.cells, scenario.start_object, scenario.goal_object)
        pts.append(scenario.goal_object[:2])
        xs, ys = zip(*pts)
        ax.plot(xs, ys, '-o', color='tab:blue', ms=3, lw=1.2, label='cell transitions')
        _draw_way_room(fig.add_axes((0.05, 0.06, 0.5, 0.17)), plan, pts)
    if blocked is not None and not blocked.is_empty:
        for poly in getattr(blocked, 'geoms', [blocked]):
            ax.add_patch(polygon_patch(poly, facecolor='tab:red', alpha=0.25,
                                       edgecolor='tab:red', hatch='//', label=None))
        kind = 'over' if plan.status == PlanStatus.INFEASIBLE else 'under'
        ax.plot([], [], color='tab:red', lw=6, alpha=0.3,
                label=f'reachable from start ({kind} cells)')
    start = Configuration(*scenario.start_object, joints=scenario.start_joints)
    draw_footprint(ax, scenario, start, 'tab:green', 'start')
    draw_footprint(ax, scenario, _goal_configuration(scenario, plan), 'tab:orange', 'goal')
    ax.set_title(f'{scenario.name}: {plan.status}, {n} cells, {plan.stats.seconds:.1f} s, '
                 f'{plan.stats.slices} slices')
    ax.legend(loc='lower right', fontsize=7)

    tab = fig.add_axes((0.58, 0.08, 0.4, 0.84))
    tab.axis('off')
    if plan.cells:
        header = ['cell', 'theta_l', 'theta_u']
        for k, r in enumerate(scenario.robots):
            for j in range(r.n_joints):
                header += [f'q{k + 1}{j + 1} lo', f'q{k + 1}{j + 1} hi']
        rows = []
        for i, cell in enumerate(plan.cells[:40]):
            row = [str(i + 1), f'{cell.theta[0]:.3f}', f'{cell.theta[1]:.3f}']
            for box in cell.joints:
                for lo, hi in box:
                    row += [f'{lo:.3f}', f'{hi:.3f}']
            rows.append(row)
        table = tab.table(cellText=rows, colLabels=header, loc='upper center')
        table.auto_set_font_size(False)
        table.set_fontsize(7)
        table.scale(1.0, 1.0)
        tab.set_title('cell intervals (rad or m)' + (' (first 40)' if n > 40 else ''))
    else:
        text = plan.reason or plan.status
        wrapped = '\n'.join(text[i:i + 70] for i in range(0, len(text), 70))
        tab.text(0.0, 0.95, wrapped, va='top', fontsize=9, family='monospace')
    save_figure(fig, path)
