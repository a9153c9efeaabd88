//! The docs against the code: `docs/dataset.md` holds the column tables of `store::columns`,
//! rendered, and `docs/reference/parameters.md` the table of `gearsweep params --markdown`: a
//! column or parameter added, renamed or retyped shows in the user's docs or fails here
//! (`GEARSWEEP_BLESS=1` rewrites both). Every relative link of the README and docs/ points
//! at a file that exists, and nothing cites the design pages outside the repository.

use crate::common::{gearsweep, help_commands, help_text, stdout};
use gearsweep::store::columns::{self, jobs, markdown, sidebands, signals, Column};
use std::path::{Path, PathBuf};

/// The repository root.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn bless() -> bool {
    std::env::var_os("GEARSWEEP_BLESS").is_some_and(|v| v == "1")
}

/// Every file under `dir`, recursively, sorted.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The README, the changelog and every Markdown page under docs/.
fn markdown_pages() -> Vec<PathBuf> {
    let mut pages = vec![root().join("README.md"), root().join("CHANGELOG.md")];
    pages.extend(
        files_under(&root().join("docs"))
            .into_iter()
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    pages
}

/// The link targets of a Markdown text outside fenced code blocks: `[text](target)` and
/// `<img src="target">`.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let end = after.find(')').unwrap_or(after.len());
            out.push(after[..end].trim().to_string());
            rest = &after[end..];
        }
        let mut rest = line;
        while let Some(i) = rest.find("src=\"") {
            let after = &rest[i + 5..];
            let end = after.find('"').unwrap_or(after.len());
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_of_the_readme_and_docs_points_at_a_file_that_exists() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in markdown_pages() {
        let text =
            std::fs::read_to_string(&page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
        for target in link_targets(&text) {
            if target.is_empty()
                || target.starts_with('#')
                || target.contains("://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            let file = target.split('#').next().unwrap();
            checked += 1;
            if !page.parent().unwrap().join(file).exists() {
                broken.push(format!(
                    "{}: {target}",
                    page.strip_prefix(root()).unwrap().display()
                ));
            }
        }
    }
    assert!(checked > 20, "only {checked} relative links found");
    assert!(broken.is_empty(), "broken links: {broken:#?}");
}

#[test]
fn the_link_parser_finds_links_and_images_but_not_code() {
    let t = "see [a](x/a.md#s) and ![f](f.png)\n```\n[no](code.md)\n```\n<img src=\"i.png\" w>";
    assert_eq!(link_targets(t), ["x/a.md#s", "f.png", "i.png"]);
}

#[test]
fn nothing_cites_the_design_pages_outside_the_repository() {
    // The needles are built from pieces so that this file does not name them.
    let needles = [
        ["physics", ".md"].concat(),
        ["engine", ".md"].concat(),
        ["..", "/shared"].concat(),
    ];
    let mut files: Vec<PathBuf> = ["src", "docs", "scripts", "tests", "benches"]
        .iter()
        .flat_map(|d| files_under(&root().join(d)))
        .collect();
    files.push(root().join("README.md"));
    files.push(root().join("CHANGELOG.md"));
    let mut hits = Vec::new();
    for f in &files {
        // Binary files (figures, Parquet references) are not text.
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            if needles.iter().any(|w| line.contains(w.as_str())) {
                hits.push(format!(
                    "{}:{}: {}",
                    f.strip_prefix(root()).unwrap().display(),
                    n + 1,
                    line.trim()
                ));
            }
        }
    }
    assert!(files.len() > 100, "only {} files scanned", files.len());
    assert!(hits.is_empty(), "cite the docs/ page instead: {hits:#?}");
}

#[test]
fn the_parameter_reference_is_the_table_of_params_markdown() {
    let path = root().join("docs/reference/parameters.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let o = gearsweep(&["params", "--markdown"]);
    assert!(o.status.success());
    let table = stdout(&o);
    let open = "<!-- params: gearsweep params --markdown -->\n";
    let close = "<!-- end params -->";
    let a = text.find(open).expect("no params marker") + open.len();
    let b = a + text[a..].find(close).expect("no end marker");
    if bless() {
        let mut fresh = text.clone();
        fresh.replace_range(a..b, &table);
        std::fs::write(&path, fresh).unwrap();
        return;
    }
    assert!(
        text[a..b] == table,
        "docs/reference/parameters.md is not `gearsweep params --markdown` (GEARSWEEP_BLESS=1 rewrites it)"
    );
    // One row per path of the plain table, whose first column is the path.
    let plain = stdout(&gearsweep(&["params"]));
    let paths: Vec<&str> = plain
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(paths.len() > 100);
    for p in paths {
        assert!(table.contains(&format!("| `{p}` |")), "{p} missing");
    }
}

/// Each table's columns as the docs list them.
fn tables() -> Vec<(&'static str, Vec<Column>)> {
    let mut j: Vec<Column> = jobs::HEAD.to_vec();
    j.extend(jobs::TOLERANCES);
    j.extend(jobs::STAGE);
    j.extend(jobs::LUMPED);
    let mut s: Vec<Column> = signals::HEAD.to_vec();
    s.extend(signals::STAGE);
    s.extend(signals::TAIL);
    vec![
        ("sidebands", sidebands::ALL.to_vec()),
        ("jobs", j),
        ("signals", s),
    ]
}

#[test]
fn the_dataset_docs_list_every_column_of_the_column_table() {
    let path = root().join("docs/dataset.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut fresh = text.clone();
    for (name, cols) in tables() {
        let open = format!("<!-- columns: {name} -->\n");
        let close = "<!-- end columns -->";
        let a = fresh
            .find(&open)
            .unwrap_or_else(|| panic!("no marker {open}"))
            + open.len();
        let b = a + fresh[a..].find(close).expect("end marker");
        fresh.replace_range(a..b, &markdown(&cols));
    }
    if bless() {
        std::fs::write(&path, &fresh).unwrap();
        return;
    }
    assert!(
        fresh == text,
        "docs/dataset.md does not list the column table (GEARSWEEP_BLESS=1 rewrites it)"
    );
    // Every per-stage template names stage columns the way the writers do.
    assert_eq!(jobs::STAGE_GROUP.for_stage(2), "stage2_group");
    assert_eq!(columns::JOB_ID.for_stage(1), "job_id");
}

/// The CLI reference: every command's (and figure's) `--help`, one section each, after the
/// page's fixed introduction.
fn cli_reference() -> String {
    let mut page = String::from(
        "# CLI reference\n\n\
         Every command and flag, one section each: the binary's own `--help`, written here by\n\
         `GEARSWEEP_BLESS=1 cargo test --release --test integration docs::` and checked current\n\
         by the same test. What each command is for: the [user guide](../README.md).\n\n\
         Exit codes: 0 success; 1 the run failed (an I/O error, no job `ok`; `status` while jobs\n\
         are missing, `diff` when the datasets differ); 2 bad usage or bad input (a spec, a\n\
         gearbox, a flag), with one line on stderr naming the file, the field and the value.\n\
         Amplitudes: phenomenological dimensionless (relative to the mean mesh stiffness),\n\
         lumped in N ([amplitudes](../models/conventions.md#5-amplitudes)).\n",
    );
    let top = help_text(&[]);
    page.push_str(&format!("\n## gearsweep\n\n```text\n{top}```\n"));
    for c in help_commands(&top) {
        let text = help_text(&[&c]);
        page.push_str(&format!("\n## {c}\n\n```text\n{text}```\n"));
        for sub in help_commands(&text) {
            let t = help_text(&[&c, &sub]);
            page.push_str(&format!("\n### {c} {sub}\n\n```text\n{t}```\n"));
        }
    }
    page
}

#[test]
fn the_cli_reference_is_every_commands_help() {
    let path = root().join("docs/reference/cli.md");
    let fresh = cli_reference();
    if bless() {
        std::fs::write(&path, &fresh).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        text == fresh,
        "docs/reference/cli.md is not the binary's --help (GEARSWEEP_BLESS=1 rewrites it)"
    );
    assert!(fresh.matches("\n## ").count() > 12);
}
