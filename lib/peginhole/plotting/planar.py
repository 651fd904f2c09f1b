"""Figures and animation frames for notebook 04 (paper 002, planar compliant arm).

Functions return figures or images; the notebook saves them with ``run.savefig``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from PIL import Image, ImageDraw

from peginhole.plotting import curve_with_ci
from peginhole.sim import planar

MM = 1000.0  # [mm/m]


def learning_curves(curves: Mapping[str, np.ndarray], *, title: str = "", smooth: int = 10):
    """Cost E(w) per trial, mean and 95% CI over seeds, one line per condition (Figs. 5, 8).

    ``curves[label]`` is ``(seeds, trials)``."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for label, c in curves.items():
        curve_with_ci(ax, c, label=label, smooth=smooth)
    ax.set_xlabel("trial")
    ax.set_ylabel(f"E(w) (running mean of {smooth})")
    ax.set_yscale("log")
    ax.set_title(title)
    ax.legend(frameon=False, fontsize=8)
    return fig


def weights_at_theta0(W: np.ndarray, grid, visits: np.ndarray | None = None):
    """The learned w_x, w_y, w_theta on the x-y grid at theta = 0 (Fig. 6); nodes never
    visited in training are hatched out. ``W`` is ``(n_nodes, 3)`` of one seed."""
    nx, ny, nt = grid.n_points
    Wg = W.reshape(nx, ny, nt, 3)[:, :, nt // 2, :]
    xs, ys = grid.axes()[0] * MM, grid.axes()[1] * MM
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.3), constrained_layout=True)
    names = ["w_x [N]", "w_y [N]", "w_theta [Nm]"]
    for k, ax in enumerate(axes):
        v = Wg[:, :, k].T
        lim = max(np.abs(v).max(), 1e-9)
        im = ax.pcolormesh(xs, ys, v, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
        if visits is not None:
            seen = visits.reshape(nx, ny, nt)[:, :, nt // 2].T > 0
            ax.contourf(xs, ys, ~seen, levels=[0.5, 1.5], colors="none", hatches=["//"])
        _hole_outline(ax)
        ax.set_title(names[k])
        ax.set_xlabel("x [mm]")
        ax.set_aspect("equal")
        fig.colorbar(im, ax=ax, shrink=0.8)
    axes[0].set_ylabel("y [mm]")
    return fig


def _hole_outline(ax, hole_width: float = planar.HOLE_WIDTH):
    w, d = hole_width / 2 * MM, planar.HOLE_DEPTH * MM
    ax.plot([-80, -w, -w, w, w, 80], [0, 0, -d, -d, 0, 0], "k-", lw=1)


def approach_patterns(poses: Mapping[str, np.ndarray]):
    """Peg-bottom paths and peg tilt over time of rollouts from the right and from the left
    of the hole (Fig. 7). ``poses[label]`` is ``(rollouts, T, 3)`` in SI units."""
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    colors = {"right": "C3", "left": "C0"}
    for label, p in poses.items():
        c = colors.get(label.split()[-1], None)
        for i, traj in enumerate(p):
            ax0.plot(traj[:, 0] * MM, traj[:, 1] * MM, color=c, lw=1, alpha=0.7,
                     label=label if i == 0 else None)
            t = np.arange(traj.shape[0]) * 0.01
            ax1.plot(t, np.degrees(traj[:, 2]), color=c, lw=1, alpha=0.7,
                     label=label if i == 0 else None)
    _hole_outline(ax0)
    ax0.set_xlabel("x [mm]")
    ax0.set_ylabel("y [mm] (peg bottom)")
    ax0.set_aspect("equal")
    ax0.legend(frameon=False, fontsize=8)
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("peg tilt [deg] (counter-clockwise +)")
    ax1.legend(frameon=False, fontsize=8)
    return fig


def noise_error_ranges(errors: Mapping[float, Mapping[str, float]], paper: Mapping[str, float]):
    """Maximum sensed-minus-true errors per noise level (bars) beside the paper's values at
    sigma_n = 0.01 (Section V-B). ``errors[sigma]`` maps 'position [mm]', 'angle [deg]',
    'force [Nm]' to values."""
    keys = list(paper)
    sigmas = sorted(errors)
    fig, axes = plt.subplots(1, len(keys), figsize=(10, 3), constrained_layout=True)
    for ax, key in zip(axes, keys):
        ax.bar([str(s) for s in sigmas], [errors[s][key] for s in sigmas], color="C0", label="ours")
        ax.axhline(paper[key], color="0.4", ls="--", label="paper (sigma_n = 0.01)")
        ax.set_xlabel("sigma_n [rad]")
        ax.set_title(f"max |error|, {key}")
    axes[0].legend(frameon=False, fontsize=8)
    return fig


def success_table(labels: Sequence[str], ours: Sequence[Sequence[float]],
                  paper: Sequence[float | None], *, title: str = ""):
    """Success ratios (mean ± 95% CI over seeds) beside the paper's table."""
    from peginhole.plotting import bars_beside_paper

    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(labels) + 2), 3.2))
    bars_beside_paper(ax, labels, ours, paper, ylabel="success ratio")
    ax.set_ylim(0, 1.1)
    ax.set_title(title)
    return fig


# ---------------------------------------------------------------- animation frames
def render_arm(theta: np.ndarray, *, peg_width: float = planar.PEG_WIDTH,
               hole_width: float = planar.HOLE_WIDTH, size: tuple[int, int] = (320, 240),
               label: str = "") -> np.ndarray:
    """An RGB frame (``uint8``, H x W x 3) of the arm at joint angles ``theta``, the peg and
    the hole, drawn around the hole (the shoulder is off-frame to the upper left)."""
    W, H = size
    scale = W / 0.36  # [px/m]
    cx, cy = planar.HOLE_MOUTH[0] - 0.08, planar.HOLE_MOUTH[1] + 0.06  # view centre [m]

    def px(p):
        return (W / 2 + (p[0] - cx) * scale, H / 2 - (p[1] - cy) * scale)

    img = Image.new("RGB", (W, H), (255, 255, 255))
    d = ImageDraw.Draw(img)
    hx, hy = planar.HOLE_MOUTH
    w, dep = hole_width / 2, planar.HOLE_DEPTH
    block = (150, 150, 150)
    d.polygon([px((hx - 1, hy)), px((hx - w, hy)), px((hx - w, hy - dep - 1)), px((hx - 1, hy - dep - 1))], fill=block)
    d.polygon([px((hx + w, hy)), px((hx + 1, hy)), px((hx + 1, hy - dep - 1)), px((hx + w, hy - dep - 1))], fill=block)
    d.polygon([px((hx - w, hy - dep)), px((hx + w, hy - dep)), px((hx + w, hy - 1)), px((hx - w, hy - 1))], fill=block)
    a = np.cumsum(theta)
    pts = [np.zeros(2)]
    for i in range(3):
        pts.append(pts[-1] + planar.LINK_LENGTH[i] * np.array([math.cos(a[i]), math.sin(a[i])]))
    for p0, p1 in zip(pts[:-1], pts[1:]):
        d.line([px(p0), px(p1)], fill=(40, 40, 40), width=4)
    for p in pts[1:]:
        x, y = px(p)
        d.ellipse([x - 4, y - 4, x + 4, y + 4], fill=(200, 60, 60))
    u = np.array([math.cos(a[2]), math.sin(a[2])])
    n = np.array([-u[1], u[0]])
    tip, h = pts[3], peg_width / 2
    corners = [tip - h * n, tip - h * n + planar.PEG_LENGTH * u, tip + h * n + planar.PEG_LENGTH * u, tip + h * n]
    d.polygon([px(c) for c in corners], fill=(70, 130, 200), outline=(20, 40, 90))
    if label:
        d.text((6, 6), label, fill=(0, 0, 0))
    return np.asarray(img)


def save_gif(frames: Sequence[np.ndarray], path: Path | str, *, fps: int = 25) -> Path:
    """Write RGB frames as a looping GIF."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path
