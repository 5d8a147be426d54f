//! The claims section of the study file: what a source (a paper, a spec) says about the
//! model, in a small vocabulary that `analysis::compute::claim_verdicts` checks against our numbers.
//!
//! ```toml
//! [source]                       # optional: the report's wording
//! name = "the shallot planter paper"
//! section = "Section 3.2"        # "It follows Section 3.2 of the shallot planter paper"
//! short = "the paper"            # "The paper's claims against our numbers"
//! note = "The verdicts depend on …"  # printed under the claims' heading
//!
//! [[claim]]
//! id = "stable"                  # unique; names the claim in summary.json
//! kind = "max_re_below"          # one of the kinds of [`ClaimKind`]
//! says = "The coupled system is asymptotically stable."  # what the source says
//! where = "Table 4"              # optional: where, when not `source.section`
//! remark = "…"                   # optional: appended to the evidence
//! requires = ["z1"]              # optional: outputs the claim is about beyond its fields
//! bound = 0.0                    # the kind's own fields
//! ```
//!
//! Every field is checked while parsing, so a bad claim is an error at its line and column
//! in the study file. Names of outputs are not checked here: a claim naming an output the
//! model lacks is "not applicable" when evaluated, not an error.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, Unexpected, Visitor};

use super::CaseKind;
use super::StudyError;

/// The `[source]` table: where the claims come from, and how the report refers to it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The source's name, e.g. "the shallot planter paper".
    #[serde(deserialize_with = "non_empty_text")]
    pub name: String,
    /// The part of the source the analysis follows, e.g. "Section 3.2".
    pub section: Option<String>,
    /// A short name used in possessives: "the paper" → "the paper's claims".
    #[serde(default = "default_short", deserialize_with = "non_empty_text")]
    pub short: String,
    /// A paragraph printed under the claims' heading (caveats on the verdicts).
    pub note: Option<String>,
}

fn default_short() -> String {
    "the source".into()
}

/// One `[[claim]]` entry.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ClaimSpec {
    /// A short identifier (unique in the study), used in the report and summary.json.
    #[serde(deserialize_with = "non_empty_text")]
    pub id: String,
    /// What the source says (printed as the claim).
    #[serde(deserialize_with = "non_empty_text")]
    pub says: String,
    /// Where the source says it, when not in `source.section`.
    #[serde(rename = "where")]
    pub location: Option<String>,
    /// Appended to the evidence of an applicable claim (e.g. why a number is not expected).
    pub remark: Option<String>,
    /// Outputs the claim is about beyond those its kind names: if the model lacks one,
    /// the claim is not applicable.
    #[serde(default)]
    pub requires: Vec<String>,
    /// What is checked, with its fields.
    #[serde(flatten)]
    pub kind: ClaimKind,
}

/// The vocabulary. `output`s are names of the model's outputs (`z1`, `dot(z1)`);
/// `coordinates` are names of its coordinates.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // each field is described in its variant's doc, with the others
pub enum ClaimKind {
    /// max Re λ < `bound` [1/s]. With `bound = 0` (the default) this is the stability
    /// verdict of the modal analysis, with its tolerance.
    MaxReBelow {
        #[serde(default, deserialize_with = "bound")]
        bound: f64,
    },
    /// |max Re λ − `value`| ≤ `rel_tol` · |`value`|.
    MaxReEquals {
        #[serde(deserialize_with = "value")]
        value: f64,
        #[serde(deserialize_with = "rel_tol")]
        rel_tol: f64,
    },
    /// The free responses stay bounded (largest |q| ≤ `peak_factor` · size) and decay
    /// (largest |q| over the last second < `final_factor` · size).
    FreeDecay {
        #[serde(default = "ten", deserialize_with = "factor")]
        peak_factor: f64,
        #[serde(default = "tenth", deserialize_with = "factor")]
        final_factor: f64,
    },
    /// Under `case`, the peak |q| of every responding coordinate (of `coordinates`, default
    /// all) exceeds its peaks under the other cases.
    LargestPeaks {
        case: Case,
        coordinates: Option<NonEmpty>,
    },
    /// `output`'s measures (RMS, peak) exceed `other`'s under `case` ("all": every case).
    Exceeds {
        output: String,
        other: String,
        #[serde(default = "rms_and_peak", deserialize_with = "measures")]
        measures: Vec<Measure>,
        #[serde(default)]
        case: CaseChoice,
    },
    /// Each of `coordinates` is among the `top` coordinates ranked by crest factor
    /// (peak / RMS) under `case`; `top` is a count or "half" (⌈n/2⌉ of n).
    CrestRank {
        coordinates: NonEmpty,
        case: Case,
        top: Top,
    },
    /// The FRF peak frequency of each of `outputs` lies in `band` = [lo, hi] Hz.
    PeakInBand {
        outputs: NonEmpty,
        #[serde(deserialize_with = "band")]
        band: [f64; 2],
    },
    /// |H_output(f)| < |H_o(f)| for every o in `others`, at every frequency of the FRF grid.
    FrfBelow { output: String, others: NonEmpty },
    /// With the coordinates `freeze` held at the operating point (the reduced model of
    /// `analyze --freeze`), the `measure` (default peak) of each of `outputs` (default every
    /// remaining coordinate) is below the full model's, under `case` (default all).
    FrozenUnderestimates {
        freeze: NonEmpty,
        outputs: Option<NonEmpty>,
        #[serde(default = "peak")]
        measure: Measure,
        #[serde(default)]
        case: CaseChoice,
    },
}

fn peak() -> Measure {
    Measure::Peak
}

fn ten() -> f64 {
    10.0
}
fn tenth() -> f64 {
    0.1
}
fn rms_and_peak() -> Vec<Measure> {
    vec![Measure::Rms, Measure::Peak]
}

/// An excitation case, by name.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
#[allow(missing_docs)] // the variants are the cases of the same names
pub enum Case {
    Harmonic,
    Random,
    Pulse,
}

impl Case {
    /// The analysis's case of this name.
    pub fn kind(self) -> CaseKind {
        match self {
            Case::Harmonic => CaseKind::Harmonic,
            Case::Random => CaseKind::Random,
            Case::Pulse => CaseKind::Pulse,
        }
    }
}

/// One case, or every case.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
#[allow(missing_docs)] // the cases of the same names, or `all` of them
pub enum CaseChoice {
    Harmonic,
    Random,
    Pulse,
    #[default]
    All,
}

impl CaseChoice {
    /// The cases meant, in report order.
    pub fn kinds(self) -> Vec<CaseKind> {
        match self {
            CaseChoice::Harmonic => vec![CaseKind::Harmonic],
            CaseChoice::Random => vec![CaseKind::Random],
            CaseChoice::Pulse => vec![CaseKind::Pulse],
            CaseChoice::All => CaseKind::ALL.to_vec(),
        }
    }
}

/// A measure of a response, compared by `exceeds`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// Root mean square.
    Rms,
    /// Largest absolute value.
    Peak,
}

impl Measure {
    /// The measure's name in the evidence text.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Rms => "RMS",
            Measure::Peak => "peak",
        }
    }
}

/// How many of the ranked coordinates count as "top".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Top {
    /// ⌈n/2⌉ of n.
    Half,
    /// The first k.
    Count(usize),
}

impl Top {
    /// How many of `n` ranked coordinates are "top".
    pub fn of(self, n: usize) -> usize {
        match self {
            Top::Half => n.div_ceil(2),
            Top::Count(k) => k,
        }
    }
}

impl<'de> Deserialize<'de> for Top {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Top, D::Error> {
        struct TopVisitor;
        impl Visitor<'_> for TopVisitor {
            type Value = Top;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`top`: a count of at least 1, or \"half\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Top, E> {
                match usize::try_from(v) {
                    Ok(k) if k >= 1 => Ok(Top::Count(k)),
                    _ => Err(E::invalid_value(Unexpected::Signed(v), &self)),
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Top, E> {
                match usize::try_from(v) {
                    Ok(k) if k >= 1 => Ok(Top::Count(k)),
                    _ => Err(E::invalid_value(Unexpected::Unsigned(v), &self)),
                }
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Top, E> {
                if v == "half" {
                    Ok(Top::Half)
                } else {
                    Err(E::invalid_value(Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(TopVisitor)
    }
}

/// A list of names with at least one entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NonEmpty(pub Vec<String>);

impl<'de> Deserialize<'de> for NonEmpty {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<NonEmpty, D::Error> {
        let v = Vec::<String>::deserialize(d)?;
        if v.is_empty() {
            return Err(de::Error::invalid_length(0, &"a list of at least one name"));
        }
        Ok(NonEmpty(v))
    }
}

fn checked<'de, D: Deserializer<'de>>(
    d: D,
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if ok(v) {
        Ok(v)
    } else {
        Err(de::Error::invalid_value(Unexpected::Float(v), &expected))
    }
}

fn bound<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(d, f64::is_finite, "`bound`: a finite number")
}

fn value<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(
        d,
        |v| v.is_finite() && v != 0.0,
        "`value`: a finite non-zero number",
    )
}

fn rel_tol<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(
        d,
        |v| v.is_finite() && v >= 0.0,
        "`rel_tol`: a finite number ≥ 0",
    )
}

fn factor<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    checked(
        d,
        |v| v.is_finite() && v > 0.0,
        "`peak_factor`, `final_factor`: a positive number",
    )
}

fn non_empty_text<'de, D: Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let s = String::deserialize(d)?;
    if s.trim().is_empty() {
        return Err(de::Error::invalid_value(
            Unexpected::Str(&s),
            &"non-empty text",
        ));
    }
    Ok(s)
}

fn measures<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Measure>, D::Error> {
    let v = Vec::<Measure>::deserialize(d)?;
    if v.is_empty() {
        return Err(de::Error::invalid_length(
            0,
            &"`measures`: at least one of \"rms\", \"peak\"",
        ));
    }
    Ok(v)
}

fn band<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let [lo, hi] = <[f64; 2]>::deserialize(d)?;
    if lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi {
        Ok([lo, hi])
    } else {
        Err(de::Error::custom(format!(
            "invalid `band` [{lo}, {hi}]: expected [lo, hi] in Hz with 0 ≤ lo < hi"
        )))
    }
}

/// The `[[claim]]` entries' ids are unique; the error names the repeated entry (which
/// [`locate`](super::locate) points at), not the first.
pub fn check_unique_ids(claims: &[ClaimSpec]) -> Result<(), StudyError> {
    for (index, c) in claims.iter().enumerate() {
        if let Some(first) = claims[..index].iter().position(|o| o.id == c.id) {
            return Err(StudyError::RepeatedClaimId {
                id: c.id.clone(),
                index,
                first,
            });
        }
    }
    Ok(())
}

/// The claims section resolved into the plan: the source's wording and the claims, in
/// file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Claims {
    /// The study's `[source]`.
    pub source: Option<Source>,
    /// The `[[claim]]` entries.
    pub list: Vec<ClaimSpec>,
}

impl Claims {
    /// How the report names the claims: "the paper's claims" (or "the study's claims").
    pub fn label(&self) -> String {
        match &self.source {
            Some(s) => format!("{}'s claims", s.short),
            None => "the study's claims".into(),
        }
    }

    /// "the paper" (or "the source"): the owner of a stated value.
    pub fn short(&self) -> &str {
        self.source
            .as_ref()
            .map_or("the source", |s| s.short.as_str())
    }

    /// "Section 3.2 of the shallot planter paper", if the study names a source.
    pub fn follows(&self) -> Option<String> {
        let s = self.source.as_ref()?;
        Some(match &s.section {
            Some(sec) => format!("{sec} of {}", s.name),
            None => s.name.clone(),
        })
    }
}

/// `text` with its first letter in upper case.
pub fn capitalized(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}
