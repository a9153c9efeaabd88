//! The module structure the crate docs promise: dependencies point one way, with no cycles.
//!
//! Reads the sources (not the compiled crate): every `crate::NAME` in code (comments and doc
//! lines left out) is an edge from the file's top-level module to `NAME`, and `super::NAME`
//! inside `src/lumped/` an edge between lumped's files. The graph must be acyclic, and the
//! layering of the crate docs must hold: the physics knows nothing of sweeps, Parquet, figures
//! or the command line; the store knows nothing of sweeps; the lumped model does not borrow
//! from the phenomenological one; the classification does not know gearboxes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Code lines of a file (comment and doc lines dropped, trailing comments cut).
fn code(text: &str) -> Vec<&str> {
    text.lines()
        .map(str::trim_start)
        .filter(|l| !l.starts_with("//"))
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect()
}

/// Identifiers following `prefix` in a line (`crate::store::x` -> `store`).
fn names_after<'a>(line: &'a str, prefix: &str) -> Vec<&'a str> {
    line.match_indices(prefix)
        .map(|(i, _)| {
            let rest = &line[i + prefix.len()..];
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            &rest[..end]
        })
        .filter(|n| !n.is_empty())
        .collect()
}

/// Top-level module of a source file (`src/store/schema.rs` -> `store`, `src/group.rs` ->
/// `group`).
fn top_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|f| top_module(&src, f)).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let from = top_module(&src, f);
        if from == "lib" || from == "main" {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for line in code(&text) {
            for to in names_after(line, "crate::") {
                if to != from && modules.contains(to) {
                    g.entry(from.clone()).or_default().insert(to.to_string());
                }
            }
        }
        g.entry(from).or_default();
    }
    g
}

fn reaches(g: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> Option<Vec<String>> {
    // Depth-first search for a path from -> ... -> to.
    let mut stack = vec![vec![from.to_string()]];
    let mut seen = BTreeSet::new();
    while let Some(path) = stack.pop() {
        let last = path.last().unwrap().clone();
        for next in g.get(&last).into_iter().flatten() {
            let mut p = path.clone();
            p.push(next.clone());
            if next == to {
                return Some(p);
            }
            if seen.insert(next.clone()) {
                stack.push(p);
            }
        }
    }
    None
}

#[test]
fn modules_form_no_cycle() {
    let g = graph();
    assert!(g.contains_key("sweep") && g.contains_key("store"), "{g:?}");
    for m in g.keys() {
        if let Some(cycle) = reaches(&g, m, m) {
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn dependencies_point_one_way() {
    let g = graph();
    let forbidden = [
        // Physics and data below everything that runs or shows them.
        ("gearbox", ["sweep", "store", "cli", "plot"].as_slice()),
        ("group", &["gearbox", "sweep", "store", "cli", "plot"]),
        ("mesh", &["gearbox", "sweep", "store", "cli", "plot"]),
        (
            "spectrum",
            &[
                "phenomenological",
                "lumped",
                "sweep",
                "store",
                "cli",
                "plot",
            ],
        ),
        (
            "phenomenological",
            &["lumped", "sweep", "store", "cli", "plot"],
        ),
        (
            "lumped",
            &["phenomenological", "sweep", "store", "cli", "plot"],
        ),
        ("param", &["gearbox", "sweep", "store", "cli"]),
        ("models", &["sweep", "store", "cli", "plot"]),
        // The store writes and reads datasets; it does not know how sweeps are planned.
        ("store", &["sweep", "cli", "plot", "analysis"]),
        ("sweep", &["cli", "plot", "analysis"]),
        ("plot", &["cli", "sweep", "analysis"]),
        // Statistics read datasets; the commands and figures call them, not the reverse.
        ("analysis", &["cli", "plot"]),
    ];
    for (from, tos) in forbidden {
        for to in tos {
            if let Some(p) = reaches(&g, from, to) {
                panic!("{from} must not depend on {to}: {}", p.join(" -> "));
            }
        }
    }
}

#[test]
fn the_lumped_assembly_does_not_call_back_into_its_modes() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lumped/assembly.rs");
    let text = std::fs::read_to_string(src).unwrap();
    for line in code(&text) {
        let names = names_after(line, "super::");
        assert!(
            !names.contains(&"modes") && !names.contains(&"run"),
            "lumped::assembly uses a module above it: {line}"
        );
    }
}
