//! The serde description of a gearbox: what a gearbox TOML file holds.
//!
//! Field names are the parameter paths of `docs/reference/parameters.md` (`stage1.ring_teeth`, ...). Numbers are
//! kept in wide raw types (`i64`, `f64`) so that every value a user can write is read and then
//! rejected by [`crate::gearbox::validate`] with the field and value named, never by a type
//! error deep in the model.

pub use super::fault::FaultMember;
pub use crate::group::Tolerances;
use serde::{Deserialize, Serialize};

crate::choice! {
    /// What to do with a design that cannot be assembled or whose planets collide.
    #[derive(Default)]
    pub enum AssemblyPolicy {
        /// The design is infeasible: no spectrum is computed, the reason is reported.
        #[default]
        Require = "require",
        /// The design is analysed; the problems are reported as warnings.
        Warn = "warn",
        /// The design is analysed; the problems are not reported.
        Ignore = "ignore",
    }
}

crate::choice! {
    /// How planet `i` of stage 1 is paired with a stage-2 planet for the stage-2 mesh
    /// modulation of stage 1 (paper eq. 19, term `u_2(t - tau_i2')`).
    #[derive(Default)]
    pub enum IntermodPairing {
        /// `paired` when both stages have the same planet count, `common` otherwise.
        #[default]
        Auto = "auto",
        /// The paper's reading: planet `i` of stage 1 sees the stage-2 mesh vibration delayed
        /// by planet `i` of stage 2 (`tau_i2' = psi_i2 Tc2 / 2 pi`). Needs `N1 == N2`.
        Paired = "paired",
        /// The stage-2 mesh vibration reaches every stage-1 planet alike (no per-planet
        /// delay), as a shaft-borne modulation would.
        Common = "common",
    }
}

/// Settings of the phenomenological model that concern the whole gearbox.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhenomenologicalSettings {
    /// Depth `d` of the stage-2 mesh modulation of stage 1: `u_2(t) = 1 + d * v_2(t)`, where
    /// `v_2` is the stage-2 mesh vibration. 0 switches the intermodulation off.
    pub intermod_depth: f64,
    /// Which stage-2 planet delay applies to stage-1 planet `i`.
    pub intermod_pairing: IntermodPairing,
}

impl Default for PhenomenologicalSettings {
    fn default() -> Self {
        PhenomenologicalSettings {
            intermod_depth: 1.0,
            intermod_pairing: IntermodPairing::Auto,
        }
    }
}

crate::choice! {
    /// A body of a stage, as named in parameter paths (`stageS.BODY.mass_kg`).
    pub enum BodyName {
        /// The carrier.
        Carrier = "carrier",
        /// The ring.
        Ring = "ring",
        /// The sun.
        Sun = "sun",
        /// Every planet alike.
        Planet = "planet",
    }
}

crate::choice! {
    /// Where a stage's body masses and inertias come from (`stageS.bodies`).
    #[derive(Default)]
    pub enum BodySource {
        /// The `stageS.BODY.mass_kg`, `i_over_rb2_kg` and `j_over_rb2_kg` values as given (a
        /// preset's, or a file's); the default.
        #[default]
        AsGiven = "as-given",
        /// Masses and inertias of steel bodies sized by the stage's geometry (module, face
        /// width, tooth counts; [`super::bodies`]); the given bearing and support stiffnesses are
        /// kept, the given masses and inertias are ignored.
        FromGeometry = "from-geometry",
    }
}

/// A rigid body of the lumped-parameter model and its support (paper eqs. 6 and 8).
///
/// Rotations are base-circle displacements (`rho = R_b * angle`, paper eq. 1), so inertias are
/// given as `I / R_b^2` and `J / R_b^2` in kg and every stiffness is in N/m. `R_b` is the base
/// radius the stage's module gives (the carrier radius `a` for the carrier; see
/// [`super::StageGeometry`]): a torsional stiffness `K` in N m/rad is `K / R_b^2` here. For a planet the
/// translational stiffnesses are those of its bearing on the carrier pin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Diametral inertia over base radius squared `I / R_b^2`, kg.
    pub i_over_rb2_kg: f64,
    /// Polar inertia over base radius squared `J / R_b^2`, kg.
    pub j_over_rb2_kg: f64,
    /// Radial bearing stiffness (x and y), N/m.
    pub k_radial: f64,
    /// Axial bearing stiffness (z), N/m.
    pub k_axial: f64,
    /// Tilting stiffness about x and y, N/m (base-circle units).
    pub k_tilt: f64,
    /// Torsional stiffness about z, N/m (base-circle units); 0 for a free rotation.
    pub k_torsion: f64,
}

/// One planetary stage: teeth, planets, meshes and bodies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// Sun teeth `Zs`.
    pub sun_teeth: i64,
    /// Planet teeth `Zp`.
    pub planet_teeth: i64,
    /// Ring teeth `Zr`.
    pub ring_teeth: i64,
    /// Planet count `N`.
    pub planets: i64,
    /// Planet angles `psi_n` in the carrier frame, degrees, `psi_1 = 0`, strictly increasing in
    /// `[0, 360)`. Absent: equally spaced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_deg: Option<Vec<f64>>,
    /// Per-planet load shares `W_i` (any positive scale). Absent: all 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_share: Option<Vec<f64>>,
    /// Mean sun-planet mesh stiffness, N/m.
    pub sun_mesh_stiffness: f64,
    /// Mean ring-planet mesh stiffness, N/m.
    pub ring_mesh_stiffness: f64,
    /// Transverse pressure angle `alpha_t`, degrees.
    pub pressure_deg: f64,
    /// Reference (pitch-circle) helix angle `beta`, degrees (0: spur). The contact normals use
    /// the base helix angle `atan(tan(beta) cos(alpha_t))` ([`super::StageGeometry`]).
    pub helix_deg: f64,
    /// Normal module `m_n` of all three gears, mm.
    pub module_mm: f64,
    /// Face width `b` of the meshes, mm.
    pub face_width_mm: f64,
    /// Profile (transverse) contact ratio `eps_alpha` of the meshes.
    #[serde(default = "default_profile_contact_ratio")]
    pub profile_contact_ratio: f64,
    /// Overlap (face) contact ratio `eps_beta` of the meshes. Absent: from the face width,
    /// `b sin(beta) / (pi m_n)` (0 for spur gears); an explicit value overrides it (and must
    /// be 0 for a spur stage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap_ratio: Option<f64>,
    /// Sun/ring mesh phase of planet 1: the ring-planet mesh lags the sun-planet mesh by this
    /// fraction of a mesh period (Parker & Lin 2004; common to all planets).
    #[serde(default)]
    pub sun_ring_phase: f64,
    /// Angle of planet 1 from the sensor at `t = 0`, degrees (`theta_1` of paper Fig. 2;
    /// `t_1 = theta_1 / (2 pi fc)`).
    #[serde(default)]
    pub sensor_angle_deg: f64,
    /// Width of the Hann transmission window in units of `Tc / N` (default 1: `Tc / N`).
    #[serde(default = "one")]
    pub window_factor: f64,
    /// Gain of everything this stage contributes to the sensors (default 1).
    #[serde(default = "one")]
    pub sensor_gain: f64,
    /// Explicit single-sided amplitudes of the mesh vibration harmonics `k = 1, 2, ...`
    /// (harmonics beyond the list are zero). Absent: derived from the helical mesh stiffness
    /// waveform (relative stiffness fluctuation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_amplitudes: Option<Vec<f64>>,
    /// Phases of the explicit mesh harmonics, degrees (absent: 0). Needs `mesh_amplitudes`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_phases_deg: Option<Vec<f64>>,
    /// The member carrying a faulty tooth (`none`, `sun`, `planet`, `ring`;
    /// [`super::fault`]).
    #[serde(default, skip_serializing_if = "is_default")]
    pub fault_member: FaultMember,
    /// The faulty planet (1-based), for `fault_member = "planet"`.
    #[serde(default = "one_i", skip_serializing_if = "is_one_i")]
    pub fault_planet: i64,
    /// Relative mesh stiffness loss at the centre of the faulty tooth's contact, `0..=1`
    /// (0: no fault).
    #[serde(default, skip_serializing_if = "is_default")]
    pub fault_depth: f64,
    /// Width of the stiffness dip, mesh periods.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub fault_width: f64,
    /// Where the faulty tooth is at `t = 0`, degrees ([`super::fault`] module docs).
    #[serde(default, skip_serializing_if = "is_default")]
    pub fault_angle_deg: f64,
    /// Where the masses and inertias of the four bodies come from (default: as given).
    #[serde(default, skip_serializing_if = "is_default")]
    pub bodies: BodySource,
    /// The carrier (lumped-parameter model).
    pub carrier: Body,
    /// The fixed ring (lumped-parameter model).
    pub ring: Body,
    /// The sun (lumped-parameter model).
    pub sun: Body,
    /// Every planet of the stage (lumped-parameter model).
    pub planet: Body,
}

fn default_profile_contact_ratio() -> f64 {
    1.6
}
fn one() -> f64 {
    1.0
}
fn one_i() -> i64 {
    1
}
fn is_one(x: &f64) -> bool {
    *x == 1.0
}
fn is_one_i(x: &i64) -> bool {
    *x == 1
}
fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
}

/// Coupling of carrier 1 to sun 2 (paper `K_c = diag(0, 0, K_a, 0, 0, K_t)`): the shaft between
/// them. The torsional spring acts on shaft angles, energy `K_t (theta_c1 - theta_s2)^2 / 2`
/// (in the base-circle coordinates of the lumped model `theta_c1 = rho_c1 / a_1` with the
/// carrier-1 radius and `theta_s2 = rho_s2 / R_bs2` with the sun-2 base radius); the axial
/// spring acts on the axial translations `w_c1 - w_s2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// Axial spring between carrier 1 and sun 2, N/m.
    pub axial_stiffness: f64,
    /// Torsional spring between carrier 1 and sun 2, N m/rad. (A spring `k` in N/m on a
    /// base-circle coordinate of radius `R` is `K_t = k R^2`.)
    pub torsional_stiffness: f64,
}

impl Default for Coupling {
    fn default() -> Self {
        // Not given by the paper's Table 2. Stiff compared with what it joins: in the presets
        // the stage-2 sun meshes hold sun 2 with `N k_sp R_bs2^2 cos^2(beta_b)` = 4.3e7
        // N m/rad, and the stage-1 planet bearings (1e8 N/m at a = 0.91 m) hold carrier 1 with
        // `N k_r a^2` = 2.5e8 N m/rad, so 1e10 N m/rad leaves the shaft 40 to 200 times
        // stiffer. (The former 1e9 N/m on base-circle coordinates was 7.3e7 N m/rad at the
        // sun-2 base radius.)
        Coupling {
            axial_stiffness: 1e9,
            torsional_stiffness: 1e10,
        }
    }
}

crate::choice! {
    /// How the lumped model's steady state is computed (its name is also the
    /// `lumped_method` column's value).
    #[derive(Default)]
    pub enum LumpedMethod {
        /// The quasi-periodic steady state solved in the frequency domain (harmonic balance
        /// on a lattice of both stages' mesh orders, [`crate::lumped::harmonic`]): exact
        /// lines, no time step, no transient, no leakage; the default.
        #[default]
        HarmonicBalance = "harmonic-balance",
        /// Newmark integration through a transient and one signal period, lines by FFT: the
        /// reference, and the method for what the frequency domain cannot do (a transient, a
        /// design at a parametric instability).
        Newmark = "newmark",
    }
}

crate::choice! {
    /// How the lumped model is damped.
    #[derive(Default)]
    pub enum DampingModel {
        /// Every elastic mode of the mean system gets the ratio `damping_ratio`
        /// (`C = M Phi diag(2 zeta w_i) Phi^T M`); the drivetrain's rigid rotation is
        /// undamped.
        #[default]
        Modal = "modal",
        /// Rayleigh `C = alpha M + beta K_mean` with the ratio `damping_ratio` at the two
        /// frequencies `rayleigh_hz` (absent: the lowest and the highest elastic natural
        /// frequencies); modes between them are damped less, modes outside more.
        Rayleigh = "rayleigh",
    }
}

/// Settings of the lumped-parameter model (paper section 2, docs/models/lumped.md). Each is
/// physics or numerics of the model, never tied to the output range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LumpedSettings {
    /// Input torque on sun 1, N m, driving it in its direction of rotation (clockwise seen
    /// from `+z`, as the carrier turns); the reaction is on the last carrier. In the lumped
    /// model's base-circle coordinates it is the force `T / R_bs1` on `rho_z` of sun 1. The
    /// model is linear: every dynamic amplitude scales with it.
    pub input_torque_nm: f64,
    /// Damping ratio of the elastic modes (modal damping), or at the two Rayleigh anchors.
    pub damping_ratio: f64,
    /// How the damping is distributed over the modes.
    pub damping: DampingModel,
    /// How the steady state is computed.
    pub method: LumpedMethod,
    /// Rayleigh anchors, Hz (two increasing frequencies); empty: the lowest and the highest
    /// elastic natural frequencies. Only with `damping = "rayleigh"`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rayleigh_hz: Vec<f64>,
    /// Harmonics of the mesh stiffness waveform kept (band-limited series); 0: automatic
    /// (every harmonic above 1e-3 of the largest, 8 to 64).
    pub mesh_harmonics: i64,
    /// Newmark time step, s; 0: automatic (6 steps per period of the highest stiffness
    /// harmonic kept, adjusted to divide the record into whole steps).
    pub dt_s: f64,
    /// Transient discarded before the record, s; 0: automatic (18 decay times `1 / (zeta w1)`
    /// of the lowest elastic mode, `lumped::newmark::TRANSIENT_DECAY_TIMES`).
    pub transient_s: f64,
}

impl Default for LumpedSettings {
    fn default() -> Self {
        LumpedSettings {
            input_torque_nm: 2000.0,
            damping_ratio: 0.05,
            damping: DampingModel::Modal,
            method: LumpedMethod::default(),
            rayleigh_hz: Vec::new(),
            mesh_harmonics: 0,
            dt_s: 0.0,
            transient_s: 0.0,
        }
    }
}

crate::choice! {
    /// How the sensor sees a stage's planets (`sensor.path`; [`crate::sensor::Path`]).
    #[derive(Default)]
    pub enum SensorPathKind {
        /// The paper's transmission window: a Hann lobe of width `window_factor Tc / N` per
        /// carrier revolution (the default).
        #[default]
        Window = "window",
        /// Every planet seen all the time with gain `((1 + cos theta) / 2)^p`, `theta` its
        /// angle from the sensor, `p = sensor.cosine_power`.
        Cosine = "cosine",
        /// No moving path: the ring's motion at the sensor in the fixed frame (lumped model).
        Fixed = "fixed",
        /// The window and the fixed path, the fixed part scaled by `sensor.fixed_gain`.
        WindowFixed = "window+fixed",
    }
}

impl SensorPathKind {
    /// Whether the path has a part that moves with the planets (window or cosine).
    pub fn has_moving(self) -> bool {
        !matches!(self, SensorPathKind::Fixed)
    }

    /// Whether the path has a fixed part (through the bearings to the housing).
    pub fn has_fixed(self) -> bool {
        matches!(self, SensorPathKind::Fixed | SensorPathKind::WindowFixed)
    }
}

crate::choice! {
    /// Which component of the ring's motion the fixed path reads (`sensor.direction`).
    #[derive(Default)]
    pub enum SensorDirection {
        /// Along the line from the gearbox axis to the sensor (the default).
        #[default]
        Radial = "radial",
        /// Perpendicular to it, in the carrier's direction of rotation.
        Tangential = "tangential",
    }
}

/// What the sensors read and where they are (`[sensor]`; [`crate::sensor`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSettings {
    /// The transfer path from the planets to the sensor.
    pub path: SensorPathKind,
    /// Exponent `p > 0` of the cosine path's gain `((1 + cos theta) / 2)^p`.
    pub cosine_power: f64,
    /// The component of the ring's motion the fixed path reads.
    pub direction: SensorDirection,
    /// Gain of the fixed part of `"window+fixed"` (and of `"fixed"`).
    pub fixed_gain: f64,
    /// The sensors' angles, degrees, measured in the carrier's direction of rotation from
    /// each stage's `sensor_angle_deg` (sensor `j` of stage `S` sits at
    /// `sensor_angle_deg_S + angles_deg[j]`); one set of lines per sensor.
    pub angles_deg: Vec<f64>,
}

impl Default for SensorSettings {
    fn default() -> Self {
        SensorSettings {
            path: SensorPathKind::Window,
            cosine_power: 2.0,
            direction: SensorDirection::Radial,
            fixed_gain: 1.0,
            angles_deg: vec![0.0],
        }
    }
}

/// A full gearbox description: one or two stages and the operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gearbox {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// Input speed: the rotation frequency of sun 1, Hz. Every other frequency follows.
    pub input_speed_hz: f64,
    /// What to do with designs that cannot be assembled.
    #[serde(default)]
    pub assembly: AssemblyPolicy,
    /// Tolerances of the classification and assembly checks.
    #[serde(default)]
    pub classification: Tolerances,
    /// Phenomenological-model settings.
    #[serde(default)]
    pub phenomenological: PhenomenologicalSettings,
    /// Stage-coupling springs (two-stage gearboxes).
    #[serde(default)]
    pub coupling: Coupling,
    /// Lumped-parameter-model settings.
    #[serde(default)]
    pub lumped: LumpedSettings,
    /// The sensors: their transfer path and their angles.
    #[serde(default)]
    pub sensor: SensorSettings,
    /// The input stage.
    pub stage1: Stage,
    /// The output stage, driven by carrier 1 (`fs2 = fc1`). Absent: a single-stage gearbox.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage2: Option<Stage>,
}

impl Gearbox {
    /// The stages present, in order.
    pub fn stages(&self) -> impl Iterator<Item = &Stage> {
        std::iter::once(&self.stage1).chain(self.stage2.as_ref())
    }
}
