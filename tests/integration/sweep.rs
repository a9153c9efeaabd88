//! The sweep engine end to end: plans, specs, runs, resume, refusals.

use crate::common;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt64Type, UInt8Type};
use arrow_array::Array;
use common::gearsweep;
use common::parquet::read_batches as read_table;
use gearsweep::gearbox::{self, Override, Source};
use gearsweep::phenomenological::Model;
use gearsweep::store::dataset::OpenMode;
use gearsweep::sweep::job::{design, JobContext};
use gearsweep::sweep::progress::ProgressMode;
use gearsweep::sweep::{Plan, RunOptions, Shard, Spec};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    common::fresh_path("sweep", name)
}

fn spec(text: &str) -> Spec {
    Spec::parse(Path::new("test.toml"), text).unwrap()
}

fn spec_err(text: &str) -> String {
    Spec::parse(Path::new("test.toml"), text)
        .unwrap_err()
        .to_string()
}

/// Sideband rows as comparable tuples, sorted: (job, model, stage, group, k, q, l, r, bits of
/// freq, amplitude, phase, phasing).
type Row = (
    u64,
    String,
    u8,
    String,
    i32,
    i32,
    i32,
    i32,
    u64,
    u64,
    u64,
    u64,
);

fn dict_str(col: &dyn Array, i: usize) -> String {
    let d = col.as_dictionary::<Int32Type>();
    let keys = d.keys();
    let values = d.values().as_string::<i32>();
    values.value(keys.value(i) as usize).to_string()
}

fn sideband_rows(out: &Path) -> Vec<Row> {
    let mut rows = Vec::new();
    for b in read_table(&out.join("sidebands")) {
        for i in 0..b.num_rows() {
            let f = |c: usize| b.column(c).as_primitive::<Float64Type>().value(i).to_bits();
            rows.push((
                b.column(0).as_primitive::<UInt64Type>().value(i),
                dict_str(b.column(1), i),
                b.column(2).as_primitive::<UInt8Type>().value(i),
                dict_str(b.column(3), i),
                b.column(4).as_primitive::<Int32Type>().value(i),
                b.column(5).as_primitive::<Int32Type>().value(i),
                b.column(6).as_primitive::<Int32Type>().value(i),
                b.column(7).as_primitive::<Int32Type>().value(i),
                f(8),
                f(9),
                f(10),
                f(11),
            ));
        }
    }
    rows.sort();
    rows
}

/// Jobs rows (id, status, error) sorted.
fn job_rows(out: &Path) -> Vec<(u64, String, Option<String>)> {
    let mut rows = Vec::new();
    for b in read_table(&out.join("jobs")) {
        let err = b.column_by_name("error").unwrap().as_string::<i32>();
        for i in 0..b.num_rows() {
            rows.push((
                b.column(0).as_primitive::<UInt64Type>().value(i),
                dict_str(b.column_by_name("status").unwrap(), i),
                (!err.is_null(i)).then(|| err.value(i).to_string()),
            ));
        }
    }
    rows.sort();
    rows
}

fn opts(threads: usize, mode: OpenMode) -> RunOptions {
    RunOptions {
        threads: Some(threads),
        mode,
        shard: Shard::default(),
        progress: ProgressMode::Quiet,
    }
}

const STUDY: &str = r#"
base = "feki2017-case1"
design = "grid"
[gearbox]
assembly = "warn"
[[axis]]
param = "stage1.ring_teeth"
values = [150, 151, 152, 153]
[[axis]]
param = "stage1.spacing_deg"
values = [[0, 120, 240], [0, 118, 242]]
[[axis]]
param = "stage1.ring_mesh_stiffness"
range = { from = 1.0e8, to = 4.0e8, steps = 4, scale = "log" }
"#;

#[test]
fn grid_plan_enumerates_the_cartesian_product_last_axis_fastest() {
    let s = spec(STUDY);
    let plan = Plan::new(&s);
    assert_eq!(plan.len(), 4 * 2 * 4);
    let j = plan.job(0);
    assert_eq!(j.values[0].as_int(), Some(150));
    let x1 = plan.job(1).values[2].as_f64().unwrap();
    assert!(
        (x1 - 1.0e8 * 4f64.powf(1.0 / 3.0)).abs() < 1e-3,
        "log spacing: {x1}"
    );
    assert_eq!(plan.job(3).values[2].as_f64(), Some(4.0e8));
    assert_eq!(
        plan.job(4).values[1].as_list().unwrap().get(1).copied(),
        Some(118.0)
    );
    assert_eq!(plan.job(31).values[0].as_int(), Some(153));
    // Every combination exactly once.
    let mut seen = std::collections::HashSet::new();
    for id in 0..plan.len() {
        assert!(seen.insert(format!("{:?}", plan.job(id).values)));
    }
}

#[test]
fn sampled_designs_are_seeded_and_stratified() {
    let text = |design: &str, seed: u64| {
        format!(
            "base = \"feki2017-case1\"\ndesign = \"{design}\"\nsamples = 64\nseed = {seed}\n[[axis]]\nparam = \"input_speed_hz\"\nrange = {{ from = 5.0, to = 10.0 }}\n[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = {{ from = 1e8, to = 2e8 }}\n"
        )
    };
    for design in ["random", "lhs", "sobol"] {
        let a = Plan::new(&spec(&text(design, 7)));
        let b = Plan::new(&spec(&text(design, 7)));
        let c = Plan::new(&spec(&text(design, 8)));
        let va: Vec<_> = (0..64).map(|i| a.job(i).values).collect();
        let vb: Vec<_> = (0..64).map(|i| b.job(i).values).collect();
        let vc: Vec<_> = (0..64).map(|i| c.job(i).values).collect();
        assert_eq!(va, vb, "{design}: same spec, same jobs");
        assert_ne!(va, vc, "{design}: the seed matters");
        for v in &va {
            let x = v[0].as_f64().unwrap();
            assert!((5.0..10.0).contains(&x));
        }
        if design != "random" {
            // LHS and Sobol: 64 points put exactly one in each of 64 strata of every axis.
            for axis in 0..2 {
                let (lo, hi) = if axis == 0 { (5.0, 10.0) } else { (1e8, 2e8) };
                let mut hits = [0; 64];
                for v in &va {
                    let x = v[axis].as_f64().unwrap();
                    hits[((x - lo) / (hi - lo) * 64.0) as usize] += 1;
                }
                assert!(
                    hits.iter().all(|&h| h == 1),
                    "{design} axis {axis}: {hits:?}"
                );
            }
        }
    }
}

/// Job `id`'s design built the way a gearbox file is read: the job's values written into the
/// base gearbox's TOML tree, the planet-count rule applied by hand, then serde and validation.
/// Independent of the registry's setters that [`design`] uses.
fn design_via_file_format(
    s: &Spec,
    plan: &Plan,
    id: u64,
) -> Result<gearsweep::gearbox::Design, String> {
    let job = plan.job(id);
    let mut tree = gearbox::to_tree(&s.base_gearbox);
    let paths: Vec<&str> = s.axes.iter().map(|a| a.param.as_str()).collect();
    for (path, v) in paths.iter().zip(&job.values) {
        let parts: Vec<&str> = path.split('.').collect();
        let mut t = &mut tree;
        for p in &parts[..parts.len() - 1] {
            t = t.get_mut(*p).and_then(toml::Value::as_table_mut).unwrap();
        }
        t.insert(parts[parts.len() - 1].to_string(), v.to_toml());
    }
    for st in ["stage1", "stage2"] {
        if paths.contains(&format!("{st}.planets").as_str()) {
            let t = tree
                .get_mut(st)
                .and_then(toml::Value::as_table_mut)
                .unwrap();
            for list in ["spacing_deg", "load_share"] {
                if !paths.contains(&format!("{st}.{list}").as_str()) {
                    t.remove(list);
                }
            }
        }
    }
    let gb = gearbox::from_tree(tree, "test").map_err(|e| e.to_string())?;
    gb.validate().map_err(|e| e.to_string())
}

#[test]
fn job_designs_match_the_gearbox_file_format() {
    for text in [
        STUDY,
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/nightly.toml"))
            .unwrap(),
    ] {
        let s = Spec::parse(
            Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/x.toml")),
            text,
        )
        .unwrap();
        let plan = Plan::new(&s);
        let ctx = JobContext::new(&s, &plan);
        for id in (0..plan.len()).step_by((plan.len() / 200).max(1) as usize) {
            assert_eq!(
                design(&ctx, id).map_err(|e| e.to_string()),
                design_via_file_format(&s, &plan, id),
                "job {id}"
            );
        }
    }
    // The planet-count rule: changing planets alone resets spacing and loads.
    let s = spec("base = \"feki2017-case1\"\n[[axis]]\nparam = \"stage1.planets\"\nvalues = [4, 5]\n[gearbox]\nassembly = \"ignore\"\n[gearbox.stage1]\nload_share = [1, 2, 3]\n");
    let plan = Plan::new(&s);
    let ctx = JobContext::new(&s, &plan);
    let d = design(&ctx, 1).unwrap();
    assert_eq!(d.stages[0].spacing_deg.len(), 5);
    assert_eq!(d.stages[0].load_share, vec![1.0; 5]);
    assert_eq!(design_via_file_format(&s, &plan, 1).unwrap(), d);
}

#[test]
fn spec_mistakes_name_the_file_field_and_value() {
    let base = "base = \"feki2017-case1\"\n";
    let cases: Vec<(String, &str)> = vec![
        ("base = \"nope\"\n".into(), "base = \"nope\": neither a preset"),
        (format!("{base}colour = 3\n"), "unknown field `colour`"),
        (format!("{base}design = \"magic\"\n"), "design: unknown variant `magic`"),
        (format!("{base}design = \"random\"\n"), "samples: design \"random\" needs samples"),
        (format!("{base}samples = 10\n"), "samples = 10: only random"),
        (format!("{base}design = \"lhs\"\nsamples = 0\n"), "samples = 0"),
        (format!("{base}seed = -1\n"), "seed = -1"),
        (format!("{base}models = []\n"), "models = []"),
        (format!("{base}models = [\"fem\"]\n"), "models[0] = \"fem\": unknown model"),
        (format!("{base}[[axis]]\nparam = \"stage1.rign_teeth\"\nvalues = [1]\n"), "axis[0].param = \"stage1.rign_teeth\": unknown parameter path 'stage1.rign_teeth'; nearest: stage1.ring_teeth"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, -3]\n"), "axis[0].values[1] = -3: stage1.ring_teeth: teeth must be"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150.5]\n"), "axis[0].values[0] = 150.5: stage1.ring_teeth takes an integer"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = []\n"), "axis[0].values = []"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\n"), "axis[0]: give either values or range"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nvalues = [-1e8]\n"), "axis[0].values[0] = -1e8"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = {{ from = 1e8, to = 2e8 }}\n"), "axis[0].range.steps: design \"grid\" needs steps"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = {{ from = 2e8, to = 1e8, steps = 3 }}\n"), "from <= to"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = {{ from = 0, to = 1e8, steps = 3, scale = \"log\" }}\n"), "axis[0].range.from = 0"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = {{ from = 1, to = 2, steps = 3, scale = \"cubic\" }}\n"), "axis[0].range.scale = \"cubic\""),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nrange = {{ from = 150, to = 151, steps = 3 }}\n"), "takes integers, but step 1 is 150.5"),
        (format!("{base}[[axis]]\nparam = \"stage1.spacing_deg\"\nrange = {{ from = 0, to = 1, steps = 2 }}\n"), "use values"),
        (format!("{base}[[axis]]\nparam = \"stage1.spacing_deg\"\nvalues = [[0, 240, 120]]\n"), "strictly increasing"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150]\n[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [151]\n"), "already has an axis"),
        (format!("{base}design = \"zip\"\n[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 151]\n[[axis]]\nparam = \"stage1.sun_teeth\"\nvalues = [21]\n"), "zip needs axes of one length"),
        (format!("{base}[output]\nharmonics = 0\n"), "output.harmonics = 0"),
        (format!("{base}[output]\nsidebands = 5000\n"), "output.sidebands = 5000"),
        (format!("{base}[output]\nformat = \"csv\"\n"), "output.format: unknown field `format`"),
        (format!("{base}[gearbox]\nstage1 = {{ ring_tooth = 3 }}\n"), "gearbox.stage1.ring_tooth"),
        (format!("{base}[gearbox.stage1]\nring_teeth = -2\n"), "the base gearbox is invalid: stage1.ring_teeth = -2"),
        (format!("{base}[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150]\n[[axis]\n"), "test.toml: line 5, column 8: invalid TOML"),
    ];
    for (text, want) in cases {
        let e = spec_err(&text);
        assert!(e.starts_with("test.toml: "), "{e}");
        assert!(
            e.contains(want),
            "spec:\n{text}\nerror '{e}' should contain '{want}'"
        );
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn results_equal_the_model_computed_directly() {
    let out = tmp("direct");
    let s = spec(STUDY);
    gearsweep::sweep::run(&s, &out, &opts(2, OpenMode::Fresh)).unwrap();
    let rows = sideband_rows(&out);
    let plan = Plan::new(&s);
    let ctx = JobContext::new(&s, &plan);
    let mut expect: Vec<Row> = Vec::new();
    for id in 0..plan.len() {
        let d = design(&ctx, id).unwrap();
        for l in Model::new(&d, &s.output.range).spectrum(false) {
            let g = d.stages[l.stage as usize - 1]
                .classification
                .group
                .as_str()
                .to_string();
            expect.push((
                id,
                "phenomenological".into(),
                l.stage,
                g,
                l.k,
                l.q,
                l.l,
                l.r,
                l.freq_hz.to_bits(),
                l.amplitude.to_bits(),
                l.phase_rad.to_bits(),
                l.phasing.to_bits(),
            ));
        }
    }
    expect.sort();
    assert_eq!(rows, expect);
    let jobs = job_rows(&out);
    assert_eq!(jobs.len() as u64, plan.len());
    assert!(jobs.iter().all(|(_, s, _)| s == "ok"));
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn results_are_identical_for_one_and_two_threads() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/nightly.toml"))
        .unwrap()
        .replace("samples = 20000", "samples = 3000");
    let s = Spec::parse(
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/n.toml")),
        &text,
    )
    .unwrap();
    let (a, b) = (tmp("t1"), tmp("t2"));
    gearsweep::sweep::run(&s, &a, &opts(1, OpenMode::Fresh)).unwrap();
    gearsweep::sweep::run(&s, &b, &opts(2, OpenMode::Fresh)).unwrap();
    let ra = sideband_rows(&a);
    assert!(ra.len() > 100_000);
    assert_eq!(ra, sideband_rows(&b));
    assert_eq!(job_rows(&a), job_rows(&b));
    std::fs::remove_dir_all(a).ok();
    std::fs::remove_dir_all(b).ok();
}

/// Job ids of each part of a table, in file order, part by part (parts by name).
fn ids_by_part(table: &Path) -> Vec<Vec<u64>> {
    common::parquet::parts(table)
        .into_iter()
        .map(|f| {
            parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
                std::fs::File::open(f).unwrap(),
            )
            .unwrap()
            .build()
            .unwrap()
            .flat_map(|b| {
                let b = b.unwrap();
                b.column(0).as_primitive::<UInt64Type>().values().to_vec()
            })
            .collect()
        })
        .collect()
}

#[test]
fn parts_hold_the_same_consecutive_jobs_in_order_for_any_thread_count() {
    // Many small units and parts, so that workers finish units out of order and the one that
    // writes hands part pairs to the sync thread often.
    let s = many_parts_spec(3000);
    let (a, b) = (tmp("order1"), tmp("order4"));
    gearsweep::sweep::run(&s, &a, &opts(1, OpenMode::Fresh)).unwrap();
    let sum = gearsweep::sweep::run(&s, &b, &opts(4, OpenMode::Fresh)).unwrap();
    assert_eq!(sum.written.jobs, 3000);
    for out in [&a, &b] {
        let jobs = ids_by_part(&out.join("jobs"));
        assert!(jobs.len() > 10, "{} parts", jobs.len());
        // Every job once, in id order through the parts.
        let flat: Vec<u64> = jobs.iter().flatten().copied().collect();
        assert_eq!(flat, (0..3000).collect::<Vec<u64>>());
        // Each sidebands part holds the lines of its jobs twin's jobs, in job order.
        let sidebands = ids_by_part(&out.join("sidebands"));
        assert_eq!(sidebands.len(), jobs.len());
        for (sb, j) in sidebands.iter().zip(&jobs) {
            assert!(sb.windows(2).all(|w| w[0] <= w[1]));
            let mut seen = sb.clone();
            seen.dedup();
            assert_eq!(&seen, j);
        }
        // Nothing left half-made.
        for t in ["jobs", "sidebands"] {
            let stray: Vec<_> = std::fs::read_dir(out.join(t))
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| !n.ends_with(".parquet"))
                .collect();
            assert!(stray.is_empty(), "{stray:?}");
        }
    }
    assert_eq!(ids_by_part(&a.join("jobs")), ids_by_part(&b.join("jobs")));
    assert_eq!(sideband_rows(&a), sideband_rows(&b));
    std::fs::remove_dir_all(a).ok();
    std::fs::remove_dir_all(b).ok();
}

#[test]
fn infeasible_designs_are_rows_with_reasons_and_no_lines() {
    let out = tmp("infeasible");
    let s = spec("base = \"feki2017-case1\"\n[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 152, 20]\n");
    let sum = gearsweep::sweep::run(&s, &out, &opts(2, OpenMode::Fresh)).unwrap();
    assert_eq!(sum.written.statuses, [1, 0, 2]);
    let jobs = job_rows(&out);
    assert_eq!(jobs[0].1, "ok");
    assert_eq!(jobs[1].1, "infeasible");
    assert!(
        jobs[1]
            .2
            .as_ref()
            .unwrap()
            .contains("(Zs + Zr) / N = (21 + 152) / 3"),
        "{jobs:?}"
    );
    assert!(
        jobs[2]
            .2
            .as_ref()
            .unwrap()
            .contains("stage1.ring_teeth = 20"),
        "{jobs:?}"
    );
    let rows = sideband_rows(&out);
    assert!(rows.iter().all(|r| r.0 == 0));
    std::fs::remove_dir_all(out).ok();
}

fn many_parts_spec(jobs: u64) -> Spec {
    spec(&format!(
        "base = \"feki2017-case2\"\ndesign = \"random\"\nsamples = {jobs}\nseed = 3\n[[axis]]\nparam = \"input_speed_hz\"\nrange = {{ from = 5.0, to = 10.0 }}\n[output]\npart_rows = 1000\n"
    ))
}

#[test]
fn resume_after_losing_uncommitted_parts_gives_every_job_once() {
    let s = many_parts_spec(2000);
    let (full, cut) = (tmp("full"), tmp("cut"));
    gearsweep::sweep::run(&s, &full, &opts(2, OpenMode::Fresh)).unwrap();
    gearsweep::sweep::run(&s, &cut, &opts(2, OpenMode::Fresh)).unwrap();
    // Simulate a kill: the newest jobs parts never committed (their sidebands twins remain,
    // as after a kill between the two renames), plus a half-written temporary file.
    let mut parts: Vec<_> = std::fs::read_dir(cut.join("jobs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    parts.sort();
    assert!(parts.len() > 4, "{} parts", parts.len());
    for p in &parts[parts.len() - 3..] {
        std::fs::remove_file(p).unwrap();
    }
    std::fs::write(
        cut.join("sidebands/.part-00000of00001-000999.tmp"),
        b"garbage",
    )
    .unwrap();
    // A fresh run refuses: this shard already has results.
    let e = gearsweep::sweep::run(&s, &cut, &opts(2, OpenMode::Fresh)).unwrap_err();
    assert!(
        matches!(
            e,
            gearsweep::sweep::RunError::Dataset(gearsweep::store::dataset::DatasetError::Refused(
                gearsweep::store::dataset::Refusal::AlreadyHolds { k: 0, n: 1, .. }
            ))
        ),
        "{e}"
    );
    let sum = gearsweep::sweep::run(&s, &cut, &opts(2, OpenMode::Resume)).unwrap();
    assert!(
        sum.already_done > 0 && sum.written.jobs > 0 && sum.already_done + sum.written.jobs == 2000
    );
    assert_eq!(job_rows(&cut), job_rows(&full));
    assert_eq!(sideband_rows(&cut), sideband_rows(&full));
    assert!(!cut.join("sidebands/.part-00000of00001-000999.tmp").exists());
    // Resuming a finished sweep does nothing.
    let sum = gearsweep::sweep::run(&s, &cut, &opts(2, OpenMode::Resume)).unwrap();
    assert_eq!(sum.written.jobs, 0);
    // A different spec is refused, by resume too.
    let other = many_parts_spec(2001);
    let e = gearsweep::sweep::run(&other, &cut, &opts(2, OpenMode::Resume))
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds another sweep"), "{e}");
    // --overwrite replaces it.
    gearsweep::sweep::run(&other, &cut, &opts(2, OpenMode::Overwrite)).unwrap();
    assert_eq!(job_rows(&cut).len(), 2001);
    std::fs::remove_dir_all(full).ok();
    std::fs::remove_dir_all(cut).ok();
}

#[test]
fn a_foreign_directory_is_refused_untouched() {
    let out = tmp("foreign");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "precious").unwrap();
    for mode in [OpenMode::Fresh, OpenMode::Resume, OpenMode::Overwrite] {
        let e = gearsweep::sweep::run(&spec(STUDY), &out, &opts(1, mode))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not a gearsweep dataset") || e.contains("not empty"),
            "{e}"
        );
    }
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("thesis.tex")]);
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "precious"
    );
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn cli_run_bad_spec_is_exit_2_and_writes_nothing() {
    let dir = tmp("cli-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let specf = dir.join("bad.toml");
    std::fs::write(
        &specf,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = gearsweep(&[
        "run",
        specf.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.toml: axis[0].values[0] = 0"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!out.exists());
    for args in [
        vec!["run", "/no/spec.toml", "--out", out.to_str().unwrap()],
        vec!["run", specf.to_str().unwrap()],
        vec![
            "run",
            specf.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "0",
        ],
        vec![
            "run",
            specf.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--shard",
            "4/4",
        ],
        vec![
            "run",
            specf.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
            "--overwrite",
        ],
        vec!["plan", "/no/spec.toml"],
    ] {
        let o = gearsweep(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn cli_run_prints_a_summary_and_refuses_a_second_fresh_run() {
    let out = tmp("cli-run");
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/feki2017.toml");
    let o = gearsweep(&["run", spec, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("2 jobs this run (2 ok, 0 failed, 0 infeasible)"),
        "{e}"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["job_count"], 2);
    assert_eq!(manifest["format_version"], 3);
    let o = gearsweep(&["run", spec, "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = gearsweep(&[
        "run",
        spec,
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert!(o.status.success());
    assert!(o.stderr.is_empty(), "--quiet prints nothing");
    // The case-2 job has no stage-1 mesh line (group B); case 1 has it.
    let rows = sideband_rows(&out);
    let mesh = |job: u64| {
        rows.iter().any(|r| {
            r.0 == job && r.1 == "phenomenological" && r.2 == 1 && r.4 == 1 && r.5 == 0 && r.6 == 0
        })
    };
    assert!(mesh(0) && !mesh(1));
    // Two processes on one shard: the second is refused while the first holds the lock.
    let s = Spec::load(Path::new(spec)).unwrap();
    let plan = Plan::new(&s);
    let m = gearsweep::sweep::executor::manifest(&s, &plan, 1);
    let held = gearsweep::store::dataset::open(&out, &m, 0, OpenMode::Resume, &[]).unwrap();
    let o = gearsweep(&["run", spec, "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("another gearsweep process"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    drop(held);
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn sigkill_then_resume_equals_an_uninterrupted_run() {
    let dir = tmp("kill");
    std::fs::create_dir_all(&dir).unwrap();
    let specf = dir.join("s.toml");
    std::fs::write(&specf, "base = \"feki2017-case1\"\ndesign = \"random\"\nsamples = 60000\nseed = 9\n[[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 5.0, to = 10.0 }\n[output]\npart_rows = 20000\n").unwrap();
    let (full, cut) = (dir.join("full"), dir.join("cut"));
    let s = specf.to_str().unwrap();
    assert!(
        gearsweep(&["run", s, "--out", full.to_str().unwrap(), "--quiet"])
            .status
            .success()
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args([
            "run",
            s,
            "--out",
            cut.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
        ])
        .spawn()
        .unwrap();
    // Kill once a few parts are committed: committed parts only, not the `.tmp` files of
    // parts still being written or waiting for their fsync.
    let t = std::time::Instant::now();
    loop {
        let n = std::fs::read_dir(cut.join("jobs"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.file_name().to_string_lossy().ends_with(".parquet"))
                    .count()
            })
            .unwrap_or(0);
        if n >= 3 || t.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    // The kill really interrupted the run: it died of SIGKILL, and jobs are missing.
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(
        status.signal(),
        Some(9),
        "the run was not killed: {status:?}"
    );
    let st = gearsweep(&["status", cut.to_str().unwrap(), "--json"]);
    assert_eq!(
        st.status.code(),
        Some(1),
        "status of the cut run: incomplete"
    );
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    let missing = v["shards"][0]["missing"].as_u64().unwrap();
    assert!(missing > 0 && missing < 60000, "missing {missing}");
    let o = gearsweep(&[
        "run",
        s,
        "--out",
        cut.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(job_rows(&cut), job_rows(&full), "killed: {status:?}");
    assert_eq!(sideband_rows(&cut), sideband_rows(&full));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn plan_reports_jobs_groups_and_rows() {
    let o = gearsweep(&[
        "plan",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/sweeps/ring-spacing-stiffness.toml"
        ),
    ]);
    assert!(o.status.success());
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("jobs: 80 in the plan"), "{t}");
    for g in ["A/A: 10", "B/A: 10", "C/A: 5", "D/A: 55"] {
        assert!(t.contains(g), "{g} in {t}");
    }
    // The estimate equals the rows a run writes (small plans are not sampled).
    let out = tmp("plan-rows");
    let s = Spec::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/ring-spacing-stiffness.toml"
    )))
    .unwrap();
    let sum = gearsweep::sweep::run(&s, &out, &opts(2, OpenMode::Fresh)).unwrap();
    assert!(
        t.contains(&format!("sidebands rows: {}", sum.written.rows)),
        "{t}"
    );
    std::fs::remove_dir_all(out).ok();
    // Unused import guard.
    let _ = gearbox::load(
        &Source::Preset("feki2017-case1".into()),
        &Vec::<Override>::new(),
    );
}

#[test]
fn lumped_sweeps_write_every_line_and_their_step_counts() {
    let out = tmp("lumped");
    // Newmark (not the default): its step counts are the subject.
    let s = spec("base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n[gearbox]\nlumped.method = \"newmark\"\n[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 152]\n[output]\nharmonics = 1\nsidebands = 3\nintermod = 1\n");
    let sum = gearsweep::sweep::run(&s, &out, &opts(2, OpenMode::Fresh)).unwrap();
    // Ring 152 cannot be assembled with Zs = 21 (require): infeasible, no lines.
    assert_eq!(sum.written.statuses, [1, 0, 1]);
    let rows = sideband_rows(&out);
    let lumped: Vec<_> = rows.iter().filter(|r| r.1 == "lumped").collect();
    let range = s.output.range;
    assert_eq!(lumped.len(), range.lumped_line_count(2));
    assert!(rows.iter().filter(|r| r.1 == "phenomenological").count() < lumped.len());
    let b = &read_table(&out.join("jobs"))[0];
    let steps = b
        .column_by_name("lumped_steps")
        .unwrap()
        .as_primitive::<UInt64Type>();
    let dof = b
        .column_by_name("lumped_dof")
        .unwrap()
        .as_primitive::<UInt64Type>();
    let fallbacks = b
        .column_by_name("lumped_capacitance_fallbacks")
        .unwrap()
        .as_primitive::<UInt64Type>();
    assert!(steps.value(0) > 10_000, "{}", steps.value(0));
    assert_eq!(dof.value(0), 72);
    // The paper's stiffness fluctuation is mild: the fixed point converges at every step.
    assert_eq!(fallbacks.value(0), 0);
    assert!(
        steps.is_null(1) && dof.is_null(1) && fallbacks.is_null(1),
        "infeasible job has no lumped run"
    );
    std::fs::remove_dir_all(out).ok();
}

/// Chunks hold at most CHUNK_ROWS lines (memory ahead of the writer stays bounded for any
/// output range): the default range keeps 227 jobs per chunk (351 lines a job, stage 1's 39
/// cross-stage lines counted: they are written with `keep_cancelled`), a wide range gets
/// fewer, lumped sweeps one.
#[test]
fn chunks_shrink_with_the_lines_per_job() {
    use gearsweep::sweep::executor::{chunk_jobs, CHUNK_JOBS, CHUNK_ROWS};
    let default = spec("base = \"feki2017-case1\"\n");
    assert_eq!(chunk_jobs(&default), (CHUNK_ROWS / 351).min(CHUNK_JOBS));
    let wide =
        spec("base = \"feki2017-case1\"\n[output]\nharmonics = 10\nsidebands = 20\nintermod = 5\n");
    // two stages: K (2Q + 1) (2L + 1) + (2Q + 1) L + K (2Q + 1) lines (the middle term:
    // stage 1's cross-stage lines k = 0)
    let lines = 10 * 41 * 11 + 41 * 5 + 10 * 41;
    assert_eq!(chunk_jobs(&wide), CHUNK_ROWS / lines);
    assert!(chunk_jobs(&wide) * lines <= CHUNK_ROWS);
    let lumped = spec("base = \"feki2017-case1\"\nmodels = [\"lumped\"]\n");
    assert_eq!(chunk_jobs(&lumped), 1);
}

/// A panic inside a job becomes that job's `failed` row and nothing else: the binary prints
/// no "internal error" line for it (only its summary), and exits 0 since other jobs ran.
#[test]
fn a_panicking_job_is_only_its_failed_row() {
    let dir = tmp("panic-row");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("s.toml");
    std::fs::write(
        &spec,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 7.0, 8.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args([
            "run",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env(gearsweep::sweep::job::INJECT_PANIC_ENV, "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // No panic message or backtrace reaches the user; the run summary names the reason.
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("backtrace"), "{stderr}");
    assert!(stderr.contains("2 ok, 1 failed"), "{stderr}");
    assert!(
        stderr.contains("gearsweep: 1 failed: internal error (panic): injected failure in job 1"),
        "{stderr}"
    );
    let status = gearsweep(&["status", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(v["failures"][0]["job_id"], 1);
    assert!(v["failures"][0]["error"]
        .as_str()
        .unwrap()
        .contains("injected failure in job 1"));
}

/// `lumped.method` is an ordinary parameter: a sweep over both methods records each job's
/// method and figures, and both give the same strong lines (Newmark's own error at its default
/// step is ~1e-3 on them).
#[test]
fn a_sweep_over_lumped_methods_records_each_and_they_agree() {
    let out = tmp("methods");
    let s = spec("base = \"feki2017-case1\"\nmodels = [\"lumped\"]\n[[axis]]\nparam = \"lumped.method\"\nvalues = [\"newmark\", \"harmonic-balance\"]\n[output]\nharmonics = 1\nsidebands = 2\nintermod = 0\n");
    let sum = gearsweep::sweep::run(&s, &out, &opts(2, OpenMode::Fresh)).unwrap();
    assert_eq!(sum.written.statuses, [2, 0, 0]);
    let b = &read_table(&out.join("jobs"))[0];
    let ids = b
        .column_by_name("job_id")
        .unwrap()
        .as_primitive::<UInt64Type>();
    let method = b
        .column_by_name("lumped_method")
        .unwrap()
        .as_string::<i32>();
    let k1 = b
        .column_by_name("lumped_harmonics_k")
        .unwrap()
        .as_primitive::<UInt64Type>();
    let steps = b
        .column_by_name("lumped_steps")
        .unwrap()
        .as_primitive::<UInt64Type>();
    for i in 0..2 {
        match ids.value(i) {
            0 => {
                assert_eq!(method.value(i), "newmark");
                assert!(k1.is_null(i) && steps.value(i) > 10_000);
            }
            _ => {
                assert_eq!(method.value(i), "harmonic-balance");
                assert!(k1.value(i) >= 10 && steps.value(i) == 0);
            }
        }
    }
    let rows = sideband_rows(&out);
    let top = rows.iter().map(|r| f64::from_bits(r.9)).fold(0.0, f64::max);
    let by_job = |j: u64| -> Vec<f64> {
        let mut v: Vec<_> = rows.iter().filter(|r| r.0 == j).collect();
        v.sort_by_key(|r| (r.2, r.4, r.5, r.6, r.7));
        v.iter().map(|r| f64::from_bits(r.9)).collect()
    };
    let (nm, hb) = (by_job(0), by_job(1));
    assert_eq!(nm.len(), hb.len());
    for (a, b) in nm.iter().zip(&hb) {
        if *a > 0.1 * top {
            assert!((a - b).abs() <= 2e-3 * a, "{a} vs {b}");
        }
    }
    std::fs::remove_dir_all(out).ok();
}

/// A sweep over what the lines do not read (mesh stiffness) writes the same sideband rows for
/// every job but the job id; its workers encode the `job_id` column of such a unit and share
/// the other columns' bytes with an earlier unit (`executor::run_unit`). The parts are byte
/// for byte those of encoding every unit in full, here with a geometry change in the middle
/// (units that span it or follow it have other lines), a failed job (its unit is not one
/// block) and a shorter last unit, on one and two threads (the time trigger of part commits
/// is off: `commit_every_s = 3600`, so part boundaries follow the rows alone).
#[test]
fn shared_sideband_columns_give_the_same_parts_as_encoding_every_unit() {
    use gearsweep::store::share::NO_SHARING_ENV;
    use gearsweep::sweep::executor::unit_jobs;
    let dir = tmp("sharing");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    // 156 ring teeth mount 21/64 planets but miss their centre distance by 7 teeth: warn.
    let text = "base = \"feki2017-case1\"\n[gearbox]\nassembly = \"warn\"\n\
        [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 156]\n\
        [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\n\
        range = { from = 1.0e8, to = 5.0e8, steps = 1100 }\n\
        [output]\nrow_group_rows = 1000\ncommit_every_s = 3600\n";
    std::fs::write(&path, text).unwrap();
    let s = spec(text);
    let units = unit_jobs(&s, &Plan::new(&s));
    assert!(
        2200 / units >= 4,
        "{units} jobs per unit: too few units to share"
    );
    let run = |name: &str, threads: &str, sharing: bool| {
        let out = dir.join(name);
        let mut c = Command::new(env!("CARGO_BIN_EXE_gearsweep"));
        c.args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--threads", threads, "--quiet"])
        .env(
            gearsweep::sweep::job::INJECT_PANIC_ENV,
            (units + 7).to_string(),
        );
        if !sharing {
            c.env(NO_SHARING_ENV, "1");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let parts = |out: &Path| {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(out.join("sidebands"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let full = parts(&run("full", "2", false));
    assert!(!full.is_empty());
    for (name, threads) in [("shared1", "1"), ("shared2", "2")] {
        let got = parts(&run(name, threads, true));
        assert_eq!(got.len(), full.len());
        for ((na, a), (nb, b)) in full.iter().zip(&got) {
            assert_eq!(na, nb);
            assert!(
                a == b,
                "{name}: {na} differs ({} against {} bytes)",
                a.len(),
                b.len()
            );
        }
    }
    // And the rows are every job's lines: 2199 ok jobs, the failed one without lines.
    let rows = sideband_rows(&dir.join("shared2"));
    let jobs: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.0).collect();
    assert_eq!(jobs.len(), 2199);
    assert!(!jobs.contains(&(units as u64 + 7)));
    std::fs::remove_dir_all(&dir).ok();
}

/// Balanced units: no more than the bound, and a remainder unit of fewer jobs than the units
/// the bound needs (it is the one encoded in full at the end).
#[test]
fn balanced_units_leave_a_small_remainder() {
    use gearsweep::sweep::executor::balanced_units;
    for pending in [1u64, 5, 255, 256, 257, 1000, 20_000, 300_000, 1 << 33] {
        for most in [1usize, 7, 256, 426, 3640] {
            let u = balanced_units(pending, most) as u64;
            assert!(u >= 1 && u <= most as u64, "{pending} {most}: {u}");
            if pending > most as u64 {
                // Fewer jobs over than the units `most` needs (and than a unit).
                let units = pending.div_ceil(most as u64);
                assert!(pending % u < units.min(u), "{pending} {most}: {u}");
                // Units of `u` are no more than one per job over, beyond those `most` needs.
                assert!(
                    pending.div_ceil(u) <= units + pending % units,
                    "{pending} {most}: {u}"
                );
            }
        }
    }
    // The wide-range bench: 20 000 jobs in units of at most 426 are 47 of 425 and 25 over.
    assert_eq!(balanced_units(20_000, 426), 425);
}
