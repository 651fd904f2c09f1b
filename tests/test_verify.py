"""``python -m peginhole verify``: a rerun's claims against the committed ones (:mod:`peginhole.verify`)."""

from __future__ import annotations

import json
import math
import shutil

import pytest

from peginhole import paths, verify
from peginhole.__main__ import main


def claim(mean: float, ci: tuple[float, float], verdict: str = "reproduced", values: list[float] | None = None) -> dict:
    return {"mean": mean, "ci95": list(ci), "n": 3, "verdict": verdict, "rule": "r", "values": values or [mean] * 3}


def outcome(old: dict, new: dict, tolerance: float = 1.0) -> verify.ClaimCheck:
    (check,) = verify.compare_claims({"c": old}, {"c": new}, tolerance=tolerance)
    return check


def test_a_claim_equal_in_every_field_is_identical_and_a_last_digit_makes_it_not():
    assert outcome(claim(0.5, (0.4, 0.6)), claim(0.5, (0.4, 0.6))).outcome == verify.IDENTICAL
    moved = claim(0.5, (0.4, 0.6), values=[0.5, 0.5, 0.5 + 1e-15])
    check = outcome(claim(0.5, (0.4, 0.6)), moved)
    assert check.outcome == verify.WITHIN and check.shift == 0.0


def test_the_mean_shift_is_counted_in_half_widths_of_the_committed_ci():
    # committed CI [0.4, 0.6]: half-width 0.1; the rerun's mean 0.55 moved 0.5 of it, 0.75 moved 2.5
    assert outcome(claim(0.5, (0.4, 0.6)), claim(0.55, (0.3, 0.8))).shift == pytest.approx(0.5)
    far = outcome(claim(0.5, (0.4, 0.6)), claim(0.75, (0.7, 0.8)))
    assert far.shift == pytest.approx(2.5) and far.outcome == verify.OUTSIDE
    assert outcome(claim(0.5, (0.4, 0.6)), claim(0.75, (0.7, 0.8)), tolerance=3).outcome == verify.WITHIN


def test_a_changed_verdict_fails_even_when_the_mean_is_unchanged():
    check = outcome(claim(0.5, (0.4, 0.6)), claim(0.5, (0.4, 0.6), verdict="inconclusive"))
    assert (check.outcome, check.committed, check.rerun) == (verify.VERDICT, "reproduced", "inconclusive")
    assert not verify.agrees({"nb": [check]})


def test_a_zero_width_ci_allows_no_move_and_equal_nans_are_no_move():
    assert outcome(claim(1.0, (1.0, 1.0)), claim(0.9, (0.8, 1.0))).shift == math.inf
    nan = claim(float("nan"), (float("nan"), float("nan")), verdict="not testable")
    assert outcome(nan, dict(nan, values=[0.0])).shift == 0.0
    assert outcome(nan, claim(0.2, (0.1, 0.3), verdict="not testable")).shift == math.inf


def test_missing_claims_fail_new_ones_are_listed_without_failing():
    checks = verify.compare_claims({"a": claim(1, (0, 2)), "b": claim(1, (0, 2))},
                                   {"a": claim(1, (0, 2)), "z": claim(1, (0, 2))})
    assert [(c.claim, c.outcome) for c in checks] == [("a", verify.IDENTICAL), ("b", verify.MISSING), ("z", verify.NEW)]
    assert not verify.agrees({"nb": checks})
    assert verify.agrees({"nb": [c for c in checks if c.claim != "b"]})


@pytest.mark.parametrize("tolerance", [-1, float("nan"), float("inf"), "1"])
def test_a_bad_tolerance_is_refused_by_name(tolerance):
    with pytest.raises(verify.VerifyError, match="^tolerance = "):
        verify.compare_claims({}, {}, tolerance=tolerance)


def test_a_missing_or_foreign_claims_file_is_one_clear_error(tmp_path):
    with pytest.raises(verify.VerifyError, match="no claims file"):
        verify.read_claims(tmp_path / "00.json")
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(verify.VerifyError, match="unreadable claims file"):
        verify.read_claims(tmp_path / "x.json")
    (tmp_path / "y.json").write_text(json.dumps({"values": []}))
    with pytest.raises(verify.VerifyError, match="not a claims file"):
        verify.read_claims(tmp_path / "y.json")


def test_the_command_agrees_on_a_copy_of_the_committed_results_and_names_a_changed_claim(tmp_path, capsys):
    shutil.copytree(paths.RESULTS_DIR / "claims", tmp_path / "claims")
    assert main(["verify", "--against", str(tmp_path), "--only", "00"]) == 0
    assert "every claim identical to the committed one" in capsys.readouterr().out
    path = tmp_path / "claims" / "00_sim_validation.json"
    data = json.loads(path.read_text())
    first = next(iter(data["claims"]))
    data["claims"][first]["verdict"] = "changed"
    path.write_text(json.dumps(data))
    assert main(["verify", "--against", str(tmp_path), "--only", "00"]) == 1
    out = capsys.readouterr().out
    assert f"`{first}` | verdict differs" in out and "disagrees" in out


def test_the_command_refuses_a_folder_without_claims_and_a_negative_tolerance(tmp_path, capsys):
    assert main(["verify", "--against", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == f"error: --against {tmp_path}: no claims folder there or in its results folder"
    assert main(["verify", "--against", str(tmp_path), "--tolerance", "-1"]) == 2
    assert "--tolerance -1: must be >= 0" in capsys.readouterr().err


def test_the_command_reruns_with_nothing_cached_into_its_build_folder_then_compares(tmp_path, monkeypatch, capsys):
    from peginhole import runner
    seen = {}

    def fake_reproduce(plan, *, fresh, log):  # the run itself is the runner's (tested in test_runner)
        seen.update(fresh=fresh, results=plan.results_dir, notebooks=list(plan.notebooks), at_budget=plan.at_budget)
        shutil.copytree(paths.RESULTS_DIR / "claims", plan.results_dir / "claims")
        return 0

    monkeypatch.setattr(runner, "reproduce", fake_reproduce)
    assert main(["verify", "--only", "04", "--build-dir", str(tmp_path), "--quiet"]) == 0
    assert seen == {"fresh": True, "results": tmp_path.resolve() / "results", "notebooks": ["04"], "at_budget": True}
    assert "every claim identical to the committed one" in capsys.readouterr().out


def test_the_command_says_what_the_rerun_is_expected_to_take_and_which_times_predate_the_claims(tmp_path, monkeypatch):
    from peginhole import runner, timings
    from peginhole.__main__ import _expected_time

    (tmp_path / "claims").mkdir()
    (tmp_path / "claims" / "00_sim_validation.json").write_text("{}")
    (tmp_path / "claims" / "04_passive_compliance.json").write_text("{}")
    digest = timings.claims_digests(tmp_path)["00_sim_validation"]
    (tmp_path / "timings.json").write_text(json.dumps({
        "00_sim_validation": 480.0, "04_passive_compliance": 720.0,
        "_records": {"00_sim_validation": {"claims": digest}, "04_passive_compliance": {"claims": "an older file"}}}))
    monkeypatch.setattr(paths, "RESULTS_DIR", tmp_path)
    line = _expected_time(runner.make_plan(only=["00", "04"]))
    assert line == ("verify: the latest timed full runs of these notebooks took 20 min: 00_sim_validation 8 min, "
                    "04_passive_compliance 12 min (timed before its committed claims: may differ)")
    (tmp_path / "timings.json").write_text("{}")
    assert _expected_time(runner.make_plan(only=["00"])) == "verify: no recorded full-run time for these notebooks"
