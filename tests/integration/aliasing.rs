//! A signal sample rate that aliases lines (a line above half the rate) is said: by
//! `gearsweep signal` (the highest line and the Nyquist frequency), and for a sweep with
//! `[output] signals` by `plan` and the run's summary (the jobs it affects).

use crate::common::{fresh_dir, gearsweep, stderr, stdout};

/// The number (digits and a point) that follows `after` in `text`.
fn number_after(text: &str, after: &str) -> f64 {
    let i = text
        .find(after)
        .unwrap_or_else(|| panic!("no `{after}` in {text}"))
        + after.len();
    text[i..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect::<String>()
        .parse()
        .unwrap()
}

#[test]
fn signal_warns_when_the_rate_aliases_a_line() {
    let dir = fresh_dir("aliasing", "signal");
    let out = dir.join("x.csv");
    let o = |rate: &str| {
        gearsweep(&[
            "signal",
            "--preset",
            "feki2017-case1",
            "--rate",
            rate,
            "--seconds",
            "0.2",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let low = o("500");
    assert!(low.status.success(), "{}", stderr(&low));
    let err = stderr(&low);
    let warn = err
        .lines()
        .find(|l| l.contains("warning"))
        .unwrap_or_else(|| panic!("no warning: {err}"));
    assert!(warn.contains("Nyquist frequency 250 Hz"), "{warn}");
    let top = number_after(warn, "the highest is at ");
    assert!(top > 250.0, "{warn}");
    // The highest line named is a line of the design's spectrum (the same default range).
    let table = stdout(&gearsweep(&["spectrum", "--preset", "feki2017-case1"]));
    let freqs: Vec<f64> = table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("stage"))
        .filter_map(|l| l.split_whitespace().nth(6)?.parse().ok())
        .collect();
    assert!(
        freqs.iter().any(|f| (f - top).abs() < 0.06),
        "{top} Hz not in the spectrum:\n{table}"
    );
    // A rate above twice it: no warning; the file is written either way.
    let high = o(&format!("{}", (2.0 * top).ceil() + 10.0));
    assert!(high.status.success());
    assert!(!stderr(&high).contains("warning"), "{}", stderr(&high));
    assert!(out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_and_run_count_the_jobs_whose_signals_alias() {
    let dir = fresh_dir("aliasing", "sweep");
    let file = dir.join("s.toml");
    // Ten speeds from 5 to 10 Hz: the highest line (stage 1, harmonic 2, a few sidebands)
    // scales with the speed, so a rate of 400 Hz aliases some jobs or all.
    std::fs::write(
        &file,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\n\
         range = { from = 5.0, to = 10.0, steps = 10 }\n\
         [output]\nharmonics = 2\nsidebands = 2\nintermod = 0\n\
         signals = { rate = 400, seconds = 0.1 }\n",
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let plan = stdout(&gearsweep(&["plan", f]));
    let out = dir.join("out");
    let run = gearsweep(&["run", f, "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", stderr(&run));
    let err = stderr(&run);
    let line = err
        .lines()
        .find(|l| l.contains("alias"))
        .unwrap_or_else(|| panic!("no aliasing line: {err}"));
    let n = number_after(line, "the signals of ");
    assert!(line.contains("Nyquist frequency 200 Hz"), "{line}");
    // The count is the jobs whose rows carry the warning.
    let jobs = crate::common::parquet::read_batches(&out.join("jobs"));
    let warned: usize = jobs
        .iter()
        .map(|b| {
            use arrow_array::Array;
            let w = b.column_by_name("warnings").expect("warnings column");
            let w = w
                .as_any()
                .downcast_ref::<arrow_array::StringArray>()
                .unwrap();
            (0..w.len())
                .filter(|&i| w.is_valid(i) && w.value(i).contains("alias"))
                .count()
        })
        .sum();
    assert!(warned > 0);
    assert_eq!(n as usize, warned, "{line}");
    // The plan counts the same jobs (every job examined in so small a plan).
    assert!(
        plan.contains(&format!(
            "warning: about {warned} of 10 jobs have lines above the Nyquist frequency 200 Hz"
        )),
        "{plan}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
