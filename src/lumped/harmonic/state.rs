//! What a harmonic-balance solve works on and produces: the elastic modes with their contact
//! participations and damping ([`Modal`]), the stiffness coefficients ([`gamma`]), the contact
//! solution on a lattice and the job's outcome.

use super::complex::{C64, ZERO};
use super::lattice::Lattice;
use super::pool;
use crate::lumped::assembly::Assembly;
use crate::lumped::damping::Damping;
use crate::lumped::modes::{Family, Mode};
use crate::spectrum::Line;
use std::f64::consts::TAU;

/// What a harmonic-balance job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct HbOutcome {
    /// Every line of the output range, in the [`LineList`](crate::spectrum::LineList) order
    /// (as [`crate::lumped::newmark::run`]).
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
    /// strongest line (at most [`HbSettings::tol`](super::HbSettings::tol)).
    pub truncation_change: f64,
    /// Smallest first-order stability margin ([`parametric_margin`](super::parametric_margin)).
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

/// What the ring bodies' motion is made from on a lattice ([`super::fixed_lines`]): the
/// elastic modes' frequencies, damping, contact participations and load (as [`Modal`]), their
/// shapes at each stage's ring DOFs `u, v, rho_z`, and the contacts' mean stiffness.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RingModes {
    /// `w_i`, rad/s.
    pub(super) w: Vec<f64>,
    /// `c_i`.
    pub(super) c: Vec<f64>,
    /// `a[i * r + m]`.
    pub(super) a: Vec<f64>,
    /// `phi_i . F`.
    pub(super) f: Vec<f64>,
    /// `shape[i * 3 S + 3 s + d]`: mode `i` at DOF `d` ([`crate::lumped::fixed::RING_DOFS`])
    /// of stage `s`'s ring (`S` stages).
    pub(super) shape: Vec<f64>,
    /// Stages `S`.
    pub(super) stages: usize,
    /// Mean stiffness per contact.
    pub(super) k_mean: Vec<f64>,
}

impl RingModes {
    pub(super) fn new(asm: &Assembly, modes: &[Mode], modal: &Modal) -> RingModes {
        use crate::lumped::assembly::BodyKind;
        use crate::lumped::fixed::RING_DOFS;
        let stages = asm.bodies.iter().map(|b| b.stage + 1).max().unwrap_or(1);
        let rings: Vec<usize> = (0..stages)
            .map(|s| {
                asm.offset(s, BodyKind::Ring)
                    .expect("every stage has a ring")
            })
            .collect();
        let shape = modes
            .iter()
            .filter(|m| m.family != Family::Rigid)
            .flat_map(|m| {
                rings
                    .iter()
                    .flat_map(move |&o| RING_DOFS.iter().map(move |&dof| m.shape[o + dof]))
            })
            .collect();
        RingModes {
            w: modal.w.clone(),
            c: modal.c.clone(),
            a: modal.a.clone(),
            f: modal.f.clone(),
            shape,
            stages,
            k_mean: asm.contacts.iter().map(|c| c.k_mean).collect(),
        }
    }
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
