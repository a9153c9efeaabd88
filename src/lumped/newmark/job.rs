//! One Newmark job: its plan (step, record, transient, damping), the integration, the sensor
//! record and its lines read by FFT (the parent module's docs, sections Job and Sensor).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::config::NewmarkConfig;
use super::error::LumpedError;
use super::state::{mean_static_solution, State};
use super::step::Fast;
use crate::gearbox::Design;
use crate::lumped::assembly::{BodyKind, MeshKind};
use crate::lumped::damping::{damping, elastic_hz, Damping};
use crate::lumped::fixed::RING_DOFS;
use crate::lumped::system::System;
use crate::mesh::SAMPLES_PER_HARMONIC;
use crate::sensor::SensorPath;
use crate::spectrum::{FrequencyGrid, Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// Decay times `1 / (zeta w1)` of the lowest elastic mode integrated and discarded before
/// the record: what is left of the start is `exp(-18) = 1.5e-8` of it (-156 dB), below the
/// lines the planet phasing cancels.
pub const TRANSIENT_DECAY_TIMES: f64 = 18.0;

/// Largest number of recorded steps of one job.
pub(crate) const MAX_RECORD_STEPS: u64 = 20_000_000;

/// The numbers a lumped job chose. None depends on the output range: they follow from the
/// design (its modes, its stiffness harmonics, its kinematics) and the lumped settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Time step, s.
    pub dt: f64,
    /// Transient steps.
    pub transient_steps: u64,
    /// Recorded steps (one period `1 / f0`).
    pub record_steps: u64,
    /// The damping.
    pub damping: Damping,
    /// Lowest elastic natural frequency, Hz.
    pub first_mode_hz: f64,
    /// Most stiffness harmonics of any mesh (the band limit the step resolves).
    pub stiffness_harmonics: usize,
}

/// What a lumped job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every line of the output range.
    pub lines: Vec<Line>,
    /// Newmark steps taken (transient and record).
    pub steps: u64,
    /// Steps whose capacitance system the fixed-point iterations did not solve, so the fast
    /// integrator fell back to an LU solve ([`super::Stats::capacitance_fallbacks`]);
    /// 0 normally, many when the mesh stiffness variation is large against `K0`.
    pub capacitance_fallbacks: u64,
    /// Degrees of freedom.
    pub dof: usize,
    /// The time plan.
    pub plan: Plan,
    /// The sensor signal's steady state as recorded (for its time signal).
    pub series: Vec<SensorSeries>,
}

/// Half-width of the interpolation kernel of [`SensorSeries::sample`], record steps.
pub const INTERP_HALF_WIDTH: usize = 64;

/// Kaiser window shape of the interpolation kernel.
const KAISER_BETA: f64 = 14.0;

/// The sensor signal's periodic steady state as Newmark recorded it: one period `1 / f0` of
/// samples `x(n dt)`, `n = 0..m` (both stages summed; the record's samples moved by whole
/// periods to start at `t = 0`, which they can since the transient is whole steps), read at
/// any time by band-limited interpolation ([`SensorSeries::sample`]).
///
/// The record resolves its signal: the step puts the Nyquist frequency at three times the
/// highest stiffness harmonic ([`SAMPLES_PER_HARMONIC`]), where the response has decayed
/// (the harmonics kept are above 1e-3 of the largest, their products far below), so the
/// trigonometric interpolation of the samples is the steady state between them, and a
/// Kaiser-windowed sinc of [`INTERP_HALF_WIDTH`] steps each side reads it closely (a test
/// measures it against the exact Fourier sum) in a few hundred operations a sample, whatever
/// the record's length (the exact sum over a record of a million steps takes milliseconds a
/// sample). At the record's own instants it returns the record's samples.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSeries {
    /// `f0`, Hz.
    pub base_hz: f64,
    /// The step, s (`values.len() dt = 1 / f0`).
    pub dt: f64,
    /// `x(n dt)` over one period.
    pub values: Vec<f64>,
}

/// `I0(x)`, the modified Bessel function of the first kind (power series; `x <= 14` here).
fn bessel_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..64 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

impl SensorSeries {
    /// The signal at `t`, by the windowed sinc over the periodic record (`norm = I0(beta)`).
    fn at(&self, t: f64, norm: f64) -> f64 {
        let m = self.values.len() as i64;
        if m == 0 {
            return 0.0;
        }
        // Position in steps, reduced to one period.
        let u = (t / self.dt).rem_euclid(m as f64);
        let k0 = u.round();
        let frac = u - k0;
        let k0 = k0 as i64;
        if frac.abs() < 1e-9 {
            return self.values[k0.rem_euclid(m) as usize];
        }
        let h = INTERP_HALF_WIDTH as i64;
        // sin(pi (frac - j)) = (-1)^j sin(pi frac).
        let s = (std::f64::consts::PI * frac).sin() / std::f64::consts::PI;
        let mut acc = 0.0;
        for j in -h..=h {
            let x = frac - j as f64;
            let r = x / (h as f64 + 1.0);
            let w = bessel_i0(KAISER_BETA * (1.0 - r * r).max(0.0).sqrt()) / norm;
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let v = self.values[(k0 + j).rem_euclid(m) as usize];
            acc += v * sign * s / x * w;
        }
        acc
    }

    /// The signal at `t_n = n / rate_hz`, `n = 0..count`.
    pub fn sample(&self, rate_hz: f64, count: usize) -> Vec<f64> {
        let norm = bessel_i0(KAISER_BETA);
        (0..count)
            .map(|n| self.at(n as f64 / rate_hz, norm))
            .collect()
    }
}

/// Chooses the step, record and damping of a design's system (its modes computed once).
pub fn plan(d: &Design, sys: &System) -> Result<Plan, LumpedError> {
    let first = elastic_hz(sys).first().copied().unwrap_or(1.0);
    let zeta = d.lumped.damping_ratio;
    let w1 = TAU * first;
    let damping = damping(d, sys);
    // One period of the sensor signal, the tooth fault's frequency included.
    let record = 1.0 / FrequencyGrid::with_faults(d).base_hz;
    // The step resolves the highest stiffness harmonic of every mesh.
    let contacts = &sys.assembly.contacts;
    let stiffness_harmonics = contacts
        .iter()
        .map(|c| c.waveform.harmonics())
        .max()
        .unwrap_or(0);
    let fmax = contacts
        .iter()
        .map(|c| c.waveform.harmonics().max(1) as f64 * c.mesh_hz)
        .fold(0.0, f64::max)
        .max(d.stages.iter().map(|s| s.mesh_hz).fold(0.0, f64::max));
    let dt_max = if d.lumped.dt_s > 0.0 {
        d.lumped.dt_s
    } else {
        1.0 / (SAMPLES_PER_HARMONIC as f64 * fmax)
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
        TRANSIENT_DECAY_TIMES / (zeta * w1)
    };
    Ok(Plan {
        dt,
        transient_steps: (transient / dt).ceil() as u64,
        record_steps,
        damping,
        first_mode_hz: first,
        stiffness_harmonics,
    })
}

/// The rings' carrier-frame motion over a Newmark record ([`run_fixed`]): per stage, the
/// ring's `u`, `v`, `rho_z` ([`crate::lumped::fixed::RING_DOFS`]) at `t_n = n dt`,
/// `n = 0..m` (one period `1 / f0`, moved by whole periods to start at `t = 0` as
/// [`SensorSeries`] is), the static offset included.
#[derive(Debug, Clone, PartialEq)]
pub struct RingRecord {
    /// `f0`, Hz.
    pub base_hz: f64,
    /// The step, s.
    pub dt: f64,
    /// Per stage, its carrier frequency, Hz.
    pub carrier_hz: Vec<f64>,
    /// Per stage, `[u, v, rho_z]`, each `m` samples (m, base-circle m).
    pub values: Vec<[Vec<f64>; 3]>,
}

/// Runs the lumped-parameter model of a design and returns its lines.
pub fn run(d: &Design, range: &OutputRange) -> Result<Outcome, LumpedError> {
    run_recording(d, range, false).map(|(o, _)| o)
}

/// [`run`], also recording the rings' motion for the fixed path
/// ([`super::fixed_lines`]): the same integration, the same lines.
pub fn run_fixed(d: &Design, range: &OutputRange) -> Result<(Outcome, RingRecord), LumpedError> {
    run_recording(d, range, true).map(|(o, r)| (o, r.expect("recorded")))
}

fn run_recording(
    d: &Design,
    range: &OutputRange,
    record_ring: bool,
) -> Result<(Outcome, Option<RingRecord>), LumpedError> {
    // The one eigen decomposition of the job: the load, the plan and the static solution.
    let sys = System::new(d);
    let asm = &sys.assembly;
    let p = plan(d, &sys)?;
    // The static solution at the mean stiffness: the start of the transient, and the static
    // ring forces (equal on equal planets) subtracted from the record. (At one instant each
    // planet's mesh sits elsewhere on its waveform: per-planet offsets seen through the
    // moving window would leak into lines the planet phasing cancels.)
    let q0 = mean_static_solution(asm, sys.rigid_mode()).ok_or(LumpedError::Singular)?;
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
    let config = NewmarkConfig::average_acceleration(p.dt);
    let mut nm = match p.damping {
        Damping::Rayleigh(r) => Fast::new(asm, r, config)?,
        modal => Fast::with_damping_matrix(asm, modal.matrix(&sys), config)?,
    };
    for _ in 0..p.transient_steps {
        nm.step(&mut state)?;
    }
    let t_rec = state.t;
    // One run, one record, read through each sensor's path.
    let sensors = d.sensors();
    let all_paths: Vec<SensorPath<'_>> =
        (0..sensors).map(|j| SensorPath::of_sensor(d, j)).collect();
    // One sensor signal per sensor and stage: the windowed ring forces of that stage's
    // planets. Lines are read per stage, so a line of one stage is never mixed with a line of
    // the other that falls on the same frequency (e.g. `21 fc1 = fp2 + fc2` in case 2).
    let stages = d.stages.len();
    let steps = p.record_steps as usize;
    let mut xs_all = vec![vec![vec![Complex64::new(0.0, 0.0); steps]; stages]; sensors];
    let mut forces = vec![0.0; ring.len()];
    let ring_dofs: Vec<usize> = (0..stages)
        .map(|s| {
            asm.offset(s, BodyKind::Ring)
                .expect("every stage has a ring")
        })
        .collect();
    let mut ring_values: Vec<[Vec<f64>; 3]> = if record_ring {
        (0..stages)
            .map(|_| [vec![0.0; steps], vec![0.0; steps], vec![0.0; steps]])
            .collect()
    } else {
        Vec::new()
    };
    // Sample n of the record sits at (transient + 1 + n) dt: at `(n + shift) % steps` of a
    // period started at t = 0.
    let shift = ((p.transient_steps + 1) % steps.max(1) as u64) as usize;
    for i in 0..steps {
        nm.step(&mut state)?;
        for (s, rv) in ring_values.iter_mut().enumerate() {
            for (dof, v) in RING_DOFS.iter().zip(rv.iter_mut()) {
                v[(i + shift) % steps] = state.q[ring_dofs[s] + dof];
            }
        }
        let t = state.t;
        for (j, &m) in ring.iter().enumerate() {
            let cont = &asm.contacts[m];
            forces[j] = nm.contact_stiffness()[m] * cont.deflection(&state.q) - static_force[j];
        }
        for (paths, x) in all_paths.iter().zip(&mut xs_all) {
            let mut acc = [0.0; 2];
            for (j, &m) in ring.iter().enumerate() {
                let cont = &asm.contacts[m];
                let path = &paths.stages[cont.stage];
                acc[cont.stage] += path.weight(cont.planet) * path.gain(cont.planet, t) * forces[j];
            }
            for (st, xs) in x.iter_mut().enumerate() {
                xs[i] = Complex64::new(acc[st], 0.0);
            }
        }
    }
    // Both stages' samples, moved by whole periods to start at t = 0 (sample n is at
    // t_rec + (n + 1) dt = (transient + 1 + n) dt), for the time signal.
    let series = xs_all
        .iter()
        .map(|x| {
            let mut values = vec![0.0; steps];
            for (n, v) in (0..steps).map(|n| (n, x.iter().map(|xs| xs[n].re).sum::<f64>())) {
                values[(n + shift) % steps] = v;
            }
            SensorSeries {
                base_hz: 1.0 / (steps as f64 * p.dt),
                dt: p.dt,
                values,
            }
        })
        .collect();
    // The samples sit at t_rec + (n + 1) dt: refer every bin to t = 0.
    let m = steps;
    let fft = FftPlanner::new().plan_fft_forward(m);
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let t_first = t_rec + p.dt;

    // Every line of sensor 0, then every line of sensor 1, ...
    let mut lines = Vec::with_capacity(range.lumped_line_count(d.stages.len()) * sensors);
    for (j, x) in xs_all.iter_mut().enumerate() {
        for xs in x.iter_mut() {
            fft.process(xs);
        }
        list.for_each(true, |t| {
            let idx = t.index;
            let bin = x[t.stage as usize - 1][idx.rem_euclid(m as i64) as usize] / m as f64;
            let c = bin * Complex64::from_polar(1.0, -TAU * idx as f64 * f0 * t_first);
            let mut line = t.line(c, f0);
            line.sensor = j as u8;
            lines.push(line);
        });
    }
    // Each sensor reads both stages' signals at each line's frequency (the record's bin).
    crate::spectrum::read_sensor(&mut lines, f0, |j, idx| {
        let shift = Complex64::from_polar(1.0, -TAU * idx as f64 * f0 * t_first);
        xs_all[usize::from(j)]
            .iter()
            .map(|xs| xs[idx.rem_euclid(m as i64) as usize] / m as f64 * shift)
            .sum()
    });
    let ring = record_ring.then(|| RingRecord {
        base_hz: 1.0 / (steps as f64 * p.dt),
        dt: p.dt,
        carrier_hz: d.stages.iter().map(|s| s.carrier_hz).collect(),
        values: ring_values,
    });
    let outcome = Outcome {
        lines,
        steps: nm.stats.steps,
        capacitance_fallbacks: nm.stats.capacitance_fallbacks,
        dof: n,
        plan: p,
        series,
    };
    Ok((outcome, ring))
}
