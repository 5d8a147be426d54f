//! What the MATLAB and Python exports share: the check that every name the script
//! declares is a free name of the target language, and the matrix entries in the
//! evaluation form the numbers come from.
//!
//! A script binds each parameter to a variable of its own name, except where the name is
//! a keyword of the language or one of the script's own variables (`A`, `eom`, `np`, …),
//! is not ASCII (`é`, which Octave cannot parse and Python would read under NFKC) or is
//! longer than the language allows (MATLAB: 63): that parameter's variable is made from
//! the name ([`variables`]: `A` → `A_`, `é` → `e`, said in its comment), so a name never
//! changes what the script computes. Entries are written in the evaluation form
//! ([`ExprMatrix::numeric`](crate::matrices::ExprMatrix::numeric)), which is what
//! [`Derivation::linear_system`](crate::derivation::Derivation::linear_system) evaluates,
//! so the script's numbers agree with symdyn's to rounding.

use super::Report;
use crate::diagnostic::Error;
use crate::expr::{Expr, Symbol};
use crate::matrices::{ExprMatrix, MATRICES, MatrixKind, MatrixSpec};
use std::collections::{BTreeMap, BTreeSet};

/// A target language of an export: its name in messages and the names a parameter may
/// not take.
pub(super) struct Language {
    /// `MATLAB`, `Python`.
    pub name: &'static str,
    /// Keywords and the script's own names.
    pub reserved: &'static [&'static str],
    /// The longest identifier (MATLAB's `namelengthmax` is 63).
    pub max_len: usize,
    /// Whether an identifier starts with a letter (MATLAB: not with `_`).
    pub letter_first: bool,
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
    let label = |row, col| spec.model_entry_label(&report.der.model, row, col);
    matrix_entries(report.der.lin.matrix(spec.kind), &label, variables)
}

/// The nonzero entries of `mat` in row-major order, labelled by `label(row, col)`,
/// parameters renamed to their script `variables`.
fn matrix_entries(
    mat: &ExprMatrix,
    label: &dyn Fn(usize, usize) -> String,
    variables: &BTreeMap<String, String>,
) -> Vec<Entry> {
    let rename = |s: &Symbol| {
        let to = variables.get(&s.name[..])?;
        (s.order == 0 && to[..] != s.name[..]).then(|| Expr::var(to))
    };
    let mut out: Vec<Entry> = mat
        .nonzeros()
        .map(|(row, col, _)| Entry {
            row,
            col,
            expr: mat.numeric(row, col).subs(&rename),
            label: label(row, col),
        })
        .collect();
    out.sort_by_key(|e| (e.row, e.col));
    out
}

/// What a script needs to solve the static equilibrium q* again at other parameter
/// values: the whole model's G and K at the shifted point (before any `--freeze`:
/// [`OperatingPoint::static_load`](crate::derivation::OperatingPoint::static_load)), as
/// functions of the parameters and of the parameters holding q*.
pub(super) struct Equilibrium<'a> {
    /// Each coordinate of the whole model and the parameter holding its q*, in model order.
    pub coordinates: Vec<(&'a str, &'a str)>,
    /// G's nonzero entries (`G[th]`).
    pub load: Vec<Entry>,
    /// K's nonzero entries (`K[x, th]`), ∂G/∂q*.
    pub stiffness: Vec<Entry>,
}

/// The [`Equilibrium`] of a derivation linearized at its static equilibrium, else `None`.
pub(super) fn equilibrium<'a>(
    report: &'a Report,
    variables: &BTreeMap<String, String>,
) -> Option<Equilibrium<'a>> {
    let point = report.der.operating_point.as_ref()?;
    let coordinates: Vec<(&str, &str)> = point
        .coordinates
        .iter()
        .zip(&point.parameters)
        .map(|((c, _), p)| (c.as_str(), p.as_str()))
        .collect();
    let name = |i: usize| coordinates.get(i).map_or("", |c| c.0);
    let load = |row: usize, _| MatrixKind::G.spec().entry_label(name(row), "");
    let stiffness = |row: usize, col: usize| MatrixKind::K.spec().entry_label(name(row), name(col));
    Some(Equilibrium {
        load: matrix_entries(&point.static_load, &load, variables),
        stiffness: matrix_entries(&point.stiffness, &stiffness, variables),
        coordinates,
    })
}

/// The script's variable for each parameter: its own name where that is a valid and free
/// identifier of `lang` (ASCII, at most `lang.max_len` characters, starting as `lang`
/// requires, not reserved); otherwise the name in ASCII
/// ([`names::ascii_identifier`](crate::names::ascii_identifier): `é` → `e`, `λ` → `u3bb`),
/// prefixed with `v` where it does not start with a letter and `lang` needs one, cut to
/// `lang.max_len`, with `_` appended (as often as needed) while it is reserved or taken
/// (`A` → `A_`). Deterministic, in the model's order; the names kept as they are are
/// taken first, so a made variable never takes one. [`param_comment`] says which
/// parameter a made variable stands for.
pub(super) fn variables(report: &Report, lang: &Language) -> BTreeMap<String, String> {
    let params = &report.der.model.params;
    let kept = |name: &str| valid(name, lang) && !lang.reserved.contains(&name);
    let mut taken: BTreeSet<String> = params
        .iter()
        .filter(|p| kept(&p.name))
        .map(|p| p.name.clone())
        .collect();
    let mut out = BTreeMap::new();
    for p in params {
        if kept(&p.name) {
            out.insert(p.name.clone(), p.name.clone());
            continue;
        }
        let mut base = crate::names::ascii_identifier(&p.name);
        if base.is_empty()
            || (lang.letter_first && !base.starts_with(|c: char| c.is_ascii_alphabetic()))
        {
            base.insert(0, 'v');
        }
        let mut suffix = usize::from(lang.reserved.contains(&base.as_str()));
        let name = loop {
            let cut = lang.max_len.saturating_sub(suffix).max(1);
            let candidate = format!("{}{}", &base[..base.len().min(cut)], "_".repeat(suffix));
            if !lang.reserved.contains(&candidate.as_str()) && !taken.contains(&candidate) {
                break candidate;
            }
            suffix += 1;
        };
        taken.insert(name.clone());
        out.insert(p.name.clone(), name);
    }
    out
}

/// Whether `name` is an identifier of `lang` as it is: ASCII letters, digits and `_`, a
/// letter first where `lang` needs one (MATLAB), at most `lang.max_len` characters.
fn valid(name: &str, lang: &Language) -> bool {
    let first_ok =
        name.starts_with(|c: char| c.is_ascii_alphabetic() || (c == '_' && !lang.letter_first));
    first_ok
        && name.len() <= lang.max_len
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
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
    // The whole model's G and K at the operating point, labelled by its coordinates (a
    // frozen one has left the derivation's).
    let whole = report
        .der
        .operating_point
        .as_ref()
        .into_iter()
        .flat_map(|p| {
            let name = move |i: usize| p.coordinates.get(i).map_or("", |c| c.0.as_str());
            [
                (MatrixKind::G.spec(), &p.static_load),
                (MatrixKind::K.spec(), &p.stiffness),
            ]
            .map(move |(spec, mat)| {
                let label = move |i: usize, j: usize| spec.entry_label(name(i), name(j));
                (mat, Box::new(label) as Box<dyn Fn(usize, usize) -> String>)
            })
        });
    let own = MATRICES.iter().map(|spec| {
        let label = move |i: usize, j: usize| spec.model_entry_label(&report.der.model, i, j);
        (
            report.der.lin.matrix(spec.kind),
            Box::new(label) as Box<dyn Fn(usize, usize) -> String>,
        )
    });
    for (mat, label) in own.chain(whole) {
        for (row, col, _) in mat.nonzeros() {
            let mut stray = None;
            mat.numeric(row, col).for_each_symbol(&mut |s| {
                if (s.order != 0 || !params.contains(&s.name[..])) && stray.is_none() {
                    stray = Some(s.to_string());
                }
            });
            if let Some(s) = stray {
                return Err(Error::message(format!(
                    "{} reads `{s}`, which is not a parameter: it has no {} form",
                    label(row, col),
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
    // A model name is an identifier, but it is model text all the same.
    let name = crate::embed::one_line(name);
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
            p.contains("    A__ = p[\"A\"]  # parameter A\n    A_ = p[\"A_\"]\n"),
            "{p}"
        );
        assert!(
            p.contains("    lambda_ = p[\"lambda\"]  # parameter lambda\n    end = p[\"end\"]\n"),
            "{p}"
        );
        assert!(p.contains("eom.K[0, 0] = end + lambda_"), "{p}");
    }

    /// Non-ASCII names become ASCII variables (`é` → `e`, and `e_` where `e` is taken),
    /// MATLAB's are at most 63 characters and start with a letter; each distinct.
    #[test]
    fn variables_are_ascii_bounded_and_distinct() {
        let long = "k".repeat(70);
        let model = format!(
            "model names;\nparam e = 1 [kg];\nparam \u{e9} = 2 [kg];\nparam \u{3bb} = 3 [N/m];\n\
             param _k = 4 [N/m];\nparam {long}a = 5 [N/m];\nparam {long}b = 6 [N/m];\ncoord x [m];\n\
             T = 1/2*(e + \u{e9})*dot(x)^2;\nV = 1/2*(\u{3bb} + _k + {long}a + {long}b)*x^2;\n"
        );
        let der = derive_source("names.sdm", &model).unwrap();
        let m = render(&der, &ParamValues::new(), Format::Matlab).unwrap();
        assert!(m.contains("\ne = 1.0;  % [kg]\n"), "{m}");
        assert!(m.contains("\ne_ = 2.0;  % parameter \u{e9}: [kg]\n"), "{m}");
        assert!(
            m.contains("\nu3bb = 3.0;  % parameter \u{3bb}: [N/m]\n"),
            "{m}"
        );
        assert!(m.contains("\nv_k = 4.0;  % parameter _k: [N/m]\n"), "{m}");
        let (a, b) = (
            format!("\n{} = 5.0;", &long[..63]),
            format!("\n{}_ = 6.0;", &long[..62]),
        );
        assert!(m.contains(&a) && m.contains(&b), "{m}");
        let p = render(&der, &ParamValues::new(), Format::Python).unwrap();
        assert!(
            p.contains("    e_ = p[\"\u{e9}\"]  # parameter \u{e9}\n"),
            "{p}"
        );
        assert!(p.contains("    _k = p[\"_k\"]\n"), "{p}");
        assert!(p.contains(&format!("    {long}b = p[")), "{p}");
    }
}
