//! Design-space statistics: tolerance draws against the closed form of the planet phasor sum,
//! spec checks of `[tolerances]` and `saltelli`, and the commands' errors.

use crate::common;

use common::{dataset, fresh_dir, gearsweep, stderr};
use gearsweep::store::read::{read_table, Value};
use std::f64::consts::PI;

/// The RMS phasing factor of stage-1 line `(k, q, 0)` over the replicates of a tolerance
/// study of case 1 (group A: the line is cancelled) with planet position errors `sd` degrees.
fn rms_phasing(dir: &std::path::Path, name: &str, sd: f64, k: i32, q: i32) -> (f64, usize) {
    let spec = format!(
        "base = \"feki2017-case1\"\n[tolerances]\nreplicates = 400\nseed = 9\n\
         \"stage1.spacing_deg\" = {{ sd = {sd} }}\n"
    );
    let ds = dataset(dir, name, &spec, &[]);
    let t = read_table(
        &ds,
        "sidebands",
        &["job_id", "stage", "k", "q", "l", "phasing"],
        |r| {
            r[1] == Value::Int(1)
                && r[2] == Value::Int(k.into())
                && r[3] == Value::Int(q.into())
                && r[4] == Value::Int(0)
        },
    )
    .unwrap();
    let p2: Vec<f64> = t
        .rows
        .iter()
        .map(|r| r[5].as_f64().unwrap().powi(2))
        .collect();
    ((p2.iter().sum::<f64>() / p2.len() as f64).sqrt(), p2.len())
}

#[test]
fn cancelled_lines_grow_with_the_position_error_as_the_phasor_sum_says() {
    // Equal spacing psi_i = 120 i deg, equal loads, position errors d_i ~ N(0, sd^2) on
    // planets 2 and 3. Line (k, q) has P = |sum_i e^{-j m (psi_i + d_i)}| / N, m = k Zr + q
    // (degrees to radians). For a cancelled line the sum vanishes at d = 0, so to first order
    // P = (m pi / 180) |sum_i d_i e^{-j m psi_i}| / N and E[P^2] = (m pi / 180)^2 sd^2
    // (N - 1) / N^2: the RMS of P is linear in sd with that slope.
    let dir = fresh_dir("statistics", "phasor");
    let (zr, n) = (150.0_f64, 3.0_f64);
    for (k, q) in [(1, 1), (2, -1), (1, -2)] {
        let m = k as f64 * zr + q as f64;
        let mut last = 0.0;
        for sd in [0.002, 0.004] {
            let (rms, rows) = rms_phasing(&dir, &format!("k{k}q{q}sd{sd}"), sd, k, q);
            assert_eq!(rows, 400, "every replicate writes the line");
            let want = m * PI / 180.0 * sd * (n - 1.0).sqrt() / n;
            // 400 replicates: the mean of P^2 to about 7% (one sigma), its root to 3.5%.
            assert!(
                (rms / want - 1.0).abs() < 0.15,
                "(k, q) = ({k}, {q}), sd {sd}: RMS P {rms:.3e}, closed form {want:.3e}"
            );
            if last > 0.0 {
                // Same seed, doubled errors: twice the first-order sum (the second order
                // adds m d pi / 360, about 1% here).
                assert!((rms / last - 2.0).abs() < 3e-2, "{rms} vs {last}");
            }
            last = rms;
        }
    }
}

#[test]
fn tolerance_and_saltelli_specs_are_checked() {
    let dir = fresh_dir("statistics", "specs");
    let cases = [
        (
            "[tolerances]\nseed = 1\n\"stage1.spacing_deg\" = { sd = 0.1 }\n",
            "tolerances.replicates",
        ),
        (
            "[tolerances]\nreplicates = 2\n\"stage1.ring_teeth\" = { sd = 1 }\n",
            "real-valued parameters",
        ),
        (
            "[tolerances]\nreplicates = 2\n\"stage1.spacing_deg\" = { sd = -0.1 }\n",
            "tolerances.stage1.spacing_deg.sd = -0.1",
        ),
        (
            "[tolerances]\nreplicates = 2\n\"stage1.spacing_deg\" = { sd = 0.1, rel_sd = 0.1 }\n",
            "exactly one of sd",
        ),
        (
            "[tolerances]\nreplicates = 2\n\"stage1.spacing_dg\" = { sd = 0.1 }\n",
            "tolerances.stage1.spacing_dg",
        ),
        ("design = \"saltelli\"\n", "samples"),
        (
            "design = \"saltelli\"\nsamples = 8\n",
            "saltelli needs 1 to 16 axes",
        ),
    ];
    for (i, (extra, want)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{i}.toml"));
        std::fs::write(&file, format!("base = \"feki2017-case1\"\n{extra}")).unwrap();
        let out = dir.join(format!("out{i}"));
        let o = gearsweep(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{extra}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(want), "{extra}: {e}");
        assert!(e.contains(file.to_str().unwrap()), "names the file: {e}");
        assert_eq!(e.lines().count(), 1, "one line: {e}");
        assert!(!out.exists(), "nothing written for a bad spec");
    }
}

#[test]
fn sensitivity_refuses_other_designs_and_summary_unknown_columns() {
    let dir = fresh_dir("statistics", "refusals");
    let ds = dataset(
        &dir,
        "grid",
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 7.0]\n",
        &[],
    );
    let o = gearsweep(&["sensitivity", ds.to_str().unwrap(), "--line", "1,0,0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("design = \"saltelli\""),
        "{}",
        stderr(&o)
    );
    let o = gearsweep(&[
        "summary",
        ds.to_str().unwrap(),
        "--line",
        "1,0,0",
        "--by",
        "stage1.nope",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--by stage1.nope"), "{}", stderr(&o));
    let o = gearsweep(&[
        "summary",
        ds.to_str().unwrap(),
        "--line",
        "1,0,0",
        "--model",
        "lumped",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--model lumped"), "{}", stderr(&o));
}
