//! Scene overrides by dotted path (`render.seed=7`, `illumination.sun_zenith=30`,
//! `object.1.translate=[10, 0, 0]`): the CLI's `--set KEY=VALUE` and the Python package's
//! `Scene.replace` both edit the scene's TOML text here, before it is deserialised, so an
//! override is checked exactly as the same value written in the file would be.
//!
//! The edit goes through `toml_edit`, which keeps the file's comments, order and layout: lines
//! that were not overridden keep their numbers, so every later message still points at the
//! right line of the file. A key that the file already holds must keep its type (an integer may
//! become a float, as the file's own floats may be written `30`); a new key is checked by
//! parsing the whole edited scene, and a failure is reported against the `--set` that caused it.

use toml_edit::{DocumentMut, Item, TableLike, Value};

use super::config::SceneSource;
use crate::error::{Error, Result};

/// One override: a dotted path into the scene's tables and the value to put there.
#[derive(Debug, Clone)]
pub struct Override {
    /// `section.key`, `section.N.key` for the N-th (0-based) of an array of tables such as
    /// `[[object]]`, or deeper (`map.0.classes.water`).
    pub path: String,
    pub value: Value,
}

impl Override {
    /// Parse `KEY=VALUE` as given to `--set`: VALUE is a TOML value (`7`, `30.5`, `true`,
    /// `"text"`, `[1, 2, 3]`); anything that is not valid TOML is taken as a string, so
    /// `--set material.0.curves=other.csv` needs no quotes.
    pub fn parse(arg: &str) -> Result<Override> {
        let Some((path, raw)) = arg.split_once('=') else {
            return Err(Error::usage(format!(
                "--set {arg}: expected KEY=VALUE with KEY a dotted path such as render.seed"
            )));
        };
        let (path, raw) = (path.trim(), raw.trim());
        check_path(path).map_err(|m| Error::usage(format!("--set {arg}: {m}")))?;
        let value = raw
            .parse::<Value>()
            .unwrap_or_else(|_| Value::from(raw.to_string()));
        Ok(Override {
            path: path.to_string(),
            value: value.decorated(" ", ""),
        })
    }

    /// How the override is shown in messages (`--set render.seed=7`).
    pub fn shown(&self) -> String {
        format!("--set {}={}", self.path, self.value.to_string().trim())
    }
}

fn check_path(path: &str) -> std::result::Result<(), String> {
    if path.is_empty() || path.split('.').any(str::is_empty) {
        return Err(format!(
            "'{path}' is not a dotted path: expected names separated by single dots, such as render.seed"
        ));
    }
    Ok(())
}

/// Apply `overrides` in order to the scene text `text` (its file `src_name` is named in
/// messages) and return the edited text. Each override is checked in turn; the first that does
/// not fit the scene format is a usage error naming it.
pub fn apply_overrides(
    text: &str,
    src_name: &std::path::Path,
    overrides: &[Override],
) -> Result<String> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let src = SceneSource {
        path: src_name,
        text,
    };
    // The file itself must be valid first: its own errors keep their own lines.
    src.parse()?;
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| Error::parse(src_name, None, e.message().to_string()))?;
    for o in overrides {
        set(&mut doc, o).map_err(|m| Error::usage(format!("{}: {m}", o.shown())))?;
        let edited = doc.to_string();
        let check = SceneSource {
            path: src_name,
            text: &edited,
        };
        if let Err(e) = check.parse() {
            let msg = match e {
                Error::Parse { msg, .. } => msg,
                other => other.to_string(),
            };
            return Err(Error::usage(format!("{}: {msg}", o.shown())));
        }
    }
    Ok(doc.to_string())
}

/// Put one override into `doc`.
fn set(doc: &mut DocumentMut, o: &Override) -> std::result::Result<(), String> {
    let parts: Vec<&str> = o.path.split('.').collect();
    set_in(doc.as_table_mut(), &parts, "", o)
}

/// Set `parts` (a path below `walked`) inside `table`.
fn set_in(
    table: &mut dyn TableLike,
    parts: &[&str],
    walked: &str,
    o: &Override,
) -> std::result::Result<(), String> {
    let (part, rest) = parts.split_first().expect("a checked path has a part");
    let name = if walked.is_empty() {
        part.to_string()
    } else {
        format!("{walked}.{part}")
    };
    if rest.is_empty() {
        return match table.get_mut(part) {
            Some(Item::Value(old)) => {
                check_type(old, &o.value, &o.path)?;
                let decor = old.decor().clone();
                let mut new = o.value.clone();
                *new.decor_mut() = decor;
                *old = new;
                Ok(())
            }
            Some(_) => Err(format!(
                "'{name}' is a table in the scene: expected the path of one of its keys"
            )),
            None => {
                table.insert(part, Item::Value(o.value.clone()));
                Ok(())
            }
        };
    }
    match table.get_mut(part) {
        Some(Item::Table(t)) => set_in(t, rest, &name, o),
        Some(Item::Value(Value::InlineTable(t))) => set_in(t, rest, &name, o),
        Some(Item::ArrayOfTables(array)) => {
            let i = index(rest[0], array.len(), &name)?;
            let t = array.get_mut(i).expect("index checked");
            if rest.len() == 1 {
                return Err(format!(
                    "'{name}.{i}' is a whole table: expected one of its keys, such as {name}.{i}.name"
                ));
            }
            set_in(t, &rest[1..], &format!("{name}.{i}"), o)
        }
        Some(Item::Value(Value::Array(array))) if rest.len() == 1 => {
            let i = index(rest[0], array.len(), &name)?;
            let old = array.get(i).expect("index checked");
            check_type(old, &o.value, &o.path)?;
            let mut new = o.value.clone();
            *new.decor_mut() = old.decor().clone();
            array.replace(i, new);
            Ok(())
        }
        Some(_) => Err(format!(
            "'{name}' is a value, not a table: it has no key '{}'",
            rest[0]
        )),
        None if walked.is_empty() && rest.len() == 1 && DEFAULTED_SECTIONS.contains(part) => {
            table.insert(part, Item::Table(toml_edit::Table::new()));
            match table.get_mut(part) {
                Some(Item::Table(t)) => set_in(t, rest, &name, o),
                _ => unreachable!("the table was just inserted"),
            }
        }
        None => Err(format!(
            "the scene has no '{name}': an override changes or adds a key of an existing table (the keys are listed in docs/scene-format.md)"
        )),
    }
}

/// The optional sections every key of which has a default: an override of one of their keys
/// adds the section when the file has none (`--set truth.shadow=false`). Other sections must be
/// in the file (a misspelt `sensr.start` is an error, not a new table).
const DEFAULTED_SECTIONS: &[&str] = &["render", "truth", "output"];

/// `part` as an index into an array of `len` items.
fn index(part: &str, len: usize, walked: &str) -> std::result::Result<usize, String> {
    match part.parse::<usize>() {
        Ok(i) if i < len => Ok(i),
        Ok(i) => Err(format!(
            "'{walked}' has {len} entries (0 to {}): there is no entry {i}",
            len.saturating_sub(1)
        )),
        Err(_) => Err(format!(
            "'{walked}' is a list: expected an index 0 to {} after it, got '{part}'",
            len.saturating_sub(1)
        )),
    }
}

/// An override of an existing value keeps its TOML type (an integer may stand for a float).
fn check_type(old: &Value, new: &Value, path: &str) -> std::result::Result<(), String> {
    let same = matches!(
        (old, new),
        (Value::String(_), Value::String(_))
            | (Value::Integer(_), Value::Integer(_))
            | (Value::Float(_), Value::Float(_) | Value::Integer(_))
            | (Value::Boolean(_), Value::Boolean(_))
            | (Value::Array(_), Value::Array(_))
            | (Value::InlineTable(_), Value::InlineTable(_))
    );
    if same {
        Ok(())
    } else {
        Err(format!(
            "'{path}' is {} in the scene file, got {}",
            kind(old),
            kind(new)
        ))
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean (true or false)",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "a list",
        Value::InlineTable(_) => "a table",
    }
}
