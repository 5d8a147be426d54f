#!/usr/bin/env python3
"""Writes an N-mass spring-damper chain on a moving base as a symdyn model file.

Usage: tools/chain_model.py N > chain_N.sdm

The same chain as `model_dsl::canned::mass_spring_damper(N)`: mass i (1-based) is tied to
mass i-1 by spring k{i} and damper c{i}, mass 1 to the base displacement u:

    T = sum 1/2 m_i dot(x_i)^2,  V = sum 1/2 k_i (x_i - x_{i-1})^2,
    D = sum 1/2 c_i (dot(x_i) - dot(x_{i-1}))^2,  x_0 = u.

Each energy is one statement per element (`T = ...;` then `T += ...;`), as a person
writes a long model. Used for the scaling measurements of `check` and `derive`
(issue 11; BENCHMARKS.md).
"""

import sys


def chain(n: int) -> str:
    out = [f"//! {n}-mass spring-damper chain with base excitation.", "", f"model chain_{n};", ""]
    out.append("/// base displacement")
    out.append("input u [m];")
    for i in range(1, n + 1):
        out.append(f"param m{i} = {1.0 + 0.01 * i:.2f} [kg];")
        out.append(f"param k{i} = 1000 [N/m];")
        out.append(f"param c{i} = 2 [N*s/m];")
        out.append(f"coord x{i} [m];")
    out.append("")
    for i in range(1, n + 1):
        prev = "u" if i == 1 else f"x{i - 1}"
        op = "=" if i == 1 else "+="
        out.append(f"T {op} 1/2*m{i}*dot(x{i})^2;")
        out.append(f"V {op} 1/2*k{i}*(x{i} - {prev})^2;")
        out.append(f"D {op} 1/2*c{i}*(dot(x{i}) - dot({prev}))^2;")
    return "\n".join(out) + "\n"


def main() -> None:
    if len(sys.argv) != 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 1:
        sys.exit("usage: chain_model.py N  (N >= 1 masses)")
    sys.stdout.write(chain(int(sys.argv[1])))


if __name__ == "__main__":
    main()
