//! What a sweep would produce, without running it (`gearsweep plan`): the planetary-set groups
//! of its jobs, how many are infeasible and why, how many sideband rows each model writes, the
//! bytes on disk, and the time on this machine from a few jobs run for real.
//!
//! Every job of the shard is examined when there are at most [`PLAN_SAMPLE`] of them; larger
//! shards are sampled evenly (every `total / PLAN_SAMPLE`-th job) and the counts scaled by
//! `total / sampled`. A job's phenomenological rows are its lines (cancelled lines left out
//! unless the spec keeps them); its lumped rows are every line of the output range
//! ([`crate::spectrum::LineList::lumped`]: cancelled lines too, and on stage 2 of two the
//! stage-1 orders `l`), exact for the jobs the lumped model solves (a failed job writes none).

use super::job::{self, build, JobContext, ReasonCount, Reasons, Workspace};
use super::spec::ModelKind;
use super::{Plan, Shard, Spec};
use crate::phenomenological::Model;
use crate::spectrum::LineList;
use crate::store::sidebands::SidebandColumns;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Jobs examined for the group counts and the row estimate; larger shards are sampled.
pub const PLAN_SAMPLE: u64 = 2000;

/// Compressed bytes per phenomenological sideband row when no timed job wrote rows to weigh
/// ([`time_jobs`] measures them for each sweep: they range from 4.6 for a stiffness sweep,
/// whose rows repeat, to 16 on the nightly grid, 3 000 Sobol' jobs, 682 774 rows, 10.98 MB).
pub const BYTES_PER_ROW: f64 = 11.0;

/// Compressed bytes per lumped sideband row, measured: 19.4 on a 300-job lumped speed sweep
/// (46 800 rows, 0.91 MB in six parts): its amplitudes and phases are all distinct floats.
pub const LUMPED_BYTES_PER_ROW: f64 = 20.0;

/// Compressed bytes per `jobs` row, measured: 60 for the phenomenological model alone
/// (nightly grid: 178 825 B for 3 000 jobs), 220 with the lumped model's columns.
pub const JOB_BYTES: [f64; 2] = [60.0, 220.0];

/// Bytes of a part pair's own (headers, footers with the schema and statistics), measured:
/// 6.3 kB for `jobs` and 7.8 kB for `sidebands` of a 21-job dataset, and the manifest's 5 kB.
pub const PART_PAIR_BYTES: f64 = 14_000.0;

/// Compressed bytes per signal sample (one channel), measured on a 200-job signals sweep at
/// 20 dB SNR: 4.11 MB for 1 000 000 float64 samples (the sensor's noisy values take about 7
/// bytes, the tachometer's pulse train almost none); half for float32.
pub const SIGNAL_BYTES_PER_SAMPLE: f64 = 4.1;

/// The counts of the examined jobs of one shard, and their scaling to the whole shard.
#[derive(Debug, Clone, PartialEq)]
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
    /// Sideband rows of the examined jobs per model, in the spec's model order.
    pub rows_by_model: Vec<(ModelKind, u64)>,
    /// Why the examined infeasible jobs are so, most frequent first.
    pub reasons: Vec<ReasonCount>,
    /// Examined feasible jobs whose highest line is above half the signals' sample rate
    /// (sweeps with `[output] signals`: their signals alias it).
    pub aliased: u64,
    /// The highest line frequency of the examined jobs, Hz.
    pub top_hz: f64,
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

    /// Estimated size of the shard's sideband rows on disk, MiB, from the measured bytes per
    /// row ([`BYTES_PER_ROW`], [`LUMPED_BYTES_PER_ROW`]).
    pub fn mib_estimate(&self) -> f64 {
        self.sideband_bytes(&[]) / (1024.0 * 1024.0)
    }

    /// Estimated bytes of the shard's sideband rows on disk: each model's rows at the bytes
    /// per row its timed jobs' rows took encoded ([`time_jobs`]), else at the measured
    /// constants.
    pub fn sideband_bytes(&self, timings: &[Timing]) -> f64 {
        self.rows_by_model
            .iter()
            .map(|(m, n)| {
                let measured = timings
                    .iter()
                    .find(|t| t.model == *m)
                    .and_then(|t| t.bytes_per_row);
                self.scaled(*n)
                    * measured.unwrap_or(match m {
                        ModelKind::Lumped => LUMPED_BYTES_PER_ROW,
                        _ => BYTES_PER_ROW,
                    })
            })
            .sum()
    }

    /// Estimated bytes of the shard's whole dataset: sideband rows, job rows, signals, and
    /// `parts` part pairs' own bytes.
    pub fn dataset_bytes(&self, spec: &Spec, parts: u64, timings: &[Timing]) -> f64 {
        let lumped = spec.models.contains(&ModelKind::Lumped);
        let jobs = self.jobs as f64 * JOB_BYTES[usize::from(lumped)];
        self.sideband_bytes(timings)
            + jobs
            + self.signal_bytes(spec, timings)
            + parts.max(1) as f64 * PART_PAIR_BYTES
    }

    /// Estimated bytes of the shard's `signals` rows (none without `[output] signals`): one
    /// row per feasible job and model, two channels.
    pub fn signal_bytes(&self, spec: &Spec, timings: &[Timing]) -> f64 {
        let Some(g) = &spec.output.signals else {
            return 0.0;
        };
        let feasible = self.scaled(self.examined.saturating_sub(self.infeasible));
        spec.models
            .iter()
            .map(|m| {
                let per = timings
                    .iter()
                    .find(|t| t.model == *m)
                    .and_then(|t| t.bytes_per_sample)
                    .unwrap_or(SIGNAL_BYTES_PER_SAMPLE);
                feasible * (2 * g.samples) as f64 * per
            })
            .sum()
    }
}

/// The estimate for shard `shard` of `plan` (made from `spec`), sampling [`PLAN_SAMPLE`] jobs
/// at most.
pub fn estimate(spec: &Spec, plan: &Plan, shard: Shard) -> Estimate {
    estimate_sampled(spec, plan, shard, PLAN_SAMPLE)
}

/// Evenly spaced job ids of the shard, `sample` at most.
fn sample_ids(plan: &Plan, shard: Shard, sample: u64) -> Vec<u64> {
    let total = shard.len(plan.len());
    let ids = shard.indices(plan.len());
    if total <= sample {
        ids.collect()
    } else {
        let ids: Vec<u64> = ids.collect();
        (0..sample)
            .map(|i| ids[(i * total / sample) as usize])
            .collect()
    }
}

/// [`estimate`] examining at most `sample` jobs.
pub(crate) fn estimate_sampled(spec: &Spec, plan: &Plan, shard: Shard, sample: u64) -> Estimate {
    let total = shard.len(plan.len());
    let ctx = JobContext::new(spec, plan);
    let examined = sample_ids(plan, shard, sample);
    let mut groups: BTreeMap<String, u64> = BTreeMap::new();
    let mut infeasible = 0u64;
    let mut by_model: Vec<(ModelKind, u64)> = spec.models.iter().map(|m| (*m, 0)).collect();
    let mut reasons = Reasons::default();
    let (mut aliased, mut top_hz) = (0u64, 0.0f64);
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
                let mut top = 0.0f64;
                for (m, n) in by_model.iter_mut() {
                    match m {
                        ModelKind::Lumped => {
                            let list = LineList::lumped(&d, &spec.output.range);
                            let f0 = list.grid().base_hz;
                            list.for_each(true, |t| {
                                *n += 1;
                                top = top.max(t.index.unsigned_abs() as f64 * f0);
                            });
                        }
                        _ => {
                            lines.clear();
                            Model::new(&d, &spec.output.range)
                                .spectrum_into(spec.output.keep_cancelled, &mut lines);
                            *n += lines.len() as u64;
                            top = lines.iter().fold(top, |t, l| t.max(l.freq_hz));
                        }
                    }
                }
                if let Some(g) = &spec.output.signals {
                    if 2.0 * top > g.rate_hz {
                        aliased += 1;
                    }
                }
                top_hz = top_hz.max(top);
            }
            Err(e) => {
                infeasible += 1;
                reasons.add(&e);
            }
        }
    }
    Estimate {
        jobs: total,
        examined: examined.len() as u64,
        groups,
        infeasible,
        rows: by_model.iter().map(|(_, n)| n).sum(),
        rows_by_model: by_model,
        reasons: reasons.sorted(),
        aliased,
        top_hz,
    }
}

/// Seconds a job takes on one thread, per model, and the bytes its rows take on disk, from
/// jobs run for real.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// The model.
    pub model: ModelKind,
    /// Jobs run.
    pub jobs: u64,
    /// Mean seconds per job (the model, its rows and signals; not the encoding).
    pub seconds_per_job: f64,
    /// Bytes per sideband row of those jobs' rows encoded as a part's (none without rows).
    pub bytes_per_row: Option<f64>,
    /// Bytes per signal sample (one channel) of their signals encoded as a part's.
    pub bytes_per_sample: Option<f64>,
}

/// Encoding and writing, seconds per sideband row on one thread, measured: the nightly grid
/// writes 1.9 M rows/s on two threads with jobs of about 30 us each.
pub const WRITE_SECONDS_PER_ROW: f64 = 0.8e-6;

/// Times a few evenly spaced jobs of the shard per model, for real (a worker's workspace,
/// rows into column buffers as a run makes them), within about `budget` in all: at least one
/// job per model, at most 64. Their rows and signals are then encoded as a part's to weigh
/// them ([`crate::store::part::encoded_row_bytes`]).
pub fn time_jobs(spec: &Spec, plan: &Plan, shard: Shard, budget: Duration) -> Vec<Timing> {
    let ids = sample_ids(plan, shard, 64);
    let per_model = budget / spec.models.len().max(1) as u32;
    spec.models
        .iter()
        .map(|m| {
            let mut ctx = JobContext::new(spec, plan);
            ctx.models = std::slice::from_ref(m);
            let mut ws = Workspace::default();
            let mut sb = SidebandColumns::with_capacity(1024);
            let start = Instant::now();
            let mut n = 0u64;
            // In an order that spreads over the shard from the first jobs on (37 is prime to
            // 64, the most ids), so that a budget spent early still samples the whole range.
            for i in 0..ids.len() {
                let id = ids[(i * 37) % ids.len()];
                let _ = crate::panics::catch_in_job(|| job::run(&ctx, id, &mut ws, &mut sb));
                n += 1;
                if start.elapsed() >= per_model {
                    break;
                }
            }
            let seconds_per_job = start.elapsed().as_secs_f64() / n.max(1) as f64;
            let weigh = |batch: Option<arrow_array::RecordBatch>, per: f64| {
                let b = batch?;
                let bytes = crate::store::part::encoded_row_bytes(&b).ok()?;
                (per > 0.0).then(|| bytes as f64 / per)
            };
            let rows = sb.len() as f64;
            let bytes_per_row = weigh(
                sb.take_batch(&crate::store::sidebands::sidebands_schema())
                    .ok(),
                rows,
            );
            let samples = match &spec.output.signals {
                Some(g) => (ws.signals.len() * 2 * g.samples) as f64,
                None => 0.0,
            };
            let bytes_per_sample = weigh(
                spec.output.signals.and_then(|g| {
                    let params = super::executor::jobs_layout(spec).params;
                    let schema =
                        crate::store::signals::signals_schema(ctx.stages, &params, g.float32);
                    ws.signals.take_batch(&schema, &params).ok()
                }),
                samples,
            );
            Timing {
                model: *m,
                jobs: n,
                seconds_per_job,
                bytes_per_row,
                bytes_per_sample,
            }
        })
        .collect()
}

/// Part pairs a run of the shard commits: one per `part_rows` sideband rows or
/// `commit_every_s` seconds, whichever comes first, and one at least.
pub fn parts_estimate(spec: &Spec, e: &Estimate, seconds: f64) -> u64 {
    let by_rows = (e.rows_estimate() / spec.output.part_rows.max(1) as f64).ceil();
    let by_time = (seconds / spec.output.commit_every_s).ceil();
    by_rows.max(by_time).clamp(1.0, 1e12) as u64
}

/// The axes whose values change no phenomenological line (sweeps that run that model): for
/// each axis, a sampled job's lines against those of the same job with the axis at the other
/// values the sample has (up to three), cancelled lines included. An axis that only the lumped
/// model reads (mesh stiffness, masses, damping) makes the phenomenological rows of every
/// job the same.
pub fn ignored_axes(spec: &Spec, plan: &Plan, shard: Shard) -> Vec<String> {
    if !spec.models.contains(&ModelKind::Phenomenological) {
        return Vec::new();
    }
    let ctx = JobContext::new(spec, plan);
    let ids = sample_ids(plan, shard, 64);
    let lines_of = |job: &super::plan::Job| {
        let d = build(&ctx, job).ok()?.design;
        let mut lines = Vec::new();
        Model::new(&d, &spec.output.range).spectrum_into(true, &mut lines);
        Some(lines)
    };
    let jobs: Vec<super::plan::Job> = ids.iter().map(|&id| plan.job(id)).collect();
    let Some((base, base_lines)) = jobs.iter().find_map(|j| lines_of(j).map(|l| (j, l))) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (i, ax) in plan.axes().iter().enumerate() {
        let mut others = Vec::new();
        for j in &jobs {
            if j.values[i] != base.values[i] && !others.contains(&j.values[i]) {
                others.push(j.values[i].clone());
            }
            if others.len() == 3 {
                break;
            }
        }
        let mut tried = 0;
        let mut same = true;
        for v in others {
            let mut job = base.clone();
            job.values[i] = v;
            if let Some(l) = lines_of(&job) {
                tried += 1;
                same &= l == base_lines;
            }
        }
        if tried > 0 && same {
            out.push(ax.param.clone());
        }
    }
    out
}

/// Encoding a signal sample (one channel, float64, ZSTD), seconds, measured: a 200-job
/// signals sweep of 1 000 000 samples runs 0.36 s on two threads, 0.1 s of it in the jobs.
/// The writer encodes the `signals` table one unit at a time, so this is not spread over the
/// threads.
pub const WRITE_SECONDS_PER_SAMPLE: f64 = 0.2e-6;

/// Starting a run: the pool, the dataset directory, the manifest, the last fsyncs.
pub const START_SECONDS: f64 = 0.05;

/// Estimated wall time of the shard on `threads` threads, seconds: every job's models and the
/// writing of its rows, spread over the threads, and the encoding of its signals.
pub fn seconds_estimate(spec: &Spec, e: &Estimate, timings: &[Timing], threads: usize) -> f64 {
    let per_job: f64 = timings.iter().map(|t| t.seconds_per_job).sum();
    let work = per_job * e.jobs as f64 + e.rows_estimate() * WRITE_SECONDS_PER_ROW;
    let samples = match &spec.output.signals {
        Some(g) => {
            e.scaled(e.examined.saturating_sub(e.infeasible))
                * spec.models.len() as f64
                * (2 * g.samples) as f64
        }
        None => 0.0,
    };
    START_SECONDS + work / threads.max(1) as f64 + samples * WRITE_SECONDS_PER_SAMPLE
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
                rows_by_model: vec![(ModelKind::Phenomenological, 7)],
                reasons: e.reasons.clone(),
                aliased: 0,
                top_hz: e.top_hz,
            }
        );
        assert_eq!(e.reasons.len(), 1);
        assert_eq!(e.reasons[0].count, 1);
        assert!(!e.sampled());
        assert_eq!(e.scale(), 1.0);
        assert_eq!(e.rows_estimate(), 7.0);
        assert_eq!(e.mib_estimate(), 7.0 * BYTES_PER_ROW / 1048576.0);
    }

    #[test]
    fn the_lumped_model_writes_every_line_of_the_range() {
        let s = spec("\"phenomenological\", \"lumped\"");
        let e = estimate(&s, &Plan::new(&s), Shard::default());
        // 3 feasible jobs; lumped: 1 harmonic x 5 sidebands on stage 1 (l = 0) and on
        // stage 2 (stage-1 order 0), cancelled lines too: 10 a job.
        assert_eq!(
            e.rows_by_model,
            vec![
                (ModelKind::Phenomenological, 7),
                (ModelKind::Lumped, 3 * 10)
            ]
        );
        assert_eq!(e.rows, 37);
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
