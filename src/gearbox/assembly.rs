//! Can the planets be mounted, and do they fit?
//!
//! - Mounting (docs/models/conventions.md, assembly): planet `n` can be mounted only where
//!   `(Zs + Zr) psi_n / 360` is an integer (within [`Tolerances::phase_tol`]); equal spacing
//!   needs `(Zs + Zr) / N` integer.
//! - Fit: neighbouring planets must not touch. With standard addenda the planet tip diameter is
//!   `m (Zp + 2)` and the centre distance `m (Zs + Zp) / 2`, so two planets `dpsi` apart clear
//!   each other when `(Zs + Zp) sin(dpsi / 2) > Zp + 2` (the module cancels).
//!
//! The tooth-count relation `Zr = Zs + 2 Zp` is not enforced: profile-shifted sets (the paper's
//! 21/64/150) break it on purpose.

use super::design::StageDesign;
use super::model::Tolerances;
use crate::group::frac_distance;

/// The mounting condition of one planet (docs/models/conventions.md, assembly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanetMounting {
    /// Planet number, 1-based.
    pub(crate) planet: usize,
    /// Its angle `psi` in the carrier frame, degrees.
    pub(crate) psi_deg: f64,
    /// `(Zs + Zr) psi / 360`, which must be an integer.
    pub(crate) value: f64,
    /// `value` is within [`Tolerances::phase_tol`] of an integer: the planet can be mounted.
    pub(crate) mounts: bool,
}

impl Tolerances {
    /// The mounting condition of every planet but the first (`psi_1 = 0` always mounts), for
    /// `sun_teeth` and `ring_teeth` and the planet angles `spacing_deg` (degrees), within
    /// [`Tolerances::phase_tol`]. The one copy of the check: [`problems`] and
    /// `gearsweep classify` both use it.
    pub(crate) fn mounting(
        &self,
        sun_teeth: u32,
        ring_teeth: u32,
        spacing_deg: &[f64],
    ) -> Vec<PlanetMounting> {
        let zsum = f64::from(sun_teeth + ring_teeth);
        spacing_deg
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, &psi)| {
                let value = zsum * psi / 360.0;
                PlanetMounting {
                    planet: i + 1,
                    psi_deg: psi,
                    value,
                    mounts: frac_distance(value) <= self.phase_tol,
                }
            })
            .collect()
    }
}

/// Every assembly or geometry problem of one stage, one sentence each.
pub fn problems(s: &StageDesign, tol: &Tolerances) -> Vec<String> {
    let mut out = Vec::new();
    let n = s.planets();
    let zsum = s.sun_teeth + s.ring_teeth;
    let equal = s.classification.equal_spacing;
    if equal && n > 1 {
        if !(zsum as usize).is_multiple_of(n) {
            out.push(format!(
                "stage {}: {} equally spaced planets cannot be mounted: (Zs + Zr) / N = ({} + {}) / {} = {:.3} is not an integer",
                s.index,
                n,
                s.sun_teeth,
                s.ring_teeth,
                n,
                f64::from(zsum) / n as f64
            ));
        }
    } else {
        for m in tol.mounting(s.sun_teeth, s.ring_teeth, &s.spacing_deg) {
            if !m.mounts {
                out.push(format!(
                    "stage {}: planet {} at {:.3} deg cannot be mounted: (Zs + Zr) psi / 360 = {:.3} is not an integer",
                    s.index, m.planet, m.psi_deg, m.value
                ));
            }
        }
    }
    if n > 1 {
        let zs = f64::from(s.sun_teeth);
        let zp = f64::from(s.planet_teeth);
        let ratio = (zp + 2.0) / (zs + zp);
        let min_gap = if ratio < 1.0 {
            2.0 * ratio.asin().to_degrees()
        } else {
            360.0
        };
        for i in 0..n {
            let a = s.spacing_deg[i];
            let b = if i + 1 < n {
                s.spacing_deg[i + 1]
            } else {
                360.0
            };
            let gap = b - a;
            if gap <= min_gap {
                out.push(format!(
                    "stage {}: planets {} and {} are {:.3} deg apart; their tip circles overlap below {:.3} deg",
                    s.index,
                    i + 1,
                    if i + 1 < n { i + 2 } else { 1 },
                    gap,
                    min_gap
                ));
                break;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mounting_is_checked_per_planet_against_the_tolerance() {
        let tol = Tolerances::default();
        // 21 + 150 = 171 teeth, three planets: 171 * 120 / 360 = 57 and 171 * 240 / 360 = 114
        // mount; at 118 deg, 171 * 118 / 360 = 56.05 does not.
        let m = tol.mounting(21, 150, &[0.0, 120.0, 240.0]);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].planet, m[1].planet), (2, 3));
        assert!((m[0].value - 57.0).abs() < 1e-12 && m[0].mounts);
        assert!((m[1].value - 114.0).abs() < 1e-12 && m[1].mounts);
        let m = tol.mounting(21, 150, &[0.0, 118.0, 242.0]);
        assert!((m[0].value - 56.05).abs() < 1e-12 && !m[0].mounts);
        assert!((m[1].value - 114.95).abs() < 1e-12 && !m[1].mounts);
        assert_eq!(m[0].psi_deg, 118.0);
        // a loose tolerance accepts what a tight one refuses
        let loose = Tolerances {
            phase_tol: 0.06,
            ..tol
        };
        assert!(loose
            .mounting(21, 150, &[0.0, 118.0, 242.0])
            .iter()
            .all(|m| m.mounts));
        // one planet: nothing to check
        assert!(tol.mounting(21, 150, &[0.0]).is_empty());
    }
}
