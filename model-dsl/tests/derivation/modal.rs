//! The printers' stability verdict is the modal module's (one tolerance): an undamped chain,
//! whose eigenvalues come out of the iteration with Re λ of either sign at rounding level,
//! is not called asymptotically stable by `derive` and is marginal for the analysis.

use model_dsl::numeric::{Stability, stability};
use model_dsl::output::{Format, render};
use model_dsl::{Derivation, ParamValues, canned};

fn chain() -> Derivation {
    Derivation::from_model(canned::mass_spring_damper(3)).unwrap()
}

#[test]
fn an_undamped_chain_is_marginal_in_the_printers_and_the_analysis() {
    let der = chain();
    let undamped: ParamValues = (1..=3).map(|i| (format!("c{i}"), 0.0)).collect();
    let eig = der
        .linear_system(&undamped)
        .unwrap()
        .state_space()
        .unwrap()
        .eigenvalues()
        .unwrap();
    let (max_re, verdict) = stability(&eig);
    assert!(max_re.abs() < 1e-9, "{max_re}");
    assert_eq!(verdict, Stability::MarginallyStable);
    let text = render(&der, &undamped, Format::Text).unwrap();
    assert!(text.contains(": not asymptotically stable"), "{text}");
    let md = render(&der, &undamped, Format::Markdown).unwrap();
    assert!(md.contains(": not asymptotically stable."));
}

#[test]
fn a_damped_chain_is_asymptotically_stable_in_both() {
    let der = chain();
    let text = render(&der, &ParamValues::new(), Format::Text).unwrap();
    assert!(text.contains(": asymptotically stable"), "{text}");
    let eig = der
        .linear_system(&ParamValues::new())
        .unwrap()
        .state_space()
        .unwrap()
        .eigenvalues()
        .unwrap();
    assert_eq!(stability(&eig).1, Stability::AsymptoticallyStable);
}
