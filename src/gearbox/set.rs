//! Overrides applied to a typed [`Gearbox`] (the sweep's fast path: no TOML round trip per
//! job). Same paths and the same planet-count rule as [`super::overrides::apply`]; a test
//! checks that both give the same designs.

use super::model::{AssemblyPolicy, Body, Gearbox, IntermodPairing, Stage};
use super::overrides::Override;
use toml::Value;

fn int(path: &str, v: &Value) -> Result<i64, String> {
    v.as_integer()
        .ok_or_else(|| format!("{path}: expected an integer, found {v}"))
}

fn float(path: &str, v: &Value) -> Result<f64, String> {
    match v {
        Value::Integer(i) => Ok(*i as f64),
        Value::Float(f) => Ok(*f),
        _ => Err(format!("{path}: expected a number, found {v}")),
    }
}

fn list(path: &str, v: &Value) -> Result<Vec<f64>, String> {
    v.as_array()
        .ok_or_else(|| format!("{path}: expected a list of numbers, found {v}"))?
        .iter()
        .map(|x| float(path, x))
        .collect()
}

fn text<'a>(path: &str, v: &'a Value) -> Result<&'a str, String> {
    v.as_str()
        .ok_or_else(|| format!("{path}: expected a string, found {v}"))
}

fn set_body(b: &mut Body, path: &str, leaf: &str, v: &Value) -> Result<(), String> {
    let x = float(path, v)?;
    match leaf {
        "mass_kg" => b.mass_kg = x,
        "i_over_rb2_kg" => b.i_over_rb2_kg = x,
        "j_over_rb2_kg" => b.j_over_rb2_kg = x,
        "k_radial" => b.k_radial = x,
        "k_axial" => b.k_axial = x,
        "k_tilt" => b.k_tilt = x,
        "k_torsion" => b.k_torsion = x,
        _ => return Err(format!("unknown parameter path '{path}'")),
    }
    Ok(())
}

fn set_stage(s: &mut Stage, path: &str, rest: &[&str], v: &Value) -> Result<(), String> {
    match rest {
        [body @ ("carrier" | "ring" | "sun" | "planet"), leaf] => {
            let b = match *body {
                "carrier" => &mut s.carrier,
                "ring" => &mut s.ring,
                "sun" => &mut s.sun,
                _ => &mut s.planet,
            };
            set_body(b, path, leaf, v)
        }
        [leaf] => {
            match *leaf {
                "sun_teeth" => s.sun_teeth = int(path, v)?,
                "planet_teeth" => s.planet_teeth = int(path, v)?,
                "ring_teeth" => s.ring_teeth = int(path, v)?,
                "planets" => s.planets = int(path, v)?,
                "spacing_deg" => s.spacing_deg = Some(list(path, v)?),
                "load_share" => s.load_share = Some(list(path, v)?),
                "sun_mesh_stiffness" => s.sun_mesh_stiffness = float(path, v)?,
                "ring_mesh_stiffness" => s.ring_mesh_stiffness = float(path, v)?,
                "pressure_deg" => s.pressure_deg = float(path, v)?,
                "helix_deg" => s.helix_deg = float(path, v)?,
                "profile_contact_ratio" => s.profile_contact_ratio = float(path, v)?,
                "overlap_ratio" => s.overlap_ratio = float(path, v)?,
                "sun_ring_phase" => s.sun_ring_phase = float(path, v)?,
                "sensor_angle_deg" => s.sensor_angle_deg = float(path, v)?,
                "window_factor" => s.window_factor = float(path, v)?,
                "mesh_amplitudes" => s.mesh_amplitudes = Some(list(path, v)?),
                "mesh_phases_deg" => s.mesh_phases_deg = Some(list(path, v)?),
                _ => return Err(format!("unknown parameter path '{path}'")),
            }
            Ok(())
        }
        _ => Err(format!("unknown parameter path '{path}'")),
    }
}

/// Sets one parameter of a typed gearbox.
pub fn set(gb: &mut Gearbox, path: &str, v: &Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    match parts.as_slice() {
        ["name"] => gb.name = text(path, v)?.to_string(),
        ["input_speed_hz"] => gb.input_speed_hz = float(path, v)?,
        ["assembly"] => {
            gb.assembly = match text(path, v)? {
                "require" => AssemblyPolicy::Require,
                "warn" => AssemblyPolicy::Warn,
                "ignore" => AssemblyPolicy::Ignore,
                s => {
                    return Err(format!(
                    "{path}: unknown variant `{s}`, expected one of `require`, `warn`, `ignore`"
                ))
                }
            }
        }
        ["classification", "spacing_tol_deg"] => {
            gb.classification.spacing_tol_deg = float(path, v)?
        }
        ["classification", "phase_tol"] => gb.classification.phase_tol = float(path, v)?,
        ["phenomenological", "intermod_depth"] => {
            gb.phenomenological.intermod_depth = float(path, v)?
        }
        ["phenomenological", "intermod_pairing"] => {
            gb.phenomenological.intermod_pairing = match text(path, v)? {
                "auto" => IntermodPairing::Auto,
                "paired" => IntermodPairing::Paired,
                "common" => IntermodPairing::Common,
                s => {
                    return Err(format!(
                        "{path}: unknown variant `{s}`, expected one of `auto`, `paired`, `common`"
                    ))
                }
            }
        }
        ["coupling", "axial_stiffness"] => gb.coupling.axial_stiffness = float(path, v)?,
        ["coupling", "torsional_stiffness"] => gb.coupling.torsional_stiffness = float(path, v)?,
        ["lumped", "input_force_n"] => gb.lumped.input_force_n = float(path, v)?,
        ["lumped", "damping_ratio"] => gb.lumped.damping_ratio = float(path, v)?,
        ["lumped", "dt_s"] => gb.lumped.dt_s = float(path, v)?,
        ["lumped", "transient_s"] => gb.lumped.transient_s = float(path, v)?,
        ["stage1", rest @ ..] => set_stage(&mut gb.stage1, path, rest, v)?,
        ["stage2", rest @ ..] => match gb.stage2.as_mut() {
            Some(s) => set_stage(s, path, rest, v)?,
            None => {
                return Err(format!(
                    "--set {path}: this gearbox has no stage 2 (a single-stage design)"
                ))
            }
        },
        _ => return Err(format!("unknown parameter path '{path}'")),
    }
    Ok(())
}

/// Applies overrides to a typed gearbox, with the planet-count rule of
/// [`super::overrides`]: a stage whose `planets` is set without its per-planet lists gets
/// default (equal) lists.
pub fn apply(gb: &mut Gearbox, overrides: &[Override]) -> Result<(), String> {
    for o in overrides {
        set(gb, &o.path, &o.value)?;
    }
    let given = |p: &str| overrides.iter().any(|o| o.path == p);
    for (name, stage) in [
        ("stage1", Some(&mut gb.stage1)),
        ("stage2", gb.stage2.as_mut()),
    ] {
        if let Some(s) = stage {
            if given(&format!("{name}.planets")) {
                if !given(&format!("{name}.spacing_deg")) {
                    s.spacing_deg = None;
                }
                if !given(&format!("{name}.load_share")) {
                    s.load_share = None;
                }
            }
        }
    }
    Ok(())
}
