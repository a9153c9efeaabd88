//! The plan: job index -> parameters, as data, computed lazily.
//!
//! Like RustFFT's recipe, a [`Plan`] describes the work without doing it: it holds the axes and
//! a few numbers, and [`Plan::job`] computes job `i`'s parameter values on demand, so a
//! million-job sweep costs no memory up front and a shard enumerates only its own jobs. A job's
//! id is its index: it depends only on the spec.
//!
//! - grid: mixed-radix digits of the index, last axis fastest;
//! - zip: level `i` of every axis;
//! - random: `u = unit(seed, i, axis)`;
//! - lhs: `u = (perm_axis(i) + unit(seed, i, axis)) / n`, with a seeded bijection per axis;
//! - sobol: point `i` of the Sobol sequence with a seeded digital shift per axis.

use super::sampling::{self, Permutation};
use super::spec::{Axis, DesignKind, Spec};
use crate::gearbox::Param;
use crate::param::ParamValue;
use std::str::FromStr;

/// A deterministic slice of a plan: jobs `i` with `i mod count == index` (0-based index,
/// matching `SLURM_ARRAY_TASK_ID`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| "expected K/N, e.g. 0/4".to_string())?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| "K is not a non-negative integer".to_string())?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| "N is not a positive integer".to_string())?;
        if n == 0 || k >= n {
            return Err("need 0 <= K < N".to_string());
        }
        Ok(Shard { index: k, count: n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The job indices of this shard in a plan of `total` jobs.
    pub fn indices(&self, total: u64) -> impl Iterator<Item = u64> + Clone {
        (self.index..total).step_by(self.count as usize)
    }

    /// Number of jobs of this shard in a plan of `total` jobs.
    pub fn len(&self, total: u64) -> u64 {
        if total <= self.index {
            0
        } else {
            (total - self.index).div_ceil(self.count)
        }
    }

    /// Whether the shard has no job in a plan of `total` jobs.
    pub fn is_empty(&self, total: u64) -> bool {
        self.len(total) == 0
    }
}

/// The plan of a spec.
#[derive(Debug, Clone)]
pub struct Plan {
    axes: Vec<Axis>,
    design: DesignKind,
    count: u64,
    seed: u64,
    perms: Vec<Permutation>,
    shifts: Vec<u32>,
}

/// One job: its id and the value of every axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Job id (= plan index).
    pub id: u64,
    /// One value per axis, in axis order, of the axis parameter's kind.
    pub values: Vec<ParamValue>,
}

impl Plan {
    /// The plan of a checked spec.
    pub fn new(spec: &Spec) -> Plan {
        let axes = spec.axes.clone();
        let count = match spec.design {
            DesignKind::Grid => axes.iter().map(|a| a.len().unwrap_or(1)).product(),
            DesignKind::Zip => axes.first().and_then(Axis::len).unwrap_or(1),
            _ => spec.samples.unwrap_or(1),
        };
        let perms = (0..axes.len() as u64)
            .map(|a| Permutation::new(count, sampling::hash3(spec.seed, 0x4c48_5300, a)))
            .collect();
        let shifts = (0..axes.len() as u64)
            .map(|a| (sampling::hash3(spec.seed, 0x5342_4c00, a) >> 32) as u32)
            .collect();
        Plan {
            axes,
            design: spec.design,
            count,
            seed: spec.seed,
            perms,
            shifts,
        }
    }

    /// Number of jobs.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether the plan has no job (never: a spec without axes has one job).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The axes, in spec order (the order of every job's values).
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Job `id` (`id < len()`).
    pub fn job(&self, id: u64) -> Job {
        let values = match self.design {
            DesignKind::Grid => {
                let mut rest = id;
                let mut vals = vec![ParamValue::Int(0); self.axes.len()];
                for (a, axis) in self.axes.iter().enumerate().rev() {
                    let n = axis.len().unwrap_or(1);
                    vals[a] = axis.level(rest % n);
                    rest /= n;
                }
                vals
            }
            DesignKind::Zip => self.axes.iter().map(|a| a.level(id)).collect(),
            DesignKind::Random => self
                .axes
                .iter()
                .enumerate()
                .map(|(a, axis)| axis.sample(sampling::unit(self.seed, id, a as u64)))
                .collect(),
            DesignKind::Lhs => self
                .axes
                .iter()
                .enumerate()
                .map(|(a, axis)| {
                    let stratum = self.perms[a].apply(id) as f64;
                    let u = (stratum + sampling::unit(self.seed, id, a as u64)) / self.count as f64;
                    axis.sample(u.min(1.0 - f64::EPSILON))
                })
                .collect(),
            DesignKind::Sobol => self
                .axes
                .iter()
                .enumerate()
                .map(|(a, axis)| axis.sample(sampling::sobol(id, a, self.shifts[a])))
                .collect(),
        };
        Job { id, values }
    }

    /// The job's parameters with their values, in axis order (resolved once per sweep).
    pub(crate) fn assignments<'a>(
        &'a self,
        job: &'a Job,
    ) -> impl Iterator<Item = (&'a Param, &'a ParamValue)> + Clone {
        self.axes.iter().map(Axis::resolved).zip(&job.values)
    }
}
