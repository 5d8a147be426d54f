//! The numeric failures of the analysis's stages ([`NumericError`]): every numeric
//! message of the analysis is written here, with hints said only when the numbers show
//! them.

use model_dsl::number_style::Style;

use thiserror::Error;

/// A numeric failure, of the state-space form or of a stage of the analysis. Every
/// numeric message of the analysis is written here, in this enum's `Display`.
#[derive(Debug, Error)]
pub enum NumericError {
    /// The linear system has no state-space form (from `model-dsl`, which names the
    /// coordinates and states the error refers to).
    #[error("{0}")]
    StateSpace(model_dsl::numeric::NumericError),
    /// `--sensitivities`: dλ/dp or the FRF derivatives cannot be computed.
    #[error("the sensitivities cannot be computed")]
    Sensitivities(#[source] model_dsl::numeric::SensitivityError),
    /// The eigenvalues of A cannot be computed (the iteration failed).
    #[error("the eigenvalues of A cannot be computed: check the model's parameters")]
    Eigenvalues(#[source] model_dsl::numeric::NumericError),
    /// exp(A·h) overflowed.
    #[error("the matrix exponential of A·h is not finite{}", exponential_hint(*.norm_h))]
    ExponentialNotFinite {
        /// ‖A‖∞·h: how far the fastest dynamics outrun the sample interval h.
        norm_h: f64,
    },
    /// The free response from one coordinate overflowed.
    #[error("the free response from {coordinate} is not finite{}", unstable_hint(*.max_re))]
    FreeResponseNotFinite {
        /// The perturbed coordinate.
        coordinate: String,
        /// The largest real part of A's eigenvalues.
        max_re: f64,
    },
    /// The response to an excitation case overflowed.
    #[error("the {case} response is not finite{}", unstable_hint(*.max_re))]
    CaseNotFinite {
        /// The case's name.
        case: &'static str,
        /// The largest real part of A's eigenvalues.
        max_re: f64,
    },
    /// jωI − A is singular at a grid frequency.
    #[error("jωI − A is singular on the frequency grid{}", frf_hint(*.undamped_hz, *.spread))]
    FrfSingular {
        /// The frequency of an undamped mode inside the grid's range, if there is one.
        undamped_hz: Option<f64>,
        /// The ratio of A's largest to smallest nonzero |entry|.
        spread: f64,
    },
}

/// A hint that is true: said only when the numbers show it.
fn exponential_hint(norm_h: f64) -> String {
    if norm_h > 1e3 {
        format!(
            " (‖A‖∞·h = {}: the model's fastest dynamics are far faster than the \
             sample interval; a parameter far out of scale?)",
            Style::ExactScientific.of(norm_h)
        )
    } else {
        String::new()
    }
}

fn unstable_hint(max_re: f64) -> String {
    if max_re > 0.0 {
        format!(
            " (the model is unstable: max Re λ = {} 1/s)",
            Style::Fixed(4).of(max_re)
        )
    } else {
        String::new()
    }
}

fn frf_hint(undamped_hz: Option<f64>, spread: f64) -> String {
    match undamped_hz {
        Some(f) => format!(
            " (an undamped mode at {} Hz lies in the grid's range)",
            Style::Fixed(4).of(f)
        ),
        None if spread > 1e12 => format!(
            " (A's nonzero entries span a factor {}: numerically singular; a \
             parameter far out of scale?)",
            Style::ExactScientific.of(spread)
        ),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::NumericError;

    #[test]
    fn hints_only_when_true() {
        let damped = NumericError::FrfSingular {
            undamped_hz: None,
            spread: 10.0,
        };
        assert_eq!(
            damped.to_string(),
            "jωI − A is singular on the frequency grid"
        );
        let undamped = NumericError::FrfSingular {
            undamped_hz: Some(1.5),
            spread: 10.0,
        };
        assert!(
            undamped
                .to_string()
                .contains("an undamped mode at 1.5000 Hz")
        );
        let stable = NumericError::CaseNotFinite {
            case: "pulse",
            max_re: -2.0,
        };
        assert!(!stable.to_string().contains("unstable"), "{stable}");
        let unstable = NumericError::FreeResponseNotFinite {
            coordinate: "x".into(),
            max_re: 3.0,
        };
        assert!(unstable.to_string().contains("unstable: max Re λ = 3.0000"));
        let scale = NumericError::ExponentialNotFinite { norm_h: 1e147 };
        assert!(scale.to_string().contains("far out of scale"), "{scale}");
    }
}
