//! A design's sensor time signals (one channel per sensor of `sensor.angles_deg`) and its
//! tachometer channel, for `gearsweep signal` and for a
//! sweep's `signals` table (`[output] signals`).
//!
//! - The sensor channel of the phenomenological model is its time-domain signal
//!   ([`crate::phenomenological::synth::sample`]); of the lumped model, the harmonic-balance
//!   steady state summed in time ([`crate::lumped::harmonic::SteadyState::sensor`], whatever
//!   `lumped.method` says: the steady state has no transient), a tooth fault's orders
//!   included. A sweep job of a faulty design run by Newmark gives its own record instead
//!   ([`crate::lumped::newmark::SensorSeries`]: one period of the steady state after the
//!   transient, interpolated to the asked instants and repeated), and so does a fault for
//!   which Newmark is the cheaper method ([`crate::lumped::solve::newmark_is_cheaper`]) or
//!   which the harmonic balance declines ([`crate::lumped::harmonic::HbError::Fault`]).
//! - The tachometer channel is a once-per-revolution pulse of the input shaft (sun 1): 1
//!   during the first [`TACH_DUTY`] of every revolution (rising edge at `t = n / f_in`).
//! - Noise ([`add_noise`]): white Gaussian noise of variance `P / 10^(X / 10)` for an SNR of
//!   `X` dB, `P` the mean power of the noise-free samples; sample `n`'s draw depends on the
//!   seed, the job (0 outside a dataset), the model and `n` only, so a sweep's signal of a job
//!   and `gearsweep signal --dataset DIR --job ID` with the same seed are the same numbers.

use crate::gearbox::Design;
use crate::models::ModelKind;
use crate::phenomenological::{synth, Model};
use crate::spectrum::OutputRange;

/// Most samples one signal holds.
pub const MAX_SAMPLES: u64 = 50_000_000;

/// Width of the tachometer pulse, in revolutions.
pub const TACH_DUTY: f64 = 0.05;

/// The sample count of `rate_hz` over `seconds` (rounded), or why it is not one: both must be
/// positive and finite, the count from 1 to [`MAX_SAMPLES`]. The message names no field (the
/// caller does).
pub fn sample_count(rate_hz: f64, seconds: f64) -> Result<usize, String> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(format!("rate {rate_hz}: must be a positive number of Hz"));
    }
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(format!("seconds {seconds}: must be a positive number"));
    }
    let count = (rate_hz * seconds).round();
    if count < 1.0 || count > MAX_SAMPLES as f64 {
        return Err(format!(
            "rate {rate_hz} Hz x {seconds} s: {count} samples; must be from 1 to {MAX_SAMPLES}"
        ));
    }
    Ok(count as usize)
}

/// The highest frequency, Hz, of the lines a design's signal of `model` carries (the lines
/// not cancelled by the planet phasing): a rate at or below twice it aliases them.
pub fn highest_line_hz(d: &Design, range: &OutputRange, model: ModelKind) -> f64 {
    match model {
        ModelKind::Phenomenological => {
            let mut lines = Vec::new();
            Model::new(d, range).spectrum_into(false, &mut lines);
            lines.iter().fold(0.0, |t, l| t.max(l.freq_hz))
        }
        ModelKind::Lumped => {
            let list = crate::spectrum::LineList::lumped(d, range);
            let f0 = list.grid().base_hz;
            let mut top = 0.0f64;
            list.for_each(false, |t| top = top.max(t.index.unsigned_abs() as f64 * f0));
            top
        }
    }
}

/// The signals of the design's sensors (`sensor.angles_deg`, one channel per sensor in
/// sensor order) of `model` at `t_n = n / rate_hz`, `n = 0..count` (module docs); an error
/// says why the model has none (the lumped model's failure, a sensor path the model does not
/// read).
pub fn sensors(
    d: &Design,
    range: &OutputRange,
    model: ModelKind,
    rate_hz: f64,
    count: usize,
) -> Result<Vec<Vec<f64>>, String> {
    if let Some(why) = crate::sensor::route::signal_refusal(d) {
        return Err(why);
    }
    match model {
        ModelKind::Phenomenological => {
            let m = Model::new(d, range);
            Ok((0..m.sensors())
                .map(|j| synth::sample_sensor(&m, j, rate_hz, count))
                .collect())
        }
        ModelKind::Lumped => {
            let newmark = || {
                crate::lumped::newmark::run(d, range)
                    .map(|o| o.series.iter().map(|s| s.sample(rate_hz, count)).collect())
                    .map_err(|e| e.to_string())
            };
            if crate::lumped::solve::newmark_is_cheaper(d).is_some() {
                return newmark();
            }
            match crate::lumped::harmonic::steady_state(d, range) {
                Ok(st) => Ok((0..d.sensors())
                    .map(|j| st.sensor_of(d, j, rate_hz, count))
                    .collect()),
                // A fault whose orders the lattice declines: the Newmark record.
                Err(crate::lumped::harmonic::HbError::Fault { .. }) => newmark(),
                Err(e) => Err(e.to_string()),
            }
        }
    }
}

/// The tachometer channel (module docs).
pub fn tach(d: &Design, rate_hz: f64, count: usize) -> Vec<f64> {
    let f_in = d.input_speed_hz;
    (0..count)
        .map(|n| {
            let turns = n as f64 * f_in / rate_hz;
            f64::from(u8::from(turns - turns.floor() < TACH_DUTY))
        })
        .collect()
}

/// Adds white Gaussian noise at `snr_db` to `x`, the signal of sensor `sensor` (module docs;
/// each sensor draws its own noise, sensor 0 the single-sensor draw); a silent signal stays
/// silent.
pub fn add_noise(x: &mut [f64], snr_db: f64, seed: u64, job: u64, model: ModelKind, sensor: usize) {
    if x.is_empty() {
        return;
    }
    let power = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    let sd = (power / 10f64.powf(snr_db / 10.0)).sqrt();
    for (n, v) in x.iter_mut().enumerate() {
        let stream = u64::MAX - sensor as u64;
        *v += sd * crate::random::normal(seed, job, model.key() as u64, stream, n as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_counts_are_checked() {
        assert_eq!(sample_count(1000.0, 0.5), Ok(500));
        assert!(sample_count(0.0, 1.0).unwrap_err().contains("positive"));
        assert!(sample_count(1000.0, f64::NAN)
            .unwrap_err()
            .contains("seconds"));
        assert!(sample_count(1e9, 1.0).unwrap_err().contains("samples"));
        assert!(sample_count(10.0, 0.01).unwrap_err().contains("0 samples"));
    }

    #[test]
    fn noise_has_the_asked_power_and_depends_on_job_and_model() {
        let clean: Vec<f64> = (0..200_000).map(|n| (n as f64 * 0.01).sin()).collect();
        let mut a = clean.clone();
        add_noise(&mut a, 10.0, 7, 3, ModelKind::Phenomenological, 0);
        let noise: f64 = a
            .iter()
            .zip(&clean)
            .map(|(x, c)| (x - c).powi(2))
            .sum::<f64>();
        let signal: f64 = clean.iter().map(|c| c * c).sum::<f64>();
        let snr = 10.0 * (signal / noise).log10();
        assert!((snr - 10.0).abs() < 0.05, "{snr} dB");
        let mut b = clean.clone();
        add_noise(&mut b, 10.0, 7, 3, ModelKind::Phenomenological, 0);
        assert_eq!(a, b);
        let mut c = clean.clone();
        add_noise(&mut c, 10.0, 7, 4, ModelKind::Phenomenological, 0);
        assert_ne!(a, c);
        let mut e = clean;
        add_noise(&mut e, 10.0, 7, 3, ModelKind::Lumped, 0);
        assert_ne!(a, e);
    }
}
