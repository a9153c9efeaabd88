//! Sobol' first-order and total indices from a Saltelli design, SALib's estimators.
//!
//! The outputs `y` come in base rows of `D + 2`: `A`, `AB_1 .. AB_D`, `B` (SALib's order for
//! `calc_second_order = False`, [`crate::sweep::plan`]). As `SALib.analyze.sobol.analyze`
//! (1.6) does:
//! - `y` is standardised first, `(y - mean) / std` (population moments over every output);
//! - `S1_j = mean(B (AB_j - A)) / var([A; B])` (Saltelli et al. 2010),
//!   `ST_j = mean((A - AB_j)^2) / 2 / var([A; B])` (Jansen), `var` the population variance
//!   of `A` and `B` together;
//! - an index is undefined (NaN; `null` in JSON, `undefined` in tables) where the output is
//!   constant ([`is_constant`]: its range at most `1e-12` of its largest magnitude, which
//!   also catches rounding residue on a constant) or `[A; B]` is (its standardised range or
//!   variance at most the machine epsilon). SALib divides by the zero variance there and
//!   gives NaN (with a runtime warning) or, after its standardisation, indices of rounding
//!   noise; gearsweep keeps the NaN and never reports 0, which would read as "no influence";
//!   a bootstrap draw whose `[A; B]` is constant is left out of the interval (NaN when fewer
//!   than two draws remain);
//! - confidence intervals are bootstrap: `resamples` draws of `N` base rows with replacement,
//!   the indices of each, and `Z` times their standard deviation (`ddof = 1`), `Z = 1.96` for
//!   95%. The draws are gearsweep's own (seeded), not numpy's, so the intervals agree with
//!   SALib's in distribution, not digit for digit; the indices agree to rounding.

use crate::sweep::sampling::unit;

/// The normal quantile of a two-sided 95% interval, `Phi^-1(0.975)`.
pub const Z95: f64 = 1.959_963_984_540_054;

/// SALib's default number of bootstrap resamples.
pub const RESAMPLES: usize = 100;

/// One parameter's indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indices {
    /// First-order index.
    pub s1: f64,
    /// Half-width of its 95% confidence interval.
    pub s1_conf: f64,
    /// Total index.
    pub st: f64,
    /// Half-width of its 95% confidence interval.
    pub st_conf: f64,
}

fn mean(x: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = x.len();
    x.sum::<f64>() / n as f64
}

/// Population variance and range of `a` and `b` together.
fn var_range(a: &[f64], b: &[f64]) -> (f64, f64) {
    let all = || a.iter().chain(b).copied();
    let m = all().sum::<f64>() / (a.len() + b.len()) as f64;
    let v = all().map(|x| (x - m) * (x - m)).sum::<f64>() / (a.len() + b.len()) as f64;
    let (lo, hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
        (l.min(x), h.max(x))
    });
    (v, hi - lo)
}

/// Whether `y` is constant to rounding: its range at most `1e-12` of its largest magnitude
/// (every value 0 included). Its Sobol' indices are undefined.
pub fn is_constant(y: &[f64]) -> bool {
    let (lo, hi, big) = y.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64),
        |(l, h, m), &x| (l.min(x), h.max(x), m.max(x.abs())),
    );
    hi - lo <= 1e-12 * big
}

fn first_order(a: &[f64], ab: &[f64], b: &[f64]) -> f64 {
    let (v, range) = var_range(a, b);
    if range <= f64::EPSILON || v <= f64::EPSILON {
        return f64::NAN;
    }
    mean((0..a.len()).map(|i| b[i] * (ab[i] - a[i]))) / v
}

fn total_order(a: &[f64], ab: &[f64], b: &[f64]) -> f64 {
    let (v, range) = var_range(a, b);
    if range <= f64::EPSILON || v <= f64::EPSILON {
        return f64::NAN;
    }
    0.5 * mean((0..a.len()).map(|i| (a[i] - ab[i]) * (a[i] - ab[i]))) / v
}

/// Sample standard deviation (`ddof = 1`) of the finite values of `x` (NaN with fewer
/// than two).
fn std1(x: &[f64]) -> f64 {
    let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The indices of the `d` parameters from Saltelli-ordered outputs `y` (`N (d + 2)` values),
/// with `resamples` bootstrap draws seeded by `seed`. `None` when `y` is not a whole number of
/// base rows or has none. Every index is NaN when `y` [`is_constant`].
pub fn indices(y: &[f64], d: usize, resamples: usize, seed: u64) -> Option<Vec<Indices>> {
    let step = d + 2;
    if d == 0 || y.is_empty() || !y.len().is_multiple_of(step) {
        return None;
    }
    let n = y.len() / step;
    if is_constant(y) {
        return Some(vec![
            Indices {
                s1: f64::NAN,
                s1_conf: f64::NAN,
                st: f64::NAN,
                st_conf: f64::NAN,
            };
            d
        ]);
    }
    // Standardise as SALib does.
    let m = y.iter().sum::<f64>() / y.len() as f64;
    let sd = (y.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / y.len() as f64).sqrt();
    let z: Vec<f64> = y.iter().map(|v| (v - m) / sd).collect();
    let a: Vec<f64> = (0..n).map(|i| z[i * step]).collect();
    let b: Vec<f64> = (0..n).map(|i| z[i * step + d + 1]).collect();
    let ab = |j: usize| -> Vec<f64> { (0..n).map(|i| z[i * step + 1 + j]).collect() };
    // The bootstrap draws: one set of base rows per resample, shared by every parameter.
    let draws: Vec<Vec<usize>> = (0..resamples)
        .map(|k| {
            (0..n)
                .map(|i| ((unit(seed, i as u64, k as u64) * n as f64) as usize).min(n - 1))
                .collect()
        })
        .collect();
    let pick = |x: &[f64], r: &[usize]| -> Vec<f64> { r.iter().map(|&i| x[i]).collect() };
    let resampled: Vec<(Vec<f64>, Vec<f64>)> =
        draws.iter().map(|r| (pick(&a, r), pick(&b, r))).collect();
    let mut out = Vec::with_capacity(d);
    for j in 0..d {
        let abj = ab(j);
        let (mut s1s, mut sts) = (Vec::new(), Vec::new());
        for (r, (ra, rb)) in draws.iter().zip(&resampled) {
            let rab = pick(&abj, r);
            s1s.push(first_order(ra, &rab, rb));
            sts.push(total_order(ra, &rab, rb));
        }
        let conf = |v: &[f64]| Z95 * std1(v);
        out.push(Indices {
            s1: first_order(&a, &abj, &b),
            s1_conf: conf(&s1s),
            st: total_order(&a, &abj, &b),
            st_conf: conf(&sts),
        });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::sampling::sobol;
    use std::f64::consts::PI;

    /// The Ishigami function `sin x1 + a sin^2 x2 + b x3^4 sin x1` on `[-pi, pi]^3`.
    fn ishigami(x: [f64; 3], a: f64, b: f64) -> f64 {
        x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
    }

    #[test]
    fn ishigami_indices_match_their_closed_form_within_the_intervals() {
        let (a, b) = (7.0, 0.1);
        // Closed form (Ishigami & Homma 1990; Sobol' & Levitan 1999).
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        let s1 = [v1 / v, v2 / v, 0.0];
        let st = [(v1 + v13) / v, v2 / v, v13 / v];
        // A Saltelli design of the 6-dimensional Sobol sequence, SALib's row order.
        let (d, n) = (3usize, 8192u64);
        let mut y = Vec::new();
        for base in 0..n {
            let u = |dim: usize| sobol(base + 1, dim, 0) * 2.0 * PI - PI;
            let xa = [u(0), u(1), u(2)];
            let xb = [u(3), u(4), u(5)];
            y.push(ishigami(xa, a, b));
            for j in 0..d {
                let mut x = xa;
                x[j] = xb[j];
                y.push(ishigami(x, a, b));
            }
            y.push(ishigami(xb, a, b));
        }
        let got = indices(&y, d, RESAMPLES, 1).unwrap();
        for j in 0..d {
            let g = got[j];
            assert!(
                (g.s1 - s1[j]).abs() <= g.s1_conf.max(1e-3),
                "S1[{j}] = {} +- {} vs {}",
                g.s1,
                g.s1_conf,
                s1[j]
            );
            assert!(
                (g.st - st[j]).abs() <= g.st_conf.max(1e-3),
                "ST[{j}] = {} +- {} vs {}",
                g.st,
                g.st_conf,
                st[j]
            );
            // The intervals are informative, not wide enough to pass anything.
            assert!(g.s1_conf < 0.05 && g.st_conf < 0.05, "{g:?}");
        }
    }

    #[test]
    fn a_constant_output_has_undefined_indices_and_a_ragged_one_none() {
        let undefined = |i: &Indices| {
            i.s1.is_nan() && i.st.is_nan() && i.s1_conf.is_nan() && i.st_conf.is_nan()
        };
        let got = indices(&[2.0; 5 * 4], 2, 10, 0).unwrap();
        assert!(got.iter().all(undefined), "{got:?}");
        assert!(indices(&[0.0; 5 * 4], 2, 10, 0)
            .unwrap()
            .iter()
            .all(undefined));
        // rounding residue on a constant is constant too
        let noisy: Vec<f64> = (0..20).map(|i| 1.0 + 1e-15 * f64::from(i % 3)).collect();
        assert!(indices(&noisy, 2, 10, 0).unwrap().iter().all(undefined));
        let tiny: Vec<f64> = (0..20).map(|i| 1e-13 * f64::from(i % 3)).collect();
        assert!(!indices(&tiny, 2, 10, 0).unwrap().iter().any(undefined));
        assert!(indices(&[1.0; 7], 2, 10, 0).is_none());
        assert!(indices(&[], 2, 10, 0).is_none());
    }

    #[test]
    fn an_additive_function_has_first_order_equal_to_total() {
        // y = x1 + 2 x2 on the unit square: S1 = ST = (1, 4) / 5, no interaction.
        let n = 4096u64;
        let mut y = Vec::new();
        for base in 0..n {
            let u = |dim: usize| sobol(base + 1, dim, 0);
            let (a, b) = ([u(0), u(1)], [u(2), u(3)]);
            let f = |x: [f64; 2]| x[0] + 2.0 * x[1];
            y.extend([f(a), f([b[0], a[1]]), f([a[0], b[1]]), f(b)]);
        }
        let got = indices(&y, 2, RESAMPLES, 3).unwrap();
        for (g, want) in got.iter().zip([0.2, 0.8]) {
            assert!((g.s1 - want).abs() < 0.01, "{g:?}");
            assert!((g.st - want).abs() < 0.01, "{g:?}");
        }
    }
}
