//! The derive JSON (`symdyn derive --format json`): one serde type, [`DeriveJson`], that the
//! printer writes and every reader (the analysis, the tests, other tools) reads. Its keys
//! are a contract: other tools (e.g. `scripts/sympy_check.py`) read them, so existing keys
//! are never renamed or reshaped; new ones are only added.
//!
//! ```text
//! {
//!   "coordinates": ["z1", …],                 names, in model order (n)
//!   "eigenvalues": [{"im": …, "re": …}, …],   of A, sorted as `sort_eigenvalues` (2n);
//!                                             null when omitted (issue 11, below)
//!   "eigenvalues_omitted": "…",               only when omitted: why, and how to get them
//!   "frozen": ["psi3", …],                    only with `--freeze`: the coordinates held
//!                                             at the operating point (left out of the rest)
//!   "inputs": ["q1", …],                      names, in model order (m)
//!   "matrices": {                             the matrix table's symbols
//!     "C" | "E0" | "E1" | "K" | "M": {"numeric": [[…]], "symbolic": [["…"]],
//!                                      "units": [["N/m" | null]]},          rows × cols
//!     "E2": {…},                                  as E0; only with base motion (added in
//!                                                 issue 23: T holds an input's rate)
//!     "G": {"numeric": […], "symbolic": ["…"], "units": ["N" | null]}    flat (n)
//!   },
//!   "model": {                                what the model declares (added in issue 7)
//!     "name": "…", "doc": ["…"],
//!     "coordinates": [{"name", "unit", "doc"}],
//!     "inputs": [{"name", "unit", "kind": "displacement" | "force", "doc"}],
//!     "parameters": [{"name", "unit", "doc"}]
//!   },
//!   "operating_point": {"z1": -0.12, …},      only with `--equilibrium`: q* (added in issue 9)
//!   "parameters": {"m1": 1370.0, …},          the values the numbers were computed at
//!   "state_space": {"A", "B", "C", "D"},      row arrays (x = [q ; q̇ − M⁻¹E1 u]);
//!                  {"D1"}                     only with base motion: y = C x + D u + D1 u̇
//!   "states": ["z1", …, "dot(z1)", …],        names of x and y (2n)
//!   "sensitivities": [                        only with `--sensitivities` (issue 9)
//!     {"eigenvalue": {"im", "re"}, "parameter": "kwf",
//!      "d_re": …, "d_im": …}, …               dλ/dp in (1/s) per unit of the parameter;
//!   ]                                         null for a repeated eigenvalue
//! }
//! ```
//!
//! **Base motion (added in issue 23).** A model whose kinetic energy holds an input's
//! rate has `matrices.E2` (`M q̈ + C q̇ + K q + G = E0 u + E1 u̇ + E2 ü`) and
//! `state_space.D1`; its state is x = [q − P u ; q̇ − P u̇ − F u] with P = M⁻¹E2 and
//! F = M⁻¹(E1 − C P), and the outputs y = [q ; q̇] = C x + D u + D1 u̇ with D = [P ; F],
//! D1 = [0 ; P] (`crate::numeric`'s module docs). Without base motion neither key is
//! written, and the document is byte for byte what it was before E2 existed; a reader
//! takes a missing `E2` as zero.
//!
//! **Large models (added in issue 11).** The dense keys above are written only for models
//! of at most [`DENSE_LIMIT`] coordinates. Above it, each of `M`, `C`, `K`, `E0`, `E1`
//! drops `numeric`, `symbolic` and `units` and has instead
//!
//! ```text
//!     "sparse": {"rows": r, "cols": c, "entries": [[i, j, value], …],   0-based, row-major
//!                "symbolic": ["…", …], "units": ["N/m" | null, …]}     one per entry
//! ```
//!
//! listing every entry whose value or symbolic form is nonzero (the others are 0), and
//! `state_space` drops `A`, `B`, `C`, `D` for `"sparse": {"A": {"rows", "cols",
//! "entries"}, "B": …, "C": …, "D": …}`. `G`, the names and the eigenvalues stay dense
//! (they are linear in n). Readers ([`DeriveJson::linear_system`], so `symdyn analyze`)
//! accept either form; an entry outside the stated shape is an error.
//!
//! **Eigenvalues of large models (added in issue 11).** Above
//! [`EIGENVALUE_LIMIT`](super::EIGENVALUE_LIMIT) states, or with `--eigenvalues=never`,
//! `derive` does not compute the eigenvalues (their cost grows with the cube of the
//! states): `eigenvalues` is `null`, and `eigenvalues_omitted` says why and that
//! `--eigenvalues` computes them. Below the limit the key set is unchanged (no
//! `eigenvalues_omitted`).
//!
//! Numbers are written in the shortest form that reads back to the same `f64`, `-0` as
//! `0`. A unit is the text written in the model (`N*m/rad`), empty where the model
//! declares none. `units` is the unit of each entry (energy per unit of the row's
//! coordinate, divided by what the column multiplies; `null` where a coordinate or input
//! has no unit). `symbolic` and `units` are absent when the file was not written by
//! `derive` (e.g. a
//! hand-assembled system, [`DeriveJson::from_numeric`]).

use super::{Report, SensitivityJson, Spectrum, display};
use crate::linearize::Linearization;
use crate::matrices::{ExprMatrix, MatrixKind};
use crate::model::{InputKind, Model};
use crate::number_style::zero_unsigned as num;
use crate::numeric::sparse::SparseMatrix;
use crate::numeric::{LinearSystem, NumericError, StateSpace};
use nalgebra::{Complex, DMatrix, DMatrixView, DVector};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The whole derive JSON document (keys in the order they are written).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeriveJson {
    /// Coordinate names, in model order.
    pub coordinates: Vec<String>,
    /// Eigenvalues of A; `None` (written `null`) when `derive` omitted them.
    #[serde(default)]
    pub eigenvalues: Option<Vec<EigenvalueJson>>,
    /// Why the eigenvalues are omitted and how to get them (written only then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eigenvalues_omitted: Option<String>,
    /// The coordinates `--freeze` held at the operating point (absent for the whole model).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frozen: Vec<String>,
    /// Input names, in model order.
    pub inputs: Vec<String>,
    /// The matrices of the table.
    pub matrices: MatricesJson,
    /// What the model declares: units, input kinds, doc strings.
    pub model: ModelDeclarations,
    /// Where the model is linearized, coordinate name → value, when it is not q = 0: the
    /// static equilibrium q* of `--equilibrium` (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operating_point: Option<BTreeMap<String, f64>>,
    /// Parameter values the numbers were computed at.
    pub parameters: BTreeMap<String, f64>,
    /// The state-space form.
    pub state_space: StateSpaceJson,
    /// Names of the states (and outputs): the coordinates, then `dot(coordinate)`.
    pub states: Vec<String>,
    /// dλ/dp of every eigenvalue and parameter (written with `--sensitivities` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivities: Option<Vec<SensitivityJson>>,
}

/// One eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EigenvalueJson {
    /// Imaginary part.
    pub im: f64,
    /// Real part.
    pub re: f64,
}

/// Models with more coordinates than this are written in the sparse form of the module
/// docs, without the dense keys.
pub const DENSE_LIMIT: usize = 100;

/// A matrix: numeric rows and, when written by `derive`, the symbolic entries (the
/// factored display form) in the same shape; or, for a large model, the sparse form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatrixJson {
    /// Values, one array per row (empty, and not written, in the sparse form).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub numeric: Vec<Vec<f64>>,
    /// The nonzero entries of a large model (instead of the dense keys).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sparse: Option<SparseJson>,
    /// Symbolic entries, one array per row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symbolic: Option<Vec<Vec<String>>>,
    /// The unit of each entry (`None` where unknown), in the same shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Vec<Vec<Option<String>>>>,
}

/// A matrix by its nonzero entries (the sparse form of the module docs).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SparseJson {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `[row, column, value]`, 0-based, in row-major order.
    pub entries: Vec<(usize, usize, f64)>,
    /// The symbolic form of each entry, in the order of `entries`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symbolic: Option<Vec<String>>,
    /// The unit of each entry (`None` where unknown), in the order of `entries`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Vec<Option<String>>>,
}

/// The state-space matrices of a large model, by their nonzero entries.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SparseStateSpaceJson {
    /// State matrix.
    #[serde(rename = "A")]
    pub a: SparseJson,
    /// Input matrix.
    #[serde(rename = "B")]
    pub b: SparseJson,
    /// Output matrix.
    #[serde(rename = "C")]
    pub c: SparseJson,
    /// Feedthrough matrix.
    #[serde(rename = "D")]
    pub d: SparseJson,
    /// Feedthrough of the input rates: only with base motion.
    #[serde(rename = "D1", default, skip_serializing_if = "Option::is_none")]
    pub d1: Option<SparseJson>,
}

/// A vector (G), written flat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VectorJson {
    /// Values.
    pub numeric: Vec<f64>,
    /// Symbolic entries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symbolic: Option<Vec<String>>,
    /// The unit of each entry (`None` where unknown).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Vec<Option<String>>>,
}

/// The matrices by the symbols of the [matrix table](crate::matrices).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatricesJson {
    /// Damping matrix.
    #[serde(rename = "C")]
    pub c: MatrixJson,
    /// Input stiffness matrix.
    #[serde(rename = "E0")]
    pub e0: MatrixJson,
    /// Input damping matrix.
    #[serde(rename = "E1")]
    pub e1: MatrixJson,
    /// Input mass matrix: only with base motion (module docs).
    #[serde(rename = "E2", default, skip_serializing_if = "Option::is_none")]
    pub e2: Option<MatrixJson>,
    /// Static load.
    #[serde(rename = "G")]
    pub g: VectorJson,
    /// Stiffness matrix.
    #[serde(rename = "K")]
    pub k: MatrixJson,
    /// Mass matrix.
    #[serde(rename = "M")]
    pub m: MatrixJson,
}

/// The state-space matrices, one array per row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpaceJson {
    /// State matrix (2n × 2n).
    #[serde(rename = "A", default, skip_serializing_if = "Vec::is_empty")]
    pub a: Vec<Vec<f64>>,
    /// Input matrix (2n × m).
    #[serde(rename = "B", default, skip_serializing_if = "Vec::is_empty")]
    pub b: Vec<Vec<f64>>,
    /// Output matrix (2n × 2n, the identity).
    #[serde(rename = "C", default, skip_serializing_if = "Vec::is_empty")]
    pub c: Vec<Vec<f64>>,
    /// Feedthrough matrix (2n × m).
    #[serde(rename = "D", default, skip_serializing_if = "Vec::is_empty")]
    pub d: Vec<Vec<f64>>,
    /// Feedthrough of the input rates (2n × m): only with base motion (module docs).
    #[serde(rename = "D1", default, skip_serializing_if = "Vec::is_empty")]
    pub d1: Vec<Vec<f64>>,
    /// The four matrices of a large model, by their nonzero entries (instead of the rows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sparse: Option<SparseStateSpaceJson>,
}

/// What a model declares besides its energies: names with units and doc strings, and each
/// input's kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelDeclarations {
    /// The model's name.
    pub name: String,
    /// The model's doc comment, one entry per line.
    pub doc: Vec<String>,
    /// The coordinates, in model order.
    pub coordinates: Vec<Declared>,
    /// The inputs, in model order.
    pub inputs: Vec<DeclaredInput>,
    /// The parameters, in model order (their values are in `parameters`).
    pub parameters: Vec<Declared>,
}

/// A declared coordinate or parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Declared {
    /// Name.
    pub name: String,
    /// Unit as written in the model (empty when none is declared).
    pub unit: String,
    /// Doc comment.
    pub doc: String,
}

/// A declared input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeclaredInput {
    /// Name.
    pub name: String,
    /// Unit as written in the model (empty when none is declared).
    pub unit: String,
    /// Displacement (enters V and D) or force (enters through Q).
    pub kind: InputKind,
    /// Doc comment.
    pub doc: String,
}

/// Why a derive JSON does not describe a consistent linear system.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DeriveJsonError {
    /// A matrix has the wrong number of rows or columns.
    #[error("`{key}` is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        /// The key, e.g. `matrices.E0.numeric`.
        key: String,
        /// Rows found.
        rows: usize,
        /// Columns found (of the first row that differs, or of the first row).
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// An entry of a sparse matrix lies outside its stated shape.
    #[error("`{key}` has an entry at ({row}, {col}), outside its {rows}×{cols}")]
    EntryOutside {
        /// The key, e.g. `matrices.K.sparse`.
        key: String,
        /// The entry's row.
        row: usize,
        /// The entry's column.
        col: usize,
        /// Rows stated.
        rows: usize,
        /// Columns stated.
        cols: usize,
    },
    /// `coordinates` or `inputs` differ from the names in `model`.
    #[error("`{key}` lists {found:?}, but `model.{key}` declares {declared:?}")]
    Names {
        /// `coordinates` or `inputs`.
        key: &'static str,
        /// The names of the top-level key.
        found: Vec<String>,
        /// The names in `model`.
        declared: Vec<String>,
    },
}

fn rows(a: DMatrixView<f64>) -> Vec<Vec<f64>> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| num(a[(i, j)])).collect())
        .collect()
}

fn symbolic_rows(mat: &ExprMatrix) -> Vec<Vec<String>> {
    (0..mat.rows)
        .map(|i| {
            (0..mat.cols)
                .map(|j| display(&mat.get(i, j)).to_string())
                .collect()
        })
        .collect()
}

/// The unit of every entry of `kind` (`None` where a coordinate or input has no unit).
fn unit_rows(model: &Model, kind: MatrixKind) -> Vec<Vec<Option<String>>> {
    let spec = kind.spec();
    let (n, m) = (model.coords.len(), model.inputs.len());
    let (rows, cols) = (spec.rows.size(n, m), spec.cols.size(n, m));
    match &model.units {
        Some(u) => u.entry_texts(spec, rows, cols),
        None => vec![vec![None; cols]; rows],
    }
}

impl MatricesJson {
    /// The entries of every matrix of `sys`, with the symbolic entries and units of the
    /// derivation when given.
    fn new(sys: &LinearSystem<SparseMatrix>, der: Option<(&Linearization, &Model)>) -> Self {
        // Dense only where the dense keys are written (and G, one column).
        let small = (sys.n_coordinates() <= DENSE_LIMIT).then(|| sys.to_dense());
        let dense = |kind, numeric| MatrixJson {
            numeric,
            sparse: None,
            symbolic: der.map(|(l, _)| symbolic_rows(l.matrix(kind))),
            units: der.map(|(_, model)| unit_rows(model, kind)),
        };
        let matrix = |kind| {
            if let Some(small) = &small {
                return dense(kind, rows(small.matrix(kind)));
            }
            let der = der.map(|(l, model)| (l, model, kind));
            let entries = sys.sparse(kind).expect("a matrix, not G");
            MatrixJson {
                numeric: Vec::new(),
                sparse: Some(SparseJson::of(entries, der)),
                symbolic: None,
                units: None,
            }
        };
        // E2 only with base motion: otherwise the document is what it was before E2.
        let base_motion = sys.e2.nnz() > 0 || der.is_some_and(|(l, _)| l.input_mass.nnz() > 0);
        // G is one column: written flat, always dense.
        let g = dense(MatrixKind::G, sys.g.iter().map(|x| vec![num(*x)]).collect());
        MatricesJson {
            c: matrix(MatrixKind::C),
            e0: matrix(MatrixKind::E0),
            e1: matrix(MatrixKind::E1),
            e2: base_motion.then(|| matrix(MatrixKind::E2)),
            g: VectorJson {
                numeric: g.numeric.into_iter().flatten().collect(),
                symbolic: g.symbolic.map(|s| s.into_iter().flatten().collect()),
                units: g.units.map(|u| u.into_iter().flatten().collect()),
            },
            k: matrix(MatrixKind::K),
            m: matrix(MatrixKind::M),
        }
    }

    /// The sparse form of `kind`, when the matrix is written so (never G).
    pub(crate) fn sparse(&self, kind: MatrixKind) -> Option<&SparseJson> {
        match kind {
            MatrixKind::M => self.m.sparse.as_ref(),
            MatrixKind::C => self.c.sparse.as_ref(),
            MatrixKind::K => self.k.sparse.as_ref(),
            MatrixKind::E0 => self.e0.sparse.as_ref(),
            MatrixKind::E1 => self.e1.sparse.as_ref(),
            MatrixKind::E2 => self.e2.as_ref().and_then(|e2| e2.sparse.as_ref()),
            MatrixKind::G => None,
        }
    }

    /// The numeric rows of `kind` (G as one column); empty for a matrix in the sparse
    /// form (see [`MatricesJson::sparse`]) and for E2 when absent.
    pub(crate) fn numeric(&self, kind: MatrixKind) -> Vec<Vec<f64>> {
        match kind {
            MatrixKind::M => self.m.numeric.clone(),
            MatrixKind::C => self.c.numeric.clone(),
            MatrixKind::K => self.k.numeric.clone(),
            MatrixKind::E0 => self.e0.numeric.clone(),
            MatrixKind::E1 => self.e1.numeric.clone(),
            MatrixKind::E2 => self
                .e2
                .as_ref()
                .map_or_else(Vec::new, |e2| e2.numeric.clone()),
            MatrixKind::G => self.g.numeric.iter().map(|x| vec![*x]).collect(),
        }
    }
}

impl ModelDeclarations {
    /// The declarations of a symbolic model.
    pub(crate) fn of(model: &Model) -> ModelDeclarations {
        let declared = |name: &str, unit: &str, doc: &str| Declared {
            name: name.to_string(),
            unit: unit.to_string(),
            doc: doc.to_string(),
        };
        ModelDeclarations {
            name: model.name.clone(),
            doc: model.doc.clone(),
            coordinates: model
                .coords
                .iter()
                .map(|c| declared(&c.name, &c.unit, &c.doc))
                .collect(),
            inputs: model
                .inputs
                .iter()
                .map(|u| DeclaredInput {
                    name: u.name.clone(),
                    unit: u.unit.clone(),
                    kind: u.kind,
                    doc: u.doc.clone(),
                })
                .collect(),
            parameters: model
                .params
                .iter()
                .map(|p| declared(&p.name, &p.unit, &p.doc))
                .collect(),
        }
    }
}

fn eigenvalues(eig: &[Complex<f64>]) -> Vec<EigenvalueJson> {
    eig.iter()
        .map(|l| EigenvalueJson {
            im: num(l.im),
            re: num(l.re),
        })
        .collect()
}

fn state_space(ss: &StateSpace<SparseMatrix>) -> StateSpaceJson {
    if ss.a.nrows() > 2 * DENSE_LIMIT {
        let sparse = |a: &SparseMatrix| SparseJson::of(a, None);
        return StateSpaceJson {
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            d: Vec::new(),
            d1: Vec::new(),
            sparse: Some(SparseStateSpaceJson {
                a: sparse(&ss.a),
                b: sparse(&ss.b),
                c: sparse(&ss.c),
                d: sparse(&ss.d),
                d1: (ss.d1.nnz() > 0).then(|| sparse(&ss.d1)),
            }),
        };
    }
    let rows = |a: &SparseMatrix| rows(a.to_dense().as_view());
    StateSpaceJson {
        a: rows(&ss.a),
        b: rows(&ss.b),
        c: rows(&ss.c),
        d: rows(&ss.d),
        d1: if ss.d1.nnz() > 0 {
            rows(&ss.d1)
        } else {
            Vec::new()
        },
        sparse: None,
    }
}

impl StateSpaceJson {
    /// Checks that A, B, C and D (dense rows or the sparse form) have the shapes of a model
    /// of `n` coordinates and `m` inputs: A and C 2n × 2n, B and D 2n × m. Readers compute
    /// the state space from the matrices, but a file whose own state space disagrees with
    /// its sizes is not what `derive` wrote.
    pub(crate) fn check_shapes(&self, n: usize, m: usize) -> Result<(), DeriveJsonError> {
        let shapes = [("A", 2 * n), ("B", m), ("C", 2 * n), ("D", m)];
        if let Some(sparse) = &self.sparse {
            let parts = [&sparse.a, &sparse.b, &sparse.c, &sparse.d];
            for ((symbol, cols), part) in shapes.into_iter().zip(parts) {
                part.check_shape(&format!("state_space.sparse.{symbol}"), 2 * n, cols)?;
            }
            if let Some(d1) = &sparse.d1 {
                d1.check_shape("state_space.sparse.D1", 2 * n, m)?;
            }
            return Ok(());
        }
        if !self.d1.is_empty() {
            check_rows(&self.d1, "state_space.D1", 2 * n, m)?;
        }
        let parts = [&self.a, &self.b, &self.c, &self.d];
        for ((symbol, cols), rows) in shapes.into_iter().zip(parts) {
            // A matrix of no columns (B, D of a model without inputs) is written as rows
            // of nothing.
            check_rows(rows, &format!("state_space.{symbol}"), 2 * n, cols)?;
        }
        Ok(())
    }
}

/// Rows of a matrix, checked against its shape without building it.
fn check_rows(
    rows: &[Vec<f64>],
    key: &str,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<(), DeriveJsonError> {
    let bad_row = rows.iter().find(|r| r.len() != expected_cols);
    if rows.len() != expected_rows || bad_row.is_some() {
        return Err(DeriveJsonError::Shape {
            key: key.to_string(),
            rows: rows.len(),
            cols: bad_row.or(rows.first()).map_or(0, Vec::len),
            expected_rows,
            expected_cols,
        });
    }
    Ok(())
}

impl SparseJson {
    /// Checks the stated shape against the expected one and every entry against the
    /// shape, without building the matrix.
    fn check_shape(
        &self,
        key: &str,
        expected_rows: usize,
        expected_cols: usize,
    ) -> Result<(), DeriveJsonError> {
        if (self.rows, self.cols) != (expected_rows, expected_cols) {
            return Err(DeriveJsonError::Shape {
                key: key.to_string(),
                rows: self.rows,
                cols: self.cols,
                expected_rows,
                expected_cols,
            });
        }
        match self
            .entries
            .iter()
            .find(|e| e.0 >= self.rows || e.1 >= self.cols)
        {
            Some(&(row, col, _)) => Err(DeriveJsonError::EntryOutside {
                key: key.to_string(),
                row,
                col,
                rows: self.rows,
                cols: self.cols,
            }),
            None => Ok(()),
        }
    }

    /// The entries of `a` that are nonzero, or whose symbolic form (when given) is.
    fn of(a: &SparseMatrix, der: Option<(&Linearization, &Model, MatrixKind)>) -> Self {
        let symbolic = der.map(|(l, _, kind)| l.matrix(kind));
        let mut positions: Vec<(usize, usize)> = a
            .entries()
            .iter()
            .filter(|e| e.2 != 0.0)
            .map(|&(i, j, _)| (i, j))
            .collect();
        if let Some(mat) = symbolic {
            positions.extend(mat.nonzeros().map(|(i, j, _)| (i, j)));
            positions.sort_unstable();
            positions.dedup();
        }
        let units = der.map(|(_, model, kind)| match model.units.as_ref() {
            Some(u) => u.entry_texts_at(kind.spec(), a.nrows(), a.ncols(), positions.clone()),
            None => vec![None; positions.len()],
        });
        SparseJson {
            rows: a.nrows(),
            cols: a.ncols(),
            entries: positions
                .iter()
                .map(|&(i, j)| (i, j, num(a.get(i, j))))
                .collect(),
            symbolic: symbolic.map(|mat| {
                positions
                    .iter()
                    .map(|&(i, j)| display(&mat.get(i, j)).to_string())
                    .collect()
            }),
            units,
        }
    }

    /// The dense matrix, checking the stated shape against the expected one and every
    /// entry against the shape.
    fn to_dense(
        &self,
        key: &str,
        expected_rows: usize,
        expected_cols: usize,
    ) -> Result<DMatrix<f64>, DeriveJsonError> {
        self.check_shape(key, expected_rows, expected_cols)?;
        let mut a = DMatrix::zeros(self.rows, self.cols);
        for &(i, j, value) in &self.entries {
            a[(i, j)] = value;
        }
        Ok(a)
    }
}

impl DeriveJson {
    /// The document `derive` writes for a printed derivation.
    pub(crate) fn from_report(r: &Report) -> DeriveJson {
        let lin = &r.der.lin;
        DeriveJson {
            coordinates: r.sys.coordinates.clone(),
            eigenvalues: match &r.spectrum {
                Spectrum::Computed(l) => Some(eigenvalues(l)),
                Spectrum::Omitted(_) => None,
            },
            eigenvalues_omitted: match &r.spectrum {
                Spectrum::Computed(_) => None,
                Spectrum::Omitted(reason) => Some(reason.clone()),
            },
            frozen: r.der.frozen.clone(),
            inputs: r.sys.inputs.clone(),
            matrices: MatricesJson::new(&r.sys, Some((lin, &r.der.model))),
            model: ModelDeclarations::of(&r.der.model),
            operating_point: r
                .der
                .operating_point
                .as_ref()
                .map(|p| p.coordinates.iter().cloned().collect()),
            parameters: r.values.clone(),
            state_space: state_space(&r.ss),
            states: r.ss.states.clone(),
            sensitivities: r.sensitivities.as_ref().map(SensitivityJson::list),
        }
    }

    /// The document for a numeric system without symbolic entries (e.g. assembled by
    /// hand), with the declarations of its names; the state space and its eigenvalues are
    /// computed from the matrices.
    pub fn from_numeric(
        sys: &LinearSystem,
        model: ModelDeclarations,
        parameters: BTreeMap<String, f64>,
    ) -> Result<DeriveJson, NumericError> {
        let ss = sys.state_space()?;
        let eig = ss.eigenvalues()?;
        let ss = ss.to_sparse();
        Ok(DeriveJson {
            coordinates: sys.coordinates.clone(),
            eigenvalues: Some(eigenvalues(&eig)),
            eigenvalues_omitted: None,
            frozen: Vec::new(),
            inputs: sys.inputs.clone(),
            matrices: MatricesJson::new(&sys.to_sparse(), None),
            model,
            operating_point: None,
            parameters,
            state_space: state_space(&ss),
            states: ss.states,
            sensitivities: None,
        })
    }

    /// The document as written: pretty-printed, with a final newline.
    pub fn to_pretty_string(&self) -> String {
        let s = serde_json::to_string_pretty(self).expect("JSON of numbers and strings");
        let mut s = crate::embed::json_escape_separators(s);
        s.push('\n');
        s
    }

    /// The numeric linear system of the matrices, after checking that every matrix has
    /// the shape the matrix table gives it and that the names agree with `model`.
    pub fn linear_system(&self) -> Result<LinearSystem, DeriveJsonError> {
        let names = |key, found: &[String], declared: Vec<String>| {
            if found == declared.as_slice() {
                Ok(())
            } else {
                Err(DeriveJsonError::Names {
                    key,
                    found: found.to_vec(),
                    declared,
                })
            }
        };
        let declared = |d: &[Declared]| d.iter().map(|c| c.name.clone()).collect();
        names(
            "coordinates",
            &self.coordinates,
            declared(&self.model.coordinates),
        )?;
        let inputs = self.model.inputs.iter().map(|u| u.name.clone()).collect();
        names("inputs", &self.inputs, inputs)?;
        let (n, m) = (self.coordinates.len(), self.inputs.len());
        let get = |kind: MatrixKind| {
            let spec = kind.spec();
            let (rows, cols) = (spec.rows.size(n, m), spec.cols.size(n, m));
            if kind == MatrixKind::E2 && self.matrices.e2.is_none() {
                return Ok(DMatrix::zeros(rows, cols));
            }
            if let Some(sparse) = self.matrices.sparse(kind) {
                return sparse.to_dense(&format!("matrices.{}.sparse", spec.symbol), rows, cols);
            }
            let key = format!("matrices.{}.numeric", spec.symbol);
            dense(&self.matrices.numeric(kind), &key, rows, cols)
        };
        let g = get(MatrixKind::G)?;
        self.state_space.check_shapes(n, m)?;
        Ok(LinearSystem {
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
            m: get(MatrixKind::M)?,
            c: get(MatrixKind::C)?,
            k: get(MatrixKind::K)?,
            e0: get(MatrixKind::E0)?,
            e1: get(MatrixKind::E1)?,
            e2: get(MatrixKind::E2)?,
            g: DVector::from_column_slice(g.as_slice()),
        })
    }

    /// Each input's kind, in input order.
    pub fn input_kinds(&self) -> Vec<InputKind> {
        self.model.inputs.iter().map(|u| u.kind).collect()
    }

    /// Each coordinate's unit, in coordinate order.
    pub fn coordinate_units(&self) -> Vec<String> {
        self.model
            .coordinates
            .iter()
            .map(|c| c.unit.clone())
            .collect()
    }
}

/// Rows → matrix, checking the shape.
fn dense(
    rows: &[Vec<f64>],
    key: &str,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<DMatrix<f64>, DeriveJsonError> {
    check_rows(rows, key, expected_rows, expected_cols)?;
    Ok(DMatrix::from_fn(expected_rows, expected_cols, |i, j| {
        rows[i][j]
    }))
}

pub(super) fn render(r: &Report) -> String {
    DeriveJson::from_report(r).to_pretty_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_checked_against_the_table() {
        let e = dense(&[vec![1.0, 2.0], vec![3.0]], "matrices.K.numeric", 2, 2).unwrap_err();
        assert_eq!(e.to_string(), "`matrices.K.numeric` is 2×1, expected 2×2");
        assert!(dense(&[vec![1.0]], "x", 1, 1).is_ok());
    }
}
