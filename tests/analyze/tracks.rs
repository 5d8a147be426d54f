//! The study keys that shape the tracks across the machine (issue 9.5's paper study):
//! `random.right_coherence`, `pulse.right_height` and `pulse.force_factor`, checked on the
//! sampled inputs against what the keys promise.

use std::path::Path;

use symdyn::analysis::cli::load_model;
use symdyn::analysis::compute::excitation::{Excitation, generate};
use symdyn::analysis::study::CaseKind;
use symdyn::analysis::study::{parse_study, resolve};

const TRACKS: &str = r#"
speed = 1.0
duration = 200.0
sample_rate = 50.0
[[terrain]]
input = "q1"
track = "left"
[[terrain]]
input = "q2"
track = "right"
[[force]]
input = "q10"
amplitude = 50.0
[random]
seed = 7
"#;

fn inputs(extra: &str) -> (Excitation, Excitation) {
    let (model, _) = load_model(Path::new("models/shallot_planter.sdm"), None).unwrap();
    let study = parse_study(&format!("{TRACKS}{extra}")).unwrap();
    let plan = resolve(&study, None, &model).unwrap();
    (
        generate(&plan, CaseKind::Random),
        generate(&plan, CaseKind::Pulse),
    )
}

fn column(e: &Excitation, i: usize) -> Vec<f64> {
    (0..e.steps).map(|k| e.input(k, i)).collect()
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Sample correlation and the variance of the difference.
fn correlation(a: &[f64], b: &[f64]) -> (f64, f64, f64) {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut saa, mut sbb, mut sab, mut sdd) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        saa += dx * dx;
        sbb += dy * dy;
        sab += dx * dy;
        sdd += (dx - dy) * (dx - dy);
    }
    (sab / (saa * sbb).sqrt(), sdd / n, saa / n)
}

#[test]
fn right_coherence_correlates_the_tracks_and_shrinks_their_difference() {
    let (independent, _) = inputs("");
    let (r0, _, _) = correlation(&column(&independent, 0), &column(&independent, 1));
    assert!(r0.abs() < 0.3, "independent tracks: {r0}");
    let (coherent, _) = inputs("right_coherence = 0.9\n");
    let (left, right) = (column(&coherent, 0), column(&coherent, 1));
    // The left track does not change; the right one is 0.9·left + √0.19·own.
    assert_eq!(left, column(&independent, 0));
    let (r, diff, var) = correlation(&left, &right);
    assert!((r - 0.9).abs() < 0.05, "correlation {r}");
    // Var(left − right) = 2(1 − ρ)σ² = 0.2 σ², up to the sample's own cross terms.
    assert!((diff / var - 0.2).abs() < 0.08, "{}", diff / var);
}

#[test]
fn the_pulse_has_its_right_height_and_the_force_its_factor() {
    // The grid (0.02 m) misses the crest by 0.01 m: peaks are within 0.2 % of the height,
    // and exactly in the heights' ratios (the same samples).
    let (_, nominal) = inputs("");
    let (left, right, force) = (
        peak(&column(&nominal, 0)),
        peak(&column(&nominal, 1)),
        peak(&column(&nominal, 9)),
    );
    assert!(
        (left - 0.05).abs() < 0.002 * 0.05 && right == left,
        "{left} {right}"
    );
    assert!((force - 50.0).abs() < 0.002 * 50.0, "{force}");
    let (_, pulse) = inputs("[pulse]\nright_height = 0.02\nforce_factor = 2.0\n");
    assert_eq!(peak(&column(&pulse, 0)), left);
    let r = peak(&column(&pulse, 1)) / left;
    assert!((r - 0.4).abs() < 1e-12, "{r}");
    let f = peak(&column(&pulse, 9)) / force;
    assert!((f - 2.0).abs() < 1e-12, "{f}");
}

#[test]
fn a_coherence_outside_zero_to_one_is_refused() {
    let (model, _) = load_model(Path::new("models/shallot_planter.sdm"), None).unwrap();
    let err = parse_study(&format!("{TRACKS}right_coherence = 1.5\n"))
        .and_then(|study| resolve(&study, None, &model))
        .unwrap_err()
        .to_string();
    assert!(err.contains("right_coherence"), "{err}");
}
