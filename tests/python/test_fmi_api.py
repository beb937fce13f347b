"""The FMU as fmpy sees it: fmpy's validation, the capabilities it reads from the model
description, and several instances in threads through fmpy's low-level FMU2Slave.

The behaviour of the C API itself (state machine, argument checks, logging, FMU states,
derivatives) is tested in Rust: src/fmi/ and tests/fmi_c_api.rs.

Build the FMU with `cargo xtask fmu` (HA_FMU=path overrides its location)."""

import os
import struct
import threading

from fmpy.validation import validate_fmu

from fmi_helpers import OK, WARNING, Slave

OUTPUTS = ["x", "v", "a", "p1", "p2", "q1", "q2", "q_L", "F_T", "F_e", "F_s", "F_p"]


def run(s, n, h=2e-3):
    rows = []
    for _ in range(n):
        assert s.step(h) in (OK, WARNING)
        rows.append(s.real(*OUTPUTS))
    return rows


def bits(rows):
    return [[struct.pack("<d", x) for x in r] for r in rows]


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


def test_instances_in_threads(fmu):
    """Four instances simulated in four threads at once; the helper serializes only fmpy's
    loading, which changes the working directory (unserialized, about 1 run in 13 left the
    process in an extracted folder, deleted later: every later test failed on os.getcwd())."""
    cwd = os.getcwd()
    results = {}

    def work(k):
        s = Slave(fmu, name=f"T{k}")
        s.init(p_s=4e4 + 1e4 * k)
        results[k] = run(s, 100)
        s.free()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert os.getcwd() == cwd
    s = Slave(fmu, name="T-ref")
    s.init(p_s=6e4)
    assert bits(run(s, 100)) == bits(results[2])
    s.free()
