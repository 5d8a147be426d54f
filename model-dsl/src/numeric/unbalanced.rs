//! A linearization about a point that is not a static equilibrium (issue 20.5).
//!
//! Without `--equilibrium` a model is linearized at q = 0. When its static load there,
//! G = ∂V/∂q − Q at q = 0 and u = 0, is not zero, q = 0 is not a rest position: the
//! model would move away from it. That matters when a matrix of the linearization
//! depends on q (the symbolic part, `crate::validate::coordinate_dependence`: `V` not
//! quadratic in q, `T` or `D` holding a coordinate, `Q[x]` not affine): then M, C or K at
//! the rest position q* differ from those at q = 0, and so do the modes. A model whose
//! matrices are the same at every q (a linear model under gravity) has the same
//! linearization at q* and is not warned; nor is one that states its operating point
//! (`operating_point zero;`, [`crate::model::StatedOperatingPoint`]), nor a derivation
//! at its equilibrium.
//!
//! [`Derivation::unbalanced`] gives the numbers (G at the parameter values, per
//! coordinate with its unit) for the analysis report; [`Derivation::unbalanced_warning`]
//! the rustc-style warning that `check`, `derive`, `emit`, `fmu` and `analyze` print.

use crate::derivation::Derivation;
use crate::diagnostic::Diagnostic;
use crate::matrices::MatrixKind;
use crate::model::{ParamValues, TermOf};
use crate::number_style::Style;
use crate::syntax::ast::Energy;
use crate::validate::coordinate_dependence;

/// At most this many entries of G are written out; the rest are counted.
const LISTED_ENTRIES: usize = 4;

/// q = 0 is not a static equilibrium and the linearization depends on where the model
/// rests.
#[derive(Clone, Debug, PartialEq)]
pub struct Unbalanced {
    /// The nonzero entries of G at the parameter values, in model order: the
    /// coordinate's name, the value and its unit (empty when unknown).
    pub load: Vec<(String, f64, String)>,
    /// The number of coordinates.
    pub coordinates: usize,
    /// The statement that makes a matrix depend on q.
    pub of: TermOf,
    /// What `of` is called in messages (`V`, `Q[x]`).
    pub statement: String,
}

impl Unbalanced {
    /// The matrices that `of` makes depend on q: `K` for `V`, `M` for `T`, `C` for `D`,
    /// and `K`, `C` and `E0` for a generalized force.
    pub fn matrices(&self) -> &'static str {
        match self.of {
            TermOf::Energy(Energy::Potential) => "K",
            TermOf::Energy(Energy::Kinetic) => "M",
            TermOf::Energy(Energy::Dissipation) => "C",
            TermOf::Force(_) => "K, C or E0",
        }
    }

    /// `G[x] = -24.5250 N, G[th] = -0.9000 N*m`: the first `LISTED_ENTRIES` nonzero
    /// entries in the report's display form, then how many more.
    pub fn load_text(&self) -> String {
        let mut parts: Vec<String> = self
            .load
            .iter()
            .take(LISTED_ENTRIES)
            .map(|(name, value, unit)| {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!("G[{name}] = {}{unit}", Style::Display.of(*value))
            })
            .collect();
        if self.load.len() > LISTED_ENTRIES {
            parts.push(format!(
                "… ({} of the {} entries are not zero)",
                self.load.len(),
                self.coordinates
            ));
        }
        parts.join(", ")
    }

    /// Why it matters, one sentence (the warning's note, the report's header).
    pub fn consequence(&self) -> String {
        format!(
            "`{}` makes {} depend on the coordinates, so the linearization at the rest \
             position q* (where G = 0) differs from this one, and so do the modes",
            self.statement,
            self.matrices()
        )
    }
}

/// What fixes it, for the warning's note and the report.
pub(crate) const REMEDY: &str = "`--equilibrium` linearizes at the static equilibrium q* (`derive`, \
    `analyze`, `emit`, `fmu`); a model linearized at q = 0 on purpose says so once, with \
    `operating_point zero;` after a `///` line saying why";

impl Derivation {
    /// `Some` when the model is linearized at q = 0, G there is not zero at `values`
    /// (overriding the defaults) and a matrix depends on q (see the module docs); `None`
    /// at an equilibrium, for a model that states its operating point, or when an entry
    /// of G does not evaluate (the error is reported where the matrices are evaluated).
    pub fn unbalanced(&self, values: &ParamValues) -> Option<Unbalanced> {
        if self.operating_point.is_some() || self.model.operating_point.is_some() {
            return None;
        }
        let dependence = coordinate_dependence(&self.model)?;
        let all = self.param_values(values).ok()?;
        let value = |s: &crate::Symbol| {
            if s.order == 0 {
                all.get(&*s.name).copied()
            } else {
                None
            }
        };
        let g = self.lin.matrix(MatrixKind::G);
        let spec = MatrixKind::G.spec();
        let mut load = Vec::new();
        for (i, _, _) in g.nonzeros() {
            let x = g.numeric(i, 0).eval(&value).ok()?;
            if x != 0.0 {
                let unit = self
                    .model
                    .units
                    .as_ref()
                    .and_then(|u| u.entry(spec, i, 0))
                    .map_or_else(String::new, |d| d.to_string());
                load.push((self.model.coords[i].name.clone(), x, unit));
            }
        }
        if load.is_empty() {
            return None;
        }
        let statement = match dependence.of {
            TermOf::Force(i) => format!("Q[{}]", self.model.coords[i].name),
            of => of.to_string(),
        };
        Some(Unbalanced {
            load,
            coordinates: self.model.coords.len(),
            of: dependence.of,
            statement,
        })
    }

    /// The warning for [`Derivation::unbalanced`]: at the first stated term that makes a
    /// matrix depend on q, with the size of G and the option that fixes it.
    pub fn unbalanced_warning(&self, values: &ParamValues) -> Option<Diagnostic> {
        let u = self.unbalanced(values)?;
        let message = format!(
            "the model is linearized at q = 0, which is not a static equilibrium: {}",
            u.load_text()
        );
        let term = coordinate_dependence(&self.model).and_then(|d| d.term);
        let warning = match term {
            Some((start, end)) => Diagnostic::warning(start, message)
                .to(end)
                .note(format!("this term of {}", u.consequence()), None),
            None => Diagnostic {
                located: false,
                ..Diagnostic::warning(proc_macro2::Span::call_site(), message)
            }
            .note(u.consequence(), None),
        };
        Some(warning.note(REMEDY, None))
    }
}
