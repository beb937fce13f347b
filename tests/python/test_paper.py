"""scripts/paper.py: Tables 2 and 3 and the figures, through the FMU.

Fails (does not skip) when the FMU has not been built: run `cargo xtask fmu` (or set HA_FMU).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "scripts"))

import paper  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def runner():
    try:
        return paper.Runner(backend="fmu")
    except FileNotFoundError as exc:
        pytest.fail(f"{exc}", pytrace=False)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("paper")


@pytest.fixture(scope="module")
def table2_rows(runner, out):
    return paper.table2(runner, out, progress=False)


def test_table2_reproducible_rows(table2_rows):
    keys = [r["key"] for r in table2_rows]
    assert keys == [c[0] for c in paper.TABLE2_CASES]
    for r in table2_rows:
        if r["key"] == "xi_small":
            continue
        ref_t, ref_v = paper.MODEL_REF[r["key"]]
        assert r["reproducible"] and r["settled"]
        assert abs(r["fmu_t63_s"] - ref_t) <= 1e-3 * ref_t, r
        assert abs(r["fmu_v_ss_m_s"] - ref_v) <= 1e-3 * ref_v, r
        assert r["status"].startswith("reproduced"), r["status"]


def test_table2_xi_row_not_reproducible(table2_rows):
    (r,) = [r for r in table2_rows if r["key"] == "xi_small"]
    assert not r["reproducible"]
    assert r["status"].startswith("not reproducible")
    # the physical reason: smaller xi -> faster, not the paper's 0.47 s
    t_def = table2_rows[0]["fmu_t63_s"]
    assert r["fmu_t63_s"] < t_def < float(r["paper_tau1_s"])


def test_table2_files(table2_rows, out):
    text = (out / "table2.md").read_text()
    assert "not reproducible" in text and text.count("\n| ") >= 7
    lines = (out / "table2.csv").read_text().strip().splitlines()
    assert len(lines) == 1 + len(paper.TABLE2_CASES)


def test_table3_from_sensitivity(runner, out):
    """Table 3 logic on the +-20 % sensitivity rows (computed in-process, serially, to keep
    this test free of a cluster; test_sweep.py covers the dask path)."""
    sys.path.insert(0, str(REPO / "scripts"))
    import sweep
    d = sweep.defaults(runner.fmu)
    rows = [{"param": "base", "factor": 1.0, **paper.step_metrics(runner, {})}]
    for p in paper.PAPER_TABLE3:
        for f in (0.8, 1.2):
            rows.append({"param": p, "factor": f, **paper.step_metrics(runner, {p: d[p] * f})})
    t3 = paper.table3(rows, out)
    assert len(t3) == 15
    assert (out / "table3.md").is_file() and (out / "table3.csv").is_file()
    for r in t3:
        assert r["fmu"] in ("Increases", "Decreases", "Has No Effect"), r
        assert all(math.isfinite(r[k]) for k in ("value_0.8x", "value_1x", "value_1.2x"))
        assert r["status"] == "agrees" if r["fmu"] == r["paper"] else \
            r["status"].startswith("disagrees: ")
    m = {(r["param"], r["quantity"]): r for r in t3}
    # physics that must hold whatever the paper says
    assert m[("M", "time constant")]["fmu"] == "Increases"
    assert m[("M", "steady-state velocity")]["fmu"] == "Has No Effect"
    assert m[("F0", "steady-state velocity")]["fmu"] == "Decreases"
    assert m[("xi", "time constant")]["fmu"] == "Increases"


def test_figures(runner, out):
    paths = paper.figures(runner, out, progress=False)
    names = sorted(p.name for p in paths)
    assert names == ["fig4_step.png", "fig6_periodic.png", "fig7_friction_velocity.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG and len(data) > 20_000, p
