//! Figures: every kind rendered by the real binary; the files parse (SVG as XML, PNG decoded),
//! have the requested size, and hold one stem (or circle) per line the figure promises to
//! draw, counted against the models computed directly; bad input is exit 2 with nothing
//! written and an old figure kept.

use crate::common;

use gearsweep::phenomenological::Model;
use gearsweep::spectrum::{Line, OutputRange};
use std::path::{Path, PathBuf};

use common::{fresh_dir, gearsweep};

fn ok(args: &[&str]) {
    let o = gearsweep(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs the sweep `spec` (TOML text) into `d/out` and returns that directory.
fn dataset(d: &Path, spec: &str) -> PathBuf {
    common::dataset(d, "out", spec, &[])
}

const STAGE1: &str = "#1F77B4";
const STAGE2: &str = "#D62728";

/// Elements named `tag` with `stroke` equal to `colour` in an SVG document (it must parse).
fn count(svg: &Path, tag: &str, colour: &str) -> usize {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.tag_name().name() == tag)
        .filter(|n| {
            n.attribute("stroke")
                .map(|s| s.eq_ignore_ascii_case(colour))
                == Some(true)
        })
        .count()
}

/// Texts of an SVG document.
fn texts(svg: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "text")
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// Width, height and RGB pixels of a PNG file.
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let px = buf[..info.buffer_size()]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

/// Lines at or above `floor` times the strongest line of the same list, per stage.
fn visible(lines: &[Line], floor: f64) -> [usize; 2] {
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut n = [0, 0];
    for l in lines {
        if l.amplitude >= floor * max {
            n[l.stage as usize - 1] += 1;
        }
    }
    n
}

fn default_range() -> OutputRange {
    OutputRange {
        harmonics: 3,
        sidebands: 6,
        intermod: 3,
        ..Default::default()
    }
}

#[test]
fn spectrum_svg_has_one_stem_per_line_coloured_by_stage() {
    let d = fresh_dir("plot", "stems");
    for (preset, file) in [("feki2017-case1", "c1.svg"), ("feki2017-case2", "c2.svg")] {
        let out = d.join(file);
        ok(&[
            "plot",
            "spectrum",
            "--preset",
            preset,
            "-o",
            out.to_str().unwrap(),
        ]);
        let design = common::design(preset, &["assembly=\"ignore\""]);
        let lines = Model::new(&design, &default_range()).spectrum(false);
        // linear scale: lines from 1e-3 of the strongest (documented floor)
        let want = visible(&lines, 1e-3);
        assert!(want[0] > 10 && want[1] > 3, "{preset}: {want:?}");
        assert_eq!(count(&out, "polyline", STAGE1), want[0], "{preset} stage 1");
        assert_eq!(count(&out, "polyline", STAGE2), want[1], "{preset} stage 2");
        // labels are k,q,l of drawn lines; the strongest line (1,0,0 of a stage) is labelled
        let t = texts(&out);
        assert!(t.iter().any(|s| s == "1,0,0"), "{t:?}");
    }
}

#[test]
fn both_models_overlay_circles_and_the_db_scale_keeps_weaker_lines() {
    let d = fresh_dir("plot", "both");
    let out = d.join("c1.svg");
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--model",
        "both",
        "--db",
        "--floor-db",
        "-80",
        "-o",
        out.to_str().unwrap(),
    ]);
    let design = common::design("feki2017-case1", &[]);
    let pheno = Model::new(&design, &default_range()).spectrum(false);
    let lumped = gearsweep::lumped::newmark::run(&design, &default_range())
        .unwrap()
        .lines;
    let floor = 10f64.powf(-80.0 / 20.0);
    let (p, l) = (visible(&pheno, floor), visible(&lumped, floor));
    assert_eq!(count(&out, "polyline", STAGE1), p[0]);
    assert_eq!(count(&out, "polyline", STAGE2), p[1]);
    // circles: one per lumped line, plus one legend marker per stage present
    assert_eq!(count(&out, "circle", STAGE1), l[0] + usize::from(l[0] > 0));
    assert_eq!(count(&out, "circle", STAGE2), l[1] + usize::from(l[1] > 0));
    // the dB scale draws more lines than the linear one
    assert!(p[0] > visible(&pheno, 1e-3)[0]);
}

#[test]
fn spectrum_png_has_the_requested_size_and_the_stage_colours() {
    let d = fresh_dir("plot", "png");
    let out = d.join("c2.png");
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case2",
        "--size",
        "900x450",
        "-o",
        out.to_str().unwrap(),
    ]);
    let (w, h, px) = decode_png(&out);
    assert_eq!((w, h), (900, 450));
    let has = |c: [u8; 3]| px.iter().filter(|p| **p == c).count();
    assert!(has([0x1f, 0x77, 0xb4]) > 100, "stage-1 stems drawn");
    assert!(has([0xd6, 0x27, 0x28]) > 100, "stage-2 stems drawn");
    assert!(has([0, 0, 0]) > 500, "axes and text drawn");
    assert!(
        has([255, 255, 255]) > (w * h / 2) as usize,
        "white background"
    );
}

#[test]
fn a_dataset_job_plots_the_same_lines_as_its_design() {
    let d = fresh_dir("plot", "dataset");
    let data = dataset(
        &d,
        "name = \"two\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
         [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.166, 9.0]\n",
    );
    let from_data = d.join("job0.svg");
    ok(&[
        "plot",
        "spectrum",
        "--dataset",
        data.to_str().unwrap(),
        "--job",
        "0",
        "-o",
        from_data.to_str().unwrap(),
    ]);
    let from_preset = d.join("preset.svg");
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case1",
        "-o",
        from_preset.to_str().unwrap(),
    ]);
    for c in [STAGE1, STAGE2] {
        let n = count(&from_data, "polyline", c);
        assert!(n > 0);
        assert_eq!(n, count(&from_preset, "polyline", c));
    }
    // a job that is not in the dataset: exit 2, nothing written, an old file kept
    let keep = d.join("keep.svg");
    std::fs::write(&keep, "old").unwrap();
    let o = gearsweep(&[
        "plot",
        "spectrum",
        "--dataset",
        data.to_str().unwrap(),
        "--job",
        "7",
        "-o",
        keep.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--job 7"));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "old");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn a_sweep_map_marks_every_cell_with_its_group() {
    let d = fresh_dir("plot", "map");
    let data = dataset(
        &d,
        "name = \"map\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
         [gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 151, 152, 153]\n\
         [[axis]]\nparam = \"stage1.spacing_deg\"\nvalues = [[0, 120, 240], [0, 118, 242]]\n",
    );
    let svg = d.join("map.svg");
    ok(&[
        "plot",
        "map",
        "--dataset",
        data.to_str().unwrap(),
        "--x",
        "stage1.ring_teeth",
        "--y",
        "stage1_spacing_deg",
        "--line",
        "1,0,0",
        "-o",
        svg.to_str().unwrap(),
    ]);
    // Equally spaced: group A when N divides Zr (150, 153), B otherwise; the unequal spacing
    // [0, 118, 242] is out of phase for every Zr here (118 Zr / 360 not an integer): D.
    let mut letters: Vec<String> = texts(&svg)
        .into_iter()
        .filter(|t| ["A", "B", "C", "D"].contains(&t.as_str()))
        .collect();
    letters.sort();
    assert_eq!(letters, ["A", "A", "B", "B", "D", "D", "D", "D"]);
    // boundaries: thick black strokes between A and B (2 vertical: 150|151 and 152|153) and
    // between the rows wherever the groups differ (4 cells)
    let text = std::fs::read_to_string(&svg).unwrap();
    let thick = text
        .matches("stroke=\"#000000\" stroke-width=\"3\"")
        .count();
    assert_eq!(thick, 2 + 4);
    let png = d.join("map.png");
    ok(&[
        "plot",
        "map",
        "--dataset",
        data.to_str().unwrap(),
        "--x",
        "stage1_ring_teeth",
        "--y",
        "stage1_spacing_deg",
        "--line",
        "1,0,0",
        "--db",
        "--size",
        "800x500",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(decode_png(&png).0, 800);
}

#[test]
fn plot_mistakes_are_exit_2_with_one_line_and_nothing_written() {
    let d = fresh_dir("plot", "bad");
    let data = dataset(
        &d,
        "name = \"b\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
         [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.0, 8.0]\n",
    );
    let ds = data.to_str().unwrap();
    let out = d.join("f.svg");
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "plot",
                "spectrum",
                "--preset",
                "feki2017-case1",
                "-o",
                "x.pdf",
            ],
            ".svg or .png",
        ),
        (
            vec![
                "plot",
                "spectrum",
                "--preset",
                "feki2017-case1",
                "--size",
                "10x10",
                "-o",
                o,
            ],
            "--size",
        ),
        (
            vec![
                "plot",
                "spectrum",
                "--preset",
                "feki2017-case1",
                "--size",
                "big",
                "-o",
                o,
            ],
            "WIDTHxHEIGHT",
        ),
        (
            vec!["plot", "spectrum", "--preset", "nope", "-o", o],
            "nope",
        ),
        (vec!["plot", "spectrum", "-o", o], "--preset"),
        (
            vec![
                "plot",
                "spectrum",
                "--preset",
                "feki2017-case1",
                "--floor-db",
                "5",
                "-o",
                o,
            ],
            "--floor-db",
        ),
        (
            vec![
                "plot",
                "spectrum",
                "--preset",
                "feki2017-case1",
                "-o",
                "/nonexistent-dir/f.svg",
            ],
            "does not exist",
        ),
        (
            vec![
                "plot",
                "spectrum",
                "--dataset",
                "/nonexistent-dir",
                "--job",
                "0",
                "-o",
                o,
            ],
            "nonexistent-dir",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "nope",
                "--y",
                "input_speed_hz",
                "--line",
                "1,0,0",
                "-o",
                o,
            ],
            "input_speed_hz",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "input_speed_hz",
                "--y",
                "input_speed_hz",
                "--line",
                "1,0",
                "-o",
                o,
            ],
            "--line",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "input_speed_hz",
                "--y",
                "input_speed_hz",
                "--line",
                "1,0,0",
                "--stage",
                "3",
                "-o",
                o,
            ],
            "--stage 3",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "input_speed_hz",
                "--y",
                "input_speed_hz",
                "--line",
                "1,0,0",
                "--where",
                "input_speed_hz=99",
                "-o",
                o,
            ],
            "--where",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "input_speed_hz",
                "--y",
                "input_speed_hz",
                "--line",
                "9,0,0",
                "-o",
                o,
            ],
            "outside the output range",
        ),
        (
            vec![
                "plot",
                "map",
                "--dataset",
                ds,
                "--x",
                "input_speed_hz",
                "--y",
                "input_speed_hz",
                "--line",
                "1,0,0",
                "--model",
                "lumped",
                "-o",
                o,
            ],
            "--model lumped",
        ),
    ];
    for (args, want) in cases {
        let r = gearsweep(&args);
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: '{e}' should name '{want}'");
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(!e.contains("panicked"));
        assert!(!out.exists(), "{args:?} wrote a figure");
    }
}

#[test]
fn a_stage_zoom_draws_that_stage_s_harmonic_and_sidebands_only() {
    let d = fresh_dir("plot", "zoom");
    let out = d.join("s1.svg");
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case2",
        "--stage",
        "1",
        "--db",
        "--labels",
        "100",
        "-o",
        out.to_str().unwrap(),
    ]);
    let design = common::design("feki2017-case2", &["assembly=\"ignore\""]);
    let lines = Model::new(&design, &default_range()).spectrum(false);
    // Stage 1, k = 1, at or above -80 dB of the strongest of them.
    let chosen: Vec<Line> = lines
        .iter()
        .filter(|l| l.stage == 1 && l.k == 1)
        .copied()
        .collect();
    let want = visible(&chosen, 1e-4)[0];
    assert!(want > 5, "{want}");
    assert_eq!(count(&out, "polyline", STAGE1), want);
    assert_eq!(count(&out, "polyline", STAGE2), 0);
    let labels: Vec<String> = texts(&out)
        .into_iter()
        .filter(|t| t.split(',').count() == 3 && t.split(',').all(|x| x.parse::<i32>().is_ok()))
        .collect();
    assert!(!labels.is_empty());
    assert!(labels.iter().all(|t| t.starts_with("1,")), "{labels:?}");
    // A window: the lines within it, of both stages unless --stage.
    let win = d.join("win.svg");
    let (f, span) = (design.stages[0].mesh_hz, 8.0 * design.stages[0].carrier_hz);
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case2",
        "--around",
        &f.to_string(),
        "--span",
        &span.to_string(),
        "--db",
        "-o",
        win.to_str().unwrap(),
    ]);
    let inside: Vec<Line> = lines
        .iter()
        .filter(|l| (l.freq_hz - f).abs() <= span / 2.0)
        .copied()
        .collect();
    let want = visible(&inside, 1e-4);
    assert_eq!(count(&win, "polyline", STAGE1), want[0]);
    assert_eq!(count(&win, "polyline", STAGE2), want[1]);
    // An empty window is a usage error, and nothing is written.
    let empty = d.join("empty.svg");
    let o = gearsweep(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case2",
        "--around",
        "1e6",
        "--span",
        "1",
        "-o",
        empty.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!empty.exists());
}

#[test]
fn sensitivity_bars_and_box_plots_show_what_the_commands_print() {
    let d = fresh_dir("plot", "stats");
    let ds = common::dataset(
        &d,
        "sal",
        "base = \"feki2017-case1\"\ndesign = \"saltelli\"\nsamples = 32\n[gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nrange = { from = 146, to = 154 }\n\
         [[axis]]\nparam = \"stage1.spacing_deg\"\nvalues = [[0, 120, 240], [0, 118, 242]]\n",
        &[],
    );
    let out = d.join("sens.svg");
    ok(&[
        "plot",
        "sensitivity",
        "--dataset",
        ds.to_str().unwrap(),
        "--line",
        "1,1,0",
        "-o",
        out.to_str().unwrap(),
    ]);
    let t = texts(&out);
    for p in ["stage1.ring_teeth", "stage1.spacing_deg"] {
        assert!(t.iter().any(|s| s == p), "{t:?}");
    }
    // Two bars per parameter, in the S1 and ST colours.
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.matches("fill=\"#1F77B4\"").count(),
        2 + 1,
        "two S1 bars and the legend"
    );
    assert_eq!(
        text.matches("fill=\"#FF7F0E\"").count(),
        2 + 1,
        "two ST bars and the legend"
    );
    let dist = d.join("dist.svg");
    ok(&[
        "plot",
        "dist",
        "--dataset",
        ds.to_str().unwrap(),
        "--line",
        "1,1,0",
        "--by",
        "stage1.spacing_deg",
        "--db",
        "-o",
        dist.to_str().unwrap(),
    ]);
    let t = texts(&dist);
    let summary = common::stdout(&gearsweep(&[
        "summary",
        ds.to_str().unwrap(),
        "--line",
        "1,1,0",
        "--by",
        "stage1.spacing_deg",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert!(rows.len() >= 3, "{rows:?}");
    for r in rows {
        let label = format!(
            "{} = {} ({})",
            r["by"].as_str().unwrap(),
            r["value"].as_str().unwrap(),
            r["count"]
        );
        assert!(t.contains(&label), "{label} not in {t:?}");
    }
}

/// Fault lines are marked: one black triangle per drawn fault line (`r != 0`) plus its
/// legend entry, fault labels read `k,q,l,r`, and a healthy figure has no mark.
#[test]
fn a_faulty_spectrum_marks_every_fault_line() {
    let d = fresh_dir("plot", "fault");
    let out = d.join("fault.svg");
    let sets = ["stage1.fault_member=\"sun\"", "stage1.fault_depth=0.5"];
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--set",
        sets[0],
        "--set",
        sets[1],
        "--faults",
        "3",
        "--stage",
        "1",
        "--db",
        "--labels",
        "60",
        "-o",
        out.to_str().unwrap(),
    ]);
    let design = common::design("feki2017-case1", &sets);
    let range = default_range().with_faults(3).unwrap();
    let lines: Vec<Line> = Model::new(&design, &range)
        .spectrum(false)
        .into_iter()
        .filter(|l| l.stage == 1 && l.k == 1) // --stage 1: harmonic 1 and its sidebands
        .collect();
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let marked = lines
        .iter()
        .filter(|l| l.r != 0 && l.amplitude >= 1e-4 * max)
        .count();
    assert!(marked > 20, "{marked}");
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let triangles = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polygon" && n.attribute("fill") == Some("#000000"))
        .count();
    assert_eq!(triangles, marked + 1, "one per fault line and the legend's");
    let t = texts(&out);
    assert!(t.iter().any(|s| s.starts_with("fault lines")), "{t:?}");
    assert!(
        t.iter().any(|s| s.split(',').count() == 4),
        "a fault line is labelled k,q,l,r: {t:?}"
    );
    let healthy = d.join("healthy.svg");
    ok(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case1",
        "-o",
        healthy.to_str().unwrap(),
    ]);
    let h = std::fs::read_to_string(&healthy).unwrap();
    assert!(!h.contains("fault lines"));
}

/// A damaged dataset holding one job's line twice (its parts copied under a second name) is
/// refused by `plot map` and `summary` with an error naming the job, where the intact one
/// is read (one rule for "this line of this job": `store::lines`).
#[test]
fn a_line_twice_in_one_job_is_refused_by_map_and_summary() {
    let d = fresh_dir("plot", "twice");
    let data = dataset(
        &d,
        "name = \"twice\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
         [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nvalues = [1e8, 2e8]\n\
         [[axis]]\nparam = \"stage1.sun_mesh_stiffness\"\nvalues = [1e8, 2e8]\n",
    );
    let svg = d.join("map.svg");
    let map = |out: &Path| {
        gearsweep(&[
            "plot",
            "map",
            "--dataset",
            data.to_str().unwrap(),
            "--x",
            "stage1.ring_mesh_stiffness",
            "--y",
            "stage1.sun_mesh_stiffness",
            "--line",
            "1,0,0",
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let summary = || gearsweep(&["summary", data.to_str().unwrap(), "--line", "1,0,0"]);
    assert!(map(&svg).status.success());
    assert!(summary().status.success());
    for table in ["sidebands", "jobs"] {
        let dir = data.join(table);
        std::fs::copy(
            dir.join("part-00000of00001-000000.parquet"),
            dir.join("part-00000of00001-000001.parquet"),
        )
        .unwrap();
    }
    for o in [map(&d.join("damaged.svg")), summary()] {
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("has two rows of the phenomenological line"),
            "{err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    assert!(!d.join("damaged.svg").exists());
}
