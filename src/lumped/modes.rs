//! Natural frequencies and mode families of `M` and the mean stiffness.
//!
//! The generalized problem `K phi = w^2 M phi` is solved as the symmetric problem
//! `A v = w^2 v`, `A = M^-1/2 K M^-1/2` (`M` is diagonal). Families are told by eigenvector
//! structure (docs/models/lumped.md, modal structure), with the kinetic-energy fractions of `v`:
//! - `rigid`: a motion that deflects no spring (the drivetrain's free rotation);
//! - `planet`: the central members (carrier, ring, sun of every stage) do not move;
//! - `rotational-axial`: central members only turn and move axially (`w`, `rho_z`);
//! - `translational-tilting`: central members only translate in-plane and tilt
//!   (`u`, `v`, `rho_x`, `rho_y`);
//! - `mixed`: anything else (unequal spacing, accidental degeneracy).
//!
//! "Do not move" is an energy fraction below `STILL` = 1e-12: in a true planet mode the
//! central members are still by structure (their energy is rounding, 1e-20 or less), while the
//! in-phase tilt mode of the planets (below) moves them by 1e-9 of its energy.
//!
//! ## Rigid modes
//! A threshold on the eigenvalue relative to the largest one mistakes elastic modes for rigid
//! ones as soon as one support is very stiff (1e14 N/m on 1e-3 kg puts `max A` at 1e17, and
//! `1e-10 * 1e17` is a 50 Hz mode). Instead, rigid motions are the null space of the
//! Jacobi-scaled stiffness `H = D^-1/2 K D^-1/2`, `D = diag(K)`: a motion `q` is rigid when
//! `q^T K q <= 1e-9 q^T D q` (`RIGID`), i.e. it deflects its springs by less than 1e-9 of what
//! moving each DOF alone against its own springs would. `H` has a unit diagonal, so the test
//! depends neither on the stiffest support nor on the masses; only a support below roughly 1e-9
//! of the springs its motion meets (0.1 N/m against 1e8 N/m meshes) counts as none. The rigid shapes come
//! exactly from that null space (frequency 0); the elastic modes are the eigenpairs of `A`
//! restricted to the `M`-orthogonal complement, so no elastic mode can be counted as rigid.
//!
//! Accuracy: a dense symmetric solve has an absolute eigenvalue error of about
//! `eps * max_i K_ii / m_i`. At 1e17 s^-2 that is ~20 s^-2: a 30 Hz mode (`lambda = 3.6e4`)
//! keeps 1e-4 relative accuracy in frequency (measured 7e-5 against the same spur gearbox with
//! moderate out-of-plane supports, whose in-plane modes are identical in exact arithmetic), the
//! Lin & Parker (1999) modes above 700 Hz 1e-6. Modes with `lambda` below ~1e3 times that floor
//! (a few Hz next to 1e17 s^-2 parts) lose relative accuracy; such parts are better modelled as
//! constraints. No condensation is done.
//!
//! ## Four planets: a near-coincidence, not a symmetry
//! With `stage1.planets = 4` (e.g. `Zs = 21, Zp = 63, Zr = 147` on the case-1 preset), the
//! modes near 268.47 Hz are the planets' tilts about their own radial axes: planets 1 and 3
//! tilt in `rho_x`, 2 and 4 in `rho_y`, nothing else moves above 1e-5 of the energy, and stage 2
//! not at all (`stage_energy` 1e-24 for the planet mode, 9e-7 for the other). Their frequency
//! is close to the bare tilt support, `sqrt(k_tilt / (I/R_b^2)) = sqrt(1e9 / 352.5) / 2 pi =
//! 268.07` Hz: the meshes add only their face-twist stiffness (`k (b/4)^2` in base-circle units,
//! 0.3 % of `k_tilt`), and the tilt about the radial axis couples to nothing else at the mean
//! contact. The four tilts split by their pattern round the carrier: harmonic 1 (a
//! translational-tilting pair, 268.462522 Hz, it tilts the sun), harmonic 2 (alternating: the
//! one planet mode, N - 3 = 1, 268.468579 Hz) and harmonic 0 (in phase: rotational-axial,
//! 268.468600 Hz, it moves the central members only at second order). The last two differ by
//! 7.8e-8 relative, under the CLI's multiplicity tolerance of 1e-7, and the CLI used to group
//! by frequency alone: it showed one planet frequency of multiplicity 2. It is no symmetry (the
//! two modes belong to different harmonics and families; true pairs agree to 1e-10, and the gap
//! moves with `k_tilt`: 8e-9 at 3e9, 7e-10 at 1e10), just weak coupling. The model keeps the
//! structure N - 3; [`degenerate_groups`] now groups within one family only.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::{Assembly, BodyKind, DOF};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Energy fraction below which a group of DOFs counts as still.
pub(crate) const STILL: f64 = 1e-12;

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

/// Largest strain energy, as a fraction of the diagonal stiffness energy `q^T diag(K) q`, of a
/// motion that counts as rigid.
pub(crate) const RIGID: f64 = 1e-9;

/// `K` symmetrised, dense.
fn sym(a: &Assembly, k: &[f64]) -> DMatrix<f64> {
    let n = a.n;
    DMatrix::from_fn(n, n, |i, j| 0.5 * (k[i * n + j] + k[j * n + i]))
}

/// An orthonormal basis, in `v = M^1/2 q` coordinates, of the motions that deflect no spring:
/// the null space of the Jacobi-scaled stiffness `H = D^-1/2 K D^-1/2`, `D = diag(K)`
/// (eigenvalues of `H` up to [`RIGID`]). `H` has a unit diagonal whatever the stiffnesses, so
/// the test does not depend on the stiffest support nor on the masses.
fn rigid_basis(a: &Assembly, k: &DMatrix<f64>) -> Vec<DVector<f64>> {
    let n = a.n;
    // A DOF no spring holds is free on its own (its row of K is zero).
    let d: Vec<f64> = (0..n)
        .map(|i| {
            if k[(i, i)] > 0.0 {
                k[(i, i)].sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let h = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (d[i] * d[j]));
    let eig = SymmetricEigen::new(h);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    for c in 0..n {
        if eig.eigenvalues[c] > RIGID {
            continue;
        }
        // q = D^-1/2 u, then v = M^1/2 q, Gram-Schmidt against the earlier ones.
        let u = eig.eigenvectors.column(c);
        let mut y = DVector::from_fn(n, |i, _| u[i] / d[i] * a.mass[i].sqrt());
        for b in &basis {
            let p = b.dot(&y);
            y.axpy(-p, b, 1.0);
        }
        let norm = y.norm();
        if norm > 0.0 {
            basis.push(y / norm);
        }
    }
    basis
}

/// Every mode of `M` and the mean stiffness, by increasing frequency (the rigid ones first).
pub fn modes(a: &Assembly) -> Vec<Mode> {
    let n = a.n;
    let k = sym(a, &a.k_mean());
    let rigid = rigid_basis(a, &k);
    let r = rigid.len();
    let s: Vec<f64> = a.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let scaled = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * s[i] * s[j]);
    // An orthonormal basis [Y | Q] of R^n whose first r columns span the rigid motions: the
    // elastic modes are those of Q^T A Q.
    let mut yi = DMatrix::<f64>::zeros(n, r + n);
    for (c, y) in rigid.iter().enumerate() {
        yi.set_column(c, y);
    }
    for i in 0..n {
        yi[(i, r + i)] = 1.0;
    }
    let q_full = yi.qr().q();
    let q = q_full.columns(r, n - r).into_owned();
    let eig = SymmetricEigen::new(q.transpose() * &scaled * &q);
    let elastic = &q * &eig.eigenvectors;
    let layout = Layout::new(a);
    let mut out: Vec<Mode> = rigid
        .iter()
        .map(|y| layout.mode(a, 0.0, y.as_slice(), true))
        .collect();
    out.extend((0..n - r).map(|c| {
        let v: Vec<f64> = elastic.column(c).iter().cloned().collect();
        layout.mode(a, eig.eigenvalues[c], &v, false)
    }));
    out.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    out
}

/// Which DOFs belong to central members, and to which stage.
struct Layout {
    central: Vec<bool>,
    stage_of: Vec<usize>,
    stages: usize,
}

impl Layout {
    fn new(a: &Assembly) -> Layout {
        let n = a.n;
        let body = |i: usize| a.bodies.iter().find(|b| b.offset == i / DOF * DOF);
        let central: Vec<bool> = (0..n)
            .map(|i| body(i).is_some_and(|b| !matches!(b.kind, BodyKind::Planet(_))))
            .collect();
        let stage_of: Vec<usize> = (0..n).map(|i| body(i).map_or(0, |b| b.stage)).collect();
        let stages = stage_of.iter().max().map_or(1, |m| m + 1);
        Layout {
            central,
            stage_of,
            stages,
        }
    }

    /// The mode of eigenvalue `lam` and shape `v` (`M^1/2 phi`, unit).
    fn mode(&self, a: &Assembly, lam: f64, v: &[f64], rigid: bool) -> Mode {
        let n = a.n;
        let total: f64 = v.iter().map(|x| x * x).sum::<f64>().max(1e-300);
        let (mut ra, mut tt) = (0.0, 0.0);
        let mut stage_energy = vec![0.0; self.stages];
        for i in 0..n {
            let e = v[i] * v[i] / total;
            stage_energy[self.stage_of[i]] += e;
            if self.central[i] {
                match i % DOF {
                    2 | 5 => ra += e,
                    _ => tt += e,
                }
            }
        }
        let family = if rigid {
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
            frequency_hz: if rigid {
                0.0
            } else {
                lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
            },
            family,
            shape: (0..n).map(|i| v[i] / a.mass[i].sqrt()).collect(),
            stage_energy,
        }
    }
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

/// Groups modes sorted by frequency into degenerate sets `(first index, multiplicity)`:
/// neighbours of one family whose frequencies agree within `rel_tol`. A degeneracy from the
/// planets' symmetry never mixes families, while weakly coupled parts (the planets' tilts, see
/// the module docs) can bring modes of different families within 1e-7 of each other.
pub fn degenerate_groups(ms: &[Mode], rel_tol: f64) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (i, m) in ms.iter().enumerate() {
        match out.last_mut() {
            Some((first, count))
                if ms[*first].family == m.family
                    && (m.frequency_hz - ms[*first].frequency_hz).abs()
                        <= rel_tol * ms[*first].frequency_hz.abs().max(1e-9) =>
            {
                *count += 1
            }
            _ => out.push((i, 1)),
        }
    }
    out
}
