//! Statics and geometry of the lumped-parameter model against closed forms (issue 12):
//! the torque balance of each planetary stage with the radii the module gives, the loaded
//! flanks, the shaft coupling on angles, and the spur limit of the mesh waveform.

use gearsweep::gearbox::{self, Design, Override};
use gearsweep::lumped::assembly::{BodyKind, MeshKind};
use gearsweep::lumped::newmark::static_solution;
use gearsweep::lumped::System;
use gearsweep::mesh::{HelicalMesh, MeshStiffness};
use std::f64::consts::PI;

fn design(preset: &str, sets: &[&str]) -> Design {
    let mut gb = gearbox::preset(preset).unwrap();
    let sets: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearbox::overrides::apply(&mut gb, &sets).unwrap();
    gb.validate().unwrap()
}

/// Radii from the gear data alone (not from the crate's geometry): transverse module
/// `m_n / cos(beta)`, base radius `Z m_t cos(alpha_t) / 2`, base helix
/// `atan(tan(beta) cos(alpha_t))`, carrier radius `(Zs + Zr) m_t / 4`.
struct Radii {
    sun_base: f64,
    ring_base: f64,
    carrier: f64,
    cos_beta_b: f64,
}

fn radii(gb: &gearbox::Gearbox, stage: usize) -> Radii {
    let s = if stage == 0 {
        &gb.stage1
    } else {
        gb.stage2.as_ref().unwrap()
    };
    let (beta, alpha) = (s.helix_deg.to_radians(), s.pressure_deg.to_radians());
    let mt = s.module_mm * 1e-3 / beta.cos();
    Radii {
        sun_base: s.sun_teeth as f64 * mt * alpha.cos() / 2.0,
        ring_base: s.ring_teeth as f64 * mt * alpha.cos() / 2.0,
        carrier: (s.sun_teeth + s.ring_teeth) as f64 * mt / 4.0,
        cos_beta_b: (beta.tan() * alpha.cos()).atan().cos(),
    }
}

/// A mesh force `k_mean w . q`: stage, mesh, planet, force (N).
type MeshForce = (usize, MeshKind, usize, f64);

/// The static solution of the mean system (every mesh at its mean stiffness) under the
/// balanced load, and the mesh forces `k_mean w . q` by (stage, kind, planet).
fn statics(d: &Design) -> (System, Vec<f64>, Vec<MeshForce>) {
    let mut sys = System::new(d);
    for c in &mut sys.assembly.contacts {
        c.waveform = MeshStiffness::constant();
    }
    let q = static_solution(&sys.assembly, 0.0, sys.rigid_mode()).unwrap();
    let forces = sys
        .assembly
        .contacts
        .iter()
        .map(|c| {
            let delta: f64 = c.dofs.iter().zip(&c.w).map(|(&i, &w)| w * q[i]).sum();
            (c.stage, c.kind, c.planet, c.k_mean * delta)
        })
        .collect();
    (sys, q, forces)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// Torque balance of a planetary stage with a fixed ring: `T_s + T_r + T_c = 0` and
/// `T_r = -T_s Zr / Zs`, so the ring-planet mesh forces carry `sum F cos(beta_b) R_br =
/// T_s Zr / Zs` and the sun-planet ones `sum F cos(beta_b) R_bs = T_s`; stage 2 is driven by
/// carrier 1, `T_s2 = T_in (1 + Zr1 / Zs1)`. Every mesh is compressed (`F > 0`), equal planets
/// share equally, and the shaft twist `K_t (theta_c1 - theta_s2)` carries the carrier-1 torque
/// clockwise (the sun torque drives the carrier the way it turns). Relative tolerance 1e-6 (the
/// static solve of a system whose supports span 1e8 to 1e13 N/m).
#[test]
fn static_mesh_forces_satisfy_the_torque_balance_of_each_stage() {
    let cases: &[(&str, &[&str])] = &[
        ("feki2017-case1", &[]),
        ("feki2017-case2", &[]),
        // Different modules per stage, a spur stage and another torque: radii must enter.
        (
            "feki2017-case1",
            &[
                "stage2.module_mm=14",
                "stage2.face_width_mm=180",
                "stage1.helix_deg=0",
                "lumped.input_torque_nm=7500",
            ],
        ),
    ];
    for (preset, sets) in cases {
        let d = design(preset, sets);
        let mut gb = gearbox::preset(preset).unwrap();
        let ov: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
        gearbox::overrides::apply(&mut gb, &ov).unwrap();
        let t_in = gb.lumped.input_torque_nm;
        let (sys, q, forces) = statics(&d);
        let mut t_sun = t_in;
        for (si, s) in d.stages.iter().enumerate() {
            let r = radii(&gb, si);
            let ratio = f64::from(s.ring_teeth) / f64::from(s.sun_teeth);
            let of = |kind: MeshKind| -> Vec<f64> {
                forces
                    .iter()
                    .filter(|f| f.0 == si && f.1 == kind)
                    .map(|f| f.3)
                    .collect()
            };
            let (ring, sun) = (of(MeshKind::Ring), of(MeshKind::Sun));
            assert_eq!(ring.len(), s.planets());
            for f in ring.iter().chain(&sun) {
                assert!(*f > 0.0, "{preset} {sets:?} stage {}: tension {f}", si + 1);
            }
            let ring_torque: f64 = ring.iter().sum::<f64>() * r.cos_beta_b * r.ring_base;
            let sun_torque: f64 = sun.iter().sum::<f64>() * r.cos_beta_b * r.sun_base;
            assert!(
                close(ring_torque, t_sun * ratio, 1e-6),
                "{preset} {sets:?} stage {}: ring {ring_torque} vs {}",
                si + 1,
                t_sun * ratio
            );
            assert!(
                close(sun_torque, t_sun, 1e-6),
                "{preset} {sets:?} stage {}: sun {sun_torque} vs {t_sun}",
                si + 1
            );
            for f in &ring {
                assert!(close(*f, ring[0], 1e-6), "equal shares: {ring:?}");
            }
            t_sun *= 1.0 + ratio;
        }
        // The shaft: torque on sun 2 from the coupling, K_t (theta_c1 - theta_s2), is the
        // carrier-1 torque, clockwise (negative about +z).
        let asm = &sys.assembly;
        let c1 = asm.offset(0, BodyKind::Carrier).unwrap() + 5;
        let s2 = asm.offset(1, BodyKind::Sun).unwrap() + 5;
        let (r1, r2) = (radii(&gb, 0), radii(&gb, 1));
        let twist = q[c1] / r1.carrier - q[s2] / r2.sun_base;
        let shaft = gb.coupling.torsional_stiffness * twist;
        let s1 = &d.stages[0];
        let t_c1 = t_in * (1.0 + f64::from(s1.ring_teeth) / f64::from(s1.sun_teeth));
        assert!(
            close(shaft, -t_c1, 1e-6),
            "{preset} {sets:?}: shaft {shaft} vs {}",
            -t_c1
        );
    }
}

/// The sun torque drives the gearbox the way the kinematics turns it: on the rigid-body mode
/// (sun 1, carrier 1 and sun 2 turning together, clockwise) the input does positive work and
/// the ratio of the shaft angles is `fc1 / fs1 = Zs1 / (Zs1 + Zr1)`, with sun 2 turning with
/// carrier 1 (no gear ratio in the shaft).
#[test]
fn the_input_torque_drives_the_rigid_rotation_and_the_shaft_has_no_ratio() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        let gb = gearbox::preset(preset).unwrap();
        let sys = System::new(&d);
        let phi = sys.rigid_mode().expect("free rotations leave a rigid mode");
        let asm = &sys.assembly;
        let at = |stage, kind| phi[asm.offset(stage, kind).unwrap() + 5];
        let (r1, r2) = (radii(&gb, 0), radii(&gb, 1));
        let th_s1 = at(0, BodyKind::Sun) / r1.sun_base;
        let th_c1 = at(0, BodyKind::Carrier) / r1.carrier;
        let th_s2 = at(1, BodyKind::Sun) / r2.sun_base;
        let th_c2 = at(1, BodyKind::Carrier) / r2.carrier;
        let s1 = &d.stages[0];
        let s2 = &d.stages[1];
        let z1 = f64::from(s1.sun_teeth) / f64::from(s1.sun_teeth + s1.ring_teeth);
        let z2 = f64::from(s2.sun_teeth) / f64::from(s2.sun_teeth + s2.ring_teeth);
        assert!(
            close(th_c1 / th_s1, z1, 1e-6),
            "{preset}: {}",
            th_c1 / th_s1
        );
        assert!(
            close(th_s2 / th_c1, 1.0, 1e-6),
            "{preset}: {}",
            th_s2 / th_c1
        );
        assert!(
            close(th_c2 / th_s2, z2, 1e-6),
            "{preset}: {}",
            th_c2 / th_s2
        );
        // Work of the input on a clockwise rigid rotation (theta_s1 < 0) is positive.
        let sun1 = asm.offset(0, BodyKind::Sun).unwrap() + 5;
        let clockwise = -th_s1.signum();
        let work = asm.force[sun1] * phi[sun1] * clockwise;
        assert!(
            work > 0.0,
            "{preset}: the input torque brakes the sun ({work})"
        );
    }
}

/// `sin(pi x) / (pi x)`.
fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// The first harmonic `c_1` of `k(tau) / k_mean = 1 + sum 2 c_k cos(2 pi k tau)` of a contact
/// of the lumped model, by the midpoint rule over one mesh period (200 000 points), the
/// overlap ratio of its stage, and the contact's series.
fn first_harmonic(d: &Design, stage: usize) -> (f64, f64, MeshStiffness) {
    let sys = System::new(d);
    let c = sys
        .assembly
        .contacts
        .iter()
        .find(|c| c.stage == stage && c.kind == MeshKind::Ring && c.planet == 0)
        .unwrap();
    let n = 200_000;
    let fp = c.mesh_hz;
    let mut c1 = 0.0;
    for i in 0..n {
        let tau = (i as f64 + 0.5) / n as f64;
        let k = c.stiffness((tau + c.lag) / fp) / c.k_mean;
        c1 += k * (2.0 * PI * tau).cos() / n as f64;
    }
    (c1, d.stages[stage].overlap_ratio, c.waveform.clone())
}

/// Spur limit: `helix_deg = 0` makes the overlap ratio 0, and the lumped mesh stiffness is
/// then the (band-limited) series of the spur contact-length waveform, a step between
/// `floor(eps_alpha)` and `ceil(eps_alpha)` tooth pairs: its harmonics equal the Fourier
/// coefficients of that step computed here by quadrature of the exact waveform. Sweeping
/// `helix_deg` with the face width changes the overlap ratio as `b sin(beta) / (pi m_n)` says
/// and the first harmonic of the waveform as `sinc(eps_alpha) sinc(eps_beta)`. Tolerances:
/// 1e-12 on the overlap ratio, 1e-4 on the harmonics (quadrature).
#[test]
fn the_helix_angle_sets_the_overlap_ratio_and_the_spur_limit_is_a_step() {
    let gb = gearbox::preset("feki2017-case1").unwrap();
    let (b, m) = (gb.stage1.face_width_mm, gb.stage1.module_mm);
    let ea = gb.stage1.profile_contact_ratio;
    let spur = design("feki2017-case1", &["stage1.helix_deg=0"]);
    assert_eq!(spur.stages[0].overlap_ratio, 0.0);
    let (_, eb, series) = first_harmonic(&spur, 0);
    assert_eq!(eb, 0.0);
    let step = HelicalMesh {
        profile: ea,
        overlap: 0.0,
    };
    let n = 200_000;
    assert!(series.harmonics() >= 8);
    for h in 1..=series.harmonics() as i64 {
        let c: f64 = (0..n)
            .map(|i| {
                let tau = (i as f64 + 0.5) / n as f64 - 0.5;
                step.relative_stiffness(tau) * (2.0 * PI * h as f64 * tau).cos() / n as f64
            })
            .sum();
        assert!(
            (series.coefficient(h) - c).abs() < 1e-4,
            "harmonic {h}: {} vs the step's {c}",
            series.coefficient(h)
        );
    }
    let mut previous: Option<f64> = None;
    for helix in [0.0, 5.0, 10.0, 15.0, 20.0, 30.0] {
        let d = design("feki2017-case1", &[&format!("stage1.helix_deg={helix}")]);
        let want = b * f64::to_radians(helix).sin() / (PI * m);
        assert!((d.stages[0].overlap_ratio - want).abs() < 1e-12, "{helix}");
        let (c1, eb, _) = first_harmonic(&d, 0);
        assert!((eb - want).abs() < 1e-12, "the lumped waveform uses {eb}");
        let closed = sinc(ea) * sinc(want);
        assert!(
            (c1 - closed).abs() < 1e-4,
            "helix {helix}: {c1} vs {closed}"
        );
        if let Some(p) = previous {
            assert!(
                (c1 - p).abs() > 1e-3,
                "helix {helix} left the waveform alone"
            );
        }
        previous = Some(c1);
    }
}
