//! Response metrics of sampled outputs: RMS, peak |y| and crest factor (peak / RMS).
//!
//! RMS is taken about zero (the operating point), not about the mean, over every sample of
//! the case: `sqrt(Σ y_k² / N)`. The accumulators take the samples a block at a time, so a
//! long run of a large model need not be held whole.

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
    let mut acc = StatsAccumulator::new(p);
    acc.add(&y[..(steps * p).min(y.len())]);
    acc.stats(steps)
}

/// The sums behind [`stats`], fed a block of samples at a time so that a long run's
/// outputs need not be held (`analyze` of a large model streams them). Fed the rows in
/// order, it gives exactly [`stats`]' numbers: the same sums in the same order.
#[derive(Clone, Debug)]
pub struct StatsAccumulator {
    sum2: Vec<f64>,
    peak: Vec<f64>,
}

impl StatsAccumulator {
    /// No samples yet, `p` outputs.
    pub fn new(p: usize) -> Self {
        StatsAccumulator {
            sum2: vec![0.0; p],
            peak: vec![0.0; p],
        }
    }

    /// Adds consecutive samples: `block` is `len × p`, row-major.
    pub fn add(&mut self, block: &[f64]) {
        let p = self.sum2.len();
        if p == 0 {
            return;
        }
        for row in block.chunks_exact(p) {
            for ((sum2, peak), &v) in self.sum2.iter_mut().zip(&mut self.peak).zip(row) {
                *sum2 += v * v;
                *peak = peak.max(v.abs());
            }
        }
    }

    /// The stats over `steps` samples (those added).
    pub fn stats(&self, steps: usize) -> Vec<OutputStats> {
        self.sum2
            .iter()
            .zip(&self.peak)
            .map(|(&sum2, &peak)| {
                let rms = (sum2 / steps.max(1) as f64).sqrt();
                OutputStats {
                    rms,
                    peak,
                    crest: if rms > 0.0 { peak / rms } else { 0.0 },
                }
            })
            .collect()
    }
}

/// The largest |y| of one output over a free run, and over its last samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Extremes {
    /// Largest |y| over the run.
    pub peak: f64,
    /// Largest |y| over the run's last `tail` samples ([`ExtremesAccumulator::new`]).
    pub last: f64,
}

/// [`Extremes`] of the first `outputs` outputs of a run of `steps` samples, fed a block
/// of consecutive samples at a time (as [`StatsAccumulator`]); also notes whether every
/// sample of every output was finite.
#[derive(Clone, Debug)]
pub struct ExtremesAccumulator {
    /// Outputs per sample.
    width: usize,
    /// The samples from this index on are the run's last ones.
    tail_from: usize,
    /// Samples added so far.
    seen: usize,
    extremes: Vec<Extremes>,
    finite: bool,
}

impl ExtremesAccumulator {
    /// The extremes of the first `outputs` of `width` outputs per sample, over `steps`
    /// samples and over the last `tail` of them.
    pub fn new(outputs: usize, width: usize, steps: usize, tail: usize) -> Self {
        ExtremesAccumulator {
            width,
            tail_from: steps.saturating_sub(tail),
            seen: 0,
            extremes: vec![Extremes::default(); outputs.min(width)],
            finite: true,
        }
    }

    /// Adds consecutive samples: `block` is `len × width`, row-major.
    pub fn add(&mut self, block: &[f64]) {
        if self.width == 0 {
            return;
        }
        self.finite &= block.iter().all(|v| v.is_finite());
        for row in block.chunks_exact(self.width) {
            let in_tail = self.seen >= self.tail_from;
            for (e, v) in self.extremes.iter_mut().zip(row) {
                e.peak = e.peak.max(v.abs());
                if in_tail {
                    e.last = e.last.max(v.abs());
                }
            }
            self.seen += 1;
        }
    }

    /// Whether every sample added was finite.
    pub fn finite(&self) -> bool {
        self.finite
    }

    /// The extremes of each output.
    pub fn extremes(self) -> Vec<Extremes> {
        self.extremes
    }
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
    fn blocks_give_the_whole_series_numbers() {
        let y: Vec<f64> = (0..60)
            .map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.1)
            .collect();
        let whole = stats(&y, 3, 20);
        let mut acc = StatsAccumulator::new(3);
        for block in [&y[..9], &y[9..30], &y[30..]] {
            acc.add(block);
        }
        assert_eq!(acc.stats(20), whole);
    }

    #[test]
    fn extremes_over_the_run_and_its_tail() {
        // 2 outputs of 3 per sample, 5 samples, tail of 2.
        let y = [
            1.0, -9.0, 7.0, //
            -4.0, 2.0, 0.0, //
            0.5, 0.0, 0.0, //
            -0.25, 3.0, 0.0, //
            0.0, -1.0, 8.0,
        ];
        let mut acc = ExtremesAccumulator::new(2, 3, 5, 2);
        acc.add(&y[..6]);
        acc.add(&y[6..]);
        assert!(acc.finite());
        let e = acc.extremes();
        assert_eq!(
            e[0],
            Extremes {
                peak: 4.0,
                last: 0.25
            }
        );
        assert_eq!(
            e[1],
            Extremes {
                peak: 9.0,
                last: 3.0
            }
        );
        let mut acc = ExtremesAccumulator::new(1, 1, 2, 1);
        acc.add(&[1.0, f64::NAN]);
        assert!(!acc.finite());
    }

    #[test]
    fn zero_output() {
        let s = stats(&[0.0; 6], 2, 3);
        assert_eq!(s[0].crest, 0.0);
        assert_eq!(s[1].rms, 0.0);
    }
}
