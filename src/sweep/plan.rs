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
//! - sobol: point `i` of the Sobol sequence with a seeded digital shift per axis;
//! - saltelli: base row `b = i / (D + 2)`, slot `s = i % (D + 2)`: point `b` of the
//!   `2 D`-dimensional shifted Sobol sequence gives `A` (its first `D` coordinates) and `B`
//!   (the last `D`); slot 0 is `A`, slot `j` (1..=D) is `A` with axis `j - 1` from `B`
//!   (`AB_j`), slot `D + 1` is `B`: SALib's `sobol.sample(..., calc_second_order=False)`
//!   order, so the outputs feed `SALib.analyze.sobol.analyze` as they are.
//!
//! With `[tolerances]` every design point above has `R` replicates, the replicate fastest:
//! job `i` is replicate `i % R` of design point `i / R` (its drawn values are made with the
//! job's gearbox, [`super::tolerance`]).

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
    /// Replicates per design point (1 without tolerances).
    replicates: u64,
    /// Whether the spec has tolerances (then jobs carry their replicate).
    toleranced: bool,
}

/// One job: its id and the value of every axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Job id (= plan index).
    pub id: u64,
    /// The design point (the job id without tolerances).
    pub point: u64,
    /// The replicate of the design point (specs with tolerances only).
    pub replicate: Option<u64>,
    /// One value per axis, in axis order, of the axis parameter's kind (the design point's).
    pub values: Vec<ParamValue>,
}

impl Plan {
    /// The plan of a checked spec.
    pub fn new(spec: &Spec) -> Plan {
        let axes = spec.axes.clone();
        let points = match spec.design {
            DesignKind::Grid => axes.iter().map(|a| a.len().unwrap_or(1)).product(),
            DesignKind::Zip => axes.first().and_then(Axis::len).unwrap_or(1),
            DesignKind::Saltelli => spec.samples.unwrap_or(1) * (axes.len() as u64 + 2),
            _ => spec.samples.unwrap_or(1),
        };
        let replicates = spec.tolerances.as_ref().map_or(1, |t| t.replicates);
        let count = points * replicates;
        // The Latin hypercube strata run over the design points.
        let perms = (0..axes.len() as u64)
            .map(|a| Permutation::new(points, sampling::hash3(spec.seed, 0x4c48_5300, a)))
            .collect();
        // Saltelli draws 2 D Sobol dimensions.
        let shifts = (0..2 * axes.len() as u64)
            .map(|a| (sampling::hash3(spec.seed, 0x5342_4c00, a) >> 32) as u32)
            .collect();
        Plan {
            axes,
            design: spec.design,
            count,
            seed: spec.seed,
            perms,
            shifts,
            replicates,
            toleranced: spec.tolerances.is_some(),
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

    /// Design points (jobs without their replicates).
    pub fn points(&self) -> u64 {
        self.count / self.replicates
    }

    /// Replicates per design point (1 without tolerances).
    pub fn replicates(&self) -> u64 {
        self.replicates
    }

    /// Job `id` (`id < len()`).
    pub fn job(&self, id: u64) -> Job {
        let (point, rep) = (id / self.replicates, id % self.replicates);
        Job {
            id,
            point,
            replicate: self.toleranced.then_some(rep),
            values: self.point_values(point),
        }
    }

    /// The axis values of design point `id`.
    fn point_values(&self, id: u64) -> Vec<ParamValue> {
        let points = self.points();
        match self.design {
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
                    let u = (stratum + sampling::unit(self.seed, id, a as u64)) / points as f64;
                    axis.sample(u.min(1.0 - f64::EPSILON))
                })
                .collect(),
            DesignKind::Sobol => self
                .axes
                .iter()
                .enumerate()
                .map(|(a, axis)| axis.sample(sampling::sobol(id, a, self.shifts[a])))
                .collect(),
            DesignKind::Saltelli => {
                let d = self.axes.len();
                let (base, slot) = (id / (d as u64 + 2), (id % (d as u64 + 2)) as usize);
                self.axes
                    .iter()
                    .enumerate()
                    .map(|(a, axis)| {
                        // Slot 0: A; slot a + 1: A with axis a from B; slot D + 1: B.
                        let from_b = slot == d + 1 || slot == a + 1;
                        let dim = if from_b { d + a } else { a };
                        axis.sample(sampling::sobol(base, dim, self.shifts[dim]))
                    })
                    .collect()
            }
        }
    }

    /// The job's parameters with their values, in axis order (resolved once per sweep).
    pub(crate) fn assignments<'a>(
        &'a self,
        job: &'a Job,
    ) -> impl Iterator<Item = (&'a Param, &'a ParamValue)> + Clone {
        self.axes.iter().map(Axis::resolved).zip(&job.values)
    }
}
