//! The lumped-parameter model: modal structure (docs/models/lumped.md), the Newmark
//! integrators against closed forms and each other, the paper's selection rule on the dynamic
//! response, and Parker's mesh-phasing rule.

use gearsweep::gearbox::{self, Design, Override, Source};
use gearsweep::lumped::assembly::{BodyKind, Contact, MeshKind};
use gearsweep::lumped::damping::RayleighDamping;
use gearsweep::lumped::modes::{modes, multiplicities, Family};
use gearsweep::lumped::newmark::{static_solution, Fast, NewmarkConfig, Plain, State};
use gearsweep::lumped::{Assembly, System};
use gearsweep::mesh::{HelicalMesh, MeshStiffness};
use gearsweep::spectrum::OutputRange;
use rustfft::num_complex::Complex64;
use std::collections::BTreeMap;

fn design(preset: &str, single: bool, sets: &[&str]) -> Design {
    let mut gb = gearbox::preset(preset).unwrap();
    if single {
        gb.stage2 = None;
    }
    let sets: Vec<Override> = sets
        .iter()
        .map(|s| s.parse().unwrap())
        .chain(["assembly=\"ignore\"".parse().unwrap()])
        .collect();
    gearbox::overrides::apply(&mut gb, &sets).unwrap();
    gb.validate().unwrap()
}

fn rayleigh(alpha: f64, beta: f64) -> RayleighDamping {
    RayleighDamping { alpha, beta }
}

fn avg(dt: f64) -> NewmarkConfig {
    NewmarkConfig::average_acceleration(dt)
}

/// Family -> multiplicities of its distinct frequencies.
fn structure(d: &Design) -> BTreeMap<Family, Vec<usize>> {
    let ms = modes(&Assembly::new(d));
    let mut fam: BTreeMap<Family, Vec<f64>> = BTreeMap::new();
    for m in &ms {
        fam.entry(m.family).or_default().push(m.frequency_hz);
    }
    fam.into_iter()
        .map(|(f, v)| {
            (
                f,
                multiplicities(&v, 1e-7).into_iter().map(|x| x.1).collect(),
            )
        })
        .collect()
}

#[test]
fn equally_spaced_single_stage_modal_structure() {
    for n in [3usize, 4, 5] {
        let d = design("feki2017-case1", true, &[&format!("stage1.planets={n}")]);
        let s = structure(&d);
        let total: usize = s.values().flatten().sum();
        assert_eq!(total, 6 * (n + 3), "N {n}");
        // 12 rotational-axial modes, all simple (the rigid-body rotation is one of them).
        let ra: Vec<usize> = s[&Family::Rigid]
            .iter()
            .chain(&s[&Family::RotationalAxial])
            .cloned()
            .collect();
        assert_eq!(ra, vec![1; 12], "N {n}: {s:?}");
        // 12 translational-tilting frequencies of multiplicity 2.
        assert_eq!(s[&Family::TranslationalTilting], vec![2; 12], "N {n}");
        // 6 planet-mode frequencies of multiplicity N - 3.
        if n > 3 {
            assert_eq!(s[&Family::Planet], vec![n - 3; 6], "N {n}");
        } else {
            assert!(!s.contains_key(&Family::Planet));
        }
        assert!(!s.contains_key(&Family::Mixed), "N {n}: {s:?}");
    }
}

#[test]
fn true_pairs_agree_to_1e_10() {
    let d = design("feki2017-case1", true, &["stage1.planets=4"]);
    let ms = modes(&Assembly::new(&d));
    let tt: Vec<f64> = ms
        .iter()
        .filter(|m| m.family == Family::TranslationalTilting)
        .map(|m| m.frequency_hz)
        .collect();
    for p in tt.chunks(2) {
        assert!((p[0] - p[1]).abs() <= 1e-10 * p[0], "{p:?}");
    }
}

#[test]
fn unequal_spacing_removes_pairs_but_keeps_planet_modes() {
    let d = design(
        "feki2017-case1",
        true,
        &["stage1.spacing_deg=[0, 118, 242]"],
    );
    let s = structure(&d);
    assert!(s.values().flatten().all(|&m| m == 1), "no pairs: {s:?}");
    let d = design(
        "feki2017-case1",
        true,
        &["stage1.planets=4", "stage1.spacing_deg=[0, 85, 190, 275]"],
    );
    let s = structure(&d);
    assert!(s.values().flatten().all(|&m| m == 1), "no pairs: {s:?}");
    assert_eq!(
        s[&Family::Planet].len(),
        6,
        "planet modes survive for N = 4: {s:?}"
    );
}

#[test]
fn two_stages_couple_rotational_axial_modes_and_keep_pairs_per_stage() {
    let d = design("feki2017-case1", false, &[]);
    let a = Assembly::new(&d);
    assert_eq!(a.n, 2 * (18 + 6 * 3));
    let ms = modes(&a);
    let s = structure(&d);
    assert_eq!(s[&Family::TranslationalTilting], vec![2; 24]);
    assert_eq!(s[&Family::RotationalAxial].len() + 1, 24);
    // Pairs stay in one stage; some rotational-axial modes move both stages.
    for m in ms
        .iter()
        .filter(|m| m.family == Family::TranslationalTilting)
    {
        let min = m.stage_energy.iter().cloned().fold(f64::MAX, f64::min);
        assert!(min < 1e-10, "pair spread over stages: {:?}", m.stage_energy);
    }
    let coupled = ms
        .iter()
        .filter(|m| m.family == Family::RotationalAxial && m.stage_energy.iter().all(|&e| e > 1e-3))
        .count();
    assert!(coupled > 0);
}

/// A one-DOF system `m x'' + k x = 0` (damping is given to the integrator).
fn sdof(m: f64, k: f64) -> Assembly {
    Assembly {
        n: 1,
        bodies: vec![],
        mass: vec![m],
        k_static: vec![k],
        contacts: vec![],
        twists: vec![],
        force: vec![0.0],
    }
}

fn sdof_error(dt: f64) -> f64 {
    let (m, k, zeta): (f64, f64, f64) = (2.0, 800.0, 0.05);
    let w = (k / m).sqrt();
    let c = 2.0 * zeta * w * m;
    let asm = sdof(m, k);
    let mut nm = Fast::new(&asm, rayleigh(c / m, 0.0), avg(dt)).unwrap();
    let x0 = 1e-3;
    let mut s = State {
        t: 0.0,
        q: vec![x0],
        v: vec![0.0],
        a: vec![-k * x0 / m],
    };
    let steps = (1.0 / dt).round() as usize;
    for _ in 0..steps {
        nm.step(&mut s).unwrap();
    }
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let t = s.t;
    let exact = x0 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    (s.q[0] - exact).abs() / x0
}

#[test]
fn newmark_matches_the_damped_oscillator_with_second_order_convergence() {
    let e1 = sdof_error(1e-3);
    let e2 = sdof_error(5e-4);
    let e3 = sdof_error(2.5e-4);
    assert!(e1 < 1e-2, "{e1}");
    for (a, b) in [(e1, e2), (e2, e3)] {
        let order = (a / b).log2();
        assert!((order - 2.0).abs() < 0.15, "order {order} ({a} -> {b})");
    }
}

#[test]
fn newmark_settles_on_the_static_solution() {
    // Integer overlap ratio: constant mesh stiffness; the damped response settles on K^-1 F.
    let d = design(
        "feki2017-case1",
        true,
        &[
            "stage1.overlap_ratio=1.0",
            "stage1.profile_contact_ratio=1.0",
        ],
    );
    let sys = System::new(&d);
    let asm = sys.assembly.clone();
    let qs = static_solution(&asm, 0.0, sys.rigid_mode()).unwrap();
    // Residual of the static solve.
    let k = asm.k_at(0.0);
    let n = asm.n;
    let fmax = asm
        .force
        .iter()
        .cloned()
        .fold(0.0, |a: f64, b| a.max(b.abs()));
    for i in 0..n {
        let r: f64 = (0..n).map(|j| k[i * n + j] * qs[j]).sum::<f64>() - asm.force[i];
        assert!(r.abs() < 1e-6 * fmax, "residual {r}");
    }
    let mut nm = Fast::new(&asm, rayleigh(20.0, 1e-4), avg(2e-4)).unwrap();
    let mut s = State {
        t: 0.0,
        q: vec![0.0; n],
        v: vec![0.0; n],
        a: vec![0.0; n],
    };
    for (i, f) in asm.force.iter().enumerate() {
        s.a[i] = f / asm.mass[i];
    }
    for _ in 0..20_000 {
        nm.step(&mut s).unwrap();
    }
    let scale = qs.iter().cloned().fold(0.0, |a: f64, b| a.max(b.abs()));
    let err =
        s.q.iter()
            .zip(&qs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    assert!(err < 1e-6 * scale, "{err} vs {scale}");
}

/// Largest relative difference of the displacements of the fast and the plain integrators
/// over `steps` steps of a preset from its static solution.
fn fast_vs_plain(preset: &str, config: NewmarkConfig, steps: u64) -> f64 {
    let d = design(preset, false, &[]);
    let sys = System::new(&d);
    let asm = &sys.assembly;
    let damping = rayleigh(9.0, 1.8e-5);
    let c = damping.matrix(asm, &asm.k_mean());
    let q0 = static_solution(asm, 0.0, sys.rigid_mode()).unwrap();
    let start = State::at_rest(q0);
    let (mut a, mut b) = (start.clone(), start);
    let mut fast = Fast::new(asm, damping, config).unwrap();
    let mut plain = Plain::new(asm, c, config);
    let mut worst = 0.0_f64;
    for _ in 0..steps {
        fast.step(&mut a).unwrap();
        plain.step(&mut b).unwrap();
        let scale = b.q.iter().cloned().fold(0.0, |m: f64, x| m.max(x.abs()));
        let err =
            a.q.iter()
                .zip(&b.q)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
        worst = worst.max(err / scale);
    }
    assert_eq!(fast.stats.factorizations, 1);
    assert_eq!(plain.stats.factorizations, steps);
    worst
}

#[test]
fn fast_newmark_equals_the_plain_one() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let worst = fast_vs_plain(preset, avg(1.26e-4), 1500);
        assert!(worst < 1e-9, "{preset}: {worst}");
    }
}

/// The damping fold and the coefficients hold for any Newmark parameters, not only average
/// acceleration: a numerically damped scheme (`gamma = 0.6`, `beta = (gamma + 1/2)^2 / 4`).
#[test]
fn fast_newmark_equals_the_plain_one_for_a_numerically_damped_scheme() {
    let config = NewmarkConfig {
        beta: 0.3025,
        gamma: 0.6,
        dt: 1.26e-4,
    };
    let worst = fast_vs_plain("feki2017-case1", config, 500);
    assert!(worst < 1e-9, "{worst}");
}

/// docs/models/lumped.md / paper Figs. 4 and 6: the lumped ring-sensor spectrum keeps the
/// phenomenological selection rule: lines the rule removes are at least 40 dB below the
/// strongest line of their harmonic (Newmark, stage-1 lines and stage-2 lines with `l = 0`).
#[test]
fn lumped_spectrum_keeps_the_selection_rule_of_both_paper_cases() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = gearbox::load(&Source::Preset(preset.into()), &[]).unwrap();
        let o = gearsweep::lumped::newmark::run(&d, &OutputRange::default()).unwrap();
        assert_eq!(o.lines.len(), OutputRange::default().lumped_line_count(2));
        for stage in 1..=2u8 {
            for k in 1..=3 {
                let h: Vec<_> = o
                    .lines
                    .iter()
                    .filter(|l| l.stage == stage && l.k == k)
                    .collect();
                let max = h.iter().map(|l| l.amplitude).fold(0.0, f64::max);
                assert!(max > 0.0);
                // Newmark's FFT bin of a stage-2 line with a stage-1 order `l != 0` also holds
                // the pure stage-2 sideband that shares its frequency (case 2); the rule is
                // checked there by harmonic balance, which reads by label
                // (tests/lumped_harmonic.rs).
                for l in h
                    .iter()
                    .filter(|l| l.phasing < 1e-9 && (l.stage == 1 || l.l == 0))
                {
                    let db = 20.0 * (l.amplitude / max).log10();
                    assert!(
                        db < -40.0,
                        "{preset}: removed line {l:?} only {db:.1} dB down"
                    );
                }
            }
        }
        // Case 2 (group B): no stage-1 mesh line; its surviving sidebands are strong.
        if preset == "feki2017-case2" {
            let mesh = o
                .lines
                .iter()
                .find(|l| l.stage == 1 && l.k == 1 && l.q == 0 && l.l == 0)
                .unwrap();
            let side = o
                .lines
                .iter()
                .find(|l| l.stage == 1 && l.k == 1 && l.q == 1 && l.l == 0)
                .unwrap();
            assert!(
                mesh.amplitude < 1e-4 * side.amplitude,
                "{mesh:?} vs {side:?}"
            );
        }
    }
}

/// Parker (2000): equally spaced planets, mesh harmonic l with `l Zs mod N` not in {0, 1, N-1}
/// excites only planet modes: the central members do not respond at that harmonic.
#[test]
fn parker_mesh_phasing_rule_on_the_dynamic_response() {
    for n in [4usize, 5] {
        // 22 / 28 / 78: (22 + 78) / N is an integer for N = 4 and 5; 22 mod N = 2.
        let d = design(
            "feki2017-case1",
            true,
            &[
                "stage1.sun_teeth=22",
                "stage1.planet_teeth=28",
                "stage1.ring_teeth=78",
                &format!("stage1.planets={n}"),
            ],
        );
        let s = &d.stages[0];
        let sys = System::new(&d);
        let asm = &sys.assembly;
        let c = rayleigh(15.0, 2e-5);
        // Steps per mesh period divisible by N: the planet-to-planet mesh delay (a multiple of
        // Tp / N) is a whole number of steps, so the discrete system keeps the symmetry.
        let per = 60usize;
        let dt = 1.0 / (s.mesh_hz * per as f64);
        let q0 = static_solution(asm, 0.0, sys.rigid_mode()).unwrap();
        let nd = asm.n;
        let mut st = State {
            t: 0.0,
            q: q0,
            v: vec![0.0; nd],
            a: vec![0.0; nd],
        };
        let mut nm = Fast::new(asm, c, avg(dt)).unwrap();
        for _ in 0..per * 400 {
            nm.step(&mut st).unwrap();
        }
        let periods = 8;
        let mut rec = vec![vec![0.0; per * periods]; nd];
        for i in 0..per * periods {
            nm.step(&mut st).unwrap();
            for (j, r) in rec.iter_mut().enumerate() {
                r[i] = st.q[j];
            }
        }
        let harmonic = |x: &[f64], l: usize| -> f64 {
            let m = x.len() as f64;
            let c: Complex64 = x
                .iter()
                .enumerate()
                .map(|(i, &v)| {
                    v * Complex64::from_polar(
                        1.0,
                        -std::f64::consts::TAU * (l * periods) as f64 * i as f64 / m,
                    )
                })
                .sum();
            2.0 * c.norm() / m
        };
        let central: Vec<usize> = asm
            .bodies
            .iter()
            .filter(|b| !matches!(b.kind, BodyKind::Planet(_)))
            .flat_map(|b| b.offset..b.offset + 6)
            .collect();
        let planet: Vec<usize> = (0..nd).filter(|i| !central.contains(i)).collect();
        for l in 1..=4usize {
            let cls = (l * 22) % n;
            let c_amp = central
                .iter()
                .map(|&j| harmonic(&rec[j], l))
                .fold(0.0, f64::max);
            let p_amp = planet
                .iter()
                .map(|&j| harmonic(&rec[j], l))
                .fold(0.0, f64::max);
            if cls != 0 && cls != 1 && cls != n - 1 {
                assert!(
                    c_amp < 1e-6 * p_amp,
                    "N {n} l {l}: central {c_amp:e} vs planets {p_amp:e}"
                );
            } else {
                assert!(
                    c_amp > 1e-3 * p_amp,
                    "N {n} l {l}: the central members respond"
                );
            }
        }
    }
}

#[test]
fn a_diverging_integration_reports_time_and_step() {
    let mut asm = sdof(1.0, 100.0);
    asm.force = vec![f64::NAN];
    let mut nm = Fast::new(&asm, rayleigh(0.1, 0.0), avg(1e-3)).unwrap();
    let mut s = State {
        t: 0.0,
        q: vec![0.0],
        v: vec![0.0],
        a: vec![0.0],
    };
    for _ in 0..3 {
        let _ = nm.step(&mut s);
    }
    let e = Fast::new(&asm, rayleigh(0.1, 0.0), avg(1e-3))
        .unwrap()
        .step(&mut State {
            t: 0.5,
            q: vec![0.0],
            v: vec![0.0],
            a: vec![0.0],
        })
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the integration diverged at t = 0.501000 s (step 1)"
    );
}

/// A capacitance system the fast integrator cannot solve is reported as such (not as a
/// Cholesky failure), with its time and step: a one-DOF model whose mesh waveform is
/// degenerate (a NaN contact ratio: NaN stiffness) defeats both the fixed-point iterations
/// and the LU fallback.
#[test]
fn a_singular_capacitance_system_reports_time_and_step() {
    let mut asm = sdof(1.0, 100.0);
    let mut w = [0.0; 12];
    w[0] = 1.0;
    asm.contacts.push(Contact {
        stage: 0,
        planet: 0,
        kind: MeshKind::Sun,
        dofs: [0; 12],
        w,
        k_mean: 50.0,
        lag: 0.0,
        mesh_hz: 10.0,
        waveform: MeshStiffness::new(
            HelicalMesh {
                profile: f64::NAN,
                overlap: 0.0,
            },
            3,
        ),
        fault: None,
    });
    let mut nm = Fast::new(&asm, rayleigh(0.1, 0.0), avg(1e-3)).unwrap();
    let e = nm
        .step(&mut State {
            t: 0.0,
            q: vec![0.0],
            v: vec![0.0],
            a: vec![0.0],
        })
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "capacitance system singular at t = 0.001000 s (step 1)"
    );
    assert_eq!(nm.stats.capacitance_fallbacks, 1);
}

/// Issue 12: with four planets (`Zs = 21, Zp = 63, Zr = 147`) the planets' tilts about their
/// radial axes give a planet mode and an in-phase rotational-axial mode within 1e-7 of each
/// other; grouping by frequency alone showed a planet mode of multiplicity 2. Within a family
/// every planet frequency is simple (N - 3 = 1), whatever the planets' tilt stiffness.
#[test]
fn four_planets_have_simple_planet_modes_whatever_the_tilt_stiffness() {
    use gearsweep::lumped::modes::degenerate_groups;
    for k_tilt in ["1e9", "3e9", "1e10"] {
        let d = design(
            "feki2017-case1",
            false,
            &[
                "stage1.sun_teeth=21",
                "stage1.planet_teeth=63",
                "stage1.ring_teeth=147",
                "stage1.planets=4",
                &format!("stage1.planet.k_tilt={k_tilt}"),
            ],
        );
        let ms = modes(&Assembly::new(&d));
        let planet: Vec<usize> = degenerate_groups(&ms, 1e-7)
            .into_iter()
            .filter(|&(i, _)| ms[i].family == Family::Planet)
            .map(|(_, m)| m)
            .collect();
        assert_eq!(planet, vec![1; 6], "k_tilt {k_tilt}");
    }
}
