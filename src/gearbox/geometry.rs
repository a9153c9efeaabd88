//! Gear geometry of a stage: radii and the overlap ratio from the normal module, the face
//! width, the helix and pressure angles and the tooth counts (docs/guide/gearboxes.md, gear
//! geometry).
//!
//! ## Conventions
//! - `helix_deg` is the **reference** (pitch-circle) helix angle `beta`; `pressure_deg` is the
//!   **transverse** pressure angle `alpha_t` (in the plane normal to the axis).
//! - Transverse module `m_t = m_n / cos(beta)`; pitch radius `r = Z m_t / 2`; base radius
//!   `r_b = r cos(alpha_t)` (for the ring, of its internal teeth).
//! - Base helix angle `beta_b = atan(tan(beta) cos(alpha_t))`: the contact normals of the lumped
//!   model are `cos(beta_b) e_t + sin(beta_b) e_z` (the normal force on a helical flank is
//!   inclined by `beta_b` to the transverse plane).
//! - Overlap ratio `eps_beta = b sin(beta) / (pi m_n)` (`= b tan(beta) / (pi m_t)`).
//! - Carrier radius (centre distance) `a = (r_s + r_r) / 2 = (Zs + Zr) m_t / 4`. For a standard
//!   set (`Zr = Zs + 2 Zp`) this is `r_s + r_p`. For a profile-shifted set (the paper's
//!   21/64/150 and 27/31/90 break the relation by one tooth) it is the one centre distance for
//!   which the planet's two pitch points, on the sun's and on the ring's pitch circles, are at
//!   the same distance `r_w = (r_r - r_s) / 2` from the planet centre, so that the carrier
//!   speed of the model's rigid rotation is exactly `fc = fs Zs / (Zs + Zr)`
//!   (docs/models/conventions.md, kinematics) and the planet transmits equal sun and ring forces. The planet then works on
//!   the radius `r_w` instead of its reference radius `r_p = Zp m_t / 2` (the profile shift
//!   takes up the difference: 1/128 and 1/62 for the paper's sets); the lines of action keep
//!   `alpha_t`.

use std::f64::consts::PI;

/// Radii, angles and overlap ratio of one stage, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageGeometry {
    /// Normal module `m_n`, m.
    pub normal_module_m: f64,
    /// Face width `b`, m.
    pub face_width_m: f64,
    /// Reference helix angle `beta`, rad.
    pub helix_rad: f64,
    /// Base helix angle `beta_b = atan(tan(beta) cos(alpha_t))`, rad.
    pub base_helix_rad: f64,
    /// Transverse pressure angle `alpha_t`, rad.
    pub pressure_rad: f64,
    /// Sun pitch radius `r_s`, m.
    pub sun_pitch_m: f64,
    /// Planet reference pitch radius `r_p`, m.
    pub planet_pitch_m: f64,
    /// Ring pitch radius `r_r`, m.
    pub ring_pitch_m: f64,
    /// Sun base radius `R_bs`, m.
    pub sun_base_m: f64,
    /// Planet base radius `R_bp`, m.
    pub planet_base_m: f64,
    /// Ring base radius `R_br`, m.
    pub ring_base_m: f64,
    /// Carrier radius (centre distance) `a = (r_s + r_r) / 2`, m.
    pub carrier_m: f64,
    /// Distance from the planet centre to both of its pitch points, `(r_r - r_s) / 2`, m.
    pub planet_working_m: f64,
}

impl StageGeometry {
    /// The geometry of a stage of `zs`, `zp`, `zr` teeth, normal module and face width in m,
    /// reference helix and transverse pressure angles in rad.
    pub fn new(
        [zs, zp, zr]: [u32; 3],
        normal_module_m: f64,
        face_width_m: f64,
        helix_rad: f64,
        pressure_rad: f64,
    ) -> Self {
        let mt = normal_module_m / helix_rad.cos();
        let pitch = |z: u32| 0.5 * f64::from(z) * mt;
        let (rs, rp, rr) = (pitch(zs), pitch(zp), pitch(zr));
        let ca = pressure_rad.cos();
        StageGeometry {
            normal_module_m,
            face_width_m,
            helix_rad,
            base_helix_rad: (helix_rad.tan() * ca).atan(),
            pressure_rad,
            sun_pitch_m: rs,
            planet_pitch_m: rp,
            ring_pitch_m: rr,
            sun_base_m: rs * ca,
            planet_base_m: rp * ca,
            ring_base_m: rr * ca,
            carrier_m: 0.5 * (rs + rr),
            planet_working_m: 0.5 * (rr - rs),
        }
    }

    /// The overlap ratio the face width gives, `eps_beta = b sin(beta) / (pi m_n)` (0 for spur).
    pub fn overlap_ratio(&self) -> f64 {
        overlap_ratio(self.face_width_m, self.helix_rad, self.normal_module_m)
    }
}

/// `eps_beta = b sin(beta) / (pi m_n)` (any one length unit for `b` and `m_n`).
pub(crate) fn overlap_ratio(face_width: f64, helix_rad: f64, normal_module: f64) -> f64 {
    face_width * helix_rad.sin() / (PI * normal_module)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standard set: `a = r_s + r_p`, the planet works on its own pitch radius; the base
    /// helix angle agrees with the normal-section identity `sin(beta_b) = sin(beta)
    /// cos(alpha_n)`, `tan(alpha_n) = tan(alpha_t) cos(beta)` (18.8817 deg for 20/20 deg).
    #[test]
    fn a_standard_set_has_the_textbook_radii() {
        let (b, a) = (20f64.to_radians(), 20f64.to_radians());
        let g = StageGeometry::new([22, 65, 152], 0.02, 0.3, b, a);
        let mt = 0.02 / b.cos();
        assert!((g.carrier_m - (22.0 + 65.0) * mt / 2.0).abs() < 1e-12);
        assert!((g.planet_working_m - g.planet_pitch_m).abs() < 1e-12);
        assert!((g.sun_base_m - 11.0 * mt * a.cos()).abs() < 1e-12);
        let an = (a.tan() * b.cos()).atan();
        assert!((g.base_helix_rad - (b.sin() * an.cos()).asin()).abs() < 1e-14);
        assert!((g.base_helix_rad.to_degrees() - 18.881_721).abs() < 1e-6);
        let eb = 0.3 * b.sin() / (PI * 0.02);
        assert!((g.overlap_ratio() - eb).abs() < 1e-15);
    }

    /// A profile-shifted set (21/64/150): the planet's arms to its two pitch points are equal
    /// and the carrier radius gives `fc / fs = Zs / (Zs + Zr)` for rolling without slip.
    #[test]
    fn a_shifted_set_keeps_the_kinematics() {
        let g = StageGeometry::new([21, 64, 150], 0.02, 0.2, 0.3, 0.35);
        assert!((g.sun_pitch_m + g.planet_working_m - g.carrier_m).abs() < 1e-12);
        assert!((g.ring_pitch_m - g.planet_working_m - g.carrier_m).abs() < 1e-12);
        // Pitch point on the sun moves at w_s r_s = 2 w_c a (the planet rolls on the ring).
        let ratio = g.sun_pitch_m / (2.0 * g.carrier_m);
        assert!((ratio - 21.0 / 171.0).abs() < 1e-12);
    }
}
