"""What the simulator decides in notebook 01 (paper 000's searching phase), section 3: the
measurement behind Table 1's accuracy.

- :func:`paper_grid`: one collection on the paper's 0.2 mm grid with its learning curve, to
  measure what the coarser per-seed grid costs;
- :func:`sensitivity`: held-out accuracy on collections at each magnitude of the
  measurement-error model (:class:`peginhole.control.measurement.MeasurementErrors`) and each
  plate-top stiffness, and with each of the model's terms alone;
- every accuracy three ways: held out by the commanded labels (Table 1's), held out by the
  presses' true labels (:func:`heldout_true_accuracy`: what the centre error costs the score)
  and on the next seed's collection (what does not carry to another session);
- the tables the notebook prints from them, and :func:`tilt_check` (the model's tilt from the
  arm's Jacobian).

The functions take the notebook's config (:class:`peginhole.experiments.search_mlp.Config`) and
classifier settings (:func:`peginhole.learn.direction_mlp.train_direction_mlp` with the seed,
as the notebook's own seeds); the collections are
:func:`peginhole.control.collection.collect_dataset` calls, cached like the notebook's. Units:
SI at every function boundary (m, N, N m, rad).
"""

from __future__ import annotations

import numpy as np

from peginhole import stats
from peginhole.control.collection import collect_dataset, subsample, true_labels
from peginhole.control.force_loop import MM, ForceLoop
from peginhole.control.measurement import MeasurementErrors, tilt_from_repeatability
from peginhole.learn import direction_mlp as dm
from peginhole.sim.arm3d import TOP_STIFFNESS, PandaKinematics


def sensitivity_cells(cfg) -> list[dict]:
    """The cells of the sensitivity table: every (plate top, error scale, seed), with the
    collection seed each uses (0 for every seed at scale 0, where the collection draws nothing),
    then every (term of ``error_terms``, seed) at ``error_scale`` on the compliant top (``term``:
    None in the first cells)."""
    cells = []
    for top in cfg.sensitivity_tops:
        for scale in cfg.sensitivity_scales:
            for seed in range(cfg.sensitivity_seeds):
                cells.append({"top": float(top), "scale": float(scale), "seed": seed, "term": None,
                              "collection_seed": 0 if scale == 0 else seed})
    for term in cfg.error_terms:
        for seed in range(cfg.sensitivity_seeds):
            cells.append({"top": TOP_STIFFNESS, "scale": float(cfg.error_scale), "seed": seed, "term": term,
                          "collection_seed": seed})
    return cells


def sensitivity(run, cfg, train: list[dict]) -> list[dict]:
    """Held-out accuracy per cell of :func:`sensitivity_cells`, each on its own collection at
    ``sensitivity_spacing_mm``; the cell of the primary scene and ``error_scale`` reuses the
    primary collections of its seeds, subsampled (the same sessions). Returns the cells with
    ``accuracy``, ``metrics``, ``heldout_true`` (held out, by the true labels), ``transfer``
    (accuracy on the next seed's collection of the cell, by its true labels; NaN with one seed
    and at 0x, where every session is the same) and ``tilt_std`` (2,) [rad] (the std of the
    tool tilt measured at the cell's presses)."""
    fn = run.memory.cache(collect_dataset, ignore=["n_jobs", "progress"])
    half, spacing = cfg.grid_half_range_mm * MM, cfg.sensitivity_spacing_mm * MM
    cells = sensitivity_cells(cfg)
    data = {}
    for c in cells:
        key = (c["top"], c["scale"], c["term"], c["collection_seed"])
        if key in data:
            continue
        primary = c["top"] == TOP_STIFFNESS and c["scale"] == cfg.error_scale and c["term"] is None
        if primary and c["collection_seed"] < len(train):
            data[key] = subsample(train[c["collection_seed"]], spacing)
        else:
            errors = cfg.errors(c["scale"]) if c["term"] is None else cfg.errors(c["scale"]).only(c["term"])
            data[key] = subsample(fn(c["collection_seed"], half, spacing, cfg.press(), cfg.scene(c["top"]),
                                     errors=errors, n_jobs=cfg.n_jobs), spacing)
    calls, tilts = [], []
    for c in cells:
        own = data[(c["top"], c["scale"], c["term"], c["collection_seed"])]
        other = None
        if c["scale"] > 0 and cfg.sensitivity_seeds > 1:  # at 0x every session is the same collection
            nxt = data[(c["top"], c["scale"], c["term"], (c["seed"] + 1) % cfg.sensitivity_seeds)]
            other = (nxt["dataset"].features, true_labels(nxt))
        calls.append({"seed": c["seed"], "dataset": own["dataset"], "own_true": true_labels(own), "other": other})
        tilts.append(own["tilt_measured"].std(axis=0))
    results = run.map_calls(run.cached(cell_fit), calls, desc="sensitivity cells")
    return [{**c, **r, "tilt_std": t} for c, r, t in zip(cells, results, tilts)]


def paper_grid(run, cfg) -> dict | None:
    """One collection on the paper's grid (``paper_grid_spacing_mm``; seed 0's session, the error
    model at ``error_scale``) and seed 0's classifier on it with its learning curve (sizes
    ``paper_grid_curve_sizes`` below its whole training split), cached; the dataset is saved as
    ``01_search_mlp_dataset_paper_grid.npz``. None if ``paper_grid_spacing_mm`` is 0."""
    if cfg.paper_grid_spacing_mm == 0:
        return None
    fn = run.memory.cache(collect_dataset, ignore=["n_jobs", "progress"])
    col = fn(0, cfg.grid_half_range_mm * MM, cfg.paper_grid_spacing_mm * MM, cfg.press(), cfg.scene(),
             errors=cfg.errors(), n_jobs=cfg.n_jobs)
    col["dataset"].save(run.data_path("01_search_mlp_dataset_paper_grid.npz"))
    fit = run.cached(curve_fit)(0, col["dataset"], list(cfg.paper_grid_curve_sizes))
    return {"collection": col, **fit}


def curve_fit(seed: int, dataset: dm.DirectionDataset, sizes: list[int]) -> dict:
    """The classifier of ``seed`` on ``dataset``, its held-out metrics and its learning curve at
    the ``sizes`` below its whole training split (``{"sizes", "accuracy"}``, the last entry the
    whole split)."""
    model = dm.train_direction_mlp(dataset, seed=seed)
    return {"metrics": dm.evaluate(model, dataset, split="test"), "curve": dm.curve_below_split(model, dataset, sizes)}


def cell_fit(seed: int, dataset: dm.DirectionDataset, own_true: np.ndarray, other: tuple | None) -> dict:
    """One cell of the sensitivity table: the classifier of ``seed``, its held-out metrics, its
    held-out accuracy by the *true* labels of its presses (``own_true``, one per sample) and
    its accuracy on ``other`` (features, true labels; None: NaN)."""
    model = dm.train_direction_mlp(dataset, seed=seed)
    transfer = (float(np.mean(model.predict_features(other[0]) == other[1])) if other is not None
                else float("nan"))
    metrics = dm.evaluate(model, dataset, split="test")
    return {"accuracy": metrics.accuracy, "metrics": metrics, "transfer": transfer,
            "heldout_true": heldout_true_accuracy(model, dataset, own_true)}


def heldout_true_accuracy(model: dm.DirectionModel, dataset: dm.DirectionDataset, true: np.ndarray) -> float:
    """Accuracy on ``model``'s held-out split scored by the presses' *true* labels ``true``
    (one per sample of ``dataset``; :func:`peginhole.control.collection.true_labels`) instead of
    the labels of the commanded offsets it was trained on: with the score on another session
    by its true labels, it separates what the centre error costs the score from what does not
    carry to another session."""
    test = model.test_index
    return float(np.mean(model.predict_features(dataset.features[test]) == np.asarray(true)[test]))


def score_rows(results: list[dict], train: list[dict]) -> list[dict]:
    """Per seed: held-out accuracy by the commanded labels (Table 1's), by the true labels, and
    on the next seed's collection by its true labels."""
    rows = []
    for r, col in zip(results, train):
        row = {"seed": r["seed"], "held-out, commanded labels": r["metrics"].accuracy,
               "held-out, true labels": heldout_true_accuracy(r["model"], col["dataset"], true_labels(col))}
        row["next session, true labels"] = r["transfer"].accuracy if r["transfer"] is not None else float("nan")
        rows.append(row)
    return rows


def _ci_text(values) -> str:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "n/a"
    m, h = stats.mean_halfwidth(v[:, None])
    return f"{m[0]:.3f}" if not np.isfinite(h[0]) else f"{m[0]:.3f} ± {h[0]:.3f}"


def sensitivity_table(cells: list[dict], paper_accuracy: float, *, what: str = "accuracy") -> list[dict]:
    """Rows per plate top, columns per error scale: the mean of ``what`` (``accuracy``: held out;
    ``heldout_true``: held out, scored by the true labels; ``transfer``: on the next seed's
    collection) ± 95% CI half-width over the cell's seeds, beside the paper's accuracy."""
    cells = [c for c in cells if c["term"] is None]
    tops = list(dict.fromkeys(c["top"] for c in cells))
    scales = list(dict.fromkeys(c["scale"] for c in cells))
    rows = []
    for top in tops:
        row = {"plate top [N/m per point]": "rigid" if top == 0 else f"{top:.0e}"}
        for scale in scales:
            row[f"{scale:g}x"] = _ci_text([c[what] for c in cells if c["top"] == top and c["scale"] == scale])
        row["paper"] = f"{paper_accuracy:.2f}"
        rows.append(row)
    return rows


def term_rows(cells: list[dict]) -> list[dict]:
    """Each error term alone (the ``term`` cells of :func:`sensitivity_cells`) beside the ideal
    measurement (0x) and the whole model at the same scale, on the compliant top: held-out
    accuracy, held out by the true labels and on the next seed's collection, mean ± 95% CI over
    seeds."""
    cells = [c for c in cells if c["top"] == TOP_STIFFNESS]
    terms = [c for c in cells if c["term"] is not None]
    if not terms:
        return []
    scale = terms[0]["scale"]
    groups = [("none (0x)", [c for c in cells if c["term"] is None and c["scale"] == 0])]
    groups += [(f"{t} alone", [c for c in terms if c["term"] == t]) for t in dict.fromkeys(c["term"] for c in terms)]
    groups.append((f"all ({scale:g}x)", [c for c in cells if c["term"] is None and c["scale"] == scale]))
    return [{"error terms": name, "held-out accuracy": _ci_text([c["accuracy"] for c in sel]),
             "held out, true labels": _ci_text([c["heldout_true"] for c in sel]),
             "next session, true labels": _ci_text([c["transfer"] for c in sel])}
            for name, sel in groups if sel]


def worst_label_rows(cells: list[dict]) -> list[dict]:
    """Per plate top and scale: the recall of each move, mean over seeds (which label the
    simulated arm gets wrong), and the std of the tool tilt measured at the presses (at 0x no
    tilt is drawn: what the contact alone makes)."""
    out = []
    cells = [c for c in cells if c["term"] is None]
    for top in dict.fromkeys(c["top"] for c in cells):
        for scale in dict.fromkeys(c["scale"] for c in cells):
            sel = [c["metrics"] for c in cells if c["top"] == top and c["scale"] == scale]
            rec = np.mean([m.recall for m in sel], axis=0)
            tilt = np.mean([c["tilt_std"] for c in cells if c["top"] == top and c["scale"] == scale], axis=0)
            out.append({"plate top": "rigid" if top == 0 else f"{top:.0e}", "scale": f"{scale:g}x",
                        **{f"recall {n}": float(r) for n, r in zip(dm.LABEL_NAMES, rec)},
                        "lowest": dm.LABEL_NAMES[int(np.argmin(rec))],
                        "tilt measured, std x, y [rad]": f"{tilt[0]:.1e}, {tilt[1]:.1e}"})
    return out


# ----------------------------------------------------------------------------- the error model in the notebook
def tilt_check(cfg, offset_mm=(5.0, 5.0), repeatability: float = 0.1 * MM) -> dict:
    """The per-press tilt the arm's repeatability gives at a press of the search scene (ideal
    sensor): :func:`tilt_from_repeatability` on the Panda's flange Jacobian at the pressed
    posture, beside the model's constants [rad]."""
    env = cfg.scene()(sensor=None)
    try:
        ForceLoop(env, cfg.press()).touch_down(np.asarray(offset_mm, float) * MM, seed=0)
        _, _, J = PandaKinematics(0.0).jacobian(env.sim.joint_positions())
    finally:
        env.close()
    std = tilt_from_repeatability(J, repeatability, np.random.default_rng(0))
    model = MeasurementErrors()
    return {"from the Jacobian, about x [rad]": float(std[0]), "about y [rad]": float(std[1]),
            "the model's, about x [rad]": model.tilt_x_rad, "about y [rad] ": model.tilt_y_rad}


def curve_rows(results: list[dict]) -> list[dict]:
    """The learning curve: held-out accuracy per training-set size, mean ± 95% CI over seeds."""
    sizes = results[0]["curve"]["sizes"]
    acc = np.array([r["curve"]["accuracy"] for r in results])
    return [{"training samples": n, "held-out accuracy": _ci_text(acc[:, i])} for i, n in enumerate(sizes)]
