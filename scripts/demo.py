#!/usr/bin/env python3
"""What the HydraulicActuator FMU does, shown with an independent importer (FMPy).

Run by ``cargo xtask demo`` (which builds the FMU first and uses the project's .venv):

    .venv/bin/python scripts/demo.py --fmu target/fmu/HydraulicActuator.fmu --out out

Each demo is a function registered with ``@demo("name")`` that simulates the FMU, prints its
figures and saves its plots into the output folder; ``--only NAME`` runs a subset. To add one (for
example a figure of the paper), write another decorated function: ``simulate()`` and ``save()``
are the helpers to use.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Callable

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parent.parent
DEFAULT_FMU = REPO / "target" / "fmu" / "HydraulicActuator.fmu"

# docs/MODEL.md section 6: step of p_s to 6.9e4 Pa (10 psi) from rest, defaults (incompressible,
# ideal_viscous).
STEP_P_S = 6.9e4
REF = {"t63": 0.219755, "v_ss": 0.1801736, "p1": 46434.05, "p2": 22565.95, "F_T": 19.19586,
       "F_e": 10.03613, "F_s": 9.92757, "F_p": -0.76783}

DEMOS: dict[str, Callable[["Context"], None]] = {}


def demo(name: str):
    """Registers a demo function under ``name`` (run in registration order)."""

    def register(fn: Callable[["Context"], None]):
        DEMOS[name] = fn
        return fn

    return register


class Context:
    def __init__(self, fmu: Path, out: Path):
        self.fmu = fmu
        self.out = out

    def simulate(self, start_values: dict, stop_time: float, output: list[str],
                 output_interval: float = 1e-3, **kwargs) -> np.ndarray:
        """Co-simulation run of the FMU with FMPy; returns the structured result array."""
        import fmpy

        return fmpy.simulate_fmu(
            str(self.fmu),
            fmi_type="CoSimulation",
            start_time=0.0,
            stop_time=stop_time,
            output_interval=output_interval,
            start_values=start_values,
            output=output,
            **kwargs,
        )

    def save(self, fig, name: str) -> Path:
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / name
        fig.savefig(path, dpi=120, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
        print(f"  saved {path}")
        return path


def t_reach(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time at which y reaches ``level`` (linear interpolation), nan if never."""
    idx = np.nonzero(y >= level)[0]
    if len(idx) == 0:
        return float("nan")
    i = idx[0]
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


@demo("step")
def step_response(ctx: Context) -> None:
    """The paper's 10 psi supply step: time constant, steady velocity, pressures and friction."""
    names = ["x", "v", "p1", "p2", "F_T", "F_e", "F_s", "F_p"]
    res = ctx.simulate({"p_s": STEP_P_S}, stop_time=3.0, output=names)
    t, v = res["time"], res["v"]
    v_ss = float(v[-1])
    t63 = t_reach(t, v, (1.0 - np.exp(-1.0)) * v_ss)
    print(f"Step of p_s to {STEP_P_S:g} Pa at t = 0 (defaults: incompressible, ideal_viscous):")
    print(f"  t63  = {t63:.6f} s      (reference {REF['t63']:.6f} s, paper tau1 = 0.22 s)")
    print(f"  v_ss = {v_ss:.7f} m/s  (reference {REF['v_ss']:.7f} m/s)")
    print("  steady state at t = 3 s:")
    for k in ["p1", "p2", "F_T", "F_e", "F_s", "F_p"]:
        unit = "Pa" if k.startswith("p") else "N"
        print(f"    {k:<4} = {float(res[k][-1]):12.5f} {unit:<2}  (reference {REF[k]:.5f})")

    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    axs[0].plot(t, res["p1"] / 1e3, label="p1")
    axs[0].plot(t, res["p2"] / 1e3, label="p2", ls="--")
    axs[0].set_ylabel("pressure [kPa]")
    axs[0].legend(loc="right")
    axs[1].plot(t, res["x"] * 1e3)
    axs[1].set_ylabel("x [mm]")
    axs[2].plot(t, v, label="v")
    axs[2].axhline(v_ss, color="gray", lw=0.8, ls=":")
    axs[2].axvline(t63, color="gray", lw=0.8, ls=":")
    axs[2].annotate(f"t63 = {t63:.3f} s", (t63, (1 - np.exp(-1)) * v_ss),
                    textcoords="offset points", xytext=(8, -12))
    axs[2].set_ylabel("v [m/s]")
    axs[3].plot(t, res["F_T"], label="F_T")
    axs[3].plot(t, res["F_e"], label="F_e", ls="--")
    axs[3].plot(t, res["F_s"], label="F_s", ls="-.")
    axs[3].plot(t, res["F_p"], label="F_p", ls=":")
    axs[3].set_ylabel("friction [N]")
    axs[3].legend(loc="right", ncol=2)
    axs[3].set_xlabel("time [s]")
    for ax in axs:
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"HydraulicActuator: p_s step to {STEP_P_S:g} Pa")
    ctx.save(fig, "step_response.png")


@demo("paper")
def paper_results(ctx: Context) -> None:
    """The paper's Table 2 and Table 3 and Figures 4, 6 and 7, regenerated through the FMU."""
    sys.path.insert(0, str(REPO / "scripts"))
    import paper

    if paper.main(["--fmu", str(ctx.fmu), "--out", str(ctx.out)]) != 0:
        raise SystemExit("paper.py failed")


@demo("sweep")
def parameter_sweep(ctx: Context) -> None:
    """The +-20 % sensitivity study and the F0 x xi grid, in parallel with dask."""
    sys.path.insert(0, str(REPO / "scripts"))
    import sweep

    if sweep.main(["--fmu", str(ctx.fmu), "--out", str(ctx.out)]) != 0:
        raise SystemExit("sweep.py failed")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", type=Path, default=Path(os.environ.get("HA_FMU", DEFAULT_FMU)))
    ap.add_argument("--out", type=Path, default=REPO / "out")
    ap.add_argument("--only", action="append", choices=sorted(DEMOS),
                    help="run only this demo (repeatable)")
    args = ap.parse_args(argv)
    if not args.fmu.is_file():
        print(f"FMU not found at {args.fmu}: build it with `cargo xtask fmu`", file=sys.stderr)
        return 2
    ctx = Context(args.fmu, args.out)
    todo = [name for name in DEMOS if not args.only or name in args.only]
    for i, name in enumerate(todo, 1):
        print(f"== [{i}/{len(todo)}] demo {name}: {DEMOS[name].__doc__.splitlines()[0]}", flush=True)
        DEMOS[name](ctx)
    print(f"== all results are in {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
