//! report.md's excitation section: the cases, the terrain's tracks and delays or the
//! force signals, and every input's role.

use std::fmt::Write as _;

use super::{Excited, figures, num};
use crate::analysis::compute::excitation::iso_band_power;
use crate::analysis::study::system::System;
use crate::analysis::study::{InputRole, Plan, Track};

fn role_row(model: &System, plan: &Plan, i: usize) -> String {
    let kind = model.input_kinds[i].name();
    match &plan.roles[i] {
        InputRole::Terrain { track, position } => format!(
            "| `{}` | {kind} | terrain, {} track | {} | {} |",
            model.ss.inputs[i],
            track.name(),
            num(*position),
            num(position / plan.speed)
        ),
        InputRole::Force { amplitude } => format!(
            "| `{}` | {kind} | force signal of the case's type, amplitude {} | – | 0 |",
            model.ss.inputs[i],
            num(*amplitude)
        ),
        InputRole::Off => format!(
            "| `{}` | {kind} | held at zero | – | – |",
            model.ss.inputs[i]
        ),
    }
}

/// The three excitation cases and the role of every input: the terrain's tracks, speed
/// and delays when an input follows the terrain, else the force signals in time.
pub(super) fn excitation_section(w: &mut String, n: usize, model: &System, plan: &Plan) {
    if Excited::of(plan) != Excited::Terrain {
        return force_excitation_section(w, n, model, plan);
    }
    let _ = writeln!(w, "## {n}. Terrain excitation\n");
    let _ = writeln!(
        w,
        "Forward speed v = {} m/s; each case lasts {} s, sampled at {} Hz. A terrain input at \
         position p behind the reference axle sees the track profile p/v seconds later; the \
         profile is zero before the start (level ground), and input rates u̇ = v·h'(v t − p) \
         are computed analytically from the same profile.\n",
        num(plan.speed),
        num(plan.duration),
        num(plan.sample_rate)
    );
    let _ = writeln!(w, "{}", profiles(plan));
    let _ = writeln!(
        w,
        "| input | kind | role | position [m] | delay [s] |\n|---|---|---|---|---|"
    );
    for i in 0..model.ss.inputs.len() {
        let _ = writeln!(w, "{}", role_row(model, plan, i));
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("inputs"));
}

/// The excitation of a model that no terrain drives: which force inputs each case
/// drives and the signal in time (the study's lengths over its speed v: f = v/λ, the
/// pulse's start and length in seconds), or that every input is held at zero.
fn force_excitation_section(w: &mut String, n: usize, model: &System, plan: &Plan) {
    let driven: Vec<String> = (0..model.ss.inputs.len())
        .filter(|&i| matches!(plan.roles[i], InputRole::Force { .. }))
        .map(|i| format!("`{}`", model.ss.inputs[i]))
        .collect();
    let timing = format!(
        "each case lasts {} s, sampled at {} Hz",
        num(plan.duration),
        num(plan.sample_rate)
    );
    if driven.is_empty() {
        let _ = writeln!(w, "## {n}. Excitation\n");
        let _ = writeln!(
            w,
            "No input is driven: every input is held at zero, so the harmonic, random and \
             pulse cases are responses to nothing; {timing}.\n"
        );
    } else {
        let _ = writeln!(w, "## {n}. Force excitation\n");
        let _ = writeln!(
            w,
            "No input follows a terrain: the cases drive the force input(s) {} with a signal \
             of the case's type, F(t) = a · s(t) with a each input's amplitude; {timing}.\n",
            driven.join(", ")
        );
        let _ = writeln!(w, "{}", force_signals(plan));
    }
    let _ = writeln!(w, "| input | kind | role | amplitude |\n|---|---|---|---|");
    for i in 0..model.ss.inputs.len() {
        let name = &model.ss.inputs[i];
        let kind = model.input_kinds[i].name();
        let _ = match &plan.roles[i] {
            InputRole::Force { amplitude } => writeln!(
                w,
                "| `{name}` | {kind} | force signal of the case's type | {} |",
                num(*amplitude)
            ),
            _ => writeln!(w, "| `{name}` | {kind} | held at zero | – |"),
        };
    }
    let _ = writeln!(w, "\n{}\n", figures::embed("inputs"));
}

/// The bullet list of the force signals s(t) of the three cases, in time
/// ([`crate::analysis::compute::excitation`]'s force signals, x = v·t).
fn force_signals(plan: &Plan) -> String {
    let v = plan.speed;
    let faded = |x: f64| {
        if x > 0.0 {
            format!(", faded in over {} s", num(x / v))
        } else {
            String::new()
        }
    };
    let peak = if plan.pulse.force_factor != 1.0 {
        format!("{} · ", num(plan.pulse.force_factor))
    } else {
        String::new()
    };
    let (start, length) = (plan.pulse.start / v, plan.pulse.length / v);
    format!(
        "- **Harmonic**: s(t) = sin(2π f t), f = {} Hz{}.\n\
         - **Random**: s(t) with the spectral shape of an ISO 8608 road profile \
         (waviness {}) between {} and {} Hz, {} random-phase cosines, an independent stream \
         per input (seed {}), scaled to RMS 1/√2, the sine's{}.\n\
         - **Pulse**: s(t) = {peak}sin(π (t − {}) / {}) for {} s ≤ t ≤ {} s (a half-sine of {} s), \
         zero otherwise.\n",
        num(v / plan.harmonic.wavelength),
        faded(plan.harmonic.fade_in),
        num(plan.random.waviness),
        num(plan.random.n_min * v),
        num(plan.random.n_max * v),
        plan.random.components,
        plan.random.seed,
        faded(plan.random.fade_in),
        num(start),
        num(length),
        num(start),
        num(start + length),
        num(length),
    )
}

/// The bullet list describing the harmonic, random and pulse profiles.
fn profiles(plan: &Plan) -> String {
    let f_h = plan.speed / plan.harmonic.wavelength;
    let sigma = iso_band_power(
        plan.gd0,
        plan.random.waviness,
        plan.random.n_min,
        plan.random.n_max,
    )
    .sqrt();
    let mut harmonic_extra = String::new();
    if plan.harmonic.right_phase_deg != 0.0 {
        harmonic_extra += &format!(
            ", right track shifted by {}°",
            num(plan.harmonic.right_phase_deg)
        );
    }
    if plan.harmonic.fade_in > 0.0 {
        harmonic_extra += &format!(", faded in over {} m", num(plan.harmonic.fade_in));
    }
    let (tracks_random, pulse_extra, force_pulse) = departures(plan);
    format!(
        "- **Harmonic**: h(x) = {} m · sin(2π x / {} m), i.e. f = v/λ = {} Hz{}.\n\
         - **Random**: ISO 8608 class {} (Gd(n0) = {} m³ at n0 = 0.1 cycles/m, waviness {}), \
         {} random-phase cosines between {} and {} cycles/m (temporal {}–{} Hz), seed {}; \
         {tracks_random}. Theoretical RMS {} m; fade-in over {} m.\n\
         - **Pulse**: half-sine bump of height {} m and length {} m ({} s), starting {} m ahead \
         of the reference axle, on the {} track(s){pulse_extra}.\n\
         - Force inputs receive a signal of the same type: a sine at f, an independent ISO \
         profile scaled to the sine's RMS (amplitude/√2), or a half-sine of the bump's \
         duration{force_pulse}.\n",
        num(plan.harmonic.amplitude),
        num(plan.harmonic.wavelength),
        num(f_h),
        harmonic_extra,
        plan.random.class,
        num(plan.gd0),
        num(plan.random.waviness),
        plan.random.components,
        num(plan.random.n_min),
        num(plan.random.n_max),
        num(plan.random.n_min * plan.speed),
        num(plan.random.n_max * plan.speed),
        plan.random.seed,
        num(sigma),
        num(plan.random.fade_in),
        num(plan.pulse.height),
        num(plan.pulse.length),
        num(plan.pulse.length / plan.speed),
        num(plan.pulse.start),
        plan.pulse
            .tracks
            .iter()
            .map(|t| t.name())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The profile sentences that change with the study's optional keys (right-track
/// coherence, right-track bump height, force pulse factor); the defaults' wording otherwise.
fn departures(plan: &Plan) -> (String, String, String) {
    let rho = plan.random.right_coherence;
    let tracks = if rho > 0.0 {
        format!(
            "the right track is {} · left + {} · its own stream (correlation {} with the left, \
             left − right RMS √(2(1 − ρ)) σ), the center track is independent",
            num(rho),
            num((1.0 - rho * rho).sqrt()),
            num(rho)
        )
    } else {
        "left, right and center tracks are independent".to_string()
    };
    let pulse = match plan.pulse.right_height {
        Some(h) if h != plan.pulse.height && plan.pulse.tracks.contains(&Track::Right) => {
            format!(", {} m high on the right track", num(h))
        }
        _ => String::new(),
    };
    let force = if plan.pulse.force_factor != 1.0 {
        format!(
            " peaking at {} × the amplitude",
            num(plan.pulse.force_factor)
        )
    } else {
        String::new()
    };
    (tracks, pulse, force)
}
