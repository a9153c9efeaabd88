//! The fixed transfer path from a Newmark record of the rings' motion ([`RingRecord`]): each
//! sample carried into the inertial frame ([`crate::lumped::fixed::inertial_sample`]), the
//! one-period record's FFT differentiated twice exactly (`-(2 pi f)^2` per bin), and the bins
//! of the lines read ([`fixed_lines`]) or transformed back ([`fixed_series`]).

use super::job::{RingRecord, SensorSeries};
use crate::gearbox::Design;
use crate::lumped::fixed::{acceleration, inertial_sample, Direction, FixedStage};
use crate::spectrum::{Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// Per stage, the FFT over the record of its ring's inertial displacement at its sensor
/// (divided by the sample count: the two-sided coefficients of `e^{j 2 pi n f0 t}`).
fn spectra(rec: &RingRecord, stages: &[FixedStage], direction: Direction) -> Vec<Vec<Complex64>> {
    let m = rec.values.first().map_or(0, |v| v[0].len());
    let fft = FftPlanner::new().plan_fft_forward(m.max(1));
    rec.values
        .iter()
        .enumerate()
        .map(|(s, [u, v, rho])| {
            let sensor = stages[s];
            let mut x: Vec<Complex64> = (0..m)
                .map(|n| {
                    let t = n as f64 * rec.dt;
                    let y = inertial_sample(
                        u[n],
                        v[n],
                        rho[n],
                        t,
                        rec.carrier_hz[s],
                        sensor.angle_rad,
                        direction,
                    );
                    Complex64::new(y, 0.0)
                })
                .collect();
            if m > 0 {
                fft.process(&mut x);
            }
            let scale = sensor.gain / m.max(1) as f64;
            x.iter_mut().for_each(|c| *c *= scale);
            x
        })
        .collect()
}

/// The fixed path's lines from a Newmark record: the acceleration (m/s^2, times each stage's
/// [`FixedStage::gain`]) of stage `S`'s ring at its sensor `stages[S - 1]`, in `direction`,
/// on every line of [`LineList::lumped`] (the window path's rows, in its order), each read
/// from the FFT bin of its frequency in its own stage's record (every term at that frequency,
/// as [`crate::lumped::harmonic::Reading::Bin`]).
pub fn fixed_lines(
    d: &Design,
    range: &OutputRange,
    rec: &RingRecord,
    stages: &[FixedStage],
    direction: Direction,
) -> Vec<Line> {
    let x = spectra(rec, stages, direction);
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let m = x.first().map_or(1, Vec::len).max(1) as i64;
    let mut lines = Vec::with_capacity(range.lumped_line_count(d.stages.len()));
    list.for_each(true, |t| {
        let bin = x[t.stage as usize - 1][t.index.rem_euclid(m) as usize];
        lines.push(t.line(acceleration(bin, t.index as f64 * f0), f0));
    });
    lines
}

/// The fixed path's time signal from a Newmark record: the sum over stages of each ring's
/// acceleration at its sensor (m/s^2, times each stage's [`FixedStage::gain`]) at the record's
/// instants, by the exact second derivative of the record's trigonometric interpolant (each
/// bin times `-(2 pi f)^2`, `f` its signed frequency), read at any time as a
/// [`SensorSeries`].
pub fn fixed_series(rec: &RingRecord, stages: &[FixedStage], direction: Direction) -> SensorSeries {
    let x = spectra(rec, stages, direction);
    let m = x.first().map_or(0, Vec::len);
    let mut sum = vec![Complex64::new(0.0, 0.0); m];
    for xs in &x {
        for (b, (s, c)) in sum.iter_mut().zip(xs).enumerate() {
            let n = if b <= m / 2 {
                b as i64
            } else {
                b as i64 - m as i64
            };
            *s += acceleration(*c, n as f64 * rec.base_hz);
        }
    }
    if m > 0 {
        FftPlanner::new().plan_fft_inverse(m).process(&mut sum);
    }
    SensorSeries {
        base_hz: rec.base_hz,
        dt: rec.dt,
        values: sum.iter().map(|c| c.re).collect(),
    }
}
