//! The integrated state, its time and the static solutions it starts from.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::lumped::assembly::Assembly;
use nalgebra::{Cholesky, DMatrix, DVector};

/// Displacement, velocity and acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Displacements `q` (translations in m, rotations as base-circle displacements).
    pub q: Vec<f64>,
    /// Velocities `dq/dt`.
    pub v: Vec<f64>,
    /// Accelerations `d2q/dt2`.
    pub a: Vec<f64>,
}

/// The time one step after `t`: `(n + 1) dt` when `t` is step `n`'s time `n dt` (a state
/// started at `t = 0`), so that the times are the products, rounded once, and not a running
/// sum whose rounding accumulates (over the 10^6 steps of a tooth fault's long record the sum
/// drifts by up to 4e-10 s: a phase error of 4e-7 rad at the mesh frequency, which leaks the
/// mesh line into its neighbouring bins at 5e-7 of its amplitude, measured against the
/// harmonic balance); `t + dt` otherwise.
#[inline]
pub fn next_time(t: f64, dt: f64) -> f64 {
    let n = (t / dt).round();
    if (0.0..9.0e15).contains(&n) && n * dt == t {
        (n + 1.0) * dt
    } else {
        t + dt
    }
}

impl State {
    /// At rest at `t = 0` in displacement `q` (velocities and accelerations zero): the start
    /// from a static solution.
    pub fn at_rest(q: Vec<f64>) -> State {
        let n = q.len();
        State {
            t: 0.0,
            q,
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }
}

/// Static solution of `K(t) q = F` for a drivetrain with a rigid-body mode `phi` (or none):
/// solved as `(K + M phi phi^T M mu) q = F` with `F` free of the rigid component, so the
/// solution has none either.
pub fn static_solution(asm: &Assembly, t: f64, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    solve_static(asm, asm.k_at(t), phi)
}

/// The static solution at the mean mesh stiffness, `K_mean q = F` (rigid mode fixed as in
/// [`static_solution`]): the same for every planet of a symmetric design, unlike the
/// solution at one instant, where each planet's mesh sits at another point of its waveform.
pub fn mean_static_solution(asm: &Assembly, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    solve_static(asm, asm.k_mean(), phi)
}

fn solve_static(asm: &Assembly, mut k: Vec<f64>, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    let n = asm.n;
    if let Some(phi) = phi {
        let mu = k.iter().step_by(n + 1).cloned().fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                k[i * n + j] += mu * asm.mass[i] * phi[i] * asm.mass[j] * phi[j];
            }
        }
    }
    let chol = Cholesky::new(DMatrix::from_row_slice(n, n, &k))?;
    Some(
        chol.solve(&DVector::from_column_slice(&asm.force))
            .as_slice()
            .to_vec(),
    )
}
