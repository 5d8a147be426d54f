//! The margin of a claim: one number, positive when the claim holds with room to spare,
//! negative when it fails, zero on the edge (the verdict's own comparison). `symdyn
//! calibrate` drives margins to a wanted value (`kind = "claim_margin"` targets).
//!
//! Each margin uses the same numbers as the verdict in [`super::claim_verdicts`]; ratios are taken
//! in logarithms so that a margin of 0.1 means "about 10 % to spare" whatever the unit:
//!
//! ```text
//! max_re_below           bound − max Re λ                             [1/s]
//! max_re_equals          rel_tol − |max Re λ − value|/|value|
//! free_decay             min(ln(peak_factor·size/max|q|), ln(final_factor·size/max|q| last 1 s))
//! largest_peaks          min over responding coordinates of ln(peak in case / largest other peak)
//! exceeds                min over cases and measures of ln(measure(output) / measure(other))
//! crest_rank             min over named j of ln(crest_j / c_top), c_top the top-th largest
//!                        crest factor among the other coordinates (rank ≤ top ⇔ crest_j ≥ c_top)
//! peak_in_band           min over outputs of min(ln(f/lo), ln(hi/f))
//! frf_below              min over grid and others of ln(|H_other| / |H_output|)
//! frozen_underestimates  min over compared values of ln((1 − 10⁻⁹)·full / reduced)
//! ```
//!
//! A claim that is not applicable (its verdict `None`) has no margin; a margin can be
//! −∞ (a required response is zero) or +∞ (nothing to compare against).

use super::Results;
use super::metrics::OutputStats;
use crate::analysis::study::Plan;
use crate::analysis::study::claim_specs::{ClaimKind, ClaimSpec, Measure, Top};
use crate::analysis::study::system::System;

/// The margin of `spec` on `model` analysed into `r` under `plan` (module docs); `None`
/// when the claim does not apply (a name the model or the analysis lacks).
pub fn margin(model: &System, plan: &Plan, r: &Results, spec: &ClaimSpec) -> Option<f64> {
    let stats = |k: crate::analysis::study::CaseKind| r.case(k).map(|c| c.stats.as_slice());
    let coord = |n: &String| model.coordinates.iter().position(|c| c == n);
    if spec
        .requires
        .iter()
        .any(|o| model.output_index(o).is_none())
    {
        return None;
    }
    match &spec.kind {
        ClaimKind::MaxReBelow { bound } => Some(bound - r.max_re),
        ClaimKind::MaxReEquals { value, rel_tol } => {
            Some(rel_tol - (r.max_re - value).abs() / value.abs())
        }
        ClaimKind::FreeDecay {
            peak_factor,
            final_factor,
        } => free_decay(r, *peak_factor, *final_factor),
        ClaimKind::LargestPeaks { case, coordinates } => {
            let ours = stats(case.kind())?;
            let others: Vec<&[OutputStats]> = crate::analysis::study::CaseKind::ALL
                .iter()
                .filter(|&&k| k != case.kind())
                .map(|&k| stats(k))
                .collect::<Option<_>>()?;
            let js: Vec<usize> = match coordinates {
                Some(names) => names.0.iter().map(coord).collect::<Option<_>>()?,
                None => (0..model.coordinates.len()).collect(),
            };
            js.into_iter()
                .filter(|&j| ours[j].peak != 0.0 || others.iter().any(|s| s[j].peak != 0.0))
                .map(|j| {
                    let other = others.iter().map(|s| s[j].peak).fold(0.0, f64::max);
                    (ours[j].peak / other).ln()
                })
                .reduce(f64::min)
        }
        ClaimKind::Exceeds {
            output,
            other,
            measures,
            case,
        } => {
            let (a, b) = (model.output_index(output)?, model.output_index(other)?);
            let mut worst = f64::INFINITY;
            for kind in case.kinds() {
                let s = stats(kind)?;
                for &m in measures {
                    worst = worst.min((measure(&s[a], m) / measure(&s[b], m)).ln());
                }
            }
            Some(worst)
        }
        ClaimKind::CrestRank {
            coordinates,
            case,
            top,
        } => crest_rank(model, stats(case.kind())?, &coordinates.0, *top),
        ClaimKind::PeakInBand { outputs, band } => outputs
            .0
            .iter()
            .map(|o| {
                let j = model.output_index(o)?;
                Some(r.frf.peaks[j].map_or(f64::NEG_INFINITY, |(f, _)| {
                    (f / band[0]).ln().min((band[1] / f).ln())
                }))
            })
            .collect::<Option<Vec<f64>>>()?
            .into_iter()
            .reduce(f64::min),
        ClaimKind::FrfBelow { output, others } => {
            let a = model.output_index(output)?;
            let bs: Vec<usize> = others
                .0
                .iter()
                .map(|o| model.output_index(o))
                .collect::<Option<_>>()?;
            let mag = &r.frf.mag;
            (0..mag.nrows())
                .flat_map(|i| bs.iter().map(move |&b| (mag[(i, b)] / mag[(i, a)]).ln()))
                .reduce(f64::min)
        }
        ClaimKind::FrozenUnderestimates {
            freeze,
            outputs,
            measure: m,
            case,
        } => {
            let red = super::reduced::compare(model, plan, r, &freeze.0).ok()?;
            let kinds = case.kinds();
            let wanted = |o: &String| match outputs {
                Some(list) => list.0.contains(o),
                None => model.coordinates.contains(o) && !freeze.0.contains(o),
            };
            red.cases
                .iter()
                .filter(|c| kinds.contains(&c.kind))
                .flat_map(|c| c.outputs.iter().filter(|o| wanted(&o.output)))
                .filter(|o| measure(&o.full, *m) != 0.0)
                .map(|o| ((1.0 - 1e-9) * measure(&o.full, *m) / measure(&o.reduced, *m)).ln())
                .reduce(f64::min)
        }
    }
}

fn measure(s: &OutputStats, m: Measure) -> f64 {
    match m {
        Measure::Rms => s.rms,
        Measure::Peak => s.peak,
    }
}

fn free_decay(r: &Results, peak_factor: f64, final_factor: f64) -> Option<f64> {
    let (size, peak, last) = super::claim_verdicts::free_extremes(r)?;
    Some(
        (peak_factor * size / peak)
            .ln()
            .min((final_factor * size / last).ln()),
    )
}

fn crest_rank(model: &System, s: &[OutputStats], names: &[String], top: Top) -> Option<f64> {
    let nq = model.coordinates.len();
    let top_n = top.of(nq);
    names
        .iter()
        .map(|n| {
            let j = model.coordinates.iter().position(|c| c == n)?;
            let mut others: Vec<f64> = (0..nq).filter(|&o| o != j).map(|o| s[o].crest).collect();
            others.sort_by(|a, b| b.total_cmp(a));
            Some(match others.get(top_n.checked_sub(1)?) {
                Some(&c_top) => (s[j].crest / c_top).ln(),
                None => f64::INFINITY,
            })
        })
        .collect::<Option<Vec<f64>>>()?
        .into_iter()
        .reduce(f64::min)
}
