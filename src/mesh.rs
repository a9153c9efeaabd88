//! The time-varying mesh stiffness of a helical mesh (physics.md section 4.3).
//!
//! The stiffness is proportional to the total length of the contact lines. With profile
//! contact ratio `ea` and overlap ratio `eb`, one tooth pair is in contact for `ea` mesh
//! periods and its contact line sweeps the face over `eb` periods, so the contact length is a
//! train (period 1) of boxes of width `ea` convolved with a box of width `eb`:
//!
//! `k(tau) / k_mean = 1 + sum_{k >= 1} 2 sinc(k ea) sinc(k eb) cos(2 pi k tau)`
//!
//! with `tau` the mesh position in mesh periods, measured from the middle of a tooth pair's
//! contact. It is constant when `ea` or `eb` is an integer; with `f = frac(ea)`,
//! `g = frac(eb)` and `g <= min(f, 1 - f)` it is a true trapezoid (ramps `g`, plateaus `f - g`
//! and `1 - f - g`).

/// `sin(pi x) / (pi x)`, 1 at 0.
pub(crate) fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        let px = std::f64::consts::PI * x;
        px.sin() / px
    }
}

/// The contact geometry of one helical mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelicalMesh {
    /// Profile contact ratio `eps_alpha > 0`.
    pub profile: f64,
    /// Overlap ratio `eps_beta >= 0` (0: spur).
    pub overlap: f64,
}

impl HelicalMesh {
    /// Coefficient `c_k` of `k(tau)/k_mean = 1 + sum 2 c_k cos(2 pi k tau)`, i.e. the complex
    /// Fourier coefficient of harmonic `k != 0` (it is real and even in `k`).
    pub fn harmonic(&self, k: i64) -> f64 {
        let k = k as f64;
        sinc(k * self.profile) * sinc(k * self.overlap)
    }

    /// `k(tau)/k_mean` evaluated directly from the contact-line length (no series).
    pub fn relative_stiffness(&self, tau: f64) -> f64 {
        let (ea, eb) = (self.profile, self.overlap);
        let reach = 0.5 * (ea + eb);
        let lo = (tau - reach).floor() as i64 - 1;
        let hi = (tau + reach).ceil() as i64 + 1;
        let mut total = 0.0;
        for n in lo..=hi {
            let x = tau - n as f64;
            if eb == 0.0 {
                if x.abs() < 0.5 * ea {
                    total += 1.0;
                }
            } else {
                // |[-ea/2, ea/2] ∩ [x - eb/2, x + eb/2]| / eb
                let a = (-0.5 * ea).max(x - 0.5 * eb);
                let b = (0.5 * ea).min(x + 0.5 * eb);
                total += (b - a).max(0.0) / eb;
            }
        }
        total / ea
    }
}

/// `k(tau)/k_mean` of a [`HelicalMesh`] as a periodic piecewise-linear table: the exact
/// waveform (the contact length is linear between the instants a contact line enters or
/// leaves a tooth face or the face ends), evaluated in a few operations instead of a sum over
/// tooth pairs. The breakpoints are `tau = +-(ea +- eb)/2 mod 1`. A spur mesh (`eb = 0`) is a
/// step function, which a linear table cannot hold: it is evaluated directly.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StiffnessTable {
    mesh: HelicalMesh,
    /// Breakpoints in `[0, 1]`, increasing, first 0 and last 1.
    x: Vec<f64>,
    /// `k/k_mean` at the breakpoints.
    y: Vec<f64>,
    /// Slope of each segment.
    slope: Vec<f64>,
}

impl StiffnessTable {
    /// The table of `mesh`.
    pub fn new(mesh: HelicalMesh) -> Self {
        let (ea, eb) = (mesh.profile, mesh.overlap);
        let mut x = vec![0.0, 1.0];
        for s in [0.5 * (ea + eb), 0.5 * (ea - eb)] {
            for v in [s, -s] {
                let f = v - v.floor();
                if f > 0.0 && f < 1.0 {
                    x.push(f);
                }
            }
        }
        x.sort_by(f64::total_cmp);
        x.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
        let y: Vec<f64> = x.iter().map(|&t| mesh.relative_stiffness(t)).collect();
        let slope = (0..x.len() - 1)
            .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
            .collect();
        StiffnessTable { mesh, x, y, slope }
    }

    /// `k(tau)/k_mean`, equal to [`HelicalMesh::relative_stiffness`] to rounding.
    #[inline(always)]
    pub(crate) fn eval(&self, tau: f64) -> f64 {
        if self.mesh.overlap == 0.0 {
            return self.mesh.relative_stiffness(tau);
        }
        let f = tau - tau.floor();
        let mut i = 0;
        while i + 2 < self.x.len() && f >= self.x[i + 1] {
            i += 1;
        }
        self.y[i] + self.slope[i] * (f - self.x[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table equals the direct contact-length sum to 1e-11 (the ramps of a near-spur mesh
    /// are steep: the rounding of a breakpoint costs ~1e-16 / eb) at 20 000 positions (several
    /// periods, negative positions, breakpoints themselves) for trapezoids, triangles
    /// (`eb > ea` fractions), integer ratios (constant) and the paper's 1.6 / 1.3.
    #[test]
    fn table_matches_direct_evaluation() {
        let cases = [
            (1.6, 1.3),
            (1.45, 0.2),
            (1.2, 0.9),
            (2.0, 1.0),
            (1.5, 2.7),
            (1.0, 0.5),
            (1.9, 0.05),
            (3.3, 1e-4),
        ];
        for (ea, eb) in cases {
            let mesh = HelicalMesh {
                profile: ea,
                overlap: eb,
            };
            let table = StiffnessTable::new(mesh);
            let mut seed = 0x9e37_79b9_7f4a_7c15u64;
            for i in 0..20_000 {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                let tau = if i % 100 == 0 {
                    // a breakpoint, shifted by whole periods
                    0.5 * (ea + eb) + (i / 100) as f64 - 50.0
                } else {
                    20.0 * u - 10.0
                };
                let (a, b) = (table.eval(tau), mesh.relative_stiffness(tau));
                assert!(
                    (a - b).abs() < 1e-11,
                    "ea {ea} eb {eb} tau {tau}: {a} vs {b}"
                );
            }
        }
    }
}
