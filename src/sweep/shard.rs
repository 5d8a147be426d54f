//! `symdyn sweep --shard K/N`: one of N parts of a sweep, for a job array or GNU parallel;
//! `symdyn sweep merge` ([`super::merge`]) joins the parts into the output of one run.
//!
//! Shard K of N (1 ≤ K ≤ N) of a sweep of S samples takes the samples
//!
//! ```text
//! ⌊(K − 1)·S / N⌋  ≤  i  <  ⌊K·S / N⌋
//! ```
//!
//! in sample order (a grid's combinations as one run orders them; Monte Carlo sample i
//! draws from its own stream (seed, i)), so its rows are exactly those rows of one run,
//! byte for byte. Its directory holds `sweep.csv` (the header and its rows, numbered as in
//! one run) and [`RECORD`], which says which shard it is and records the SHA-256 of the
//! model file and of the spec (with its time-domain study file) and the options, so that
//! `merge` refuses parts of different runs.

use std::ops::Range;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The file of a shard's directory that records which shard it is.
pub const RECORD: &str = "shard.toml";

/// Shard `index` of `count` (`--shard K/N`, both from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

/// Why `--shard` is not `K/N` with 1 ≤ K ≤ N.
#[derive(Debug, thiserror::Error)]
#[error("`{0}` is not K/N with 1 ≤ K ≤ N (e.g. --shard 2/8)")]
pub struct ShardSyntax(String);

impl std::str::FromStr for Shard {
    type Err = ShardSyntax;
    fn from_str(s: &str) -> Result<Shard, ShardSyntax> {
        let bad = || ShardSyntax(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse());
        let count: usize = count.map_err(|_| bad())?;
        if index == 0 || index > count || count > super::spec::MAX_SAMPLES {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The sample indices of this shard of `samples` samples (module docs).
    pub fn range(self, samples: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * samples as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }
}

/// The contents of [`RECORD`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardRecord {
    /// K.
    pub shard: usize,
    /// N.
    pub shards: usize,
    /// The first sample of the shard.
    pub first_sample: usize,
    /// One past its last sample.
    pub end_sample: usize,
    /// The samples of the whole sweep.
    pub samples: usize,
    /// The symdyn that wrote it.
    pub symdyn: String,
    /// SHA-256 of the model file.
    pub model_sha256: String,
    /// SHA-256 of the spec file and of the time-domain study file it uses.
    pub spec_sha256: String,
    /// `--equilibrium`.
    pub equilibrium: bool,
    /// The number of set columns after `sample` in sweep.csv.
    pub sets: usize,
    /// The swept parameters' columns (the figures' x axes).
    pub parameters: Vec<String>,
    /// The time-domain columns (each has a histogram and figures against the parameters).
    pub time_columns: Vec<String>,
}

/// SHA-256 in hex.
pub fn sha256(parts: &[&[u8]]) -> String {
    use std::fmt::Write as _;
    let mut h = Sha256::new();
    for p in parts {
        // Each part's length first, so that moving bytes between parts changes the hash.
        h.update((p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

impl ShardRecord {
    /// The text of [`RECORD`]: a comment line, then the fields.
    pub fn text(&self) -> String {
        let body = toml::to_string(self).unwrap_or_default();
        format!(
            "# symdyn sweep shard {}/{}: join the shards with `symdyn sweep merge DIR… --out DIR`\n{body}",
            self.shard, self.shards
        )
    }
}

/// Reads the bytes of `path`, for the hashes (empty when it is not readable: the spec and
/// the model were read before, a study file may be absent).
pub fn file_bytes(path: Option<&Path>) -> Vec<u8> {
    path.and_then(|p| std::fs::read(p).ok()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn ranges_tile_the_samples_in_order() {
        for samples in [0, 1, 2, 7, 10, 1000, 1_000_000] {
            for count in [1, 2, 3, 7, 64] {
                let mut next = 0;
                for index in 1..=count {
                    let r = Shard { index, count }.range(samples);
                    assert_eq!(r.start, next);
                    assert!(r.len() <= samples / count + 1);
                    next = r.end;
                }
                assert_eq!(next, samples);
            }
        }
    }

    #[test]
    fn the_syntax_is_k_of_n() {
        assert_eq!(
            "2/8".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 8 }
        );
        for bad in ["0/3", "4/3", "3", "a/3", "1/0", "-1/3", "1/3/4"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
