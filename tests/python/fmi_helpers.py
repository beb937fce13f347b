"""Helpers for tests/python/test_fmi_api.py: locate the FMU, drive it through fmpy's low-level
FMU2Slave and capture the messages of its logger callback."""

import pathlib
import shutil
import tempfile
import threading
from ctypes import byref, c_void_p, cast

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free

import fmu_traces as ft

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4


def fmu_path() -> pathlib.Path:
    """The FMU under test, found as by every other test (fmu_traces: HA_FMU, else
    target/fmu/HydraulicActuator.fmu); a missing FMU fails the test, it is not skipped."""
    try:
        return ft.require_fmu()
    except ft.FmuMissing as exc:
        pytest.fail(str(exc), pytrace=False)


# One process-wide record: fmpy's logger proxy (which formats the variadic "%s" message) keeps a
# single target function, so every instance logs into this list, tagged with its instance name
# and componentEnvironment.
MESSAGES = []


def _record(env, instance_name, status, category, message):
    MESSAGES.append(
        (
            env,
            instance_name.decode() if instance_name else None,
            status,
            category.decode() if category else None,
            message.decode(errors="replace") if message else None,
        )
    )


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
        self.var = {v.name: v for v in self.md.modelVariables}

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


_env_counter = [1000]
_LOAD_LOCK = threading.Lock()


class Instance:
    """One instance through fmpy (``fmpy_class``: FMU2Slave or FMU2Model) with a capturing
    logger; its componentEnvironment is a fresh number (``env``). Calls that fail raise
    FMICallException (fmpy); ``status_of`` turns that into the status code."""

    fmpy_class = None

    def __init__(self, fmu: Fmu, name="inst", logging=True, guid=None):
        self.fmu = fmu
        self.name = name
        # fmpy's loader is not thread-safe: it changes the process's working directory to the
        # binaries folder and back around dlopen, so two threads constructing at once can leave
        # the process in an extracted folder that is deleted later (every os.getcwd() after that
        # fails). The FMU's own calls run concurrently; only the loading is serialized.
        with _LOAD_LOCK:
            _env_counter[0] += 1
            self.env = _env_counter[0]
            self.s = self.fmpy_class(
                guid=guid or fmu.md.guid,
                unzipDirectory=fmu.dir,
                modelIdentifier=fmu.md.coSimulation.modelIdentifier,
                instanceName=name,
            )
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _LOGGER
        self.callbacks.allocateMemory = _ALLOC
        self.callbacks.freeMemory = _FREE
        self.callbacks.componentEnvironment = cast(self.env, c_void_p)
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self.callbacks))
        self.s.instantiate(callbacks=self.callbacks, loggingOn=logging)

    def vrs(self, names):
        return [self.fmu.vr[n] for n in names]

    def status_of(self, call, *args):
        """Run a call and return its status code (0 if fmpy did not raise)."""
        try:
            call(*args)
            return OK
        except FMICallException as e:
            return e.status

    def messages(self, category=None):
        return [m for m in MESSAGES if m[1] == self.name and (category is None or m[3] == category)]

    def last_error(self):
        errs = self.messages("logStatusError")
        return errs[-1][4] if errs else ""

    def free(self):
        self.s.freeInstance()


class Slave(Instance):
    """A Co-Simulation instance, with its current time ``t`` for ``step``."""

    fmpy_class = FMU2Slave

    def __init__(self, fmu: Fmu, name="inst", logging=True, guid=None):
        super().__init__(fmu, name, logging, guid)
        self.t = 0.0

    # ---- conveniences
    def init(self, start=0.0, stop=None, **params):
        self.s.setupExperiment(startTime=start, stopTime=stop)
        self.s.enterInitializationMode()
        self.set(**params)
        self.s.exitInitializationMode()
        self.t = start

    def set(self, **values):
        for name, x in values.items():
            v = self.fmu.var[name]
            if v.type == "Real":
                self.s.setReal([v.valueReference], [x])
            elif v.type in ("Integer", "Enumeration"):
                self.s.setInteger([v.valueReference], [int(x)])
            elif v.type == "Boolean":
                self.s.setBoolean([v.valueReference], [bool(x)])
            else:
                raise TypeError(v.type)

    def real(self, *names):
        vals = self.s.getReal(self.vrs(names))
        return vals[0] if len(names) == 1 else vals

    def step(self, h):
        """fmi2DoStep with the status returned (fmpy's doStep drops it); advances self.t."""
        status = self.s.fmi2DoStep(self.s.component, self.t, h, 1)
        self.t += h
        return status

