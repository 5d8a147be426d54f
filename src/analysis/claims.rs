//! The paper's claims (Section 3.2), each checked against our numbers.
//!
//! Definitions used:
//! - "largest peaks under the pulse": for every coordinate with a non-zero response, the
//!   pulse case's peak |q| exceeds the harmonic and the random case's peaks;
//! - "pitch exceeds roll": φ1's RMS and peak exceed θ1's in every case (both in rad);
//! - "zt, ψ3, φ2 stand out under the pulse": each is among the top half of the coordinates
//!   ranked by crest factor (peak / RMS) in the pulse case, i.e. its pulse response is
//!   dominated by the transient rather than by sustained vibration;
//! - "resonance within 0.5–2 Hz": the FRF peak frequency of z1 and of z2 lies in [0.5, 2] Hz;
//! - "planting head FRF below the main bodies'": |H_zt(f)| < |H_z1(f)| and < |H_z2(f)| at every
//!   frequency of the grid.
//!
//! A claim that names an output the model does not have is "not applicable" (`holds: None`).

use super::excitation::CaseKind;
use super::modal::Stability;
use super::study::Plan;
use super::{Results, System};

#[derive(Clone, Debug)]
pub struct Claim {
    pub id: &'static str,
    pub claim: String,
    pub holds: Option<bool>,
    pub evidence: String,
}

/// The paper's max Re(λ).
pub const PAPER_MAX_RE: f64 = -2.8782;

fn fmt(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-2 && x.abs() < 1e4 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

fn na(id: &'static str, claim: &str, missing: &[&str]) -> Claim {
    Claim {
        id,
        claim: claim.into(),
        holds: None,
        evidence: format!(
            "not applicable: the model has no output named {}",
            missing.join(", ")
        ),
    }
}

pub fn evaluate(model: &System, plan: &Plan, r: &Results) -> Vec<Claim> {
    let idx = |name: &str| model.output_index(name);
    let need = |names: &[&'static str]| -> Result<Vec<usize>, Vec<&'static str>> {
        let missing: Vec<&str> = names.iter().copied().filter(|n| idx(n).is_none()).collect();
        if missing.is_empty() {
            Ok(names.iter().map(|n| idx(n).unwrap_or(0)).collect())
        } else {
            Err(missing)
        }
    };
    let nq = model.coordinates.len();
    let mut out = Vec::new();

    // 1. Stability.
    out.push(Claim {
        id: "stable",
        claim: "The coupled system is asymptotically stable (all eigenvalues of A in the left \
                half-plane)."
            .into(),
        holds: Some(r.stability == Stability::AsymptoticallyStable),
        evidence: format!(
            "max Re(λ) = {} s⁻¹ over {} eigenvalues: {}",
            fmt(r.max_re),
            r.modes.len(),
            r.stability.describe()
        ),
    });

    // 2. The paper's number (about the planter's coordinates only).
    let rel = (r.max_re - PAPER_MAX_RE).abs() / PAPER_MAX_RE.abs();
    let claim = format!("max Re(λ) = {PAPER_MAX_RE} s⁻¹.");
    match need(&["z1", "phi1", "theta1", "z2", "phi2", "theta2", "zt", "psi3"]) {
        Err(m) => out.push(na("max_re_value", &claim, &m)),
        Ok(_) => out.push(Claim {
            id: "max_re_value",
            claim,
            holds: Some(rel <= 0.05),
            evidence: format!(
                "ours is {} s⁻¹ ({:.0} % from the paper's). The paper does not publish its \
                 stiffness, damping, track width or soil values; the model uses the nominal \
                 values of the spec, so this number is not expected to be reproduced.",
                fmt(r.max_re),
                rel * 100.0
            ),
        }),
    }

    // 3. Free response bounded and decaying.
    if !r.free.is_empty() {
        let p = model.ss.c.nrows();
        let mut worst_peak: f64 = 0.0;
        let mut worst_final: f64 = 0.0;
        let mut size = 0.0;
        let tail = (plan.sample_rate as usize).max(1);
        for run in &r.free {
            size = run.size;
            for k in 0..run.steps {
                for j in 0..nq {
                    let v = run.y[k * p + j].abs();
                    worst_peak = worst_peak.max(v);
                    if k + tail >= run.steps {
                        worst_final = worst_final.max(v);
                    }
                }
            }
        }
        let holds = worst_peak <= 10.0 * size && worst_final < 0.1 * size;
        out.push(Claim {
            id: "free_response",
            claim: format!(
                "The responses to the {} initial perturbations stay bounded, of the order of the \
                 perturbation, and decay.",
                r.free.len()
            ),
            holds: Some(holds),
            evidence: format!(
                "perturbation {}; largest |q| in any run {}; largest |q| in the last second \
                 ({} s) {}",
                fmt(size),
                fmt(worst_peak),
                fmt(plan.free_duration),
                fmt(worst_final)
            ),
        });
    }

    let stats = |k: CaseKind| r.case(k).map(|c| &c.stats);
    let (Some(h), Some(rn), Some(pu)) = (
        stats(CaseKind::Harmonic),
        stats(CaseKind::Random),
        stats(CaseKind::Pulse),
    ) else {
        return out;
    };

    // 4. Pulse gives the largest peaks.
    {
        let mut total = 0;
        let mut wins = Vec::new();
        let mut losses = Vec::new();
        for j in 0..nq {
            if pu[j].peak == 0.0 && h[j].peak == 0.0 && rn[j].peak == 0.0 {
                continue;
            }
            total += 1;
            let name = &model.coordinates[j];
            if pu[j].peak > h[j].peak && pu[j].peak > rn[j].peak {
                wins.push(name.clone());
            } else {
                losses.push(format!(
                    "{name} (pulse {}{}, harmonic {}, random {})",
                    fmt(pu[j].peak),
                    if pu[j].peak == 0.0 {
                        ": not excited by the pulse as placed in the study"
                    } else {
                        ""
                    },
                    fmt(h[j].peak),
                    fmt(rn[j].peak)
                ));
            }
        }
        out.push(Claim {
            id: "pulse_largest_peaks",
            claim: "Pulse excitation produces the largest peak responses.".into(),
            holds: (total > 0).then_some(losses.is_empty()),
            evidence: format!(
                "the pulse peak is the largest of the three cases for {} of {} coordinates{}",
                wins.len(),
                total,
                if losses.is_empty() {
                    String::new()
                } else {
                    format!("; not for {}", losses.join("; "))
                }
            ),
        });
    }

    // 5. Tractor pitch exceeds roll.
    let claim = "The tractor's pitch response (φ1) exceeds its roll response (θ1).";
    match need(&["phi1", "theta1"]) {
        Err(m) => out.push(na("pitch_exceeds_roll", claim, &m)),
        Ok(ix) => {
            let (a, b) = (ix[0], ix[1]);
            let mut ok = true;
            let mut parts = Vec::new();
            for (kind, s) in [
                (CaseKind::Harmonic, h),
                (CaseKind::Random, rn),
                (CaseKind::Pulse, pu),
            ] {
                ok &= s[a].rms > s[b].rms && s[a].peak > s[b].peak;
                parts.push(format!(
                    "{}: RMS φ1 {} vs θ1 {}, peak {} vs {}",
                    kind.name(),
                    fmt(s[a].rms),
                    fmt(s[b].rms),
                    fmt(s[a].peak),
                    fmt(s[b].peak)
                ));
            }
            out.push(Claim {
                id: "pitch_exceeds_roll",
                claim: claim.into(),
                holds: Some(ok),
                evidence: format!("{} (rad)", parts.join("; ")),
            });
        }
    }

    // 6. z2 peaks exceed z1 under the pulse.
    let claim =
        "Under the pulse, the working machine's vertical peak (z2) exceeds the tractor's (z1).";
    match need(&["z1", "z2"]) {
        Err(m) => out.push(na("z2_exceeds_z1_pulse", claim, &m)),
        Ok(ix) => out.push(Claim {
            id: "z2_exceeds_z1_pulse",
            claim: claim.into(),
            holds: Some(pu[ix[1]].peak > pu[ix[0]].peak),
            evidence: format!(
                "pulse peak z2 {} m vs z1 {} m",
                fmt(pu[ix[1]].peak),
                fmt(pu[ix[0]].peak)
            ),
        }),
    }

    // 7. zt, psi3, phi2 stand out under the pulse (crest factor rank).
    let claim = "zt, ψ3 and φ2 stand out under the pulse (each in the top half of the \
                 coordinates by pulse crest factor, peak/RMS).";
    match need(&["zt", "psi3", "phi2"]) {
        Err(m) => out.push(na("critical_states_pulse", claim, &m)),
        Ok(ix) => {
            let mut order: Vec<usize> = (0..nq).collect();
            order.sort_by(|&a, &b| pu[b].crest.total_cmp(&pu[a].crest));
            let top = nq.div_ceil(2);
            let rank = |j: usize| order.iter().position(|&o| o == j).unwrap_or(nq) + 1;
            let ok = ix.iter().all(|&j| rank(j) <= top);
            let ranking: Vec<String> = order
                .iter()
                .map(|&j| format!("{} {:.2}", model.coordinates[j], pu[j].crest))
                .collect();
            out.push(Claim {
                id: "critical_states_pulse",
                claim: claim.into(),
                holds: Some(ok),
                evidence: format!(
                    "ranks zt {}, psi3 {}, phi2 {} of {} (top half = 1..{}); crest factors: {}",
                    rank(ix[0]),
                    rank(ix[1]),
                    rank(ix[2]),
                    nq,
                    top,
                    ranking.join(", ")
                ),
            });
        }
    }

    // 8. z1, z2 resonate in 0.5-2 Hz.
    let claim = "The vertical motions z1 and z2 resonate within about 0.5–2 Hz.";
    match need(&["z1", "z2"]) {
        Err(m) => out.push(na("body_resonance_band", claim, &m)),
        Ok(ix) => {
            let f1 = r.frf.peaks[ix[0]].map(|p| p.0);
            let f2 = r.frf.peaks[ix[1]].map(|p| p.0);
            let inb = |f: Option<f64>| f.is_some_and(|f| (0.5..=2.0).contains(&f));
            out.push(Claim {
                id: "body_resonance_band",
                claim: claim.into(),
                holds: Some(inb(f1) && inb(f2)),
                evidence: format!(
                    "FRF peaks (heave input): z1 at {} Hz, z2 at {} Hz",
                    f1.map(fmt).unwrap_or("–".into()),
                    f2.map(fmt).unwrap_or("–".into())
                ),
            });
        }
    }

    // 9. Planting head FRF below the main bodies'.
    let claim = "The planting head's frequency response (zt) stays below the main bodies' vertical \
                 responses (z1, z2) across the band.";
    match need(&["zt", "z1", "z2"]) {
        Err(m) => out.push(na("head_frf_below_bodies", claim, &m)),
        Ok(ix) => {
            let mag = &r.frf.mag;
            let nf = mag.nrows();
            let below1 = (0..nf)
                .filter(|&i| mag[(i, ix[0])] < mag[(i, ix[1])])
                .count();
            let below2 = (0..nf)
                .filter(|&i| mag[(i, ix[0])] < mag[(i, ix[2])])
                .count();
            let max_ratio = (0..nf)
                .map(|i| mag[(i, ix[0])] / mag[(i, ix[1])].min(mag[(i, ix[2])]))
                .fold(0.0, f64::max);
            out.push(Claim {
                id: "head_frf_below_bodies",
                claim: claim.into(),
                holds: Some(below1 == nf && below2 == nf),
                evidence: format!(
                    "|H_zt| < |H_z1| at {below1} of {nf} frequencies and < |H_z2| at {below2} of \
                     {nf}; max |H_zt| / min(|H_z1|, |H_z2|) = {}",
                    fmt(max_ratio)
                ),
            });
        }
    }
    out
}
