"""The runner's command-line contract, parameter validation, caching and error reporting."""

import json
import subprocess
import sys

import pytest

from peginhole import jobs, paths, runner
from peginhole.__main__ import main
from peginhole.config import NotebookConfig
from peginhole.run import Run
from peginhole.runner import (RunnerError, clear_caches, discover, make_plan, parse_value,
                              reproduce)

EXPECTED = {"00": "00_sim_validation", "01": "01_search_mlp", "02": "02_fuzzy_q_insert", "03": "03_gvf_fldvtsp",
            "04": "04_passive_compliance"}


def test_the_five_notebooks_are_discovered():
    assert {k: p.stem for k, p in discover().items()} == EXPECTED


@pytest.mark.parametrize("text, value", [("3", 3), ("0.5", 0.5), ("true", True),
                                         ("[1, 2]", [1, 2]), ("dqn", "dqn")])
def test_parse_value(text, value):
    assert parse_value(text) == value


def test_only_selects_and_rejects_unknown_numbers():
    assert list(make_plan(only=["3"]).notebooks) == ["03"]
    with pytest.raises(RunnerError, match=r"--only 07: no such notebook"):
        make_plan(only=["07"])


def test_unknown_and_reserved_parameters_are_rejected():
    with pytest.raises(RunnerError, match=r"-p seedz: unknown parameter for notebook\(s\) 01"):
        make_plan(only=["01"], params=[("seedz", "3")])
    with pytest.raises(RunnerError, match=r"-p quick: set by the runner"):
        make_plan(params=[("quick", "true")])


def test_jobs_bound_the_notebooks_at_once_and_each_notebook_may_use_every_core():
    plan = make_plan(jobs=4, only=["01", "02"])
    assert plan.jobs == 2 and all(p["n_jobs"] == 4 for p in plan.parameters.values())
    plan = make_plan(jobs=2)
    assert plan.jobs == 2 and all(p["n_jobs"] == 2 for p in plan.parameters.values())
    plan = make_plan(jobs=2, only=["03"], quick=True)
    assert plan.jobs == 1 and plan.parameters["03"] == {"quick": True, "n_jobs": 2}
    with pytest.raises(RunnerError, match=r"--jobs 0: must be >= 1"):
        make_plan(jobs=0)


def test_quick_runs_never_write_into_the_repository_results(tmp_path):
    plan = make_plan(quick=True)
    assert plan.results_dir == paths.QUICK_DIR / "results" and not plan.in_place
    assert make_plan().in_place and make_plan().results_dir == paths.RESULTS_DIR
    built = make_plan(build_dir=str(tmp_path), only=["01"])
    assert not built.in_place
    assert built.parameters["01"]["out_dir"] == str(tmp_path / "results")


def test_runs_at_other_parameters_leave_the_reference_alone_unless_in_place():
    committed = runner.notebook_parameters(runner.discover()["04"])["seeds"]  # as written in the cell
    assert parse_value(committed) != 3
    custom = make_plan(only=["04"], params=[("seeds", "3")])
    assert not custom.in_place and custom.results_dir == paths.CUSTOM_DIR / "results"
    assert custom.parameters["04"]["out_dir"] == str(paths.CUSTOM_DIR / "results")
    forced = make_plan(only=["04"], params=[("seeds", "3")], in_place=True)
    assert forced.in_place and forced.results_dir == paths.RESULTS_DIR
    # the committed value is no other parameter: such a run is the reference run
    same = make_plan(only=["04"], params=[("seeds", str(committed))])
    assert same.in_place and same.results_dir == paths.RESULTS_DIR
    with pytest.raises(RunnerError, match="--in-place"):
        make_plan(quick=True, in_place=True)


def test_cli_says_where_a_run_at_other_parameters_writes(tmp_path, monkeypatch, capsys):
    seen = {}

    def fake_reproduce(plan, **kw):
        seen["plan"] = plan
        return 0
    monkeypatch.setattr(runner, "reproduce", fake_reproduce)
    assert main(["reproduce", "--only", "04", "-p", "seeds", "3"]) == 0
    assert seen["plan"].results_dir == paths.CUSTOM_DIR / "results"
    assert main(["reproduce", "--only", "04", "-p", "seeds", "3", "--in-place"]) == 0
    assert seen["plan"].in_place


def test_a_bad_parameter_stops_the_notebook_with_one_line_and_leaves_the_previous_report(tmp_path, capsys):
    plan = make_plan(build_dir=str(tmp_path), only=["01"], jobs=1, quick=True)
    previous = {"claims.json": "{}\n", "REPORT.md": "# the previous build's report\n",
                "claims/01_search_mlp.json": "{}\n"}
    for name, text in previous.items():
        (tmp_path / "results" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "results" / name).write_text(text)
    plan.parameters["01"]["n_jobs"] = 0          # out of NotebookConfig's range [1, 64]
    assert reproduce(plan, log=False) == 1
    out, err = capsys.readouterr()
    err = err.strip().splitlines()
    assert len(err) == 1
    assert "01_search_mlp failed in cell [" in err[0]
    assert "ParameterError: n_jobs = 0 is out of range: allowed [1, 64]" in err[0]
    assert f"(see {tmp_path}/staging/01_search_mlp/01_search_mlp.ipynb)" in err[0]  # the executed copy, kept
    assert "1 notebook(s) failed (01_search_mlp): nothing of it was written" in out and "wrote" not in out
    assert {p.relative_to(tmp_path / "results").as_posix(): p.read_text()
            for p in (tmp_path / "results").rglob("*") if p.is_file()} == previous


def test_the_command_that_resumes_a_run_repeats_its_options_but_fresh(tmp_path):
    plan = make_plan(build_dir=str(tmp_path), only=["01", "04"], jobs=2, quick=True, params=[("seeds", "3")])
    assert plan.command(["04"]) == (f"python -m peginhole reproduce --quick --jobs 2 -p seeds 3 --build-dir {tmp_path} "
                                    "--only 04")
    assert make_plan(only=["04"]).command(["04"], quiet=True) == "python -m peginhole reproduce --only 04 --quiet"


def test_a_run_under_the_runner_writes_into_its_stage_and_prints_the_final_paths(tmp_path, monkeypatch):
    stage, results = tmp_path / "stage" / "results", tmp_path / "results"
    monkeypatch.setenv(paths.STAGE_ENV, str(stage))
    monkeypatch.setenv(paths.STAGE_FOR_ENV, str(results))
    run = Run("02_fuzzy_q_insert", NotebookConfig.create(quick=True, out_dir=str(results)))
    assert run.results_dir == results and run.fig_dir == stage / "figures" / "02_fuzzy_q_insert"
    assert (stage / "claims" / "02_fuzzy_q_insert.json").exists() and not results.exists()
    monkeypatch.setenv(paths.STAGE_FOR_ENV, str(paths.RESULTS_DIR))
    monkeypatch.setenv(paths.STAGE_ENV, str(paths.BUILD_DIR / "full" / "staging" / "x" / "results"))
    assert paths.relative(paths.staged(paths.RESULTS_DIR) / "figures" / "a.png") == "results/figures/a.png"
    assert paths.relative(paths.RESULTS_DIR / "data" / "b.csv") == "results/data/b.csv"
    with pytest.raises(ValueError, match=f"{paths.STAGE_ENV}: the runner stages"):
        Run("02_fuzzy_q_insert", NotebookConfig.create(quick=True, out_dir=str(results)))


def test_cli_reports_bad_command_lines_in_one_line():
    out = subprocess.run([sys.executable, "-m", "peginhole", "reproduce", "--only", "09"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip() == "error: --only 09: no such notebook (have 00, 01, 02, 03, 04)"


def test_cached_stage_is_computed_once_and_fresh_clears_it(tmp_path):
    calls = tmp_path / "calls.txt"

    def expensive(seed, size):
        with open(calls, "a") as fh:
            fh.write(f"{seed}\n")
        return [seed] * size

    cfg = NotebookConfig.create(quick=True, out_dir=str(tmp_path / "results"),
                                cache_dir=str(tmp_path / "cache"))
    run = Run("01_search_mlp", cfg)
    f = run.cached(expensive)
    assert f(seed=1, size=3) == [1, 1, 1] and f(seed=1, size=3) == [1, 1, 1]
    assert f(seed=2, size=3) == [2, 2, 2]
    assert calls.read_text().split() == ["1", "2"]            # the repeat came from disk
    again = Run("01_search_mlp", cfg).cached(expensive)        # an interrupted run resumes
    assert again(seed=1, size=3) == [1, 1, 1]
    assert calls.read_text().split() == ["1", "2"]
    other = tmp_path / "cache" / "02_fuzzy_q_insert"
    other.mkdir(parents=True)
    plan = make_plan(build_dir=str(tmp_path), only=["01"], jobs=1, quick=True)
    assert (tmp_path / "cache" / "01_search_mlp").exists()
    clear_caches(plan)                                         # what --fresh does first
    assert not (tmp_path / "cache" / "01_search_mlp").exists() and other.exists()
    again = Run("01_search_mlp", cfg).cached(expensive)
    assert again(seed=1, size=3) == [1, 1, 1]
    assert calls.read_text().split() == ["1", "2", "1"]       # --fresh recomputed it


def test_map_seeds_keeps_order_in_parallel(tmp_path):
    cfg = NotebookConfig.create(n_jobs=2, out_dir=str(tmp_path), cache_dir=str(tmp_path / "c"))
    run = Run("01_search_mlp", cfg)
    assert run.map_seeds(_square, [3, 1, 2], offset=1) == [10, 2, 5]


def _square(seed, offset):
    return seed * seed + offset


@pytest.mark.parametrize("n_jobs", [1, 2])
def test_map_calls_passes_each_calls_keywords_and_the_shared_ones_in_order(tmp_path, n_jobs):
    cfg = NotebookConfig.create(n_jobs=n_jobs, out_dir=str(tmp_path), cache_dir=str(tmp_path / "c"))
    run = Run("01_search_mlp", cfg)
    calls = [{"seed": 3, "offset": 0}, {"seed": 1, "offset": 10}, {"seed": 2, "offset": 100}]
    assert run.map_calls(_square, calls) == [9, 11, 104]
    assert run.map_calls(_square, [{"seed": 2}], offset=1) == [5]


def test_run_writes_params_beside_claims(tmp_path):
    cfg = NotebookConfig.create(quick=True, out_dir=str(tmp_path))
    Run("02_fuzzy_q_insert", cfg)
    doc = json.loads((tmp_path / "claims" / "02_fuzzy_q_insert.json").read_text())
    assert doc == {"notebook": "02_fuzzy_q_insert", "params": {"quick": True}, "claims": {}}


def test_source_digest_changes_with_any_source_file(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sim").mkdir(parents=True)
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "sim" / "b.py").write_text("y = 2\n")
    first = paths.source_digest(pkg)
    assert paths.source_digest(pkg) == first
    (pkg / "sim" / "b.py").write_text("y = 3\n")
    assert paths.source_digest(pkg) != first
    assert len(first) == 12 and paths.source_digest() == paths.source_digest()


def test_cache_lives_under_the_source_digest_and_older_ones_are_removed(tmp_path):
    stale = tmp_path / "cache" / "01_search_mlp" / "0123456789ab"
    stale.mkdir(parents=True)
    cfg = NotebookConfig.create(out_dir=str(tmp_path / "r"), cache_dir=str(tmp_path / "cache"))
    run = Run("01_search_mlp", cfg)
    assert run.cache_dir == tmp_path / "cache" / "01_search_mlp" / paths.source_digest()
    assert not stale.exists()


def test_readme_block_shows_each_notebook_and_the_whole_collection(tmp_path):
    import json

    from peginhole.runner import README_END, README_START, update_readme

    every = sorted(discover())
    (tmp_path / "timings.json").write_text(json.dumps(
        {"01_a": 120.0, "02_b": 60.0, "_machine": "2 cores",
         "_collection": {"seconds": 150.0, "jobs": 2, "notebooks": every}}))
    (tmp_path / "REPORT.md").write_text("# Report\n\nbody line\n\n## p1: x\n\n![f](figures/a.png)\n")
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{README_START}\nold\n{README_END}\ntail\n")
    update_readme(readme, tmp_path)
    text = readme.read_text()
    assert "| `01_a` | 2.0 min |" in text and "| `02_b` | 1.0 min |" in text
    assert "**2.5 min** wall" in text and "2 notebooks at a time" in text
    assert "old" not in text and text.startswith("intro\n") and text.endswith("tail\n")
    assert "](results/figures/a.png)" in text and "### p1: x" in text
    # a whole-collection time from before a notebook was added says nothing about today's collection
    (tmp_path / "timings.json").write_text(json.dumps(
        {"01_a": 120.0, "_collection": {"seconds": 150.0, "jobs": 2, "notebooks": every[:-1]}}))
    update_readme(readme, tmp_path)
    text = readme.read_text()
    assert "**2.5 min** wall" not in text and "has not been regenerated in one run yet" in text


def _completes(job, stop=None):
    """A stand-in for a notebook's job: an executed notebook that recorded nothing, in 1 s."""
    import nbformat

    job.notebook.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nbformat.v4.new_notebook(), job.notebook)
    return {"ok": True, "seconds": 1.0}


def test_runs_at_the_papers_budgets_record_their_wall_time_for_the_targets(tmp_path, monkeypatch):
    monkeypatch.setattr(jobs, "run", _completes)
    plan = make_plan(build_dir=str(tmp_path / "a"), only=["01", "04"], jobs=1)
    assert reproduce(plan, log=False) == 0
    timings = json.loads((plan.results_dir / "timings.json").read_text())
    assert set(timings["_runs"]) == {"01+04"} and timings["_runs"]["01+04"]["jobs"] == 1
    assert "_collection" not in timings  # not every notebook ran
    cut = make_plan(build_dir=str(tmp_path / "b"), only=["01"], jobs=1, params=[("seeds", "2")])
    assert reproduce(cut, log=False) == 0  # a cut budget is not a measurement of the targets
    assert "_runs" not in json.loads((cut.results_dir / "timings.json").read_text())


def test_a_run_resumed_from_cached_stages_does_not_record_its_time(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(jobs, "run", _completes)
    plan = make_plan(build_dir=str(tmp_path / "a"), only=["01", "04"], jobs=1)
    cfg = NotebookConfig.create(out_dir=str(tmp_path / "r"), cache_dir=str(plan.cache_dir))
    stage = Run("01_search_mlp", cfg).cache_dir / "joblib" / "f" / "0a1b"  # where the notebook's run caches
    stage.mkdir(parents=True)
    (stage / "output.pkl").write_bytes(b"")
    assert runner.cached_stages(plan, "01_search_mlp") == 1 and runner.cached_stages(plan, "04_passive_compliance") == 0
    assert reproduce(plan, log=False) == 0
    timings = json.loads((plan.results_dir / "timings.json").read_text())
    assert "04_passive_compliance" in timings and "01_search_mlp" not in timings
    assert "_runs" not in timings  # the pair's wall time includes a resumed notebook
    assert "01_search_mlp resumed: it reused 1 cached stage(s)" in capsys.readouterr().out


def test_notebooks_run_side_by_side_and_each_moves_into_place_when_it_completes(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(jobs, "run", _completes)
    plan = make_plan(build_dir=str(tmp_path), only=["01", "04"], jobs=2, quick=True)
    assert reproduce(plan, log=False) == 0
    assert sorted(p.name for p in (tmp_path / "notebooks").iterdir()) == ["01_search_mlp.ipynb",
                                                                           "04_passive_compliance.ipynb"]
    assert "with the new results of " in capsys.readouterr().out
    assert not any((tmp_path / "staging").glob("0*"))  # a written notebook's stage is removed


def test_ctrl_c_names_where_each_notebook_was_and_resumes_those_not_written(tmp_path, monkeypatch, capsys):
    import os
    import signal
    import time

    def job(job, stop):
        if job.key == "01":
            return _completes(job)
        os.kill(os.getpid(), signal.SIGINT)   # Ctrl-C while notebook 03 runs
        while not stop():
            time.sleep(0.01)
        return {"ok": False, "stopped": True}

    monkeypatch.setattr(jobs, "run", job)
    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal
    try:
        plan = make_plan(build_dir=str(tmp_path), only=["01", "03", "04"], jobs=1, quick=True)
        assert reproduce(plan, log=False) == 130
    finally:
        signal.signal(signal.SIGINT, before)
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"interrupted: 03_gvf_fldvtsp stopped before its first cell, 04_passive_compliance had not "
                   f"started; nothing of them was written; resume with: python -m peginhole reproduce --quick "
                   f"--jobs 1 --build-dir {tmp_path} --only 03 04 --quiet"]
    assert [p.name for p in (tmp_path / "notebooks").iterdir()] == ["01_search_mlp.ipynb"]


def _notebook(path, source):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(source)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def test_what_a_jobs_processes_write_below_logging_stays_off_the_terminal_and_names_a_crash(tmp_path, capfd):
    """A kernel's own writes to file descriptor 2 (its shutdown notices) go to the job's
    ``process.err``; a job process that dies without an outcome is reported with its last line."""
    quiet = _notebook(tmp_path / "quiet.ipynb", "import os\nos.write(2, b'noise from the kernel\\n')")
    dies = _notebook(tmp_path / "dies.ipynb", "import os, signal\nos.write(2, b'last words\\n')\n"
                                              "os.kill(os.getppid(), signal.SIGKILL)")
    done = jobs.run(jobs.Job("90", str(quiet), str(tmp_path / "a"), str(tmp_path / "results"), log=False))
    assert done["ok"], done
    assert "noise from the kernel" in (tmp_path / "a" / jobs.ERR).read_text()
    died = jobs.run(jobs.Job("91", str(dies), str(tmp_path / "b"), str(tmp_path / "results"), log=False))
    assert died["ok"] is False and died["error"] == "the notebook's process ended with exit code -9: last words"
    assert capfd.readouterr().err == ""
