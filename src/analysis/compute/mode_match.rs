//! The modes of two models matched by the modal assurance criterion (MAC).
//!
//! A mode is an eigenvalue λ of A with Im λ ≥ 0 (one per conjugate pair; a real
//! eigenvalue is a mode of its own) and its shape φ, the coordinate part of A's right
//! eigenvector ([`super::modal::eigenvector`]). Two models need not have the
//! same coordinates, so shapes are compared over the coordinates both have (by name):
//!
//! ```text
//! MAC(φa, φb) = |φaᴴ φb|² / ((φaᴴ φa)(φbᴴ φb))      ∈ [0, 1]
//! ```
//!
//! 1 for the same shape (whatever the scale and phase), 0 for orthogonal ones. Pairs are
//! matched greedily: the pair with the largest MAC first (MACs within 1e-6 are a tie,
//! broken by the closer frequency, then by old and new index),
//! each mode at most once, down to [`MAC_MATCH`]; what is left vanished (old) or appeared
//! (new). Matching by shape, not by order, is what keeps two modes whose frequencies cross
//! paired with themselves.

use model_dsl::numeric::StateSpace;
use model_dsl::numeric::{damping_ratio, natural_frequency_hz};
use nalgebra::{Complex, DMatrix};

use super::modal::{eigenvector, modes};

/// The smallest MAC of a matched pair: above it a shape is more alike than unlike its
/// partner (the shared coordinates' part of the shape).
pub const MAC_MATCH: f64 = 0.5;

/// One mode as the diff shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeSummary {
    /// The eigenvalue λ \[1/s\].
    pub lambda: Complex<f64>,
    /// Natural frequency |λ|/2π \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio −Re λ/|λ| (NaN for λ = 0).
    pub damping_ratio: f64,
    /// The coordinate with the largest share of the mode's kinetic energy.
    pub dominant: String,
}

/// A mode of the old model and the new mode it matched.
#[derive(Clone, Debug, PartialEq)]
pub struct ModePair {
    /// Before.
    pub old: ModeSummary,
    /// After.
    pub new: ModeSummary,
    /// Their MAC over the shared coordinates.
    pub mac: f64,
}

/// The modes before and after.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModeComparison {
    /// The coordinates the shapes are compared over (the new model's order).
    pub shared: Vec<String>,
    /// Matched pairs, in the old model's mode order.
    pub matched: Vec<ModePair>,
    /// Old modes without a partner.
    pub vanished: Vec<ModeSummary>,
    /// New modes without a partner.
    pub appeared: Vec<ModeSummary>,
}

/// The MAC of two shapes (0 if either is zero).
pub fn mac(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if na > 0.0 && nb > 0.0 {
        dot.norm_sqr() / (na * nb)
    } else {
        0.0
    }
}

/// MACs that differ by less than this are equally good: the pair closer in frequency wins
/// (with one shared coordinate every MAC is 1).
const MAC_TIE: f64 = 1e-6;

/// Greedy MAC matching (module docs): `(old index, new index, MAC)` in old index order.
/// `old_hz` and `new_hz` are the modes' frequencies, which break ties of MAC.
pub fn match_shapes(
    old: &[Shape],
    new: &[Shape],
    old_hz: &[f64],
    new_hz: &[f64],
) -> Vec<(usize, usize, f64)> {
    let mut pairs: Vec<(usize, usize, f64)> = Vec::new();
    for (i, a) in old.iter().enumerate() {
        for (j, b) in new.iter().enumerate() {
            pairs.push((i, j, mac(a, b)));
        }
    }
    let apart = |i: usize, j: usize| (new_hz[j].max(1e-300) / old_hz[i].max(1e-300)).ln().abs();
    let tier = |m: f64| (m / MAC_TIE).round();
    pairs.sort_by(|x, y| {
        tier(y.2)
            .total_cmp(&tier(x.2))
            .then(apart(x.0, x.1).total_cmp(&apart(y.0, y.1)))
            .then(x.0.cmp(&y.0))
            .then(x.1.cmp(&y.1))
    });
    let (mut used_old, mut used_new) = (vec![false; old.len()], vec![false; new.len()]);
    let mut out = Vec::new();
    for (i, j, m) in pairs {
        if m < MAC_MATCH {
            continue;
        }
        if !used_old[i] && !used_new[j] {
            used_old[i] = true;
            used_new[j] = true;
            out.push((i, j, m));
        }
    }
    out.sort_by_key(|p| p.0);
    out
}

/// A mode shape over the shared coordinates.
type Shape = Vec<Complex<f64>>;

/// What the modes of one side are computed from: the state space, the coordinate names
/// (its first states) and the mass matrix (for the dominant coordinate).
#[derive(Clone, Copy)]
pub struct ModalSide<'a> {
    /// The state-space form.
    pub ss: &'a StateSpace,
    /// The coordinates, in state order.
    pub coordinates: &'a [String],
    /// M.
    pub mass: &'a DMatrix<f64>,
}

/// A side's modes and their shapes over `shared` (coordinate names).
fn side_modes(
    side: ModalSide,
    shared: &[String],
) -> Result<(Vec<ModeSummary>, Vec<Shape>), model_dsl::numeric::NumericError> {
    let coords = side.coordinates;
    let all = modes(side.ss, coords, Some(side.mass))?;
    let a: DMatrix<Complex<f64>> = side.ss.a.map(|x| Complex::new(x, 0.0));
    let index: Vec<usize> = shared
        .iter()
        .filter_map(|s| coords.iter().position(|c| c == s))
        .collect();
    let mut summaries = Vec::new();
    let mut shapes = Vec::new();
    for m in all.iter().filter(|m| m.lambda.im >= 0.0) {
        let v = eigenvector(&a, m.lambda);
        shapes.push(index.iter().map(|&i| v[i]).collect());
        summaries.push(ModeSummary {
            lambda: m.lambda,
            freq_hz: natural_frequency_hz(m.lambda),
            damping_ratio: damping_ratio(m.lambda).unwrap_or(f64::NAN),
            dominant: m.dominant.clone(),
        });
    }
    Ok((summaries, shapes))
}

/// The modes of `a` (old) and `b` (new) matched by MAC; an error names its side (0 old,
/// 1 new).
pub fn compare(
    a: ModalSide,
    b: ModalSide,
) -> Result<ModeComparison, (usize, model_dsl::numeric::NumericError)> {
    let shared: Vec<String> = b
        .coordinates
        .iter()
        .filter(|c| a.coordinates.contains(c))
        .cloned()
        .collect();
    let (old, old_shapes) = side_modes(a, &shared).map_err(|e| (0, e))?;
    let (new, new_shapes) = side_modes(b, &shared).map_err(|e| (1, e))?;
    let hz = |m: &[ModeSummary]| m.iter().map(|m| m.freq_hz).collect::<Vec<_>>();
    let pairs = match_shapes(&old_shapes, &new_shapes, &hz(&old), &hz(&new));
    let matched = pairs
        .iter()
        .map(|&(i, j, mac)| ModePair {
            old: old[i].clone(),
            new: new[j].clone(),
            mac,
        })
        .collect();
    let vanished = (0..old.len())
        .filter(|i| !pairs.iter().any(|p| p.0 == *i))
        .map(|i| old[i].clone())
        .collect();
    let appeared = (0..new.len())
        .filter(|j| !pairs.iter().any(|p| p.1 == *j))
        .map(|j| new[j].clone())
        .collect();
    Ok(ModeComparison {
        shared,
        matched,
        vanished,
        appeared,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real(v: &[f64]) -> Vec<Complex<f64>> {
        v.iter().map(|&x| Complex::new(x, 0.0)).collect()
    }

    #[test]
    fn mac_ignores_scale_and_phase() {
        let a = real(&[1.0, 2.0, -1.0]);
        let b: Vec<Complex<f64>> = a.iter().map(|x| x * Complex::new(0.0, -3.0)).collect();
        assert!((mac(&a, &b) - 1.0).abs() < 1e-15);
        assert_eq!(mac(&real(&[1.0, 0.0]), &real(&[0.0, 1.0])), 0.0);
        // |1·1 + 1·0|² / (2·1) = 1/2.
        assert!((mac(&real(&[1.0, 1.0]), &real(&[1.0, 0.0])) - 0.5).abs() < 1e-15);
        assert_eq!(mac(&real(&[0.0, 0.0]), &real(&[1.0, 0.0])), 0.0);
    }

    #[test]
    fn shapes_are_matched_by_likeness_not_order() {
        let old = vec![real(&[1.0, 0.1]), real(&[-0.1, 1.0])];
        // The same two shapes, listed the other way round, one of them slightly changed.
        let new = vec![real(&[0.0, 1.0]), real(&[1.0, 0.2])];
        let pairs = match_shapes(&old, &new, &[1.0, 2.0], &[2.0, 1.0]);
        assert_eq!(
            pairs.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
            [(0, 1), (1, 0)]
        );
        // A shape unlike every old one is not matched.
        let pairs = match_shapes(&old[..1], &[real(&[0.0, 1.0])], &[1.0], &[1.0]);
        assert!(pairs.is_empty());
        // One shared coordinate: every MAC is 1, the closer frequency decides.
        let one = vec![real(&[1.0]), real(&[-2.0])];
        let pairs = match_shapes(&one, &one[..1], &[11.1, 1.25], &[1.3]);
        assert_eq!(
            pairs.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
            [(1, 0)]
        );
    }
}
