"""FMI 2.0 Model Exchange of the HydraulicActuator FMU, through fmpy: the model description, the
low-level FMU2Model API, directional derivatives against finite differences, and
fmpy.simulate_fmu(ModelExchange, CVode) against the reference traces and against Co-Simulation.

Fails (does not skip) when the FMU has not been built: run `cargo xtask fmu`.
"""
from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.validation import validate_fmu

import fmu_traces as ft
import me_sim
from fmi_helpers import ERROR, Instance, fmu_path
from reference import scenarios

NAMES = [s.name for s in scenarios.SCENARIOS]
STATES = ["x", "v", "p1_state", "p2_state"]
DERS = ["der(x)", "der(v)", "der(p1_state)", "der(p2_state)"]
INPUTS = ["p_s", "p_o", "F_ext"]
REAL_OUTPUTS = ["x", "v", "a", "p1", "p2", "q1", "q2", "q_L", "F_T", "F_e", "F_s", "F_p"]


class Model(Instance):
    """One Model Exchange instance through fmpy's FMU2Model, with vector helpers."""

    fmpy_class = FMU2Model

    def init(self, bools=None, **reals):
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        for k, v in (bools or {}).items():
            self.s.setBoolean([self.fmu.vr[k]], [v])
        for k, v in reals.items():
            self.s.setReal([self.fmu.vr[k]], [v])
        self.s.exitInitializationMode()
        info = self.s.newDiscreteStates()
        self.s.enterContinuousTimeMode()
        return info

    def vec(self, getter, n=4):
        a = (ctypes.c_double * n)()
        getter(a, n)
        return np.array(a[:])

    def states(self):
        return self.vec(self.s.getContinuousStates)

    def ders(self):
        return self.vec(self.s.getDerivatives)

    def set_states(self, x):
        a = (ctypes.c_double * len(x))(*x)
        self.s.setContinuousStates(a, len(x))

    def mode(self):
        return self.s.getInteger([self.fmu.vr["mode"]])[0]



# ---- the model description -------------------------------------------------------------------


def test_validate_fmu_is_clean(fmu):
    assert validate_fmu(str(fmu.path)) == []


def test_model_exchange_is_declared(fmu):
    md = fmu.md
    me, cs = md.modelExchange, md.coSimulation
    assert me is not None and me.modelIdentifier == cs.modelIdentifier == "HydraulicActuator"
    assert me.providesDirectionalDerivative and cs.providesDirectionalDerivative
    assert me.canGetAndSetFMUstate and me.canSerializeFMUstate
    assert not me.needsCompletedIntegratorStep
    assert md.numberOfEventIndicators == 4 and md.numberOfContinuousStates == 4
    assert [d.variable.name for d in md.derivatives] == DERS
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in md.derivatives}
    assert deps["der(x)"] == ["v"]
    assert deps["der(v)"] == sorted(INPUTS + STATES)
    out = {u.variable.name: sorted(v.name for v in u.dependencies) for u in md.outputs}
    assert out["x"] == ["x"] and out["F_s"] == ["v"]
    assert out["p1"] == sorted(["p_s", "p_o", "v", "p1_state"])


# ---- low-level API -------------------------------------------------------------------------------


def test_illegal_calls_sizes_and_nan(fmu):
    m = Model(fmu, "me_illegal")
    x = (ctypes.c_double * 4)()
    # before initialization
    assert m.status_of(m.s.getDerivatives, x, 4) == ERROR
    assert "fmi2GetDerivatives is not allowed in state instantiated (FMI 2.0 Model Exchange" in m.last_error()
    m.s.reset()
    m.init(p_s=6.9e4)
    # Co-Simulation functions are refused
    st = m.s.fmi2DoStep if hasattr(m.s, "fmi2DoStep") else None
    if st is None:
        lib = m.s.dll
        lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        assert lib.fmi2DoStep(m.s.component, 0.0, 1e-3, 1) == ERROR
    assert "is a Co-Simulation function" in m.last_error()
    m.free()

    m = Model(fmu, "me_sizes")
    m.init(p_s=6.9e4)
    assert m.status_of(m.s.getContinuousStates, x, 2) == ERROR
    assert "nx = 2, but this FMU has 4" in m.last_error()
    m.free()

    m = Model(fmu, "me_nan")
    m.init(p_s=6.9e4)
    assert m.status_of(m.set_states, [0.0, float("nan"), 0.0, 0.0]) == ERROR
    assert "state v = NaN" in m.last_error()
    m.free()

    m = Model(fmu, "me_modes")
    m.init(p_s=6.9e4)
    assert m.status_of(m.s.newDiscreteStates) == ERROR  # continuousTimeMode
    m.s.reset()
    m.init(p_s=6.9e4)
    m.s.enterEventMode()
    assert m.status_of(m.set_states, [0.0] * 4) == ERROR  # eventMode
    m.s.reset()
    m.init(p_s=6.9e4)
    assert m.status_of(m.s.setReal, [fmu.vr["c"]], [1.0]) == ERROR
    assert "in continuousTimeMode only inputs" in m.last_error()
    m.free()


def test_initial_mode_and_stuck_piston(fmu):
    m = Model(fmu, "me_stuck")
    info = m.init(p_s=1e4, x0=0.02)
    assert not info[3]  # valuesOfContinuousStatesChanged
    assert m.mode() == 0
    assert list(m.ders()[:2]) == [0.0, 0.0]
    assert list(m.vec(m.s.getNominalsOfContinuousStates)) == [0.1, 0.1, 1e5, 1e5]
    # raising the supply in continuous-time mode: the indicator says breakaway, the mode waits
    m.s.setReal([fmu.vr["p_s"]], [6.9e4])
    assert m.mode() == 0 and m.vec(m.s.getEventIndicators)[1] < 0
    m.s.enterEventMode()
    m.s.newDiscreteStates()
    m.s.enterContinuousTimeMode()
    assert m.mode() == 1 and m.ders()[1] > 0
    m.free()


# ---- directional derivatives -------------------------------------------------------------------

CASES = [
    # label, compressible, end_stops, inputs, initial state
    ("sliding forward", False, False, (6.9e4, 0.0, -3.0), (0.01, 0.05, 0.0, 0.0)),
    ("sliding backward", False, False, (-6.9e4, 0.0, -3.0), (0.01, -0.05, 0.0, 0.0)),
    ("stuck", False, False, (1e4, 0.0, -3.0), (0.01, 0.0, 0.0, 0.0)),
    ("at the end stop", False, True, (6.9e4, 0.0, -3.0), (0.1, 0.0, 0.0, 0.0)),
    ("compressible sliding", True, True, (6.9e4, 1e3, -3.0), (0.01, 0.05, 4e4, 2e4)),
    ("compressible stuck", True, True, (6.9e4, 1e3, -3.0), (0.01, 0.0, 2e3, 2e3)),
    ("compressible at the stop", True, True, (6.9e4, 0.0, -3.0), (0.1, 0.0, 4e4, 2e4)),
]


@pytest.mark.parametrize("label, compressible, end_stops, u, x0", CASES, ids=[c[0] for c in CASES])
def test_directional_derivatives_match_finite_differences(fmu, label, compressible, end_stops, u, x0):
    m = Model(fmu, "me_dd")
    m.init(bools={"compressible": compressible, "end_stops": end_stops},
           K_o=300.0, c=5.0, x0=x0[0], v0=x0[1], p1_0=x0[2], p2_0=x0[3],
           **dict(zip(INPUTS, u)))
    expect_mode = {"sliding forward": 1, "sliding backward": -1, "compressible sliding": 1}.get(label, 0)
    assert m.mode() == expect_mode, label
    unknowns = m.vrs(DERS + REAL_OUTPUTS)

    def evaluate(x, uu):
        m.set_states(x)
        m.s.setReal(m.vrs(INPUTS), list(uu))
        return np.concatenate([m.ders(), m.s.getReal(m.vrs(REAL_OUTPUTS))])

    base = evaluate(x0, u)
    steps = [1e-7, 1e-7, 1e-2, 1e-2, 1e-2, 1e-2, 1e-5]
    for k, known in enumerate(STATES + INPUTS):
        dd = np.array(m.s.getDirectionalDerivative(unknowns, [fmu.vr[known]], [1.0]))
        h = steps[k]
        xp, xm, up, um = list(x0), list(x0), list(u), list(u)
        if k < 4:
            xp[k] += h
            xm[k] -= h
        else:
            up[k - 4] += h
            um[k - 4] -= h
        fd = (evaluate(xp, up) - evaluate(xm, um)) / (2 * h)
        evaluate(x0, u)
        tol = 1e-6 * (np.abs(fd) + np.abs(dd)) + 1e-9
        bad = [f"d {n}/d {known}: {a} vs fd {b}" for n, a, b, t in zip(DERS + REAL_OUTPUTS, dd, fd, tol)
               if abs(a - b) > t]
        assert not bad, f"{label}: " + "; ".join(bad)
    if expect_mode == 0:
        d = m.s.getDirectionalDerivative(m.vrs(["der(x)", "der(v)"]), m.vrs(STATES + INPUTS), [1.0] * 7)
        assert d == [0.0, 0.0]
    assert np.all(np.isfinite(base))
    m.free()


def test_directional_derivative_reference_checks(fmu):
    m = Model(fmu, "me_ddrefs")
    m.init(p_s=6.9e4)
    with pytest.raises(FMICallException):
        m.s.getDirectionalDerivative(m.vrs(["p_s"]), m.vrs(["x"]), [1.0])
    assert "neither a real output nor a state derivative" in m.last_error()
    m.free()
    m = Model(fmu, "me_ddrefs2")
    m.init(p_s=6.9e4)
    with pytest.raises(FMICallException):
        m.s.getDirectionalDerivative(m.vrs(["v"]), m.vrs(["M"]), [1.0])
    assert "is not an input or a continuous state" in m.last_error()
    m.free()


# ---- simulate_fmu with CVode against the reference traces and against Co-Simulation ------------

PRIMARY = ["x", "v", "p1", "p2", "F_T", "mode"]


@pytest.mark.parametrize("name", NAMES)
def test_me_against_reference_and_cs(name):
    me = me_sim.me_run(name, str(fmu_path()))
    ref = ft.load_trace(name)
    errors = ft.compare(me, ref, PRIMARY)
    assert not errors, f"{name} ME vs reference:\n  " + "\n  ".join(errors)
    cs = ft.run_fmu(name, str(fmu_path()))
    errors = ft.compare(me, cs, PRIMARY)
    assert not errors, f"{name} ME vs CS:\n  " + "\n  ".join(errors)
    # no chattering: the same discrete history as Co-Simulation
    assert me_sim.me_mode_changes(me) == me_sim.me_mode_changes(cs)


@pytest.mark.parametrize("name", ["sine", "spring", "compressible_endstop"])
def test_stuck_piston_is_exactly_still_under_cvode(name):
    """Every sample fmpy recorded (events included): v is exactly 0 while stuck and x constant
    over each stuck interval; mode changes equal Co-Simulation's (no chattering)."""
    res, _ = me_sim.me_simulate(name, fmu=str(fmu_path()))
    mode, x, v = res["mode"], res["x"], res["v"]
    stuck = mode == 0
    assert np.all(v[stuck] == 0.0)
    runs = np.split(np.arange(len(mode)), np.flatnonzero(np.diff(stuck.astype(int))) + 1)
    n_stuck = 0
    for r in runs:
        if stuck[r[0]] and len(r) > 1:
            n_stuck += 1
            assert np.all(x[r] == x[r[0]]), f"x moves while stuck near t = {res['time'][r[0]]}"
    assert n_stuck >= 1
    cs = ft.run_fmu(name, str(fmu_path()))
    grid = me_sim.me_left_limits(res, scenarios.get(name).times())
    assert me_sim.me_mode_changes(grid) == me_sim.me_mode_changes(cs) > 0
