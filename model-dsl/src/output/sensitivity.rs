//! The printers' part of the eigenvalue sensitivities ([`crate::numeric::sensitivity`]): the JSON
//! key `sensitivities`, and per mode (one line per conjugate pair, Im λ ≥ 0) the
//! parameters with the largest normalized sensitivity (p/|λ|)·dλ/dp in text and Markdown.

use super::Report;
use super::json::EigenvalueJson;
use crate::number_style::Style::{Fixed, Signed};
use crate::number_style::zero_unsigned as num;
use crate::numeric::sensitivity::Sensitivities;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// How many parameters text and Markdown list per mode.
pub(crate) const TOP_PARAMETERS: usize = 3;

/// One entry of the JSON key `sensitivities`: dλ/dp for one eigenvalue and parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensitivityJson {
    /// The eigenvalue.
    pub eigenvalue: EigenvalueJson,
    /// The parameter's name.
    pub parameter: String,
    /// d Re λ / dp in (1/s) per unit of the parameter; `null` for a repeated eigenvalue
    /// (not differentiable).
    pub d_re: Option<f64>,
    /// d Im λ / dp, likewise.
    pub d_im: Option<f64>,
}

impl SensitivityJson {
    /// Every entry of `s`, eigenvalue-major, parameters sorted.
    pub(crate) fn list(s: &Sensitivities) -> Vec<SensitivityJson> {
        s.entries
            .iter()
            .map(|e| SensitivityJson {
                eigenvalue: EigenvalueJson {
                    im: num(e.eigenvalue.im),
                    re: num(e.eigenvalue.re),
                },
                parameter: e.parameter.clone(),
                d_re: e.derivative.map(|d| num(d.re)),
                d_im: e.derivative.map(|d| num(d.im)),
            })
            .collect()
    }
}

/// The eigenvalues listed once per mode: every real one, and of a pair the one with Im > 0.
fn mode_indices(s: &Sensitivities) -> impl Iterator<Item = usize> + '_ {
    (0..s.eigenvalues.len()).filter(|&i| s.eigenvalues[i].im >= 0.0)
}

/// `kwf −0.0123+0.0456j, …` for one mode, or why there is nothing.
fn top_list(s: &Sensitivities, i: usize, code: &str) -> String {
    if s.repeated[i] {
        return "repeated eigenvalue: not differentiable".into();
    }
    let top = s.top(i, TOP_PARAMETERS);
    if top.is_empty() {
        return "no parameter moves it".into();
    }
    top.iter()
        .filter_map(|e| {
            let x = e.normalized()?;
            Some(format!(
                "{code}{}{code} {}{}j",
                e.parameter,
                Signed(4).of(x.re),
                Signed(4).of(x.im)
            ))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The text section.
pub(super) fn text(o: &mut String, r: &Report) {
    let Some(s) = &r.sensitivities else { return };
    let _ = writeln!(
        o,
        "\nEigenvalue sensitivities: top {TOP_PARAMETERS} parameters per mode by normalized \
         (p/|lambda|) dlambda/dp (all values: --format json)"
    );
    for i in mode_indices(s) {
        let l = s.eigenvalues[i];
        let _ = writeln!(
            o,
            "  {:>12} {:>11}i   {}",
            Fixed(6).of(l.re),
            Signed(6).of(l.im),
            top_list(s, i, "")
        );
    }
}

/// The Markdown section.
pub(super) fn markdown(o: &mut String, r: &Report) {
    let Some(s) = &r.sensitivities else { return };
    let _ = writeln!(
        o,
        "\n## Eigenvalue sensitivities\n\nPer mode, the {TOP_PARAMETERS} parameters with the \
         largest normalized sensitivity (p/|λ|)·dλ/dp (real + imaginary part; all values in \
         the JSON output).\n\n| λ | parameters |\n|---|---|"
    );
    for i in mode_indices(s) {
        let l = s.eigenvalues[i];
        let _ = writeln!(
            o,
            "| {} {}j | {} |",
            Fixed(4).of(l.re),
            Signed(4).of(l.im),
            top_list(s, i, "`")
        );
    }
}
