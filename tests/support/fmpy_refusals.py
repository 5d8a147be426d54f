"""Sets parameter values through FMPy's FMI 2.0 wrapper, as tests/exports/fmu.rs asks (a
JSON spec in argv[1]: the FMU and a list of [name, value]), and prints JSON: for each
value, in a fresh Model Exchange instance, the status fmi2SetReal returned, the messages
the FMU logged, and the derivatives after it (null if fmi2GetDerivatives failed)."""
import json
import sys
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Model,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    free,
)
from fmpy.logging import addLoggerProxy

spec = json.load(open(sys.argv[1]))
md = read_model_description(spec["fmu"])
unzipped = extract(spec["fmu"])
vr = {v.name: v.valueReference for v in md.modelVariables}
n = md.numberOfContinuousStates
log = []


def logger(env, name, status, category, message):
    log.append([status, message.decode("utf-8", "replace")])


callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(logger)
callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(byref(callbacks))


def status_of(call):
    try:
        call()
        return 0
    except FMICallException as e:
        return e.status


out = []
for name, value in spec["values"]:
    log.clear()
    fmu = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="refusals",
    )
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    status = status_of(lambda: fmu.setReal([vr[name]], [value]))
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    dx = (fmi2Real * n)()
    got = status_of(lambda: fmu.getDerivatives(dx, n))
    out.append(
        {
            "status": status,
            "log": list(log),
            "derivatives": list(dx) if got == 0 else None,
            "value": fmu.getReal([vr[name]])[0],
        }
    )
    fmu.terminate()
    fmu.freeInstance()
print(json.dumps(out))
