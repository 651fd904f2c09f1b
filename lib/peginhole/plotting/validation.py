"""Figures of notebook 00 (the 3D simulator beside Whitney's quasi-static theory). Figures are
returned, never shown or saved here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from peginhole.plotting import mean_ci, plt
from peginhole.sim import quasistatic as qs

PEG_D = 0.030  # [m] the scene's peg diameter


def two_point_depths(rows: Sequence[Mapping], *, chamfer_m: float, rho_m: float, hole_depth_mm: float):
    """Stall depth against the measured tilt, one colour per clearance, beside the sharp-edged
    (dashed) and rounded-edge (solid) two-point depth; right: the residual against the
    amplification 2 delta / tan(theta) of a contact penetration delta."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
    clearances = sorted({r["clearance_mm"] for r in rows}, reverse=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, c in enumerate(clearances):
        col = colors[i % len(colors)]
        mine = [r for r in rows if r["clearance_mm"] == c]
        tilts = [r["tilt_deg"] for r in mine if r["tilt_deg"] > 0]
        lo, hi = (min(tilts) * 0.7, max(tilts) * 1.3) if tilts else (0.05, 8.0)
        th = np.radians(np.geomspace(max(lo, 1e-3), hi, 200))
        D = PEG_D + c * 1e-3
        ax.plot(np.degrees(th), qs.two_point_depth(D, PEG_D, th, chamfer_m) * 1e3, "--", color=col, lw=0.9)
        ax.plot(np.degrees(th), qs.two_point_depth(D, PEG_D, th, chamfer_m, rho=rho_m) * 1e3, "-", color=col,
                lw=0.9, label=f"theory, {c:g} mm")
        for r in mine:
            marker = "x" if r["floor"] else "o"
            x = max(r["tilt_deg"], lo)  # a peg straightened to 0 is drawn at the left edge
            ax.plot(x, r["depth_mm"], marker, color=col, ms=6, mfc="none" if not r["in_two_point"] else col)
            ax.annotate("", xy=(x, r["depth_mm"]), xytext=(r["tilt_cmd_deg"], r["depth_mm"]),
                        arrowprops={"arrowstyle": "->", "color": col, "lw": 0.6, "alpha": 0.5})
        pts = [r for r in mine if r["in_two_point"]]
        if pts:
            amp = [2.0 * r["penetration_um"] * 1e-3 / np.tan(np.radians(r["tilt_deg"])) for r in pts]
            bx.plot(amp, [r["depth_mm"] - r["theory_rounded_mm"] for r in pts], "o", color=col, label=f"{c:g} mm")
    ax.axhline(hole_depth_mm, color="k", lw=0.8, ls=":", label="hole floor")
    ax.set_xscale("log")
    ax.set_xlabel("tilt the arm holds [deg] (arrows: from the commanded tilt)")
    ax.set_ylabel("tip depth [mm]")
    ax.set_ylim(0, hole_depth_mm * 1.15)
    ax.legend(frameon=False, fontsize=7)
    ax.set_title("two-point stall depth (x: reached the floor; open: not in two-point contact)", fontsize=9)
    top = max([float(np.max(ln.get_xdata())) for ln in bx.lines] + [0.1])
    bx.plot([0, top], [0, top], "k:", lw=0.8, label="residual = 2 delta / tan(theta)")
    bx.set_xlabel("2 x max penetration / tan(measured tilt) [mm]")
    bx.set_ylabel("stall depth - rounded-edge theory [mm]")
    bx.legend(frameon=False, fontsize=7)
    bx.set_title("residual against the penetration's lever", fontsize=9)
    fig.tight_layout()
    return fig


def wedging(rows: Sequence[Mapping], *, slide_mm: float):
    """Tip advance after the tilt is freed against the measured lambda = l/(mu D), one marker
    per friction coefficient (filled: the second release damping); Whitney's wedging boundary at
    lambda = 1."""
    fig, ax = plt.subplots(figsize=(8.5, 3.8))
    for i, mu in enumerate(sorted({r["friction"] for r in rows})):
        for check in (False, True):
            mine = [r for r in rows if r["friction"] == mu and r.get("check", False) == check]
            if not mine:
                continue
            damping = mine[0]["rot_damping"]
            ax.plot([r["lambda"] for r in mine], [r["advance_mm"] for r in mine], "os^v"[i % 4], ms=7,
                    mfc=f"C{i}" if check else "none", color=f"C{i}",
                    label=f"mu = {mu:g}, release damping {damping:g} Nm s/rad")
    ax.axvline(1.0, color="k", lw=1, ls="--", label="l = mu D (lambda = 1)")
    ax.axhline(slide_mm, color="0.5", lw=0.8, ls=":", label=f"frees itself: advance >= {slide_mm:g} mm")
    ax.axvspan(0, 1.0, color="0.85", alpha=0.5, lw=0)
    ax.text(0.5, 0.95, "can wedge", transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=8)
    ax.set_xlim(0, max(2.0, 1.1 * max(r["lambda"] for r in rows)))
    ax.set_xlabel("measured lambda = l / (mu D) at the two-point stall")
    ax.set_ylabel("tip advance with the tilt freed [mm]")
    ax.legend(frameon=False, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("wedging: pushes with the tilt freed", fontsize=9)
    fig.tight_layout()
    return fig


def jamming_diagram(rows: Sequence[Mapping], *, mu: float, lam: float):
    """Whitney's parallelogram in the (F_x/F_z, M/(r F_z)) plane at the measured lambda, with the
    applied grid points: filled = the peg slid in, open = it jammed; green where the outcome
    agrees with the theory, red where not."""
    fig, ax = plt.subplots(figsize=(6.5, 5))
    c = qs.jamming_parallelogram(mu, lam)
    poly = np.vstack([c[0], c[1], c[2], c[3], c[0]])
    ax.fill(poly[:, 0], poly[:, 1], color="C0", alpha=0.15, lw=0, label="slide (theory)")
    ax.plot(poly[:, 0], poly[:, 1], color="C0", lw=1)
    for r in rows:
        agree = r["slid"] == r["theory_slides"]
        ax.plot(r["fx_over_fz"], r["m_over_rfz"], "o", ms=9, color="g" if agree else "r",
                mfc=("g" if agree else "r") if r["slid"] else "none")
    ax.plot([], [], "ko", label="slid in (sim)")
    ax.plot([], [], "ko", mfc="none", label="jammed (sim)")
    ax.set_xlabel("applied F_x / F_z")
    ax.set_ylabel("applied M / (r F_z), moment about the tip")
    ax.legend(frameon=False, fontsize=8, loc="upper right")
    ax.set_title(f"jamming diagram, mu = {mu:g}, lambda = {lam:.2f} (green: as the theory, red: not)", fontsize=9)
    fig.tight_layout()
    return fig


def compliance_centres(per_centre: Mapping[str, Mapping[str, Sequence[float]]]):
    """Per compliance centre: success, depth reached and peak force, mean and 95% CI over seeds
    (dots: single seeds)."""
    names = list(per_centre)
    keys = (("success", "inserted (fraction)"), ("depth_mm", "depth reached [mm]"), ("peak_force_n", "peak force [N]"))
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.2))
    for ax, (k, label) in zip(axes, keys):
        for i, n in enumerate(names):
            v = np.asarray(per_centre[n][k], dtype=float)
            m, h = mean_ci(v[:, None])
            ax.bar(i, m[0], yerr=h[0], capsize=4, color=f"C{i}", alpha=0.7)
            ax.plot(np.full(v.size, i), v, "k.", ms=4)
        ax.set_xticks(range(len(names)), [f"centre at the {n}" for n in names], fontsize=8)
        ax.set_ylabel(label)
    fig.suptitle("remote-centre compliance: the same admittance law about the tip or about the wrist", fontsize=9)
    fig.tight_layout()
    return fig
