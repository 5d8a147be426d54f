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
use super::code::{Entry, Language, check, entries, param_comment, variables};
use super::matlab::describe;
use crate::diagnostic::Error;
use crate::expr::print::python;
use crate::matrices::{MATRICES, equation_ascii};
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
];

const PYTHON: Language = Language {
    name: "Python",
    reserved: RESERVED,
    max_len: usize::MAX,
    letter_first: false,
};

/// The module for `report`'s derivation at its parameter values.
pub fn render(report: &Report) -> Result<String, Error> {
    check(report, &PYTHON)?;
    let vars = variables(report, &PYTHON);
    let mut out = header(report);
    names(report, &mut out);
    build(report, &vars, &mut out);
    footer(&mut out);
    Ok(out)
}

fn header(report: &Report) -> String {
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
         python-control StateSpace (package `control`).\n\"\"\"\n\n\
         from types import SimpleNamespace\n\nimport numpy as np\n",
        equation_ascii()
    );
    out
}

/// Python's repr of a string (names are identifiers and `dot(…)`; quotes escaped anyway).
fn string(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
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
         \n# Parameter values the module's arrays are computed at: value, unit, doc.\nPARAMETERS = {{\n",
        tuple(&report.ss.states),
        tuple(&report.ss.inputs)
    );
    for p in &report.der.model.params {
        let value = report.values.get(&p.name).copied().unwrap_or(p.value);
        let _ = write!(out, "    {}: {},", string(&p.name), float(value));
        let comment = param_comment(&p.name, &p.name, &p.unit, &p.doc);
        if !comment.is_empty() {
            let _ = write!(out, "  # {comment}");
        }
        out.push('\n');
    }
    out.push_str("}\n");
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
         \x20   unknown = sorted(set(params) - set(PARAMETERS))\n\
         \x20   if unknown:\n\
         \x20       raise TypeError(f\"unknown parameters {unknown}; the model has {sorted(PARAMETERS)}\")\n\
         \x20   p = {**PARAMETERS, **params}\n",
    );
    for p in &model.params {
        let var = &vars[&p.name];
        let _ = write!(out, "    {var} = p[{}]", string(&p.name));
        if *var != p.name {
            // Which parameter a made variable stands for (`e = p["é"]  # parameter é`).
            let _ = write!(out, "  # parameter {}", crate::embed::one_line(&p.name));
        }
        out.push('\n');
    }
    out.push_str("    eom = SimpleNamespace()\n");
    for spec in &MATRICES {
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
    let _ = write!(
        out,
        "    # State space, built as symdyn builds it (the terrain rate enters through E1).\n\
         \x20   def solve(rhs):\n        return np.linalg.solve(eom.M, rhs)\n\n\
         \x20   n = {n}\n\
         \x20   minv_e1 = solve(eom.E1)\n\
         \x20   A = np.block([[np.zeros((n, n)), np.eye(n)], [-solve(eom.K), -solve(eom.C)]])\n\
         \x20   B = np.vstack([minv_e1, solve(eom.E0 - eom.C @ minv_e1)])\n\
         \x20   C = np.eye(2 * n)\n\
         \x20   D = np.vstack([np.zeros((n, {m})), minv_e1])\n\
         \x20   return SimpleNamespace(eom=eom, A=A, B=B, C=C, D=D)\n"
    );
}

fn footer(out: &mut String) {
    out.push_str(
        "\n\ndef state_space(**params):\n\
         \x20   \"\"\"A python-control StateSpace at these parameters (needs the package `control`).\"\"\"\n\
         \x20   import control\n\n\
         \x20   s = build(**params)\n\
         \x20   return control.ss(s.A, s.B, s.C, s.D, states=list(STATES), inputs=list(INPUTS), outputs=list(OUTPUTS))\n\
         \n\n_default = build()\neom, A, B, C, D = _default.eom, _default.A, _default.B, _default.C, _default.D\n",
    );
}
