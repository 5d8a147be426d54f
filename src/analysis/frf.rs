//! Frequency response H(jω) = C (jωI − A)⁻¹ B + D with a complex LU per frequency.
//!
//! Because the state space already contains the input-rate terms (x = [q ; q̇ − M⁻¹E1 u]),
//! a displacement input u = U e^{jωt} automatically carries u̇ = jωU: no separate rate
//! input is needed.

use model_dsl::StateSpace;
use nalgebra::{Complex, DMatrix, DVector};

/// `n` log-spaced points from `a` to `b` inclusive.
pub fn log_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|i| (la + (lb - la) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// The full transfer matrix at s (p × m); `None` if sI − A is singular.
pub fn transfer(ss: &StateSpace, s: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
    let n = ss.a.nrows();
    let mut m = ss.a.map(|x| Complex::new(-x, 0.0));
    for i in 0..n {
        m[(i, i)] += s;
    }
    let x = m.lu().solve(&ss.b.map(|x| Complex::new(x, 0.0)))?;
    Some(ss.c.map(|x| Complex::new(x, 0.0)) * x + ss.d.map(|x| Complex::new(x, 0.0)))
}

/// Static gain −C A⁻¹ B + D; `None` if A is singular.
pub fn static_gain(ss: &StateSpace) -> Option<DMatrix<f64>> {
    let x = ss.a.clone().lu().solve(&ss.b)?;
    Some(-&ss.c * x + &ss.d)
}

/// Complex response of every output to the input combination `weights` (length m) at the
/// frequencies `freqs_hz`: row f, column output.
pub fn response(
    ss: &StateSpace,
    weights: &DVector<f64>,
    freqs_hz: &[f64],
) -> Option<DMatrix<Complex<f64>>> {
    let n = ss.a.nrows();
    let p = ss.c.nrows();
    let bw = (&ss.b * weights).map(|x| Complex::new(x, 0.0));
    let dw = &ss.d * weights;
    let cc = ss.c.map(|x| Complex::new(x, 0.0));
    let neg_a = ss.a.map(|x| Complex::new(-x, 0.0));
    let mut out = DMatrix::zeros(freqs_hz.len(), p);
    let mut m = neg_a.clone();
    for (row, &f) in freqs_hz.iter().enumerate() {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        m.copy_from(&neg_a);
        for i in 0..n {
            m[(i, i)] += s;
        }
        let x = m.clone().lu().solve(&bw)?;
        let y = &cc * x;
        for j in 0..p {
            out[(row, j)] = y[j] + Complex::new(dw[j], 0.0);
        }
    }
    Some(out)
}

/// Frequency of the largest magnitude of each output column; `None` for an output whose
/// response is zero (below 1e-12 of the largest response of any output).
pub fn peaks(freqs_hz: &[f64], mag: &DMatrix<f64>) -> Vec<Option<(f64, f64)>> {
    let global = mag.iter().copied().fold(0.0, f64::max);
    (0..mag.ncols())
        .map(|j| {
            let (i, v) = (0..mag.nrows())
                .map(|i| (i, mag[(i, j)]))
                .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            if v > 1e-12 * global && v.is_finite() {
                Some((freqs_hz[i], v))
            } else {
                None
            }
        })
        .collect()
}

/// Refines each grid peak of [`peaks`] to the true maximum of |H(jω)| between the grid
/// neighbours, by golden-section search in log-frequency (the magnitude near a resonance
/// is unimodal on that bracket). Peaks at the ends of the grid stay as they are.
pub fn refine_peaks(
    ss: &StateSpace,
    weights: &DVector<f64>,
    freqs_hz: &[f64],
    peaks: &mut [Option<(f64, f64)>],
) {
    for (j, peak) in peaks.iter_mut().enumerate() {
        let Some((f0, _)) = *peak else { continue };
        let Some(i) = freqs_hz.iter().position(|f| *f == f0) else {
            continue;
        };
        if i == 0 || i + 1 == freqs_hz.len() {
            continue;
        }
        let mag = |log_f: f64| {
            response(ss, weights, &[log_f.exp()]).map_or(f64::NEG_INFINITY, |h| h[(0, j)].norm())
        };
        let (mut a, mut b) = (freqs_hz[i - 1].ln(), freqs_hz[i + 1].ln());
        let r = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
        let (mut m1, mut m2) = (mag(x1), mag(x2));
        for _ in 0..60 {
            if m1 < m2 {
                a = x1;
                (x1, m1) = (x2, m2);
                x2 = a + r * (b - a);
                m2 = mag(x2);
            } else {
                b = x2;
                (x2, m2) = (x1, m1);
                x1 = b - r * (b - a);
                m1 = mag(x1);
            }
        }
        let (x, m) = if m1 > m2 { (x1, m1) } else { (x2, m2) };
        if let Some((_, grid_max)) = *peak
            && m.is_finite()
            && m >= grid_max
        {
            *peak = Some((x.exp(), m));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_resonance() {
        let (w, z) = (2.0 * std::f64::consts::PI, 0.05);
        let ss = StateSpace {
            states: vec!["x".into(), "dot(x)".into()],
            inputs: vec!["u".into()],
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            c: DMatrix::identity(2, 2),
            d: DMatrix::zeros(2, 1),
        };
        let f = log_space(0.1, 10.0, 2001);
        let r = response(&ss, &DVector::from_element(1, 1.0), &f).unwrap();
        let mag = r.map(|c| c.norm());
        let pk = peaks(&f, &mag);
        // Displacement peak at f_n sqrt(1 − 2ζ²), height 1 / (2ζ sqrt(1 − ζ²)).
        let (fp, hp) = pk[0].unwrap();
        assert!((fp - (1.0 - 2.0 * z * z).sqrt()).abs() < 3e-3);
        assert!((hp - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-3 * hp);
        // Refined between the grid points: the closed form to 1e-9.
        let mut refined = pk.clone();
        refine_peaks(&ss, &DVector::from_element(1, 1.0), &f, &mut refined);
        let (fr, hr) = refined[0].unwrap();
        assert!((fr - (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-6, "{fr}");
        assert!(
            (hr - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-9 * hr,
            "{hr}"
        );
        let g = static_gain(&ss).unwrap();
        assert!((g[(0, 0)] - 1.0).abs() < 1e-12);
        assert!(g[(1, 0)].abs() < 1e-12);
    }
}
