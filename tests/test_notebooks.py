"""Quick papermill runs of every notebook, from the session's one quick build of the collection
(``quick_build`` in tests/conftest.py, in two parts that the two test workers build at the same
time): no cell may raise, every claim is recorded, a quick run writes only into its build
directory. That the same parameters and seeds give byte-identical claims is tested by running one
notebook again on a Dask cluster (tests/test_cluster.py)."""

import math

import nbformat
import pytest

from peginhole.ledger import VERDICTS, load_claims
from peginhole.runner import discover
from support.quick_runs import QUICK_PARTS

pytestmark = pytest.mark.notebooks
GROUP_A = pytest.mark.xdist_group("notebooks")
"""part a's xdist group, and the group of every test of the whole collection (a test with two
xdist_group marks joins their names into a third group)"""
PARTS = [pytest.param("a", marks=GROUP_A), pytest.param("b", marks=pytest.mark.xdist_group("notebooks_b"))]
"""the quick build's parts, each in the xdist group that builds it (part b's group also holds the
cluster rerun of one of its notebooks)"""


@pytest.mark.parametrize("part", PARTS)
def test_each_part_of_the_quick_build_has_its_own_xdist_worker(part, request):
    """Under ``pytest -n N --dist loadgroup`` (``make test``) each part's tests run on one worker, in
    a group of their own, so two workers build the two parts at once; a group that xdist does not
    honour (pytest-xdist 3.8 under pytest 9) leaves the parts in one chain."""
    if not getattr(request.config.option, "loadgroup", False):  # set on the workers of --dist loadgroup
        pytest.skip("not run with --dist loadgroup")
    group = request.node.get_closest_marker("xdist_group").args[0]  # the one its PARTS entry gives it
    assert request.node.nodeid.endswith(f"@{group}"), request.node.nodeid


@GROUP_A
def test_the_parts_of_the_quick_build_are_the_collection():
    keys = [k for part in QUICK_PARTS.values() for k in part]
    assert sorted(keys) == sorted(discover()), QUICK_PARTS


@pytest.mark.parametrize("part", PARTS)
def test_every_notebook_ran_without_an_error_output(part, request):
    build = request.getfixturevalue(f"quick_part_{part}")
    for key in QUICK_PARTS[part]:
        path = discover()[key]
        nb = nbformat.read(build.build / "notebooks" / path.name, as_version=4)
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                  if o.get("output_type") == "error"]
        assert not errors, f"{path.name}: {errors[0]['ename']}: {errors[0]['evalue']}"
        assert any("parameters" in c.metadata.get("tags", []) for c in nb.cells)
        assert any("injected-parameters" in c.metadata.get("tags", []) for c in nb.cells)


@GROUP_A
def test_a_quick_run_writes_only_into_its_build_directory(quick_build):
    assert not quick_build.committed_changed, f"a quick run changed committed notebooks: {quick_build.committed_changed}"
    assert not quick_build.results_changed, f"a quick run wrote into results/: {quick_build.results_changed}"
    assert not quick_build.temp_left, \
        f"a quick run left files in the system temporary directory: {quick_build.temp_left}"


@GROUP_A
def test_every_claim_is_recorded_by_the_quick_budgets(quick_build):
    """The quick budgets are the smallest that still reach every claim: each has a measurement."""
    merged = quick_build.claims
    assert set(merged["claims"]) == set(load_claims())
    missing = sorted(cid for cid, entry in merged["claims"].items() if not entry["n"])
    assert not missing, f"{len(missing)} claims not recorded by the quick run, e.g. {missing[:5]}"


@GROUP_A
def test_recorded_claims_are_well_formed(quick_build):
    merged = quick_build.claims
    assert set(merged["runs"]) == {p.stem for p in discover().values()}
    assert all(params.get("quick") is True for params in merged["runs"].values())
    for cid, entry in merged["claims"].items():
        assert entry["verdict"] in VERDICTS
        assert (entry["n"] == 0) == (entry["verdict"] == "not yet run"), cid
        kind = entry["compare"]["kind"]
        if kind == "trend" and entry["n"]:  # rows over the conditions, grouped by seed
            assert entry["n"] == len(set(entry.get("groups", range(len(entry["values"]))))), cid
            assert all(len(row) == len(entry["conditions"]) for row in entry["values"]), cid
        else:
            assert entry["n"] == len(entry["values"]), cid
        if kind == "paired" and entry["n"]:  # both arms kept beside the differences
            assert [len(a) for a in entry["arms"].values()] == [entry["n"]] * 2, cid
        flat = [v for row in entry["values"] for v in (row if isinstance(row, list) else [row])]
        assert all(math.isfinite(v) for v in flat), cid
    for report in quick_build.reports:
        for paper in ("p1", "p2", "p3", "w"):
            assert f"## {paper}:" in report


@GROUP_A
def test_notebook_03_records_every_claim_of_its_part_1(quick_build):
    """Figs. 7-10 and Section IV-B's time scale: each claim has a measurement from the quick run."""
    merged = quick_build.claims
    part1 = ["p2.fig7.random_pose_complicates_forces", "p2.fig8.hit_force_prediction_error",
             "p2.sec4b.time_scale_gamma096", "p2.fig9.small_gamma_more_accurate",
             "p2.fig10.offpolicy_prediction_error_pi1", "p2.fig10.error_grows_far_target"]
    for cid in part1:
        assert merged["claims"][cid]["n"] >= 2, cid  # the quick budget runs two seeds


@GROUP_A
def test_notebook_04_records_every_table_claim_under_both_contact_models(quick_build):
    """Tables II-IV: every claim has a measurement from the quick run for the paper's penalty
    contact (p3.table*) and for the impulse contact (p3.impulse.table*)."""
    merged = quick_build.claims
    ids = [cid for cid in load_claims() if cid.startswith(("p3.table", "p3.impulse.table"))]
    assert len(ids) == 40
    for cid in ids:
        assert merged["claims"][cid]["n"] >= 2, cid  # the quick budget runs two seeds


@GROUP_A
def test_notebook_03_records_every_claim_of_figs_11_to_18(quick_build):
    """Part 2: every claim of Figs. 11-18 has a measurement from the quick run, both arms of each
    paired claim per seed, and the measured quantities are within their ranges."""
    merged = quick_build.claims
    figs = {f"fig{k}" for k in range(11, 19)}
    part2 = [cid for cid in merged["claims"] if cid.startswith("p2.") and cid.split(".")[1] in figs]
    assert len(part2) == 18
    for cid in part2:
        entry = merged["claims"][cid]
        assert entry["n"] >= 2, cid
        if cid.endswith(("success_tight_fldvtsp_dqn", "success_tight_fldvtsp_ddpg", "success_tight_ddpg")):
            assert all(0.0 <= v <= 1.0 for v in entry["values"]), cid  # success rates
        if "time_reduction" in cid:  # assembly times are steps within the cap
            assert all(1 <= v <= 200 for arm in entry["arms"].values() for v in arm), cid


@GROUP_A
def test_notebook_03_records_every_claim_of_fig_19(quick_build):
    """Part 3: the fastest-of-five claim and one paired claim per baseline, with every seed's
    assembly times within the cap."""
    merged = quick_build.claims
    part3 = sorted(cid for cid in merged["claims"] if cid.startswith("p2.fig19."))
    assert part3 == ["p2.fig19.fastest_vs_model_based", "p2.fig19.less_time_than_be", "p2.fig19.less_time_than_ddpg",
                     "p2.fig19.less_time_than_dyna", "p2.fig19.less_time_than_gps"]
    for cid in part3:
        entry = merged["claims"][cid]
        assert entry["n"] >= 2, cid
        if cid.startswith("p2.fig19.less_time"):
            assert all(1 <= v <= 200 for arm in entry["arms"].values() for v in arm), cid
    assert all(v in (0.0, 1.0) for v in merged["claims"]["p2.fig19.fastest_vs_model_based"]["values"])
