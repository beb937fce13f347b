"""scripts/sweep.py: the dask-parallel parameter sweep, through the FMU (small grid).

Fails (does not skip) when the FMU has not been built: run `cargo xtask fmu` (or set HA_FMU).
Uses one LocalCluster of 2 worker processes (1 thread each) for the whole module.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "scripts"))

import paper  # noqa: E402
import sweep  # noqa: E402

T63_DEFAULTS = 0.219755          # docs/MODEL.md section 6


@pytest.fixture(scope="module")
def fmu():
    try:
        return paper.require_fmu()
    except FileNotFoundError as exc:
        pytest.fail(f"{exc}", pytrace=False)


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def results(fmu, client, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    sens = sweep.run_sensitivity(fmu, out, client=client, params=("F0", "M"))
    grid = sweep.run_grid(fmu, out, n=2, client=client)
    png = sweep.plot(out, sens, grid)
    return out, sens, grid, png


def _finite(rows, cols):
    bad = [(i, c, r[c]) for i, r in enumerate(rows) for c in cols
           if not math.isfinite(float(r[c]))]
    assert not bad, f"non-finite values: {bad}"


def test_files_written(results):
    out, _, _, png = results
    for name in ("sensitivity.csv", "grid.csv", "sweep.png"):
        p = out / name
        assert p.is_file() and p.stat().st_size > 0, f"{p} missing or empty"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sensitivity_csv(results):
    out, _, _, _ = results
    rows = sweep.read_csv(out / "sensitivity.csv")
    assert list(rows[0].keys()) == sweep.SENS_COLUMNS
    keys = [(r["param"], r["factor"]) for r in rows]
    assert keys == [("base", 1.0), ("F0", 0.8), ("F0", 1.2), ("M", 0.8), ("M", 1.2)]
    _finite(rows, ["t63", "v_ss", "F_T_ss"])
    assert all(r["settled"] is True for r in rows)
    by = dict(zip(keys, rows))
    base = by[("base", 1.0)]
    assert abs(base["t63"] - T63_DEFAULTS) <= 1e-3 * T63_DEFAULTS, base["t63"]
    assert abs(base["v_ss"] - 0.1801736) <= 1e-3 * 0.1801736, base["v_ss"]
    # less static friction -> faster and less friction, more velocity
    assert by[("F0", 0.8)]["v_ss"] > base["v_ss"] > by[("F0", 1.2)]["v_ss"]
    assert by[("F0", 0.8)]["t63"] < base["t63"] < by[("F0", 1.2)]["t63"]
    # K_o = 0: time scales with M, the steady state does not depend on it
    for f in (0.8, 1.2):
        m = by[("M", f)]
        assert m["t63"] == pytest.approx(f * base["t63"], rel=1e-6)
        assert m["v_ss"] == pytest.approx(base["v_ss"], rel=1e-9)


def test_grid_csv(results):
    out, _, _, _ = results
    rows = sweep.read_csv(out / "grid.csv")
    assert list(rows[0].keys()) == sweep.GRID_COLUMNS
    assert len(rows) == 4
    _finite(rows, ["F0", "xi", "t63", "v_ss", "F_T_ss"])
    assert all(r["settled"] is True for r in rows)
    assert all(0.05 < r["t63"] < 2.0 and 0.0 < r["v_ss"] < 1.0 for r in rows)
    cell = {(r["F0_factor"], r["xi_factor"]): r for r in rows}
    assert set(cell) == {(0.0, 0.0), (0.0, 2.0), (2.0, 0.0), (2.0, 2.0)}
    for xf in (0.0, 2.0):     # v_ss increases when F0 decreases
        assert cell[(0.0, xf)]["v_ss"] > cell[(2.0, xf)]["v_ss"]
    # F0 = 0: xi has no effect, exact first order t63 = M/(c_h + delta) = 0.1709000 s
    assert cell[(0.0, 0.0)]["t63"] == pytest.approx(cell[(0.0, 2.0)]["t63"], rel=1e-9)
    assert cell[(0.0, 0.0)]["t63"] == pytest.approx(0.1709000, rel=1e-3)


def test_repeated_studies_on_one_client(fmu, client):
    """Studies run back to back on one client scatter the same input array again while the
    scheduler may still be releasing the previous copy.  With content-hashed scatter keys this
    failed about once in 40-200 runs ("lost dependencies", the CI failure of 2026-12-13);
    sweep.run_tasks scatters with fresh keys.  60 short studies here."""
    failures = []
    for i in range(60):
        try:
            res = sweep.run_tasks(client, "fmu", fmu,
                                  [{"overrides": {}, "stop_time": 0.3}] * 2, f"repeat{i}")
        except Exception as exc:             # noqa: BLE001 - report every failed study
            failures.append((i, f"{type(exc).__name__}: {exc}"))
            continue
        assert res[0] == res[1], (i, res)
    assert not failures, failures


def test_stalled_study_raises(fmu, client):
    """A study where no run finishes within stall_timeout fails with a TimeoutError that says
    so (instead of hanging the demo or CI); the client stays usable afterwards."""
    with pytest.raises(TimeoutError, match=r"no run finished in 0.0001 s; 2 of 2 runs"):
        sweep.run_tasks(client, "fmu", fmu, [{"overrides": {}, "stop_time": 8.0}] * 2,
                        "stall", stall_timeout=1e-4)
    res = sweep.run_tasks(client, "fmu", fmu, [{"overrides": {}, "stop_time": 0.3}], "after")
    assert len(res) == 1 and res[0]["n_rows"] > 0
