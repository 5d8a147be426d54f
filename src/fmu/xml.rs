//! `modelDescription.xml` (FMI 2.0 or 3.0) of a derived model: every parameter tunable with its
//! unit and description (at the static equilibrium, those holding q* are
//! `calculatedParameter`s: the FMU solves them again when a parameter changes), the inputs, the outputs y = [q ; q̇], the states
//! x = [q ; q̇ − M⁻¹E1 u] of symdyn's state space and their derivatives, in the value
//! reference layout of the shim (`shim.rs`): parameters, inputs, outputs, states,
//! derivatives. The variables' indices (1-based, in file order) are their value
//! references + 1; FMI 3.0 adds the independent variable `time` after them. The outputs'
//! and derivatives' `dependencies` are the structural nonzeros of C, D and A, B
//! ([`Sparsity`]); the states carry their nominal values. The bytes depend only on the
//! model, the values, the version and the GUID.

use super::FmiVersion;
use super::structure::Sparsity;
use model_dsl::embed;
use model_dsl::{Derivation, ParamValues};
use std::collections::BTreeSet;
use std::fmt::Write;

/// The first value reference of each kind of variable (the shim's `VR_*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of parameters (they start at 0).
    pub parameters: usize,
    /// First input.
    pub inputs: usize,
    /// First output.
    pub outputs: usize,
    /// First state.
    pub states: usize,
    /// First derivative.
    pub derivatives: usize,
    /// One past the last.
    pub end: usize,
}

impl Layout {
    /// The layout for `p` parameters, `m` inputs and `ns` states.
    pub fn new(p: usize, m: usize, ns: usize) -> Layout {
        Layout {
            parameters: p,
            inputs: p,
            outputs: p + m,
            states: p + m + ns,
            derivatives: p + m + 2 * ns,
            end: p + m + 3 * ns,
        }
    }
}

/// One scalar variable of the description.
struct Variable {
    name: String,
    description: String,
    causality: &'static str,
    variability: &'static str,
    initial: Option<&'static str>,
    unit: String,
    start: Option<f64>,
    derivative_of: Option<usize>,
    nominal: Option<f64>,
}

/// What the description says about one FMU.
pub struct Description<'a> {
    /// The model and its linearization.
    pub derivation: &'a Derivation,
    /// Every parameter's value (defaults merged with the parameter file).
    pub values: &'a ParamValues,
    /// The GUID, `{…}` (FMI 3.0's instantiationToken).
    pub guid: &'a str,
    /// The FMI version.
    pub version: FmiVersion,
    /// Which entries of A, B, C, D can be nonzero.
    pub sparsity: &'a Sparsity,
    /// The states' nominal values.
    pub nominals: &'a [f64],
}

/// How co-simulation steps, as the description and the CLI's help say it.
pub const CO_SIMULATION_STEP: &str = "Co-Simulation steps with the exact zero-order-hold \
discretization of the state space, x+ = Phi x + Gamma u with [Phi Gamma; 0 I] = \
exp([A B; 0 0] h), the inputs held at their values at the start of each communication \
step; Phi and Gamma are recomputed when h or a parameter changes. Model Exchange gives \
dx/dt = A x + B u to the importer's integrator. The state is symdyn's, \
x = [q; dq/dt - inv(M) E1 u], so the rates of the inputs are never needed.";

/// What the description adds for a model with base motion (E2 ≠ 0).
pub const BASE_MOTION_RATES: &str = "Base motion: the kinetic energy holds the rate of an \
input, and the state is x = [q - P u; dq/dt - P du/dt - F u] with P = inv(M) E2 and \
F = inv(M) (E1 - C P); dx/dt needs u only, but the outputs dq/dt need the input rates: \
each input u has a second input der(u), its rate, which the importer sets like any input \
(y = C x + D u + D1 du/dt). Co-Simulation reads der(u) when it computes the outputs.";

/// The FMU's name of the rate of input `u` (base motion): `der(u)`.
pub(crate) fn rate_name(u: &str) -> String {
    format!("der({u})")
}

/// The unit of the `k`-th time derivative of a quantity in `unit` (`m` → `m/s`).
fn rate_unit(unit: &str, k: u32) -> String {
    let per = if k == 1 {
        "s".to_string()
    } else {
        format!("s^{k}")
    };
    match unit {
        "" | "1" => format!("1/{per}"),
        u if u.contains('/') || u.contains('*') => format!("({u})/{per}"),
        u => format!("{u}/{per}"),
    }
}

/// A unit attribute: none for a dimensionless quantity.
fn unit(u: &str) -> String {
    if u == "1" {
        String::new()
    } else {
        u.to_string()
    }
}

/// One line of a doc comment (blanks collapsed) or the name.
fn one_line(doc: &str, or: &str) -> String {
    let text = embed::one_line(doc)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    if text.is_empty() {
        or.to_string()
    } else {
        text
    }
}

fn variables(d: &Description) -> Vec<Variable> {
    let model = &d.derivation.model;
    let mut vars = Vec::new();
    let point = d.derivation.operating_point.as_ref();
    let held = |name: &str| point.is_some_and(|o| o.parameters.iter().any(|h| h == name));
    for p in &model.params {
        // q*, which the FMU solves again from the others: calculated, no start value.
        let (causality, initial, start) = if held(&p.name) {
            ("calculatedParameter", "calculated", None)
        } else {
            let start = d.values.get(&p.name).copied().unwrap_or(p.value);
            ("parameter", "exact", Some(start))
        };
        vars.push(Variable {
            name: p.name.clone(),
            description: one_line(&p.doc, &p.name),
            causality,
            variability: "tunable",
            initial: Some(initial),
            unit: unit(&p.unit),
            start,
            derivative_of: None,
            nominal: None,
        });
    }
    for u in &model.inputs {
        vars.push(Variable {
            name: u.name.clone(),
            description: one_line(&u.doc, &u.name),
            causality: "input",
            variability: "continuous",
            initial: None,
            unit: unit(&u.unit),
            start: Some(0.0),
            derivative_of: None,
            nominal: None,
        });
    }
    if d.derivation.lin.input_mass.nnz() > 0 {
        let first_input = vars.len() - model.inputs.len();
        for (k, u) in model.inputs.iter().enumerate() {
            vars.push(Variable {
                name: rate_name(&u.name),
                description: format!("rate of {}", one_line(&u.doc, &u.name)),
                causality: "input",
                variability: "continuous",
                initial: None,
                unit: rate_unit(&u.unit, 1),
                start: Some(0.0),
                derivative_of: Some(first_input + k + 1),
                nominal: None,
            });
        }
    }
    let coords = &model.coords;
    // y = [q ; q̇]: (name, description, the coordinate's unit, order of the derivative).
    let outputs = coords
        .iter()
        .map(|c| (c.name.clone(), one_line(&c.doc, &c.name), unit(&c.unit), 0))
        .chain(coords.iter().map(|c| {
            let doc = format!("rate of {}", one_line(&c.doc, &c.name));
            (format!("dot({})", c.name), doc, unit(&c.unit), 1)
        }))
        .collect::<Vec<_>>();
    let unit_of = |u: &str, order: u32| {
        if order == 0 {
            u.to_string()
        } else {
            rate_unit(u, order)
        }
    };
    for (name, description, u, order) in &outputs {
        vars.push(Variable {
            name: name.clone(),
            description: description.clone(),
            causality: "output",
            variability: "continuous",
            initial: Some("calculated"),
            unit: unit_of(u, *order),
            start: None,
            derivative_of: None,
            nominal: None,
        });
    }
    let n = coords.len();
    for (i, (name, description, u, order)) in outputs.iter().enumerate() {
        let description = if d.derivation.lin.input_mass.nnz() > 0 {
            let (c, minus) = if i < n {
                (i, "(P u)")
            } else {
                (i - n, "(P du/dt + F u)")
            };
            format!("state: {description} minus {minus}[{}]", coords[c].name)
        } else if i < n {
            format!("state: {description}")
        } else {
            format!(
                "state: {description} minus (inv(M) E1 u)[{}]",
                coords[i - n].name
            )
        };
        vars.push(Variable {
            name: format!("x[{name}]"),
            description,
            causality: "local",
            variability: "continuous",
            initial: Some("exact"),
            unit: unit_of(u, *order),
            start: Some(0.0),
            derivative_of: None,
            nominal: d.nominals.get(i).copied(),
        });
    }
    let first_state = vars.len() - 2 * n;
    for (i, (name, _, u, order)) in outputs.iter().enumerate() {
        vars.push(Variable {
            name: format!("der(x[{name}])"),
            description: format!("time derivative of x[{name}]"),
            causality: "local",
            variability: "continuous",
            initial: Some("calculated"),
            unit: unit_of(u, order + 1),
            start: None,
            derivative_of: Some(first_state + i + 1),
            nominal: None,
        });
    }
    vars
}

/// An attribute value: model text on one line, markup escaped, no control character
/// (which XML 1.0 does not allow).
fn attr(s: &str) -> String {
    embed::xml(s)
}

/// The `modelDescription.xml` text.
pub fn model_description(d: &Description) -> String {
    let vars = variables(d);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    match d.version {
        FmiVersion::Fmi2 => fmi2_header(&mut x, d),
        FmiVersion::Fmi3 => fmi3_header(&mut x, d),
    }
    let units: BTreeSet<&str> = vars
        .iter()
        .map(|v| v.unit.as_str())
        .filter(|u| !u.is_empty())
        .collect();
    if !units.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in &units {
            let _ = writeln!(x, "    <Unit name=\"{}\"/>", attr(u));
        }
        x.push_str("  </UnitDefinitions>\n");
    }
    x.push_str(
        "  <LogCategories>\n    <Category name=\"logStatusError\" description=\"errors (always logged)\"/>\n    <Category name=\"logAll\" description=\"everything else (with logging on)\"/>\n  </LogCategories>\n",
    );
    x.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        match d.version {
            FmiVersion::Fmi2 => write_variable(&mut x, i, v),
            FmiVersion::Fmi3 => write_float64(&mut x, i, v),
        }
    }
    if d.version == FmiVersion::Fmi3 {
        let _ = writeln!(
            x,
            "    <Float64 name=\"time\" valueReference=\"{}\" description=\"time\" \
             causality=\"independent\" variability=\"continuous\"/>",
            vars.len()
        );
    }
    x.push_str("  </ModelVariables>\n");
    write_structure(&mut x, d, &vars);
    x.push_str("</fmiModelDescription>\n");
    x
}

/// The model's description and how the FMU steps; with base motion, its rate inputs.
fn step_description(d: &Description, description: &str) -> String {
    if d.derivation.lin.input_mass.nnz() > 0 {
        format!("{description} {CO_SIMULATION_STEP} {BASE_MOTION_RATES}")
    } else {
        format!("{description} {CO_SIMULATION_STEP}")
    }
}

fn fmi2_header(x: &mut String, d: &Description) {
    let id = &d.derivation.model.name;
    let description = one_line(&d.derivation.model.doc.join(" "), id);
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" \
         description=\"{}\" generationTool=\"symdyn {}\" \
         variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        attr(id),
        attr(d.guid),
        attr(&step_description(d, &description)),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{}\" completedIntegratorStepNotNeeded=\"true\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
         canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>",
        attr(id)
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" \
         canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" \
         canRunAsynchronuously=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"true\"/>",
        attr(id)
    );
}

fn fmi3_header(x: &mut String, d: &Description) {
    let id = &d.derivation.model.name;
    let description = one_line(&d.derivation.model.doc.join(" "), id);
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" \
         description=\"{}\" generationTool=\"symdyn {}\" variableNamingConvention=\"flat\">",
        attr(id),
        attr(d.guid),
        attr(&step_description(d, &description)),
        env!("CARGO_PKG_VERSION"),
    );
    let capabilities = "canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" \
                        providesDirectionalDerivatives=\"true\" \
                        providesAdjointDerivatives=\"true\"";
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{}\" needsCompletedIntegratorStep=\"false\" \
         {capabilities}/>",
        attr(id)
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" \
         {capabilities} hasEventMode=\"false\"/>",
        attr(id)
    );
}

fn write_variable(x: &mut String, index: usize, v: &Variable) {
    let _ = write!(
        x,
        "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{index}\" \
         description=\"{}\" causality=\"{}\" variability=\"{}\"",
        index + 1,
        attr(&v.name),
        attr(&v.description),
        v.causality,
        v.variability,
    );
    if let Some(initial) = v.initial {
        let _ = write!(x, " initial=\"{initial}\"");
    }
    x.push_str(">\n      <Real");
    write_numbers(x, v, v.derivative_of);
    x.push_str("/>\n    </ScalarVariable>\n");
}

/// A variable of FMI 3.0: `<Float64 …/>`, `derivative` a value reference.
fn write_float64(x: &mut String, vr: usize, v: &Variable) {
    let _ = write!(
        x,
        "    <Float64 name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{}\" \
         variability=\"{}\"",
        attr(&v.name),
        attr(&v.description),
        v.causality,
        v.variability,
    );
    if let Some(initial) = v.initial {
        let _ = write!(x, " initial=\"{initial}\"");
    }
    write_numbers(x, v, v.derivative_of.map(|index| index - 1));
    x.push_str("/>\n");
}

/// unit, nominal, start and derivative (as `derivative` refers to it in the version).
fn write_numbers(x: &mut String, v: &Variable, derivative: Option<usize>) {
    if !v.unit.is_empty() {
        let _ = write!(x, " unit=\"{}\"", attr(&v.unit));
    }
    if let Some(nominal) = v.nominal {
        let _ = write!(x, " nominal=\"{nominal:?}\"");
    }
    if let Some(start) = v.start {
        let _ = write!(x, " start=\"{start:?}\"");
    }
    if let Some(of) = derivative {
        let _ = write!(x, " derivative=\"{of}\"");
    }
}

/// The value references of the knowns (inputs, states) the variable at value reference
/// `vr` depends on, if it is an output or a derivative: the structural nonzeros of its
/// row of [C D] or [A B].
fn dependencies(d: &Description, vr: usize) -> Option<Vec<usize>> {
    // The FMU's inputs: the model's, and with base motion their rates.
    let (p, m) = (d.derivation.model.params.len(), d.sparsity.b.cols);
    let l = Layout::new(p, m, d.derivation.model.coords.len() * 2);
    let s = d.sparsity;
    let (states, inputs, row) = if (l.outputs..l.states).contains(&vr) {
        (&s.c, &s.d, vr - l.outputs)
    } else if (l.derivatives..l.end).contains(&vr) {
        (&s.a, &s.b, vr - l.derivatives)
    } else {
        return None;
    };
    let on_inputs = (0..m).filter(|&j| inputs.get(row, j)).map(|j| l.inputs + j);
    let on_states = (0..states.cols)
        .filter(|&j| states.get(row, j))
        .map(|j| l.states + j);
    Some(on_inputs.chain(on_states).collect())
}

/// Outputs, derivatives, and the initial unknowns (outputs, derivatives and the
/// calculated parameters holding q*, all calculated; the states start exact), by 1-based
/// index in file order (FMI 2.0) or by value reference (FMI 3.0); the outputs and
/// derivatives with their [`dependencies`].
fn write_structure(x: &mut String, d: &Description, vars: &[Variable]) {
    let indices = |pred: &dyn Fn(&Variable) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i)
            .collect()
    };
    let outputs = indices(&|v| v.causality == "output");
    // The states' derivatives (an input's rate, `der(u)`, is an input).
    let derivatives = indices(&|v| v.derivative_of.is_some() && v.causality != "input");
    let initial = indices(&|v| {
        let kind = v.causality == "output"
            || v.causality == "calculatedParameter"
            || v.derivative_of.is_some();
        kind && v.initial == Some("calculated")
    });
    let listed = |list: &[usize], base: usize| {
        list.iter()
            .map(|i| (i + base).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    x.push_str("  <ModelStructure>\n");
    for (tag, list, with_dependencies) in [
        ("Outputs", &outputs, true),
        ("Derivatives", &derivatives, true),
        ("InitialUnknowns", &initial, false),
    ] {
        if list.is_empty() {
            continue;
        }
        let (base, open, element, close) = match d.version {
            FmiVersion::Fmi2 => (
                1,
                format!("    <{tag}>\n"),
                "      <Unknown index",
                format!("    </{tag}>\n"),
            ),
            FmiVersion::Fmi3 => {
                let element = match tag {
                    "Outputs" => "    <Output valueReference",
                    "Derivatives" => "    <ContinuousStateDerivative valueReference",
                    _ => "    <InitialUnknown valueReference",
                };
                (0, String::new(), element, String::new())
            }
        };
        x.push_str(&open);
        for &i in list {
            let _ = write!(x, "{element}=\"{}\"", i + base);
            if let Some(deps) = dependencies(d, i).filter(|_| with_dependencies) {
                let _ = write!(x, " dependencies=\"{}\"", listed(&deps, base));
            }
            x.push_str("/>\n");
        }
        x.push_str(&close);
    }
    x.push_str("  </ModelStructure>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quarter_car() -> Derivation {
        let root = env!("CARGO_MANIFEST_DIR");
        model_dsl::derive_file(std::path::Path::new(&format!(
            "{root}/models/quarter_car.sdm"
        )))
        .unwrap()
    }

    /// The quarter car's description in `version`, nominal values 1e-3, 1e-2, ….
    fn quarter_car_description(version: FmiVersion) -> String {
        let der = quarter_car();
        let values = der.param_values(&ParamValues::new()).unwrap();
        model_description(&Description {
            derivation: &der,
            values: &values,
            guid: "{00000000-0000-0000-0000-000000000000}",
            version,
            sparsity: &Sparsity::of(&der),
            nominals: &[1e-3, 1e-2, 1e-1, 1.0],
        })
    }

    #[test]
    fn the_quarter_cars_description() {
        insta::assert_snapshot!(quarter_car_description(FmiVersion::Fmi2));
    }

    #[test]
    fn the_quarter_cars_fmi3_description() {
        insta::assert_snapshot!(quarter_car_description(FmiVersion::Fmi3));
    }

    #[test]
    fn indices_follow_the_shims_layout() {
        let der = quarter_car();
        let values = der.param_values(&ParamValues::new()).unwrap();
        let vars = variables(&Description {
            derivation: &der,
            values: &values,
            guid: "{x}",
            version: FmiVersion::Fmi2,
            sparsity: &Sparsity::of(&der),
            nominals: &[],
        });
        let l = Layout::new(7, 1, 4);
        assert_eq!(vars.len(), l.end);
        assert_eq!(vars[l.inputs].causality, "input");
        assert_eq!(vars[l.outputs].name, "zs");
        assert_eq!(vars[l.outputs + 3].name, "dot(zu)");
        assert_eq!(vars[l.states].name, "x[zs]");
        assert_eq!(vars[l.derivatives + 1].derivative_of, Some(l.states + 2));
    }

    /// Base motion (issue 23): each input's rate `der(u)` is an input right after the
    /// inputs, its `derivative` the input's index (FMI 2.0) or value reference (3.0); it is
    /// not a state derivative; the outputs dot(q) depend on it (D1 = [0 ; P]).
    #[test]
    fn a_base_motion_description_has_the_input_rates() {
        let root = env!("CARGO_MANIFEST_DIR");
        let path = format!("{root}/tests/fixtures/base_motion/pendulum_cart.sdm");
        let der = model_dsl::derive_file(std::path::Path::new(&path)).unwrap();
        let values = der.param_values(&ParamValues::new()).unwrap();
        let describe = |version| {
            model_description(&Description {
                derivation: &der,
                values: &values,
                guid: "{x}",
                version,
                sparsity: &Sparsity::of(&der),
                nominals: &[],
            })
        };
        let fmi2 = describe(FmiVersion::Fmi2);
        // 10 parameters (indices 1..=10), ub at 11, der(ub) at 12.
        assert!(
            fmi2.contains(
                "<ScalarVariable name=\"der(ub)\" valueReference=\"11\" description=\"rate of \
                 Base displacement (horizontal).\" causality=\"input\" variability=\"continuous\">\n      \
                 <Real unit=\"m/s\" start=\"0.0\" derivative=\"11\"/>"
            ),
            "{fmi2}"
        );
        // dot(x) (index 15) depends on der(ub) (12).
        assert!(
            fmi2.contains("<Unknown index=\"15\" dependencies=\"11 12 19\"/>"),
            "{fmi2}"
        );
        assert!(
            !fmi2.contains("<Unknown index=\"12\""),
            "der(ub) is no state derivative"
        );
        assert!(fmi2.contains("each input u has a second input der(u)"));
        let fmi3 = describe(FmiVersion::Fmi3);
        assert!(
            fmi3.contains("unit=\"m/s\" start=\"0.0\" derivative=\"10\"/>"),
            "{fmi3}"
        );
        assert!(!fmi3.contains("<ContinuousStateDerivative valueReference=\"11\""));
    }

    #[test]
    fn text_is_escaped_and_units_are_rates() {
        assert_eq!(attr("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(rate_unit("m", 1), "m/s");
        assert_eq!(rate_unit("N*m", 2), "(N*m)/s^2");
        assert_eq!(rate_unit("1", 1), "1/s");
        assert_eq!(one_line("two\n lines", "x"), "two lines");
        assert_eq!(one_line("", "x"), "x");
    }
}
