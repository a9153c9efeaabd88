//! Can the planets be mounted, and do they fit?
//!
//! - Mounting (physics.md section 1): planet `n` can be mounted only where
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
        for (i, &psi) in s.spacing_deg.iter().enumerate().skip(1) {
            let a = f64::from(zsum) * psi / 360.0;
            if frac_distance(a) > tol.phase_tol {
                out.push(format!(
                    "stage {}: planet {} at {:.3} deg cannot be mounted: (Zs + Zr) psi / 360 = {:.3} is not an integer",
                    s.index,
                    i + 1,
                    psi,
                    a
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
