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
//! contacts) or `l` (stage-2 contacts) and one `r x r` product per point. The system is solved
//! by restarted complex GMRES (modified Gram-Schmidt, Givens rotations) to a relative residual
//! [`HbSettings::gmres_tol`]; an unconverged solve is an error ([`HbError::NotConverged`]),
//! never a spectrum. It is solved for the dynamic part `e = d - b` (`b`: the static
//! deflections at the mean stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales
//! with the dynamic response rather than the static one; the sensor's dynamic ring forces are
//! then `k_mean e + Gamma (b + e)` with no large static force subtracted. Real signals give
//! `G(-w) = conj(G(w))`, so only half the blocks are formed. The damping is the Newmark job's
//! ([`super::run::Damping`]), without its time plan.
//!
//! ## Truncation
//! Orders `|k| <= K1`, `|l| <= L2`, from a tolerance: the start is the stage's largest
//! stiffness harmonic count plus the output's orders; the lattice grows by half (warm-started)
//! until the ring-contact force coefficients change by less than [`HbSettings::tol`] of the
//! largest. The output range only sets the start, so the lines do not depend on it beyond that
//! tolerance.
//!
//! ## Sensor
//! As in [`super::run`]: per stage, `x_s(t) = sum_i W_i a(turns_i(t)) f_i(t)` over the
//! stage's ring contacts, `f_i` the dynamic ring force (total minus the static force at the
//! mean stiffness), `turns_i = fc t - theta / 2 pi - psi_i / 360`, `a = sum_q alpha_q
//! e^{j 2 pi q turns}` ([`HannWindow::alpha`]). Ring-force term `(k', l')` of planet `i`
//! seen through window order `q'` lands at `k' fm1 + l' fm2 + q' fc` with the factor
//! `W_i alpha_q' e^{-j 2 pi q' (theta / 2 pi + psi_i / 360)}`. Line `(k, q, l)` of stage 1
//! takes every term with its label ([`Reading::Label`], the default): `l' = l` and
//! `q' = q + (k - k') Zr1` for every `k'` (the window's high orders carry the neighbouring
//! mesh harmonics onto the line, as they do in the sampled signal; they share the line's
//! planet phasing); a stage-2 line `(k, q, 0)` takes the stage-2 terms `(0, l')` with
//! `q' = q + (k - l') Zr2`. [`Reading::Bin`] instead takes every term at the line's frequency
//! whatever its label, as the FFT bin of the Newmark record does; the two differ only where
//! two labels of a stage share a frequency (rarely, and far down). The line is then folded
//! with [`fold_line`], amplitude `2 |c|`, exactly as in [`super::run`].
//!
//! ## Stability
//! HB finds the periodic solution whether or not it is stable. Before solving, each stage's
//! principal and sum-type combination parametric resonances of the mean system's elastic modes
//! are checked to first order (method of multiple scales, [`parametric_margin`]); a design
//! inside or within [`HbSettings::stability_margin`] of an instability tongue is an error
//! ([`HbError::Unstable`]).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::{Assembly, MeshKind};
use super::modes::{Family, Mode};
use super::run::{damping, Damping};
use super::system::System;
use crate::gearbox::Design;
use crate::spectrum::{HannWindow, Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;
use std::collections::HashMap;
use std::f64::consts::TAU;

type C64 = Complex64;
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
}

impl Default for HbSettings {
    fn default() -> Self {
        HbSettings {
            tol: 1e-10,
            gmres_tol: 1e-13,
            restart: 80,
            max_iterations: 4000,
            max_points: 400_000,
            stability_margin: 1.5,
            reading: Reading::Label,
        }
    }
}

/// Which terms of a stage's sensor signal make the line `(k, q, l)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// Its own label: every ring-force term `(k', l)` (stage 1; `(0, k')` for stage 2) seen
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
    #[error("harmonic balance: truncation did not settle within {points} lattice points (K1 = {k1}, L2 = {l2}; last change {change:.3e})")]
    Truncation {
        /// Stage-1 orders kept.
        k1: usize,
        /// Stage-2 orders kept.
        l2: usize,
        /// Lattice points.
        points: usize,
        /// Last relative change of the ring forces.
        change: f64,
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
}

/// What a harmonic-balance job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct HbOutcome {
    /// Every line of the output range, in the [`LineList`] order (as [`super::run::run`]).
    pub lines: Vec<Line>,
    /// Stage-1 mesh orders kept, `|k| <= K1`.
    pub k1: usize,
    /// Stage-2 mesh orders kept, `|l| <= L2` (0 for one stage).
    pub l2: usize,
    /// GMRES iterations, summed over the truncation steps.
    pub iterations: usize,
    /// Final relative GMRES residual.
    pub residual: f64,
    /// Last relative change of the ring forces on growing the lattice.
    pub truncation_change: f64,
    /// Smallest first-order stability margin ([`parametric_margin`]).
    pub stability_margin: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Varying contacts (unknowns per lattice point).
    pub contacts: usize,
}

/// The contact deflection coefficients `d_m,kl` of a steady state.
#[doc(hidden)]
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSolution {
    /// Stage-1 orders `|k| <= k1`.
    pub k1: usize,
    /// Stage-2 orders `|l| <= l2`.
    pub l2: usize,
    /// Contacts `r`.
    pub r: usize,
    /// `d[point * r + m]`, point `(k + k1) (2 l2 + 1) + (l + l2)`.
    pub d: Vec<C64>,
    /// The dynamic contact forces, laid out as `d` ([`ContactSolution::force`]).
    pub f: Vec<C64>,
    /// GMRES iterations.
    pub iterations: usize,
    /// Relative residual.
    pub residual: f64,
}

impl ContactSolution {
    /// `d_m,kl` (zero outside the lattice).
    pub fn get(&self, m: usize, k: i64, l: i64) -> C64 {
        if k.unsigned_abs() as usize > self.k1 || l.unsigned_abs() as usize > self.l2 {
            return ZERO;
        }
        let p = (k + self.k1 as i64) as usize * (2 * self.l2 + 1) + (l + self.l2 as i64) as usize;
        self.d[p * self.r + m]
    }

    /// Dynamic contact force coefficient of contact `m` at `(k, l)` (zero outside): the total
    /// `sum_h k_mean c_h e^{-j 2 pi h lag} d_(k-h)` (`h = 0` included; along `l` for stage-2
    /// contacts) minus the static force at the mean stiffness (which only changes `(0, 0)`).
    pub fn force(&self, m: usize, k: i64, l: i64) -> C64 {
        if k.unsigned_abs() as usize > self.k1 || l.unsigned_abs() as usize > self.l2 {
            return ZERO;
        }
        let p = (k + self.k1 as i64) as usize * (2 * self.l2 + 1) + (l + self.l2 as i64) as usize;
        self.f[p * self.r + m]
    }
}

/// `gamma_m,h = k_mean c_h e^{-j 2 pi h lag}`.
fn gamma(asm: &Assembly, m: usize, h: i64) -> C64 {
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
struct Modal {
    /// `w_i`, rad/s.
    w: Vec<f64>,
    /// `c_i`.
    c: Vec<f64>,
    /// `a[i * r + m]`.
    a: Vec<f64>,
    /// `phi_i . F`.
    f: Vec<f64>,
}

impl Modal {
    fn new(asm: &Assembly, modes: &[Mode], damping: &Damping) -> Modal {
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

/// The contact-space operator `x -> x + G Gamma x` on one lattice.
struct Operator<'a> {
    asm: &'a Assembly,
    k1: usize,
    l2: usize,
    r: usize,
    /// `G[point * r * r + a * r + b]`.
    g: Vec<C64>,
    /// Per axis (`k`: stage-1 contacts, `l`: stage 2), every shift `h != 0` with
    /// `gamma_m,h` per contact (zero for the other axis's contacts).
    shifts: [Vec<(i64, Vec<C64>)>; 2],
    /// Per axis, the range of contact indices holding that axis's contacts.
    span: [(usize, usize); 2],
}

impl<'a> Operator<'a> {
    fn new(asm: &'a Assembly, modal: &Modal, base_hz: [f64; 2], k1: usize, l2: usize) -> Self {
        let r = asm.contacts.len();
        let nl = 2 * l2 + 1;
        let points = (2 * k1 + 1) * nl;
        let mut g = vec![ZERO; points * r * r];
        let mut inv = vec![ZERO; modal.w.len()];
        // G(-w) = conj(G(w)) (A is real): the points up to (0, 0), then the mirror images
        // (point p's negative is points - 1 - p).
        let half = points / 2;
        for p in 0..=half {
            let k = (p / nl) as f64 - k1 as f64;
            let l = (p % nl) as f64 - l2 as f64;
            let w = TAU * (k * base_hz[0] + l * base_hz[1]);
            for i in 0..modal.w.len() {
                inv[i] = 1.0 / C64::new(modal.w[i] * modal.w[i] - w * w, w * modal.c[i]);
            }
            let blk = &mut g[p * r * r..(p + 1) * r * r];
            // G is complex symmetric: the upper triangle, then the mirror.
            for i in 0..modal.w.len() {
                let ai = &modal.a[i * r..(i + 1) * r];
                for a in 0..r {
                    let s = inv[i] * ai[a];
                    if s == ZERO {
                        continue;
                    }
                    for b in a..r {
                        blk[a * r + b] += s * ai[b];
                    }
                }
            }
            for a in 0..r {
                for b in 0..a {
                    blk[a * r + b] = blk[b * r + a];
                }
            }
        }
        for p in half + 1..points {
            let src = points - 1 - p;
            for j in 0..r * r {
                g[p * r * r + j] = g[src * r * r + j].conj();
            }
        }
        let mut shifts: [Vec<(i64, Vec<C64>)>; 2] = [Vec::new(), Vec::new()];
        let mut span = [(0, 0); 2];
        for (axis, list) in shifts.iter_mut().enumerate() {
            let on = |m: usize| (asm.contacts[m].stage == 0) == (axis == 0);
            let lo = (0..r).find(|&m| on(m)).unwrap_or(0);
            let hi = (0..r).rev().find(|&m| on(m)).map_or(0, |m| m + 1);
            span[axis] = (lo, hi.max(lo));
            let hmax = (0..r)
                .filter(|&m| on(m))
                .map(|m| asm.contacts[m].waveform.harmonics())
                .max()
                .unwrap_or(0) as i64;
            for h in (-hmax..=hmax).filter(|&h| h != 0) {
                let gh: Vec<C64> = (0..r)
                    .map(|m| if on(m) { gamma(asm, m, h) } else { ZERO })
                    .collect();
                if gh.iter().any(|g| *g != ZERO) {
                    list.push((h, gh));
                }
            }
        }
        Operator {
            asm,
            k1,
            l2,
            r,
            g,
            shifts,
            span,
        }
    }

    fn points(&self) -> usize {
        (2 * self.k1 + 1) * (2 * self.l2 + 1)
    }

    /// `gx = Gamma x`: the fluctuating contact forces `g_m,kl` (shifts along `k` for stage-1
    /// contacts, along `l` for stage 2), row by row (a row: one `k`, every `l` and contact,
    /// contiguous).
    fn fluctuation(&self, x: &[C64], gx: &mut [C64]) {
        let (r, nl) = (self.r, 2 * self.l2 + 1);
        let (nk, row) = (2 * self.k1 + 1, nl * r);
        gx.iter_mut().for_each(|z| *z = ZERO);
        for kd in 0..nk {
            let dst = &mut gx[kd * row..(kd + 1) * row];
            for (h, gh) in &self.shifts[0] {
                let ks = kd as i64 - h;
                if ks < 0 || ks >= nk as i64 {
                    continue;
                }
                let src = &x[ks as usize * row..(ks as usize + 1) * row];
                let (lo, hi) = self.span[0];
                for (dl, sl) in dst.chunks_exact_mut(r).zip(src.chunks_exact(r)) {
                    for m in lo..hi {
                        dl[m] += gh[m] * sl[m];
                    }
                }
            }
            let src = &x[kd * row..(kd + 1) * row];
            for (h, gh) in &self.shifts[1] {
                // l takes l - h.
                let lo = (*h).max(0) as usize;
                let hi = (nl as i64).min(nl as i64 + h) as usize;
                let (mlo, mhi) = self.span[1];
                for l in lo..hi {
                    let ls = (l as i64 - h) as usize;
                    for m in mlo..mhi {
                        dst[l * r + m] += gh[m] * src[ls * r + m];
                    }
                }
            }
        }
    }

    /// `y = x + G Gamma x`.
    fn apply(&self, x: &[C64], y: &mut [C64], gx: &mut [C64]) {
        let r = self.r;
        self.fluctuation(x, gx);
        for p in 0..self.points() {
            let blk = &self.g[p * r * r..(p + 1) * r * r];
            let w = &gx[p * r..(p + 1) * r];
            for a in 0..r {
                let mut s = x[p * r + a];
                for b in 0..r {
                    s += blk[a * r + b] * w[b];
                }
                y[p * r + a] = s;
            }
        }
    }

    /// The total contact forces `k_mean d + Gamma d` of the contacts `ms` at every point,
    /// `[point * ms.len() + j]`.
    fn forces(&self, d: &[C64], ms: &[usize]) -> Vec<C64> {
        let r = self.r;
        let mut gx = vec![ZERO; d.len()];
        self.fluctuation(d, &mut gx);
        let mut out = Vec::with_capacity(self.points() * ms.len());
        for p in 0..self.points() {
            for &m in ms {
                out.push(self.asm.contacts[m].k_mean * d[p * r + m] + gx[p * r + m]);
            }
        }
        out
    }
}

fn norm(x: &[C64]) -> f64 {
    x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

fn dot(a: &[C64], b: &[C64]) -> C64 {
    a.iter().zip(b).map(|(x, y)| x.conj() * y).sum()
}

/// Restarted GMRES on `op x = b` from `x`; returns (iterations, relative residual).
fn gmres(op: &Operator, b: &[C64], x: &mut [C64], s: &HbSettings) -> Result<(usize, f64), HbError> {
    let n = b.len();
    let bn = norm(b);
    if bn == 0.0 {
        x.iter_mut().for_each(|z| *z = ZERO);
        return Ok((0, 0.0));
    }
    let m = s.restart.max(2);
    let mut work = vec![ZERO; n];
    let mut ax = vec![ZERO; n];
    let mut its = 0;
    loop {
        op.apply(x, &mut ax, &mut work);
        let res: Vec<C64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
        let beta = norm(&res);
        if !beta.is_finite() {
            return Err(HbError::NonFinite);
        }
        let rel = beta / bn;
        if rel <= s.gmres_tol {
            return Ok((its, rel));
        }
        if its >= s.max_iterations {
            return Err(HbError::NotConverged {
                iterations: its,
                residual: rel,
            });
        }
        let mut v: Vec<Vec<C64>> = vec![res.iter().map(|z| z / beta).collect()];
        let mut h = vec![vec![ZERO; m]; m + 1]; // h[row][col]
        let mut cs = vec![ZERO; m];
        let mut sn = vec![ZERO; m];
        let mut g = vec![ZERO; m + 1];
        g[0] = C64::new(beta, 0.0);
        let mut j = 0;
        while j < m && its < s.max_iterations {
            let mut w = vec![ZERO; n];
            op.apply(&v[j], &mut w, &mut work);
            for i in 0..=j {
                let hij = dot(&v[i], &w);
                h[i][j] = hij;
                for (wk, vk) in w.iter_mut().zip(&v[i]) {
                    *wk -= hij * vk;
                }
            }
            let hn = norm(&w);
            h[j + 1][j] = C64::new(hn, 0.0);
            // Apply the previous rotations, then make a new one.
            for i in 0..j {
                let t = cs[i].conj() * h[i][j] + sn[i].conj() * h[i + 1][j];
                h[i + 1][j] = -sn[i] * h[i][j] + cs[i] * h[i + 1][j];
                h[i][j] = t;
            }
            let (a, bb) = (h[j][j], h[j + 1][j]);
            let den = (a.norm_sqr() + bb.norm_sqr()).sqrt();
            if den == 0.0 || !den.is_finite() {
                return Err(HbError::NonFinite);
            }
            cs[j] = a / den;
            sn[j] = bb / den;
            h[j][j] = C64::new(den, 0.0);
            h[j + 1][j] = ZERO;
            g[j + 1] = -sn[j] * g[j];
            g[j] = cs[j].conj() * g[j];
            its += 1;
            j += 1;
            if g[j].norm() / bn <= 0.1 * s.gmres_tol || hn == 0.0 {
                break;
            }
            v.push(w.iter().map(|z| z / hn).collect());
        }
        // Back substitution.
        let mut y = vec![ZERO; j];
        for i in (0..j).rev() {
            let mut t = g[i];
            for k in i + 1..j {
                t -= h[i][k] * y[k];
            }
            y[i] = t / h[i][i];
        }
        for (i, yi) in y.iter().enumerate() {
            for (xk, vk) in x.iter_mut().zip(&v[i]) {
                *xk += yi * vk;
            }
        }
    }
}

/// Solves for the contact deflections on the lattice `|k| <= orders[0]`, `|l| <= orders[1]` (lattice
/// frequencies `k base_hz[0] + l base_hz[1]`; stage-0 contacts vary along `k`, the others
/// along `l`), warm-started from `start` if given.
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
    solve_on(asm, &modal, base_hz, orders[0], orders[1], start, settings)
}

fn solve_on(
    asm: &Assembly,
    modal: &Modal,
    base_hz: [f64; 2],
    k1: usize,
    l2: usize,
    start: Option<&ContactSolution>,
    settings: &HbSettings,
) -> Result<ContactSolution, HbError> {
    let r = asm.contacts.len();
    let op = Operator::new(asm, modal, base_hz, k1, l2);
    let points = op.points();
    let nl = 2 * l2 + 1;
    let mut b = vec![ZERO; points * r];
    let p00 = k1 * nl + l2;
    for i in 0..modal.w.len() {
        let s = modal.f[i] / (modal.w[i] * modal.w[i]);
        for m in 0..r {
            b[p00 * r + m] += C64::new(s * modal.a[i * r + m], 0.0);
        }
    }
    if b.iter().any(|z| !z.is_finite()) || op.g.iter().any(|z| !z.is_finite()) {
        return Err(HbError::NonFinite);
    }
    // Solve for the dynamic part `e = d - b` (`b`: the static deflections at the mean
    // stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales with the dynamic
    // response, not with the static one (the planet phasing cancels lines to that level).
    let mut rhs = vec![ZERO; points * r];
    let mut work = vec![ZERO; points * r];
    op.apply(&b, &mut rhs, &mut work);
    for (y, bb) in rhs.iter_mut().zip(&b) {
        *y = bb - *y; // exact at (0, 0), where Gamma b vanishes
    }
    let mut e = vec![ZERO; points * r];
    if let Some(st) = start {
        for p in 0..points {
            let k = (p / nl) as i64 - k1 as i64;
            let l = (p % nl) as i64 - l2 as i64;
            for m in 0..r {
                e[p * r + m] = st.get(m, k, l) - b[p * r + m];
            }
        }
    }
    let (iterations, residual) = gmres(&op, &rhs, &mut e, settings)?;
    // Dynamic forces: k_mean e + Gamma (b + e) (the static force k_mean b left out).
    let all: Vec<usize> = (0..r).collect();
    let mut f = op.forces(&e, &all);
    op.fluctuation(&b, &mut work);
    for (fi, gi) in f.iter_mut().zip(&work) {
        *fi += gi;
    }
    let d = e.iter().zip(&b).map(|(e, b)| e + b).collect();
    Ok(ContactSolution {
        k1,
        l2,
        r,
        d,
        f,
        iterations,
        residual,
    })
}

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

fn margin_of(asm: &Assembly, modal: &Modal, base_hz: [f64; 2]) -> (f64, usize, i64, f64, f64) {
    let r = asm.contacts.len();
    let nm = modal.w.len();
    let mut best = (f64::INFINITY, 0, 0, 0.0, 0.0);
    for stage in 0..2 {
        let ms: Vec<usize> = (0..r)
            .filter(|&m| (asm.contacts[m].stage == 0) == (stage == 0))
            .collect();
        let hmax = ms
            .iter()
            .map(|&m| asm.contacts[m].waveform.harmonics())
            .max()
            .unwrap_or(0) as i64;
        let big = TAU * base_hz[stage];
        for h in 1..=hmax {
            let gam: Vec<C64> = ms.iter().map(|&m| gamma(asm, m, h)).collect();
            let om = h as f64 * big;
            for i in 0..nm {
                for j in i..nm {
                    let sigma = om - modal.w[i] - modal.w[j];
                    // Far from the resonance the pair is stable by a wide margin.
                    if sigma.abs() > 0.5 * om {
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
                    let (mi, mj) = (0.5 * modal.c[i], 0.5 * modal.c[j]);
                    let margin = if i == j {
                        (sigma * sigma / 4.0 + mi * mi) / (4.0 * lambda)
                    } else if mi * mj > 0.0 {
                        (sigma * sigma * mi * mj / ((mi + mj) * (mi + mj)) + mi * mj)
                            / (4.0 * lambda)
                    } else {
                        (sigma * sigma / 4.0) / (4.0 * lambda)
                    };
                    if margin < best.0 {
                        best = (margin, stage + 1, h, modal.w[i] / TAU, modal.w[j] / TAU);
                    }
                }
            }
        }
    }
    best
}

/// Runs the lumped model of a design by harmonic balance and returns its lines (the same
/// lines, in the same order, as [`super::run::run`]).
pub fn run(d: &Design, range: &OutputRange) -> Result<HbOutcome, HbError> {
    run_with(d, range, &HbSettings::default())
}

/// [`run`] with explicit tolerances.
pub fn run_with(d: &Design, range: &OutputRange, s: &HbSettings) -> Result<HbOutcome, HbError> {
    let sys = System::new(d);
    let asm = &sys.assembly;
    // The Newmark job's damping, without its time plan (whose record limit HB does not have).
    let damping = damping(d, &sys);
    let modal = Modal::new(asm, &sys.modes, &damping);
    let two = d.stages.len() == 2;
    let base_hz = [
        d.stages[0].mesh_hz,
        if two { d.stages[1].mesh_hz } else { 0.0 },
    ];
    let (margin, stage, harmonic, f1_hz, f2_hz) = margin_of(asm, &modal, base_hz);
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
    let mut k1 = hmax(0) + range.harmonics as usize + 1;
    let mut l2 = if two {
        hmax(1) + range.harmonics.max(range.intermod) as usize + 1
    } else {
        0
    };
    let ring: Vec<usize> = (0..asm.contacts.len())
        .filter(|&m| asm.contacts[m].kind == MeshKind::Ring)
        .collect();
    let forces = |sol: &ContactSolution| -> Vec<C64> {
        let (k1, l2) = (sol.k1 as i64, sol.l2 as i64);
        let mut out = Vec::new();
        for k in -k1..=k1 {
            for l in -l2..=l2 {
                for &m in &ring {
                    out.push(sol.force(m, k, l));
                }
            }
        }
        out
    };
    // A lattice of orders (nk, nl) within the size limit, or the truncation error.
    let lattice = |nk: usize, nl: usize, k1: usize, l2: usize| {
        let points = (2 * nk + 1) * (2 * nl + 1);
        if points > s.max_points {
            Err(HbError::Truncation {
                k1,
                l2,
                points,
                change: f64::NAN,
            })
        } else {
            Ok(())
        }
    };
    lattice(k1, l2, k1, l2)?;
    let mut sol = solve_on(asm, &modal, base_hz, k1, l2, None, s)?;
    let mut iterations = sol.iterations;
    let mut f_old = forces(&sol);
    let change;
    loop {
        let (nk, nl) = (
            k1 + (k1 / 2).max(1),
            if two { l2 + (l2 / 2).max(1) } else { 0 },
        );
        lattice(nk, nl, k1, l2)?;
        let next = solve_on(asm, &modal, base_hz, nk, nl, Some(&sol), s)?;
        iterations += next.iterations;
        let f_new = forces(&next);
        // Compare on the new lattice (the old one padded with zeros).
        let mut diff = 0.0_f64;
        let mut top = 0.0_f64;
        let nl2 = 2 * nl + 1;
        let (ok1, ol2) = (k1 as i64, l2 as i64);
        let onl = 2 * l2 + 1;
        for (p, chunk) in f_new.chunks(ring.len().max(1)).enumerate() {
            let k = (p / nl2) as i64 - nk as i64;
            let l = (p % nl2) as i64 - nl as i64;
            for (j, f) in chunk.iter().enumerate() {
                let old = if k.abs() <= ok1 && l.abs() <= ol2 {
                    let q = (k + ok1) as usize * onl + (l + ol2) as usize;
                    f_old[q * ring.len() + j]
                } else {
                    ZERO
                };
                diff = diff.max((f - old).norm());
                top = top.max(f.norm());
            }
        }
        sol = next;
        f_old = f_new;
        k1 = nk;
        l2 = nl;
        let rel = if top > 0.0 { diff / top } else { 0.0 };
        if !rel.is_finite() {
            return Err(HbError::NonFinite);
        }
        if rel <= s.tol {
            change = rel;
            break;
        }
    }
    let lines = sensor_lines(d, range, asm, &sol, &ring, s.reading);
    if lines
        .iter()
        .any(|l| !l.amplitude.is_finite() || !l.phase_rad.is_finite())
    {
        return Err(HbError::NonFinite);
    }
    Ok(HbOutcome {
        lines,
        k1,
        l2,
        iterations,
        residual: sol.residual,
        truncation_change: change,
        stability_margin: margin,
        dof: asm.n,
        contacts: asm.contacts.len(),
    })
}

/// Sensor terms by lookup key: (frequency index or own mesh order, contact, force).
type Terms = HashMap<i64, Vec<(i64, usize, C64)>>;

/// The sensor lines of the steady state `sol` (see the module docs).
fn sensor_lines(
    d: &Design,
    range: &OutputRange,
    asm: &Assembly,
    sol: &ContactSolution,
    ring: &[usize],
    reading: Reading,
) -> Vec<Line> {
    let list = LineList::new(d, range);
    let grid = list.grid();
    let f0 = grid.base_hz;
    // Frequencies in units of f0: fm1 = Zr1 p, fm2 = Zr2 r, fc1 = p, fc2 = r.
    let units_m = [
        i64::from(d.stages[0].ring_teeth) * grid.p,
        d.stages
            .get(1)
            .map_or(0, |s| i64::from(s.ring_teeth) * grid.r),
    ];
    let units_c = [grid.p, grid.r];
    let windows: Vec<HannWindow> = d.stages.iter().map(HannWindow::of_stage).collect();
    let (k1, l2) = (sol.k1 as i64, sol.l2 as i64);
    // Terms per stage, grouped by the key a line looks them up by: its own label (the
    // other stage's order: `l` for stage 1, the stage-1 order 0 for stage 2), or its
    // frequency index modulo the carrier frequency (every term a whole number of carrier
    // orders away: the FFT bin).
    let zr = [
        i64::from(d.stages[0].ring_teeth),
        d.stages.get(1).map_or(0, |s| i64::from(s.ring_teeth)),
    ];
    let mut terms: Vec<Terms> = vec![HashMap::new(); d.stages.len()];
    for &m in ring {
        let st = asm.contacts[m].stage;
        let uc = units_c[st];
        if uc <= 0 {
            continue;
        }
        for k in -k1..=k1 {
            for l in -l2..=l2 {
                let f = sol.force(m, k, l);
                if f == ZERO {
                    continue;
                }
                let idx = k * units_m[0] + l * units_m[1];
                let (key, own) = match (reading, st) {
                    (Reading::Bin, _) => (idx.rem_euclid(uc), 0),
                    (Reading::Label, 0) => (l, k),
                    (Reading::Label, _) => (k, l),
                };
                let entry = terms[st].entry(key).or_default();
                entry.push((if reading == Reading::Bin { idx } else { own }, m, f));
            }
        }
    }
    let mut lines = Vec::with_capacity(range.line_count(d.stages.len()));
    list.for_each(true, |t| {
        let st = t.stage as usize - 1;
        let s = &d.stages[st];
        let uc = units_c[st];
        let mut c = ZERO;
        let key = match reading {
            Reading::Bin => t.index.rem_euclid(uc.max(1)),
            Reading::Label => t.l,
        };
        for &(at, m, f) in terms[st].get(&key).into_iter().flatten() {
            // The window order that carries the term onto the line.
            let q = match reading {
                Reading::Bin => (t.index - at) / uc,
                Reading::Label => t.q + (t.k - at) * zr[st],
            };
            let a = windows[st].alpha(q);
            if a == 0.0 {
                continue;
            }
            let planet = asm.contacts[m].planet;
            let theta = s.sensor_angle_rad / TAU + s.spacing_deg[planet] / 360.0;
            let ph = -TAU * (q as f64 * theta).rem_euclid(1.0);
            c += s.load_share[planet] * a * C64::from_polar(1.0, ph) * f;
        }
        lines.push(t.line(c, f0));
    });
    lines
}
