//! The real binary: outputs, exit codes and one-line errors.

use crate::common;

use common::{fresh_dir, gearsweep, stderr, stdout};

/// Bad input: exit 2, one line on stderr naming what is wrong, nothing on stdout, no panic.
fn assert_usage_error(args: &[&str], want: &str) {
    let o = gearsweep(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(e.contains(want), "{args:?}: '{e}' should contain '{want}'");
    assert!(
        !e.contains("panicked") && !e.contains("internal error"),
        "{args:?}: {e}"
    );
    assert!(stdout(&o).is_empty(), "{args:?}");
}

#[test]
fn spectrum_csv_has_the_sidebands_columns_and_parses() {
    let o = gearsweep(&["spectrum", "--preset", "feki2017-case2", "--csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let mut rows = out.lines();
    assert_eq!(
        rows.next().unwrap(),
        "model,stage,group,k,q,l,r,freq_hz,amplitude,phase_rad,phasing,sensor,sensor_amplitude,sensor_phase_rad,shared"
    );
    let mut n = 0;
    for r in rows {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f.len(), 15);
        assert_eq!(f[11], "0", "one sensor");
        let shared: u16 = f[14].parse().unwrap();
        assert!(shared >= 1);
        assert_eq!(f[0], "phenomenological");
        let stage: u8 = f[1].parse().unwrap();
        assert_eq!(f[2], if stage == 1 { "B" } else { "A" });
        let k: i32 = f[3].parse().unwrap();
        let q: i32 = f[4].parse().unwrap();
        let l: i32 = f[5].parse().unwrap();
        assert_eq!(f[6], "0", "a healthy design has no fault orders");
        let p: f64 = f[10].parse().unwrap();
        assert!(p > 1e-9 && p <= 1.0 + 1e-12);
        // Group B stage 1 (Zr1 = 152, N = 3): only (152 k + q + 90 l) mod 3 == 0 is written.
        if stage == 1 {
            assert_eq!((152 * k + q + 90 * l).rem_euclid(3), 0);
        }
        n += 1;
    }
    assert!(n > 50);
    let all = gearsweep(&["spectrum", "--preset", "feki2017-case2", "--csv", "--all"]);
    // 3 x 13 x 7 stage-1 lines, 3 x 13 stage-2 lines and stage 1's 13 x 3 cross-stage lines
    // (k = 0, exact zeros in this model, written with --all only).
    assert_eq!(stdout(&all).lines().count() - 1, 351);
}

#[test]
fn spectrum_text_table_names_groups_and_frequencies() {
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.spacing_deg=[0, 120, 240]",
        "--harmonics",
        "1",
        "--sidebands",
        "3",
        "--intermod",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("group A"), "{out}");
    assert!(out.contains("fp = 132.0053 Hz"), "{out}");
    // k = 1, Q = 3, L = 0: stage 1 keeps q = -3, 0, 3 and stage 2 the same: 6 lines.
    assert!(out.contains("# 6 lines"), "{out}");
}

#[test]
fn classify_prints_group_and_reasons() {
    let o = gearsweep(&[
        "classify",
        "--ring-teeth",
        "150",
        "--planets",
        "3",
        "--spacing-deg",
        "0,118,242",
    ]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(out.starts_with("group D"), "{out}");
    assert!(
        out.contains("planet 2 at 118.000 deg; equal spacing needs 120.000 deg"),
        "{out}"
    );
    let o = gearsweep(&[
        "classify",
        "--ring-teeth",
        "152",
        "--planets",
        "3",
        "--sun-teeth",
        "21",
    ]);
    let out = stdout(&o);
    assert!(
        out.starts_with("group B") && out.contains("cannot be mounted"),
        "{out}"
    );
}

#[test]
fn params_lists_the_contract_paths() {
    let out = stdout(&gearsweep(&["params"]));
    for p in [
        "input_speed_hz",
        "stage1.ring_teeth",
        "stage2.sun_teeth",
        "stage1.planet_teeth",
        "stage1.planets",
        "stage1.spacing_deg",
        "stage1.load_share",
        "stage1.sun_mesh_stiffness",
        "stage2.ring_mesh_stiffness",
        "stage1.pressure_deg",
        "stage2.helix_deg",
    ] {
        assert!(
            out.lines().any(|l| l.split_whitespace().next() == Some(p)),
            "{p} missing"
        );
    }
}

#[test]
fn bad_input_is_exit_2_with_one_line() {
    let dir = fresh_dir("cli", "bad-input");
    let bad_toml = dir.join("bad.toml");
    std::fs::write(&bad_toml, "input_speed_hz = = 3\n").unwrap();
    let bad_value = dir.join("value.toml");
    std::fs::write(
        &bad_value,
        "extends = \"feki2017-case1\"\n[stage1]\nplanets = -2\n",
    )
    .unwrap();
    let b = |p: &std::path::Path| p.display().to_string();
    assert_usage_error(&["spectrum", "--preset", "nope"], "unknown preset 'nope'");
    assert_usage_error(&["spectrum"], "--preset");
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--gearbox",
            "x.toml",
        ],
        "cannot be used with",
    );
    assert_usage_error(
        &["spectrum", "--gearbox", "/no/such/file.toml"],
        "/no/such/file.toml: cannot read",
    );
    assert_usage_error(
        &["spectrum", "--gearbox", &b(&bad_toml)],
        &format!("{}:1:", b(&bad_toml)),
    );
    assert_usage_error(
        &["spectrum", "--gearbox", &b(&bad_value)],
        "stage1.planets = -2",
    );
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--set",
            "stage1.ring_teeth",
        ],
        "PATH=VALUE",
    );
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--set",
            "stage1.ring_teeth=-150",
        ],
        "stage1.ring_teeth = -150",
    );
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--set",
            "stage9.ring_teeth=150",
        ],
        "unknown parameter path",
    );
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--set",
            "stage1.ring_teeth=152",
        ],
        "infeasible design",
    );
    assert_usage_error(
        &["spectrum", "--preset", "feki2017-case1", "--harmonics", "0"],
        "--harmonics = 0",
    );
    assert_usage_error(
        &[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--sidebands",
            "-1",
        ],
        "sidebands",
    );
    assert_usage_error(
        &["classify", "--ring-teeth", "0", "--planets", "3"],
        "--ring-teeth = 0",
    );
    assert_usage_error(
        &[
            "classify",
            "--ring-teeth",
            "150",
            "--planets",
            "3",
            "--spacing-deg",
            "0,120",
        ],
        "--spacing-deg = [0, 120]",
    );
    assert_usage_error(
        &[
            "classify",
            "--ring-teeth",
            "150",
            "--planets",
            "3",
            "--spacing-deg",
            "0,x,2",
        ],
        "spacing-deg",
    );
    assert_usage_error(
        &[
            "classify",
            "--ring-teeth",
            "150",
            "--planets",
            "3",
            "--phase-tol",
            "nan",
        ],
        "--phase-tol",
    );
    assert_usage_error(&["frobnicate"], "frobnicate");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn infeasible_design_runs_with_a_warning_under_warn() {
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.ring_teeth=152",
        "--set",
        "assembly=warn",
        "--csv",
    ]);
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("warning") && e.contains("cannot be mounted"),
        "{e}"
    );
}

#[test]
fn modes_csv_and_lumped_spectrum() {
    let o = gearsweep(&["modes", "--preset", "feki2017-case1", "--csv"]);
    assert!(o.status.success());
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("mode,frequency_hz,family"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 72);
    assert_eq!(rows[0][2], "rigid");
    let families = [
        "rigid",
        "rotational-axial",
        "translational-tilting",
        "planet",
        "mixed",
    ];
    assert!(rows.iter().all(|r| families.contains(&r[2].as_str())));
    let text = stdout(&gearsweep(&["modes", "--preset", "feki2017-case2"]));
    assert!(
        text.contains("translational-tilting") && text.contains("multiplicity"),
        "{text}"
    );
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--model",
        "lumped",
        "--csv",
        "--harmonics",
        "1",
        "--sidebands",
        "3",
        "--intermod",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    // k = 1, q = -3..3, l = 0: 7 stage-1 and 7 stage-2 lines, all written.
    assert_eq!(out.lines().count(), 1 + 14);
    assert!(out.lines().skip(1).all(|l| l.starts_with("lumped,")));
}

/// The library refuses with typed reasons; the command line names the flag that would change
/// the answer.
#[test]
fn dataset_refusals_name_the_flag_that_helps() {
    let dir = fresh_dir("cli", "refusals");
    let spec =
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 7.0]\n";
    let out = common::dataset(&dir, "a", spec, &[]);
    let file = dir.join("a.toml");
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    assert_usage_error(
        &["run", f, "--out", o, "--quiet"],
        "already holds results of this sweep (shard 0/1); use --resume to continue or --overwrite to start again",
    );
    let other = dir.join("b.toml");
    std::fs::write(&other, spec.replace("7.0", "8.0")).unwrap();
    assert_usage_error(
        &["run", other.to_str().unwrap(), "--out", o, "--quiet"],
        "; choose another --out, or --overwrite to replace it",
    );
    assert_usage_error(
        &["run", f, "--out", o, "--quiet", "--shard", "0/2"],
        "was started with 1 shard(s); this run uses 2: run every shard with --shard K/1",
    );
    let junk = dir.join("junk");
    std::fs::create_dir_all(&junk).unwrap();
    std::fs::write(junk.join("x.txt"), "x").unwrap();
    assert_usage_error(
        &["run", f, "--out", junk.to_str().unwrap(), "--quiet"],
        "holds no gearsweep manifest.json; refusing to write there (choose an empty or new --out)",
    );
}
