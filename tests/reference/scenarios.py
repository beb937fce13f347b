"""Scenario definitions shared by the reference generator and the FMU trace tests.

A scenario is: a name, parameter overrides (keys are exactly the FMU's variable names; values
are float, int for ``friction_model``, bool for ``compressible``/``end_stops``), the
communication step size, the stop time, and the input functions p_s(t), p_o(t), F_ext(t).

Input functions are right-continuous (a step at t = 0 already has its new value at t = 0; the
square wave takes its new value at t = 1, 2, ...).  The master holds u(t_k) over [t_k, t_k+1);
see the docstring of ``reference.model`` for which recorded row carries which input.
Inputs are small picklable classes so that scenarios can be shipped to worker processes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

P_STEP = 6.9e4           # 10 psi
STEP = 1e-3              # communication step size [s]


@dataclass(frozen=True)
class Const:
    value: float = 0.0

    def __call__(self, t: float) -> float:
        return self.value


@dataclass(frozen=True)
class Step:
    """0 before t0, ``value`` from t0 on (right-continuous)."""
    value: float
    t0: float = 0.0

    def __call__(self, t: float) -> float:
        return self.value if t >= self.t0 - 1e-12 else 0.0


@dataclass(frozen=True)
class Square:
    """+amp on [0, T/2), -amp on [T/2, T), periodic (right-continuous)."""
    amp: float
    period: float = 2.0

    def __call__(self, t: float) -> float:
        # the small offset makes the grid points k*h that are meant to sit on a jump
        # (e.g. 1000*1e-3) fall on its right side even if they are an ulp short
        n = math.floor(t / (0.5 * self.period) + 1e-9)
        return self.amp if n % 2 == 0 else -self.amp


@dataclass(frozen=True)
class Sine:
    """amp*sin(omega*t)."""
    amp: float
    omega: float = math.pi

    def __call__(self, t: float) -> float:
        return self.amp * math.sin(self.omega * t)


@dataclass(frozen=True)
class Scenario:
    name: str
    overrides: dict
    stop_time: float
    p_s: object = Const(0.0)
    p_o: object = Const(0.0)
    F_ext: object = Const(0.0)
    step: float = STEP
    description: str = ""

    @property
    def n_steps(self) -> int:
        return int(round(self.stop_time / self.step))

    def times(self) -> np.ndarray:
        """Communication points exactly as fmpy computes them: 0.0 + k*h."""
        return np.array([0.0 + k * self.step for k in range(self.n_steps + 1)])

    def inputs(self, t: float):
        return (self.p_s(t), self.p_o(t), self.F_ext(t))

    def input_array(self) -> np.ndarray:
        """Structured array for fmpy.simulate_fmu(input=...): one row per communication point
        t_k with u(t_k), no repeated time stamps (so fmpy sets exactly u(t_k) at t_k)."""
        t = self.times()
        arr = np.zeros(t.size, dtype=[("time", np.float64), ("p_s", np.float64),
                                       ("p_o", np.float64), ("F_ext", np.float64)])
        arr["time"] = t
        for i, tk in enumerate(t):
            arr["p_s"][i], arr["p_o"][i], arr["F_ext"][i] = self.inputs(float(tk))
        return arr


def _table2(name, overrides, desc):
    return Scenario(name, overrides, 3.0, p_s=Step(P_STEP), description=desc)


SCENARIOS: list[Scenario] = [
    _table2("table2_defaults", {}, "Table 2: step p_s = 6.9e4 Pa, defaults"),
    _table2("table2_M77", {"M": 77.0}, "Table 2: M = 77 kg"),
    _table2("table2_delta0", {"delta": 0.0}, "Table 2: delta = 0"),
    _table2("table2_F0_0", {"F0": 0.0}, "Table 2: F0 = 0 (exact first order)"),
    _table2("table2_GL0", {"G_L": 0.0}, "Table 2: no leakage"),
    _table2("table2_xi_small", {"xi": 0.03937}, "Table 2: xi = 0.03937 s/m"),
    Scenario("square", {}, 6.0, p_s=Square(P_STEP, 2.0),
             description="p_s square wave +-6.9e4 Pa, period 2 s"),
    Scenario("sine", {}, 6.0, p_s=Sine(P_STEP, math.pi),
             description="p_s = 6.9e4 sin(pi t) (held over each step by the master)"),
    # Spring: with the 6.9e4 Pa step alone the Coulomb band 2*F0/K_o is wider than the
    # swing (mu*dp0 - F0)/K_o whatever K_o, so the piston sticks without reversing.
    # A preloaded spring (x0 = -10 mm, F = +500 N at start) gives many reversals.
    Scenario("spring", {"K_o": 5e4, "c": 0.0, "x0": -0.01}, 3.0, p_s=Step(P_STEP),
             description="load spring K_o = 5e4 N/m preloaded (x0 = -10 mm), step p_s: "
                         "stick-slip oscillation with several reversals, then sticks"),
] + [
    Scenario(f"law{m}", {"friction_model": m}, 4.0, p_s=Square(P_STEP, 2.0),
             description=f"friction law {m} under the square wave")
    for m in range(1, 7)
] + [
    Scenario("opposing_load", {}, 3.0, p_s=Step(P_STEP), F_ext=Step(-10.0),
             description="step p_s with F_ext = -10 N"),
    Scenario("compressible_step", {"compressible": True}, 0.5, p_s=Step(P_STEP),
             description="compressible chambers, step p_s"),
    Scenario("compressible_endstop", {"compressible": True}, 1.5, p_s=Step(P_STEP),
             description="compressible, runs into the end stop x = +0.1 m and stays"),
]

BY_NAME = {s.name: s for s in SCENARIOS}


def get(name: str) -> Scenario:
    return BY_NAME[name]
