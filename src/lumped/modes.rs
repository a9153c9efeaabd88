//! Natural frequencies and mode families of `M` and the mean stiffness.
//!
//! The generalized problem `K phi = w^2 M phi` is solved as the symmetric problem
//! `M^-1/2 K M^-1/2 v = w^2 v` (`M` is diagonal). Families are told by eigenvector structure
//! (physics.md section 5), with the kinetic-energy fractions of `v`:
//! - `rigid`: zero frequency (the drivetrain's free rotation);
//! - `planet`: the central members (carrier, ring, sun of every stage) do not move;
//! - `rotational-axial`: central members only turn and move axially (`w`, `rho_z`);
//! - `translational-tilting`: central members only translate in-plane and tilt
//!   (`u`, `v`, `rho_x`, `rho_y`);
//! - `mixed`: anything else (unequal spacing, accidental degeneracy).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::{Assembly, BodyKind, DOF};
use nalgebra::{DMatrix, SymmetricEigen};

/// Energy fraction below which a group of DOFs counts as still.
pub(crate) const STILL: f64 = 1e-8;

/// A mode family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Zero frequency.
    Rigid,
    /// Central members turn and move axially only.
    RotationalAxial,
    /// Central members translate and tilt only.
    TranslationalTilting,
    /// Central members still.
    Planet,
    /// None of the above.
    Mixed,
}

impl Family {
    /// The name in the `modes` output.
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Rigid => "rigid",
            Family::RotationalAxial => "rotational-axial",
            Family::TranslationalTilting => "translational-tilting",
            Family::Planet => "planet",
            Family::Mixed => "mixed",
        }
    }
}

/// One mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Family.
    pub family: Family,
    /// Mass-normalised shape `phi` (`phi^T M phi = 1`).
    pub shape: Vec<f64>,
    /// Kinetic-energy fraction per stage.
    pub stage_energy: Vec<f64>,
}

fn symmetric(a: &Assembly, k: &[f64]) -> DMatrix<f64> {
    let n = a.n;
    let s: Vec<f64> = a.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    DMatrix::from_fn(n, n, |i, j| {
        0.5 * (k[i * n + j] + k[j * n + i]) * s[i] * s[j]
    })
}

/// Every mode of `M` and the mean stiffness, by increasing frequency.
pub fn modes(a: &Assembly) -> Vec<Mode> {
    let n = a.n;
    let eig = SymmetricEigen::new(symmetric(a, &a.k_mean()));
    let lmax = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .max(1e-300);
    let central: Vec<bool> = (0..n)
        .map(|i| {
            a.bodies
                .iter()
                .any(|b| b.offset == i / DOF * DOF && !matches!(b.kind, BodyKind::Planet(_)))
        })
        .collect();
    let stage_of: Vec<usize> = (0..n)
        .map(|i| {
            a.bodies
                .iter()
                .find(|b| b.offset == i / DOF * DOF)
                .map_or(0, |b| b.stage)
        })
        .collect();
    let stages = stage_of.iter().max().map_or(1, |m| m + 1);
    let mut out: Vec<Mode> = (0..n)
        .map(|c| {
            let lam = eig.eigenvalues[c];
            let v = eig.eigenvectors.column(c);
            let total: f64 = v.iter().map(|x| x * x).sum();
            let (mut ra, mut tt) = (0.0, 0.0);
            let mut stage_energy = vec![0.0; stages];
            for i in 0..n {
                let e = v[i] * v[i] / total;
                stage_energy[stage_of[i]] += e;
                if central[i] {
                    match i % DOF {
                        2 | 5 => ra += e,
                        _ => tt += e,
                    }
                }
            }
            let family = if lam.abs() <= 1e-10 * lmax {
                Family::Rigid
            } else if ra < STILL && tt < STILL {
                Family::Planet
            } else if tt < STILL {
                Family::RotationalAxial
            } else if ra < STILL {
                Family::TranslationalTilting
            } else {
                Family::Mixed
            };
            Mode {
                frequency_hz: if family == Family::Rigid {
                    0.0
                } else {
                    lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
                },
                family,
                shape: (0..n).map(|i| v[i] / a.mass[i].sqrt()).collect(),
                stage_energy,
            }
        })
        .collect();
    out.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    out
}

/// The shape of the drivetrain's rigid-body mode among `ms` (mass-normalised), if the supports
/// leave one.
pub(crate) fn rigid_mode(ms: &[Mode]) -> Option<&[f64]> {
    ms.iter()
        .find(|m| m.family == Family::Rigid)
        .map(|m| m.shape.as_slice())
}

/// Groups sorted frequencies into distinct values with multiplicities (relative tolerance).
pub fn multiplicities(freqs: &[f64], rel_tol: f64) -> Vec<(f64, usize)> {
    let mut out: Vec<(f64, usize)> = Vec::new();
    for &f in freqs {
        match out.last_mut() {
            Some((g, m)) if (f - *g).abs() <= rel_tol * g.abs().max(1e-9) => *m += 1,
            _ => out.push((f, 1)),
        }
    }
    out
}
