//! The argument of a complex number, `atan2(y, x)`, without a call into libm: the phase of
//! every line a sweep writes (issue 14: glibc's `atan2` was a tenth of a geometry sweep's
//! time).
//!
//! The octant reduction takes `|y|` and `|x|` to `t = min / max` in `[0, 1]`, then
//! `t > tan(pi/8)` to `(min - max) / (min + max)` (plus `pi/4`), so `|t| <= tan(pi/8)`
//! with one division either way. On that interval `atan t = t + t z P(z)`, `z = t^2`, with
//! `P` the degree-10 Chebyshev fit of `(atan sqrt z - sqrt z) / z^(3/2)` on
//! `[0, tan^2(pi/8)]` (computed with mpmath at 50 digits: its error is `3.2e-17`, which
//! reaches the result scaled by `z <= 0.172`, far below half an ulp). The octant is
//! restored by adding to (or subtracting from) a multiple of `pi/4` split into a double and
//! its remainder, in one rounding.
//!
//! Accuracy: within 2 ulp of the correctly rounded result and `4.5e-16` rad absolute
//! (tests compare with the standard library over millions of points of every octant and
//! scale); the same bits on every x86-64 or other IEEE machine (plain multiplies and adds,
//! no fused ones). Zeros, infinities, NaN and magnitudes above `1e300` take the standard
//! library's `atan2`, so every special case (signed zeros included) is its.

/// `m pi/4`, `m = 0..=4`, as a double and the rest (mpmath, 50 digits).
const QUARTERS: [(f64, f64); 5] = [
    (0.0, 0.0),
    (std::f64::consts::FRAC_PI_4, 3.061_616_997_868_383e-17),
    (std::f64::consts::FRAC_PI_2, 6.123_233_995_736_766e-17),
    (2.356_194_490_192_345, 9.184_850_993_605_148e-17),
    (std::f64::consts::PI, 1.224_646_799_147_353_2e-16),
];
/// `tan(pi/8) = sqrt 2 - 1`.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// `P(z)`, highest degree first (the fit's coefficients rounded to doubles; its constant
/// term is `-1/3` to the double).
const P: [f64; 11] = [
    -0.019_176_887_119_062_26,
    0.039_231_658_295_587_19,
    -0.050_854_497_379_402_6,
    0.058_581_489_128_022_1,
    -0.066_645_114_473_819_48,
    0.076_921_831_908_260_87,
    -0.090_909_045_781_239_03,
    0.111_111_110_152_563_61,
    -0.142_857_142_846_665_42,
    0.199_999_999_999_955_2,
    -0.333_333_333_333_333_3,
];

/// `atan2(y, x)` in `(-pi, pi]` (see the module docs for its accuracy).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (mn, mx) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if !(mn > 0.0 && mx <= 1e300) {
        return y.atan2(x); // zeros, infinities, NaN, near overflow
    }
    let far = mn > TAN_PI_8 * mx;
    let (num, den) = if far { (mn - mx, mn + mx) } else { (mn, mx) };
    let t = num / den;
    let z = t * t;
    // P(z) by Estrin's scheme (a chain of 4 multiply-adds, not Horner's 10: the phases of
    // a spectrum are computed one after another, and their latency was the cost).
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let e = |i: usize| P[10 - i] + P[9 - i] * z; // c_i + c_{i+1} z
    let a = e(0) + e(2) * z2; // degrees 0..=3
    let b = e(4) + e(6) * z2; // 4..=7
    let c = e(8) + P[0] * z2; // 8..=10
    let p = a + b * z4 + c * z8;
    let p = t + t * z * p; // atan(t)

    // The octant: the angle is `m pi/4 + p` or `m pi/4 - p` (`pi/2 - a` when |y| > |x|,
    // `pi - a` when x < 0), added in one rounding with `m pi/4`'s remainder.
    let (swap, neg) = (ay > ax, x.is_sign_negative());
    let f = far as usize;
    let m = match (neg, swap) {
        (false, false) => f,
        (false, true) => 2 - f,
        (true, false) => 4 - f,
        (true, true) => 2 + f,
    };
    let (hi, lo) = QUARTERS[m];
    let r = if swap != neg {
        hi + (lo - p)
    } else {
        hi + (lo + p)
    };
    r.copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ulps between two doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// A small deterministic generator (xorshift64*), uniform in `[0, 1)`.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The oracle is the standard library (glibc's correctly rounded `atan2`): over points of
    /// every octant, uniform in angle and in log-magnitude over 1e-200..1e200, and points
    /// right at the octant and `tan(pi/8)` boundaries, the result is within 2 ulp and
    /// `4.5e-16` rad.
    #[test]
    fn atan2_is_within_two_ulp_of_the_standard_library() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut worst = (0u64, 0.0f64);
        let mut check = |y: f64, x: f64| {
            let (a, b) = (atan2(y, x), y.atan2(x));
            let u = ulps(a, b);
            let e = (a - b).abs();
            assert!(
                u <= 2 && e <= 4.5e-16,
                "atan2({y:e}, {x:e}) = {a:e}, std {b:e}: {u} ulp"
            );
            worst = (worst.0.max(u), worst.1.max(e));
        };
        for _ in 0..2_000_000 {
            let th = (rng.next() * 2.0 - 1.0) * std::f64::consts::PI;
            let m = 10f64.powf(rng.next() * 400.0 - 200.0);
            check(m * th.sin(), m * th.cos());
        }
        for _ in 0..1_000_000 {
            // Independent components of any sign and scale.
            let y = (rng.next() - 0.5) * 10f64.powf(rng.next() * 20.0 - 10.0);
            let x = (rng.next() - 0.5) * 10f64.powf(rng.next() * 20.0 - 10.0);
            check(y, x);
        }
        for &b in &[TAN_PI_8, 1.0] {
            let mut v = b;
            for _ in 0..200 {
                for (y, x) in [(v, 1.0), (1.0, v), (-v, 1.0), (v, -1.0), (-1.0, -v)] {
                    check(y, x);
                }
                v = f64::from_bits(v.to_bits() - 1);
            }
            let mut v = b;
            for _ in 0..200 {
                check(v, 1.0);
                check(1.0, -v);
                v = f64::from_bits(v.to_bits() + 1);
            }
        }
        // Subnormal and tiny components beside normal ones.
        for &t in &[1e-310, -1e-310, 5e-324, -5e-324, 1e-300, 3e-200] {
            for &o in &[1.0, -1.0, 2.5e-3, -7e10] {
                check(t, o);
                check(o, t);
            }
        }
        // A tight bound, so a worse approximation fails: the fit is close to 1 ulp.
        assert!(worst.0 <= 2, "{worst:?}");
    }

    /// Special values are the standard library's, bit for bit (signed zeros included).
    #[test]
    fn special_values_are_the_standard_librarys() {
        let v = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e301,
            -1e308,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &y in &v {
            for &x in &v {
                let (a, b) = (atan2(y, x), y.atan2(x));
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "atan2({y:e}, {x:e}) = {a:e}, std {b:e}"
                );
            }
        }
    }

    /// Exact angles: the axes and diagonals give the correctly rounded multiples of `pi/4`.
    #[test]
    fn axes_and_diagonals_are_exact() {
        use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
        assert_eq!(atan2(0.0, 3.0), 0.0);
        assert_eq!(atan2(3.0, 0.0), FRAC_PI_2);
        assert_eq!(atan2(0.0, -3.0), PI);
        assert_eq!(atan2(2.0, 2.0), FRAC_PI_4);
        assert_eq!(atan2(-2.0, -2.0), (-2.0f64).atan2(-2.0));
    }
}
