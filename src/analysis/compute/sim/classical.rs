//! The exact first-order-hold recurrence of [`super`] for a classically damped model
//! ([`crate::analysis::compute::classical`]): mode by mode in z = [η ; μ] = [Φᵀ M x₁ ; Φᵀ M x₂],
//! each mode's 2 × 2 system discretized exactly by the block exponential of [`super`]
//! ([`Discretization::new`] of the 2 × 2 A and its 2 × m B: a rigid mode, a critically
//! damped one and a huge damper need no special case), then the outputs from x₁ = Φ η and
//! x₂ = Φ μ: per block of samples one product Φ [η…] (n × n by n × len) for the rows of
//! x₁ the outputs read, and one for x₂'s, then y = C x + D u over C's nonzero entries.
//! A free run's coordinates need Φ η only: n² per sample where the general modal basis
//! (2n × 2n) costs 2n² for them and 4n² for every output.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use model_dsl::numeric::StateSpace;
use nalgebra::{DMatrix, DVector};

use super::{Discretization, Outputs};
use crate::analysis::compute::classical::ClassicalModes;

/// Samples per output block: Φ is packed once per block by the product, so blocks 4 times
/// the dense path's.
const CHUNK: usize = 4 * super::BLOCK;

/// The row ranges each block's product Φ·W is cut into ([`OutputMap::outputs`]).
const PARTS: usize = 4;

/// The recurrence of one step size (module docs).
#[derive(Clone, Debug)]
pub struct ClassicalDiscretization {
    /// n, the number of modes (and coordinates).
    n: usize,
    /// m, the number of inputs.
    inputs: usize,
    /// Each mode's 2 × 2 e^{A_k h}, row-major.
    step: Vec<[f64; 4]>,
    /// Γ1 − Γ2 of each mode (2 × m, row-major, mode after mode): multiplies u_k.
    g0: Vec<f64>,
    /// Γ2 of each mode: multiplies u_{k+1}.
    g1: Vec<f64>,
    /// Φ and Φᵀ M.
    modes: ClassicalModes,
    /// C (p × 2n) and D (p × m) of the state space.
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl ClassicalDiscretization {
    /// The recurrence of `ss` (whose A is the one of `modes`) with step `h`; `None` if a
    /// mode's step is not finite.
    pub fn new(ss: &StateSpace, modes: &ClassicalModes, h: f64) -> Option<Self> {
        let n = modes.len();
        let m = ss.b.ncols();
        let column = |j: usize, rows: std::ops::Range<usize>| -> Vec<f64> {
            let x: Vec<f64> = rows.map(|i| ss.b[(i, j)]).collect();
            modes.modal_of(&x)
        };
        let b1: Vec<Vec<f64>> = (0..m).map(|j| column(j, 0..n)).collect();
        let b2: Vec<Vec<f64>> = (0..m).map(|j| column(j, n..2 * n)).collect();
        let (mut step, mut g0, mut g1) = (Vec::with_capacity(n), Vec::new(), Vec::new());
        for k in 0..n {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -modes.omega2[k], -modes.damping[k]]);
            let b = DMatrix::from_fn(2, m, |i, j| if i == 0 { b1[j][k] } else { b2[j][k] });
            let disc = Discretization::new(&a, &b, h);
            step.push([
                disc.phi[(0, 0)],
                disc.phi[(0, 1)],
                disc.phi[(1, 0)],
                disc.phi[(1, 1)],
            ]);
            for i in 0..2 {
                g0.extend((0..m).map(|j| disc.g0[(i, j)]));
                g1.extend((0..m).map(|j| disc.g1[(i, j)]));
            }
        }
        let finite = step
            .iter()
            .flatten()
            .chain(&g0)
            .chain(&g1)
            .all(|x| x.is_finite());
        finite.then(|| ClassicalDiscretization {
            n,
            inputs: m,
            step,
            g0,
            g1,
            modes: modes.clone(),
            c: ss.c.clone(),
            d: ss.d.clone(),
        })
    }

    /// As [`super::Propagator::simulate_blocks`]: only `outputs`, to `sink` a block of
    /// `CHUNK` samples at a time.
    pub fn simulate_blocks(
        &self,
        x0: &DVector<f64>,
        u: Option<&[f64]>,
        steps: usize,
        outputs: Outputs,
        sink: &mut dyn FnMut(&[f64]),
    ) {
        let (n, m) = (self.n, self.inputs);
        let rows: Vec<usize> = match outputs {
            Outputs::All => (0..self.c.nrows()).collect(),
            Outputs::Rows(r) => r.to_vec(),
        };
        let map = OutputMap::new(&self.c, &rows, &self.modes.phi, n);
        let d = self.d.select_rows(&rows);
        let feedthrough = d
            .iter()
            .any(|x| *x != 0.0)
            .then(|| Mat::from_fn(d.nrows(), m, |i, j| d[(i, j)]));
        let p = rows.len();
        let mut eta = self.modes.modal_of(&x0.as_slice()[..n]);
        let mut mu = self.modes.modal_of(&x0.as_slice()[n..]);
        let len0 = CHUNK.min(steps);
        let (mut w_eta, mut w_mu) = (vec![0.0; n * len0], vec![0.0; n * len0]);
        let mut y = vec![0.0; p * len0];
        let mut x = Mat::<f64>::zeros(map.width, len0);
        for k0 in (0..steps).step_by(CHUNK) {
            let len = CHUNK.min(steps - k0);
            for j in 0..len {
                w_eta[j * n..(j + 1) * n].copy_from_slice(&eta);
                w_mu[j * n..(j + 1) * n].copy_from_slice(&mu);
                let k = k0 + j;
                if k + 1 < steps {
                    self.advance(&mut eta, &mut mu, u.map(|u| &u[k * m..(k + 2) * m]));
                }
            }
            let yk = &mut y[..len * p];
            let w = [&w_eta[..len * n], &w_mu[..len * n]];
            map.outputs(&self.modes.phi, w, len, &mut x, yk);
            if let (Some(d), Some(u)) = (&feedthrough, u) {
                let uk = MatRef::from_column_major_slice(&u[k0 * m..(k0 + len) * m], m, len);
                let yk = MatMut::from_column_major_slice_mut(yk, p, len);
                matmul(yk, Accum::Add, d.as_ref(), uk, 1.0, Par::Seq);
            }
            sink(&y[..len * p]);
        }
    }

    /// One step of every mode; `u` holds u_k then u_{k+1} (`None` for zero input).
    fn advance(&self, eta: &mut [f64], mu: &mut [f64], u: Option<&[f64]>) {
        let m = self.inputs;
        for (k, s) in self.step.iter().enumerate() {
            let (e, v) = (eta[k], mu[k]);
            let (mut e1, mut v1) = (s[0] * e + s[1] * v, s[2] * e + s[3] * v);
            if let Some(u) = u {
                let (g0, g1) = (&self.g0[2 * k * m..], &self.g1[2 * k * m..]);
                for i in 0..m {
                    e1 += g0[i] * u[i] + g1[i] * u[m + i];
                    v1 += g0[m + i] * u[i] + g1[m + i] * u[m + i];
                }
            }
            eta[k] = e1;
            mu[k] = v1;
        }
    }
}

/// Rows of Φ: a range of them, or a copy of the ones read.
enum PhiRows {
    /// `len` rows from `first` on.
    Range(usize, usize),
    /// The rows read, copied.
    Copied(Mat<f64>),
}

impl PhiRows {
    fn of<'a>(&'a self, phi: &'a Mat<f64>) -> MatRef<'a, f64> {
        match self {
            PhiRows::Range(first, len) => phi.as_ref().subrows(*first, *len),
            PhiRows::Copied(rows) => rows.as_ref(),
        }
    }
}

/// The outputs `rows` of y = C x from the modal coordinates: the rows of Φ that C reads
/// (for x₁ and for x₂), and C's nonzero entries on them.
struct OutputMap {
    /// Φ's rows read for x₁ (|read₁| × n) and for x₂.
    phi_q: Option<PhiRows>,
    phi_v: Option<PhiRows>,
    /// (output, position in [x₁ read ; x₂ read], C entry).
    entries: Vec<(usize, usize, f64)>,
    /// |read₁| + |read₂|.
    width: usize,
}

impl OutputMap {
    fn new(c: &DMatrix<f64>, rows: &[usize], phi: &Mat<f64>, n: usize) -> Self {
        let read = |part: std::ops::Range<usize>| -> Vec<usize> {
            part.filter(|&j| rows.iter().any(|&i| c[(i, j)] != 0.0))
                .collect()
        };
        let (q, v) = (read(0..n), read(n..2 * n));
        let mut position = vec![usize::MAX; 2 * n];
        for (at, &j) in q.iter().chain(&v).enumerate() {
            position[j] = at;
        }
        let entries = rows
            .iter()
            .enumerate()
            .flat_map(|(i, &r)| (0..2 * n).map(move |j| (i, r, j)))
            .filter(|&(_, r, j)| c[(r, j)] != 0.0)
            .map(|(i, r, j)| (i, position[j], c[(r, j)]))
            .collect();
        let select = |states: &[usize], offset: usize| {
            let (&first, &last) = (states.first()?, states.last()?);
            Some(if last - first + 1 == states.len() {
                PhiRows::Range(first - offset, states.len())
            } else {
                PhiRows::Copied(Mat::from_fn(states.len(), n, |i, k| {
                    phi[(states[i] - offset, k)]
                }))
            })
        };
        OutputMap {
            phi_q: select(&q, 0),
            phi_v: select(&v, n),
            entries,
            width: q.len() + v.len(),
        }
    }

    /// y (`len × p`, row-major) from the modal coordinates of `len` samples (`w_eta`,
    /// `w_mu`: n × len, column-major); `x` holds the states read (`width` × CHUNK).
    ///
    /// The products Φ·W are cut into [`PARTS`] fixed row ranges, each a sequential faer
    /// product on rayon's threads: the same numbers on any number of cores, and no
    /// spinning barrier per block (faer's own parallel product spent a fifth of the
    /// simulation's time waiting in one on the shared 2-core machine).
    fn outputs(&self, phi: &Mat<f64>, w: [&[f64]; 2], len: usize, x: &mut Mat<f64>, y: &mut [f64]) {
        let [w_eta, w_mu] = w;
        use rayon::prelude::*;
        let n = w_eta.len() / len.max(1);
        let mut tasks: Vec<(MatRef<'_, f64>, MatRef<'_, f64>, MatMut<'_, f64>)> = Vec::new();
        let mut rest = x.as_mut().subcols_mut(0, len);
        for (rows, w) in [(&self.phi_q, w_eta), (&self.phi_v, w_mu)] {
            let Some(rows) = rows else { continue };
            let phi = rows.of(phi);
            let w = MatRef::from_column_major_slice(w, n, len);
            let rows = phi.nrows();
            let (mut out, tail) = rest.split_at_row_mut(rows);
            rest = tail;
            // Parts of whole 12-row microkernel tiles.
            let part = rows.div_ceil(PARTS).next_multiple_of(12);
            let mut at = 0;
            while at < rows {
                let take = part.min(rows - at);
                let (head, tail) = out.split_at_row_mut(take);
                tasks.push((phi.subrows(at, take), w, head));
                out = tail;
                at += take;
            }
        }
        tasks.into_par_iter().for_each(|(phi, w, out)| {
            matmul(out, Accum::Replace, phi, w, 1.0, Par::Seq);
        });
        let p = y.len() / len.max(1);
        y.fill(0.0);
        for j in 0..len {
            let (yj, xj) = (&mut y[j * p..(j + 1) * p], x.col(j));
            for &(i, at, c) in &self.entries {
                yj[i] += c * xj[at];
            }
        }
    }
}
