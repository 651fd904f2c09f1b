"""Figures of notebook 03 (paper 001), part 1: F/T traces, predictions beside true returns,
errors over seeds and the fuzzy gain surfaces. Figures are returned, never shown or saved here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from peginhole.plotting import mean_ci, plt

CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
TRUE_COLOUR, LEARNED_COLOUR = "skyblue", "darkorange"  # the paper's sky-blue and orange


def ft_traces(groups: Mapping[str, Sequence[np.ndarray]], *, colours: Mapping[str, str] | None = None,
              title: str = "Fig. 7: F/T sensor signals"):
    """One panel per channel; each episode's normalised wrench (steps × 6) as a line, one
    colour per group (e.g. fixed vs random initial pose)."""
    colours = dict(colours or {})
    default = iter(("tab:red", "tab:blue", "tab:green", "tab:purple"))
    fig, axes = plt.subplots(2, 3, figsize=(11, 5), sharex=True)
    for name, episodes in groups.items():
        c = colours.get(name) or next(default)
        for j, ep in enumerate(episodes):
            for k, ax in enumerate(axes.flat):
                ax.plot(ep[:, k], color=c, lw=0.8, alpha=0.7, label=name if (j == 0 and k == 0) else None)
    for k, ax in enumerate(axes.flat):
        ax.set_title(f"{CHANNELS[k]} (normalised)", fontsize=9)
        if k >= 3:
            ax.set_xlabel("step in episode")
    axes.flat[0].legend(frameon=False, fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def predictions_vs_truth(pred: np.ndarray, true: np.ndarray, labels: Sequence[str], *, title: str,
                         hit: np.ndarray | None = None, ncols: int = 3):
    """Learned predictions (orange) beside the true returns (sky-blue) over the steps of a
    held-out record, one panel per question; grey bands mark the steps where the pegs hit."""
    n = len(labels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.7 * ncols, 2.5 * nrows), sharex=True, squeeze=False)
    t = np.arange(pred.shape[0])
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.axis("off")
            continue
        if hit is not None:
            ax.fill_between(t, 0, 1, where=hit, color="0.9", transform=ax.get_xaxis_transform(), lw=0)
        ax.plot(t, true[:, k], color=TRUE_COLOUR, lw=2.0, label="true return")
        ax.plot(t, pred[:, k], color=LEARNED_COLOUR, lw=1.0, label="learned")
        ax.set_title(labels[k], fontsize=9)
    axes.flat[0].legend(frameon=False, fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("step (held-out record)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def errors_over_seeds(labels: Sequence[str], values: Sequence[Sequence[float]], *, ylabel: str, title: str,
                      threshold: float | None = None, ax=None):
    """Bars of the mean over seeds with 95% CIs, a dot per seed, and an optional threshold."""
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(max(4.0, 0.8 * len(labels) + 2), 3.2))
    x = np.arange(len(labels))
    for xi, v in zip(x, values):
        v = np.asarray(v, dtype=float)
        m, h = mean_ci(v[:, None])
        ax.bar(xi, m[0], 0.6, yerr=h[0] if np.isfinite(h[0]) else None, capsize=3, color="tab:blue", alpha=0.7)
        ax.plot(np.full(v.size, xi), v, "k.", ms=4, alpha=0.7)
    if threshold is not None:
        ax.axhline(threshold, color="r", ls="--", lw=1, label=f"ledger threshold {threshold:g}")
        ax.legend(frameon=False, fontsize=8)
    ax.set_xticks(x, labels, fontsize=8, rotation=15 if max(len(t) for t in labels) > 8 else 0)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if fig is not None:
        fig.tight_layout()
    return fig or ax.figure


def error_vs_gamma(gammas: Sequence[float], nrmse: np.ndarray, *, title: str = "Fig. 9: accuracy vs discount"):
    """Normalised RMSE (seeds × gammas) against the discount rate, mean with 95% CI, thin
    lines per seed; each point is labelled with its time scale T = 1/(1 - gamma)."""
    fig, ax = plt.subplots(figsize=(5, 3.3))
    g = np.asarray(gammas, dtype=float)
    for row in np.atleast_2d(nrmse):
        ax.plot(g, row, color="0.6", lw=0.6)
    m, h = mean_ci(np.atleast_2d(nrmse))
    ax.errorbar(g, m, yerr=h, marker="o", capsize=3, color="tab:blue", label="mean of seeds, 95% CI")
    ax.set_xlabel("discount rate gamma")
    ax.set_ylabel("RMSE × (1 − gamma)")
    for gi, mi in zip(g, m):
        ax.annotate(f"T = {1 / (1 - gi):.3g}", (gi, mi), textcoords="offset points", xytext=(4, 6), fontsize=7)
    ax.legend(frameon=False, fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def gain_surfaces(maps: Mapping[str, object], inputs: Mapping[str, tuple[str, str]], gain_max: Sequence[float],
                  axes_names: Sequence[str], n: int = 81):
    """Fig. 5: each fuzzy inference's gain over its two inputs in [-1, 1]², one row per
    defuzzification (``maps``: name -> FuzzyGainMap)."""
    v = np.linspace(-1.0, 1.0, n)
    A, B = np.meshgrid(v, v, indexing="ij")
    fig, axes = plt.subplots(len(maps), len(axes_names), figsize=(2.6 * len(axes_names), 2.5 * len(maps)),
                             squeeze=False)
    for r, (name, fls) in enumerate(maps.items()):
        for k, axis in enumerate(axes_names):
            ax = axes[r, k]
            K = fls.gain(axis, A, B)
            im = ax.imshow(K.T, origin="lower", extent=(-1, 1, -1, 1), vmin=0, vmax=gain_max[k], cmap="viridis")
            a, b = inputs[axis]
            ax.set_xlabel(f"V_{a}", fontsize=8)
            ax.set_ylabel(f"V_{b}", fontsize=8)
            ax.set_title(f"K_p^{axis} [{name}]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(False)
            cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03)
            cb.ax.tick_params(labelsize=6)
    fig.suptitle("Fig. 5 / Table I: gain surfaces of the six fuzzy inferences (rules of the authors' code)")
    fig.tight_layout()
    return fig
