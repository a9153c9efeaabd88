//! One lumped job by the method its design asks for (`lumped.method`): the frequency-domain
//! steady state ([`super::harmonic`], the default) or Newmark integration
//! ([`super::newmark`], the reference). Both give the same lines in the same order; the
//! outcome says what each did. A design with a tooth fault runs by either: the harmonic
//! balance carries the fault orders on a refined axis ([`super::harmonic`], section Tooth
//! faults), Newmark the dips in time.

use super::harmonic::{self, HbError};
use super::newmark::{LumpedError, SensorSeries};
use crate::gearbox::{Design, LumpedMethod};
use crate::sensor::route::{fixed_direction, route_fixed};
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
    /// The design's sensor path is one the model does not read yet
    /// (not any more: the fixed part is routed, [`crate::sensor::route`]).
    #[error("{0}")]
    Sensor(String),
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
    /// Newmark: the record, one per sensor, for its time signal (`None` by harmonic
    /// balance).
    pub series: Option<Vec<SensorSeries>>,
    /// Newmark with a fixed sensor path: the rings' record (taken by [`solve`] to make the
    /// fixed rows; `None` otherwise).
    pub ring: Option<super::newmark::RingRecord>,
}

/// The least factor by which a tooth fault must lengthen the Newmark record (one period of
/// the sensor signal) for the harmonic balance to run the design ([`newmark_is_cheaper`]).
pub const MIN_RECORD_GROWTH: f64 = 4.0;

/// Why a design with a tooth fault runs faster by Newmark than by the harmonic balance, if
/// it does: its fault lengthens the Newmark record (one period of the sensor signal) less
/// than [`MIN_RECORD_GROWTH`] times. The harmonic balance refines the faulty stage's axis by
/// the member's teeth `Z` whatever the record, while Newmark's cost is its record's: a fault
/// whose period already divides the healthy signal's (a ring fault, `fm / Zr = fc`; case 1's
/// stage-2 sun fault) leaves the record as short as a healthy design's (the costs:
/// `scripts/bench/records/2026-12-19-fault-method-costs.md`).
pub fn newmark_is_cheaper(d: &Design) -> Option<String> {
    if !d.has_fault() {
        return None;
    }
    let healthy = crate::spectrum::FrequencyGrid::new(d).base_hz;
    let faulty = crate::spectrum::FrequencyGrid::with_faults(d).base_hz;
    let growth = healthy / faulty;
    (growth < MIN_RECORD_GROWTH).then(|| {
        format!(
            "the tooth fault lengthens the record {growth:.0}x only, under {MIN_RECORD_GROWTH:.0}x: Newmark is the cheaper method"
        )
    })
}

/// Runs the lumped model of a design by its `lumped.method`.
///
/// A design with a tooth fault runs by its method too, but by Newmark when that is the
/// cheaper method ([`newmark_is_cheaper`]) or the harmonic balance declines the fault's
/// orders ([`HbError::Fault`]: a lattice finer than
/// [`harmonic::HbSettings::max_fault_points`]); the outcome's method and summary say so.
pub fn solve(d: &Design, range: &OutputRange) -> Result<Outcome, SolveError> {
    if !d.sensor.path.has_fixed() {
        return solve_moving(d, range);
    }
    // The dynamics do not depend on the sensor: "fixed" solves with the window path's rows
    // and replaces them.
    let mut moving = d.clone();
    if !d.sensor.path.has_moving() {
        moving.sensor.path = crate::gearbox::SensorPathKind::Window;
    }
    let window = |o: &Outcome| d.sensor.path.has_moving().then(|| o.lines.clone());
    let f0 = crate::spectrum::LineList::lumped(d, range).grid().base_hz;
    let direction = fixed_direction(d);
    let by_newmark = d.lumped.method == LumpedMethod::Newmark || newmark_is_cheaper(d).is_some();
    let mut o = if by_newmark {
        newmark_outcome(&moving, range, "", true)?
    } else {
        solve_moving(&moving, range)?
    };
    if o.steady.is_none() && o.ring.is_none() {
        // The harmonic balance fell back to Newmark: run it again with the ring record.
        let why = o.summary.split_once(':').map_or("", |(h, _)| h);
        let why = why.trim_start_matches(char::is_alphabetic).to_string();
        let n = newmark_outcome(&moving, range, &why, true)?;
        o = n;
    }
    o.lines = if let Some(rec) = o.ring.take() {
        // Newmark's rows are read by bin already.
        route_fixed(d, f0, window(&o), |_, stages| {
            let rows = super::newmark::fixed_lines(d, range, &rec, stages, direction);
            (rows.clone(), Some(rows))
        })
    } else {
        let st = o.steady.as_ref().expect("a harmonic balance");
        route_fixed(d, f0, window(&o), |_, stages| {
            let by = |r| harmonic::fixed_lines_by(d, range, st, stages, direction, r);
            (
                by(harmonic::Reading::Label),
                Some(by(harmonic::Reading::Bin)),
            )
        })
    };
    Ok(o)
}

/// A Newmark job's outcome (`record`: with the rings' record for the fixed path).
fn newmark_outcome(
    d: &Design,
    range: &OutputRange,
    why: &str,
    record: bool,
) -> Result<Outcome, SolveError> {
    let (o, ring) = if record {
        let (o, r) = super::newmark::run_fixed(d, range)?;
        (o, Some(r))
    } else {
        (super::newmark::run(d, range)?, None)
    };
    let mut out = Outcome {
        summary: format!(
            "newmark{why}: {} DOF, {} steps, dt = {:.4e} s, transient {} steps, record {} steps",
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
        ring: None,
    };
    out.ring = ring;
    Ok(out)
}

/// [`solve`] of a design whose sensor path has no fixed part.
fn solve_moving(d: &Design, range: &OutputRange) -> Result<Outcome, SolveError> {
    let newmark = |why: &str| -> Result<Outcome, SolveError> {
        let o = super::newmark::run(d, range)?;
        Ok(Outcome {
            ring: None,
            summary: format!(
                "newmark{why}: {} DOF, {} steps, dt = {:.4e} s, transient {} steps, record {} steps",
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
    };
    match (d.lumped.method, newmark_is_cheaper(d)) {
        (LumpedMethod::Newmark, _) => newmark(""),
        (LumpedMethod::HarmonicBalance, Some(why)) => newmark(&format!(" ({why})")),
        (LumpedMethod::HarmonicBalance, None) => {
            let st = match harmonic::steady_state(d, range) {
                Ok(st) => st,
                Err(e @ HbError::Fault { .. }) => return newmark(&format!(" ({e})")),
                Err(e) => return Err(e.into()),
            };
            let o = &st.outcome;
            let faults: String = o
                .fault_teeth
                .iter()
                .enumerate()
                .filter(|(_, &z)| z > 1)
                .map(|(i, z)| format!(", fault orders of fm{} / {z}", i + 1))
                .collect();
            Ok(Outcome {
                summary: format!(
                    "harmonic balance: {} DOF, mesh orders |k| <= {}, |l| <= {}{faults}, {} GMRES iterations, residual {:.1e}, {} points, truncation change {:.1e}",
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
                ring: None,
            })
        }
    }
}
