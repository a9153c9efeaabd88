//! The frequency grid of a design and the folding of a term onto a single-sided line.

use crate::gearbox::Design;
use rustfft::num_complex::Complex64;

/// Frequency `|index| f0` and phase in `(-pi, pi]` of the single-sided line of a term with
/// two-sided coefficient `c` at `index f0` (a negative frequency folds with its phase negated).
pub fn fold_line(index: i64, c: Complex64, f0: f64) -> (f64, f64) {
    let (freq, c) = fold_term(index, c, f0);
    (freq, phase_of(c))
}

/// Frequency `|index| f0` and the coefficient whose phase is the line's: `c`, conjugated at
/// a negative frequency (`fold_line` in two steps, for callers that take many phases at once).
#[inline]
pub fn fold_term(index: i64, c: Complex64, f0: f64) -> (f64, Complex64) {
    if index < 0 {
        (-(index as f64) * f0, c.conj())
    } else {
        (index as f64 * f0, c)
    }
}

/// The phase of `c` in `(-pi, pi]` ([`super::arg::atan2`]; `-pi` is taken to `pi`).
#[inline]
pub fn phase_of(c: Complex64) -> f64 {
    let phase = super::arg::atan2(c.im, c.re);
    if phase <= -std::f64::consts::PI {
        phase + std::f64::consts::TAU
    } else {
        phase
    }
}

/// Every line frequency is an integer multiple of a base frequency `f0`: `fc1 = p f0`,
/// `fc2 = r f0` with `r / p = Zs2 / (Zs2 + Zr2)` in lowest terms. The sensor signal is periodic
/// with period `1 / f0`.
///
/// With a sun or planet tooth fault ([`FrequencyGrid::with_faults`]) the fault frequency
/// `fm / Z` of each faulty stage is a multiple of `f0` too: `f0` is divided by the smallest
/// `D` that makes `Zr fc / (Z f0)` an integer (the signal's period grows `D` times).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyGrid {
    /// `f0`, Hz.
    pub base_hz: f64,
    /// `fc1 / f0`.
    pub p: i64,
    /// `fc2 / f0` (0 for a single stage).
    pub r: i64,
    /// Per stage: its fault frequency over `f0` (0 without a sun or planet fault).
    pub fault_units: [i64; 2],
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.abs()
    } else {
        gcd(b, a % b)
    }
}

impl FrequencyGrid {
    /// The grid of a design.
    pub fn new(design: &Design) -> Self {
        let fc1 = design.stages[0].carrier_hz;
        match design.stages.get(1) {
            None => FrequencyGrid {
                base_hz: fc1,
                p: 1,
                r: 0,
                fault_units: [0, 0],
            },
            Some(s2) => {
                let zs = i64::from(s2.sun_teeth);
                let zsum = zs + i64::from(s2.ring_teeth);
                let g = gcd(zs, zsum);
                let p = zsum / g;
                FrequencyGrid {
                    base_hz: fc1 / p as f64,
                    p,
                    r: zs / g,
                    fault_units: [0, 0],
                }
            }
        }
    }

    /// The grid of a design with the fault frequencies of its sun and planet faults (a ring
    /// fault's is `fc`, already on the grid; [`crate::gearbox::fault`]).
    pub fn with_faults(design: &Design) -> Self {
        use crate::gearbox::FaultMember;
        let mut g = FrequencyGrid::new(design);
        let faulty = |s: &crate::gearbox::StageDesign| {
            s.fault
                .as_ref()
                .filter(|f| f.member != FaultMember::Ring)
                .map(|f| i64::from(f.teeth))
        };
        for (si, s) in design.stages.iter().enumerate() {
            let Some(z) = faulty(s) else { continue };
            let cu = if si == 0 { g.p } else { g.r };
            let d = z / gcd(z, i64::from(s.ring_teeth) * cu);
            g.base_hz /= d as f64;
            g.p *= d;
            g.r *= d;
        }
        // Scaling for one stage keeps the other's units divisible.
        for (si, s) in design.stages.iter().enumerate() {
            if let Some(z) = faulty(s) {
                let cu = if si == 0 { g.p } else { g.r };
                g.fault_units[si] = i64::from(s.ring_teeth) * cu / z;
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gearbox::{load, Source};

    /// Both paper cases: `fc1 = p f0` and `fc2 = r f0` exactly, in lowest terms.
    #[test]
    fn grid_holds_both_carrier_frequencies() {
        for preset in ["feki2017-case1", "feki2017-case2"] {
            let d = load(&Source::Preset(preset.into()), &[]).unwrap();
            let g = FrequencyGrid::new(&d);
            assert_eq!(gcd(g.p, g.r), 1, "{preset}");
            let (fc1, fc2) = (d.stages[0].carrier_hz, d.stages[1].carrier_hz);
            assert!(
                (g.p as f64 * g.base_hz - fc1).abs() <= 1e-12 * fc1,
                "{preset}"
            );
            assert!(
                (g.r as f64 * g.base_hz - fc2).abs() <= 1e-12 * fc2,
                "{preset}"
            );
        }
    }

    /// A negative index folds to `|index| f0` with its phase negated, in `(-pi, pi]`.
    #[test]
    fn fold_line_negates_the_phase_of_negative_frequencies() {
        let c = Complex64::from_polar(2.0, 0.5);
        assert_eq!(fold_line(3, c, 10.0), (30.0, c.arg()));
        assert_eq!(fold_line(-3, c, 10.0), (30.0, -c.arg()));
        let (_, phase) = fold_line(-1, Complex64::new(-1.0, 0.0), 1.0);
        assert_eq!(phase, std::f64::consts::PI);
    }
}
