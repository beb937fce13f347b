"""Wall time of fmpy.simulate_fmu, Co-Simulation vs Model Exchange (CVode), on reference scenarios
(not a test; the numbers of xtask/README-me.md):

    .venv/bin/python tests/python/me_cost.py table2_defaults sine compressible_step spring

Best of 3 runs each, the scenarios' own inputs, step 1 ms, 1 ms output grid; ME with CVode at
relative_tolerance 1e-10 (what the trace tests use) and 1e-6, record_events=False.
"""
from __future__ import annotations

import sys
import time

import fmpy

import fmu_traces as ft
import me_sim
from reference import scenarios


def cs_time(name: str, fmu: str) -> float:
    scn = scenarios.get(name)
    t0 = time.perf_counter()
    fmpy.simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=scn.stop_time, output_interval=scn.step,
                      start_values=ft.start_values(scn), input=scn.input_array(), output=ft.FMU_OUTPUTS)
    return time.perf_counter() - t0


def main(names):
    fmu = str(ft.require_fmu())
    print("| scenario | simulated | CS | ME, rtol 1e-10 | ME, rtol 1e-6 | ME/CS (1e-10) |")
    print("|---|---|---|---|---|---|")
    for name in names or ["table2_defaults", "sine", "compressible_step", "spring"]:
        c = min(cs_time(name, fmu) for _ in range(3))
        m = min(me_sim.me_simulate(name, fmu=fmu, record_events=False)[1] for _ in range(3))
        m6 = min(me_sim.me_simulate(name, rtol=1e-6, fmu=fmu, record_events=False)[1] for _ in range(3))
        print(f"| {name} | {scenarios.get(name).stop_time:g} s | {c:.2f} s | {m:.2f} s | {m6:.2f} s | {m / c:.1f}x |")


if __name__ == "__main__":
    main(sys.argv[1:])
