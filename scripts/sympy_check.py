#!/usr/bin/env python3
"""Independent check of `symdyn derive models/shallot_planter.sdm --format json` with SymPy.

Builds T, V, D of the spec (docs/shallot-planter.md) in SymPy, applies the full
Euler–Lagrange equations, linearizes them by Jacobians at q = q' = u = u' = 0, and compares
M, C, K, E0, E1, G and the state-space A, B, D with symdyn's JSON (relative 1e-9), plus the
symbolic K[zt, zt].

    cargo run --release -- derive models/shallot_planter.sdm --format json > /tmp/p.json
    python3 scripts/sympy_check.py /tmp/p.json
"""
import json
import sys

import sympy as sp

P = dict(m1=1370, m2=320, mt=13.4, Ix1=559.12, Iy1=1209.85, Ix2=68.68, Iy2=98.54, Iz3=10.37,
         l1=0.85, l2=0.6, w1=1.2, w2=1.0, kwf=30e3, kwr=45e3, cwf=1.5e3, cwr=2.0e3, kw2=12e3,
         cw2=0.6e3, kcz=20e3, ccz=1.0e3, kcp=15e3, ccp=0.6e3, kcr=10e3, ccr=0.5e3, kcy=4e3,
         ccy=60, klink=15e3, clink=300, kc=16.03e3, kphi=1262.53e3, n=0.7, b=0.06, A=0.012,
         s0=0.03, csoil=400, g=9.81)
S = {k: sp.Symbol(k, positive=True) for k in P}
t = sp.Symbol("t")
qn = ["z1", "phi1", "theta1", "z2", "phi2", "theta2", "zt", "psi3"]
q = [sp.Function(x)(t) for x in qn]
u = [sp.Function(f"q{k}")(t) for k in range(1, 11)]
z1, phi1, theta1, z2, phi2, theta2, zt, psi3 = q
s = S
T = sp.Rational(1, 2) * (s["m1"] * z1.diff(t)**2 + s["Ix1"] * phi1.diff(t)**2 + s["Iy1"] * theta1.diff(t)**2
                         + s["m2"] * z2.diff(t)**2 + s["Ix2"] * phi2.diff(t)**2 + s["Iy2"] * theta2.diff(t)**2
                         + s["mt"] * zt.diff(t)**2 + s["Iz3"] * psi3.diff(t)**2)
wheels = [(0, z1, phi1, theta1, "l1", 1, "w1", 1, "kwf", "cwf"), (1, z1, phi1, theta1, "l1", 1, "w1", -1, "kwf", "cwf"),
          (2, z1, phi1, theta1, "l1", -1, "w1", 1, "kwr", "cwr"), (3, z1, phi1, theta1, "l1", -1, "w1", -1, "kwr", "cwr"),
          (4, z2, phi2, theta2, "l2", 1, "w2", 1, "kw2", "cw2"), (5, z2, phi2, theta2, "l2", 1, "w2", -1, "kw2", "cw2"),
          (6, z2, phi2, theta2, "l2", -1, "w2", 1, "kw2", "cw2"), (7, z2, phi2, theta2, "l2", -1, "w2", -1, "kw2", "cw2")]
V = s["g"] * (s["m1"] * z1 + s["m2"] * z2 + s["mt"] * zt)
D = 0
for k, z, ph, th, a, sa, w, sw, kk, cc in wheels:
    delta = z + sa * s[a] * ph + sw * s[w] / 2 * th - u[k]
    V += s[kk] * delta**2 / 2
    D += s[cc] * delta.diff(t)**2 / 2
V += (s["kcz"] * (z1 - z2)**2 + s["kcp"] * (phi1 - phi2)**2 + s["kcr"] * (theta1 - theta2)**2
      + s["kcy"] * psi3**2 + s["klink"] * (zt - z2)**2) / 2
sink = s["s0"] + u[8] - zt
V += s["A"] * (s["kc"] / s["b"] + s["kphi"]) * sink**(s["n"] + 1) / (s["n"] + 1)
D += (s["ccz"] * (z1 - z2).diff(t)**2 + s["ccp"] * (phi1 - phi2).diff(t)**2 + s["ccr"] * (theta1 - theta2).diff(t)**2
      + s["ccy"] * psi3.diff(t)**2 + s["clink"] * (zt - z2).diff(t)**2 + s["csoil"] * (zt - u[8]).diff(t)**2) / 2
Q = [0] * 7 + [u[9]]

L = T - V
eqs = [sp.diff(L.diff(qi.diff(t)), t) - L.diff(qi) + D.diff(qi.diff(t)) - Qi for qi, Qi in zip(q, Q)]
# Replace functions by plain symbols, then linearize at zero.
qs = sp.symbols("Q0:8"); qd = sp.symbols("QD0:8"); qdd = sp.symbols("QDD0:8")
us = sp.symbols("U0:10"); ud = sp.symbols("UD0:10")
rep = {}
for i, qi in enumerate(q):
    rep[qi.diff(t, 2)] = qdd[i]; rep[qi.diff(t)] = qd[i]; rep[qi] = qs[i]
for k, uk in enumerate(u):
    rep[uk.diff(t)] = ud[k]; rep[uk] = us[k]
eqs = [e.subs(rep) for e in eqs]
zero = {x: 0 for x in (*qs, *qd, *qdd, *us, *ud)}
jac = lambda vars_: sp.Matrix([[sp.diff(e, v).subs(zero) for v in vars_] for e in eqs])
M, C, K = jac(qdd), jac(qd), jac(qs)
E0, E1 = -jac(us), -jac(ud)
G = sp.Matrix([e.subs(zero) for e in eqs])
kzz = sp.simplify(K[6, 6] - (s["klink"] + s["n"] * s["A"] * (s["kc"] / s["b"] + s["kphi"]) * s["s0"]**(s["n"] - 1)))
assert kzz == 0, f"K[zt, zt] differs symbolically: {kzz}"

num = {s[k]: v for k, v in P.items()}
def numeric(m):
    return [[float(x.subs(num)) for x in row] for row in m.tolist()]

ours = json.load(open(sys.argv[1]))
worst = 0.0
def compare(name, a, b):
    global worst
    scale = max(abs(x) for row in b for x in row) or 1.0
    err = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb)) / scale
    worst = max(worst, err)
    print(f"{name:3} relative error {err:.2e}")
    assert err < 1e-9, name

for name, m in [("M", M), ("C", C), ("K", K), ("E0", E0), ("E1", E1)]:
    compare(name, ours["matrices"][name]["numeric"], numeric(m))
compare("G", [[x] for x in ours["matrices"]["G"]["numeric"]], numeric(G))
import numpy as np  # noqa: E402  (after SymPy: state space from SymPy's numbers)
Mn, Cn, Kn, E0n, E1n = (np.array(numeric(x)) for x in (M, C, K, E0, E1))
Mi = np.linalg.inv(Mn)
A = np.block([[np.zeros((8, 8)), np.eye(8)], [-Mi @ Kn, -Mi @ Cn]])
B = np.vstack([Mi @ E1n, Mi @ (E0n - Cn @ Mi @ E1n)])
Dm = np.vstack([np.zeros((8, 10)), Mi @ E1n])
for name, m in [("A", A), ("B", B), ("D", Dm)]:
    compare(name, ours["state_space"][name], m.tolist())
eig = np.linalg.eigvals(A)
print(f"max Re(lambda) = {eig.real.max():.6f} (symdyn: {max(e['re'] for e in ours['eigenvalues']):.6f})")
print(f"all agree; worst relative error {worst:.2e}")
