//! `gearsweep status DIR`: per shard, the jobs done (ok, failed, infeasible) and missing, and
//! the shards to re-run. Exit 0 when every job has a row, 1 while any is missing, 2 when DIR is
//! not a dataset.

use super::args::StatusArgs;
use super::{emit, CliError};
use crate::store::columns::jobs;
use crate::store::schema::Status;
use crate::store::status::{survey, Survey};

/// Shard indices as a Slurm `--array` list with ranges (`0-3,7,9-10`).
pub fn array_list(shards: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < shards.len() {
        let mut j = i;
        while j + 1 < shards.len() && shards[j + 1] == shards[j] + 1 {
            j += 1;
        }
        out.push(if j == i {
            shards[i].to_string()
        } else {
            format!("{}-{}", shards[i], shards[j])
        });
        i = j + 1;
    }
    out.join(",")
}

fn table(s: &Survey, dir: &str) -> String {
    let m = &s.manifest;
    let n = m.shards.max(1);
    let mut t = format!(
        "sweep '{}' (spec hash {}), {} jobs in {} shard(s): {dir}\n",
        m.name, m.spec_hash, m.job_count, n
    );
    t.push_str(&format!(
        "{:>13} {:>10} {:>10} {:>8} {:>10} {:>10}  state\n",
        "shard",
        "jobs",
        Status::Ok.as_str(),
        Status::Failed.as_str(),
        Status::Infeasible.as_str(),
        "missing"
    ));
    let mut sum = [0u64; 5];
    for sh in &s.shards {
        let state = match (sh.running, sh.missing()) {
            (true, _) => "running",
            (false, 0) => "complete",
            (false, m) if m == sh.expected => "not started",
            _ => "incomplete",
        };
        t.push_str(&format!(
            "{:>13} {:>10} {:>10} {:>8} {:>10} {:>10}  {state}\n",
            format!("{}/{n}", sh.shard),
            sh.expected,
            sh.ok,
            sh.failed,
            sh.infeasible,
            sh.missing()
        ));
        for (a, b) in
            sum.iter_mut()
                .zip([sh.expected, sh.ok, sh.failed, sh.infeasible, sh.missing()])
        {
            *a += b;
        }
    }
    t.push_str(&format!(
        "{:>13} {:>10} {:>10} {:>8} {:>10} {:>10}\n",
        "total", sum[0], sum[1], sum[2], sum[3], sum[4]
    ));
    for f in &s.failures {
        t.push_str(&format!("failed job {}: {}\n", f.job_id, f.error));
    }
    if s.duplicates > 0 || s.misplaced > 0 {
        t.push_str(&format!(
            "warning: {} duplicate and {} misplaced job rows (parts copied or renamed by hand?)\n",
            s.duplicates, s.misplaced
        ));
    }
    let todo: Vec<u64> = s
        .shards
        .iter()
        .filter(|sh| sh.missing() > 0 && !sh.running)
        .map(|sh| sh.shard)
        .collect();
    if !todo.is_empty() {
        let spec = if m.spec_file.is_empty() {
            "SPEC"
        } else {
            &m.spec_file
        };
        let cmd = |k: u64| {
            super::run::resume_command(spec, dir, Some(crate::sweep::Shard { index: k, count: n }))
        };
        if n == 1 {
            t.push_str(&format!("to finish: `{}`\n", cmd(0)));
        } else if let [k] = todo[..] {
            t.push_str(&format!(
                "to finish: re-run shard {k} with `{}`, on Slurm `sbatch --array={k} ... scripts/deploy/slurm/sweep.sbatch` (SHARDS={n})\n",
                cmd(k)
            ));
        } else {
            // Pasteable as it is: a loop over the shards (or a Slurm array).
            let ks: Vec<String> = todo.iter().map(u64::to_string).collect();
            let one = cmd(0).replace(&format!("--shard 0/{n}"), &format!("--shard \"$K/{n}\""));
            t.push_str(&format!(
                "to finish: re-run shard(s) {} with `for K in {}; do {one}; done`, on Slurm `sbatch --array={} ... scripts/deploy/slurm/sweep.sbatch` (SHARDS={n})\n",
                array_list(&todo),
                ks.join(" "),
                array_list(&todo),
            ));
        }
    }
    t
}

fn json(s: &Survey) -> String {
    let shards: Vec<serde_json::Value> = s
        .shards
        .iter()
        .map(|sh| {
            serde_json::json!({
                "shard": sh.shard,
                "jobs": sh.expected,
                Status::Ok.as_str(): sh.ok,
                Status::Failed.as_str(): sh.failed,
                Status::Infeasible.as_str(): sh.infeasible,
                "missing": sh.missing(),
                "running": sh.running,
            })
        })
        .collect();
    let v = serde_json::json!({
        "name": s.manifest.name,
        "spec_hash": s.manifest.spec_hash,
        "job_count": s.manifest.job_count,
        "shards": shards,
        "complete": s.complete(),
        "duplicates": s.duplicates,
        "misplaced": s.misplaced,
        "failures": s.failures.iter().map(|f| serde_json::json!({jobs::JOB_ID.name: f.job_id, jobs::ERROR.name: f.error})).collect::<Vec<_>>(),
    });
    format!("{}\n", serde_json::to_string_pretty(&v).expect("json"))
}

pub(super) fn run(a: &StatusArgs) -> Result<(), CliError> {
    // Not a dataset: bad input (2); a dataset that cannot be read: a failure (1).
    crate::store::read::require_dataset(&a.dir).map_err(|e| CliError::usage(e.to_string()))?;
    let s = survey(&a.dir).map_err(|e| CliError::failure(e.to_string()))?;
    let dir = a.dir.display().to_string();
    emit(&if a.json { json(&s) } else { table(&s, &dir) })?;
    if s.complete() {
        Ok(())
    } else {
        let missing: u64 = s.shards.iter().map(|x| x.missing()).sum();
        Err(CliError::failure(format!(
            "{dir}: the sweep is incomplete: {missing} of {} jobs have no row yet",
            s.manifest.job_count
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::array_list;

    #[test]
    fn array_lists_join_runs_into_ranges() {
        assert_eq!(array_list(&[]), "");
        assert_eq!(array_list(&[3]), "3");
        assert_eq!(array_list(&[0, 1, 2, 3, 7, 9, 10]), "0-3,7,9-10");
        assert_eq!(array_list(&[1, 3, 5]), "1,3,5");
    }
}
