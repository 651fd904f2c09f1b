"""Every public entry point answers bad input with one ParameterError line naming the argument:
env constructors, step(), the notebooks' configs (table-driven)."""

import math

import gymnasium as gym
import numpy as np
import pytest

import peginhole  # noqa: F401  (registers the envs)
from peginhole.config import ParameterError
from peginhole.envs.impedance import VariableImpedanceWrapper
from peginhole.experiments.fuzzy_q_insert import Config as InsertConfig
from peginhole.envs.dual_peg import DirectionImpedanceWrapper, DualPegTask, make_dual_peg_env
from peginhole.experiments.gvf_fldvtsp import Config as GVFConfig
from peginhole.experiments.passive_compliance import Config as CompliantConfig
from peginhole.experiments.search_mlp import Config as SearchConfig

NAN, INF = float("nan"), float("inf")


def _one_line(exc: pytest.ExceptionInfo, name: str) -> None:
    text = str(exc.value)
    assert "\n" not in text and name in text, text


INSERT_CTOR = [
    ("clearance_mm", NAN), ("clearance_mm", "1"), ("clearance_mm", None), ("clearance_mm", 9.0),
    ("peg_diameter_mm", INF), ("peg_diameter_mm", [30.0]), ("chamfer_mm", -1.0),
    ("chamfer_angle_deg", NAN), ("hole_depth_mm", "40"), ("goal_depth_mm", NAN),
    ("init_offset_mm", NAN), ("init_tilt_deg", INF), ("init_height_mm", -1.0),
    ("max_steps", 3.5), ("max_steps", True), ("control_dt", NAN), ("control_dt", 0.0075),
    ("force_limit_n", "80"), ("torque_limit_nm", -1.0), ("friction", NAN), ("friction", -0.1),
    ("pegs", 3), ("pegs", 1.0), ("hole_facets", 47.5), ("physics_dt", 0.1), ("render_mode", "text"),
]


@pytest.mark.parametrize(("name", "value"), INSERT_CTOR)
def test_insert_env_constructor_rejects(name, value):
    with pytest.raises(ParameterError) as exc:
        gym.make("peginhole/Insert-v0", **{name: value})
    _one_line(exc, name)


PLANAR_CTOR = [("stiffness_scale", NAN), ("stiffness_scale", "1"), ("noise_sigma", -0.1),
               ("duration", INF), ("control_period", 0.015), ("control_period", NAN),
               ("peg_width", NAN), ("hole_width", 0.03), ("render_mode", "text")]


@pytest.mark.parametrize(("name", "value"), PLANAR_CTOR)
def test_planar_env_constructor_rejects(name, value):
    with pytest.raises(ParameterError) as exc:
        gym.make("peginhole/PlanarCompliant-v1", **{name: value})
    _one_line(exc, name)


BAD_ACTIONS = [np.zeros(5), np.zeros((2, 3)), [NAN] * 6, "abc", None]


@pytest.fixture(scope="module")
def insert_env():
    env = gym.make("peginhole/Insert-v0", ft_noise=False)
    env.reset(seed=0)
    yield env
    env.close()


@pytest.mark.parametrize("action", BAD_ACTIONS, ids=["5", "2x3", "nan", "str", "none"])
def test_insert_env_step_rejects(insert_env, action):
    with pytest.raises(ParameterError) as exc:
        insert_env.step(action)
    _one_line(exc, "action")


@pytest.mark.parametrize("action", [np.zeros(6), [NAN, 0, 0], "abc"], ids=["6", "nan", "str"])
def test_planar_env_step_rejects(action):
    env = gym.make("peginhole/PlanarCompliant-v1")
    env.reset(seed=0)
    with pytest.raises(ParameterError) as exc:
        env.step(action)
    _one_line(exc, "action")


@pytest.mark.parametrize("action", [np.zeros(5), [NAN] * 6], ids=["5", "nan"])
def test_impedance_wrapper_step_rejects(action):
    env = VariableImpedanceWrapper(gym.make("peginhole/Insert-v0", ft_noise=False), max_steps=3)
    env.reset(seed=0)
    with pytest.raises(ParameterError) as exc:
        env.step(action)
    _one_line(exc, "action")
    env.close()


CONFIGS = [
    (SearchConfig, "seeds", 0), (SearchConfig, "seeds", "5"), (SearchConfig, "clearance_mm", NAN),
    (SearchConfig, "force_target_n", INF), (SearchConfig, "ft_noise", 1),
    (InsertConfig, "episodes", 2.5), (InsertConfig, "learning_rate", NAN), (InsertConfig, "constant_b", 500.0),
    (CompliantConfig, "stiffness", [1.0, NAN]), (CompliantConfig, "alpha", "0.6"), (CompliantConfig, "trials", -1),
    (CompliantConfig, "no_such_parameter", 1),
    (GVFConfig, "seeds", 0), (GVFConfig, "alpha0", NAN), (GVFConfig, "gammas", [0.4, INF]),
    (GVFConfig, "scene", "loose"), (GVFConfig, "init_pose", "exact"), (GVFConfig, "physics_dt", 0.01),
    (GVFConfig, "chamfers_mm", "1.0"),
]


DUAL_PEG_CTOR = [("scene", "loose"), ("init_pose", 1), ("chamfer_mm", NAN), ("hole_depth_mm", "12"),
                 ("goal_depth_mm", INF), ("goal_depth_mm", 11.5), ("physics_dt", 0.1), ("max_steps", 2.5)]


@pytest.mark.parametrize(("name", "value"), DUAL_PEG_CTOR)
def test_dual_peg_env_constructor_rejects(name, value):
    with pytest.raises(ParameterError) as exc:
        make_dual_peg_env(**{name: value})
    _one_line(exc, name)


@pytest.mark.parametrize("action", [np.zeros(5), [NAN] * 6, 6, 2.0, "x"], ids=["5", "nan", "6", "float", "str"])
def test_dual_peg_task_step_rejects(action):
    task = DualPegTask(make_dual_peg_env(ft_noise=False))
    env = task if np.ndim(action) else DirectionImpedanceWrapper(task, [0.01] * 6)
    env.reset(seed=0)
    with pytest.raises(ParameterError) as exc:
        env.step(action)
    _one_line(exc, "action")
    env.close()


@pytest.mark.parametrize(("cls", "name", "value"), CONFIGS,
                         ids=[f"{c.__module__.rsplit('.', 1)[-1]}.{n}={v!r}" for c, n, v in CONFIGS])
def test_notebook_configs_reject(cls, name, value):
    with pytest.raises(ParameterError) as exc:
        cls.create(**{name: value})
    _one_line(exc, name)


def test_good_values_still_pass():
    assert math.isclose(SearchConfig.create(clearance_mm=0.5).clearance_mm, 0.5)
    env = gym.make("peginhole/Insert-v0", clearance_mm=0.04, goal_depth_mm=5.0, ft_noise=False)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.zeros(6, dtype=np.float32))
    assert obs.shape == (12,) and np.all(np.isfinite(obs))
    env.close()
