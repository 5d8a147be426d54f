//! Where a matrix entry that is not finite at the parameter values, or too large to
//! expand, comes from: the stated term (of `T`, `V`, `D` or `Q[x]`, [`Model::terms`])
//! whose own contribution to the entry is not finite (with the parameters in it and their
//! values), or whose own expansion exhausts the budget.
//!
//! The linearization is linear in the energies and forces (each matrix is a sum of second
//! or first derivatives of them at the operating point), so an entry is the sum of its
//! terms' contributions, ∂²(Σ tᵢ)/∂a∂b = Σ ∂²tᵢ/∂a∂b; a term's contribution is found by
//! linearizing a model that holds that term alone. Only the error path pays for this.

use crate::diagnostic::Diagnostic;
use crate::expr::Budget;
use crate::expr::Expr;
#[cfg(feature = "numeric")]
use crate::expr::Symbol;
#[cfg(feature = "numeric")]
use crate::linearize::linearize;
use crate::linearize::{EntryTooLarge, linearize_within};
#[cfg(feature = "numeric")]
use crate::matrices::MatrixKind;
#[cfg(feature = "numeric")]
use crate::model::InputKind;
#[cfg(feature = "numeric")]
use crate::model::ParamValues;
use crate::model::{Model, StatedTerm, TermOf};
#[cfg(feature = "numeric")]
use crate::number_style::Style;
#[cfg(feature = "numeric")]
use std::collections::BTreeMap;

/// At most this many terms are linearized one by one to find the culprit.
const MAX_TERMS: usize = 2000;

/// At most this many terms are linearized one by one for the review page's provenance
/// ([`provenance`]); a model with more has the rest unattributed (and the page says so).
#[cfg(feature = "numeric")]
pub(crate) const PROVENANCE_TERMS: usize = 20_000;

#[cfg(feature = "numeric")]
/// What adds to a matrix entry: a stated term of `T`, `V`, `D` or `Q[x]`, or the
/// declaration `force u [unit] on x;` of a force input (which adds `u` to `Q[x]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Source {
    /// `model.terms[k]`.
    Term(usize),
    /// The declaration of `model.inputs[k]`.
    ForceInput(usize),
}

#[cfg(feature = "numeric")]
/// The provenance of every nonzero entry: the sources whose own contribution to it is
/// nonzero (module docs: an entry is the sum of its terms' contributions), in file order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Provenance {
    /// By (matrix, row, column).
    pub(crate) sources: BTreeMap<(MatrixKind, usize, usize), Vec<Source>>,
    /// Terms past [`PROVENANCE_TERMS`], not attributed.
    pub(crate) unattributed: usize,
}

#[cfg(feature = "numeric")]
/// Every entry's sources: each stated term linearized alone (the linearization is linear
/// in the energies and forces), then what `Q[x]` holds beyond its stated terms (the
/// `force … on x` declarations) linearized alone and attributed to those declarations.
pub(crate) fn provenance(model: &Model) -> Provenance {
    // The linearization reads no parameter: a blank without them is cheaper to clone.
    let blank = Model {
        params: Vec::new(),
        ..without_energies(model)
    };
    let mut out = Provenance {
        unattributed: model.terms.len().saturating_sub(PROVENANCE_TERMS),
        ..Provenance::default()
    };
    let record = |one: &Model, source: Source, out: &mut Provenance| {
        let Ok(lin) = linearize(one) else {
            return;
        };
        for kind in MatrixKind::ALL {
            for (i, j, _) in lin.matrix(kind).nonzeros() {
                out.sources.entry((kind, i, j)).or_default().push(source);
            }
        }
    };
    for (k, term) in model.terms.iter().enumerate().take(PROVENANCE_TERMS) {
        record(&holding(&blank, term), Source::Term(k), &mut out);
    }
    if model.terms.is_empty() {
        return out;
    }
    // `force u on x` adds `u` to Q[x] without a stated term: Q[x] less its stated terms.
    for (i, q) in model.forces.iter().enumerate() {
        let stated = model.terms.iter().filter(|t| t.of == TermOf::Force(i));
        let rest = Expr::add(std::iter::once(q.clone()).chain(stated.map(|t| t.expr.neg())));
        let rest = rest.expand();
        if rest.is_zero() {
            continue;
        }
        let mut names = Vec::new();
        rest.for_each_symbol(&mut |s| names.push(s.name.to_string()));
        for (k, input) in model.inputs.iter().enumerate() {
            if input.kind == InputKind::Force && names.contains(&input.name) {
                // The declaration's own contribution: `u` in Q[x].
                let mut one = blank.clone();
                one.forces[i] = Expr::var(&input.name);
                record(&one, Source::ForceInput(k), &mut out);
            }
        }
    }
    for sources in out.sources.values_mut() {
        sources.sort();
    }
    out
}

/// The error for entry (`row`, `col`) of `kind`, not finite at `values`: at the term it
/// comes from, `None` if the model has no stated terms (built without a model file).
#[cfg(feature = "numeric")]
pub(crate) fn non_finite_entry(
    model: &Model,
    (kind, row, col): (MatrixKind, usize, usize),
    values: &ParamValues,
    message: String,
) -> Option<Diagnostic> {
    let blank = without_energies(model);
    let value = |s: &Symbol| {
        if s.order == 0 {
            values.get(&*s.name).copied()
        } else {
            None
        }
    };
    let mut first_contributing = None;
    for term in model.terms.iter().take(MAX_TERMS) {
        let Ok(lin) = linearize(&holding(&blank, term)) else {
            continue;
        };
        let matrix = lin.matrix(kind);
        if matrix.numeric(row, col).is_zero() {
            continue;
        }
        let contribution = matrix.get(row, col);
        if matrix.numeric(row, col).eval(&value).is_err() {
            return Some(blamed(model, term, &contribution, values, message));
        }
        first_contributing.get_or_insert((term, contribution));
    }
    // Each term finite, the sum not (an overflow): the first term that contributes.
    let (term, contribution) = first_contributing?;
    Some(blamed(model, term, &contribution, values, message).note(
        "each term's contribution is finite; their sum is not (the values overflow)",
        None,
    ))
}

/// The error for an entry whose expanded form exceeds the budget: at the stated term where
/// the expansions, term by term and sharing one budget, run out of it. `None` if the model
/// has no stated terms.
pub(crate) fn too_large_entry(model: &Model, too_large: EntryTooLarge) -> Option<Diagnostic> {
    let spec = too_large.kind.spec();
    let label = spec.entry_label(
        spec.rows.name(model, too_large.row),
        spec.cols.name(model, too_large.col),
    );
    let (message, hint) = match too_large.printed_nodes {
        None => (
            format!(
                "{label} is too large to expand: its normal form would need more than {} terms",
                too_large.limit
            ),
            "expanding multiplies products of sums out; a `let` that multiplies a sum \
             by itself (`let a1 = a0*a0 + a0;`) doubles the size at every line",
        ),
        Some(nodes) => (
            format!(
                "{label} is too large to write out: it would print as {} nodes, more than \
                 the limit of {}",
                readable_count(nodes),
                too_large.limit
            ),
            "a `let` used twice is stored once, but every printed form, the generated code \
             and evaluation write it out at each use; a `let` that uses the one \
             before it twice (`let l1 = sin(l0) + cos(l0);`) doubles the size at every line",
        ),
    };
    let blank = without_energies(model);
    let mut budget = Budget::new(match too_large.printed_nodes {
        None => too_large.limit,
        Some(_) => Budget::DERIVATION,
    });
    let term = model
        .terms
        .iter()
        .take(MAX_TERMS)
        .find(|term| linearize_within(&holding(&blank, term), &mut budget).is_err())
        .or(model.terms.first())?;
    Some(
        Diagnostic::error(term.span, message)
            .to(term.end)
            .note(
                format!("from this term of {}", statement(model, term.of)),
                None,
            )
            .note(hint, None),
    )
}

/// A node count for a message: exact, or `more than 10^19` where the count saturated.
fn readable_count(n: u64) -> String {
    if n == u64::MAX {
        "more than 10^19".to_string()
    } else {
        n.to_string()
    }
}

/// The error at `term`, noting its contribution and the parameters in it.
#[cfg(feature = "numeric")]
fn blamed(
    model: &Model,
    term: &StatedTerm,
    contribution: &Expr,
    values: &ParamValues,
    message: String,
) -> Diagnostic {
    let mut d = Diagnostic::error(term.span, message)
        .to(term.end)
        .note(
            format!("from this term of {}", statement(model, term.of)),
            None,
        )
        .note(format!("its contribution is {contribution}"), None);
    let mut names = Vec::new();
    contribution.for_each_symbol(&mut |s| names.push(s.name.to_string()));
    let involved: Vec<String> = model
        .params
        .iter()
        .filter(|p| names.contains(&p.name))
        .map(|p| {
            let value = values.get(&p.name).copied().unwrap_or(p.value);
            format!("{} = {}", p.name, readable(value))
        })
        .collect();
    if !involved.is_empty() {
        d = d.note(format!("with {}", involved.join(", ")), None);
    }
    d
}

/// A parameter value as the printers write it (`1370`, `0.25`), in exponent form when
/// that is shorter (`1e308`, not 309 digits).
#[cfg(feature = "numeric")]
fn readable(x: f64) -> String {
    let exact = Style::Exact.format(x);
    let exponent = format!("{x:e}");
    if exponent.len() < exact.len() {
        exponent
    } else {
        exact
    }
}

/// `V`, or `Q[x]` with its coordinate.
pub(crate) fn statement(model: &Model, of: TermOf) -> String {
    match of {
        TermOf::Force(i) => format!("Q[{}]", model.coords[i].name),
        other => other.to_string(),
    }
}

/// The model's declarations with no energy and no force.
fn without_energies(model: &Model) -> Model {
    Model {
        name: model.name.clone(),
        doc: Vec::new(),
        params: model.params.clone(),
        coords: model.coords.clone(),
        inputs: model.inputs.clone(),
        kinetic: Expr::zero(),
        potential: Expr::zero(),
        dissipation: Expr::zero(),
        forces: vec![Expr::zero(); model.coords.len()],
        stated: model.stated.clone(),
        terms: Vec::new(),
        warnings: Vec::new(),
        units: None,
        operating_point: None,
    }
}

/// `blank` holding `term` alone.
fn holding(blank: &Model, term: &StatedTerm) -> Model {
    use crate::syntax::ast::Energy;
    let mut one = blank.clone();
    let slot = match term.of {
        TermOf::Energy(Energy::Kinetic) => &mut one.kinetic,
        TermOf::Energy(Energy::Potential) => &mut one.potential,
        TermOf::Energy(Energy::Dissipation) => &mut one.dissipation,
        TermOf::Force(i) => &mut one.forces[i],
    };
    *slot = term.expr.clone();
    one
}

#[cfg(all(test, feature = "numeric"))]
mod tests {
    use crate::{ParamValues, derive_source};

    fn error(v: &str) -> String {
        let text = format!(
            "param m = 1 [kg];\nparam k = 6e307 [N/m];\nparam h = 6e307 [N/m];\ncoord x [m];\n\
             T = 1/2*m*dot(x)^2;\n{v}\n"
        );
        let der = derive_source("b.sdm", &text).unwrap();
        der.linear_system(&ParamValues::new())
            .unwrap_err()
            .to_string()
    }

    /// 2k and 2h are finite (1.2e308), their sum is not: the first term that contributes
    /// is blamed, saying so.
    #[test]
    fn an_overflowing_sum_of_finite_terms_blames_the_first() {
        let e = error("V = k*x^2 + h*x^2;");
        assert!(
            e.contains("K[x, x] = 2*h + 2*k: the value is not a finite number"),
            "{e}"
        );
        assert!(e.contains("--> b.sdm:6:5\n"), "{e}");
        assert!(e.contains("= note: its contribution is 2*k\n"), "{e}");
        assert!(e.contains("= note: with k = 6e307\n"), "{e}");
        assert!(e.contains("their sum is not (the values overflow)"), "{e}");
    }

    /// The term that overflows alone is blamed, not the first one.
    #[test]
    fn the_term_that_overflows_alone_is_blamed() {
        let e = error("V = k*x^2 + h*x^2*100;");
        assert!(e.contains("--> b.sdm:6:13\n"), "{e}");
        assert!(e.contains("= note: its contribution is 200*h\n"), "{e}");
        assert!(e.contains("= note: with h = 6e307\n"), "{e}");
        assert!(!e.contains("their sum"), "{e}");
    }
}
