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
use super::code::{
    Entry, Equilibrium, Language, check, entries, equilibrium, param_comment, variables,
};
use crate::diagnostic::Error;
use crate::expr::print::matlab;
use crate::matrices::{MatrixSpec, equation_ascii};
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
    "equilibrium",
    "sparse",
    "full",
    "num2cell",
    "svd",
    "max",
    "abs",
    "all",
    "isfinite",
    "error",
    "sprintf",
    "true",
    "Inf",
    "isempty",
];

const MATLAB: Language = Language {
    name: "MATLAB",
    reserved: RESERVED,
    max_len: 63,
    letter_first: true,
};

/// The script for `report`'s derivation at its parameter values.
pub(crate) fn render(report: &Report) -> Result<String, Error> {
    check(report, &MATLAB)?;
    let vars = variables(report, &MATLAB);
    let mut out = header(report);
    parameters(report, &vars, &mut out);
    if let Some(eq) = equilibrium(report, &vars) {
        static_equilibrium(report, &vars, &eq, &mut out);
    }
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
        equation_ascii(report.base_motion())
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
    let point = report.der.operating_point.as_ref();
    let held = |name: &str| point.is_some_and(|p| p.parameters.iter().any(|h| h == name));
    for p in &report.der.model.params {
        if held(&p.name) {
            // q*: solved by the next section, not a parameter.
            continue;
        }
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

/// The script's Newton's method (the same steps as symdyn's,
/// `model_dsl::numeric`'s equilibrium), on `equilibrium.load(q{:})` and
/// `equilibrium.stiffness(q{:})`; `{n}` is the number of coordinates.
const NEWTON: &str = "\
equilibrium.q = zeros({n}, 1);
equilibrium.args = num2cell(equilibrium.q);
equilibrium.g = equilibrium.load(equilibrium.args{:});
equilibrium.k = equilibrium.stiffness(equilibrium.args{:});
equilibrium.g0 = max(abs(equilibrium.g));
if ~isfinite(equilibrium.g0)
  error('symdyn:equilibrium', 'the static load G is not finite at q = 0');
end
equilibrium.tol = 1e-10 * equilibrium.g0;
equilibrium.converged = equilibrium.g0 == 0;
equilibrium.last = Inf;
equilibrium.steps = 0;
while equilibrium.steps < 50 && equilibrium.g0 > 0
  equilibrium.r = max(abs(equilibrium.g));
  equilibrium.converged = equilibrium.converged || equilibrium.r <= equilibrium.tol;
  equilibrium.pairs = [equilibrium.coordinates; num2cell(equilibrium.q')];
  equilibrium.where = sprintf(', %s = %.6e', equilibrium.pairs{:});
  equilibrium.sv = [];
  if all(isfinite(equilibrium.k(:)))
    equilibrium.sv = svd(equilibrium.k);
  end
  if isempty(equilibrium.sv) || ~(equilibrium.sv(1) > 0 && equilibrium.sv(end) > 1e-13 * equilibrium.sv(1))
    equilibrium.i = 1;
    if ~isempty(equilibrium.sv)
      [~, ~, equilibrium.v] = svd(equilibrium.k);
      [~, equilibrium.i] = max(abs(equilibrium.v(:, end)));
    end
    error('symdyn:equilibrium', 'no static equilibrium: the stiffness K is singular at %s (after %d Newton steps); coordinate `%s` has no restoring force there', equilibrium.where(3:end), equilibrium.steps, equilibrium.coordinates{equilibrium.i});
  end
  equilibrium.dq = equilibrium.k \\ equilibrium.g;
  equilibrium.size = max(abs(equilibrium.dq));
  if equilibrium.converged
    % At the tolerance: full steps while they still shrink (the rounding floor).
    if ~(equilibrium.size < equilibrium.last)
      break;
    end
    equilibrium.q = equilibrium.q - equilibrium.dq;
    equilibrium.last = equilibrium.size;
  else
    equilibrium.alpha = 1;
    while true
      equilibrium.trial = equilibrium.q - equilibrium.alpha * equilibrium.dq;
      equilibrium.args = num2cell(equilibrium.trial);
      if max(abs(equilibrium.load(equilibrium.args{:}))) < equilibrium.r
        break;
      end
      equilibrium.alpha = equilibrium.alpha / 2;
      if equilibrium.alpha < 2^-30
        [~, equilibrium.i] = max(abs(equilibrium.g));
        error('symdyn:equilibrium', 'no static equilibrium found: G cannot be lowered below %.6e (largest at `%s`) near %s', equilibrium.r, equilibrium.coordinates{equilibrium.i}, equilibrium.where(3:end));
      end
    end
    equilibrium.q = equilibrium.trial;
  end
  equilibrium.args = num2cell(equilibrium.q);
  equilibrium.g = equilibrium.load(equilibrium.args{:});
  equilibrium.k = equilibrium.stiffness(equilibrium.args{:});
  equilibrium.steps = equilibrium.steps + 1;
end
if ~(equilibrium.converged || max(abs(equilibrium.g)) <= equilibrium.tol)
  [~, equilibrium.i] = max(abs(equilibrium.g));
  error('symdyn:equilibrium', 'Newton''s method did not converge in 50 steps: ||G||_inf = %.6e (largest at `%s`), tolerance %.3e', max(abs(equilibrium.g)), equilibrium.coordinates{equilibrium.i}, equilibrium.tol);
end
";

/// The section that solves q* again for the parameters above: the whole model's G and
/// K as functions of q* (`equilibrium.load`, `equilibrium.stiffness`), Newton's method,
/// then the variables holding q* (`x_eq = equilibrium.q(1);`).
fn static_equilibrium(
    report: &Report,
    vars: &BTreeMap<String, String>,
    eq: &Equilibrium,
    out: &mut String,
) {
    let n = eq.coordinates.len();
    let held: Vec<&str> = eq.coordinates.iter().map(|c| vars[c.1].as_str()).collect();
    let found: Vec<String> = eq
        .coordinates
        .iter()
        .map(|(_, p)| {
            let value = report.values.get(*p).copied().unwrap_or(0.0);
            format!("%   {} = {}\n", vars[*p], Style::ExactCompact.format(value))
        })
        .collect();
    let _ = write!(
        out,
        "\n%% Static equilibrium q*, solved again for the parameters above\n\
         % The matrices are those at q* (`symdyn derive --equilibrium`): G(q*) = 0 with the inputs\n\
         % at zero, q measured from q*. symdyn found, at the values it was given:\n\
         {}\
         % The script finds q* again as symdyn does: Newton's method on the whole model's\n\
         % static load G and stiffness K (before any --freeze: a frozen coordinate keeps its new\n\
         % q* too), from q = 0, each step halved until ||G||_inf decreases, until\n\
         % ||G||_inf <= 1e-10 ||G(0)||_inf; then one more full step, and more while they shrink\n\
         % ||dq||_inf; at most 50 steps. A singular K or no convergence is an error naming the\n\
         % coordinate. The variables holding q* are set at the end: they are not parameters.\n\
         equilibrium.coordinates = {{{}}};\n",
        found.concat(),
        eq.coordinates
            .iter()
            .map(|c| crate::embed::matlab_string(c.0))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let args = held.join(", ");
    let _ = writeln!(
        out,
        "equilibrium.load = @({args}) {};  % G of the whole model",
        sparse(&eq.load, n, 1)
    );
    let _ = writeln!(
        out,
        "equilibrium.stiffness = @({args}) {};  % K = dG/dq*",
        sparse(&eq.stiffness, n, n)
    );
    out.push_str(&NEWTON.replace("{n}", &n.to_string()));
    for (i, var) in held.iter().enumerate() {
        let _ = writeln!(out, "{var} = equilibrium.q({});", i + 1);
    }
}

/// `full(sparse([rows], [cols], [(entry), …], rows, cols))`: a matrix from its nonzero
/// entries, one expression each.
fn sparse(entries: &[Entry], rows: usize, cols: usize) -> String {
    let list = |f: &dyn Fn(&Entry) -> String| entries.iter().map(f).collect::<Vec<_>>().join(", ");
    format!(
        "full(sparse([{}], [{}], [{}], {rows}, {cols}))",
        list(&|e| (e.row + 1).to_string()),
        list(&|e| (e.col + 1).to_string()),
        list(&|e| format!("({})", matlab(&e.expr)))
    )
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
    for spec in report.specs() {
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
    let m = report.der.model.inputs.len();
    let quoted = |names: &[String]| {
        names
            .iter()
            .map(|s| format!("'{}'", s.replace('\'', "''")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // Base motion (`crate::numeric`'s module docs): x = [q - P u; q' - P u' - F u], and
    // `sys`'s outputs y - D1 u'. Without it P = 0 and F = M\E1.
    let (heading, transform, b, d) = if report.base_motion() {
        (
            "x = [q - P u; q' - P u' - F u], y = [q; q'] = C x + D u + D1 u'\n\
             % (the same construction as symdyn's: base motion, P = M\\E2, and F = M\\(E1 - C P);\n\
             % u' and u'' never enter the state. sys = ss(A, B, C, D) outputs y - D1 u': add D1 u'\n\
             % for the physical rates q')\n",
            "P = eom.M \\ eom.E2;\nF = eom.M \\ (eom.E1 - eom.C * P);\n",
            "[F; eom.M \\ (eom.E0 - eom.K * P - eom.C * F)]".to_string(),
            format!("[P; F];\nD1 = [zeros({n}, {m}); P]"),
        )
    } else {
        (
            "x = [q; q' - M\\E1 u], y = [q; q']\n\
             % (the same construction as symdyn's; the terrain rate u' enters exactly through E1)\n",
            "",
            "[eom.M \\ eom.E1; eom.M \\ (eom.E0 - eom.C * (eom.M \\ eom.E1))]".to_string(),
            format!("[zeros({n}, {m}); eom.M \\ eom.E1]"),
        )
    };
    let _ = write!(
        out,
        "\n%% State space: {heading}{transform}\
         A = [zeros({n}), eye({n}); -(eom.M \\ eom.K), -(eom.M \\ eom.C)];\n\
         B = {b};\n\
         C = eye({n2});\n\
         D = {d};\n\
         state_names = {{{states}}};\n\
         input_names = {{{inputs}}};\n\
         output_names = state_names;\n\
         sys = ss(A, B, C, D, 'StateName', state_names, 'InputName', input_names, \
         'OutputName', output_names);\n",
        n2 = 2 * n,
        states = quoted(&report.ss.states),
        inputs = quoted(&report.ss.inputs),
    );
}
