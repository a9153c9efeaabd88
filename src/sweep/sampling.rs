//! Seeded, counter-based sampling: every value is a pure function of `(seed, job index, axis)`,
//! so plans stay lazy (nothing is stored per job) and any job can be recomputed alone.
//!
//! - [`unit`]: a uniform number in `[0, 1)` from SplitMix64 over the three keys.
//! - [`Permutation`]: a seeded bijection of `0..n` (a Feistel network with cycle walking), for
//!   Latin hypercube strata without storing a permutation.
//! - [`sobol`]: the Sobol sequence (Joe & Kuo 2008 direction numbers, 16 dimensions) with a
//!   seeded digital shift (which keeps its stratification).

pub(crate) use crate::random::hash3;

/// Uniform in `[0, 1)` for `(seed, index, axis)`.
pub(crate) fn unit(seed: u64, index: u64, axis: u64) -> f64 {
    (hash3(seed, index, axis) >> 11) as f64 / (1u64 << 53) as f64
}

/// A seeded bijection of `0..n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Permutation {
    n: u64,
    half_bits: u32,
    key: u64,
}

impl Permutation {
    /// The permutation of `0..n` for `key`.
    pub fn new(n: u64, key: u64) -> Self {
        let bits = 64 - n.saturating_sub(1).leading_zeros();
        let half_bits = bits.div_ceil(2).max(1);
        Permutation { n, half_bits, key }
    }

    fn feistel(&self, x: u64) -> u64 {
        let mask = (1u64 << self.half_bits) - 1;
        let (mut l, mut r) = (x >> self.half_bits, x & mask);
        for round in 0..4 {
            let f = hash3(self.key, round, r) & mask;
            (l, r) = (r, l ^ f);
        }
        (l << self.half_bits) | r
    }

    /// The image of `i < n`.
    pub fn apply(&self, i: u64) -> u64 {
        // The Feistel network permutes 0..4^half_bits; walk the cycle until back below n.
        let mut x = self.feistel(i);
        while x >= self.n {
            x = self.feistel(x);
        }
        x
    }
}

/// Largest dimension count of [`sobol`].
pub(crate) const SOBOL_DIMENSIONS: usize = 32;

/// `(s, a, m_1..m_s)` of dimensions 2..=32 (Joe & Kuo, new-joe-kuo-6.21201, the table SciPy's
/// `qmc.Sobol` also uses).
const SOBOL_TABLE: [(u32, u32, &[u32]); SOBOL_DIMENSIONS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
];

/// Direction numbers `v_1..v_32` (scaled to 32 bits) of a dimension (0-based).
fn directions(dim: usize) -> [u32; 32] {
    let mut v = [0u32; 32];
    if dim == 0 {
        for (i, x) in v.iter_mut().enumerate() {
            *x = 1 << (31 - i);
        }
        return v;
    }
    let (s, a, m) = SOBOL_TABLE[dim - 1];
    let s = s as usize;
    for i in 0..s.min(32) {
        v[i] = m[i] << (31 - i);
    }
    for i in s..32 {
        let mut x = v[i - s] ^ (v[i - s] >> s);
        for k in 1..s {
            if (a >> (s - 1 - k)) & 1 == 1 {
                x ^= v[i - k];
            }
        }
        v[i] = x;
    }
    v
}

/// Point `index` (from 0) of dimension `dim` (0-based, below [`SOBOL_DIMENSIONS`]) of the
/// Sobol sequence, digitally shifted by `shift` (0: unscrambled). In `[0, 1)`.
pub fn sobol(index: u64, dim: usize, shift: u32) -> f64 {
    let v = directions(dim);
    let mut x = 0u32;
    let mut i = index;
    let mut bit = 0;
    while i != 0 && bit < 32 {
        if i & 1 == 1 {
            x ^= v[bit];
        }
        i >>= 1;
        bit += 1;
    }
    f64::from(x ^ shift) / 4_294_967_296.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_bijection() {
        for n in [1u64, 2, 3, 7, 64, 100, 1000, 4097] {
            let p = Permutation::new(n, 42);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let j = p.apply(i) as usize;
                assert!(!seen[j], "n {n}: {j} twice");
                seen[j] = true;
            }
        }
    }

    #[test]
    fn sobol_first_points_and_stratification() {
        // Natural (not Gray-code) order: point i is the XOR of v_j over the set bits of i.
        let d0: Vec<f64> = (0..4).map(|i| sobol(i, 0, 0)).collect();
        assert_eq!(d0, vec![0.0, 0.5, 0.25, 0.75]);
        let d1: Vec<f64> = (0..4).map(|i| sobol(i, 1, 0)).collect();
        assert_eq!(d1, vec![0.0, 0.5, 0.75, 0.25]);
        // Every dimension: 2^m points put exactly one point in each interval of width 2^-m.
        for dim in 0..SOBOL_DIMENSIONS {
            for m in [4u32, 8, 10] {
                let n = 1u64 << m;
                let mut hits = vec![0u32; n as usize];
                for i in 0..n {
                    hits[(sobol(i, dim, 0x5bd1_e995) * n as f64) as usize] += 1;
                }
                assert!(hits.iter().all(|&h| h == 1), "dim {dim} m {m}");
            }
        }
        // Dimensions 0 and 1 form a (0, m, 2)-net: one point per elementary box 2^-a x 2^-(m-a).
        let m = 8;
        let n = 1u64 << m;
        for a in 0..=m {
            let mut hits = vec![0u32; n as usize];
            for i in 0..n {
                let x = (sobol(i, 0, 0) * (1u64 << a) as f64) as u64;
                let y = (sobol(i, 1, 0) * (1u64 << (m - a)) as f64) as u64;
                hits[(x * (1u64 << (m - a)) + y) as usize] += 1;
            }
            assert!(hits.iter().all(|&h| h == 1), "box 2^-{a} x 2^-{}", m - a);
        }
    }

    #[test]
    fn sobol_matches_scipy() {
        // SciPy 1.17 `qmc.Sobol(32, scramble=False).random(8)`, dimensions 17, 24 and 32
        // (0-based 16, 23, 31), times 2^32. SciPy walks the sequence in Gray-code order:
        // its point n is point n ^ (n >> 1) here.
        let want: [(usize, [u64; 8]); 3] = [
            (
                16,
                [
                    0, 2147483648, 3221225472, 1073741824, 1610612736, 3758096384, 2684354560,
                    536870912,
                ],
            ),
            (
                23,
                [
                    0, 2147483648, 1073741824, 3221225472, 3758096384, 1610612736, 2684354560,
                    536870912,
                ],
            ),
            (
                31,
                [
                    0, 2147483648, 1073741824, 3221225472, 536870912, 2684354560, 1610612736,
                    3758096384,
                ],
            ),
        ];
        for (dim, w) in want {
            for (n, &x) in w.iter().enumerate() {
                let n = n as u64;
                assert_eq!(
                    sobol(n ^ (n >> 1), dim, 0) * 4_294_967_296.0,
                    x as f64,
                    "dim {dim} point {n}"
                );
            }
        }
    }

    #[test]
    fn unit_is_deterministic_and_spread() {
        assert_eq!(unit(7, 3, 1), unit(7, 3, 1));
        assert_ne!(unit(7, 3, 1), unit(8, 3, 1));
        let mean: f64 = (0..100_000).map(|i| unit(1, i, 0)).sum::<f64>() / 100_000.0;
        assert!((mean - 0.5).abs() < 0.005);
    }
}
