//! A harmonic-balance steady state kept for its time signal: the ring contacts' forces on the
//! lattice summed in time through each planet's window ([`SteadyState::sensor`]).

use super::complex::{C64, ZERO};
use super::state::{ContactSolution, HbOutcome, RingModes};
use crate::gearbox::Design;
use std::f64::consts::TAU;

/// A design's steady state: its lines and the ring contacts' forces on the lattice, from
/// which [`SteadyState::sensor`] samples the sensor signal in time.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// What [`super::run`] returns.
    pub outcome: HbOutcome,
    /// The contact forces on the lattice.
    pub(super) solution: ContactSolution,
    /// The ring contacts: (stage, planet, contact).
    pub(super) ring: Vec<(usize, usize, usize)>,
    /// The lattice's base frequencies (the mesh frequencies, or `fm / Z` on an axis refined
    /// for a tooth fault).
    pub(super) base_hz: [f64; 2],
    /// What the ring bodies' motion is made from ([`super::fixed_lines`]).
    pub(super) ring_modes: RingModes,
    /// The ring bodies' motion on the lattice, made on first use by the fixed path (the same
    /// for every sensor angle and direction): `[stage][u, v, rho_z][point]`.
    pub(super) ring_motion: std::sync::OnceLock<Vec<[Vec<C64>; 3]>>,
}

impl SteadyState {
    /// The sensor signal at `t_n = n / rate_hz`, `n = 0..count`: every ring contact's dynamic
    /// force `F_m(t) = sum_(k,l) f_m,kl e^{j 2 pi (k fm1 + l fm2) t}` (`fm / Z` for `fm` on an
    /// axis refined for a tooth fault; the whole lattice, so
    /// real) seen through its planet's window and load share, summed over the planets of both
    /// stages (the static forces left out, as the Newmark record leaves them out). Its FFT
    /// over one period `1 / f0` is the lines by [`super::Reading::Bin`].
    pub fn sensor(&self, d: &Design, rate_hz: f64, count: usize) -> Vec<f64> {
        self.sensor_of(d, 0, rate_hz, count)
    }

    /// [`SteadyState::sensor`] for sensor `sensor` of the design (`0..d.sensors()`).
    pub fn sensor_of(&self, d: &Design, sensor: usize, rate_hz: f64, count: usize) -> Vec<f64> {
        let lat = &self.solution.lattice;
        let np = lat.points();
        let (kmax, lmax) = (lat.k_max() as i64, lat.l_max() as i64);
        let fm = self.base_hz;
        let paths = crate::sensor::SensorPath::of_sensor(d, sensor);
        let points: Vec<(i64, i64, usize)> = lat.iter().collect();
        let mut out = vec![0.0; count];
        let mut z1 = vec![ZERO; (2 * kmax + 1) as usize];
        let mut z2 = vec![ZERO; (2 * lmax + 1) as usize];
        let powers = |z: C64, out: &mut [C64], n: i64| {
            // z^j for j = -n..=n, from the unit phasor (|z| = 1: the inverse is the conjugate).
            out[n as usize] = C64::new(1.0, 0.0);
            for j in 1..=n as usize {
                out[n as usize + j] = out[n as usize + j - 1] * z;
                out[n as usize - j] = out[n as usize + j].conj();
            }
        };
        for (i, x) in out.iter_mut().enumerate() {
            let t = i as f64 / rate_hz;
            let turns = |f: f64| {
                let u = f * t;
                TAU * (u - u.floor())
            };
            powers(C64::from_polar(1.0, turns(fm[0])), &mut z1, kmax);
            powers(C64::from_polar(1.0, turns(fm[1])), &mut z2, lmax);
            let mut acc = 0.0;
            for &(st, planet, m) in &self.ring {
                let path = &paths.stages[st];
                let a = path.gain(planet, t);
                if a == 0.0 {
                    continue;
                }
                let f = &self.solution.f[m * np..(m + 1) * np];
                let mut force = 0.0;
                for &(k, l, p) in &points {
                    let e = z1[(k + kmax) as usize] * z2[(l + lmax) as usize];
                    force += f[p].re * e.re - f[p].im * e.im;
                }
                acc += path.weight(planet) * a * force;
            }
            *x = acc;
        }
        out
    }
}
