from dataclasses import dataclass
from typing import ClassVar

import pytest

from peginhole.config import NotebookConfig, ParameterError, bounded, check_range


@dataclass
class Demo(NotebookConfig):
    seeds: int = bounded(5, 1, 50)
    """independent learning seeds"""
    episodes: int = bounded(200, 1, 10_000)
    """training episodes per seed"""
    clearance_mm: float = bounded(0.04, 0.0, 3.0)
    """radial clearance [mm]"""
    stiffness: list[float] = bounded([1.0, 2.0], 0.1, 1000.0)
    """spring multipliers"""
    mode: str = bounded("dqn", choices=("dqn", "ddpg"))
    """learner"""

    QUICK: ClassVar[dict] = {"seeds": 2, "episodes": 10}

    def check(self):
        if self.seeds > self.episodes:
            raise ParameterError("seeds must not exceed episodes")


def test_from_namespace_picks_fields_and_ignores_other_globals():
    cfg = Demo.from_namespace({"seeds": 3, "In": [], "np": object(), "quick": False})
    assert cfg.seeds == 3 and cfg.episodes == 200 and cfg.quick is False


def test_int_is_accepted_for_float_and_converted():
    cfg = Demo.create(clearance_mm=1)
    assert isinstance(cfg.clearance_mm, float) and cfg.clearance_mm == 1.0


@pytest.mark.parametrize("kwargs, message", [
    ({"seeds": -1}, r"^seeds = -1 is out of range: allowed \[1, 50\]$"),
    ({"episodes": 2.5}, r"^episodes = 2.5 must be an integer$"),
    ({"clearance_mm": 5.0}, r"^clearance_mm = 5.0 is out of range: allowed \[0.0, 3.0\]$"),
    ({"stiffness": [1.0, -2.0]}, r"^stiffness = -2.0 is out of range"),
    ({"stiffness": []}, r"^stiffness must not be empty$"),
    ({"mode": "ppo"}, r"^mode = 'ppo' is not allowed: choose from \['dqn', 'ddpg'\]$"),
    ({"quick": "yes"}, r"^quick = 'yes' must be True or False$"),
    ({"n_jobs": 0}, r"^n_jobs = 0 is out of range"),
    ({"seedz": 3}, r"^unknown parameter 'seedz' for Demo \(known: "),
    ({"seeds": 9, "episodes": 5}, r"^seeds must not exceed episodes$"),
])
def test_bad_values_give_one_line_errors_naming_the_parameter(kwargs, message):
    with pytest.raises(ParameterError, match=message) as info:
        Demo.create(**kwargs)
    assert "\n" not in str(info.value)


def test_quick_replaces_only_budgets_left_at_their_full_default():
    cfg = Demo.create(quick=True)
    assert (cfg.seeds, cfg.episodes) == (2, 10)
    cfg = Demo.create(quick=True, seeds=3)
    assert (cfg.seeds, cfg.episodes) == (3, 10)
    assert Demo.create().episodes == 200


def test_check_range_open_bounds():
    check_range("x", 5, lo=0)
    with pytest.raises(ParameterError, match=r"x = -1 is out of range: allowed >= 0"):
        check_range("x", -1, lo=0)
    with pytest.raises(ParameterError, match=r"allowed <= 1"):
        check_range("x", 2, hi=1)


NOTEBOOK_CONFIGS = {"00": "peginhole.experiments.sim_validation:Config",
                    "01": "peginhole.experiments.search_mlp:Config",
                    "02": "peginhole.experiments.fuzzy_q_insert:Config",
                    "03": "peginhole.experiments.gvf_fldvtsp:Config",
                    "04": "peginhole.experiments.passive_compliance:Config"}


@pytest.mark.parametrize("key", sorted(NOTEBOOK_CONFIGS))
def test_parameters_cell_mirrors_the_config_field_for_field(key):
    """Every config field is a literal in the notebook's parameters cell, with the config's
    default, so ``-p NAME VALUE`` can set any of them and the cell documents the run."""
    import dataclasses
    import importlib

    from peginhole.runner import discover, notebook_parameters

    module, name = NOTEBOOK_CONFIGS[key].split(":")
    cls = getattr(importlib.import_module(module), name)
    cell = notebook_parameters(discover()[key])
    fields = [f.name for f in dataclasses.fields(cls)]
    assert list(cell) == fields, f"notebook {key}: parameters cell {list(cell)} != config fields {fields}"
    defaults = cls()
    for f in fields:
        assert eval(cell[f]) == getattr(defaults, f), f"notebook {key}: {f} = {cell[f]} differs from the config"


@pytest.mark.parametrize("key", sorted(NOTEBOOK_CONFIGS))
def test_parameters_cell_says_the_meaning_and_unit_of_every_line(key):
    """Each line of the parameters cell carries the first line of its field's docstring as a
    comment, exactly as ``tools/sync_parameters.py`` writes it (one source for both)."""
    import importlib
    import json

    from peginhole.config import field_docs, parameters_cell
    from peginhole.runner import discover

    module, name = NOTEBOOK_CONFIGS[key].split(":")
    cls = getattr(importlib.import_module(module), name)
    nb = json.loads(discover()[key].read_text(encoding="utf-8"))
    cell = next(c for c in nb["cells"] if "parameters" in c["metadata"].get("tags", []))
    assert "".join(cell["source"]) == parameters_cell(cls), \
        f"notebook {key}: run tools/sync_parameters.py {discover()[key].name} {NOTEBOOK_CONFIGS[key]}"
    docs = field_docs(cls)
    assert all(docs.get(f) for f in docs) and set(docs) >= {"quick", "n_jobs"}


def test_field_docs_reads_each_fields_docstring_and_the_bases():
    from peginhole.config import field_docs, parameters_cell

    assert field_docs(Demo)["quick"].startswith("reduced budgets")
    cell = parameters_cell(Demo).splitlines()
    assert cell[0].startswith("quick = False  # reduced budgets")
    assert any(line.startswith('out_dir = ""  # ') for line in cell)


def test_result_dict_leaves_out_exactly_the_run_settings():
    from peginhole.config import RUN_SETTINGS

    cfg = Demo.create(n_jobs=2, out_dir="/tmp/x", cache_dir="/tmp/y", seeds=3)
    full, result = cfg.as_dict(), cfg.result_dict()
    assert set(full) - set(result) == set(RUN_SETTINGS)
    assert result["seeds"] == 3 and result["quick"] is False
