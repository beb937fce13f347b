#!/usr/bin/env python3
"""Regenerate the paper's results (Tables 2 and 3, Figures 4, 6 and 7) through the FMU.

Every number and curve comes from the HydraulicActuator FMU run by FMPy as an FMI 2.0
co-simulation master (output_interval 1e-3 s, inputs as one row per communication point, the
convention of tests/reference/scenarios.py).  Table 3 needs the +-20 % sensitivity study of
scripts/sweep.py, which runs in parallel with dask.distributed.

    .venv/bin/python scripts/paper.py --out out                       # everything
    .venv/bin/python scripts/paper.py --out out --only table2 fig4     # a subset
    .venv/bin/python scripts/paper.py --scheduler tcp://host:8786      # Table 3 on a cluster

Options: --fmu PATH (default target/fmu/HydraulicActuator.fmu, or $HA_FMU), --backend reference
runs the independent Python reference model (tests/reference/model.py) instead of the FMU behind
the same function signature -- a development stand-in and cross-check, not the deliverable.

Definitions
-----------
* t63: first time at which v reaches 63.212 % (1 - 1/e) of its steady value v_ss, located by a
  cubic through the 4 samples around the crossing; Table 2 additionally refines it with a second
  FMU run at output_interval 1e-4 s up to just past the crossing (``refine=True``).
* v_ss, F_T,ss: the last sample of a long run (STEP_STOP_TIME = 8 s, > 18 time constants for
  every case used here); the run is checked to have settled (``settled`` column).
"""
from __future__ import annotations

import argparse
import atexit
import csv
import hashlib
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parents[1]
if str(REPO / "tests") not in sys.path:
    sys.path.insert(0, str(REPO / "tests"))

try:        # input-array convention of tests/reference (not needed by remote sweep workers)
    from reference import scenarios  # noqa: E402
except ImportError:     # pragma: no cover
    scenarios = None

DEFAULT_FMU = REPO / "target" / "fmu" / "HydraulicActuator.fmu"

P_STEP = 6.9e4                      # 10 psi (scenarios.P_STEP)
H = 1e-3                            # communication step [s] (scenarios.STEP)
H_FINE = 1e-4                       # refinement of t63
LEVEL = 1.0 - math.exp(-1.0)        # 0.632120558...
STEP_STOP_TIME = 8.0                # long enough for v_ss (checked: ``settled``)
SETTLE_RTOL = 1e-6                  # |v(T) - v(T - 0.5 s)| <= SETTLE_RTOL*|v(T)|

OUTPUTS = ["p_s", "p_o", "F_ext", "x", "v", "a", "p1", "p2", "q1", "q2", "q_L",
           "F_T", "F_e", "F_s", "F_p", "mode"]

# docs/MODEL.md section 6 (reference results the FMU must reproduce)
MODEL_REF = {
    "defaults": (0.219755, 0.1801736),
    "M77": (0.439509, 0.1801736),
    "delta0": (0.299645, 0.2532553),
    "F0_0": (0.170900, 0.2247236),
    "GL0": (0.191835, 0.1934445),
    "xi_small": (0.171509, 0.1346476),
}

# the paper's Table 2, in its column order: key, label, overrides, paper tau1 [s], figure
TABLE2_CASES = [
    ("defaults", "M = 38.5 kg (0.22 lbf s2/in), xi = 3.937 s/m (0.1 s/in)", {}, "0.22", "Fig. 4"),
    ("M77", "M = 77 kg (0.44 lbf s2/in)", {"M": 77.0}, "0.45", "Fig. 5a"),
    ("xi_small", "xi = 0.03937 s/m (0.001 s/in)", {"xi": 0.03937}, "0.47", "Fig. 5b"),
    ("delta0", "delta = 0", {"delta": 0.0}, "0.30", "Fig. 5c"),
    ("F0_0", "F0 = 0", {"F0": 0.0}, "0.171", "Fig. 5d"),
    ("GL0", "eta = 0 (no leakage, G_L = 0)", {"G_L": 0.0}, "0.188", "Fig. 5e"),
]

XI_NOT_REPRODUCIBLE = (
    "not reproducible: lowering xi removes the -xi*F0 negative damping (D = c_h + delta - "
    "xi*F0), so the response must get faster, not slower -- the FMU gives {t63:.4f} s < "
    "{t0:.4f} s of the defaults, as does docs/MODEL.md (0.171509 s); the paper's own Table 3 also "
    "says increasing xi increases the time constant (docs/MODEL.md section 6)")

# British units for secondary axes
PSI = 6894.757293168
INCH = 0.0254
LBF = 4.4482216152605


# ============================================================================================
# running the FMU (self-contained: numpy + fmpy only, usable inside dask workers)
# ============================================================================================
_CACHE: dict = {}
_CACHE_LOCK = threading.Lock()


def fmu_source(fmu, ship: bool = False) -> dict:
    """Everything a task needs to find the FMU: its path, its sha256 and, when ``ship`` (remote
    workers without the file), its bytes."""
    path = Path(fmu).resolve()
    data = path.read_bytes()
    return {"path": str(path), "sha256": hashlib.sha256(data).hexdigest(),
            "data": data if ship else None}


def _prepared(src: dict):
    """(unzip dir, model description) of the FMU, extracted once per process into a private
    temporary directory (so neither worker processes nor threads race on the extraction)."""
    from fmpy import extract, read_model_description
    key = src["sha256"]
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
        if hit is not None:
            return hit
        data = src.get("data")
        if data is None:
            data = Path(src["path"]).read_bytes()
        if hashlib.sha256(data).hexdigest() != key:
            raise RuntimeError(f"{src['path']} changed while being used (sha256 mismatch): "
                               "rerun once the FMU build has finished")
        tmp = tempfile.mkdtemp(prefix=f"ha_fmu_{os.getpid()}_")
        atexit.register(shutil.rmtree, tmp, True)
        fmu_file = os.path.join(tmp, "HydraulicActuator.fmu")
        with open(fmu_file, "wb") as f:
            f.write(data)
        unzipdir = extract(fmu_file, unzipdir=os.path.join(tmp, "x"))
        md = read_model_description(fmu_file)
        _CACHE[key] = (unzipdir, md)
        return _CACHE[key]


def typed_start_values(overrides: dict) -> dict:
    """Overrides typed as the FMU's variables (Enumeration/Integer, Boolean, Real)."""
    out = {}
    for k, v in overrides.items():
        if k == "friction_model":
            out[k] = int(v)
        elif k in ("compressible", "end_stops", "use_geometry"):
            out[k] = bool(v)
        else:
            out[k] = float(v)
    return out


def simulate_fmu(src: dict, overrides: dict, stop_time: float, input_array: np.ndarray,
                 output_interval: float = H, output=None) -> np.ndarray:
    """One co-simulation run of the FMU (fmpy.simulate_fmu, CoSimulation)."""
    import fmpy
    unzipdir, md = _prepared(src)
    return fmpy.simulate_fmu(
        unzipdir, model_description=md, validate=False, fmi_type="CoSimulation",
        start_time=0.0, stop_time=stop_time, output_interval=output_interval,
        start_values=typed_start_values(overrides), input=input_array,
        output=list(output or OUTPUTS))


def simulate_reference(overrides: dict, stop_time: float, input_array: np.ndarray,
                       output_interval: float = H, output=None) -> np.ndarray:
    """Stand-in with the same signature: tests/reference/model.py's simulate_cs, driven by the
    same input array (u(t_k) at the communication points)."""
    from reference import model
    t_in = input_array["time"]
    names = ("p_s", "p_o", "F_ext")

    def u(t):
        i = int(np.argmin(np.abs(t_in - t)))
        return tuple(float(input_array[n][i]) for n in names)
    d = model.simulate_cs(model.Params().with_overrides(**typed_start_values(overrides)), u,
                          output_interval, stop_time)
    cols = ["time"] + list(output or OUTPUTS)
    arr = np.zeros(len(d["time"]), dtype=[(c, np.int32 if c == "mode" else np.float64)
                                          for c in cols])
    for c in cols:
        arr[c] = d[c]
    return arr


class Runner:
    """Data source behind one signature: ``run(overrides, scenario) -> structured array``.
    ``backend`` is "fmu" (the deliverable) or "reference" (stand-in / cross-check)."""

    def __init__(self, fmu=None, backend: str = "fmu"):
        self.backend = backend
        if backend == "fmu":
            self.fmu = require_fmu(fmu)
            self.src = fmu_source(self.fmu)
        elif backend == "reference":
            self.fmu, self.src = None, None
        else:
            raise ValueError(f"backend must be 'fmu' or 'reference', not {backend!r}")

    def run(self, overrides: dict, scn: "scenarios.Scenario", output=None) -> np.ndarray:
        arr = scn.input_array()
        if self.backend == "fmu":
            return simulate_fmu(self.src, overrides, scn.stop_time, arr, scn.step, output)
        return simulate_reference(overrides, scn.stop_time, arr, scn.step, output)


def fmu_path(fmu=None) -> Path:
    if fmu:
        return Path(fmu)
    env = os.environ.get("HA_FMU")
    if env:
        p = Path(env)
        return p if p.is_absolute() else REPO / p
    return DEFAULT_FMU


def require_fmu(fmu=None) -> Path:
    path = fmu_path(fmu)
    if not path.is_file():
        raise FileNotFoundError(f"FMU not found at {path}: build it with `cargo xtask fmu` "
                                "(or pass --fmu / set HA_FMU)")
    return path.resolve()


# ============================================================================================
# step-response metrics
# ============================================================================================
def step_scenario(stop_time: float = STEP_STOP_TIME, step: float = H) -> "scenarios.Scenario":
    return scenarios.Scenario("step", {}, stop_time, p_s=scenarios.Step(P_STEP), step=step)


def crossing_time(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time y crosses ``level`` upward (y scaled so that it rises), by the cubic through
    the 4 samples around the first sample at/above the level (linear if < 4 available)."""
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return math.nan
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    lo, hi = max(i - 2, 0), min(i + 2, len(t))
    if hi - lo < 4:
        return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))
    tt, yy = t[lo:hi], y[lo:hi]
    t0 = tt[0]
    c = np.polyfit(tt - t0, yy - level, 3)
    roots = np.roots(c)
    a, b = t[i - 1] - t0, t[i] - t0
    cand = [r.real for r in roots if abs(r.imag) < 1e-12 * max(1.0, abs(r.real))
            and a - 1e-12 <= r.real <= b + 1e-12]
    if not cand:       # fall back to linear
        return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))
    return float(t0 + min(cand, key=lambda r: abs(r - 0.5 * (a + b))))


def step_metrics_from(res: np.ndarray) -> dict:
    """t63, v_ss, F_T,ss (+ the other steady outputs) of a step-response trace."""
    t, v = res["time"], res["v"]
    v_ss = float(v[-1])
    j = int(np.searchsorted(t, t[-1] - 0.5))
    settled = bool(abs(v[-1] - v[j]) <= SETTLE_RTOL * max(abs(v_ss), 1e-12))
    s = 1.0 if v_ss >= 0 else -1.0
    t63 = crossing_time(t, s * v, LEVEL * s * v_ss) if v_ss != 0 else math.nan
    out = {"t63": t63, "v_ss": v_ss, "settled": settled}
    for c in ("F_T", "F_e", "F_s", "F_p", "p1", "p2", "q1", "q_L"):
        if c in res.dtype.names:
            out[c + "_ss"] = float(res[c][-1])
    return out


def step_metrics(runner_or_run, overrides: dict, refine: bool = False,
                 stop_time: float = STEP_STOP_TIME) -> dict:
    """Step of p_s to 6.9e4 Pa from rest: t63, v_ss, steady friction.  ``runner_or_run`` is a
    :class:`Runner` or a callable ``run(overrides, scenario, output)``.  With ``refine`` t63 is
    recomputed from a second run at output_interval 1e-4 s ending 5 ms past the crossing."""
    run = runner_or_run.run if isinstance(runner_or_run, Runner) else runner_or_run
    res = run(overrides, step_scenario(stop_time), ["v", "F_T", "F_e", "F_s", "F_p", "p1",
                                                     "p2", "q1", "q_L", "mode"])
    m = step_metrics_from(res)
    m["t63_coarse"] = m["t63"]
    if refine and math.isfinite(m["t63"]):
        t_end = round((m["t63"] + 5e-3) / H_FINE) * H_FINE
        fine = run(overrides, step_scenario(t_end, H_FINE), ["v"])
        s = 1.0 if m["v_ss"] >= 0 else -1.0
        m["t63"] = crossing_time(fine["time"], s * fine["v"], LEVEL * s * m["v_ss"])
    return m


# ============================================================================================
# Table 2
# ============================================================================================
def _progress(items, desc):
    try:
        from tqdm import tqdm
        return tqdm(items, desc=desc, unit="run", file=sys.stdout)
    except ImportError:       # pragma: no cover
        return items


def table2(runner: Runner, out: Path | None = None, progress: bool = True) -> list[dict]:
    """Rows of Table 2 (FMU vs docs/MODEL.md section 6 vs the paper); writes table2.csv/.md."""
    rows = []
    items = _progress(TABLE2_CASES, "Table 2") if progress else TABLE2_CASES
    results = {}
    for key, label, ov, paper, fig in items:
        results[key] = step_metrics(runner, ov, refine=True)
    t_def = results["defaults"]["t63"]
    for key, label, ov, paper_txt, fig in TABLE2_CASES:
        m = results[key]
        paper = float(paper_txt)
        ref_t, ref_v = MODEL_REF[key]
        dev_t = (m["t63"] - ref_t) / ref_t
        dev_v = (m["v_ss"] - ref_v) / ref_v
        dev_p = (m["t63"] - paper) / paper
        # the paper prints 2-3 significant digits: half a unit of its last digit
        decimals = len(paper_txt.split(".")[1])
        half_unit = 0.5 * 10.0 ** (-decimals)
        within_rounding = abs(m["t63"] - paper) <= half_unit + 1e-12
        reproducible = key != "xi_small"
        if not reproducible:
            status = XI_NOT_REPRODUCIBLE.format(t63=m["t63"], t0=t_def)
        else:
            ok = abs(dev_t) <= 1e-3 and abs(dev_v) <= 1e-3 and m["settled"]
            status = ("reproduced" if ok else "NOT reproduced") + \
                f" (docs/MODEL.md: t63 {dev_t*100:+.4f} %, v_ss {dev_v*100:+.4f} %)"
            if within_rounding:
                status += f"; matches the paper's {paper_txt} s to its rounding"
            else:
                status += (f"; the paper's {paper_txt} s is {dev_p*100:+.1f} % off, outside its "
                           f"rounding (+-{half_unit:g} s)")
                if key == "M77":
                    status += (": t63 scales exactly with M (K_o = 0), 2 x 0.2198 = 0.4395 s; "
                               "the paper's 0.45 vs 0.22 needs a default in [0.2225, 0.225)")
                if key == "GL0":
                    status += ": with docs/MODEL.md's consistent default set (0.2198 s) removing "\
                              "leakage gives 0.1918 s"
        rows.append({
            "case": label, "key": key, "figure": fig, "overrides": _fmt_ov(ov),
            "paper_tau1_s": paper_txt, "fmu_t63_s": m["t63"], "fmu_t63_1ms_cubic_s": m["t63_coarse"],
            "fmu_v_ss_m_s": m["v_ss"], "fmu_F_T_ss_N": m["F_T_ss"],
            "model_t63_s": ref_t, "model_v_ss_m_s": ref_v,
            "dev_t63_vs_model_pct": dev_t * 100, "dev_v_ss_vs_model_pct": dev_v * 100,
            "dev_t63_vs_paper_pct": dev_p * 100, "reproducible": reproducible,
            "settled": m["settled"], "status": status,
        })
    if out is not None:
        write_csv(out / "table2.csv", rows)
        md = ["# Table 2: effect of friction parameters on the time constant (through the FMU)",
              "",
              "Step of p_s to 6.9e4 Pa (10 psi) from rest, incompressible, ideal_viscous "
              "(docs/MODEL.md section 6). t63 = time at which v reaches 63.212 % of v_ss (cubic "
              "interpolation of a 1e-4 s FMU run around the crossing); v_ss = v at t = 8 s.",
              "",
              "| case | paper tau1 [s] | FMU t63 [s] | FMU v_ss [m/s] | docs/MODEL.md t63 [s] | "
              "docs/MODEL.md v_ss [m/s] | status |",
              "|---|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['case']} ({r['figure']}) | {r['paper_tau1_s']} | "
                      f"{r['fmu_t63_s']:.7f} | {r['fmu_v_ss_m_s']:.7f} | {r['model_t63_s']:.6f} | "
                      f"{r['model_v_ss_m_s']:.7f} | {r['status']} |")
        (out / "table2.md").write_text("\n".join(md) + "\n")
    return rows


def _fmt_ov(ov: dict) -> str:
    return " ".join(f"{k}={v:g}" for k, v in ov.items()) or "defaults"


def write_csv(path: Path, rows: list[dict]):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


# ============================================================================================
# Table 3
# ============================================================================================
# The paper's Table 3: effect of an increase of the parameter on
# (time constant, steady-state friction, steady-state velocity)
PAPER_TABLE3 = {
    "M": ("Increases", "Has No Effect", "Has No Effect"),
    "xi": ("Increases", "Decreases", "Increases"),
    "delta": ("Decreases", "Decreases", "Decreases"),
    "F0": ("Increases", "Increases", "Decreases"),
    "G_L": ("Increases", "Increases", "Has No Effect"),
}
T3_SYMBOL = {"M": "M", "xi": "xi", "delta": "delta", "F0": "F0", "G_L": "eta (leakage G_L)"}
T3_QUANT = [("t63", "time constant"), ("F_T_ss", "steady-state friction"),
            ("v_ss", "steady-state velocity")]
NO_EFFECT_RTOL = 1e-4       # |y(1.2x) - y(0.8x)| / |y(x)| below this: "Has No Effect"

# one-line physical reasons, used only where the FMU's sign disagrees with the paper
# keyed by (parameter, quantity, FMU's verdict)
T3_REASONS = {
    ("delta", "F_T_ss", "Increases"):
        "at steady state F_T balances the pressure force A_p*dp; more delta lowers v_ss, so the "
        "line drop (R1+R2)*A_p*v falls and dp, hence F_T, rises",
    ("G_L", "v_ss", "Decreases"):
        "leakage bypasses the piston: dp = (dps - (R1+R2)*A_p*v)/(1 + (R1+R2)*G_L), so more "
        "leakage means less dp and less v (docs/MODEL.md: G_L = 0 gives 0.1934 vs 0.1802 m/s)",
    ("G_L", "F_T_ss", "Decreases"):
        "at steady state F_T = A_p*dp (no load); leakage lowers dp = (dps - (R1+R2)*A_p*v)/"
        "(1 + (R1+R2)*G_L) (the denominator outweighs the smaller v), so F_T falls",
}


def verdict(lo: float, mid: float, hi: float) -> str:
    d = hi - lo
    if not all(map(math.isfinite, (lo, mid, hi))):
        return "n/a"
    if abs(d) <= NO_EFFECT_RTOL * max(abs(mid), 1e-300):
        return "Has No Effect"
    mono = (mid - lo) * (hi - mid) >= 0
    v = "Increases" if d > 0 else "Decreases"
    return v if mono else v + " (non-monotonic)"


def table3(sens_rows: list[dict], out: Path | None = None) -> list[dict]:
    """Table 3 from the +-20 % sensitivity rows of sweep.run_sensitivity (dicts with param,
    factor, t63, F_T_ss, v_ss)."""
    by = {(r["param"], float(r["factor"])): r for r in sens_rows}
    base = by.get(("base", 1.0)) or next(r for r in sens_rows if float(r["factor"]) == 1.0)
    rows = []
    for p, paper in PAPER_TABLE3.items():
        if (p, 0.8) not in by or (p, 1.2) not in by:
            continue
        lo, hi = by[(p, 0.8)], by[(p, 1.2)]
        mid = by.get((p, 1.0), base)
        for (q, qname), pv in zip(T3_QUANT, paper):
            yl, ym, yh = float(lo[q]), float(mid[q]), float(hi[q])
            fv = verdict(yl, ym, yh)
            agree = fv == pv
            reason = "" if agree else T3_REASONS.get((p, q, fv), "unexpected; no explanation prepared")
            rows.append({
                "parameter": T3_SYMBOL[p], "param": p, "quantity": qname,
                "paper": pv, "fmu": fv,
                "value_0.8x": yl, "value_1x": ym, "value_1.2x": yh,
                "rel_change_pct": (yh - yl) / abs(ym) * 100 if ym else math.nan,
                "status": "agrees" if agree else f"disagrees: {reason}",
            })
    if out is not None and rows:
        write_csv(out / "table3.csv", rows)
        md = ["# Table 3: effect of an increase of each friction parameter (through the FMU)",
              "",
              "Step of p_s to 6.9e4 Pa from rest; each parameter at 0.8x, 1x and 1.2x its default "
              "(G_L stands for the paper's eta, the leakage). Verdict from y(1.2x) - y(0.8x); "
              f"'Has No Effect' when below {NO_EFFECT_RTOL:g} of y(1x). The paper's 'steady state "
              "gain' columns are read as the steady-state friction F_T and velocity v (the gain "
              "v_ss/dps has the same sign of change). Not tuned to agree.",
              "",
              "| increase of | quantity | paper | FMU | change 0.8x -> 1.2x | status |",
              "|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['parameter']} | {r['quantity']} | {r['paper']} | {r['fmu']} | "
                      f"{r['value_0.8x']:.6g} -> {r['value_1.2x']:.6g} "
                      f"({r['rel_change_pct']:+.3g} %) | {r['status']} |")
        (out / "table3.md").write_text("\n".join(md) + "\n")
    return rows


# ============================================================================================
# figures
# ============================================================================================
def _british(ax, factor, label, which="y"):
    """Secondary axis in British units (value_SI / factor)."""
    if which == "y":
        sec = ax.secondary_yaxis("right", functions=(lambda y: y / factor, lambda y: y * factor))
        sec.set_ylabel(label, fontsize=8, color="0.35")
    else:
        sec = ax.secondary_xaxis("top", functions=(lambda x: x / factor, lambda x: x * factor))
        sec.set_xlabel(label, fontsize=8, color="0.35")
    sec.tick_params(labelsize=7, colors="0.35")
    return sec


def fig4_step(runner: Runner, out: Path) -> Path:
    """Figure 4: step input system response (a) p1(t), (b) x(t) [and v(t)], (c) F_T(t)."""
    import matplotlib.pyplot as plt
    res = runner.run({}, step_scenario(2.0))
    m = step_metrics_from(runner.run({}, step_scenario(STEP_STOP_TIME), ["v", "F_T"]))
    t = res["time"]
    fig, axs = plt.subplots(3, 1, figsize=(8, 9.5), sharex=True, constrained_layout=True)
    ax = axs[0]
    ax.plot(t, res["p1"] / 1e3, label="p1 (chamber 1)")
    ax.plot(t, res["p2"] / 1e3, "--", label="p2 (chamber 2)")
    ax.plot(t, res["p_s"] / 1e3, ":", color="0.4", label="supply p_s")
    ax.set_ylabel("pressure [kPa]")
    ax.set_title("(a) chamber pressure p1(t)", fontsize=10, loc="left")
    ax.legend(fontsize=8, loc="center right")
    _british(ax, PSI / 1e3, "[psi]")
    ax = axs[1]
    ax.plot(t, res["x"] * 1e3, color="C0", label="x (position)")
    ax.set_ylabel("position x [mm]", color="C0")
    ax.set_title("(b) piston position x(t) and velocity v(t)  (end stops off, as in the paper)",
                 fontsize=10, loc="left")
    ax2 = ax.twinx()
    ax2.plot(t, res["v"], color="C3", label="v (velocity)")
    ax2.axhline(m["v_ss"], color="C3", lw=0.6, ls=":")
    ax2.axvline(m["t63"], color="0.5", lw=0.8, ls="--")
    ax2.plot([m["t63"]], [LEVEL * m["v_ss"]], "o", color="C3", ms=4)
    ax2.annotate(f"t63 = {m['t63']:.4f} s\n(paper tau1 = 0.22 s)",
                 (m["t63"], LEVEL * m["v_ss"]), xytext=(m["t63"] + 0.12, 0.35 * m["v_ss"]),
                 fontsize=8, arrowprops=dict(arrowstyle="->", lw=0.6))
    ax2.set_ylabel("velocity v [m/s]", color="C3")
    ax2.set_ylim(0, 1.15 * m["v_ss"])
    ax = axs[2]
    ax.plot(t, res["F_T"], "k", lw=1.8, label="F_T = F_e + F_s + F_p")
    ax.plot(t, res["F_e"], label="F_e (elastic/contact)")
    ax.plot(t, res["F_s"], label="F_s (viscous shear)")
    ax.plot(t, res["F_p"], label="F_p (pressure)")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_ylabel("friction force [N]")
    ax.set_xlabel("time t [s]")
    ax.set_title("(c) friction force F_T(t) and its components", fontsize=10, loc="left")
    ax.legend(fontsize=8, ncol=2, loc="lower right", bbox_to_anchor=(1.0, 0.14))
    _british(ax, LBF, "[lbf]")
    fig.suptitle("Paper Figure 4: step input system response (p_s = 6.9e4 Pa = 10 psi, "
                 "defaults; FMU via FMPy)", fontsize=11)
    path = out / "fig4_step.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def _stuck_spans(t, mode):
    spans, start = [], None
    for i, md in enumerate(mode):
        if md == 0 and start is None:
            start = t[i]
        if md != 0 and start is not None:
            spans.append((start, t[i]))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def fig6_periodic(runner: Runner, out: Path, square=None) -> Path:
    """Figure 6: periodic (square wave) input (a) dp(t), (b) v(t), (c) F_T(t)."""
    import matplotlib.pyplot as plt
    res = square if square is not None else runner.run({}, scenarios.get("square"))
    t = res["time"]
    dp = res["p1"] - res["p2"]
    fig, axs = plt.subplots(3, 1, figsize=(8, 9.5), sharex=True, constrained_layout=True)
    ax = axs[0]
    ax.plot(t, dp / 1e3, label="dp = p1 - p2")
    ax.plot(t, (res["p_s"] - res["p_o"]) / 1e3, ":", color="0.4", label="p_s - p_o (input)")
    ax.set_ylabel("pressure [kPa]")
    ax.set_title("(a) pressure across the piston dp(t)", fontsize=10, loc="left")
    ax.legend(fontsize=8, loc="upper right")
    _british(ax, PSI / 1e3, "[psi]")
    ax = axs[1]
    ax.plot(t, res["v"], color="C3")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_ylabel("velocity v [m/s]")
    ax.set_title("(b) piston velocity v(t)", fontsize=10, loc="left")
    _british(ax, INCH, "[in/s]")
    ax = axs[2]
    ax.plot(t, res["F_T"], "k", lw=1.6, label="F_T")
    ax.plot(t, res["F_e"], lw=0.9, label="F_e")
    ax.plot(t, res["F_s"], lw=0.9, label="F_s")
    ax.plot(t, res["F_p"], lw=0.9, label="F_p")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_ylabel("friction force [N]")
    ax.set_xlabel("time t [s]")
    ax.set_title("(c) friction force F_T(t)", fontsize=10, loc="left")
    ax.legend(fontsize=8, ncol=4, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False)
    _british(ax, LBF, "[lbf]")
    for a in axs:
        for s0, s1 in _stuck_spans(t, res["mode"]):
            a.axvspan(s0, s1, color="orange", alpha=0.25, lw=0)
    stuck = "orange bands: stuck (mode 0)" if np.any(res["mode"] == 0) else \
        "no sticking: at each v = 0, |F_net| > F0 and the piston reverses at once"
    fig.suptitle("Paper Figure 6: periodic input system response\n(square wave p_s = "
                 f"+-6.9e4 Pa, period 2 s; FMU via FMPy)\n{stuck}", fontsize=10)
    path = out / "fig6_periodic.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def fig7_friction_velocity(runner: Runner, out: Path, square=None, sine=None) -> Path:
    """Figure 7: friction vs velocity, (a) square wave, (b) sine input."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    square = square if square is not None else runner.run({}, scenarios.get("square"))
    sine = sine if sine is not None else runner.run({}, scenarios.get("sine"))
    fig, axs = plt.subplots(1, 2, figsize=(12, 5.6), constrained_layout=True)
    for ax, res, title in ((axs[0], square, "(a) square-wave pressure input (+-6.9e4 Pa, 2 s)"),
                           (axs[1], sine, "(b) sinusoidal pressure input 6.9e4 sin(pi t) Pa")):
        v, F, t, mode = res["v"], res["F_T"], res["time"], res["mode"]
        pts = np.column_stack([v, F]).reshape(-1, 1, 2)
        seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
        # classify each sample interval: loading (|v| grows), unloading (|v| falls), at v = 0
        # (stuck or passing through zero: the vertical segment)
        dv = np.abs(v[1:]) - np.abs(v[:-1])
        zero = (mode[:-1] == 0) | (mode[1:] == 0) | (np.sign(v[:-1]) != np.sign(v[1:]))
        kinds = [("loading (|v| rising)", (dv > 0) & ~zero, "C0"),
                 ("unloading (|v| falling)", (dv <= 0) & ~zero, "C3"),
                 ("v = 0: sticking / reversal", zero, "orange")]
        for lab, sel, col in kinds:
            if np.any(sel):
                ax.add_collection(LineCollection(seg[sel], colors=col,
                                                 lw=2.6 if col == "orange" else 1.4))
                ax.plot([], [], "-", color=col, lw=2.6 if col == "orange" else 1.4, label=lab)
        st = mode == 0
        if np.any(st):
            ax.plot(v[st], F[st], "o", ms=2.5, color="saddlebrown", mfc="none", mew=0.6,
                    label=f"stuck (mode 0): {int(np.sum(st))} samples")
        # arrows showing the direction of travel (second cycle, settled loop)
        for tk in np.arange(2.05, 4.0, 0.25):
            i = int(np.searchsorted(t, tk))
            if i + 1 < len(t) and mode[i] != 0 and mode[i + 1] != 0:
                ax.annotate("", (v[i + 1], F[i + 1]), (v[i], F[i]),
                            arrowprops=dict(arrowstyle="-|>", color="0.2", lw=0.6))
        ax.axhline(0, color="0.75", lw=0.5)
        ax.axvline(0, color="0.75", lw=0.5)
        ax.set_xlim(1.1 * np.min(v) - 0.01, 1.1 * np.max(v) + 0.01)
        pad = 0.08 * (np.max(F) - np.min(F))
        ax.set_ylim(np.min(F) - pad, np.max(F) + pad)
        ax.set_xlabel("velocity v [m/s]")
        ax.set_ylabel("friction force F_T [N]")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 0.12))
        _british(ax, INCH, "velocity [in/s]", which="x")
        _british(ax, LBF, "[lbf]")
    fig.suptitle("Paper Figure 7: friction vs velocity curve (hysteresis: loading and unloading "
                 "branches do not coincide; vertical segment at v = 0 = sticking / reversal; "
                 "FMU via FMPy, 0-6 s)", fontsize=10)
    path = out / "fig7_friction_velocity.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def figures(runner: Runner, out: Path, which=("fig4", "fig6", "fig7"),
            progress: bool = True) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    jobs = []
    cache = {}

    def periodic(name):
        if name not in cache:
            cache[name] = runner.run({}, scenarios.get(name))
        return cache[name]
    if "fig4" in which:
        jobs.append(("fig4", lambda: fig4_step(runner, out)))
    if "fig6" in which:
        jobs.append(("fig6", lambda: fig6_periodic(runner, out, periodic("square"))))
    if "fig7" in which:
        jobs.append(("fig7", lambda: fig7_friction_velocity(runner, out, periodic("square"),
                                                            periodic("sine"))))
    paths = []
    items = _progress(jobs, "Figures") if progress else jobs
    for _, fn in items:
        paths.append(fn())
    return paths


# ============================================================================================
# command line
# ============================================================================================
ALL = ("table2", "table3", "fig4", "fig6", "fig7")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out", help="output folder (default out/)")
    ap.add_argument("--fmu", default=None, help="FMU path (default target/fmu/... or $HA_FMU)")
    ap.add_argument("--backend", choices=("fmu", "reference"), default="fmu",
                    help="data source: the FMU (default) or the Python reference stand-in")
    ap.add_argument("--only", nargs="+", choices=ALL, default=list(ALL))
    ap.add_argument("--scheduler", default=None,
                    help="dask scheduler address for Table 3's sweep (default: LocalCluster)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    try:
        runner = Runner(args.fmu, args.backend)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"data source: {'FMU ' + str(runner.fmu) if runner.fmu else 'reference model'}")
    written: list[Path] = []
    if "table2" in args.only:
        rows = table2(runner, out)
        written += [out / "table2.csv", out / "table2.md"]
        for r in rows:
            print(f"  {r['key']:9s} t63 {r['fmu_t63_s']:.6f} s  v_ss {r['fmu_v_ss_m_s']:.7f} m/s"
                  f"  paper {r['paper_tau1_s']}  -> {r['status'][:60]}")
    if "table3" in args.only:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import sweep
        sens = sweep.run_sensitivity(args.fmu, out, scheduler=args.scheduler,
                                     n_workers=args.workers, backend=args.backend)
        written.append(out / "sensitivity.csv")
        rows3 = table3(sens, out)
        written += [out / "table3.csv", out / "table3.md"]
        for r in rows3:
            print(f"  {r['parameter']:18s} {r['quantity']:22s} paper {r['paper']:14s} "
                  f"FMU {r['fmu']:14s} {r['status'][:9]}")
    figs = [f for f in ("fig4", "fig6", "fig7") if f in args.only]
    if figs:
        written += figures(runner, out, figs)
    print(f"done in {time.perf_counter() - t_start:.1f} s; files written:")
    for p in written:
        print(f"  {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
