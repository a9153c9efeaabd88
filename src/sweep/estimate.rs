//! What a sweep would produce, without running it (`gearsweep plan`): the planetary-set groups
//! of its jobs, how many are infeasible, and how many sideband rows (and bytes) it writes.
//!
//! Every job of the shard is examined when there are at most [`PLAN_SAMPLE`] of them; larger
//! shards are sampled evenly (every `total / PLAN_SAMPLE`-th job) and the counts scaled by
//! `total / sampled`. A job's rows are its phenomenological lines (cancelled lines left out
//! unless the spec keeps them) times the number of models: the lumped model writes the same
//! lines.

use super::job::{build, JobContext};
use super::{Plan, Shard, Spec};
use crate::phenomenological::Model;
use std::collections::BTreeMap;

/// Jobs examined for the group counts and the row estimate; larger shards are sampled.
pub const PLAN_SAMPLE: u64 = 2000;

/// Compressed bytes per sideband row, measured on the paper's cases (ZSTD, 1M-row groups).
pub const BYTES_PER_ROW: f64 = 7.5;

/// The counts of the examined jobs of one shard, and their scaling to the whole shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Estimate {
    /// Jobs in the shard.
    pub jobs: u64,
    /// Jobs examined: every job of the shard, or an evenly spaced sample of them.
    pub examined: u64,
    /// Examined feasible jobs per group key, the stages' groups joined by `/` (`"B/A"`).
    pub groups: BTreeMap<String, u64>,
    /// Examined jobs that are infeasible (or whose design cannot be built).
    pub infeasible: u64,
    /// Sideband rows of the examined jobs, every model counted.
    pub rows: u64,
}

impl Estimate {
    /// Whether the counts come from a sample rather than every job.
    pub fn sampled(&self) -> bool {
        self.examined < self.jobs
    }

    /// Jobs of the shard per examined job.
    pub fn scale(&self) -> f64 {
        self.jobs as f64 / self.examined.max(1) as f64
    }

    /// A count of examined jobs scaled to the whole shard.
    pub fn scaled(&self, count: u64) -> f64 {
        count as f64 * self.scale()
    }

    /// Estimated sideband rows of the whole shard.
    pub fn rows_estimate(&self) -> f64 {
        self.scaled(self.rows)
    }

    /// Estimated size of the shard's sideband rows on disk, MiB ([`BYTES_PER_ROW`]).
    pub fn mib_estimate(&self) -> f64 {
        self.rows_estimate() * BYTES_PER_ROW / (1024.0 * 1024.0)
    }
}

/// The estimate for shard `shard` of `plan` (made from `spec`), sampling [`PLAN_SAMPLE`] jobs
/// at most.
pub fn estimate(spec: &Spec, plan: &Plan, shard: Shard) -> Estimate {
    estimate_sampled(spec, plan, shard, PLAN_SAMPLE)
}

/// [`estimate`] examining at most `sample` jobs.
pub(crate) fn estimate_sampled(spec: &Spec, plan: &Plan, shard: Shard, sample: u64) -> Estimate {
    let total = shard.len(plan.len());
    let ctx = JobContext::new(spec, plan);
    let ids: Vec<u64> = shard.indices(plan.len()).collect();
    let examined: Vec<u64> = if total <= sample {
        ids
    } else {
        (0..sample)
            .map(|i| ids[(i * total / sample) as usize])
            .collect()
    };
    let mut groups: BTreeMap<String, u64> = BTreeMap::new();
    let mut infeasible = 0u64;
    let mut rows = 0u64;
    let mut lines = Vec::new();
    for &id in &examined {
        match build(&ctx, &ctx.plan.job(id)).and_then(|b| b.feasibility.map(|_| b.design)) {
            Ok(d) => {
                let key = d
                    .stages
                    .iter()
                    .map(|s| s.classification.group.as_str())
                    .collect::<Vec<_>>()
                    .join("/");
                *groups.entry(key).or_default() += 1;
                lines.clear();
                Model::new(&d, &spec.output.range)
                    .spectrum_into(spec.output.keep_cancelled, &mut lines);
                rows += lines.len() as u64 * spec.models.len() as u64;
            }
            Err(_) => infeasible += 1,
        }
    }
    Estimate {
        jobs: total,
        examined: examined.len() as u64,
        groups,
        infeasible,
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Four designs of the paper's case 1 (21/64/150, three equally spaced planets; stage 2 is
    /// 27/90, group A, and unchanged), one line order each way: k = 1, q = -2..2, l = 0.
    ///
    /// - job 0, 21/150: group A; 171 / 3 = 57, mountable.
    /// - job 1, 22/152: group B (152 / 3 is not an integer); 174 / 3 = 58, mountable.
    /// - job 2, 21/152: 173 / 3 is not an integer, infeasible (assembly required by default).
    /// - job 3, 21/66/153: group A; 174 / 3 = 58, mountable (66 planet teeth fit the centre
    ///   distance: 153 - 21 - 132 = 0; the others' 64 miss it by at most 3).
    ///
    /// Lines with equal spacing survive where `(k Zr + q) / 3` is an integer (the planet
    /// phasing cancels the others; stage 2's `l Zr2 psi` is a whole turn as 90 / 3 is an
    /// integer). Stage 1 of group A keeps q = 0, of group B (152 = 2 mod 3) q = -2 and 1;
    /// stage 2 keeps q = 0. So A writes 1 + 1 = 2 lines, B 2 + 1 = 3, per model.
    fn spec(models: &str) -> Spec {
        let text = format!(
            "name = \"est\"\nbase = \"feki2017-case1\"\nmodels = [{models}]\ndesign = \"zip\"\n\
             [[axis]]\nparam = \"stage1.sun_teeth\"\nvalues = [21, 22, 21, 21]\n\
             [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 152, 152, 153]\n\
             [[axis]]\nparam = \"stage1.planet_teeth\"\nvalues = [64, 64, 64, 66]\n\
             [output]\nharmonics = 1\nsidebands = 2\nintermod = 0\n"
        );
        Spec::parse(Path::new("est.toml"), &text).unwrap()
    }

    fn groups(pairs: &[(&str, u64)]) -> BTreeMap<String, u64> {
        pairs.iter().map(|(g, n)| (g.to_string(), *n)).collect()
    }

    #[test]
    fn every_job_counted_when_the_plan_is_small() {
        let s = spec("\"phenomenological\"");
        let e = estimate(&s, &Plan::new(&s), Shard::default());
        assert_eq!(
            e,
            Estimate {
                jobs: 4,
                examined: 4,
                groups: groups(&[("A/A", 2), ("B/A", 1)]),
                infeasible: 1,
                rows: 2 + 3 + 2,
            }
        );
        assert!(!e.sampled());
        assert_eq!(e.scale(), 1.0);
        assert_eq!(e.rows_estimate(), 7.0);
        assert_eq!(e.mib_estimate(), 7.0 * 7.5 / 1048576.0);
    }

    #[test]
    fn every_model_writes_the_lines() {
        let s = spec("\"phenomenological\", \"lumped\"");
        let e = estimate(&s, &Plan::new(&s), Shard::default());
        assert_eq!(e.rows, 2 * 7);
    }

    #[test]
    fn a_shard_counts_its_own_jobs() {
        let s = spec("\"phenomenological\"");
        let e = estimate(&s, &Plan::new(&s), "1/2".parse().unwrap());
        // jobs 1 (B) and 3 (A)
        assert_eq!(e.jobs, 2);
        assert_eq!(e.groups, groups(&[("A/A", 1), ("B/A", 1)]));
        assert_eq!((e.infeasible, e.rows), (0, 3 + 2));
    }

    #[test]
    fn a_sample_is_evenly_spaced_and_scaled_to_the_shard() {
        let s = spec("\"phenomenological\"");
        // two of four jobs: indices 0 * 4 / 2 = 0 and 1 * 4 / 2 = 2, i.e. A and infeasible
        let e = estimate_sampled(&s, &Plan::new(&s), Shard::default(), 2);
        assert_eq!((e.jobs, e.examined), (4, 2));
        assert!(e.sampled());
        assert_eq!(e.groups, groups(&[("A/A", 1)]));
        assert_eq!((e.infeasible, e.rows), (1, 2));
        assert_eq!(e.scale(), 2.0);
        assert_eq!(e.scaled(e.infeasible), 2.0);
        assert_eq!(e.rows_estimate(), 4.0);
    }
}
