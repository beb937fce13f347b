#!/usr/bin/env python3
"""Parameter sweep of the HydraulicActuator FMU (paper Table 3), in parallel with dask.

Every simulation is one FMPy co-simulation run of the FMU (step of p_s to 6.9e4 Pa from rest,
output_interval 1e-3 s, 8 s), executed as a dask.distributed task:

* sensitivity: each of M, xi, delta, F0, G_L (the paper's eta) at 0.8x and 1.2x, plus the
  defaults -> t63, steady-state friction F_T and velocity v  (sensitivity.csv)
* grid: F0 x xi, N x N points over [0, 2 x default] each (grid.csv)
* sweep.png: heatmaps of t63 and v_ss over F0 x xi and a bar chart of the +-20 % effects

    .venv/bin/python scripts/sweep.py --out out                 # LocalCluster, 1 worker per core
    .venv/bin/python scripts/sweep.py --grid 5 --workers 2
    .venv/bin/python scripts/sweep.py --scheduler tcp://host:8786   # an existing cluster

Tasks are self-contained: each gets the FMU's path and sha256 (and, for a remote scheduler, its
bytes, scattered once) and extracts it once per worker process into a private temporary
directory (paper._prepared), so workers never race on the extraction; a changed FMU (sha256
mismatch) is an error, not a silent mix of builds.  With --scheduler, scripts/paper.py and
scripts/sweep.py are uploaded to the workers (client.upload_file).

Importable: run_sensitivity(fmu, out, client=None, ...), run_grid(fmu, out, n=9, client=None,
...), plot(out), open_client(...).
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import paper  # noqa: E402

SENS_PARAMS = ("M", "xi", "delta", "F0", "G_L")
FACTORS = (0.8, 1.2)
SENS_COLUMNS = ["param", "factor", "value", "t63", "v_ss", "F_T_ss", "F_e_ss", "F_s_ss",
                "F_p_ss", "settled"]
GRID_COLUMNS = ["F0", "xi", "F0_factor", "xi_factor", "D_lin", "t63", "v_ss", "F_T_ss",
                "settled"]


# --------------------------------------------------------------------------------------------
# the task (runs on a worker; self-contained)
# --------------------------------------------------------------------------------------------
def step_task(src, backend: str, overrides: dict, stop_time: float, input_array,
              tests_dir: str | None = None) -> dict:
    """One step-response run -> t63, v_ss, steady friction.  ``src`` is paper.fmu_source()
    (path, sha256, optional bytes)."""
    if backend == "fmu":
        res = paper.simulate_fmu(src, overrides, stop_time, input_array, paper.H,
                                 ["v", "F_T", "F_e", "F_s", "F_p", "mode"])
    else:
        if tests_dir and tests_dir not in sys.path:
            sys.path.insert(0, tests_dir)
        res = paper.simulate_reference(overrides, stop_time, input_array, paper.H,
                                       ["v", "F_T", "F_e", "F_s", "F_p", "mode"])
    m = paper.step_metrics_from(res)
    m["n_rows"] = int(len(res))
    return m


# --------------------------------------------------------------------------------------------
# cluster handling
# --------------------------------------------------------------------------------------------
@contextlib.contextmanager
def open_client(client=None, scheduler: str | None = None, n_workers: int | None = None,
                processes: bool = True):
    """Yields a dask.distributed Client: the one given, one connected to ``scheduler``, or a
    new LocalCluster (n_workers = cores, 1 thread each).  Closes only what it created."""
    from dask.distributed import Client, LocalCluster
    if client is not None:
        yield client
        return
    if scheduler:
        c = Client(scheduler)
        try:
            for f in (HERE / "paper.py", HERE / "sweep.py"):
                c.upload_file(str(f))
            yield c
        finally:
            c.close()
        return
    n = n_workers or os.cpu_count() or 1
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=processes,
                      dashboard_address=None) as cluster, Client(cluster) as c:
        yield c


def _is_remote(client) -> bool:
    try:
        from dask.distributed import LocalCluster
        return not isinstance(client.cluster, LocalCluster)
    except Exception:
        return True


STALL_TIMEOUT = 600.0     # s without any run finishing -> the study fails (one run takes < 1 s)


def run_tasks(client, backend: str, fmu, cases: list[dict], desc: str,
              stall_timeout: float | None = STALL_TIMEOUT) -> list[dict]:
    """Submit one step_task per case (dict with overrides, stop_time), progress bar as runs
    finish, results in case order.  If no run finishes for ``stall_timeout`` seconds the study
    raises TimeoutError naming how many runs are missing, instead of waiting forever."""
    from dask.distributed import wait
    from tqdm import tqdm
    if backend == "fmu":
        ship = _is_remote(client)
        src = paper.fmu_source(paper.require_fmu(fmu), ship=ship)
        if ship:
            src = client.scatter(src, broadcast=True, hash=False)
    else:
        src = None
    tests_dir = str(paper.REPO / "tests")
    inputs = {}
    futures = []
    for i, case in enumerate(cases):
        T = case.get("stop_time", paper.STEP_STOP_TIME)
        if T not in inputs:
            # hash=False: a content-hashed key is shared with the previous study's scatter of the
            # same array, and the scheduler may still be releasing it; the new tasks then fail
            # with "lost dependencies" (dask/distributed#3703, #4612).  A fresh key per study
            # avoids that race.
            inputs[T] = client.scatter(paper.step_scenario(T).input_array(), broadcast=True,
                                       hash=False)
        futures.append(client.submit(step_task, src, backend, case["overrides"], T, inputs[T],
                                     tests_dir, key=f"{desc}-{i}-{os.getpid()}-{time.time_ns()}",
                                     pure=False))
    index = {f.key: i for i, f in enumerate(futures)}
    results: list = [None] * len(futures)
    pending = set(futures)
    with tqdm(total=len(futures), desc=desc, unit="run", file=sys.stdout) as bar:
        while pending:
            try:
                done, pending = wait(pending, timeout=stall_timeout,
                                     return_when="FIRST_COMPLETED")
            except TimeoutError:
                client.cancel(list(pending))
                raise TimeoutError(f"{desc}: no run finished in {stall_timeout} s; "
                                   f"{len(pending)} of {len(futures)} runs cancelled") from None
            for fut in done:
                results[index[fut.key]] = fut.result()
                bar.update(1)
    return results


def defaults(fmu=None, backend: str = "fmu") -> dict:
    """Default parameter values: the FMU's start values (or the reference model's)."""
    if backend == "fmu":
        from fmpy import read_model_description
        md = read_model_description(str(paper.require_fmu(fmu)))
        return {v.name: float(v.start) for v in md.modelVariables
                if v.causality == "parameter" and v.type == "Real" and v.start is not None}
    from reference import model
    import dataclasses
    return {f.name: float(getattr(model.Params(), f.name))
            for f in dataclasses.fields(model.Params) if f.type in ("float", float)}


def linear_D(p: dict) -> float:
    """docs/MODEL.md section 4: D = c + c_h + delta - xi*F0."""
    R = p["R1"] + p["R2"]
    mu = p["A_p"] * (1.0 - p["gamma"])
    c_h = mu * R * p["A_p"] / (1.0 + R * p["G_L"])
    return p.get("c", 0.0) + c_h + p["delta"] - p["xi"] * p["F0"]


# --------------------------------------------------------------------------------------------
# the studies
# --------------------------------------------------------------------------------------------
def run_sensitivity(fmu=None, out=None, client=None, params=SENS_PARAMS, factors=FACTORS,
                    scheduler=None, n_workers=None, backend="fmu", processes=True) -> list[dict]:
    """Each parameter at factors x its default (and the defaults once, param 'base').
    Writes sensitivity.csv into ``out`` (if given); returns the rows."""
    d = defaults(fmu, backend)
    cases = [{"param": "base", "factor": 1.0, "value": math.nan, "overrides": {}}]
    for p in params:
        for f in factors:
            cases.append({"param": p, "factor": float(f), "value": d[p] * f,
                          "overrides": {p: d[p] * f}})
    with open_client(client, scheduler, n_workers, processes) as c:
        res = run_tasks(c, backend, fmu, cases, "sensitivity")
    rows = []
    for case, m in zip(cases, res):
        rows.append({"param": case["param"], "factor": case["factor"], "value": case["value"],
                     **{k: m[k] for k in SENS_COLUMNS[3:]}})
    if out is not None:
        _write(Path(out) / "sensitivity.csv", rows, SENS_COLUMNS)
    return rows


def run_grid(fmu=None, out=None, n=9, client=None, f0_max=2.0, xi_max=2.0, scheduler=None,
             n_workers=None, backend="fmu", processes=True) -> list[dict]:
    """t63 and v_ss over an n x n grid F0 in [0, f0_max*F0], xi in [0, xi_max*xi].
    Writes grid.csv into ``out`` (if given); returns the rows (F0 outer, xi inner)."""
    d = defaults(fmu, backend)
    cases = []
    for a in np.linspace(0.0, f0_max, n):
        for b in np.linspace(0.0, xi_max, n):
            ov = {"F0": d["F0"] * a, "xi": d["xi"] * b}
            cases.append({"F0_factor": float(a), "xi_factor": float(b), "overrides": ov,
                          "D_lin": linear_D({**d, **ov})})
    with open_client(client, scheduler, n_workers, processes) as c:
        res = run_tasks(c, backend, fmu, cases, "grid")
    rows = []
    for case, m in zip(cases, res):
        rows.append({"F0": case["overrides"]["F0"], "xi": case["overrides"]["xi"],
                     "F0_factor": case["F0_factor"], "xi_factor": case["xi_factor"],
                     "D_lin": case["D_lin"], "t63": m["t63"], "v_ss": m["v_ss"],
                     "F_T_ss": m["F_T_ss"], "settled": m["settled"]})
    if out is not None:
        _write(Path(out) / "grid.csv", rows, GRID_COLUMNS)
    return rows


def _write(path: Path, rows: list[dict], cols: list[str]):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(float(r[k])) if isinstance(r[k], (float, np.floating))
                            else r[k]) for k in cols})


def read_csv(path) -> list[dict]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if v in ("True", "False"):
                r[k] = v == "True"
            else:
                try:
                    r[k] = float(v)
                except (TypeError, ValueError):
                    pass
    return rows


# --------------------------------------------------------------------------------------------
# figure
# --------------------------------------------------------------------------------------------
def plot(out, sens=None, grid=None) -> Path:
    """sweep.png: heatmaps of t63 and v_ss over F0 x xi, bar chart of the +-20 % effects."""
    import matplotlib.pyplot as plt
    out = Path(out)
    sens = sens if sens is not None else read_csv(out / "sensitivity.csv")
    grid = grid if grid is not None else read_csv(out / "grid.csv")
    F0s = np.unique([float(r["F0"]) for r in grid])
    xis = np.unique([float(r["xi"]) for r in grid])
    T = np.full((len(xis), len(F0s)), np.nan)
    V = np.full_like(T, np.nan)
    Dl = np.full_like(T, np.nan)
    d0 = None
    for r in grid:       # the default point, if it is on the grid
        if float(r["F0_factor"]) == 1.0 and float(r["xi_factor"]) == 1.0:
            d0 = {"F0": float(r["F0"]), "xi": float(r["xi"])}
    if d0 is None:
        bs = [r for r in sens if r["param"] in ("F0", "xi")]
        if bs:
            fmap = {r["param"]: float(r["value"]) / float(r["factor"]) for r in bs}
            if len(fmap) == 2:
                d0 = fmap
    for r in grid:
        i = int(np.searchsorted(xis, float(r["xi"])))
        j = int(np.searchsorted(F0s, float(r["F0"])))
        T[i, j], V[i, j], Dl[i, j] = float(r["t63"]), float(r["v_ss"]), float(r["D_lin"])
    fig = plt.figure(figsize=(15, 5.2), constrained_layout=True)
    gs = fig.add_gridspec(1, 3, width_ratios=[1, 1, 1.15])
    for k, (Z, name, unit, cmap) in enumerate(((T, "t63 (time constant)", "s", "viridis"),
                                               (V, "steady-state velocity v_ss", "m/s",
                                                "plasma"))):
        ax = fig.add_subplot(gs[0, k])
        pm = ax.pcolormesh(F0s, xis, Z, shading="nearest", cmap=cmap)
        cb = fig.colorbar(pm, ax=ax)
        cb.set_label(f"{name} [{unit}]")
        if len(F0s) > 1 and len(xis) > 1 and np.nanmin(Dl) < 0 < np.nanmax(Dl):
            ax.contour(F0s, xis, Dl, levels=[0.0], colors="w", linewidths=1.2,
                            linestyles="--")
        if len(F0s) * len(xis) <= 100:
            for i in range(len(xis)):
                for j in range(len(F0s)):
                    ax.text(F0s[j], xis[i], f"{Z[i, j]:.3f}", ha="center", va="center",
                            fontsize=6, color="w" if Z[i, j] < np.nanmean(Z) else "k")
        if d0 is not None:
            ax.plot([d0["F0"]], [d0["xi"]], "s", ms=22, mfc="none", mec="r", mew=1.5)
        ax.set_xlabel("static friction F0 [N]")
        ax.set_ylabel("lag xi [s/m]")
        ax.set_title(f"{name} over F0 x xi\nred square: defaults; dashes: linear D = 0",
                     fontsize=9)
    ax = fig.add_subplot(gs[0, 2])
    by = {(r["param"], float(r["factor"])): r for r in sens}
    base = by[("base", 1.0)]
    params = [p for p in SENS_PARAMS if (p, 0.8) in by and (p, 1.2) in by]
    quants = [("t63", "t63"), ("F_T_ss", "F_T,ss"), ("v_ss", "v_ss")]
    w = 0.8 / len(quants)
    x = np.arange(len(params))
    for q, (key, lab) in enumerate(quants):
        vals = [(float(by[(p, 1.2)][key]) - float(by[(p, 0.8)][key])) / abs(float(base[key]))
                * 100 for p in params]
        bars = ax.bar(x + (q - 1) * w, vals, w, label=lab)
        for b_, v_ in zip(bars, vals):
            ax.text(b_.get_x() + b_.get_width() / 2, v_,
                    f"{v_:+.1f}" if abs(v_) >= 0.05 else "0", ha="center",
                    va="bottom" if v_ >= 0 else "top", fontsize=6)
    ax.axhline(0, color="k", lw=0.6)
    names = {"M": "M", "xi": "xi", "delta": "delta", "F0": "F0", "G_L": "G_L (eta)"}
    ax.set_xticks(x, [names[p] for p in params])
    ax.set_ylabel("change from 0.8x to 1.2x [% of the default value]")
    ax.set_title("+-20 % sensitivity (Table 3)", fontsize=10)
    ax.legend(fontsize=8)
    fig.suptitle("Parameter sweep through the FMU (step p_s = 6.9e4 Pa; FMPy + dask)",
                 fontsize=11)
    path = out / "sweep.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--fmu", default=None)
    ap.add_argument("--grid", type=int, default=9, help="grid points per axis (default 9)")
    ap.add_argument("--f0-max", type=float, default=2.0, help="F0 range [0, f*default]")
    ap.add_argument("--xi-max", type=float, default=2.0, help="xi range [0, f*default]")
    ap.add_argument("--scheduler", default=None, help="tcp://host:port of an existing cluster")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (cores)")
    ap.add_argument("--backend", choices=("fmu", "reference"), default="fmu")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        if args.backend == "fmu":
            paper.require_fmu(args.fmu)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    with open_client(None, args.scheduler, args.workers) as client:
        print(f"dask: {client}")
        sens = run_sensitivity(args.fmu, out, client=client, backend=args.backend)
        grid = run_grid(args.fmu, out, n=args.grid, client=client, f0_max=args.f0_max,
                        xi_max=args.xi_max, backend=args.backend)
    png = plot(out, sens, grid)
    print(f"done in {time.perf_counter() - t0:.1f} s; files written:")
    for p in (out / "sensitivity.csv", out / "grid.csv", png):
        print(f"  {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
