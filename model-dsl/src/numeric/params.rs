//! Parameter files (`--params FILE`): a flat TOML table (`m1 = 1400`) or a JSON object
//! (`{"m1": 1400}`) of parameter name → finite number. Every error is rendered rustc-style
//! at the file's line and column: syntax errors, non-numbers, non-finite numbers, names
//! the model does not have, and an empty file (a file that overrides nothing is the wrong
//! file, or a mistake: without overrides, leave `--params` out).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use crate::diagnostic::{Diagnostic, Error, SourceFile, TextPos};
use crate::model::Model;
use crate::model::ParamValues;

/// A parameter file's values and where each name is written.
#[derive(Clone, Debug)]
pub struct ParamFile {
    /// The values by name.
    pub values: ParamValues,
    /// The place of each name in the file.
    pub places: BTreeMap<String, TextPos>,
    /// The file, for rendering.
    pub file: Arc<SourceFile>,
}

impl ParamFile {
    /// Reads and parses a parameter file.
    pub fn read(path: &Path) -> Result<ParamFile, Error> {
        let text = crate::input::read_text(path, "parameter file")?;
        ParamFile::parse(&text, &path.display().to_string())
    }

    /// Parses a parameter file's text; `origin` names it in messages.
    pub(crate) fn parse(text: &str, origin: &str) -> Result<ParamFile, Error> {
        let file = Arc::new(SourceFile::new(origin, text));
        let at = |pos: TextPos, msg: String| {
            Error::single(Diagnostic::error_at(pos, msg)).with_file(file.clone())
        };
        let mut pf = ParamFile {
            values: ParamValues::new(),
            places: BTreeMap::new(),
            file: file.clone(),
        };
        if text.trim_start().starts_with('{') {
            pf.parse_json(text, &at)?;
        } else {
            pf.parse_toml(text, &at)?;
        }
        if pf.values.is_empty() {
            let end = TextPos::of_range(text, text.len()..text.len());
            return Err(at(
                end,
                "the parameter file sets no parameter; expected `name = number` lines (TOML) \
                 or {\"name\": number} (JSON); without overrides, leave out `--params`"
                    .into(),
            ));
        }
        Ok(pf)
    }

    fn insert(
        &mut self,
        name: String,
        value: Option<f64>,
        shown: &dyn std::fmt::Display,
        pos: TextPos,
        at: &dyn Fn(TextPos, String) -> Error,
    ) -> Result<(), Error> {
        let Some(x) = value else {
            return Err(at(
                pos,
                format!("parameter `{name}` must be a number, found `{shown}`"),
            ));
        };
        if !x.is_finite() {
            return Err(at(
                pos,
                format!("parameter `{name}` must be a finite number, found {x}"),
            ));
        }
        self.values.insert(name.clone(), x);
        self.places.insert(name, pos);
        Ok(())
    }

    fn parse_toml(
        &mut self,
        text: &str,
        at: &dyn Fn(TextPos, String) -> Error,
    ) -> Result<(), Error> {
        type Table = BTreeMap<toml::Spanned<String>, toml::Spanned<toml::Value>>;
        let map: Table = toml::from_str(text).map_err(|e| {
            let pos = TextPos::of_range(text, e.span().unwrap_or(0..0));
            at(
                pos,
                format!("invalid TOML parameter file: {}", e.message().trim_end()),
            )
        })?;
        for (k, v) in map {
            // `symdyn calibrate`'s note on the values, not a value.
            if k.get_ref() == "calibration" && v.get_ref().is_table() {
                continue;
            }
            let pos = TextPos::of_range(text, k.span());
            let x = match v.get_ref() {
                toml::Value::Float(x) => Some(*x),
                toml::Value::Integer(i) => Some(*i as f64),
                _ => None,
            };
            self.insert(k.into_inner(), x, v.get_ref(), pos, at)?;
        }
        Ok(())
    }

    fn parse_json(
        &mut self,
        text: &str,
        at: &dyn Fn(TextPos, String) -> Error,
    ) -> Result<(), Error> {
        let map: BTreeMap<String, serde_json::Value> = serde_json::from_str(text).map_err(|e| {
            let pos = TextPos {
                line: e.line().max(1),
                column: e.column().saturating_sub(1),
                width: 1,
            };
            at(
                pos,
                format!("invalid JSON parameter file: {}", json_message(&e)),
            )
        })?;
        for (k, v) in map {
            let pos = json_key_place(text, &k);
            self.insert(k, v.as_f64(), &v, pos, at)?;
        }
        Ok(())
    }

    /// Every name must be a parameter of `model`.
    pub fn check_names(&self, model: &Model) -> Result<(), Error> {
        for (name, pos) in &self.places {
            if model.params.iter().any(|p| &p.name == name) {
                continue;
            }
            let mut names: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
            let more = names.len() > 40;
            names.truncate(40);
            let list = format!("{}{}", names.join(", "), if more { ", …" } else { "" });
            let d = Diagnostic::error_at(
                *pos,
                format!(
                    "unknown parameter `{name}`: model `{}` has no such parameter",
                    model.name
                ),
            )
            .note(format!("expected one of: {list}"), None);
            return Err(Error::single(d).with_file(self.file.clone()));
        }
        Ok(())
    }
}

/// serde_json's message without its " at line L column C" tail (the place is shown).
fn json_message(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// The place of key `"name"` in a JSON object's text (serde_json keeps no spans); the
/// start of the file if it is written with escapes.
fn json_key_place(text: &str, name: &str) -> TextPos {
    let quoted = format!("\"{name}\"");
    let mut from = 0;
    while let Some(i) = text[from..].find(&quoted) {
        let start = from + i;
        let end = start + quoted.len();
        if text[end..].trim_start().starts_with(':') {
            return TextPos::of_range(text, start..end);
        }
        from = end;
    }
    TextPos::of_range(text, 0..0)
}

#[cfg(test)]
mod tests {
    //! `--params FILE`: TOML or JSON, name → number.

    use super::ParamFile;
    use crate::diagnostic::Error;
    use crate::model::ParamValues;

    fn parse_param_values(text: &str, origin: &str) -> Result<ParamValues, Error> {
        Ok(ParamFile::parse(text, origin)?.values)
    }

    #[test]
    fn toml_and_json_parameter_files() {
        let t = parse_param_values(
            "# stiffer tyres\nkwf = 31_000\nkwr = 4.5e4 # rear\nn = 1\n",
            "p.toml",
        )
        .unwrap();
        assert_eq!(t["kwf"], 31000.0);
        assert_eq!(t["kwr"], 45000.0);
        assert_eq!(t["n"], 1.0);
        let j = parse_param_values(r#"{"kwf": 31000, "n": 0.75}"#, "p.json").unwrap();
        assert_eq!(j["kwf"], 31000.0);
        assert_eq!(j["n"], 0.75);
    }

    #[test]
    fn bad_parameter_files_are_errors() {
        let err = |text: &str| parse_param_values(text, "p").unwrap_err().to_string();
        assert!(
            err("kwf = \"stiff\"\n")
                .contains("parameter `kwf` must be a number, found `\"stiff\"`")
        );
        assert!(err("kwf = true\n").contains("must be a number"));
        assert!(err("kwf 31000\n").contains("invalid TOML parameter file"));
        assert!(err(r#"{"kwf": "x"}"#).contains("parameter `kwf` must be a number"));
        assert!(err("{ nope").contains("invalid JSON parameter file"));
    }
}
