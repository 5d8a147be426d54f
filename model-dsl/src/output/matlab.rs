//! `derive --format matlab`: a self-contained MATLAB / GNU Octave script.
//!
//! The parameters are variables at the top (value, unit and doc in a comment); the
//! matrices of `M q'' + C q' + K q + G = E0 u + E1 u'` are built from them entry by entry
//! with the symbolic expressions, into the struct `eom` (`eom.M`, `eom.C`, …, because `C`
//! is also the output matrix of the state space); then the state space, exactly as
//! [`LinearSystem::state_space`](crate::numeric::LinearSystem::state_space) builds it:
//!
//! ```text
//! x = [q ; q' - M\E1 u],  y = [q ; q']
//! A = [0, I ; -M\K, -M\C]        B = [M\E1 ; M\(E0 - C (M\E1))]
//! C = I                          D = [0 ; M\E1]
//! ```
//!
//! and `sys = ss(A, B, C, D, 'StateName', …)`. Editing a parameter and re-running the
//! script rebuilds everything. Octave needs its `control` package, loaded only when the
//! script runs in Octave so that MATLAB runs it unchanged.

use super::Report;
use super::code::{Entry, Language, check, entries, param_comment, variables};
use crate::diagnostic::Error;
use crate::expr::print::matlab;
use crate::matrices::{MATRICES, MatrixSpec, equation_ascii};
use crate::number_style::Style;
use std::collections::BTreeMap;
use std::fmt::Write;

/// MATLAB's and Octave's keywords, the functions the script calls and its own variables.
const RESERVED: &[&str] = &[
    "break",
    "case",
    "catch",
    "classdef",
    "continue",
    "else",
    "elseif",
    "end",
    "for",
    "function",
    "global",
    "if",
    "otherwise",
    "parfor",
    "persistent",
    "return",
    "spmd",
    "switch",
    "try",
    "while",
    "do",
    "until",
    "unwind_protect",
    "unwind_protect_cleanup",
    "end_try_catch",
    "end_unwind_protect",
    "endfor",
    "endfunction",
    "endif",
    "endswitch",
    "endwhile",
    "A",
    "B",
    "C",
    "D",
    "eom",
    "sys",
    "state_names",
    "input_names",
    "output_names",
    "zeros",
    "eye",
    "ss",
    "exist",
    "pkg",
    "sqrt",
    "sin",
    "cos",
    "tan",
    "exp",
    "log",
];

const MATLAB: Language = Language {
    name: "MATLAB",
    reserved: RESERVED,
    max_len: 63,
    letter_first: true,
};

/// The script for `report`'s derivation at its parameter values.
pub fn render(report: &Report) -> Result<String, Error> {
    check(report, &MATLAB)?;
    let vars = variables(report, &MATLAB);
    let mut out = header(report);
    parameters(report, &vars, &mut out);
    equations_of_motion(report, &vars, &mut out);
    state_space(report, &mut out);
    Ok(out)
}

fn header(report: &Report) -> String {
    let model = &report.der.model;
    let mut out = format!(
        "% {}: linearized equations of motion, written by `symdyn derive --format matlab`.\n",
        model.name
    );
    for line in crate::embed::doc_lines(&model.doc) {
        let _ = writeln!(out, "%{}", prefixed(&line));
    }
    let _ = write!(
        out,
        "%\n%   {}\n%\n\
         % Edit the parameters and run the script again: every matrix below is built from them.\n\
         % Runs unchanged in MATLAB (Control System Toolbox) and in GNU Octave (package control).\n\
         if exist('OCTAVE_VERSION', 'builtin')\n  pkg load control;\nend\n",
        equation_ascii()
    );
    out
}

/// A doc line after `%`, with the space the model wrote (or one).
fn prefixed(line: &str) -> String {
    if line.is_empty() || line.starts_with(' ') {
        line.to_string()
    } else {
        format!(" {line}")
    }
}

fn parameters(report: &Report, vars: &BTreeMap<String, String>, out: &mut String) {
    out.push_str("\n%% Parameters\n");
    for p in &report.der.model.params {
        let value = report.values.get(&p.name).copied().unwrap_or(p.value);
        let var = &vars[&p.name];
        let comment = param_comment(&p.name, var, &p.unit, &p.doc);
        let _ = write!(out, "{var} = {};", Style::ExactCompact.format(value));
        if !comment.is_empty() {
            let _ = write!(out, "  % {comment}");
        }
        out.push('\n');
    }
}

fn equations_of_motion(report: &Report, vars: &BTreeMap<String, String>, out: &mut String) {
    let model = &report.der.model;
    let names = |list: Vec<&str>| list.join("; ");
    let _ = write!(
        out,
        "\n%% Equations of motion, in the struct eom\n% q = [{}], u = [{}]\n",
        names(model.coords.iter().map(|c| c.name.as_str()).collect()),
        names(model.inputs.iter().map(|u| u.name.as_str()).collect()),
    );
    let (n, m) = (model.coords.len(), model.inputs.len());
    for spec in &MATRICES {
        let rows = spec.rows.size(n, m);
        let cols = spec.cols.size(n, m);
        let _ = writeln!(out, "% {}", describe(spec));
        let _ = writeln!(out, "eom.{} = zeros({rows}, {cols});", spec.symbol);
        for Entry {
            row,
            col,
            expr,
            label,
        } in entries(report, spec, vars)
        {
            let index = if spec.is_vector() {
                format!("{}", row + 1)
            } else {
                format!("{}, {}", row + 1, col + 1)
            };
            let _ = writeln!(
                out,
                "eom.{}({index}) = {};  % {label}",
                spec.symbol,
                matlab(&expr)
            );
        }
    }
}

/// `M: mass matrix, multiplies q''` and the table's note, for a comment.
pub(super) fn describe(spec: &MatrixSpec) -> String {
    let mut s = format!("{}: {}", spec.symbol, spec.title);
    if !spec.operand.ascii().is_empty() {
        let _ = write!(s, ", multiplies {}", spec.operand.ascii());
    }
    if let Some(note) = spec.note.filter(|n| n.is_ascii()) {
        let _ = write!(s, " ({})", crate::embed::one_line(note));
    }
    s
}

fn state_space(report: &Report, out: &mut String) {
    let n = report.der.model.coords.len();
    let quoted = |names: &[String]| {
        names
            .iter()
            .map(|s| format!("'{}'", s.replace('\'', "''")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = write!(
        out,
        "\n%% State space: x = [q; q' - M\\E1 u], y = [q; q']\n\
         % (the same construction as symdyn's; the terrain rate u' enters exactly through E1)\n\
         A = [zeros({n}), eye({n}); -(eom.M \\ eom.K), -(eom.M \\ eom.C)];\n\
         B = [eom.M \\ eom.E1; eom.M \\ (eom.E0 - eom.C * (eom.M \\ eom.E1))];\n\
         C = eye({n2});\n\
         D = [zeros({n}, {m}); eom.M \\ eom.E1];\n\
         state_names = {{{states}}};\n\
         input_names = {{{inputs}}};\n\
         output_names = state_names;\n\
         sys = ss(A, B, C, D, 'StateName', state_names, 'InputName', input_names, \
         'OutputName', output_names);\n",
        n2 = 2 * n,
        m = report.der.model.inputs.len(),
        states = quoted(&report.ss.states),
        inputs = quoted(&report.ss.inputs),
    );
}
