//! Validation of a [`Gearbox`] into a [`Design`]: every invalid value is reported with its
//! field path and value, and nothing invalid reaches the models.

use super::assembly;
use super::design::{Design, MeshVibration, StageDesign};
use super::model::{Body, Gearbox, IntermodPairing, Stage, Tolerances};
use crate::group::{classify, equal_spacing_deg};

/// A gearbox value that is not allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {reason}")]
pub struct InvalidField {
    /// Parameter path, e.g. `stage1.ring_teeth`.
    pub field: String,
    /// The offending value as written.
    pub value: String,
    /// What is wrong, with a hint where one helps.
    pub reason: String,
}

/// Formats a float the way a user would write it.
pub fn fmt_value(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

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

/// Most teeth a gear may have before the value is taken for a typing mistake.
pub const MAX_TEETH: i64 = 10_000;
/// Most planets a stage may have.
pub const MAX_PLANETS: i64 = 100;

/// Checks a planet count (1 to [`MAX_PLANETS`]).
pub fn check_planets(field: &str, n: i64) -> Result<usize, InvalidField> {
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
pub fn check_spacing(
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
pub fn check_teeth(field: &str, z: i64) -> Result<u32, InvalidField> {
    if !(3..=MAX_TEETH).contains(&z) {
        return Err(bad(
            field,
            z.to_string(),
            format!("teeth must be an integer from 3 to {MAX_TEETH}"),
        ));
    }
    Ok(z as u32)
}

/// A finite number in `[lo, hi]` (or `(lo, hi]` when `open_lo`).
fn ranged(
    field: &str,
    x: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
    unit: &str,
) -> Result<f64, InvalidField> {
    let ok = x.is_finite() && (if open_lo { x > lo } else { x >= lo }) && x <= hi;
    if ok {
        return Ok(x);
    }
    let lo_s = fmt_value(lo);
    let hi_s = fmt_value(hi);
    let range = if open_lo {
        format!("greater than {lo_s} and at most {hi_s}")
    } else {
        format!("from {lo_s} to {hi_s}")
    };
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Err(bad(
        field,
        fmt_value(x),
        format!("must be a finite number {range}{unit}"),
    ))
}

fn positive(field: &str, x: f64, hi: f64, unit: &str) -> Result<f64, InvalidField> {
    ranged(field, x, 0.0, hi, true, unit)
}

fn non_negative(field: &str, x: f64, hi: f64, unit: &str) -> Result<f64, InvalidField> {
    ranged(field, x, 0.0, hi, false, unit)
}

/// Largest stiffness accepted, N/m.
pub const MAX_STIFFNESS: f64 = 1e14;

fn body(prefix: &str, b: &Body) -> Result<Body, InvalidField> {
    let f = |name: &str| format!("{prefix}.{name}");
    positive(&f("mass_kg"), b.mass_kg, 1e8, "kg")?;
    positive(&f("i_over_rb2_kg"), b.i_over_rb2_kg, 1e8, "kg")?;
    positive(&f("j_over_rb2_kg"), b.j_over_rb2_kg, 1e8, "kg")?;
    non_negative(&f("k_radial"), b.k_radial, MAX_STIFFNESS, "N/m")?;
    non_negative(&f("k_axial"), b.k_axial, MAX_STIFFNESS, "N/m")?;
    non_negative(&f("k_tilt"), b.k_tilt, MAX_STIFFNESS, "N/m")?;
    non_negative(&f("k_torsion"), b.k_torsion, MAX_STIFFNESS, "N/m")?;
    Ok(*b)
}

fn stage(index: u8, s: &Stage, sun_hz: f64, gb: &Gearbox) -> Result<StageDesign, InvalidField> {
    let p = format!("stage{index}");
    let f = |name: &str| format!("{p}.{name}");
    let tol = gb.classification;

    let zs = check_teeth(&f("sun_teeth"), s.sun_teeth)?;
    let zp = check_teeth(&f("planet_teeth"), s.planet_teeth)?;
    let zr = check_teeth(&f("ring_teeth"), s.ring_teeth)?;
    if zr <= zs || zr <= zp {
        return Err(bad(
            &f("ring_teeth"),
            zr.to_string(),
            format!("the ring must have more teeth than the sun ({zs}) and the planets ({zp})"),
        ));
    }
    let n = check_planets(&f("planets"), s.planets)?;

    let spacing_deg = match &s.spacing_deg {
        None => equal_spacing_deg(n),
        Some(v) => check_spacing(&f("spacing_deg"), v, n, &tol)?,
    };

    let load_share = match &s.load_share {
        None => vec![1.0; n],
        Some(v) => {
            let field = f("load_share");
            if v.len() != n {
                return Err(bad(
                    &field,
                    fmt_list(v),
                    format!(
                        "needs one share per planet: {} given, planets = {n}",
                        v.len()
                    ),
                ));
            }
            if v.iter().any(|x| !x.is_finite() || *x < 0.0) || v.iter().sum::<f64>() <= 0.0 {
                return Err(bad(
                    &field,
                    fmt_list(v),
                    "shares must be finite, non-negative and not all zero",
                ));
            }
            v.clone()
        }
    };

    let sun_mesh_stiffness = positive(
        &f("sun_mesh_stiffness"),
        s.sun_mesh_stiffness,
        MAX_STIFFNESS,
        "N/m",
    )?;
    let ring_mesh_stiffness = positive(
        &f("ring_mesh_stiffness"),
        s.ring_mesh_stiffness,
        MAX_STIFFNESS,
        "N/m",
    )?;
    let pressure = ranged(&f("pressure_deg"), s.pressure_deg, 0.0, 45.0, true, "deg")?;
    let helix = ranged(&f("helix_deg"), s.helix_deg, 0.0, 60.0, false, "deg")?;
    if helix >= 60.0 {
        return Err(bad(
            &f("helix_deg"),
            fmt_value(helix),
            "must be below 60 deg",
        ));
    }
    let ea = positive(
        &f("profile_contact_ratio"),
        s.profile_contact_ratio,
        10.0,
        "",
    )?;
    let eb = non_negative(&f("overlap_ratio"), s.overlap_ratio, 20.0, "")?;
    if ea + eb < 1.0 {
        return Err(bad(
            &f("profile_contact_ratio"),
            fmt_value(ea),
            format!(
                "the total contact ratio {} + {} is below 1: the mesh would lose contact",
                fmt_value(ea),
                fmt_value(eb)
            ),
        ));
    }
    if !s.sun_ring_phase.is_finite() {
        return Err(bad(
            &f("sun_ring_phase"),
            fmt_value(s.sun_ring_phase),
            "must be a finite number of mesh periods",
        ));
    }
    if !s.sensor_angle_deg.is_finite() {
        return Err(bad(
            &f("sensor_angle_deg"),
            fmt_value(s.sensor_angle_deg),
            "must be a finite angle in degrees",
        ));
    }
    let window_factor = ranged(
        &f("window_factor"),
        s.window_factor,
        0.0,
        n as f64,
        true,
        "",
    )
    .map_err(|e| InvalidField {
        reason: format!(
            "{} (the window Tc/N * factor must fit in one carrier period)",
            e.reason
        ),
        ..e
    })?;

    let mesh_vibration = match (&s.mesh_amplitudes, &s.mesh_phases_deg) {
        (None, None) => MeshVibration::Waveform,
        (None, Some(ph)) => {
            return Err(bad(
                &f("mesh_phases_deg"),
                fmt_list(ph),
                "needs mesh_amplitudes as well",
            ));
        }
        (Some(a), ph) => {
            let field = f("mesh_amplitudes");
            if a.is_empty() || a.len() > 1000 || a.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err(bad(
                    &field,
                    fmt_list(a),
                    "needs 1 to 1000 finite, non-negative amplitudes",
                ));
            }
            let phases = match ph {
                None => vec![0.0; a.len()],
                Some(ph) => {
                    if ph.len() != a.len() || ph.iter().any(|x| !x.is_finite()) {
                        return Err(bad(
                            &f("mesh_phases_deg"),
                            fmt_list(ph),
                            format!(
                                "needs one finite phase per amplitude ({} amplitudes)",
                                a.len()
                            ),
                        ));
                    }
                    ph.clone()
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

    let carrier_hz = sun_hz * f64::from(zs) / f64::from(zs + zr);
    Ok(StageDesign {
        index,
        sun_teeth: zs,
        planet_teeth: zp,
        ring_teeth: zr,
        classification: classify(zr, &spacing_deg, &tol),
        spacing_deg,
        load_share,
        sun_mesh_stiffness,
        ring_mesh_stiffness,
        pressure_rad: pressure.to_radians(),
        helix_rad: helix.to_radians(),
        profile_contact_ratio: ea,
        overlap_ratio: eb,
        sun_ring_phase: s.sun_ring_phase.rem_euclid(1.0),
        sensor_angle_rad: s.sensor_angle_deg.to_radians(),
        window_factor,
        mesh_vibration,
        carrier: body(&f("carrier"), &s.carrier)?,
        ring: body(&f("ring"), &s.ring)?,
        sun: body(&f("sun"), &s.sun)?,
        planet: body(&f("planet"), &s.planet)?,
        sun_hz,
        carrier_hz,
        mesh_hz: f64::from(zr) * carrier_hz,
    })
}

impl Gearbox {
    /// Validates every field and derives the kinematics (physics.md section 1).
    pub fn validate(&self) -> Result<Design, InvalidField> {
        let input = positive("input_speed_hz", self.input_speed_hz, 1e5, "Hz")?;
        let tol = self.classification;
        ranged(
            "classification.spacing_tol_deg",
            tol.spacing_tol_deg,
            0.0,
            1.0,
            true,
            "deg",
        )?;
        ranged(
            "classification.phase_tol",
            tol.phase_tol,
            0.0,
            0.25,
            true,
            "tooth pitches",
        )?;
        let ph = self.phenomenological;
        non_negative(
            "phenomenological.intermod_depth",
            ph.intermod_depth,
            1e6,
            "",
        )?;
        non_negative(
            "coupling.axial_stiffness",
            self.coupling.axial_stiffness,
            MAX_STIFFNESS,
            "N/m",
        )?;
        non_negative(
            "coupling.torsional_stiffness",
            self.coupling.torsional_stiffness,
            MAX_STIFFNESS,
            "N/m",
        )?;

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
            problems,
        })
    }
}
