//! The 6-DOF lumped model against a published table of natural frequencies, in its spur limit,
//! and the rigid-mode criterion on models with very stiff and very soft parts.
//!
//! Reference: J. Lin and R. G. Parker, "Analytical characterization of the unique properties of
//! planetary gear free vibration", J. Vib. Acoust. 121(3), 316-321, 1999,
//! doi:10.1115/1.2893982: Table 1 (example system) and Table 2 (natural frequencies, Hz, for
//! N = 3, 4, 5 equally spaced planets, carrier at rest), as transcribed with the parameters in
//! the public repository gfsReboucas/Drivetrain, file `Lin_Parker_99.m`, method `test_01`
//! (whose author reproduced every value to better than 0.01 %).
//!
//! Table 1: masses sun 0.4, ring 2.35, carrier 5.43, planet 0.66 kg; `I/r^2` 0.39, 3.00, 6.29,
//! 0.61 kg; mesh stiffness `k_sp = k_rp = 5e8` N/m; bearing stiffness `k_s = k_r = k_c = k_p =
//! 1e8` N/m; torsional `k_ru = 1e9` N/m (ring), `k_su = k_cu = 0`; pressure angle 24.6 deg.
//!
//! Mapping onto gearsweep's `Body` (base-circle units throughout, as in Lin & Parker's
//! `u = r theta`): `mass_kg` = m; `j_over_rb2_kg` = `I/r^2`; `k_radial` = the bearing `k`
//! (planets: `k_p` between planet and carrier pin); `k_torsion` = the torsional `k_u` (0 for
//! sun, carrier and planets: the planets spin freely on their pins, which leaves the drivetrain
//! its rigid rotation, the table's 0 Hz). Lin & Parker's planar model has no out-of-plane DOFs:
//! helix angle 0, and `k_axial`, `k_tilt`, `i_over_rb2_kg` are free. In the spur limit the mean
//! contact of gearsweep's two-point mesh (two points at `+-b/4`, each with half the stiffness)
//! is Lin & Parker's spring on the line of action, and the face-twist term only couples tilts,
//! so the in-plane block (`u`, `v`, `rho_z`) is Lin & Parker's model exactly. Two variants:
//! out-of-plane supports equal to the bearings (1e8 N/m, diametral inertia half the polar one),
//! and out-of-plane supports 1e14 N/m with diametral inertias 1e-3 kg, where the stiffness over
//! mass spans 1e8 .. 1e17 s^-2. Out-of-plane modes are excluded by their kinetic energy, not by
//! frequency: a mode is in-plane when `u`, `v`, `rho_z` hold all but 1e-6 of it.
//!
//! Independent check: the planar model written directly from Lin & Parker's deflections (a
//! 40-line numpy script) gives the same frequencies as gearsweep to 1e-6; both differ from the
//! transcribed table by at most 6e-5 except the N = 4 translational pairs 727.0 (model
//! 727.27, 3.7e-4) and 1091.0 (model 1091.16, 1.5e-4), which look rounded in the transcription.
//! The tolerance is the 0.1 %.

use gearsweep::gearbox::{self, Design, Override};
use gearsweep::lumped::modes::{modes, multiplicities, Family, Mode};
use gearsweep::lumped::Assembly;

/// Lin & Parker (1999), Table 2, Hz: rotational modes (the rigid one included), translational
/// pairs, planet modes (multiplicity N - 3).
fn table(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    match n {
        3 => (
            vec![0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3],
            vec![743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9],
            vec![],
        ),
        4 => (
            vec![0.0, 1536.6, 1970.6, 2625.7, 7773.6, 13071.1],
            vec![727.0, 1091.0, 1892.8, 2342.5, 7189.9, 10437.6],
            vec![1808.2, 5963.8, 6981.7],
        ),
        _ => (
            vec![0.0, 1567.4, 2006.1, 2614.8, 8065.4, 14253.1],
            vec![710.0, 1072.0, 1888.1, 2425.3, 7382.4, 11172.3],
            vec![1808.2, 5963.8, 6981.7],
        ),
    }
}

/// The example system with `n` planets; out-of-plane supports `k_out`, diametral inertia
/// `i_out` (`None`: half the polar one).
fn lin_parker(n: usize, k_out: f64, i_out: Option<f64>) -> Design {
    let mut gb = gearbox::preset("feki2017-case1").unwrap();
    gb.stage2 = None;
    let mut sets = vec![
        "assembly=\"ignore\"".to_string(),
        // A standard set (Zr = Zs + 2 Zp), as Lin & Parker's planar geometry assumes: the
        // preset's 21/64/150 is one tooth off, which moves the carrier radius.
        "stage1.sun_teeth=22".into(),
        format!("stage1.planets={n}"),
        "stage1.helix_deg=0.0".into(),
        "stage1.pressure_deg=24.6".into(),
        "stage1.sun_mesh_stiffness=5e8".into(),
        "stage1.ring_mesh_stiffness=5e8".into(),
    ];
    for (body, m, j, k, ku) in [
        ("sun", 0.4, 0.39, 1e8, 0.0),
        ("ring", 2.35, 3.00, 1e8, 1e9),
        ("carrier", 5.43, 6.29, 1e8, 0.0),
        ("planet", 0.66, 0.61, 1e8, 0.0),
    ] {
        let i = i_out.unwrap_or(0.5 * j);
        for (field, v) in [
            ("mass_kg", m),
            ("j_over_rb2_kg", j),
            ("i_over_rb2_kg", i),
            ("k_radial", k),
            ("k_torsion", ku),
            ("k_axial", k_out),
            ("k_tilt", k_out),
        ] {
            sets.push(format!("stage1.{body}.{field}={v:e}"));
        }
    }
    let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearbox::overrides::apply(&mut gb, &sets).unwrap();
    gb.validate().unwrap()
}

/// Kinetic-energy fraction of a mode in the in-plane DOFs `u`, `v`, `rho_z`.
fn in_plane(a: &Assembly, m: &Mode) -> f64 {
    let total: f64 = (0..a.n).map(|i| a.mass[i] * m.shape[i].powi(2)).sum();
    let plane: f64 = (0..a.n)
        .filter(|i| matches!(i % 6, 0 | 1 | 5))
        .map(|i| a.mass[i] * m.shape[i].powi(2))
        .sum();
    plane / total
}

/// Largest relative error of the in-plane frequencies of `d` against the table, family by
/// family, after checking the multiplicities.
fn table_error(d: &Design, n: usize) -> f64 {
    let a = Assembly::new(d);
    let ms = modes(&a);
    let (mut rot, mut pairs, mut planet) = (Vec::new(), Vec::new(), Vec::new());
    let mut out_of_plane_min = f64::MAX;
    for m in &ms {
        if in_plane(&a, m) < 1.0 - 1e-6 {
            assert!(
                in_plane(&a, m) < 1e-6,
                "N {n}: in- and out-of-plane mix at {m:?}"
            );
            out_of_plane_min = out_of_plane_min.min(m.frequency_hz);
            continue;
        }
        match m.family {
            Family::Rigid | Family::RotationalAxial => rot.push(m.frequency_hz),
            Family::TranslationalTilting => pairs.push(m.frequency_hz),
            Family::Planet => planet.push(m.frequency_hz),
            Family::Mixed => panic!("N {n}: mixed in-plane mode {m:?}"),
        }
    }
    assert_eq!(
        ms.iter().filter(|m| m.family == Family::Rigid).count(),
        1,
        "N {n}: one rigid mode"
    );
    assert_eq!(
        rot[0], 0.0,
        "N {n}: the rigid mode is the drivetrain's rotation"
    );
    let (t_rot, t_pairs, t_planet) = table(n);
    let mut worst: f64 = 0.0;
    let mut compare = |got: &[f64], want: &[f64], mult: usize, what: &str| {
        let groups = multiplicities(got, 1e-6);
        assert!(
            groups.iter().all(|g| g.1 == mult),
            "N {n}: {what} multiplicities {groups:?}"
        );
        assert_eq!(groups.len(), want.len(), "N {n}: {what} {groups:?}");
        for ((f, _), w) in groups.iter().zip(want) {
            if *w > 0.0 {
                worst = worst.max((f - w).abs() / w);
            }
        }
    };
    compare(&rot, &t_rot, 1, "rotational");
    compare(&pairs, &t_pairs, 2, "translational");
    if n > 3 {
        compare(&planet, &t_planet, n - 3, "planet");
    } else {
        assert!(planet.is_empty());
    }
    eprintln!(
        "N {n}: max relative error {worst:.2e}; lowest out-of-plane mode {out_of_plane_min:.4e} Hz"
    );
    worst
}

#[test]
fn lin_parker_1999_table_2_in_the_spur_limit() {
    for n in [3, 4, 5] {
        let e = table_error(&lin_parker(n, 1e8, None), n);
        assert!(e < 1e-3, "N {n}: {e}");
    }
}

#[test]
fn lin_parker_1999_table_2_with_very_stiff_out_of_plane_supports() {
    for n in [3, 4, 5] {
        let e = table_error(&lin_parker(n, 1e14, Some(1e-3)), n);
        assert!(e < 1e-3, "N {n}: {e}");
    }
}

/// Issue 12: a single-stage spur gearbox with out-of-plane supports of 1e14 N/m and diametral
/// inertias of 1e-3 kg reported three rigid modes (a threshold relative to the largest
/// eigenvalue) and lost its lowest elastic pair. In the spur limit the in-plane modes do not
/// depend on the out-of-plane parameters at all, so they must equal those of the same gearbox
/// with moderate out-of-plane supports.
#[test]
fn very_stiff_out_of_plane_supports_keep_one_rigid_mode_and_every_elastic_one() {
    let spur = |stiff: bool| {
        let mut gb = gearbox::preset("feki2017-case1").unwrap();
        gb.stage2 = None;
        let mut sets = vec![
            "assembly=\"ignore\"".to_string(),
            "stage1.helix_deg=0.0".into(),
        ];
        if stiff {
            for body in ["sun", "ring", "carrier", "planet"] {
                sets.push(format!("stage1.{body}.k_axial=1e14"));
                sets.push(format!("stage1.{body}.k_tilt=1e14"));
                sets.push(format!("stage1.{body}.i_over_rb2_kg=1e-3"));
            }
        }
        let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
        gearbox::overrides::apply(&mut gb, &sets).unwrap();
        let d = gb.validate().unwrap();
        let a = Assembly::new(&d);
        let ms = modes(&a);
        let rigid = ms.iter().filter(|m| m.family == Family::Rigid).count();
        let plane: Vec<f64> = ms
            .iter()
            .filter(|m| in_plane(&a, m) > 1.0 - 1e-6)
            .map(|m| m.frequency_hz)
            .collect();
        (rigid, plane)
    };
    let (r0, f0) = spur(false);
    let (r1, f1) = spur(true);
    assert_eq!((r0, r1), (1, 1));
    assert_eq!(f0.len(), f1.len(), "{f0:?} vs {f1:?}");
    assert_eq!(f0.len(), 3 * (3 + 3));
    // The lowest elastic pair is below 100 Hz (a stiffness over mass of 3e5 s^-2 next to 1e17).
    assert!(f1[1] > 1.0 && f1[1] < 100.0, "{f1:?}");
    let worst = f0
        .iter()
        .zip(&f1)
        .skip(1)
        .map(|(a, b)| (a - b).abs() / a)
        .fold(0.0, f64::max);
    // Dense solve: absolute eigenvalue error ~ eps max(K_ii / m_i) = 2e-16 * 1e17 ~ 20 s^-2,
    // relative 1e-4 on lambda = (2 pi 30 Hz)^2: 1e-4 on the frequency at worst.
    assert!(worst < 1e-4, "{worst}");
    eprintln!("in-plane frequencies, moderate vs stiff out-of-plane: {worst:.1e}");
}
