//! How a harmonic-balance job fails.

/// Why a harmonic-balance job failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HbError {
    /// GMRES did not reach its tolerance.
    #[error("harmonic balance: GMRES did not converge ({iterations} iterations, relative residual {residual:.3e})")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
    },
    /// The lattice reached its size limit before the ring forces settled.
    #[error("harmonic balance: truncation did not settle within {points} lattice points (K1 = {k1}, L2 = {l2})")]
    Truncation {
        /// Stage-1 orders kept.
        k1: usize,
        /// Stage-2 orders kept.
        l2: usize,
        /// Lattice points.
        points: usize,
    },
    /// The mean system is at or near a parametric instability: the periodic solution HB finds
    /// would not be the steady state.
    #[error("harmonic balance: parametric instability (stage {stage}, stiffness harmonic {harmonic}, modes at {f1_hz:.1} Hz and {f2_hz:.1} Hz: margin {margin:.3} < {limit})")]
    Unstable {
        /// Stage, 1-based.
        stage: usize,
        /// Stiffness harmonic `h` with `h fm` near `f1 + f2`.
        harmonic: i64,
        /// First mode's frequency, Hz.
        f1_hz: f64,
        /// Second mode's frequency, Hz.
        f2_hz: f64,
        /// First-order margin (below 1: inside the tongue).
        margin: f64,
        /// The accepted minimum.
        limit: f64,
    },
    /// Non-finite numbers (a degenerate input).
    #[error("harmonic balance: non-finite values in the solve")]
    NonFinite,
    /// A tooth fault's orders `fm / Z` do not suit the lattice: not whole multiples of the
    /// line grid's base frequency, so the sensor cannot read them (not met by a design that
    /// validates: the grid is refined for sun and planet faults, and a ring fault's `fm / Zr`
    /// is the carrier frequency), or a first lattice finer than
    /// [`HbSettings::max_fault_points`](super::HbSettings::max_fault_points);
    /// [`crate::lumped::solve()`] runs such a design by Newmark.
    #[error("harmonic balance: stage {stage}'s tooth fault: {why}")]
    Fault {
        /// The faulty stage (1-based).
        stage: u8,
        /// Why.
        why: String,
    },
}
