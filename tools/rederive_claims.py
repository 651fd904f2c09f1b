"""Re-derive the paired and trend claims of stored results from the data the notebooks saved.

A stored result may hold one boolean per seed for a claim that the ledger now judges as a
paired comparison or a trend. The per-seed inputs of those claims are in the notebooks' data
files, so their paired / trend form is computed here by code, without rerunning a simulation:

- notebook 02, ``data/02_fuzzy_q_insert/evaluation_per_seed.csv`` (steps, success, peak force
  and moment per seed, controller, start tilt and evaluation run): the Fig. 11 comparisons of the
  learned policy with the constant controller at the training tilt (the steps of every run, capped
  at k_max, with each run's success; the loads as each seed's mean over its runs), and the Fig. 12
  new-pose comparisons; ``training_curves.npz`` (steps and success per training episode, and the
  episode where exploration ends): Fig. 10's steps reduction, the first window against the greedy
  phase, with the success of both parts' runs;
- notebook 04, ``data/04_passive_compliance/test_success.csv`` (success ratio per seed and
  condition): the Table II/III trends and the Table IV paired comparison; and
  ``learning_curves_seed<k>.csv`` (cost per trial): the Fig. 8 trend of trials to 60% of the
  initial cost (:func:`peginhole.experiments.passive_compliance.trials_to_fraction`).

Before replacing anything, the old per-seed booleans are checked against the same data (the
script stops if they disagree). Every other stored entry is re-judged with the current rules.
Run: ``PYTHONPATH=lib python tools/rederive_claims.py [results_dir]`` then
``python -m peginhole report``.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np

from peginhole import paths
from peginhole.ledger import Ledger, judge, load_claims

FIG8_FRACTION = 0.6  # [-] the fraction of the initial cost notebook 04 uses for Fig. 8


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _open(results: Path, notebook: str) -> Ledger:
    doc = json.loads((results / "claims" / f"{notebook}.json").read_text(encoding="utf-8"))
    return Ledger(notebook, results, params=doc["params"], entries=doc["claims"])


def _figure(led: Ledger, cid: str) -> str | None:
    fig = led.entries.get(cid, {}).get("figure")
    return fig.split("/", 2)[2] if fig else None


def _check(led: Ledger, cid: str, expected: list[bool]) -> None:
    if "arms" in led.entries[cid] or "conditions" in led.entries[cid]:
        return  # already in the new form (the script may run twice)
    old = led.entries[cid]["values"]
    if [bool(v) for v in old] != [bool(e) for e in expected]:
        raise SystemExit(f"{cid}: stored per-seed values {old} disagree with the data ({expected})")


def notebook_02(results: Path) -> Ledger:
    led = _open(results, "02_fuzzy_q_insert")
    rows = _rows(results / "data" / "02_fuzzy_q_insert" / "evaluation_per_seed.csv")
    seeds = sorted({int(r["seed"]) for r in rows})

    def runs(controller: str, tilt: float, key: str) -> np.ndarray:
        """seeds x evaluation runs (in run order) of one controller at one start tilt"""
        by_seed: dict[int, dict[int, float]] = {s: {} for s in seeds}
        for r in rows:
            if r["controller"] == controller and float(r["tilt_deg"]) == tilt:
                by_seed[int(r["seed"])][int(r["run"])] = float(r[key])
        return np.array([[v for _, v in sorted(by_seed[s].items())] for s in seeds])

    t, nt = float(led.params["train_tilt_deg"]), float(led.params["new_tilt_deg"])
    for cid, key in (("p1.fig11.fewer_steps_than_constant", "steps"),
                     ("p1.fig11.smaller_force_than_constant", "peak_force_n"),
                     ("p1.fig11.smaller_torque_than_constant", "peak_moment_nm")):
        a, b = runs("learned", t, key), runs("constant", t, key)
        _check(led, cid, list(a.mean(axis=1) < b.mean(axis=1)))
        if load_claims()[cid].cap is None:  # one value per seed: the mean over its runs
            led.record_paired(cid, a.mean(axis=1), b.mean(axis=1), figure=_figure(led, cid))
        else:  # steps capped at k_max: every run of both controllers, with its success flag
            ok = tuple(runs(c, t, "success") > 0.5 for c in ("learned", "constant"))
            led.record_paired(cid, a, b, success=ok, figure=_figure(led, cid))
    # Fig. 10's steps reduction: the first training window against the greedy phase (every episode
    # after exploration has ended), capped at k_max
    curves = np.load(results / "data" / "02_fuzzy_q_insert" / "training_curves.npz")
    steps, success, w = curves["steps"], curves["success"] > 0.5, int(led.params["window"])
    e = int(curves["explore_episodes"])
    first = steps[:, :w].mean(axis=1)
    red = (first - steps[:, e:].mean(axis=1)) / first
    if not np.allclose(red, led.entries["p1.fig10.steps_reduction"]["values"]):
        raise SystemExit("training_curves.npz does not match the stored p1.fig10.steps_reduction values")
    led.record("p1.fig10.steps_reduction", red, figure=_figure(led, "p1.fig10.steps_reduction"),
               runs={"first window": (steps[:, :w], success[:, :w]), "greedy phase": (steps[:, e:], success[:, e:])})
    # Fig. 12: the learned policy's mean peak loads over its runs from the new and the training tilt
    f_new, f_old = runs("learned", nt, "peak_force_n").mean(axis=1), runs("learned", t, "peak_force_n").mean(axis=1)
    m_new, m_old = runs("learned", nt, "peak_moment_nm").mean(axis=1), runs("learned", t, "peak_moment_nm").mean(axis=1)
    _check(led, "p1.fig12.larger_contact_at_new_pose", list((f_new > f_old) & (m_new > m_old)))
    fig = _figure(led, "p1.fig12.larger_contact_at_new_pose")
    led.record_paired("p1.fig12.larger_contact_at_new_pose", f_new, f_old, figure=fig)
    led.record_paired("p1.fig12.larger_torque_at_new_pose", m_new, m_old, figure=fig)
    return led


def notebook_04(results: Path) -> Ledger:
    from peginhole.experiments.passive_compliance import sampling_changes, trials_to_fraction

    led = _open(results, "04_passive_compliance")
    data = results / "data" / "04_passive_compliance"
    rows = sorted(_rows(data / "test_success.csv"), key=lambda r: int(r["seed"]))
    seeds = [int(r["seed"]) for r in rows]
    rate = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "seed"}
    if not np.allclose(rate["table2/1x"], led.entries["p3.table2.success_1x"]["values"]):
        raise SystemExit("test_success.csv does not match the stored Table II values")
    stiff2 = [1, 2, 3, 4, 8]
    fig = _figure(led, "p3.table2.success_decreases_with_stiffness")
    led.record("p3.table2.success_decreases_with_stiffness",
               np.stack([rate[f"table2/{s}x"] for s in stiff2], axis=1), figure=fig)
    curves = [_rows(data / f"learning_curves_seed{s}.csv") for s in seeds]
    reach = [[trials_to_fraction(np.array([float(r[f"table2/{s}x"]) for r in c]), FIG8_FRACTION)
              for s in stiff2] for c in curves]
    _check(led, "p3.fig8.slower_learning_with_stiffness", [bool(np.all(np.diff(r) >= 0)) for r in reach])
    led.record("p3.fig8.slower_learning_with_stiffness", reach,
               figure=_figure(led, "p3.fig8.slower_learning_with_stiffness"))
    sigmas, stiff3 = ("0.01", "0.02", "0.04"), [1, 2, 3, 4]
    matrix, groups = [], []
    for i, s in enumerate(seeds):
        for sig in sigmas:
            matrix.append([rate[f"table3/{sig}/{k}x"][i] for k in stiff3])
            groups.append(s)
    fig = _figure(led, "p3.table3.compliance_more_robust")
    led.record("p3.table3.compliance_more_robust", matrix, groups=groups, figure=fig)
    led.record("p3.table3.success_2x_drops_with_noise",
               np.stack([rate[f"table3/{sig}/2x"] for sig in sigmas], axis=1), figure=fig)
    a, b = sampling_changes({s: rate[f"table2/{s:g}x"] for s in (1.0, 2.0, 3.0)},
                            {s: rate[f"table4/{s:g}x"] for s in (1.0, 2.0, 3.0)})
    led.record_paired("p3.table4.slower_sampling_degrades_stiffer", a, b,
                      figure=_figure(led, "p3.table4.slower_sampling_degrades_stiffer"))
    return led


def rejudge(led: Ledger) -> None:
    """Refresh every stored entry's statistic, verdict and rule with the current rules."""
    claims = load_claims()
    order = sorted(led.entries, key=lambda cid: claims[cid].control is not None)
    for cid in order:
        c, e = claims[cid], led.entries[cid]
        ctl = None
        if c.control is not None:
            ce = led.entries.get(c.control)
            cj = led.entries[c.control] if ce else {"verdict": "not yet run", "rule": ""}
            ctl = (cj["verdict"], cj["rule"])
        e.update({k: v for k, v in judge(c, e, params=led.params, control_verdict=ctl).items()})
    led.save()


def main(results: Path) -> None:
    for led in (notebook_02(results), notebook_04(results)):
        rejudge(led)
    rejudge(_open(results, "01_search_mlp"))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else paths.results_dir(False))
