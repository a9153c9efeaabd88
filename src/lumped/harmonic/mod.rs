//! The lumped model's periodic steady state by harmonic balance (HB), without time stepping.
//!
//! ## Method
//! In the carrier frames the stage-1 contacts vary at the stage-1 mesh frequency `fm1` and the
//! stage-2 contacts at `fm2`, so the steady state is `q(t) = sum_{k,l} Q_kl e^{j w_kl t}`,
//! `w_kl = 2 pi (k fm1 + l fm2)`. With `k_m(t) = k_mean_m sum_h c_h e^{-j 2 pi h lag_m}
//! e^{j 2 pi h fm t}` ([`crate::mesh::MeshStiffness::coefficient`]) the balance at `(k, l)` is
//!
//! `(K_mean - w^2 M + j w C) Q_kl + sum_m w_m g_m,kl = F delta_00`,
//! `g_m,kl = sum_{h != 0} gamma_m,h d_m,(k-h),l` (stage-1 contact; along `l` for stage 2),
//! `gamma_m,h = k_mean_m c_h e^{-j 2 pi h lag_m}`, `d_m,kl = w_m . Q_kl`.
//!
//! The unknowns are the `r` contact deflections `d_kl` (a few per planet), not the `n` DOFs:
//! with the mass-normalised modes `Phi` of `(K_mean, M)` the mean operator is diagonal,
//! `D_i(w) = w_i^2 - w^2 + j w c_i` with `c_i = 2 zeta w_i` (modal damping) or
//! `alpha + beta w_i^2` (Rayleigh), and
//!
//! `d_kl + G_kl g_kl = b_kl`, `G_kl = A^T D(w_kl)^-1 A`, `A = Phi^T W` (modes x contacts),
//! `b_kl = delta_00 A^T D(0)^-1 Phi^T F`.
//!
//! The rigid rotation is left out everywhere: the balanced load has no rigid component and no
//! contact deflects in it (`A` has no rigid row). The `r x r` blocks `G_kl` are formed once per
//! lattice point; a matrix-vector product is then a short convolution along `k` (stage-1
//! contacts) or `l` (stage-2 contacts) with real coefficients (the planet's lag is a phase
//! rotation applied before and after) and one `r x r` product per point
//! ([`operator`](self) module). The system is real in time, so its coefficients are
//! Hermitian (`x(-k, -l) = conj x(k, l)`): only the first half of the lattice is kept, and GMRES
//! runs over the reals with the whole lattice's inner product (modified Gram-Schmidt, Givens
//! rotations; half the work and memory of the complex problem, same iterates) to a relative
//! residual [`HbSettings::gmres_tol`]; an unconverged solve is an error ([`HbError::NotConverged`]),
//! never a spectrum. It is solved for the dynamic part `e = d - b` (`b`: the static
//! deflections at the mean stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales
//! with the dynamic response rather than the static one; the sensor's dynamic ring forces are
//! then `k_mean e + Gamma (b + e)` with no large static force subtracted. The damping is the
//! system's ([`super::damping::Damping`], as the Newmark job's), without its time plan.
//!
//! ## Truncation
//! The orders kept form a plus ([`Lattice::plus`]): rows `|l| <= T` reach `|k| <= K1`,
//! columns `|k| <= T` reach `|l| <= L2`, nothing else. The first-order response to a stage's
//! stiffness harmonics `h <= H` lies on its axis up to `H` plus the output's orders; a mixed
//! order `(k, l)` needs both stages' fluctuations and reaches the lines only through a second
//! product, so a thin band across each axis carries everything the lines see (measured on
//! the paper's cases: `T = 4` agrees with the full `101 x 101` rectangle to 2e-13 of the
//! strongest line, `T = 2` only to 1e-6). The first lattice is `K1 = H1 + K + 1`,
//! `L2 = H2 + O`, `T = O` (`K` the output's mesh harmonics, `O = max(K, L) + 1` with `L` its
//! intermodulation orders); it then grows by `max(H / 8, 2)` along each axis and one order
//! across until the lines change by at most [`HbSettings::tol`] of the strongest line. The
//! tolerance is on the lines, the job's output, so the truncation follows from it and not
//! from the output range (the range only sets where growth starts). Each growth reuses the
//! blocks `G` of the points it keeps and starts GMRES from the previous solution. A growth is
//! first a probe: GMRES on the grown lattice stops once the warm start's residual has fallen
//! by 1e-3, which gives the change of the lines to about that relative accuracy. If the change
//! is within the tolerance, the answer is the fully converged solution of the lattice before
//! the growth (its truncation error is that change, reported as
//! [`HbOutcome::truncation_change`]); otherwise the probe is converged in full and grown again.
//!
//! ## Sensor
//! As in [`super::newmark`]: per stage, `x_s(t) = sum_i W_i a(turns_i(t)) f_i(t)` over the
//! stage's ring contacts, `f_i` the dynamic ring force (total minus the static force at the
//! mean stiffness), `turns_i = fc t - theta / 2 pi - psi_i / 360`, `a = sum_q alpha_q
//! e^{j 2 pi q turns}` ([`HannWindow::alpha`](crate::spectrum::HannWindow::alpha)). Ring-force term `(k', l')` of planet `i`
//! seen through window order `q'` lands at `k' fm1 + l' fm2 + q' fc` with the factor
//! `W_i alpha_q' e^{-j 2 pi q' (theta / 2 pi + psi_i / 360)}`. Line `(k, q, l)` of stage 1
//! takes every term with its label ([`Reading::Label`], the default): `l' = l` and
//! `q' = q + (k - k') Zr1` for every `k'` (the window's high orders carry the neighbouring
//! mesh harmonics onto the line, as they do in the sampled signal; they share the line's
//! planet phasing); a stage-2 line `(k, q, l)` takes the stage-2 terms `(l, l')` (`l` now the
//! stage-1 order, [`LineList::lumped`](crate::spectrum::LineList::lumped)) with `q' = q + (k - l') Zr2`. [`Reading::Bin`]
//! instead takes every term at the line's frequency whatever its label, as the FFT bin of the
//! Newmark record does; the two differ only where two labels of a stage share a frequency
//! (far down on stage 1; exactly on some stage-2 lines `l != 0` when `fm1` is commensurate
//! with the stage-2 carrier, as `3 fm1 = 1976 fc2` in case 2). The line is then folded
//! with [`fold_line`](crate::spectrum::fold_line), amplitude `2 |c|`, exactly as in [`super::newmark`].
//!
//! ## Tooth faults
//! A stage with a tooth fault ([`crate::gearbox::fault`]) has its dips every `Z` mesh periods
//! (`Z` the faulty member's teeth: the sun's, the planet's, or the ring's, whose `fm / Zr` is
//! the carrier frequency), so its contacts vary at `fm / Z` and its axis counts orders of
//! `fm / Z` instead of `fm`: lattice order `n = k Z + r` is mesh harmonic `k` with fault order
//! `r`, and every order in between is kept. The plus grows with it (`K1 Z` along the axis, a
//! band `T Z` wide across it); its healthy contacts convolve at `n = +-h Z`, its faulty ones
//! with every order of their stiffness, complex and not even, the lowered mean included
//! (`refined` module). The blocks `G` are those of the finer frequencies; nothing else
//! changes. The sensor reads such a design by bin ([`Reading::Bin`], as the Newmark record's
//! FFT does): line `(k, q, l, r)` is at `index = (k Zr + q) fc / f0 + l ... + r f_fault / f0`
//! on the fault-refined grid ([`crate::spectrum::FrequencyGrid::with_faults`]), and a term
//! of order `n` at `n Zr fc / (Z f0)`. The stability check is the healthy waveforms' (orders of
//! `fm`); the fault's own orders are not checked. Measured against Newmark extrapolated to a
//! zero step (`cargo test --release --test faults -- --nocapture`): single-stage sun, planet
//! and ring faults of depth 0.3 agree to 4e-8 within 20 dB of the strongest line and 6e-7
//! within 60 dB; case 1 with a stage-1 sun fault to 5e-8 and 1.3e-6 on both stages.
//!
//! ## Stability
//! HB finds the periodic solution whether or not it is stable. Before solving, each stage's
//! principal and sum-type combination parametric resonances of the mean system's elastic modes
//! are checked to first order (method of multiple scales, [`parametric_margin`]); a design
//! inside or within [`HbSettings::stability_margin`] of an instability tongue is an error
//! ([`HbError::Unstable`]).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod gmres;
mod kernels;
mod lattice;
mod operator;
mod pool;
mod refined;
mod sensor;
mod stability;
mod steady;

pub use lattice::Lattice;
pub use stability::parametric_margin;
pub use steady::SteadyState;

use super::assembly::{Assembly, MeshKind};
use super::damping::{damping, Damping};
use super::modes::{Family, Mode};
use super::system::System;
use crate::gearbox::Design;
use crate::spectrum::{Line, OutputRange};
use gmres::gmres;
use operator::Operator;
use rustfft::num_complex::Complex64;
use sensor::sensor_lines;
use stability::margin_of;
use std::f64::consts::TAU;

type C64 = Complex64;

/// How far a growth probe's residual falls before its change of the lines is read.
const PROBE: f64 = 1e-3;
const ZERO: C64 = C64 { re: 0.0, im: 0.0 };

/// Tolerances and limits of the harmonic-balance solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbSettings {
    /// Truncation: growth stops when the ring forces change by less than this fraction of the
    /// largest.
    pub tol: f64,
    /// GMRES relative residual `|b - A x| / |b|`.
    pub gmres_tol: f64,
    /// GMRES restart length.
    pub restart: usize,
    /// Most GMRES iterations of one solve.
    pub max_iterations: usize,
    /// Most lattice points `(2 K1 + 1)(2 L2 + 1)`.
    pub max_points: usize,
    /// Which terms of the sensor signal make a line.
    pub reading: Reading,
    /// Smallest first-order stability margin accepted ([`parametric_margin`]): 1 at the
    /// boundary of an instability tongue, below 1 inside.
    pub stability_margin: f64,
    /// Most points of the first lattice of a design with a tooth fault (its axis refined to
    /// orders of `fm / Z`); a finer one is [`HbError::Fault`] and
    /// [`crate::lumped::solve()`] runs the design by Newmark. Measured on case 1 (two
    /// stages): a sun fault (`Z = 21`, 23 000 points at the start) takes 0.39 s and 150 MB
    /// by harmonic balance against 4.3 s and 190 MB by Newmark, a planet fault (`Z = 64`,
    /// 65 000) 0.89 s and 430 MB against 19 s and 820 MB, a ring fault (`Z = 150`, 153 000)
    /// 9.5 s and about 2 GB against 0.7 s and 33 MB (its dips repeat at the carrier
    /// frequency, which the Newmark record resolves anyway).
    pub max_fault_points: usize,
}

impl Default for HbSettings {
    fn default() -> Self {
        HbSettings {
            tol: 1e-10,
            gmres_tol: 1e-11,
            restart: 80,
            max_iterations: 4000,
            max_points: 400_000,
            stability_margin: 1.5,
            reading: Reading::Label,
            max_fault_points: 100_000,
        }
    }
}

/// Which terms of a stage's sensor signal make the line `(k, q, l)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// Its own label: every ring-force term `(k', l)` (stage 1; `(l, k')` for stage 2) seen
    /// through window order `q' = q + (k - k') Zr`, i.e. every term with the line's
    /// carrier-frame order `k Zr + q` and the line's other-stage order. These share the line's
    /// planet phasing, so a cancelled line is zero to rounding.
    Label,
    /// Its frequency bin: every term at the line's frequency, whatever its label, as the FFT
    /// of the Newmark record reads it. Differs from [`Reading::Label`] only where two labels
    /// of a stage fall on one frequency.
    Bin,
}

/// Why a harmonic-balance job failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HbError {
    /// GMRES did not reach its tolerance.
    #[error("harmonic balance: GMRES did not converge ({iterations} iterations, relative residual {residual:.3e})")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
    },
    /// The lattice reached its size limit before the ring forces settled.
    #[error("harmonic balance: truncation did not settle within {points} lattice points (K1 = {k1}, L2 = {l2})")]
    Truncation {
        /// Stage-1 orders kept.
        k1: usize,
        /// Stage-2 orders kept.
        l2: usize,
        /// Lattice points.
        points: usize,
    },
    /// The mean system is at or near a parametric instability: the periodic solution HB finds
    /// would not be the steady state.
    #[error("harmonic balance: parametric instability (stage {stage}, stiffness harmonic {harmonic}, modes at {f1_hz:.1} Hz and {f2_hz:.1} Hz: margin {margin:.3} < {limit})")]
    Unstable {
        /// Stage, 1-based.
        stage: usize,
        /// Stiffness harmonic `h` with `h fm` near `f1 + f2`.
        harmonic: i64,
        /// First mode's frequency, Hz.
        f1_hz: f64,
        /// Second mode's frequency, Hz.
        f2_hz: f64,
        /// First-order margin (below 1: inside the tongue).
        margin: f64,
        /// The accepted minimum.
        limit: f64,
    },
    /// Non-finite numbers (a degenerate input).
    #[error("harmonic balance: non-finite values in the solve")]
    NonFinite,
    /// A tooth fault's orders `fm / Z` do not suit the lattice: not whole multiples of the
    /// line grid's base frequency, so the sensor cannot read them (not met by a design that
    /// validates: the grid is refined for sun and planet faults, and a ring fault's `fm / Zr`
    /// is the carrier frequency), or a first lattice finer than
    /// [`HbSettings::max_fault_points`]; [`crate::lumped::solve()`] runs such a design by
    /// Newmark.
    #[error("harmonic balance: stage {stage}'s tooth fault: {why}")]
    Fault {
        /// The faulty stage (1-based).
        stage: u8,
        /// Why.
        why: String,
    },
}

/// What a harmonic-balance job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct HbOutcome {
    /// Every line of the output range, in the [`LineList`](crate::spectrum::LineList) order (as [`super::newmark::run`]).
    pub lines: Vec<Line>,
    /// Stage-1 mesh orders kept, `|k| <= K1` (on an axis refined for a tooth fault, its
    /// orders of `fm / Z` up to `K1 Z`).
    pub k1: usize,
    /// Stage-2 mesh orders kept, `|l| <= L2` (0 for one stage).
    pub l2: usize,
    /// Per stage, the teeth `Z` of its faulty member, whose orders of `fm / Z` its axis
    /// counts (1 without a tooth fault).
    pub fault_teeth: [u32; 2],
    /// Lattice points `(k, l)` kept (far fewer than the rectangle `(2 K1 + 1)(2 L2 + 1)`).
    pub points: usize,
    /// GMRES iterations, summed over the truncation steps.
    pub iterations: usize,
    /// Final relative GMRES residual.
    pub residual: f64,
    /// The largest change of a line on the last growth of the lattice, relative to the
    /// strongest line (at most [`HbSettings::tol`]).
    pub truncation_change: f64,
    /// Smallest first-order stability margin ([`parametric_margin`]).
    pub stability_margin: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Varying contacts (unknowns per lattice point).
    pub contacts: usize,
}

/// The contact deflection coefficients `d_m,kl` of a steady state on its lattice.
#[doc(hidden)]
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSolution {
    /// The orders kept.
    pub lattice: Lattice,
    /// Contacts `r`.
    pub r: usize,
    /// `d[m * points + p]` (contact-major).
    pub d: Vec<C64>,
    /// The dynamic contact forces, laid out as `d` ([`ContactSolution::force`]).
    pub f: Vec<C64>,
    /// GMRES iterations.
    pub iterations: usize,
    /// Relative residual.
    pub residual: f64,
}

impl Drop for ContactSolution {
    fn drop(&mut self) {
        // The next solve of this thread reuses the buffers (no fresh pages to fault in).
        pool::give(std::mem::take(&mut self.d));
        pool::give(std::mem::take(&mut self.f));
    }
}

impl ContactSolution {
    /// `d_m,kl` (zero outside the lattice).
    pub fn get(&self, m: usize, k: i64, l: i64) -> C64 {
        self.lattice
            .index(k, l)
            .map_or(ZERO, |p| self.d[m * self.lattice.points() + p])
    }

    /// Dynamic contact force coefficient of contact `m` at `(k, l)` (zero outside): the total
    /// `sum_h k_mean c_h e^{-j 2 pi h lag} d_(k-h)` (`h = 0` included; along `l` for stage-2
    /// contacts) minus the static force at the mean stiffness (which only changes `(0, 0)`).
    pub fn force(&self, m: usize, k: i64, l: i64) -> C64 {
        self.lattice
            .index(k, l)
            .map_or(ZERO, |p| self.f[m * self.lattice.points() + p])
    }
}

/// `gamma_m,h = k_mean c_h e^{-j 2 pi h lag}`.
pub(super) fn gamma(asm: &Assembly, m: usize, h: i64) -> C64 {
    let c = &asm.contacts[m];
    let ph = -TAU * (h as f64 * c.lag).rem_euclid(1.0);
    C64::from_polar(c.k_mean * c.waveform.coefficient(h), ph)
}

/// Modal damping coefficient `c_i` of a mode.
fn modal_damping(damping: &Damping, w: f64) -> f64 {
    match damping {
        Damping::Modal { ratio } => 2.0 * ratio * w,
        Damping::Rayleigh(r) => r.alpha + r.beta * w * w,
    }
}

/// The elastic modes with their contact participations `a_i = W^T phi_i`.
pub(super) struct Modal {
    /// `w_i`, rad/s.
    pub(super) w: Vec<f64>,
    /// `c_i`.
    pub(super) c: Vec<f64>,
    /// `a[i * r + m]`.
    pub(super) a: Vec<f64>,
    /// `phi_i . F`.
    pub(super) f: Vec<f64>,
}

impl Modal {
    pub(super) fn new(asm: &Assembly, modes: &[Mode], damping: &Damping) -> Modal {
        let r = asm.contacts.len();
        let mut out = Modal {
            w: vec![],
            c: vec![],
            a: vec![],
            f: vec![],
        };
        for m in modes.iter().filter(|m| m.family != Family::Rigid) {
            let w = TAU * m.frequency_hz;
            out.w.push(w);
            out.c.push(modal_damping(damping, w));
            out.a
                .extend((0..r).map(|j| asm.contacts[j].deflection(&m.shape)));
            out.f
                .push(m.shape.iter().zip(&asm.force).map(|(p, f)| p * f).sum());
        }
        out
    }
}

/// Solves for the contact deflections on the rectangle `|k| <= orders[0]`, `|l| <= orders[1]`
/// (lattice frequencies `k base_hz[0] + l base_hz[1]`; stage-0 contacts vary along `k`, the
/// others along `l`), warm-started from `start` if given.
#[doc(hidden)]
pub fn solve_contacts(
    asm: &Assembly,
    modes: &[Mode],
    damping: &Damping,
    base_hz: [f64; 2],
    orders: [usize; 2],
    start: Option<&ContactSolution>,
    settings: &HbSettings,
) -> Result<ContactSolution, HbError> {
    let modal = Modal::new(asm, modes, damping);
    let lattice = Lattice::rectangle(orders[0], orders[1]);
    solve_on(
        asm,
        &modal,
        (base_hz, [1, 1]),
        &lattice,
        start,
        None,
        settings,
        0.0,
    )
    .map(|(sol, _)| sol)
}

/// Solves on `lattice` (orders of `base.0[axis]`, which is `fm / base.1[axis]` on an axis
/// refined for a tooth fault, [`refined`]) from `start` (reusing the blocks of `previous`);
/// `probe > 0` stops GMRES once the starting residual has fallen by that factor ([`gmres`]).
#[allow(clippy::too_many_arguments)]
fn solve_on(
    asm: &Assembly,
    modal: &Modal,
    base: ([f64; 2], [u32; 2]),
    lattice: &Lattice,
    start: Option<&ContactSolution>,
    previous: Option<&Operator>,
    settings: &HbSettings,
    probe: f64,
) -> Result<(ContactSolution, Operator), HbError> {
    let r = asm.contacts.len();
    let op = Operator::new(asm, modal, base.0, base.1, lattice, previous);
    // The kept half of the lattice (the rest are the conjugate mirrors), the centre last.
    let nh = op.nh;
    // The static deflections at the mean stiffness, at (0, 0) only.
    let mut b = pool::take(op.len());
    let p00 = nh - 1;
    debug_assert_eq!(lattice.index(0, 0), Some(p00));
    for i in 0..modal.w.len() {
        let s = modal.f[i] / (modal.w[i] * modal.w[i]);
        for m in 0..r {
            b[m * nh + p00] += C64::new(s * modal.a[i * r + m], 0.0);
        }
    }
    if b.iter().any(|z| !z.is_finite()) || !op.finite() {
        return Err(HbError::NonFinite);
    }
    // Solve for the dynamic part `e = d - b` (`b`: the static deflections at the mean
    // stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales with the dynamic
    // response, not with the static one (the planet phasing cancels lines to that level).
    // Both written in full by `apply`.
    let mut rhs = pool::take_dirty(op.len());
    let mut work = pool::take_dirty(op.len());
    op.apply_sparse(&b, &mut rhs, &mut work);
    for (y, bb) in rhs.iter_mut().zip(&b) {
        *y = bb - *y; // exact at (0, 0), where Gamma b vanishes
    }
    // A warm start writes every kept point below; a cold one starts from zero.
    let mut e = match start {
        Some(_) => pool::take_dirty(op.len()),
        None => pool::take(op.len()),
    };
    if let Some(st) = start {
        let snp = st.lattice.points();
        for (k, l, p) in lattice.iter().take(nh) {
            // One lookup per point (zero outside the previous lattice).
            let Some(q) = st.lattice.index(k, l) else {
                for m in 0..r {
                    e[m * nh + p] = -b[m * nh + p];
                }
                continue;
            };
            for m in 0..r {
                e[m * nh + p] = st.d[m * snp + q] - b[m * nh + p];
            }
        }
    }
    let (iterations, residual) = gmres(&op, &rhs, &mut e, settings, probe)?;
    let forces = op.dynamic_forces(&e, &b);
    let f = op.expand(&forces);
    pool::give(forces);
    for (ei, bi) in e.iter_mut().zip(&b) {
        *ei += bi;
    }
    let d = op.expand(&e);
    for v in [e, b, rhs, work] {
        pool::give(v);
    }
    let sol = ContactSolution {
        lattice: lattice.clone(),
        r,
        d,
        f,
        iterations,
        residual,
    };
    Ok((sol, op))
}

/// Runs the lumped model of a design by harmonic balance and returns its lines (the same
/// lines, in the same order, as [`super::newmark::run`]).
pub fn run(d: &Design, range: &OutputRange) -> Result<HbOutcome, HbError> {
    run_with(d, range, &HbSettings::default())
}

/// [`run`] with explicit tolerances.
pub fn run_with(d: &Design, range: &OutputRange, s: &HbSettings) -> Result<HbOutcome, HbError> {
    steady_state_with(d, range, s).map(|st| st.outcome)
}

/// [`run`]'s steady state, kept for its time signal ([`SteadyState::sensor`]).
pub fn steady_state(d: &Design, range: &OutputRange) -> Result<SteadyState, HbError> {
    steady_state_with(d, range, &HbSettings::default())
}

fn steady_state_with(
    d: &Design,
    range: &OutputRange,
    s: &HbSettings,
) -> Result<SteadyState, HbError> {
    let setup = Setup::new(d)?;
    let (asm, modal, base_hz, z, ring) = (
        &setup.sys.assembly,
        &setup.modal,
        setup.base_hz,
        setup.z,
        &setup.ring,
    );
    let two = d.stages.len() == 2;
    // The stability check is the healthy waveforms' (mesh harmonics of `fm`); the fault's
    // own orders are not checked.
    let (margin, stage, harmonic, f1_hz, f2_hz) = margin_of(asm, modal, setup.mesh_hz);
    if margin < s.stability_margin {
        return Err(HbError::Unstable {
            stage,
            harmonic,
            f1_hz,
            f2_hz,
            margin,
            limit: s.stability_margin,
        });
    }
    let hmax = |st: usize| {
        asm.contacts
            .iter()
            .filter(|c| c.stage == st)
            .map(|c| c.waveform.harmonics())
            .max()
            .unwrap_or(0)
    };
    // The lattice: the stiffness harmonics plus the output's orders along each axis (the
    // first-order response), the output's orders plus one across (the mixed orders the lines
    // read). The lattice grows by a quarter of the stiffness harmonics along each axis and one
    // order across until its lines differ from the previous lattice's by at most `tol` of the
    // strongest line.
    let (h1, h2) = (hmax(0), if two { hmax(1) } else { 0 });
    let out = range.harmonics.max(range.intermod) as usize + 1;
    let mut shape = [
        h1 + range.harmonics as usize + 1,
        if two { h2 + out } else { 0 },
        if two { out } else { 0 },
    ];
    let step = [
        (h1 / 8).max(2),
        if two { (h2 / 8).max(2) } else { 0 },
        usize::from(two),
    ];
    if setup.refined() {
        let points = refined_plus(shape, z).points();
        if points > s.max_fault_points {
            let stage = if z[0] > 1 { 1 } else { 2 };
            return Err(HbError::Fault {
                stage,
                why: format!(
                    "its orders of fm / {} make a first lattice of {points} points, more than {}",
                    z[stage as usize - 1],
                    s.max_fault_points
                ),
            });
        }
    }
    let mut iterations = 0;
    let mut solve = |shape: [usize; 3],
                     start: Option<&(ContactSolution, Operator, Vec<Line>)>,
                     probe: f64|
     -> Result<(ContactSolution, Operator, Vec<Line>), HbError> {
        let lattice = refined_plus(shape, z);
        if lattice.points() > s.max_points {
            return Err(HbError::Truncation {
                k1: lattice.k_max(),
                l2: lattice.l_max(),
                points: lattice.points(),
            });
        }
        let (sol, op) = solve_on(
            asm,
            modal,
            (base_hz, z),
            &lattice,
            start.map(|p| &p.0),
            start.map(|p| &p.1),
            s,
            probe,
        )?;
        iterations += sol.iterations;
        let lines = sensor_lines(d, range, asm, &sol, ring, s.reading, z);
        if lines
            .iter()
            .any(|l| !l.amplitude.is_finite() || !l.phase_rad.is_finite())
        {
            return Err(HbError::NonFinite);
        }
        Ok((sol, op, lines))
    };
    let change_of = |new: &[Line], old: &[Line]| {
        let top = new.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let diff = new
            .iter()
            .zip(old)
            .map(|(a, b)| (phasor(a) - phasor(b)).norm())
            .fold(0.0, f64::max);
        if top > 0.0 {
            diff / top
        } else {
            0.0
        }
    };
    // Each growth is first a probe: the grown lattice's correction to the current solution,
    // solved only until its residual has fallen by `PROBE` (the change of the lines is then
    // known to about that relative accuracy, plenty to compare it with `tol`). If the lines
    // changed by at most `tol`, the current, fully converged solution is the answer (its
    // truncation error is the change); otherwise the probe is converged in full and grown
    // again.
    let mut current = solve(shape, None, 0.0)?;
    let change = loop {
        for (v, g) in shape.iter_mut().zip(step) {
            *v += g;
        }
        let probe = solve(shape, Some(&current), PROBE)?;
        let change = change_of(&probe.2, &current.2);
        if change <= s.tol {
            break change;
        }
        current = solve(shape, Some(&probe), 0.0)?;
    };
    let (sol, _, lines) = current;
    let outcome = HbOutcome {
        lines,
        k1: sol.lattice.k_max() / z[0] as usize,
        l2: sol.lattice.l_max() / z[1] as usize,
        fault_teeth: z,
        points: sol.lattice.points(),
        iterations,
        residual: sol.residual,
        truncation_change: change,
        stability_margin: margin,
        dof: asm.n,
        contacts: asm.contacts.len(),
    };
    let ring = ring
        .iter()
        .map(|&m| (asm.contacts[m].stage, asm.contacts[m].planet, m))
        .collect();
    Ok(SteadyState {
        outcome,
        solution: sol,
        ring,
        base_hz,
    })
}

/// The lines of a design's steady state on a given lattice (no growth, no stability check).
#[doc(hidden)]
pub fn lines_on(
    d: &Design,
    range: &OutputRange,
    lattice: &Lattice,
    s: &HbSettings,
) -> Result<(Vec<Line>, usize), HbError> {
    let setup = Setup::new(d)?;
    let asm = &setup.sys.assembly;
    let (sol, _) = solve_on(
        asm,
        &setup.modal,
        (setup.base_hz, setup.z),
        lattice,
        None,
        None,
        s,
        0.0,
    )?;
    Ok((
        sensor_lines(d, range, asm, &sol, &setup.ring, s.reading, setup.z),
        sol.iterations,
    ))
}

/// What every harmonic-balance solve of a design starts from.
struct Setup {
    /// The modal decomposition (one per job).
    sys: System,
    /// The elastic modes' contact participations, with the Newmark job's damping (without its
    /// time plan, whose record limit HB does not have).
    modal: Modal,
    /// The stages' mesh frequencies (0 for one stage).
    mesh_hz: [f64; 2],
    /// Per axis, the teeth `Z` of the stage's faulty member (1 without a fault): the axis
    /// counts orders of `fm / Z` ([`refined`]).
    z: [u32; 2],
    /// The lattice's base frequencies, `mesh_hz / z`.
    base_hz: [f64; 2],
    /// The ring contacts (the sensor's).
    ring: Vec<usize>,
}

impl Setup {
    fn new(d: &Design) -> Result<Setup, HbError> {
        let sys = System::new(d);
        let damping = damping(d, &sys);
        let modal = Modal::new(&sys.assembly, &sys.modes, &damping);
        let mesh_hz = [
            d.stages[0].mesh_hz,
            d.stages.get(1).map_or(0.0, |s| s.mesh_hz),
        ];
        let mut z = [1u32; 2];
        let grid = crate::spectrum::FrequencyGrid::with_faults(d);
        for (a, st) in d.stages.iter().enumerate().take(2) {
            if let Some(f) = &st.fault {
                // The sensor reads a refined axis's orders in units of the line grid's f0:
                // `Zr fc / Z` must be a whole number of them (the grid is refined for sun and
                // planet faults; a ring fault's `Z = Zr` gives `fc`).
                let cu = if a == 0 { grid.p } else { grid.r };
                if (i64::from(st.ring_teeth) * cu) % i64::from(f.teeth.max(1)) != 0 {
                    return Err(HbError::Fault {
                        stage: st.index,
                        why: "its orders are not on the line grid".into(),
                    });
                }
                z[a] = f.teeth.max(1);
            }
        }
        let base_hz = [mesh_hz[0] / f64::from(z[0]), mesh_hz[1] / f64::from(z[1])];
        let ring = (0..sys.assembly.contacts.len())
            .filter(|&m| sys.assembly.contacts[m].kind == MeshKind::Ring)
            .collect();
        Ok(Setup {
            sys,
            modal,
            mesh_hz,
            z,
            base_hz,
            ring,
        })
    }

    /// Whether an axis is refined for a tooth fault.
    fn refined(&self) -> bool {
        self.z.iter().any(|&v| v > 1)
    }
}

/// The plus of `shape = [K1, L2, T]` (in mesh orders) on axes refined by `z`: every order
/// of `fm / z` up to `K1 z` along `k` and `L2 z` along `l`, the band across `T z` of that
/// axis's orders wide; [`Lattice::plus`] without refinement.
fn refined_plus(shape: [usize; 3], z: [u32; 2]) -> Lattice {
    let (z0, z1) = (z[0] as usize, z[1] as usize);
    let (k1, l2) = (shape[0] * z0, shape[1] * z1);
    let (t_rows, t_cols) = (shape[2] * z1, shape[2] * z0);
    Lattice::new(
        (0..=l2)
            .map(|l| if l <= t_rows { k1 } else { t_cols.min(k1) })
            .collect(),
    )
}

/// A line's complex coefficient `amplitude e^{j phase}`.
fn phasor(l: &Line) -> C64 {
    C64::from_polar(l.amplitude, l.phase_rad)
}
