"""Co-Simulation against Model Exchange (fmpy's CVode) on random valid parameter sets and
initial states far from the defaults: every friction law, incompressible and compressible, end
stops, springs and dampers, constant inputs of either sign, pressurised chambers, a moving start.
The two interfaces share the model but not the integration (the FMU's own integrators and event
location in CS; CVode with the FMU's event indicators in ME), so agreement checks the ME event
handling and the CS integration against each other.  Deterministic (seeded).

This comparison found that a sliding mode decided with zero inputs at instantiation was kept when
the real inputs were set during initialization (CS reported the wrong mode at t = 0).
"""
from __future__ import annotations

import math
import os
import random

import numpy as np
import pytest

from fmi_helpers import fmu_path

# RANDOM_SEED / RANDOM_CASES choose another set, for a wider scan by hand (the README's numbers).
CASES = int(os.environ.get("RANDOM_CASES", 30))
SIGNALS = ("x", "v", "p1", "p2", "F_T")
REL = 1e-6          # issue: ME and CS agree within 1e-6 relative


def random_case(rng: random.Random) -> dict:
    def lu(a, b):
        return math.exp(rng.uniform(math.log(a), math.log(b)))

    def mz(p, a, b):
        return 0.0 if rng.random() < p else lu(a, b)

    comp = rng.random() < 0.5
    stroke = rng.uniform(0.05, 0.5)
    stops = comp or rng.random() < 0.5
    sv = dict(M=lu(0.5, 500), F0=mz(0.2, 1, 300), xi=mz(0.2, 0.1, 20), delta=mz(0.1, 1, 500),
              gamma=rng.uniform(-0.2, 0.5), R1=lu(1e7, 1e9), R2=lu(1e7, 1e9),
              G_L=mz(0.3, 1e-11, 1e-9), K_o=mz(0.5, 10, 2e4), c=mz(0.5, 1, 300),
              friction_model=rng.randint(1, 6), compressible=comp, end_stops=stops,
              beta_e=lu(2e8, 2e9), stroke=stroke, V_dead=lu(2e-6, 1e-4),
              x0=(rng.uniform(-0.45, 0.45) * stroke if stops else rng.uniform(-0.1, 0.1)),
              v0=(rng.uniform(-0.2, 0.2) if rng.random() < 0.3 else 0.0),
              p1_0=rng.uniform(0, 1e5), p2_0=rng.uniform(0, 1e5),
              p_s=rng.uniform(-2e5, 2e5), p_o=rng.uniform(0, 2e4), F_ext=rng.uniform(-300, 300))
    if sv["friction_model"] == 3:
        sv["xi"] = min(sv["xi"], 1.0)        # keep D > 0: law 3 with D < 0 diverges (warned)
    return sv


def cases():
    rng = random.Random(int(os.environ.get("RANDOM_SEED", 20261213)))
    return [random_case(rng) for _ in range(CASES)]


@pytest.mark.parametrize("case", range(CASES))
def test_cs_and_me_agree(case):
    import fmpy
    sv = cases()[case]
    fmu = str(fmu_path())
    out = list(SIGNALS) + ["mode"]
    common = dict(stop_time=1.0, output_interval=1e-3, start_values=sv, output=out)
    cs = fmpy.simulate_fmu(fmu, fmi_type="CoSimulation", **common)
    me = fmpy.simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                           record_events=False, **common)
    assert len(cs) == len(me) == 1001
    problems = []
    for k in SIGNALS:
        a, b = cs[k], me[k]
        scale = max(float(np.max(np.abs(a))), 1e-12)
        err = np.abs(a - b) / scale
        i = int(np.argmax(err))
        if err[i] > REL:
            problems.append(f"{k}: {err[i]:.2e} relative at t = {cs['time'][i]:.3f} s "
                            f"(CS {a[i]!r}, ME {b[i]!r})")
    # The mode must agree wherever the piston moves at more than the comparison's resolution:
    # when it creeps towards an equilibrium (no static limit, |v| ~ 1e-13) the sign of the mode
    # is rounding noise in either interface.
    vmax = max(float(np.max(np.abs(cs["v"]))), 1e-12)
    moving = np.maximum(np.abs(cs["v"]), np.abs(me["v"])) > REL * vmax
    bad = np.nonzero((cs["mode"] != me["mode"]) & moving)[0]
    if len(bad):
        problems.append(f"mode differs at t = {cs['time'][bad[:5]]} (CS {cs['mode'][bad[:5]]}, "
                        f"ME {me['mode'][bad[:5]]})")
    assert not problems, f"case {case}: {sv}\n  " + "\n  ".join(problems)
