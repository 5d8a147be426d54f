//! The report's section numbers: one ordered list (`analysis::report::sections::ORDER`), numbered
//! 1, 2, … over the sections a report has, "Run time" the last numbered one. Checked on the
//! headings `report.md` actually has, for the default report and with every optional
//! section.

use crate::support::cli::symdyn;

/// The second-level headings of a report, in order.
fn headings(report: &str) -> Vec<&str> {
    report
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .collect()
}

/// Runs `analyze` on the planter with `flags` and returns report.md.
fn report(tag: &str, flags: &[&str]) -> String {
    let dir = std::env::temp_dir().join(format!("symdyn-sections-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let mut args = vec!["analyze", "models/shallot_planter.sdm", "--out", d, "-q"];
    args.extend_from_slice(flags);
    let out = symdyn(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    md
}

/// Every heading but the last ("Files") is "N. title" with N = 1, 2, … in order.
fn assert_numbered(h: &[&str]) {
    let (files, numbered) = h.split_last().unwrap();
    assert_eq!(*files, "Files");
    for (i, title) in numbered.iter().enumerate() {
        let prefix = format!("{}. ", i + 1);
        assert!(
            title.starts_with(&prefix),
            "heading {i}: {title:?} in {h:?}"
        );
    }
    assert!(numbered.last().unwrap().ends_with("Run time"), "{h:?}");
}

#[test]
fn every_section_is_numbered_in_one_order_with_run_time_last() {
    let md = report(
        "all",
        &["--equilibrium", "--freeze", "psi3,zt", "--sensitivities"],
    );
    let h = headings(&md);
    assert_eq!(
        h,
        [
            "Key findings",
            "1. Static equilibrium",
            "2. Stability and modes",
            "3. Free response to initial perturbations",
            "4. Terrain excitation",
            "5. Time responses",
            "6. RMS and peak responses",
            "7. Frequency response",
            "8. The paper's claims against our numbers",
            "9. Reduced model: `psi3`, `zt` frozen",
            "10. Sensitivities",
            "11. Run time",
            "Files",
        ]
    );
    assert_numbered(&h[1..]);
    // The cross-references follow the numbers.
    assert!(
        md.contains("hold; not: ") && md.contains("; see section 8.\n"),
        "{md}"
    );
    assert!(md.contains("FRF peaks (the input combination of section 7)"));
}

#[test]
fn the_default_report_keeps_its_numbers() {
    let md = report("default", &[]);
    let h = headings(&md);
    assert_eq!(h[1], "1. Stability and modes");
    assert_eq!(h[7], "7. The paper's claims against our numbers");
    assert_eq!(h[8], "8. Run time");
    assert_numbered(&h[1..]);
    assert!(md.contains("; see section 7.\n"));
    // The same headings as main's report (/work/briefs/base-report, pinned here).
    let base = [
        "Key findings",
        "1. Stability and modes",
        "2. Free response to initial perturbations",
        "3. Terrain excitation",
        "4. Time responses",
        "5. RMS and peak responses",
        "6. Frequency response",
        "7. The paper's claims against our numbers",
        "8. Run time",
        "Files",
    ];
    assert_eq!(h, base);
}

#[test]
fn one_flag_takes_the_place_of_its_section() {
    let h = headings(&report("sens", &["--sensitivities"])).join("\n");
    assert!(
        h.contains("7. The paper's claims against our numbers\n8. Sensitivities\n9. Run time"),
        "{h}"
    );
}
