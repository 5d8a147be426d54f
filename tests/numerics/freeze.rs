//! `--freeze`: the reduced derivation against the full one with the frozen rows and columns
//! deleted by hand (exact for a linearization at the operating point; `model_dsl::reduce`
//! states why), symbolically and in numbers, and the CLI of `derive` and `emit`.

use crate::support::cli::symdyn;
use std::path::Path;

use model_dsl::matrices::{MATRICES, Space};
use model_dsl::{ParamValues, derive_file};

const PLANTER: &str = "models/shallot_planter.sdm";

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn frozen_entries_are_the_full_entries_without_the_frozen_rows_and_columns() {
    let full = derive_file(Path::new(PLANTER)).unwrap();
    for frozen in [&["psi3", "zt"][..], &["z1"], &["phi1", "theta2", "zt"]] {
        let reduced = full.frozen(&names(frozen)).unwrap();
        let coords: Vec<&str> = full.model.coords.iter().map(|c| c.name.as_str()).collect();
        let keep: Vec<usize> = (0..coords.len())
            .filter(|&i| !frozen.contains(&coords[i]))
            .collect();
        assert_eq!(reduced.model.coords.len(), keep.len());
        // Index map of a space: reduced index → full index.
        let map = |space: Space, j: usize| match space {
            Space::Coordinates => keep[j],
            _ => j,
        };
        for spec in &MATRICES {
            let (a, b) = (full.lin.matrix(spec.kind), reduced.lin.matrix(spec.kind));
            for i in 0..b.rows {
                for j in 0..b.cols {
                    assert_eq!(
                        b.get(i, j),
                        a.get(map(spec.rows, i), map(spec.cols, j)),
                        "{frozen:?}: {}",
                        spec.entry_label(
                            spec.rows.name(&reduced.model, i),
                            spec.cols.name(&reduced.model, j)
                        )
                    );
                }
            }
            let kept = |space: Space, n: usize| match space {
                Space::Coordinates => keep.len(),
                _ => n,
            };
            assert_eq!(
                (b.rows, b.cols),
                (kept(spec.rows, a.rows), kept(spec.cols, a.cols))
            );
        }
        // In numbers, by nalgebra's own row and column removal, frozen indices from the last.
        let sys = full.linear_system(&ParamValues::new()).unwrap();
        let red = reduced.linear_system(&ParamValues::new()).unwrap();
        let mut m = sys.m.clone();
        let mut k = sys.k.clone();
        let mut e0 = sys.e0.clone();
        let mut g = sys.g.clone();
        for i in (0..coords.len()).rev().filter(|i| !keep.contains(i)) {
            m = m.remove_row(i).remove_column(i);
            k = k.remove_row(i).remove_column(i);
            e0 = e0.remove_row(i);
            g = g.remove_row(i);
        }
        assert_eq!(
            (red.m.clone(), red.k.clone(), red.e0.clone(), red.g.clone()),
            (m, k, e0, g)
        );
        // The numeric reduction (for systems known only by numbers) agrees.
        let numeric = sys.frozen(&names(frozen)).unwrap();
        assert_eq!((numeric.m, numeric.c, numeric.k), (red.m, red.c, red.k));
        assert_eq!((numeric.e0, numeric.e1, numeric.g), (red.e0, red.e1, red.g));
    }
}

#[test]
fn a_frozen_coordinate_must_exist_and_one_must_stay() {
    let full = derive_file(Path::new(PLANTER)).unwrap();
    let e = full.frozen(&names(&["psi4"])).unwrap_err().to_string();
    assert!(
        e.contains("no coordinate `psi4`") && e.contains("z1, phi1"),
        "{e}"
    );
    let all: Vec<String> = full.model.coords.iter().map(|c| c.name.clone()).collect();
    let e = full.frozen(&all).unwrap_err().to_string();
    assert!(e.contains("at least one must stay free"), "{e}");
}

#[test]
fn derive_and_emit_take_freeze() {
    let o = symdyn(&["derive", PLANTER, "--freeze", "psi3,zt", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: model_dsl::output::DeriveJson = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        json.coordinates,
        ["z1", "phi1", "theta1", "z2", "phi2", "theta2"]
    );
    assert_eq!(json.frozen, ["psi3", "zt"]);
    let o = symdyn(&["emit", PLANTER, "--freeze", "zt"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let code = String::from_utf8(o.stdout).unwrap();
    assert!(
        code.contains("N_COORDINATES: usize = 7"),
        "{}",
        &code[..2000.min(code.len())]
    );
    let o = symdyn(&["derive", PLANTER, "--freeze", "psi4"]);
    assert_eq!(o.status.code(), Some(1));
}

/// Every review printer says which coordinates are frozen; the whole model's outputs do not
/// mention freezing.
#[test]
fn the_printers_say_what_is_frozen() {
    let said = "A reduced model: `psi3` and `zt` are frozen at the operating point";
    for format in ["text", "markdown", "html", "json"] {
        let o = symdyn(&["derive", PLANTER, "--freeze", "psi3,zt", "--format", format]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8(o.stdout).unwrap();
        let expected = match format {
            "html" => said
                .replace('`', "")
                .replace("psi3", "<code>psi3</code>")
                .replace("and zt", "and <code>zt</code>"),
            "json" => "\"frozen\": [\n    \"psi3\",\n    \"zt\"\n  ]".to_string(),
            _ => said.to_string(),
        };
        assert!(out.contains(&expected), "{format}: no `{expected}`");
        let whole = symdyn(&["derive", PLANTER, "--format", format]);
        let whole = String::from_utf8(whole.stdout).unwrap();
        assert!(
            !whole.contains("frozen"),
            "{format}: the whole model says frozen"
        );
    }
}

/// `analyze --freeze zu` on the quarter car: the sprung mass alone on its suspension,
/// |λ| = √(k_s/m_s), ζ = c_s / (2√(k_s m_s)), and the road, which acts on zu only, no longer
/// moves it (ratio 0).
#[test]
fn analyze_compares_the_reduced_quarter_car_with_the_full_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = symdyn(&[
        "analyze",
        "models/quarter_car.sdm",
        "--out",
        out.to_str().unwrap(),
        "--freeze",
        "zu",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &md[md
        .find("## 7. Reduced model: `zu` frozen")
        .expect("the section")..];
    let (ks, ms, cs) = (20e3_f64, 300.0_f64, 1.5e3_f64);
    let f = (ks / ms).sqrt() / std::f64::consts::TAU;
    let zeta = cs / (2.0 * (ks * ms).sqrt());
    let row = format!("| {f:.4} | ",);
    let line = section
        .lines()
        .find(|l| l.contains(&row) && l.ends_with("| `zs` |"))
        .unwrap_or_else(|| panic!("no reduced mode at {f:.4} Hz in\n{section}"));
    assert!(line.contains(&format!("| {zeta:.4} |")), "{line}");
    assert!(section.contains("`zu` (gone)"), "{section}");
    assert!(section.contains("| `zs` | m |"), "{section}");
    // zs no longer responds to the road: every ratio of zs is 0.
    for l in section.lines().filter(|l| l.starts_with("| `zs` | m |")) {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        assert_eq!((cells[5], cells[8]), ("0", "0"), "{l}");
    }
    // A coordinate the model does not have fails before any work, with exit code 1.
    let o = symdyn(&[
        "analyze",
        "models/quarter_car.sdm",
        "--out",
        out.to_str().unwrap(),
        "--freeze",
        "zq",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no coordinate `zq`"));
}
