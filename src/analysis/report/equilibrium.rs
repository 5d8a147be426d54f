//! The report's section on the static equilibrium (`analyze --equilibrium`): the rest
//! position q* (the static deflections from q = 0), how Newton's method found it
//! (`model_dsl::numeric`), and the study's `[[equilibrium]]` quantities evaluated at
//! q* with the inputs at zero (for the planter: the head's sinkage against `s0`).

use std::fmt::Write;

use model_dsl::OperatingPoint;
use model_dsl::number_style::Style::Display;

use crate::analysis::study::system::System;
use crate::analysis::study::{EquilibriumQuantity, Plan};

/// Why a study's `[[equilibrium]]` expression has no value (the report says so in its row).
#[derive(Debug, thiserror::Error)]
enum QuantityError {
    /// The text is not an expression: the parser's first message.
    #[error("{0}")]
    Parse(String),
    /// A name without a value, or a value that is not finite.
    #[error(transparent)]
    Eval(#[from] model_dsl::EvalError),
}

/// An expression of the model's names at q* (parameters at their values, coordinates at
/// q*, inputs and rates at zero), or why it cannot be evaluated.
fn evaluate(model: &System, point: &OperatingPoint, text: &str) -> Result<f64, QuantityError> {
    let e = model_dsl::parse_expr_str(text).map_err(|e| {
        QuantityError::Parse(
            e.diagnostics
                .first()
                .map_or_else(|| "cannot parse".to_string(), |d| d.message.clone()),
        )
    })?;
    let value = |s: &model_dsl::Symbol| {
        if s.order > 0 || model.ss.inputs.iter().any(|u| **u == *s.name) {
            return Some(0.0);
        }
        let find = |list: &[(String, f64)]| list.iter().find(|(n, _)| **n == *s.name).map(|p| p.1);
        find(&point.coordinates).or_else(|| find(&model.parameters))
    };
    Ok(e.eval(&value)?)
}

fn quantity_row(model: &System, point: &OperatingPoint, q: &EquilibriumQuantity) -> String {
    let show = |r: Result<f64, QuantityError>| match r {
        Ok(x) => Display.format(x),
        Err(why) => format!("cannot be evaluated: {why}"),
    };
    let value = evaluate(model, point, &q.value);
    let (against, ratio) = match &q.against {
        None => (String::new(), String::new()),
        Some(a) => {
            let b = evaluate(model, point, a);
            let ratio = match (&value, &b) {
                (Ok(x), Ok(y)) if *y != 0.0 => Display.format(x / y),
                _ => "–".into(),
            };
            (format!("{} (`{a}`)", show(b)), ratio)
        }
    };
    format!(
        "| {} | `{}` | {} | {} | {against} | {ratio} |",
        q.name,
        q.value,
        show(value),
        q.unit
    )
}

/// The section, numbered `n` (the first: before the modes).
pub fn section(w: &mut String, n: usize, model: &System, plan: &Plan, point: &OperatingPoint) {
    let _ = writeln!(w, "## {n}. Static equilibrium\n");
    let _ = writeln!(
        w,
        "`--equilibrium`: the model is linearized at its rest position q*, where G(q*) = ∂V/∂q − Q = 0 \
         with the inputs at zero, found by Newton's method on the symbolic stiffness from q = 0 in {} \
         steps (‖G(q*)‖∞ = {} against ‖G(0)‖∞ = {}; tolerance {} relative, then on to the rounding \
         floor while the steps shrink). Every result below is \
         about motions from q*; G = 0 there.\n",
        point.iterations,
        Display.format(point.residual.0),
        Display.format(point.residual.1),
        Display.format(model_dsl::numeric::EQUILIBRIUM_TOLERANCE)
    );
    let _ = writeln!(
        w,
        "| coordinate | static deflection q* | unit |\n|---|---:|---|"
    );
    for (name, x) in &point.coordinates {
        let unit = model
            .coordinates
            .iter()
            .position(|c| c == name)
            .map_or_else(String::new, |i| model.unit(i));
        let _ = writeln!(w, "| `{name}` | {} | {unit} |", Display.format(*x));
    }
    if !plan.equilibrium.is_empty() {
        let _ = writeln!(
            w,
            "\nAt q* (the study's `[[equilibrium]]`):\n\n| quantity | expression | at q* | unit | against | ratio |\n|---|---|---:|---|---:|---:|"
        );
        for q in &plan.equilibrium {
            let _ = writeln!(w, "{}", quantity_row(model, point, q));
        }
    }
    let _ = writeln!(w);
}
