"""Figures of notebook 02 (paper 000, inserting phase and entire process). Figures are
returned, never shown or saved here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from peginhole.plotting import curve_with_ci, mean_ci, plt

CONTROL_DT = 0.008  # [s] control period of the traces (one row of a wrench trace)
AXES = ("x", "y", "z")


def training_curves(steps: np.ndarray, rewards: np.ndarray, *, smooth: int = 5, k_max: int | None = None,
                    paper_convergence: int | None = None, eval_episode: np.ndarray | None = None,
                    eval_steps: np.ndarray | None = None, eval_rewards: np.ndarray | None = None,
                    references: Mapping[str, tuple[float, float]] | None = None,
                    explore_end: float | None = None):
    """Fig. 10: assembly steps and accumulated reward per training episode, mean and 95% CI over
    seeds; optionally the greedy evaluation episodes (seeds x checkpoints, at ``eval_episode``
    training episodes done), horizontal ``references`` (label -> (steps, reward), e.g. the
    constant controller and the best fixed damping) and the episode where exploration ended."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    x = np.arange(1, steps.shape[1] + 1) + (smooth - 1)
    evals = (eval_steps, eval_rewards)
    for k, (ax, data, label) in enumerate(((axes[0], steps, "assembly steps"), (axes[1], rewards, "accumulated reward"))):
        for c in data:
            ax.plot(np.arange(1, c.size + 1), c, color="0.6", lw=0.5, alpha=0.5)
        curve_with_ci(ax, data, x=x, smooth=smooth, label=f"training, mean of {data.shape[0]} seeds ({smooth}-episode average)")
        if eval_episode is not None and evals[k] is not None:
            mean, half = mean_ci(np.asarray(evals[k], float))
            ax.errorbar(eval_episode, mean, yerr=half, fmt="o-", ms=3, lw=1, capsize=2, color="C2",
                        label="greedy evaluation (95% CI)")
        for j, (name, ref) in enumerate((references or {}).items()):
            ax.axhline(ref[k], color=f"C{3 + j}", ls="--", lw=1, label=name)
        ax.set_xlabel("episode")
        ax.set_ylabel(label)
        if paper_convergence and paper_convergence <= 1.2 * steps.shape[1]:
            ax.axvline(paper_convergence, color="k", ls=":", lw=1, label="paper: converged")
        if explore_end is not None:
            ax.axvline(explore_end, color="0.4", ls="-.", lw=0.8, label="exploration ends")
    if k_max:
        axes[0].axhline(k_max, color="r", ls="--", lw=0.8, label="k_max")
    axes[0].legend(frameon=False, fontsize=7)
    fig.suptitle("Fig. 10: fuzzy Q-learning training (thin lines: single seeds)")
    fig.tight_layout()
    return fig


def sensitivity(arms: Mapping[str, Mapping[str, Sequence[float]]], *, panels: Mapping[str, str],
                references: Mapping[str, Mapping[str, float]] | None = None, title: str = ""):
    """One panel per metric (``panels``: key -> axis label): per setting (``arms``: label ->
    metric key -> one value per seed) the seeds as dots and their mean with a 95% CI;
    ``references``: metric key -> {label: value} drawn as horizontal lines."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 3.6), squeeze=False)
    names = list(arms)
    x = np.arange(len(names))
    for ax, (key, ylabel) in zip(axes[0], panels.items()):
        for i, name in enumerate(names):
            v = np.asarray(arms[name][key], float)
            ax.plot(np.full(v.size, i) + np.linspace(-0.08, 0.08, v.size), v, "k.", ms=4, alpha=0.6)
            mean, half = mean_ci(v[:, None])
            ax.errorbar([i], mean, yerr=half, fmt="o", color="C0", capsize=4)
        for j, (label, val) in enumerate(((references or {}).get(key) or {}).items()):
            ax.axhline(val, color=f"C{j + 1}", ls="--", lw=1, label=label)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_xticks(x, names, rotation=25, ha="right", fontsize=8)
        ax.set_ylabel(ylabel)
        if (references or {}).get(key):
            ax.legend(frameon=False, fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def compare_runs(runs: Mapping[str, Mapping[str, np.ndarray]], *, title: str, hold_steps: int):
    """Figs. 11/12: for each controller, depth, forces and moments over time, and the damping
    it applied (one column per controller, as the paper's (a)/(b))."""
    names = list(runs)
    fig, axes = plt.subplots(4, len(names), figsize=(5 * len(names), 9), sharex=True, squeeze=False)
    for j, name in enumerate(names):
        r = runs[name]
        w = r["wrench"]
        t = np.arange(w.shape[0]) * CONTROL_DT
        ts = np.arange(r["depth_mm"].size) * CONTROL_DT * hold_steps
        ax = axes[0, j]
        ax.plot(ts, r["depth_mm"], "k.-", ms=3)
        status = "success" if r["success"] else "failed"
        ax.set_title(f"{name}: {r['steps']} steps, {status}")
        ax.set_ylabel("depth [mm]")
        for i, a in enumerate(AXES):
            axes[1, j].plot(t, w[:, i], lw=0.8, label=f"F{a}")
            axes[2, j].plot(t, w[:, 3 + i], lw=0.8, label=f"M{a}")
        axes[1, j].set_ylabel("force at TCP [N]")
        axes[2, j].set_ylabel("moment at TCP [N m]")
        d = np.asarray(r["damping"])
        if d.size:
            td = np.arange(d.shape[0]) * CONTROL_DT * hold_steps
            base = d[0].copy()
            for i, lab in enumerate(("x", "y", "z", "rx", "ry", "rz")):
                axes[3, j].step(td, d[:, i] / base[i] if j == 0 else d[:, i] / runs[names[0]]["damping"][0][i],
                                where="post", lw=0.9, label=lab)
        axes[3, j].set_ylabel(f"damping / {names[0]}'s")
        axes[3, j].set_xlabel("time [s]")
    for row in (1, 2, 3):
        axes[row, -1].legend(frameon=False, fontsize=7, ncol=3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def tilt_sweep(tilts: Sequence[float], metrics: Mapping[str, Mapping[str, np.ndarray]], *,
               force_limit: float, k_max: int, train_tilt: float, new_tilt: float):
    """Success rate, steps and peak force over the initial tilt, per controller (mean and 95%
    CI over seeds; each metric array is seeds x tilts)."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    t = np.asarray(tilts, dtype=float)
    for name, m in metrics.items():
        for ax, key in zip(axes, ("success", "steps", "peak_force")):
            mean, half = mean_ci(np.asarray(m[key], float))
            (line,) = ax.plot(t, mean, "o-", label=name)
            ax.fill_between(t, mean - half, mean + half, color=line.get_color(), alpha=0.2, lw=0)
    axes[0].set_ylabel("success rate")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_ylabel("assembly steps")
    axes[1].axhline(k_max, color="r", ls="--", lw=0.8, label="k_max")
    axes[2].set_ylabel("peak |F| at TCP [N]")
    axes[2].axhline(force_limit, color="r", ls="--", lw=0.8, label="safety bound")
    for ax in axes:
        ax.axvline(train_tilt, color="k", ls=":", lw=0.8)
        ax.axvline(new_tilt, color="k", ls="--", lw=0.8)
        ax.set_xlabel("initial rotation about x [deg]")
    axes[2].legend(frameon=False, fontsize=8)
    fig.suptitle("Tilt sweep (dotted: training tilt; dashed: Fig. 12's new tilt)")
    fig.tight_layout()
    return fig


def damping_sweep(scales: Sequence[float], steps, peak_force, peak_moment, success, *, k_max: int,
                  force_limit: float, action_range: tuple[float, float]):
    """The constant controller with the baseline damping scaled: steps and peak loads."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.3))
    s = np.asarray(scales, float)
    ok = np.asarray(success, bool)
    axes[0].plot(s, steps, "ko-")
    axes[0].plot(s[~ok], np.asarray(steps)[~ok], "rx", ms=10, label="failed")
    axes[0].axhline(k_max, color="r", ls="--", lw=0.8, label="k_max")
    axes[0].set_ylabel("assembly steps")
    axes[1].plot(s, peak_force, "o-", label="peak |F| [N]")
    ax2 = axes[1].twinx()
    ax2.plot(s, peak_moment, "s--", color="C1", label="peak |M| [N m]")
    ax2.set_ylabel("peak |M| at TCP [N m]")
    axes[1].axhline(force_limit, color="r", ls="--", lw=0.8)
    axes[1].set_ylabel("peak |F| at TCP [N]")
    for ax in axes:
        ax.axvspan(*action_range, color="C2", alpha=0.12, label="action set span")
        ax.axvline(1.0, color="k", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("damping / baseline [500, 500, 500, 75, 75, 75]")
    axes[0].legend(frameon=False, fontsize=8)
    fig.suptitle("Constant damping sweep from the training start")
    fig.tight_layout()
    return fig


def phase_means(phases: Sequence[str], means: np.ndarray, *, title: str):
    """Fig. 14: mean |force| and |moment| components per phase (tasks x phases x 6)."""
    fig, axes = plt.subplots(1, len(phases), figsize=(4 * len(phases), 3.2), squeeze=False)
    labels = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    for j, ph in enumerate(phases):
        ax = axes[0, j]
        if len(means) == 0:  # no task reached every phase
            ax.text(0.5, 0.5, "no task with all phases", ha="center", va="center", transform=ax.transAxes)
        else:
            m, h = mean_ci(np.abs(means[:, j, :]))
            ax.bar(range(6), m, yerr=h, capsize=3, color=["C0"] * 3 + ["C1"] * 3)
        ax.set_xticks(range(6), labels)
        ax.set_title(ph)
        ax.set_ylabel("mean |F| [N] / |M| [N m]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def snapshots(frames: Sequence[np.ndarray], *, n: int = 6, title: str = ""):
    """Fig. 13: ``n`` evenly spaced frames of a rendered run in one row."""
    idx = np.linspace(0, len(frames) - 1, n).round().astype(int)
    fig, axes = plt.subplots(1, n, figsize=(2.6 * n, 2.3))
    for ax, i in zip(np.atleast_1d(axes), idx):
        ax.imshow(frames[i])
        ax.set_axis_off()
        ax.set_title(f"frame {i}", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
