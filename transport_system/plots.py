"""The run's plots (PNG), after the paper's Section 6 figures:

* ``path.png``: the path over the workspace and the cells, with the system's
  footprint at several instants (Fig. 5);
* ``object.png``: object position, orientation and their rates against time,
  the orientation against its cell bounds, transitions dashed (Figs. 6-9);
* ``joints.png``: each joint against its cell bounds (Figs. 10-11);
* ``forces.png``: the total force and torque on the object and each robot's
  internal force (Figs. 12-13).
"""
from __future__ import annotations

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from transport_common.drawing import draw_footprint, draw_workspace, polygon_patch, save_figure  # noqa: E402
from transport_common.plan import CellPlan, lift_angle  # noqa: E402
from transport_common.scenario import Configuration, Scenario  # noqa: E402
from transport_system.metrics import internal_forces, object_wrench  # noqa: E402
from transport_system.recording import RunRecording  # noqa: E402

PLOT_STEP = 0.01  # s between plotted samples (the recording has one per ms)


def _subsample(rec: RunRecording, stop: int) -> np.ndarray:
    dt = float(np.median(np.diff(rec.t[:stop]))) if stop > 1 else PLOT_STEP
    step = max(1, int(round(PLOT_STEP / max(dt, 1e-9))))
    idx = np.arange(0, stop, step)
    return idx if idx[-1] == stop - 1 else np.append(idx, stop - 1)


def lifted_orientation(rec: RunRecording, plan: CellPlan) -> np.ndarray:
    """The object orientation made continuous (rad), in the plan's lifting."""
    theta = np.unwrap(rec.pose[:, 2])
    if plan.cells:
        theta += lift_angle(theta[0], plan.cells[0].theta) - theta[0]
    return theta


def _transitions(ax, rec, cell, idx) -> None:
    for i in np.flatnonzero(np.diff(cell[idx]) != 0):
        ax.axvline(rec.t[idx[i + 1]], color='grey', ls='--', lw=0.7)


def _bounds(ax, t, lo, hi, label='cell bounds') -> None:
    ax.step(t, lo, where='post', color='tab:red', lw=0.9, label=label)
    ax.step(t, hi, where='post', color='tab:red', lw=0.9)


def draw_path(scenario: Scenario, plan: CellPlan, rec: RunRecording, stop: int, path,
              instants: int = 8) -> None:
    fig, ax = plt.subplots(figsize=(7, 8))
    draw_workspace(ax, scenario)
    cmap = plt.get_cmap('viridis')
    n = len(plan.cells)
    for i, cell in enumerate(plan.cells):
        color = cmap(i / max(1, n - 1))
        for poly in cell.region.geoms:
            ax.add_patch(polygon_patch(poly, facecolor=color, edgecolor=color, alpha=0.15,
                                       lw=0.6))
    idx = _subsample(rec, stop)
    for j, i in enumerate(np.linspace(0, stop - 1, instants).astype(int)):
        joints = tuple(tuple(rec.joints[k][i, 3:]) for k in range(rec.n_robots))
        draw_footprint(ax, scenario, Configuration.at(rec.pose[i], joints),
                       plt.get_cmap('autumn')(j / max(1, instants - 1)),
                       label='footprint' if j == 0 else None, alpha=0.55)
    ax.plot(rec.pose[idx, 0], rec.pose[idx, 1], color='tab:blue', lw=1.5, label='object path')
    gx, gy, _ = scenario.goal_object
    ax.plot([gx], [gy], marker='*', color='tab:green', ms=12, ls='', label='goal')
    ax.set_title(f'{scenario.name}: path over {n} cells, t = {rec.t[stop - 1]:.1f} s')
    ax.legend(loc='lower right', fontsize=7)
    save_figure(fig, path)


def draw_object(plan: CellPlan, rec: RunRecording, cell: np.ndarray, stop: int, path) -> None:
    idx = _subsample(rec, stop)
    t = rec.t[idx]
    theta = lifted_orientation(rec, plan)[idx]
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    axes[0].plot(t, rec.pose[idx, 0], label='x')
    axes[0].plot(t, rec.pose[idx, 1], label='y')
    axes[0].set_ylabel('position [m]')
    axes[1].plot(t, theta, label='theta')
    if plan.cells:
        c = cell[idx]
        _bounds(axes[1], t, [plan.cells[i].theta[0] for i in c],
                [plan.cells[i].theta[1] for i in c])
    axes[1].set_ylabel('orientation [rad]')
    axes[2].plot(t, rec.twist[idx, 0], label='vx')
    axes[2].plot(t, rec.twist[idx, 1], label='vy')
    axes[2].set_ylabel('velocity [m/s]')
    axes[3].plot(t, rec.twist[idx, 2], label='omega')
    axes[3].set_ylabel('angular rate [rad/s]')
    axes[3].set_xlabel('time [s]')
    for ax in axes:
        _transitions(ax, rec, cell, idx)
        ax.legend(loc='upper right', fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title('object state (dashed: cell transitions)')
    fig.tight_layout()
    save_figure(fig, path)


def draw_joints(plan: CellPlan, rec: RunRecording, cell: np.ndarray, stop: int, path) -> None:
    idx = _subsample(rec, stop)
    t = rec.t[idx]
    panels = [(k, j) for k in range(rec.n_robots) for j in range(rec.joints[k].shape[1] - 3)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.2 * len(panels) + 1), sharex=True,
                             squeeze=False)
    for ax, (k, j) in zip(axes[:, 0], panels):
        ax.plot(t, rec.joints[k][idx, 3 + j], label=f'q{k + 1},{j + 1}')
        if plan.cells:
            c = cell[idx]
            _bounds(ax, t, [plan.cells[i].joints[k][j][0] for i in c],
                    [plan.cells[i].joints[k][j][1] for i in c])
        _transitions(ax, rec, cell, idx)
        ax.set_ylabel(f'robot_{k} joint {j + 1}')
        ax.legend(loc='upper right', fontsize=7)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title('arm joints against the executing cell\'s bounds')
    axes[-1, 0].set_xlabel('time [s]')
    fig.tight_layout()
    save_figure(fig, path)


def draw_forces(rec: RunRecording, cell: np.ndarray, stop: int, path) -> None:
    idx = _subsample(rec, stop)
    t = rec.t[idx]
    wrench = object_wrench(rec)[idx]
    internal = internal_forces(rec)[idx]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(t, wrench[:, 0], label='Fx')
    axes[0].plot(t, wrench[:, 1], label='Fy')
    axes[0].set_ylabel('total force [N]')
    axes[1].plot(t, wrench[:, 2], label='torque')
    axes[1].set_ylabel('total torque [N m]')
    for k in range(internal.shape[1]):
        axes[2].plot(t, internal[:, k], label=f'robot_{k}')
    axes[2].set_ylabel('internal force [N]')
    axes[2].set_xlabel('time [s]')
    for ax in axes:
        _transitions(ax, rec, cell, idx)
        ax.legend(loc='upper right', fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title('wrench the robots apply to the object (about its centre of mass)')
    fig.tight_layout()
    save_figure(fig, path)


def draw_all(scenario: Scenario, plan: CellPlan, rec: RunRecording, cell: np.ndarray,
             stop: int, out_dir) -> list[str]:
    """Write the four figures into ``out_dir``; their file names."""
    names = ['path.png', 'object.png', 'joints.png', 'forces.png']
    stop = max(1, min(stop, len(rec.t)))
    draw_path(scenario, plan, rec, stop, out_dir / names[0])
    draw_object(plan, rec, cell, stop, out_dir / names[1])
    draw_joints(plan, rec, cell, stop, out_dir / names[2])
    draw_forces(rec, cell, stop, out_dir / names[3])
    return names

