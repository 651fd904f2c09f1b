"""Control experiments on the planar peg-in-hole task of paper 002 (none of them in the paper):
a hand-written grid policy at every stiffness, random neighbours of it (how wide the target a
learner has to find is), and the simulator's step-halving test under that policy.

The hand policy is :func:`peginhole.control.insertion_pg.hand_policy`; every experiment runs it
through :func:`peginhole.control.insertion_pg.evaluate`, the learner's own test procedure.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from peginhole.control import insertion_pg as L
from peginhole.sim import planar, planar_task


def hand_policy_success(stiffness, settings: planar_task.Settings, tests: int, seed: int = 0,
                        W: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """A control experiment, not in the paper: a grid policy (default the hand policy of
    :func:`peginhole.control.insertion_pg.hand_policy`, unclipped) through the same tests at
    each stiffness. Returns per-stiffness success ratios and mean costs."""
    W = L.hand_policy() if W is None else W
    conds = [L.Condition(s) for s in stiffness]
    rng = np.random.default_rng([seed, 2])  # the same starts for every contact model and policy
    r = L.evaluate(np.repeat(W[None], len(conds), axis=0), conds, settings, tests, rng)
    C = len(conds)
    return {"success": r.success.reshape(C, -1).mean(1), "cost": r.cost.reshape(C, -1).mean(1)}


def hand_policy_variants(stiffness, settings_by_model: dict, tests: int) -> dict[str, dict[str, np.ndarray]]:
    """:func:`hand_policy_success` for every contact model: the hand policy as written, clipped
    to ``w_max`` (what the learner can represent) and with ``k_theta = 0`` (does w_theta matter?)."""
    out = {}
    for m, st in settings_by_model.items():
        g = L.HAND_GAINS
        out[f"{m}: hand"] = hand_policy_success(stiffness, st, tests)
        out[f"{m}: hand, clipped to w_max"] = hand_policy_success(stiffness, st, tests, W=L.hand_policy(w_max=st.w_max))
        out[f"{m}: hand, k_θ = 0"] = hand_policy_success(stiffness, st, tests,
                                                         W=L.hand_policy(gains=(g[0], g[1], 0.0), w_max=st.w_max))
    return out


def ease_of_task(stiffness, settings: planar_task.Settings, scales, samples: int, tests: int,
                 seed: int = 0) -> dict[float, np.ndarray]:
    """How easy the task is at each stiffness, beside the learner: the success ratio of random
    perturbations of the clipped hand policy, ``W = clip(W_hand + N(0, (scale w_max)^2))``
    independently per node and component, ``samples`` of them per scale, each in ``tests``
    tests (the same perturbations and starts at every stiffness). Returns
    ``out[scale]`` = ``(len(stiffness),)`` mean success over the perturbed policies."""
    rng = np.random.default_rng([seed, 3])
    hand = L.hand_policy(w_max=settings.w_max)
    wm = np.asarray(settings.w_max, dtype=float)
    starts = planar_task.sample_starts(rng, tests, settings)
    out = {}
    for sc in scales:
        W = np.clip(hand + rng.standard_normal((samples,) + hand.shape) * sc * wm, -wm, wm)
        conds = [L.Condition(s) for s in stiffness for _ in range(samples)]
        Ws = np.tile(W, (len(stiffness), 1, 1))
        r = L.evaluate(Ws, conds, settings, tests, np.random.default_rng([seed, 3, 1]), starts=starts)
        out[float(sc)] = r.success.reshape(len(stiffness), samples * tests).mean(axis=1)
    return out


def step_halving(stiffness, settings: planar_task.Settings, factors, tests: int, seed: int = 0) -> dict[str, np.ndarray]:
    """The simulator's step-halving test under the clipped hand policy: the tests at each
    stiffness with the physics step ``factor`` x 1 ms. Returns ``success``, and per test the
    largest peg-bottom distance [m] from the same test at the finest step (read every 10 ms
    over the whole trial) summarised as its ``median`` and ``max`` over the tests; each
    ``(len(factors), len(stiffness))``."""
    W = L.hand_policy(w_max=settings.w_max)
    conds = [L.Condition(s) for s in stiffness]
    Ws = np.repeat(W[None], len(conds), axis=0)
    poses, succ = [], []
    for f in factors:
        st = dataclasses.replace(settings, physics_dt=planar.DT * f)
        r = L.evaluate(Ws, conds, st, tests, np.random.default_rng([seed, 2]), record=True)
        poses.append(r.poses.reshape(len(conds), tests, -1, 3))
        succ.append(r.success.reshape(len(conds), tests).mean(axis=1))
    finest = poses[int(np.argmin(factors))]
    dev = np.array([np.linalg.norm(p[..., :2] - finest[..., :2], axis=-1).max(axis=2) for p in poses])
    return {"success": np.array(succ), "median": np.median(dev, axis=2), "max": dev.max(axis=2)}
