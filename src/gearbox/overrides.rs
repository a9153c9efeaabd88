//! Gearbox sources and `--set PATH=VALUE` overrides, applied on the TOML tree before typing.
//!
//! Rules:
//! - `PATH` is a parameter path (`stage1.ring_teeth`); `VALUE` is a TOML value
//!   (`152`, `2.3e8`, `[0, 118, 242]`, `"warn"`); a bare word that is not TOML is taken as a
//!   string (`--set assembly=warn`).
//! - An unknown path is refused with the nearest valid paths.
//! - Changing `stageS.planets` without giving `stageS.spacing_deg` (or `stageS.load_share`)
//!   in the same set of overrides resets that list to its default (equal spacing, equal loads),
//!   as engine.md asks.
//! - A gearbox file may start from a preset with `extends = "feki2017-case1"`; its keys then
//!   override the preset's, with the same planet-count rule.

use super::model::Gearbox;
use super::presets::preset;
use std::str::FromStr;
use toml::{Table, Value};

/// One `PATH=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted parameter path.
    pub path: String,
    /// The value.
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
pub fn parse_value(raw: &str) -> Result<Value, String> {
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

/// Every leaf parameter path of a gearbox, with its value in `feki2017-case1` (optional lists
/// filled with their defaults), in document order. Computed once.
pub fn parameter_paths() -> &'static [(String, Value)] {
    static PATHS: std::sync::OnceLock<Vec<(String, Value)>> = std::sync::OnceLock::new();
    PATHS.get_or_init(compute_parameter_paths)
}

fn compute_parameter_paths() -> Vec<(String, Value)> {
    let mut gb = preset("feki2017-case1").expect("preset exists");
    for s in [&mut gb.stage1].into_iter().chain(gb.stage2.as_mut()) {
        let n = s.planets as usize;
        s.spacing_deg = Some(crate::group::equal_spacing_deg(n));
        s.load_share = Some(vec![1.0; n]);
        s.mesh_amplitudes = Some(vec![]);
        s.mesh_phases_deg = Some(vec![]);
    }
    leaves(&Value::try_from(&gb).expect("a gearbox serializes"))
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

/// Edit distance, for suggestions.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The valid paths nearest to `path` (at most three).
pub fn nearest_paths(path: &str) -> Vec<String> {
    let mut all: Vec<(usize, String)> = parameter_paths()
        .iter()
        .map(|(p, _)| (levenshtein(path, p), p.clone()))
        .collect();
    all.sort();
    all.into_iter().take(3).map(|(_, p)| p).collect()
}

/// Checks that `path` names a parameter; the error names the nearest valid ones.
pub fn check_path(path: &str) -> Result<(), String> {
    if parameter_paths().iter().any(|(p, _)| p == path) {
        return Ok(());
    }
    Err(format!(
        "unknown parameter path '{path}'; nearest: {} (gearsweep params lists all)",
        nearest_paths(path).join(", ")
    ))
}

/// Applies overrides to a gearbox tree. Errors name the override.
pub fn apply(tree: &mut Table, overrides: &[Override]) -> Result<(), String> {
    for o in overrides {
        check_path(&o.path)?;
    }
    apply_checked(tree, overrides)
}

/// [`apply`] for overrides whose paths are known to be valid (sweep jobs).
pub fn apply_checked(tree: &mut Table, overrides: &[Override]) -> Result<(), String> {
    for o in overrides {
        let parts: Vec<&str> = o.path.split('.').collect();
        if parts[0] == "stage2" && !tree.contains_key("stage2") {
            return Err(format!(
                "--set {}: this gearbox has no stage 2 (a single-stage design)",
                o.path
            ));
        }
        let mut t: &mut Table = tree;
        for p in &parts[..parts.len() - 1] {
            let entry = t
                .entry(p.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            t = entry
                .as_table_mut()
                .ok_or_else(|| format!("--set {}: '{p}' is not a table in this gearbox", o.path))?;
        }
        t.insert(parts[parts.len() - 1].to_string(), o.value.clone());
    }
    let set: Vec<&str> = overrides.iter().map(|o| o.path.as_str()).collect();
    reset_planet_lists(tree, |s, field| {
        set.contains(&format!("{s}.{field}").as_str())
    });
    Ok(())
}

/// Where `stageS.planets` was given but a per-planet list was not, the list is removed (it
/// takes its default for the new planet count).
fn reset_planet_lists(tree: &mut Table, given: impl Fn(&str, &str) -> bool) {
    for s in ["stage1", "stage2"] {
        if !given(s, "planets") {
            continue;
        }
        if let Some(Value::Table(st)) = tree.get_mut(s) {
            for list in ["spacing_deg", "load_share"] {
                if !given(s, list) {
                    st.remove(list);
                }
            }
        }
    }
}

/// Deep-merges `overlay` onto `base` (tables merge, other values replace).
fn merge(base: &mut Table, overlay: Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The TOML tree of a preset.
pub fn preset_tree(name: &str) -> Option<Table> {
    let gb: Gearbox = preset(name)?;
    match Value::try_from(&gb).expect("a gearbox serializes") {
        Value::Table(t) => Some(t),
        _ => unreachable!("a struct serializes to a table"),
    }
}

/// Merges an overlay tree (a gearbox file's keys, a sweep spec's `[gearbox]` table) onto a
/// base tree: tables merge, other values replace, and a stage whose `planets` the overlay sets
/// without its per-planet lists gets default (equal) lists.
pub fn overlay(base: &mut Table, over: Table) {
    let given = |s: &str, field: &str| {
        over.get(s)
            .and_then(Value::as_table)
            .is_some_and(|t| t.contains_key(field))
    };
    let flags: Vec<(String, bool)> = ["stage1", "stage2"]
        .iter()
        .flat_map(|s| {
            ["planets", "spacing_deg", "load_share"]
                .iter()
                .map(move |f| (format!("{s}.{f}"), given(s, f)))
        })
        .collect();
    merge(base, over);
    reset_planet_lists(base, |s, f| {
        flags.iter().any(|(p, g)| *g && p == &format!("{s}.{f}"))
    });
}

/// Resolves `extends = "PRESET"` in a gearbox file's tree.
pub fn resolve_extends(mut tree: Table) -> Result<Table, String> {
    let Some(ext) = tree.remove("extends") else {
        return Ok(tree);
    };
    let name = ext
        .as_str()
        .ok_or_else(|| format!("extends = {ext}: must be a preset name (a string)"))?;
    let mut base = preset_tree(name).ok_or_else(|| {
        format!(
            "extends = \"{name}\": unknown preset; presets: {}",
            super::presets::PRESET_NAMES.join(", ")
        )
    })?;
    overlay(&mut base, tree);
    Ok(base)
}
