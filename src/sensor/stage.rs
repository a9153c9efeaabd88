//! One stage's transfer path with its planets ([`StagePath`]) and the design's
//! ([`SensorPath`]).
//!
//! Planet `i` of a stage passes the sensor when the carrier has turned `theta_i = theta_s +
//! psi_i` (in turns: the sensor angle `theta_s` of the stage's planet 1 at `t = 0`, and the
//! planet's spacing angle `psi_i`). The sensor reads `sum_i W_i a(fc t - theta_i) F_i(t)`:
//! the load share `W_i` of the planet, the path's gain `a` and the planet's ring force `F_i`.
//! Its Fourier factors are `W_i alpha_q e^{-j 2 pi q theta_i}` ([`StagePath::factor`]).

use super::hann::HannWindow;
use super::path::{Path, TransferPath};
use crate::gearbox::{Design, StageDesign};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// One stage's transfer path, read with its planets.
#[derive(Debug, Clone, Copy)]
pub struct StagePath<'d> {
    stage: &'d StageDesign,
    path: Path,
}

impl<'d> StagePath<'d> {
    /// The path of stage `stage`: today the Hann lobe of width `window_factor Tc / N`.
    pub fn of(stage: &'d StageDesign) -> Self {
        StagePath {
            stage,
            path: Path::Hann(HannWindow::of_stage(stage)),
        }
    }

    /// The transfer path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Planets of the stage.
    pub fn planets(&self) -> usize {
        self.stage.spacing_deg.len()
    }

    /// Load share `W_i` of planet `i`.
    pub fn weight(&self, i: usize) -> f64 {
        self.stage.load_share[i]
    }

    /// The phase reference: the sensor angle of planet 1 at `t = 0`, rad.
    pub fn sensor_rad(&self) -> f64 {
        self.stage.sensor_angle_rad
    }

    /// `theta_i`, turns: the carrier angle at which planet `i` passes the sensor.
    pub fn theta(&self, i: usize) -> f64 {
        self.stage.sensor_angle_rad / TAU + self.stage.spacing_deg[i] / 360.0
    }

    /// Planet `i`'s carrier phase past the sensor, turns, when the carrier has turned
    /// `carrier_turns` since `t = 0`.
    pub fn carrier_phase(&self, i: usize, carrier_turns: f64) -> f64 {
        carrier_turns - self.stage.sensor_angle_rad / TAU - self.stage.spacing_deg[i] / 360.0
    }

    /// The path's gain for planet `i` at time `t`, s.
    pub fn gain(&self, i: usize, t: f64) -> f64 {
        self.path
            .value(self.carrier_phase(i, self.stage.carrier_hz * t))
    }

    /// The path's Fourier coefficient `alpha_q`.
    pub fn alpha(&self, q: i64) -> f64 {
        self.path.alpha(q)
    }

    /// Planet `i`'s Fourier factor at path order `q`, `W_i alpha_q e^{-j 2 pi q theta_i}`;
    /// `None` where the path has no such order (`alpha_q = 0`).
    pub fn factor(&self, i: usize, q: i64) -> Option<Complex64> {
        let a = self.alpha(q);
        if a == 0.0 {
            return None;
        }
        let ph = -TAU * (q as f64 * self.theta(i)).rem_euclid(1.0);
        Some(self.weight(i) * a * Complex64::from_polar(1.0, ph))
    }
}

/// Every stage's transfer path, in stage order.
#[derive(Debug, Clone)]
pub struct SensorPath<'d> {
    /// Per stage.
    pub stages: Vec<StagePath<'d>>,
}

impl<'d> SensorPath<'d> {
    /// The paths of a design.
    pub fn of(d: &'d Design) -> Self {
        SensorPath {
            stages: d.stages.iter().map(StagePath::of).collect(),
        }
    }
}
