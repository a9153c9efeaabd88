//! Shared test helpers: the real binary, temporary directories, sweeps run into datasets,
//! Parquet parts read back ([`parquet`]), and shared test designs.
#![allow(dead_code)]

pub mod parquet;
pub mod reference;

use gearsweep::gearbox::{self, Design, Gearbox, Override, Source};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the real binary with `args` and waits for it.
pub fn gearsweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args(args)
        .output()
        .unwrap()
}

/// The binary's standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The binary's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `gearsweep run SPEC --out OUT --quiet EXTRA...`.
pub fn run_sweep(spec: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", spec, "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    gearsweep(&args)
}

/// Writes the sweep `spec` (TOML text) to `dir/NAME.toml`, runs it into `dir/NAME` with
/// `extra` flags, asserts it succeeded, and returns the dataset directory.
pub fn dataset(dir: &Path, name: &str, spec: &str, extra: &[&str]) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, spec).unwrap();
    let out = dir.join(name);
    let o = run_sweep(file.to_str().unwrap(), &out, extra);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// The path of a test's scratch directory (`group` names the test file), removed if it
/// exists: unique per process, test file and name.
pub fn fresh_path(group: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gearsweep-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A new empty directory for one test (`group` names the test file).
pub fn fresh_dir(group: &str, name: &str) -> PathBuf {
    let d = fresh_path(group, name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A preset with `--set`-style overrides, validated.
pub fn design(preset: &str, sets: &[&str]) -> Design {
    let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearbox::load(&Source::Preset(preset.into()), &sets).unwrap()
}

/// A preset gearbox, typed but not validated.
pub fn gearbox(preset: &str) -> Gearbox {
    gearbox::preset(preset).unwrap()
}

/// Group C stage 1 (30/60/150 at [0, 108, 240]: gamma = 0, 45, 100) with unequal loads on both
/// stages.
pub fn group_c_unequal() -> Design {
    design("feki2017-case1", GROUP_C_UNEQUAL)
}

/// The overrides of [`group_c_unequal`] on `feki2017-case1`.
pub const GROUP_C_UNEQUAL: &[&str] = &[
    "stage1.sun_teeth=30",
    "stage1.planet_teeth=60",
    "stage1.spacing_deg=[0, 108, 240]",
    "stage1.load_share=[1.0, 0.8, 1.3]",
    "stage2.load_share=[1.1, 0.9, 1.0]",
];

/// Group D stage 1 (30/60/150 at [0, 118, 242]) with unequal loads, explicit mesh harmonics,
/// a sensor angle, a wide window, and a four-planet stage 2 (common intermodulation pairing).
pub fn group_d_unequal() -> Design {
    design("feki2017-case1", GROUP_D_UNEQUAL)
}

/// The overrides of [`group_d_unequal`] on `feki2017-case1`.
pub const GROUP_D_UNEQUAL: &[&str] = &[
    "stage1.sun_teeth=30",
    "stage1.planet_teeth=60",
    "stage1.spacing_deg=[0, 118, 242]",
    "stage1.load_share=[0.9, 1.2, 1.0]",
    "stage1.sensor_angle_deg=17",
    "stage1.window_factor=1.3",
    "stage1.mesh_amplitudes=[1.0, 0.4, 0.2]",
    "stage1.mesh_phases_deg=[0, 30, -60]",
    "stage2.planets=4",
    "stage2.load_share=[1.0, 0.7, 1.2, 0.9]",
    "stage2.sensor_angle_deg=-40",
    "assembly=\"ignore\"",
];

/// Tolerance of the analytic-vs-synthesized check, relative to the strongest line.
pub const SYNTH_TOL: f64 = 1e-9;

/// Every line of `d`'s phenomenological spectrum (cancelled ones included) against the FFT
/// bin of one exact period of its synthesized time signal (`alias_sidebands` carrier orders
/// resolved): the full analytic coefficient at the line's frequency
/// ([`gearsweep::phenomenological::Model::coefficient_at`]) must equal the bin to
/// [`SYNTH_TOL`] of the strongest line. Returns the lines and the worst relative error.
pub fn check_synthesis_with(
    name: &str,
    d: &Design,
    range: gearsweep::spectrum::OutputRange,
    alias_sidebands: i64,
) -> (Vec<gearsweep::spectrum::Line>, f64) {
    use gearsweep::phenomenological::synth::{
        estimate_line, fft_coefficients, synthesize, SynthesisSettings,
    };
    let model = gearsweep::phenomenological::Model::new(d, &range);
    let lines = model.spectrum(true);
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    assert!(max > 0.0, "{name}: no line");
    let synth = synthesize(&model, &SynthesisSettings { alias_sidebands });
    let coeffs = fft_coefficients(&synth.samples);
    let mut worst = 0.0_f64;
    for l in &lines {
        let idx = model.freq_index(l.stage, l.k.into(), l.q.into(), l.l.into(), l.r.into());
        let analytic = model.coefficient_at(idx);
        let measured = estimate_line(&coeffs, idx);
        let err = (analytic - measured).norm() * 2.0;
        worst = worst.max(err / max);
        assert!(
            err <= SYNTH_TOL * max,
            "{name}: line stage {} (k, q, l, r) = ({}, {}, {}, {}) at {} Hz: analytic {analytic}, FFT {measured}",
            l.stage, l.k, l.q, l.l, l.r, l.freq_hz
        );
    }
    (lines, worst)
}

/// The largest absolute difference between two signals and the first one's peak `|x|`.
pub fn worst_and_peak(x: &[f64], y: &[f64]) -> (f64, f64) {
    let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (worst, peak)
}

/// The subcommands a help text lists under `Commands:` (without `help`).
pub fn help_commands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// `gearsweep ARGS --help`, which must succeed.
pub fn help_text(args: &[&str]) -> String {
    let mut a = args.to_vec();
    a.push("--help");
    let o = gearsweep(&a);
    assert!(o.status.success(), "{a:?}: {}", stderr(&o));
    stdout(&o)
}
