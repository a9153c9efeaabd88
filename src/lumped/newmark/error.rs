//! How the Newmark integration and its job fail.

/// A numerical failure, with where it happened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewmarkError {
    /// The state stopped being finite or grew without bound.
    #[error("the integration diverged at t = {time:.6} s (step {step})")]
    Diverged {
        /// Time of the failing step, s.
        time: f64,
        /// Step number.
        step: u64,
    },
    /// The effective stiffness is not positive definite (its Cholesky factorisation failed).
    #[error("the effective stiffness is not positive definite at t = {time:.6} s (step {step})")]
    NotPositiveDefinite {
        /// Time, s (0 for the factorisation of `K0` in [`Fast::new`](super::Fast::new)).
        time: f64,
        /// Step number (0 for the factorisation of `K0` in [`Fast::new`](super::Fast::new)).
        step: u64,
    },
    /// The capacitance system `(I + D G) c = D W^T y` of the fast integrator did not converge
    /// by fixed-point iteration and its LU factorisation met a zero (or non-finite) pivot.
    #[error("capacitance system singular at t = {time:.6} s (step {step})")]
    CapacitanceSingular {
        /// Time of the failing step, s.
        time: f64,
        /// Step number.
        step: u64,
    },
}

/// Why a lumped job failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LumpedError {
    /// The integrator failed.
    #[error("lumped: {0}")]
    Newmark(#[from] NewmarkError),
    /// The static problem has no solution.
    #[error(
        "lumped: the static problem is singular (a free body other than the drivetrain rotation?)"
    )]
    Singular,
    /// The record would be too long.
    #[error("lumped: the record of one signal period ({record_s:.1} s, {steps} steps) exceeds the limit of {limit} steps; set lumped.dt_s larger or choose tooth counts with a shorter common period")]
    TooLong {
        /// Record length (one signal period `1 / f0`), s.
        record_s: f64,
        /// Steps the record would take at the largest allowed step.
        steps: u64,
        /// The limit, `MAX_RECORD_STEPS`.
        limit: u64,
    },
}
