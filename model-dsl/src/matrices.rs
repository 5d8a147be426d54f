//! The table of the linearization's matrices: the one place that says which matrices the
//! linearized equations have, what they are called, how they are defined and which spaces
//! their rows and columns run over.
//!
//! ```text
//! M q̈ + C q̇ + K q + G = E0 u + E1 u̇ + E2 ü
//! ```
//!
//! | kind | defining formula (what `linearize` implements) | rows × columns |
//! |---|---|---|
//! | M  | ∂²T/∂q̇∂q̇                | coordinates × coordinates |
//! | C  | ∂²D/∂q̇∂q̇ − ∂Q/∂q̇        | coordinates × coordinates |
//! | K  | ∂²V/∂q∂q − ∂Q/∂q          | coordinates × coordinates |
//! | E0 | −∂²V/∂q∂u + ∂Q/∂u         | coordinates × inputs      |
//! | E1 | −∂²D/∂q̇∂u̇ + ∂Q/∂u̇        | coordinates × inputs      |
//! | E2 | −∂²T/∂q̇∂u̇                | coordinates × inputs      |
//! | G  | ∂V/∂q − Q                 | coordinates × one column  |
//!
//! all at the operating point q = q̇ = u = u̇ = 0. E2 (base motion: T holds an input's
//! rate) is [optional](MatrixSpec::optional): a consumer shows it only when it has a
//! nonzero entry (`MatrixSpec::shown`), so that a model without base motion prints and
//! exports byte for byte as before E2 existed. The printers, the error labels of the
//! numeric evaluation, the emitter's matrix functions and their docs, and the benchmarks
//! iterate [`MATRICES`] instead of naming the matrices again. Symbolic entries are an
//! [`ExprMatrix`] (`Linearization::matrix`); numeric
//! ones a `DMatrixView` (`LinearSystem::matrix`, feature `numeric`).

use crate::expr::{Budget, Expr, Symbol, TooLarge};
use crate::model::Model;
use crate::units::{Dim, ModelUnits};
use std::collections::BTreeMap;
use std::collections::HashMap;

/// One matrix of the linearized equations, in equation order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MatrixKind {
    /// Mass matrix.
    M,
    /// Damping matrix.
    C,
    /// Stiffness matrix.
    K,
    /// Input stiffness matrix (multiplies u).
    E0,
    /// Input damping matrix (multiplies u̇).
    E1,
    /// Input mass matrix (multiplies ü: base motion).
    E2,
    /// Static load (gravity, preloads).
    G,
}

impl MatrixKind {
    /// Every kind, in equation order (the order of [`MATRICES`]).
    pub const ALL: [MatrixKind; 7] = [
        MatrixKind::M,
        MatrixKind::C,
        MatrixKind::K,
        MatrixKind::E0,
        MatrixKind::E1,
        MatrixKind::E2,
        MatrixKind::G,
    ];

    /// The table row of this kind.
    pub fn spec(self) -> &'static MatrixSpec {
        &MATRICES[self as usize]
    }
}

/// What the rows or the columns of a matrix run over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// One per coordinate q, in model order.
    Coordinates,
    /// One per input u, in model order.
    Inputs,
    /// A single column: the matrix is a vector.
    One,
}

impl Space {
    /// The dimension of the space for a model with `n` coordinates and `m` inputs.
    pub fn size(self, n: usize, m: usize) -> usize {
        match self {
            Space::Coordinates => n,
            Space::Inputs => m,
            Space::One => 1,
        }
    }

    /// The name of index `j` of the space in `model` (empty for [`Space::One`]).
    pub fn name(self, model: &Model, j: usize) -> &str {
        match self {
            Space::Coordinates => &model.coords[j].name,
            Space::Inputs => &model.inputs[j].name,
            Space::One => "",
        }
    }
}

/// Which side of `M q̈ + C q̇ + K q + G = E0 u + E1 u̇` a matrix stands on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The coordinates' side.
    Left,
    /// The inputs' side.
    Right,
}

/// What a matrix multiplies in the equations of motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operand {
    /// q̈
    Acceleration,
    /// q̇
    Rate,
    /// q
    Coordinate,
    /// u
    Input,
    /// u̇
    InputRate,
    /// ü
    InputAcceleration,
    /// Nothing: the matrix is a constant term.
    One,
}

impl Operand {
    /// The operand in the ASCII of the printers' equation lines (`q''`, `u'`); empty for
    /// [`Operand::One`].
    #[cfg(feature = "numeric")]
    pub(crate) fn ascii(self) -> &'static str {
        match self {
            Operand::Acceleration => "q''",
            Operand::Rate => "q'",
            Operand::Coordinate => "q",
            Operand::Input => "u",
            Operand::InputRate => "u'",
            Operand::InputAcceleration => "u''",
            Operand::One => "",
        }
    }

    /// The symbol that column `j` multiplies (`dot(dot(z1))`, `dot(zr)`, …); `None` for
    /// [`Operand::One`].
    pub(crate) fn symbol(self, model: &Model, j: usize) -> Option<Symbol> {
        Some(match self {
            Operand::Acceleration => model.coord_symbol(j).dot().dot(),
            Operand::Rate => model.coord_symbol(j).dot(),
            Operand::Coordinate => model.coord_symbol(j),
            Operand::Input => model.input_symbol(j),
            Operand::InputRate => model.input_symbol(j).dot(),
            Operand::InputAcceleration => model.input_symbol(j).dot().dot(),
            Operand::One => return None,
        })
    }
}

/// A row of the table: everything the printers, the emitter and the error messages say
/// about one matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MatrixSpec {
    /// Which matrix.
    pub kind: MatrixKind,
    /// Its symbol in text (`E0`).
    pub symbol: &'static str,
    /// Its symbol in LaTeX (`E_0`).
    pub latex: &'static str,
    /// Its title in the printers (`Input stiffness matrix`).
    pub title: &'static str,
    /// What it means physically, when the title does not say (`gravity, preloads; not
    /// part of K`).
    pub note: Option<&'static str>,
    /// The right-hand side of its definition in plain text (Unicode), as
    /// `linearize` computes it, e.g. `∂²D/∂q̇∂q̇ − ∂Q/∂q̇`.
    pub formula: &'static str,
    /// What its rows run over.
    pub rows: Space,
    /// What its columns run over.
    pub cols: Space,
    /// The side of the equations of motion it stands on.
    pub side: Side,
    /// What it multiplies there.
    pub operand: Operand,
    /// The name of the generated function that returns it (`input_stiffness`), which is
    /// also the field of `Linearization` that holds it.
    pub function: &'static str,
    /// Whether the matrix is shown only when it has a nonzero entry (E2): a model without
    /// it prints, exports and emits exactly as if the table had no such row.
    pub optional: bool,
}

impl MatrixSpec {
    /// The definition as one line of plain text: `C = ∂²D/∂q̇∂q̇ − ∂Q/∂q̇`.
    pub(crate) fn definition(&self) -> String {
        format!("{} = {}", self.symbol, self.formula)
    }

    /// Whether a consumer shows this matrix, which has `nonzeros` nonzero entries: always,
    /// unless it is [`optional`](Self::optional) and zero.
    pub(crate) fn shown(&self, nonzeros: usize) -> bool {
        !self.optional || nonzeros > 0
    }

    /// Whether the matrix is a single column (G).
    pub(crate) fn is_vector(&self) -> bool {
        self.cols == Space::One
    }

    /// The label of entry `(i, j)` with the names of its row and column: `K[z1, phi1]`,
    /// `G[z1]` (a vector's label has no column).
    pub fn entry_label(&self, row: &str, col: &str) -> String {
        if self.is_vector() {
            format!("{}[{row}]", self.symbol)
        } else {
            format!("{}[{row}, {col}]", self.symbol)
        }
    }

    /// [`MatrixSpec::entry_label`] with the names taken from `model`.
    #[cfg(feature = "numeric")]
    pub(crate) fn model_entry_label(&self, model: &Model, i: usize, j: usize) -> String {
        self.entry_label(self.rows.name(model, i), self.cols.name(model, j))
    }
}

/// The matrices of the linearized equations, in equation order (indexed by
/// [`MatrixKind`]).
pub const MATRICES: [MatrixSpec; 7] = [
    MatrixSpec {
        kind: MatrixKind::M,
        symbol: "M",
        latex: "M",
        title: "Mass matrix",
        note: None,
        formula: "∂²T/∂q̇∂q̇",
        rows: Space::Coordinates,
        cols: Space::Coordinates,
        side: Side::Left,
        operand: Operand::Acceleration,
        function: "mass",
        optional: false,
    },
    MatrixSpec {
        kind: MatrixKind::C,
        symbol: "C",
        latex: "C",
        title: "Damping matrix",
        note: None,
        formula: "∂²D/∂q̇∂q̇ − ∂Q/∂q̇",
        rows: Space::Coordinates,
        cols: Space::Coordinates,
        side: Side::Left,
        operand: Operand::Rate,
        function: "damping",
        optional: false,
    },
    MatrixSpec {
        kind: MatrixKind::K,
        symbol: "K",
        latex: "K",
        title: "Stiffness matrix",
        note: None,
        formula: "∂²V/∂q∂q − ∂Q/∂q",
        rows: Space::Coordinates,
        cols: Space::Coordinates,
        side: Side::Left,
        operand: Operand::Coordinate,
        function: "stiffness",
        optional: false,
    },
    MatrixSpec {
        kind: MatrixKind::E0,
        symbol: "E0",
        latex: "E_0",
        title: "Input stiffness matrix",
        note: None,
        formula: "−∂²V/∂q∂u + ∂Q/∂u",
        rows: Space::Coordinates,
        cols: Space::Inputs,
        side: Side::Right,
        operand: Operand::Input,
        function: "input_stiffness",
        optional: false,
    },
    MatrixSpec {
        kind: MatrixKind::E1,
        symbol: "E1",
        latex: "E_1",
        title: "Input damping matrix",
        note: Some("multiplies u̇"),
        formula: "−∂²D/∂q̇∂u̇ + ∂Q/∂u̇",
        rows: Space::Coordinates,
        cols: Space::Inputs,
        side: Side::Right,
        operand: Operand::InputRate,
        function: "input_damping",
        optional: false,
    },
    MatrixSpec {
        kind: MatrixKind::E2,
        symbol: "E2",
        latex: "E_2",
        title: "Input mass matrix",
        note: Some("base motion"),
        formula: "−∂²T/∂q̇∂u̇",
        rows: Space::Coordinates,
        cols: Space::Inputs,
        side: Side::Right,
        operand: Operand::InputAcceleration,
        function: "input_mass",
        optional: true,
    },
    MatrixSpec {
        kind: MatrixKind::G,
        symbol: "G",
        latex: "G",
        title: "Static load",
        note: Some("gravity, preloads; not part of K"),
        formula: "∂V/∂q − Q",
        rows: Space::Coordinates,
        cols: Space::One,
        side: Side::Left,
        operand: Operand::One,
        function: "static_load",
        optional: false,
    },
];

/// The equations of motion in the printers' ASCII, from the table:
/// `M q'' + C q' + K q + G = E0 u + E1 u'`, with `+ E2 u''` when `base_motion` (E2 shown).
#[cfg(feature = "numeric")]
pub(crate) fn equation_ascii(base_motion: bool) -> String {
    let side = |s: Side| {
        MATRICES
            .iter()
            .filter(|m| m.side == s && (!m.optional || base_motion))
            .map(|m| match m.operand {
                Operand::One => m.symbol.to_string(),
                op => format!("{} {}", m.symbol, op.ascii()),
            })
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("{} = {}", side(Side::Left), side(Side::Right))
}

/// A sparse matrix of symbolic entries (absent entries are zero), in row-major order.
#[derive(Clone, Debug, PartialEq)]
pub struct ExprMatrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// The entries in expanded normal form (compared, printed).
    entries: BTreeMap<(usize, usize), Expr>,
    /// The same entries as the derivation built them, unexpanded: what numbers are
    /// evaluated from (see [`ExprMatrix::numeric`]).
    numeric: BTreeMap<(usize, usize), Expr>,
}

impl ExprMatrix {
    /// The `rows × cols` zero matrix.
    pub(crate) fn zeros(rows: usize, cols: usize) -> ExprMatrix {
        ExprMatrix {
            rows,
            cols,
            entries: BTreeMap::new(),
            numeric: BTreeMap::new(),
        }
    }

    /// Adds `e` to entry `(i, j)`.
    pub(crate) fn add(&mut self, i: usize, j: usize, e: Expr) {
        let entry = self.entries.entry((i, j)).or_insert_with(Expr::zero);
        *entry = Expr::add([entry.clone(), e]);
    }

    /// Entry `(i, j)` (zero when absent).
    pub fn get(&self, i: usize, j: usize) -> Expr {
        self.entries
            .get(&(i, j))
            .cloned()
            .unwrap_or_else(Expr::zero)
    }

    /// Nonzero entries in row-major order.
    pub fn nonzeros(&self) -> impl Iterator<Item = (usize, usize, &Expr)> {
        self.entries
            .iter()
            .filter(|(_, e)| !e.is_zero())
            .map(|((i, j), e)| (*i, *j, e))
    }

    /// The nonzero entries of row `i` as `(column, entry)`, in column order.
    pub(crate) fn row(&self, i: usize) -> impl Iterator<Item = (usize, &Expr)> {
        self.entries
            .range((i, 0)..=(i, usize::MAX))
            .filter(|(_, e)| !e.is_zero())
            .map(|((_, j), e)| (*j, e))
    }

    /// Number of nonzero entries.
    pub fn nnz(&self) -> usize {
        self.nonzeros().count()
    }

    /// The evaluation form of entry `(i, j)` (zero when absent): equal to
    /// [`get`](ExprMatrix::get), but as the jet built it, with the sums free of the state
    /// (`d - Ls`) kept as factors, then common factors pulled out ([`Expr::factor`]:
    /// `a*b + a*c = a*(b + c)` never cancels; distributing does). The normal form multiplies powers of such sums out, and
    /// evaluating `k3*d^3 - 3*k3*d^2*Ls + …` at `d ≈ Ls` cancels catastrophically (2 %
    /// error at `d - Ls = 1e-5·d`); `k3*(d - Ls)^3` is exact to a few ulp. Numbers
    /// (`Derivation::linear_system`, the generated code) come from this form.
    pub(crate) fn numeric(&self, i: usize, j: usize) -> Expr {
        self.numeric
            .get(&(i, j))
            .cloned()
            .unwrap_or_else(|| self.get(i, j))
    }

    /// Brings every entry to expanded normal form and drops the zeros; the unexpanded
    /// sums, factored, are kept as the evaluation form of the nonzero entries. Fails with
    /// the first entry (row-major) whose evaluation form or normal form would print as a tree of more than `Budget::PRINTED_NODES` nodes
    /// (estimated on the DAG before anything walks the tree), or whose expansion exhausts
    /// `budget`.
    pub(crate) fn normalize(
        &mut self,
        budget: &mut Budget,
    ) -> Result<(), ((usize, usize), Excess)> {
        self.numeric.clear();
        let printable = |e: &Expr| match e.tree_size() {
            nodes if nodes > Budget::PRINTED_NODES => Err(Excess::Printed { nodes }),
            _ => Ok(()),
        };
        for (k, e) in self.entries.iter_mut() {
            // The evaluation form first: expanding an entry too large to write out would
            // spend the whole budget on terms of thousands of nodes each.
            printable(e).map_err(|excess| (*k, excess))?;
            let expanded = e
                .try_expand(budget)
                .map_err(|too_large| (*k, Excess::Terms(too_large)))?;
            if !expanded.is_zero() {
                printable(&expanded).map_err(|excess| (*k, excess))?;
                self.numeric.insert(*k, e.factor());
            }
            *e = expanded;
        }
        self.entries.retain(|_, e| !e.is_zero());
        Ok(())
    }
}

/// Why an entry was refused: its expansion exhausted the budget of created terms, or its
/// printed tree would have `nodes` nodes, more than `Budget::PRINTED_NODES`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Excess {
    /// The expansion created more terms than the budget allowed.
    Terms(TooLarge),
    /// The tree the entry prints as: its estimated number of nodes.
    Printed {
        /// The estimate (`Expr::tree_size`), saturating at `u64::MAX`.
        nodes: u64,
    },
}

/// The units of the matrix entries: what a unit of a coordinate and an input make of each
/// matrix's row and column (the table's [`Operand`]).
impl ModelUnits {
    /// The unit of entry `(i, j)` of a matrix (see the module docs), if every unit it
    /// depends on is known.
    pub fn entry(&self, spec: &MatrixSpec, i: usize, j: usize) -> Option<Dim> {
        let known = |d: Option<&Option<Dim>>| d.cloned().flatten();
        let row = Dim::energy().div(&known(self.coords.get(i))?).without_rad();
        let s = Dim::second();
        let column = match spec.operand {
            Operand::Acceleration => known(self.coords.get(j))?.div(&s.mul(&s)).without_rad(),
            Operand::Rate => known(self.coords.get(j))?.div(&s),
            Operand::Coordinate => known(self.coords.get(j))?,
            Operand::Input => known(self.inputs.get(j))?,
            Operand::InputRate => known(self.inputs.get(j))?.div(&s),
            Operand::InputAcceleration => known(self.inputs.get(j))?.div(&s.mul(&s)).without_rad(),
            Operand::One => Dim::one(),
        };
        Some(row.div(&column))
    }

    /// The unit of every entry of a `rows × cols` matrix as text (`None` where unknown):
    /// [`entry`](Self::entry) computed once per distinct pair of row and column units, not
    /// once per entry (a chain of 1000 masses in metres has one pair, and 10⁶ entries).
    pub(crate) fn entry_texts(
        &self,
        spec: &MatrixSpec,
        rows: usize,
        cols: usize,
    ) -> Vec<Vec<Option<String>>> {
        let all = (0..rows).flat_map(|i| (0..cols).map(move |j| (i, j)));
        let mut texts = self.entry_texts_at(spec, rows, cols, all).into_iter();
        (0..rows)
            .map(|_| texts.by_ref().take(cols).collect())
            .collect()
    }

    /// [`entry_texts`](Self::entry_texts) of the given `positions` only (a sparse
    /// matrix's entries), in their order.
    pub(crate) fn entry_texts_at(
        &self,
        spec: &MatrixSpec,
        rows: usize,
        cols: usize,
        positions: impl IntoIterator<Item = (usize, usize)>,
    ) -> Vec<Option<String>> {
        // Entry (i, j) depends only on coordinate i's unit and on the unit of what column
        // j multiplies: classes of equal units, by exact equality of their dimensions.
        fn class<'u>(distinct: &mut Vec<Option<&'u Dim>>, d: Option<&'u Option<Dim>>) -> usize {
            let d = d.and_then(Option::as_ref);
            distinct.iter().position(|x| *x == d).unwrap_or_else(|| {
                distinct.push(d);
                distinct.len() - 1
            })
        }
        let mut distinct = Vec::new();
        let row_class: Vec<usize> = (0..rows)
            .map(|i| class(&mut distinct, self.coords.get(i)))
            .collect();
        let col_class: Vec<usize> = (0..cols)
            .map(|j| {
                let unit = match spec.operand {
                    Operand::Input | Operand::InputRate | Operand::InputAcceleration => {
                        self.inputs.get(j)
                    }
                    Operand::One => None,
                    _ => self.coords.get(j),
                };
                class(&mut distinct, unit)
            })
            .collect();
        let mut memo: HashMap<(usize, usize), Option<String>> = HashMap::new();
        positions
            .into_iter()
            .map(|(i, j)| {
                memo.entry((row_class[i], col_class[j]))
                    .or_insert_with(|| self.entry(spec, i, j).map(|d| d.to_string()))
                    .clone()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_indexed_by_kind() {
        for (k, kind) in MatrixKind::ALL.iter().enumerate() {
            assert_eq!(MATRICES[k].kind, *kind);
            assert_eq!(kind.spec().kind, *kind);
        }
    }

    /// The formulas are the ones `linearize.rs` states (and implements) in its module docs.
    #[test]
    fn formulas_match_the_derivation_docs() {
        let squash = |s: &str| s.split_whitespace().collect::<String>();
        let docs = squash(include_str!("linearize.rs"));
        for m in &MATRICES {
            let line = squash(&m.definition());
            assert!(docs.contains(&line), "linearize.rs does not state {line}");
        }
    }

    #[test]
    #[cfg(feature = "numeric")]
    fn the_equation_reads_as_in_the_printers() {
        assert_eq!(
            equation_ascii(false),
            "M q'' + C q' + K q + G = E0 u + E1 u'"
        );
        assert_eq!(
            equation_ascii(true),
            "M q'' + C q' + K q + G = E0 u + E1 u' + E2 u''"
        );
    }

    #[test]
    fn a_vector_label_has_no_column() {
        assert_eq!(MatrixKind::G.spec().entry_label("z1", ""), "G[z1]");
        assert_eq!(
            MatrixKind::K.spec().entry_label("z1", "phi1"),
            "K[z1, phi1]"
        );
    }
}
