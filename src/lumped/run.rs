//! One lumped-parameter job: integrate, move to the sensor, read the lines.
//!
//! ## Time step and duration
//! - `dt`: at most 1/20 of the period of the highest output mesh harmonic
//!   (`K max(fp1, fp2)`), shortened so that a whole number of steps spans the record
//!   (`lumped.dt_s` overrides the bound).
//! - Record: one full period `1 / f0` of the sensor signal (every line of both stages falls on
//!   an FFT bin: no leakage from the periodic steady state; it spans whole carrier revolutions
//!   of both stages, so sidebands `fc2` apart are resolved).
//! - Transient: ten decay times `1 / (zeta w1)` of the lowest elastic mode, in whole steps
//!   (`lumped.transient_s` overrides), integrated from the static solution at `t = 0` and
//!   discarded.
//! - Damping: Rayleigh `C = alpha M + beta K_mean` with `zeta = lumped.damping_ratio` at the
//!   lowest elastic natural frequency `w1` and at `w2 = 2 pi K fp1` (`2 w1` if lower).
//!
//! ## Sensor
//! The ring-planet dynamic mesh force of planet `i` (both contact points, minus its static
//! value) seen through the transmission window ([`HannWindow`], as in the phenomenological
//! model), `x(t) = sum_stages sum_i W_i a(t - t1 - tau_i) F_ri(t)`, sampled over the record;
//! each line `(stage, k, q, l)` of the [`LineList`] is read from the FFT bin of its frequency
//! and referred to `t = 0`. `phasing` is the list's geometric factor.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::MeshKind;
use super::modes::{Family, Mode};
use super::newmark::{static_solution, Fast, NewmarkConfig, NewmarkError, RayleighDamping, State};
use super::system::System;
use crate::gearbox::Design;
use crate::spectrum::{fold_line, FrequencyGrid, HannWindow, Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// Why a lumped job failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LumpedError {
    /// The integrator failed.
    #[error("lumped: {0}")]
    Newmark(#[from] NewmarkError),
    /// The static problem has no solution.
    #[error(
        "lumped: the static problem is singular (a free body other than the drivetrain rotation?)"
    )]
    Singular,
    /// The record would be too long.
    #[error("lumped: the record of one signal period ({record_s:.1} s, {steps} steps) exceeds the limit of {limit} steps; set lumped.dt_s larger or choose tooth counts with a shorter common period")]
    TooLong {
        /// Record length (one signal period `1 / f0`), s.
        record_s: f64,
        /// Steps the record would take at the largest allowed step.
        steps: u64,
        /// The limit, `MAX_RECORD_STEPS`.
        limit: u64,
    },
}

/// Largest number of recorded steps of one job.
pub(crate) const MAX_RECORD_STEPS: u64 = 20_000_000;

/// The numbers a lumped job chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Time step, s.
    pub dt: f64,
    /// Transient steps.
    pub transient_steps: u64,
    /// Recorded steps (one period `1 / f0`).
    pub record_steps: u64,
    /// The Rayleigh damping (on the mean stiffness).
    pub damping: RayleighDamping,
    /// Lowest elastic natural frequency, Hz.
    pub first_mode_hz: f64,
}

/// What a lumped job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every line of the output range.
    pub lines: Vec<Line>,
    /// Newmark steps taken (transient and record).
    pub steps: u64,
    /// Steps whose capacitance system the fixed-point iterations did not solve, so the fast
    /// integrator fell back to an LU solve ([`super::newmark::Stats::capacitance_fallbacks`]);
    /// 0 normally, many when the mesh stiffness variation is large against `K0`.
    pub capacitance_fallbacks: u64,
    /// Degrees of freedom.
    pub dof: usize,
    /// The time plan.
    pub plan: Plan,
}

/// Chooses the step, record and damping of a design whose modes are `ms`.
pub fn plan(d: &Design, ms: &[Mode], range: &OutputRange) -> Result<Plan, LumpedError> {
    let first = ms
        .iter()
        .find(|m| m.family != Family::Rigid && m.frequency_hz > 0.0)
        .map_or(1.0, |m| m.frequency_hz);
    let zeta = d.lumped.damping_ratio;
    let w1 = TAU * first;
    let mut w2 = TAU * f64::from(range.harmonics) * d.stages[0].mesh_hz;
    if w2 <= w1 {
        w2 = 2.0 * w1;
    }
    let beta = 2.0 * zeta / (w1 + w2);
    let alpha = 2.0 * zeta * w1 * w2 / (w1 + w2);
    let grid = FrequencyGrid::new(d);
    let record = 1.0 / grid.base_hz;
    let fmax = d.stages.iter().map(|s| s.mesh_hz).fold(0.0, f64::max) * f64::from(range.harmonics);
    let dt_max = if d.lumped.dt_s > 0.0 {
        d.lumped.dt_s
    } else {
        1.0 / (20.0 * fmax)
    };
    let record_steps = (record / dt_max).ceil() as u64;
    if record_steps > MAX_RECORD_STEPS {
        return Err(LumpedError::TooLong {
            record_s: record,
            steps: record_steps,
            limit: MAX_RECORD_STEPS,
        });
    }
    let dt = record / record_steps as f64;
    let transient = if d.lumped.transient_s > 0.0 {
        d.lumped.transient_s
    } else {
        10.0 / (zeta * w1)
    };
    Ok(Plan {
        dt,
        transient_steps: (transient / dt).ceil() as u64,
        record_steps,
        damping: RayleighDamping { alpha, beta },
        first_mode_hz: first,
    })
}

/// Runs the lumped-parameter model of a design and returns its lines.
pub fn run(d: &Design, range: &OutputRange) -> Result<Outcome, LumpedError> {
    // The one eigen decomposition of the job: the load, the plan and the static solution.
    let sys = System::new(d);
    let asm = &sys.assembly;
    let p = plan(d, &sys.modes, range)?;
    let q0 = static_solution(asm, 0.0, sys.rigid_mode()).ok_or(LumpedError::Singular)?;
    // Static ring forces per (stage, planet), subtracted from the record.
    let ring: Vec<usize> = (0..asm.contacts.len())
        .filter(|&m| asm.contacts[m].kind == MeshKind::Ring)
        .collect();
    let static_force: Vec<f64> = ring
        .iter()
        .map(|&m| asm.contacts[m].k_mean * asm.contacts[m].deflection(&q0))
        .collect();
    let n = asm.n;
    let mut state = State::at_rest(q0);
    let mut nm = Fast::new(asm, p.damping, NewmarkConfig::average_acceleration(p.dt))?;
    for _ in 0..p.transient_steps {
        nm.step(&mut state)?;
    }
    let t_rec = state.t;
    // Windows of every stage.
    let windows: Vec<HannWindow> = d
        .stages
        .iter()
        .map(|s| HannWindow {
            rho: s.window_factor / s.planets() as f64,
        })
        .collect();
    let mut x = vec![Complex64::new(0.0, 0.0); p.record_steps as usize];
    for sample in x.iter_mut() {
        nm.step(&mut state)?;
        let t = state.t;
        let mut acc = 0.0;
        for (j, &m) in ring.iter().enumerate() {
            let cont = &asm.contacts[m];
            let s = &d.stages[cont.stage];
            let force = nm.contact_stiffness()[m] * cont.deflection(&state.q) - static_force[j];
            let turns =
                s.carrier_hz * t - s.sensor_angle_rad / TAU - s.spacing_deg[cont.planet] / 360.0;
            acc += s.load_share[cont.planet] * windows[cont.stage].value(turns) * force;
        }
        *sample = Complex64::new(acc, 0.0);
    }
    // The samples sit at t_rec + (n + 1) dt: refer every bin to t = 0.
    let m = x.len();
    FftPlanner::new().plan_fft_forward(m).process(&mut x);
    let list = LineList::new(d, range);
    let f0 = list.grid().base_hz;
    let t_first = t_rec + p.dt;
    let mut lines = Vec::with_capacity(range.line_count(d.stages.len()));
    list.for_each(true, |t| {
        let idx = t.index;
        let bin = x[idx.rem_euclid(m as i64) as usize] / m as f64;
        let c = bin * Complex64::from_polar(1.0, -TAU * idx as f64 * f0 * t_first);
        let (freq_hz, phase_rad) = fold_line(idx, c, f0);
        lines.push(Line {
            stage: t.stage,
            k: t.k as i32,
            q: t.q as i32,
            l: t.l as i32,
            freq_hz,
            amplitude: 2.0 * c.norm(),
            phase_rad,
            phasing: t.phasing,
        });
    });
    Ok(Outcome {
        lines,
        steps: nm.stats.steps,
        capacitance_fallbacks: nm.stats.capacitance_fallbacks,
        dof: n,
        plan: p,
    })
}
