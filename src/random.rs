//! Counter-based random numbers: every value a pure function of its keys (SplitMix64), so
//! sweeps stay lazy and reproducible whatever the thread count. Used by the samplers and the
//! tolerance draws ([`crate::sweep`]) and by the signals' noise ([`crate::signal`]).

/// SplitMix64 finaliser.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A 64-bit hash of three keys.
pub(crate) fn hash3(a: u64, b: u64, c: u64) -> u64 {
    mix(mix(mix(a) ^ b) ^ c)
}

/// A standard normal number for `(seed, design point, replicate, parameter, element)` (Box-
/// Muller over two uniforms of one hash).
pub fn normal(seed: u64, point: u64, replicate: u64, entry: u64, element: u64) -> f64 {
    let h = hash3(hash3(seed, entry, element), point, replicate);
    let u1 = (h >> 11) as f64 / (1u64 << 53) as f64;
    let u2 = (mix(h) >> 11) as f64 / (1u64 << 53) as f64;
    // 1 - u1 is in (0, 1]: the logarithm is finite.
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
