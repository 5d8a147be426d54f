//! The model `tools/chain_model.py N` writes (the same statements, without its comments):
//! an N-mass spring–damper chain on a moving base (the issue-11 scaling models), for the
//! tests and benches that load it from a file.

#![allow(dead_code)]

/// The `.sdm` text of an N-mass chain (masses 1.01, 1.02, … kg, springs 1000 N/m, dampers
/// 2 N·s/m, mass 1 tied to the base displacement u).
pub fn chain_text(n: usize) -> String {
    let mut s = format!("model chain_{n};\ninput u [m];\n");
    for i in 1..=n {
        s.push_str(&format!(
            "param m{i} = {:.2} [kg];\nparam k{i} = 1000 [N/m];\nparam c{i} = 2 [N*s/m];\ncoord x{i} [m];\n",
            1.0 + 0.01 * i as f64
        ));
    }
    for i in 1..=n {
        let (prev, dprev) = if i == 1 {
            ("u".to_string(), "dot(u)".to_string())
        } else {
            (format!("x{}", i - 1), format!("dot(x{})", i - 1))
        };
        let op = if i == 1 { "=" } else { "+=" };
        s.push_str(&format!(
            "T {op} 1/2*m{i}*dot(x{i})^2;\nV {op} 1/2*k{i}*(x{i} - {prev})^2;\n\
             D {op} 1/2*c{i}*(dot(x{i}) - {dprev})^2;\n"
        ));
    }
    s
}

/// Writes the chain of `n` masses as `dir/chain{n}.sdm` and returns its path.
pub fn write_chain(dir: &std::path::Path, n: usize) -> std::path::PathBuf {
    let path = dir.join(format!("chain{n}.sdm"));
    std::fs::write(&path, chain_text(n)).expect("write chain model");
    path
}
