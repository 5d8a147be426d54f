//! The report section of `analyze --sensitivities` (numbers from [`crate::analysis::compute::sensitivity`]).

use std::fmt::Write;

use model_dsl::number_style::Style::{Display, Signed};

use crate::analysis::compute::sensitivity::{
    ModeSensitivity, PeakSensitivity, SensitivityReport, TOP,
};

fn mode_row(w: &mut String, m: &ModeSensitivity) {
    let params = if m.repeated {
        "repeated eigenvalue: not differentiable".to_string()
    } else if m.top.is_empty() {
        "no parameter moves it".to_string()
    } else {
        m.top
            .iter()
            .map(|e| {
                format!(
                    "`{}` {}{}j",
                    e.parameter,
                    Signed(3).of(e.normalized.re),
                    Signed(3).of(e.normalized.im)
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        w,
        "| {} | {} {}j | {params} |",
        m.title,
        Display.of(m.lambda.re),
        Signed(4).of(m.lambda.im)
    );
}

fn peak_row(w: &mut String, p: &PeakSensitivity) {
    let params = p
        .top
        .iter()
        .map(|e| {
            format!(
                "`{}` height {}, frequency {}",
                e.parameter,
                Signed(3).of(e.height),
                Signed(3).of(e.frequency)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(
        w,
        "| `{}` | {} | {} | {params} |",
        p.output,
        Display.of(p.freq_hz),
        Display.of(p.mag)
    );
}

/// Section `n`, "Sensitivities": the modes' and the FRF peaks' top parameters (`frf`: the
/// number of the frequency-response section).
pub(super) fn section(w: &mut String, n: usize, s: &SensitivityReport, frf: Option<usize>) {
    let _ = writeln!(w, "## {n}. Sensitivities\n");
    let _ = writeln!(
        w,
        "Which parameters move the modes and the frequency-response peaks, from the symbolic \
         derivatives of the matrix entries (not from finite differences). For a mode, the \
         normalized sensitivity (p/|λ|)·dλ/dp: the change of λ, in units of |λ|, per relative \
         change of p (the slowest mode is the one with the largest Re λ; a repeated eigenvalue \
         is not differentiable and is flagged). The {TOP} largest by magnitude are listed.\n"
    );
    let _ = writeln!(
        w,
        "| mode | λ [1/s] | parameters: (p/\\|λ\\|)·dλ/dp |\n|---|---|---|"
    );
    for m in &s.modes {
        mode_row(w, m);
    }
    let _ = writeln!(
        w,
        "\nFRF peaks (the input combination of section {}): the normalized change of the peak \
         height (p/|H|)·d|H|/dp, exact at the peak by the envelope theorem (∂|H|/∂ω = 0 there), \
         and of the peak frequency (p/ω)·dω/dp = −(p/ω)·(∂²|H|/∂ω∂p)/(∂²|H|/∂ω²), the two \
         ω-derivatives by central differences in ω (step 10⁻³ω) of the exact ∂|H|/∂p and of \
         |H|. Largest height effect first.\n",
        frf.unwrap_or_default()
    );
    let _ = writeln!(
        w,
        "| output | peak [Hz] | peak \\|H\\| | parameters |\n|---|---|---|---|"
    );
    for p in &s.peaks {
        peak_row(w, p);
    }
    let _ = writeln!(w);
}
