"""Paper 000's reward: every entry of Table 2 (a, b, c) at the set centres, eq. 9, Fig. 5.

The tables are typed here a second time, straight from the paper text in its printed order,
so that a slip in the module's transcription or in its row/column wiring fails a test.
"""

import numpy as np
import pytest

from peginhole.axes import AXES
from peginhole.config import ParameterError
from peginhole.learn.fuzzy_reward import FuzzyReward, fig5_inputs

WORST_FIRST = ["VB", "B", "N", "G", "VG"]
BEST_FIRST = ["VG", "G", "N", "B", "VB"]

# Table 2 a): rows delta_t^z, columns d_t^z (printed label "NB" read as VB)
PAPER_A = [[-1.0, -0.707, -0.5, -0.177, -0.177],
           [-1.0, -0.5, -0.354, -0.125, -0.177],
           [-0.5, -0.354, -0.25, -0.125, -0.177],
           [-0.25, -0.354, -0.125, -0.177, -0.0625],
           [-0.177, -0.125, -0.177, -0.0625, -0.0625]]
# Table 2 b): rows force, columns moment, both printed VG..VB
PAPER_B = [[-0.0625, -0.0625, -0.125, -0.177, -0.177],
           [-0.0625, -0.177, -0.177, -0.125, -0.177],
           [-0.177, -0.177, -0.25, -0.5, -0.707],
           [-0.125, -0.125, -0.125, -0.707, -1.0],
           [-0.177, -0.177, -0.5, -0.707, -1.0]]
# Table 2 c): rows motion grade (a), columns contact grade (b), both printed VG..VB
PAPER_C = [[-0.11, -0.11, -0.16, -0.16, -0.23],
           [-0.16, -0.16, -0.23, -0.23, -0.33],
           [-0.23, -0.33, -0.33, -0.48, -0.48],
           [-0.33, -0.33, -0.48, -0.69, -0.69],
           [-0.48, -0.48, -0.69, -1.0, -1.0]]

GOAL = 0.036  # [m]
K_MAX = 50
# set centres by label, as documented in peginhole.learn.fuzzy_reward
DEPTH = dict(zip(WORST_FIRST, np.linspace(0.0, GOAL, 5)))  # [m]
STEP = dict(zip(WORST_FIRST, np.linspace(0.0, 2 * GOAL / K_MAX, 5)))  # [m]
FORCE = dict(zip(BEST_FIRST, np.linspace(0.0, 30.0, 5)))  # [N]
MOMENT = dict(zip(BEST_FIRST, np.linspace(0.0, 3.0, 5)))  # [N m]
GRADE = dict(zip(WORST_FIRST, [-1.0, -0.5, -0.25, -0.125, -0.0625]))


@pytest.fixture(scope="module")
def reward():
    return FuzzyReward(goal_depth=GOAL, k_max=K_MAX, force_max=30.0, moment_max=3.0)


def _cells(rows, cols, table):
    return [(r, c, table[i][j]) for i, r in enumerate(rows) for j, c in enumerate(cols)]


def test_table_a_every_entry_at_the_set_centres(reward):
    cells = _cells(WORST_FIRST, WORST_FIRST, PAPER_A)
    step = np.array([STEP[r] for r, _, _ in cells])
    depth = np.array([DEPTH[c] for _, c, _ in cells])
    np.testing.assert_allclose(reward.motion_grade(depth, step), [v for *_, v in cells], rtol=0, atol=1e-12)


def test_table_b_every_entry_at_the_set_centres(reward):
    cells = _cells(BEST_FIRST, BEST_FIRST, PAPER_B)
    force = np.array([FORCE[r] for r, _, _ in cells])
    moment = np.array([MOMENT[c] for _, c, _ in cells])
    np.testing.assert_allclose(reward.contact_grade(force, moment), [v for *_, v in cells], rtol=0, atol=1e-12)


def test_table_c_every_entry_at_the_set_centres(reward):
    cells = _cells(BEST_FIRST, BEST_FIRST, PAPER_C)
    motion = np.array([GRADE[r] for r, _, _ in cells])
    contact = np.array([GRADE[c] for _, c, _ in cells])
    np.testing.assert_allclose(reward.combine(motion, contact), [v for *_, v in cells], rtol=0, atol=1e-12)


@pytest.mark.parametrize("step, depth, force, moment, expected", [
    ("VG", "VG", "VG", "VG", -0.11),  # a = -0.0625 (VG), b = -0.0625 (VG) -> c[VG][VG]
    ("VB", "VB", "VB", "VB", -1.0),  # a = -1 (VB), b = -1 (VB) -> c[VB][VB]
    ("VG", "VG", "N", "N", -0.16),  # a = VG, b = -0.25 (N) -> c[VG][N]
    ("N", "VB", "VB", "VB", -0.69),  # a = -0.5 (B), b = VB -> c[B][VB]
    ("N", "N", "VG", "VG", -0.23),  # a = -0.25 (N), b = VG -> c[N][VG]
])
def test_two_layers_chain_through_the_paper_tables(reward, step, depth, force, moment, expected):
    r2 = reward.r2(DEPTH[depth], STEP[step], FORCE[force], MOMENT[moment])
    assert r2 == pytest.approx(expected, abs=1e-12)


def test_first_layer_grade_between_two_second_layer_centres_is_interpolated(reward):
    # a = -0.707 (step VB, depth B) lies between VB (-1) and B (-0.5): 0.586 of the way to B
    a = reward.motion_grade(DEPTH["B"], STEP["VB"])
    assert a == pytest.approx(-0.707)
    t = (-0.707 + 1.0) / 0.5
    expected = (1 - t) * PAPER_C[4][0] + t * PAPER_C[3][0]  # contact VG
    assert reward.r2(DEPTH["B"], STEP["VB"], 0.0, 0.0) == pytest.approx(expected)


def test_r2_is_bounded_by_the_table_c_extremes(reward):
    rng = np.random.default_rng(0)
    n = 5000
    r2 = reward.r2(rng.uniform(-0.01, 0.05, n), rng.uniform(-0.002, 0.003, n),
                   rng.uniform(-50, 50, n), rng.uniform(-5, 5, n))
    assert r2.shape == (n,)
    assert r2.min() >= -1.0 - 1e-12 and r2.max() <= -0.11 + 1e-12


def test_contact_sign_does_not_matter_and_inputs_broadcast(reward):
    assert reward.r2(0.01, 0.0005, -12.0, -0.4) == pytest.approx(reward.r2(0.01, 0.0005, 12.0, 0.4))
    out = reward.r2(np.linspace(0, GOAL, 4)[:, None], 0.0007, np.array([1.0, 20.0]), 0.5)
    assert out.shape == (4, 2)


def test_r1_and_the_total_reward_of_eq_8(reward):
    assert reward.r1(0) == 1.0
    assert reward.r1(50) == 0.0
    assert reward.r1(40) == pytest.approx(0.2)
    r2 = reward.r2(GOAL, STEP["G"], 5.0, 0.3)
    assert reward.reward(GOAL, STEP["G"], 5.0, 0.3, k=40, success=True) == pytest.approx(r2 + 0.2)
    assert reward.reward(GOAL, STEP["G"], 5.0, 0.3, k=40, success=False) == pytest.approx(r2)


def test_default_step_scale_puts_normal_at_the_pace_that_just_reaches_the_goal():
    r = FuzzyReward()
    assert r.step_max == pytest.approx(2 * 0.036 / 50)
    # depth VG, contact VG: the step grade alone decides row of table a
    pace = 0.036 / 50  # [m/step]
    assert r.motion_grade(0.036, pace) == pytest.approx(PAPER_A[2][4])


def test_fig5_inputs_pick_the_paper_components():
    wrench = np.array([1.0, -2.0, 3.0, -40.0, 50.0, -60.0])  # Fx Fy Fz Mx My Mz
    force, moment = fig5_inputs(wrench)
    expected = {  # Fig. 5
        "x": (1.0, 50.0), "y": (2.0, 40.0), "z": (3.0, 50.0),
        "rx": (2.0, 40.0), "ry": (1.0, 50.0), "rz": (2.0, 60.0),
    }
    for k, d in enumerate(AXES):
        assert (force[k], moment[k]) == expected[d], d
    f2, m2 = fig5_inputs(np.stack([wrench, -wrench]))
    assert f2.shape == (2, 6)
    np.testing.assert_array_equal(f2[0], f2[1])


def test_bad_inputs_raise_one_line_errors(reward):
    cases = [
        (lambda: reward.r2(np.nan, 0.0, 0.0, 0.0), "depth"),
        (lambda: reward.r2(0.0, np.array([0.0, np.inf]), 0.0, 0.0), "step"),
        (lambda: reward.r2(0.0, 0.0, "big", 0.0), "force"),
        (lambda: reward.r1(51), "k = 51"),
        (lambda: reward.r1(-1), "k = -1"),
        (lambda: reward.r1(2.5), "k = 2.5"),
        (lambda: reward.reward(0, 0, 0, 0, k=3, success="yes"), "success"),
        (lambda: FuzzyReward(force_max=0.0), "force_max"),
        (lambda: FuzzyReward(k_max=0), "k_max"),
        (lambda: FuzzyReward(goal_depth=-0.036), "goal_depth"),
        (lambda: fig5_inputs([1.0, 2.0, 3.0]), "wrench"),
    ]
    for call, name in cases:
        with pytest.raises(ParameterError, match=name) as err:
            call()
        assert "\n" not in str(err.value)
