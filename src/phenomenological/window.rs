//! The transmission window `a(t)`: one Hann lobe per carrier revolution (physics.md section 3).
//!
//! `a(t) = 1/2 + 1/2 cos(2 pi t / w)` for `|t| < w / 2`, zero for the rest of the carrier
//! period `Tc`, repeated every `Tc`; `t = 0` is the moment the planet passes the sensor and the
//! width is `w = rho Tc` with `rho = window_factor / N` (default `Tc / N`).
//!
//! Its Fourier coefficients `a(t) = sum_q alpha_q e^{j 2 pi q t / Tc}` follow from
//! `alpha_q = (1/Tc) int a(t) e^{-j 2 pi q t / Tc} dt`: with `x = q rho`,
//!
//! `alpha_q = (rho / 2) sinc(x) / (1 - x^2)`,
//!
//! real and even; `alpha_0 = rho / 2`, `alpha_q = rho / 4` at `x = +-1`, and `alpha_q = 0` where
//! `x` is any other non-zero integer. For `rho = 1/N`: `alpha_0 = 1/(2N)`,
//! `alpha_{+-N} = 1/(4N)`, `alpha_{+-2N} = alpha_{+-3N} = ... = 0`.

use crate::mesh::sinc;
use std::f64::consts::PI;

/// A Hann lobe of relative width `rho = w / Tc` in `(0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HannWindow {
    /// Width over carrier period.
    pub rho: f64,
}

impl HannWindow {
    /// Value at carrier phase `turns` (carrier revolutions since the planet passed the sensor).
    pub fn value(&self, turns: f64) -> f64 {
        let t = turns - turns.round(); // in [-1/2, 1/2]
        if t.abs() < 0.5 * self.rho {
            0.5 + 0.5 * (2.0 * PI * t / self.rho).cos()
        } else {
            0.0
        }
    }

    /// Fourier coefficient `alpha_q` (closed form).
    pub fn alpha(&self, q: i64) -> f64 {
        let x = q as f64 * self.rho;
        let nearest = x.round();
        if (x - nearest).abs() <= 1e-12 * x.abs().max(1.0) {
            // x is an integer: exact values instead of 0/0 and rounding residue.
            return match nearest.abs() as i64 {
                0 => 0.5 * self.rho,
                1 => 0.25 * self.rho,
                _ => 0.0,
            };
        }
        0.5 * self.rho * sinc(x) / (1.0 - x * x)
    }
}
