//! One stage's transfer path with its planets, for one sensor ([`StagePath`]), and the
//! design's ([`SensorPath`]).
//!
//! Planet `i` of a stage passes sensor `j` when the carrier has turned `theta_i = theta_s +
//! psi_i` (in turns: the sensor angle `theta_s` of the stage's planet 1 at `t = 0`, that is
//! the stage's `sensor_angle_deg` plus the sensor's `sensor.angles_deg[j]`, and the planet's
//! spacing angle `psi_i`). The sensor reads `g sum_i W_i a(fc t - theta_i) F_i(t)`: the
//! stage's sensor gain `g`, the load share `W_i` of the planet, the path's gain `a` and the
//! planet's ring force `F_i`. Its Fourier factors are `g W_i alpha_q e^{-j 2 pi q theta_i}`
//! ([`StagePath::factor`]).
//!
//! `sensor.path` chooses the parts: `"window"` (the Hann lobe), `"cosine"` (the cosine
//! gain), `"fixed"` (no moving part: the ring's motion at the sensor, read by the lumped
//! model) or `"window+fixed"`. [`StagePath::has_moving`] and [`StagePath::fixed_gain`] say
//! which parts a stage's path has; a path without a moving part has `alpha_q = 0` and gain
//! 0 for every planet.

use super::cosine::CosinePath;
use super::hann::HannWindow;
use super::path::{Path, TransferPath};
use crate::gearbox::{Design, SensorPathKind, SensorSettings, StageDesign};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// One stage's transfer path to one sensor, read with its planets.
#[derive(Debug, Clone, Copy)]
pub struct StagePath<'d> {
    stage: &'d StageDesign,
    /// The part that moves with the planets.
    moving: Option<Path>,
    /// The gain of the fixed part (the stage's sensor gain included).
    fixed: Option<f64>,
    /// The stage's sensor gain.
    gain: f64,
    /// The sensor's index.
    sensor: usize,
    /// The sensor angle of planet 1 at `t = 0`, rad.
    sensor_rad: f64,
}

impl<'d> StagePath<'d> {
    /// The path of stage `stage` to sensor `sensor` of `settings` (a sensor beyond
    /// `angles_deg` sits at the stage's own sensor angle).
    pub fn new(stage: &'d StageDesign, settings: &SensorSettings, sensor: usize) -> Self {
        let kind = settings.path;
        let moving = match kind {
            SensorPathKind::Window | SensorPathKind::WindowFixed => {
                Some(Path::Hann(HannWindow::of_stage(stage)))
            }
            SensorPathKind::Cosine => Some(Path::Cosine(CosinePath {
                power: settings.cosine_power,
            })),
            SensorPathKind::Fixed => None,
        };
        let gain = stage.sensor_gain;
        let offset = settings.angles_deg.get(sensor).copied().unwrap_or(0.0);
        StagePath {
            stage,
            moving,
            fixed: kind.has_fixed().then_some(settings.fixed_gain * gain),
            gain,
            sensor,
            // Sensor 0 at offset 0 keeps the stage's angle bit for bit.
            sensor_rad: if offset == 0.0 {
                stage.sensor_angle_rad
            } else {
                stage.sensor_angle_rad + offset.to_radians()
            },
        }
    }

    /// The path of stage `stage` to the design's first sensor.
    pub fn of(d: &'d Design, stage: usize) -> Self {
        StagePath::new(&d.stages[stage], &d.sensor, 0)
    }

    /// The part of the path that moves with the planets (`None`: a fixed path only).
    pub fn path(&self) -> Option<&Path> {
        self.moving.as_ref()
    }

    /// Whether the path has a part that moves with the planets (window or cosine).
    pub fn has_moving(&self) -> bool {
        self.moving.is_some()
    }

    /// The gain of the path's fixed part (`sensor.fixed_gain` times the stage's sensor gain),
    /// `None` without one.
    pub fn fixed_gain(&self) -> Option<f64> {
        self.fixed
    }

    /// The stage's sensor gain `g` (`stageS.sensor_gain`).
    pub fn stage_gain(&self) -> f64 {
        self.gain
    }

    /// The sensor's index.
    pub fn sensor(&self) -> usize {
        self.sensor
    }

    /// Planets of the stage.
    pub fn planets(&self) -> usize {
        self.stage.spacing_deg.len()
    }

    /// Planet `i`'s weight at the sensor: its load share `W_i` times the stage's sensor gain
    /// `g` (the load share itself, bit for bit, at `g = 1`).
    pub fn weight(&self, i: usize) -> f64 {
        let w = self.stage.load_share[i];
        if self.gain == 1.0 {
            w
        } else {
            w * self.gain
        }
    }

    /// The phase reference: the sensor angle of planet 1 at `t = 0`, rad (the stage's
    /// `sensor_angle_deg` plus the sensor's angle).
    pub fn sensor_rad(&self) -> f64 {
        self.sensor_rad
    }

    /// `theta_i`, turns: the carrier angle at which planet `i` passes the sensor.
    pub fn theta(&self, i: usize) -> f64 {
        self.sensor_rad / TAU + self.stage.spacing_deg[i] / 360.0
    }

    /// Planet `i`'s carrier phase past the sensor, turns, when the carrier has turned
    /// `carrier_turns` since `t = 0`.
    pub fn carrier_phase(&self, i: usize, carrier_turns: f64) -> f64 {
        carrier_turns - self.sensor_rad / TAU - self.stage.spacing_deg[i] / 360.0
    }

    /// The moving path's gain for planet `i` at time `t`, s (0 without a moving part).
    pub fn gain(&self, i: usize, t: f64) -> f64 {
        match &self.moving {
            Some(p) => p.value(self.carrier_phase(i, self.stage.carrier_hz * t)),
            None => 0.0,
        }
    }

    /// The moving path's Fourier coefficient `alpha_q` (0 without a moving part).
    pub fn alpha(&self, q: i64) -> f64 {
        self.moving.as_ref().map_or(0.0, |p| p.alpha(q))
    }

    /// Planet `i`'s Fourier factor at path order `q`, `g W_i alpha_q e^{-j 2 pi q theta_i}`;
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

/// Every stage's transfer path to one sensor, in stage order.
#[derive(Debug, Clone)]
pub struct SensorPath<'d> {
    /// Per stage.
    pub stages: Vec<StagePath<'d>>,
}

impl<'d> SensorPath<'d> {
    /// The paths of a design to its first sensor.
    pub fn of(d: &'d Design) -> Self {
        SensorPath::of_sensor(d, 0)
    }

    /// The paths of a design to sensor `sensor` (`0..d.sensors()`).
    pub fn of_sensor(d: &'d Design, sensor: usize) -> Self {
        SensorPath {
            stages: d
                .stages
                .iter()
                .map(|s| StagePath::new(s, &d.sensor, sensor))
                .collect(),
        }
    }
}
