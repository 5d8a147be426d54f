//! summary.json: the numbers of the report, for programs.

use serde_json::{Map, Value, json};

use crate::analysis::compute::Results;
use crate::analysis::compute::claim_verdicts::Claim;
use crate::analysis::study::Plan;
use crate::analysis::study::system::System;

/// summary.json.
pub fn summary(model: &System, plan: &Plan, r: &Results) -> Value {
    let ss = &model.ss;
    let per_case = |f: &dyn Fn(&crate::analysis::compute::metrics::OutputStats) -> f64| -> Value {
        let mut cases = Map::new();
        for c in &r.cases {
            let mut o = Map::new();
            for (j, s) in c.stats.iter().enumerate() {
                o.insert(ss.states[j].clone(), json!(f(s)));
            }
            cases.insert(c.kind.name().into(), Value::Object(o));
        }
        Value::Object(cases)
    };
    let mut peaks = Map::new();
    for (j, pk) in r.frf.peaks.iter().enumerate() {
        peaks.insert(
            ss.states[j].clone(),
            pk.map(|p| json!(p.0)).unwrap_or(Value::Null),
        );
    }
    json!({
        "model": model.name,
        "states": ss.states,
        "inputs": ss.inputs,
        "parameters": model.parameters.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<Map<_, _>>(),
        "max_re_eigenvalue": r.max_re,
        "stability": r.stability.describe(),
        "eigenvalues": r.modes.iter().map(|m| json!({
            "re": m.lambda.re,
            "im": m.lambda.im,
            "freq_hz": m.freq_hz,
            "damped_freq_hz": m.damped_freq_hz,
            "damping_ratio": m.damping_ratio,
            "dominant": m.dominant,
            "dominant_share": m.dominant_share,
        })).collect::<Vec<_>>(),
        "rms": per_case(&|s| s.rms),
        "peak": per_case(&|s| s.peak),
        "crest": per_case(&|s| s.crest),
        "frf_input": crate::analysis::compute::frf::input_description(model, plan),
        "frf_peak_hz": Value::Object(peaks),
        "claims": r.claims.iter().map(claim_json).collect::<Vec<_>>(),
        "study": {
            "source": plan.source.as_ref().map(|p| p.display().to_string()),
            "speed": plan.speed,
            "duration": plan.duration,
            "sample_rate": plan.sample_rate,
            "notes": plan.notes,
        },
        "timings_ms": r.timings.iter().map(|t| json!({"stage": t.stage, "ms": t.ms})).collect::<Vec<_>>(),
    })
}

/// One claim in summary.json (`where` only when the study gives it).
pub(super) fn claim_json(c: &Claim) -> Value {
    let mut o = json!({
        "id": c.id,
        "claim": c.claim,
        "holds": c.holds,
        "evidence": c.evidence,
    });
    if let Some(at) = &c.location {
        o["where"] = json!(at);
    }
    o
}
