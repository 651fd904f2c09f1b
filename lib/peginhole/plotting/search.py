"""Figures of the hole search (notebook 01; paper 000, Table 1 and Fig 8).

Axes-level helpers take an ``ax`` and return it; figure-level helpers return the figure.
Nothing is shown or saved here: the notebook calls ``run.savefig``. Lengths are plotted in mm.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Circle, Patch

from peginhole.axes import MOVES
from peginhole.config import ParameterError
from peginhole.control.search import STRATEGIES
from peginhole.learn.direction_mlp import (
    LABEL_NAMES, N_LABELS, DirectionField, DirectionMetrics,
)
from peginhole.ledger import paper_value
from peginhole.plotting import bars_beside_paper, mean_ci, plt

MM = 1e3  # [mm/m] plotting scale
LABEL_COLOURS = ("#4477aa", "#ee6677", "#228833", "#ccbb44")  # up, down, left, right (colour-blind safe)
QUADRANT_TITLES = ("(a) left-up", "(b) right-up", "(c) left-down", "(d) right-down")


def paper_table1() -> tuple[np.ndarray, float]:
    """Table 1 of paper 000 from the claim ledger: precision, recall, F1 per label (rows in
    :data:`LABEL_NAMES` order, shape (4, 3)) and the average accuracy."""
    table = np.array([[paper_value(f"p1.table1.{m}_{name}") for m in ("precision", "recall", "f1")]
                      for name in LABEL_NAMES])
    return table, paper_value("p1.table1.accuracy")


def _label_cmap():
    return ListedColormap(LABEL_COLOURS), BoundaryNorm(np.arange(-0.5, N_LABELS), N_LABELS)


def plot_confusion(ax, confusion, *, normalise: bool = True, title: str = "confusion matrix"):
    """Confusion matrix (rows = true move, columns = predicted move), counts in the cells.

    Args:
        confusion: a ``(4, 4)`` count array or a :class:`DirectionMetrics`.
        normalise: colour by the row-normalised fraction (recall per true label).
    """
    cm = confusion.confusion if isinstance(confusion, DirectionMetrics) else np.asarray(confusion)
    if cm.shape != (N_LABELS, N_LABELS):
        raise ParameterError(f"confusion must be {N_LABELS}x{N_LABELS}, got shape {cm.shape}")
    rows = cm.sum(axis=1, keepdims=True)
    shown = cm / np.maximum(rows, 1) if normalise else cm
    im = ax.imshow(shown, cmap="Blues", vmin=0, vmax=1 if normalise else None)
    for i in range(N_LABELS):
        for j in range(N_LABELS):
            frac = shown[i, j] / (shown.max() or 1)
            ax.text(j, i, f"{int(cm[i, j])}" + (f"\n{shown[i, j]:.2f}" if normalise else ""),
                    ha="center", va="center", fontsize=8, color="white" if frac > 0.6 else "black")
    ax.set_xticks(range(N_LABELS), LABEL_NAMES)
    ax.set_yticks(range(N_LABELS), LABEL_NAMES)
    ax.set_xlabel("predicted move")
    ax.set_ylabel("true move")
    ax.set_title(title)
    ax.grid(False)
    ax.figure.colorbar(im, ax=ax, fraction=0.046, pad=0.04,
                       label="fraction of true label" if normalise else "samples")
    return ax


def plot_direction_field(ax, field: DirectionField, *, arrows_every: int = 5, show_errors: bool = True,
                         hole_radius: float | None = None, title: str = "predicted move over the grid"):
    """Predicted move at every grid node as coloured cells, with arrows on a coarser lattice.

    Misclassified nodes are hatched when ``show_errors``; the paper's diagonal boundaries are
    drawn dashed; ``hole_radius`` [m] draws the hole's rim.
    """
    if arrows_every < 0:
        raise ParameterError(f"arrows_every = {arrows_every!r} must be >= 0 (0 = no arrows)")
    cmap, norm = _label_cmap()
    x, y = field.x * MM, field.y * MM
    pred = np.ma.masked_less(field.predicted, 0)
    dx = (x[1] - x[0]) if x.size > 1 else 1.0
    dy = (y[1] - y[0]) if y.size > 1 else 1.0
    extent = (x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2)
    ax.imshow(pred, origin="lower", extent=extent, cmap=cmap, norm=norm, interpolation="nearest")
    if show_errors:
        wrong = (field.count > 0) & (field.predicted != field.true)
        ax.contourf(x, y, wrong.astype(float), levels=[0.5, 1.5], colors="none", hatches=["xxxx"])
    if arrows_every:
        sl = (slice(None, None, arrows_every), slice(None, None, arrows_every))
        gx, gy = np.meshgrid(x, y)
        lab = field.predicted[sl]
        ok = lab >= 0
        d = MOVES[np.where(ok, lab, 0)]
        ax.quiver(gx[sl][ok], gy[sl][ok], d[..., 0][ok], d[..., 1][ok], pivot="mid",
                  scale=30, width=0.004, color="k", alpha=0.7)
    lim = max(abs(extent[0]), abs(extent[1]), abs(extent[2]), abs(extent[3]))
    ax.plot([-lim, lim], [-lim, lim], "k--", lw=0.7)
    ax.plot([-lim, lim], [lim, -lim], "k--", lw=0.7)
    if hole_radius is not None:
        ax.add_patch(Circle((0, 0), hole_radius * MM, fill=False, ec="k", lw=1.2))
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("peg offset Px [mm]")
    ax.set_ylabel("peg offset Py [mm]")
    ax.set_title(title)
    ax.grid(False)
    handles = [Patch(color=c, label=f"{k} {n}") for k, (c, n) in enumerate(zip(LABEL_COLOURS, LABEL_NAMES))]
    if show_errors:
        handles.append(Patch(facecolor="none", edgecolor="k", hatch="xxxx", label="wrong"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=8)
    return ax


def plot_search_trajectories(results: Sequence, *, hole_xy=(0.0, 0.0), hole_radius: float | None = None,
                             titles: Sequence[str] = QUADRANT_TITLES, kind: str = "plane"):
    """Four searches, one per quadrant, in the style of paper 000's Fig 8.

    Args:
        results: four :class:`peginhole.control.search.SearchResult` (or anything with
            ``trajectory``, ``drops``, ``steps`` and ``success``), in the order of ``titles``.
        hole_xy, hole_radius: the hole centre and radius [m], drawn in the plane view.
        kind: ``"plane"`` (xy path over the plate) or ``"steps"`` (x, y and drop against the
            search step, as the paper's Fig 8 plots position over the search).
    """
    results = list(results)
    if len(results) != 4 or len(titles) != 4:
        raise ParameterError(f"results and titles must each hold 4 searches (one per quadrant), "
                             f"got {len(results)} and {len(titles)}")
    if kind not in ("plane", "steps"):
        raise ParameterError(f"kind = {kind!r} is not allowed: choose plane, steps")
    fig, axes = plt.subplots(2, 2, figsize=(9, 8) if kind == "plane" else (10, 6.5), constrained_layout=True)
    hole = np.asarray(hole_xy, dtype=float) * MM
    for ax, res, title in zip(axes.ravel(), results, titles):
        traj = np.asarray(res.trajectory) * MM
        outcome = f"{'success' if res.success else 'no success'} in {res.steps} steps"
        if kind == "plane":
            ax.plot(traj[:, 0], traj[:, 1], "-", color="0.3", lw=1)
            ax.plot(traj[:, 0], traj[:, 1], ".", color="C0", ms=4)
            ax.plot(*traj[0], "o", color="C2", ms=7, label="start")
            ax.plot(*traj[-1], "s" if res.success else "x", color="C3", ms=7, label="end")
            if hole_radius is not None:
                ax.add_patch(Circle(hole, hole_radius * MM, fill=False, ec="k", lw=1.2, label="hole"))
            ax.plot(*hole, "k+", ms=8)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("y [mm]")
        else:
            k = np.arange(traj.shape[0])
            ax.step(k, traj[:, 0] - hole[0], where="post", label="x − hole [mm]")
            ax.step(k, traj[:, 1] - hole[1], where="post", label="y − hole [mm]")
            ax.plot(k, np.asarray(res.drops) * MM, "k:", label="drop [mm]")
            ax.axhline(0.0, color="0.5", lw=0.7)
            ax.set_xlabel("search step")
            ax.set_ylabel("[mm]")
        ax.set_title(f"{title}: {outcome}", fontsize=10)
    axes.ravel()[0].legend(frameon=False, fontsize=8)
    return fig


def plot_table1(metrics: DirectionMetrics | Sequence[DirectionMetrics]):
    """Table 1 of paper 000 beside ours: precision, recall and F1 per label, plus accuracy.

    With several :class:`DirectionMetrics` (one per seed) ours is the mean with a 95% CI and
    dots per seed.
    """
    runs = [metrics] if isinstance(metrics, DirectionMetrics) else list(metrics)
    if not runs or not all(isinstance(m, DirectionMetrics) for m in runs):
        raise ParameterError("metrics must be a DirectionMetrics or a non-empty list of them")
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.4), constrained_layout=True,
                             gridspec_kw={"width_ratios": [4, 4, 4, 1.6]})
    names = [f"{k} {n}" for k, n in enumerate(LABEL_NAMES)]
    paper, paper_accuracy = paper_table1()
    for j, (ax, what) in enumerate(zip(axes[:3], ("precision", "recall", "f1"))):
        ours = [[getattr(m, what)[k] for m in runs] for k in range(N_LABELS)]
        bars_beside_paper(ax, names, ours, paper[:, j].tolist(), ylabel="F1" if what == "f1" else what)
        ax.set_ylim(0, 1.25)
        ax.tick_params(axis="x", labelsize=8)
        if j:
            ax.get_legend().remove()
        else:
            ax.legend(frameon=False, loc="upper center", ncol=2, fontsize=8)
    bars_beside_paper(axes[3], ["accuracy"], [[m.accuracy for m in runs]], [paper_accuracy], ylabel="accuracy")
    axes[3].set_ylim(0, 1.25)
    axes[3].get_legend().remove()
    fig.suptitle(f"Table 1: held-out metrics, ours ({len(runs)} seed{'s' if len(runs) > 1 else ''}) beside the paper")
    return fig


def plot_outcomes_over_starts(ax, starts, success, *, steps=None, hole_radius: float | None = None,
                              title: str = "search outcome by start offset"):
    """Start offsets [m] coloured by steps to success; failures as red crosses.

    Shows which regions of the grid a strategy fails from (e.g. far out, where the peg sits
    fully on the surface and the moments carry no direction).
    """
    starts = np.asarray(starts, dtype=float) * MM
    success = np.asarray(success, dtype=bool)
    if starts.ndim != 2 or starts.shape[1] != 2 or success.shape != (starts.shape[0],):
        raise ParameterError(f"starts must be (n, 2) and success (n,), got {starts.shape} and {success.shape}")
    if steps is not None:
        steps = np.asarray(steps, dtype=float)
        sc = ax.scatter(starts[success, 0], starts[success, 1], c=steps[success], s=14, cmap="viridis")
        ax.figure.colorbar(sc, ax=ax, label="steps to success")
    else:
        ax.scatter(starts[success, 0], starts[success, 1], s=14, color="C2", label="success")
    ax.scatter(starts[~success, 0], starts[~success, 1], marker="x", s=18, color="C3",
               label=f"failed ({int((~success).sum())}/{success.size})")
    if hole_radius is not None:
        ax.add_patch(Circle((0, 0), hole_radius * MM, fill=False, ec="k", lw=1.2))
    ax.set_aspect("equal")
    ax.set_xlabel("start x − hole [mm]")
    ax.set_ylabel("start y − hole [mm]")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="upper left", framealpha=0.8)
    return ax


def plot_strategy_comparison(axes, per_strategy: Mapping[str, Sequence[Sequence]]):
    """Success rate and steps to success per strategy, mean and 95% CI over seeds.

    Args:
        axes: two axes (success rate, steps to success).
        per_strategy: ``{name: [results of seed 0, results of seed 1, ...]}``, each seed's entry
            a list of :class:`~peginhole.control.search.SearchResult` over the same starts.
    """
    if len(axes) != 2:
        raise ParameterError("axes must be two axes: success rate, steps to success")
    if not per_strategy:
        raise ParameterError("per_strategy must name at least one strategy")
    names = list(per_strategy)
    x = np.arange(len(names))
    for i, name in enumerate(names):
        seeds = per_strategy[name]
        rate = np.array([np.mean([r.success for r in seed]) for seed in seeds])
        steps = np.array([np.mean([r.steps for r in seed if r.success]) if any(r.success for r in seed)
                          else np.nan for seed in seeds])
        for ax, vals in zip(axes, (rate, steps)):
            vals = vals[np.isfinite(vals)]
            if vals.size == 0:
                continue
            m, h = mean_ci(vals[:, None])
            ax.bar(i, m[0], yerr=h[0], capsize=4, color=f"C{i}")
            ax.plot(np.full(vals.size, i), vals, "k.", ms=3, alpha=0.6)
    axes[0].set_ylabel("success rate")
    axes[0].set_ylim(0, 1.05)
    axes[1].set_ylabel("mean steps to success")
    for ax in axes:
        ax.set_xticks(x, [n.replace(" ", "\n") for n in names])
    return axes


def plot_force_settling(fz, moves, *, target: float, band: float, dt: float, settled=None,
                        force_limit: float | None = None, title: str = "normal force under the hybrid controller"):
    """The z force of every control period of one search, with the settled band and the moves.

    Left: ``fz`` [N] against time (control period ``dt`` [s]); the shaded band is
    ``target ± band``; ticks mark the periods at which a search move executed. Right (when
    ``settled`` is given): histogram of the settled force after every move of all searches.
    """
    fz = np.asarray(fz, dtype=float)
    if fz.ndim != 1 or fz.size == 0:
        raise ParameterError(f"fz must be a non-empty 1-D array of forces [N], got shape {fz.shape}")
    ncols = 2 if settled is not None else 1
    fig, axes = plt.subplots(1, ncols, figsize=(11 if ncols == 2 else 7.5, 3.6), constrained_layout=True,
                             gridspec_kw={"width_ratios": [3, 1.3]} if ncols == 2 else None)
    axes = np.atleast_1d(axes)
    ax = axes[0]
    t = np.arange(fz.size) * dt
    ax.axhspan(target - band, target + band, color="C2", alpha=0.25, label=f"settled band {target:g} ± {band:g} N")
    ax.plot(t, fz, color="C0", lw=0.9, label="sensor Fz")
    moves = np.asarray(moves, dtype=int)
    if moves.size:
        ax.plot(t[moves], np.full(moves.size, ax.get_ylim()[0]), "|", color="k", ms=8, label="move executed")
    if force_limit is not None and force_limit < 3 * max(fz.max(), target):
        ax.axhline(force_limit, color="C3", ls="--", lw=1, label=f"safety limit {force_limit:g} N")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Fz [N]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper right", frameon=False)
    if settled is not None:
        settled = np.asarray(settled, dtype=float)
        axes[1].hist(settled, bins=30, color="C0")
        axes[1].axvspan(target - band, target + band, color="C2", alpha=0.25)
        axes[1].set_xlabel("settled Fz after a move [N]")
        axes[1].set_ylabel("moves")
        axes[1].set_title(f"all searches ({settled.size} moves)", fontsize=10)
    return fig


def search_gif_frames(result, renders: Sequence[np.ndarray], *, hole_radius: float | None = None,
                      drop_threshold: float = 3e-3) -> list[np.ndarray]:
    """GIF frames of one search: the simulator's camera beside the xy path and the drop so far.

    Args:
        result: a :class:`~peginhole.control.search.SearchResult` with one render per visited
            position (``len(renders) == len(result.trajectory)``).
        renders: RGB images ``(h, w, 3)`` uint8, in visiting order.
    Returns RGB frames ``(H, W, 3)`` uint8.
    """
    traj = np.asarray(result.trajectory) * MM
    drops = np.asarray(result.drops) * MM
    if len(renders) != len(traj):
        raise ParameterError(f"renders must hold one image per visited position ({len(traj)}), got {len(renders)}")
    lim = max(1.0, float(np.abs(traj).max()) + 0.6)
    frames = []
    for k in range(len(traj)):
        fig, axes = plt.subplots(1, 3, figsize=(9.6, 3.0), dpi=80, gridspec_kw={"width_ratios": [1.35, 1, 0.8]})
        axes[0].imshow(renders[k])
        axes[0].set_axis_off()
        axes[0].set_title("pybullet camera", fontsize=9)
        ax = axes[1]
        ax.plot(traj[:k + 1, 0], traj[:k + 1, 1], "-o", color="C0", ms=3, lw=1)
        ax.plot(*traj[0], "o", color="C2", ms=6)
        ax.plot(0, 0, "k+", ms=9)
        if hole_radius is not None:
            ax.add_patch(Circle((0, 0), hole_radius * MM, fill=False, ec="k", lw=0.8, ls="--"))
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x − hole [mm]", fontsize=8)
        ax.set_ylabel("y − hole [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"step {k} of {len(traj) - 1}", fontsize=9)
        ax = axes[2]
        ax.bar([0], [drops[k]], color="C3" if drops[k] > drop_threshold * MM else "C0")
        ax.axhline(drop_threshold * MM, color="k", ls=":", lw=1)
        ax.set_ylim(min(-0.5, drops.min()), max(4.0, drops.max() + 0.5))
        ax.set_xticks([])
        ax.set_ylabel("drop below start [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title("success at 3 mm", fontsize=9)
        fig.tight_layout()
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        plt.close(fig)
    return frames



# ----------------------------------------------------------------------------- notebook 01 figures
def confusion_and_field_figure(result: dict, cfg):
    """The held-out confusion matrix and the predicted move over the grid of one seed's result
    (``cfg``: notebook 01's ``Config``)."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), constrained_layout=True,
                             gridspec_kw={"width_ratios": [1, 1.45]})
    plot_confusion(axes[0], result["metrics"], title=f"confusion matrix (held-out, seed {result['seed']})")
    step = max(1, int(round(1.0 / cfg.grid_spacing_mm)))
    plot_direction_field(axes[1], result["field"], arrows_every=step, title="predicted move over the grid (all samples)",
                         hole_radius=0.5 * (cfg.peg_diameter_mm + cfg.clearance_mm) * 1e-3)  # [m]
    return fig


def comparison_figure(results: list[dict], cfg):
    """Success rate and steps of the three strategies over seeds, and the outcome by start of the
    MLP and the spiral (seed 0)."""
    fig = plt.figure(figsize=(14, 4.4), constrained_layout=True)
    gs = fig.add_gridspec(1, 4, width_ratios=[1, 1, 1.5, 1.5])
    ax_rate, ax_steps = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
    per = {name: [[_Outcome(bool(ok), int(st)) for ok, st in zip(r["comparison"][name]["success"],
                                                                  r["comparison"][name]["steps"])]
                  for r in results] for name in STRATEGIES}
    plot_strategy_comparison([ax_rate, ax_steps], per)
    ax_rate.set_title(f"{len(results)} seeds x {len(results[0]['starts'])} starts", fontsize=10)
    for j, name in enumerate(("MLP", "spiral")):
        ax = fig.add_subplot(gs[2 + j])
        c = results[0]["comparison"][name]
        plot_outcomes_over_starts(ax, results[0]["starts"], c["success"], steps=c["steps"],
                                  title=f"{name}: outcome by start (seed 0)")
    return fig


def learning_curve_figure(results: list[dict], paper_accuracy: float):
    """Held-out accuracy against training-set size (mean and 95% CI over seeds, dots per seed),
    beside the paper's accuracy; ``results`` are notebook 01's per-seed results (``curve``)."""
    sizes = np.asarray(results[0]["curve"]["sizes"], float)
    acc = np.array([r["curve"]["accuracy"] for r in results])
    fig, ax = plt.subplots(figsize=(6.2, 3.6), constrained_layout=True)
    m, h = mean_ci(acc)
    ax.errorbar(sizes, m, yerr=h, marker="o", capsize=3, label=f"ours ({len(results)} seeds, 95% CI)")
    for row in acc:
        ax.plot(sizes, row, "k.", ms=3, alpha=0.5)
    ax.axhline(paper_accuracy, color="0.5", ls="--", label=f"paper ({paper_accuracy:.2f}, 10 201 samples)")
    ax.set_xscale("log")
    ax.set_xlabel("training samples")
    ax.set_ylabel("held-out accuracy")
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    ax.set_title("learning curve (nested subsets of each seed's training split)", fontsize=10)
    return fig


def error_sensitivity_figure(cells: list[dict], paper_accuracy: float, primary_scale: float = 1.0):
    """Held-out accuracy against the error model's magnitude, one line per plate-top stiffness
    (mean and 95% CI over the cell's seeds), beside the paper's accuracy; the primary magnitude
    is marked. ``cells`` are notebook 01's sensitivity cells (``top``, ``scale``, ``accuracy``)."""
    fig, ax = plt.subplots(figsize=(6.2, 3.8), constrained_layout=True)
    for i, top in enumerate(dict.fromkeys(c["top"] for c in cells)):
        scales = list(dict.fromkeys(c["scale"] for c in cells if c["top"] == top))
        acc = np.array([[c["accuracy"] for c in cells if c["top"] == top and c["scale"] == s] for s in scales])
        m, h = mean_ci(acc.T)
        name = "rigid top" if top == 0 else f"top {top:.0e} N/m per point"
        ax.errorbar(scales, m, yerr=h, marker="o", capsize=3, color=f"C{i}", label=name)
    ax.axhline(paper_accuracy, color="0.5", ls="--", label=f"paper ({paper_accuracy:.2f})")
    ax.axvline(primary_scale, color="0.8", lw=3, zorder=0)
    ax.set_xlabel("measurement-error model magnitude (1 = the model)")
    ax.set_ylabel("held-out accuracy")
    ax.legend(frameon=False, fontsize=8)
    ax.set_title("accuracy over the error magnitude and the plate top", fontsize=10)
    return fig


@dataclass(frozen=True)
class _Outcome:
    success: bool
    steps: int


__all__ = ["LABEL_COLOURS", "QUADRANT_TITLES", "comparison_figure", "confusion_and_field_figure",
           "error_sensitivity_figure", "learning_curve_figure", "plot_confusion",
           "plot_direction_field", "plot_force_settling", "plot_outcomes_over_starts", "plot_search_trajectories",
           "plot_strategy_comparison", "plot_table1", "search_gif_frames"]
