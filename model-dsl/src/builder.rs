//! Building a [`Model`] from Rust, without a model file: for generated families of models
//! (chains, grids) and for tests and benchmarks.

use crate::diagnostic::{Diagnostic, Error};
use crate::expr::{Expr, Symbol};
use crate::model::{Coord, Input, InputKind, Model, Param};
use proc_macro2::Span;
use std::collections::{HashMap, HashSet};

/// Declares names and adds energy terms; [`ModelBuilder::build`] checks the names.
pub(crate) struct ModelBuilder {
    model: Model,
    names: HashSet<String>,
    duplicates: Vec<String>,
    /// Terms of T, V, D, collected and summed once in `build` (summing as they come
    /// would re-sort the growing sum each time).
    terms: [Vec<Expr>; 3],
}

impl ModelBuilder {
    /// An empty model called `name`.
    pub(crate) fn new(name: &str) -> ModelBuilder {
        ModelBuilder {
            model: Model {
                name: name.to_string(),
                doc: Vec::new(),
                params: Vec::new(),
                coords: Vec::new(),
                inputs: Vec::new(),
                kinetic: Expr::zero(),
                potential: Expr::zero(),
                dissipation: Expr::zero(),
                forces: Vec::new(),
                stated: HashMap::new(),
                terms: Vec::new(),
                warnings: Vec::new(),
                units: None,
                operating_point: None,
            },
            names: HashSet::new(),
            duplicates: Vec::new(),
            terms: [Vec::new(), Vec::new(), Vec::new()],
        }
    }

    fn claim(&mut self, name: &str) {
        if !self.names.insert(name.to_string()) {
            self.duplicates.push(name.to_string());
        }
    }

    /// Appends a line to the model's doc string.
    pub(crate) fn doc(&mut self, line: &str) -> &mut Self {
        self.model.doc.push(line.to_string());
        self
    }

    /// A parameter with its default; returns its symbol.
    pub(crate) fn param(&mut self, name: &str, value: f64, unit: &str, doc: &str) -> Expr {
        self.claim(name);
        self.model.params.push(Param {
            name: name.into(),
            value,
            unit: unit.into(),
            doc: doc.into(),
            span: Span::call_site(),
        });
        Expr::var(name)
    }

    /// A generalized coordinate; returns `(q, dot(q))`.
    pub(crate) fn coord(&mut self, name: &str, unit: &str, doc: &str) -> (Expr, Expr) {
        self.claim(name);
        self.model.coords.push(Coord {
            name: name.into(),
            unit: unit.into(),
            doc: doc.into(),
            span: Span::call_site(),
        });
        self.model.forces.push(Expr::zero());
        (Expr::var(name), Expr::sym(Symbol::new(name).dot()))
    }

    /// A kinematic input; returns `(u, dot(u))`.
    pub(crate) fn input(&mut self, name: &str, unit: &str, doc: &str) -> (Expr, Expr) {
        self.claim(name);
        self.model.inputs.push(Input {
            name: name.into(),
            unit: unit.into(),
            doc: doc.into(),
            kind: InputKind::Displacement,
            span: Span::call_site(),
        });
        (Expr::var(name), Expr::sym(Symbol::new(name).dot()))
    }

    /// Adds `term` to the kinetic energy T.
    pub(crate) fn kinetic(&mut self, term: Expr) -> &mut Self {
        self.terms[0].push(term);
        self
    }

    /// Adds `term` to the potential energy V.
    pub(crate) fn potential(&mut self, term: Expr) -> &mut Self {
        self.terms[1].push(term);
        self
    }

    /// Adds `term` to the Rayleigh dissipation D.
    pub(crate) fn dissipation(&mut self, term: Expr) -> &mut Self {
        self.terms[2].push(term);
        self
    }

    /// The model, or an error naming duplicate names and unknown symbols.
    pub(crate) fn build(mut self) -> Result<Model, Error> {
        let [t, v, d] = std::mem::take(&mut self.terms);
        self.model.kinetic = Expr::add(t);
        self.model.potential = Expr::add(v);
        self.model.dissipation = Expr::add(d);
        let mut errors: Vec<Diagnostic> = self
            .duplicates
            .iter()
            .map(|n| Diagnostic {
                located: false,
                ..Diagnostic::error(Span::call_site(), format!("duplicate name `{n}`"))
            })
            .collect();
        let m = &self.model;
        let mut unknown = Vec::new();
        for e in [&m.kinetic, &m.potential, &m.dissipation]
            .into_iter()
            .chain(&m.forces)
        {
            e.for_each_symbol(&mut |s| {
                if !self.names.contains(&*s.name) && !unknown.contains(&s.name.to_string()) {
                    unknown.push(s.name.to_string());
                }
            });
        }
        for n in unknown {
            errors.push(Diagnostic {
                located: false,
                ..Diagnostic::error(Span::call_site(), format!("unknown symbol `{n}`"))
            });
        }
        if m.coords.is_empty() {
            errors.push(Diagnostic {
                located: false,
                ..Diagnostic::error(Span::call_site(), "the model declares no coordinates")
            });
        }
        if errors.is_empty() {
            Ok(self.model)
        } else {
            Err(Error::new(errors))
        }
    }
}
