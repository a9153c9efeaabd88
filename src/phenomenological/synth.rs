//! Time-domain synthesis of the phenomenological signal (paper eqs. 18-20) and its spectrum.
//!
//! The signal is sampled over exactly one period `1 / f0` of the sensor signal
//! ([`crate::spectrum::FrequencyGrid`]), so every line falls on an FFT bin: bin `m` of the FFT divided by
//! the sample count is the two-sided coefficient at `m f0`. Sample phases are reduced with
//! integer arithmetic (`fp / f0` and `fc / f0` are integers), so long records lose no
//! precision. The window is evaluated in the time domain (a Hann lobe), so the check against
//! [`super::Model::coefficient_at`] tests the closed-form coefficients, the planet delays and
//! the phase conventions independently.
//!
//! The window's spectrum decays as `q^-3`; the sample rate is chosen so that carrier
//! sidebands up to [`SynthesisSettings::alias_sidebands`] are below the Nyquist frequency,
//! which puts the aliasing error near `1e-12` of the strongest line for the default.
//!
//! A tooth fault multiplies each planet's term by `1 - d D_i(t)`, its dips evaluated in the
//! time domain ([`crate::gearbox::FaultDesign::dips_at`]) over the period the fault
//! frequency lengthens ([`crate::spectrum::FrequencyGrid::with_faults`]).

use super::model::{Model, SynthStage};
use crate::sensor::TransferPath;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// Settings of the synthesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SynthesisSettings {
    /// Carrier sideband order resolved without aliasing.
    pub alias_sidebands: i64,
}

impl Default for SynthesisSettings {
    fn default() -> Self {
        SynthesisSettings {
            alias_sidebands: 8192,
        }
    }
}

/// A sampled sensor signal over one period.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// Samples at `t_n = n / (M f0)`.
    pub samples: Vec<f64>,
    /// `f0`, Hz.
    pub base_hz: f64,
}

fn frac(x: f64) -> f64 {
    x - x.floor()
}

/// Samples the signal of the first sensor of `model` over one period `1 / f0`.
pub fn synthesize(model: &Model, settings: &SynthesisSettings) -> Synthesis {
    synthesize_sensor(model, 0, settings)
}

/// Samples the signal of sensor `sensor` of `model` over one period `1 / f0`.
pub fn synthesize_sensor(model: &Model, sensor: usize, settings: &SynthesisSettings) -> Synthesis {
    let stages = model.synthesis_view(sensor);
    let k_max = model.range().harmonics as i64;
    let top = stages
        .iter()
        .map(|s| {
            (k_max * s.zr + settings.alias_sidebands) * s.carrier_units
                + s.g.len() as i64 * s.mod_mesh_units
        })
        .max()
        .unwrap_or(1);
    let m = ((2 * top + 2) as usize).next_power_of_two();
    let mut samples = vec![0.0; m];
    for s in &stages {
        add_stage(s, m as i64, &mut samples);
    }
    Synthesis {
        samples,
        base_hz: model.grid().base_hz,
    }
}

fn harmonic_sum(coeffs: &[Complex64], turns: f64) -> f64 {
    coeffs
        .iter()
        .enumerate()
        .map(|(h, c)| {
            let a = TAU * frac((h + 1) as f64 * turns);
            2.0 * (c.re * a.cos() - c.im * a.sin())
        })
        .sum()
}

/// Where a stage is at one sample: carrier and mesh phases (turns), the modulating mesh's
/// phase, and the mesh position `fm t` in mesh periods (for the fault's dips; only its value
/// modulo the dips' period matters).
struct Phase {
    carrier: f64,
    mesh: f64,
    modm: f64,
    mesh_periods: f64,
}

/// The stage's signal at one sample: every planet's window, mesh vibration, intermodulation
/// and fault factor (the time-domain definition both [`synthesize`] and [`sample`] use).
fn stage_value(s: &SynthStage<'_>, p: &Phase) -> f64 {
    let Some(path) = s.path else {
        return 0.0;
    };
    let theta_turns = s.theta1 / TAU;
    let mut x = 0.0;
    for i in 0..s.spacing_deg.len() {
        let psi = s.spacing_deg[i] / 360.0;
        let a = path.value(p.carrier - theta_turns - psi);
        if a == 0.0 {
            continue;
        }
        let v = harmonic_sum(
            s.beta,
            frac(p.mesh - (s.zr as f64 * s.spacing_deg[i] / 360.0)),
        );
        let u = if s.g.is_empty() {
            1.0
        } else {
            1.0 + harmonic_sum(
                s.g,
                frac(p.modm - (s.mod_zr as f64 * s.mod_spacing_deg[i] / 360.0)),
            )
        };
        let fault = s
            .fault
            .map_or(1.0, |f| 1.0 - f.depth * f.dips_at(i, p.mesh_periods));
        x += s.weights[i] * a * v * u * fault;
    }
    if s.gain == 1.0 {
        x
    } else {
        x * s.gain
    }
}

fn add_stage(s: &SynthStage<'_>, m: i64, out: &mut [f64]) {
    let mesh_units = s.zr * s.carrier_units;
    // The dips repeat every `Z` mesh periods: the mesh position is reduced modulo `Z` in
    // integers too.
    let z = s.fault.map_or(1, |f| i64::from(f.teeth));
    for (n, x) in out.iter_mut().enumerate() {
        let n = n as i64;
        let phase = Phase {
            carrier: ((s.carrier_units * n) % m) as f64 / m as f64,
            mesh: ((mesh_units * n) % m) as f64 / m as f64,
            modm: ((s.mod_mesh_units * n) % m) as f64 / m as f64,
            mesh_periods: ((mesh_units * n) % (z * m)) as f64 / m as f64,
        };
        *x += stage_value(s, &phase);
    }
}

/// The sensor signal of `model` at `t_n = n / rate_hz`, `n = 0..count`: the time-domain
/// definition of [`synthesize`] (windows, mesh vibrations, intermodulation and tooth-fault
/// dips evaluated in time) at any sample rate and length, not only over one period. Phases
/// are reduced from `n (f / rate)` in double precision: about `1e-16 n` turns of phase error,
/// `1e-8` at 1e8 samples.
pub fn sample(model: &Model, rate_hz: f64, count: usize) -> Vec<f64> {
    sample_sensor(model, 0, rate_hz, count)
}

/// [`sample`] for sensor `sensor` of the model.
pub fn sample_sensor(model: &Model, sensor: usize, rate_hz: f64, count: usize) -> Vec<f64> {
    let stages = model.synthesis_view(sensor);
    let f0 = model.grid().base_hz;
    let mut out = vec![0.0; count];
    for s in &stages {
        let carrier_step = s.carrier_units as f64 * f0 / rate_hz;
        let mesh_step = (s.zr * s.carrier_units) as f64 * f0 / rate_hz;
        let mod_step = s.mod_mesh_units as f64 * f0 / rate_hz;
        for (n, x) in out.iter_mut().enumerate() {
            let n = n as f64;
            let mesh_periods = n * mesh_step;
            let phase = Phase {
                carrier: frac(n * carrier_step),
                mesh: frac(mesh_periods),
                modm: frac(n * mod_step),
                mesh_periods,
            };
            *x += stage_value(s, &phase);
        }
    }
    out
}

/// The two-sided Fourier coefficients of a synthesized period (`FFT / M`).
pub fn fft_coefficients(samples: &[f64]) -> Vec<Complex64> {
    let m = samples.len();
    let mut buf: Vec<Complex64> = samples.iter().map(|&x| Complex64::new(x, 0.0)).collect();
    let fft = FftPlanner::new().plan_fft_forward(m);
    fft.process(&mut buf);
    let scale = 1.0 / m as f64;
    buf.iter_mut().for_each(|c| *c *= scale);
    buf
}

/// The line estimator: the two-sided coefficient at `index * f0` read from the FFT bins
/// (negative indices read the conjugate bin).
pub fn estimate_line(coeffs: &[Complex64], index: i64) -> Complex64 {
    let m = coeffs.len() as i64;
    let i = index.rem_euclid(m) as usize;
    coeffs[i]
}
