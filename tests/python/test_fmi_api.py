"""The FMI 2.0 Co-Simulation API of target/fmu/HydraulicActuator.fmu, driven through fmpy's
low-level FMU2Slave: state machine, values, FMU states, derivatives, logging.

Build the FMU with `cargo xtask fmu` (HYDRAULIC_ACTUATOR_FMU=path overrides its location)."""

import math
import os
import struct
import threading

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2PendingStatus, fmi2Terminated
from fmpy.validation import validate_fmu

from fmi_helpers import DISCARD, ERROR, MESSAGES, OK, WARNING, Slave

OUTPUTS = ["x", "v", "a", "p1", "p2", "q1", "q2", "q_L", "F_T", "F_e", "F_s", "F_p"]


@pytest.fixture
def slave(fmu):
    MESSAGES.clear()
    s = Slave(fmu, name="main")
    yield s
    s.free()


def run(s, n, h=2e-3, change_at=None):
    rows = []
    for k in range(n):
        if change_at is not None and k == change_at:
            s.set(p_s=2e4, F_ext=-15.0)
        assert s.step(h) in (OK, WARNING)
        rows.append(s.real(*OUTPUTS))
    return rows


def bits(rows):
    return [[struct.pack("<d", x) for x in r] for r in rows]


# ---- the FMU as a whole ------------------------------------------------------------------------


def test_validate_fmu_finds_no_problems(fmu):
    assert validate_fmu(str(fmu.path)) == []


def test_capabilities_declared(fmu):
    cs = fmu.md.coSimulation
    assert cs.modelIdentifier == "HydraulicActuator"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canInterpolateInputs
    assert cs.maxOutputDerivativeOrder == 1
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canRunAsynchronuously
    assert cs.providesDirectionalDerivative
    # Model Exchange is declared too (same binary); tested in test_me.py
    assert fmu.md.modelExchange is not None and fmu.md.modelExchange.modelIdentifier == cs.modelIdentifier
    assert [c for c in fmu.md.logCategories] == ["logEvents", "logStatusWarning", "logStatusError", "logAll"] or [
        c.name for c in fmu.md.logCategories
    ] == ["logEvents", "logStatusWarning", "logStatusError", "logAll"]


def test_reference_step_response(slave):
    slave.init(p_s=6.9e4)
    for _ in range(1500):
        assert slave.step(2e-3) == OK
    v, p1, p2 = slave.real("v", "p1", "p2")
    assert v == pytest.approx(0.1801736, rel=1e-5)
    assert p1 == pytest.approx(46434.05, rel=1e-5)
    assert p2 == pytest.approx(22565.95, rel=1e-5)
    assert slave.s.getInteger([slave.fmu.vr["mode"]]) == [1]


def test_calculated_parameters(slave):
    slave.s.setupExperiment()
    slave.s.enterInitializationMode()
    c_h, d, tau1, dps_min, omega_n, zeta = slave.real("c_h", "D", "tau1", "dps_min", "omega_n", "zeta")
    assert c_h == pytest.approx(170.178, abs=5e-4)
    assert d == pytest.approx(144.963, abs=5e-4)
    assert tau1 == pytest.approx(0.26558, abs=5e-6)
    assert dps_min == pytest.approx(27804.29, abs=5e-3)
    assert (omega_n, zeta) == (0.0, 0.0)
    assert slave.real("geo_gamma") == pytest.approx(-0.0397, abs=5e-5)
    slave.s.exitInitializationMode()
    slave.set(K_o=5e4)  # tunable: the calculated parameters follow
    assert slave.real("omega_n") == pytest.approx(math.sqrt(5e4 / 38.5))


# ---- instantiation -----------------------------------------------------------------------------


def test_wrong_guid_is_refused(fmu):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave(fmu, name="badguid", guid="{00000000-0000-0000-0000-000000000000}")
    assert any("does not match" in m[4] for m in MESSAGES if m[1] == "badguid")


def test_logger_gets_component_environment(slave):
    slave.init()
    slave.set(p_s=6.9e4)
    assert slave.messages()
    assert all(m[0] == slave.env for m in slave.messages())


# ---- state machine ------------------------------------------------------------------------------


def test_do_step_before_initialization(slave):
    with pytest.raises(FMICallException) as e:
        slave.s.doStep(0.0, 1e-3)
    assert e.value.status == ERROR
    assert "fmi2DoStep is not allowed in state instantiated" in slave.last_error()
    # the instance is now in the error state: only reset (or free) helps
    with pytest.raises(FMICallException):
        slave.s.enterInitializationMode()
    slave.s.reset()
    slave.init()
    assert slave.step(1e-3) == OK


@pytest.mark.parametrize(
    "sequence, func",
    [
        (["exit"], "fmi2ExitInitializationMode"),
        (["enter", "setup"], "fmi2SetupExperiment"),
        (["enter", "enter"], "fmi2EnterInitializationMode"),
        (["getReal"], "fmi2GetReal"),
        (["init", "terminate", "doStep"], "fmi2DoStep"),
        (["init", "terminate", "setReal"], "fmi2SetReal"),
        (["init", "enter"], "fmi2EnterInitializationMode"),
        (["terminate"], "fmi2Terminate"),
        (["getStatus"], "fmi2GetStatus"),
        (["init", "cancel"], "fmi2CancelStep"),
    ],
)
def test_illegal_sequences(slave, sequence, func):
    s = slave.s
    calls = {
        "setup": lambda: s.setupExperiment(),
        "enter": s.enterInitializationMode,
        "exit": s.exitInitializationMode,
        "init": lambda: slave.init(),
        "terminate": s.terminate,
        "doStep": lambda: s.doStep(0.0, 1e-3),
        "getReal": lambda: s.getReal([slave.fmu.vr["x"]]),
        "setReal": lambda: s.setReal([slave.fmu.vr["p_s"]], [1.0]),
        "getStatus": lambda: s.getStatus(fmi2DoStepStatus),
        "cancel": s.cancelStep,
    }
    for c in sequence[:-1]:
        calls[c]()
    with pytest.raises(FMICallException) as e:
        calls[sequence[-1]]()
    assert e.value.status == ERROR
    assert slave.last_error().startswith(func), slave.last_error()


def test_cancel_step_says_unsupported(slave):
    slave.init()
    with pytest.raises(FMICallException):
        slave.s.cancelStep()
    assert "asynchronous steps are not supported" in slave.last_error()


def test_reset_returns_to_instantiated(slave):
    slave.init(start=1.0, stop=2.0, p_s=6.9e4, F0=3.0)
    run(slave, 10)
    slave.s.reset()
    # just instantiated: parameters back to their defaults, time back to 0
    slave.init()
    assert slave.real("F0") == 20.4
    assert slave.real("p_s") == 0.0
    assert slave.real("x") == 0.0
    assert slave.s.getRealStatus(fmi2LastSuccessfulTime) == 0.0
    assert slave.step(1e-3) == OK


def test_status_queries(slave):
    slave.init(p_s=6.9e4)
    slave.step(1e-3)
    slave.step(1e-3)
    assert slave.s.getStatus(fmi2DoStepStatus) == OK
    assert slave.s.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(2e-3, abs=1e-15)
    assert slave.s.getBooleanStatus(fmi2Terminated) is False
    for call, kind in [
        (slave.s.getStatus, fmi2PendingStatus),
        (slave.s.getIntegerStatus, fmi2DoStepStatus),
        (slave.s.getRealStatus, fmi2DoStepStatus),
        (slave.s.getStringStatus, fmi2PendingStatus),
    ]:
        with pytest.raises(FMICallException) as e:
            call(kind)
        assert e.value.status == DISCARD
    assert slave.step(1e-3) == OK, "an unavailable status does not break the instance"


def test_communication_points(slave):
    slave.init(start=0.3, stop=0.4)
    # variable step sizes, with floating-point drift in the master's time
    t = 0.3
    for h in [1e-3, 5e-3, 1e-4, 2.5e-2]:
        slave.s.doStep(t + 1e-15, h)
        t += h
    # wrong time, step past stopTime, bad step sizes
    for tc, h, text in [
        (t + 1e-3, 1e-3, "does not match"),
        (t, 1.0, "stopTime"),
        (t, 0.0, "communicationStepSize"),
        (t, -1e-3, "communicationStepSize"),
        (t, float("nan"), "communicationStepSize"),
    ]:
        s = Slave(slave.fmu, name="cp")
        s.init(start=0.3, stop=0.4)
        s.t = 0.3
        with pytest.raises(FMICallException):
            s.s.doStep(tc - t + 0.3, h)
        assert text in s.last_error(), s.last_error()
        s.free()


# ---- values --------------------------------------------------------------------------------------


def test_unknown_value_references(slave):
    slave.s.setupExperiment()
    slave.s.enterInitializationMode()
    for call in [
        lambda: slave.s.getReal([424242]),
        lambda: slave.s.setReal([424242], [1.0]),
        lambda: slave.s.getInteger([424242]),
        lambda: slave.s.getBoolean([424242]),
    ]:
        with pytest.raises(FMICallException):
            call()
        assert "unknown value reference 424242" in slave.last_error()
        slave.s.reset()
        slave.s.enterInitializationMode()


def test_wrong_types(slave):
    slave.s.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.s.getReal([slave.fmu.vr["mode"]])
    assert "mode is of type Integer, not Real" in slave.last_error()
    slave.s.reset()
    slave.s.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.s.setInteger([slave.fmu.vr["M"]], [3])
    assert "M is of type Real, not Integer" in slave.last_error()


def test_outputs_and_calculated_parameters_cannot_be_set(slave):
    slave.s.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.set(x=1.0)
    assert "it is an output" in slave.last_error()
    slave.s.reset()
    slave.s.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.set(tau1=1.0)
    assert "calculated parameter" in slave.last_error()


@pytest.mark.parametrize("name", ["p_s", "p_o", "F_ext", "M", "F0", "x0", "rtol"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), float("-inf")])
def test_non_finite_values_are_rejected(slave, name, bad):
    slave.s.enterInitializationMode()
    old = slave.real(name)
    with pytest.raises(FMICallException):
        slave.set(**{name: bad})
    assert f"value of {name} = " in slave.last_error()
    assert slave.real(name) == old, "a rejected set leaves the old value"


def test_nan_input_after_initialization(slave):
    slave.init(p_s=6.9e4)
    slave.step(1e-3)
    with pytest.raises(FMICallException):
        slave.set(p_s=float("nan"))
    assert slave.real("p_s") == 6.9e4


def test_fixed_parameter_after_initialization(slave):
    slave.init()
    with pytest.raises(FMICallException):
        slave.set(M=50.0)
    assert "M cannot be set: it is a fixed parameter" in slave.last_error()
    assert slave.real("M") == 38.5


def test_tunable_parameters_between_steps(slave):
    slave.init(p_s=6.9e4)
    run(slave, 20)
    slave.set(F0=0.0, delta=10.0, c=1.0, K_o=10.0, xi=1.0, gamma=0.01)
    assert slave.real("F0", "delta", "c", "K_o", "xi", "gamma") == [0.0, 10.0, 1.0, 10.0, 1.0, 0.01]
    run(slave, 20)


# Every rule of Params::resolve: (setup, parameter named in the error, value)
BAD_PARAMS = [
    ({}, "M", 0.0),
    ({}, "M", -1.0),
    ({}, "A_p", 0.0),
    ({}, "F0", -1.0),
    ({}, "xi", -0.1),
    ({}, "delta", -1.0),
    ({}, "R1", -1.0),
    ({}, "R2", -1.0),
    ({}, "G_L", -1e-12),
    ({}, "K_o", -1.0),
    ({}, "c", -1.0),
    ({}, "gamma", 1.0),
    ({}, "gamma", 2.5),
    ({}, "friction_model", 0),
    ({}, "friction_model", 7),
    ({}, "rtol", 0.0),
    ({}, "rtol", 1.5),
    ({}, "atol", 0.0),
    ({"compressible": True}, "R1", 0.0),
    ({"compressible": True}, "R2", 0.0),
    ({"compressible": True}, "beta_e", 0.0),
    ({"compressible": True}, "stroke", 0.0),
    ({"compressible": True}, "V_dead", 0.0),
    ({"end_stops": True}, "stroke", -0.1),
    ({"end_stops": True}, "x0", 0.11),
    ({"compressible": True}, "x0", -0.2),
    ({"use_geometry": True}, "R_i", 0.0),
    ({"use_geometry": True}, "k", 1.0),
    ({"use_geometry": True}, "k", 0.0),
    ({"use_geometry": True}, "L", -1.0),
    ({"use_geometry": True}, "mu_oil", 0.0),
]


@pytest.mark.parametrize("setup, name, value", BAD_PARAMS, ids=[f"{n}={v}{'+' + ','.join(s) if s else ''}" for s, n, v in BAD_PARAMS])
def test_every_bad_parameter_is_reported_at_initialization(slave, setup, name, value):
    slave.s.setupExperiment()
    slave.s.enterInitializationMode()
    slave.set(**setup)
    slave.set(**{name: value})
    with pytest.raises(FMICallException) as e:
        slave.s.exitInitializationMode()
    assert e.value.status == ERROR
    msg = slave.last_error()
    assert msg.startswith("fmi2ExitInitializationMode: parameter " + name + " = "), msg
    assert "is invalid" in msg


TUNABLE_BAD = [("F0", -1.0), ("xi", -0.1), ("delta", -1.0), ("gamma", 1.0), ("K_o", -1.0), ("c", -1.0)]


@pytest.mark.parametrize("name, value", TUNABLE_BAD)
def test_bad_tunable_value_between_steps_keeps_old_value(slave, name, value):
    slave.init(p_s=6.9e4)
    slave.step(1e-3)
    old = slave.real(name)
    with pytest.raises(FMICallException):
        slave.set(**{name: value})
    assert f"parameter {name} = " in slave.last_error()
    assert slave.real(name) == old


def test_null_arguments_via_raw_calls(slave):
    slave.init()
    vr = slave.fmu.vr["x"]
    from ctypes import c_uint, c_double, POINTER

    arr = (c_uint * 1)(vr)
    with pytest.raises(FMICallException):
        slave.s.fmi2GetReal(slave.s.component, arr, 1, POINTER(c_double)())
    assert "argument value is NULL" in slave.last_error()


# ---- FMU states --------------------------------------------------------------------------------


def test_get_set_state_reproduces_bit_for_bit(slave):
    slave.init(start=0.5, p_s=6.9e4)
    run(slave, 40)
    state = slave.s.getFMUstate()
    t_saved = slave.t
    ref = run(slave, 80, change_at=30)
    slave.s.setFMUstate(state)
    slave.t = t_saved
    again = run(slave, 80, change_at=30)
    assert bits(again) == bits(ref)
    slave.s.freeFMUstate(state)


def test_serialized_state_continues_in_a_fresh_instance(fmu, slave):
    slave.init(p_s=6.9e4)
    run(slave, 40)
    state = slave.s.getFMUstate()
    data = slave.s.serializeFMUstate(state)
    slave.s.freeFMUstate(state)
    t_saved = slave.t
    ref = run(slave, 80, change_at=30)

    fresh = Slave(fmu, name="fresh")
    st = fresh.s.deSerializeFMUstate(data)
    fresh.s.setFMUstate(st)
    fresh.s.freeFMUstate(st)
    fresh.t = t_saved
    assert bits(run(fresh, 80, change_at=30)) == bits(ref)
    fresh.free()


def corrupt(data, kind):
    b = bytearray(data)
    if kind == "short":
        return bytes(b[:-1])
    if kind == "long":
        return bytes(b + b"\0")
    if kind == "version":
        b[8:12] = struct.pack("<I", 99)
        return bytes(b)
    if kind == "checksum":
        b[60] ^= 0x10
        return bytes(b)
    if kind == "magic":
        b[0:4] = b"XXXX"
        return bytes(b)
    if kind == "tiny":
        return bytes(b[:5])
    raise ValueError(kind)


@pytest.mark.parametrize(
    "kind, text",
    [
        ("short", "wrong length"),
        ("long", "wrong length"),
        ("version", "format version 99"),
        ("checksum", "checksum"),
        ("magic", "magic"),
        ("tiny", "shorter"),
    ],
)
def test_corrupted_state_bytes(fmu, slave, kind, text):
    slave.init(p_s=6.9e4)
    run(slave, 5)
    st = slave.s.getFMUstate()
    data = slave.s.serializeFMUstate(st)
    other = Slave(fmu, name="victim")
    other.init()
    with pytest.raises(FMICallException) as e:
        other.s.deSerializeFMUstate(corrupt(data, kind))
    assert e.value.status == ERROR
    assert "invalid serialized FMU state" in other.last_error() and text in other.last_error(), other.last_error()
    # the state it had is untouched; a good state rescues it from the error state
    assert other.real("p_s") == 0.0
    good = other.s.deSerializeFMUstate(data)
    other.s.setFMUstate(good)
    assert other.real("p_s") == 6.9e4
    other.free()


# ---- derivatives -------------------------------------------------------------------------------


def test_input_derivatives_interpolate_inputs(slave):
    slave.init()
    slave.s.setRealInputDerivatives([slave.fmu.vr["p_s"]], [1], [1e6])
    slave.step(0.1)
    assert slave.real("p_s") == pytest.approx(1e5, rel=1e-12)
    assert slave.real("v") > 0.0


def test_input_derivative_errors(slave):
    slave.init()
    for vr_name, order, value, text in [
        ("p_s", 2, 1.0, "order 2"),
        ("p_s", 0, 1.0, "order 0"),
        ("M", 1, 1.0, "not an input"),
        ("x", 1, 1.0, "not an input"),
        ("p_s", 1, float("nan"), "derivative of p_s"),
    ]:
        with pytest.raises(FMICallException):
            slave.s.setRealInputDerivatives([slave.fmu.vr[vr_name]], [order], [value])
        assert text in slave.last_error(), slave.last_error()
        slave.s.reset()
        slave.init()


def test_output_derivatives(slave):
    slave.init(p_s=6.9e4)
    run(slave, 10)
    vrs = slave.vrs(["x", "v", "p1"])
    der = slave.s.getRealOutputDerivatives(vrs, [1, 1, 1])
    assert der[0] == slave.real("v")
    assert der[1] == pytest.approx(slave.real("a"), rel=1e-12)
    # finite-difference check of dv/dt over a short step
    v0 = slave.real("v")
    slave.step(1e-6)
    assert (slave.real("v") - v0) / 1e-6 == pytest.approx(der[1], rel=1e-3)
    with pytest.raises(FMICallException):
        slave.s.getRealOutputDerivatives(vrs[:1], [2])
    assert "order 2" in slave.last_error()
    slave.s.reset()
    slave.init()
    with pytest.raises(FMICallException):
        slave.s.getRealOutputDerivatives([slave.fmu.vr["p_s"]], [1])
    assert "not an output" in slave.last_error()


# ---- several instances -------------------------------------------------------------------------


def test_two_instances_at_once_are_independent(fmu):
    a = Slave(fmu, name="A")
    b = Slave(fmu, name="B")
    a.init(p_s=6.9e4)
    b.init(p_s=3e4, F0=5.0)
    ra, rb = [], []
    for _ in range(50):
        a.step(2e-3)
        b.step(2e-3)
        ra.append(a.real(*OUTPUTS))
        rb.append(b.real(*OUTPUTS))
    c = Slave(fmu, name="C")
    c.init(p_s=6.9e4)
    assert bits(run(c, 50)) == bits(ra)
    assert ra != rb
    for s in (a, b, c):
        s.free()


def test_instances_in_threads(fmu):
    """Four instances simulated in four threads at once; the helper serializes only fmpy's
    loading, which changes the working directory (unserialized, about 1 run in 13 left the
    process in an extracted folder, deleted later: every later test failed on os.getcwd())."""
    cwd = os.getcwd()
    results = {}

    def work(k):
        s = Slave(fmu, name=f"T{k}", logging=False)
        s.init(p_s=4e4 + 1e4 * k)
        results[k] = run(s, 100)
        s.free()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert os.getcwd() == cwd
    s = Slave(fmu, name="T-ref", logging=False)
    s.init(p_s=6e4)
    assert bits(run(s, 100)) == bits(results[2])
    s.free()


# ---- logging -------------------------------------------------------------------------------------


def test_event_messages(slave):
    slave.init()
    slave.set(p_s=6.9e4)  # breaks away at once
    ev = slave.messages("logEvents")
    assert len(ev) == 1 and "mode 0 -> 1" in ev[0][4] and "t = 0 s" in ev[0][4], ev
    run(slave, 10, h=5e-3)     # slide for 50 ms, then take the supply away: it slows and sticks
    slave.set(p_s=0.0)
    run(slave, 200, h=5e-3)
    texts = [m[4] for m in slave.messages("logEvents")]
    assert any("velocity zero crossing" in t and "mode 1 -> 0" in t for t in texts), texts


def test_same_instant_input_changes_redecide_the_mode(slave):
    """A breakaway decided at t and taken back at the same t (nothing has moved yet) leaves the
    piston stuck, as if it never happened; the mode follows the inputs that are set."""
    slave.init()
    mode = slave.fmu.vr["mode"]
    slave.set(p_s=6.9e4)
    assert slave.s.getInteger([mode]) == [1]
    slave.set(p_s=0.0)
    assert slave.s.getInteger([mode]) == [0]
    rows = run(slave, 50, h=2e-3)
    assert all(list(r[:3]) == [0.0, 0.0, 0.0] for r in rows), rows[:3]      # x, v, a
    texts = [m[4] for m in slave.messages("logEvents")]
    assert [t.split(": ", 1)[1].split(",")[0] for t in texts] == [
        "mode re-decided after an input or parameter change: mode 0 -> 1",
        "mode re-decided after an input or parameter change: mode 1 -> 0"], texts


def test_log_all_and_category_switches(slave):
    slave.init()
    assert any(m[4].startswith("fmi2ExitInitializationMode(") for m in slave.messages("logAll"))
    from ctypes import c_char_p

    cats = (c_char_p * 1)(b"logStatusError")
    slave.s.fmi2SetDebugLogging(slave.s.component, 0, 0, None)  # everything off
    slave.s.fmi2SetDebugLogging(slave.s.component, 1, 1, cats)  # only errors
    n = len(slave.messages())
    slave.set(p_s=6.9e4)
    run(slave, 10)
    assert len(slave.messages()) == n, "events and logAll are off"
    with pytest.raises(FMICallException):
        slave.s.setReal([424242], [0.0])
    new = slave.messages()[n:]
    assert [m[3] for m in new] == ["logStatusError"] and new[0][2] == ERROR


def test_logging_off_is_silent(fmu):
    s = Slave(fmu, name="quiet", logging=False)
    s.init(p_s=6.9e4)
    run(s, 5)
    with pytest.raises(FMICallException):
        s.s.doStep(123.0, 1e-3)
    assert s.messages() == []
    s.free()


def test_vacuum_warning(slave):
    slave.init(p_s=-4e5)
    assert slave.step(1e-3) == WARNING
    w = slave.messages("logStatusWarning")
    assert len(w) == 1 and w[0][2] == WARNING and "below absolute vacuum" in w[0][4]
    assert slave.s.getStatus(fmi2DoStepStatus) == WARNING
    assert slave.step(1e-3) == WARNING
    assert len(slave.messages("logStatusWarning")) == 2, "one warning per step"
