//! Gearbox descriptions: kinematics, presets, assembly, overrides and validation.

use crate::common;

use common::*;
use gearsweep::gearbox::Tolerances;
use gearsweep::gearbox::{self, Override, Source};
use gearsweep::group::{classify, Group};
use gearsweep::mesh::HelicalMesh;

fn load_err(preset: &str, sets: &[&str]) -> String {
    let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearbox::load(&Source::Preset(preset.into()), &sets)
        .unwrap_err()
        .to_string()
}

#[test]
fn kinematics_of_the_paper_case_1() {
    // docs/models/conventions.md, kinematics: fs1 = 7.166 Hz gives fc1 = 0.88, fc2 = 0.203,
    // fp2 = 18.3 Hz.
    let d = design("feki2017-case1", &[]);
    let (s1, s2) = (&d.stages[0], &d.stages[1]);
    assert!((s1.carrier_hz - 7.166 * 21.0 / 171.0).abs() < 1e-12);
    assert!((s1.carrier_hz - 0.88).abs() < 5e-4);
    assert!((s1.mesh_hz - 150.0 * s1.carrier_hz).abs() < 1e-9);
    assert!((s1.mesh_hz - 132.0).abs() < 0.05);
    assert_eq!(s2.sun_hz, s1.carrier_hz);
    assert!((s2.carrier_hz - 0.203).abs() < 5e-4);
    assert!((s2.mesh_hz - 18.3).abs() < 0.05);
}

#[test]
fn case_2_reproduces_the_paper_frequencies_with_an_assemblable_design() {
    let d = design("feki2017-case2", &[]);
    let s1 = &d.stages[0];
    assert_eq!(
        (s1.sun_teeth, s1.planet_teeth, s1.ring_teeth),
        (22, 65, 152)
    );
    assert!((s1.mesh_hz - 132.5).abs() < 1e-9);
    assert!((s1.carrier_hz - 0.87).abs() < 0.005);
    assert_eq!(s1.classification.group, Group::B);
    assert_eq!(d.stages[1].classification.group, Group::A);
    assert!(d.problems.is_empty(), "{:?}", d.problems);
    assert_eq!(
        design("feki2017-case1", &[]).stages[0].classification.group,
        Group::A
    );
}

#[test]
fn the_papers_case_2_cannot_be_assembled() {
    // 65 planet teeth fit the centre distance (152 - 21 - 130 = 1): only the mounting fails.
    let sets: Vec<Override> = ["stage1.sun_teeth=21", "stage1.planet_teeth=65"]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    let d = gearbox::load(&Source::Preset("feki2017-case2".into()), &sets).unwrap();
    let e = d.feasibility().unwrap_err();
    assert!(e.reasons[0].contains("(21 + 152) / 3"), "{e}");
    // warn: analysed with a warning; ignore: silent.
    let mut warn = d.clone();
    warn.assembly = gearbox::AssemblyPolicy::Warn;
    assert_eq!(warn.feasibility().unwrap().len(), 1);
    let mut ignore = d;
    ignore.assembly = gearbox::AssemblyPolicy::Ignore;
    assert!(ignore.feasibility().unwrap().is_empty());
}

#[test]
fn unequal_spacing_assembly_and_planet_overlap() {
    // 30 + 150 = 180: planets every 2 deg can be mounted; 118 deg: 180 * 118 / 360 = 59.
    let d = design(
        "feki2017-case1",
        &[
            "stage1.sun_teeth=30",
            "stage1.planet_teeth=60",
            "stage1.spacing_deg=[0, 118, 242]",
        ],
    );
    assert!(d.problems.is_empty(), "{:?}", d.problems);
    let d = design(
        "feki2017-case1",
        &[
            "stage1.sun_teeth=30",
            "stage1.planet_teeth=60",
            "stage1.spacing_deg=[0, 117, 242]",
            "assembly=\"warn\"",
        ],
    );
    assert!(
        d.problems
            .iter()
            .any(|p| p.contains("planet 2 at 117.000 deg cannot be mounted")),
        "{:?}",
        d.problems
    );
    // Planets 40 deg apart collide: (21 + 64) sin(20 deg) = 29 < 66.
    let d = design(
        "feki2017-case1",
        &["stage1.spacing_deg=[0, 40, 240]", "assembly=\"warn\""],
    );
    assert!(
        d.problems.iter().any(|p| p.contains("tip circles overlap")),
        "{:?}",
        d.problems
    );
    // Seven planets of 64 teeth around a 21-tooth sun do not fit.
    let d = design("feki2017-case1", &["stage1.planets=7", "assembly=\"warn\""]);
    assert!(
        d.problems.iter().any(|p| p.contains("overlap")),
        "{:?}",
        d.problems
    );
}

#[test]
fn table_1_groups_with_reasons() {
    let tol = Tolerances::default();
    let a = classify(150, &[0.0, 120.0, 240.0], &tol);
    assert_eq!(a.group, Group::A);
    let b = classify(152, &[0.0, 120.0, 240.0], &tol);
    assert_eq!(b.group, Group::B);
    assert!(b.reasons().iter().any(|r| r.contains("50.667")));
    let c = classify(150, &[0.0, 108.0, 240.0], &tol);
    assert_eq!(c.group, Group::C);
    let d = classify(150, &[0.0, 118.0, 242.0], &tol);
    assert_eq!(d.group, Group::D);
    assert!(d
        .reasons()
        .iter()
        .any(|r| r == "planet 2 at 118.000 deg; equal spacing needs 120.000 deg"));
    // Tolerances are parameters: 0.01 deg off is equal under a 0.1 deg tolerance only.
    let near = [0.0, 120.01, 240.0];
    assert!(!classify(150, &near, &tol).equal_spacing);
    let loose = Tolerances {
        spacing_tol_deg: 0.1,
        phase_tol: 0.01,
    };
    assert!(classify(150, &near, &loose).equal_spacing);
    // One planet is trivially equal and in phase; N = 4, Zr = 150: 150/4 is not an integer.
    assert_eq!(classify(97, &[0.0], &tol).group, Group::A);
    assert_eq!(
        classify(150, &[0.0, 90.0, 180.0, 270.0], &tol).group,
        Group::B
    );
    assert_eq!(
        classify(152, &[0.0, 90.0, 180.0, 270.0], &tol).group,
        Group::A
    );
}

#[test]
fn planet_count_change_resets_spacing_and_loads_to_equal() {
    let d = design("feki2017-case1", &["stage1.planets=4"]);
    assert_eq!(d.stages[0].spacing_deg, vec![0.0, 90.0, 180.0, 270.0]);
    assert_eq!(d.stages[0].load_share, vec![1.0; 4]);
    let d = design(
        "feki2017-case1",
        &[
            "stage1.planets=4",
            "stage1.spacing_deg=[0, 80, 180, 270]",
            "assembly=\"ignore\"",
        ],
    );
    assert_eq!(d.stages[0].spacing_deg[1], 80.0);
}

#[test]
fn gearbox_files_extend_presets_and_report_positions() {
    let dir = fresh_dir("gearbox", "files");
    let f = dir.join("g.toml");
    std::fs::write(
        &f,
        "extends = \"feki2017-case1\"\n[stage1]\nring_teeth = 153\nsun_teeth = 24\n",
    )
    .unwrap();
    let d = gearbox::load(&Source::File(f.clone()), &[]).unwrap();
    assert_eq!(d.stages[0].ring_teeth, 153);
    assert_eq!(d.stages[1].ring_teeth, 90);
    std::fs::write(&f, "input_speed_hz = 7\n[stage1\n").unwrap();
    let e = gearbox::load(&Source::File(f.clone()), &[])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(&format!("{}:2:", f.display())), "{e}");
    std::fs::write(
        &f,
        "extends = \"feki2017-case1\"\n[stage1]\nring_tooth = 153\n",
    )
    .unwrap();
    let e = gearbox::load(&Source::File(f.clone()), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("ring_tooth") && e.contains("stage1"), "{e}");
    // A round trip: a preset written out as TOML loads to the same design.
    let text = toml::to_string(&gearbox::preset("feki2017-case2").unwrap()).unwrap();
    std::fs::write(&f, text).unwrap();
    assert_eq!(
        gearbox::load(&Source::File(f), &[]).unwrap(),
        design("feki2017-case2", &[])
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn invalid_values_name_the_field_and_the_value() {
    let cases: &[(&[&str], &str)] = &[
        (&["stage1.ring_teeth=-3"], "stage1.ring_teeth = -3"),
        (&["stage1.ring_teeth=0"], "stage1.ring_teeth = 0"),
        (
            &["stage1.ring_teeth=20"],
            "stage1.ring_teeth = 20: the ring must have more teeth",
        ),
        (&["stage1.sun_teeth=1000000"], "stage1.sun_teeth = 1000000"),
        (&["stage1.planets=0"], "stage1.planets = 0"),
        (&["stage1.planets=1000"], "stage1.planets = 1000"),
        (
            &["stage1.spacing_deg=[0, 120]"],
            "stage1.spacing_deg = [0, 120]: needs one angle per planet",
        ),
        (&["stage1.spacing_deg=[0, 240, 120]"], "strictly increasing"),
        (&["stage1.spacing_deg=[0, 120, 360]"], "outside [0, 360)"),
        (&["stage1.spacing_deg=[10, 120, 240]"], "must be at 0 deg"),
        (&["stage1.spacing_deg=[0, nan, 240]"], "stage1.spacing_deg"),
        (
            &["stage1.load_share=[1, -1, 1]"],
            "stage1.load_share = [1, -1, 1]",
        ),
        (&["stage1.load_share=[0, 0, 0]"], "not all zero"),
        (
            &["stage1.ring_mesh_stiffness=-2e8"],
            "stage1.ring_mesh_stiffness = -2e8",
        ),
        (
            &["stage1.sun_mesh_stiffness=0"],
            "stage1.sun_mesh_stiffness = 0",
        ),
        (
            &["stage2.sun_mesh_stiffness=inf"],
            "stage2.sun_mesh_stiffness = inf",
        ),
        (&["input_speed_hz=0"], "input_speed_hz = 0"),
        (&["input_speed_hz=nan"], "input_speed_hz = NaN"),
        (&["stage1.pressure_deg=90"], "stage1.pressure_deg = 90"),
        (&["stage1.helix_deg=-5"], "stage1.helix_deg = -5"),
        (
            &[
                "stage1.profile_contact_ratio=0.3",
                "stage1.overlap_ratio=0.2",
            ],
            "lose contact",
        ),
        (&["stage1.window_factor=4"], "stage1.window_factor = 4"),
        (&["stage1.mesh_phases_deg=[0]"], "needs mesh_amplitudes"),
        (
            &["stage1.mesh_amplitudes=[1, -1]"],
            "stage1.mesh_amplitudes",
        ),
        (
            &["stage1.carrier.mass_kg=-1"],
            "stage1.carrier.mass_kg = -1",
        ),
        (
            &["stage2.planet.k_radial=-1"],
            "stage2.planet.k_radial = -1",
        ),
        (
            &["phenomenological.intermod_depth=-1"],
            "phenomenological.intermod_depth = -1",
        ),
        (
            &[
                "stage2.planets=4",
                "phenomenological.intermod_pairing=paired",
            ],
            "phenomenological.intermod_pairing",
        ),
        (&["stage1.ring_teeth=150.5"], "stage1.ring_teeth"),
        (&["stage1.ring_teeth=\"many\""], "stage1.ring_teeth"),
        (&["assembly=maybe"], "assembly"),
        (&["stage1.rign_teeth=150"], "nearest: stage1.ring_teeth"),
        (
            &["classification.phase_tol=0"],
            "classification.phase_tol = 0",
        ),
    ];
    for (sets, want) in cases {
        let e = load_err("feki2017-case1", sets);
        assert!(e.contains(want), "{sets:?}: '{e}' should contain '{want}'");
        assert!(!e.contains('\n'), "{sets:?}: one line: {e}");
    }
    assert!(load_err("no-such-preset", &[]).contains("feki2017-case1"));
    let mut gb = gearbox("feki2017-case1");
    gb.stage2 = None;
    let e = gearbox::overrides::apply(&mut gb, &["stage2.planets=4".parse().unwrap()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("no stage 2"), "{e}");
}

#[test]
fn override_syntax() {
    assert!("stage1.ring_teeth".parse::<Override>().is_err());
    assert!("=3".parse::<Override>().is_err());
    let o: Override = "assembly=warn".parse().unwrap();
    assert_eq!(o.value, toml::Value::String("warn".into()));
    let o: Override = "stage1.spacing_deg=[0, 118, 242]".parse().unwrap();
    assert_eq!(o.value.as_array().unwrap().len(), 3);
    assert!("stage1.ring_teeth=[1,".parse::<Override>().is_err());
}

#[test]
fn mesh_stiffness_series_matches_the_contact_length() {
    for &(ea, eb) in &[(1.6, 1.3), (1.45, 0.2), (1.7, 2.25), (1.5, 0.0), (1.3, 1.0)] {
        let m = HelicalMesh {
            profile: ea,
            overlap: eb,
        };
        let harmonics = if eb == 0.0 { 20_000 } else { 400 };
        for i in 0..50 {
            let tau = i as f64 / 50.0 + 0.0037;
            let series: f64 = 1.0
                + (1..=harmonics)
                    .map(|k| {
                        2.0 * m.harmonic(k) * (2.0 * std::f64::consts::PI * k as f64 * tau).cos()
                    })
                    .sum::<f64>();
            let direct = m.relative_stiffness(tau);
            // Spur (a jump) converges slowly; helical (ramps) as 1/k^2.
            let tol = if eb == 0.0 { 2e-3 } else { 2e-4 };
            assert!(
                (series - direct).abs() < tol,
                "ea {ea} eb {eb} tau {tau}: {series} vs {direct}"
            );
        }
    }
    // Trapezoid (docs/models/phenomenological.md, the mesh stiffness waveform): f = 0.6,
    // g = 0.3: the eb-window average of a 1/2-teeth
    // square wave is (ea + g ceil(ea)) / eb at best and (ea + g floor(ea)) / eb at worst
    // (relative to the mean ea), held for f - g = 0.3 and 1 - f - g = 0.1 of a period.
    let m = HelicalMesh {
        profile: 1.6,
        overlap: 1.3,
    };
    let samples: Vec<f64> = (0..100_000)
        .map(|i| m.relative_stiffness(i as f64 / 100_000.0))
        .collect();
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    assert!((mean - 1.0).abs() < 1e-9);
    let hi = (1.6 + 0.3 * 2.0) / (1.3 * 1.6);
    let lo = (1.6 + 0.3 * 1.0) / (1.3 * 1.6);
    let max = samples.iter().cloned().fold(f64::MIN, f64::max);
    let min = samples.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        (max - hi).abs() < 1e-12 && (min - lo).abs() < 1e-12,
        "{max} {min}"
    );
    let at = |v: f64| {
        samples.iter().filter(|x| (**x - v).abs() < 1e-12).count() as f64 / samples.len() as f64
    };
    assert!(
        (at(hi) - 0.3).abs() < 1e-3 && (at(lo) - 0.1).abs() < 1e-3,
        "{} {}",
        at(hi),
        at(lo)
    );
    let flat = HelicalMesh {
        profile: 1.6,
        overlap: 1.0,
    };
    for i in 0..20 {
        assert!((flat.relative_stiffness(i as f64 / 20.0) - 1.0).abs() < 1e-12);
        assert!(flat.harmonic(i + 1).abs() < 1e-15);
    }
}

/// A small deterministic generator (xorshift) for the no-panic property below.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[(self.next() % xs.len() as u64) as usize]
    }
}

/// Property: whatever value any parameter gets, loading returns a design or an error, never a
/// panic, and every accepted design yields finite spectra.
#[test]
fn no_input_panics_and_accepted_designs_give_finite_lines() {
    let paths: Vec<String> = gearbox::registry::all()
        .iter()
        .map(|p| p.path().to_string())
        .collect();
    let values = [
        "0",
        "-1",
        "1",
        "2",
        "3",
        "4",
        "7",
        "150",
        "152",
        "1e300",
        "-1e300",
        "nan",
        "inf",
        "-inf",
        "0.5",
        "1.6",
        "2.3e8",
        "360",
        "359.999",
        "\"x\"",
        "true",
        "[]",
        "[0]",
        "[0, 120, 240]",
        "[0, 118, 242]",
        "[0, 90, 180, 270]",
        "[1, 1, 1]",
        "[0, 0, 0]",
        "[1, 2]",
        "{}",
        "[[1]]",
        "9223372036854775807",
        "-9223372036854775808",
        "warn",
        "ignore",
        "paired",
        "common",
    ];
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut accepted = 0;
    for _ in 0..3000 {
        let n = 1 + rng.next() % 3;
        let sets: Vec<Override> = (0..n)
            .filter_map(|_| {
                let p = &paths[(rng.next() % paths.len() as u64) as usize];
                format!("{p}={}", rng.pick(&values)).parse().ok()
            })
            .collect();
        let preset = rng.pick(&["feki2017-case1", "feki2017-case2"]);
        let result = std::panic::catch_unwind(|| {
            gearbox::load(&Source::Preset(preset.into()), &sets).map(|d| {
                let m = gearsweep::phenomenological::Model::new(&d, &Default::default());
                m.spectrum(true)
            })
        });
        let lines = result.unwrap_or_else(|_| panic!("panic for {sets:?}"));
        if let Ok(lines) = lines {
            accepted += 1;
            for l in lines {
                assert!(
                    l.freq_hz.is_finite() && l.amplitude.is_finite() && l.phase_rad.is_finite(),
                    "{sets:?}: {l:?}"
                );
                assert!((0.0..=1.0 + 1e-12).contains(&l.phasing), "{sets:?}: {l:?}");
            }
        }
    }
    assert!(
        accepted > 100,
        "the generator should also produce valid designs ({accepted})"
    );
}

/// Gear geometry as data (issue 12): the contract paths exist; the overlap ratio follows the
/// face width (`b sin(beta) / (pi m_n)`, to 1e-12) unless given; a spur stage refuses a
/// positive explicit overlap ratio, and every bad geometry value is one line naming the field
/// and the value.
#[test]
fn module_and_face_width_give_the_overlap_ratio_and_bad_geometry_is_named() {
    for p in [
        "stage1.module_mm",
        "stage2.face_width_mm",
        "stage1.overlap_ratio",
    ] {
        assert!(gearbox::registry::resolve(p).is_ok(), "{p}");
    }
    let d = design(
        "feki2017-case1",
        &["stage1.module_mm=10", "stage1.face_width_mm=150"],
    );
    let want = 150.0 * 20f64.to_radians().sin() / (std::f64::consts::PI * 10.0);
    assert!((d.stages[0].overlap_ratio - want).abs() < 1e-12);
    let d = design(
        "feki2017-case1",
        &["stage1.overlap_ratio=0.8", "stage1.face_width_mm=150"],
    );
    assert_eq!(d.stages[0].overlap_ratio, 0.8);
    let d = design(
        "feki2017-case1",
        &["stage1.helix_deg=0", "stage1.overlap_ratio=0"],
    );
    assert_eq!(d.stages[0].overlap_ratio, 0.0);
    let cases: &[(&[&str], &str)] = &[
        (
            &["stage1.helix_deg=0", "stage1.overlap_ratio=1.3"],
            "stage1.overlap_ratio = 1.3: a spur stage (helix_deg = 0) has no face overlap",
        ),
        (&["stage1.module_mm=0"], "stage1.module_mm = 0: must be"),
        (&["stage2.module_mm=nan"], "stage2.module_mm = NaN"),
        (&["stage2.face_width_mm=-5"], "stage2.face_width_mm = -5"),
        (
            &["stage1.face_width_mm=5000"],
            "stage1.face_width_mm = 5000: gives the overlap ratio",
        ),
        (
            &["coupling.torsional_stiffness=-1"],
            "coupling.torsional_stiffness = -1",
        ),
        (&["lumped.input_torque_nm=0"], "lumped.input_torque_nm = 0"),
    ];
    for (sets, want) in cases {
        let e = load_err("feki2017-case1", sets);
        assert!(e.contains(want), "{sets:?}: '{e}' should contain '{want}'");
        assert!(!e.contains('\n'), "{sets:?}: one line: {e}");
    }
}
