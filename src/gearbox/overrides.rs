//! `--set PATH=VALUE` overrides and partial gearbox tables (`extends`, a spec's `[gearbox]`),
//! applied to a typed [`Gearbox`] through the parameter registry ([`super::registry`]).
//!
//! Rules:
//! - `PATH` is a parameter path (`stage1.ring_teeth`); `VALUE` is a TOML value
//!   (`152`, `2.3e8`, `[0, 118, 242]`, `"warn"`); a bare word that is not TOML is taken as a
//!   string (`--set assembly=warn`).
//! - An unknown path is refused with the nearest valid paths.
//! - Changing `stageS.planets` without giving `stageS.spacing_deg` (or `stageS.load_share`)
//!   in the same set of overrides resets that list to its default (equal spacing, equal loads),
//!   as docs/reference/parameters.md states.
//! - A gearbox file may start from a preset with `extends = "feki2017-case1"`; its keys then
//!   override the preset's, with the same planet-count rule. A spec's `[gearbox]` table does
//!   the same on the sweep's base.
//!
//! Everything goes through [`super::registry::apply`]: one setter per parameter and one copy of
//! the planet-count rule, for `--set`, files, specs and sweep jobs alike.

use super::model::Gearbox;
use super::registry::{self, Param, ParamError};
use crate::param::ParamValue;
use std::str::FromStr;
use toml::{Table, Value};

/// One `PATH=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted parameter path.
    pub path: String,
    /// The value as TOML (typed against the parameter when applied).
    pub value: Value,
}

impl FromStr for Override {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (path, raw) = s
            .split_once('=')
            .ok_or_else(|| format!("'{s}' is not PATH=VALUE (e.g. stage1.ring_teeth=152)"))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(|p| p.trim().is_empty()) {
            return Err(format!("'{s}': the path before '=' is empty or malformed"));
        }
        Ok(Override {
            path: path.to_string(),
            value: parse_value(raw.trim())?,
        })
    }
}

/// Parses a TOML value; a bare word that is not TOML becomes a string.
pub(crate) fn parse_value(raw: &str) -> Result<Value, String> {
    let doc = format!("v = {raw}");
    match doc.parse::<Table>() {
        Ok(mut t) => Ok(t.remove("v").expect("key v was just written")),
        Err(e) => {
            let bare = !raw.is_empty()
                && raw
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '/'));
            if bare && !raw.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.') {
                Ok(Value::String(raw.to_string()))
            } else {
                Err(format!("'{raw}' is not a TOML value: {}", e.message()))
            }
        }
    }
}

/// The leaf paths of a tree (`stage1.ring_teeth`) with their values, in document order.
pub fn leaves(v: &Value) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                walk(&p, v, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

/// Resolves overrides against the registry and converts their values to the parameters'
/// kinds.
pub(crate) fn resolve(overrides: &[Override]) -> Result<Vec<(Param, ParamValue)>, ParamError> {
    overrides
        .iter()
        .map(|o| {
            let p = registry::resolve(&o.path)?;
            let v = p.value_from_toml(&o.value)?;
            Ok((p, v))
        })
        .collect()
}

/// Applies overrides to a typed gearbox (with the planet-count rule).
pub fn apply(gb: &mut Gearbox, overrides: &[Override]) -> Result<(), ParamError> {
    let resolved = resolve(overrides)?;
    registry::apply(gb, resolved.iter().map(|(p, v)| (p, v)))
}

/// The overrides a partial gearbox table stands for (its leaf paths and values).
pub fn table_overrides(table: &Table) -> Vec<Override> {
    leaves(&Value::Table(table.clone()))
        .into_iter()
        .map(|(path, value)| Override { path, value })
        .collect()
}
