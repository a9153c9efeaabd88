//! `gearsweep params`: every parameter path with unit, type and default.

use super::{emit, CliError};
use crate::gearbox::overrides::parameter_paths;
use toml::Value;

/// Unit and meaning of a parameter, from the last component of its path.
pub fn describe(path: &str) -> (&'static str, &'static str) {
    let leaf = path.rsplit('.').next().unwrap_or(path);
    match leaf {
        "name" => ("", "name for reports"),
        "input_speed_hz" => ("Hz", "input speed (sun 1 rotation frequency)"),
        "assembly" => (
            "",
            "require | warn | ignore: designs whose planets cannot be mounted",
        ),
        "spacing_tol_deg" => ("deg", "tolerance of the equal-spacing condition"),
        "phase_tol" => (
            "pitch",
            "tolerance of the in-phase and assembly integer conditions",
        ),
        "intermod_depth" => (
            "",
            "depth d of the stage-2 modulation of stage 1, u2 = 1 + d v2",
        ),
        "intermod_pairing" => (
            "",
            "auto | paired | common: stage-2 delay seen by stage-1 planet i",
        ),
        "axial_stiffness" => ("N/m", "axial coupling carrier 1 - sun 2"),
        "torsional_stiffness" => (
            "N/m",
            "torsional coupling carrier 1 - sun 2 (base-circle units)",
        ),
        "sun_teeth" => ("teeth", "sun teeth Zs"),
        "planet_teeth" => ("teeth", "planet teeth Zp"),
        "ring_teeth" => ("teeth", "ring teeth Zr"),
        "planets" => (
            "count",
            "planet count N (spacing and load shares reset to equal when changed alone)",
        ),
        "spacing_deg" => (
            "deg",
            "planet angles psi_n, first 0, strictly increasing (default equal)",
        ),
        "load_share" => ("", "per-planet load shares W_i (default all 1)"),
        "sun_mesh_stiffness" => ("N/m", "mean sun-planet mesh stiffness"),
        "ring_mesh_stiffness" => ("N/m", "mean ring-planet mesh stiffness"),
        "pressure_deg" => ("deg", "transverse pressure angle"),
        "helix_deg" => ("deg", "helix angle (0: spur)"),
        "profile_contact_ratio" => ("", "profile contact ratio eps_alpha"),
        "overlap_ratio" => ("", "overlap contact ratio eps_beta"),
        "sun_ring_phase" => ("period", "ring mesh lag behind the sun mesh of planet 1"),
        "sensor_angle_deg" => (
            "deg",
            "angle planet 1 turns through to reach the sensor after t = 0",
        ),
        "window_factor" => ("Tc/N", "Hann window width in units of Tc/N"),
        "mesh_amplitudes" => (
            "",
            "explicit mesh-vibration harmonic amplitudes (default: stiffness waveform)",
        ),
        "mesh_phases_deg" => ("deg", "phases of the explicit mesh harmonics"),
        "input_force_n" => (
            "N",
            "lumped: tangential input force on the sun-1 base circle",
        ),
        "damping_ratio" => ("", "lumped: modal damping ratio (Rayleigh)"),
        "dt_s" => ("s", "lumped: Newmark time step (0: automatic)"),
        "transient_s" => (
            "s",
            "lumped: transient discarded before the record (0: automatic)",
        ),
        "mass_kg" => ("kg", "body mass"),
        "i_over_rb2_kg" => ("kg", "diametral inertia over base radius squared"),
        "j_over_rb2_kg" => ("kg", "polar inertia over base radius squared"),
        "k_radial" => ("N/m", "radial bearing stiffness"),
        "k_axial" => ("N/m", "axial bearing stiffness"),
        "k_tilt" => ("N/m", "tilting stiffness (base-circle units)"),
        "k_torsion" => ("N/m", "torsional stiffness (base-circle units)"),
        _ => ("", ""),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Integer(_) => "integer",
        Value::Float(_) => "float",
        Value::String(_) => "string",
        Value::Boolean(_) => "bool",
        Value::Array(_) => "list<float>",
        _ => "table",
    }
}

pub(super) fn run() -> Result<(), CliError> {
    let mut text = format!(
        "{:<36} {:<7} {:<12} {:<22} {}\n",
        "path", "unit", "type", "default (feki2017-case1)", "meaning"
    );
    for (path, v) in parameter_paths() {
        let (path, v) = (path.clone(), v.clone());
        let (unit, doc) = describe(&path);
        let default = match (
            &v,
            path.ends_with("mesh_amplitudes") || path.ends_with("mesh_phases_deg"),
        ) {
            (_, true) => "(waveform)".to_string(),
            (Value::String(s), _) => s.clone(),
            _ => v.to_string(),
        };
        text.push_str(&format!(
            "{path:<36} {unit:<7} {:<12} {default:<22} {doc}\n",
            kind(&v)
        ));
    }
    emit(&text)
}
