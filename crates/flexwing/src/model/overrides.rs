//! `--set PATH=VALUE`: numeric edits of a case before it is validated.
//!
//! PATH is the dotted key path of the case file, with array entries numbered from 1 as the
//! user counts them: `segment.1.EI` (the first `[[segment]]`), `segment.2.section.E`,
//! `point_mass.1.mass`, `flap.1.hinge`, `aero.density`, `actuator.omega`. A key that is absent is
//! created (so `aero.density` may replace an altitude — the model's own checks then apply); a
//! key that names no field of the case format is refused. Integral values are written as TOML
//! integers, so `segment.1.elements=1000` works.

use std::path::Path;

use super::Model;
use super::case::Case;
use crate::error::{Error, InputError};

/// Keywords of the case format that stand where a number may too, and that `--set` replaces
/// by its number.
const NUMBER_KEYWORDS: [&str; 1] = ["rigid"];

/// One parsed `PATH=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub path: String,
    pub value: f64,
}

impl Override {
    /// Parses `PATH=VALUE` (VALUE a number).
    pub fn parse(spec: &str) -> Result<Override, InputError> {
        let (path, value) = spec.split_once('=').ok_or_else(|| {
            InputError::new("override", format!("'{spec}' is not PATH=VALUE"))
                .hint("PATH=VALUE, e.g. segment.1.EI=2e6")
        })?;
        let value: f64 = value.trim().parse().map_err(|_| {
            InputError::new(
                "override",
                format!("'{spec}': '{}' is not a number", value.trim()),
            )
        })?;
        Ok(Override {
            path: path.trim().to_string(),
            value,
        })
    }
}

/// Sets one numeric value in a parsed case table.
pub fn apply(table: &mut toml::Table, o: &Override) -> Result<(), InputError> {
    let err = |msg: String| InputError::new("override", format!("{}: {msg}", o.path));
    let parts: Vec<&str> = o.path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("empty key in the path".into()));
    }
    let mut here = table;
    let mut i = 0;
    while i + 1 < parts.len() {
        let key = parts[i];
        let entry = here
            .entry(key.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(t) => t,
            toml::Value::Array(a) => {
                let idx = parts[i + 1];
                let n: usize = idx.parse().map_err(|_| {
                    err(format!(
                        "'{key}' is a list: follow it by an entry number 1..={}",
                        a.len()
                    ))
                })?;
                if n == 0 || n > a.len() {
                    return Err(err(format!(
                        "'{key}' has {} entr{}, numbered from 1; got {n}",
                        a.len(),
                        if a.len() == 1 { "y" } else { "ies" }
                    )));
                }
                i += 1;
                match &mut a[n - 1] {
                    toml::Value::Table(t) => t,
                    _ => return Err(err(format!("{key}.{n} is not a table"))),
                }
            }
            _ => return Err(err(format!("'{key}' is a value, not a table"))),
        };
        i += 1;
    }
    let Some(last) = parts.get(i) else {
        return Err(err("the path ends at a list entry, not a field".into()));
    };
    let value = if o.value.fract() == 0.0 && o.value.abs() < 9.0e15 {
        toml::Value::Integer(o.value as i64)
    } else {
        toml::Value::Float(o.value)
    };
    // A number replaces a number, or a keyword that stands for a limiting number: a root
    // spring's "rigid" (a stiffness replaces it, docs/case-file.md "Elastic root").
    if let Some(old) = here.get(*last)
        && !matches!(old, toml::Value::Integer(_) | toml::Value::Float(_))
        && !matches!(old, toml::Value::String(k) if NUMBER_KEYWORDS.contains(&k.as_str()))
    {
        return Err(err(format!(
            "'{last}' is {} in the case, not a number",
            match old {
                toml::Value::String(k) => format!("\"{k}\""),
                other => format!("a {}", other.type_str()),
            }
        )));
    }
    here.insert(last.to_string(), value);
    Ok(())
}

/// The case table of a file (or of the built-in paper wing) and its source text.
pub fn case_table(file: Option<&Path>) -> Result<(toml::Table, String), Error> {
    let text = match file {
        Some(p) => super::case::read_text(p)?,
        None => toml::to_string(&super::paper_wing_case()).expect("the built-in case serializes"),
    };
    Ok((super::case::parse_table(&text, file)?, text))
}

/// Applies the overrides to a case table and validates the result. An error caused by an
/// override names it (`--set segment.1.EJ: unknown field …`); others point into the file.
pub fn model_from_table(
    base: &toml::Table,
    text: &str,
    file: Option<&Path>,
    sets: &[Override],
) -> Result<Model, Error> {
    let mut table = base.clone();
    for o in sets {
        apply(&mut table, o)?;
    }
    let case = match Case::from_table(table, text, file) {
        Ok(c) => c,
        Err(e) => return Err(blame(base, text, file, sets, e)),
    };
    Model::from_case(&case).map_err(|mut e| {
        e.file = file.map(Path::to_path_buf);
        e.location = super::case::locate(text, &e.field);
        if let Some(o) = sets.iter().find(|o| same_field(&o.path, &e.field)) {
            e.location = None;
            e.hint = Some(format!(
                "the value comes from the override {}={}",
                o.path, o.value
            ));
        }
        Error::from(e)
    })
}

/// Loads a case file (or the built-in wing) with overrides.
pub fn load_with(file: Option<&Path>, sets: &[Override]) -> Result<Model, Error> {
    let (table, text) = case_table(file)?;
    model_from_table(&table, &text, file, sets)
}

/// When the edited case fails to deserialize, find the override that breaks it.
fn blame(
    base: &toml::Table,
    text: &str,
    file: Option<&Path>,
    sets: &[Override],
    e: Error,
) -> Error {
    for o in sets {
        let mut t = base.clone();
        if apply(&mut t, o).is_ok()
            && let Err(Error::Input(inner)) = Case::from_table(t, text, file)
        {
            return InputError::new("override", format!("{}: {}", o.path, inner.message))
                .hint("PATH is a case-file key path with lists numbered from 1, e.g. segment.1.EI (docs/case-file.md)")
                .into();
        }
    }
    e
}

/// `segment.1.EI` (user form) names the same field as `segment[0].EI` (validation form).
fn same_field(user: &str, field: &str) -> bool {
    let mut norm = String::new();
    for part in user.split('.') {
        match part.parse::<usize>() {
            Ok(n) if n > 0 => norm.push_str(&format!("[{}]", n - 1)),
            _ => {
                if !norm.is_empty() {
                    norm.push('.');
                }
                norm.push_str(part);
            }
        }
    }
    norm == field || field.starts_with(&format!("{norm}."))
}
