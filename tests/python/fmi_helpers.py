"""Helpers for the pytest modules: locate the FMU (``fmu_path``), extract it once (``Fmu``, the
``fmu`` fixture of conftest.py) and drive it through fmpy's low-level FMU2Slave (``Slave``)."""

import pathlib
import shutil
import tempfile
import threading
from ctypes import byref

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free

import fmu_traces as ft

OK, WARNING = 0, 1


def fmu_path() -> pathlib.Path:
    """The FMU under test, found as by every other test (fmu_traces: HA_FMU, else
    target/fmu/HydraulicActuator.fmu); a missing FMU fails the test, it is not skipped."""
    try:
        return ft.require_fmu()
    except ft.FmuMissing as exc:
        pytest.fail(str(exc), pytrace=False)


def _record(env, instance_name, status, category, message):
    """The logger callback an instance must have; logging is off, and what the FMU logs is
    tested in Rust (tests/fmi_c_api.rs)."""


_LOGGER = fmi2CallbackLoggerTYPE(_record)
_ALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


class Fmu:
    """The extracted FMU and its model description, shared by a test session."""

    def __init__(self, path):
        self.path = path
        self.md = read_model_description(str(path))
        self.dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix="fmi_api_"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


_LOAD_LOCK = threading.Lock()


class Slave:
    """One Co-Simulation instance through fmpy's FMU2Slave, logging off, with its current time
    ``t`` for ``step``. Calls that fail raise fmpy's FMICallException."""

    def __init__(self, fmu: Fmu, name="inst"):
        self.fmu = fmu
        # fmpy's loader is not thread-safe: it changes the process's working directory to the
        # binaries folder and back around dlopen, so two threads constructing at once can leave
        # the process in an extracted folder that is deleted later (every os.getcwd() after that
        # fails). The FMU's own calls run concurrently; only the loading is serialized.
        with _LOAD_LOCK:
            self.s = FMU2Slave(
                guid=fmu.md.guid,
                unzipDirectory=fmu.dir,
                modelIdentifier=fmu.md.coSimulation.modelIdentifier,
                instanceName=name,
            )
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _LOGGER
        self.callbacks.allocateMemory = _ALLOC
        self.callbacks.freeMemory = _FREE
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self.callbacks))
        self.s.instantiate(callbacks=self.callbacks, loggingOn=False)
        self.t = 0.0

    def vrs(self, names):
        return [self.fmu.vr[n] for n in names]

    def init(self, start=0.0, stop=None, **reals):
        self.s.setupExperiment(startTime=start, stopTime=stop)
        self.s.enterInitializationMode()
        if reals:
            self.s.setReal(self.vrs(reals), list(reals.values()))
        self.s.exitInitializationMode()
        self.t = start

    def real(self, *names):
        vals = self.s.getReal(self.vrs(names))
        return vals[0] if len(names) == 1 else vals

    def step(self, h):
        """fmi2DoStep with the status returned (fmpy's doStep drops it); advances self.t."""
        status = self.s.fmi2DoStep(self.s.component, self.t, h, 1)
        self.t += h
        return status

    def free(self):
        self.s.freeInstance()
