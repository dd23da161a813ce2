"""The run's video (``run.mp4``): the top-down view of the workspace, the
cell being executed, the system's footprint moving, the object's path so far
and the simulated time, rendered from the recording after the run (so it
never slows the loop) and encoded by the ffmpeg that the imageio-ffmpeg
wheel ships (a GIF through matplotlib's Pillow writer where that is missing).

Frames every ``speedup / fps`` s of simulated time, at 10 fps: a run up to
VIDEO_LENGTH (30 s) long is shown in real time (the video lasts as long as
the run), a longer one sped up so that its video lasts VIDEO_LENGTH (a 90 s
transport at 3x). World frame, metres.
"""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from transport_common.drawing import draw_workspace, polygon_patch  # noqa: E402
from transport_common.footprint import placed_polygons  # noqa: E402
from transport_common.plan import CellPlan  # noqa: E402
from transport_common.scenario import Configuration, Scenario  # noqa: E402
from transport_system.recording import RunRecording  # noqa: E402

FPS = 10            # frames per second: enough for a top-down plot, half the drawing of 20
VIDEO_LENGTH = 30.0   # s: the longest run shown in real time, and the longest video


def speedup_for(duration: float) -> float:
    """How much faster than the run (``duration``, s of simulated time) its
    video plays: 1 up to VIDEO_LENGTH, then so that it lasts VIDEO_LENGTH."""
    return max(1.0, duration / VIDEO_LENGTH)

SIZE = (8.0, 6.0)   # inches at 100 dpi: 800 x 600 pixels (even, as H.264 wants)


def frame_indices(rec: RunRecording, stop: int, fps: int = FPS,
                  speedup: float | None = None) -> np.ndarray:
    """The recorded states shown, one per frame: every speedup / fps s of
    simulated time up to state ``stop`` (exclusive), the last one included
    (``speedup`` None: speedup_for the run's duration)."""
    if speedup is None:
        speedup = speedup_for(float(rec.t[stop - 1] - rec.t[0]))
    times = np.arange(rec.t[0], rec.t[stop - 1], speedup / fps)
    idx = np.searchsorted(rec.t[:stop], times)
    return np.unique(np.append(np.minimum(idx, stop - 1), stop - 1))


class _Scene:
    """The figure, drawn once; ``show(i)`` moves it to recorded state i."""

    def __init__(self, scenario: Scenario, plan: CellPlan, rec: RunRecording,
                 cell: np.ndarray):
        self.scenario, self.rec, self.cell = scenario, rec, cell
        self.fig, ax = plt.subplots(figsize=SIZE, dpi=100)
        draw_workspace(ax, scenario)
        self.cells = []
        for c in plan.cells:
            patches = [polygon_patch(p, facecolor='tab:green', edgecolor='tab:green',
                                     alpha=0.06, lw=0.5) for p in c.region.geoms]
            for p in patches:
                ax.add_patch(p)
            self.cells.append(patches)
        first = self._polygons(0)
        self.parts: dict[str, PolygonPatch] = {}
        for name, poly in first.items():
            self.parts[name] = PolygonPatch(
                np.asarray(poly.exterior.coords), closed=True, lw=0.6, edgecolor='black',
                facecolor='tab:orange' if name == 'object' else 'tab:blue', alpha=0.8)
            ax.add_patch(self.parts[name])
        self.path, = ax.plot([], [], color='tab:red', lw=1.2, label='object path')
        gx, gy, _ = scenario.goal_object
        ax.plot([gx], [gy], marker='*', color='tab:green', ms=12, ls='', label='goal')
        self.text = ax.text(0.02, 0.97, '', transform=ax.transAxes, va='top', fontsize=10,
                            family='monospace', bbox=dict(facecolor='white', alpha=0.8, lw=0))
        ax.set_title(f'{scenario.name}: {scenario.n_robots} robots, {len(plan.cells)} cells')
        ax.legend(loc='lower right', fontsize=8)
        self.fig.tight_layout()
        self.n_cells = len(plan.cells)

    def _polygons(self, i: int):
        joints = tuple(tuple(self.rec.joints[k][i, 3:]) for k in range(self.rec.n_robots))
        return placed_polygons(self.scenario, Configuration.at(self.rec.pose[i], joints))

    def show(self, i: int) -> np.ndarray:
        for name, poly in self._polygons(i).items():
            self.parts[name].set_xy(np.asarray(poly.exterior.coords))
        current = int(self.cell[i])
        for c, patches in enumerate(self.cells):
            for p in patches:
                p.set_alpha(0.3 if c == current else 0.06)
        self.path.set_data(self.rec.pose[:i + 1, 0], self.rec.pose[:i + 1, 1])
        self.text.set_text(f't = {self.rec.t[i]:6.2f} s   cell {current + 1}/{self.n_cells}')
        canvas = self.fig.canvas
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]  # (Agg's)
        return np.ascontiguousarray(rgba[:, :, :3])


def write_video(scenario: Scenario, plan: CellPlan, rec: RunRecording, cell: np.ndarray,
                stop: int, out_dir: Path, fps: int = FPS, speedup: float | None = None) -> Path:
    """Write ``run.mp4`` (or ``run.gif`` without an encoder) into ``out_dir``
    atomically (a ``.part`` file renamed when complete); returns its path."""
    scene = _Scene(scenario, plan, rec, cell)
    frames = frame_indices(rec, stop, fps, speedup)
    try:
        import imageio_ffmpeg
    except ImportError:
        return _write_gif(scene, frames, out_dir, fps)
    path = Path(out_dir) / 'run.mp4'
    part = path.with_name(path.name + '.part')
    height, width = scene.show(int(frames[0])).shape[:2]
    writer = imageio_ffmpeg.write_frames(str(part), (width, height), fps=fps, codec='libx264',
                                         pix_fmt_out='yuv420p', macro_block_size=8,
                                         output_params=['-f', 'mp4'], ffmpeg_log_level='error')
    writer.send(None)
    try:
        for i in frames:
            writer.send(scene.show(int(i)))
    finally:
        writer.close()
        plt.close(scene.fig)
    os.replace(part, path)
    return path


def _write_gif(scene: _Scene, frames: np.ndarray, out_dir: Path, fps: int) -> Path:
    from matplotlib.animation import FuncAnimation, PillowWriter
    path = Path(out_dir) / 'run.gif'
    part = path.with_name(path.name + '.part')
    anim = FuncAnimation(scene.fig, lambda i: scene.show(int(i)), frames=frames)
    anim.save(str(part), writer=PillowWriter(fps=fps))
    plt.close(scene.fig)
    os.replace(part, path)
    return path
