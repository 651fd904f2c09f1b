"""Figures, tables and the data files beside them for notebook 02 (paper 000, inserting phase and
entire process). Figures are returned, never shown or saved here; tables are rows of dicts for
:func:`peginhole.tables.markdown_table`; the data files (CSV, NPZ) are written at full float
precision, so that the ledger's entries can be rederived from them."""

from __future__ import annotations

import csv

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from peginhole import stats
from peginhole.plotting import curve_with_ci, mean_ci, plt

CONTROL_DT = 0.008  # [s] control period of the traces (one row of a wrench trace)
AXES = ("x", "y", "z")


def training_curves(steps: np.ndarray, rewards: np.ndarray, *, smooth: int = 5, k_max: int | None = None,
                    paper_convergence: int | None = None, greedy_start: int | None = None,
                    references: Mapping[str, tuple[float, float]] | None = None):
    """Fig. 10: assembly steps and accumulated reward per training episode, mean and 95% CI over
    seeds (thin lines: single seeds); the greedy phase (from episode ``greedy_start``, no
    exploration) shaded, horizontal ``references`` (label -> (steps, reward), e.g. the constant
    controller and the best fixed damping), the step cap and the paper's convergence episode."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    x = np.arange(1, steps.shape[1] + 1) + (smooth - 1)
    for k, (ax, data, label) in enumerate(((axes[0], steps, "assembly steps"), (axes[1], rewards, "accumulated reward"))):
        for c in data:
            ax.plot(np.arange(1, c.size + 1), c, color="0.6", lw=0.5, alpha=0.5)
        curve_with_ci(ax, data, x=x, smooth=smooth, color="C0",
                      label=f"training, mean of {data.shape[0]} seeds ({smooth}-episode average)")
        for j, (name, ref) in enumerate((references or {}).items()):
            ax.axhline(ref[k], color=("C2", "C4", "C5")[j % 3], ls="--", lw=1.2, label=name)
        if greedy_start is not None:
            ax.axvspan(greedy_start, steps.shape[1], color="C1", alpha=0.08, lw=0, label="greedy phase (no exploration)")
        if paper_convergence and paper_convergence <= 1.2 * steps.shape[1]:
            ax.axvline(paper_convergence, color="k", ls=":", lw=1, label="paper: converged")
        ax.set_xlabel("episode")
        ax.set_ylabel(label)
    if k_max:
        axes[0].axhline(k_max, color="r", ls="-", lw=2.0, alpha=0.5, label=f"k_max = {k_max} (cap)")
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
    """Fig. 14: mean |force| and |moment| components per phase (tasks x phases x 6), mean and 95%
    CI over the tasks. The paper's Fig. 14 prints no numbers, so nothing of the paper is drawn."""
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


# ---------------------------------------------------------------- tables (rows for markdown_table)
def _ci(values, pct: bool = False) -> str:
    return stats.t_interval(values).text(".1f" if pct else ".3g", scale=100.0 if pct else 1.0, unit="%" if pct else "")


def action_rows(settings) -> list[dict[str, Any]]:
    """Per direction: the baseline and the action set in paper numbers and SI (``settings``: the
    notebook's ``Settings``)."""
    paper, si, b = settings.action_sets_paper(), settings.action_sets(), settings.constant_si()
    return [{"direction": d, "baseline (paper)": f"{settings.constant_b[i]:g}",
             "action set (paper)": ", ".join(f"{v:.4g}" for v in paper[d]),
             "action set (SI)": ", ".join(f"{v:.4g}" for v in si[d]) + f" (baseline {b[i]:.4g})",
             "unit": "N s/m" if i < 3 else "N m s/rad"} for i, d in enumerate(paper)]


def calibration_rows(settings, rollouts: Sequence[dict[str, np.ndarray]], input_percentiles: Sequence[float],
                     input_names: Mapping[str, Sequence[str]]) -> list[dict[str, Any]]:
    """Per direction and input: the calibrated range beside the whole span of the baseline's states."""
    states = np.concatenate([r["states"] for r in rollouts])
    lo, hi = input_percentiles
    rows = []
    for i, (d, names) in enumerate(input_names.items()):
        for k, name in enumerate(names):
            a, b = settings.input_ranges[i][k]
            rows.append({"direction": d, "input": name, f"range ({lo:g}-{hi:g} %)": f"{a:.3g} .. {b:.3g}",
                         "observed min .. max": f"{states[:, i, k].min():.3g} .. {states[:, i, k].max():.3g}",
                         "unit": ("m/s" if i < 3 else "rad/s") if k == 0 else ("N" if i < 3 else "N m")})
    return rows


def ceiling_rows(ceiling: dict[str, Any], settings) -> list[dict[str, Any]]:
    """Every candidate of the best-fixed-damping search (paper numbers), best reward first."""
    paper = settings.action_sets_paper()
    rows = []
    for c in sorted(ceiling["tried"], key=lambda c: -c["reward"]):
        row = {d: f"{paper[d][j]:.4g}" for d, j in zip(paper, c["index"])}
        chosen = " (chosen)" if tuple(c["index"]) == tuple(ceiling["index"]) else ""
        row.update({"accumulated reward": f"{c['reward']:.3f}{chosen}", "steps": c["steps"],
                    "success": c["success"], "peak abs F [N]": c["peak_force"], "lost to contact": c["contact_cost"]})
        rows.append(row)
    return rows


def contact_ranking_rows(ceiling: dict[str, Any]) -> list[dict[str, Any]]:
    """Over the constant dampings the ceiling search tried, the Kendall rank correlation of the
    accumulated reward with the steps, the peak force and the contact cost, and the contact
    cost's share of the reward's spread."""
    from scipy.stats import kendalltau

    tried = ceiling["tried"]
    rew = np.array([c["reward"] for c in tried])
    rows = []
    for key, label in (("steps", "steps"), ("peak_force", "peak abs F"), ("contact_cost", "reward lost to contact")):
        v = np.array([c[key] for c in tried])
        tau = kendalltau(rew, v).statistic if np.ptp(v) > 0 and np.ptp(rew) > 0 else float("nan")
        rows.append({"reward ranked against": label, "Kendall tau over the candidates": f"{tau:+.2f}"})
    cost = np.array([c["contact_cost"] for c in tried])
    share = float(np.std(cost) / np.std(rew)) if np.std(rew) > 0 else float("nan")
    rows.append({"reward ranked against": "(spread of the contact cost / spread of the reward)",
                 "Kendall tau over the candidates": f"{share:.2f}"})
    return rows


def greedy_rows(results: Sequence[dict[str, Any]], seeds: Sequence[int], window: int, start: int,
                tilt: float) -> list[dict[str, Any]]:
    """Per seed: the first window and the greedy phase (mean, sd over its episodes) of the
    training steps, and the evaluation runs from ``tilt`` of the final greedy policy, the policy
    frozen at the end of exploration, the constant controller and the best fixed damping (mean
    steps, successful runs)."""
    steps = _stack(results, "train_steps")
    g_mean, g_sd = stats.segment_summary(steps, start)
    labels = {"learned": "final policy", "frozen": f"frozen at {start}", "constant": "constant", "ceiling": "best fixed"}
    rows = []
    for i, (seed, r) in enumerate(zip(seeds, results)):
        row = {"seed": seed, f"first {window} episodes": steps[i, :window].mean(),
               f"greedy phase {start}-{steps.shape[1]}: mean": g_mean[i], "sd": g_sd[i]}
        for name, label in labels.items():
            e = r["eval"][name][float(tilt)]
            row[f"{label}, {len(e)} runs"] = f"{np.mean([x['steps'] for x in e]):.1f} ({sum(x['success'] for x in e)} ok)"
        rows.append(row)
    return rows


def sensitivity_rows(arms: Mapping[str, Sequence[dict[str, Any]]], window: int, start: int, stop: int,
                     reference: str) -> list[dict[str, Any]]:
    """The sensitivity table: per arm (name -> one training record per seed; ``reference`` the
    paper's setting), over episodes ``start``-``stop`` (its greedy phase): the steps and the
    reward (mean over the phase, then mean and 95% CI over seeds), the steps reduction from the
    first ``window`` episodes, the steps' difference from the reference arm paired by seed, the
    training success rate and the episodes that broke the safety bound."""
    ref = stats.segment_summary(_stack(arms[reference], "train_steps", stop), start, stop)[0]
    rows = []
    for name, recs in arms.items():
        steps = _stack(recs, "train_steps", stop)
        g_steps = stats.segment_summary(steps, start, stop)[0]
        g_rew = stats.segment_summary(_stack(recs, "train_reward", stop), start, stop)[0]
        first = steps[:, :window].mean(axis=1)
        n = min(len(g_steps), len(ref))
        rows.append({"arm": name, "seeds": len(recs), "greedy-phase steps": _ci(g_steps),
                     "steps reduction": _ci((first - g_steps) / first, pct=True), "greedy-phase reward": _ci(g_rew),
                     "steps minus the paper's": "-" if name == reference else _ci(g_steps[:n] - ref[:n]),
                     "training success": f"{_stack(recs, 'train_success', stop).mean():.2f}",
                     "unsafe episodes": int(_stack(recs, "train_unsafe", stop).sum())})
    return rows


def entire_rows(tasks: Sequence[Mapping[str, Sequence[dict[str, Any]]]], arms: Sequence[str]) -> list[dict[str, Any]]:
    """Per insertion arm: tasks, searches that found the hole, insertions after a found hole, task
    successes with their exact binomial interval, mean insertion steps, unsafe tasks."""
    rows = []
    for arm in arms:
        recs = [t for seed_tasks in tasks for t in seed_tasks[arm]]
        found = [t for t in recs if t["search_success"]]
        ins = [t for t in found if t["insert_success"]]
        ok = stats.binomial_interval(sum(bool(t["success"]) for t in recs), len(recs))
        rows.append({"insertion": arm, "tasks": len(recs), "search found the hole": len(found),
                     "inserted after a found hole": f"{len(ins)}/{len(found)}",
                     "task success, 95% CI": ok.text(),
                     "mean insertion steps": float(np.mean([t["insert_steps"] for t in ins])) if ins else float("nan"),
                     "unsafe tasks": sum(bool(t["unsafe"]) for t in recs)})
    return rows


def _stack(results: Sequence[dict[str, Any]], key: str, stop: int | None = None) -> np.ndarray:
    """A per-episode record stacked over seeds (seeds x episodes), its first ``stop`` episodes."""
    return np.array([r[key][:stop] for r in results], dtype=float)


# ---------------------------------------------------------------- data files beside the figures
def write_training_npz(path, seeds: Sequence[int], results: Sequence[dict[str, Any]], explore_episodes: int,
                       arms: dict[str, list[dict[str, Any]]] | None = None) -> None:
    """The headline's training curves (seeds x episodes) and, per sensitivity arm, its own."""
    keys = ("train_steps", "train_reward", "train_success", "train_unsafe", "train_epsilon")
    data = {k.replace("train_", ""): _stack(results, k) for k in keys}
    for i, (name, recs) in enumerate((arms or {}).items()):
        data[f"arm{i}_name"] = np.array(name)
        for k in keys[:4]:
            data[f"arm{i}_{k.replace('train_', '')}"] = _stack(recs, k)
    np.savez_compressed(path, seeds=np.array(seeds), explore_episodes=np.array(explore_episodes), **data)


def write_evaluation_csv(results: Sequence[dict[str, Any]], seeds: Sequence[int], path) -> None:
    """One row per seed, controller (learned, frozen, constant, ceiling = the best fixed damping),
    tilt and run: steps, success, unsafe, reward, peak |F| [N], peak |M| [N m] (full float
    precision, so that the ledger's entries can be rederived from the file)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "controller", "tilt_deg", "run", "steps", "success", "unsafe", "reward",
                    "peak_force_n", "peak_moment_nm"])
        for seed, r in zip(seeds, results):
            for c, by_tilt in r["eval"].items():
                for t, evs in sorted(by_tilt.items()):
                    for k, e in enumerate(evs):
                        w.writerow([seed, c, t, k, e["steps"], int(e["success"]), int(e["unsafe"]), repr(float(e["reward"])),
                                    repr(float(e["peak_force"])), repr(float(e["peak_moment"]))])


def write_entire_csv(tasks: Sequence[dict[str, Any]], seeds: Sequence[int], path) -> None:
    """One row per entire-process task and insertion arm: start error and where the approach
    left the peg [mm], search and insertion outcomes."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "task", "insertion", "offset_x_mm", "offset_y_mm", "approach_end_x_mm", "approach_end_y_mm",
                    "touched", "search_success", "search_moves", "search_reason", "insert_success", "insert_steps",
                    "unsafe", "success"])
        for seed, t in zip(seeds, tasks):
            for arm in ("learned", "constant"):
                for i, r in enumerate(t[arm]):
                    w.writerow([seed, i, arm, f"{r['offset_mm'][0]:.3f}", f"{r['offset_mm'][1]:.3f}",
                                f"{r['approach_end_mm'][0]:.3f}", f"{r['approach_end_mm'][1]:.3f}", int(r["touched"]),
                                int(r["search_success"]), r["search_moves"], r["search_reason"], int(r["insert_success"]),
                                r["insert_steps"], int(r["unsafe"]), int(r["success"])])
