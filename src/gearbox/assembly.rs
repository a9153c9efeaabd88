//! Can the planets be mounted, and do they fit?
//!
//! - Mounting (docs/models/conventions.md, assembly): planet `n` can be mounted only where
//!   `(Zs + Zr) psi_n / 360` is an integer (within [`Tolerances::phase_tol`]); equal spacing
//!   needs `(Zs + Zr) / N` integer.
//! - Fit: neighbouring planets must not touch. With standard addenda the planet tip diameter is
//!   `m (Zp + 2)` and the centre distance `m (Zs + Zp) / 2`, so two planets `dpsi` apart clear
//!   each other when `(Zs + Zp) sin(dpsi / 2) > Zp + 2` (the module cancels).
//!
//! - Centre distance ([`centre_distance`]): with standard (unshifted) gears the sun-planet
//!   centre distance `m_t (Zs + Zp) / 2` and the planet-ring one `m_t (Zr - Zp) / 2` are equal
//!   only when `Zr = Zs + 2 Zp`. The deficit `D = Zr - Zs - 2 Zp` puts them `D m_t / 2` apart,
//!   which profile shift must take up: shifting a pair by coefficients `x1`, `x2` moves its
//!   centre distance by about `(x1 + x2) m` (external pair) or `(x_r - x_p) m` (internal pair).
//!   gearsweep allows each of the two meshes a coefficient sum of at most 0.5 either way
//!   ([`MAX_MESH_SHIFT`]; beyond it teeth turn pointed or undercut), so the two together absorb
//!   at most one module: `|D| m / 2 <= 2 * 0.5 m`, i.e. **`|Zr - Zs - 2 Zp| <= 2`**
//!   ([`MAX_TOOTH_DEFICIT`]). The rule is one of tooth counts alone (the helix angle's
//!   `m_t = m_n / cos(beta)` is left out), so `gearsweep classify` can apply it without a
//!   module. The paper's sets break the relation by one tooth (21/64/150, 27/31/90) on
//!   purpose; `21 + 2 * 38 = 97` against `Zr = 96` is fine, `84` against `96` is refused.
//!
//! Every problem goes through the assembly policy ([`super::AssemblyPolicy`]): `require` makes
//! the design infeasible with the reasons (a command refuses it, a sweep job is an
//! `infeasible` row), `warn` analyses it and reports them (stderr, the jobs table's warnings),
//! `ignore` analyses it silently.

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

/// Largest coefficient sum of profile shift per mesh, either way (module docs).
pub const MAX_MESH_SHIFT: f64 = 0.5;

/// Largest `|Zr - Zs - 2 Zp|` the two meshes' profile shift absorbs:
/// `2 * (2 * MAX_MESH_SHIFT)` teeth (module docs).
pub const MAX_TOOTH_DEFICIT: i64 = 2;

/// Why the planets cannot fit the centre distance of sun `zs`, planets `zp` and ring `zr`
/// (module docs), or `None` when profile shift can make them fit.
pub fn centre_distance(zs: u32, zp: u32, zr: u32) -> Option<String> {
    let deficit = i64::from(zr) - i64::from(zs) - 2 * i64::from(zp);
    (deficit.abs() > MAX_TOOTH_DEFICIT).then(|| {
        format!(
            "the planets do not fit the centre distance: Zr - Zs - 2 Zp = {zr} - {} = {deficit} teeth, \
             profile shift absorbs at most {MAX_TOOTH_DEFICIT} (a coefficient sum of {MAX_MESH_SHIFT} per mesh); \
             for Zs = {zs}, Zr = {zr} the planets need {} to {} teeth",
            zs + 2 * zp,
            planet_teeth_range(zs, zr).0,
            planet_teeth_range(zs, zr).1,
        )
    })
}

/// The planet tooth counts that fit sun `zs` and ring `zr` within [`MAX_TOOTH_DEFICIT`].
pub(crate) fn planet_teeth_range(zs: u32, zr: u32) -> (i64, i64) {
    let d = i64::from(zr) - i64::from(zs);
    // |d - 2 zp| <= MAX: zp from (d - MAX) / 2 up, to (d + MAX) / 2 down.
    (
        (d - MAX_TOOTH_DEFICIT + 1).div_euclid(2),
        (d + MAX_TOOTH_DEFICIT).div_euclid(2),
    )
}

/// Why planets at `spacing_deg` cannot be mounted between sun `zs` and ring `zr`, one
/// sentence each (empty: every planet mounts). Equally spaced planets (`equal`) are checked as
/// a set: `(Zs + Zr) / N` must be an integer.
pub(crate) fn mounting_problems(
    zs: u32,
    zr: u32,
    spacing_deg: &[f64],
    equal: bool,
    tol: &Tolerances,
) -> Vec<String> {
    let n = spacing_deg.len();
    let zsum = zs + zr;
    if equal && n > 1 {
        if (zsum as usize).is_multiple_of(n) {
            return Vec::new();
        }
        return vec![format!(
            "{n} equally spaced planets cannot be mounted: (Zs + Zr) / N = ({zs} + {zr}) / {n} = {:.3} is not an integer",
            f64::from(zsum) / n as f64
        )];
    }
    tol.mounting(zs, zr, spacing_deg)
        .into_iter()
        .filter(|m| !m.mounts)
        .map(|m| {
            format!(
                "planet {} at {:.3} deg cannot be mounted: (Zs + Zr) psi / 360 = {:.3} is not an integer",
                m.planet, m.psi_deg, m.value
            )
        })
        .collect()
}

/// Why neighbouring planets of `zp` teeth around a sun of `zs` at `spacing_deg` touch (the
/// first pair that does), or `None` when they clear each other.
pub(crate) fn tip_overlap(zs: u32, zp: u32, spacing_deg: &[f64]) -> Option<String> {
    let n = spacing_deg.len();
    if n < 2 {
        return None;
    }
    let (zs, zp) = (f64::from(zs), f64::from(zp));
    let ratio = (zp + 2.0) / (zs + zp);
    let min_gap = if ratio < 1.0 {
        2.0 * ratio.asin().to_degrees()
    } else {
        360.0
    };
    (0..n).find_map(|i| {
        let b = spacing_deg.get(i + 1).copied().unwrap_or(360.0);
        let gap = b - spacing_deg[i];
        (gap <= min_gap).then(|| {
            format!(
                "planets {} and {} are {gap:.3} deg apart; their tip circles overlap below {min_gap:.3} deg",
                i + 1,
                if i + 1 < n { i + 2 } else { 1 },
            )
        })
    })
}

/// Every assembly or geometry problem of one stage, one sentence each: the centre distance,
/// the mounting, the planets' fit.
pub fn problems(s: &StageDesign, tol: &Tolerances) -> Vec<String> {
    let centre = centre_distance(s.sun_teeth, s.planet_teeth, s.ring_teeth);
    let mounting = mounting_problems(
        s.sun_teeth,
        s.ring_teeth,
        &s.spacing_deg,
        s.classification.equal_spacing,
        tol,
    );
    let fit = tip_overlap(s.sun_teeth, s.planet_teeth, &s.spacing_deg);
    centre
        .into_iter()
        .chain(mounting)
        .chain(fit)
        .map(|p| format!("stage {}: {p}", s.index))
        .collect()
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

    /// The suggested planet range is exactly the set the rule accepts.
    #[test]
    fn the_planet_range_is_what_the_rule_accepts() {
        for zs in 3..40 {
            for zr in zs + 1..200 {
                let (lo, hi) = planet_teeth_range(zs, zr);
                for zp in 3..120u32 {
                    let fits = centre_distance(zs, zp, zr).is_none();
                    assert_eq!(fits, (lo..=hi).contains(&i64::from(zp)), "{zs}/{zp}/{zr}");
                }
            }
        }
    }
}
