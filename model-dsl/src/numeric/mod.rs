//! Numeric linear model: the matrices of `M q̈ + C q̇ + K q = E0 u + E1 u̇ + E2 ü`
//! evaluated at parameter values, and the state-space form that removes `u̇` and `ü`
//! exactly.
//!
//! Without base motion (E2 = 0), with `x = [q ; q̇ − M⁻¹E1 u]` (n coordinates, m inputs,
//! 2n states):
//!
//! ```text
//! A = [ 0       I     ]     B = [ M⁻¹E1             ]
//!     [ −M⁻¹K  −M⁻¹C  ]         [ M⁻¹(E0 − C M⁻¹E1) ]
//! y = [q ; q̇] = C x + D u,   C = I₂ₙ,   D = [ 0 ; M⁻¹E1 ]
//! ```
//!
//! Check: q̇ = x₂ + M⁻¹E1 u, and M ẋ₂ = M q̈ − E1 u̇ = E0 u − C q̇ − K q, so u̇ cancels.
//!
//! With base motion, first w = q − P u with P = M⁻¹E2: then M ẅ = M q̈ − E2 ü, and
//! `M ẅ + C ẇ + K w = (E0 − K P) u + (E1 − C P) u̇` has no ü. The same construction on w
//! (E0 and E1 replaced by E0' = E0 − K P and E1' = E1 − C P, F = M⁻¹E1'):
//!
//! ```text
//! x = [q − P u ; q̇ − P u̇ − F u],   A as above,   B = [ F ; M⁻¹(E0' − C F) ]
//! y = [q ; q̇] = C x + D u + D₁ u̇,   C = I₂ₙ,   D = [ P ; F ],   D₁ = [ 0 ; P ]
//! ```
//!
//! The physical rates need u̇ (q̇ = x₂ + F u + P u̇): the outputs have a second
//! feedthrough, D₁, of the input rates, zero without base motion. Everything that reads
//! the outputs (the frequency response, `analyze`'s time responses, the generated
//! `output`) adds D₁ u̇; the state x and its equation ẋ = A x + B u need no input rate.
//! With E2 = 0 the numbers are those of the first construction bit for bit (P is not
//! formed).

pub(crate) mod eigen;
pub(crate) mod equilibrium;
mod mass;
pub(crate) mod modal;
pub(crate) mod parametric;
pub(crate) mod params;
pub(crate) mod sensitivity;
pub(crate) mod sparse;
mod unbalanced;

// The numeric layer's surface, each item by one path: `numeric::X`.
pub use eigen::{EigenDecomposition, NALGEBRA_UP_TO, hessenberg, sort_eigenvalues};
pub use equilibrium::{EQUILIBRIUM_TOLERANCE, EquilibriumError, NewtonError};
pub use modal::{Stability, damped_frequency_hz, damping_ratio, natural_frequency_hz, stability};
pub use parametric::{EvaluationError, ParametricSystem};
pub use params::ParamFile;
pub use sensitivity::{
    EigenSensitivity, ParameterDerivatives, Sensitivities, SensitivityError, StateSpaceDerivative,
    SystemDerivative, inverse_iteration, state_space_derivative,
};
pub use sparse::SparseMatrix;
pub use unbalanced::Unbalanced;

use crate::matrices::MatrixKind;
use nalgebra::{Complex, DMatrix, DMatrixView, DVector};

/// Numeric matrices of a linearized model, rows in coordinate order, columns in
/// coordinate or input order. `Mat` is how a matrix is stored: dense (the default, what
/// the analysis computes with) or by its entries ([`SparseMatrix`], what `derive` and
/// `check` use).
#[derive(Clone, Debug)]
pub struct LinearSystem<Mat = DMatrix<f64>> {
    /// Coordinate names q, in row order.
    pub coordinates: Vec<String>,
    /// Input names u, in column order of E0 and E1.
    pub inputs: Vec<String>,
    /// Mass matrix M (n×n), symmetric positive definite.
    pub m: Mat,
    /// Damping matrix C (n×n).
    pub c: Mat,
    /// Stiffness matrix K (n×n).
    pub k: Mat,
    /// Input stiffness E0 (n×m).
    pub e0: Mat,
    /// Input damping E1 (n×m), multiplies u̇.
    pub e1: Mat,
    /// Input mass E2 (n×m), multiplies ü (base motion); zero without it.
    pub e2: Mat,
    /// Static generalized load G = ∂V/∂q − Q at the operating point (n).
    pub g: DVector<f64>,
}

/// `ẋ = A x + B u`, `y = C x + D u`; `Mat` as for [`LinearSystem`].
#[derive(Clone, Debug)]
pub struct StateSpace<Mat = DMatrix<f64>> {
    /// Names of y (and x's physical meaning): the coordinates, then `dot(coordinate)`.
    pub states: Vec<String>,
    /// Input names u, in column order of B and D.
    pub inputs: Vec<String>,
    /// State matrix A (2n × 2n).
    pub a: Mat,
    /// Input matrix B (2n × m).
    pub b: Mat,
    /// Output matrix C (2n × 2n): the identity, y = [q ; q̇].
    pub c: Mat,
    /// Feedthrough D (2n × m): q̇ = x₂ + M⁻¹E1 u (and q = x₁ + P u with base motion).
    pub d: Mat,
    /// Feedthrough D₁ (2n × m) of the input rates u̇: `[0 ; M⁻¹E2]`, zero without base
    /// motion (module docs).
    pub d1: Mat,
}

/// Why a numeric linear system has no state-space form. Each failure names the
/// coordinates or states it is about (the indices are kept for locating them).
#[derive(Clone, Debug, PartialEq)]
pub enum NumericError {
    /// M is not positive definite: the leading minor of `coordinate` fails.
    MassNotPositiveDefinite {
        /// The failing pivot's coordinate index.
        coordinate: usize,
        /// Its name.
        name: String,
    },
    /// M differs from Mᵀ at (row, col).
    MassNotSymmetric {
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// The row's coordinate.
        row_name: String,
        /// The column's coordinate.
        col_name: String,
    },
    /// A, B or D has an entry that is NaN or infinite (the parameters overflow).
    NotFinite {
        /// `"A"`, `"B"` or `"D"`.
        matrix: &'static str,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// The row's state (`x` or `dot(x)`).
        row_name: String,
        /// The column's state (A) or input (B, D).
        col_name: String,
    },
    /// The eigenvalue iteration did not converge.
    EigenvaluesDidNotConverge,
}

impl std::fmt::Display for NumericError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NumericError::MassNotPositiveDefinite { name, .. } => {
                write!(
                    f,
                    "the mass matrix is not positive definite (row of `{name}`)"
                )
            }
            NumericError::MassNotSymmetric {
                row_name, col_name, ..
            } => write!(
                f,
                "the mass matrix is not symmetric: M[{row_name}, {col_name}] ≠ M[{col_name}, {row_name}]"
            ),
            NumericError::NotFinite {
                matrix,
                row_name,
                col_name,
                ..
            } => write!(
                f,
                "the state-space entry {matrix}[{row_name}, {col_name}] is not finite: the parameter values overflow"
            ),
            NumericError::EigenvaluesDidNotConverge => {
                write!(f, "the eigenvalues of A did not converge")
            }
        }
    }
}

impl std::error::Error for NumericError {}

impl<Mat> LinearSystem<Mat> {
    /// Number of coordinates n.
    pub fn n_coordinates(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of inputs m.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Names of the 2n states: coordinates, then their rates as `dot(name)`.
    pub(crate) fn state_names(&self) -> Vec<String> {
        let mut names = self.coordinates.clone();
        names.extend(self.coordinates.iter().map(|c| format!("dot({c})")));
        names
    }
}

impl LinearSystem {
    /// The numeric matrix of `kind` (G as one column), shaped as the
    /// [matrix table](crate::matrices) says.
    pub fn matrix(&self, kind: MatrixKind) -> DMatrixView<'_, f64> {
        fn whole(a: &DMatrix<f64>) -> DMatrixView<'_, f64> {
            a.view((0, 0), a.shape())
        }
        match kind {
            MatrixKind::M => whole(&self.m),
            MatrixKind::C => whole(&self.c),
            MatrixKind::K => whole(&self.k),
            MatrixKind::E0 => whole(&self.e0),
            MatrixKind::E1 => whole(&self.e1),
            MatrixKind::E2 => whole(&self.e2),
            MatrixKind::G => self.g.view((0, 0), (self.g.len(), 1)),
        }
    }

    /// Checks that M is symmetric positive definite; on failure names the first row that
    /// fails ([`crate::numeric::mass`], on M's nonzero entries: no copy of M).
    pub(crate) fn check_mass(&self) -> Result<(), NumericError> {
        let n = self.n_coordinates();
        let entries: Vec<(usize, usize, f64)> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .filter(|&(i, j)| self.m[(i, j)] != 0.0)
            .map(|(i, j)| (i, j, self.m[(i, j)]))
            .collect();
        crate::numeric::mass::check(&self.coordinates, &entries)
    }

    /// The state-space form of the module docs.
    pub fn state_space(&self) -> Result<StateSpace, NumericError> {
        self.check_mass()?;
        let (n, m) = (self.n_coordinates(), self.n_inputs());
        let chol =
            MassFactor::new(&self.m).ok_or_else(|| NumericError::MassNotPositiveDefinite {
                coordinate: 0,
                name: self.coordinates.first().cloned().unwrap_or_default(),
            })?;
        let mut minus_minv_k = chol.solve(&self.k);
        minus_minv_k.neg_mut();
        let mut minus_minv_c = chol.solve(&self.c);
        minus_minv_c.neg_mut();
        // Base motion: E0 and E1 of w = q − P u (module docs); without it, not formed.
        let shifted = has_entries(&self.e2).then(|| {
            let p = chol.solve(&self.e2);
            (&self.e0 - &self.k * &p, &self.e1 - &self.c * &p, p)
        });
        let (e0, e1) = match &shifted {
            Some((e0, e1, _)) => (e0, e1),
            None => (&self.e0, &self.e1),
        };
        let minv_e1 = chol.solve(e1);
        let minv_e0_eff = chol.solve(&(e0 - &self.c * &minv_e1));

        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&minus_minv_k);
        a.view_mut((n, n), (n, n)).copy_from(&minus_minv_c);
        drop((minus_minv_k, minus_minv_c));
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((0, 0), (n, m)).copy_from(&minv_e1);
        b.view_mut((n, 0), (n, m)).copy_from(&minv_e0_eff);
        let c = DMatrix::identity(2 * n, 2 * n);
        let mut d = DMatrix::zeros(2 * n, m);
        d.view_mut((n, 0), (n, m)).copy_from(&minv_e1);
        let mut d1 = DMatrix::zeros(2 * n, m);
        if let Some((_, _, p)) = &shifted {
            d.view_mut((0, 0), (n, m)).copy_from(p);
            d1.view_mut((n, 0), (n, m)).copy_from(p);
        }
        // Non-finite entries would make the eigenvalue iteration loop forever.
        let states = self.state_names();
        for (matrix, x, cols) in [
            ("A", &a, &states),
            ("B", &b, &self.inputs),
            ("D", &d, &self.inputs),
            ("D1", &d1, &self.inputs),
        ] {
            if let Some((row, col)) = crate::numeric::sparse::first_not_finite(x) {
                return Err(NumericError::NotFinite {
                    matrix,
                    row,
                    col,
                    row_name: states[row].clone(),
                    col_name: cols[col].clone(),
                });
            }
        }
        Ok(StateSpace {
            states,
            inputs: self.inputs.clone(),
            a,
            b,
            c,
            d,
            d1,
        })
    }
}

/// Whether `a` has an entry that is not 0 (E2: whether the model has base motion).
pub(crate) fn has_entries(a: &DMatrix<f64>) -> bool {
    a.iter().any(|x| *x != 0.0)
}

/// Up to this many coordinates M⁻¹ is applied through nalgebra's unblocked dense
/// Cholesky factor, whose rounding every snapshot pins bit for bit; above it through
/// faer's sparse one (fill-reducing order), whose solves cost what the factor's nonzeros
/// cost: O(n) per column for a diagonal or banded M instead of O(n²), so M⁻¹K is O(n²),
/// not O(n³) (issue 11). Also the size up to which [`crate::numeric::sparse`] runs the dense path.
pub(crate) const SMALL_MASS: usize = 100;

/// The Cholesky factor M = L Lᵀ, to solve M X = B.
pub(crate) enum MassFactor {
    Small(nalgebra::Cholesky<f64, nalgebra::Dyn>),
    Large(faer::sparse::linalg::solvers::Llt<usize, f64>),
}

impl MassFactor {
    /// The factor of a symmetric positive definite `m`; `None` if it is not.
    fn new(m: &DMatrix<f64>) -> Option<MassFactor> {
        if m.nrows() <= SMALL_MASS {
            return m.clone().cholesky().map(MassFactor::Small);
        }
        let n = m.nrows();
        let lower = (0..n)
            .flat_map(|j| (j..n).map(move |i| (i, j)))
            .filter(|&(i, j)| m[(i, j)] != 0.0)
            .map(|(i, j)| (i, j, m[(i, j)]));
        MassFactor::sparse(n, lower)
    }

    /// faer's sparse factor of the n×n matrix whose lower triangle has the nonzero
    /// entries `lower` `(row ≥ col, col, value)`; `None` if it is not positive definite.
    pub(crate) fn sparse(
        n: usize,
        lower: impl Iterator<Item = (usize, usize, f64)>,
    ) -> Option<MassFactor> {
        crate::numeric::eigen::fix_faer_parallelism();
        let lower: Vec<faer::sparse::Triplet<usize, usize, f64>> = lower
            .map(|(i, j, x)| faer::sparse::Triplet::new(i, j, x))
            .collect();
        let sparse =
            faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &lower).ok()?;
        sparse
            .sp_cholesky(faer::Side::Lower)
            .ok()
            .map(MassFactor::Large)
    }

    /// M⁻¹ b.
    pub(crate) fn solve(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        use faer::linalg::solvers::SolveCore;
        match self {
            MassFactor::Small(chol) => chol.solve(b),
            MassFactor::Large(llt) => {
                // In place on nalgebra's column-major storage: no copy of b but the result.
                let mut x = b.clone();
                let (rows, cols) = x.shape();
                let view = faer::MatMut::from_column_major_slice_mut(x.as_mut_slice(), rows, cols);
                llt.solve_in_place_with_conj(faer::Conj::No, view);
                x
            }
        }
    }
}

impl StateSpace {
    /// Eigenvalues of A in the order of [`sort_eigenvalues`], computed with faer; an iteration that does not converge (or a non-finite A) is an
    /// error, never a hang and never NaN.
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, NumericError> {
        crate::numeric::eigen::eigenvalues(&self.a)
    }

    /// Eigenvalues of A (as `StateSpace::eigenvalues`, same order) with a right
    /// eigenvector each, normalized as [`EigenDecomposition`] says.
    pub fn eigen_decomposition(&self) -> Result<EigenDecomposition, NumericError> {
        crate::numeric::eigen::decomposition(&self.a)
    }
}

/// The numeric form of the same reduction, for a system known only by its numbers (a
/// derive JSON): the frozen coordinates' rows and columns deleted, which the module docs
/// show is the same.
impl LinearSystem {
    /// The system with the coordinates `names` frozen at the operating point.
    pub fn frozen(&self, names: &[String]) -> Result<LinearSystem, crate::reduce::FreezeError> {
        let coords = &self.coordinates;
        for name in names {
            if !coords.contains(name) {
                return Err(crate::reduce::FreezeError::UnknownCoordinate {
                    name: name.clone(),
                    known: coords.clone(),
                });
            }
        }
        let keep: Vec<usize> = (0..coords.len())
            .filter(|&i| !names.contains(&coords[i]))
            .collect();
        if keep.is_empty() {
            return Err(crate::reduce::FreezeError::NothingLeft);
        }
        let rows = |a: &nalgebra::DMatrix<f64>| a.select_rows(keep.iter());
        let square = |a: &nalgebra::DMatrix<f64>| rows(a).select_columns(keep.iter());
        Ok(LinearSystem {
            coordinates: keep.iter().map(|&i| coords[i].clone()).collect(),
            inputs: self.inputs.clone(),
            m: square(&self.m),
            c: square(&self.c),
            k: square(&self.k),
            e0: rows(&self.e0),
            e1: rows(&self.e1),
            e2: rows(&self.e2),
            g: self.g.select_rows(keep.iter()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_dof(m: f64, k: f64) -> LinearSystem {
        let s = |x: f64| DMatrix::from_element(1, 1, x);
        LinearSystem {
            coordinates: vec!["x".into()],
            inputs: vec![],
            m: s(m),
            c: s(0.1),
            k: s(k),
            e0: DMatrix::zeros(1, 0),
            e1: DMatrix::zeros(1, 0),
            e2: DMatrix::zeros(1, 0),
            g: DVector::zeros(1),
        }
    }

    #[test]
    fn eigenvalues_of_a_damped_oscillator() {
        // λ = −c/2m ± j√(k/m − (c/2m)²)
        let eig = one_dof(2.0, 8.0)
            .state_space()
            .unwrap()
            .eigenvalues()
            .unwrap();
        let (re, im) = (-0.1 / 4.0, (4.0f64 - (0.1f64 / 4.0).powi(2)).sqrt());
        assert!((eig[0].re - re).abs() < 1e-12 && (eig[0].im - im).abs() < 1e-12);
        assert!((eig[1].im + im).abs() < 1e-12);
    }

    #[test]
    fn overflowing_parameters_are_an_error_not_a_hang() {
        let e = one_dof(1e-300, 1e300).state_space().unwrap_err();
        assert_eq!(
            e,
            NumericError::NotFinite {
                matrix: "A",
                row: 1,
                col: 0,
                row_name: "dot(x)".into(),
                col_name: "x".into(),
            }
        );
        // Named by the states, not by indices: A's row 1 is dot(x), its column 0 is x.
        assert_eq!(
            e.to_string(),
            "the state-space entry A[dot(x), x] is not finite: the parameter values overflow"
        );
        let mut ss = one_dof(1.0, 1.0).state_space().unwrap();
        ss.a[(1, 0)] = f64::NAN;
        assert_eq!(
            ss.eigenvalues(),
            Err(NumericError::EigenvaluesDidNotConverge)
        );
    }

    #[test]
    fn mass_check_names_the_failing_row() {
        let mut sys = one_dof(1.0, 1.0);
        sys.m[(0, 0)] = 0.0;
        assert_eq!(
            sys.check_mass(),
            Err(NumericError::MassNotPositiveDefinite {
                coordinate: 0,
                name: "x".into()
            })
        );
        assert_eq!(
            sys.check_mass().unwrap_err().to_string(),
            "the mass matrix is not positive definite (row of `x`)"
        );
    }

    #[test]
    fn an_asymmetric_mass_matrix_is_named_by_its_coordinates() {
        let s = |x: f64| DMatrix::from_element(2, 2, x);
        let mut sys = LinearSystem {
            coordinates: vec!["z".into(), "phi".into()],
            inputs: vec![],
            m: DMatrix::identity(2, 2),
            c: s(0.0),
            k: s(0.0),
            e0: DMatrix::zeros(2, 0),
            e1: DMatrix::zeros(2, 0),
            e2: DMatrix::zeros(2, 0),
            g: DVector::zeros(2),
        };
        sys.m[(1, 0)] = 0.5;
        assert_eq!(
            sys.state_space().unwrap_err().to_string(),
            "the mass matrix is not symmetric: M[phi, z] ≠ M[z, phi]"
        );
    }
}
