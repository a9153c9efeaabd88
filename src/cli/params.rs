//! `gearsweep params`: every parameter path with unit, type and default, from the registry;
//! `--markdown` renders the same as the reference table of `docs/reference/parameters.md`,
//! `--toml [--preset NAME]` a complete gearbox file of a preset to start a design from.
//!
//! Choices: the Markdown table lists concrete paths (`stage1.ring_teeth`, not the pattern
//! `stageS.ring_teeth`) so that every row has its preset default, as the plain table does.
//! The TOML file writes every field the preset has, each under a comment line with the
//! registry's meaning and unit, in one table per path prefix (`[stage1]`, `[stage1.carrier]`);
//! a field the preset leaves absent (an optional list whose absence means something, such as
//! `spacing_deg` or `mesh_amplitudes`) is a comment saying what its absence means (for the
//! spacing and load shares, the value commented out: absent, they follow the planet count, so
//! a file whose `planets` is edited stays valid), so the file reads back as the same gearbox
//! (`spectrum --gearbox FILE` equals `spectrum --preset NAME`).

use super::args::ParamsArgs;
use super::{emit, CliError};
use crate::gearbox::{registry, source_gearbox, to_tree, Source};
use crate::param::ParamKind;

/// The reference preset of the tables' defaults and of `--toml` without `--preset`.
const REFERENCE: &str = "feki2017-case1";

pub(super) fn run(a: &ParamsArgs) -> Result<(), CliError> {
    if a.markdown {
        return emit(&markdown());
    }
    if a.toml {
        let name = a.preset.as_deref().unwrap_or(REFERENCE);
        return emit(&gearbox_toml(name)?);
    }
    emit(&table())
}

/// The plain table (`gearsweep params`).
fn table() -> String {
    let mut text = format!(
        "{:<36} {:<7} {:<12} {:<22} {}\n",
        "path", "unit", "type", "default (feki2017-case1)", "meaning"
    );
    for (p, default) in registry::defaults() {
        let info = p.info();
        text.push_str(&format!(
            "{:<36} {:<7} {:<12} {default:<22} {}\n",
            p.path(),
            info.unit,
            info.kind.name(),
            info.meaning()
        ));
    }
    text
}

/// A Markdown table cell: pipes escaped, so a choice's `a | b` stays in its column.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The parameter table in Markdown (`gearsweep params --markdown`).
fn markdown() -> String {
    let mut text = format!(
        "| path | type | unit | default ({REFERENCE}) | meaning |\n|---|---|---|---|---|\n"
    );
    for (p, default) in registry::defaults() {
        let info = p.info();
        text.push_str(&format!(
            "| `{}` | {} | {} | `{}` | {} |\n",
            p.path(),
            info.kind.name(),
            cell(info.unit),
            cell(&default),
            cell(&info.meaning())
        ));
    }
    text
}

/// Whether the gearbox tree holds the value at `path` (`stage1.spacing_deg`): the preset
/// gives it rather than leaving it to its default.
fn in_tree(tree: &toml::Table, path: &str) -> bool {
    let mut t = tree;
    let mut keys = path.split('.').peekable();
    while let Some(k) = keys.next() {
        match (t.get(k), keys.peek()) {
            (Some(toml::Value::Table(sub)), Some(_)) => t = sub,
            (Some(_), None) => return true,
            _ => return false,
        }
    }
    false
}

/// A complete gearbox file of preset `name` (`gearsweep params --toml --preset NAME`).
fn gearbox_toml(name: &str) -> Result<String, CliError> {
    let gb = source_gearbox(&Source::Preset(name.to_string()))?;
    let tree = to_tree(&gb);
    // (table prefix, key, comment, value or None when absent), in registry (path) order.
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for p in registry::all() {
        let info = p.info();
        let (prefix, key) = match p.path().rsplit_once('.') {
            Some((t, k)) => (t.to_string(), k),
            None => (String::new(), p.path()),
        };
        let unit = if info.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", info.unit)
        };
        let entry = match p.get(&gb) {
            // A list the preset leaves absent follows its planet count (equal spacing, equal
            // loads): shown with its value but commented out, so that a changed `planets`
            // in the file takes its default along.
            Some(v) if !in_tree(&tree, p.path()) && v.kind() == ParamKind::FloatList => format!(
                "# {}{unit}\n# {key} = {v}   (absent: follows the planet count)\n",
                info.meaning()
            ),
            Some(v) => format!("# {}{unit}\n{key} = {v}\n", info.meaning()),
            None if !info.absent.is_empty() => format!(
                "# {}{unit}\n# {key}: absent = {}\n",
                info.meaning(),
                info.absent
            ),
            None => continue,
        };
        match groups.iter_mut().find(|(t, _)| *t == prefix) {
            Some((_, entries)) => entries.push(entry),
            None => groups.push((prefix, vec![entry])),
        }
    }
    // Keys of the root table first, then the tables by name (`stage1` before `stage1.sun`).
    groups.sort_by(|a, b| (!a.0.is_empty(), &a.0).cmp(&(!b.0.is_empty(), &b.0)));
    let mut text = format!(
        "# A complete gearbox file: every field of the preset {name} \
         (`gearsweep params --toml --preset {name}`).\n\
         # Edit it and use it as `--gearbox FILE`, or as a sweep spec's `base`.\n"
    );
    for (table, entries) in groups {
        // A stage absent from the preset (a one-stage gearbox) has only absent entries.
        if entries
            .iter()
            .all(|e| e.lines().all(|l| l.starts_with('#')))
        {
            continue;
        }
        text.push('\n');
        if !table.is_empty() {
            text.push_str(&format!("[{table}]\n"));
        }
        for e in entries {
            text.push_str(&e);
        }
    }
    Ok(text)
}
