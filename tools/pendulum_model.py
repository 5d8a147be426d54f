#!/usr/bin/env python3
"""Writes an n-link pendulum on a cart as a symdyn model file.

Usage: tools/pendulum_model.py N > pendulum_N.sdm

A cart of mass mc on a horizontal line (coordinate x, driven by the force F) carries a
chain of N massless links of length l, each ending in a point mass m; the angles
th{i} are absolute (from the downward vertical), so that mass i sits at

    X_i = x + l*sum_{j<=i} sin(th_j),   Y_i = -l*sum_{j<=i} cos(th_j),

    T = 1/2 mc dot(x)^2 + sum 1/2 m (vx_i^2 + vy_i^2),   V = sum m g Y_i,

with vx_i = dot(X_i) = dot(x) + l*sum_{j<=i} cos(th_j) dot(th_j) and vy_i = dot(Y_i).

Each velocity and height is a `let` built on the one before
(`vx2 = vx1 + l*cos(th2)*dot(th2)`), as a person writes it; T multiplied out has about N^3/3 terms, its mass matrix N^2 entries. Used for
the scaling measurement of `derive` and the comparison with SymPy (tools/sympy_peer.py;
issue 24, BENCHMARKS.md).
"""

import sys


def pendulum(n: int) -> str:
    out = [
        f"//! {n}-link pendulum on a cart (point masses, massless links, absolute angles).",
        "",
        f"model pendulum_{n};",
        "",
        "/// cart mass",
        "param mc = 1 [kg];",
        "/// link length",
        "param l = 0.5 [m];",
        "/// gravitational acceleration",
        "param g = 9.81 [m/s^2];",
        "/// mass of each bob",
        "param m = 0.1 [kg];",
    ]
    out.append("/// cart position")
    out.append("coord x [m];")
    for i in range(1, n + 1):
        out.append(f"coord th{i} [rad];")
    out.append("/// force on the cart")
    out.append("force F [N] on x;")
    out.append("")
    for i in range(1, n + 1):
        vx = "dot(x)" if i == 1 else f"vx{i - 1}"
        vy = "" if i == 1 else f"vy{i - 1} + "
        py = "" if i == 1 else f"py{i - 1} "
        out.append(f"let vx{i} = {vx} + l*cos(th{i})*dot(th{i});")
        out.append(f"let vy{i} = {vy}l*sin(th{i})*dot(th{i});")
        out.append(f"let py{i} = {py}- l*cos(th{i});")
    out.append("")
    out.append("T = 1/2*mc*dot(x)^2;")
    for i in range(1, n + 1):
        out.append(f"T += 1/2*m*(vx{i}^2 + vy{i}^2);")
    out.append("V = " + " + ".join(f"m*g*py{i}" for i in range(1, n + 1)) + ";")
    return "\n".join(out) + "\n"


def main() -> None:
    if len(sys.argv) != 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 1:
        sys.exit("usage: pendulum_model.py N  (N >= 1 links)")
    sys.stdout.write(pendulum(int(sys.argv[1])))


if __name__ == "__main__":
    main()
