//! The sensor reading of a job's lines: what the sensor measures at each line's frequency.
//!
//! A row of the table is one origin's contribution (its stage and orders). A sensor does not
//! see origins: at a frequency it reads the complex sum of every term of the signal there,
//! both stages and every label, including terms the output range does not list (window
//! orders beyond `+-Q`, mesh harmonics beyond `K` in the lumped model's ring forces). Each
//! model knows that sum at any frequency (the phenomenological closed forms, the harmonic
//! balance's bin reading, Newmark's FFT bin); [`read_sensor`] asks it once per frequency
//! that rows share and writes it into every such row, with the number of rows there.
//!
//! Rows meet when their frequencies are the same multiple of the grid's base `f0` (every
//! line frequency is one, [`super::FrequencyGrid`]); a table reader matching frequencies to
//! a relative 1e-9 groups the same rows.

use super::grid::phase_of;
use super::line::Line;
use rustfft::num_complex::Complex64;

/// Fills the sensor reading of `lines` (the rows of one job and model): for every sensor and
/// frequency `index f0` that rows share, `measure(sensor, index)` is the two-sided complex
/// coefficient of the sensor signal at `+index f0`; each such row gets the single-sided
/// amplitude `2 |c|`, its phase, and `shared`, the number of rows there. The rows keep their
/// order.
pub fn read_sensor(lines: &mut [Line], f0: f64, mut measure: impl FnMut(u8, i64) -> Complex64) {
    let mut order: Vec<(u8, i64, usize)> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| (l.sensor, index_of(l.freq_hz, f0), i))
        .collect();
    order.sort_unstable();
    let mut start = 0;
    while start < order.len() {
        let (sensor, index, _) = order[start];
        let end = start
            + order[start..]
                .iter()
                .take_while(|&&(s, x, _)| s == sensor && x == index)
                .count();
        let c = measure(sensor, index);
        let (amplitude, phase) = (2.0 * c.norm(), phase_of(c));
        let shared = u16::try_from(end - start).unwrap_or(u16::MAX);
        for &(_, _, i) in &order[start..end] {
            let l = &mut lines[i];
            l.sensor_amplitude = amplitude;
            l.sensor_phase_rad = phase;
            l.shared = shared;
        }
        start = end;
    }
}

/// [`read_sensor`] with the sum of the rows themselves as the measurement: for a model whose
/// rows are every term it has (each row one term, nothing outside the listed orders).
pub fn sum_rows(lines: &mut [Line], f0: f64) {
    let mut sums: Vec<(u8, i64, Complex64)> = Vec::new();
    for l in lines.iter() {
        let key = (l.sensor, index_of(l.freq_hz, f0));
        let c = 0.5 * Complex64::from_polar(l.amplitude, l.phase_rad);
        match sums.iter_mut().find(|(s, x, _)| (*s, *x) == key) {
            Some(entry) => entry.2 += c,
            None => sums.push((key.0, key.1, c)),
        }
    }
    read_sensor(lines, f0, |s, x| {
        sums.iter()
            .find(|&&(a, b, _)| (a, b) == (s, x))
            .map_or(Complex64::new(0.0, 0.0), |e| e.2)
    });
}

/// The frequency index of a line at `freq_hz` on a grid of base `f0`.
fn index_of(freq_hz: f64, f0: f64) -> i64 {
    (freq_hz / f0).round() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(stage: u8, k: i32, freq_hz: f64, amplitude: f64, phase_rad: f64) -> Line {
        Line {
            stage,
            k,
            freq_hz,
            amplitude,
            phase_rad,
            phasing: 1.0,
            ..Default::default()
        }
        .alone()
    }

    /// Two rows on one frequency read the complex sum of both (a closed form: equal
    /// amplitudes a quarter turn apart sum to `sqrt 2` times one at the mean phase); a row
    /// alone reads itself; another sensor's row on the same frequency is not summed.
    #[test]
    fn rows_on_one_frequency_read_their_sum() {
        let f0 = 0.5;
        let mut rows = vec![
            line(1, 1, 10.0, 2.0, 0.0),
            line(2, 3, 10.0, 2.0, std::f64::consts::FRAC_PI_2),
            line(1, 2, 20.5, 1.0, 0.3),
            Line {
                sensor: 1,
                ..line(1, 1, 10.0, 5.0, 1.0)
            },
        ];
        sum_rows(&mut rows, f0);
        let s = 2.0 * 2f64.sqrt();
        for r in &rows[..2] {
            assert!((r.sensor_amplitude - s).abs() < 1e-12, "{r:?}");
            assert!((r.sensor_phase_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
            assert_eq!(r.shared, 2);
        }
        assert_eq!((rows[2].sensor_amplitude, rows[2].shared), (1.0, 1));
        assert!((rows[2].sensor_phase_rad - 0.3).abs() < 1e-15);
        assert_eq!((rows[3].sensor_amplitude, rows[3].shared), (5.0, 1));
        // Opposite phases cancel.
        let mut pair = vec![
            line(1, 1, 3.0, 1.0, 0.2),
            line(2, 1, 3.0, 1.0, 0.2 - std::f64::consts::PI),
        ];
        sum_rows(&mut pair, f0);
        assert!(pair[0].sensor_amplitude < 1e-15);
    }

    /// The measurement is asked once per sensor and frequency, with the frequency's index.
    #[test]
    fn the_measurement_is_asked_once_per_shared_frequency() {
        let mut rows = vec![
            line(1, 1, 3.0, 1.0, 0.0),
            line(1, 2, 1.5, 1.0, 0.0),
            line(2, 1, 3.0, 1.0, 0.0),
        ];
        let mut asked = Vec::new();
        read_sensor(&mut rows, 0.25, |s, x| {
            asked.push((s, x));
            Complex64::new(x as f64, 0.0)
        });
        asked.sort_unstable();
        assert_eq!(asked, vec![(0, 6), (0, 12)]);
        assert_eq!((rows[0].sensor_amplitude, rows[0].shared), (24.0, 2));
        assert_eq!((rows[1].sensor_amplitude, rows[1].shared), (12.0, 1));
    }
}
