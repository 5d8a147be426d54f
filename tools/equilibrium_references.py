#!/usr/bin/env python3
"""30-digit static equilibria q* of the models the tests solve with `--equilibrium`.

Each model's potential V (inputs at zero) is written out here from its `.sdm` text, and
G(q) = dV/dq = 0 is solved by mpmath's Newton (`findroot`) at 40 digits with SymPy's
exact gradient and Hessian; the roots are printed to 30 significant digits, as the
constants in tests/numerics/equilibrium.rs (`REFERENCES`) hold them.

    python3 tools/equilibrium_references.py
"""

import mpmath
import sympy as sp

mpmath.mp.dps = 40
R = sp.Rational


def num(text):
    """A decimal literal, exactly."""
    return sp.Rational(text)


def hardening_spring():
    m, k1, k3, g = num("1"), num("100"), num("1e6"), num("9.81")
    x = sp.Symbol("x")
    V = -m * g * x + R(1, 2) * k1 * x**2 + R(1, 4) * k3 * x**4
    return [x], V, [0]


def hanging_carrier():
    mc, mp, L, k1, k3 = num("2"), num("0.5"), num("0.3"), num("400"), num("2e5")
    kt, th0, g = num("1.5"), num("0.6"), num("9.81")
    x, th = sp.symbols("x th")
    V = (-mc * g * x - mp * g * (x + L * sp.cos(th)) + R(1, 2) * k1 * x**2
         + R(1, 4) * k3 * x**4 + R(1, 2) * kt * (th - th0) ** 2)
    return [x, th], V, [0, 0]


def half_car():
    mb, mf, mr = num("1200"), num("40"), num("45")
    a, b = num("1.2"), num("1.5")
    kf, kr, ktf, ktr, g = num("30e3"), num("28e3"), num("200e3"), num("210e3"), num("9.81")
    z, th, zf, zr = sp.symbols("z th zf zr")
    front = z + a * sp.sin(th) - zf
    rear = z - b * sp.sin(th) - zr
    V = (g * (mb * z + mf * zf + mr * zr) + R(1, 2) * kf * front**2
         + R(1, 2) * kr * rear**2 + R(1, 2) * ktf * zf**2 + R(1, 2) * ktr * zr**2)
    return [z, th, zf, zr], V, [0, 0, 0, 0]


def pendulum():
    m, l, g, tau = num("2"), num("0.5"), num("9.81"), num("4")
    th = sp.Symbol("th")
    return [th], m * g * l * (1 - sp.cos(th)) - tau * th, [0]


def quartic():
    m, g, k, d = num("3"), num("9.81"), num("5e4"), num("0.02")
    x = sp.Symbol("x")
    return [x], m * g * x + R(1, 4) * k * (x + d) ** 4, [-0.05]


def planter():
    p = {k: num(v) for k, v in dict(
        m1="1370", m2="320", mt="13.4", l1="0.85", l2="0.6", w1="1.2", w2="1.0",
        kwf="30e3", kwr="45e3", kw2="12e3", kcz="20e3", kcp="15e3", kcr="10e3",
        kcy="4e3", klink="15e3", kc="16.03e3", kphi="1262.53e3", n="0.7", b="0.06",
        A="0.012", s0="0.03", g="9.81").items()}
    z1, phi1, theta1, z2, phi2, theta2, zt, psi3 = q = sp.symbols(
        "z1 phi1 theta1 z2 phi2 theta2 zt psi3")
    wheels = []
    for sa in (1, -1):
        for sw in (1, -1):
            wheels.append((z1, phi1, theta1, p["l1"], sa, p["w1"], sw,
                           p["kwf"] if sa > 0 else p["kwr"]))
    for sa in (1, -1):
        for sw in (1, -1):
            wheels.append((z2, phi2, theta2, p["l2"], sa, p["w2"], sw, p["kw2"]))
    V = p["g"] * (p["m1"] * z1 + p["m2"] * z2 + p["mt"] * zt)
    for (z, phi, theta, a, sa, w, sw, k) in wheels:
        delta = z + sa * a * phi + sw * (w / 2) * theta
        V += R(1, 2) * k * delta**2
    V += (R(1, 2) * p["kcz"] * (z1 - z2) ** 2 + R(1, 2) * p["kcp"] * (phi1 - phi2) ** 2
          + R(1, 2) * p["kcr"] * (theta1 - theta2) ** 2 + R(1, 2) * p["kcy"] * psi3**2
          + R(1, 2) * p["klink"] * (zt - z2) ** 2)
    s = p["s0"] - zt
    V += p["A"] * (p["kc"] / p["b"] + p["kphi"]) * s ** (p["n"] + 1) / (p["n"] + 1)
    return list(q), V, [0] * 8


def root(model):
    q, V, start = model()
    grad = [sp.diff(V, x) for x in q]
    hess = [[sp.diff(gi, x) for x in q] for gi in grad]
    f = sp.lambdify(q, grad, "mpmath")
    jac = sp.lambdify(q, hess, "mpmath")
    sol = mpmath.findroot(lambda *x: f(*x), [mpmath.mpf(s) for s in start],
                          J=lambda *x: jac(*x), tol=mpmath.mpf(10) ** -36)
    sol = sol if isinstance(sol, mpmath.matrix) else mpmath.matrix([sol])
    return [str(q_i) for q_i in q], [sol[i] for i in range(len(q))]


if __name__ == "__main__":
    for name, model in [("hardening_spring", hardening_spring),
                        ("hanging_carrier", hanging_carrier), ("half_car", half_car),
                        ("pendulum", pendulum), ("quartic", quartic), ("planter", planter)]:
        names, sol = root(model)
        values = ", ".join(f'"{mpmath.nstr(x, 30, min_fixed=1, max_fixed=0)}"' for x in sol)
        print(f"    // {name}: {', '.join(names)}")
        print(f'    ("{name}", &[{values}]),')
