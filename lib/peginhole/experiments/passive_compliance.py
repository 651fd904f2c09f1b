"""Notebook 04 (paper 002, passive compliance): its parameters and the thin composition
functions it calls. Mechanisms live in :mod:`peginhole.sim.planar`, the task in
:mod:`peginhole.sim.planar_task`, the learner in :mod:`peginhole.control.insertion_pg` and the
rule that chose its setting in :mod:`peginhole.control.pg_tuning`; this module only wires them
into the paper's tables.

One learning seed trains every condition of Tables II-IV and Fig. 8 at once (all arms in one
simulator, sharing each trial's start and perturbation draws: :func:`train_and_evaluate_seed`),
then evaluates each learned policy in the same 50 tests; the notebook maps that over seeds and
reads the tables off the result.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from peginhole.config import NotebookConfig, ParameterError, bounded
from peginhole.control import insertion_pg as L
from peginhole.control import pg_tuning
from peginhole.ledger import paper_value
from peginhole.seeding import seed_everything
from peginhole.sim import planar, planar_task
from peginhole.sim.planar_render import render_arm
from peginhole.tables import markdown_table

# the paper's numbers, read from the claim ledger (data/paper_claims.yaml): plot annotations
PAPER_TABLE2 = {s: paper_value(f"p3.table2.success_{s:g}x") for s in (1.0, 2.0, 3.0, 4.0, 8.0)}
PAPER_TABLE3 = {(sig, s): paper_value(f"p3.table3.success_sigma{sig:g}_{s:g}x".replace("0.", "0"))
                for sig, s in ((0.01, 1.0), (0.01, 2.0), (0.01, 3.0), (0.01, 4.0),
                               (0.02, 1.0), (0.02, 2.0), (0.04, 1.0), (0.04, 2.0))}
PAPER_TABLE4 = {s: paper_value(f"p3.table4.success_10hz_{s:g}x") for s in (1.0, 2.0, 3.0)}
PAPER_NOISE_ERRORS = {"position [mm]": paper_value("p3.sec5b.noise_position_error"),
                      "angle [deg]": paper_value("p3.sec5b.noise_angle_error"),
                      "force [Nm]": paper_value("p3.sec5b.noise_force_error")}
SMALL_GAP_HOLE = 0.0405  # [m] 40 mm peg in a 40.5 mm hole: the 0.5 mm gap of Section V-A
STUDY_PREFIXES = ("sum/", "exact/", "start/")
"""conditions of the open-choice studies (run on the first ``study_seeds`` seeds only)"""
HAND_START = "hand/"
"""conditions whose name contains this start from the clipped hand policy instead of w = 0"""


@dataclass
class Config(NotebookConfig):
    """Parameters of notebook 04 (mirrors its ``parameters`` cell)."""

    seeds: int = bounded(10, 1, 50)
    """independent learning seeds (0, 1, ..., seeds-1) of the paper's contact model"""
    model_seeds: int = bounded(5, 1, 50)
    """seeds of the other contact models (their Table II-IV rows); at most ``seeds``"""
    study_seeds: int = bounded(5, 1, 50)
    """seeds of the open-choice studies (E as a plain sum, exact nominal encoders, start range)"""
    tuning_seeds: list[int] = bounded([1000, 1001, 1002, 1003], 0, 2**31)
    """seeds of the tuning rule (docs/passive_compliance.md), disjoint from the reported ones"""
    trials: int = bounded(300, 2, 5000)
    """learning trials (updates) per seed and condition (paper: 300)"""
    duration: float = bounded(2.0, 0.1, 10.0)
    """length of one trial [s] (paper: 2 s)"""
    tests: int = bounded(50, 1, 500)
    """evaluation rollouts per learned policy (paper: 50)"""
    stiffness: list[float] = bounded([1.0, 2.0, 3.0, 4.0, 8.0, 100.0], 0.1, 1000.0)
    """spring multipliers of Table II and Fig. 8 (noise-free, 0.01 s control)"""
    noise_levels: list[float] = bounded([0.01, 0.02, 0.04], 0.0, 0.2)
    """encoder noise sigma_n [rad] of Table III"""
    noise_stiffness: list[float] = bounded([1.0, 2.0, 3.0, 4.0], 0.1, 1000.0)
    """spring multipliers of Table III (all run at every noise level)"""
    slow_period: float = bounded(0.1, 0.01, 0.5)
    """control period [s] of Table IV (paper: 0.1 s)"""
    slow_stiffness: list[float] = bounded([1.0, 2.0, 3.0], 0.1, 1000.0)
    """spring multipliers of Table IV"""
    learner_noise: float = bounded(0.1, 1e-4, 10.0)
    """frozen learner: perturbation std s [N] of w_x, w_y (w_theta: s times the peg length)"""
    learner_step: float = bounded(0.012, 1e-6, 100.0)
    """frozen learner: step h of w_x, w_y [N^2 per unit of cost] (w_theta: h times the peg length squared)"""
    learner_rollouts: int = bounded(4, 1, 16)
    """frozen learner: perturbed rollouts per trial K"""
    learner_antithetic: bool = True
    """frozen learner: the perturbed rollouts come in pairs Z, -Z"""
    learner_half_life: float = bounded(0.0, 0.0, 1e4)
    """frozen learner: [trials] the step decays as eta / (1 + t / half_life), 0: constant"""
    paper_sigma_z: list[float] = bounded([0.2, 0.2, 0.002], 1e-6, 100.0)
    """first reading (variant arm): std of Z on (w_x [N], w_y [N], w_theta [Nm])"""
    paper_alpha: float = bounded(0.6, 1e-6, 100.0)
    """first reading (variant arm): the step is alpha diag(sigma_z^2), one perturbed rollout, constant step"""
    tune_noises: list[float] = bounded([0.1, 0.2, 0.4], 1e-4, 10.0)
    """tuning rule, stage A: noises s [N]"""
    tune_steps: list[float] = bounded([0.006, 0.012, 0.024, 0.048, 0.096], 1e-6, 100.0)
    """tuning rule, stage A: steps h"""
    tune_estimators: list[str] = bounded(["2 rollouts", "±Z pair", "4 rollouts", "2 ±Z pairs"],
                                         choices=tuple(pg_tuning.ESTIMATORS))
    """tuning rule, stage B: estimators (perturbed rollouts per trial, antithetic or not)"""
    tune_step_factors: list[float] = bounded([1.0, 2.0, 4.0], 1e-3, 1e3)
    """tuning rule, stages B and C: multiples of the incumbent's step"""
    tune_half_lives: list[float] = bounded([50.0, 150.0], 1.0, 1e4)
    """tuning rule, stage C: half-lives [trials] of the decaying step"""
    own_step_factors: list[float] = bounded([0.25, 0.5, 1.0, 2.0, 4.0], 1e-3, 1e3)
    """multiples of the frozen step tried at every Table II stiffness (its own best step)"""
    w_max: list[float] = bounded([5.0, 5.0, 0.1], 1e-3, 1000.0)
    """bounds on |w_x| [N], |w_y| [N], |w_theta| [Nm] (actuator limit; w is clipped)"""
    c1: float = bounded(100.0, 0.0, 1e6)
    """C1, weight of the squared position error [1/m^2]"""
    c2: float = bounded(0.1, 0.0, 1e6)
    """C2, weight of the spring-torque term [1/Nm]"""
    gamma: float = bounded(3.0, 0.0, 1e4)
    """Gamma, spring-torque threshold of the force term [Nm]"""
    contact_models: list[str] = bounded(["penalty", "impulse"], choices=("penalty", "impulse"))
    """contact models run side by side: penalty (the paper's virtual spring, RK4) and impulse (pymunk, restitution 0.5)"""
    contact_stiffness: float = bounded(1.0e5, 1e3, 3e5)
    """K_c, stiffness of the penalty contact's virtual spring [N/m] (paper: unstated)"""
    push_force: float = bounded(5.0, 0.1, 50.0)
    """downward push of the hole-edge test [N] (5 N: the bound on w_y)"""
    ease_scales: list[float] = bounded([0.1, 0.2, 0.4], 0.0, 10.0)
    """random perturbations of the hand policy: std per node as a fraction of w_max"""
    ease_samples: int = bounded(20, 1, 1000)
    """perturbed hand policies per scale and stiffness (each in ``tests`` tests)"""
    dt_factors: list[float] = bounded([1.0, 0.5, 0.25], 0.05, 1.0)
    """physics steps of the step-halving test, as fractions of the paper's 1 ms"""
    sensitivity_start_dx: float = bounded(0.01, 0.0, 0.07)
    """half-width of the start deviation in x of the start-range study [m] (main runs: 0.04)"""
    render_gif: bool = True
    """write animated GIFs of a learned insertion from each side"""

    # every stage, claim, table and figure of the full run (no GIF: its writer has a unit test), on one
    # tuning seed with few candidates per choice: 10 trials (the fewest at which Fig. 5's last two
    # 5-trial windows do not overlap) of 0.8 s (the hand policy still inserts in half or more of its
    # tests at every stiffness), 2 tests; the open-choice studies on seed 0 only
    QUICK: ClassVar[dict[str, Any]] = {"seeds": 2, "model_seeds": 2, "study_seeds": 1, "tuning_seeds": [1000],
                                       "trials": 10, "duration": 0.8, "tests": 2,
                                       "ease_scales": [0.2], "ease_samples": 1, "dt_factors": [1.0, 0.5],
                                       "tune_noises": [0.1], "tune_steps": [0.006, 0.012],
                                       "tune_estimators": ["±Z pair", "2 ±Z pairs"], "tune_step_factors": [1.0, 2.0],
                                       "tune_half_lives": [50.0], "own_step_factors": [0.5, 1.0],
                                       "render_gif": False}

    def check(self) -> None:
        if len(self.paper_sigma_z) != 3 or len(self.w_max) != 3:
            raise ParameterError("paper_sigma_z and w_max need three values (x, y, theta)")
        steps = self.slow_period / planar_task.BASE_PERIOD
        if abs(steps - round(steps)) > 1e-9:
            raise ParameterError(f"slow_period = {self.slow_period!r} must be a multiple of 0.01 s")
        if 1.0 not in self.stiffness:
            raise ParameterError("stiffness must include 1.0 (the original arm)")
        if 1.0 not in self.own_step_factors:
            raise ParameterError("own_step_factors must include 1.0 (the frozen step)")
        if 1.0 not in self.dt_factors:
            raise ParameterError("dt_factors must include 1.0 (the paper's 1 kHz)")
        if self.model_seeds > self.seeds or self.study_seeds > self.seeds:
            raise ParameterError(f"model_seeds = {self.model_seeds} and study_seeds = {self.study_seeds} "
                                 f"must not exceed seeds = {self.seeds}")
        if self.learner_antithetic and self.learner_rollouts % 2:
            raise ParameterError(f"learner_rollouts = {self.learner_rollouts} must be even with learner_antithetic")
        bad = [m for m in self.contact_models if m not in planar_task.CONTACT_MODELS]
        if bad or not self.contact_models or len(set(self.contact_models)) != len(self.contact_models):
            raise ParameterError(f"contact_models = {self.contact_models!r}: distinct entries of "
                                 f"{planar_task.CONTACT_MODELS}")

    # ---------------------------------------------------------------- derived
    def settings(self, contact: str = "penalty") -> planar_task.Settings:
        return planar_task.Settings(duration=self.duration, w_max=tuple(self.w_max), c1=self.c1, c2=self.c2,
                                    gamma=self.gamma, contact=contact, contact_stiffness=self.contact_stiffness)

    def rule(self) -> pg_tuning.Rule:
        """The tuning rule with this notebook's candidate sets."""
        return pg_tuning.Rule(noises=tuple(self.tune_noises), steps=tuple(self.tune_steps),
                              estimators=tuple(self.tune_estimators), step_factors=tuple(self.tune_step_factors),
                              half_lives=tuple(self.tune_half_lives))

    def learner(self) -> L.Learner:
        """The frozen learner of every reported run."""
        return L.Learner.scaled(self.rule().scale, self.learner_noise, self.learner_step,
                                rollouts=self.learner_rollouts, antithetic=self.learner_antithetic,
                                half_life=self.learner_half_life)

    def paper_learner(self) -> L.Learner:
        """The first reading of the paper (variant arm): eta = alpha sigma^2, K = 1, constant."""
        return L.Learner.coupled(tuple(self.paper_sigma_z), self.paper_alpha)

    def conditions(self, studies: bool = True, own_steps: dict[float, float] | None = None) -> dict[str, L.Condition]:
        """Every learning condition, keyed ``table2/4x``, ``table3/0.02/2x``, ``table4/3x`` (the
        frozen learner); ``paper/table2/4x`` (the first reading); ``hand/1x`` and
        ``paper/hand/1x`` (from the clipped hand policy); ``own/table2/4x`` (each stiffness at
        its own step multiple ``own_steps[s]``, where that is not 1); with ``studies`` also
        ``sum/table4/2x`` (E as the paper's plain sum), ``exact/table3/0.01/2x`` (the nominal
        rollout with exact encoders) and ``start/4x`` (start range +-sensitivity_start_dx in x)."""
        frozen, paper = self.learner(), self.paper_learner()
        out = {f"table2/{_x(s)}": L.Condition(s, learner=frozen) for s in self.stiffness}
        for sig in self.noise_levels:
            for s in self.noise_stiffness:
                out[f"table3/{sig:g}/{_x(s)}"] = L.Condition(s, noise_sigma=sig, learner=frozen)
        for s in self.slow_stiffness:
            out[f"table4/{_x(s)}"] = L.Condition(s, control_period=self.slow_period, learner=frozen)
        for s in self.stiffness:
            out[f"paper/table2/{_x(s)}"] = L.Condition(s, learner=paper)
        out[f"{HAND_START}1x"] = L.Condition(1.0, learner=frozen)
        out[f"paper/{HAND_START}1x"] = L.Condition(1.0, learner=paper)
        for s, f in (own_steps or {}).items():
            if f != 1.0:
                lr = dataclasses.replace(frozen, step=tuple(f * np.asarray(frozen.step)))
                out[f"own/table2/{_x(s)}"] = L.Condition(s, learner=lr)
        if studies:
            for s in self.slow_stiffness:
                out[f"sum/table4/{_x(s)}"] = L.Condition(s, control_period=self.slow_period, cost="sum", learner=frozen)
            for sig in self.noise_levels:
                for s in self.noise_stiffness:
                    out[f"exact/table3/{sig:g}/{_x(s)}"] = L.Condition(s, noise_sigma=sig, nominal_noise=False,
                                                                       learner=frozen)
            for s in (1.0, 4.0):
                out[f"start/{_x(s)}"] = L.Condition(s, start_dx=self.sensitivity_start_dx, learner=frozen)
        return out

    def models(self, own_steps: dict[float, float] | None = None) -> dict[str, tuple[planar_task.Settings, dict]]:
        """Per contact model its settings and conditions: the first model (the paper's
        contact by default) runs everything; the others run the Table II-IV conditions."""
        out = {}
        for i, m in enumerate(self.contact_models):
            conds = self.conditions(studies=i == 0, own_steps=own_steps if i == 0 else None)
            if i > 0:
                conds = {k: c for k, c in conds.items() if k.startswith(("table2/", "table3/", "table4/"))}
            out[m] = (self.settings(m), conds)
        return out


def _x(s: float) -> str:
    return f"{s:g}x"


# ---------------------------------------------------------------- one seed
def train_and_evaluate_seed(seed: int, models: dict, trials: int, tests: int, *, study_seeds: int = 50,
                            model_seeds: int = 50, snapshot_every: int = 15,
                            track: tuple[str, ...] = ("table2/1x", "paper/table2/1x")) -> dict[str, dict[str, Any]]:
    """For each contact model (``models[name] = (settings, conditions)``): Algorithm 1 for
    every condition, then ``tests`` evaluations of each learned policy from random starts
    (the same starts for every model and condition), plus the 1x policies in the 0.5 mm gap.
    Models after the first run only for ``seed < model_seeds``, the open-choice studies only
    for ``seed < study_seeds``. Conditions named ``hand/...`` start from the clipped hand policy.

    Returns, per model, plain arrays keyed by condition: learning ``curves`` (trials,),
    learned ``W``, ``visits`` and node ``steps``, test ``success`` (tests,) and ``test_cost``,
    the noise measurements of the tests, and for the ``track`` conditions the ``distance`` to
    the clipped hand policy per component every ``snapshot_every`` trials
    (:func:`distance_to_hand`).
    """
    seed_everything(seed)
    out = {}
    for i, (model, (settings, conditions)) in enumerate(models.items()):
        if i > 0 and seed >= model_seeds:
            continue
        if seed >= study_seeds:
            conditions = {k: c for k, c in conditions.items() if not k.startswith(STUDY_PREFIXES)}
        rng = np.random.default_rng([seed, 0, i])  # learning: starts, perturbations, encoder noise
        names, conds = list(conditions), list(conditions.values())
        hand = L.hand_policy(w_max=settings.w_max)
        W0 = np.stack([hand if HAND_START in n else np.zeros_like(hand) for n in names])
        result = L.train(conds, settings, trials, rng, W0=W0, snapshot_every=snapshot_every)
        starts = planar_task.sample_starts(np.random.default_rng([seed, 1]), tests, settings)
        test_rng = np.random.default_rng([seed, 1, i])  # the tests' encoder noise
        # evaluate every condition as learned; 'exact/', 'sum/' and 'start/' arms are scored like the main ones
        eval_conds = [L.Condition(c.stiffness, noise_sigma=c.noise_sigma, control_period=c.control_period)
                      for c in conds]
        ev = L.evaluate(result.W, eval_conds, settings, tests, test_rng, starts=starts, record=True)
        ones = [n for n in ("table2/1x", "paper/table2/1x") if n in names]
        gap = L.evaluate(result.W[[names.index(n) for n in ones]], [L.Condition(1.0)] * len(ones), settings, tests,
                         test_rng, starts=starts, hole_width=SMALL_GAP_HOLE)
        weight = hand_visits(settings)
        C = len(conds)
        shape = (C, tests)
        pos_err = np.linalg.norm(ev.sensed[..., :2] - ev.poses[..., :2], axis=-1).reshape(C, tests, -1)
        ang_err = np.abs(ev.sensed[..., 2] - ev.poses[..., 2]).reshape(C, tests, -1)
        force_err = np.abs(ev.force[..., 1] - ev.force[..., 0]).reshape(C, tests, -1)
        out[model] = {
            "names": names,
            "curves": dict(zip(names, result.curves)),
            "train_success": dict(zip(names, result.success)),
            "W": dict(zip(names, result.W)),
            "visits": dict(zip(names, result.visits)),
            "steps": dict(zip(names, result.steps)),
            "success": dict(zip(names, ev.success.reshape(shape))),
            "test_cost": dict(zip(names, ev.cost.reshape(shape))),
            "gap_success": dict(zip(ones, gap.success.reshape(len(ones), tests))),
            "distance": {n: distance_to_hand(result.snapshots[:, names.index(n)], hand, weight)
                         for n in track if n in names},
            "snapshot_trials": result.snapshot_trials,
            "max_errors": {n: {"position [mm]": 1000 * pos_err[j].max(),
                               "angle [deg]": math.degrees(ang_err[j].max()),
                               "force [Nm]": force_err[j].max()} for j, n in enumerate(names)},
        }
    return out


def hand_visits(settings: planar_task.Settings, tests: int = 50) -> np.ndarray:
    """(n_nodes,) summed interpolation weight of each node over the clipped hand policy's
    rollouts at 1x from fixed starts: where the task goes when it is solved."""
    W = L.hand_policy(w_max=settings.w_max)
    r = L.evaluate(W[None], [L.Condition(1.0)], settings, tests, np.random.default_rng([0, 2]), record=True)
    return r.visits.sum(axis=0)


def distance_to_hand(W: np.ndarray, hand: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Per component, the RMS difference of ``W`` (``(..., n_nodes, 3)``) from ``hand`` over the
    nodes, weighted by ``weight`` (the hand policy's own visits): ``(..., 3)`` in N, N, Nm."""
    w = np.asarray(weight, dtype=float)
    return np.sqrt(np.einsum("n,...nk->...k", w, (np.asarray(W) - hand) ** 2) / w.sum())


# ---------------------------------------------------------------- the tuning rule
def tuning_stage(run, stage: dict[str, L.Learner], cfg: Config, settings: planar_task.Settings,
                 condition: L.Condition = L.Condition(1.0)) -> tuple[dict[str, float], list[dict[str, float]]]:
    """Score every learner of one stage on the tuning seeds (cached, seeds in parallel):
    the mean over seeds and the per-seed scores."""
    fn = run.cached(pg_tuning.score_seed)
    per = run.map_seeds(fn, list(cfg.tuning_seeds), desc="tuning seeds", learners=stage, settings=settings,
                        trials=cfg.trials, tests=cfg.tests, condition=condition)
    return pg_tuning.mean_scores(per), per


def run_tuning_rule(run, cfg: Config, settings: planar_task.Settings) -> dict[str, Any]:
    """Stages A, B and C of the rule on the 1x arm; returns each stage's candidates, scores
    and choice, and the chosen learner."""
    rule = cfg.rule()
    out, inc, inc_score = {}, None, None
    for name in ("A", "B", "C"):
        stage = {"A": lambda: pg_tuning.stage_a(rule), "B": lambda: pg_tuning.stage_b(rule, inc),
                 "C": lambda: pg_tuning.stage_c(rule, inc)}[name]()
        scores, per = tuning_stage(run, stage, cfg, settings)
        pick = pg_tuning.choose(scores, stage, rule, None if inc is None else (pg_tuning.label(inc), inc_score))
        if pick in stage:
            inc, inc_score = stage[pick], scores[pick]
        out[name] = {"learners": stage, "scores": scores, "per_seed": per, "choice": pg_tuning.label(inc),
                     "score": inc_score}
    out["learner"] = inc
    return out


def own_step_choice(run, cfg: Config, settings: planar_task.Settings) -> dict[str, Any]:
    """Each Table II stiffness with the frozen learner at ``own_step_factors`` times its step,
    on the tuning seeds; per stiffness the factor :func:`pg_tuning.choose` picks (ties to the
    smaller step). Returns ``scores[s][factor]`` and ``factor[s]``."""
    frozen = cfg.learner()
    rule = cfg.rule()
    scores, factor = {}, {}
    fn = run.cached(own_step_seed)
    per = run.map_seeds(fn, list(cfg.tuning_seeds), desc="own-step seeds", learner=frozen,
                        stiffness=tuple(cfg.stiffness), factors=tuple(cfg.own_step_factors), settings=settings,
                        trials=cfg.trials, tests=cfg.tests)
    for s in cfg.stiffness:
        lrs = {f"{f:g}": dataclasses.replace(frozen, step=tuple(f * np.asarray(frozen.step))) for f in cfg.own_step_factors}
        sc = {k: float(np.mean([p[s][k] for p in per])) for k in lrs}
        scores[s] = sc
        factor[s] = float(pg_tuning.choose(sc, lrs, rule))
    return {"scores": scores, "factor": factor}


def own_step_seed(seed: int, learner: L.Learner, stiffness: tuple[float, ...], factors: tuple[float, ...],
                  settings: planar_task.Settings, trials: int, tests: int) -> dict[float, dict[str, float]]:
    """Success in ``tests`` tests after ``trials`` trials of every stiffness x step factor (one
    batch, shared starts and perturbations): ``out[s][f"{factor:g}"]``."""
    keys = [(s, f) for s in stiffness for f in factors]
    conds = [L.Condition(s, learner=dataclasses.replace(learner, step=tuple(f * np.asarray(learner.step))))
             for s, f in keys]
    result = L.train(conds, settings, trials, np.random.default_rng([seed, 0, 0]))
    starts = planar_task.sample_starts(np.random.default_rng([seed, 1]), tests, settings)
    ev = L.evaluate(result.W, [L.Condition(s) for s, _ in keys], settings, tests,
                    np.random.default_rng([seed, 1, 0]), starts=starts)
    ok = ev.success.reshape(len(keys), tests).mean(axis=1)
    out: dict[float, dict[str, float]] = {s: {} for s in stiffness}
    for (s, f), v in zip(keys, ok):
        out[s][f"{f:g}"] = float(v)
    return out


# ---------------------------------------------------------------- tables and claim tests
def per_seed(results: list[dict], key: str, name: str) -> np.ndarray:
    """``results[s][key][name]`` stacked over seeds."""
    return np.array([r[key][name] for r in results])


def success_rates(results: list[dict], name: str) -> np.ndarray:
    """Per-seed test success ratio of one condition."""
    return per_seed(results, "success", name).mean(axis=1)


def falls(curve: np.ndarray, window: int) -> bool:
    """Fig. 5, "decreases": the mean cost of the last ``window`` trials is below half that of
    the first ``window``."""
    return bool(curve[-window:].mean() < 0.5 * curve[:window].mean())


def settles(curve: np.ndarray, window: int) -> bool:
    """Fig. 5, "settles": the last two windows of trials differ in mean cost by less than 10%
    of the first window's (a flat tail, wherever it lies)."""
    first, last, prev = curve[:window].mean(), curve[-window:].mean(), curve[-2 * window:-window].mean()
    return bool(abs(last - prev) < 0.1 * first)


def converged(curve: np.ndarray, window: int) -> bool:
    """The learning-curve test of Fig. 5 (stated in the notebook): it falls below half and settles."""
    return falls(curve, window) and settles(curve, window)


def trials_to_fraction(curve: np.ndarray, fraction: float, smooth: int = 10) -> int:
    """First trial at which the running mean (``smooth`` trials) of the cost falls to
    ``fraction`` of its first value; ``len(curve)`` if it never does (Fig. 8 test)."""
    k = np.ones(smooth) / smooth
    run = np.convolve(curve, k, mode="valid")
    below = np.nonzero(run <= fraction * run[0])[0]
    return int(below[0] + smooth - 1) if below.size else len(curve)


def weight_signs(W: np.ndarray, steps: np.ndarray, grid=None, min_steps: float = 50.0) -> dict:
    """Fig. 6: among the nodes that took part in at least ``min_steps`` control steps of
    training, the share of their steps at nodes whose learned weight has the paper's sign --
    ``w_x`` towards the hole (theta = 0 plane, x != 0), ``w_y`` down (theta = 0 plane),
    ``w_theta`` towards upright (theta != 0) -- and ``wy_all_down``: every such node's ``w_y``
    is downward (the paper's "always")."""
    grid = grid or L.paper_grid()
    pts = grid.node_points()
    seen = steps >= min_steps
    plane = np.isclose(pts[:, 2], 0.0)
    fx = seen & plane & ~np.isclose(pts[:, 0], 0.0)
    ft = seen & ~np.isclose(pts[:, 2], 0.0)
    fy = seen & plane

    def share(mask, ok):
        return float(steps[mask & ok].sum() / steps[mask].sum()) if mask.any() else float("nan")

    return {"wx_to_hole": share(fx, np.sign(W[:, 0]) == -np.sign(pts[:, 0])),
            "wy_down": share(fy, W[:, 1] < 0),
            "wy_all_down": bool(fy.any() and np.all(W[fy, 1] < 0)),
            "wtheta_upright": share(ft, np.sign(W[:, 2]) == -np.sign(pts[:, 2])),
            "n_nodes": {"x": int(fx.sum()), "y": int(fy.sum()), "theta": int(ft.sum())}}


def approach_rollouts(W: np.ndarray, settings: planar_task.Settings, *, offsets=(0.03, -0.03), n: int = 3,
                      seed: int = 0) -> dict[str, L.Rollout]:
    """Noise-free rollouts of one learned 1x policy from the right (+x) and the left (-x) of
    the hole, ``n`` each at heights spread around the estimated start (Fig. 7)."""
    out = {}
    for side, dx in zip(("right", "left"), offsets):
        starts = np.array([[dx, settings.start[1] + dy, 0.0] for dy in np.linspace(-0.01, 0.01, n)])
        out[side] = L.evaluate(W[None], [L.Condition(1.0)], settings, n,
                               np.random.default_rng(seed), starts=starts, record=True)
    return out


def clockwise_before_insertion(r: L.Rollout) -> np.ndarray:
    """Per rollout: the largest clockwise peg rotation [deg] before the peg is in the hole
    (its bottom below the mouth), i.e. ``max(-tilt)`` over that part of the path."""
    out = []
    for pose in r.poses:
        inside = np.nonzero(pose[:, 1] < 0.0)[0]
        end = inside[0] if inside.size else len(pose)
        out.append(math.degrees(max(0.0, (-pose[: max(end, 1), 2]).max())))
    return np.array(out)


def gravity_deflection_mm() -> float:
    """Tip deflection of the horizontally stretched arm under gravity [mm] (Section III-A)."""
    return 1000 * planar.gravity_tip_deflection()


def insertion_frames(r: L.Rollout, index: int = 0, label: str = "", every: int = 2) -> list:
    """RGB frames of one recorded rollout for a GIF."""
    return [render_arm(th, label=f"{label}  t = {k * 0.01:.2f} s")
            for k, th in enumerate(r.thetas[index]) if k % every == 0]


def write_seed_records(run, results: list[dict], seeds, tag: str = "") -> list:
    """Per seed, a tabular progress record beside the results: the unperturbed cost E(w) of
    every trial for every condition (``learning_curves<tag>_seed<s>.csv``), and one table
    of test success ratios per condition and seed (``test_success<tag>.csv``, a column for every
    condition any seed ran, empty (NaN) where a seed did not run it: the open-choice studies run on
    the first seeds only); ``tag`` names a contact model other than the paper's (e.g. ``_impulse``)."""
    paths = []
    for seed, r in zip(seeds, results):
        names = r["names"]
        rows = np.column_stack([np.arange(1, len(r["curves"][names[0]]) + 1)] + [r["curves"][n] for n in names])
        path = run.data_path(f"learning_curves{tag}_seed{seed}.csv")
        np.savetxt(path, rows, delimiter=",", header="trial," + ",".join(names), comments="", fmt="%.6g")
        paths.append(path)
    names = list(dict.fromkeys(n for r in results for n in r["names"]))
    table = np.array([[r["success"][n].mean() if n in r["success"] else np.nan for n in names] for r in results])
    path = run.data_path(f"test_success{tag}.csv")
    np.savetxt(path, np.column_stack([np.asarray(list(seeds)), table]), delimiter=",",
               header="seed," + ",".join(names), comments="", fmt="%.6g")
    paths.append(path)
    return paths


def success_at_end(W: np.ndarray, seed: int, settings: planar_task.Settings, tests: int) -> dict[str, np.ndarray]:
    """Re-run one seed's 1x tests (same starts as :func:`train_and_evaluate_seed`) and score
    them two ways: the peg bottom came within 5 mm of the hole floor at any time (the
    notebook's success), and it is still there at the last control step (t = duration - 0.01 s)."""
    starts = planar_task.sample_starts(np.random.default_rng([seed, 1]), tests, settings)
    r = L.evaluate(W[None], [L.Condition(1.0)], settings, tests, np.random.default_rng([seed, 1, 9]),
                   starts=starts, record=True)
    last = r.poses[:, -1]
    held = (np.abs(last[:, 0]) < settings.hole_width / 2) & \
        (last[:, 1] <= -planar.HOLE_DEPTH + planar.SUCCESS_TOLERANCE)
    return {"any_time": r.success, "at_end": held}


# ---------------------------------------------------------------- the contact model itself
def edge_push(stiffness: float, settings: planar_task.Settings, push: float = 5.0,
              duration: float = 0.6, x: float | None = None) -> dict[str, Any]:
    """Push the peg straight down onto the right edge of the hole: start at rest 10 mm above
    the surface, the peg's centre over the edge (``x`` = half the hole width), upright, and
    command ``w = (0, -push, 0)`` [N] at the end effector (``tau = J^T w``, noise-free).

    Returns time series every 1 ms -- ``t`` [s], peg-bottom ``y`` [m], normal contact ``force``
    [N] (pymunk: the contact impulses of the step over dt) and the sensed spring-torque
    measure ``spring`` = sum |k_i phi_i| [Nm] of the cost -- and their summaries:
    ``peak_force``, ``peak_spring``, ``rebound`` [m] (largest rise of the peg bottom after the
    first contact) and ``min_y`` [m]."""
    x = settings.hole_width / 2 if x is None else x
    sim = L.make_arm(settings.contact, 1, stiffness_scale=stiffness, hole_width=settings.hole_width,
                     contact_stiffness=settings.contact_stiffness)
    sim.reset(np.array([[x, 0.01, 0.0]]))
    w = np.array([[0.0, -push, 0.0]])
    t, y, force, spring = [], [], [], []
    for k in range(int(round(duration / sim.dt))):
        if k % 10 == 0:  # the 0.01 s control period
            theta, _ = sim.joint_state()
            sim.set_torque(np.einsum("nij,ni->nj", planar.jacobian(theta, peg_length=0.0), w))
        sim.step(1)
        t.append(sim.time)
        y.append(sim.peg_pose()[0, 1])
        force.append(sim.contact_force()[0])
        spring.append(np.abs(sim.spring_torque()[0]).sum())
    y, force = np.array(y), np.array(force)
    touched = np.nonzero(force > 0)[0]
    rebound = float(max(0.0, y[touched[0]:].max() - y[touched[0]])) if touched.size else 0.0
    return {"t": np.array(t), "y": y, "force": force, "spring": np.array(spring),
            "peak_force": float(force.max()), "peak_spring": float(np.max(spring)),
            "rebound": rebound, "min_y": float(y.min())}


# ---------------------------------------------------------------- Tables II-IV for one contact model
def table_rates(results: list[dict], cfg: Config, prefix: str = "") -> dict[str, dict]:
    """Per-seed success ratios of Tables II, III and IV (``prefix`` picks the ``sum/``,
    ``exact/``, ``paper/`` or ``own/`` variants of the same cells; cells a variant does not run
    are left out)."""
    have = results[0]["success"]

    def pick(keys: dict) -> dict:
        return {k: success_rates(results, name) for k, name in keys.items() if name in have}

    t2 = pick({s: f"{prefix}table2/{s:g}x" for s in cfg.stiffness})
    t3 = pick({(sig, s): f"{prefix}table3/{sig:g}/{s:g}x" for sig in cfg.noise_levels for s in cfg.noise_stiffness})
    t4 = pick({s: f"{prefix}table4/{s:g}x" for s in cfg.slow_stiffness})
    return {"table2": t2, "table3": t3, "table4": t4}


def sampling_changes(t2: dict[float, np.ndarray], t4: dict[float, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the change of the success ratio from 100 Hz (Table II) to 10 Hz (Table IV) of
    the stiffer arms (mean of 2x and 3x) and of the original arm (1x): Table IV's claim as a
    difference of differences, so that a drop the 1x arm shows too is not read as the stiffer
    arms' degradation."""
    stiff = np.mean([np.asarray(t4[s]) - np.asarray(t2[s]) for s in (2.0, 3.0)], axis=0)
    return stiff, np.asarray(t4[1.0]) - np.asarray(t2[1.0])


def record_tables(run, results: list[dict], cfg: Config, claim_prefix: str = "p3.") -> dict[str, dict]:
    """Record every claim of Tables II-IV for one contact model (``claim_prefix`` ``p3.``:
    the paper's contact; ``p3.impulse.``: the impulse model's rows of the ledger).
    Returns :func:`table_rates`."""
    r = table_rates(results, cfg)
    t2, t3, t4 = r["table2"], r["table3"], r["table4"]
    seeds = len(results)
    for s in (1.0, 2.0, 3.0, 4.0, 8.0):
        if s in t2:
            run.record(f"{claim_prefix}table2.success_{s:g}x", t2[s], figure="table2_success")
    if all(s in t2 for s in (1.0, 2.0, 3.0, 4.0, 8.0)):
        run.record(f"{claim_prefix}table2.success_decreases_with_stiffness",
                   np.stack([t2[s] for s in (1.0, 2.0, 3.0, 4.0, 8.0)], axis=1), figure="table2_success")
    for (sig, s), v in t3.items():
        if (sig, s) in PAPER_TABLE3:
            run.record(f"{claim_prefix}table3.success_sigma{sig:g}_{s:g}x".replace("0.", "0"), v,
                       figure="table3_noise")
    if t3:
        rows = [[t3[sig, s][i] for s in cfg.noise_stiffness] for i in range(seeds) for sig in cfg.noise_levels]
        run.record(f"{claim_prefix}table3.compliance_more_robust", rows, conditions=cfg.noise_stiffness,
                   groups=[i for i in range(seeds) for _ in cfg.noise_levels], figure="table3_noise")
    if set(cfg.noise_levels) >= {0.01, 0.02, 0.04} and 2.0 in cfg.noise_stiffness:
        run.record(f"{claim_prefix}table3.success_2x_drops_with_noise",
                   np.stack([t3[sig, 2.0] for sig in (0.01, 0.02, 0.04)], axis=1), figure="table3_noise")
    for s, v in t4.items():
        if s in PAPER_TABLE4:
            run.record(f"{claim_prefix}table4.success_10hz_{s:g}x", v, figure="table4_slow_sampling")
    if {1.0, 2.0, 3.0} <= set(t4) and {1.0, 2.0, 3.0} <= set(t2):
        stiff, ref = sampling_changes(t2, t4)
        run.record_paired(f"{claim_prefix}table4.slower_sampling_degrades_stiffer", stiff, ref,
                          figure="table4_slow_sampling")
    return r


def paper_cells(cfg: Config) -> dict[str, dict]:
    """The paper's values of the cells :func:`table_rates` returns (None where not run)."""
    return {"table2": {s: PAPER_TABLE2.get(s) for s in cfg.stiffness},
            "table3": {(sig, s): PAPER_TABLE3.get((sig, s)) for sig in cfg.noise_levels for s in cfg.noise_stiffness},
            "table4": {s: PAPER_TABLE4.get(s) for s in cfg.slow_stiffness}}


def side_by_side(rates: dict[str, dict[str, dict]], cfg: Config) -> str:
    """One Markdown table: each cell of Tables II-IV, the paper's value, and each arm's
    (``rates[label]``, e.g. a contact model or a learner) mean success with its per-seed spread
    (min-max) and seed count."""
    paper = paper_cells(cfg)
    names = {"table2": "II", "table3": "III", "table4": "IV"}
    rows = []
    for t in ("table2", "table3", "table4"):
        for key, p in paper[t].items():
            row = {"table": names[t], "cell": f"{key[1]:g}x, sigma_n {key[0]:g}" if t == "table3" else f"{key:g}x",
                   "paper": "-" if p is None else f"{p:.2f}"}
            for m, by_table in rates.items():
                v = by_table[t].get(key)
                row[m] = "-" if v is None else f"{v.mean():.2f} ({v.min():.2f}-{v.max():.2f}, n={v.size})"
            rows.append(row)
    return markdown_table(rows)


# ---------------------------------------------------------------- the learner's readings
def tuning_rows(tuning: dict[str, Any], trials: int) -> list[dict[str, Any]]:
    """One row per candidate of the tuning rule: stage, setting, rollouts per trial and in all,
    mean and per-seed score, and whether the stage chose it."""
    rows = []
    for name in ("A", "B", "C"):
        st = tuning[name]
        for k, lr in st["learners"].items():
            rows.append({"stage": name, "candidate": k, "rollouts / trial": lr.rollouts_per_trial,
                         "rollouts in all": lr.rollouts_per_trial * trials, "success": f"{st['scores'][k]:.3f}",
                         "per seed": " ".join(f"{p[k]:.2f}" for p in st["per_seed"]),
                         "chosen": "✓" if k == st["choice"] else ""})
    return rows


def own_step_rates(results: list[dict], stiffness, factor: dict[float, float]) -> dict[float, np.ndarray]:
    """Per stiffness the success of the frozen learner at that stiffness's own step (the
    ``own/`` arm, or the main arm where the own step is the frozen one)."""
    return {s: success_rates(results, f"own/table2/{s:g}x" if factor[s] != 1.0 else f"table2/{s:g}x")
            for s in stiffness}


def beyond_budget_seed(seed: int, learner: L.Learner, settings: planar_task.Settings, trials: int, tests: int,
                       longer: int = 4, pairs: tuple[int, ...] = (4, 8)) -> dict[str, float]:
    """The 1x arm past the paper's budget (one tuning seed): ``learner`` for ``longer`` x
    ``trials`` trials, scored after every ``trials``; and the same learner with ``pairs`` +-Z
    pairs per trial for ``trials`` trials. Keys name the variant."""
    starts = planar_task.sample_starts(np.random.default_rng([seed, 1]), tests, settings)

    def score(W):
        ev = L.evaluate(W, [L.Condition(1.0)] * len(W), settings, tests, np.random.default_rng([seed, 1, 0]),
                        starts=starts)
        return ev.success.reshape(len(W), tests).mean(axis=1)

    r = L.train([L.Condition(1.0)], settings, longer * trials, np.random.default_rng([seed, 0, 0]), learner,
                snapshot_every=trials)
    out = {f"{t} trials": float(v) for t, v in zip(r.snapshot_trials[1:], score(r.snapshots[1:, 0]))}
    lrs = [dataclasses.replace(learner, rollouts=2 * k, antithetic=True) for k in pairs]
    r = L.train([L.Condition(1.0, learner=lr) for lr in lrs], settings, trials, np.random.default_rng([seed, 0, 0]))
    out.update({f"{k} ±Z pairs, {trials} trials": float(v) for k, v in zip(pairs, score(r.W))})
    return out


def beyond_budget(run, cfg: Config, settings: planar_task.Settings) -> dict[str, Any]:
    """:func:`beyond_budget_seed` on the tuning seeds (cached, in parallel): per variant its
    rollouts in all, mean and per-seed success."""
    frozen = cfg.learner()
    per = run.map_seeds(run.cached(beyond_budget_seed), list(cfg.tuning_seeds), desc="budget seeds", learner=frozen,
                        settings=settings, trials=cfg.trials, tests=cfg.tests)
    rows = []
    for k in per[0]:
        n_trials, rpt = int(k.split()[-2]), (frozen.rollouts_per_trial if "pairs" not in k
                                             else 1 + 2 * int(k.split()[0]))
        rows.append({"variant": f"frozen learner, {k}" if "pairs" not in k else k, "rollouts / trial": rpt,
                     "rollouts in all": rpt * n_trials, "success": float(np.mean([p[k] for p in per])),
                     "per seed": " ".join(f"{p[k]:.2f}" for p in per)})
    return {"per_seed": per, "rows": rows}
