#!/usr/bin/env python3
"""Reference numbers for base motion (issue 23): the cart with a pendulum on a
horizontally driven base, tests/fixtures/base_motion/pendulum_cart.sdm, derived with
SymPy independently of symdyn.

The model's T, V and D are written out here from the .sdm text with the base displacement
ub(t) a function of time; Lagrange's equations d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = 0
are formed in full (nonlinear), and each matrix of
M q̈ + C q̇ + K q + G = E0 u + E1 u̇ + E2 ü is read off as a derivative of the equations'
residual at q = q̇ = q̈ = u = u̇ = ü = 0. Then the frequency response from ub to x and th,
H(jω) = (K + jω C − ω² M)⁻¹ (E0 + jω E1 − ω² E2), at a few ω. Everything is printed to
the shortest decimal that reads back to the same f64 (17 significant digits at
most), as the constants in model-dsl/tests/derivation/base_motion.rs
(`PENDULUM_MATRICES`, `PENDULUM_FRF`) hold them.

    python3 tools/base_motion_references.py
"""

import sympy as sp

t = sp.Symbol("t")
R = sp.Rational
values = {
    "mc": R("3.0"), "mp": R("0.7"), "l": R("0.45"), "Ip": R("0.02"), "k": R(800),
    "c": R("6.0"), "kt": R(40), "ct": R("0.3"), "th0": R("0.35"), "g": R("9.81"),
}
p = {name: sp.Symbol(name) for name in values}
x, th, ub = (sp.Function(n)(t) for n in ("x", "th", "ub"))
q = [x, th]

phi = p["th0"] + th
vx = ub.diff(t) + x.diff(t) + p["l"] * sp.cos(phi) * th.diff(t)
vy = p["l"] * sp.sin(phi) * th.diff(t)
T = (R(1, 2) * p["mc"] * (ub.diff(t) + x.diff(t)) ** 2
     + R(1, 2) * p["mp"] * (vx**2 + vy**2) + R(1, 2) * p["Ip"] * th.diff(t) ** 2)
V = R(1, 2) * p["k"] * x**2 + R(1, 2) * p["kt"] * th**2 - p["mp"] * p["g"] * p["l"] * sp.cos(phi)
D = R(1, 2) * p["c"] * x.diff(t) ** 2 + R(1, 2) * p["ct"] * th.diff(t) ** 2

eqs = [sp.diff(T.diff(qi.diff(t)), t) - T.diff(qi) + V.diff(qi) + D.diff(qi.diff(t)) for qi in q]

# Every function of time and its derivatives replaced by plain symbols, deepest first.
names = {}
for f, label in [(x, "x"), (th, "th"), (ub, "ub")]:
    for order in (2, 1, 0):
        names[f.diff(t, order) if order else f] = sp.Symbol(f"{label}_{order}")
residual = [e.subs(names) for e in eqs]
zero = {s: 0 for s in names.values()}


def coefficient(eq, var):
    return sp.diff(eq, var).subs(zero)


def sym(label, order):
    return sp.Symbol(f"{label}_{order}")


mats = {
    "M": [[coefficient(e, sym(c, 2)) for c in ("x", "th")] for e in residual],
    "C": [[coefficient(e, sym(c, 1)) for c in ("x", "th")] for e in residual],
    "K": [[coefficient(e, sym(c, 0)) for c in ("x", "th")] for e in residual],
    "E0": [[-coefficient(e, sym("ub", 0))] for e in residual],
    "E1": [[-coefficient(e, sym("ub", 1))] for e in residual],
    "E2": [[-coefficient(e, sym("ub", 2))] for e in residual],
    "G": [[e.subs(zero)] for e in residual],
}
at = {p[n]: v for n, v in values.items()}
num = {k: sp.Matrix(v).subs(at) for k, v in mats.items()}

print("// M, C, K, E0, E1, E2, G of pendulum_cart.sdm (row-major)")
for k in ("M", "C", "K", "E0", "E1", "E2", "G"):
    entries = ", ".join(repr(float(sp.N(e, 30))) for e in num[k])
    print(f"(\"{k}\", &[{entries}]),")
print("// H(jω) from ub to [x, th]: (ω, Re x, Im x, Re th, Im th)")
for w in (R(1), R(7), R(15), R(40)):
    s = sp.I * w
    Z = num["K"] + s * num["C"] + s**2 * num["M"]
    F = num["E0"] + s * num["E1"] + s**2 * num["E2"]
    H = Z.LUsolve(F)
    hx, hth = (sp.N(h, 30) for h in H)
    parts = [float(w), sp.re(hx), sp.im(hx), sp.re(hth), sp.im(hth)]
    print("[" + ", ".join(repr(float(x)) for x in parts) + "],")
