//! The damping of the lumped system, shared by both solvers: Newmark multiplies its matrix
//! ([`Damping::matrix`]), the harmonic balance takes its modal coefficients.
//!
//! From the design (`damping`): modal (every elastic mode `lumped.damping_ratio`, the rigid
//! rotation none) or Rayleigh `C = alpha M + beta K_mean` with the ratio at
//! `lumped.rayleigh_hz` (or the lowest and highest elastic natural frequencies).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::Assembly;
use super::modes::Family;
use super::system::System;
use crate::gearbox::{DampingModel, Design};
use std::f64::consts::TAU;

/// Rayleigh damping `C = alpha M + beta K`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayleighDamping {
    /// Mass-proportional coefficient `alpha`, 1/s.
    pub alpha: f64,
    /// Stiffness-proportional coefficient `beta`, s.
    pub beta: f64,
}

impl RayleighDamping {
    /// `C = alpha M + beta K` of an assembly's mass and the stiffness `k` (dense row-major).
    pub fn matrix(&self, asm: &Assembly, k: &[f64]) -> Vec<f64> {
        let n = asm.n;
        let mut c: Vec<f64> = k.iter().map(|x| self.beta * x).collect();
        for i in 0..n {
            c[i * n + i] += self.alpha * asm.mass[i];
        }
        c
    }
}

/// The damping a lumped job uses (from `lumped.damping` and `lumped.damping_ratio`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Every elastic mode of the mean system with this ratio; the rigid rotation undamped.
    Modal {
        /// The modal damping ratio.
        ratio: f64,
    },
    /// Rayleigh damping on `M` and the mean stiffness.
    Rayleigh(RayleighDamping),
}

impl Damping {
    /// The damping matrix, dense row-major: `M Phi diag(2 zeta w_i) Phi^T M` over the elastic
    /// modes (mass-normalised shapes), or `alpha M + beta K_mean`.
    pub fn matrix(&self, sys: &System) -> Vec<f64> {
        let asm = &sys.assembly;
        let n = asm.n;
        match self {
            Damping::Rayleigh(r) => r.matrix(asm, &asm.k_mean()),
            Damping::Modal { ratio } => {
                let mut c = vec![0.0; n * n];
                let mut mphi = vec![0.0; n];
                for m in sys.modes.iter().filter(|m| m.family != Family::Rigid) {
                    let coef = 2.0 * ratio * TAU * m.frequency_hz;
                    for i in 0..n {
                        mphi[i] = asm.mass[i] * m.shape[i];
                    }
                    for i in 0..n {
                        let ci = coef * mphi[i];
                        for j in 0..n {
                            c[i * n + j] += ci * mphi[j];
                        }
                    }
                }
                c
            }
        }
    }
}

/// The damping of a design's system (`lumped.damping`, `lumped.damping_ratio`, the Rayleigh
/// anchors or the lowest and highest elastic natural frequencies): what the Newmark job's
/// plan ([`super::newmark::plan`]) and the harmonic balance ([`super::harmonic`]) share,
/// without the time plan's limits.
pub(crate) fn damping(d: &Design, sys: &System) -> Damping {
    let elastic = elastic_hz(sys);
    let first = elastic.first().copied().unwrap_or(1.0);
    let zeta = d.lumped.damping_ratio;
    match d.lumped.damping {
        DampingModel::Modal => Damping::Modal { ratio: zeta },
        DampingModel::Rayleigh => {
            let (f1, f2) = match d.lumped.rayleigh_hz.as_slice() {
                [a, b] => (*a, *b),
                _ => (first, elastic.last().copied().unwrap_or(2.0 * first)),
            };
            let (w1, mut w2) = (TAU * f1, TAU * f2);
            if w2 <= w1 {
                w2 = 2.0 * w1;
            }
            Damping::Rayleigh(RayleighDamping {
                alpha: 2.0 * zeta * w1 * w2 / (w1 + w2),
                beta: 2.0 * zeta / (w1 + w2),
            })
        }
    }
}

/// The elastic natural frequencies of a system, Hz, increasing.
pub(super) fn elastic_hz(sys: &System) -> Vec<f64> {
    sys.modes
        .iter()
        .filter(|m| m.family != Family::Rigid && m.frequency_hz > 0.0)
        .map(|m| m.frequency_hz)
        .collect()
}
