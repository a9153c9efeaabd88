//! The cosine transfer path: every planet seen all the time, with a gain that falls off with
//! its angle from the sensor.
//!
//! `a(theta) = ((1 + cos theta) / 2)^p = cos^{2p}(theta / 2)`, `theta = 2 pi u` the planet's
//! angle past the sensor (`u` its carrier phase in turns), `p > 0` (`sensor.cosine_power`).
//!
//! Its Fourier coefficients `a(u) = sum_m alpha_m e^{j 2 pi m u}` are
//!
//! `alpha_m = Gamma(2p + 1) / (4^p Gamma(p + 1 + m) Gamma(p + 1 - m))`,
//!
//! real and even. For an integer `p` they are `C(2p, p + m) / 4^p` for `|m| <= p` and exactly
//! zero beyond (the binomial expansion of `((e^{j theta/2} + e^{-j theta/2}) / 2)^{2p}`); for
//! a non-integer `p` every order is non-zero, alternating in sign beyond `|m| > p` and
//! falling as `|m|^-(2p + 1)`. They are computed by the exact ratio
//! `alpha_{m+1} / alpha_m = (p - m) / (p + m + 1)` from
//! `alpha_0 = Gamma(p + 1/2) / (sqrt(pi) Gamma(p + 1))` (the duplication formula), itself
//! `prod_{i=1..n} (f + i - 1/2) / (f + i)` times `Gamma(f + 1/2) / (sqrt(pi) Gamma(f + 1))` for
//! `p = n + f`, `0 <= f < 1` (the last factor is 1 for `f = 0`, so an integer `p` needs no
//! Gamma function at all). The recurrence costs `|m|` products: an integer `p` stops at
//! `|m| = p`.

use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

/// The cosine path of power `p > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosinePath {
    /// The exponent `p`.
    pub power: f64,
}

/// `ln Gamma(x)` for `x > 0` by Lanczos' approximation (g = 7, nine terms; relative error
/// about `1e-15` on `[0.5, 2]`, where [`CosinePath`] uses it).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    // The published coefficients, as printed.
    #[allow(clippy::excessive_precision)]
    const C: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

impl CosinePath {
    /// Whether `p` is a whole number (the coefficients then end at `|m| = p`).
    pub fn integer_power(&self) -> Option<i64> {
        (self.power.fract() == 0.0 && self.power <= 1e6).then_some(self.power as i64)
    }

    /// `alpha_0 = Gamma(p + 1/2) / (sqrt(pi) Gamma(p + 1))` (module docs).
    fn alpha0(&self) -> f64 {
        let p = self.power;
        let n = p.floor();
        let f = p - n;
        let mut a = if f == 0.0 {
            1.0
        } else {
            (ln_gamma(f + 0.5) - ln_gamma(f + 1.0)).exp() / PI.sqrt()
        };
        let mut i = 1.0;
        while i <= n {
            a *= (f + i - 0.5) / (f + i);
            i += 1.0;
        }
        a
    }

    /// The gain at carrier phase `turns` past the sensor.
    pub fn value(&self, turns: f64) -> f64 {
        let c = 0.5 + 0.5 * (std::f64::consts::TAU * turns).cos();
        let c = c.max(0.0);
        match self.integer_power() {
            Some(n) if n <= i32::MAX as i64 => c.powi(n as i32),
            _ => c.powf(self.power),
        }
    }

    /// Fourier coefficient `alpha_m` (module docs).
    pub fn alpha(&self, m: i64) -> f64 {
        let m = m.unsigned_abs();
        if let Some(n) = self.integer_power() {
            if m > n as u64 {
                return 0.0;
            }
        }
        let p = self.power;
        let mut a = self.alpha0();
        for i in 0..m {
            let i = i as f64;
            a *= (p - i) / (p + i + 1.0);
        }
        a
    }

    /// The orders `m` with `alpha_m != 0` of an integer power, `-p..=p` (`None`: every order).
    pub fn support(&self) -> Option<i64> {
        self.integer_power()
    }

    /// `J_q = int a(u) H(u - u_c) e^{-j 2 pi q u} du` over one carrier turn: the path seen
    /// through a raised-cosine dip `H(v) = 1/2 + 1/2 cos(2 pi v / rho_d)` for `|v| < rho_d / 2`
    /// (zero elsewhere, `0 < rho_d <= 1`) centred `u_c` turns past the sensor (a ring tooth
    /// fault's dip, [`crate::gearbox::FaultDesign`]).
    ///
    /// An integer `p` is exact: `a` is the finite sum `sum_{|m| <= p} alpha_m e^{j 2 pi m u}`,
    /// and each exponential against the dip train is the dip's own coefficient,
    /// `J_q = sum_m alpha_m e^{-j 2 pi (q - m) u_c} h_{q - m}` with `h_r` the Hann coefficient
    /// of width `rho_d`. A non-integer `p` is integrated numerically over the dip's support
    /// (adaptive 20-point Gauss-Legendre, split where the gain has its kink at `theta = pi`;
    /// absolute accuracy about `1e-15`, a test checks `1e-12` against the exact integer route
    /// and a fine Simpson rule).
    pub fn dip_coefficient(&self, rho_d: f64, u_c: f64, q: i64) -> Complex64 {
        match self.integer_power() {
            Some(n) => self.dip_coefficient_exact(n, rho_d, u_c, q),
            None => self.dip_coefficient_numeric(rho_d, u_c, q),
        }
    }

    fn dip_coefficient_exact(&self, n: i64, rho_d: f64, u_c: f64, q: i64) -> Complex64 {
        let mut total = Complex64::new(0.0, 0.0);
        for m in -n..=n {
            let r = q - m;
            let h = crate::mesh::hann_coefficient(rho_d, r);
            if h == 0.0 {
                continue;
            }
            let ph = -TAU * (r as f64 * u_c).rem_euclid(1.0);
            total += Complex64::from_polar(self.alpha(m) * h, ph);
        }
        total
    }

    fn dip_coefficient_numeric(&self, rho_d: f64, u_c: f64, q: i64) -> Complex64 {
        let f = |u: f64| {
            let h = 0.5 + 0.5 * (TAU * (u - u_c) / rho_d).cos();
            let w = self.value(u) * h;
            Complex64::from_polar(w, -TAU * (q as f64 * u).rem_euclid(1.0))
        };
        let (lo, hi) = (u_c - 0.5 * rho_d, u_c + 0.5 * rho_d);
        // The kinks of the gain (theta = pi) inside the support: split there.
        let mut cuts = vec![lo];
        let mut k = (lo - 0.5).ceil();
        while k + 0.5 < hi {
            if k + 0.5 > lo {
                cuts.push(k + 0.5);
            }
            k += 1.0;
        }
        cuts.push(hi);
        cuts.windows(2).map(|w| adaptive(&f, w[0], w[1], 48)).sum()
    }
}

/// The nodes and weights of 20-point Gauss-Legendre on `[-1, 1]` (Newton on `P_20`).
fn gauss_legendre() -> &'static [(f64, f64)] {
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = 20;
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 1.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let kf = k as f64;
                        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    })
}

fn gl(f: &impl Fn(f64) -> Complex64, a: f64, b: f64) -> Complex64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    gauss_legendre()
        .iter()
        .map(|&(x, w)| f(mid + half * x) * (w * half))
        .sum()
}

/// Adaptive bisection of [`gl`] until the halves agree to `1e-16` absolute.
fn adaptive(f: &impl Fn(f64) -> Complex64, a: f64, b: f64, depth: u32) -> Complex64 {
    let whole = gl(f, a, b);
    let m = 0.5 * (a + b);
    let (l, r) = (gl(f, a, m), gl(f, m, b));
    if depth == 0 || (l + r - whole).norm() < 1e-16 {
        l + r
    } else {
        adaptive(f, a, m, depth - 1) + adaptive(f, m, b, depth - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson integration of `int_{-1/2}^{1/2} a(u) cos(2 pi m u) du`.
    fn alpha_numeric(c: &CosinePath, m: i64) -> f64 {
        let n = 200_000;
        let h = 1.0 / n as f64;
        let f = |u: f64| c.value(u) * (std::f64::consts::TAU * m as f64 * u).cos();
        let mut s = f(-0.5) + f(0.5);
        for i in 1..n {
            let u = -0.5 + i as f64 * h;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(u);
        }
        s * h / 3.0
    }

    fn binomial(n: u64, k: u64) -> f64 {
        (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
    }

    #[test]
    fn cosine_coefficients_match_numerical_integration() {
        // The non-integer powers have a kink of order |theta - pi|^(2p) at theta = pi: the
        // integral converges more slowly there, hence their looser bound.
        for &(p, tol) in &[
            (1.0, 1e-13),
            (2.0, 1e-13),
            (3.0, 1e-13),
            (2.5, 1e-10),
            (0.7, 1e-7),
        ] {
            let c = CosinePath { power: p };
            for m in -12..=12 {
                let exact = c.alpha(m);
                let num = alpha_numeric(&c, m);
                assert!((exact - num).abs() < tol, "p {p} m {m}: {exact} vs {num}");
            }
        }
    }

    /// The closed forms: `C(2p, p + m) / 4^p` for `|m| <= p`, exactly zero beyond; the
    /// sideband ratios `alpha_1 / alpha_0 = p / (p + 1)` and
    /// `alpha_2 / alpha_0 = p (p - 1) / ((p + 1)(p + 2))`.
    #[test]
    fn integer_powers_are_binomials_and_end_at_p() {
        for p in 1..=3u64 {
            let c = CosinePath { power: p as f64 };
            for m in 0..=p {
                let b = binomial(2 * p, p + m) / 4f64.powi(p as i32);
                assert!((c.alpha(m as i64) - b).abs() < 1e-16, "p {p} m {m}");
                assert_eq!(c.alpha(m as i64), c.alpha(-(m as i64)));
            }
            for m in p + 1..p + 40 {
                assert_eq!(c.alpha(m as i64), 0.0);
                assert_eq!(c.alpha(-(m as i64)), 0.0);
            }
            let pf = p as f64;
            let r1 = c.alpha(1) / c.alpha(0);
            assert!((r1 - pf / (pf + 1.0)).abs() < 1e-15, "p {p}: {r1}");
            let r2 = c.alpha(2) / c.alpha(0);
            let want = pf * (pf - 1.0) / ((pf + 1.0) * (pf + 2.0));
            assert!((r2 - want).abs() < 1e-15, "p {p}: {r2}");
        }
        // p = 1: 1/2, 1/4; p = 2: 3/8, 1/4, 1/16; p = 3: 5/16, 15/64, 3/32, 1/64.
        let c = CosinePath { power: 2.0 };
        assert_eq!([c.alpha(0), c.alpha(1), c.alpha(2)], [0.375, 0.25, 0.0625]);
    }

    /// The dip coefficient: the exact route (integer `p`) and the numerical one agree, and
    /// both match a fine Simpson rule of the defining integral, for dips anywhere on the
    /// ring (across the kink at `theta = pi` too).
    #[test]
    fn dip_coefficients_match_their_integral() {
        let simpson = |c: &CosinePath, rho_d: f64, u_c: f64, q: i64| {
            let n = 40_000;
            let (lo, h) = (u_c - 0.5 * rho_d, rho_d / n as f64);
            let f = |u: f64| {
                let d = 0.5 + 0.5 * (TAU * (u - u_c) / rho_d).cos();
                Complex64::from_polar(c.value(u) * d, -TAU * q as f64 * u)
            };
            let mut s = f(lo) + f(lo + rho_d);
            for i in 1..n {
                s += f(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            s * (h / 3.0)
        };
        for &(rho_d, u_c) in &[
            (1.0 / 150.0, 0.0),
            (1.0 / 150.0, 0.25),
            (0.02, 0.49),
            (0.05, -0.3),
        ] {
            for q in -6..=6 {
                let c = CosinePath { power: 2.0 };
                let exact = c.dip_coefficient(rho_d, u_c, q);
                let numeric = c.dip_coefficient_numeric(rho_d, u_c, q);
                let s = simpson(&c, rho_d, u_c, q);
                assert!(
                    (exact - numeric).norm() < 1e-12,
                    "{rho_d} {u_c} {q}: {exact} {numeric}"
                );
                assert!((exact - s).norm() < 1e-12, "{rho_d} {u_c} {q}: {exact} {s}");
                let c = CosinePath { power: 1.5 };
                let a = c.dip_coefficient(rho_d, u_c, q);
                let s = simpson(&c, rho_d, u_c, q);
                assert!((a - s).norm() < 1e-12, "p 1.5 {rho_d} {u_c} {q}: {a} {s}");
            }
        }
    }

    /// The Gamma route for non-integer powers against the general closed form by another
    /// route: `alpha_0` of `p` and `p + 1` are related by `(p + 1/2) / (p + 1)`, and the sum
    /// of all coefficients is the gain at the sensor, 1.
    #[test]
    fn non_integer_powers_sum_to_the_gain_at_the_sensor() {
        for &p in &[1.5, 2.5, 4.25] {
            let c = CosinePath { power: p };
            let d = CosinePath { power: p + 1.0 };
            assert!((d.alpha(0) / c.alpha(0) - (p + 0.5) / (p + 1.0)).abs() < 1e-14);
            let sum: f64 = (-2000..=2000).map(|m| c.alpha(m)).sum();
            // The tail beyond M falls as M^-2p.
            let tail = 2e3f64.powf(-2.0 * p);
            assert!((sum - 1.0).abs() < tail + 1e-13, "p {p}: {sum}");
        }
        // p = 1/2: |cos(theta / 2)|, alpha_0 = 2 / pi.
        // p = 1/2: |cos(theta / 2)|, alpha_m = (2 / pi) (-1)^(m + 1) / (4 m^2 - 1).
        let c = CosinePath { power: 0.5 };
        for m in 0..12i64 {
            let want = 2.0 / PI * if m % 2 == 0 { -1.0 } else { 1.0 } / (4 * m * m - 1) as f64;
            assert!((c.alpha(m) - want).abs() < 1e-15, "m {m}");
        }
    }
}
