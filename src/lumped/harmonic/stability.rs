//! The first-order parametric stability check of the harmonic balance.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::complex::C64;
use super::state::{gamma, Modal};
use crate::lumped::assembly::Assembly;
use crate::lumped::damping::Damping;
use crate::lumped::modes::Mode;
use std::f64::consts::TAU;

/// The first-order stability margin of the parametric resonances of the meshes (method of
/// multiple scales on the mean system's elastic modes, Nayfeh & Mook ch. 5).
///
/// For stage `s`, stiffness harmonic `h >= 1` and elastic modes `i <= j` near the sum-type
/// combination resonance `h W_s = w_i + w_j + sigma` (principal for `i = j`), with
/// `p = sum_{m in s} gamma_m,h a_i,m a_j,m` the modal coupling of the harmonic,
/// `Lambda = |p|^2 / (16 w_i w_j)` and `mu_i = c_i / 2`, the first-order amplitude equations
/// grow exactly when `4 Lambda > mu_i mu_j + sigma^2 mu_i mu_j / (mu_i + mu_j)^2` (for
/// `i = j`: `mu^2 + sigma^2 / 4`; undamped: `sigma^2 / 4`). The margin of a pair is that
/// right-hand side over `4 Lambda`: 1 on the tongue's boundary, below 1 inside. Returns the
/// smallest margin with its stage (1-based), harmonic and the two modes' frequencies (Hz).
/// Higher-order tongues (`h W_s = (w_i + w_j) / n`, `n >= 2`) are not checked.
#[doc(hidden)]
pub fn parametric_margin(
    asm: &Assembly,
    modes: &[Mode],
    damping: &Damping,
    base_hz: [f64; 2],
) -> (f64, usize, i64, f64, f64) {
    let modal = Modal::new(asm, modes, damping);
    margin_of(asm, &modal, base_hz)
}

/// `4 Lambda` at the boundary of the tongue of modes `i`, `j` detuned by `sigma` (the
/// numerator of a pair's margin, see [`parametric_margin`]).
fn threshold(modal: &Modal, i: usize, j: usize, sigma: f64) -> f64 {
    let (mi, mj) = (0.5 * modal.c[i], 0.5 * modal.c[j]);
    if i == j {
        sigma * sigma / 4.0 + mi * mi
    } else if mi * mj > 0.0 {
        sigma * sigma * mi * mj / ((mi + mj) * (mi + mj)) + mi * mj
    } else {
        sigma * sigma / 4.0
    }
}

/// The contacts of a stage (0-based) and their largest stiffness harmonic.
fn stage_contacts(asm: &Assembly, stage: usize) -> (Vec<usize>, i64) {
    let ms: Vec<usize> = (0..asm.contacts.len())
        .filter(|&m| (asm.contacts[m].stage == 0) == (stage == 0))
        .collect();
    let hmax = ms
        .iter()
        .map(|&m| asm.contacts[m].waveform.harmonics())
        .max()
        .unwrap_or(0) as i64;
    (ms, hmax)
}

pub(super) fn margin_of(
    asm: &Assembly,
    modal: &Modal,
    base_hz: [f64; 2],
) -> (f64, usize, i64, f64, f64) {
    let r = asm.contacts.len();
    let nm = modal.w.len();
    let mut best = (f64::INFINITY, 0, 0, 0.0, 0.0);
    for stage in 0..2 {
        let (ms, hmax) = stage_contacts(asm, stage);
        let big = TAU * base_hz[stage];
        // |a_i| over the stage's contacts: |p| <= max |gamma| |a_i| |a_j| (Cauchy-Schwarz)
        // bounds a pair's margin from below, so pairs that cannot beat the best are skipped.
        // The modes by frequency.
        let mut order: Vec<usize> = (0..nm).collect();
        order.sort_by(|&a, &b| modal.w[a].total_cmp(&modal.w[b]));
        let ws: Vec<f64> = order.iter().map(|&i| modal.w[i]).collect();
        let na: Vec<f64> = (0..nm)
            .map(|i| {
                ms.iter()
                    .map(|&m| modal.a[i * r + m].powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        for h in 1..=hmax {
            let gam: Vec<C64> = ms.iter().map(|&m| gamma(asm, m, h)).collect();
            let gmax = gam.iter().map(|g| g.norm()).fold(0.0, f64::max);
            let om = h as f64 * big;
            for (si, &i) in order.iter().enumerate() {
                // The partners near the resonance, |om - w_i - w_j| <= om / 2: a window of
                // the sorted frequencies (each unordered pair once, si <= sj).
                let (lo, hi) = (0.5 * om - ws[si], 1.5 * om - ws[si]);
                let from = ws.partition_point(|&w| w < lo).max(si);
                let to = ws.partition_point(|&w| w <= hi).max(from);
                for &j in &order[from..to] {
                    let sigma = om - modal.w[i] - modal.w[j];
                    // Far from the resonance the pair is stable by a wide margin.
                    if sigma.abs() > 0.5 * om {
                        continue;
                    }
                    let numerator = threshold(modal, i, j, sigma);
                    let bound = (gmax * na[i] * na[j]).powi(2) / (16.0 * modal.w[i] * modal.w[j]);
                    if bound == 0.0 || numerator / (4.0 * bound) >= best.0 {
                        continue;
                    }
                    let p: C64 = ms
                        .iter()
                        .zip(&gam)
                        .map(|(&m, g)| g * modal.a[i * r + m] * modal.a[j * r + m])
                        .sum();
                    let lambda = p.norm_sqr() / (16.0 * modal.w[i] * modal.w[j]);
                    if lambda == 0.0 {
                        continue;
                    }
                    let margin = numerator / (4.0 * lambda);
                    if margin < best.0 {
                        best = (margin, stage + 1, h, modal.w[i] / TAU, modal.w[j] / TAU);
                    }
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::super::job::Setup;
    use super::*;
    use crate::gearbox::{load, Source};

    /// Every pair of every harmonic, as the definition reads (no window, no bound).
    fn brute_force(asm: &Assembly, modal: &Modal, base_hz: [f64; 2]) -> f64 {
        let r = asm.contacts.len();
        let nm = modal.w.len();
        let mut best = f64::INFINITY;
        for stage in 0..2 {
            let (ms, hmax) = stage_contacts(asm, stage);
            for h in 1..=hmax {
                let om = h as f64 * TAU * base_hz[stage];
                for i in 0..nm {
                    for j in i..nm {
                        let sigma = om - modal.w[i] - modal.w[j];
                        if sigma.abs() > 0.5 * om {
                            continue;
                        }
                        let numerator = threshold(modal, i, j, sigma);
                        let p: C64 = ms
                            .iter()
                            .map(|&m| gamma(asm, m, h) * modal.a[i * r + m] * modal.a[j * r + m])
                            .sum();
                        let lambda = p.norm_sqr() / (16.0 * modal.w[i] * modal.w[j]);
                        if lambda > 0.0 {
                            best = best.min(numerator / (4.0 * lambda));
                        }
                    }
                }
            }
        }
        best
    }

    #[test]
    fn the_windowed_search_finds_the_smallest_margin_of_every_pair() {
        // The paper's cases, and case 1 at input speeds that put mesh harmonics near
        // combination resonances (small margins).
        for (preset, speeds) in [
            ("feki2017-case1", vec![7.166, 30.0, 55.0, 120.0]),
            ("feki2017-case2", vec![6.8944, 40.0]),
        ] {
            for speed in speeds {
                let sets: [crate::gearbox::Override; 1] =
                    [format!("input_speed_hz={speed}").parse().unwrap()];
                let d = load(&Source::Preset(preset.into()), &sets).unwrap();
                let setup = Setup::new(&d).unwrap();
                let asm = &setup.sys.assembly;
                let got = margin_of(asm, &setup.modal, setup.base_hz).0;
                let want = brute_force(asm, &setup.modal, setup.base_hz);
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs(),
                    "{preset} at {speed} Hz: {got} vs {want}"
                );
            }
        }
    }
}
