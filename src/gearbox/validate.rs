//! Validation of a [`Gearbox`] into a [`Design`]: every invalid value is reported with its
//! field path and value, and nothing invalid reaches the models.

use super::assembly;
use super::bodies;
use super::design::{Design, MeshVibration, StageDesign};
use super::fault::{FaultDesign, FaultMember};
use super::geometry::{overlap_ratio, StageGeometry};
use super::invalid::{fmt_value, InvalidField, MAX_PLANETS, MAX_SENSORS, MAX_TEETH};
use super::model::{
    Body, BodyName, BodySource, DampingModel, Gearbox, IntermodPairing, LumpedSettings,
    SensorSettings, Stage,
};
use super::registry::{self, Param, Rule};
use crate::group::{classify, equal_spacing_deg, Tolerances};
use crate::param::ParamValue;

fn fmt_list(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|&x| fmt_value(x)).collect();
    format!("[{}]", items.join(", "))
}

fn bad(field: &str, value: impl Into<String>, reason: impl Into<String>) -> InvalidField {
    InvalidField {
        field: field.to_string(),
        value: value.into(),
        reason: reason.into(),
    }
}

/// The registry entry of a validated field (named by path or leaf).
fn entry_of(field: &str) -> &'static registry::ParamInfo {
    let leaf = field.rsplit('.').next().unwrap_or(field);
    registry::by_leaf(leaf).expect("validated fields are registry leaves")
}

/// Checks a number against the domain its registry entry gives (`$field` is the path or
/// leaf name, prefixed by the caller on error). The entry is looked up once per process and
/// call site, so validation costs no registry search per design.
macro_rules! num {
    ($field:literal, $x:expr $(,)?) => {{
        static INFO: std::sync::OnceLock<&'static registry::ParamInfo> = std::sync::OnceLock::new();
        registry::check_number(*INFO.get_or_init(|| entry_of($field)), $field, $x)
    }};
}

/// Checks one parameter value on its own: type and domain (no cross-field conditions). Used
/// for sweep axes, so that an impossible value is refused before anything runs.
pub fn check_value(param: &Param, v: &ParamValue) -> Result<(), InvalidField> {
    let path = param.path();
    let wrong = |what: &str| bad(path, v.to_string(), format!("must be {what}"));
    let list = || v.as_list().ok_or_else(|| wrong("a list of numbers"));
    match param.info().rule {
        Rule::Teeth => check_teeth(path, v.as_int().ok_or_else(|| wrong("an integer"))?).map(drop),
        Rule::Planets => {
            check_planets(path, v.as_int().ok_or_else(|| wrong("an integer"))?).map(drop)
        }
        Rule::Number { .. } | Rule::Finite => registry::check_number(
            param.info(),
            path,
            v.as_f64().ok_or_else(|| wrong("a number"))?,
        )
        .map(drop),
        Rule::Angles => {
            let xs = list()?;
            let n = xs.len().max(1);
            check_spacing(path, xs, n, &Tolerances::default()).map(drop)
        }
        Rule::Shares => check_shares(path, list()?, None).map(drop),
        Rule::Amplitudes => check_amplitudes(path, list()?).map(drop),
        Rule::Phases => {
            let xs = list()?;
            if xs.iter().any(|x| !x.is_finite()) {
                return Err(bad(path, fmt_list(xs), "phases must be finite"));
            }
            Ok(())
        }
        Rule::Choice(options) => match v.as_text() {
            Some(s) if options.contains(&s) => Ok(()),
            _ => Err(bad(
                path,
                v.to_string(),
                format!("must be one of {}", options.join(", ")),
            )),
        },
        Rule::Text => v.as_text().map(drop).ok_or_else(|| wrong("a string")),
        Rule::AnchorFrequencies => check_anchors(path, list()?),
        Rule::SensorAngles => check_sensor_angles(path, list()?),
    }
}

/// Checks the sensors' angles: 1 to [`MAX_SENSORS`] finite numbers.
fn check_sensor_angles(field: &str, a: &[f64]) -> Result<(), InvalidField> {
    if a.is_empty() || a.len() > MAX_SENSORS || !a.iter().all(|x| x.is_finite()) {
        return Err(bad(
            field,
            fmt_list(a),
            format!("needs 1 to {MAX_SENSORS} finite angles in degrees (one per sensor)"),
        ));
    }
    Ok(())
}

/// Checks the sensor settings.
fn sensor(s: &SensorSettings) -> Result<(), InvalidField> {
    num!("sensor.cosine_power", s.cosine_power)?;
    num!("sensor.fixed_gain", s.fixed_gain)?;
    check_sensor_angles("sensor.angles_deg", &s.angles_deg)
}

/// Checks Rayleigh anchor frequencies: none, or two increasing, positive, finite values.
fn check_anchors(field: &str, f: &[f64]) -> Result<(), InvalidField> {
    let ok = f.is_empty()
        || (f.len() == 2 && f.iter().all(|x| x.is_finite() && *x > 0.0) && f[0] < f[1]);
    if ok {
        Ok(())
    } else {
        Err(bad(
            field,
            fmt_list(f),
            "needs two increasing positive frequencies in Hz (or none: from the modes)",
        ))
    }
}

/// Checks the lumped-model settings.
fn lumped(l: &LumpedSettings) -> Result<(), InvalidField> {
    num!("lumped.input_torque_nm", l.input_torque_nm)?;
    num!("lumped.damping_ratio", l.damping_ratio)?;
    num!("lumped.dt_s", l.dt_s)?;
    num!("lumped.transient_s", l.transient_s)?;
    num!("lumped.mesh_harmonics", l.mesh_harmonics as f64)?;
    check_anchors("lumped.rayleigh_hz", &l.rayleigh_hz)?;
    if l.damping == DampingModel::Modal && !l.rayleigh_hz.is_empty() {
        return Err(bad(
            "lumped.rayleigh_hz",
            fmt_list(&l.rayleigh_hz),
            "anchors apply to Rayleigh damping only: set lumped.damping = \"rayleigh\"",
        ));
    }
    Ok(())
}

/// Checks a planet count (1 to [`MAX_PLANETS`]).
pub(crate) fn check_planets(field: &str, n: i64) -> Result<usize, InvalidField> {
    if !(1..=MAX_PLANETS).contains(&n) {
        return Err(bad(
            field,
            n.to_string(),
            format!("planet count must be an integer from 1 to {MAX_PLANETS}"),
        ));
    }
    Ok(n as usize)
}

/// Checks planet angles: one per planet, finite, in `[0, 360)`, the first at 0 (within the
/// spacing tolerance; it is then set to exactly 0), strictly increasing.
pub(crate) fn check_spacing(
    field: &str,
    v: &[f64],
    n: usize,
    tol: &Tolerances,
) -> Result<Vec<f64>, InvalidField> {
    if v.len() != n {
        return Err(bad(
            field,
            fmt_list(v),
            format!(
                "needs one angle per planet: {} given, planets = {n}",
                v.len()
            ),
        ));
    }
    if let Some(&x) = v
        .iter()
        .find(|x| !x.is_finite() || **x < 0.0 || **x >= 360.0)
    {
        return Err(bad(
            field,
            fmt_list(v),
            format!("angle {} is outside [0, 360) deg", fmt_value(x)),
        ));
    }
    if v[0].abs() > tol.spacing_tol_deg {
        return Err(bad(
            field,
            fmt_list(v),
            "the first planet is the reference and must be at 0 deg",
        ));
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(bad(
            field,
            fmt_list(v),
            format!(
                "angles must be strictly increasing ({} then {})",
                fmt_value(w[0]),
                fmt_value(w[1])
            ),
        ));
    }
    let mut v = v.to_vec();
    v[0] = 0.0;
    Ok(v)
}

/// Checks a tooth count (3 to [`MAX_TEETH`]).
pub(crate) fn check_teeth(field: &str, z: i64) -> Result<u32, InvalidField> {
    if !(3..=MAX_TEETH).contains(&z) {
        return Err(bad(
            field,
            z.to_string(),
            format!("teeth must be an integer from 3 to {MAX_TEETH}"),
        ));
    }
    Ok(z as u32)
}

fn check_shares(field: &str, v: &[f64], n: Option<usize>) -> Result<Vec<f64>, InvalidField> {
    if let Some(n) = n {
        if v.len() != n {
            return Err(bad(
                field,
                fmt_list(v),
                format!(
                    "needs one share per planet: {} given, planets = {n}",
                    v.len()
                ),
            ));
        }
    }
    if v.iter().any(|x| !x.is_finite() || *x < 0.0) || v.iter().sum::<f64>() <= 0.0 {
        return Err(bad(
            field,
            fmt_list(v),
            "shares must be finite, non-negative and not all zero",
        ));
    }
    Ok(v.to_vec())
}

fn check_amplitudes(field: &str, a: &[f64]) -> Result<(), InvalidField> {
    if a.is_empty() || a.len() > 1000 || a.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err(bad(
            field,
            fmt_list(a),
            "needs 1 to 1000 finite, non-negative amplitudes",
        ));
    }
    Ok(())
}

fn body(prefix: &str, b: &Body) -> Result<Body, InvalidField> {
    body_fields(b).map_err(|e| e.prefixed(prefix))
}

/// The stage's four bodies `[carrier, ring, sun, planet]`, each checked as given, then with
/// masses and inertias from the geometry under `bodies = "from-geometry"` ([`bodies`]).
fn stage_bodies(s: &Stage, g: &StageGeometry) -> Result<[Body; 4], InvalidField> {
    let given = [
        body(BodyName::Carrier.as_str(), &s.carrier)?,
        body(BodyName::Ring.as_str(), &s.ring)?,
        body(BodyName::Sun.as_str(), &s.sun)?,
        body(BodyName::Planet.as_str(), &s.planet)?,
    ];
    Ok(match s.bodies {
        BodySource::AsGiven => given,
        BodySource::FromGeometry => bodies::from_geometry(g, given),
    })
}

fn body_fields(b: &Body) -> Result<Body, InvalidField> {
    num!("mass_kg", b.mass_kg)?;
    num!("i_over_rb2_kg", b.i_over_rb2_kg)?;
    num!("j_over_rb2_kg", b.j_over_rb2_kg)?;
    num!("k_radial", b.k_radial)?;
    num!("k_axial", b.k_axial)?;
    num!("k_tilt", b.k_tilt)?;
    num!("k_torsion", b.k_torsion)?;
    Ok(*b)
}

/// The stage's tooth fault: depth and width in range, the planet one of the stage's, the dips
/// of one contact no wider than their spacing (a planet's two flanks share its `Zp` mesh
/// periods, so each dip is at most `Zp / 2` wide there).
fn fault(
    s: &Stage,
    n: usize,
    teeth: [u32; 3],
    spacing_deg: &[f64],
) -> Result<Option<FaultDesign>, InvalidField> {
    let depth = num!("fault_depth", s.fault_depth)?;
    let width = num!("fault_width", s.fault_width)?;
    let angle = num!("fault_angle_deg", s.fault_angle_deg)?;
    if s.fault_planet < 1 || s.fault_planet > n as i64 {
        return Err(bad(
            "fault_planet",
            s.fault_planet.to_string(),
            format!("must be a planet of the stage, 1 to {n}"),
        ));
    }
    let name = s.fault_member.as_str();
    let (z, flanks) = match s.fault_member {
        FaultMember::Sun => (teeth[0], 1.0),
        FaultMember::Planet => (teeth[1], 2.0),
        FaultMember::Ring => (teeth[2], 1.0),
        FaultMember::None => (u32::MAX, 1.0),
    };
    if width > f64::from(z) / flanks {
        return Err(bad(
            "fault_width",
            fmt_value(width),
            format!(
                "the dips of a {name} fault repeat every {} mesh periods{}: at most {}",
                z,
                if flanks > 1.0 { " on two flanks" } else { "" },
                fmt_value(f64::from(z) / flanks)
            ),
        ));
    }
    Ok(FaultDesign::new(
        s.fault_member,
        (s.fault_planet - 1) as usize,
        depth,
        width,
        angle,
        teeth,
        spacing_deg,
        s.sensor_angle_deg,
    ))
}

fn stage(index: u8, s: &Stage, sun_hz: f64, gb: &Gearbox) -> Result<StageDesign, InvalidField> {
    stage_fields(index, s, sun_hz, gb)
        .map_err(|e| e.prefixed(if index == 1 { "stage1" } else { "stage2" }))
}

/// Sets the fields of `d` that [`stage_fields`] only range-checks and copies from `s` (mesh
/// stiffnesses, bodies), checking them in the order `stage_fields` does, so the first error is
/// the same.
fn patch_copied(index: u8, d: &mut StageDesign, s: &Stage) -> Result<(), InvalidField> {
    let patch = |d: &mut StageDesign| -> Result<(), InvalidField> {
        d.sun_mesh_stiffness = num!("sun_mesh_stiffness", s.sun_mesh_stiffness)?;
        d.ring_mesh_stiffness = num!("ring_mesh_stiffness", s.ring_mesh_stiffness)?;
        // A hit has the memo's geometry and body source (they are compared, not copied).
        [d.carrier, d.ring, d.sun, d.planet] = stage_bodies(s, &d.geometry)?;
        Ok(())
    };
    patch(d).map_err(|e| e.prefixed(if index == 1 { "stage1" } else { "stage2" }))
}

/// Copies into `memo`'s stages the fields [`patch_copied`] sets from `gb`'s, then compares
/// the whole gearboxes (the derived `PartialEq`, so a field added to [`Gearbox`] or [`Stage`]
/// later is never left out): whether `gb` validates to `memo`'s design but for those fields.
/// Allocates nothing. It must copy no field that [`patch_copied`] does not set (that field
/// would keep the memo's value on a hit); the unit test varies each one it sets.
fn same_but_copied(memo: &mut Gearbox, gb: &Gearbox) -> bool {
    fn copy(m: &mut Stage, s: &Stage) {
        m.sun_mesh_stiffness = s.sun_mesh_stiffness;
        m.ring_mesh_stiffness = s.ring_mesh_stiffness;
        m.carrier = s.carrier;
        m.ring = s.ring;
        m.sun = s.sun;
        m.planet = s.planet;
    }
    copy(&mut memo.stage1, &gb.stage1);
    if let (Some(m), Some(s)) = (memo.stage2.as_mut(), gb.stage2.as_ref()) {
        copy(m, s);
    }
    memo == gb
}

/// Field names are leaves here (no allocation); [`stage`] prefixes them on error.
fn stage_fields(
    index: u8,
    s: &Stage,
    sun_hz: f64,
    gb: &Gearbox,
) -> Result<StageDesign, InvalidField> {
    let tol = gb.classification;

    let zs = check_teeth("sun_teeth", s.sun_teeth)?;
    let zp = check_teeth("planet_teeth", s.planet_teeth)?;
    let zr = check_teeth("ring_teeth", s.ring_teeth)?;
    if zr <= zs || zr <= zp {
        return Err(bad(
            "ring_teeth",
            zr.to_string(),
            format!("the ring must have more teeth than the sun ({zs}) and the planets ({zp})"),
        ));
    }
    let n = check_planets("planets", s.planets)?;
    let spacing_deg = match &s.spacing_deg {
        None => equal_spacing_deg(n),
        Some(v) => check_spacing("spacing_deg", v, n, &tol)?,
    };
    let load_share = match &s.load_share {
        None => vec![1.0; n],
        Some(v) => check_shares("load_share", v, Some(n))?,
    };
    let sun_mesh_stiffness = num!("sun_mesh_stiffness", s.sun_mesh_stiffness)?;
    let ring_mesh_stiffness = num!("ring_mesh_stiffness", s.ring_mesh_stiffness)?;
    let pressure = num!("pressure_deg", s.pressure_deg)?;
    let helix = num!("helix_deg", s.helix_deg)?;
    let module = num!("module_mm", s.module_mm)?;
    let face = num!("face_width_mm", s.face_width_mm)?;
    let geometry = StageGeometry::new(
        [zs, zp, zr],
        module * 1e-3,
        face * 1e-3,
        helix.to_radians(),
        pressure.to_radians(),
    );
    let ea = num!("profile_contact_ratio", s.profile_contact_ratio)?;
    let eb = match s.overlap_ratio {
        Some(eb) => {
            let eb = num!("overlap_ratio", eb)?;
            if helix == 0.0 && eb > 0.0 {
                return Err(bad(
                    "overlap_ratio",
                    fmt_value(eb),
                    "a spur stage (helix_deg = 0) has no face overlap: leave overlap_ratio out (it follows from face_width_mm) or set it to 0",
                ));
            }
            eb
        }
        None => {
            // In mm, as given: the presets' face widths give exactly their overlap ratio.
            let eb = overlap_ratio(face, helix.to_radians(), module);
            num!("overlap_ratio", eb).map_err(|_| {
                bad(
                    "face_width_mm",
                    fmt_value(face),
                    format!(
                        "gives the overlap ratio b sin(beta) / (pi m_n) = {} (helix_deg = {}, module_mm = {}), above 20; narrow the face or give overlap_ratio",
                        fmt_value(eb),
                        fmt_value(helix),
                        fmt_value(module)
                    ),
                )
            })?
        }
    };
    if ea + eb < 1.0 {
        return Err(bad(
            "profile_contact_ratio",
            fmt_value(ea),
            format!(
                "the total contact ratio {} + {} is below 1: the mesh would lose contact",
                fmt_value(ea),
                fmt_value(eb)
            ),
        ));
    }
    num!("sun_ring_phase", s.sun_ring_phase)?;
    num!("sensor_angle_deg", s.sensor_angle_deg)?;
    let window_factor = num!("window_factor", s.window_factor)?;
    let sensor_gain = num!("sensor_gain", s.sensor_gain)?;
    if window_factor > n as f64 {
        return Err(bad(
            "window_factor",
            fmt_value(window_factor),
            format!("the window (Tc/N) * factor must fit in one carrier period: at most N = {n}"),
        ));
    }
    let mesh_vibration = match (&s.mesh_amplitudes, &s.mesh_phases_deg) {
        (None, None) => MeshVibration::Waveform,
        (None, Some(ph)) => {
            return Err(bad(
                "mesh_phases_deg",
                fmt_list(ph),
                "needs mesh_amplitudes as well",
            ));
        }
        (Some(a), ph) => {
            check_amplitudes("mesh_amplitudes", a)?;
            let phases = match ph {
                None => vec![0.0; a.len()],
                Some(ph) if ph.len() == a.len() && ph.iter().all(|x| x.is_finite()) => ph.clone(),
                Some(ph) => {
                    return Err(bad(
                        "mesh_phases_deg",
                        fmt_list(ph),
                        format!(
                            "needs one finite phase per amplitude ({} amplitudes)",
                            a.len()
                        ),
                    ))
                }
            };
            MeshVibration::Explicit(
                a.iter()
                    .zip(&phases)
                    .map(|(&a, &p)| (a, p.to_radians()))
                    .collect(),
            )
        }
    };

    let fault = fault(s, n, [zs, zp, zr], &spacing_deg)?;
    let [carrier, ring, sun, planet] = stage_bodies(s, &geometry)?;
    let carrier_hz = sun_hz * f64::from(zs) / f64::from(zs + zr);
    Ok(StageDesign {
        index,
        sun_teeth: zs,
        planet_teeth: zp,
        ring_teeth: zr,
        classification: classify(zr, &spacing_deg, &tol),
        fault,
        spacing_deg,
        load_share,
        sun_mesh_stiffness,
        ring_mesh_stiffness,
        pressure_rad: pressure.to_radians(),
        helix_rad: helix.to_radians(),
        geometry,
        profile_contact_ratio: ea,
        overlap_ratio: eb,
        sun_ring_phase: s.sun_ring_phase.rem_euclid(1.0),
        sensor_angle_rad: s.sensor_angle_deg.to_radians(),
        window_factor,
        sensor_gain,
        mesh_vibration,
        body_source: s.bodies,
        carrier,
        ring,
        sun,
        planet,
        sun_hz,
        carrier_hz,
        mesh_hz: f64::from(zr) * carrier_hz,
    })
}

impl Gearbox {
    /// [`Gearbox::validate`] with the caller's memo (the last gearbox validated with it and
    /// its design): a gearbox equal to the memo's but for its stages' mesh stiffnesses and
    /// bodies (a sweep over those) takes the memo's design with those fields checked and set
    /// in place, so the geometry, spacing, classification, fault and mounting are validated
    /// once, not once per job, and no design is copied (issue 14). A sweep worker keeps one
    /// memo and borrows the design. The design and the first error are those of
    /// [`Gearbox::validate`] (a unit test compares both). The memo holds this gearbox's design
    /// afterwards (or, after an error, a design whose copied fields the next hit sets again).
    pub fn validate_reusing<'m>(
        &self,
        memo: &'m mut Option<(Gearbox, Design)>,
    ) -> Result<&'m Design, InvalidField> {
        let hit = match memo.as_mut() {
            Some((g, _)) => same_but_copied(g, self),
            None => false,
        };
        if !hit {
            let d = self.validate()?;
            *memo = Some((self.clone(), d));
        } else if let Some((_, d)) = memo.as_mut() {
            patch_copied(1, &mut d.stages[0], &self.stage1)?;
            if let (Some(s2), Some(d2)) = (&self.stage2, d.stages.get_mut(1)) {
                patch_copied(2, d2, s2)?;
            }
        }
        Ok(&memo.as_ref().expect("set above").1)
    }

    /// Validates every field and derives the kinematics (docs/models/conventions.md).
    pub fn validate(&self) -> Result<Design, InvalidField> {
        let input = num!("input_speed_hz", self.input_speed_hz)?;
        let tol = self.classification;
        num!("classification.spacing_tol_deg", tol.spacing_tol_deg)?;
        num!("classification.phase_tol", tol.phase_tol)?;
        let ph = self.phenomenological;
        num!("phenomenological.intermod_depth", ph.intermod_depth)?;
        num!("coupling.axial_stiffness", self.coupling.axial_stiffness)?;
        num!(
            "coupling.torsional_stiffness",
            self.coupling.torsional_stiffness,
        )?;
        lumped(&self.lumped)?;
        sensor(&self.sensor)?;

        let s1 = stage(1, &self.stage1, input, self)?;
        let mut stages = vec![s1];
        if let Some(s2) = &self.stage2 {
            let fs2 = stages[0].carrier_hz;
            stages.push(stage(2, s2, fs2, self)?);
        }
        if ph.intermod_pairing == IntermodPairing::Paired
            && stages.len() == 2
            && stages[0].planets() != stages[1].planets()
        {
            return Err(bad(
                "phenomenological.intermod_pairing",
                "\"paired\"",
                format!(
                    "pairs planet i of stage 1 with planet i of stage 2, but the stages have {} and {} planets; use \"common\" or \"auto\"",
                    stages[0].planets(),
                    stages[1].planets()
                ),
            ));
        }
        let problems = stages
            .iter()
            .flat_map(|s| assembly::problems(s, &tol))
            .collect();
        Ok(Design {
            name: self.name.clone(),
            input_speed_hz: input,
            stages,
            assembly: self.assembly,
            tolerances: tol,
            phenomenological: ph,
            coupling: self.coupling,
            lumped: self.lumped.clone(),
            sensor: self.sensor.clone(),
            problems,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo gives what validating from scratch gives, design or first error, whatever
    /// changed since the gearbox it remembers.
    #[test]
    fn the_design_memo_equals_validating_from_scratch() {
        let gb = super::super::presets::preset("feki2017-case1").unwrap();
        let mut cases: Vec<Gearbox> = Vec::new();
        let mut push = |f: &dyn Fn(&mut Gearbox)| {
            let mut g = gb.clone();
            f(&mut g);
            cases.push(g);
        };
        push(&|_| {});
        push(&|g| g.stage1.ring_mesh_stiffness *= 1.5);
        push(&|g| g.stage1.sun_mesh_stiffness = 3.0e8);
        push(&|g| g.stage1.sun_mesh_stiffness = -1.0);
        push(&|g| g.stage1.ring_mesh_stiffness = f64::NAN);
        push(&|g| g.stage1.planet.mass_kg = 0.0);
        push(&|g| {
            g.stage1.sun_mesh_stiffness = -1.0;
            g.stage1.carrier.k_radial = -2.0;
        });
        push(&|g| {
            // Both stages wrong: stage 1's error comes first.
            g.stage1.ring.k_axial = -1.0;
            g.stage2.as_mut().unwrap().sun_mesh_stiffness = 0.0;
        });
        push(&|g| g.stage2.as_mut().unwrap().ring_mesh_stiffness = 4.0e8);
        push(&|g| g.stage2.as_mut().unwrap().planet.k_torsion = f64::INFINITY);
        push(&|g| g.stage1.carrier.k_torsion = 1.0e9);
        push(&|g| g.stage1.sun.mass_kg *= 2.0);
        push(&|g| g.stage1.bodies = BodySource::FromGeometry);
        push(&|g| {
            g.stage1.bodies = BodySource::FromGeometry;
            g.stage1.sun.mass_kg *= 3.0;
            g.stage1.planet.k_radial *= 2.0;
        });
        push(&|g| {
            g.stage1.bodies = BodySource::FromGeometry;
            g.stage1.module_mm = 10.0;
        });
        push(&|g| g.stage2.as_mut().unwrap().carrier.k_tilt *= 3.0);
        push(&|g| g.stage1.ring_teeth += 1);
        push(&|g| g.stage1.spacing_deg = Some(vec![0.0, 118.0, 242.0]));
        push(&|g| {
            g.stage1.spacing_deg = Some(vec![0.0, 118.0, 242.0]);
            g.stage1.ring_mesh_stiffness = 2.0e8;
        });
        push(&|g| g.stage1.pressure_deg = 95.0);
        push(&|g| {
            g.stage1.pressure_deg = 95.0;
            g.stage1.ring_mesh_stiffness = 2.0e8;
        });
        push(&|g| g.stage1.fault_member = FaultMember::Sun);
        push(&|g| {
            g.stage1.fault_member = FaultMember::Sun;
            g.stage1.sun_mesh_stiffness = 9.0e8;
        });
        push(&|g| g.input_speed_hz = 12.0);
        push(&|g| g.coupling.axial_stiffness = -5.0);
        push(&|g| g.stage2 = None);
        push(&|g| {
            g.stage2 = None;
            g.stage1.ring_mesh_stiffness = 7.0e8;
        });
        let mut hits = 0;
        let mut memo = None;
        // Every case after every other, so each meets the memo of each.
        for a in &cases {
            for b in &cases {
                for g in [a, b] {
                    let memo_before = memo.as_ref().is_some_and(|(k, _): &(Gearbox, Design)| {
                        same_but_copied(&mut k.clone(), g)
                    });
                    assert_eq!(
                        g.validate_reusing(&mut memo).cloned(),
                        g.validate(),
                        "{g:?}"
                    );
                    hits += usize::from(memo_before);
                }
            }
        }
        // The memo was used, not only filled.
        assert!(hits > cases.len() * 4, "{hits} hits");
    }
}
