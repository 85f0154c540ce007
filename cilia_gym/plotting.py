"""Figures of a simulation in the style of thesis Chapter 4 (Figs. 4.2-4.6) and an animation.

``make_figures(result, out_dir)`` writes

* ``snapshots.png``       robot configuration at a series of instants (Fig. 4.2)
* ``body_com.png``        X_body(t), Y_body(t) of the centre of mass (Fig. 4.3; free body only)
* ``basal_angles.png``    basal angles psi_i(0, t) and neighbour phase lags (Fig. 4.4)
* ``tips.png``            tip coordinates X_i(l, t), Y_i(l, t) (Fig. 4.5)
* ``inextensibility.png`` inextensibility measure V_i(t) (Fig. 4.6)
* ``animation.gif``       the robot moving

``save_gif`` writes every GIF of the package (this animation and the agents' episode
videos) within a byte budget; ``python -m cilia_gym.plotting shrink-gifs PATH...``
re-encodes existing GIFs with it.

X points down towards the terrain and Y forward, so configuration plots put Y on the
horizontal axis and X on an inverted vertical axis (terrain at the bottom), equal aspect.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from .scene import attachment_points, body_to_world
from .simulate import neighbour_phase_lags

DPI = 110
GIF_DPI = 80
GIF_FPS = 12
GIF_MAX_FRAMES = 150
GIF_MAX_BYTES = 300_000
GIF_COLOURS = (255, 128, 64, 32, 16)  # at most 255: PIL marks unchanged pixels with the free index
GIF_MIN_FRAMES = 20
GIF_SCALES = (1.0, 0.75, 0.5)
LEG_SAMPLES = 30
SPRING_COLOUR = "#e377c2"  # the thesis draws springs in pink
BODY_COLOUR = "0.55"
TERRAIN_COLOUR = "0.2"
ENVELOPE_COLOUR = "0.25"


def subplots(nrows: int = 1, ncols: int = 1, figsize=(8.0, 6.0), dpi: float = 100.0, **kwargs):
    """An off-screen figure (Agg canvas) and its axes, like ``plt.subplots``. Figures are
    made without pyplot so that importing cilia_gym never changes the user's backend and
    files can be written on machines without a display."""
    figure = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(figure)
    return figure, figure.subplots(nrows, ncols, **kwargs)


# ----------------------------------------------------------------------------- geometry
def leg_colours(legs: int) -> list:
    """One fixed colour per leg, shared by every figure (tab10 without its pink, which is
    kept for the springs; a continuous colormap beyond nine legs)."""
    palette = [matplotlib.colormaps.get_cmap("tab10")(i) for i in (0, 1, 2, 3, 4, 5, 7, 8, 9)]
    if legs <= len(palette):
        return palette[:legs]
    cmap = matplotlib.colormaps.get_cmap("turbo")
    return [cmap(0.05 + 0.9 * i / (legs - 1)) for i in range(legs)]


def spring_points(p0, p1, coils: int = 10, width: float = 0.08) -> np.ndarray:
    """Zig-zag polyline (K, 2) from p0 to p1 (Mathematica ``spring``/``unitSpringPoints``);
    ``width`` is the absolute peak-to-peak width of the zig-zag."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    dl = 1.0 / (2 * coils + 1)
    u = np.concatenate([[0.0, 1.5 * dl], dl * np.arange(2, 2 * coils), [1.0 - 1.5 * dl, 1.0]])
    v = np.concatenate([[0.0, 0.0], width / 2 * (-1.0) ** (np.arange(2, 2 * coils) + 1), [0.0, 0.0]])
    axis = p1 - p0
    length = np.hypot(*axis)
    if length == 0.0:
        return np.array([p0, p1])
    tangent = axis / length
    normal = np.array([-tangent[1], tangent[0]])
    return p0 + np.outer(u * length, tangent) + np.outer(v, normal)


def body_outline(scene, body_q) -> np.ndarray:
    """(8, 2) (X, Y) vertices of the U-shaped body (Fig. 3.3, Mathematica ``body``) for
    body unknowns (X_body, Y_body, theta): a bar behind the leg bases and two side arms
    reaching down to the clearance, rotated by theta about the centre of mass."""
    cfg = scene.config
    xc = -scene.body.centre_of_mass[0]
    lb, th, clc = cfg.springs.beta_length, cfg.body.thickness, cfg.body.clearance
    half = (scene.legs + 1) / 2 * cfg.springs.alpha_length
    top, inner, bottom = xc - lb - th, xc - lb, xc + clc
    local = np.array(
        [
            (top, -half - th), (top, half + th), (bottom, half + th), (bottom, half),
            (inner, half), (inner, -half), (bottom, -half), (bottom, -half - th),
        ]
    )
    return body_to_world(body_q, local)


def spring_segments(scene, q_legs, body_q) -> list[tuple[np.ndarray, np.ndarray]]:
    """End points of the S_alpha springs (B_1-leg 1, leg i-leg i+1, leg N-B_{N+2}) and of
    the S_beta springs (leg i - B_{i+1})."""
    bases = np.stack([q_legs[:, 0], q_legs[:, 2]], axis=-1)
    b = attachment_points(scene, body_q)
    legs = len(bases)
    pairs = [(b[0], bases[0])]
    pairs += [(bases[i], bases[i + 1]) for i in range(legs - 1)]
    pairs += [(bases[-1], b[legs + 1])]
    pairs += [(bases[i], b[i + 1]) for i in range(legs)]
    return pairs


# ----------------------------------------------------------------------------- frames
class _Data:
    """Everything a figure needs, computed once."""

    def __init__(self, result):
        self.scene = result.scene
        d = result.diagnostics()
        self.t = d["t"]
        self.q_legs = d["q_legs"]
        self.tip = d["tip"]
        self.psi0 = d["psi0"]
        self.V = d["V"]
        self.body = d.get("body")
        cfg = self.scene.config
        self.legs = self.q_legs.shape[1]
        self.colours = leg_colours(self.legs)
        self.terrain = cfg.terrain.x if cfg.terrain.enabled else None
        self.clamped = cfg.leg.base == "clamped" or self.scene.body is None
        # pose used for drawing: the free body's trajectory, else the fixed initial pose
        if self.body is not None:
            self.pose = self.body
        elif self.scene.body is not None:
            com = self.scene.body.centre_of_mass
            self.pose = np.tile([com[0], com[1], 0.0], (len(self.t), 1))
        else:
            self.pose = None
        s = np.linspace(0.0, self.scene.mesh.length, LEG_SAMPLES)
        self.shapes = self.scene.mesh.evaluate(self.q_legs, s)  # (T, N, S, 2)
        self.name = cfg.scene.name

    def robot_points(self, k: int) -> np.ndarray:
        """All (X, Y) points drawn at output index k (for view limits)."""
        pts = [self.shapes[k].reshape(-1, 2)]
        if self.pose is not None:
            pts.append(body_outline(self.scene, self.pose[k]))
        return np.concatenate(pts)

    def robot_length(self) -> float:
        if self.scene.body is not None:
            return float(self.scene.body.length)
        return 2.0 * float(self.scene.mesh.length)


def draw_frame(ax, data: _Data, k: int, artists: dict | None = None, *, leg_width: float = 2.0) -> dict:
    """Draw the robot at output index k: terrain, body, springs, legs and the envelope of
    the tips (Y horizontal, X vertical; the caller inverts the axis). Returns the artists;
    passing them back in moves them to index k instead of drawing anew (animation)."""
    pose = data.pose[k] if data.pose is not None else None
    springs = [spring_points(p0, p1) for p0, p1 in spring_segments(data.scene, data.q_legs[k], pose)] if pose is not None else []
    if artists is None:
        artists = {"legs": [], "bases": [], "springs": [], "body": None, "envelope": None}
        if data.terrain is not None:
            ax.axhline(data.terrain, color=TERRAIN_COLOUR, lw=1.2, zorder=1)
            ax.axhspan(data.terrain, data.terrain + 1e3, color="0.92", zorder=0)
        if pose is not None:
            artists["body"] = ax.add_patch(Polygon(np.zeros((8, 2)), closed=True, fc=BODY_COLOUR, ec="0.3", lw=0.8, zorder=2))
        artists["springs"] = [ax.plot([], [], color=SPRING_COLOUR, lw=0.8, zorder=3)[0] for _ in springs]
        for i in range(data.legs):
            colour = data.colours[i]
            artists["legs"].append(ax.plot([], [], color=colour, lw=leg_width, zorder=4, solid_capstyle="round")[0])
            artists["bases"].append(ax.plot([], [], "o", color=colour, ms=3, zorder=5)[0])
        if data.legs > 1:
            artists["envelope"] = ax.plot([], [], ls="--", color=ENVELOPE_COLOUR, lw=1.0, zorder=6)[0]
    if artists["body"] is not None:
        artists["body"].set_xy(body_outline(data.scene, pose)[:, ::-1])
    for line, z in zip(artists["springs"], springs):
        line.set_data(z[:, 1], z[:, 0])
    for i in range(data.legs):
        shape = data.shapes[k, i]
        artists["legs"][i].set_data(shape[:, 1], shape[:, 0])
        artists["bases"][i].set_data(shape[:1, 1], shape[:1, 0])
    if artists["envelope"] is not None:
        artists["envelope"].set_data(data.tip[k, :, 1], data.tip[k, :, 0])
    return artists


def _legend_handles(data: _Data) -> list:
    handles = [Line2D([], [], color=c, lw=2, label=f"Leg {i + 1}") for i, c in enumerate(data.colours)]
    if data.legs > 1:
        handles.append(Line2D([], [], color=ENVELOPE_COLOUR, ls="--", label="Envelope of tips"))
    if data.pose is not None:
        handles.append(Line2D([], [], color=SPRING_COLOUR, lw=1, label="Springs"))
        handles.append(Patch(fc=BODY_COLOUR, ec="0.3", label="Body"))
    if data.terrain is not None:
        handles.append(Line2D([], [], color=TERRAIN_COLOUR, label=f"Terrain X = {data.terrain:g} m"))
    return handles


def _x_limits(data: _Data, indices) -> tuple[float, float]:
    """Vertical (X) range covering the robot at ``indices`` and the terrain; (top, bottom)."""
    pts = np.concatenate([data.robot_points(k) for k in indices])
    lo, hi = float(pts[:, 0].min()), float(pts[:, 0].max())
    if data.terrain is not None:
        hi = max(hi, data.terrain)
    pad = 0.08 * (hi - lo) + 0.2
    return lo - pad, hi + pad


def _y_window(data: _Data, k: int, width: float) -> tuple[float, float]:
    """Horizontal (Y) window of ``width`` centred on the body (or the leg points)."""
    centre = float(data.pose[k, 1]) if data.pose is not None else float(data.robot_points(k)[:, 1].mean())
    return centre - width / 2, centre + width / 2


def _style_config_axes(ax, xlim_top_bottom, ylim) -> None:
    ax.set_xlim(*ylim)
    top, bottom = xlim_top_bottom
    ax.set_ylim(bottom, top)  # inverted: X grows downwards, terrain at the bottom
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("Y (m)")
    ax.set_ylabel("X (m)")


def _snapshot_indices(t: np.ndarray) -> np.ndarray:
    t_final = float(t[-1] - t[0])
    targets = np.arange(t[0], t[-1] + 1e-9, 5.0) if t_final >= 50.0 else np.linspace(t[0], t[-1], 10)
    idx = np.unique([int(np.argmin(np.abs(t - tt))) for tt in targets])
    return idx


# ----------------------------------------------------------------------------- figures
def _fig_snapshots(data: _Data, path: Path) -> Path:
    idx = _snapshot_indices(data.t)
    if data.clamped:
        return _fig_leg_shapes(data, idx, path)
    xlims = _x_limits(data, idx)
    all_y = np.concatenate([data.robot_points(k)[:, 1] for k in idx])
    span = float(all_y.max() - all_y.min())
    follow = span > 3.0 * data.robot_length()  # long walks: each panel follows the body
    width = data.robot_length() + 4.0
    fixed = (float(all_y.min()) - 1.0, float(all_y.max()) + 1.0)
    view_width = width if follow else fixed[1] - fixed[0]
    ncols = 1 if len(idx) <= 6 else 2
    nrows = int(np.ceil(len(idx) / ncols))
    panel_w = 7.0 if ncols == 2 else 10.0
    panel_h = max(1.4, panel_w * (xlims[1] - xlims[0]) / view_width) + 0.6
    fig, axes = subplots(nrows, ncols, figsize=(panel_w * ncols, panel_h * nrows + 0.8), squeeze=False)
    for ax in axes.flat[len(idx):]:
        ax.set_visible(False)
    for ax, k in zip(axes.flat, idx):
        draw_frame(ax, data, k)
        _style_config_axes(ax, xlims, _y_window(data, k, width) if follow else fixed)
        label = f"t = {data.t[k]:.1f} s"
        if data.body is not None:
            label += f",  Y_body = {data.body[k, 1]:.2f} m"
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"{data.name}: robot configuration and envelope of the leg tips")
    fig.legend(handles=_legend_handles(data), loc="lower center", ncol=min(8, data.legs + 4), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05 if nrows > 2 else 0.1, 1, 1))
    return _save(fig, path)


def _fig_leg_shapes(data: _Data, idx, path: Path) -> Path:
    """Clamped legs without a body: leg shapes at several instants, once at true scale
    (equal aspect) and once with the X axis stretched so small deflections show."""
    pts = data.shapes[idx].reshape(-1, 2)
    if data.terrain is not None:
        pts = np.vstack([pts, [[data.terrain, pts[0, 1]]]])
    span = np.ptp(pts, axis=0)
    pad = 0.05 * float(span.max()) + 0.02
    ylim = (float(pts[:, 1].min()) - pad, float(pts[:, 1].max()) + pad)
    top, bottom = float(pts[:, 0].min()) - pad, float(pts[:, 0].max()) + pad
    true_h = 7.0 * (bottom - top) / (ylim[1] - ylim[0])
    fig, (ax1, ax2) = subplots(
        2, 1, figsize=(8.0, max(1.5, true_h) + 4.0), gridspec_kw={"height_ratios": [max(1.5, true_h), 3.2]}
    )
    cmap = matplotlib.colormaps.get_cmap("viridis")
    base = data.shapes[0, :, 0]
    for ax in (ax1, ax2):
        for j, k in enumerate(idx):
            colour = cmap(j / max(len(idx) - 1, 1))
            for i in range(data.legs):
                shape = data.shapes[k, i]
                ax.plot(shape[:, 1], shape[:, 0], color=colour, lw=1.8, label=f"t = {data.t[k]:.2f} s" if i == 0 else None)
        if data.terrain is not None:
            ax.axhline(data.terrain, color=TERRAIN_COLOUR, lw=1.2, label=f"Terrain X = {data.terrain:g} m")
        ax.plot(base[:, 1], base[:, 0], "ks", ms=6, label="Clamped base")
        ax.grid(alpha=0.3)
    _style_config_axes(ax1, (top, bottom), ylim)
    ax1.set_title(f"{data.name}: leg shape at {len(idx)} instants (true scale)")
    ax2.set_xlim(*ylim)
    ax2.set_ylim(bottom, top)
    ax2.set_xlabel("Y (m)")
    ax2.set_ylabel("X (m)")
    ax2.set_title("same, X axis stretched (X points down, along gravity)")
    ax2.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.tight_layout()
    return _save(fig, path)


def _fig_body(data: _Data, path: Path) -> Path:
    fig, (ax1, ax2) = subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(data.t, data.body[:, 0], color="C0")
    ax1.set_ylabel("X_body (m)")
    ax1.set_title("Centre of mass of the robot's body")
    ax2.plot(data.t, data.body[:, 1], color="C1")
    ax2.set_ylabel("Y_body (m)")
    ax2.set_xlabel("Time (s)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def _leg_plot(ax, t, values, data: _Data, legend: bool = True) -> None:
    for i in range(data.legs):
        ax.plot(t, values[:, i], color=data.colours[i], lw=1.2, label=f"Leg {i + 1}")
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))


def _fig_basal(data: _Data, path: Path) -> Path:
    lags = data.legs > 1
    fig, axes = subplots(2 if lags else 1, 1, figsize=(9, 7 if lags else 4), sharex=True, squeeze=False)
    ax = axes[0, 0]
    _leg_plot(ax, data.t, np.degrees(data.psi0), data)
    ax.set_ylabel("Basal angle ψ_i(0, t) (deg)")
    ax.set_title("Basal angles of the legs (unwrapped)")
    if lags:
        ax = axes[1, 0]
        lag = neighbour_phase_lags(data.psi0)
        for i in range(data.legs - 1):
            colour = data.colours[i]
            ax.plot(data.t, lag[:, i], color=colour, lw=1.2, label=f"Leg {i + 1} − Leg {i + 2}")
        ax.axhline(90.0, color="k", ls="--", lw=1.2, label="thesis claim (90°)")
        lo = max(-185.0, min(float(lag.min()), 90.0) - 15.0)
        hi = min(185.0, max(float(lag.max()), 90.0) + 15.0)
        ax.set_ylim(lo, hi)
        ax.set_ylabel("Phase lag ψ_i − ψ_{i+1} (deg)")
        ax.set_title("Neighbour phase lags (wrapped to [−180, 180))")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[-1, 0].set_xlabel("Time (s)")
    fig.tight_layout()
    return _save(fig, path)


def _fig_tips(data: _Data, path: Path) -> Path:
    fig, (ax1, ax2) = subplots(2, 1, figsize=(9, 7), sharex=True)
    _leg_plot(ax1, data.t, data.tip[:, :, 0], data)
    if data.terrain is not None:
        ax1.axhline(data.terrain, color=TERRAIN_COLOUR, ls=":", lw=1.2, label="Terrain")
        ax1.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax1.set_ylabel("Tip X_i(ℓ, t) (m)")
    ax1.set_title("Tip displacements of the legs")
    _leg_plot(ax2, data.t, data.tip[:, :, 1], data, legend=False)
    ax2.set_ylabel("Tip Y_i(ℓ, t) (m)")
    ax2.set_xlabel("Time (s)")
    fig.tight_layout()
    return _save(fig, path)


def _fig_inextensibility(data: _Data, path: Path) -> Path:
    """Signed V_i(t) on a linear axis and |V_i(t)| on a log axis against the thesis' 1e-7."""
    fig, (ax1, ax2) = subplots(2, 1, figsize=(9, 7), sharex=True)
    vmax = float(np.max(np.abs(data.V)))
    _leg_plot(ax1, data.t, data.V, data)
    ax1.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    ax1.set_ylabel("V_i = ∫(X'² + Y'² − 1) ds (m)")
    ax1.set_title(f"Inextensibility error of the legs (max |V| = {vmax:.2e} m)")
    magnitude = np.where(np.abs(data.V) > 0.0, np.abs(data.V), np.nan)
    _leg_plot(ax2, data.t, magnitude, data, legend=False)
    if np.isfinite(magnitude).any():
        ax2.set_yscale("log")
        ax2.set_ylim(max(float(np.nanmin(magnitude)), vmax * 1e-6), 3.0 * max(vmax, 1e-7))
    ax2.axhline(1e-7, color="k", ls=":", lw=1.2, label="thesis: |V| < 1e-7")
    ax2.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax2.set_ylabel("|V_i| (m)")
    ax2.set_xlabel("Time (s)")
    fig.tight_layout()
    return _save(fig, path)


def _animation(data: _Data, path: Path) -> Path:
    frames = np.unique(np.linspace(0, len(data.t) - 1, min(GIF_MAX_FRAMES, len(data.t))).round().astype(int))
    xlims = _x_limits(data, frames)
    if data.pose is not None:
        width = data.robot_length() + 4.0
        ywin = None
    else:
        pts = np.concatenate([data.robot_points(k) for k in frames])
        pad = 0.1 * float(np.ptp(pts, axis=0).max()) + 0.1
        ywin = (float(pts[:, 1].min()) - pad, float(pts[:, 1].max()) + pad)
        width = ywin[1] - ywin[0]
        # cantilevers: make the view roughly square so small sags stay visible
        centre = 0.5 * (xlims[0] + xlims[1])
        half = max(0.5 * (xlims[1] - xlims[0]), 0.15 * width)
        xlims = (centre - half, centre + half)
    height_in = float(np.clip(8.0 * (xlims[1] - xlims[0]) / width + 1.0, 2.5, 5.0))
    fig, ax = subplots(figsize=(8.0, height_in), dpi=GIF_DPI)
    artists = draw_frame(ax, data, frames[0], leg_width=1.6)
    title = ax.set_title("", fontsize=9)

    def update(k):
        draw_frame(ax, data, k, artists)
        _style_config_axes(ax, xlims, ywin if ywin is not None else _y_window(data, k, width))
        title.set_text(f"{data.name}   t = {data.t[k]:.2f} s")
        return []

    update(frames[0])
    fig.tight_layout()
    images = []
    for k in frames:
        update(k)
        fig.canvas.draw()
        images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    return save_gif(images, path, 1.0 / GIF_FPS)


# ----------------------------------------------------------------------------- GIFs
def save_gif(frames: Sequence[np.ndarray], path, frame_seconds: float | Sequence[float],
             max_bytes: int = GIF_MAX_BYTES) -> Path:
    """Write RGB uint8 frames (H, W, 3) as a looping GIF of at most ``max_bytes`` bytes,
    so that GIFs kept in the repository stay small. ``frame_seconds``: display time of
    every frame, or one per frame.

    One adaptive palette is shared by all frames (colours do not flicker between frames)
    and pixels that do not change are left transparent. While the file is too large it is
    re-encoded with fewer colours (``GIF_COLOURS``), then with every 2nd frame (each kept
    frame shown for the time of the frames it replaces, so playback stays real time; down
    to ``GIF_MIN_FRAMES`` frames), then at a smaller scale (``GIF_SCALES``). Raises
    ValueError, and writes nothing, if even the last of these does not fit."""
    from PIL import Image

    path = Path(path)
    seconds = np.broadcast_to(np.asarray(frame_seconds, dtype=float), (len(frames),))
    strides = [1]
    while -(-len(frames) // (2 * strides[-1])) >= GIF_MIN_FRAMES:
        strides.append(2 * strides[-1])
    size = None
    for scale in GIF_SCALES:
        images = [Image.fromarray(np.asarray(frame, dtype=np.uint8)) for frame in frames]
        if scale != 1.0:
            width, height = images[0].size
            new_size = (max(1, round(scale * width)), max(1, round(scale * height)))
            images = [image.resize(new_size, Image.Resampling.LANCZOS) for image in images]
        for stride in strides:
            kept = images[::stride]
            durations = [round(1000.0 * float(np.sum(seconds[i:i + stride]))) for i in range(0, len(images), stride)]
            for colours in GIF_COLOURS:
                data = _encode_gif(kept, durations, colours)
                size = len(data)
                if size <= max_bytes:
                    path.write_bytes(data)
                    return path
    raise ValueError(f"{path}: cannot write the GIF within {max_bytes} bytes; the last encoding tried "
                     f"({GIF_COLOURS[-1]} colours, {len(images[::strides[-1]])} frames, scale {GIF_SCALES[-1]}) "
                     f"is {size} bytes")


def _encode_gif(images: list, durations_ms: list[int], colours: int) -> bytes:
    """GIF bytes of RGB PIL images quantized to one palette of ``colours`` colours, taken
    from a strip of up to 8 frames spread over the animation: its ``colours // 4`` most
    frequent colours exactly (flat areas such as background, body and ground, which an
    octree alone merges with white at few colours) and an octree quantization of the strip
    for the rest (legs, lines, text)."""
    from PIL import Image

    sample = images[:: max(1, len(images) // 8)][:8]
    width, height = images[0].size
    strip = Image.new("RGB", (width, height * len(sample)))
    for i, image in enumerate(sample):
        strip.paste(image, (0, i * height))
    rgb = np.asarray(strip, dtype=np.uint32).reshape(-1, 3)
    values, counts = np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2], return_counts=True)
    top = values[np.argsort(-counts, kind="stable")[: colours // 4]]
    frequent = np.stack([top >> 16, top >> 8 & 255, top & 255], axis=-1).ravel().tolist()
    rest = colours - len(top)
    octree = strip.quantize(rest, method=Image.Quantize.FASTOCTREE).getpalette()[: 3 * rest]
    palette = Image.new("P", (1, 1))
    palette.putpalette(frequent + octree)
    frames = [image.quantize(palette=palette, dither=Image.Dither.NONE) for image in images]
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], duration=durations_ms, loop=0,
                   optimize=True)
    return buffer.getvalue()


def shrink_gifs(paths, max_bytes: int = GIF_MAX_BYTES) -> None:
    """Re-encode GIF files in place with :func:`save_gif`, from their own frames and
    frame durations."""
    from PIL import Image, ImageSequence

    for path in map(Path, paths):
        with Image.open(path) as gif:
            frames, seconds = [], []
            for frame in ImageSequence.Iterator(gif):
                frames.append(np.asarray(frame.convert("RGB")))
                seconds.append(frame.info["duration"] / 1000.0)
        before = path.stat().st_size
        save_gif(frames, path, seconds, max_bytes)
        print(f"{path}: {before} -> {path.stat().st_size} bytes")


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    return path


def make_figures(result, out_dir) -> list[Path]:
    """Write the Chapter 4 figures and an animation of ``result`` into ``out_dir``; return
    the paths written. ``body_com.png`` needs a free body; clamped single legs get the
    leg shapes at several instants in ``snapshots.png`` and no basal-angle figure."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = _Data(result)
    paths = [_fig_snapshots(data, out / "snapshots.png")]
    if data.body is not None:
        paths.append(_fig_body(data, out / "body_com.png"))
    if not data.clamped:
        paths.append(_fig_basal(data, out / "basal_angles.png"))
    paths.append(_fig_tips(data, out / "tips.png"))
    paths.append(_fig_inextensibility(data, out / "inextensibility.png"))
    paths.append(_animation(data, out / "animation.gif"))
    return paths


def render_frame(scene, y, figure=None, show: bool = False):
    """One frame of the robot at state ``y`` as an (H, W, 3) uint8 array (for the env's
    ``render``). Reuses ``figure`` (returned) between calls. ``show`` draws it in a pyplot
    window (the user's interactive backend), for ``render_mode="human"``."""
    from .solver import SolverStats
    from .simulate import SimulationResult

    result = SimulationResult(scene, np.array([0.0]), np.asarray(y)[None, :], SolverStats(), 0.0, "radau", 0.0, 0.0)
    data = _Data(result)
    if show:
        import matplotlib.pyplot as plt
    if figure is None:
        figure, ax = (plt.subplots if show else subplots)(figsize=(8.0, 3.0), dpi=80)
        figure.render_state = {"ax": ax, "artists": draw_frame(ax, data, 0, leg_width=1.6)}
    state = figure.render_state
    draw_frame(state["ax"], data, 0, state["artists"])
    width = data.robot_length() + 4.0
    _style_config_axes(state["ax"], _x_limits(data, [0]), _y_window(data, 0, width))
    figure.canvas.draw()
    frame = np.asarray(figure.canvas.buffer_rgba())[..., :3].copy()
    if show:
        plt.pause(0.001)
    return frame, figure


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(prog="python -m cilia_gym.plotting")
    parser.add_argument("command", choices=["shrink-gifs"], help="re-encode GIFs in place within GIF_MAX_BYTES")
    parser.add_argument("paths", nargs="+")
    shrink_gifs(parser.parse_args().paths)
