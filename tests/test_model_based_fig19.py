"""Fig. 19's model-based baselines on the dual peg-in-hole task (paper 001, section IV-C.3): every
baseline trains in typical DDPG's action space and is evaluated from the same initial poses as
part 2's agents; Dyna and BE add model transitions and never step the simulator for them; the
force question answered by an oracle model equals the true returns; same seed, same result; and
one-line errors at the boundary."""

import numpy as np
import pytest

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.experiments import gvf_fldvtsp as ex
from peginhole.learn.dynamics import DynamicsModel

CFG = ex.Config(**ex.Config.QUICK)
MB = CFG.model_based_kwargs()  # 4 training episodes of 26 steps, warm-up 1 episode, 1 evaluation run


@pytest.fixture(scope="module")
def runs():
    return {m: ex.train_model_based(m, 0, **MB) for m in ex.METHODS}


def test_every_baseline_trains_its_episodes_and_runs_every_evaluation(runs):
    for m, r in runs.items():
        assert len(r["train"]["steps"]) == MB["train_episodes"], m
        assert r["train_steps"] == r["train"]["length"].sum(), m
        assert len(r["fig19"]["steps"]) == MB["fig19_runs"], m
        assert np.all((r["fig19"]["steps"] >= 1) & (r["fig19"]["steps"] <= MB["max_steps"])), m
        assert not np.any(r["fig19"]["success"] & r["fig19"]["unsafe"]), m


def test_all_baselines_start_their_evaluation_from_the_same_initial_poses(runs):
    """The same env seed (10_000 + seed) as part 2's evaluation: the initial depth of every run agrees."""
    first = runs["Dyna-DDPG"]["fig19"]["depth"][:, 0]
    for m, r in runs.items():
        np.testing.assert_array_equal(r["fig19"]["depth"][:, 0], first, err_msg=m)


def test_dyna_and_be_add_model_transitions_without_extra_real_steps(runs):
    for m in ("Dyna-DDPG", "BE-DDPG"):
        im = runs[m]["imagination"]
        assert im["real_steps"] == runs[m]["train_steps"], m  # the simulator ran only the real episodes
        assert im["imagined"] > 0 and im["fits"] >= 1, m
    # BE: 5 branches per real step after the first (warm-up) episode
    be = runs["BE-DDPG"]
    after_warmup = be["train_steps"] - int(be["train"]["length"][0])
    assert be["imagination"]["imagined"] == 5 * after_warmup


def test_gps_keeps_every_trajectory_step_inside_its_kl_bound(runs):
    hist = runs["GPS"]["history"]
    assert len(hist) == MB["train_episodes"] // MB["gps_samples"]
    bound = MB["gps_kl_step"] * MB["max_steps"]
    assert all(0.0 <= h["kl"] <= bound * (1 + 1e-9) for h in hist), [h["kl"] for h in hist]


@pytest.mark.parametrize("method", ["BE-DDPG", "GPS"])
def test_same_seed_gives_identical_results(runs, method):
    again = ex.train_model_based(method, 0, **MB)
    for part in ("train", "fig19"):
        for key in ("reward", "steps", "final_depth", "peak_force"):
            np.testing.assert_array_equal(again[part][key], runs[method][part][key], err_msg=f"{part}/{key}")


def test_gps_cost_is_zero_at_the_goal_state_and_its_depth_entry_is_the_goal_depth():
    env = ex.make_agent_env("DDPG", env_kwargs=CFG.env_kwargs(physics_dt=CFG.rl_physics_dt), max_steps=40)
    task = ex._task_of(env)
    cost = ex.gps_cost(task)
    lo, hi = task.state_range
    goal_m = task.unwrapped.goal_depth
    assert cost.target[2] == pytest.approx(2 * (-goal_m - lo[2]) / (hi[2] - lo[2]) - 1)
    assert cost.target[8] == pytest.approx(task.normalise(np.r_[np.zeros(6), -task.target_force])[8])
    assert cost.target[8] > 0  # the sensor reads +50 N on the peg when it pushes down with 50 N
    assert float(cost.step(cost.target, np.zeros(6))) == pytest.approx(0.0, abs=1e-12)
    assert float(cost.step(cost.target + 0.1, np.zeros(6))) > 0
    env.close()


class _Oracle(DynamicsModel):
    """Looks up the recorded next state of a recorded (state, action): a model without error."""

    def __init__(self, rec):
        self.table = {(rec.obs[i].tobytes(), int(rec.action[i])): rec.obs_next[i] for i in range(rec.n)}

    def predict(self, states, actions, times=None):
        return np.array([self.table[(np.asarray(s, np.float32).tobytes(), int(np.argmax(a)))]
                         for s, a in zip(states, actions)], float)


@pytest.fixture(scope="module")
def records():
    env_kwargs = CFG.env_kwargs()
    return ex.collect_seed(0, env_kwargs, train_steps=80, test_steps=60, fig7_episodes=2, chamfers_mm=[1.0])


def test_record_episodes_chain_states_and_one_hot_actions(records):
    rec = records["train"]
    eps = ex.record_episodes(rec)
    assert sum(len(e.actions) for e in eps) == rec.n
    for sl, e in zip(rec.episodes(), eps):
        np.testing.assert_array_equal(e.states[:-1], rec.obs[sl])
        np.testing.assert_array_equal(e.states[1:], rec.obs_next[sl])
        assert e.actions.shape == (sl.stop - sl.start, len(AXES))
        np.testing.assert_array_equal(np.argmax(e.actions, axis=1), rec.action[sl])
        assert np.all(e.actions.sum(axis=1) == 1)


def test_an_error_free_model_answers_the_force_question_with_the_true_returns(records):
    rec = records["tests"]["mu"]
    lk = CFG.learn_kwargs()
    truth = ex.returns_of(ex.questions(rec, hit_force_n=lk["hit_force_n"], gammas=lk["gammas"],
                                       force_gamma=lk["force_gamma"]), ex.FORCE_NAMES)
    longest = max(s.stop - s.start for s in rec.episodes())
    pred = ex.model_force_returns(_Oracle(rec), rec, lk["force_gamma"], horizon=longest)
    np.testing.assert_allclose(pred, truth, atol=1e-6)
    # a model that predicts no force answers 0 everywhere: the error is the size of the returns
    zero = type("Zero", (DynamicsModel,), {"predict": lambda self, s, a, t=None: np.zeros_like(np.asarray(s, float))})()
    assert np.all(ex.model_force_returns(zero, rec, lk["force_gamma"]) == 0)


def test_model_drift_of_reports_every_kind_and_horizon(records):
    d = ex.model_drift_of(records, CFG.learn_kwargs(), eval_steps=40, horizons=(1, 5))
    assert set(d["state_rms"]) == set(d["force_rmse"]) == {"linear", "mlp", "tvlg"}
    for kind in d["state_rms"]:
        assert set(d["state_rms"][kind]) == {1, 5}
        assert d["state_rms"][kind][1] > 0 and np.all(np.isfinite(d["force_rmse"][kind]))
        assert d["force_rmse"][kind].shape == (6,)


def test_part_2_evaluation_is_the_first_runs_of_the_fig19_evaluation():
    kw = CFG.agent_kwargs()
    base = ex.train_and_evaluate("DDPG", 0, weights=None, learn_kwargs=CFG.learn_kwargs(), **kw)
    longer = ex.train_and_evaluate("DDPG", 0, weights=None, learn_kwargs=CFG.learn_kwargs(), fig19_runs=4, **kw)
    assert base["fig19"] is None and len(longer["fig19"]["steps"]) == 4
    for key in ("steps", "reward", "final_depth"):
        np.testing.assert_array_equal(longer["eval"][key], base["eval"][key])
        np.testing.assert_array_equal(longer["fig19"][key][:kw["eval_runs"]], base["eval"][key])


@pytest.mark.parametrize("change, name", [({"method": "PPO"}, "method"), ({"model": "gp"}, "model"),
                                          ({"fig19_runs": 0}, "fig19_runs"),
                                          ({"method": "GPS", "gps_samples": 5}, "train_episodes")])
def test_bad_input_gets_one_line_naming_the_argument(change, name):
    kw = {**MB, "method": "Dyna-DDPG", "seed": 0, **change}
    with pytest.raises(ParameterError, match=name) as e:
        ex.train_model_based(**kw)
    assert "\n" not in str(e.value)


def test_config_refuses_more_gps_samples_than_training_episodes():
    with pytest.raises(ParameterError, match="gps_samples"):
        ex.Config.create(train_episodes=4, gps_samples=5)


def _expert_transitions(fraction, runs=2):
    """Transitions of the expert command alone (a = 0 in FLDVTSP-DDPG's space) at fixed gains."""
    from peginhole.learn.fls_gains import GAIN_MAX

    env = ex.make_agent_env("FLDVTSP-DDPG", env_kwargs=CFG.env_kwargs(physics_dt=CFG.rl_physics_dt), max_steps=200,
                            gains=fraction * np.asarray(GAIN_MAX))
    rows = []
    obs, _ = env.reset(seed=10_000)
    for i in range(runs):
        if i:
            obs, _ = env.reset()
        t = 0
        while True:
            obs2, r, term, trunc, info = env.step(np.zeros(6))
            rows.append((obs, obs2, t, r, term, info["depth_mm"]))
            obs, t = obs2, t + 1
            if term or trunc:
                break
    task = ex._task_of(env)
    env.close()
    return task, rows


@pytest.mark.parametrize("fraction", [0.25, 1.0])  # 0.25: the expert reaches the goal; 1.0: it ends unsafe
def test_state_reward_gives_the_envs_reward_and_end_from_the_state(fraction):
    task, rows = _expert_transitions(fraction)
    sr = task.state_reward()
    s = np.array([r[0] for r in rows])
    s2 = np.array([r[1] for r in rows])
    t = np.array([r[2] for r in rows])
    reward = np.array([r[3] for r in rows])
    term = np.array([r[4] for r in rows])
    depth_mm = np.array([r[5] for r in rows])
    assert term.any()  # each run ends by success or the safe threshold, not the cap
    assert (reward > 0).any() if fraction < 0.5 else (reward == -1.0).any()  # a success / an unsafe end is covered
    np.testing.assert_allclose(sr.depth(s2) * 1e3, depth_mm, atol=2e-3)  # float32 state: um-level rounding
    clear = np.abs(depth_mm - task.unwrapped.goal_depth * 1e3) > 0.01  # away from the goal-depth boundary
    np.testing.assert_array_equal(sr.done(s, None, s2)[clear], term[clear])
    np.testing.assert_allclose(sr.reward(s, None, s2, t)[clear], reward[clear], atol=1e-12)
