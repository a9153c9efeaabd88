//! The Hann transmission path `a(t)`: one Hann lobe per carrier revolution.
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

use std::f64::consts::PI;

/// A Hann lobe of relative width `rho = w / Tc` in `(0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HannWindow {
    /// Width over carrier period.
    pub rho: f64,
}

impl HannWindow {
    /// The transmission window of a stage: `window_factor` times `Tc / N` wide.
    pub fn of_stage(s: &crate::gearbox::StageDesign) -> Self {
        HannWindow {
            rho: s.window_factor / s.planets() as f64,
        }
    }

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
        crate::mesh::hann_coefficient(self.rho, q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson integration of the window's Fourier integral over its support.
    fn alpha_numeric(rho: f64, q: i64) -> f64 {
        let n = 20_000;
        let h = rho / n as f64;
        let f = |t: f64| {
            let a = 0.5 + 0.5 * (2.0 * std::f64::consts::PI * t / rho).cos();
            a * (2.0 * std::f64::consts::PI * q as f64 * t).cos()
        };
        let mut s = f(-rho / 2.0) + f(rho / 2.0);
        for i in 1..n {
            let t = -rho / 2.0 + i as f64 * h;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(t);
        }
        s * h / 3.0
    }

    #[test]
    fn window_coefficients_match_numerical_integration() {
        for &rho in &[1.0 / 3.0, 0.25, 0.2, 0.37, 1.0] {
            let w = HannWindow { rho };
            for q in -40..=40 {
                let exact = w.alpha(q);
                let num = alpha_numeric(rho, q);
                assert!(
                    (exact - num).abs() < 1e-12,
                    "rho {rho} q {q}: {exact} vs {num}"
                );
            }
        }
        // The closed-form special values for rho = 1/N (docs/models/phenomenological.md).
        for n in 2..=7_i64 {
            let w = HannWindow {
                rho: 1.0 / n as f64,
            };
            assert!((w.alpha(0) - 0.5 / n as f64).abs() < 1e-15);
            assert!((w.alpha(n) - 0.25 / n as f64).abs() < 1e-15);
            assert!((w.alpha(-n) - 0.25 / n as f64).abs() < 1e-15);
            for m in 2..6 {
                assert_eq!(w.alpha(m * n), 0.0);
                assert_eq!(w.alpha(-m * n), 0.0);
            }
        }
    }

    #[test]
    fn window_values_are_a_hann_lobe_of_the_given_width() {
        let w = HannWindow { rho: 0.25 };
        assert_eq!(w.value(0.0), 1.0);
        assert!((w.value(0.0625) - 0.5).abs() < 1e-15);
        assert_eq!(w.value(0.13), 0.0);
        assert_eq!(w.value(0.5), 0.0);
        assert!((w.value(1.0625) - 0.5).abs() < 1e-12, "periodic");
    }
}
