//! Body masses and inertias sized by a stage's geometry (`stageS.bodies = "from-geometry"`).
//!
//! Every body is a homogeneous steel cylinder or annulus (density [`STEEL_DENSITY`],
//! 7850 kg/m^3) whose axis is the gear axis, sized from the normal module `m_n`, the face
//! width `b` and the tooth counts through the radii of [`StageGeometry`] (pitch radius
//! `r = Z m_t / 2`, `m_t = m_n / cos(beta)`):
//!
//! | body | shape | inner radius | outer radius | length |
//! |---|---|---|---|---|
//! | sun | solid cylinder | 0 | sun pitch radius `r_s` | `b` |
//! | planet | solid cylinder | 0 | planet pitch radius `r_p` | `b` |
//! | ring | annulus (rim) | ring pitch radius `r_r` | `r_r + 5 m_n` ([`RING_RIM_MODULES`]) | `b` |
//! | carrier | solid disc | 0 | carrier radius `a = (r_s + r_r) / 2` | `b / 2` ([`CARRIER_LENGTH_FACES`]) |
//!
//! A cylinder of radii `r_i < r_o` and length `L` has the mass `m = pi (r_o^2 - r_i^2) L rho`,
//! the polar inertia `J = m (r_i^2 + r_o^2) / 2` and the diametral inertia (about a diameter
//! through its centre) `I = m (3 (r_i^2 + r_o^2) + L^2) / 12`. The lumped model takes `J` and
//! `I` over the square of the body's base-circle radius `R_b` ([`super::Body`]): the base
//! radius of the sun, planet or ring, and the carrier radius `a` for the carrier.
//!
//! Why these shapes (the presets' notes in `presets.rs` compare Table 2 of the paper with
//! them): the suns and the stage-2 planet of the paper are 6 to 24 % lighter than solid
//! cylinders of their pitch radius (teeth, bores and chamfers); its rings are rims about
//! 10 cm = 5 modules thick (1939 kg against 1826 kg for case 1, 1187 kg against 1200 kg for
//! stage 2); its carriers (2500 and 2000 kg) are about a disc of the carrier radius and half
//! the face width (2438 kg for case 1, 1141 kg for stage 2). The stage-1 planets of the
//! paper are rims (900 kg against 2732 kg for a solid cylinder). For the presets' geometry
//! every derived mass is 0.57 to 1.25 times Table 2's, but the stage-1 planets' (3.04 and
//! 3.13 times): within a factor 3.2 of the preset's bodies.
//!
//! Only masses and inertias are derived; every bearing and support stiffness stays as given.

use super::geometry::StageGeometry;
use super::model::Body;
use std::f64::consts::PI;

/// Density of steel, kg/m^3.
pub const STEEL_DENSITY: f64 = 7850.0;
/// Radial thickness of the ring's rim beyond its pitch circle, in normal modules.
pub const RING_RIM_MODULES: f64 = 5.0;
/// Axial length of the carrier disc, in face widths (two side plates of `b / 4`).
pub const CARRIER_LENGTH_FACES: f64 = 0.5;

/// Mass, polar and diametral inertia of a steel annulus of radii `ri < ro` and length `l`
/// (SI units).
pub(crate) fn cylinder(ri: f64, ro: f64, l: f64) -> (f64, f64, f64) {
    let m = PI * (ro * ro - ri * ri) * l * STEEL_DENSITY;
    let r2 = ri * ri + ro * ro;
    (m, m * r2 / 2.0, m * (3.0 * r2 + l * l) / 12.0)
}

/// `given` with the mass and inertias of a cylinder of radii `ri`, `ro` and length `l` over
/// the base radius `rb` (stiffnesses kept).
fn sized(given: Body, ri: f64, ro: f64, l: f64, rb: f64) -> Body {
    let (m, j, i) = cylinder(ri, ro, l);
    Body {
        mass_kg: m,
        j_over_rb2_kg: j / (rb * rb),
        i_over_rb2_kg: i / (rb * rb),
        ..given
    }
}

/// The stage's bodies `[carrier, ring, sun, planet]` with masses and inertias from the
/// geometry `g` (module docs), the stiffnesses of `given`.
pub(crate) fn from_geometry(g: &StageGeometry, given: [Body; 4]) -> [Body; 4] {
    let [carrier, ring, sun, planet] = given;
    let b = g.face_width_m;
    [
        sized(
            carrier,
            0.0,
            g.carrier_m,
            CARRIER_LENGTH_FACES * b,
            g.carrier_m,
        ),
        sized(
            ring,
            g.ring_pitch_m,
            g.ring_pitch_m + RING_RIM_MODULES * g.normal_module_m,
            b,
            g.ring_base_m,
        ),
        sized(sun, 0.0, g.sun_pitch_m, b, g.sun_base_m),
        sized(planet, 0.0, g.planet_pitch_m, b, g.planet_base_m),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thin rim's polar inertia tends to `m r^2`, a thin disc's diametral one to `m r^2 / 4`.
    #[test]
    fn thin_limits_are_the_textbook_ones() {
        let (m, j, _) = cylinder(1.0, 1.0 + 1e-9, 0.1);
        assert!((j / m - 1.0).abs() < 1e-8);
        let (m, _, i) = cylinder(0.0, 1.0, 1e-9);
        assert!((i / m - 0.25).abs() < 1e-12);
    }
}
