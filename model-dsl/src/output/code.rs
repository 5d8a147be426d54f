//! What the MATLAB and Python exports share: the check that every name the script
//! declares is a free name of the target language, and the matrix entries in the
//! evaluation form the numbers come from.
//!
//! A script binds each parameter to a variable of its own name, except where the name is
//! a keyword of the language or one of the script's own variables (`A`, `eom`, `np`, …):
//! that parameter's variable gets a `_` appended (`A` → `A_`, said in its comment), so a
//! name never changes what the script computes. Entries are written in the evaluation form
//! ([`ExprMatrix::numeric`](crate::matrices::ExprMatrix::numeric)), which is what
//! [`Derivation::linear_system`](crate::derivation::Derivation::linear_system) evaluates,
//! so the script's numbers agree with symdyn's to rounding.

use super::Report;
use crate::diagnostic::Error;
use crate::expr::{Expr, Symbol};
use crate::matrices::{MATRICES, MatrixSpec};
use std::collections::{BTreeMap, BTreeSet};

/// A target language of an export: its name in messages and the names a parameter may
/// not take.
pub(super) struct Language {
    /// `MATLAB`, `Python`.
    pub name: &'static str,
    /// Keywords and the script's own names.
    pub reserved: &'static [&'static str],
}

/// One nonzero entry of a matrix: row, column, expression (evaluation form), label.
pub(super) struct Entry {
    pub row: usize,
    pub col: usize,
    pub expr: Expr,
    pub label: String,
}

/// The nonzero entries of `spec`'s matrix in row-major order, parameters renamed to
/// their script `variables`.
pub(super) fn entries(
    report: &Report,
    spec: &MatrixSpec,
    variables: &BTreeMap<String, String>,
) -> Vec<Entry> {
    let rename = |s: &Symbol| {
        let to = variables.get(&s.name[..])?;
        (s.order == 0 && to[..] != s.name[..]).then(|| Expr::var(to))
    };
    let mat = report.der.lin.matrix(spec.kind);
    let mut out: Vec<Entry> = mat
        .nonzeros()
        .map(|(row, col, _)| Entry {
            row,
            col,
            expr: mat.numeric(row, col).subs(&rename),
            label: spec.model_entry_label(&report.der.model, row, col),
        })
        .collect();
    out.sort_by_key(|e| (e.row, e.col));
    out
}

/// The script's variable for each parameter: its own name, or with `_` appended (as
/// often as needed) where the name is reserved in `lang` or taken (`A` → `A_`).
pub(super) fn variables(report: &Report, lang: &Language) -> BTreeMap<String, String> {
    let params = &report.der.model.params;
    let mut taken: BTreeSet<String> = params.iter().map(|p| p.name.clone()).collect();
    let mut out = BTreeMap::new();
    for p in params {
        let mut name = p.name.clone();
        if lang.reserved.contains(&name.as_str()) {
            while lang.reserved.contains(&name.as_str()) || taken.contains(&name) {
                name.push('_');
            }
            taken.insert(name.clone());
        }
        out.insert(p.name.clone(), name);
    }
    out
}

/// Checks that the entries read only parameters (a linearization at q = q̇ = u = 0 has no
/// other symbols left; a rate or coordinate would have no form in the script).
pub(super) fn check(report: &Report, lang: &Language) -> Result<(), Error> {
    let params: BTreeSet<&str> = report
        .der
        .model
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    for spec in &MATRICES {
        let mat = report.der.lin.matrix(spec.kind);
        for (row, col, _) in mat.nonzeros() {
            let mut stray = None;
            mat.numeric(row, col).for_each_symbol(&mut |s| {
                if (s.order != 0 || !params.contains(&s.name[..])) && stray.is_none() {
                    stray = Some(s.to_string());
                }
            });
            if let Some(s) = stray {
                let label = spec.model_entry_label(&report.der.model, row, col);
                return Err(Error::message(format!(
                    "{label} reads `{s}`, which is not a parameter: it has no {} form",
                    lang.name
                )));
            }
        }
    }
    Ok(())
}

/// A parameter's unit and doc as a comment body: `[kg] sprung mass`, and which
/// parameter a renamed variable stands for (`parameter A: [m^2] …`).
pub(super) fn param_comment(name: &str, var: &str, unit: &str, doc: &str) -> String {
    let body = unit_and_doc(unit, doc);
    match (name == var, body.is_empty()) {
        (true, _) => body,
        (false, true) => format!("parameter {name}"),
        (false, false) => format!("parameter {name}: {body}"),
    }
}

fn unit_and_doc(unit: &str, doc: &str) -> String {
    let doc = crate::embed::one_line(doc);
    match (unit.is_empty(), doc.is_empty()) {
        (true, true) => String::new(),
        (true, false) => doc,
        (false, true) => format!("[{unit}]"),
        (false, false) => format!("[{unit}] {doc}"),
    }
}

#[cfg(test)]
mod tests {
    use crate::ParamValues;
    use crate::derivation::derive_source;
    use crate::output::{Format, render};

    /// `A` is a script's own name in both languages, `lambda` a Python keyword and `end`
    /// a MATLAB one; `A_` is taken by another parameter, so `A` becomes `A__`.
    const MODEL: &str = "model names;\n\
        param A = 2 [kg];\nparam A_ = 3 [kg];\nparam lambda = 5 [N/m];\nparam end = 7 [N/m];\n\
        coord x [m];\n\
        T = 1/2*(A + A_)*dot(x)^2;\nV = 1/2*(lambda + end)*x^2;\n";

    fn export(format: Format) -> String {
        let der = derive_source("names.sdm", MODEL).unwrap();
        render(&der, &ParamValues::new(), format).unwrap()
    }

    #[test]
    fn reserved_parameter_names_get_a_free_variable() {
        let m = export(Format::Matlab);
        assert!(m.contains("A__ = 2.0;  % parameter A: [kg]"), "{m}");
        assert!(m.contains("\nA_ = 3.0;  % [kg]"), "{m}");
        assert!(m.contains("end_ = 7.0;  % parameter end: [N/m]"), "{m}");
        assert!(m.contains("\nlambda = 5.0;"), "{m}");
        assert!(m.contains("eom.M(1, 1) = A_ + A__;"), "{m}");
        assert!(m.contains("eom.K(1, 1) = end_ + lambda;"), "{m}");
        let p = export(Format::Python);
        assert!(
            p.contains("    A__ = p[\"A\"]\n    A_ = p[\"A_\"]\n"),
            "{p}"
        );
        assert!(
            p.contains("    lambda_ = p[\"lambda\"]\n    end = p[\"end\"]\n"),
            "{p}"
        );
        assert!(p.contains("eom.K[0, 0] = end + lambda_"), "{p}");
    }
}
