//! The one registry of gearbox parameters.
//!
//! Every parameter a gearbox file, `--set PATH=VALUE` or a sweep axis can name has one entry
//! here: its path pattern, kind, unit, meaning, domain rule, and how it is read from and
//! written to a typed [`Gearbox`]. Everything else is derived from this table:
//! - `gearsweep params` lists the entries expanded to concrete paths, with the value of each
//!   in `feki2017-case1` as the default;
//! - validation (`validate`) takes each field's domain from its entry (cross-field
//!   conditions, such as "ring larger than sun", stay in the validator);
//! - sweep axes take their kind from the entry, and so does the Parquet column type of a
//!   swept parameter;
//! - `--set`, the `[gearbox]` table of a spec, `extends` in a gearbox file and every sweep job
//!   write through the entry's setter, with the planet-count rule applied once
//!   ([`apply`]).
//!
//! Patterns: `stageS.` stands for `stage1.` and `stage2.`, and `BODY` for `carrier`, `ring`,
//! `sun` and `planet`. A concrete path is resolved once ([`resolve`]) into a [`Param`], which
//! then sets its value on any number of gearboxes without parsing the path again (a sweep
//! resolves its axes once, not once per job). Adding a parameter is one entry here plus its
//! physics.
//!
//! The serde structs of `gearbox::model` define the file format; a test checks that the
//! registry's concrete paths are exactly the leaf paths a serialised gearbox has.

use super::fault::FaultMember;
use super::invalid::{fmt_value, InvalidField, MAX_PLANETS, MAX_STIFFNESS};
use super::model::{
    AssemblyPolicy, Body, BodyName, BodySource, DampingModel, Gearbox, IntermodPairing,
    LumpedMethod, SensorDirection, SensorPathKind, Stage,
};
use crate::choice::Choice;
use crate::param::{ParamKind, ParamValue};
use std::sync::OnceLock;

/// The domain of one parameter on its own (cross-field conditions such as "ring larger than
/// sun" or "one angle per planet" are checked by the validator only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rule {
    /// A tooth count, 3 to [`super::MAX_TEETH`].
    Teeth,
    /// A planet count, 1 to [`MAX_PLANETS`].
    Planets,
    /// A finite number in an interval.
    Number {
        lo: f64,
        hi: f64,
        open_lo: bool,
        open_hi: bool,
    },
    /// Any finite number.
    Finite,
    /// Planet angles in `[0, 360)`, first 0, strictly increasing.
    Angles,
    /// Planet load shares: finite, non-negative, not all zero.
    Shares,
    /// Explicit mesh harmonic amplitudes: 1 to 1000, finite, non-negative.
    Amplitudes,
    /// Phases of the explicit harmonics: finite.
    Phases,
    /// One of a fixed set of strings.
    Choice(&'static [&'static str]),
    /// Empty, or two increasing positive finite frequencies.
    AnchorFrequencies,
    /// Sensor angles: 1 to [`super::MAX_SENSORS`] finite numbers.
    SensorAngles,
    /// Any string.
    Text,
}

const fn closed(lo: f64, hi: f64) -> Rule {
    Rule::Number {
        lo,
        hi,
        open_lo: false,
        open_hi: false,
    }
}

const fn above(lo: f64, hi: f64) -> Rule {
    Rule::Number {
        lo,
        hi,
        open_lo: true,
        open_hi: false,
    }
}

/// How an entry reads and writes its field. Setters receive values already of the entry's
/// kind ([`Param::set`] converts and checks first).
#[derive(Clone, Copy)]
pub(crate) enum Access {
    /// A field of the whole gearbox.
    Gearbox {
        get: fn(&Gearbox) -> Option<ParamValue>,
        set: fn(&mut Gearbox, &ParamValue) -> Result<(), String>,
    },
    /// A field of a stage (`stageS.`).
    Stage {
        get: fn(&Stage) -> Option<ParamValue>,
        set: fn(&mut Stage, &ParamValue) -> Result<(), String>,
    },
    /// A number of one of a stage's bodies (`stageS.BODY.`).
    Body {
        get: fn(&Body) -> f64,
        set: fn(&mut Body, f64),
    },
}

/// One parameter of the registry.
pub struct ParamInfo {
    /// The path pattern (`input_speed_hz`, `stageS.ring_teeth`, `stageS.BODY.mass_kg`).
    pub pattern: &'static str,
    /// The value type (and so the Parquet column type of a swept parameter).
    pub kind: ParamKind,
    /// The unit as shown by `gearsweep params` (empty for dimensionless values).
    pub unit: &'static str,
    /// What the parameter means, one line.
    pub doc: &'static str,
    /// What `gearsweep params` shows as the default when the field is absent from the
    /// reference gearbox (an optional list whose absence means something).
    pub absent: &'static str,
    /// Whether the parameter describes a tooth fault (a sweep that varies one sizes its
    /// buffers for the fault orders).
    pub fault: bool,
    pub(crate) rule: Rule,
    pub(crate) access: Access,
}

impl std::fmt::Debug for ParamInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamInfo")
            .field("pattern", &self.pattern)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

impl ParamInfo {
    /// What the parameter means, with its options for a choice (`... (modal | rayleigh)`),
    /// as `gearsweep params` shows it.
    pub fn meaning(&self) -> String {
        match self.rule {
            Rule::Choice(names) => format!("{} ({})", self.doc, names.join(" | ")),
            _ => self.doc.to_string(),
        }
    }

    /// The last component of the pattern (`ring_teeth`): unique over the registry.
    pub fn leaf(&self) -> &'static str {
        self.pattern.rsplit('.').next().unwrap_or(self.pattern)
    }

    /// Whether the leaf is `name` (`leaf() == name` without splitting the pattern: a sweep
    /// asks this of every parameter of every job).
    fn leaf_is(&self, name: &str) -> bool {
        match self.pattern.strip_suffix(name) {
            Some(rest) => rest.is_empty() || rest.ends_with('.'),
            None => false,
        }
    }

    /// The unit word used in range messages (`"N/m"`), with the automatic-zero note where the
    /// parameter has one.
    fn range_unit(&self) -> String {
        match self.leaf() {
            "dt_s" | "transient_s" => "s (0: automatic)".into(),
            "phase_tol" => "tooth pitches".into(),
            _ if self.unit == "period" => "mesh periods".into(),
            _ => self.unit.to_string(),
        }
    }
}

fn f(v: &ParamValue) -> f64 {
    // The kind was checked by `Param::set`; NaN would be refused by validation anyway.
    v.as_f64().unwrap_or(f64::NAN)
}

fn i(v: &ParamValue) -> i64 {
    v.as_int().unwrap_or(i64::MIN)
}

fn list(v: &ParamValue) -> Vec<f64> {
    v.as_list().map(<[f64]>::to_vec).unwrap_or_default()
}

fn text(v: &ParamValue) -> String {
    v.as_text().unwrap_or_default().to_string()
}

/// The option named by a text value, or serde's message for an unknown name.
fn choice<T: Choice>(v: &ParamValue) -> Result<T, String> {
    let s = v.as_text().unwrap_or_default();
    T::from_name(s).ok_or_else(|| {
        let names: Vec<String> = T::NAMES.iter().map(|n| format!("`{n}`")).collect();
        format!(
            "unknown variant `{s}`, expected one of {}",
            names.join(", ")
        )
    })
}

/// A choice's value as a parameter value.
fn named<T: Choice>(t: T) -> Option<ParamValue> {
    Some(ParamValue::Text(t.name().into()))
}

macro_rules! entry {
    ($pattern:expr, $kind:ident, $unit:expr, $rule:expr, $doc:expr, $access:expr) => {
        ParamInfo {
            pattern: $pattern,
            kind: ParamKind::$kind,
            unit: $unit,
            doc: $doc,
            absent: "",
            fault: false,
            rule: $rule,
            access: $access,
        }
    };
}

/// A float field of the gearbox, by field path.
macro_rules! gearbox_float {
    ($($field:ident).+) => {
        Access::Gearbox {
            get: |g| Some(ParamValue::Float(g.$($field).+)),
            set: |g, v| {
                g.$($field).+ = f(v);
                Ok(())
            },
        }
    };
}

/// A float field of a stage.
macro_rules! stage_float {
    ($field:ident) => {
        Access::Stage {
            get: |s| Some(ParamValue::Float(s.$field)),
            set: |s, v| {
                s.$field = f(v);
                Ok(())
            },
        }
    };
}

/// An optional float field of a stage (absent: derived by the validator).
macro_rules! stage_opt_float {
    ($field:ident) => {
        Access::Stage {
            get: |s| s.$field.map(ParamValue::Float),
            set: |s, v| {
                s.$field = Some(f(v));
                Ok(())
            },
        }
    };
}

/// An integer field of a stage.
macro_rules! stage_int {
    ($field:ident) => {
        Access::Stage {
            get: |s| Some(ParamValue::Int(s.$field)),
            set: |s, v| {
                s.$field = i(v);
                Ok(())
            },
        }
    };
}

/// An optional list field of a stage.
macro_rules! stage_list {
    ($field:ident, $default:expr) => {
        Access::Stage {
            get: |s| {
                s.$field
                    .clone()
                    .or_else(|| $default(s))
                    .map(ParamValue::List)
            },
            set: |s, v| {
                s.$field = Some(list(v));
                Ok(())
            },
        }
    };
}

/// A float of a body.
macro_rules! body_float {
    ($field:ident) => {
        Access::Body {
            get: |b| b.$field,
            set: |b, x| b.$field = x,
        }
    };
}

fn no_default(_: &Stage) -> Option<Vec<f64>> {
    None
}

fn build() -> Vec<ParamInfo> {
    vec![
        entry!(
            "name",
            String,
            "",
            Rule::Text,
            "name for reports",
            Access::Gearbox {
                get: |g| Some(ParamValue::Text(g.name.clone())),
                set: |g, v| {
                    g.name = text(v);
                    Ok(())
                },
            }
        ),
        entry!(
            "input_speed_hz",
            Float,
            "Hz",
            above(0.0, 1e5),
            "input speed (sun 1 rotation frequency)",
            gearbox_float!(input_speed_hz)
        ),
        entry!(
            "assembly",
            String,
            "",
            Rule::Choice(AssemblyPolicy::NAMES),
            "designs whose planets cannot be mounted",
            Access::Gearbox {
                get: |g| named(g.assembly),
                set: |g, v| {
                    g.assembly = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "classification.spacing_tol_deg",
            Float,
            "deg",
            above(0.0, 1.0),
            "tolerance of the equal-spacing condition",
            gearbox_float!(classification.spacing_tol_deg)
        ),
        entry!(
            "classification.phase_tol",
            Float,
            "pitch",
            above(0.0, 0.25),
            "tolerance of the in-phase and assembly integer conditions",
            gearbox_float!(classification.phase_tol)
        ),
        entry!(
            "phenomenological.intermod_depth",
            Float,
            "",
            closed(0.0, 1e6),
            "depth d of the stage-2 modulation of stage 1, u2 = 1 + d v2",
            gearbox_float!(phenomenological.intermod_depth)
        ),
        entry!(
            "phenomenological.intermod_pairing",
            String,
            "",
            Rule::Choice(IntermodPairing::NAMES),
            "stage-2 delay seen by stage-1 planet i",
            Access::Gearbox {
                get: |g| named(g.phenomenological.intermod_pairing),
                set: |g, v| {
                    g.phenomenological.intermod_pairing = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "coupling.axial_stiffness",
            Float,
            "N/m",
            closed(0.0, MAX_STIFFNESS),
            "axial coupling carrier 1 - sun 2",
            gearbox_float!(coupling.axial_stiffness)
        ),
        entry!(
            "coupling.torsional_stiffness",
            Float,
            "N m/rad",
            closed(0.0, MAX_STIFFNESS),
            "torsional coupling carrier 1 - sun 2, on shaft angles theta_c1 - theta_s2",
            gearbox_float!(coupling.torsional_stiffness)
        ),
        entry!(
            "lumped.input_torque_nm",
            Float,
            "N m",
            above(0.0, 1e9),
            "lumped: input torque on sun 1, driving (reaction on the last carrier)",
            gearbox_float!(lumped.input_torque_nm)
        ),
        entry!(
            "lumped.damping_ratio",
            Float,
            "",
            closed(0.001, 0.5),
            "lumped: damping ratio of every elastic mode (modal), or at the Rayleigh anchors",
            gearbox_float!(lumped.damping_ratio)
        ),
        entry!(
            "lumped.method",
            String,
            "",
            Rule::Choice(LumpedMethod::NAMES),
            "lumped: how the steady state is solved (frequency domain, exact lines; or time steps)",
            Access::Gearbox {
                get: |g| named(g.lumped.method),
                set: |g, v| {
                    g.lumped.method = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "lumped.damping",
            String,
            "",
            Rule::Choice(DampingModel::NAMES),
            "lumped: how the damping ratio is spread over the modes",
            Access::Gearbox {
                get: |g| named(g.lumped.damping),
                set: |g, v| {
                    g.lumped.damping = choice(v)?;
                    Ok(())
                },
            }
        ),
        ParamInfo {
            absent: "(modes)",
            ..entry!(
                "lumped.rayleigh_hz",
                FloatList,
                "Hz",
                Rule::AnchorFrequencies,
                "lumped: the two Rayleigh anchors (default: lowest and highest elastic mode)",
                Access::Gearbox {
                    get: |g| {
                        (!g.lumped.rayleigh_hz.is_empty())
                            .then(|| ParamValue::List(g.lumped.rayleigh_hz.clone()))
                    },
                    set: |g, v| {
                        g.lumped.rayleigh_hz = list(v);
                        Ok(())
                    },
                }
            )
        },
        entry!(
            "lumped.mesh_harmonics",
            Integer,
            "count",
            closed(0.0, 1000.0),
            "lumped: mesh stiffness harmonics kept (0: automatic, 1e-3 of the largest, 8..64)",
            Access::Gearbox {
                get: |g| Some(ParamValue::Int(g.lumped.mesh_harmonics)),
                set: |g, v| {
                    g.lumped.mesh_harmonics = i(v);
                    Ok(())
                },
            }
        ),
        entry!(
            "lumped.dt_s",
            Float,
            "s",
            closed(0.0, 1.0),
            "lumped: Newmark time step (0: automatic, from the stiffness harmonics)",
            gearbox_float!(lumped.dt_s)
        ),
        entry!(
            "lumped.transient_s",
            Float,
            "s",
            closed(0.0, 1e4),
            "lumped: transient discarded before the record (0: automatic)",
            gearbox_float!(lumped.transient_s)
        ),
        entry!(
            "sensor.path",
            String,
            "",
            Rule::Choice(SensorPathKind::NAMES),
            "transfer path from the planets to the sensors (moving window, cosine gain, fixed, or window and fixed)",
            Access::Gearbox {
                get: |g| named(g.sensor.path),
                set: |g, v| {
                    g.sensor.path = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "sensor.cosine_power",
            Float,
            "",
            above(0.0, 1e3),
            "exponent p of the cosine path's gain ((1 + cos theta) / 2)^p",
            gearbox_float!(sensor.cosine_power)
        ),
        entry!(
            "sensor.direction",
            String,
            "",
            Rule::Choice(SensorDirection::NAMES),
            "the component of the ring's motion the fixed path reads",
            Access::Gearbox {
                get: |g| named(g.sensor.direction),
                set: |g, v| {
                    g.sensor.direction = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "sensor.fixed_gain",
            Float,
            "",
            Rule::Finite,
            "gain of the fixed path's part",
            gearbox_float!(sensor.fixed_gain)
        ),
        entry!(
            "sensor.angles_deg",
            FloatList,
            "deg",
            Rule::SensorAngles,
            "the sensors' angles from each stage's sensor_angle_deg, in the carrier's direction of rotation (one set of lines per sensor)",
            Access::Gearbox {
                get: |g| Some(ParamValue::List(g.sensor.angles_deg.clone())),
                set: |g, v| {
                    g.sensor.angles_deg = list(v);
                    Ok(())
                },
            }
        ),
        entry!(
            "stageS.sun_teeth",
            Integer,
            "teeth",
            Rule::Teeth,
            "sun teeth Zs",
            stage_int!(sun_teeth)
        ),
        entry!(
            "stageS.planet_teeth",
            Integer,
            "teeth",
            Rule::Teeth,
            "planet teeth Zp",
            stage_int!(planet_teeth)
        ),
        entry!(
            "stageS.ring_teeth",
            Integer,
            "teeth",
            Rule::Teeth,
            "ring teeth Zr",
            stage_int!(ring_teeth)
        ),
        entry!(
            "stageS.planets",
            Integer,
            "count",
            Rule::Planets,
            "planet count N (spacing and load shares reset to equal when changed alone)",
            stage_int!(planets)
        ),
        entry!(
            "stageS.spacing_deg",
            FloatList,
            "deg",
            Rule::Angles,
            "planet angles psi_n, first 0, strictly increasing (default equal)",
            stage_list!(spacing_deg, |s: &Stage| Some(
                crate::group::equal_spacing_deg(s.planets.clamp(1, MAX_PLANETS) as usize)
            ))
        ),
        entry!(
            "stageS.load_share",
            FloatList,
            "",
            Rule::Shares,
            "per-planet load shares W_i (default all 1)",
            stage_list!(load_share, |s: &Stage| Some(vec![
                1.0;
                s.planets.clamp(1, MAX_PLANETS)
                    as usize
            ]))
        ),
        entry!(
            "stageS.sun_mesh_stiffness",
            Float,
            "N/m",
            above(0.0, MAX_STIFFNESS),
            "mean sun-planet mesh stiffness",
            stage_float!(sun_mesh_stiffness)
        ),
        entry!(
            "stageS.ring_mesh_stiffness",
            Float,
            "N/m",
            above(0.0, MAX_STIFFNESS),
            "mean ring-planet mesh stiffness",
            stage_float!(ring_mesh_stiffness)
        ),
        entry!(
            "stageS.pressure_deg",
            Float,
            "deg",
            above(0.0, 45.0),
            "transverse pressure angle",
            stage_float!(pressure_deg)
        ),
        entry!(
            "stageS.helix_deg",
            Float,
            "deg",
            Rule::Number {
                lo: 0.0,
                hi: 60.0,
                open_lo: false,
                open_hi: true,
            },
            "reference (pitch-circle) helix angle beta (0: spur)",
            stage_float!(helix_deg)
        ),
        entry!(
            "stageS.module_mm",
            Float,
            "mm",
            above(0.0, 1e3),
            "normal module m_n (radii: r = Z m_n / (2 cos beta))",
            stage_float!(module_mm)
        ),
        entry!(
            "stageS.face_width_mm",
            Float,
            "mm",
            above(0.0, 1e4),
            "face width b (overlap ratio b sin(beta) / (pi m_n))",
            stage_float!(face_width_mm)
        ),
        entry!(
            "stageS.profile_contact_ratio",
            Float,
            "",
            above(0.0, 10.0),
            "profile contact ratio eps_alpha",
            stage_float!(profile_contact_ratio)
        ),
        ParamInfo {
            absent: "(from face width)",
            ..entry!(
                "stageS.overlap_ratio",
                Float,
                "",
                closed(0.0, 20.0),
                "overlap ratio eps_beta, overriding b sin(beta) / (pi m_n) (0 for spur)",
                stage_opt_float!(overlap_ratio)
            )
        },
        entry!(
            "stageS.sun_ring_phase",
            Float,
            "period",
            Rule::Finite,
            "ring mesh lag behind the sun mesh of planet 1",
            stage_float!(sun_ring_phase)
        ),
        entry!(
            "stageS.sensor_angle_deg",
            Float,
            "deg",
            Rule::Finite,
            "angle planet 1 turns through to reach the sensor after t = 0",
            stage_float!(sensor_angle_deg)
        ),
        entry!(
            "stageS.window_factor",
            Float,
            "Tc/N",
            above(0.0, MAX_PLANETS as f64),
            "Hann window width in units of Tc/N",
            stage_float!(window_factor)
        ),
        entry!(
            "stageS.sensor_gain",
            Float,
            "",
            Rule::Finite,
            "gain of everything the stage contributes to the sensors",
            stage_float!(sensor_gain)
        ),
        ParamInfo {
            absent: "(waveform)",
            ..entry!(
                "stageS.mesh_amplitudes",
                FloatList,
                "",
                Rule::Amplitudes,
                "explicit mesh-vibration harmonic amplitudes (default: stiffness waveform)",
                stage_list!(mesh_amplitudes, no_default)
            )
        },
        ParamInfo {
            absent: "(waveform)",
            ..entry!(
                "stageS.mesh_phases_deg",
                FloatList,
                "deg",
                Rule::Phases,
                "phases of the explicit mesh harmonics",
                stage_list!(mesh_phases_deg, no_default)
            )
        },
        ParamInfo {
            fault: true,
            ..entry!(
            "stageS.fault_member",
            String,
            "",
            Rule::Choice(FaultMember::NAMES),
            "tooth fault: the member with the faulty tooth",
            Access::Stage {
                get: |s| named(s.fault_member),
                set: |s, v| {
                    s.fault_member = choice(v)?;
                    Ok(())
                },
            }
        )
        },
        ParamInfo {
            fault: true,
            ..entry!(
            "stageS.fault_planet",
            Integer,
            BodyName::Planet.as_str(),
            closed(1.0, MAX_PLANETS as f64),
            "the faulty planet (1-based), for fault_member = planet",
            stage_int!(fault_planet)
        )
        },
        ParamInfo {
            fault: true,
            ..entry!(
            "stageS.fault_depth",
            Float,
            "",
            closed(0.0, 1.0),
            "relative mesh stiffness loss at the faulty tooth's contact centre (0: no fault)",
            stage_float!(fault_depth)
        )
        },
        ParamInfo {
            fault: true,
            ..entry!(
            "stageS.fault_width",
            Float,
            "period",
            above(0.0, 1e4),
            "width of the raised-cosine stiffness dip of the faulty tooth",
            stage_float!(fault_width)
        )
        },
        ParamInfo {
            fault: true,
            ..entry!(
            "stageS.fault_angle_deg",
            Float,
            "deg",
            Rule::Finite,
            "where the faulty tooth is at t = 0 (sun: short of planet 1; planet: past its ring contact; ring: past the sensor)",
            stage_float!(fault_angle_deg)
        )
        },
        entry!(
            "stageS.bodies",
            String,
            "",
            Rule::Choice(BodySource::NAMES),
            "lumped: body masses and inertias as given, or of steel cylinders sized by module, face width and teeth",
            Access::Stage {
                get: |s| named(s.bodies),
                set: |s, v| {
                    s.bodies = choice(v)?;
                    Ok(())
                },
            }
        ),
        entry!(
            "stageS.BODY.mass_kg",
            Float,
            "kg",
            above(0.0, 1e8),
            "body mass",
            body_float!(mass_kg)
        ),
        entry!(
            "stageS.BODY.i_over_rb2_kg",
            Float,
            "kg",
            above(0.0, 1e8),
            "diametral inertia over base radius squared",
            body_float!(i_over_rb2_kg)
        ),
        entry!(
            "stageS.BODY.j_over_rb2_kg",
            Float,
            "kg",
            above(0.0, 1e8),
            "polar inertia over base radius squared",
            body_float!(j_over_rb2_kg)
        ),
        entry!(
            "stageS.BODY.k_radial",
            Float,
            "N/m",
            closed(0.0, MAX_STIFFNESS),
            "radial bearing stiffness",
            body_float!(k_radial)
        ),
        entry!(
            "stageS.BODY.k_axial",
            Float,
            "N/m",
            closed(0.0, MAX_STIFFNESS),
            "axial bearing stiffness",
            body_float!(k_axial)
        ),
        entry!(
            "stageS.BODY.k_tilt",
            Float,
            "N/m",
            closed(0.0, MAX_STIFFNESS),
            "tilting stiffness (base-circle units)",
            body_float!(k_tilt)
        ),
        entry!(
            "stageS.BODY.k_torsion",
            Float,
            "N/m",
            closed(0.0, MAX_STIFFNESS),
            "torsional stiffness (base-circle units)",
            body_float!(k_torsion)
        ),
    ]
}

/// Every entry of the registry, in table order.
pub fn entries() -> &'static [ParamInfo] {
    static ENTRIES: OnceLock<Vec<ParamInfo>> = OnceLock::new();
    ENTRIES.get_or_init(build)
}

/// The entry whose path ends in `leaf` (leaves are unique; a test checks it). The validator
/// names fields by leaf.
pub(crate) fn by_leaf(leaf: &str) -> Option<&'static ParamInfo> {
    entries().iter().find(|e| e.leaf() == leaf)
}

/// The stage bodies, as named in paths.
pub(crate) const BODIES: &[&str] = BodyName::NAMES;

/// Which part of a gearbox a resolved parameter writes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    Gearbox,
    /// Stage index, 0-based.
    Stage(usize),
    /// Stage index and body index in [`BODIES`].
    Body(usize, usize),
}

/// A concrete parameter path resolved to its registry entry: sets its value on any gearbox
/// without parsing the path again.
#[derive(Debug, Clone)]
pub struct Param {
    path: String,
    info: &'static ParamInfo,
    target: Target,
}

impl PartialEq for Param {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
    }
}

/// Why a parameter could not be resolved or set. The CLI adds the flag or file it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// No parameter has this path.
    #[error("unknown parameter path '{path}'; nearest: {} (gearsweep params lists all)", nearest.join(", "))]
    Unknown {
        /// The path as given.
        path: String,
        /// The valid paths nearest to it (at most three).
        nearest: Vec<String>,
    },
    /// The value has the wrong type for the parameter.
    #[error("{path}: expected {expected}, found {found}")]
    WrongType {
        /// The parameter path.
        path: String,
        /// What the parameter takes ("an integer", ...).
        expected: &'static str,
        /// The value as given.
        found: String,
    },
    /// The value is not one of the parameter's choices.
    #[error("{path}: {reason}")]
    BadChoice {
        /// The parameter path.
        path: String,
        /// Which choices there are.
        reason: String,
    },
    /// The path names stage 2 of a single-stage gearbox.
    #[error("{path}: this gearbox has no stage 2 (a single-stage design)")]
    NoStage {
        /// The parameter path.
        path: String,
    },
}

impl Param {
    /// The concrete path (`stage1.ring_teeth`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The registry entry.
    pub fn info(&self) -> &'static ParamInfo {
        self.info
    }

    /// The value type.
    pub fn kind(&self) -> ParamKind {
        self.info.kind
    }

    /// The column name of the parameter in the `jobs` table (`.` replaced by `_`).
    pub fn column(&self) -> String {
        self.path.replace('.', "_")
    }

    /// Whether this is `stageS.planets`, and of which stage (0-based).
    fn planets_of(&self) -> Option<usize> {
        match self.target {
            Target::Stage(s) if self.info.leaf_is("planets") => Some(s),
            _ => None,
        }
    }

    fn stage_list_of(&self) -> Option<(usize, &'static str)> {
        match self.target {
            Target::Stage(s) if self.info.leaf_is("spacing_deg") => Some((s, "spacing_deg")),
            Target::Stage(s) if self.info.leaf_is("load_share") => Some((s, "load_share")),
            _ => None,
        }
    }

    /// Converts a TOML value to this parameter's kind (integers are taken for floats).
    pub fn value_from_toml(&self, v: &toml::Value) -> Result<ParamValue, ParamError> {
        self.info
            .kind
            .from_toml(v)
            .ok_or_else(|| ParamError::WrongType {
                path: self.path.clone(),
                expected: self.info.kind.article_name(),
                found: v.to_string(),
            })
    }

    /// Converts a typed value to this parameter's kind (an integer is taken for a float).
    fn normalise(&self, v: &ParamValue) -> Result<ParamValue, ParamError> {
        match (self.info.kind, v) {
            (ParamKind::Float, ParamValue::Int(x)) => Ok(ParamValue::Float(*x as f64)),
            (k, v) if v.kind() == k => Ok(v.clone()),
            _ => Err(ParamError::WrongType {
                path: self.path.clone(),
                expected: self.info.kind.article_name(),
                found: v.to_string(),
            }),
        }
    }

    /// Sets the parameter on a gearbox, on its own (no planet-count rule: see [`apply`]).
    pub fn set(&self, gb: &mut Gearbox, v: &ParamValue) -> Result<(), ParamError> {
        let owned;
        let v = if v.kind() == self.info.kind {
            v
        } else {
            owned = self.normalise(v)?;
            &owned
        };
        let bad = |reason| ParamError::BadChoice {
            path: self.path.clone(),
            reason,
        };
        let no_stage = || ParamError::NoStage {
            path: self.path.clone(),
        };
        match (self.info.access, self.target) {
            (Access::Gearbox { set, .. }, _) => set(gb, v).map_err(bad),
            (Access::Stage { set, .. }, Target::Stage(s)) => {
                set(stage_mut(gb, s).ok_or_else(no_stage)?, v).map_err(bad)
            }
            (Access::Body { set, .. }, Target::Body(s, b)) => {
                let stage = stage_mut(gb, s).ok_or_else(no_stage)?;
                set(body_mut(stage, b), f(v));
                Ok(())
            }
            _ => unreachable!("resolve pairs stage and body entries with their targets"),
        }
    }

    /// The parameter's value in a gearbox (`None` where an optional list is absent and has
    /// no default, or the stage is absent).
    pub fn get(&self, gb: &Gearbox) -> Option<ParamValue> {
        match (self.info.access, self.target) {
            (Access::Gearbox { get, .. }, _) => get(gb),
            (Access::Stage { get, .. }, Target::Stage(s)) => stage_ref(gb, s).and_then(get),
            (Access::Body { get, .. }, Target::Body(s, b)) => {
                stage_ref(gb, s).map(|st| ParamValue::Float(get(body_ref(st, b))))
            }
            _ => None,
        }
    }
}

fn stage_mut(gb: &mut Gearbox, s: usize) -> Option<&mut Stage> {
    match s {
        0 => Some(&mut gb.stage1),
        _ => gb.stage2.as_mut(),
    }
}

fn stage_ref(gb: &Gearbox, s: usize) -> Option<&Stage> {
    match s {
        0 => Some(&gb.stage1),
        _ => gb.stage2.as_ref(),
    }
}

fn body_mut(s: &mut Stage, b: usize) -> &mut Body {
    match b {
        0 => &mut s.carrier,
        1 => &mut s.ring,
        2 => &mut s.sun,
        _ => &mut s.planet,
    }
}

fn body_ref(s: &Stage, b: usize) -> &Body {
    match b {
        0 => &s.carrier,
        1 => &s.ring,
        2 => &s.sun,
        _ => &s.planet,
    }
}

/// Every concrete parameter path, sorted, resolved.
pub fn all() -> &'static [Param] {
    static ALL: OnceLock<Vec<Param>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut out = Vec::new();
        for info in entries() {
            match info.access {
                Access::Gearbox { .. } => out.push(Param {
                    path: info.pattern.to_string(),
                    info,
                    target: Target::Gearbox,
                }),
                Access::Stage { .. } => {
                    for s in 0..2 {
                        out.push(Param {
                            path: info
                                .pattern
                                .replacen("stageS", &format!("stage{}", s + 1), 1),
                            info,
                            target: Target::Stage(s),
                        });
                    }
                }
                Access::Body { .. } => {
                    for s in 0..2 {
                        for (b, body) in BODIES.iter().enumerate() {
                            out.push(Param {
                                path: info
                                    .pattern
                                    .replacen("stageS", &format!("stage{}", s + 1), 1)
                                    .replacen("BODY", body, 1),
                                info,
                                target: Target::Body(s, b),
                            });
                        }
                    }
                }
            }
        }
        out.sort_by(|a, b| a.path.cmp(&b.path));
        out
    })
}

/// Resolves a concrete path; the error names the nearest valid paths.
pub fn resolve(path: &str) -> Result<Param, ParamError> {
    match all().binary_search_by(|p| p.path.as_str().cmp(path)) {
        Ok(i) => Ok(all()[i].clone()),
        Err(_) => Err(ParamError::Unknown {
            path: path.to_string(),
            nearest: nearest_paths(path),
        }),
    }
}

/// The valid paths nearest to `path` (at most three).
pub(crate) fn nearest_paths(path: &str) -> Vec<String> {
    let mut scored: Vec<(usize, &str)> = all()
        .iter()
        .map(|p| (strsim::levenshtein(path, &p.path), p.path.as_str()))
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(3)
        .map(|(_, p)| p.to_string())
        .collect()
}

/// Sets several parameters on a gearbox, then applies the planet-count rule: a stage whose
/// `planets` is among them, without its `spacing_deg` (or `load_share`), gets that list reset
/// to its default for the new planet count (equal spacing, equal loads), as docs/reference/parameters.md states.
/// This is the one place the rule lives: `--set`, `[gearbox]` tables, `extends` and sweep
/// jobs all come here.
pub fn apply<'a>(
    gb: &mut Gearbox,
    values: impl IntoIterator<Item = (&'a Param, &'a ParamValue)> + Clone,
) -> Result<(), ParamError> {
    let mut planets_set = [false; 2];
    let mut lists_set = [[false; 2]; 2];
    for (p, v) in values {
        p.set(gb, v)?;
        if let Some(s) = p.planets_of() {
            planets_set[s] = true;
        }
        if let Some((s, leaf)) = p.stage_list_of() {
            lists_set[s][usize::from(leaf == "load_share")] = true;
        }
    }
    for (s, given) in planets_set.iter().enumerate() {
        if !given {
            continue;
        }
        if let Some(st) = stage_mut(gb, s) {
            if !lists_set[s][0] {
                st.spacing_deg = None;
            }
            if !lists_set[s][1] {
                st.load_share = None;
            }
        }
    }
    Ok(())
}

/// The value of every concrete path in `feki2017-case1`, as `gearsweep params` shows it
/// (optional lists with their defaults; an absent list as its entry's `absent` text).
pub fn defaults() -> Vec<(&'static Param, String)> {
    let gb = super::preset("feki2017-case1").expect("the reference preset exists");
    all()
        .iter()
        .map(|p| {
            let shown = match p.get(&gb) {
                Some(ParamValue::Text(s)) => s,
                Some(v) => v.to_string(),
                None => p.info.absent.to_string(),
            };
            (p, shown)
        })
        .collect()
}

/// The range message of a number rule: "must be a finite number greater than 0 and at most
/// 1e14 N/m".
///
/// Inlined into every validation site: a value in range costs its comparisons only (a job of
/// a sweep validates about a hundred numbers), the message is made out of line.
#[inline]
pub(crate) fn check_number(info: &ParamInfo, field: &str, x: f64) -> Result<f64, InvalidField> {
    let ok = match info.rule {
        Rule::Number { .. } | Rule::Finite => {
            let (lo, hi, open_lo, open_hi) = number_bounds(info.rule);
            x.is_finite()
                && (if open_lo { x > lo } else { x >= lo })
                && (if open_hi { x < hi } else { x <= hi })
        }
        _ => true,
    };
    if ok {
        Ok(x)
    } else {
        Err(number_error(info, field, x))
    }
}

/// The bounds `(lo, hi, open_lo, open_hi)` of a number rule (any finite number for others).
#[inline]
fn number_bounds(rule: Rule) -> (f64, f64, bool, bool) {
    match rule {
        Rule::Number {
            lo,
            hi,
            open_lo,
            open_hi,
        } => (lo, hi, open_lo, open_hi),
        _ => (f64::NEG_INFINITY, f64::INFINITY, false, false),
    }
}

/// Why `x` fails its number rule (see [`check_number`]).
#[cold]
#[inline(never)]
fn number_error(info: &ParamInfo, field: &str, x: f64) -> InvalidField {
    match info.rule {
        Rule::Number { .. } => {
            let (lo, hi, open_lo, open_hi) = number_bounds(info.rule);
            let lo_s = fmt_value(lo);
            let hi_s = fmt_value(hi);
            let lo_w = if open_lo {
                format!("greater than {lo_s}")
            } else {
                format!("at least {lo_s}")
            };
            let hi_w = if open_hi {
                format!("below {hi_s}")
            } else {
                format!("at most {hi_s}")
            };
            let unit = info.range_unit();
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            InvalidField {
                field: field.to_string(),
                value: fmt_value(x),
                reason: format!("must be a finite number {lo_w} and {hi_w}{unit}"),
            }
        }
        _ => InvalidField {
            field: field.to_string(),
            value: fmt_value(x),
            reason: format!("must be a finite number ({})", info.unit_word()),
        },
    }
}

impl ParamInfo {
    /// The unit as spelled in "must be a finite number (UNIT)".
    fn unit_word(&self) -> &'static str {
        match self.unit {
            "period" => "mesh periods",
            u => u,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `leaf_is` agrees with comparing `leaf()`, for every entry against every leaf (and
    /// suffixes of leaves that are not leaves, such as `teeth` of `ring_teeth`).
    #[test]
    fn leaf_is_compares_the_leaf() {
        let mut names: Vec<&str> = entries().iter().map(ParamInfo::leaf).collect();
        names.extend(["teeth", "deg", "share", "s", "", "planets.x"]);
        for e in entries() {
            for n in &names {
                assert_eq!(e.leaf_is(n), e.leaf() == *n, "{} against {n}", e.pattern);
            }
        }
    }

    #[test]
    fn leaves_are_unique() {
        let mut leaves: Vec<&str> = entries().iter().map(ParamInfo::leaf).collect();
        leaves.sort();
        let n = leaves.len();
        leaves.dedup();
        assert_eq!(leaves.len(), n, "the validator names fields by leaf");
    }

    #[test]
    fn the_registry_covers_exactly_the_file_format() {
        // Leaf paths of a serialised gearbox with every optional list present.
        let mut gb = super::super::preset("feki2017-case1").unwrap();
        for s in [&mut gb.stage1].into_iter().chain(gb.stage2.as_mut()) {
            s.spacing_deg = Some(vec![0.0, 120.0, 240.0]);
            s.load_share = Some(vec![1.0; 3]);
            s.mesh_amplitudes = Some(vec![1.0]);
            s.mesh_phases_deg = Some(vec![0.0]);
            s.overlap_ratio = Some(1.3);
            // The fault fields are written only when they differ from no fault.
            s.fault_member = crate::gearbox::FaultMember::Sun;
            s.fault_planet = 2;
            s.fault_depth = 0.1;
            s.fault_width = 0.5;
            s.fault_angle_deg = 3.0;
            s.bodies = crate::gearbox::BodySource::FromGeometry;
        }
        gb.lumped.rayleigh_hz = vec![100.0, 1000.0];
        let tree = toml::Value::try_from(&gb).unwrap();
        let mut from_serde: Vec<String> = super::super::overrides::leaves(&tree)
            .into_iter()
            .map(|(p, _)| p)
            .collect();
        from_serde.sort();
        let registry: Vec<String> = all().iter().map(|p| p.path.clone()).collect();
        assert_eq!(registry, from_serde);
        // And each getter reads back what serde wrote.
        for (path, v) in super::super::overrides::leaves(&tree) {
            let p = resolve(&path).unwrap();
            assert_eq!(p.get(&gb), Some(p.value_from_toml(&v).unwrap()), "{path}");
        }
    }

    #[test]
    fn setting_then_getting_round_trips_for_every_path() {
        let mut base = super::super::preset("feki2017-case1").unwrap();
        // Explicit lists, so that no getter's default depends on another parameter.
        for s in [&mut base.stage1].into_iter().chain(base.stage2.as_mut()) {
            s.spacing_deg = Some(vec![0.0, 120.0, 240.0]);
            s.load_share = Some(vec![1.0; 3]);
        }
        for p in all() {
            let v = match p.kind() {
                ParamKind::Integer => ParamValue::Int(7),
                ParamKind::Float => ParamValue::Float(0.125),
                ParamKind::FloatList => ParamValue::List(vec![0.0, 90.0]),
                ParamKind::String => match p.info.rule {
                    Rule::Choice(c) => ParamValue::Text(c[1].into()),
                    _ => ParamValue::Text("x".into()),
                },
            };
            let mut gb = base.clone();
            p.set(&mut gb, &v).unwrap();
            assert_eq!(p.get(&gb), Some(v.clone()), "{}", p.path);
            // Every other path is untouched.
            for q in all().iter().filter(|q| q.path != p.path) {
                assert_eq!(q.get(&gb), q.get(&base), "{} changed {}", p.path, q.path);
            }
        }
    }

    #[test]
    fn wrong_types_and_choices_are_refused_with_the_path() {
        let mut gb = super::super::preset("feki2017-case1").unwrap();
        let teeth = resolve("stage1.ring_teeth").unwrap();
        let e = teeth.set(&mut gb, &ParamValue::Float(150.5)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "stage1.ring_teeth: expected an integer, found 150.5"
        );
        let a = resolve("assembly").unwrap();
        let e = a
            .set(&mut gb, &ParamValue::Text("maybe".into()))
            .unwrap_err();
        assert!(e.to_string().contains("expected one of `require`"), "{e}");
        let e = resolve("stage1.ring_teth").unwrap_err();
        assert!(e.to_string().contains("nearest: stage1.ring_teeth"), "{e}");
        gb.stage2 = None;
        let e = resolve("stage2.planets")
            .unwrap()
            .set(&mut gb, &ParamValue::Int(4))
            .unwrap_err();
        assert!(matches!(e, ParamError::NoStage { .. }));
    }

    #[test]
    fn planets_alone_resets_the_lists_of_that_stage_only() {
        let mut gb = super::super::preset("feki2017-case1").unwrap();
        gb.stage1.spacing_deg = Some(vec![0.0, 118.0, 242.0]);
        gb.stage2.as_mut().unwrap().spacing_deg = Some(vec![0.0, 118.0, 242.0]);
        let n = resolve("stage1.planets").unwrap();
        let share = resolve("stage1.load_share").unwrap();
        let shares = ParamValue::List(vec![1.0, 2.0, 3.0, 4.0]);
        apply(&mut gb, [(&n, &ParamValue::Int(4)), (&share, &shares)]).unwrap();
        assert_eq!(gb.stage1.spacing_deg, None);
        assert_eq!(gb.stage1.load_share, Some(vec![1.0, 2.0, 3.0, 4.0]));
        assert!(gb.stage2.unwrap().spacing_deg.is_some());
    }
}
