//! The study's numbers checked on their own (signs, ranges, sample counts), before
//! anything is resolved against the model.

use super::{StudyError, StudyFile, iso8608_gd0};

fn positive(key: &'static str, value: f64) -> Result<(), StudyError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(StudyError::NotPositive { key, value })
    }
}

pub(super) fn finite(key: &'static str, value: f64) -> Result<(), StudyError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(StudyError::NotFinite { key, value })
    }
}

/// Largest number of samples per case accepted (keeps memory bounded on typos).
pub const MAX_STEPS: usize = 5_000_000;

/// A length that must be finite and ≥ 0.
fn non_negative(key: &'static str, value: f64) -> Result<(), StudyError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(StudyError::Negative(key))
    }
}

/// `upper` > `lower`.
fn ordered(upper: (&'static str, f64), lower: (&'static str, f64)) -> Result<(), StudyError> {
    if upper.1 > lower.1 {
        Ok(())
    } else {
        Err(StudyError::EmptyRange {
            upper: upper.0,
            lower: lower.0,
        })
    }
}

/// `min ≤ value ≤ max`.
fn count_in(key: &'static str, value: usize, min: usize, max: usize) -> Result<(), StudyError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(StudyError::CountOutOfRange { key, min, max })
    }
}

/// Checks every number of the study (signs, ranges, sample counts); returns the ISO 8608
/// Gd(n0) of the random profile's class.
pub(super) fn check_numbers(study: &StudyFile) -> Result<f64, StudyError> {
    let (h, rnd, pulse) = (&study.harmonic, &study.random, &study.pulse);
    positive("speed", study.speed)?;
    positive("duration", study.duration)?;
    positive("sample_rate", study.sample_rate)?;
    positive("harmonic.wavelength", h.wavelength)?;
    finite("harmonic.amplitude", h.amplitude)?;
    finite("harmonic.right_phase_deg", h.right_phase_deg)?;
    non_negative("harmonic.fade_in", h.fade_in)?;
    let gd0 =
        iso8608_gd0(&rnd.class).ok_or_else(|| StudyError::RoughnessClass(rnd.class.clone()))?;
    positive("random.n_min", rnd.n_min)?;
    positive("random.n_max", rnd.n_max)?;
    ordered(("random.n_max", rnd.n_max), ("random.n_min", rnd.n_min))?;
    count_in("random.components", rnd.components, 1, 100_000)?;
    finite("random.waviness", rnd.waviness)?;
    non_negative("random.fade_in", rnd.fade_in)?;
    if !(0.0..=1.0).contains(&rnd.right_coherence) {
        return Err(StudyError::Coherence(rnd.right_coherence));
    }
    finite("pulse.height", pulse.height)?;
    finite("pulse.right_height", pulse.right_height.unwrap_or(0.0))?;
    finite("pulse.force_factor", pulse.force_factor)?;
    positive("pulse.length", pulse.length)?;
    non_negative("pulse.start", pulse.start)?;
    positive("free.size", study.free.size)?;
    positive("free.duration", study.free.duration)?;
    positive("frf.f_min", study.frf.f_min)?;
    positive("frf.f_max", study.frf.f_max)?;
    ordered(
        ("frf.f_max", study.frf.f_max),
        ("frf.f_min", study.frf.f_min),
    )?;
    count_in("frf.points", study.frf.points, 2, 1_000_000)?;
    for (key, d) in [
        ("duration", study.duration),
        ("free.duration", study.free.duration),
    ] {
        if d * study.sample_rate > MAX_STEPS as f64 {
            return Err(StudyError::TooManySamples {
                key,
                samples: d * study.sample_rate,
            });
        }
    }
    Ok(gd0)
}
