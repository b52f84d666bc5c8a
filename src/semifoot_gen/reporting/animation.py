"""Animations of a walk: the walker drawn from its generated landmarks, for any registered model.

The model description says what to draw (``links``, ``drawing``: feet at
their true shape, point masses); this module samples the trajectory at the
frame rate, places each frame's landmarks in the world frame (the stance
frames' offsets), draws the ground at the slope gamma, the hip torque (or the
energy) beside the walker and a step counter, and writes a GIF (Pillow) or an
MP4 (the encoder that the imageio-ffmpeg wheel ships; no system ffmpeg).
"""

from __future__ import annotations

import base64
import dataclasses
import math
import tempfile
from pathlib import Path

import numpy as np

from semifoot_gen.errors import InputError

SUFFIXES = (".gif", ".mp4")
LEG_COLOURS = ("#c0392b", "#2471a3")  # the leg that starts in stance, the other one
BODY_COLOUR = "0.15"


@dataclasses.dataclass(frozen=True)
class Animation:
    """A GIF in memory: shows itself inline in a notebook (``_repr_html_``) and saves to a file."""

    data: bytes
    frames: int
    fps: float

    def _repr_html_(self) -> str:
        b64 = base64.b64encode(self.data).decode("ascii")
        return f'<img src="data:image/gif;base64,{b64}" alt="walker animation ({self.frames} frames)"/>'

    def save(self, path) -> Path:
        """Write the GIF bytes to ``path`` (.gif)."""
        path = Path(path)
        if path.suffix.lower() != ".gif":
            raise InputError(f"an in-memory animation is a GIF: {path} should end in .gif (or call animate(traj, 'x.mp4'))")
        path.write_bytes(self.data)
        return path


@dataclasses.dataclass(frozen=True)
class Frames:
    """What each frame shows: time [s], step index, landmarks [m] (world), outlines, trace value."""

    t: np.ndarray
    step: np.ndarray
    points: np.ndarray  # (F, N_POINTS, 2)
    outlines: list  # per frame: [(side, (k, 2))]
    centre: np.ndarray  # (F, 2) camera centre [m]


def _checked(trajectory, path, fps, trail, speed, size):
    problems = []
    t = getattr(trajectory, "t", None)
    if t is None or not hasattr(trajectory, "theta"):
        raise InputError(f"animate needs a Trajectory (from simulate), got {type(trajectory).__name__}")
    if np.size(t) == 0:
        problems.append("the trajectory is empty (no samples): nothing to draw")
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        problems.append(f"fps={fps!r} must be a finite number > 0 (frames per second)")
    if trail is not None and not (isinstance(trail, (int, float)) and math.isfinite(trail) and trail >= 0):
        problems.append(f"trail={trail!r} must be a number of seconds >= 0 (or None: the whole path)")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        problems.append(f"speed={speed!r} must be a finite number > 0 (1: real time)")
    if path is not None and Path(path).suffix.lower() not in SUFFIXES:
        problems.append(f"{path}: unknown animation format {Path(path).suffix!r}; use .gif (Pillow) or .mp4 (ffmpeg)")
    w, h = size if len(tuple(size)) == 2 else (0, 0)
    if not all(isinstance(v, (int, np.integer)) and v >= 64 for v in (w, h)):
        problems.append(f"size={size!r} must be two whole numbers of pixels >= 64 (width, height)")
    elif path is not None and Path(path).suffix.lower() == ".mp4" and (w % 2 or h % 2):
        problems.append(f"size={size!r}: an MP4 (yuv420p) needs an even width and height")
    if problems:
        raise InputError("; ".join(problems))


def frame_times(t, fps: float, speed: float = 1.0) -> np.ndarray:
    """Frame times [s]: every speed / fps seconds of simulated time from t[0] to t[-1]."""
    dt = speed / fps
    n = int(math.floor((float(t[-1]) - float(t[0])) / dt + 1e-9)) + 1
    return float(t[0]) + dt * np.arange(n)


def _sample(traj, times):
    """(theta, step, X_g) at each frame time: linear within a step, the post-reset sample at a reset."""
    t = traj.t
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 1)
    j = np.minimum(i + 1, t.size - 1)
    same = (traj.step[j] == traj.step[i]) & (t[j] > t[i])
    w = np.where(same, (times - t[i]) / np.where(same, t[j] - t[i], 1.0), 0.0)[:, None]
    theta = (1 - w) * traj.theta[i] + w * traj.theta[j]
    X = (1 - w[:, 0]) * traj.X_g[i] + w[:, 0] * traj.X_g[j]
    return theta, traj.step[i], X


def build_frames(traj, params, times) -> Frames:
    """Landmarks and outlines of every frame in the world frame (model description: links, drawing)."""
    from semifoot_gen.models.registry import model_of

    model = model_of(params)
    p = model.vector(params)
    names = tuple(model.kernels.POINT_NAMES)
    theta, step, X = _sample(traj, times)
    off = traj.offsets[np.minimum(step, traj.offsets.shape[0] - 1)]
    draw = model.drawing
    pts, outl = [], []
    for k in range(times.size):
        P = model.landmark_values(theta[k], p)[0] + off[k]
        pts.append(P)
        outl.append(draw.outlines(theta[k], P, params, names) if draw is not None and draw.outlines else [])
    pts = np.array(pts)
    centre = np.column_stack([X, -math.tan(float(params.gamma)) * X])  # the camera: the CoM's X, the ground under it
    return Frames(times, step, pts, outl, centre)


def _trace(traj, trace: str):
    if trace == "auto":
        trace = "u_H" if np.any(np.abs(traj.u_H) > 0) else "E"
    if trace == "u_H":
        return traj.u_H, "hip torque $u_H$ [N m]"
    if trace == "E":
        return traj.E, "energy $E$ [J]"
    raise InputError(f"trace={trace!r}: use 'u_H', 'E' or 'auto'")


def _ground(ax, gamma, x_lo, x_hi):
    slope = -math.tan(gamma)
    ax.plot([x_lo, x_hi], [slope * x_lo, slope * x_hi], color="0.2", lw=1.2, zorder=1)
    xt = np.arange(math.floor(x_lo * 10) / 10, x_hi, 0.1)  # hatching: shows the motion under a moving camera
    hx = np.column_stack([xt, xt - 0.04, np.full(xt.size, np.nan)]).ravel()
    hz = np.column_stack([slope * xt, slope * xt - 0.04, np.full(xt.size, np.nan)]).ravel()
    ax.plot(hx, hz, color="0.55", lw=0.6, zorder=1)


def _figure(size, dpi):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    walker = fig.add_axes([0.04, 0.1, 0.56, 0.82])
    trace = fig.add_axes([0.70, 0.16, 0.28, 0.72])
    return fig, walker, trace


def _colour(side: int, step: int) -> str:
    if side is None or side < 0:
        return BODY_COLOUR
    return LEG_COLOURS[(side + step) % 2]


def _setup(traj, params, frames, size, dpi, trace, title):
    """The figure, its static parts and the artists a frame updates."""
    from semifoot_gen.models.registry import model_of

    model = model_of(params)
    fig, ax, tax = _figure(size, dpi)
    ax.set_animated(True)  # redrawn every frame over the static rest (the trace panel)
    P = frames.points
    tan = math.tan(float(params.gamma))
    heights = [float((P[:, :, 1] + tan * P[:, :, 0]).max())]  # height over the ground [m]
    heights += [float((poly[:, 1] + tan * poly[:, 0]).max()) for outl in frames.outlines for _, poly in outl]
    extent = max(max(heights), 0.2)
    half_h = 0.62 * extent
    half_w = half_h * (0.56 * size[0]) / (0.82 * size[1])
    _ground(ax, float(params.gamma), float(P[:, :, 0].min()) - 2 * half_w, float(P[:, :, 0].max()) + 2 * half_w)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title or f"{model.name}: {getattr(traj.controller, 'describe', lambda: '')()} ({traj.status})", fontsize=9)
    n_links = len(model.links)
    art = {
        "links": [ax.plot([], [], lw=2.5, solid_capstyle="round", zorder=3)[0] for _ in range(n_links)],
        "outlines": [ax.plot([], [], lw=1.6, zorder=3)[0] for _ in frames.outlines[0]],
        "masses": ax.plot([], [], "o", color=BODY_COLOUR, ms=5, zorder=4)[0],
        "trail": ax.plot([], [], "-", color="0.5", lw=0.8, zorder=2)[0],
        "text": ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=9, family="monospace"),
    }
    y, label = _trace(traj, trace)
    tax.plot(traj.t, y, color="0.3", lw=1.0)
    for ti in traj.impacts.t:
        tax.axvline(ti, color="0.85", lw=0.6, zorder=0)
    tax.set_xlabel("t [s]", fontsize=8)
    tax.set_ylabel(label, fontsize=8)
    tax.tick_params(labelsize=7)
    art["cursor"] = tax.axvline(frames.t[0], color=LEG_COLOURS[0], lw=1.0, animated=True)
    art["dot"] = tax.plot([], [], "o", color=LEG_COLOURS[0], ms=4, animated=True)[0]
    art["trace"] = (traj.t, y)
    art["view"] = (half_w, half_h)
    art["ax"], art["tax"] = ax, tax
    return fig, art, model


def _draw_frame(k, frames, art, model, traj, trail, follow):
    P, step = frames.points[k], int(frames.step[k])
    idx = {name: i for i, name in enumerate(model.kernels.POINT_NAMES)}
    sides = model.drawing.sides if model.drawing is not None else (-1,) * len(model.links)
    for line, (a, b), side in zip(art["links"], model.links, sides):
        if side is None:
            continue
        pa, pb = P[idx[a]], P[idx[b]]
        line.set_data([pa[0], pb[0]], [pa[1], pb[1]])
        line.set_color(_colour(side, step))
    for line, (side, poly) in zip(art["outlines"], frames.outlines[k]):
        line.set_data(poly[:, 0], poly[:, 1])
        line.set_color(_colour(side, step))
    names = model.drawing.masses if model.drawing is not None else ()
    m = np.array([P[idx[n]] for n in names]) if names else np.empty((0, 2))
    art["masses"].set_data(m[:, 0], m[:, 1])
    lo = 0 if trail is None else int(np.searchsorted(frames.t, frames.t[k] - trail))
    top = np.argmax(frames.points[lo : k + 1, :, 1], axis=1)  # the highest landmark: the hip or hub
    art["trail"].set_data(frames.points[lo : k + 1, :, 0][np.arange(top.size), top],
                          frames.points[lo : k + 1, :, 1][np.arange(top.size), top])
    fell = k == frames.t.size - 1 and not traj.ok
    art["text"].set_text(f"step {min(step + 1, max(traj.steps, 1)) if traj.ok else step + 1}"
                         f"  t = {frames.t[k]:5.2f} s" + (f"\n{traj.status}" if fell else ""))
    tt, y = art["trace"]
    art["cursor"].set_xdata([frames.t[k], frames.t[k]])
    art["dot"].set_data([frames.t[k]], [np.interp(frames.t[k], tt, y)])
    if follow or k == 0:
        half_w, half_h = art["view"]
        cx, cz = frames.centre[k] if follow else frames.centre[0]
        cz += 0.8 * half_h  # the ground a fifth of the way up
        art["ax"].set_xlim(cx - half_w, cx + half_w)
        art["ax"].set_ylim(cz - half_h, cz + half_h)


def render(frames, art, model, traj, trail, follow, fig):
    """Yield each frame as an (height, width, 3) uint8 RGB array: the static panel once, the walker every frame."""
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    for k in range(frames.t.size):
        canvas.restore_region(background)
        _draw_frame(k, frames, art, model, traj, trail, follow)
        fig.draw_artist(art["ax"])
        art["tax"].draw_artist(art["cursor"])
        art["tax"].draw_artist(art["dot"])
        yield np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def animate(trajectory, path=None, fps: float = 25, trail: float | None = 1.0, *, params=None, speed: float = 1.0,
            size=(960, 400), dpi: int = 100, trace: str = "auto", follow: bool = True, title: str | None = None):
    """Draw a walk of any registered model, frame by frame, and write it as ``path`` (.gif or .mp4).

    trajectory  a :class:`~semifoot_gen.analysis.simulate.Trajectory` (``simulate(..., check=False)`` keeps a fall)
    path        output file: .gif (Pillow) or .mp4 (H.264 through imageio-ffmpeg's bundled encoder); None:
                return an :class:`Animation` (a GIF in memory that a notebook shows inline)
    fps         frames per second [1/s] of the written file; one frame every speed / fps seconds of the walk
    trail       seconds [s] of the highest landmark's (hip's, hub's) path drawn behind it; 0 none, None all
    params      the parameters of the run (default: the ones the trajectory records)
    speed       simulated seconds per second of animation (1: real time, 0.5: slow motion)
    size        (width, height) of each frame [pixels]
    trace       "u_H" (hip torque [N m]), "E" (energy [J]) or "auto" (u_H when it is not zero throughout)
    follow      the camera follows the centre of mass (False: fixed on the first frame)

    Returns the written path, or the Animation.  Raises InputError for an
    empty trajectory, fps <= 0, an unknown suffix or a bad size.
    """
    _checked(trajectory, path, fps, trail, speed, size)
    params = params if params is not None else getattr(trajectory, "params", None)
    if params is None:
        raise InputError("animate needs the parameters of the run: pass params= (this trajectory records none)")
    times = frame_times(trajectory.t, fps, speed)
    frames = build_frames(trajectory, params, times)
    fig, art, model = _setup(trajectory, params, frames, size, dpi, trace, title)
    images = render(frames, art, model, trajectory, trail, follow, fig)
    if path is None:
        with tempfile.TemporaryDirectory() as tmp:
            out = _write(images, Path(tmp) / "walk.gif", fps, size)
            return Animation(out.read_bytes(), times.size, float(fps))
    return _write(images, Path(path), fps, size)


def _write(images, path: Path, fps: float, size) -> Path:
    """GIF through Pillow or MP4 (H.264, yuv420p) through imageio-ffmpeg, written atomically."""
    from semifoot_gen.reporting.outputs import atomic_path

    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".gif":
            from PIL import Image

            pics = [Image.fromarray(a) for a in images]
            pics[0].save(tmp, format="GIF", save_all=True, append_images=pics[1:], duration=1000.0 / fps, loop=0,
                         disposal=1)
        else:
            import imageio_ffmpeg

            writer = imageio_ffmpeg.write_frames(str(tmp), tuple(int(v) for v in size), fps=float(fps),
                                                 codec="libx264", pix_fmt_out="yuv420p", macro_block_size=1,
                                                 output_params=["-f", "mp4"])
            writer.send(None)
            try:
                for a in images:
                    writer.send(np.ascontiguousarray(a))
            finally:
                writer.close()
    return path
