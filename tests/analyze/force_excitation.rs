//! A model whose inputs are all forces gets a "Force excitation" section that names the
//! driven inputs and their signals in time, not a terrain with a forward speed, an ISO
//! road and a bump ahead of an axle; the planter, driven by its terrain, keeps its words.

use crate::support::cli::symdyn;

/// report.md of `analyze MODEL --no-study` (the defaults derived from the model).
fn report(tag: &str, model: &str) -> String {
    let dir = std::env::temp_dir().join(format!("symdyn-force-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = symdyn(&[
        "analyze",
        model,
        "--out",
        dir.to_str().unwrap(),
        "-q",
        "--no-study",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    md
}

/// The section from its heading to the next one.
fn section<'a>(md: &'a str, heading: &str) -> &'a str {
    let start = md
        .find(heading)
        .unwrap_or_else(|| panic!("no {heading:?} in\n{md}"));
    let rest = &md[start + heading.len()..];
    &md[start..start + heading.len() + rest.find("\n## ").unwrap_or(rest.len())]
}

/// The hanging carrier of issue 20: its vertical force `f` is a force input on `x`.
const CARRIER: &str = "tests/fixtures/operating_point/hanging_carrier.sdm";

#[test]
fn a_force_driven_model_names_its_forces_and_their_signals() {
    let md = report("carrier", CARRIER);
    let s = section(&md, "## 3. Force excitation\n");
    assert!(s.contains("the cases drive the force input(s) `f`"), "{s}");
    // The study's defaults in time: v = 1 m/s, so f = v/λ = 1/2 Hz, the band
    // 0.05–2.83 cycles/m is 0.05–2.83 Hz, and the bump 1 m ahead, 0.5 m long, is a pulse
    // from 1 s to 1.5 s.
    assert!(s.contains("s(t) = sin(2π f t), f = 0.5000 Hz."), "{s}");
    assert!(s.contains("between 0.0500 and 2.8300 Hz"), "{s}");
    assert!(
        s.contains("for 1.0000 s ≤ t ≤ 1.5000 s (a half-sine of 0.5000 s)"),
        "{s}"
    );
    assert!(
        s.contains("| `f` | force | force signal of the case's type | 1.0000 |"),
        "{s}"
    );
    for terrain in [
        "Forward speed",
        "ISO 8608 class",
        "reference axle",
        "track",
        "Terrain",
    ] {
        assert!(!s.contains(terrain), "{terrain:?} in\n{s}");
    }
    assert!(md.contains("three force excitations"), "{md}");
    assert!(!md.contains("displacement input (none)"), "{md}");
}

#[test]
fn the_planter_keeps_its_terrain_excitation() {
    let md = report("planter", "models/shallot_planter.sdm");
    let s = section(&md, "## 3. Terrain excitation\n");
    assert!(s.contains("Forward speed v = "), "{s}");
    assert!(s.contains("ahead of the reference axle"), "{s}");
    assert!(md.contains("three terrain excitations"), "{md}");
}
