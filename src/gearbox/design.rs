//! A validated gearbox: typed values, SI units, derived kinematics.

use super::fault::FaultDesign;
use super::geometry::StageGeometry;
use super::model::{
    AssemblyPolicy, Body, BodySource, Coupling, LumpedSettings, PhenomenologicalSettings,
    SensorSettings, Tolerances,
};
use crate::group::Classification;

/// The mesh vibration `v(t)` of a stage (paper eq. 24).
#[derive(Debug, Clone, PartialEq)]
pub enum MeshVibration {
    /// The relative fluctuation of the helical mesh stiffness, `k(tau)/k_mean - 1`
    /// ([`crate::mesh::HelicalMesh`]).
    Waveform,
    /// Explicit harmonics `k = 1..`: single-sided amplitude and phase (rad).
    Explicit(Vec<(f64, f64)>),
}

/// One validated stage.
#[derive(Debug, Clone, PartialEq)]
pub struct StageDesign {
    /// 1 or 2.
    pub index: u8,
    /// Sun teeth `Zs`.
    pub sun_teeth: u32,
    /// Planet teeth `Zp`.
    pub planet_teeth: u32,
    /// Ring teeth `Zr`.
    pub ring_teeth: u32,
    /// Planet angles, degrees, `psi_1 = 0`.
    pub spacing_deg: Vec<f64>,
    /// Planet load shares `W_i`.
    pub load_share: Vec<f64>,
    /// Mean sun-planet mesh stiffness, N/m.
    pub sun_mesh_stiffness: f64,
    /// Mean ring-planet mesh stiffness, N/m.
    pub ring_mesh_stiffness: f64,
    /// Transverse pressure angle `alpha_t`, rad.
    pub pressure_rad: f64,
    /// Reference helix angle `beta`, rad.
    pub helix_rad: f64,
    /// Radii, base helix angle and overlap ratio from the module and face width.
    pub geometry: StageGeometry,
    /// Profile contact ratio.
    pub profile_contact_ratio: f64,
    /// Overlap contact ratio in effect: the explicit `overlap_ratio`, or the one the face width
    /// gives (`geometry.overlap_ratio()`).
    pub overlap_ratio: f64,
    /// Ring mesh lag behind the sun mesh of planet 1, mesh periods in `[0, 1)`.
    pub sun_ring_phase: f64,
    /// Angle of planet 1 from the sensor at `t = 0`, rad.
    pub sensor_angle_rad: f64,
    /// Hann window width in units of `Tc / N`.
    pub window_factor: f64,
    /// Gain of everything the stage contributes to the sensors.
    pub sensor_gain: f64,
    /// The mesh vibration.
    pub mesh_vibration: MeshVibration,
    /// Where the bodies' masses and inertias came from (`stageS.bodies`).
    pub body_source: BodySource,
    /// The carrier's mass, inertias and bearing (lumped model).
    pub carrier: Body,
    /// The ring's mass, inertias and supports (lumped model).
    pub ring: Body,
    /// The sun's mass, inertias and bearing (lumped model).
    pub sun: Body,
    /// Every planet's mass, inertias and pin bearing (lumped model).
    pub planet: Body,
    /// Sun rotation frequency, Hz.
    pub sun_hz: f64,
    /// Carrier rotation frequency `fc = fs Zs / (Zs + Zr)`, Hz.
    pub carrier_hz: f64,
    /// Mesh frequency `fp = Zr fc`, Hz.
    pub mesh_hz: f64,
    /// The A/B/C/D group of the stage.
    pub classification: Classification,
    /// The stage's tooth fault (`None`: healthy, or a fault of depth 0).
    pub fault: Option<FaultDesign>,
}

impl StageDesign {
    /// Planet count `N`.
    pub fn planets(&self) -> usize {
        self.spacing_deg.len()
    }

    /// Planet angle `psi_n / 2 pi` in turns.
    pub fn spacing_turns(&self, n: usize) -> f64 {
        self.spacing_deg[n] / 360.0
    }

    /// Carrier period `Tc`, s.
    pub fn carrier_period_s(&self) -> f64 {
        1.0 / self.carrier_hz
    }
}

/// A validated gearbox.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name for reports.
    pub name: String,
    /// Input (sun 1) speed, Hz.
    pub input_speed_hz: f64,
    /// The stages, input first.
    pub stages: Vec<StageDesign>,
    /// What to do with designs whose planets cannot be mounted.
    pub assembly: AssemblyPolicy,
    /// Tolerances of the A/B/C/D classification and of the mounting check.
    pub tolerances: Tolerances,
    /// Phenomenological-model settings.
    pub phenomenological: PhenomenologicalSettings,
    /// Springs between carrier 1 and sun 2.
    pub coupling: Coupling,
    /// Lumped-parameter-model settings.
    pub lumped: LumpedSettings,
    /// The sensors: transfer path and angles.
    pub sensor: SensorSettings,
    /// Assembly and geometry problems found (empty when the design can be built).
    pub problems: Vec<String>,
}

/// A design that cannot be built under the `require` assembly policy.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("infeasible design: {}", .reasons.join("; "))]
pub struct Infeasible {
    /// Every reason, one sentence each.
    pub reasons: Vec<String>,
}

impl Design {
    /// How many sensors the design has (`sensor.angles_deg`, at least 1).
    pub fn sensors(&self) -> usize {
        self.sensor.angles_deg.len().max(1)
    }

    /// Whether a stage has a tooth fault in effect (the lumped model then runs by Newmark).
    pub fn has_fault(&self) -> bool {
        self.stages.iter().any(|s| s.fault.is_some())
    }

    /// Applies the assembly policy: `Err` for an infeasible design under `require`, otherwise
    /// the warnings to report (empty under `ignore`).
    pub fn feasibility(&self) -> Result<Vec<String>, Infeasible> {
        match self.assembly {
            AssemblyPolicy::Require if !self.problems.is_empty() => Err(Infeasible {
                reasons: self.problems.clone(),
            }),
            AssemblyPolicy::Ignore => Ok(Vec::new()),
            _ => Ok(self.problems.clone()),
        }
    }
}
