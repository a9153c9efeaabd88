//! The settings of a harmonic-balance solve: its tolerances and limits, and how the sensor
//! reads a line.

/// Tolerances and limits of the harmonic-balance solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbSettings {
    /// Truncation: growth stops when the ring forces change by less than this fraction of the
    /// largest.
    pub tol: f64,
    /// GMRES relative residual `|b - A x| / |b|`.
    pub gmres_tol: f64,
    /// GMRES restart length.
    pub restart: usize,
    /// Most GMRES iterations of one solve.
    pub max_iterations: usize,
    /// Most lattice points `(2 K1 + 1)(2 L2 + 1)`.
    pub max_points: usize,
    /// Which terms of the sensor signal make a line.
    pub reading: Reading,
    /// Smallest first-order stability margin accepted
    /// ([`parametric_margin`](super::parametric_margin)): 1 at the boundary of an instability
    /// tongue, below 1 inside.
    pub stability_margin: f64,
    /// Most points of the first lattice of a design with a tooth fault (its axis refined to
    /// orders of `fm / Z`); a finer one is [`HbError::Fault`](super::HbError::Fault) and
    /// [`crate::lumped::solve()`] runs the design by Newmark: past it the lattice costs
    /// seconds and gigabytes where Newmark's record is short
    /// (`scripts/bench/records/2026-12-19-fault-method-costs.md`).
    pub max_fault_points: usize,
}

impl Default for HbSettings {
    fn default() -> Self {
        HbSettings {
            tol: 1e-10,
            gmres_tol: 1e-11,
            restart: 80,
            max_iterations: 4000,
            max_points: 400_000,
            stability_margin: 1.5,
            reading: Reading::Label,
            max_fault_points: 100_000,
        }
    }
}

/// Which terms of a stage's sensor signal make the line `(k, q, l)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// Its own label: every ring-force term `(k', l)` (stage 1; `(l, k')` for stage 2) seen
    /// through window order `q' = q + (k - k') Zr`, i.e. every term with the line's
    /// carrier-frame order `k Zr + q` and the line's other-stage order. These share the line's
    /// planet phasing, so a cancelled line is zero to rounding.
    Label,
    /// Its frequency bin: every term at the line's frequency, whatever its label, as the FFT
    /// of the Newmark record reads it. Differs from [`Reading::Label`] only where two labels
    /// of a stage fall on one frequency.
    Bin,
}
