//! The module structure the crate docs promise: dependencies point one way, with no cycles.
//!
//! Reads the sources (not the compiled crate): every `crate::NAME` in code (comments and doc
//! lines left out) is an edge from the file's top-level module to `NAME`, and `super::NAME`
//! inside `src/lumped/` an edge between lumped's files. The graph must be acyclic, and the
//! layering of the crate docs must hold: the physics knows nothing of sweeps, Parquet, figures
//! or the command line; the store knows nothing of sweeps; the lumped model does not borrow
//! from the phenomenological one; the classification does not know gearboxes.
//!
//! Files import no cycle either: a file depends on the files defining the items its `use`s
//! and paths name (re-exports followed to the defining file). And names that are contracts
//! (a choice's spelling in specs and columns, the sidebands table's columns) are spelled, as
//! string literals, in one file only. Code means: comments left out, and everything from a
//! line `#[cfg(test)]` on (the unit tests close every file that has them).

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};

/// Choices' names as specs, the command line and columns spell them, and the file (relative
/// to `src/`) of the `choice!` enum that owns them. A name two enums share (a fault's member
/// and the body it is on) may be spelled in either's file. `none` is left out: it is also the
/// plain word for an absent value in metadata.
const CHOICES: &[(&str, &[&str])] = &[
    ("gearbox/model.rs", &["harmonic-balance", "newmark"]),
    ("gearbox/model.rs", &["modal", "rayleigh"]),
    ("gearbox/model.rs", &["require", "warn", "ignore"]),
    ("gearbox/model.rs", &["auto", "paired", "common"]),
    ("gearbox/model.rs", &["carrier", "ring", "sun", "planet"]),
    ("gearbox/model.rs", &["as-given", "from-geometry"]),
    (
        "gearbox/model.rs",
        &["window", "cosine", "fixed", "window+fixed"],
    ),
    ("gearbox/model.rs", &["radial", "tangential"]),
    ("gearbox/fault.rs", &["sun", "planet", "ring"]),
    (
        "sweep/design.rs",
        &["grid", "zip", "random", "lhs", "sobol", "saltelli"],
    ),
    ("models.rs", &["phenomenological", "lumped"]),
    // The planet modes of Lin and Parker's families (`lumped::modes::Family`).
    ("lumped/modes.rs", &["planet"]),
    ("store/schema.rs", &["ok", "failed", "infeasible"]),
];

/// The file (relative to `src/`) that names the sidebands table's columns.
const COLUMN_TABLE: &str = "store/columns.rs";

/// The columns of the `sidebands` table (`store::sidebands::sidebands_schema`).
const SIDEBAND_COLUMNS: &[&str] = &[
    "job_id",
    "model",
    "stage",
    "group",
    "k",
    "q",
    "l",
    "r",
    "freq_hz",
    "amplitude",
    "phase_rad",
    "phasing",
];

/// Appends the `.rs` files under `dir` to `out`.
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

/// Edges between top-level modules (`crate::NAME` in code).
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

/// The shortest path `from -> ... -> to` in `g`, if there is one.
fn reaches(g: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> Option<Vec<String>> {
    // Breadth-first search.
    let mut queue = VecDeque::from([vec![from.to_string()]]);
    let mut seen = BTreeSet::new();
    while let Some(path) = queue.pop_front() {
        let last = path.last().unwrap().clone();
        for next in g.get(&last).into_iter().flatten() {
            let mut p = path.clone();
            p.push(next.clone());
            if next == to {
                return Some(p);
            }
            if seen.insert(next.clone()) {
                queue.push_back(p);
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
        // The sensor: what both models read through; it knows neither.
        (
            "sensor",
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

/// A token of code: an identifier (or number), a string literal's text, `::`, or punctuation.
#[derive(Debug, PartialEq)]
enum Tok {
    Id(String),
    Str(String),
    Colons,
    P(char),
}

/// The tokens of a file's code with their lines: comments dropped, the `#[cfg(test)]` tail cut.
fn tokens(text: &str) -> Vec<(usize, Tok)> {
    let code = text.find("\n#[cfg(test)]\n").map_or(text, |i| &text[..i]);
    let c: Vec<char> = code.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or(' ');
    let is_id = |ch: char| ch.is_alphanumeric() || ch == '_';
    let newlines = |s: &[char]| s.iter().filter(|&&x| x == '\n').count();
    // A string ends at a `"` followed by as many `#` as it opened with (raw strings).
    let closes = |j: usize, n: usize| c[j] == '"' && c[j + 1..].iter().take(n).all(|&h| h == '#');
    let (mut i, mut line, mut out) = (0, 1, Vec::new());
    while i < c.len() {
        let hashes = c[i + 1..].iter().take_while(|&&h| h == '#').count();
        let raw = usize::from(c[i] == 'r' && at(i + 1 + hashes) == '"');
        let len = if c[i] == '/' && at(i + 1) == '/' {
            c[i..].iter().take_while(|&&x| x != '\n').count()
        } else if c[i] == '"' || raw == 1 {
            let start = i + 1 + raw * (hashes + 1);
            let mut j = start;
            while j < c.len() && !closes(j, raw * hashes) {
                j += if c[j] == '\\' && raw == 0 { 2 } else { 1 };
            }
            out.push((line, Tok::Str(c[start..j.min(c.len())].iter().collect())));
            j + 1 + raw * hashes - i
        } else if c[i] == '\'' && (at(i + 1) == '\\' || at(i + 2) == '\'') {
            // A char literal (a lifetime's quote is punctuation).
            let skip = if at(i + 1) == '\\' { 3 } else { 2 };
            skip + 1 + c[i + skip..].iter().take_while(|&&x| x != '\'').count()
        } else if is_id(c[i]) {
            let n = c[i..].iter().take_while(|&&x| is_id(x)).count();
            out.push((line, Tok::Id(c[i..i + n].iter().collect())));
            n
        } else if c[i] == ':' && at(i + 1) == ':' {
            out.push((line, Tok::Colons));
            2
        } else {
            if !c[i].is_whitespace() {
                out.push((line, Tok::P(c[i])));
            }
            1
        };
        line += newlines(&c[i..(i + len).min(c.len())]);
        i += len;
    }
    out
}

/// Flattens the `use` tree at `t[*i..]` into `(path, name it binds)` pairs (`*` for a glob).
fn use_tree(t: &[Tok], i: &mut usize, mut path: Vec<String>, out: &mut Vec<(Vec<String>, String)>) {
    while let Some(tok) = t.get(*i) {
        *i += 1;
        match tok {
            Tok::Id(s) => path.push(s.clone()),
            Tok::P('*') => return out.push((path, "*".to_string())),
            Tok::P('{') => {
                while !matches!(t.get(*i), Some(Tok::P('}')) | None) {
                    use_tree(t, i, path.clone(), out);
                    *i += usize::from(t.get(*i) == Some(&Tok::P(',')));
                }
                *i += 1;
                return;
            }
            _ => break,
        }
        if t.get(*i) != Some(&Tok::Colons) {
            break;
        }
        *i += 1;
    }
    if path.last().is_some_and(|s| s == "self") {
        path.pop();
    }
    let mut name = path.last().cloned().unwrap_or_default();
    let is_as = t.get(*i) == Some(&Tok::Id("as".to_string()));
    if let (true, Some(Tok::Id(alias))) = (is_as, t.get(*i + 1)) {
        name = alias.clone();
        *i += 2;
    }
    out.push((path, name));
}

/// A source file: its path relative to `src/`, its module path (`store/encode.rs` ->
/// `[store, encode]`), the modules it declares, its flattened `use`s (public, path, name bound),
/// the absolute paths those names stand for (`None`: outside the crate), the multi-segment
/// paths in its other code, and the identifiers there.
#[derive(Default)]
struct Src {
    rel: String,
    module: Vec<String>,
    children: BTreeSet<String>,
    uses: Vec<(bool, Vec<String>, String)>,
    imports: BTreeMap<String, Option<Vec<String>>>,
    paths: Vec<Vec<String>>,
    names: BTreeSet<String>,
}

/// The library's files by module path.
type Files = BTreeMap<Vec<String>, Src>;

impl Src {
    /// Parses the file `rel` (relative to `src/`).
    fn parse(rel: &str, text: &str) -> Src {
        let mut module: Vec<String> = rel[..rel.len() - 3].split('/').map(String::from).collect();
        if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
            module.pop();
        }
        let (mut s, mut i) = (Src::default(), 0);
        (s.rel, s.module) = (rel.to_string(), module);
        let t: Vec<Tok> = tokens(text).into_iter().map(|(_, t)| t).collect();
        let id = |j: usize, k: &str| matches!(t.get(j), Some(Tok::Id(x)) if x == k);
        while i < t.len() {
            if let (true, Some(Tok::Id(n)), Some(Tok::P(';'))) =
                (id(i, "mod"), t.get(i + 1), t.get(i + 2))
            {
                s.children.insert(n.clone());
                i += 2;
            } else if id(i, "use") {
                let public = i > 0 && (id(i - 1, "pub") || t[i - 1] == Tok::P(')'));
                let (mut flat, mut j) = (Vec::new(), i + 1);
                use_tree(&t, &mut j, Vec::new(), &mut flat);
                s.uses.extend(flat.into_iter().map(|(p, n)| (public, p, n)));
                i = j - 1;
            } else if let Tok::Id(x) = &t[i] {
                let mut path = vec![x.clone()];
                while let (Some(Tok::Colons), Some(Tok::Id(next))) = (t.get(i + 1), t.get(i + 2)) {
                    path.push(next.clone());
                    i += 2;
                }
                s.names.insert(x.clone());
                if path.len() > 1 {
                    s.paths.push(path);
                }
            }
            i += 1;
        }
        for (_, path, name) in s.uses.clone() {
            if name != "*" {
                let to = s.absolute(&path);
                s.imports.insert(name, to);
            }
        }
        s
    }

    /// The absolute form of a path written in this file (`None`: not a path into the crate).
    fn absolute(&self, path: &[String]) -> Option<Vec<String>> {
        let within = |n: &String| self.module.iter().chain([n]).cloned().collect();
        let mut abs = match path.first()?.as_str() {
            "crate" => Vec::new(),
            "self" => self.module.clone(),
            "super" => self.module[..self.module.len().saturating_sub(1)].to_vec(),
            n if self.children.contains(n) || path.len() == 1 => within(&path[0]),
            n => self.imports.get(n)?.clone()?,
        };
        for seg in &path[1..] {
            match seg.as_str() {
                "super" => abs.truncate(abs.len().saturating_sub(1)),
                "self" => {}
                _ => abs.push(seg.clone()),
            }
        }
        Some(abs)
    }
}

/// Every file under `src/`: (path relative to `src/`, text), in path order.
fn src_files() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let rel = |f: &Path| f.strip_prefix(&src).unwrap().to_string_lossy().into_owned();
    let text = |f: &Path| std::fs::read_to_string(f).unwrap();
    files.iter().map(|f| (rel(f), text(f))).collect()
}

/// The file defining what the absolute `path` names: the deepest module file on it or, for an
/// item that file imports, the file defining that (`None`: an item from outside the crate).
fn resolve<'a>(files: &'a Files, path: &[String], depth: u8) -> Option<&'a str> {
    let k = (0..=path.len()).rfind(|&k| files.contains_key(&path[..k]))?;
    let f = &files[&path[..k]];
    match path.get(k).and_then(|name| f.imports.get(name)) {
        Some(None) => None,
        Some(Some(to)) if to[..] != path[..=k] && depth < 8 => {
            let p: Vec<String> = to.iter().chain(&path[k + 1..]).cloned().collect();
            resolve(files, &p, depth + 1)
        }
        _ => Some(&f.rel),
    }
}

/// File -> a file it depends on -> the names (as written) that make the edge.
type Edges = BTreeMap<String, BTreeMap<String, BTreeSet<String>>>;

/// The dependencies between the library's files (relative to `src/`; `lib.rs` not a source).
fn file_graph() -> Edges {
    let sources = src_files().into_iter().filter(|(rel, _)| rel != "main.rs");
    let files: Files = sources
        .map(|(rel, text)| Src::parse(&rel, &text))
        .map(|s| (s.module.clone(), s))
        .collect();
    let mut g = Edges::new();
    for f in files.values().filter(|f| f.rel != "lib.rs") {
        let child = |n: Option<&String>| n.is_some_and(|n| f.children.contains(n));
        let module = |p: &[String]| f.absolute(p).is_some_and(|p| files.contains_key(&p));
        let mut refs: Vec<(&[String], String)> = Vec::new();
        for (public, path, name) in &f.uses {
            // A parent re-exporting its children's items depends on them only if its code uses
            // them, and a file naming a module only on what it uses of it.
            let reexport =
                *public && (child(path.first()) || path[0] == "self" && child(path.get(1)));
            if name == "*" {
                refs.push((path, format!("{}::*", path.join("::"))));
            } else if (!reexport || f.names.contains(name)) && !module(path) {
                refs.push((path, name.clone()));
            }
        }
        for path in &f.paths {
            // A path through a name bound to an item (`Status::Ok`) adds nothing to its `use`.
            let bound = f.imports.get(&path[0]).and_then(Option::as_ref);
            if bound.is_none_or(|to| files.contains_key(to)) {
                refs.push((path, path.join("::")));
            }
        }
        let edges = g.entry(f.rel.clone()).or_default();
        for (path, label) in refs {
            let to = f.absolute(path).and_then(|p| resolve(&files, &p, 0));
            if let Some(to) = to.filter(|&to| to != f.rel) {
                edges.entry(to.to_string()).or_default().insert(label);
            }
        }
    }
    g
}

#[test]
fn files_form_no_import_cycle() {
    let g = file_graph();
    assert!(
        g["sweep/job/run.rs"].contains_key("store/schema.rs"),
        "{g:?}"
    );
    let files = g
        .iter()
        .map(|(f, to)| (f.clone(), to.keys().cloned().collect()));
    let plain: BTreeMap<String, BTreeSet<String>> = files.collect();
    let (mut seen, mut report) = (BTreeSet::new(), Vec::new());
    // The shortest cycle through each file, each cycle once (rotated to start at its first file).
    for mut cycle in g.keys().filter_map(|f| reaches(&plain, f, f)) {
        cycle.pop();
        let first = (0..cycle.len()).min_by_key(|&i| &cycle[i]).unwrap();
        cycle.rotate_left(first);
        if seen.insert(cycle.clone()) {
            cycle.push(cycle[0].clone());
            report.push(cycle.join(" -> "));
            for w in cycle.windows(2) {
                let names: Vec<&str> = g[&w[0]][&w[1]].iter().map(String::as_str).collect();
                report.push(format!("    {} -> {}: {}", w[0], w[1], names.join(", ")));
            }
        }
    }
    let report = report.join("\n");
    assert!(seen.is_empty(), "{} import cycles:\n{report}", seen.len());
}

/// Panics with every string literal in `src/` code that `owner` assigns to another file.
fn assert_spelled_in_owner(what: &str, owners: impl Fn(&str) -> Vec<&'static str>) {
    let mut bad = Vec::new();
    for (rel, text) in src_files() {
        let lines: Vec<&str> = text.lines().collect();
        for (line, tok) in tokens(&text) {
            let Tok::Str(s) = tok else { continue };
            // Attributes name other things (a clap argument, a serde field), not columns.
            let attribute = line
                .checked_sub(1)
                .and_then(|i| lines.get(i))
                .is_some_and(|l| l.trim_start().starts_with("#["));
            if attribute {
                continue;
            }
            let o = owners(&s);
            if !o.is_empty() && !o.contains(&rel.as_str()) {
                bad.push(format!(
                    "{rel}:{line}: \"{s}\" (belongs in {})",
                    o.join(" or ")
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{} {what}:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn choice_names_are_spelled_in_their_enum_file() {
    let owner = |s: &str| {
        CHOICES
            .iter()
            .filter(|c| c.1.contains(&s))
            .map(|c| c.0)
            .collect()
    };
    assert_spelled_in_owner("choice names spelled outside their enum's file", owner);
}

#[test]
fn sideband_columns_are_named_in_the_column_table() {
    let owner = |s: &str| {
        if SIDEBAND_COLUMNS.contains(&s) {
            vec![COLUMN_TABLE]
        } else {
            Vec::new()
        }
    };
    assert_spelled_in_owner("sideband column names outside the column table", owner);
}
