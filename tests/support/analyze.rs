//! Hand-assembled models for the analysis tests, built numerically from the formulas of
//! `docs/shallot-planter.md` (independently of model-dsl's derivation), and a
//! 2-DOF quarter car.

#![allow(dead_code)]

use model_dsl::InputKind;
use model_dsl::numeric::LinearSystem;
use model_dsl::output::{Declared, DeclaredInput, DeriveJson, ModelDeclarations};
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

pub struct Planter {
    pub m1: f64,
    pub m2: f64,
    pub mt: f64,
    pub ix1: f64,
    pub iy1: f64,
    pub ix2: f64,
    pub iy2: f64,
    pub iz3: f64,
    pub l1: f64,
    pub l2: f64,
    pub w1: f64,
    pub w2: f64,
    pub kwf: f64,
    pub kwr: f64,
    pub cwf: f64,
    pub cwr: f64,
    pub kw2: f64,
    pub cw2: f64,
    pub kcz: f64,
    pub ccz: f64,
    pub kcp: f64,
    pub ccp: f64,
    pub kcr: f64,
    pub ccr: f64,
    pub kcy: f64,
    pub ccy: f64,
    pub klink: f64,
    pub clink: f64,
    pub kc: f64,
    pub kphi: f64,
    pub n: f64,
    pub b: f64,
    pub area: f64,
    pub s0: f64,
    pub csoil: f64,
    pub g: f64,
}

/// The spec's parameter values.
pub const PLANTER: Planter = Planter {
    m1: 1370.0,
    m2: 320.0,
    mt: 13.4,
    ix1: 559.12,
    iy1: 1209.85,
    ix2: 68.68,
    iy2: 98.54,
    iz3: 10.37,
    l1: 0.85,
    l2: 0.6,
    w1: 1.2,
    w2: 1.0,
    kwf: 30e3,
    kwr: 45e3,
    cwf: 1.5e3,
    cwr: 2.0e3,
    kw2: 12e3,
    cw2: 0.6e3,
    kcz: 20e3,
    ccz: 1.0e3,
    kcp: 15e3,
    ccp: 0.6e3,
    kcr: 10e3,
    ccr: 0.5e3,
    kcy: 4e3,
    ccy: 60.0,
    klink: 15e3,
    clink: 300.0,
    kc: 16.03e3,
    kphi: 1262.53e3,
    n: 0.7,
    b: 0.06,
    area: 0.012,
    s0: 0.03,
    csoil: 400.0,
    g: 9.81,
};

pub const PLANTER_COORDS: [&str; 8] =
    ["z1", "phi1", "theta1", "z2", "phi2", "theta2", "zt", "psi3"];

/// M, C, K, E0, E1, G of the spec, assembled numerically: K = Σ k b bᵀ over wheels and
/// couplings, E0[:, k] = k_k b_k, E1[:, k] = c_k b_k, soil linearized by hand.
/// The planter's numeric model at `p`, assembled by the spec's formulas in
/// `support/planter.rs` (shared with the derivation tests).
pub fn planter_system(p: &Planter) -> LinearSystem {
    let values: BTreeMap<&str, f64> = [
        ("m1", p.m1),
        ("m2", p.m2),
        ("mt", p.mt),
        ("Ix1", p.ix1),
        ("Iy1", p.iy1),
        ("Ix2", p.ix2),
        ("Iy2", p.iy2),
        ("Iz3", p.iz3),
        ("l1", p.l1),
        ("l2", p.l2),
        ("w1", p.w1),
        ("w2", p.w2),
        ("kwf", p.kwf),
        ("kwr", p.kwr),
        ("cwf", p.cwf),
        ("cwr", p.cwr),
        ("kw2", p.kw2),
        ("cw2", p.cw2),
        ("kcz", p.kcz),
        ("ccz", p.ccz),
        ("kcp", p.kcp),
        ("ccp", p.ccp),
        ("kcr", p.kcr),
        ("ccr", p.ccr),
        ("kcy", p.kcy),
        ("ccy", p.ccy),
        ("klink", p.klink),
        ("clink", p.clink),
        ("kc", p.kc),
        ("kphi", p.kphi),
        ("n", p.n),
        ("b", p.b),
        ("A", p.area),
        ("s0", p.s0),
        ("csoil", p.csoil),
        ("g", p.g),
    ]
    .into_iter()
    .collect();
    let a = super::planter::assemble(&values);
    let e2 = DMatrix::zeros(a.e0.nrows(), a.e0.ncols());
    LinearSystem {
        coordinates: PLANTER_COORDS.iter().map(|s| s.to_string()).collect(),
        inputs: (1..=10).map(|i| format!("q{i}")).collect(),
        m: a.m,
        c: a.c,
        k: a.k,
        e0: a.e0,
        e1: a.e1,
        e2,
        g: a.g,
    }
}

/// 2-DOF quarter car: sprung 300 kg, unsprung 40 kg, suspension 20e3 N/m / 1.5e3 N·s/m,
/// tyre 180e3 N/m without damping, road displacement input zr.
pub fn quarter_car() -> LinearSystem {
    quarter_car_with_tyre_damping(0.0)
}

/// The quarter car with tyre damping `ct` (models/quarter_car.sdm has ct = 50 N·s/m):
/// E1 = [0; ct], so the road rate enters through B and D.
pub fn quarter_car_with_tyre_damping(ct: f64) -> LinearSystem {
    let (ms, mu, ks, cs, kt) = (300.0, 40.0, 20e3, 1.5e3, 180e3);
    LinearSystem {
        coordinates: vec!["zs".into(), "zu".into()],
        inputs: vec!["zr".into()],
        m: DMatrix::from_row_slice(2, 2, &[ms, 0.0, 0.0, mu]),
        c: DMatrix::from_row_slice(2, 2, &[cs, -cs, -cs, cs + ct]),
        k: DMatrix::from_row_slice(2, 2, &[ks, -ks, -ks, ks + kt]),
        e0: DMatrix::from_row_slice(2, 1, &[0.0, kt]),
        e1: DMatrix::from_row_slice(2, 1, &[0.0, ct]),
        e2: DMatrix::zeros(2, 1),
        g: DVector::from_vec(vec![ms * 9.81, mu * 9.81]),
    }
}

fn declared(name: &str, unit: &str) -> Declared {
    Declared {
        name: name.into(),
        unit: unit.into(),
        doc: String::new(),
    }
}

fn declared_input(name: &str, unit: &str, kind: InputKind) -> DeclaredInput {
    DeclaredInput {
        name: name.into(),
        unit: unit.into(),
        kind,
        doc: String::new(),
    }
}

/// Declarations of a hand-built system: `(name, unit)` per coordinate, `(name, unit,
/// kind)` per input.
pub fn declarations(
    name: &str,
    coordinates: &[(&str, &str)],
    inputs: &[(&str, &str, InputKind)],
) -> ModelDeclarations {
    ModelDeclarations {
        name: name.into(),
        doc: Vec::new(),
        coordinates: coordinates.iter().map(|(c, u)| declared(c, u)).collect(),
        inputs: inputs
            .iter()
            .map(|(i, u, k)| declared_input(i, u, *k))
            .collect(),
        parameters: Vec::new(),
    }
}

/// What the spec's planter declares: the coordinates' units, nine terrain displacements
/// and the yaw moment q10 on the coupling joint (a force input).
pub fn planter_declarations() -> ModelDeclarations {
    let unit = |c: &str| if c.starts_with('z') { "m" } else { "rad" };
    let mut inputs: Vec<DeclaredInput> = (1..=9)
        .map(|i| declared_input(&format!("q{i}"), "m", InputKind::Displacement))
        .collect();
    inputs.push(declared_input("q10", "N*m", InputKind::Force));
    ModelDeclarations {
        name: "planter".into(),
        doc: Vec::new(),
        coordinates: PLANTER_COORDS
            .iter()
            .map(|c| declared(c, unit(c)))
            .collect(),
        inputs,
        parameters: Vec::new(),
    }
}

/// What the quarter car declares: two displacements in m, the road displacement zr.
pub fn quarter_car_declarations() -> ModelDeclarations {
    ModelDeclarations {
        name: "quarter_car".into(),
        doc: Vec::new(),
        coordinates: vec![declared("zs", "m"), declared("zu", "m")],
        inputs: vec![declared_input("zr", "m", InputKind::Displacement)],
        parameters: Vec::new(),
    }
}

/// The derive JSON (`symdyn derive --format json`) of a hand-assembled system, built
/// through model-dsl's schema type (numeric parts only: no symbolic entries).
pub fn derive_json(sys: &LinearSystem, declarations: ModelDeclarations) -> String {
    DeriveJson::from_numeric(sys, declarations, BTreeMap::new())
        .expect("state space")
        .to_pretty_string()
}

/// A CSV file read into a header and numeric rows (empty cells as NaN).
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    pub fn read(path: &std::path::Path) -> Csv {
        let text = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .map(|l| {
                let r: Vec<f64> = l
                    .split(',')
                    .map(|x| x.parse::<f64>().unwrap_or(f64::NAN))
                    .collect();
                assert_eq!(r.len(), header.len(), "ragged row in {}", path.display());
                r
            })
            .collect();
        Csv { header, rows }
    }

    pub fn col(&self, name: &str) -> Vec<f64> {
        let j = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[j]).collect()
    }
}

/// Runs the `symdyn` binary; returns (success, stdout, stderr).
pub fn symdyn(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .output()
        .expect("run symdyn");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Width and height from a PNG's IHDR chunk (panics if the file is not a PNG).
pub fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    (w, h)
}

/// Relative difference with a floor.
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(a.abs()).max(floor)
}
