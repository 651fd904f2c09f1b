"""Paper 000's entire process as one simulation (notebook 02, Section IV-C): the search starts
where the approach left the peg and the insertion where the search left it, on one reset."""

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.control.search import SimProbe


def test_probe_start_is_checked():
    with pytest.raises(ParameterError, match="start = 'there'"):
        SimProbe(None, seed=0, start="there")


@pytest.fixture(scope="module")
def classifier():
    """Notebook 01's committed seed-0 collection (every 2nd press, as notebook 02's quick budget)."""
    from peginhole.experiments import fuzzy_q_insert as fq

    return fq.search_classifier(str(fq.SEARCH_DATASET), stride=2)


def test_one_task_is_one_simulation_each_phase_starting_where_the_last_ended(classifier):
    """One task from 7 mm beside the hole, 10 mm above the plate, tilted 4 deg: the env is reset
    once; the approach ends on the plate near the start offset; the search's first position is
    where the approach left the tip and it ends with the peg more than 3 mm down; the insertion
    starts at that depth (a reset would start it 1 mm above the hole) and reaches the goal."""
    from peginhole.control.damping_insertion import constant_policy
    from peginhole.control.entire_process import run_task
    from peginhole.control.measurement import MeasurementErrors
    from peginhole.control.search import DROP_THRESHOLD
    from peginhole.experiments import fuzzy_q_insert as fq

    s = fq.Config().settings()
    env = fq.make_env(s, init_height_mm=10.0, terminate_on_unsafe=False, sensor=MeasurementErrors().sensor_spec())
    inner = env.unwrapped
    resets, reset = [], inner.reset

    def counted_reset(*, seed=None, options=None):
        resets.append(seed)
        return reset(seed=seed, options=options)

    inner.reset = counted_reset
    offset = np.array([2.5e-3, 7.0e-3])
    try:
        r = run_task(env, classifier["model"], constant_policy(s.constant_si()), s.reward(), offset=offset,
                     tilt_deg=4.0, seed=100, press=classifier["press"])
    finally:
        env.close()
    assert len(resets) == 1
    assert r.touched and r.approach_depth_mm < 0.5  # on the plate top, not in the hole
    assert np.linalg.norm(r.approach_end - offset) < 0.5e-3
    assert r.search is not None and r.search.success, r.record()
    np.testing.assert_allclose(r.search.trajectory[0], r.approach_end)
    assert r.insertion is not None and r.insertion.depth_mm[0] > DROP_THRESHOLD * 1e3 - 0.5
    assert r.insertion.success and r.success
    assert set(r.wrench) == {"approaching", "searching", "inserting"} and all(len(w) for w in r.wrench.values())
    with pytest.raises(ParameterError, match="offset"):
        run_task(env, classifier["model"], constant_policy(s.constant_si()), s.reward(), offset=(1.0,),
                 tilt_deg=4.0, seed=0)
