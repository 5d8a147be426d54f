"""Probes an FMU's FMI calls through FMPy as tests/exports/fmu.rs asks (a JSON spec in
argv[1]) and prints JSON: validate_fmu's problems and, for each interface (Model
Exchange, Co-Simulation) of the FMU's FMI version (2.0 or 3.0):
  - "jacobian": the directional derivatives of [derivatives; outputs] by [states; inputs]
    (one unit seed per known), after initialization;
  - "adjoint" (FMI 3.0): the adjoint derivatives, one unit seed e_i per unknown: row i is
    J^T e_i, so the rows are J's again;
  - "changed": the directional derivatives again after the parameter spec["change"] is
    set through FMI in event mode (Model Exchange) or step mode (Co-Simulation);
  - "state" (Co-Simulation): y after 20 steps of an input taken on from an FMU state at
    step 10, three ways: straight on, after SetFMUState back to it, and after it was
    serialized, freed, deserialized and set.
"""
import json
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.validation import validate_fmu

spec = json.load(open(sys.argv[1]))
path = spec["fmu"]
md = read_model_description(path)
fmi3 = md.fmiVersion.startswith("3")
vr = {v.name: v.valueReference for v in md.modelVariables}
states = [vr["x[%s]" % s] for s in spec["states"]]
derivatives = [vr["der(x[%s])" % s] for s in spec["states"]]
outputs = [vr[s] for s in spec["states"]]
inputs = [vr[u] for u in spec["inputs"]]
unknowns = derivatives + outputs
knowns = states + inputs
unzipdir = extract(path)


def instance(kind):
    if fmi3:
        from fmpy.fmi3 import FMU3Model, FMU3Slave

        cls = FMU3Model if kind == "ModelExchange" else FMU3Slave
    else:
        from fmpy.fmi2 import FMU2Model, FMU2Slave

        cls = FMU2Model if kind == "ModelExchange" else FMU2Slave
    fmu = cls(
        guid=md.instantiationToken if fmi3 else md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=getattr(md, "modelExchange" if kind == "ModelExchange" else "coSimulation").modelIdentifier,
        instanceName="probe",
    )
    fmu.instantiate()
    if fmi3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu


def set_values(fmu, refs, values):
    (fmu.setFloat64 if fmi3 else fmu.setReal)(refs, values)


def get_values(fmu, refs):
    return list((fmu.getFloat64 if fmi3 else fmu.getReal)(refs))


def jacobian(fmu):
    cols = []
    for j in range(len(knowns)):
        seed = [1.0 if k == j else 0.0 for k in range(len(knowns))]
        cols.append(list(fmu.getDirectionalDerivative(unknowns, knowns, seed)))
    return [[cols[j][i] for j in range(len(knowns))] for i in range(len(unknowns))]


def adjoint(fmu):
    rows = []
    for i in range(len(unknowns)):
        seed = [1.0 if k == i else 0.0 for k in range(len(unknowns))]
        rows.append(list(fmu.getAdjointDerivative(unknowns, knowns, seed, nSensitivity=len(knowns))))
    return rows


def steps(fmu, u, k0, k1, h=2e-3):
    ys = []
    for k in range(k0, k1):
        set_values(fmu, inputs, u[k])
        fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        ys.append(get_values(fmu, outputs))
    return ys


def state_round_trip(fmu):
    u = [[0.01 * ((k + j) % 3) for j in range(len(inputs))] for k in range(30)]
    steps(fmu, u, 0, 10)
    state = fmu.getFMUState()
    straight = steps(fmu, u, 10, 30)
    fmu.setFMUState(state)
    replayed = steps(fmu, u, 10, 30)
    fmu.setFMUState(state)
    data = fmu.serializeFMUState(state)
    fmu.freeFMUState(state)
    steps(fmu, u, 10, 15)
    restored = fmu.deserializeFMUState(data)
    fmu.setFMUState(restored)
    deserialized = steps(fmu, u, 10, 30)
    fmu.freeFMUState(restored)
    return {"straight": straight, "replayed": replayed, "deserialized": deserialized, "bytes": len(data)}


out = {"problems": validate_fmu(path), "version": md.fmiVersion}
name, value = spec["change"]
for kind in ["ModelExchange", "CoSimulation"]:
    fmu = instance(kind)
    run = {"jacobian": jacobian(fmu)}
    if fmi3:
        run["adjoint"] = adjoint(fmu)
    if kind == "CoSimulation":
        run["state"] = state_round_trip(fmu)
    set_values(fmu, [vr[name]], [value])
    run["changed"] = jacobian(fmu)
    fmu.terminate()
    fmu.freeInstance()
    out[kind] = run
shutil.rmtree(unzipdir, ignore_errors=True)
print(json.dumps(out))
