//! What every job of a sweep shares, and the fault injection of the failure path's tests.

use super::reasons::Reasons;
use crate::gearbox::Gearbox;
use crate::spectrum::OutputRange;
use crate::sweep::plan::Plan;
use crate::sweep::spec::{ModelKind, SignalSpec, Spec, Tolerances};

/// What every job of a sweep shares.
#[derive(Debug)]
pub struct JobContext<'a> {
    /// The base gearbox, typed (jobs clone it and set their parameters).
    pub base_gearbox: &'a Gearbox,
    /// The plan: job id -> parameter values.
    pub plan: &'a Plan,
    /// Models to run.
    pub models: &'a [ModelKind],
    /// Which lines every job computes.
    pub range: OutputRange,
    /// Write cancelled lines too.
    pub keep_cancelled: bool,
    /// Stages of the base gearbox.
    pub stages: usize,
    /// Manufacturing tolerances drawn around every design point.
    pub tolerances: Option<&'a Tolerances>,
    /// Per tolerance entry: the axis of the same parameter, if one is swept (the drawn value
    /// then replaces the axis value in the row; otherwise it has a column of its own).
    pub tolerance_axes: Vec<Option<usize>>,
    /// Why jobs of this run failed or were infeasible, counted ([`Reasons`]).
    pub reasons: std::sync::Mutex<Reasons>,
    /// Jobs of this run whose signals alias a line written (a line above half the rate).
    pub aliased: std::sync::atomic::AtomicU64,
    /// Each ok job's time signals (`[output] signals`), if asked for.
    pub signals: Option<SignalSpec>,
    /// Fault injection for tests of the failure path: the job with this id writes a line
    /// and then panics half-way. Read once per sweep from the environment variable
    /// [`INJECT_PANIC_ENV`]; `None` in normal use.
    pub inject_panic: Option<u64>,
}

/// Environment variable naming a job id that panics on purpose (tests of the failure path,
/// through the real binary).
pub const INJECT_PANIC_ENV: &str = "GEARSWEEP_INJECT_PANIC_JOB";

impl<'a> JobContext<'a> {
    /// The context of a spec's jobs.
    pub fn new(spec: &'a Spec, plan: &'a Plan) -> Self {
        JobContext {
            base_gearbox: &spec.base_gearbox,
            plan,
            models: &spec.models,
            range: spec.output.range,
            keep_cancelled: spec.output.keep_cancelled,
            stages: spec.base_gearbox.stages().count(),
            tolerances: spec.tolerances.as_ref(),
            tolerance_axes: tolerance_axes(spec),
            signals: spec.output.signals,
            reasons: Default::default(),
            aliased: Default::default(),
            inject_panic: std::env::var(INJECT_PANIC_ENV)
                .ok()
                .and_then(|v| v.parse().ok()),
        }
    }
}

/// Per tolerance entry of `spec`: the axis that sweeps the same parameter, if any.
pub fn tolerance_axes(spec: &Spec) -> Vec<Option<usize>> {
    spec.tolerances.as_ref().map_or(Vec::new(), |t| {
        t.entries
            .iter()
            .map(|e| spec.axes.iter().position(|a| a.param == e.param))
            .collect()
    })
}
