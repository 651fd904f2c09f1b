"""Figures and animation frames for notebook 04 (paper 002, planar compliant arm).

Functions return figures or images; the notebook saves them with ``run.savefig``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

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


# ---------------------------------------------------------------- animation
def save_gif(frames: Sequence[np.ndarray], path: Path | str, *, fps: float = 25) -> Path:
    """Write RGB frames (``uint8``, H x W x 3, all of one size) as a looping animated GIF of
    ``fps`` frames per second; returns the path. The package's one GIF writer: every notebook's
    animations go through it."""
    if not frames:
        raise ValueError("frames must hold at least one image")
    if fps <= 0:
        raise ValueError(f"fps = {fps!r} must be a positive number")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
    return path


# ---------------------------------------------------------------- setup, contact and comparisons
def setup_picture(settings, grid=None):
    """The planar task at a glance: the arm (links, joints, peg) at the estimated start, the
    hole, the range of random starts and the box of the tile grid (Section IV-B, Fig. 4)."""
    from peginhole.control.insertion_pg import paper_grid

    grid = grid or paper_grid()
    hx, hy = planar.HOLE_MOUTH
    theta = planar.inverse_kinematics(np.asarray(settings.start))
    a = np.cumsum(theta)
    pts = [np.zeros(2)]
    for i in range(3):
        pts.append(pts[-1] + planar.LINK_LENGTH[i] * np.array([math.cos(a[i]), math.sin(a[i])]))
    pts = np.array(pts) * MM
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    w, d = settings.hole_width / 2 * MM, planar.HOLE_DEPTH * MM
    X, Y = hx * MM, hy * MM
    ax.fill([X - 200, X - w, X - w, X + w, X + w, X + 200, X + 200, X - 200],
            [Y, Y, Y - d, Y - d, Y, Y, Y - 60, Y - 60], color="0.75", zorder=1)
    ax.plot(pts[:, 0], pts[:, 1], "-", color="0.2", lw=3, zorder=3)
    ax.plot(pts[1:, 0], pts[1:, 1], "o", color="C3", ms=7, zorder=4, label="point masses (Table I)")
    ax.plot(0, 0, "s", color="k", ms=8, zorder=4, label="shoulder (joint 1)")
    u = np.array([math.cos(a[2]), math.sin(a[2])])
    n = np.array([-u[1], u[0]])
    tip, h = pts[3], settings.peg_width / 2 * MM
    corners = np.array([tip - h * n, tip - h * n + planar.PEG_LENGTH * MM * u,
                        tip + h * n + planar.PEG_LENGTH * MM * u, tip + h * n])
    ax.fill(corners[:, 0], corners[:, 1], color="C0", zorder=5, label=f"peg {settings.peg_width * MM:.0f} mm")
    dev = np.asarray(settings.start_deviation) * MM
    sx, sy = X + settings.start[0] * MM, Y + settings.start[1] * MM
    ax.add_patch(plt.Rectangle((sx - dev[0], sy - dev[1]), 2 * dev[0], 2 * dev[1], fill=False,
                               ec="C2", lw=1.5, ls="--", zorder=6, label="random starts of the peg bottom"))
    lo, hi = grid.lows * MM, grid.highs * MM
    ax.add_patch(plt.Rectangle((X + lo[0], Y + lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False,
                               ec="C1", lw=1, zorder=2, label="tile grid (11 x 11 x 11 over x, y, θ)"))
    ax.annotate(f"hole {settings.hole_width * MM:.0f} mm wide, {d:.0f} mm deep", (X, Y - d - 8),
                ha="center", va="top", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlim(-60, X + 150)
    ax.set_ylim(Y - 70, max(pts[:, 1].max(), 0.0) + 30)
    ax.set_xlabel("x [mm] (base frame)")
    ax.set_ylabel("y [mm]")
    ax.legend(frameon=False, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("planar 3-DOF series-elastic arm, square peg and hole (no gravity)", fontsize=10)
    return fig


def edge_push_figure(runs: Mapping[str, Mapping[str, np.ndarray]]):
    """Contact force, the sensed spring-torque measure and the peg-bottom height over time
    for pushes against the hole edge (``runs[label]`` from
    :func:`peginhole.experiments.passive_compliance.edge_push`)."""
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), constrained_layout=True)
    for i, (label, r) in enumerate(runs.items()):
        c, ls = f"C{i // 2}", "-" if i % 2 == 0 else "--"
        axes[0].plot(r["t"], r["force"], color=c, ls=ls, lw=1, label=label)
        axes[1].plot(r["t"], r["spring"], color=c, ls=ls, lw=1, label=label)
        axes[2].plot(r["t"], r["y"] * MM, color=c, ls=ls, lw=1, label=label)
    axes[0].set_ylabel("normal contact force [N]")
    axes[0].set_yscale("symlog", linthresh=1.0)
    axes[1].set_ylabel("Σ|k_i φ_i| [Nm] (what the cost sees)")
    axes[2].set_ylabel("peg-bottom height [mm]")
    for ax in axes:
        ax.set_xlabel("t [s]")
    axes[2].legend(frameon=False, fontsize=7)
    return fig


def grouped_success(labels: Sequence[str], groups: Mapping[str, Sequence[np.ndarray]],
                    paper: Sequence[float | None] | None = None, *, title: str = "",
                    ylabel: str = "success ratio"):
    """Bars per cell: each group (contact model, option or variant) as mean ± 95% CI over
    seeds with the seeds as dots, and the paper's value as a grey bar where given."""
    from peginhole.plotting import mean_ci

    n = len(groups) + (paper is not None)
    width = 0.8 / n
    x = np.arange(len(labels))
    fig, ax = plt.subplots(figsize=(max(5.0, 0.55 * len(labels) * n + 2), 3.3))
    for j, (name, values) in enumerate(groups.items()):
        pos = x - 0.4 + width * (j + 0.5)
        means, halves = [], []
        for v in values:
            m, h = mean_ci(np.asarray(v, dtype=float)[:, None])
            means.append(m[0])
            halves.append(h[0])
        ax.bar(pos, means, width, yerr=halves, capsize=2, label=name, color=f"C{j}")
        for p, v in zip(pos, values):
            ax.plot(np.full(len(v), p), v, "k.", ms=2.5, alpha=0.6)
    if paper is not None:
        pv = np.array([np.nan if p is None else p for p in paper], dtype=float)
        ax.bar(x - 0.4 + width * (n - 0.5), pv, width, color="0.7", label="paper")
    long = max(len(lab) for lab in labels) > 12
    ax.set_xticks(x, labels, fontsize=8, rotation=20 if long else 0, ha="right" if long else "center")
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1.1)
    ax.set_title(title)
    ax.legend(frameon=False, fontsize=7, ncol=min(n, 4))
    return fig


# ---------------------------------------------------------------- the learner
def distance_curves(trials: np.ndarray, curves: Mapping[str, np.ndarray], *, title: str = ""):
    """Distance of the learned weights from the clipped hand policy per component (RMS over the
    nodes, weighted by the hand policy's visits) against the trial, mean and 95% CI over seeds.
    ``curves[label]`` is ``(seeds, snapshots, 3)``."""
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), constrained_layout=True)
    for label, c in curves.items():
        for k, ax in enumerate(axes):
            curve_with_ci(ax, np.asarray(c)[:, :, k], x=trials, label=label)
    for ax, name in zip(axes, ("w_x [N]", "w_y [N]", "w_theta [Nm]")):
        ax.set_xlabel("trial")
        ax.set_title(f"distance to the hand policy, {name}", fontsize=9)
        ax.set_ylim(bottom=0)
    axes[0].legend(frameon=False, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def tuning_figure(tuning: Mapping[str, Mapping], noises: Sequence[float], steps: Sequence[float]):
    """The tuning rule's scores: stage A as a noise x step map, stages B and C as bars, each
    candidate's mean success over the tuning seeds (the chosen one outlined)."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4), constrained_layout=True,
                             gridspec_kw={"width_ratios": [1, 1.4, 1]})
    a = tuning["A"]
    grid = np.array([[a["scores"][k] for k in a["scores"] if a["learners"][k].sigma[0] == s] for s in noises])
    im = axes[0].imshow(grid, vmin=0, vmax=1, cmap="viridis", aspect="auto")
    axes[0].set_xticks(range(len(steps)), [f"{h:g}" for h in steps])
    axes[0].set_yticks(range(len(noises)), [f"{s:g}" for s in noises])
    for (i, j), v in np.ndenumerate(grid):
        axes[0].text(j, i, f"{v:.2f}", ha="center", va="center", color="w" if v < 0.5 else "k", fontsize=8)
    axes[0].set_xlabel("step h")
    axes[0].set_ylabel("noise s [N]")
    axes[0].set_title("A: one perturbed rollout", fontsize=9)
    fig.colorbar(im, ax=axes[0], shrink=0.8)
    for ax, name in zip(axes[1:], ("B", "C")):
        st = tuning[name]
        keys = list(st["scores"])
        vals = [st["scores"][k] for k in keys]
        colors = ["C3" if k == st["choice"] else "C0" for k in keys]
        ax.barh(range(len(keys)), vals, color=colors)
        ax.set_yticks(range(len(keys)), [k.split(", ", 2)[-1] + f" (h {k.split(', ')[1][2:]})" for k in keys],
                      fontsize=7)
        ax.invert_yaxis()
        ax.set_xlim(0, 1)
        ax.axvline(0.9, color="0.5", ls=":", lw=1)
        ax.set_xlabel("success after the trials (tuning seeds)")
        ax.set_title(f"{name}: {'variance reduction' if name == 'B' else 'decaying step'}", fontsize=9)
    return fig


def ease_figure(stiffness: Sequence[float], ease: Mapping[float, np.ndarray], hand: np.ndarray,
                learned: Mapping[str, Sequence[np.ndarray]]):
    """How easy the task is at each stiffness: the clipped hand policy, random perturbations of
    it (one line per perturbation scale) and the learned policies (mean ± 95% CI over seeds)."""
    from peginhole.plotting import mean_ci

    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    x = np.arange(len(stiffness))
    ax.plot(x, hand, "k-o", label="hand policy (clipped)")
    for j, (sc, v) in enumerate(ease.items()):
        ax.plot(x, v, "--", marker=".", color=f"C{j + 2}", label=f"hand + noise {sc:g} w_max per node")
    for j, (label, vals) in enumerate(learned.items()):
        m, h = zip(*(mean_ci(np.asarray(v, dtype=float)[:, None]) for v in vals))
        ax.errorbar(x + 0.05 * (j + 1), [mi[0] for mi in m], yerr=[hi[0] for hi in h], fmt="s", ms=4, capsize=2,
                    color=f"C{j}", label=label)
    ax.set_xticks(x, [f"{s:g}x" for s in stiffness])
    ax.set_xlabel("stiffness")
    ax.set_ylabel("success ratio")
    ax.set_ylim(0, 1.05)
    ax.legend(frameon=False, fontsize=7, loc="lower left")
    return fig
