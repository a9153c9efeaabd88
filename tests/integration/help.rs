//! Every `--help` against the code: each subcommand's help (and each figure's) prints, none
//! says the lumped model is Newmark only or that its signals have no faults, and `plot`'s
//! description names every figure the binary has. The lists of commands and figures come
//! from the binary's own `Commands:` sections, not from a copy of the code.

use crate::common::{help_commands as commands, help_text as help};

/// Every help text: the top level, each command, each figure.
fn every_help() -> Vec<(String, String)> {
    let top = help(&[]);
    let mut out = vec![("gearsweep".to_string(), top.clone())];
    for c in commands(&top) {
        let text = help(&[&c]);
        for sub in commands(&text) {
            out.push((format!("{c} {sub}"), help(&[&c, &sub])));
        }
        out.push((c, text));
    }
    out
}

#[test]
fn every_command_prints_its_help() {
    let all = every_help();
    let names: Vec<&str> = all.iter().map(|(n, _)| n.as_str()).collect();
    // The binary has more than a handful of commands and at least the figure subcommands of
    // `plot`; a parser that finds nothing must fail.
    assert!(names.len() > 12, "{names:?}");
    assert!(names.iter().any(|n| n.starts_with("plot ")), "{names:?}");
}

#[test]
fn no_help_says_the_lumped_model_is_newmark_only_or_has_no_faults() {
    let mut stale = Vec::new();
    for (name, text) in every_help() {
        for line in text.lines() {
            let l = line.to_lowercase();
            // Newmark is the alternative method; a line naming it names the default too.
            if l.contains("newmark") && !l.contains("harmonic balance") {
                stale.push(format!("{name}: {line}"));
            }
            // Lumped signals and spectra carry tooth faults.
            if l.contains("lumped")
                && l.contains("fault")
                && (l.contains("not for") || l.contains("no fault") || l.contains("without fault"))
            {
                stale.push(format!("{name}: {line}"));
            }
        }
    }
    assert!(stale.is_empty(), "stale help: {stale:#?}");
}

#[test]
fn the_lumped_help_states_its_amplitude_unit() {
    let text = help(&["spectrum"]);
    let lumped = text
        .lines()
        .find(|l| l.trim_start().starts_with("- lumped:"))
        .expect("spectrum --help lists the lumped model");
    assert!(lumped.contains(" N"), "{lumped}");
    assert!(
        lumped.to_lowercase().contains("harmonic balance"),
        "{lumped}"
    );
}

#[test]
fn plot_help_names_every_figure_it_has() {
    let plot = help(&["plot"]);
    let kinds = commands(&plot);
    assert!(kinds.len() >= 2, "{kinds:?}");
    // The description of `plot`: its help's first paragraph, and its line in the top help.
    let about = plot.split("\n\n").next().unwrap().to_string();
    let top = help(&[]);
    let line = top
        .lines()
        .find(|l| l.trim_start().starts_with("plot "))
        .expect("plot in the command list")
        .to_string();
    for k in &kinds {
        let named = format!("`{k}`");
        assert!(
            about.contains(&named),
            "plot --help does not name {k}: {about}"
        );
        assert!(
            line.contains(&named),
            "gearsweep --help does not name {k}: {line}"
        );
    }
}
