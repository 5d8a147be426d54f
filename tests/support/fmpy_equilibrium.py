"""Sets parameters of an FMU built with `symdyn fmu --equilibrium` through FMPy's FMI 2.0
wrapper, as tests/exports/fmu.rs asks (a JSON spec in argv[1]: the FMU, the names of the
parameters holding q*, a state x and runs of [[name, value], ...]), and prints JSON: for
each run, in a fresh Model Exchange instance set in event mode (after initialization, a
tunable change), the status of each fmi2SetReal, the messages the FMU logged, q* as the
FMU reports it, the derivatives at the state x, and the directional derivatives of the
derivatives by the states (column j: seed e_j); then validate_fmu's problems."""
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
from fmpy.validation import validate_fmu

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


out = {"problems": validate_fmu(spec["fmu"]), "runs": []}
held = [vr[name] for name in spec["held"]]
for run in spec["runs"]:
    log.clear()
    fmu = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="equilibrium",
    )
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    before = fmu.getReal(held)
    statuses = [status_of(lambda: fmu.setReal([vr[name]], [value])) for name, value in run]
    fmu.enterContinuousTimeMode()
    fmu.setContinuousStates((fmi2Real * n)(*spec["x"]), n)
    dx = (fmi2Real * n)()
    got = status_of(lambda: fmu.getDerivatives(dx, n))
    states = [v.valueReference for v in md.modelVariables if v.name.startswith("x[")]
    ders = [vr["der(%s)" % v.name] for v in md.modelVariables if v.name.startswith("x[")]
    columns = [
        fmu.getDirectionalDerivative(ders, states, [1.0 if k == j else 0.0 for k in range(n)])
        for j in range(n)
    ]
    out["runs"].append(
        {
            "statuses": statuses,
            "log": list(log),
            "before": before,
            "held": fmu.getReal(held),
            "derivatives": list(dx) if got == 0 else None,
            "jacobian": [[columns[j][i] for j in range(n)] for i in range(n)],
        }
    )
    fmu.terminate()
    fmu.freeInstance()
print(json.dumps(out))
