import json
import math

import pytest
import yaml

import numpy as np

from peginhole.ledger import (VERDICTS, Claim, Ledger, LedgerError, blocked_kendall_tau, collect,
                              judge, load_claims, paired_differences, paper_value, row, summarize,
                              trend_statistic, verdict, verdict_counts, write_report)

CLAIMS = {
    "papers": {"p3": {"file": "x.txt", "title": "t", "notebooks": ["04"]}},
    "claims": [
        {"id": "p3.table2.success_1x", "notebook": "04", "source": "Table II",
         "claim": "success at 1x", "paper_value": 1.0, "unit": "fraction",
         "compare": {"kind": "close", "tol": 0.1}},
        {"id": "p3.fig5.cost_drops", "notebook": "04", "source": "Fig 5",
         "claim": "cost decreases", "paper_value": None, "unit": "",
         "compare": {"kind": "holds"}},
        {"id": "p1.table1.accuracy", "notebook": "01", "source": "Table 1",
         "claim": "accuracy", "paper_value": 0.79, "unit": "fraction",
         "compare": {"kind": "at_least", "threshold": 0.7}},
        {"id": "p3.fig8.no_convergence_100x", "notebook": "04", "source": "Fig 8",
         "claim": "100x does not converge", "paper_value": None, "unit": "",
         "compare": {"kind": "holds"}, "control": "p3.fig5.cost_drops"},
        {"id": "p3.table2.fewer_at_2x", "notebook": "04", "source": "Table II",
         "claim": "1x beats 2x", "paper_value": None, "unit": "fraction",
         "compare": {"kind": "paired", "arms": ["1x", "2x"], "direction": "greater"}},
        {"id": "p3.table2.decreases", "notebook": "04", "source": "Table II",
         "claim": "success falls with stiffness", "paper_value": None, "unit": "",
         "compare": {"kind": "trend", "over": "stiffness", "conditions": [1, 2, 4],
                     "direction": "decreasing"}},
        {"id": "p3.fig9.faster_than_baseline", "notebook": "04", "source": "Fig 9",
         "claim": "new is faster", "paper_value": None, "unit": "steps",
         "compare": {"kind": "paired", "arms": ["new", "old"], "direction": "less", "cap": "max_steps"}},
        {"id": "p3.sec5b.noise_force_error", "notebook": "04", "source": "V-B",
         "claim": "force error bound", "paper_value": 1.5, "unit": "Nm",
         "compare": {"kind": "close", "rel_tol": 0.15}, "role": "consistency_check"},
    ],
}


@pytest.fixture
def claims_file(tmp_path):
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(CLAIMS))
    return path


def _claim(kind, **kw):
    return Claim(id="p1.x.y", notebook="01", source="s", claim="c",
                 paper_value=kw.pop("paper_value", 1.0), unit="", compare={"kind": kind, **kw})


def test_summarize_mean_and_student_t_interval():
    s = summarize([1.0, 2.0, 3.0])
    half = 4.302652729911275 * 1.0 / math.sqrt(3)  # t_{0.975, 2} * s / sqrt(n)
    assert s["mean"] == pytest.approx(2.0)
    assert s["ci95"] == pytest.approx([2.0 - half, 2.0 + half])
    assert s["n"] == 3


def test_summarize_single_value_has_no_interval_and_rejects_nan():
    assert summarize([0.5]) == {"mean": 0.5, "ci95": None, "n": 1}
    with pytest.raises(LedgerError, match="finite"):
        summarize([1.0, float("nan")])
    with pytest.raises(LedgerError, match="no values"):
        summarize([])


def _c(kind, paper_value=1.0, **kw):
    role = kw.pop("role", "reproduction")
    extra = {k: kw.pop(k) for k in ("testable", "reason", "control", "computation") if k in kw}
    return Claim(id="p1.x.y", notebook="01", source="s", claim="c", paper_value=paper_value,
                 unit="", compare={"kind": kind, **kw}, role=role, **extra)


CLOSE = _c("close", tol=0.1, paper_value=1.0)                 # band [0.9, 1.1]
AT_LEAST = _c("at_least", threshold=0.5)
AT_MOST = _c("at_most", threshold=10.0)
HOLDS = _c("holds", paper_value=None)
PAIRED_LESS = _c("paired", paper_value=None, arms=["learned", "constant"], direction="less")
PAIRED_RED = _c("paired", paper_value=0.44, arms=["new", "old"], direction="greater",
                measure="reduction", threshold=0.22)
TREND_DOWN = _c("trend", paper_value=None, over="stiffness", conditions=[1, 2, 3, 4],
                direction="decreasing")

# (claim, values, expected verdict, a word the rule text must contain)
VERDICT_TABLE = [
    (CLOSE, [0.95, 1.0, 0.97], "reproduced", "inside"),
    (CLOSE, [1.0], "reproduced", "inside"),                     # one value: a point
    (CLOSE, [0.2, 0.3, 0.25], "not reproduced", "outside"),
    (CLOSE, [1.3, 1.25, 1.35], "not reproduced", "outside"),
    (CLOSE, [0.6, 1.0, 1.2, 1.4, 0.7], "inconclusive", "wider than"),   # CI wider than band
    (CLOSE, [0.86, 0.9, 0.94], "inconclusive", "straddles"),     # straddles the lower edge
    (CLOSE, [1.06, 1.1, 1.14], "inconclusive", "straddles"),     # straddles the upper edge
    (CLOSE, [0.89], "not reproduced", "outside"),
    (AT_LEAST, [0.8, 0.82, 0.79], "reproduced", ">="),
    (AT_LEAST, [0.5], "reproduced", ">="),                       # on the boundary counts
    (AT_LEAST, [0.1, 0.2, 0.15], "not reproduced", "other side"),
    (AT_LEAST, [0.9, 0.2, 0.9], "inconclusive", "contains"),
    (AT_MOST, [5.0, 6.0, 5.5], "reproduced", "<="),
    (AT_MOST, [20.0, 25.0, 22.0], "not reproduced", "other side"),
    (AT_MOST, [2.0, 18.0, 9.0], "inconclusive", "contains"),
    (HOLDS, [1, 1, 1, 1, 1], "reproduced", "5/5"),
    (HOLDS, [1, 1, 1, 1, 0], "reproduced", "4/5"),               # 80% boundary
    (HOLDS, [1, 1, 1, 0, 0], "partly", "3/5"),
    (HOLDS, [1, 1, 0, 0, 0], "partly", "2/5"),
    (HOLDS, [1, 0, 0, 0, 0], "not reproduced", "1/5"),           # 20% boundary
    (HOLDS, [0, 0, 0], "not reproduced", "0/3"),
    (PAIRED_LESS, [-3.0, -2.5, -3.5, -2.8], "reproduced", "learned - constant"),
    (PAIRED_LESS, [3.0, 2.5, 3.5, 2.8], "not reproduced", "other side"),
    (PAIRED_LESS, [-3.0, 2.5, -1.0, 0.5], "inconclusive", "contains 0"),
    (PAIRED_RED, [0.40, 0.45, 0.42], "reproduced", "reduction"),
    (PAIRED_RED, [0.05, 0.1, 0.08], "not reproduced", "other side"),
    (PAIRED_RED, [0.1, 0.4, 0.25], "inconclusive", "contains"),
    (TREND_DOWN, [[0.9, 0.7, 0.4, 0.1]] * 3 + [[0.8, 0.75, 0.3, 0.0]] * 2, "reproduced", "tau CI"),
    (TREND_DOWN, [[0.1, 0.4, 0.7, 0.9]] * 5, "not reproduced", "other side"),
    (TREND_DOWN, [[0.3, 0.2, 0.35, 0.25], [0.2, 0.3, 0.25, 0.3], [0.3, 0.3, 0.2, 0.3],
                  [0.25, 0.35, 0.3, 0.2], [0.2, 0.25, 0.3, 0.35]], "inconclusive", "contains"),
]


@pytest.mark.parametrize("claim, values, expected, word", VERDICT_TABLE)
def test_verdict_table(claim, values, expected, word):
    j = judge(claim, {"values": values})
    assert j["verdict"] == expected, j["rule"]
    assert word in j["rule"]


def test_every_kind_produces_each_of_its_outcomes():
    produced = {}
    for claim, values, expected, _ in VERDICT_TABLE:
        produced.setdefault(claim.kind, set()).add(expected)
    three = {"reproduced", "not reproduced", "inconclusive"}
    assert produced == {"close": three, "at_least": three, "at_most": three, "paired": three,
                        "trend": three, "holds": {"reproduced", "partly", "not reproduced"}}


def test_no_values_is_not_yet_run():
    for claim in (CLOSE, HOLDS, PAIRED_LESS, TREND_DOWN):
        assert verdict(claim, []) == "not yet run"


def test_inconclusive_rows_say_how_many_seeds_would_decide():
    rule = judge(CLOSE, {"values": [0.87, 0.92, 0.95]})["rule"]
    assert "about" in rule and "seeds" in rule
    need = int(rule.split("about ")[1].split()[0])
    assert need > 3                                    # more than the 3 seeds run
    assert "cannot decide" in judge(AT_LEAST, {"values": [0.4, 0.5, 0.6]})["rule"]   # mean on the edge


def test_paired_direction_needs_the_ci_to_exclude_zero():
    # a CI of the difference that ends exactly at 0 does not count as a direction
    c = _c("paired", paper_value=None, arms=["a", "b"], direction="greater")
    assert verdict(c, [0.0]) == "inconclusive"
    assert verdict(c, [0.5]) == "reproduced"
    assert verdict(c, [-0.5]) == "not reproduced"


def test_paired_differences_and_reductions():
    assert paired_differences([1.0, 2.0], [3.0, 2.5]) == [-2.0, -0.5]
    assert paired_differences([56.0, 30.0], [100.0, 60.0], "reduction") == [0.44, 0.5]
    with pytest.raises(LedgerError, match="one value per seed"):
        paired_differences([1.0, 2.0], [1.0])
    with pytest.raises(LedgerError, match="non-zero baseline"):
        paired_differences([1.0], [0.0], "reduction")


def test_blocked_kendall_tau_matches_scipy_on_one_row_and_ignores_seed_offsets():
    from scipy import stats as st
    y = [0.3, 0.1, 0.5, 0.2, 0.05]
    x = [1, 2, 3, 4, 8]
    assert blocked_kendall_tau([y], x) == pytest.approx(st.kendalltau(x, y).statistic)
    # two seeds with the same decreasing shape but very different levels: tau = -1
    assert blocked_kendall_tau([[0.9, 0.8, 0.7], [0.3, 0.2, 0.1]], [1, 2, 3]) == -1.0


def test_trend_statistic_detects_a_trend_and_not_noise():
    rng = np.random.default_rng(1)
    conds = [1.0, 2.0, 3.0, 4.0, 8.0]
    with_trend = np.array([1.0, 0.8, 0.5, 0.2, 0.0]) + rng.normal(0, 0.08, (5, 5))
    without = 0.3 + rng.normal(0, 0.08, (5, 5))
    t = trend_statistic(with_trend, conds)
    assert t["mean"] < -0.6 and t["ci95"][1] < 0 and t["n"] == 5
    u = trend_statistic(without, conds)
    assert u["ci95"][0] <= 0 <= u["ci95"][1] and abs(u["mean"]) < 0.3
    assert trend_statistic(with_trend, conds) == t              # fixed bootstrap seed
    # rows grouped by seed: the bootstrap resamples seeds, not rows
    g = trend_statistic(np.vstack([with_trend, with_trend]), conds, groups=list(range(5)) * 2)
    assert g["n"] == 5


# (claim read against a control, its values, the control's verdict, expected verdict)
CONTROL_TABLE = [
    # a negative claim ("X fails") that holds, with a working control: counts
    (_c("holds", paper_value=None, control="p1.x.control"), [1, 1, 1], "reproduced", "reproduced"),
    # ... and with a control that is only partly reproduced, or not measured: not testable
    (_c("holds", paper_value=None, control="p1.x.control"), [1, 1, 1], "partly", "not testable"),
    (_c("holds", paper_value=None, control="p1.x.control"), [1, 1, 1], None, "not testable"),
    # X did not fail, but the reference fails too: the comparison says nothing about the paper
    (_c("holds", paper_value=None, control="p1.x.control"), [0, 0, 0], "not reproduced", "not testable"),
    # a positive table cell read relative to the control's arm: its CI does not matter
    (_c("close", tol=0.1, paper_value=0.9, control="p1.x.control"), [0.9, 0.91, 0.89], "not reproduced",
     "not testable"),
    (_c("close", tol=0.1, paper_value=0.9, control="p1.x.control"), [0.2, 0.21, 0.19], "not reproduced",
     "not testable"),
    (_c("close", tol=0.1, paper_value=0.9, control="p1.x.control"), [0.2, 0.21, 0.19], "reproduced",
     "not reproduced"),
    (_c("trend", paper_value=None, over="stiffness", conditions=[1, 2, 3], direction="decreasing",
        control="p1.x.control"), [[0.9, 0.5, 0.1]] * 4, "inconclusive", "not testable"),
]


@pytest.mark.parametrize("claim, values, control, expected", CONTROL_TABLE)
def test_claims_read_against_a_control_need_it_reproduced(claim, values, control, expected):
    ctl = None if control is None else (control, "its rule")
    j = judge(claim, {"values": values}, control_verdict=ctl)
    assert j["verdict"] == expected, j["rule"]
    if expected == "not testable":
        assert "p1.x.control" in j["rule"] and (control or "not yet run") in j["rule"]
    else:
        assert "control `p1.x.control` reproduced" in j["rule"]


CAPPED = _c("paired", paper_value=None, arms=["new", "old"], direction="less", cap="max_steps")
CAPPED_RED = _c("paired", paper_value=0.44, arms=["new", "old"], direction="greater", measure="reduction",
                threshold=0.22, cap="max_steps")


def _capped_entry(a_rates, b_rates, a, b, measure="difference"):
    return {"values": paired_differences(a, b, measure), "arms": {"new": a, "old": b}, "cap": 200.0,
            "success": {"new": a_rates, "old": b_rates}, "success_time": {"new": a, "old": b}}


# (claim, entry, expected verdict, words the rule must contain)
CENSOR_TABLE = [
    # every run of the baseline at the cap: a failure rate, not a time
    (CAPPED, _capped_entry([0.9, 1.0, 0.95], [0.0, 0.0, 0.0], [40.0, 35.0, 45.0], [200.0] * 3), "not testable",
     ["censored", "new succeeds in 95% of its runs", "old succeeds in 0%", "old's runs"]),
    # some capped: 30% of the baseline's runs at the cap is more than the 20% allowed
    (CAPPED, _capped_entry([1.0] * 3, [0.7, 0.7, 0.7], [40.0, 35.0, 45.0], [90.0, 95.0, 85.0]), "not testable",
     ["censored", "old succeeds in 70%"]),
    # none (or few) capped: the restricted means are compared
    (CAPPED, _capped_entry([1.0] * 3, [0.9, 0.85, 0.95], [40.0, 35.0, 45.0], [90.0, 95.0, 85.0]), "reproduced",
     ["restricted mean time to the 200-step cap", "old succeeds in 90%"]),
    (CAPPED_RED, _capped_entry([1.0] * 3, [1.0] * 3, [40.0, 35.0, 45.0], [90.0, 95.0, 85.0], "reduction"),
     "reproduced", ["restricted mean"]),
    # no success rates recorded, but an arm at the cap in every seed: determined
    (CAPPED, {"values": [-160.0, -165.0], "arms": {"new": [40.0, 35.0], "old": [200.0, 200.0]}}, "not testable",
     ["censored", "old sits at the cap in 2 of 2 seeds", "at least 100%"]),
    # no success rates and no arm at the cap: cannot be told
    (CAPPED, {"values": [-60.0, -65.0], "arms": {"new": [40.0, 35.0], "old": [100.0, 100.0]}}, "not testable",
     ["without recorded success rates", "rerun notebook 01"]),
]


@pytest.mark.parametrize("claim, entry, expected, words", CENSOR_TABLE)
def test_comparisons_of_capped_times_are_read_only_when_uncensored(claim, entry, expected, words):
    j = judge(claim, entry, params={"max_steps": 200})
    assert j["verdict"] == expected, j["rule"]
    for w in words:
        assert w in j["rule"], (w, j["rule"])


def test_a_capped_claim_without_a_known_cap_is_not_testable():
    e = {"values": [-1.0, -2.0], "arms": {"new": [1.0, 2.0], "old": [2.0, 4.0]}}
    j = judge(CAPPED, e, params={})
    assert j["verdict"] == "not testable" and "max_steps" in j["rule"]


def test_untestable_claims_and_protocol_caps():
    c = _c("holds", paper_value=None, testable=False, reason="cannot fail here")
    assert judge(c, {"values": [1, 1]}) == {**judge(c, {"values": [1, 1]}), "verdict": "not testable",
                                           "rule": "cannot fail here"}
    capped = _c("at_most", threshold=240, cap_param="episodes")
    assert judge(capped, {"values": [100, 160]}, params={"episodes": 160})["verdict"] == "not testable"
    assert "episodes = 160" in judge(capped, {"values": [100, 160]}, params={"episodes": 160})["rule"]
    assert judge(capped, {"values": [100, 120]}, params={"episodes": 400})["verdict"] == "reproduced"
    assert judge(capped, {"values": [300, 310, 320]}, params={"episodes": 400})["verdict"] == "not reproduced"


def test_consistency_checks_and_paper_inconsistencies():
    chk = _c("close", rel_tol=0.1, paper_value=1.5, role="consistency_check")
    assert verdict(chk, [1.5, 1.49, 1.51]) == "consistent"
    assert verdict(chk, [3.0, 3.1]) == "not consistent"
    assert verdict(chk, [1.0, 2.0, 1.5]) == "inconclusive"
    inc = _c("at_most", threshold=10.0, role="paper_inconsistent", computation="statics give 98 mm")
    j = judge(inc, {"values": [97.9]})
    assert j["verdict"] == "paper inconsistent" and "98 mm" in j["rule"]
    assert verdict(inc, [5.0]) == "reproduced"


def test_record_rejects_unknown_and_foreign_claims(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, claims_path=claims_file)
    with pytest.raises(LedgerError, match="unknown claim id 'p3.nope'"):
        led.record("p3.nope", [1.0])
    with pytest.raises(LedgerError, match="belongs to notebook 01, not 04"):
        led.record("p1.table1.accuracy", [0.8])


def test_record_collect_and_report(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, params={"seeds": 3}, claims_path=claims_file)
    entry = led.record("p3.table2.success_1x", [1.0, 0.96, 0.98], figure="table2.png")
    assert entry["verdict"] == "reproduced" and entry["n"] == 3 and "inside" in entry["rule"]
    led.record("p3.fig5.cost_drops", [True, True, False])
    led.record("p3.fig8.no_convergence_100x", [True, True, True])
    pe = led.record_paired("p3.table2.fewer_at_2x", [0.9, 0.8, 0.85], [0.5, 0.55, 0.4])
    assert pe["values"] == pytest.approx([0.4, 0.25, 0.45]) and pe["arms"]["2x"] == [0.5, 0.55, 0.4]
    assert pe["verdict"] == "reproduced"
    te = led.record("p3.table2.decreases", [[0.9, 0.5, 0.1], [0.8, 0.6, 0.0], [0.7, 0.2, 0.1]])
    assert te["verdict"] == "reproduced" and te["mean"] == -1.0 and te["conditions"] == [1.0, 2.0, 4.0]
    led.record("p3.sec5b.noise_force_error", [1.49, 1.48, 1.5])
    on_disk = json.loads((tmp_path / "claims" / "04_passive_compliance.json").read_text())
    assert on_disk["claims"]["p3.table2.success_1x"]["values"] == [1.0, 0.96, 0.98]
    merged = collect(tmp_path, claims_file)
    mc = merged["claims"]
    assert mc["p3.fig5.cost_drops"]["verdict"] == "partly"
    assert mc["p3.fig8.no_convergence_100x"]["verdict"] == "not testable"   # control only partly
    assert mc["p3.sec5b.noise_force_error"]["verdict"] == "consistent"
    assert mc["p1.table1.accuracy"]["verdict"] == "not yet run"
    assert mc["p1.table1.accuracy"]["values"] == []
    assert all(e["verdict"] in VERDICTS and (e["n"] == 0) == (e["verdict"] == "not yet run")
               for e in mc.values())
    assert merged["runs"] == {"04_passive_compliance": {"seeds": 3}}
    counts = verdict_counts(merged, "p3")
    assert counts["reproductions"]["reproduced"] == 3 and counts["reproductions"]["partly"] == 1
    assert counts["reproductions"]["not testable"] == 1
    assert counts["consistency_checks"] == {"consistent": 1, "inconclusive": 0, "not consistent": 0,
                                            "not yet run": 0}
    claims_json, report = write_report(tmp_path, claims_file)
    text = report.read_text()
    assert "| `p3.table2.success_1x` success at 1x | Table II | 100% | 98% ± " in text
    assert "[png](figures/04_passive_compliance/table2.png)" in text
    assert "2/3 seeds" in text and "not yet run" in text
    assert "Summary: 6 claims: reproduced 3, partly 1, not testable 1, not yet run 1; 1 consistency checks " \
           "(not counted): consistent 1." in text
    assert "Summary: 1 claims: not yet run 1." in text                     # p1
    assert "| p3 | 3 | 1 | 0 | 0 | 1 | 0 | 1 | consistent 1 |" in text       # the counts table
    assert "| p1 | 0 | 0 | 0 | 0 | 0 | 0 | 1 | — |" in text
    assert "Consistency checks of p3" in text and "1x > 2x" in text and "τ = -1" in text
    first = claims_json.read_bytes()
    write_report(tmp_path, claims_file)
    assert claims_json.read_bytes() == first                 # no timestamps: byte-identical


def test_record_capped_runs_stores_restricted_means_and_success(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, params={"max_steps": 50}, claims_path=claims_file)
    # per seed, four runs of each arm; a failed run counts at the 50-step cap whatever its length
    new = [[10, 20, 30, 40], [12, 14, 16, 18], [20, 20, 20, 20]]
    old = [[30, 40, 50, 13], [35, 35, 35, 35], [40, 40, 45, 45]]
    ok_new = [[True] * 4] * 3
    ok_old = [[True, True, True, False], [True] * 4, [True] * 4]
    e = led.record_paired("p3.fig9.faster_than_baseline", new, old, success=(ok_new, ok_old))
    assert e["arms"]["new"] == [25.0, 15.0, 20.0]
    assert e["arms"]["old"] == [42.5, 35.0, 42.5]          # (30 + 40 + 50 + 50) / 4: the failure at the cap
    assert e["success"] == {"new": [1.0, 1.0, 1.0], "old": [0.75, 1.0, 1.0]}
    assert e["success_time"]["old"] == [40.0, 35.0, 42.5] and e["cap"] == 50.0
    assert e["verdict"] == "reproduced" and "restricted mean time to the 50-step cap" in e["rule"]
    row = led.rows()[[r["id"] for r in led.rows()].index("p3.fig9.faster_than_baseline")]
    assert "success new 100%, old 91.7%" in row["ours"] and "steps over successful runs new 20, old 39.2" in row["ours"]
    with pytest.raises(LedgerError, match="pass success="):
        led.record_paired("p3.fig9.faster_than_baseline", new, old)
    with pytest.raises(LedgerError, match="no capped time"):
        led.record_paired("p3.table2.fewer_at_2x", [0.9], [0.5], success=([[True]], [[True]]))
    with pytest.raises(LedgerError, match="longer than the cap"):
        led.record_paired("p3.fig9.faster_than_baseline", [[60]], [[10]], success=([[True]], [[True]]))
    no_cap = Ledger("04_passive_compliance", tmp_path, params={}, claims_path=claims_file)
    with pytest.raises(LedgerError, match="run parameter 'max_steps'"):
        no_cap.record_paired("p3.fig9.faster_than_baseline", new, old, success=(ok_new, ok_old))


def test_table4_is_a_difference_of_differences_against_the_1x_arm():
    from peginhole.experiments.passive_compliance import sampling_changes

    t2 = {1.0: np.array([0.3, 0.2]), 2.0: np.array([0.4, 0.3]), 3.0: np.array([0.2, 0.1])}
    t4 = {1.0: np.array([0.1, 0.1]), 2.0: np.array([0.2, 0.2]), 3.0: np.array([0.0, 0.0])}
    stiff, ref = sampling_changes(t2, t4)
    # every arm drops by 0.1-0.2: the stiffer arms drop no more than the 1x arm
    assert stiff == pytest.approx([-0.2, -0.1]) and ref == pytest.approx([-0.2, -0.1])
    assert paired_differences(stiff, ref) == pytest.approx([0.0, 0.0])


def test_record_checks_the_shape_of_each_kind(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, claims_path=claims_file)
    with pytest.raises(LedgerError, match="use record_paired"):
        led.record("p3.table2.fewer_at_2x", [0.1, 0.2])
    with pytest.raises(LedgerError, match="not paired: use record"):
        led.record_paired("p3.table2.success_1x", [1.0], [0.9])
    with pytest.raises(LedgerError, match="rows of 3 values"):
        led.record("p3.table2.decreases", [0.9, 0.5, 0.1])
    with pytest.raises(LedgerError, match="conditions/groups are for trend claims"):
        led.record("p3.table2.success_1x", [1.0], conditions=[1, 2])


def test_paper_value_reads_the_claims_file(claims_file):
    assert paper_value("p1.table1.accuracy", claims_file) == 0.79
    with pytest.raises(LedgerError, match="unknown claim id 'p1.nope'"):
        paper_value("p1.nope", claims_file)
    with pytest.raises(LedgerError, match="no numeric paper_value"):
        paper_value("p3.fig5.cost_drops", claims_file)


def test_notebook_table_lists_only_its_own_claims(tmp_path, claims_file):
    led = Ledger("01_search_mlp", tmp_path, claims_path=claims_file)
    table = led.table()
    assert "p1.table1.accuracy" in table and "p3." not in table
    assert "not yet run" in table


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["claims"].append(dict(d["claims"][0])), "duplicate claim id"),
    (lambda d: d["claims"][0]["compare"].update(kind="roughly"), "compare.kind 'roughly'"),
    (lambda d: d["claims"][0]["compare"].pop("tol"), "needs tol or rel_tol"),
    (lambda d: d["claims"][0].pop("source"), "lacks field 'source'"),
    (lambda d: d["claims"][0].update(id="q3.x"), "must start with p1, p2, p3 or w"),
    (lambda d: d["claims"][0].update(colour="red"), "unknown field 'colour'"),
    (lambda d: d["claims"][0]["compare"].update(threshold=3), "unknown compare field 'threshold'"),
    (lambda d: d["claims"][0]["compare"].update(tol=-0.1), "compare.tol must be a positive number"),
    (lambda d: d["claims"][2]["compare"].pop("threshold"), "needs compare.threshold"),
    (lambda d: d["claims"][4]["compare"].update(direction="up"), "direction must be greater or less"),
    (lambda d: d["claims"][4]["compare"].update(arms=["1x"]), "arms must be two names"),
    (lambda d: d["claims"][4]["compare"].update(measure="ratio"), "measure must be difference or reduction"),
    (lambda d: d["claims"][5]["compare"].update(conditions=[1]), "at least two distinct numbers"),
    (lambda d: d["claims"][5]["compare"].update(direction="greater"), "increasing or decreasing"),
    (lambda d: d["claims"][5]["compare"].pop("over"), "needs compare.over"),
    (lambda d: d["claims"][0].update(role="anecdote"), "role 'anecdote'"),
    (lambda d: d["claims"][0].update(role="paper_inconsistent"), "needs a computation"),
    (lambda d: d["claims"][0].update(testable=False), "needs a reason"),
    (lambda d: d["claims"][0].update(testable="no", reason="x"), "testable must be true or false"),
    (lambda d: d["claims"][3].update(control="p3.nope"), "names control 'p3.nope', which is not a claim"),
    (lambda d: d["claims"][3].update(control="p1.table1.accuracy"), "must be another claim of notebook 04"),
    (lambda d: d["claims"][1].update(control="p3.fig8.no_convergence_100x"), "needs a control itself"),
    (lambda d: d["claims"][2]["compare"].update(cap_param="episodes"), "unknown compare field 'cap_param'"),
])
def test_malformed_claims_file(tmp_path, mutate, message):
    doc = json.loads(json.dumps(CLAIMS))
    mutate(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(LedgerError, match=message) as err:
        load_claims(path)
    assert "\n" not in str(err.value)                                    # one-line messages


def test_missing_claims_file(tmp_path):
    with pytest.raises(LedgerError, match="does not exist"):
        load_claims(tmp_path / "nope.yaml")


def test_stored_paired_and_trend_values_follow_from_the_saved_data(tmp_path):
    """The committed results' paired / trend entries are what tools/rederive_claims.py computes
    from the notebooks' saved data files (nothing typed by hand)."""
    import importlib.util
    import shutil

    from peginhole import paths

    results = paths.results_dir(False)
    if not (results / "data" / "04_passive_compliance" / "test_success.csv").exists():
        pytest.skip("no full-run results in this checkout")
    for sub in ("claims", "data"):
        shutil.copytree(results / sub, tmp_path / sub)
    spec = importlib.util.spec_from_file_location("rederive", paths.REPO_ROOT / "tools" / "rederive_claims.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    tool.main(tmp_path)
    for nb in ("01_search_mlp", "02_fuzzy_q_insert", "04_passive_compliance"):
        name = f"claims/{nb}.json"
        # the data files keep 4-5 decimals, the notebooks record full precision
        assert _close(json.loads((tmp_path / name).read_text()), json.loads((results / name).read_text())), nb


def _close(a, b, rel=1e-4, abs_=1e-3) -> bool:
    """Equal structures whose numbers agree to ``rel`` (recursively)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], rel, abs_) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y, rel, abs_) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=rel, abs_tol=abs_)
    return a == b


def test_entries_stored_in_another_form_count_as_not_yet_run(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, claims_path=claims_file)
    led.record("p3.table2.success_1x", [1.0, 0.96, 0.98])
    # booleans per seed, as a paired and a trend claim were once stored
    led.entries["p3.table2.fewer_at_2x"] = {"values": [1.0, 1.0, 0.0], "mean": 0.67, "ci95": None,
                                           "n": 3, "verdict": "partly"}
    led.entries["p3.table2.decreases"] = {"values": [0.0, 1.0], "mean": 0.5, "ci95": None, "n": 2,
                                         "verdict": "partly"}
    led.save()
    merged = collect(tmp_path, claims_file)["claims"]
    for cid in ("p3.table2.fewer_at_2x", "p3.table2.decreases"):
        assert merged[cid]["verdict"] == "not yet run" and merged[cid]["n"] == 0 and merged[cid]["values"] == []
        assert "rerun notebook 04" in merged[cid]["rule"]
    assert merged["p3.table2.success_1x"]["verdict"] == "reproduced"


def test_the_theory_section_is_judged_and_rendered_like_a_paper(tmp_path):
    """Claims of the validation notebook (id prefix ``w``) follow the papers' verdict rules and get
    their own section of the report."""
    doc = {"papers": {"w": {"file": None, "title": "Whitney 1982", "notebooks": ["00"]}},
           "claims": [{"id": "w.twopoint.depth_residual", "notebook": "00", "source": "Whitney (1982)",
                       "claim": "stall depth minus the two-point depth", "paper_value": 0.0, "unit": "mm",
                       "compare": {"kind": "close", "tol": 0.1}},
                      {"id": "w.wedging.deep_frees", "notebook": "00", "source": "Whitney (1982)",
                       "claim": "deeper than mu D the peg frees itself", "paper_value": None, "unit": "",
                       "compare": {"kind": "holds"}}]}
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(doc))
    claims = load_claims(path)
    assert claims["w.twopoint.depth_residual"].paper == "w"
    led = Ledger("00_sim_validation", tmp_path, claims_path=path)
    assert led.record("w.twopoint.depth_residual", [0.02, -0.01, 0.03])["verdict"] == "reproduced"
    assert led.record("w.twopoint.depth_residual", [0.3, 0.35, 0.32])["verdict"] == "not reproduced"
    assert led.record("w.wedging.deep_frees", [True, False, False])["verdict"] == "partly"
    _, report = write_report(tmp_path, path)
    text = report.read_text()
    assert "## w: Whitney's quasi-static theory (validation of the 3D simulator)" in text
    assert "| `w.twopoint.depth_residual` stall depth minus the two-point depth | Whitney (1982) | 0 mm |" in text
    assert "| w | 0 | 1 | 0 | 1 | 0 | 0 | 0 | — |" in text


def test_a_claim_recorded_before_its_control_is_judged_again_when_the_control_is_recorded(tmp_path, claims_file):
    """The stored entry (results/claims/<notebook>.json) names its control's verdict, not the
    "not yet run" it saw when it was recorded first."""
    led = Ledger("04_passive_compliance", tmp_path, claims_path=claims_file)
    led.record("p3.fig8.no_convergence_100x", [1.0, 1.0, 1.0])
    assert "not yet run" in led.entries["p3.fig8.no_convergence_100x"]["rule"]
    led.record("p3.fig5.cost_drops", [0.0, 0.0, 0.0])  # the control fails
    stored = json.loads(led.path.read_text())["claims"]["p3.fig8.no_convergence_100x"]
    assert stored["verdict"] == "not testable"
    assert "not yet run" not in stored["rule"] and "not reproduced" in stored["rule"]
    led.record("p3.fig5.cost_drops", [1.0, 1.0, 1.0])  # recorded again, it holds
    stored = json.loads(led.path.read_text())["claims"]["p3.fig8.no_convergence_100x"]
    assert stored["verdict"] == "reproduced", stored


def test_a_claim_the_simulator_decides_says_so_beside_its_rule(tmp_path):
    claims = {"claims": [
        {"id": "p1.table1.recall_up", "notebook": "01", "source": "Table 1", "claim": "recall up",
         "paper_value": 0.8, "unit": "fraction", "compare": {"kind": "close", "tol": 0.1},
         "simulator": "the per-label pattern follows the arm's coupling"},
        {"id": "p1.table1.accuracy", "notebook": "01", "source": "Table 1", "claim": "accuracy",
         "paper_value": 0.79, "unit": "fraction", "compare": {"kind": "close", "tol": 0.1}}]}
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(claims))
    loaded = load_claims(path)
    assert loaded["p1.table1.recall_up"].simulator == "the per-label pattern follows the arm's coupling"
    assert loaded["p1.table1.accuracy"].simulator == ""
    j = {"verdict": "reproduced", "rule": "mean inside the band", "mean": 0.8, "ci95": [0.79, 0.81], "n": 3}
    assert row(loaded["p1.table1.recall_up"], None, j)["rule"] == (
        "mean inside the band; decided by the simulator: the per-label pattern follows the arm's coupling")
    assert row(loaded["p1.table1.accuracy"], None, j)["rule"] == "mean inside the band"
