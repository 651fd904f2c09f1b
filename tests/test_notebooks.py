"""Quick papermill runs of every notebook: no cell may raise, claims are recorded, and the same
parameters and seeds give a byte-identical claims.json."""

import hashlib
import json
import math
import subprocess
import sys

import nbformat
import pytest

from peginhole import paths
from peginhole.ledger import VERDICTS
from peginhole.runner import discover

pytestmark = [pytest.mark.notebooks, pytest.mark.xdist_group("notebooks")]


def _reproduce_quick(build_dir):
    return subprocess.run(
        [sys.executable, "-m", "peginhole", "reproduce", "--quick", "--jobs", "2", "--quiet",
         "--build-dir", str(build_dir)], capture_output=True, text=True, timeout=1800)


def _digest(paths_):
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in paths_}


@pytest.fixture(scope="module")
def quick_build(tmp_path_factory):
    committed = _digest(discover().values())
    results = _digest(p for p in paths.RESULTS_DIR.rglob("*") if p.is_file())
    build = tmp_path_factory.mktemp("quick_a")
    out = _reproduce_quick(build)
    assert out.returncode == 0, out.stdout + out.stderr
    assert _digest(discover().values()) == committed, "a quick run touched committed notebooks"
    assert _digest(p for p in paths.RESULTS_DIR.rglob("*") if p.is_file()) == results, \
        "a quick run wrote into results/"
    return build


def test_every_notebook_ran_without_an_error_output(quick_build):
    for path in discover().values():
        nb = nbformat.read(quick_build / "notebooks" / path.name, as_version=4)
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                  if o.get("output_type") == "error"]
        assert not errors, f"{path.name}: {errors[0]['ename']}: {errors[0]['evalue']}"
        assert any("parameters" in c.metadata.get("tags", []) for c in nb.cells)
        assert any("injected-parameters" in c.metadata.get("tags", []) for c in nb.cells)


def test_recorded_claims_are_well_formed(quick_build):
    merged = json.loads((quick_build / "results" / "claims.json").read_text())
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
    report = (quick_build / "results" / "REPORT.md").read_text()
    for paper in ("p1", "p2", "p3"):
        assert f"## {paper}:" in report


def test_same_parameters_and_seeds_give_identical_claims(quick_build, tmp_path):
    out = _reproduce_quick(tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    first = (quick_build / "results" / "claims.json").read_bytes()
    second = (tmp_path / "results" / "claims.json").read_bytes()
    assert first == second
