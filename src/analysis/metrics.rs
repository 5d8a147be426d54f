//! Response metrics of sampled outputs: RMS, peak |y| and crest factor (peak / RMS).
//!
//! RMS is taken about zero (the operating point), not about the mean, over every sample of
//! the case: `sqrt(Σ y_k² / N)`.

#[derive(Clone, Copy, Debug, PartialEq)]
/// RMS, peak and crest factor of one output over one case.
pub struct OutputStats {
    /// Root mean square about zero (the operating point).
    pub rms: f64,
    /// Largest |y|.
    pub peak: f64,
    /// peak / RMS; 0 for an output that stays at zero.
    pub crest: f64,
}

/// Stats of every output column of `y` (`steps × p`, row-major).
pub fn stats(y: &[f64], p: usize, steps: usize) -> Vec<OutputStats> {
    let mut sum2 = vec![0.0; p];
    let mut peak = vec![0.0f64; p];
    for row in y.chunks_exact(p).take(steps) {
        for j in 0..p {
            let v = row[j];
            sum2[j] += v * v;
            peak[j] = peak[j].max(v.abs());
        }
    }
    (0..p)
        .map(|j| {
            let rms = (sum2[j] / steps.max(1) as f64).sqrt();
            OutputStats {
                rms,
                peak: peak[j],
                crest: if rms > 0.0 { peak[j] / rms } else { 0.0 },
            }
        })
        .collect()
}

/// Stats of one series.
pub fn series_stats(y: &[f64]) -> OutputStats {
    stats(y, 1, y.len())[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_of_a_sine_over_whole_periods() {
        // 10 whole periods sampled at 1 kHz (last sample excluded to keep whole periods).
        let a = 0.02;
        let n = 10_000;
        let y: Vec<f64> = (0..n)
            .map(|k| a * (2.0 * std::f64::consts::PI * k as f64 / 1000.0).sin())
            .collect();
        let s = series_stats(&y);
        assert!((s.rms - a / 2f64.sqrt()).abs() < 1e-12 * a);
        assert!((s.peak - a).abs() < 1e-12);
        assert!((s.crest - 2f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn zero_output() {
        let s = stats(&[0.0; 6], 2, 3);
        assert_eq!(s[0].crest, 0.0);
        assert_eq!(s[1].rms, 0.0);
    }
}
