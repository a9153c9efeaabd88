//! The A/B/C/D classification of planetary sets (paper Table 1, after Molina Vicuna 2009).
//!
//! - Condition 1, equal spacing: `psi_n = 360 (n - 1) / N` degrees for every planet, within
//!   [`Tolerances::spacing_tol_deg`].
//! - Condition 2, in-phase meshing: `gamma_n = Zr psi_n / 360` is an integer for every planet,
//!   within [`Tolerances::phase_tol`] (in ring-tooth pitches).
//!
//! A: equal and in phase; B: equal, out of phase; C: unequal, in phase; D: unequal, out of phase.

use serde::{Deserialize, Serialize};

/// Tolerances of the A/B/C/D classification and of the assembly check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerances {
    /// Largest deviation from equal spacing still called equal, degrees.
    pub spacing_tol_deg: f64,
    /// Largest distance of `gamma = Zr psi / 2 pi` (or of the assembly number) from an integer
    /// still called an integer, in tooth pitches.
    pub phase_tol: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            spacing_tol_deg: 1e-6,
            phase_tol: 1e-6,
        }
    }
}

crate::choice! {
    /// The group of a planetary set (its letter is its name).
    pub enum Group {
        /// Equally spaced planets, in-phase meshing: symmetric sidebands.
        A = "A",
        /// Equally spaced planets, out-of-phase meshing: asymmetric sidebands, no mesh line.
        B = "B",
        /// Unequally spaced planets, in-phase meshing: symmetric sidebands.
        C = "C",
        /// Unequally spaced planets, out-of-phase meshing: asymmetric, rich sidebands.
        D = "D",
    }
}

impl Group {
    /// The paper's description of the group (Table 1).
    pub fn description(self) -> &'static str {
        match self {
            Group::A => "equally spaced planets, in-phase meshing: symmetric sidebands",
            Group::B => {
                "equally spaced planets, out-of-phase meshing: asymmetric sidebands, no mesh frequency"
            }
            Group::C => "unequally spaced planets, in-phase meshing: symmetric sidebands",
            Group::D => "unequally spaced planets, out-of-phase meshing: asymmetric, rich sidebands",
        }
    }
}

/// The group of a stage and why.
///
/// The reasons are worded on demand ([`Classification::reasons`]): a sweep classifies every
/// job's stages, and only the CLI's `classify` reads the sentences.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The group (A, B, C or D).
    pub group: Group,
    /// Condition 1 holds.
    pub equal_spacing: bool,
    /// Condition 2 holds.
    pub in_phase: bool,
    ring_teeth: u32,
    spacing_deg: Vec<f64>,
    tol: Tolerances,
}

/// Distance of `x` from the nearest integer.
pub(crate) fn frac_distance(x: f64) -> f64 {
    (x - x.round()).abs()
}

/// Classifies a planetary set with `ring_teeth` ring teeth and planets at `spacing_deg`
/// (`psi_1 = 0`; the planet count is the slice length, at least 1).
pub fn classify(ring_teeth: u32, spacing_deg: &[f64], tol: &Tolerances) -> Classification {
    let n = spacing_deg.len().max(1);
    let pitch = 360.0 / n as f64;
    let zr = f64::from(ring_teeth);
    let equal_spacing = spacing_deg
        .iter()
        .enumerate()
        .all(|(i, &psi)| (psi - pitch * i as f64).abs() <= tol.spacing_tol_deg);
    let in_phase = spacing_deg
        .iter()
        .all(|&psi| frac_distance(zr * psi / 360.0) <= tol.phase_tol);
    let group = match (equal_spacing, in_phase) {
        (true, true) => Group::A,
        (true, false) => Group::B,
        (false, true) => Group::C,
        (false, false) => Group::D,
    };
    Classification {
        group,
        equal_spacing,
        in_phase,
        ring_teeth,
        spacing_deg: spacing_deg.to_vec(),
        tol: *tol,
    }
}

impl Classification {
    /// What the group means for this set's spectrum. As [`Group::description`], but group B
    /// says where its sidebands are: about mesh harmonic `k` the phasing keeps the carrier
    /// orders `q = -k Zr (mod N)`, and the mesh line itself only where `k Zr` is a multiple of
    /// `N`. When `Zr mod N = N / 2` those orders are `q = +-N/2, +-3N/2, ...` about the odd
    /// harmonics: symmetric sidebands, not the asymmetric ones of the paper's wording; the
    /// even harmonics keep their mesh line.
    pub fn description(&self) -> String {
        let n = self.spacing_deg.len().max(1) as u32;
        let r = self.ring_teeth % n;
        match self.group {
            Group::B if 2 * r == n => format!(
                "equally spaced planets, out-of-phase meshing with Zr mod N = {r} = N/2: \
                 symmetric sidebands q = +-{r}, +-{}, ... about the odd mesh harmonics, which have \
                 no line at the mesh frequency; the even harmonics keep it",
                3 * r
            ),
            Group::B => format!(
                "equally spaced planets, out-of-phase meshing: asymmetric sidebands \
                 (q = -k Zr mod N = {} mod {n} about mesh harmonic k = 1), no line at the mesh \
                 frequency",
                (n - r) % n
            ),
            g => g.description().to_string(),
        }
    }

    /// One sentence per finding: which planet broke which condition and by how much, or why
    /// a condition holds.
    pub fn reasons(&self) -> Vec<String> {
        let (spacing_deg, tol, ring_teeth) = (&self.spacing_deg, &self.tol, self.ring_teeth);
        let n = spacing_deg.len().max(1);
        let pitch = 360.0 / n as f64;
        let zr = f64::from(ring_teeth);
        let mut reasons = Vec::new();
        for (i, &psi) in spacing_deg.iter().enumerate() {
            let want = pitch * i as f64;
            if (psi - want).abs() > tol.spacing_tol_deg {
                reasons.push(format!(
                    "planet {} at {:.3} deg; equal spacing needs {:.3} deg",
                    i + 1,
                    psi,
                    want
                ));
            }
        }
        if self.equal_spacing {
            reasons.push(format!("{n} planets equally spaced every {pitch:.3} deg"));
        }
        for (i, &psi) in spacing_deg.iter().enumerate() {
            let gamma = zr * psi / 360.0;
            if frac_distance(gamma) > tol.phase_tol {
                reasons.push(format!(
                    "planet {}: gamma = Zr psi / 360 = {} * {:.3} / 360 = {:.3} is not an integer (out-of-phase meshing)",
                    i + 1,
                    ring_teeth,
                    psi,
                    gamma
                ));
            }
        }
        if self.in_phase {
            if self.equal_spacing && n > 1 {
                reasons.push(format!(
                    "in-phase meshing: Zr / N = {ring_teeth} / {n} is an integer"
                ));
            } else {
                reasons.push(
                    "in-phase meshing: gamma = Zr psi / 360 is an integer for every planet".into(),
                );
            }
        }
        reasons
    }
}

/// Equally spaced planet angles in degrees.
pub fn equal_spacing_deg(planets: usize) -> Vec<f64> {
    (0..planets)
        .map(|i| 360.0 * i as f64 / planets as f64)
        .collect()
}
