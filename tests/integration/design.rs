//! Plausibility of a design through the binary (issue 28, items 6, 8, 10, 11): the
//! centre-distance rule under each assembly policy, `classify` of a gearbox stage and its list
//! syntax, bodies sized by the geometry against closed forms, the warnings (mesh frequency,
//! a preset's bodies on other gears, a range of one value), group B's wording against the
//! model's line table, and a one-stage gearbox through every command.

use crate::common;

use common::{fresh_dir, gearsweep, stderr, stdout};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn ok(args: &[&str]) -> (String, String) {
    let o = gearsweep(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    (stdout(&o), stderr(&o))
}

fn usage(args: &[&str]) -> String {
    let o = gearsweep(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

/// The planet tooth deficit `Zr - Zs - 2 Zp` decides: classify accepts `|D| <= 2` and refuses
/// the rest with the numbers, for deficits -4..4 around two sun/ring pairs.
#[test]
fn classify_applies_the_centre_distance_rule() {
    for (zs, zr) in [(21i64, 150i64), (22, 152)] {
        for zp in 60..70i64 {
            let d = zr - zs - 2 * zp;
            let args = [
                "classify",
                "--ring-teeth",
                &zr.to_string(),
                "--planets",
                "3",
                "--sun-teeth",
                &zs.to_string(),
                "--planet-teeth",
                &zp.to_string(),
            ];
            let o = gearsweep(&args);
            if d.abs() <= 2 {
                assert!(o.status.success(), "{args:?}: {}", stderr(&o));
                assert!(
                    stdout(&o).contains(&format!("Zr - Zs - 2 Zp = {d} teeth")),
                    "{}",
                    stdout(&o)
                );
            } else {
                assert_eq!(o.status.code(), Some(2), "{args:?}");
                let e = stderr(&o);
                assert!(e.contains(&format!("= {d} teeth")), "{e}");
                assert!(e.lines().count() == 1, "{e}");
            }
        }
    }
    // A ring not larger than its sun, or its planets.
    let e = usage(&[
        "classify",
        "--ring-teeth",
        "20",
        "--planets",
        "3",
        "--sun-teeth",
        "24",
    ]);
    assert!(
        e.contains("--ring-teeth = 20") && e.contains("sun (24)"),
        "{e}"
    );
    let e = usage(&[
        "classify",
        "--ring-teeth",
        "40",
        "--planets",
        "3",
        "--planet-teeth",
        "40",
    ]);
    assert!(e.contains("planets (40)"), "{e}");
}

/// The design (`Zs + 2 Zp = 84` against `Zr = 96`): refused under `require` with the
/// reason, a warning under `warn`, silent under `ignore`; in a sweep an infeasible row.
#[test]
fn a_planet_off_the_centre_distance_follows_the_assembly_policy() {
    let sets = [
        "--set",
        "stage1.sun_teeth=24",
        "--set",
        "stage1.planet_teeth=30",
        "--set",
        "stage1.ring_teeth=96",
    ];
    let reason = "Zr - Zs - 2 Zp = 96 - 84 = 12 teeth";
    let with = |policy: &str| {
        let mut a = vec!["spectrum", "--preset", "feki2017-case1", "--harmonics", "1"];
        a.extend(sets);
        let p = format!("assembly={policy}");
        a.extend(["--set", &p]);
        gearsweep(&a)
    };
    let o = with("require");
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).is_empty());
    let e = stderr(&o);
    assert!(e.contains("infeasible design") && e.contains(reason), "{e}");
    assert!(e.contains("planets need 35 to 37 teeth"), "{e}");
    let o = with("warn");
    assert!(o.status.success());
    assert!(stderr(&o).contains(reason), "{}", stderr(&o));
    let o = with("ignore");
    assert!(o.status.success());
    assert!(!stderr(&o).contains(reason), "{}", stderr(&o));
    // A sweep: the job off the centre distance is an infeasible row with the reason.
    let dir = fresh_dir("design", "centre-sweep");
    let spec = dir.join("s.toml");
    std::fs::write(
        &spec,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"stage1.planet_teeth\"\nvalues = [64, 30]\n\
         [output]\nharmonics = 1\nsidebands = 1\nintermod = 0\n",
    )
    .unwrap();
    let out = dir.join("ds");
    let (_, e) = ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("1 ok, 0 failed, 1 infeasible"), "{e}");
    assert!(e.contains("do not fit the centre distance"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// `classify` of a gearbox stage says what the flags with that stage's numbers say; `--set`
/// applies; the list syntax of `--set` and the older comma list give the same answer.
#[test]
fn classify_takes_a_gearbox_stage_and_the_set_list_syntax() {
    let (by_stage, _) = ok(&["classify", "--preset", "feki2017-case2", "--stage", "2"]);
    let (by_flags, _) = ok(&[
        "classify",
        "--ring-teeth",
        "90",
        "--planets",
        "3",
        "--sun-teeth",
        "27",
        "--planet-teeth",
        "31",
    ]);
    assert_eq!(by_stage, by_flags);
    assert!(by_stage.contains("Zr - Zs - 2 Zp = 1 teeth"), "{by_stage}");
    let (one, _) = ok(&["classify", "--preset", "feki2017-case2"]);
    assert!(one.starts_with("group B"), "{one}");
    let (set, _) = ok(&[
        "classify",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.spacing_deg=[0, 118, 242]",
        "--set",
        "assembly=warn",
    ]);
    let list = ["[0, 118, 242]", "0,118,242", "[0.0, 118, 242.0]"];
    for l in list {
        let (flags, _) = ok(&[
            "classify",
            "--ring-teeth",
            "150",
            "--planets",
            "3",
            "--sun-teeth",
            "21",
            "--planet-teeth",
            "64",
            "--spacing-deg",
            l,
        ]);
        assert_eq!(flags, set, "{l}");
        assert!(flags.starts_with("group D") && flags.contains("cannot be mounted"));
    }
    let e = usage(&["classify", "--preset", "feki2017-case1", "--stage", "3"]);
    assert!(e.contains("--stage 3") && e.contains("2 stage(s)"), "{e}");
    let e = usage(&[
        "classify",
        "--ring-teeth",
        "150",
        "--planets",
        "3",
        "--spacing-deg",
        "[0, 118",
    ]);
    assert!(e.contains("'[0, 118, 242]'"), "{e}");
    let e = usage(&[
        "classify",
        "--preset",
        "feki2017-case1",
        "--ring-teeth",
        "150",
    ]);
    assert!(e.contains("--ring-teeth"), "{e}");
    // Under require, a gearbox stage off the centre distance is refused as by the flags.
    let e = usage(&[
        "classify",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.planet_teeth=30",
    ]);
    assert!(e.contains("= 69 teeth"), "{e}");
}

/// The bodies of a `modes` header: per stage, per body, (mass, I/Rb^2, J/Rb^2) in kg.
fn bodies(modes_out: &str) -> Vec<Vec<[f64; 3]>> {
    modes_out
        .lines()
        .filter(|l| l.starts_with("# stage ") && l.contains(" bodies ("))
        .map(|l| {
            let (_, rest) = l.split_once("): ").unwrap();
            rest.split("), ")
                .map(|b| {
                    let nums: Vec<f64> = b
                        .split([' ', ',', ')'])
                        .filter_map(|w| w.parse().ok())
                        .collect();
                    assert_eq!(nums.len(), 3, "{b}");
                    [nums[0], nums[1], nums[2]]
                })
                .collect()
        })
        .collect()
}

fn modes_bodies(args: &[&str]) -> Vec<Vec<[f64; 3]>> {
    let mut a = vec!["modes"];
    a.extend_from_slice(args);
    bodies(&ok(&a).0)
}

/// `bodies = "from-geometry"`: a spur stage's sun and planet are solid cylinders
/// `pi r^2 b rho` of the pitch radius `r = m Z / 2` (1e-12), the ring a rim of 5 modules,
/// the carrier a disc of the carrier radius and half the face width, inertias over the base
/// radii; and for the presets' geometry every mass within a factor 3.2 of the preset's.
#[test]
fn bodies_from_geometry_are_steel_cylinders() {
    let rho = 7850.0;
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{what}: {a} against {b}");
    };
    let (m, b, alpha) = (0.008, 0.05, 20f64.to_radians());
    let (zs, zp, zr) = (24.0, 36.0, 96.0);
    let got = modes_bodies(&[
        "--preset",
        "feki2017-case1",
        "--set",
        "stage2.bodies=from-geometry",
        "--set",
        "stage2.helix_deg=0",
        "--set",
        "stage2.module_mm=8",
        "--set",
        "stage2.face_width_mm=50",
        "--set",
        "stage2.sun_teeth=24",
        "--set",
        "stage2.planet_teeth=36",
        "--set",
        "stage2.ring_teeth=96",
    ]);
    let [carrier, ring, sun, planet] = [got[1][0], got[1][1], got[1][2], got[1][3]];
    for (body, z) in [(sun, zs), (planet, zp)] {
        let r: f64 = m * z / 2.0;
        let mass = PI * r * r * b * rho;
        let rb2 = (r * alpha.cos()).powi(2);
        close(body[0], mass, "cylinder mass");
        close(body[2], mass * r * r / 2.0 / rb2, "cylinder J/Rb^2");
        close(body[1], mass * (3.0 * r * r + b * b) / 12.0 / rb2, "I/Rb^2");
    }
    let (ri, ro) = (m * zr / 2.0, m * zr / 2.0 + 5.0 * m);
    let mass = PI * (ro * ro - ri * ri) * b * rho;
    close(ring[0], mass, "ring rim mass");
    close(
        ring[2],
        mass * (ri * ri + ro * ro) / 2.0 / (ri * alpha.cos()).powi(2),
        "ring J",
    );
    let a = m * (zs + zr) / 4.0;
    let mass = PI * a * a * (b / 2.0) * rho;
    close(carrier[0], mass, "carrier disc mass");
    close(carrier[2], mass / 2.0, "carrier J/a^2");
    // Stage 1 was left as given: the preset's Table 2 bodies.
    assert_eq!(got[0][0], [2500.0, 639.5, 1279.0]);
    // The presets' own geometry: within the factor 3.2 the bodies docs state.
    for p in ["feki2017-case1", "feki2017-case2"] {
        let given = modes_bodies(&["--preset", p]);
        let derived = modes_bodies(&[
            "--preset",
            p,
            "--set",
            "stage1.bodies=from-geometry",
            "--set",
            "stage2.bodies=from-geometry",
        ]);
        for (gs, ds) in given.iter().zip(&derived) {
            for (g, d) in gs.iter().zip(ds) {
                let f = d[0] / g[0];
                assert!((1.0 / 3.2..=3.2).contains(&f), "{p}: {d:?} against {g:?}");
            }
        }
    }
}

/// `stageS.bodies` from a gearbox file and as a sweep axis (a string axis): the lumped lines
/// change with it, the phenomenological ones do not.
#[test]
fn bodies_can_be_set_in_a_file_and_swept() {
    let dir = fresh_dir("design", "bodies-axis");
    let file = dir.join("g.toml");
    std::fs::write(
        &file,
        "extends = \"feki2017-case1\"\n[stage1]\nbodies = \"from-geometry\"\n",
    )
    .unwrap();
    let from_file = modes_bodies(&["--gearbox", file.to_str().unwrap()]);
    let from_set = modes_bodies(&[
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.bodies=from-geometry",
    ]);
    assert_eq!(from_file, from_set);
    assert!(from_file[0][0][0] != 2500.0);
    let spec = dir.join("s.toml");
    std::fs::write(
        &spec,
        "base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
         [[axis]]\nparam = \"stage1.bodies\"\nvalues = [\"as-given\", \"from-geometry\"]\n\
         [output]\nharmonics = 1\nsidebands = 1\nintermod = 0\n",
    )
    .unwrap();
    let out = dir.join("ds");
    ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    // The mean amplitude of the mesh line per value of stage1.bodies, per model.
    let means = |model: &str| -> Vec<(String, f64)> {
        let (text, _) = ok(&[
            "summary",
            out.to_str().unwrap(),
            "--line",
            "1,0,0",
            "--model",
            model,
            "--by",
            "stage1.bodies",
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["by"] == "stage1_bodies")
            .map(|r| {
                (
                    r["value"].as_str().unwrap().to_string(),
                    r["amplitude"]["mean"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let lumped = means("lumped");
    let phen = means("phenomenological");
    assert_eq!(lumped.len(), 2, "{lumped:?}");
    assert_eq!(phen.len(), 2, "{phen:?}");
    assert!(
        lumped.iter().any(|(v, _)| v == "from-geometry"),
        "{lumped:?}"
    );
    let (a, b) = (lumped[0].1, lumped[1].1);
    assert!((a - b).abs() > 1e-6 * a.abs(), "{lumped:?}");
    assert_eq!(phen[0].1, phen[1].1, "{phen:?}");
    std::fs::remove_dir_all(dir).ok();
}

/// A file that `extends` a preset and changes its gears keeps the preset's bodies and says so
/// on stderr; the same file with `bodies = "from-geometry"`, or with the gears of a preset
/// that has those bodies, says nothing.
#[test]
fn extending_a_preset_with_other_gears_warns_about_its_bodies() {
    let dir = fresh_dir("design", "extends");
    let write = |name: &str, body: &str| -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, format!("extends = \"feki2017-case1\"\n{body}")).unwrap();
        p
    };
    let small = "[stage1]\nsun_teeth = 24\nplanet_teeth = 36\nring_teeth = 96\n";
    // (file, the carrier mass the warning names, if it warns)
    let cases = [
        (write("small.toml", small), Some("stage 1: the lumped model's carrier 2500 kg")),
        (
            write("module.toml", "[stage2]\nmodule_mm = 10.0\n"),
            Some("stage 2: the lumped model's carrier 2000 kg"),
        ),
        (
            write("small-geo.toml", &format!("{small}bodies = \"from-geometry\"\n")),
            None,
        ),
        (
            write(
                "case2.toml",
                "input_speed_hz = 6.9\n[stage1]\nsun_teeth = 22\nplanet_teeth = 65\nring_teeth = 152\n",
            ),
            None,
        ),
    ];
    for (file, warning) in &cases {
        for cmd in [["spectrum", "--harmonics"], ["modes", "--csv"]] {
            let mut a = vec![cmd[0], "--gearbox", file.to_str().unwrap(), cmd[1]];
            if cmd[0] == "spectrum" {
                a.push("1");
            }
            let (_, e) = ok(&a);
            let said = e.contains("are preset feki2017-case1's")
                && e.contains("bodies = \"from-geometry\"");
            assert_eq!(said, warning.is_some(), "{file:?} {cmd:?}: {e}");
            if let Some(w) = warning {
                assert!(e.contains(w), "{e}");
            }
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

/// `input_speed_hz = 1500` (an rpm typed as Hz): stage 1's mesh frequency, `fs Zs / (Zs + Zr)
/// Zr`, is above 20 kHz and every command that takes the design says so on stderr.
#[test]
fn a_mesh_frequency_above_20_khz_warns_in_every_command() {
    let fp = 1500.0 * 21.0 / 171.0 * 150.0;
    let said = format!("{:.1} kHz", fp / 1e3);
    let dir = fresh_dir("design", "rpm");
    let spec = dir.join("s.toml");
    std::fs::write(
        &spec,
        "base = \"feki2017-case1\"\n[gearbox]\ninput_speed_hz = 1500\n[[axis]]\n\
         param = \"stage1.ring_mesh_stiffness\"\nvalues = [2e8]\n\
         [output]\nharmonics = 1\nsidebands = 1\nintermod = 0\n",
    )
    .unwrap();
    let sig = dir.join("sig.csv");
    let out = dir.join("ds");
    let svg = dir.join("p.svg");
    let set = ["--preset", "feki2017-case1", "--set", "input_speed_hz=1500"];
    let with = |cmd: &[&str], tail: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = cmd.iter().map(|s| s.to_string()).collect();
        v.extend(set.iter().map(|s| s.to_string()));
        v.extend(tail.iter().map(|s| s.to_string()));
        v
    };
    let commands: Vec<Vec<String>> = vec![
        with(&["spectrum"], &["--harmonics", "1"]),
        with(&["modes"], &["--csv"]),
        with(&["classify"], &[]),
        with(
            &["signal"],
            &[
                "--rate",
                "100000",
                "--seconds",
                "0.01",
                "--out",
                sig.to_str().unwrap(),
            ],
        ),
        with(&["plot", "spectrum"], &["--out", svg.to_str().unwrap()]),
        vec!["plan".into(), spec.to_str().unwrap().into()],
        vec![
            "run".into(),
            spec.to_str().unwrap().into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ],
    ];
    for c in &commands {
        let a: Vec<&str> = c.iter().map(String::as_str).collect();
        let (_, e) = ok(&a);
        let w: Vec<&str> = e.lines().filter(|l| l.contains("above 20 kHz")).collect();
        assert_eq!(w.len(), 1, "{a:?}: {e}");
        assert!(w[0].contains(&said) && w[0].contains("rpm"), "{a:?}: {e}");
    }
    // The preset's own speed says nothing.
    let (_, e) = ok(&["spectrum", "--preset", "feki2017-case1", "--harmonics", "1"]);
    assert!(!e.contains("kHz"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// `(k, q) -> amplitude` of a stage's lines in `spectrum --csv` (l = 0, r = 0).
fn lines(csv: &str, stage: &str) -> Vec<(i64, i64, f64)> {
    csv.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1] == stage && f[5] == "0" && f[6] == "0").then(|| {
                (
                    f[3].parse().unwrap(),
                    f[4].parse().unwrap(),
                    f[8].parse::<f64>().unwrap(),
                )
            })
        })
        .collect()
}

/// Group B's wording against the model's lines: `Zr mod N = N/2` (98 teeth, 4 planets) is
/// worded "symmetric", and the model's first-harmonic lines are symmetric about the mesh
/// frequency with no line at it; 97 teeth is worded "asymmetric" and its lines are not
/// symmetric; the wording's `q = ... mod N` names the orders the model keeps.
#[test]
fn group_b_wording_matches_the_model_lines() {
    for (zs, zp, zr) in [(22, 38, 98), (23, 37, 97), (22, 65, 152)] {
        let n = if zr == 152 { 3 } else { 4 };
        let set = |k: &str, v: i64| format!("stage1.{k}={v}");
        let sets = [
            set("sun_teeth", zs),
            set("planet_teeth", zp),
            set("ring_teeth", zr),
            set("planets", n),
        ];
        let mut a = vec!["classify", "--preset", "feki2017-case1"];
        for s in &sets {
            a.extend(["--set", s]);
        }
        let (text, _) = ok(&a);
        let wording = text.lines().next().unwrap().to_string();
        assert!(wording.starts_with("group B"), "{wording}");
        let mut a = vec![
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--csv",
            "--harmonics",
            "1",
            "--sidebands",
            "9",
            "--intermod",
            "0",
        ];
        for s in &sets {
            a.extend(["--set", s]);
        }
        let (csv, _) = ok(&a);
        let l1: Vec<(i64, f64)> = lines(&csv, "1")
            .into_iter()
            .filter(|&(k, _, amp)| k == 1 && amp > 1e-12)
            .map(|(_, q, amp)| (q, amp))
            .collect();
        assert!(!l1.is_empty());
        let amp = |q: i64| l1.iter().find(|x| x.0 == q).map(|x| x.1);
        let symmetric = l1
            .iter()
            .all(|&(q, a)| amp(-q).is_some_and(|b| (a - b).abs() <= 1e-9 * a));
        let says_symmetric = !wording.contains("asymmetric") && wording.contains("symmetric");
        assert_eq!(symmetric, says_symmetric, "{wording}: {l1:?}");
        assert_eq!(amp(0), None, "{wording}: no line at the mesh frequency");
        // The orders the wording names are the ones the model keeps (mod N).
        let r = zr % n;
        for &(q, _) in &l1 {
            assert_eq!((q + r).rem_euclid(n), 0, "{wording}: q = {q}");
        }
        if says_symmetric {
            assert!(
                wording.contains(&format!("+-{r}, +-{}", 3 * r)),
                "{wording}"
            );
        } else {
            assert!(
                wording.contains(&format!("= {} mod {n}", (n - r) % n)),
                "{wording}"
            );
        }
    }
}

/// The committed one-stage example (sweeps/one-stage-gearbox.toml and sweeps/one-stage.toml)
/// through every command: each succeeds, writes or prints stage-1 lines only, and a `--stage
/// 2` is refused naming the one stage.
#[test]
fn a_one_stage_gearbox_works_through_every_command() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let gb = root.join("one-stage-gearbox.toml");
    let spec = root.join("one-stage.toml");
    let g = gb.to_str().unwrap();
    let dir = fresh_dir("design", "one-stage");
    let ds = dir.join("ds");
    let d = ds.to_str().unwrap();
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (plan, _) = ok(&["plan", spec.to_str().unwrap()]);
    assert!(plan.contains("groups (stage 1)"), "{plan}");
    ok(&["run", spec.to_str().unwrap(), "--out", d, "--quiet"]);
    let (csv, _) = ok(&["spectrum", "--gearbox", g, "--csv", "--model", "lumped"]);
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(1) == Some("1")));
    assert!(csv.lines().count() > 10);
    let (classified, _) = ok(&["classify", "--gearbox", g]);
    assert!(classified.starts_with("group B"), "{classified}");
    let (modes, _) = ok(&["modes", "--gearbox", g]);
    assert_eq!(bodies(&modes).len(), 1);
    let (status, _) = ok(&["status", d]);
    assert!(status.contains("complete"), "{status}");
    let (diff, _) = ok(&["diff", d, d]);
    assert!(diff.contains("AGREE"), "{diff}");
    for m in ["phenomenological", "lumped"] {
        ok(&["sensitivity", d, "--line", "1,1,0", "--model", m]);
        ok(&["summary", d, "--line", "1,1,0", "--model", m]);
        ok(&[
            "plot",
            "map",
            "--dataset",
            d,
            "--x",
            "stage1.sun_mesh_stiffness",
            "--y",
            "stage1.ring_mesh_stiffness",
            "--line",
            "1,1,0",
            "--model",
            m,
            "--out",
            &p(&format!("map-{m}.svg")),
        ]);
        ok(&[
            "signal",
            "--gearbox",
            g,
            "--model",
            m,
            "--rate",
            "4000",
            "--seconds",
            "0.2",
            "--out",
            &p(&format!("sig-{m}.csv")),
        ]);
    }
    ok(&[
        "plot",
        "spectrum",
        "--gearbox",
        g,
        "--model",
        "both",
        "--stage",
        "1",
        "--out",
        &p("s.svg"),
    ]);
    ok(&[
        "plot",
        "spectrum",
        "--dataset",
        d,
        "--job",
        "0",
        "--out",
        &p("j.svg"),
    ]);
    ok(&[
        "signal",
        "--dataset",
        d,
        "--job",
        "1",
        "--rate",
        "4000",
        "--seconds",
        "0.2",
        "--out",
        &p("sj.csv"),
    ]);
    let (params, _) = ok(&["params"]);
    assert!(params.contains("stage1.bodies"), "{params}");
    // The dataset holds stage-1 lines of both models only, and no stage-2 job column.
    let lines = common::parquet::read_batches(&ds.join("sidebands"));
    for b in &lines {
        let stage = b.column_by_name("stage").unwrap();
        let s = arrow_array::cast::AsArray::as_primitive::<arrow_array::types::UInt8Type>(stage);
        assert!(s.values().iter().all(|&x| x == 1));
    }
    assert!(lines.iter().map(|b| b.num_rows()).sum::<usize>() > 0);
    let jobs = common::parquet::read_batches(&ds.join("jobs"));
    let schema = jobs[0].schema();
    assert!(schema.field_with_name("stage1_group").is_ok());
    assert!(
        schema
            .fields()
            .iter()
            .all(|f| !f.name().starts_with("stage2")),
        "{schema:?}"
    );
    // Stage 2 of a one-stage design is refused by name.
    let e = usage(&[
        "summary", d, "--line", "1,0,0", "--model", "lumped", "--stage", "2",
    ]);
    assert!(e.contains("1 stage"), "{e}");
    let e = usage(&["spectrum", "--gearbox", g, "--set", "stage2.ring_teeth=90"]);
    assert!(e.contains("no stage 2"), "{e}");
    let e = usage(&["classify", "--gearbox", g, "--stage", "2"]);
    assert!(e.contains("1 stage(s)"), "{e}");
    for source in [["--gearbox", g, "", ""], ["--dataset", d, "--job", "0"]] {
        let mut args = vec!["plot", "spectrum"];
        args.extend(source.iter().filter(|a| !a.is_empty()));
        let out = p("stage2.svg");
        args.extend(["--stage", "2", "--out", &out]);
        let e = usage(&args);
        assert!(e.contains("one stage"), "{e}");
        assert!(!dir.join("stage2.svg").exists());
    }
    std::fs::remove_dir_all(dir).ok();
}

/// A range of one value with several steps warns at plan and run ("N identical jobs"); one
/// step, or distinct endpoints, do not.
#[test]
fn a_range_with_equal_endpoints_warns() {
    let dir = fresh_dir("design", "range");
    let write = |name: &str, range: &str| -> PathBuf {
        let p = dir.join(name);
        std::fs::write(
            &p,
            format!(
                "base = \"feki2017-case1\"\n[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\n\
                 range = {range}\n[output]\nharmonics = 1\nsidebands = 1\nintermod = 0\n"
            ),
        )
        .unwrap();
        p
    };
    let same = write("same.toml", "{ from = 2e8, to = 2e8, steps = 4 }");
    let expected =
        "axis stage1.ring_mesh_stiffness: from = to = 200000000.0 with 4 steps gives 4 identical jobs";
    let (_, e) = ok(&["plan", same.to_str().unwrap()]);
    assert!(e.contains(expected), "{e}");
    let out = dir.join("ds");
    let (_, e) = ok(&[
        "run",
        same.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains(expected), "{e}");
    for (name, range) in [
        ("one.toml", "{ from = 2e8, to = 2e8, steps = 1 }"),
        ("two.toml", "{ from = 2e8, to = 3e8, steps = 4 }"),
    ] {
        let (_, e) = ok(&["plan", write(name, range).to_str().unwrap()]);
        assert!(!e.contains("identical"), "{name}: {e}");
    }
    std::fs::remove_dir_all(dir).ok();
}
