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
pub fn sinc(x: f64) -> f64 {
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
