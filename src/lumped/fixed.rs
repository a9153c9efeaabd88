//! The "fixed" transfer path: the ring body's acceleration at a sensor fixed to the housing,
//! in the inertial frame (docs/models/sensor.md has the derivation).
//!
//! The lumped model is written in each stage's carrier frame: the ring's translation
//! `(u, v)` is along the carrier axes, its rotation `rho_z` a base-circle displacement
//! (`rho_z = R_b phi`, `R_b` the ring's base radius, `phi` counter-clockwise about `+z`; a
//! small rotation is the same angle in every frame about `z`). The carrier turns clockwise
//! (seen from `+z`, [`super::assembly`]), so with the sensor on the inertial `x` axis and
//! `theta` the angle planet 1 turns through to reach it after `t = 0` (the convention of
//! `stageS.sensor_angle_deg`), the carrier's `x` axis is at `chi(t) = theta - 2 pi fc t`
//! counter-clockwise from the sensor. With `z = u + j v` the ring's rigid displacement at the
//! sensor (the ring point on the inertial `x` axis, on the ring's mid-plane, at the ring's
//! base radius) is
//!
//! - radial (outward): `Re[z e^{j chi}] = u cos chi - v sin chi`;
//! - tangential (counter-clockwise, `+e_theta`): `Im[z e^{j chi}] + rho_z = u sin chi + v cos
//!   chi + rho_z`.
//!
//! A carrier-frame term `(U, V, P) e^{j w t}` therefore reaches the inertial frame as three
//! terms ([`inertial_terms`]): at `w - 2 pi fc` (carrier order `q = -1`) with `(U + j V)
//! e^{j theta} / 2` (radial; over `j` tangential), at `w + 2 pi fc` (`q = +1`) with
//! `(U - j V) e^{-j theta} / 2` (radial; over `-j` tangential) and, tangential only, at `w`
//! (`q = 0`) with `P`. The acceleration of a term at inertial frequency `f` is `-(2 pi f)^2`
//! times its displacement ([`acceleration`]): the second derivative in the inertial frame,
//! exactly (the frame change is kinematics, carried out in full; the dynamics keeps the
//! model's own neglect of gyroscopic and centripetal terms).
//!
//! The solvers' counterparts read their ring motion through this module:
//! [`crate::lumped::harmonic::fixed_lines`] (and `fixed_signal`) from the harmonic-balance
//! steady state, [`crate::lumped::newmark::fixed_lines`] (and `fixed_series`) from a Newmark
//! record of the ring's DOFs.

use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

pub use crate::sensor::fixed::{Direction, FixedStage};

/// The ring DOFs the fixed path reads, in the body's 6 (`u`, `v`, `rho_z`).
pub const RING_DOFS: [usize; 3] = [0, 1, 5];

/// The inertial displacement terms at the sensor of the carrier-frame ring term `(u, v, rho)`
/// (coefficients of `e^{j w t}`): `(q, c)` with `q` the carrier order the frame change adds
/// (`-1`, `0`, `+1`: the term lands at `w + 2 pi q fc`) and `c` its coefficient, for a sensor
/// at `theta` (rad, [`FixedStage::angle_rad`]).
pub fn inertial_terms(
    u: Complex64,
    v: Complex64,
    rho: Complex64,
    theta: f64,
    direction: Direction,
) -> [(i64, Complex64); 3] {
    let j = Complex64::new(0.0, 1.0);
    let forward = (u + j * v) * Complex64::from_polar(0.5, theta);
    let backward = (u - j * v) * Complex64::from_polar(0.5, -theta);
    match direction {
        Direction::Radial => [(-1, forward), (0, Complex64::new(0.0, 0.0)), (1, backward)],
        Direction::Tangential => [(-1, -j * forward), (0, rho), (1, j * backward)],
    }
}

/// The inertial displacement at the sensor at time `t` of the carrier-frame ring
/// displacement `(u, v, rho)` (real samples), for a stage of carrier frequency `fc_hz` and a
/// sensor at `theta` (rad): the per-sample form of [`inertial_terms`].
pub fn inertial_sample(
    u: f64,
    v: f64,
    rho: f64,
    t: f64,
    fc_hz: f64,
    theta: f64,
    direction: Direction,
) -> f64 {
    let turns = fc_hz * t;
    let chi = theta - TAU * (turns - turns.floor());
    let (s, c) = chi.sin_cos();
    match direction {
        Direction::Radial => u * c - v * s,
        Direction::Tangential => u * s + v * c + rho,
    }
}

/// The acceleration coefficient of a displacement coefficient `c` at frequency `f_hz`:
/// `-(2 pi f)^2 c`.
pub fn acceleration(c: Complex64, f_hz: f64) -> Complex64 {
    let w = TAU * f_hz;
    -(w * w) * c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic carrier-frame ring motion (two translation terms and a rotation term at
    /// known frequencies) sampled, carried into the inertial frame sample by sample and
    /// differentiated twice by a centred 8th-order finite difference, against the lines
    /// [`inertial_terms`] and [`acceleration`] give, summed in time.
    #[test]
    fn the_frame_change_and_the_derivative_match_a_sampled_signal() {
        let fc = 0.88;
        // (frequency Hz, U, V, P): coefficients of e^{j w t} (the real signal adds the mirror).
        let terms = [
            (
                132.0,
                Complex64::new(1e-6, 2e-7),
                Complex64::new(-3e-7, 5e-7),
                Complex64::new(4e-7, -1e-7),
            ),
            (
                18.3,
                Complex64::new(-2e-6, 1e-6),
                Complex64::new(7e-7, 0.0),
                Complex64::new(0.0, 3e-7),
            ),
        ];
        let theta = 0.7;
        let sample = |t: f64, which: usize| -> f64 {
            // which: 0 u, 1 v, 2 rho (real signals).
            terms
                .iter()
                .map(|(f, u, v, p)| {
                    let c = [u, v, p][which];
                    2.0 * (c * Complex64::from_polar(1.0, TAU * f * t)).re
                })
                .sum()
        };
        for direction in [Direction::Radial, Direction::Tangential] {
            let x = |t: f64| {
                inertial_sample(
                    sample(t, 0),
                    sample(t, 1),
                    sample(t, 2),
                    t,
                    fc,
                    theta,
                    direction,
                )
            };
            // Centred 8th-order second derivative.
            let h = 1e-5;
            let cs = [
                -1.0 / 560.0,
                8.0 / 315.0,
                -1.0 / 5.0,
                8.0 / 5.0,
                -205.0 / 72.0,
            ];
            let second = |t: f64| {
                let mut s = cs[4] * x(t);
                for (i, c) in cs[..4].iter().enumerate() {
                    let k = (4 - i) as f64;
                    s += c * (x(t + k * h) + x(t - k * h));
                }
                s / (h * h)
            };
            let mut worst: f64 = 0.0;
            let mut top: f64 = 0.0;
            for n in 0..50 {
                let t = 0.0137 * n as f64;
                let mut want = 0.0;
                for (f, u, v, p) in &terms {
                    for (q, c) in inertial_terms(*u, *v, *p, theta, direction) {
                        let fi = f + q as f64 * fc;
                        want += 2.0
                            * (acceleration(c, fi) * Complex64::from_polar(1.0, TAU * fi * t)).re;
                    }
                }
                let got = second(t);
                worst = worst.max((got - want).abs());
                top = top.max(want.abs());
            }
            eprintln!("{direction:?}: worst {:.1e} of {top:.2e} m/s^2", worst);
            assert!(worst < 1e-6 * top, "{direction:?}: {worst:e} of {top:e}");
        }
    }

    /// By hand: a ring centre fixed in the inertial frame at `X` on the sensor's radius reads
    /// in the carrier frame as `z = X e^{-j chi}`, a term at `-fc`: its inertial acceleration
    /// is zero. A static carrier-frame offset `u0` whirls at `fc` in the inertial frame: the
    /// radial displacement `u0 cos(theta - 2 pi fc t)`, acceleration `-(2 pi fc)^2` of it.
    #[test]
    fn a_fixed_offset_does_not_accelerate_and_a_carried_one_whirls() {
        let (fc, theta, x0) = (0.5, 0.3, 2e-5);
        // z(t) = X e^{-j theta} e^{+j 2 pi fc t}: u + j v has the one coefficient at +fc.
        // u = Re z, v = Im z: U = (Z + conj part) ... as coefficients of e^{j w t} at w = +fc:
        // z = Z e^{jwt} with Z = X e^{-j theta}; u = (z + z*)/2 gives U = Z/2 at +fc,
        // v = (z - z*)/(2j) gives V = Z/(2j) at +fc.
        let zc = Complex64::from_polar(x0, -theta);
        let (u, v) = (zc / 2.0, zc / Complex64::new(0.0, 2.0));
        for direction in [Direction::Radial, Direction::Tangential] {
            for (q, c) in inertial_terms(u, v, Complex64::new(0.0, 0.0), theta, direction) {
                let f = fc + q as f64 * fc;
                let a = acceleration(c, f);
                // q = -1 lands at 0 Hz (no acceleration); q = +1 has a zero coefficient.
                assert!(a.norm() < 1e-25, "{direction:?} q {q}: {a}");
                if q == -1 {
                    // The displacement itself is the fixed offset: X radially, 0 tangentially.
                    let want = if direction == Direction::Radial {
                        x0
                    } else {
                        0.0
                    };
                    assert!((2.0 * c.re - want).abs() < 1e-20, "{direction:?}: {c}");
                }
            }
        }
        // A static offset u0 (the coefficient at w = 0 is u0 itself).
        let u0 = 3e-6;
        let w = TAU * fc;
        let terms = inertial_terms(
            Complex64::new(u0, 0.0),
            Complex64::new(0.0, 0.0),
            Complex64::new(0.0, 0.0),
            theta,
            Direction::Radial,
        );
        // a(t) = -w^2 u0 cos(theta - w t) = -w^2 u0 / 2 (e^{j theta} e^{-jwt} + c.c.).
        let (q, c) = terms[0];
        assert_eq!(q, -1);
        let want = Complex64::from_polar(-w * w * u0 / 2.0, theta);
        assert!((acceleration(c, -fc) - want).norm() < 1e-18 * w * w);
    }
}
