//! The time-varying mesh stiffness of a helical mesh (docs/models/phenomenological.md, the mesh
//! stiffness waveform).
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

/// `(rho / 2) sinc(r rho) / (1 - (r rho)^2)`: the Fourier coefficient of order `r` of a unit
/// raised-cosine lobe of relative width `rho` in a unit period, exact where `r rho` is an
/// integer (`rho / 2` at 0, `rho / 4` at +-1, 0 elsewhere). The transmission window's
/// coefficients ([`crate::sensor::HannWindow::alpha`]) and a tooth fault's dip train's
/// ([`crate::gearbox::FaultDesign::dip_coefficient`]).
pub(crate) fn hann_coefficient(rho: f64, r: i64) -> f64 {
    let x = r as f64 * rho;
    let nearest = x.round();
    if (x - nearest).abs() <= 1e-12 * x.abs().max(1.0) {
        return match nearest.abs() as i64 {
            0 => 0.5 * rho,
            1 => 0.25 * rho,
            _ => 0.0,
        };
    }
    0.5 * rho * sinc(x) / (1.0 - x * x)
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

/// The mesh stiffness the lumped model uses: the contact-length waveform's Fourier series
/// truncated at `K` harmonics, `k(tau)/k_mean = 1 + sum_{h=1..K} 2 c_h cos(2 pi h tau)`.
///
/// Why band-limited: a time-stepped trapezoid aliases its harmonics above the Nyquist
/// frequency onto the output lines, each with the wrong planet phase, so lines the planet
/// phasing cancels would come out at -50 dB instead of zero. With a finite series and a step
/// that samples its highest harmonic often enough ([`SAMPLES_PER_HARMONIC`]), every planet's
/// stiffness is sampled from exactly shifted band-limited functions and the cancellation
/// survives to rounding. The same coefficients serve a frequency-domain solution.
///
/// `K` is part of the physics, not of the output range: given (`lumped.mesh_harmonics`) or
/// automatic ([`automatic_harmonics`]): every harmonic larger than [`AUTO_TOLERANCE`] of
/// the largest is kept.
#[derive(Debug, Clone)]
pub struct MeshStiffness {
    /// `2 c_h` for `h = 1..=K`.
    amplitudes: Vec<f64>,
    /// The series sampled at [`TABLE_POINTS`] points of one period, for [`MeshStiffness::eval`]
    /// (shared by the clones every contact of a stage holds). Sampled on the first
    /// [`MeshStiffness::eval`]: the frequency-domain solution reads the coefficients only.
    table: std::sync::Arc<std::sync::OnceLock<Box<[f64]>>>,
}

impl PartialEq for MeshStiffness {
    /// Equal series (the table is a function of the amplitudes).
    fn eq(&self, other: &Self) -> bool {
        self.amplitudes == other.amplitudes
    }
}

/// Points per period of the sampled series (a power of two): cubic interpolation between
/// them reproduces the series to 1e-11 (36 harmonics) to 3e-9 (64) of `k_mean`.
pub const TABLE_POINTS: usize = 4096;

/// Harmonics of the stiffness smaller than this fraction of the largest one are dropped by
/// [`automatic_harmonics`].
pub const AUTO_TOLERANCE: f64 = 1e-3;
/// Fewest harmonics [`automatic_harmonics`] keeps (when the waveform varies at all).
pub const AUTO_MIN_HARMONICS: usize = 8;
/// Most harmonics [`automatic_harmonics`] keeps (a spur mesh's step waveform has harmonics
/// decaying only as `1/h`: it is cut here, with the ringing that implies).
pub const AUTO_MAX_HARMONICS: usize = 64;
/// Time steps per period of the highest stiffness harmonic kept: the Nyquist frequency is
/// then three times that harmonic, above the products of stiffness and response harmonics.
pub const SAMPLES_PER_HARMONIC: usize = 6;

/// The number of harmonics kept automatically for a mesh: the highest `h` (up to
/// [`AUTO_MAX_HARMONICS`], at least [`AUTO_MIN_HARMONICS`]) whose `|c_h|` exceeds
/// [`AUTO_TOLERANCE`] of the largest `|c_h|`; 0 for a constant stiffness.
pub fn automatic_harmonics(mesh: HelicalMesh) -> usize {
    let c: Vec<f64> = (1..=4 * AUTO_MAX_HARMONICS as i64)
        .map(|h| mesh.harmonic(h).abs())
        .collect();
    let cmax = c.iter().cloned().fold(0.0, f64::max);
    if cmax <= 1e-12 {
        return 0;
    }
    let last = c
        .iter()
        .rposition(|&x| x > AUTO_TOLERANCE * cmax)
        .map_or(0, |i| i + 1);
    last.clamp(AUTO_MIN_HARMONICS, AUTO_MAX_HARMONICS)
}

impl MeshStiffness {
    /// The series of `mesh` with `harmonics` harmonics (0: [`automatic_harmonics`]).
    pub fn new(mesh: HelicalMesh, harmonics: usize) -> Self {
        let k = if harmonics == 0 {
            automatic_harmonics(mesh)
        } else {
            harmonics
        };
        Self::from_amplitudes((1..=k as i64).map(|h| 2.0 * mesh.harmonic(h)).collect())
    }

    fn from_amplitudes(amplitudes: Vec<f64>) -> Self {
        MeshStiffness {
            amplitudes,
            table: Default::default(),
        }
    }

    /// The sampled series: one point before the period and two after it, so an
    /// interpolation reads four consecutive entries without wrapping.
    fn sampled(&self) -> Box<[f64]> {
        (-1..TABLE_POINTS as i64 + 2)
            .map(|i| self.series(i as f64 / TABLE_POINTS as f64))
            .collect()
    }

    /// A constant stiffness (`k = k_mean`).
    pub fn constant() -> Self {
        Self::from_amplitudes(Vec::new())
    }

    /// Harmonics kept, `K`.
    pub fn harmonics(&self) -> usize {
        self.amplitudes.len()
    }

    /// The complex Fourier coefficient `c_h` of `k/k_mean` (`c_0 = 1`, 0 beyond `K`).
    pub fn coefficient(&self, h: i64) -> f64 {
        match h.unsigned_abs() as usize {
            0 => 1.0,
            a if a <= self.amplitudes.len() => 0.5 * self.amplitudes[a - 1],
            _ => 0.0,
        }
    }

    /// `k(tau)/k_mean`: the series sampled in one period and interpolated (Catmull-Rom cubic,
    /// a few operations whatever the harmonic count; within 3e-9 of [`MeshStiffness::series`]
    /// for up to 64 harmonics, a test checks it).
    #[inline(always)]
    pub fn eval(&self, tau: f64) -> f64 {
        if self.amplitudes.is_empty() {
            return 1.0;
        }
        let u = (tau - tau.floor()) * TABLE_POINTS as f64;
        let i = (u as usize).min(TABLE_POINTS - 1);
        let x = u - i as f64;
        let table = self.table.get_or_init(|| self.sampled());
        // Entries i - 1 .. i + 2 of the period sit at i .. i + 3 of the padded table.
        let [p0, p1, p2, p3] = [table[i], table[i + 1], table[i + 2], table[i + 3]];
        p1 + 0.5
            * x
            * (p2 - p0
                + x * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + x * (3.0 * (p1 - p2) + p3 - p0)))
    }

    /// `k(tau)/k_mean` from the cosine series itself (Clenshaw's recurrence: one cosine per
    /// call, `2 K` operations).
    pub fn series(&self, tau: f64) -> f64 {
        if self.amplitudes.is_empty() {
            return 1.0;
        }
        let x = (std::f64::consts::TAU * tau).cos();
        let (mut b1, mut b2) = (0.0, 0.0);
        for &a in self.amplitudes.iter().rev() {
            let b0 = a + 2.0 * x * b1 - b2;
            b2 = b1;
            b1 = b0;
        }
        // sum_{h>=1} a_h cos(h theta) = b1 cos(theta) - b2.
        1.0 + b1 * x - b2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series equals a direct sum of its cosines, converges to the contact-length
    /// waveform as harmonics are added, and the automatic count follows the tolerance.
    #[test]
    fn band_limited_series_is_the_truncated_waveform() {
        let mesh = HelicalMesh {
            profile: 1.6,
            overlap: 1.3,
        };
        for k in [1usize, 5, 36] {
            let s = MeshStiffness::new(mesh, k);
            assert_eq!(s.harmonics(), k);
            for i in 0..200 {
                let tau = -3.0 + 0.0371 * i as f64;
                let direct: f64 = 1.0
                    + (1..=k as i64)
                        .map(|h| {
                            2.0 * mesh.harmonic(h) * (std::f64::consts::TAU * h as f64 * tau).cos()
                        })
                        .sum::<f64>();
                assert!((s.series(tau) - direct).abs() < 1e-13, "{k} {tau}");
            }
        }
        // The interpolated table equals the series (the models' accuracy does not depend on it).
        for k in [8usize, 36, 64] {
            let s = MeshStiffness::new(mesh, k);
            let worst = (0..20_000)
                .map(|i| {
                    let tau = -2.0 + 4.0 * i as f64 / 20_000.0 + 1.234e-5;
                    (s.eval(tau) - s.series(tau)).abs()
                })
                .fold(0.0, f64::max);
            assert!(worst < 5e-9, "{k} harmonics: table error {worst}");
        }
        // The trapezoid is continuous: its series converges uniformly (error ~ 1/K).
        let fine = MeshStiffness::new(mesh, 2000);
        let worst = (0..1000)
            .map(|i| {
                let tau = i as f64 / 1000.0;
                (fine.series(tau) - mesh.relative_stiffness(tau)).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-4, "{worst}");
        // Automatic count: every dropped harmonic is below the tolerance of the largest.
        let k = automatic_harmonics(mesh);
        assert!((AUTO_MIN_HARMONICS..=AUTO_MAX_HARMONICS).contains(&k));
        let cmax = (1..200).map(|h| mesh.harmonic(h).abs()).fold(0.0, f64::max);
        assert!((k as i64 + 1..256).all(|h| mesh.harmonic(h).abs() <= AUTO_TOLERANCE * cmax));
        assert!(mesh.harmonic(k as i64).abs() > AUTO_TOLERANCE * cmax || k == AUTO_MIN_HARMONICS);
        // Integer contact ratio: constant stiffness, nothing kept.
        let flat = HelicalMesh {
            profile: 2.0,
            overlap: 1.0,
        };
        assert_eq!(automatic_harmonics(flat), 0);
        assert_eq!(MeshStiffness::new(flat, 0).eval(0.3), 1.0);
        assert_eq!(
            MeshStiffness::new(mesh, 3).coefficient(-2),
            mesh.harmonic(2)
        );
        assert_eq!(MeshStiffness::new(mesh, 3).coefficient(4), 0.0);
    }
}
