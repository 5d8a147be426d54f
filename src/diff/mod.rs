//! `symdyn diff`: what a change of a model file did to its derived equations.
//!
//! Two derivations are compared by name, never by position, so that a coordinate added in
//! the middle does not shift every entry after it:
//!
//! - declarations: coordinates, inputs and parameters added, removed, or re-declared with
//!   another unit or input kind; parameters whose value changed;
//! - matrix entries: every entry of M, C, K, E0, E1 and G is keyed by its matrix and the
//!   names of its row and column (`K[z1, phi1]`). An entry *appeared* (zero before),
//!   *disappeared* (zero after) or *changed*: its normal form differs (the engine's
//!   canonical form, so equal expressions are equal trees) or its value does;
//! - modes: matched by the modal assurance criterion ([`crate::analysis::compute::mode_match`]).
//!
//! The derived equations are *equal* when nothing of the above differs: the exit code 0 of
//! `symdyn diff`. Mode shifts follow from entry changes, so they never differ alone.

pub mod cli;
mod html;
pub mod render;
pub mod revision;

use std::collections::BTreeMap;

use model_dsl::matrices::{MATRICES, MatrixSpec, Space};
use model_dsl::numeric::{LinearSystem, StateSpace};
use model_dsl::output::display;
use model_dsl::{Derivation, ParamValues};

use crate::Loaded;
use crate::analysis::compute::mode_match::{self, ModalSide};
pub use crate::analysis::compute::mode_match::{ModeComparison, ModeSummary};
pub use revision::RevisionError;

/// Why `symdyn diff` could not compare (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    /// A model, its parameters or its numbers (rendered with file:line:col).
    #[error(transparent)]
    Model(#[from] model_dsl::Error),
    /// Reading a file at a git revision.
    #[error(transparent)]
    Revision(#[from] RevisionError),
    /// The command line names the wrong number of files.
    #[error("{0}")]
    Usage(String),
    /// A model's modes cannot be computed.
    #[error("the modes of `{model}` cannot be computed")]
    Modes {
        /// Which side (its label).
        model: String,
        /// Why.
        #[source]
        source: model_dsl::numeric::NumericError,
    },
}

/// A declaration as the diff shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct Declaration {
    /// Its name.
    pub name: String,
    /// Its unit as written.
    pub unit: String,
    /// Its doc comment (first line).
    pub doc: String,
    /// For inputs, `displacement` or `force`; empty otherwise.
    pub kind: String,
    /// For parameters, the value (defaults with the side's parameter file applied).
    pub value: Option<f64>,
}

/// What happened to one kind of declaration (coordinates, inputs or parameters).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Declarations {
    /// Only in the new model, in its order.
    pub added: Vec<Declaration>,
    /// Only in the old model, in its order.
    pub removed: Vec<Declaration>,
    /// In both, with another unit or kind: (old, new).
    pub redeclared: Vec<(Declaration, Declaration)>,
}

impl Declarations {
    /// Whether nothing was added, removed or re-declared.
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty() && self.redeclared.is_empty()
    }
}

/// A parameter in both models whose value differs.
#[derive(Clone, Debug, PartialEq)]
pub struct ValueChange {
    /// The parameter.
    pub name: String,
    /// Its unit (the new model's).
    pub unit: String,
    /// Old value (defaults with the old side's parameter file applied).
    pub old: f64,
    /// New value.
    pub new: f64,
}

/// One side of a matrix entry: its display form and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct EntryForm {
    /// The entry in the engine's normal form (what is compared).
    pub normal: model_dsl::Expr,
    /// The symbolic entry as the printers show it (factored).
    pub expr: String,
    /// Its value at the side's parameter values.
    pub value: f64,
    /// Its unit (empty if unknown).
    pub unit: String,
}

/// A matrix entry that appeared, disappeared or changed.
#[derive(Clone, Debug, PartialEq)]
pub struct EntryChange {
    /// `K[z1, phi1]`.
    pub label: String,
    /// Before (`None`: it appeared).
    pub old: Option<EntryForm>,
    /// After (`None`: it disappeared).
    pub new: Option<EntryForm>,
}

/// Everything `symdyn diff` reports.
#[derive(Clone, Debug)]
pub struct ModelDiff {
    /// What the old side is called (a path, or `REV:path`).
    pub old_label: String,
    /// What the new side is called.
    pub new_label: String,
    /// Coordinates added, removed, re-declared.
    pub coordinates: Declarations,
    /// Inputs added, removed, re-declared.
    pub inputs: Declarations,
    /// Parameters added, removed, re-declared.
    pub parameters: Declarations,
    /// Parameters whose value changed, in the new model's order.
    pub values: Vec<ValueChange>,
    /// Entries that appeared, disappeared or changed, by matrix (table order), then row,
    /// then column (the new model's order, then names only the old model has).
    pub entries: Vec<EntryChange>,
    /// The modes before and after.
    pub modes: ModeComparison,
}

impl ModelDiff {
    /// Whether the derived equations are equal (module docs): exit code 0.
    pub fn is_equal(&self) -> bool {
        self.coordinates.is_empty()
            && self.inputs.is_empty()
            && self.parameters.is_empty()
            && self.values.is_empty()
            && self.entries.is_empty()
    }
}

/// One side of the comparison: a derivation evaluated at its parameter values.
pub struct Side<'a> {
    /// The symbolic derivation.
    pub der: &'a Derivation,
    /// Every parameter's value (defaults with the side's overrides).
    pub values: ParamValues,
    /// The numeric matrices.
    pub sys: LinearSystem,
    /// Their state-space form.
    pub ss: StateSpace,
}

impl<'a> Side<'a> {
    /// Evaluates `loaded` at its parameter values.
    pub fn new(loaded: &'a Loaded) -> Result<Side<'a>, DiffError> {
        let der = &loaded.derivation;
        let values = der.param_values(&loaded.values)?;
        let sys = der.linear_system(&loaded.values)?;
        let ss = sys.state_space().map_err(|e| der.state_space_error(e))?;
        Ok(Side {
            der,
            values,
            sys,
            ss,
        })
    }

    /// The side's modes as [`mode_match`] compares them.
    pub fn modal(&self) -> ModalSide<'_> {
        ModalSide {
            ss: &self.ss,
            coordinates: &self.sys.coordinates,
            mass: &self.sys.m,
        }
    }
}

/// Compares two loaded models; `old_label` and `new_label` name them in the output.
pub fn compare(
    old: &Loaded,
    old_label: &str,
    new: &Loaded,
    new_label: &str,
) -> Result<ModelDiff, DiffError> {
    let a = Side::new(old)?;
    let b = Side::new(new)?;
    let (ma, mb) = (&a.der.model, &b.der.model);
    let coords = |m: &model_dsl::Model| {
        m.coords
            .iter()
            .map(|c| declared(&c.name, &c.unit, &c.doc, "", None))
            .collect::<Vec<_>>()
    };
    let inputs = |m: &model_dsl::Model| {
        m.inputs
            .iter()
            .map(|u| declared(&u.name, &u.unit, &u.doc, u.kind.name(), None))
            .collect::<Vec<_>>()
    };
    let params = |m: &model_dsl::Model, values: &model_dsl::ParamValues| {
        m.params
            .iter()
            .map(|p| declared(&p.name, &p.unit, &p.doc, "", values.get(&p.name).copied()))
            .collect::<Vec<_>>()
    };
    let values = mb
        .params
        .iter()
        .filter_map(|p| {
            let old = *a.values.get(&p.name)?;
            let new = b.values[&p.name];
            (old != new).then(|| ValueChange {
                name: p.name.clone(),
                unit: p.unit.clone(),
                old,
                new,
            })
        })
        .collect();
    let modes =
        mode_match::compare(a.modal(), b.modal()).map_err(|(side, source)| DiffError::Modes {
            model: if side == 0 { old_label } else { new_label }.to_string(),
            source,
        })?;
    Ok(ModelDiff {
        old_label: old_label.to_string(),
        new_label: new_label.to_string(),
        coordinates: declarations(&coords(ma), &coords(mb)),
        inputs: declarations(&inputs(ma), &inputs(mb)),
        parameters: declarations(&params(ma, &a.values), &params(mb, &b.values)),
        values,
        entries: entry_changes(&a, &b),
        modes,
    })
}

fn declared(name: &str, unit: &str, doc: &str, kind: &str, value: Option<f64>) -> Declaration {
    Declaration {
        name: name.to_string(),
        unit: unit.to_string(),
        doc: doc.lines().next().unwrap_or_default().to_string(),
        kind: kind.to_string(),
        value,
    }
}

fn declarations(old: &[Declaration], new: &[Declaration]) -> Declarations {
    let find = |list: &[Declaration], name: &str| list.iter().find(|d| d.name == name).cloned();
    let mut out = Declarations::default();
    for d in new {
        match find(old, &d.name) {
            None => out.added.push(d.clone()),
            Some(o) if o.unit != d.unit || o.kind != d.kind => out.redeclared.push((o, d.clone())),
            Some(_) => {}
        }
    }
    out.removed = old
        .iter()
        .filter(|d| find(new, &d.name).is_none())
        .cloned()
        .collect();
    out
}

/// The names of a space in both models: the new model's order, then the old-only names.
fn merged_names(a: &Side, b: &Side, space: Space) -> Vec<String> {
    let names = |r: &Side| -> Vec<String> {
        let m = &r.der.model;
        let n = space.size(m.coords.len(), m.inputs.len());
        (0..n).map(|j| space.name(m, j).to_string()).collect()
    };
    let mut out = names(b);
    for n in names(a) {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// The nonzero entries of one matrix of one side, by (row name, column name).
fn entries_by_name(r: &Side, spec: &MatrixSpec) -> BTreeMap<(String, String), EntryForm> {
    let m = &r.der.model;
    let numeric = r.sys.matrix(spec.kind);
    let units = m.units.as_ref();
    r.der
        .lin
        .matrix(spec.kind)
        .nonzeros()
        .map(|(i, j, e)| {
            let key = (
                spec.rows.name(m, i).to_string(),
                spec.cols.name(m, j).to_string(),
            );
            let unit = units
                .and_then(|u| u.entry(spec, i, j))
                .map_or_else(String::new, |d| d.to_string());
            let form = EntryForm {
                normal: e.clone(),
                expr: display(e).to_string(),
                value: numeric[(i, j)],
                unit,
            };
            (key, form)
        })
        .collect()
}

fn entry_changes(a: &Side, b: &Side) -> Vec<EntryChange> {
    let mut out = Vec::new();
    for spec in &MATRICES {
        let (old, new) = (entries_by_name(a, spec), entries_by_name(b, spec));
        let rows = merged_names(a, b, spec.rows);
        let cols = merged_names(a, b, spec.cols);
        for row in &rows {
            for col in &cols {
                let key = (row.clone(), col.clone());
                let (o, n) = (old.get(&key), new.get(&key));
                if o.is_none() && n.is_none() {
                    continue;
                }
                let same = match (o, n) {
                    (Some(o), Some(n)) => o.normal == n.normal && o.value == n.value,
                    _ => false,
                };
                if !same {
                    out.push(EntryChange {
                        label: spec.entry_label(row, col),
                        old: o.cloned(),
                        new: n.cloned(),
                    });
                }
            }
        }
    }
    out
}
