//! The claims of a source (a paper, a spec), each checked against our numbers.
//!
//! The claims are data: the `[[claim]]` entries of the study file, in the vocabulary of
//! [`ClaimKind`] (documented with examples in `models/README.md`). Definitions:
//! - `max_re_below`: max Re λ < bound; bound 0 is the modal analysis's stability verdict;
//! - `max_re_equals`: |max Re λ − value| ≤ rel_tol·|value|;
//! - `free_decay`: over every free-response run, max |q_j(t)| ≤ peak_factor·size, and over
//!   the last second of each run max |q_j(t)| < final_factor·size (q: the coordinates);
//! - `largest_peaks`: for every coordinate with a non-zero response in some case, the named
//!   case's peak |q| exceeds the peaks of every other case;
//! - `exceeds`: each measure (RMS, peak |y|) of `output` exceeds `other`'s, in each case;
//! - `crest_rank`: ranking the coordinates by crest factor (peak / RMS) in the case, each
//!   named coordinate is within the first `top`, i.e. its response is dominated by the
//!   transient rather than by sustained vibration;
//! - `peak_in_band`: the FRF peak frequency of each output lies in [lo, hi] Hz;
//! - `frf_below`: |H_output(f)| < |H_o(f)| for each other o at every frequency of the grid;
//! - `frozen_underestimates`: with `freeze` held at the operating point
//!   ([`super::reduced`], driven by the same inputs), the measure of every compared output is
//!   lower than the full model's (by more than a relative 1e-9, rounding) in every named
//!   case (outputs at zero in the full model are not compared).
//!
//! A claim that names an output, a coordinate or a case the analysis does not have is "not
//! applicable" (`holds: None`), with the reason as its evidence.

use super::Results;
use super::metrics::OutputStats;
use crate::analysis::study::CaseKind;
use crate::analysis::study::Plan;
use crate::analysis::study::claim_specs::{Case, CaseChoice, ClaimKind, ClaimSpec, Measure, Top};
use crate::analysis::study::system::System;
use model_dsl::number_style::Style;
use model_dsl::numeric::Stability;

/// One claim with its verdict.
#[derive(Clone, Debug)]
pub struct Claim {
    /// The claim's id in the study file.
    pub id: String,
    /// What the source says.
    pub claim: String,
    /// Where the source says it, when the study gives it per claim.
    pub location: Option<String>,
    /// `None`: not applicable to this model or study.
    pub holds: Option<bool>,
    /// The numbers behind the verdict (or why it does not apply).
    pub evidence: String,
}

/// A number in the evidence, as the report writes numbers.
fn fmt(x: f64) -> String {
    Style::Display.format(x)
}

/// Why a claim cannot be checked on this model and study.
#[derive(Clone, Debug, PartialEq)]
enum NotApplicable {
    Outputs(Vec<String>),
    Coordinates(Vec<String>),
    Case(CaseKind),
    NoFreeRuns,
    Frozen(String),
    Reduction(String),
}

impl NotApplicable {
    fn reason(&self) -> String {
        match self {
            NotApplicable::Outputs(m) => {
                format!("the model has no output named {}", m.join(", "))
            }
            NotApplicable::Coordinates(m) => {
                format!("the model has no coordinate named {}", m.join(", "))
            }
            NotApplicable::Case(k) => format!("the analysis has no {} case", k.name()),
            NotApplicable::NoFreeRuns => "the study has no free-response runs".into(),
            NotApplicable::Frozen(o) => format!("output {o} is frozen"),
            NotApplicable::Reduction(why) => format!("no reduced model: {why}"),
        }
    }
}

/// A verdict (`None` when nothing responds) and its evidence.
type Verdict = Result<(Option<bool>, String), NotApplicable>;

/// What the claims are checked against.
struct Ctx<'a> {
    model: &'a System,
    plan: &'a Plan,
    r: &'a Results,
}

impl Ctx<'_> {
    fn outputs(&self, names: &[String]) -> Result<Vec<usize>, NotApplicable> {
        let found: Vec<Option<usize>> = names.iter().map(|n| self.model.output_index(n)).collect();
        let missing: Vec<String> = names
            .iter()
            .zip(&found)
            .filter(|(_, i)| i.is_none())
            .map(|(n, _)| n.clone())
            .collect();
        if missing.is_empty() {
            Ok(found.into_iter().flatten().collect())
        } else {
            Err(NotApplicable::Outputs(missing))
        }
    }

    fn coordinates(&self, names: &[String]) -> Result<Vec<usize>, NotApplicable> {
        let coords = &self.model.coordinates;
        let missing: Vec<String> = names
            .iter()
            .filter(|n| !coords.contains(n))
            .cloned()
            .collect();
        if !missing.is_empty() {
            return Err(NotApplicable::Coordinates(missing));
        }
        Ok(names
            .iter()
            .filter_map(|n| coords.iter().position(|c| c == n))
            .collect())
    }

    fn stats(&self, kind: CaseKind) -> Result<&[OutputStats], NotApplicable> {
        self.r
            .case(kind)
            .map(|c| c.stats.as_slice())
            .ok_or(NotApplicable::Case(kind))
    }

    /// Unit of output `j`: the coordinate's, per second for a rate.
    fn unit(&self, j: usize) -> String {
        let nq = self.model.coordinates.len();
        if j < nq {
            self.model.unit(j)
        } else {
            format!("{}/s", self.model.unit(j - nq))
        }
    }

    fn name(&self, j: usize) -> &str {
        &self.model.ss.states[j]
    }
}

/// Checks every claim of the study, in file order.
pub fn evaluate(model: &System, plan: &Plan, r: &Results) -> Vec<Claim> {
    let ctx = Ctx { model, plan, r };
    plan.claims
        .list
        .iter()
        .map(|spec| evaluate_one(&ctx, spec))
        .collect()
}

fn evaluate_one(ctx: &Ctx, spec: &ClaimSpec) -> Claim {
    let verdict = ctx
        .outputs(&spec.requires)
        .and_then(|_| check(ctx, &spec.kind));
    let (holds, evidence) = match verdict {
        Ok((holds, evidence)) => match &spec.remark {
            // The evidence is a phrase, or ends with a sentence: the remark starts a new one.
            Some(remark) if evidence.ends_with('.') => (holds, format!("{evidence} {remark}")),
            Some(remark) => (holds, format!("{evidence}. {remark}")),
            None => (holds, evidence),
        },
        Err(na) => (None, format!("not applicable: {}", na.reason())),
    };
    Claim {
        id: spec.id.clone(),
        claim: spec.says.clone(),
        location: spec.location.clone(),
        holds,
        evidence,
    }
}

fn check(ctx: &Ctx, kind: &ClaimKind) -> Verdict {
    match kind {
        ClaimKind::MaxReBelow { bound } => Ok(max_re_below(ctx, *bound)),
        ClaimKind::MaxReEquals { value, rel_tol } => Ok(max_re_equals(ctx, *value, *rel_tol)),
        ClaimKind::FreeDecay {
            peak_factor,
            final_factor,
        } => free_decay(ctx, *peak_factor, *final_factor),
        ClaimKind::LargestPeaks { case, coordinates } => {
            largest_peaks(ctx, *case, coordinates.as_ref().map(|c| c.0.as_slice()))
        }
        ClaimKind::Exceeds {
            output,
            other,
            measures,
            case,
        } => exceeds(ctx, output, other, measures, *case),
        ClaimKind::CrestRank {
            coordinates,
            case,
            top,
        } => crest_rank(ctx, &coordinates.0, *case, *top),
        ClaimKind::PeakInBand { outputs, band } => peak_in_band(ctx, &outputs.0, *band),
        ClaimKind::FrfBelow { output, others } => frf_below(ctx, output, &others.0),
        ClaimKind::FrozenUnderestimates {
            freeze,
            outputs,
            measure,
            case,
        } => frozen_underestimates(
            ctx,
            &freeze.0,
            outputs.as_ref().map(|o| o.0.as_slice()),
            *measure,
            *case,
        ),
    }
}

/// The relative difference below which a reduced and a full value count as equal.
const FROZEN_TOLERANCE: f64 = 1e-9;

/// The reduced model's `measure` against the full model's for `outputs` (default: every
/// remaining coordinate) in each case of `case`; outputs that stay at zero in the full
/// model are not compared.
fn frozen_underestimates(
    ctx: &Ctx,
    freeze: &[String],
    outputs: Option<&[String]>,
    m: Measure,
    case: CaseChoice,
) -> Verdict {
    ctx.coordinates(freeze)?;
    let names: Vec<String> = match outputs {
        Some(o) => {
            ctx.outputs(o)?;
            if let Some(f) = o
                .iter()
                .find(|n| freeze.iter().any(|c| *n == c || **n == format!("dot({c})")))
            {
                return Err(NotApplicable::Frozen(f.clone()));
            }
            o.to_vec()
        }
        None => ctx
            .model
            .coordinates
            .iter()
            .filter(|c| !freeze.contains(c))
            .cloned()
            .collect(),
    };
    let kinds = case.kinds();
    for &k in &kinds {
        ctx.stats(k)?;
    }
    let red = match super::reduced::compare(ctx.model, ctx.plan, ctx.r, freeze) {
        Ok(red) => red,
        Err(e) => return Err(NotApplicable::Reduction(crate::error_chain(&e))),
    };
    let (mut below, mut compared) = (0, 0);
    let mut worst: Option<(f64, String)> = None;
    for c in red.cases.iter().filter(|c| kinds.contains(&c.kind)) {
        for o in c.outputs.iter().filter(|o| names.contains(&o.output)) {
            let (full, reduced) = (measure(&o.full, m), measure(&o.reduced, m));
            if full == 0.0 {
                continue;
            }
            compared += 1;
            // Lower beyond rounding: the reduced simulation rounds differently.
            if reduced < full * (1.0 - FROZEN_TOLERANCE) {
                below += 1;
            }
            let ratio = reduced / full;
            if worst.as_ref().is_none_or(|(r, _)| ratio > *r) {
                worst = Some((ratio, format!("{} {}", o.output, c.kind.name())));
            }
        }
    }
    let Some((ratio, at)) = worst else {
        return Ok((None, "no compared output responds in the full model".into()));
    };
    let evidence = format!(
        "with {} frozen, {below} of {compared} {} values (output × case) are lower; the largest ratio reduced/full is {} ({at})",
        freeze.join(", "),
        m.name(),
        fmt(ratio)
    );
    Ok((Some(below == compared), evidence))
}

fn max_re_below(ctx: &Ctx, bound: f64) -> (Option<bool>, String) {
    let r = ctx.r;
    // Bound 0 is stability: use the modal verdict (and its tolerance), so that the claim and
    // section 1 of the report cannot disagree.
    let holds = if bound == 0.0 {
        r.stability == Stability::AsymptoticallyStable
    } else {
        r.max_re < bound
    };
    let evidence = format!(
        "max Re(λ) = {} s⁻¹ over {} eigenvalues: {}",
        fmt(r.max_re),
        r.modes.len(),
        r.stability.describe()
    );
    (Some(holds), evidence)
}

fn max_re_equals(ctx: &Ctx, value: f64, rel_tol: f64) -> (Option<bool>, String) {
    let max_re = ctx.r.max_re;
    let rel = (max_re - value).abs() / value.abs();
    let evidence = format!(
        "ours is {} s⁻¹ ({} % from {}'s).",
        fmt(max_re),
        Style::Fixed(0).of(rel * 100.0),
        ctx.plan.claims.short()
    );
    (Some(rel <= rel_tol), evidence)
}

/// The free runs' extremes over the coordinates: (perturbation size, largest |q| in any
/// run, largest |q| in the last second); `None` without free runs. The `free_decay`
/// claim's verdict and its calibration margin ([`super::margins`]) both read these.
pub(crate) fn free_extremes(r: &Results) -> Option<(f64, f64, f64)> {
    let size = r.free.last()?.size;
    let (peak, last) = r
        .free
        .iter()
        .flat_map(|run| &run.extremes)
        .fold((0.0_f64, 0.0_f64), |(p, l), e| {
            (p.max(e.peak), l.max(e.last))
        });
    Some((size, peak, last))
}

fn free_decay(ctx: &Ctx, peak_factor: f64, final_factor: f64) -> Verdict {
    let plan = ctx.plan;
    let (size, worst_peak, worst_final) = free_extremes(ctx.r).ok_or(NotApplicable::NoFreeRuns)?;
    let holds = worst_peak <= peak_factor * size && worst_final < final_factor * size;
    let evidence = format!(
        "perturbation {}; largest |q| in any run {}; largest |q| in the last second ({} s) {}",
        fmt(size),
        fmt(worst_peak),
        fmt(plan.free_duration),
        fmt(worst_final)
    );
    Ok((Some(holds), evidence))
}

/// How the evidence names a case's excitation ("not excited by the pulse").
fn excitation_noun(kind: CaseKind) -> &'static str {
    match kind {
        CaseKind::Harmonic => "harmonic profile",
        CaseKind::Random => "random profile",
        CaseKind::Pulse => "pulse",
    }
}

fn count_word(n: usize) -> String {
    match n {
        2 => "two".into(),
        3 => "three".into(),
        n => n.to_string(),
    }
}

fn largest_peaks(ctx: &Ctx, case: Case, coordinates: Option<&[String]>) -> Verdict {
    let kind = case.kind();
    let ours = ctx.stats(kind)?;
    let others: Vec<(CaseKind, &[OutputStats])> = CaseKind::ALL
        .iter()
        .filter(|&&k| k != kind)
        .map(|&k| ctx.stats(k).map(|s| (k, s)))
        .collect::<Result<_, _>>()?;
    let js = match coordinates {
        Some(names) => ctx.coordinates(names)?,
        None => (0..ctx.model.coordinates.len()).collect(),
    };
    let mut total = 0;
    let mut wins = 0;
    let mut losses = Vec::new();
    for j in js {
        let peak = ours[j].peak;
        if peak == 0.0 && others.iter().all(|(_, s)| s[j].peak == 0.0) {
            continue;
        }
        total += 1;
        if others.iter().all(|(_, s)| peak > s[j].peak) {
            wins += 1;
            continue;
        }
        let rest: Vec<String> = others
            .iter()
            .map(|(k, s)| format!(", {} {}", k.name(), fmt(s[j].peak)))
            .collect();
        let silent = if peak == 0.0 {
            format!(
                ": not excited by the {} as placed in the study",
                excitation_noun(kind)
            )
        } else {
            String::new()
        };
        losses.push(format!(
            "{} ({} {}{silent}{})",
            ctx.model.coordinates[j],
            kind.name(),
            fmt(peak),
            rest.concat()
        ));
    }
    let evidence = format!(
        "the {} peak is the largest of the {} cases for {wins} of {total} coordinates{}",
        kind.name(),
        count_word(others.len() + 1),
        if losses.is_empty() {
            String::new()
        } else {
            format!("; not for {}", losses.join("; "))
        }
    );
    Ok(((total > 0).then_some(losses.is_empty()), evidence))
}

fn measure(s: &OutputStats, m: Measure) -> f64 {
    match m {
        Measure::Rms => s.rms,
        Measure::Peak => s.peak,
    }
}

fn exceeds(
    ctx: &Ctx,
    output: &str,
    other: &str,
    measures: &[Measure],
    case: CaseChoice,
) -> Verdict {
    let ab = ctx.outputs(&[output.to_string(), other.to_string()])?;
    let (a, b) = (ab[0], ab[1]);
    let mut holds = true;
    let mut parts = Vec::new();
    for kind in case.kinds() {
        let s = ctx.stats(kind)?;
        let mut cmp = Vec::new();
        for (i, &m) in measures.iter().enumerate() {
            let (x, y) = (measure(&s[a], m), measure(&s[b], m));
            holds &= x > y;
            cmp.push(if i == 0 {
                format!("{} {output} {} vs {other} {}", m.name(), fmt(x), fmt(y))
            } else {
                format!("{} {} vs {}", m.name(), fmt(x), fmt(y))
            });
        }
        parts.push(format!("{}: {}", kind.name(), cmp.join(", ")));
    }
    let (ua, ub) = (ctx.unit(a), ctx.unit(b));
    let units = if ua == ub {
        ua
    } else {
        format!("{output} in {ua}, {other} in {ub}")
    };
    Ok((Some(holds), format!("{} ({units})", parts.join("; "))))
}

fn crest_rank(ctx: &Ctx, names: &[String], case: Case, top: Top) -> Verdict {
    let js = ctx.coordinates(names)?;
    let s = ctx.stats(case.kind())?;
    let nq = ctx.model.coordinates.len();
    let mut order: Vec<usize> = (0..nq).collect();
    order.sort_by(|&a, &b| s[b].crest.total_cmp(&s[a].crest));
    let top_n = top.of(nq);
    let rank = |j: usize| order.iter().position(|&o| o == j).unwrap_or(nq) + 1;
    let holds = js.iter().all(|&j| rank(j) <= top_n);
    let ranks: Vec<String> = js
        .iter()
        .map(|&j| format!("{} {}", ctx.model.coordinates[j], rank(j)))
        .collect();
    let ranking: Vec<String> = order
        .iter()
        .map(|&j| {
            format!(
                "{} {}",
                ctx.model.coordinates[j],
                Style::Fixed(2).of(s[j].crest)
            )
        })
        .collect();
    let top_name = match top {
        Top::Half => "top half".to_string(),
        Top::Count(k) => format!("top {k}"),
    };
    let evidence = format!(
        "ranks {} of {nq} ({top_name} = 1..{top_n}); crest factors: {}",
        ranks.join(", "),
        ranking.join(", ")
    );
    Ok((Some(holds), evidence))
}

fn peak_in_band(ctx: &Ctx, names: &[String], [lo, hi]: [f64; 2]) -> Verdict {
    let js = ctx.outputs(names)?;
    let peaks: Vec<Option<f64>> = js
        .iter()
        .map(|&j| ctx.r.frf.peaks[j].map(|p| p.0))
        .collect();
    let holds = peaks
        .iter()
        .all(|f| f.is_some_and(|f| (lo..=hi).contains(&f)));
    let found: Vec<String> = js
        .iter()
        .zip(&peaks)
        .map(|(&j, f)| {
            format!(
                "{} at {} Hz",
                ctx.name(j),
                f.map(fmt).unwrap_or_else(|| "–".into())
            )
        })
        .collect();
    let evidence = format!(
        "FRF peaks (input {}): {}",
        super::frf::input_description(ctx.model, ctx.plan),
        found.join(", ")
    );
    Ok((Some(holds), evidence))
}

fn frf_below(ctx: &Ctx, output: &str, others: &[String]) -> Verdict {
    let named: Vec<String> = std::iter::once(output.to_string())
        .chain(others.iter().cloned())
        .collect();
    let js = ctx.outputs(&named)?;
    let (a, bs) = (js[0], &js[1..]);
    let mag = &ctx.r.frf.mag;
    let nf = mag.nrows();
    let counts: Vec<usize> = bs
        .iter()
        .map(|&b| (0..nf).filter(|&i| mag[(i, a)] < mag[(i, b)]).count())
        .collect();
    let max_ratio = (0..nf)
        .map(|i| {
            mag[(i, a)]
                / bs.iter()
                    .map(|&b| mag[(i, b)])
                    .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    let h = |j: usize| format!("|H_{}|", ctx.name(j));
    let mut text = String::new();
    for (k, (&b, &n)) in bs.iter().zip(&counts).enumerate() {
        text += &if k == 0 {
            format!("{} < {} at {n} of {nf} frequencies", h(a), h(b))
        } else {
            format!(" and < {} at {n} of {nf}", h(b))
        };
    }
    let denominator = if bs.len() == 1 {
        h(bs[0])
    } else {
        format!(
            "min({})",
            bs.iter().map(|&b| h(b)).collect::<Vec<_>>().join(", ")
        )
    };
    let evidence = format!("{text}; max {} / {denominator} = {}", h(a), fmt(max_ratio));
    Ok((Some(counts.iter().all(|&n| n == nf)), evidence))
}
