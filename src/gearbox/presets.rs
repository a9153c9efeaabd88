//! The paper's two gearboxes (Feki et al. 2017, Table 2 and section 4).
//!
//! ## Reading of Table 2
//! The stiffness rows of Table 2 are garbled in the text. gearsweep reads them as:
//! - mesh stiffness: `k_sp1 = 2e8`, `k_rp1 = 2.3e8`, `k_sp2 = 2.2e8`, `k_rp2 = 2.3e8` N/m;
//! - carrier and sun bearings: radial `k_x = k_y = 1e8`, axial `k_z = 1e9` N/m;
//! - ring supports: `k_x = k_y = k_z = 1e10` N/m and tilting/torsional `1e10` (the ring is
//!   held, nearly rigidly, in all six directions);
//! - planet bearings on the carrier pins: radial `k_xx = k_yy = 1e8`, axial `k_zz = 1e9` N/m;
//! - tilting stiffness `k_phi = k_psi = 1e9` for carrier, sun and planets; torsional
//!   `k_theta = 0` for carrier, sun and planets (free rotations: the drivetrain has a
//!   rigid-body mode);
//! - the rows `J/R_b^2` and `I/R_b^2` are polar and diametral inertias over base radius squared;
//!   the first line of each row is stage 1, the second stage 2.
//!
//! The paper gives no stage-coupling stiffness; [`Coupling::default`] (1e9 N/m axially and
//! torsionally) is used. Neither contact ratio is given; the defaults `eps_alpha = 1.6`,
//! `eps_beta = 1.3` give a true trapezoidal helical mesh waveform.
//!
//! ## Case 2
//! The paper's case 2 keeps stage 2 and changes stage 1 to `Zs1 = 21`, `Zr1 = 152`, three
//! equally spaced planets. That design cannot be assembled: `(21 + 152) / 3` is not an integer.
//! `feki2017-case2` uses `Zs1 = 22`, `Zp1 = 65`, `Zr1 = 152` (`(22 + 152) / 3 = 58`,
//! `22 + 2 * 65 = 152`), which keeps the ring and therefore the paper's group B spectral
//! structure, and sets the input speed to 6.8944 Hz so that `fp1 = 132.5 Hz` and
//! `fc1 = 0.872 Hz` as quoted by the paper.

use super::model::*;

/// Names of the built-in presets.
pub const PRESET_NAMES: &[&str] = &["feki2017-case1", "feki2017-case2"];

fn body(
    mass_kg: f64,
    j: f64,
    i: f64,
    k_radial: f64,
    k_axial: f64,
    k_tilt: f64,
    k_torsion: f64,
) -> Body {
    Body {
        mass_kg,
        i_over_rb2_kg: i,
        j_over_rb2_kg: j,
        k_radial,
        k_axial,
        k_tilt,
        k_torsion,
    }
}

fn stage(sun: i64, planet: i64, ring: i64, k_sp: f64, bodies: [Body; 4]) -> Stage {
    let [carrier, ring_body, sun_body, planet_body] = bodies;
    Stage {
        sun_teeth: sun,
        planet_teeth: planet,
        ring_teeth: ring,
        planets: 3,
        spacing_deg: None,
        load_share: None,
        sun_mesh_stiffness: k_sp,
        ring_mesh_stiffness: 2.3e8,
        pressure_deg: 20.0,
        helix_deg: 20.0,
        profile_contact_ratio: 1.6,
        overlap_ratio: 1.3,
        sun_ring_phase: 0.0,
        sensor_angle_deg: 0.0,
        window_factor: 1.0,
        mesh_amplitudes: None,
        mesh_phases_deg: None,
        carrier,
        ring: ring_body,
        sun: sun_body,
        planet: planet_body,
    }
}

fn stage1(sun: i64, planet: i64, ring: i64) -> Stage {
    stage(
        sun,
        planet,
        ring,
        2.0e8,
        [
            body(2500.0, 1279.0, 639.5, 1e8, 1e9, 1e9, 0.0),
            body(1826.0, 913.0, 456.5, 1e10, 1e10, 1e10, 1e10),
            body(260.0, 145.5, 72.73, 1e8, 1e9, 1e9, 0.0),
            body(900.0, 642.0, 352.5, 1e8, 1e9, 1e9, 0.0),
        ],
    )
}

fn stage2() -> Stage {
    stage(
        27,
        31,
        90,
        2.2e8,
        [
            body(2000.0, 1050.0, 550.0, 1e8, 1e9, 1e9, 0.0),
            body(1200.0, 650.0, 350.0, 1e10, 1e10, 1e10, 1e10),
            body(445.0, 251.0, 105.5, 1e8, 1e9, 1e9, 0.0),
            body(600.0, 294.0, 147.0, 1e8, 1e9, 1e9, 0.0),
        ],
    )
}

/// The preset of that name, if there is one.
pub fn preset(name: &str) -> Option<Gearbox> {
    let (stage1, input_speed_hz) = match name {
        // Paper case 1: group A / A; fs1 = 7.166 Hz gives fc1 = 0.88 Hz (physics.md 1).
        "feki2017-case1" => (stage1(21, 64, 150), 7.166),
        // Paper case 2, made assemblable (module docs): group B / A.
        "feki2017-case2" => (stage1(22, 65, 152), 132.5 / 152.0 * 174.0 / 22.0),
        _ => return None,
    };
    Some(Gearbox {
        name: name.to_string(),
        input_speed_hz,
        assembly: AssemblyPolicy::Require,
        classification: Tolerances::default(),
        phenomenological: PhenomenologicalSettings::default(),
        coupling: Coupling::default(),
        lumped: LumpedSettings::default(),
        stage1,
        stage2: Some(stage2()),
    })
}
