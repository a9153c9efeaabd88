//! One lumped job by the method its design asks for (`lumped.method`): the frequency-domain
//! steady state ([`super::harmonic`], the default) or Newmark integration ([`super::run`], the
//! reference). Both give the same lines in the same order; the outcome says what each did. A
//! design with a tooth fault runs by Newmark (the dips are in the contacts' stiffness in time;
//! the lattice does not carry the fault orders).

use super::harmonic::{self, HbError};
use super::run::{self, LumpedError};
use crate::gearbox::{Design, LumpedMethod};
use crate::spectrum::{Line, OutputRange};

/// Why a lumped job failed, by method.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The Newmark path failed.
    #[error(transparent)]
    Newmark(#[from] LumpedError),
    /// The harmonic balance failed (no convergence, an instability, a truncation limit).
    #[error(transparent)]
    HarmonicBalance(#[from] HbError),
}

/// What a lumped job produced, whichever the method.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every line of the output range, in the line list's order.
    pub lines: Vec<Line>,
    /// The method used.
    pub method: LumpedMethod,
    /// Degrees of freedom.
    pub dof: usize,
    /// Newmark steps (0 by harmonic balance).
    pub steps: u64,
    /// Newmark capacitance fallbacks (0 by harmonic balance).
    pub capacitance_fallbacks: u64,
    /// Harmonic balance: stage-1 and stage-2 mesh orders kept (`None` by Newmark).
    pub harmonics: Option<(u64, u64)>,
    /// Harmonic balance: GMRES iterations (`None` by Newmark).
    pub iterations: Option<u64>,
    /// Harmonic balance: final relative residual (`None` by Newmark).
    pub residual: Option<f64>,
    /// One line for people: what the method did.
    pub summary: String,
    /// Harmonic balance: the steady state itself, for its time signal (`None` by Newmark).
    pub steady: Option<harmonic::SteadyState>,
    /// Newmark: the record, for its time signal (`None` by harmonic balance).
    pub series: Option<run::SensorSeries>,
}

/// Runs the lumped model of a design by its `lumped.method`.
///
/// A design with a tooth fault runs by Newmark whatever its method (the dips are in the
/// contacts' stiffness in time; the harmonic-balance lattice does not carry the fault orders
/// yet): the outcome's method and summary say so.
pub fn solve(d: &Design, range: &OutputRange) -> Result<Outcome, SolveError> {
    let faulty = d.has_fault();
    let method = if faulty {
        LumpedMethod::Newmark
    } else {
        d.lumped.method
    };
    match method {
        LumpedMethod::Newmark => {
            let o = run::run(d, range)?;
            Ok(Outcome {
                summary: format!(
                    "newmark{}: {} DOF, {} steps, dt = {:.4e} s, transient {} steps, record {} steps",
                    if faulty && d.lumped.method != LumpedMethod::Newmark {
                        " (a tooth fault: harmonic balance does not carry its dips yet)"
                    } else {
                        ""
                    },
                    o.dof, o.steps, o.plan.dt, o.plan.transient_steps, o.plan.record_steps
                ),
                series: Some(o.series),
                lines: o.lines,
                method: LumpedMethod::Newmark,
                dof: o.dof,
                steps: o.steps,
                capacitance_fallbacks: o.capacitance_fallbacks,
                harmonics: None,
                iterations: None,
                residual: None,
                steady: None,
            })
        }
        LumpedMethod::HarmonicBalance => {
            let st = harmonic::steady_state(d, range)?;
            let o = &st.outcome;
            Ok(Outcome {
                summary: format!(
                    "harmonic balance: {} DOF, mesh orders |k| <= {}, |l| <= {}, {} GMRES iterations, residual {:.1e}, {} points, truncation change {:.1e}",
                    o.dof, o.k1, o.l2, o.iterations, o.residual, o.points, o.truncation_change
                ),
                lines: o.lines.clone(),
                method: LumpedMethod::HarmonicBalance,
                dof: o.dof,
                steps: 0,
                capacitance_fallbacks: 0,
                harmonics: Some((o.k1 as u64, o.l2 as u64)),
                iterations: Some(o.iterations as u64),
                residual: Some(o.residual),
                steady: Some(st),
                series: None,
            })
        }
    }
}
