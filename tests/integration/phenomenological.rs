//! Physics tests of the phenomenological model: closed forms against independent
//! computations, the selection rule, the paper's phase bookkeeping.

use crate::common;

use common::*;
use gearsweep::phenomenological::synth::SynthesisSettings;
use gearsweep::phenomenological::Model;
use gearsweep::sensor::HannWindow;
use gearsweep::spectrum::{OutputRange, ZERO_PHASING};

fn check_synthesis(name: &str, d: &gearsweep::gearbox::Design, range: OutputRange) {
    let alias = SynthesisSettings::default().alias_sidebands;
    let (lines, worst) = check_synthesis_with(name, d, range, alias);
    eprintln!(
        "{name}: {} lines, worst relative error {worst:.2e}",
        lines.len()
    );
}

#[test]
fn analytic_spectrum_matches_synthesized_signal_case1() {
    check_synthesis(
        "case1",
        &design("feki2017-case1", &[]),
        OutputRange::default(),
    );
}

#[test]
fn analytic_spectrum_matches_synthesized_signal_case2() {
    check_synthesis(
        "case2",
        &design("feki2017-case2", &[]),
        OutputRange::default(),
    );
}

#[test]
fn analytic_spectrum_matches_synthesized_signal_group_c_unequal_loads() {
    let d = group_c_unequal();
    assert_eq!(d.stages[0].classification.group.as_str(), "C");
    check_synthesis("group C", &d, OutputRange::default());
}

#[test]
fn analytic_spectrum_matches_synthesized_signal_group_d_unequal_loads() {
    let d = group_d_unequal();
    assert_eq!(d.stages[0].classification.group.as_str(), "D");
    check_synthesis(
        "group D",
        &d,
        OutputRange {
            harmonics: 3,
            sidebands: 8,
            intermod: 2,
            ..Default::default()
        },
    );
}

#[test]
fn analytic_spectrum_matches_synthesized_signal_single_stage() {
    let mut gb = gearbox("feki2017-case2");
    gb.stage2 = None;
    gb.stage1.load_share = Some(vec![1.0, 1.5, 0.5]);
    check_synthesis(
        "single stage",
        &gb.validate().unwrap(),
        OutputRange {
            harmonics: 2,
            sidebands: 10,
            intermod: 0,
            ..Default::default()
        },
    );
}

#[test]
fn fast_spectrum_equals_direct_terms_including_folded_negative_frequencies() {
    // Stage-2 mesh frequency high against stage 1: k fp1 + l fp2 + q fc1 < 0 for some lines.
    let designs = [
        design("feki2017-case1", &[]),
        group_d_unequal(),
        design(
            "feki2017-case1",
            &[
                "stage2.sun_teeth=100",
                "stage2.planet_teeth=50",
                "stage2.ring_teeth=200",
                "stage1.ring_teeth=153",
                "stage1.planet_teeth=66",
                "assembly=\"ignore\"",
            ],
        ),
    ];
    let mut negatives = 0;
    for d in &designs {
        let m = Model::new(d, &OutputRange::default());
        for l in m.spectrum(true) {
            let r = m.line(l.stage, l.k.into(), l.q.into(), l.l.into(), l.r.into());
            if m.freq_index(l.stage, l.k.into(), l.q.into(), l.l.into(), l.r.into()) < 0 {
                negatives += 1;
            }
            assert!((l.freq_hz - r.freq_hz).abs() <= 1e-12 * r.freq_hz.max(1.0));
            assert!((l.amplitude - r.amplitude).abs() <= 1e-13, "{l:?} vs {r:?}");
            assert!((l.phasing - r.phasing).abs() <= 1e-12);
            if r.amplitude > 1e-12 {
                let dphi = (l.phase_rad - r.phase_rad).rem_euclid(std::f64::consts::TAU);
                assert!(
                    dphi.min(std::f64::consts::TAU - dphi) < 1e-9,
                    "{l:?} vs {r:?}"
                );
            }
            assert!(
                l.freq_hz >= 0.0
                    && l.phase_rad > -std::f64::consts::PI
                    && l.phase_rad <= std::f64::consts::PI
            );
        }
    }
    assert!(
        negatives > 0,
        "the third design must exercise negative frequencies"
    );
}

/// Independent statement of the rule: equal spacing, equal loads, a term survives iff
/// `(k Zr + q + l Zr2) mod N == 0`.
#[test]
fn selection_rule_for_equally_spaced_equally_loaded_planets() {
    for n in 3..=6_i64 {
        for zr in [90_i64, 150, 151, 152, 153, 97] {
            let zs = (1..60)
                .map(|z| z + 20)
                .find(|zs| (zs + zr) % n == 0 && zr - zs > 20)
                .unwrap();
            let zp = (zr - zs) / 2;
            let sets = [
                format!("stage1.ring_teeth={zr}"),
                format!("stage1.sun_teeth={zs}"),
                format!("stage1.planet_teeth={zp}"),
                format!("stage1.planets={n}"),
                format!("stage2.planets={n}"),
                "assembly=\"ignore\"".to_string(),
            ];
            let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
            let d = design("feki2017-case1", &sets);
            let zr2 = i64::from(d.stages[1].ring_teeth);
            let m = Model::new(&d, &OutputRange::default());
            let mut survivors = 0;
            for l in m.spectrum(true) {
                let (k, q, ll) = (i64::from(l.k), i64::from(l.q), i64::from(l.l));
                let sum = if l.stage == 1 {
                    k * zr + q + ll * zr2
                } else {
                    k * zr2 + q
                };
                let expect = sum.rem_euclid(n) == 0;
                if expect {
                    survivors += 1;
                    assert!((l.phasing - 1.0).abs() < 1e-12, "N {n} Zr {zr} {l:?}");
                } else {
                    assert!(l.phasing < 1e-12, "N {n} Zr {zr} {l:?}");
                }
            }
            assert!(survivors > 0);
            // Every surviving stage-2 line is a multiple of the planet-pass frequency N fc2.
            let fc2 = d.stages[1].carrier_hz;
            for l in m.spectrum(false).iter().filter(|l| l.stage == 2) {
                let r = l.freq_hz / (n as f64 * fc2);
                assert!((r - r.round()).abs() < 1e-9, "{l:?}");
            }
        }
    }
}

#[test]
fn default_output_omits_cancelled_lines_only() {
    let m = Model::new(&design("feki2017-case2", &[]), &OutputRange::default());
    let all = m.spectrum(true);
    let kept = m.spectrum(false);
    // Cancelled by the phasing, or by the window: alpha_q = 0 at q = +-2N, +-3N (N = 3 here),
    // sinc(q / N) / (1 - (q / N)^2) at integer q / N beyond 1.
    let windowed = |l: &gearsweep::spectrum::Line| l.q.abs() >= 6 && l.q % 3 == 0;
    assert!(all
        .iter()
        .filter(|l| windowed(l))
        .all(|l| l.amplitude == 0.0));
    // ... or zero by construction: the cross-stage lines k = 0 (beta_0 = 0, docs/models/sensor.md).
    assert!(all.iter().filter(|l| l.k == 0).all(|l| l.amplitude == 0.0));
    assert_eq!(
        kept.len(),
        all.iter()
            .filter(|l| l.phasing > ZERO_PHASING && !windowed(l) && l.k != 0)
            .count()
    );
    assert!(kept.iter().all(|l| l.amplitude > 0.0));
    assert!(kept.len() < all.len());
    // Group B: no line at the stage-1 mesh frequency and its non-multiple-of-N harmonics.
    assert!(!kept
        .iter()
        .any(|l| l.stage == 1 && l.q == 0 && l.l == 0 && l.k % 3 != 0));
    assert!(kept
        .iter()
        .any(|l| l.stage == 1 && l.q == 0 && l.l == 0 && l.k == 3));
}

/// The paper's Tables 3-5 (case 2: Zr1 = 152, Zr2 = 90, N = 3): phases of terms (I) `k Zr1
/// psi`, (II) `q psi`, (III) `l Zr2 psi` in turns, checked against integer arithmetic, and the
/// constructive combinations derived from them.
#[test]
fn phase_bookkeeping_of_tables_3_to_5() {
    let d = design("feki2017-case2", &[]);
    let m = Model::new(
        &d,
        &OutputRange {
            harmonics: 3,
            sidebands: 3,
            intermod: 3,
            ..Default::default()
        },
    );
    let third = |x: i64| x.rem_euclid(3) as f64 / 3.0;
    for i in 0..3_i64 {
        for k in 1..=3_i64 {
            let [t1, _, _] = m.phase_terms(1, i as usize, k, 0, 0);
            assert!(
                (t1 - third(k * 152 * i)).abs() < 1e-12,
                "Table 3 k {k} planet {}",
                i + 1
            );
        }
        for q in -3..=3_i64 {
            let [_, t2, _] = m.phase_terms(1, i as usize, 0, q, 0);
            assert!(
                (t2 - third(q * i)).abs() < 1e-12,
                "Table 4 q {q} planet {}",
                i + 1
            );
        }
        for l in 1..=3_i64 {
            let [_, _, t3] = m.phase_terms(1, i as usize, 0, 0, l);
            assert!(
                t3.abs() < 1e-12 || (t3 - 1.0).abs() < 1e-12,
                "Table 5 l {l}: 90/3 is an integer"
            );
        }
    }
    // Table 3, row k = 1: {0, 2/3, 1/3}, as printed in the paper.
    let row: Vec<f64> = (0..3).map(|i| m.phase_terms(1, i, 1, 0, 0)[0]).collect();
    assert!((row[1] - 2.0 / 3.0).abs() < 1e-12 && (row[2] - 1.0 / 3.0).abs() < 1e-12);

    // Constructive (k, q) pairs: every planet's (I) + (II) equal mod 1.
    let constructive = |k: i64, q: i64, l: i64| {
        let p: Vec<f64> = (0..3)
            .map(|i| {
                let [a, b, c] = m.phase_terms(1, i, k, q, l);
                (a + b + c).rem_euclid(1.0)
            })
            .collect();
        p.iter().all(|x| {
            let d = (x - p[0]).rem_euclid(1.0);
            !(1e-9..=1.0 - 1e-9).contains(&d)
        })
    };
    let mut kq = Vec::new();
    for k in 1..=3 {
        for q in -3..=3 {
            let c = constructive(k, q, 0);
            assert_eq!(c, m.phasing(1, k, q, 0, 0) > 0.5, "(k, q) = ({k}, {q})");
            if c {
                kq.push((k, q));
            }
        }
    }
    // The paper's list is contained; (2, 2) is the one it omits.
    for p in [(1, -2), (1, 1), (2, -1), (3, -3), (3, 0), (3, 3)] {
        assert!(kq.contains(&p), "paper's {p:?}");
    }
    assert!(kq.contains(&(2, 2)));
    assert_eq!(kq.len(), 7);
    let kl: Vec<(i64, i64)> = (1..=3)
        .flat_map(|k| (1..=3).map(move |l| (k, l)))
        .filter(|&(k, l)| constructive(k, 0, l))
        .collect();
    assert_eq!(kl, vec![(3, 1), (3, 2), (3, 3)]);
}

#[test]
fn group_c_has_the_same_relative_sidebands_for_every_harmonic_and_symmetric_magnitudes() {
    let d = group_c_unequal();
    let m = Model::new(&d, &OutputRange::default());
    for q in -6..=6 {
        let p1 = m.phasing(1, 1, q, 0, 0);
        for k in 2..=3 {
            assert!((m.phasing(1, k, q, 0, 0) - p1).abs() < 1e-12, "k {k} q {q}");
        }
    }
    // Equal loads: |S(q)| = |S(-q)| (the loads here are unequal on purpose; check equal loads).
    let d = design(
        "feki2017-case1",
        &[
            "stage1.sun_teeth=30",
            "stage1.planet_teeth=60",
            "stage1.spacing_deg=[0, 108, 240]",
        ],
    );
    let m = Model::new(&d, &OutputRange::default());
    for k in 1..=3 {
        for q in 1..=6 {
            assert!((m.phasing(1, k, q, 0, 0) - m.phasing(1, k, -q, 0, 0)).abs() < 1e-12);
        }
    }
}

#[test]
fn group_b_sidebands_are_asymmetric_and_group_d_is_richer_than_a() {
    let b = Model::new(&design("feki2017-case2", &[]), &OutputRange::default());
    let asym = (1..=6).any(|q| (b.phasing(1, 1, q, 0, 0) - b.phasing(1, 1, -q, 0, 0)).abs() > 0.5);
    assert!(asym);
    let a = Model::new(&design("feki2017-case1", &[]), &OutputRange::default())
        .spectrum(false)
        .len();
    let d = Model::new(
        &design(
            "feki2017-case1",
            &[
                "stage1.sun_teeth=30",
                "stage1.planet_teeth=60",
                "stage1.spacing_deg=[0, 118, 242]",
            ],
        ),
        &OutputRange::default(),
    )
    .spectrum(false)
    .len();
    assert!(d > a, "D {d} lines, A {a}");
}

#[test]
fn line_amplitude_follows_the_paper_magnitude_for_group_a() {
    // Paper section 4: surviving lines have magnitude N alpha_q beta_k gamma_l (two-sided).
    let d = design("feki2017-case1", &[]);
    let m = Model::new(&d, &OutputRange::default());
    let mesh = gearsweep::mesh::HelicalMesh {
        profile: 1.6,
        overlap: 1.3,
    };
    let w = HannWindow { rho: 1.0 / 3.0 };
    for l in m.spectrum(false).iter().filter(|l| l.stage == 2) {
        let expect = 2.0 * 3.0 * w.alpha(l.q.into()).abs() * mesh.harmonic(l.k.into()).abs();
        assert!((l.amplitude - expect).abs() < 1e-14, "{l:?}");
    }
}

#[test]
fn unequal_loads_scale_the_phasing_factor() {
    // One planet carrying everything: no cancellation at all, P = 1 for every line.
    let d = design("feki2017-case2", &["stage1.load_share=[1, 0, 0]"]);
    let m = Model::new(&d, &OutputRange::default());
    for l in m.spectrum(true).iter().filter(|l| l.stage == 1) {
        assert!((l.phasing - 1.0).abs() < 1e-12);
    }
}
