//! The "fixed" path's shared pieces: which direction a sensor fixed to the housing reads
//! ([`Direction`]), where it sits per stage ([`FixedStage`]), and the quasi-static rigid ring
//! the phenomenological model reads it through ([`QuasiStaticRing`]; docs/models/sensor.md).
//!
//! The lumped model's fixed path (the ring body's own motion carried into the inertial
//! frame) is `crate::lumped::fixed`.

use crate::gearbox::{Design, StageDesign};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// Which component of the ring's motion a fixed sensor reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Along the outward radius through the sensor.
    Radial,
    /// Along the ring's circumference at the sensor, counter-clockwise seen from `+z` (the
    /// ring's positive rotation; the carrier turns the other way).
    Tangential,
}

/// One stage's fixed sensor: where it sits and how much of it the reading takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedStage {
    /// The angle planet 1 turns through (in the carrier's direction) to reach the sensor after
    /// `t = 0`, rad: the stage's `sensor_angle_rad` plus the sensor's own angle.
    pub angle_rad: f64,
    /// A gain on the stage's reading (1: the model's own unit).
    pub gain: f64,
}

impl FixedStage {
    /// Every stage of a design at its own `sensor_angle_deg`, gain 1.
    pub fn of(d: &Design) -> Vec<FixedStage> {
        d.stages
            .iter()
            .map(|s| FixedStage {
                angle_rad: s.sensor_angle_rad,
                gain: 1.0,
            })
            .collect()
    }
}

/// The quasi-static rigid ring seen by a fixed sensor: the ring on its bearings (radial
/// `k_r`, torsional `k_t`, base-circle N/m) deflected by the planets' ring-mesh forces, with
/// no inertia. A planet `u` carrier turns past the sensor (the window's argument) pushes the
/// ring along `e_t(phi - alpha_t)` at its inertial angle `phi = -2 pi u` (the transverse line
/// of action of the ring mesh, `alpha_t` the transverse pressure angle), so per unit force
/// (in units of `cos(beta_b) / k_r`) the ring moves at the sensor by the gain
///
/// - radial: `g(u) = sin(2 pi u + alpha_t)`, harmonics `+-1` only;
/// - tangential: `g(u) = cos(2 pi u + alpha_t) + k_r / k_t` (the translation's share and the
///   torque's, which every planet exerts wherever it is), harmonics `0, +-1`.
///
/// Its Fourier coefficients `a_q` (`g(u) = sum_q a_q e^{j 2 pi q u}`) are complex (the gain is
/// not even in `u`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticRing {
    /// `a_-1, a_0, a_+1`.
    pub a: [Complex64; 3],
}

impl QuasiStaticRing {
    /// The gain of a stage's ring read in `direction`.
    pub fn of(s: &StageDesign, direction: Direction) -> QuasiStaticRing {
        let alpha = s.geometry.pressure_rad;
        let e = Complex64::from_polar(0.5, alpha);
        let j = Complex64::new(0.0, 1.0);
        let a = match direction {
            // sin x = (e^{jx} - e^{-jx}) / 2j.
            Direction::Radial => [e.conj() * j, Complex64::new(0.0, 0.0), -e * j],
            Direction::Tangential => {
                let kappa = if s.ring.k_torsion > 0.0 {
                    s.ring.k_radial / s.ring.k_torsion
                } else {
                    0.0
                };
                [e.conj(), Complex64::new(kappa, 0.0), e]
            }
        };
        QuasiStaticRing { a }
    }

    /// `a_q` (zero for `|q| > 1`).
    pub fn alpha(&self, q: i64) -> Complex64 {
        match q {
            -1..=1 => self.a[(q + 1) as usize],
            _ => Complex64::new(0.0, 0.0),
        }
    }

    /// `g(u)` from its coefficients.
    pub fn value(&self, u: f64) -> f64 {
        (-1..=1)
            .map(|q| (self.alpha(q) * Complex64::from_polar(1.0, TAU * q as f64 * u)).re)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coefficients are those of the stated gains: `g(u)` from them equals
    /// `sin(2 pi u + alpha_t)` and `cos(2 pi u + alpha_t) + k_r / k_t` pointwise, and a
    /// numerical integral of the closed form over one turn gives back `a_q` (zero beyond 1).
    #[test]
    fn the_gain_is_its_closed_form() {
        let d = crate::gearbox::load(
            &crate::gearbox::Source::Preset("feki2017-case1".into()),
            &[],
        )
        .unwrap();
        let s = &d.stages[0];
        let alpha = s.geometry.pressure_rad;
        let kappa = s.ring.k_radial / s.ring.k_torsion;
        eprintln!("case 1 stage 1: k_r / k_t = {kappa:.4}");
        for (direction, closed) in [
            (
                Direction::Radial,
                Box::new(move |u: f64| (TAU * u + alpha).sin()) as Box<dyn Fn(f64) -> f64>,
            ),
            (
                Direction::Tangential,
                Box::new(move |u: f64| (TAU * u + alpha).cos() + kappa),
            ),
        ] {
            let g = QuasiStaticRing::of(s, direction);
            let n = 4096;
            for q in -3i64..=3 {
                let c: Complex64 = (0..n)
                    .map(|i| {
                        let u = i as f64 / n as f64;
                        closed(u) * Complex64::from_polar(1.0, -TAU * q as f64 * u)
                    })
                    .sum::<Complex64>()
                    / n as f64;
                assert!(
                    (c - g.alpha(q)).norm() < 1e-12,
                    "{direction:?} q {q}: {c} vs {}",
                    g.alpha(q)
                );
            }
            for i in 0..50 {
                let u = 0.021 * i as f64 - 0.3;
                assert!((g.value(u) - closed(u)).abs() < 1e-12);
            }
        }
    }
}
