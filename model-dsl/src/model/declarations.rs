//! Lowering's declaration stages: every `param`, `coord`, `input`, `force` and `table`
//! declared before any statement is lowered (their order in the file does not matter),
//! the checks on the declarations as a whole, and the unused-name warnings at the end
//! (which `#[allow(unused)]` on a declaration silences for it).

use super::lowerer::{Kind, Lowerer, Table};
use super::{Coord, Input, InputKind, Param, StatedOperatingPoint};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::{ItemKind, ModelAst, Name, Unit};
use proc_macro2::Span;
use std::collections::HashMap;

/// The declarations of a model, in file order.
pub(super) struct Declarations<'a> {
    pub params: Vec<Param>,
    pub coords: Vec<Coord>,
    pub inputs: Vec<Input>,
    /// `force F on x`: the index of `F` among the inputs, and `x` as written.
    pub force_targets: Vec<(usize, &'a Name)>,
}

fn unit_text(u: &Option<Unit>) -> String {
    u.as_ref().map(|u| u.text.clone()).unwrap_or_default()
}

/// `model NAME;`: the generated module's name, so a name Rust has no identifier for
/// (`self`) or a raw identifier is refused at its token. Keywords are fine: the module is
/// `r#gen`.
pub(super) fn check_model_name(lw: &mut Lowerer<'_>, name: &Name) {
    let s = name.as_str().to_owned();
    let message = if crate::names::RESERVED_NAMES.contains(&s.as_str()) {
        format!(
            "`{s}` is not an identifier in Rust (not even as `r#{s}`) and cannot name the model; rename it"
        )
    } else if let Some(plain) = s.strip_prefix("r#") {
        format!("a model name cannot be a raw identifier; rename `{s}` (e.g. `{plain}_`)")
    } else {
        return;
    };
    lw.errors.push(Diagnostic::error(name.span(), message));
}

/// Declares every name of the model in `lw`, collecting the declarations.
pub(super) fn declare_all<'a>(lw: &mut Lowerer<'a>, ast: &'a ModelAst) -> Declarations<'a> {
    let mut decls = Declarations {
        params: Vec::new(),
        coords: Vec::new(),
        inputs: Vec::new(),
        force_targets: Vec::new(),
    };
    // About one name per item: grown one insert at a time, the maps rehash every name
    // at each doubling.
    lw.reserve(ast.items.len());
    for item in &ast.items {
        if item.allow_unused.is_some() {
            allow_unused(lw, &item.kind);
        }
        let doc = item.doc.join("\n");
        match &item.kind {
            ItemKind::Param { name, value, unit } => {
                let value = match lw.constant(value) {
                    Ok(v) => v,
                    Err(d) => {
                        lw.errors.push(d);
                        f64::NAN
                    }
                };
                lw.declare(name, Kind::Param, decls.params.len());
                decls.params.push(Param {
                    name: name.as_str().to_owned(),
                    value,
                    unit: unit_text(unit),
                    doc,
                    span: name.span(),
                });
            }
            ItemKind::Coord { name, unit } => {
                lw.declare(name, Kind::Coord, decls.coords.len());
                lw.coords.push(name.as_str().to_owned());
                decls.coords.push(Coord {
                    name: name.as_str().to_owned(),
                    unit: unit_text(unit),
                    doc,
                    span: name.span(),
                });
            }
            ItemKind::Input { name, unit } | ItemKind::Force { name, unit, .. } => {
                let kind = if matches!(item.kind, ItemKind::Input { .. }) {
                    InputKind::Displacement
                } else {
                    InputKind::Force
                };
                if let ItemKind::Force { on: Some(on), .. } = &item.kind {
                    decls.force_targets.push((decls.inputs.len(), on));
                }
                lw.declare(name, Kind::Input, decls.inputs.len());
                lw.inputs.push(name.as_str().to_owned());
                decls.inputs.push(Input {
                    name: name.as_str().to_owned(),
                    unit: unit_text(unit),
                    doc,
                    kind,
                    span: name.span(),
                });
            }
            ItemKind::Table {
                name,
                columns,
                rows,
                lets,
            } => declare_table(lw, name, columns, rows, lets),
            _ => {}
        }
    }
    decls
}

/// `#[allow(unused)]` on a declaration: its name counts as used, which silences its
/// never-used warning (`used` serves that warning only) and nothing else.
fn allow_unused(lw: &mut Lowerer<'_>, kind: &ItemKind) {
    let name = match kind {
        ItemKind::Param { name, .. }
        | ItemKind::Coord { name, .. }
        | ItemKind::Input { name, .. }
        | ItemKind::Force { name, .. }
        | ItemKind::Table { name, .. } => name,
        ItemKind::Let(l) => &l.name,
        // The parser accepts the attribute on declarations only.
        ItemKind::Energy { .. }
        | ItemKind::GeneralizedForce { .. }
        | ItemKind::OperatingPoint { .. } => return,
    };
    lw.used.insert(name.as_str().to_owned());
}

/// Declares a table, reporting a column (or table `let`) named twice.
fn declare_table<'a>(
    lw: &mut Lowerer<'a>,
    name: &Name,
    columns: &'a [Name],
    rows: &'a [crate::syntax::ast::Row],
    lets: &'a [crate::syntax::ast::Let],
) {
    lw.declare(name, Kind::Table, lw.tables.len());
    // Keyed by the NFKC form: `ﬁ` after `fi` is the same column.
    let mut seen: HashMap<String, (String, Span)> = HashMap::new();
    for c in columns.iter().chain(lets.iter().map(|l| &l.name)) {
        let s = c.as_str().to_owned();
        let key = crate::names::collision_key(&s);
        if let Some((first, span)) = seen.get(&key) {
            let message = if *first == s {
                format!("duplicate column `{s}` in table `{name}`")
            } else {
                format!(
                    "columns `{s}` and `{first}` of table `{name}` are one name under Unicode \
                     compatibility normalization (NFKC); rename one"
                )
            };
            lw.errors
                .push(Diagnostic::error(c.span(), message).note("first defined here", Some(*span)));
            continue;
        }
        seen.insert(key, (s, c.span()));
    }
    lw.tables.push(Table {
        columns,
        rows,
        lets,
        lowered: None,
    });
}

/// The checks on the declarations as a whole: at least one coordinate, and no table
/// column named like a model name (a row cell and a column would read alike).
pub(super) fn check(lw: &mut Lowerer<'_>, decls: &Declarations<'_>) {
    if decls.coords.is_empty() {
        lw.errors.push(Diagnostic::whole_model(
            "the model declares no coordinates; add `coord NAME [UNIT];`",
        ));
    }
    let mut errors = Vec::new();
    for t in &lw.tables {
        for c in t.columns.iter().chain(t.lets.iter().map(|l| &l.name)) {
            if let Some((declared, d)) = lw.same_name(c.as_str()) {
                let same = if *c == declared {
                    String::new()
                } else {
                    format!(" (`{declared}`, under NFKC)")
                };
                errors.push(
                    Diagnostic::error(
                        c.span(),
                        format!("column `{c}` has the name of a {}{same}", d.kind.noun()),
                    )
                    .note("declared here", Some(d.span)),
                );
            }
        }
    }
    lw.errors.extend(errors);
}

/// `operating_point zero;`, stated at most once, with a `///` doc comment saying why: the
/// only point a model can state is `zero` (q = 0); the static equilibrium is a command's
/// `--equilibrium`, not a declaration.
pub(super) fn operating_point(
    lw: &mut Lowerer<'_>,
    ast: &ModelAst,
) -> Option<StatedOperatingPoint> {
    let (mut stated, mut first) = (None, None::<Span>);
    for item in &ast.items {
        let ItemKind::OperatingPoint { keyword, point } = &item.kind else {
            continue;
        };
        if let Some(first) = first {
            lw.errors.push(
                Diagnostic::error(keyword.span(), "the operating point is stated twice")
                    .to(point.span())
                    .note("first stated here", Some(first)),
            );
            continue;
        }
        first = Some(keyword.span());
        if *point != "zero" {
            lw.errors.push(Diagnostic::error(
                point.span(),
                format!(
                    "unknown operating point `{point}`: a model states `operating_point zero;` (q = 0, chosen on purpose); the static equilibrium q* is the commands' `--equilibrium`"
                ),
            ));
            continue;
        }
        let reason = item.doc.join("\n").trim().to_string();
        if reason.is_empty() {
            lw.errors.push(
                Diagnostic::error(
                    keyword.span(),
                    "say why q = 0 is the operating point: a `///` doc comment before `operating_point zero;`",
                )
                .to(point.span()),
            );
            continue;
        }
        stated = Some(StatedOperatingPoint {
            reason,
            span: keyword.span(),
        });
    }
    stated
}

/// At most this many unused names are warned about one by one; the rest are counted in
/// one more warning (700 000 unused parameters are one screen, not 140 MB of warnings).
const MAX_UNUSED_WARNINGS: usize = 100;

/// A warning for every declared name never used, in file order (the first
/// `MAX_UNUSED_WARNINGS`, then one that counts the others).
pub(super) fn unused_warnings(lw: &Lowerer<'_>) -> Vec<Diagnostic> {
    let mut unused: Vec<_> = lw
        .decls
        .iter()
        .filter(|(name, _)| !lw.used.contains(*name))
        .collect();
    unused.sort_by_cached_key(|(_, d)| {
        let start = d.span.start();
        (start.line, start.column)
    });
    let more = unused.len().saturating_sub(MAX_UNUSED_WARNINGS);
    let mut warnings: Vec<Diagnostic> = unused
        .iter()
        .take(MAX_UNUSED_WARNINGS)
        .map(|(name, d)| {
            Diagnostic::warning(d.span, format!("{} `{name}` is never used", d.kind.noun()))
        })
        .collect();
    if let Some((name, d)) = unused.get(MAX_UNUSED_WARNINGS) {
        warnings.push(Diagnostic::warning(
            d.span,
            format!("{more} more declared names are never used, from `{name}` on"),
        ));
    }
    warnings
}
