//! `derive --format python`: a Python module with NumPy arrays.
//!
//! `build(**params)` evaluates the symbolic entries of `M q'' + C q' + K q + G = E0 u +
//! E1 u'` at keyword parameters (defaults: the values `derive` ran at) and builds the
//! state space exactly as
//! [`LinearSystem::state_space`](crate::numeric::LinearSystem::state_space) does:
//!
//! ```text
//! x = [q ; q' - M\E1 u],  y = [q ; q']
//! A = [0, I ; -M\K, -M\C]        B = [M\E1 ; M\(E0 - C (M\E1))]
//! C = I                          D = [0 ; M\E1]
//! ```
//!
//! It returns a namespace with `eom` (`eom.M`, `eom.C`, …: `C` is also the output matrix)
//! and `A`, `B`, `C`, `D`. The module's own `eom`, `A`, `B`, `C`, `D` are `build()`;
//! `STATES`, `INPUTS` and `OUTPUTS` name the rows and columns; `state_space(**params)`
//! returns a python-control `StateSpace` when the package `control` is installed.

use super::Report;
use super::code::{Entry, Equilibrium, Language, check, entries, equilibrium, variables};
use super::matlab::describe;
use crate::diagnostic::Error;
use crate::expr::print::python;
use crate::matrices::equation_ascii;
use crate::number_style::Style;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Python's keywords, the builtins and module names the module uses, and its own names.
const RESERVED: &[&str] = &[
    "False",
    "None",
    "True",
    "and",
    "as",
    "assert",
    "async",
    "await",
    "break",
    "class",
    "continue",
    "def",
    "del",
    "elif",
    "else",
    "except",
    "finally",
    "for",
    "from",
    "global",
    "if",
    "import",
    "in",
    "is",
    "lambda",
    "nonlocal",
    "not",
    "or",
    "pass",
    "raise",
    "return",
    "try",
    "while",
    "with",
    "yield",
    "np",
    "SimpleNamespace",
    "eom",
    "A",
    "B",
    "C",
    "D",
    "build",
    "state_space",
    "params",
    "control",
    "STATES",
    "INPUTS",
    "OUTPUTS",
    "PARAMETERS",
    "solve",
    "n",
    "minv_e1",
    "_default",
    "p",
    "unknown",
    "Parameter",
    "EQUILIBRIUM",
    "_values",
    "_static",
    "_equilibrium",
];

const PYTHON: Language = Language {
    name: "Python",
    reserved: RESERVED,
    max_len: usize::MAX,
    letter_first: false,
};

/// The module for `report`'s derivation at its parameter values.
pub(crate) fn render(report: &Report) -> Result<String, Error> {
    check(report, &PYTHON)?;
    let vars = variables(report, &PYTHON);
    let eq = equilibrium(report, &vars);
    let mut out = header(report, eq.is_some());
    names(report, &mut out);
    if let Some(eq) = &eq {
        equilibrium_items(report, &vars, eq, &mut out);
    }
    values(eq.is_some(), &mut out);
    build(report, &vars, &mut out);
    footer(&mut out, report.base_motion());
    Ok(out)
}

fn header(report: &Report, at_equilibrium: bool) -> String {
    let model = &report.der.model;
    let mut out = format!(
        "\"\"\"{}: linearized equations of motion, written by `symdyn derive --format python`.\n\n",
        model.name
    );
    for line in crate::embed::doc_lines(&model.doc) {
        let _ = writeln!(
            out,
            "{}",
            line.trim().replace('\\', "\\\\").replace("\"\"\"", "'''")
        );
    }
    let _ = write!(
        out,
        "\n    {}\n\n\
         `build(**params)` rebuilds every matrix from keyword parameters (defaults: the\n\
         model's values). It returns a namespace with `eom` (eom.M, eom.C, eom.K, eom.E0,\n\
         eom.E1, eom.G) and the state space A, B, C, D, where x = [q; q' - M^-1 E1 u] and\n\
         y = [q; q']: C is the output matrix, the damping matrix is eom.C. The module's\n\
         `eom`, `A`, `B`, `C`, `D` are `build()`. `state_space(**params)` returns a\n\
         python-control StateSpace (package `control`).\n",
        equation_ascii(report.base_motion())
    );
    if report.base_motion() {
        out.push_str(
            "\nBase motion (E2, eom.E2 multiplies u''): the state is x = [q - P u; q' - P u' - F u]\n\
             with P = M^-1 E2, F = M^-1 (E1 - C P), and y = [q; q'] = C x + D u + D1 u'. The\n\
             namespace also holds D1; `state_space()` leaves it out (its outputs are y - D1 u').\n",
        );
    }
    if at_equilibrium {
        out.push_str(EQUILIBRIUM_DOC);
    }
    out.push_str(
        "\"\"\"\n\nfrom collections import namedtuple\nfrom types import SimpleNamespace\n\n\
         import numpy as np\n",
    );
    out
}

/// The module docs of a module linearized at the static equilibrium.
const EQUILIBRIUM_DOC: &str = "
The matrices are those at the static equilibrium q* (`symdyn derive --equilibrium`):
G(q*) = 0 with the inputs at zero, q measured from q*. build() solves q* again for the
parameters it is given, as symdyn does: Newton's method on the whole model's static load
G and stiffness K (before any --freeze: a frozen coordinate keeps its new q* too), from
q = 0, each step halved until ||G||_inf decreases, until ||G||_inf <= 1e-10 ||G(0)||_inf;
then one more full step, and more while they shrink ||dq||_inf; at most 50 steps. A
singular K or no convergence raises ValueError naming the coordinate. EQUILIBRIUM holds
the parameters q* is kept in (`x_eq`, ...) at the values above, build(...).equilibrium
at its parameters; they are not parameters of build(), which refuses them.
";

/// A Python string literal of a name (model text: [`crate::embed::python_string`]).
fn string(s: &str) -> String {
    crate::embed::python_string(s)
}

fn tuple(names: &[String]) -> String {
    let items: Vec<String> = names.iter().map(|s| string(s)).collect();
    match items.len() {
        1 => format!("({},)", items[0]),
        _ => format!("({})", items.join(", ")),
    }
}

fn names(report: &Report, out: &mut String) {
    let _ = write!(
        out,
        "\n# Names of the states x (and outputs y), and of the inputs u.\n\
         STATES = {}\nINPUTS = {}\nOUTPUTS = STATES\n\
         \n# Value, unit (empty: dimensionless or none given) and description of a parameter.\n\
         Parameter = namedtuple(\"Parameter\", (\"value\", \"unit\", \"description\"))\n\
         \n# The parameters the module's arrays are computed at (build()'s defaults).\n\
         PARAMETERS = {{\n",
        tuple(&report.ss.states),
        tuple(&report.ss.inputs)
    );
    let held = held_parameters(report);
    for p in &report.der.model.params {
        if !held.contains(&p.name.as_str()) {
            parameter(report, p, out);
        }
    }
    out.push_str("}\n");
}

/// The parameters that hold q* (`x_eq`): not parameters of `build()`.
fn held_parameters<'a>(report: &'a Report) -> Vec<&'a str> {
    let point = report.der.operating_point.as_ref();
    point.map_or_else(Vec::new, |p| {
        p.parameters.iter().map(String::as_str).collect()
    })
}

/// `    "name": Parameter(value, "unit", "description"),`: model text as string literals
/// ([`crate::embed::python_string`]).
fn parameter(report: &Report, p: &crate::model::Param, out: &mut String) {
    let value = report.values.get(&p.name).copied().unwrap_or(p.value);
    let unit = if p.unit == "1" { "" } else { p.unit.as_str() };
    let _ = writeln!(
        out,
        "    {}: Parameter({}, {}, {}),",
        crate::embed::python_string(&p.name),
        float(value),
        crate::embed::python_string(unit),
        crate::embed::python_string(&p.doc)
    );
}

/// `EQUILIBRIUM`, `_static(p)` (the whole model's G and K at q* = the held parameters)
/// and `_equilibrium(p)` (Newton's method, as symdyn's: [`EQUILIBRIUM_DOC`]).
fn equilibrium_items(
    report: &Report,
    vars: &BTreeMap<String, String>,
    eq: &Equilibrium,
    out: &mut String,
) {
    out.push_str(
        "\n# The parameters that hold the static equilibrium q*, at the values above; build() solves\n\
         # them again for its parameters (module docs).\nEQUILIBRIUM = {\n",
    );
    for (_, held) in &eq.coordinates {
        if let Some(p) = report.der.model.param(held) {
            parameter(report, p, out);
        }
    }
    let coordinates: Vec<String> = eq.coordinates.iter().map(|c| c.0.to_string()).collect();
    let n = eq.coordinates.len();
    let _ = write!(
        out,
        "}}\n# The coordinate of each, in the same order.\n_COORDINATES = {}\n\n\n\
         def _static(p):\n\
         \x20   \"\"\"The whole model's static load G and stiffness K = dG/dq* at q* = the EQUILIBRIUM entries of p.\"\"\"\n",
        tuple(&coordinates)
    );
    bind_parameters(report, vars, out);
    let _ = writeln!(
        out,
        "    eom = SimpleNamespace()\n    eom.G = np.zeros({n})\n    eom.K = np.zeros(({n}, {n}))"
    );
    for e in &eq.load {
        let _ = writeln!(
            out,
            "    eom.G[{}] = {}  # {}",
            e.row,
            python(&e.expr),
            e.label
        );
    }
    for e in &eq.stiffness {
        let _ = writeln!(
            out,
            "    eom.K[{}, {}] = {}  # {}",
            e.row,
            e.col,
            python(&e.expr),
            e.label
        );
    }
    out.push_str("    return eom.G, eom.K\n");
    out.push_str(NEWTON);
}

/// Newton's method of [`EQUILIBRIUM_DOC`] in NumPy: the same steps as symdyn's
/// (`model_dsl::numeric`'s equilibrium).
const NEWTON: &str = r#"

def _equilibrium(p):
    """q* at the parameter values p, by Newton's method as symdyn's (module docs)."""
    names = tuple(EQUILIBRIUM)

    def at(q):
        return _static({**p, **dict(zip(names, q.tolist()))})

    def where(q):
        return ", ".join(f"{c} = {x:.6e}" for c, x in zip(_COORDINATES, q))

    def step(q, g, k, steps):
        s = np.linalg.svd(k, compute_uv=False) if np.all(np.isfinite(k)) else np.array([np.nan])
        if not (np.all(np.isfinite(s)) and s[0] > 0.0 and s[-1] > 1e-13 * s[0]):
            v = np.linalg.svd(k)[2][-1] if np.all(np.isfinite(k)) else np.ones(len(names))
            raise ValueError(
                f"no static equilibrium: the stiffness K is singular at {where(q)} (after {steps} "
                f"Newton steps); coordinate `{_COORDINATES[int(np.argmax(np.abs(v)))]}` has no "
                "restoring force there"
            )
        return np.linalg.solve(k, g)

    q = np.zeros(len(names))
    g, k = at(q)
    g0 = np.max(np.abs(g), initial=0.0)
    if not np.isfinite(g0):
        raise ValueError(f"the static load G is not finite at {where(q)}")
    tol = 1e-10 * g0
    converged, last, steps = g0 == 0.0, np.inf, 0
    while steps < 50 and g0 > 0.0:
        r = np.max(np.abs(g))
        converged = converged or r <= tol
        dq = step(q, g, k, steps)
        size = np.max(np.abs(dq))
        if converged:
            # At the tolerance: full steps while they still shrink (the rounding floor).
            if not size < last:
                break
            q, last = q - dq, size
        else:
            alpha = 1.0
            while True:
                trial = q - alpha * dq
                try:
                    gt, kt = at(trial)
                except (ArithmeticError, ValueError):
                    gt = np.array([np.nan])
                if np.max(np.abs(gt)) < r:
                    break
                alpha /= 2.0
                if alpha < 2.0 ** -30:
                    raise ValueError(
                        f"no static equilibrium found: G cannot be lowered below {r:.6e} (largest "
                        f"at `{_COORDINATES[int(np.argmax(np.abs(g)))]}`) near {where(q)}"
                    )
            q = trial
        g, k = at(q)
        steps += 1
    if not (converged or np.max(np.abs(g)) <= tol):
        raise ValueError(
            f"Newton's method did not converge in 50 steps: ||G||_inf = {np.max(np.abs(g)):.6e} "
            f"(largest at `{_COORDINATES[int(np.argmax(np.abs(g)))]}`), tolerance {tol:.3e}"
        )
    return dict(zip(names, q.tolist()))
"#;

/// `_values(params)`: `build()`'s parameter values, checked (and q* solved for them).
fn values(at_equilibrium: bool, out: &mut String) {
    out.push_str(
        "\n\ndef _values(params):\n\
         \x20   \"\"\"PARAMETERS' values with `params` applied (a name the model lacks is a TypeError).\"\"\"\n",
    );
    if at_equilibrium {
        out.push_str(
            "    held = sorted(set(params) & set(EQUILIBRIUM))\n\
             \x20   if held:\n\
             \x20       raise TypeError(\n\
             \x20           f\"{held} hold the static equilibrium q*, which build() solves for the parameters \"\n\
             \x20           \"it is given: they are not parameters\"\n\
             \x20       )\n",
        );
    }
    out.push_str(
        "    unknown = sorted(set(params) - set(PARAMETERS))\n\
         \x20   if unknown:\n\
         \x20       raise TypeError(f\"unknown parameters {unknown}; the model has {sorted(PARAMETERS)}\")\n\
         \x20   p = {name: v.value for name, v in PARAMETERS.items()}\n\
         \x20   p.update(params)\n",
    );
    if at_equilibrium {
        out.push_str("    p.update(_equilibrium(p))\n");
    }
    out.push_str("    return p\n");
}

/// `var = p["name"]` for every parameter (a made variable says which parameter it is).
fn bind_parameters(report: &Report, vars: &BTreeMap<String, String>, out: &mut String) {
    for p in &report.der.model.params {
        let var = &vars[&p.name];
        let _ = write!(out, "    {var} = p[{}]", string(&p.name));
        if *var != p.name {
            // Which parameter a made variable stands for (`e = p["é"]  # parameter é`).
            let _ = write!(out, "  # parameter {}", crate::embed::one_line(&p.name));
        }
        out.push('\n');
    }
}

/// A value as a Python float literal that reads back to the same `f64`.
fn float(x: f64) -> String {
    Style::ExactCompact.format(x)
}

fn build(report: &Report, vars: &BTreeMap<String, String>, out: &mut String) {
    let model = &report.der.model;
    let (n, m) = (model.coords.len(), model.inputs.len());
    out.push_str(
        "\n\ndef build(**params):\n\
         \x20   \"\"\"The matrices at these parameters (keywords by the model's names; defaults in PARAMETERS).\"\"\"\n\
         \x20   p = _values(params)\n",
    );
    bind_parameters(report, vars, out);
    out.push_str("    eom = SimpleNamespace()\n");
    for spec in report.specs() {
        let shape = if spec.is_vector() {
            format!("{}", spec.rows.size(n, m))
        } else {
            format!("({}, {})", spec.rows.size(n, m), spec.cols.size(n, m))
        };
        let _ = writeln!(out, "    # {}", describe(spec));
        let _ = writeln!(out, "    eom.{} = np.zeros({shape})", spec.symbol);
        for Entry {
            row,
            col,
            expr,
            label,
        } in entries(report, spec, vars)
        {
            let index = if spec.is_vector() {
                format!("{row}")
            } else {
                format!("{row}, {col}")
            };
            let _ = writeln!(
                out,
                "    eom.{}[{index}] = {}  # {label}",
                spec.symbol,
                python(&expr)
            );
        }
    }
    if report.base_motion() {
        base_motion_state_space(n, m, out);
    } else {
        state_space(n, m, out);
    }
    let d1 = if report.base_motion() { ", D1=D1" } else { "" };
    let _ = if report.der.operating_point.is_some() {
        writeln!(
            out,
            "    return SimpleNamespace(eom=eom, A=A, B=B, C=C, D=D{d1}, equilibrium={{k: p[k] for k in EQUILIBRIUM}})"
        )
    } else {
        writeln!(
            out,
            "    return SimpleNamespace(eom=eom, A=A, B=B, C=C, D=D{d1})"
        )
    };
}

/// The state space without base motion, in `build`.
fn state_space(n: usize, m: usize, out: &mut String) {
    let _ = write!(
        out,
        "    # State space, built as symdyn builds it (the terrain rate enters through E1).\n\
         \x20   def solve(rhs):\n        return np.linalg.solve(eom.M, rhs)\n\n\
         \x20   n = {n}\n\
         \x20   minv_e1 = solve(eom.E1)\n\
         \x20   A = np.block([[np.zeros((n, n)), np.eye(n)], [-solve(eom.K), -solve(eom.C)]])\n\
         \x20   B = np.vstack([minv_e1, solve(eom.E0 - eom.C @ minv_e1)])\n\
         \x20   C = np.eye(2 * n)\n\
         \x20   D = np.vstack([np.zeros((n, {m})), minv_e1])\n"
    );
}

/// The state space with base motion (`crate::numeric`'s module docs), in `build`: D1 is
/// the feedthrough of u', which `state_space()`'s python-control system leaves out.
fn base_motion_state_space(n: usize, m: usize, out: &mut String) {
    let _ = write!(
        out,
        "    # State space, built as symdyn builds it: base motion, x = [q - P u; q' - P u' - F u]\n\
         \x20   # with P = M^-1 E2 and F = M^-1 (E1 - C P); y = [q; q'] = C x + D u + D1 u'.\n\
         \x20   def solve(rhs):\n        return np.linalg.solve(eom.M, rhs)\n\n\
         \x20   n = {n}\n\
         \x20   P = solve(eom.E2)\n\
         \x20   F = solve(eom.E1 - eom.C @ P)\n\
         \x20   A = np.block([[np.zeros((n, n)), np.eye(n)], [-solve(eom.K), -solve(eom.C)]])\n\
         \x20   B = np.vstack([F, solve(eom.E0 - eom.K @ P - eom.C @ F)])\n\
         \x20   C = np.eye(2 * n)\n\
         \x20   D = np.vstack([P, F])\n\
         \x20   D1 = np.vstack([np.zeros((n, {m})), P])\n"
    );
}

fn footer(out: &mut String, base_motion: bool) {
    out.push_str(
        "\n\ndef state_space(**params):\n\
         \x20   \"\"\"A python-control StateSpace at these parameters (needs the package `control`).\"\"\"\n\
         \x20   import control\n\n\
         \x20   s = build(**params)\n\
         \x20   return control.ss(s.A, s.B, s.C, s.D, states=list(STATES), inputs=list(INPUTS), outputs=list(OUTPUTS))\n\
         \n\n_default = build()\neom, A, B, C, D = _default.eom, _default.A, _default.B, _default.C, _default.D\n",
    );
    if base_motion {
        out.push_str("D1 = _default.D1\n");
    }
}
