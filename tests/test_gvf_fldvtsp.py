"""Notebook 03's questions on recorded data: the event cumulant of eq. (20) gives the signal's
value at the event, eq. (21)'s count saturates at the time scale, and episode ends stop every
question; a GVF learned by the notebook's own loop reaches those true returns."""

import numpy as np
import pytest

from peginhole.experiments.gvf_fldvtsp import (Config, Record, ft_spread, learn_horde, make_horde,
                                               questions, returns_of)
from peginhole.learn.gvf import time_scale


def _record(forces_x, terminal):
    """A record whose only signal is Fx [N] at s_{t+1} (normalised by 80 N in obs_next)."""
    n = len(forces_x)
    w = np.zeros((n, 6))
    w[:, 0] = forces_x
    obs_next = np.zeros((n, 12))
    obs_next[:, 6] = w[:, 0] / 80.0
    obs = np.vstack([np.zeros((1, 12)), obs_next[:-1]])
    term = np.asarray(terminal, bool)
    return Record(obs=obs, obs_next=obs_next, action=np.full(n, 2), behaviour_prob=np.full(n, 0.5),
                  terminal=term, success=term, unsafe=np.zeros(n, bool), wrench_next=w,
                  depth_next=np.zeros(n), episode=np.cumsum(np.r_[0, term[:-1]]), seconds=1.0)


def test_event_cumulant_of_eq_20_returns_the_signal_at_the_next_hit():
    # episode 1: free for 4 steps (a 3 N reading below the 5 N threshold), hits at t=4 with
    # 16 N, then 40 N, then the episode ends; episode 2: hits at t=8 with -24 N and ends
    fx = [0.0, 3.0, 0.0, 0.0, 16.0, 40.0, 0.0, 0.0, -24.0]
    term = [0, 0, 0, 0, 0, 1, 0, 0, 1]
    rec = _record(fx, term)
    q = questions(rec, hit_force_n=5.0, gammas=[0.5, 0.96], force_gamma=0.9)
    g = returns_of(q, ["hit/Fx"])[:, 0]
    np.testing.assert_allclose(g[:5], 16.0 / 80.0)  # before and at the first hit: its force
    assert g[5] == pytest.approx(40.0 / 80.0)  # in contact: the force of the next (hit) step
    np.testing.assert_allclose(g[6:9], -24.0 / 80.0)  # a new episode: its own hit, not the old one
    # the 3 N reading is not a hit and the signal away from the event does not count
    assert q["hit/Fx"]["c"][1] == 0.0 and q["hit/Fx"]["g"][1] == 1.0


def test_event_count_of_eq_21_saturates_at_the_time_scale():
    n = 400
    rec = _record(np.full(n, 30.0), np.r_[np.zeros(n - 1), 1])  # in contact all the time
    q = questions(rec, hit_force_n=5.0, gammas=[0.96], force_gamma=0.9)
    g = returns_of(q, ["time/0.96"])[:, 0]
    assert g[0] == pytest.approx(time_scale(0.96), rel=1e-6)  # 25 steps, up to 0.96**400
    assert g[-1] == 1.0  # the episode end stops the count


def test_the_notebooks_td_loop_learns_the_true_returns_of_a_repeated_episode():
    """Tabular features (one index per step of a repeated 6-step episode): TD(lambda) by the
    notebook's make_horde/learn_horde converges to the true returns of eqs. 20 and 21."""
    fx = [0.0, 0.0, 16.0, 40.0, 8.0, 60.0]
    episodes = 300
    rec = _record(fx * episodes, ([0] * 5 + [1]) * episodes)
    q = questions(rec, hit_force_n=5.0, gammas=[0.8], force_gamma=0.5)
    names = ["hit/Fx", "time/0.8", "force/Fx"]
    idx = np.tile(np.arange(6), episodes)
    x = idx[:, None]
    x_next = np.minimum(idx + 1, 5)[:, None]

    class Tabular:
        n_features, n_active = 6, 1

    horde = make_horde(Tabular, names, q, alpha0=0.1, lam=0.5)
    learn_horde(horde, rec, x, x_next)
    truth = returns_of(q, names)[:6]
    learned = horde.predict(np.arange(6)[:, None])
    np.testing.assert_allclose(learned, truth, atol=0.01)


def test_ft_spread_is_zero_for_identical_episodes_and_grows_with_their_difference():
    same = _record([0.0, 10.0, 20.0] * 3, [0, 0, 1] * 3)
    assert ft_spread(same) == 0.0
    differ = _record([0.0, 10.0, 20.0, 0.0, 30.0, 60.0], [0, 0, 1, 0, 0, 1])
    wider = _record([0.0, 10.0, 20.0, 0.0, 50.0, 80.0], [0, 0, 1, 0, 0, 1])
    assert 0.0 < ft_spread(differ) < ft_spread(wider)


def test_config_checks():
    from peginhole.config import ParameterError

    with pytest.raises(ParameterError, match="goal_depth_mm"):
        Config.create(goal_depth_mm=11.5)
    with pytest.raises(ParameterError, match="gammas"):
        Config.create(gammas=[0.9, 0.4])
    with pytest.raises(ParameterError, match="chamfer_mm"):
        Config.create(chamfer_mm=0.7)
    cfg = Config.create(quick=True)
    assert cfg.seeds == 2 and cfg.chamfers_mm == [1.0]


def test_prediction_gains_feed_the_horde_answers_through_the_fuzzy_map():
    from peginhole.experiments.gvf_fldvtsp import CHANNELS, make_coder, prediction_gains
    from peginhole.learn.fls_gains import FuzzyGainMap

    coder = make_coder(n_tilings=2, tile_bins=2, memory_size=64)
    rec = _record([0.0, 20.0, 40.0] * 2, [0, 0, 1] * 2)
    q = questions(rec, hit_force_n=5.0, gammas=[0.5], force_gamma=0.5)
    names = [f"force/{c}" for c in CHANNELS]
    horde = make_horde(coder, names, q, alpha0=0.5, lam=0.0)
    for gvf in horde:
        gvf.w[:] = 0.0
    horde["force/Fx"].w[:] = 0.9 / coder.n_active  # V_Fx = 0.9 everywhere, the rest 0
    fls = FuzzyGainMap()
    k = prediction_gains(horde, coder, names, fls)(np.zeros(12))
    np.testing.assert_allclose(k, fls(np.array([0.9, 0, 0, 0, 0, 0])))
    assert k[0] > 0.005  # K_p^x grows with |V_Fx| (row PB of the table at V_My = ZE: H)


def test_collect_seed_returns_every_record_with_its_budget():
    from peginhole.experiments.gvf_fldvtsp import collect_seed, fig7_measures

    cfg = Config.create(quick=True)
    recs = collect_seed(0, cfg.env_kwargs(), train_steps=12, test_steps=5, fig7_episodes=2, chamfers_mm=[1.0])
    assert recs["train"].n == 12 and recs["fixed"].n == 12
    assert {k: r.terminal[-1] for k, r in recs["tests"].items()} == {"mu": True, "pi1": True, "pi2": True}
    assert all(r.n >= 5 for r in recs["tests"].values())  # completed to the end of the episode
    assert set(recs["fig7"]) == {"1/code"}  # the main chamfer is compared on the long records
    assert all(int(r.terminal.sum()) == 2 for r in recs["fig7"].values())
    # the fixed pose starts without offset or tilt (state entries 0-1: / 1 mm, 3-4: / 1 deg)
    assert np.abs(recs["fixed"].obs[0, [0, 1, 3, 4]]).max() < 0.02
    m = fig7_measures(recs)
    assert set(m["main"]) == {"random", "fixed"} and set(m["spread"]) == set(recs["fig7"])
