"""Runs FMPy on an FMU as tests/fmu.rs asks (a JSON spec in argv[1]) and prints JSON:
fmpy.validation.validate_fmu's problems, and for each run the recorded outputs."""
import json
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

spec = json.load(open(sys.argv[1]))
out = {"problems": validate_fmu(spec["fmu"]), "runs": []}
names = spec["inputs"]
for run in spec["runs"]:
    t = np.array(run["time"])
    u = np.array(run["u"]).reshape(len(t), len(names))
    if run["held"]:
        # Each sample held until the next one: a step at every sample time, which FMPy
        # handles as an input event (it stops the integrator there).
        t = np.repeat(t, 2)[1:]
        u = np.repeat(u, 2, axis=0)[:-1]
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    signals["time"] = t
    for j, n in enumerate(names):
        signals[n] = u[:, j]
    r = simulate_fmu(
        spec["fmu"],
        fmi_type=run["type"],
        start_time=0.0,
        stop_time=float(t[-1]),
        output_interval=run["interval"],
        relative_tolerance=run["rtol"],
        record_events=False,
        input=signals,
        output=spec["outputs"],
        start_values=run["start_values"],
    )
    out["runs"].append({"time": r["time"].tolist(), "y": [r[n].tolist() for n in spec["outputs"]]})
print(json.dumps(out))
