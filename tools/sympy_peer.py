#!/usr/bin/env python3
"""symdyn against SymPy on the n-link pendulum on a cart (issue 24, goal 4).

Usage: tools/sympy_peer.py [--symdyn PATH] [--runs R] N [N ...]

For each N it writes the model of tools/pendulum_model.py, then derives the linearized
equations M q'' + K q = E0 u twice:

- with SymPy, as one does by hand: positions X_i = x + l*sum sin(th_j),
  Y_i = -l*sum cos(th_j), T and V, the Euler-Lagrange equations d/dt dL/dq' - dL/dq = Q
  (Q_x = F; q, q', q'' symbols, d/dt by the chain rule), then the Jacobians in q'', q
  and F at zero;
- with symdyn: `symdyn derive MODEL --format json` (a separate process, start-up
  included; the minimum of R runs, default 3).

Times are CPU seconds (user + system: this process's for SymPy, the child's for symdyn),
not wall time, so that a loaded machine moves them little. SymPy's first derivation in a
process also pays its caches' warm-up (about 5 s here), so a throwaway n = 1 runs first.

It checks that M, K and E0 agree numerically at the model's parameter values (to 1e-9,
relative to the largest entry), prints both times, and exits with 1 on a disagreement.
SymPy's time grows fast (about 15 s at N = 5 and over two minutes at N = 10 here).
Needs sympy (requirements-ci.txt) and a built symdyn (default target/release/symdyn).
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import sympy as sp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pendulum_model import pendulum  # noqa: E402

# The defaults of tools/pendulum_model.py.
VALUES = {"mc": 1.0, "l": 0.5, "g": 9.81, "m": 0.1}


def sympy_linearized(n: int):
    """(M, K, E0) from SymPy's Euler-Lagrange equations, linearized at zero."""
    mc, l, g, m, force = sp.symbols("mc l g m F")
    q = sp.symbols(f"q0:{n + 1}")  # x, th1..thn
    qd = sp.symbols(f"qd0:{n + 1}")
    qdd = sp.symbols(f"qdd0:{n + 1}")

    def dt(e):
        """The total time derivative, by the chain rule."""
        return sum(sp.diff(e, a) * b for a, b in zip(q + qd, qd + qdd))

    big_x, big_y = q[0], sp.Integer(0)
    kinetic = sp.Rational(1, 2) * mc * qd[0] ** 2
    potential = sp.Integer(0)
    for i in range(1, n + 1):
        big_x = big_x + l * sp.sin(q[i])
        big_y = big_y - l * sp.cos(q[i])
        kinetic += sp.Rational(1, 2) * m * (dt(big_x) ** 2 + dt(big_y) ** 2)
        potential += m * g * big_y
    lagrangian = kinetic - potential
    forces = [force] + [0] * n
    eqs = sp.Matrix(
        [dt(sp.diff(lagrangian, b)) - sp.diff(lagrangian, a) - f for a, b, f in zip(q, qd, forces)]
    )
    at_zero = {s: 0 for s in q + qd + qdd}
    mass = eqs.jacobian(qdd).subs(at_zero)
    stiffness = eqs.jacobian(q).subs(at_zero)
    input_stiffness = -eqs.jacobian([force]).subs(at_zero)
    return mass, stiffness, input_stiffness


def numeric(mat, values):
    subs = {sp.Symbol(k): v for k, v in values.items()}
    return [[float(sp.N(e.subs(subs))) for e in row] for row in mat.tolist()]


def symdyn_linearized(symdyn: str, model: str, runs: int):
    """(M, K, E0, best wall time) from `symdyn derive --format json`."""
    best = float("inf")
    out = None
    for _ in range(runs):
        start = children_cpu()
        out = subprocess.run(
            [symdyn, "derive", model, "--format", "json"],
            check=True, capture_output=True, text=True,
        ).stdout
        best = min(best, children_cpu() - start)
    d = json.loads(out)
    mats = d["matrices"]
    return mats["M"]["numeric"], mats["K"]["numeric"], mats["E0"]["numeric"], d["parameters"], best


def children_cpu() -> float:
    """User + system CPU seconds of the finished child processes."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def max_rel_diff(a, b):
    scale = max(1.0, max(abs(v) for row in a for v in row))
    return max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb)) / scale


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--symdyn", default="target/release/symdyn")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("n", type=int, nargs="+")
    args = ap.parse_args()
    ok = True
    print(f"{'n':>4} {'sympy cpu s':>12} {'symdyn cpu s':>13} {'ratio':>8}  max rel. diff (M, K, E0)")
    sympy_linearized(1)  # warm SymPy's caches (see the module docs)
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.n:
            model = os.path.join(tmp, f"pendulum_{n}.sdm")
            with open(model, "w") as f:
                f.write(pendulum(n))
            start = time.process_time()
            mass, stiffness, e0 = sympy_linearized(n)
            sympy_time = time.process_time() - start
            m_s, k_s, e0_s, params, symdyn_time = symdyn_linearized(args.symdyn, model, args.runs)
            assert params == VALUES, params
            diffs = [
                max_rel_diff(numeric(mass, VALUES), m_s),
                max_rel_diff(numeric(stiffness, VALUES), k_s),
                max_rel_diff(numeric(e0, VALUES), e0_s),
            ]
            agree = all(d <= 1e-9 for d in diffs)
            ok &= agree
            print(
                f"{n:>4} {sympy_time:>12.3f} {symdyn_time:>13.4f} "
                f"{sympy_time / max(symdyn_time, 1e-4):>8.0f}  "
                + ", ".join(f"{d:.1e}" for d in diffs)
                + ("" if agree else "  DISAGREE"),
                flush=True,
            )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
