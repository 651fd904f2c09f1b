"""The stated rule that chooses Algorithm 1's setting on one arm (paper 002 gives no numbers
for its learner), as written in ``docs/passive_compliance.md`` before any candidate was run.

Three stages, each a set of candidate :class:`~peginhole.control.insertion_pg.Learner` s
scored by the success ratio of the learned policy in the tests after the trials, averaged over
tuning seeds:

- A: noise ``s`` and step ``h`` with the paper's estimator (one perturbed rollout, constant
  step), isotropic in ``(w_x, w_y, w_theta / L)``;
- B: variance reduction at A's noise: ``K`` independent or antithetic perturbed rollouts per
  trial, each at its own step (a multiple of A's);
- C: a decaying step on B's choice.

:func:`choose` picks a stage's candidate: the highest score, ties (within :attr:`Rule.tie`) to
fewer rollouts per trial, then the smaller step, then the smaller noise, then the first listed;
in B and C it replaces the incumbent only if it scores :attr:`Rule.margin` above it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from peginhole.config import ParameterError
from peginhole.control import insertion_pg as L
from peginhole.sim import planar, planar_task

ESTIMATORS = {"1 rollout": (1, False), "2 rollouts": (2, False), "±Z pair": (2, True), "4 rollouts": (4, False),
              "2 ±Z pairs": (4, True)}
"""name -> (perturbed rollouts per trial, antithetic)"""


@dataclass(frozen=True)
class Rule:
    """The candidate sets and the choice thresholds of the rule."""

    noises: tuple[float, ...] = (0.1, 0.2, 0.4)
    """stage A: perturbation std s [N] of w_x and w_y (w_theta: s L)"""
    steps: tuple[float, ...] = (0.006, 0.012, 0.024, 0.048, 0.096)
    """stage A: step h [N^2 per unit of cost] of w_x and w_y (w_theta: h L^2)"""
    estimators: tuple[str, ...] = ("2 rollouts", "±Z pair", "4 rollouts", "2 ±Z pairs")
    """stage B: the estimators tried (keys of :data:`ESTIMATORS`)"""
    step_factors: tuple[float, ...] = (1.0, 2.0, 4.0)
    """stages B and C: multiples of the incumbent's step tried"""
    half_lives: tuple[float, ...] = (50.0, 150.0)
    """stage C: [trials] half-lives of the decaying step"""
    lever: float = planar.PEG_LENGTH
    """[m] L: a torque w_theta counts as the force w_theta / L (the peg's length)"""
    tie: float = 0.02
    """scores within this of the highest are tied"""
    margin: float = 0.05
    """a stage-B or -C candidate must beat the incumbent's score by this much"""

    def __post_init__(self):
        bad = [e for e in self.estimators if e not in ESTIMATORS]
        if bad:
            raise ParameterError(f"estimators = {bad!r}: choose from {list(ESTIMATORS)}")
        for name in ("noises", "steps", "step_factors", "half_lives"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ParameterError(f"{name} must be non-empty, finite and > 0, got {getattr(self, name)!r}")

    @property
    def scale(self) -> tuple[float, float, float]:
        return (1.0, 1.0, self.lever)

    def learner(self, noise: float, step: float, estimator: str = "1 rollout", half_life: float = 0.0) -> L.Learner:
        k, anti = ESTIMATORS[estimator]
        return L.Learner.scaled(self.scale, noise, step, rollouts=k, antithetic=anti, half_life=half_life)


def noise_of(lr: L.Learner) -> float:
    """s [N]: the x-component of the perturbation std."""
    return float(lr.sigma[0])


def step_of(lr: L.Learner) -> float:
    """h: the x-component of the (initial) step."""
    return float(lr.step[0])


def estimator_of(lr: L.Learner) -> str:
    return next(k for k, v in ESTIMATORS.items() if v == (lr.rollouts, lr.antithetic))


def label(lr: L.Learner) -> str:
    """A short name: noise, step, estimator, schedule."""
    decay = f", t½ {lr.half_life:g}" if lr.half_life else ""
    return f"s {noise_of(lr):g} N, h {step_of(lr):.3g}, {estimator_of(lr)}{decay}"


def stage_a(rule: Rule) -> dict[str, L.Learner]:
    return {label(lr): lr for lr in (rule.learner(s, h) for s in rule.noises for h in rule.steps)}


def stage_b(rule: Rule, incumbent: L.Learner) -> dict[str, L.Learner]:
    s, h = noise_of(incumbent), step_of(incumbent)
    return {label(lr): lr for lr in (rule.learner(s, f * h, est) for est in rule.estimators
                                     for f in rule.step_factors)}


def stage_c(rule: Rule, incumbent: L.Learner) -> dict[str, L.Learner]:
    return {label(lr): lr for lr in (dataclasses.replace(incumbent, step=tuple(f * np.asarray(incumbent.step)),
                                                         half_life=t)
                                     for t in rule.half_lives for f in rule.step_factors)}


def choose(scores: Mapping[str, float], learners: Mapping[str, L.Learner], rule: Rule,
           incumbent: tuple[str, float] | None = None) -> str:
    """The candidate the rule picks from ``scores`` (mean success per candidate name), or the
    incumbent ``(name, score)`` if no candidate beats it by ``rule.margin``."""
    if not scores:
        raise ParameterError("scores must name at least one candidate")
    best = max(scores.values())
    order = list(scores)
    tied = [k for k in order if scores[k] >= best - rule.tie]
    pick = min(tied, key=lambda k: (learners[k].rollouts_per_trial, step_of(learners[k]),
                                    noise_of(learners[k]), order.index(k)))
    if incumbent is not None and scores[pick] < incumbent[1] + rule.margin:
        return incumbent[0]
    return pick


def score_seed(seed: int, learners: Mapping[str, L.Learner], settings: planar_task.Settings,
               trials: int, tests: int, condition: L.Condition = L.Condition(1.0),
               W0: np.ndarray | None = None) -> dict[str, float]:
    """Success ratio in ``tests`` tests after ``trials`` trials of each learner on one seed,
    all learners in one batch (shared starts and perturbation draws)."""
    names = list(learners)
    conds = [dataclasses.replace(condition, learner=learners[k]) for k in names]
    result = L.train(conds, settings, trials, np.random.default_rng([seed, 0, 0]), W0=W0)
    starts = planar_task.sample_starts(np.random.default_rng([seed, 1]), tests, settings)
    ev = L.evaluate(result.W, [condition] * len(names), settings, tests, np.random.default_rng([seed, 1, 0]),
                    starts=starts)
    ok = ev.success.reshape(len(names), tests).mean(axis=1)
    return dict(zip(names, (float(v) for v in ok)))


def mean_scores(per_seed: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """The score of each candidate: its mean over the tuning seeds."""
    return {k: float(np.mean([s[k] for s in per_seed])) for k in per_seed[0]}
