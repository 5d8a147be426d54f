//! The firmware example (`firmware/qemu-m4f`) built for thumbv7em-none-eabihf and run on
//! an emulated Cortex-M4F (QEMU `mps2-an386`), compared with the same computation on the
//! host: the scenario's source is shared, so both run the same generated code on the
//! same numbers. f64 must be bit-identical (IEEE add/mul/div are correctly rounded in
//! the target's soft-float and in the host's SSE2, and Rust does not contract to FMA);
//! f32 bit-identical too (the M4F's FPU and SSE2 both round f32 correctly), and within
//! 1e-5 of the f64 host, relative to the largest position or rate.
//!
//! The firmware prints lines `f64 <i> <16 hex digits>` and `f32 <i> <8 hex digits>`
//! (bit patterns of the final state), `size_of …`, `stack …` and `ticks …` lines
//! (measurements, printed by this test), and `done`. Without `qemu-system-arm` the test
//! is skipped, except under `CI`, where it fails.

#[path = "../../../firmware/qemu-m4f/src/scenario.rs"]
mod scenario;

use generated::shallot_planter::{Model, N_COORDINATES, N_STATES, Params, STATES};
use generated::shallot_planter_f32 as m32;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const QEMU: &str = "qemu-system-arm";
const TIMEOUT: Duration = Duration::from_secs(120);

fn qemu_available() -> bool {
    Command::new(QEMU)
        .arg("--version")
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Builds the firmware (its own workspace and target directory) and returns the ELF.
fn build_firmware() -> std::path::PathBuf {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let dir = root.join("firmware/qemu-m4f");
    let target_dir = root.join("target/firmware");
    let status = Command::new(env!("CARGO"))
        .current_dir(&dir) // its .cargo/config.toml sets the target and linker script
        .args(["build", "--release", "--target-dir"])
        .arg(&target_dir)
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building the firmware failed");
    target_dir.join("thumbv7em-none-eabihf/release/qemu-m4f")
}

/// Runs the ELF under QEMU (instructions counted: `-icount shift=0`), with a timeout.
fn run_qemu(elf: &Path) -> String {
    let mut child = Command::new(QEMU)
        .args(["-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-icount", "shift=0"])
        .arg("-kernel")
        .arg(elf)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("qemu starts");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("qemu waited for").is_some() {
            break;
        }
        if start.elapsed() > TIMEOUT {
            child.kill().ok();
            panic!("qemu did not exit within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("qemu output");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "qemu exited with {}:\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The bit patterns printed under `tag` (`f64` or `f32`), in state order.
fn printed_bits(out: &str, tag: &str) -> Vec<u64> {
    let bits: Vec<(usize, u64)> = out
        .lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            (w.next() == Some(tag)).then_some(())?;
            let i = w.next()?.parse().ok()?;
            Some((i, u64::from_str_radix(w.next()?, 16).ok()?))
        })
        .collect();
    assert_eq!(bits.len(), N_STATES, "{tag} lines in:\n{out}");
    assert!(bits.iter().enumerate().all(|(k, (i, _))| k == *i));
    bits.into_iter().map(|(_, b)| b).collect()
}

#[test]
fn firmware_on_qemu_matches_the_host() {
    if !qemu_available() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{QEMU} is not installed (CI installs it: .ci/run)"
        );
        eprintln!("skipped: {QEMU} is not installed");
        return;
    }
    let out = run_qemu(&build_firmware());
    assert!(out.lines().any(|l| l == "done"), "{out}");
    for l in out.lines().filter(|l| {
        ["size_of", "stack", "ticks"]
            .iter()
            .any(|p| l.starts_with(p))
    }) {
        eprintln!("target: {l}");
    }

    let host64 = scenario::run_f64(&Model::new(&Params::default()), scenario::STEPS);
    let target64: Vec<f64> = printed_bits(&out, "f64")
        .into_iter()
        .map(f64::from_bits)
        .collect();
    for (i, (t, h)) in target64.iter().zip(&host64).enumerate() {
        assert_eq!(
            t.to_bits(),
            h.to_bits(),
            "f64 {}: target {t:e}, host {h:e}",
            STATES[i]
        );
    }
    // A moved state: the comparison is not of zeros.
    assert!(host64.iter().all(|v| v.is_finite()) && host64.iter().any(|v| v.abs() > 1e-3));

    let host32 = scenario::run_f32(&m32::Model::new(&m32::Params::default()), scenario::STEPS);
    let target32: Vec<f32> = printed_bits(&out, "f32")
        .into_iter()
        .map(|b| f32::from_bits(u32::try_from(b).expect("8 hex digits")))
        .collect();
    for (i, (t, h)) in target32.iter().zip(&host32).enumerate() {
        assert_eq!(
            t.to_bits(),
            h.to_bits(),
            "f32 {}: target {t:e}, host {h:e}",
            STATES[i]
        );
    }
    // f32 against f64, relative to the largest position or rate.
    let scale = |r: std::ops::Range<usize>| host64[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (pos, rate) = (scale(0..N_COORDINATES), scale(N_COORDINATES..N_STATES));
    for (i, (s, d)) in target32.iter().zip(&host64).enumerate() {
        let scale = if i < N_COORDINATES { pos } else { rate };
        let err = (f64::from(*s) - d).abs() / scale;
        assert!(
            err <= 1e-5,
            "f32 {}: {s:e} vs f64 {d:e}, {err:e} relative",
            STATES[i]
        );
    }
}
