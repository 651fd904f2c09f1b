import json
import math

import pytest
import yaml

from peginhole.ledger import (Claim, Ledger, LedgerError, collect, load_claims, summarize,
                              verdict, write_report)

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


def test_verdict_close():
    c = _claim("close", tol=0.1, paper_value=1.0)
    assert verdict(c, [0.95, 1.0, 0.92]) == "reproduced"
    assert verdict(c, [0.85, 0.8, 0.86]) == "partly"        # within twice the tolerance
    assert verdict(c, [0.2, 0.3, 0.25]) == "not reproduced"
    assert verdict(c, []) == "not yet run"
    rel = _claim("close", rel_tol=0.2, paper_value=50.0)
    assert verdict(rel, [41.0]) == "reproduced" and verdict(rel, [25.0]) == "not reproduced"


def test_verdict_thresholds_use_the_confidence_interval():
    c = _claim("at_least", threshold=0.5)
    assert verdict(c, [0.8, 0.82, 0.79]) == "reproduced"
    assert verdict(c, [0.9, 0.2, 0.9]) == "partly"           # mean above, CI straddles
    assert verdict(c, [0.1, 0.2]) == "not reproduced"
    d = _claim("at_most", threshold=10.0)
    assert verdict(d, [5.0, 6.0, 5.5]) == "reproduced"
    assert verdict(d, [20.0, 25.0]) == "not reproduced"


def test_verdict_holds():
    c = _claim("holds", paper_value=None)
    assert verdict(c, [1, 1, 1]) == "reproduced"
    assert verdict(c, [1, 0, 1]) == "partly"
    assert verdict(c, [0, 0]) == "not reproduced"


def test_record_rejects_unknown_and_foreign_claims(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, claims_path=claims_file)
    with pytest.raises(LedgerError, match="unknown claim id 'p3.nope'"):
        led.record("p3.nope", [1.0])
    with pytest.raises(LedgerError, match="belongs to notebook 01, not 04"):
        led.record("p1.table1.accuracy", [0.8])


def test_record_collect_and_report(tmp_path, claims_file):
    led = Ledger("04_passive_compliance", tmp_path, params={"seeds": 3}, claims_path=claims_file)
    entry = led.record("p3.table2.success_1x", [1.0, 0.96, 0.98], figure="table2.png")
    assert entry["verdict"] == "reproduced" and entry["n"] == 3
    led.record("p3.fig5.cost_drops", [True, True, False])
    on_disk = json.loads((tmp_path / "claims" / "04_passive_compliance.json").read_text())
    assert on_disk["claims"]["p3.table2.success_1x"]["values"] == [1.0, 0.96, 0.98]
    merged = collect(tmp_path, claims_file)
    assert merged["claims"]["p3.fig5.cost_drops"]["verdict"] == "partly"
    assert merged["claims"]["p1.table1.accuracy"]["verdict"] == "not yet run"
    assert merged["claims"]["p1.table1.accuracy"]["values"] == []
    assert merged["runs"] == {"04_passive_compliance": {"seeds": 3}}
    claims_json, report = write_report(tmp_path, claims_file)
    text = report.read_text()
    assert "| `p3.table2.success_1x` success at 1x | Table II | 100% | 98% ± " in text
    assert "[png](figures/04_passive_compliance/table2.png)" in text
    assert "2/3 seeds" in text and "not yet run" in text
    first = claims_json.read_bytes()
    write_report(tmp_path, claims_file)
    assert claims_json.read_bytes() == first                 # no timestamps: byte-identical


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
    (lambda d: d["claims"][0].update(id="q3.x"), "must start with p1, p2 or p3"),
])
def test_malformed_claims_file(tmp_path, mutate, message):
    doc = json.loads(json.dumps(CLAIMS))
    mutate(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(LedgerError, match=message):
        load_claims(path)


def test_missing_claims_file(tmp_path):
    with pytest.raises(LedgerError, match="does not exist"):
        load_claims(tmp_path / "nope.yaml")
