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
//! The paper gives no stage-coupling stiffness; [`Coupling::default`] (1e9 N/m axially,
//! 1e10 N m/rad torsionally on the shaft angles) is used. Neither contact ratio is given;
//! `eps_alpha = 1.6` and `eps_beta = 1.3` give a true trapezoidal helical mesh waveform.
//!
//! ## Geometry (not in the paper)
//! Table 2 gives masses and inertias but no module or face width. Both presets use, for both
//! stages, the normal module `m_n = 20 mm` (ISO 54 first series) and the face width
//! `b = 1.3 pi m_n / sin(20 deg) = 238.82 mm`, which makes the overlap ratio
//! `b sin(beta) / (pi m_n)` exactly 1.3 at the paper's helix angle (so the
//! phenomenological spectra are those of `eps_beta = 1.3`, and `--set stageS.helix_deg=...`
//! changes the overlap ratio as the face width says). Why 20 mm: a steel sun (7850 kg/m^3) as
//! a solid cylinder of its pitch radius and the face width weighs, against Table 2,
//!
//! | gear | teeth | pitch radius | solid cylinder | Table 2 |
//! |---|---|---|---|---|
//! | sun 1 (case 1) | 21 | 223.5 mm | 294 kg | 260 kg |
//! | sun 1 (case 2) | 22 | 234.1 mm | 323 kg | 260 kg |
//! | sun 2 | 27 | 287.3 mm | 486 kg | 445 kg |
//! | planet 2 | 31 | 329.9 mm | 641 kg | 600 kg |
//!
//! so the module that fits the masses is 19 to 19.6 mm; 18 mm would make the suns 20 % light,
//! 20 mm makes them 9 to 13 % (case 2: 24 %) heavy, as teeth, bores and chamfers take back.
//! (The stage-1 planets of Table 2, 900 kg for a 681 mm pitch radius, are rims, not discs;
//! the rings, 1826 and 1200 kg at 1.60 and 0.96 m, are rims 10 cm thick.) The sun base
//! radii follow: `R_bs1 = 210 mm` (case 1), `R_bs2 = 270 mm`; the carrier radii
//! `a = (Zs + Zr) m_t / 4` are 909.9 mm (case 1), 925.8 mm (case 2) and 622.5 mm (stage 2).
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

/// The normal module of both stages of both presets, mm (module docs).
const MODULE_MM: f64 = 20.0;

/// The face width, mm, that gives the overlap ratio `eps_beta` with module `m_n` (mm) at the
/// helix angle `beta` (deg): `b = eps_beta pi m_n / sin(beta)`.
fn face_width_mm(eps_beta: f64, module_mm: f64, helix_deg: f64) -> f64 {
    eps_beta * std::f64::consts::PI * module_mm / helix_deg.to_radians().sin()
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
        module_mm: MODULE_MM,
        face_width_mm: face_width_mm(1.3, MODULE_MM, 20.0),
        profile_contact_ratio: 1.6,
        overlap_ratio: None,
        sun_ring_phase: 0.0,
        sensor_angle_deg: 0.0,
        window_factor: 1.0,
        sensor_gain: 1.0,
        mesh_amplitudes: None,
        mesh_phases_deg: None,
        fault_member: FaultMember::None,
        fault_planet: 1,
        fault_depth: 0.0,
        fault_width: 1.0,
        fault_angle_deg: 0.0,
        bodies: BodySource::AsGiven,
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
        // Paper case 1: group A / A; fs1 = 7.166 Hz gives fc1 = 0.88 Hz (docs/models/conventions.md).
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
        sensor: SensorSettings::default(),
        stage1,
        stage2: Some(stage2()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The presets' face widths give their overlap ratio exactly (bit for bit), so their
    /// phenomenological spectra are those of `eps_beta = 1.3`.
    #[test]
    fn the_face_width_gives_exactly_the_overlap_ratio() {
        for name in PRESET_NAMES {
            let d = preset(name).unwrap().validate().unwrap();
            for s in &d.stages {
                assert_eq!(s.overlap_ratio, 1.3, "{name} stage {}", s.index);
                let b = s.geometry.face_width_m * 1e3;
                assert!((b - 238.820_463).abs() < 1e-6, "{b}");
            }
        }
    }
}
