//! `docs/dataset.md` holds the column tables of `store::columns`, rendered: a column added,
//! renamed or retyped in the table shows in the user's docs or fails here
//! (`GEARSWEEP_BLESS=1` rewrites the tables).

use gearsweep::store::columns::{self, jobs, markdown, sidebands, signals, Column};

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
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/dataset.md");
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
    if std::env::var_os("GEARSWEEP_BLESS").is_some_and(|v| v == "1") {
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
