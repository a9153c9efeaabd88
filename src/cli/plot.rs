//! `gearsweep plot`: `spectrum` and `map` here; `sensitivity` and `dist` in `cli::analysis`.

use super::args::parse_line;
use super::args::{
    Aggregate, GearboxArgs, PlotArgs, PlotCommand, PlotMapArgs, PlotModel, PlotSpectrumArgs,
};
use super::error::plot_error;
use super::spectrum::{load_design, output_range};
use super::CliError;
use crate::gearbox::{Design, FaultMember};
use crate::models::ModelKind;
use crate::phenomenological::Model;
use crate::plot::map_data::{map_data, Aggregate as Agg, MapQuery};
use crate::plot::spectrum::{own_line, Marker, Scale, Series, SpectrumFigure};
use crate::plot::Format;
use crate::spectrum::Line;
use crate::store::columns::jobs;
use crate::store::read::{column_names, read_table, require_dataset, Value, LINE_COLUMNS};
use crate::store::schema::Status;
use std::collections::BTreeMap;
use std::path::Path;

pub(super) fn run(a: &PlotArgs) -> Result<(), CliError> {
    match &a.what {
        PlotCommand::Spectrum(s) => spectrum(s),
        PlotCommand::Map(m) => map(m),
        PlotCommand::Sensitivity(a) => super::analysis::plot_sensitivity(a),
        PlotCommand::Dist(a) => super::analysis::plot_dist(a),
    }
}

fn store_error(e: crate::store::StoreError) -> CliError {
    CliError::usage(e.to_string())
}

fn check_floor(db: f64) -> Result<(), CliError> {
    if !(-400.0..0.0).contains(&db) {
        return Err(CliError::usage(format!(
            "--floor-db {db}: give a negative level in dB, -400 or above"
        )));
    }
    Ok(())
}

/// `k,q,l` of every stage as the subtitle.
fn describe(d: &Design) -> String {
    d.stages
        .iter()
        .map(|st| {
            format!(
                "stage {}: {}/{}/{}, N = {}, group {}",
                st.index,
                st.sun_teeth,
                st.planet_teeth,
                st.ring_teeth,
                st.planets(),
                st.classification.group
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn spectrum(a: &PlotSpectrumArgs) -> Result<(), CliError> {
    Format::of(&a.out).map_err(plot_error)?;
    check_floor(a.level.floor_db)?;
    let scale = if a.level.db {
        Scale::Db {
            floor: a.level.floor_db,
        }
    } else {
        Scale::Linear
    };
    let Drawn {
        title,
        subtitle,
        series,
        own_fault,
        stages,
    } = match (&a.dataset, a.job) {
        (Some(dir), Some(job)) => dataset_series(dir, job, a.model)?,
        _ => {
            let g = GearboxArgs {
                preset: a.preset.clone(),
                gearbox: a.gearbox.clone(),
                sets: a.sets.clone(),
            };
            let (design, source) = load_design(&g)?;
            let range = output_range(&a.range)?;
            if let Some(why) = crate::sensor::route::signal_refusal(&design) {
                return Err(CliError::usage(why));
            }
            let mut series = Vec::new();
            if a.model.includes(ModelKind::Phenomenological) {
                series.push(Series {
                    name: ModelKind::Phenomenological.as_str().into(),
                    lines: Model::new(&design, &range).spectrum(false),
                    marker: Marker::Stem,
                });
            }
            if a.model.includes(ModelKind::Lumped) {
                let o = crate::lumped::solve(&design, &range)
                    .map_err(|e| CliError::failure(format!("{}: {e}", source.describe())))?;
                series.push(Series {
                    name: ModelKind::Lumped.as_str().into(),
                    lines: o.lines,
                    marker: if series.is_empty() {
                        Marker::Stem
                    } else {
                        Marker::Circle
                    },
                });
            }
            let name = if design.name.is_empty() {
                source.describe()
            } else {
                design.name.clone()
            };
            let mut own_fault = [false; 2];
            for (o, st) in own_fault.iter_mut().zip(&design.stages) {
                *o = st
                    .fault
                    .as_ref()
                    .is_some_and(|f| f.member != FaultMember::Ring);
            }
            Drawn {
                title: format!("{name}: ring-sensor spectrum"),
                subtitle: format!(
                    "{}; input {:.4} Hz",
                    describe(&design),
                    design.input_speed_hz
                ),
                series,
                own_fault,
                stages: design.stages.len(),
            }
        }
    };
    let (series, window, note) = zoom(a, series, own_fault, stages)?;
    let fig = SpectrumFigure {
        title,
        subtitle: if note.is_empty() {
            subtitle
        } else {
            format!("{subtitle}; {note}")
        },
        series,
        scale,
        labels: a.labels,
        window,
        size: (a.size.0, a.size.1),
    };
    fig.render(&a.out).map_err(plot_error)?;
    eprintln!("gearsweep: wrote {}", a.out.display());
    Ok(())
}

/// The series kept by a zoom, the frequency window and a note for the subtitle.
type Zoomed = (Vec<Series>, Option<(f64, f64)>, String);

/// `--stage`, `--harmonic`, `--around` and `--span`: the lines kept and the frequency window
/// (with a note for the subtitle). `--stage S` alone keeps the stage's own lines of mesh
/// harmonic `--harmonic` ([`own_line`]) and windows on them.
fn zoom(
    a: &PlotSpectrumArgs,
    mut series: Vec<Series>,
    own_fault: [bool; 2],
    stages: usize,
) -> Result<Zoomed, CliError> {
    if let Some(st) = a.stage {
        if stages == 1 && st != 1 {
            return Err(CliError::usage(format!(
                "--stage {st}: the design has one stage (--stage 1)"
            )));
        }
        if !(1..=2).contains(&st) {
            return Err(CliError::usage(format!("--stage {st}: give 1 or 2")));
        }
        for s in &mut series {
            s.lines.retain(|l| l.stage == st);
        }
    }
    if let (Some(f), Some(span)) = (a.around, a.span) {
        if !(f.is_finite() && f >= 0.0) {
            return Err(CliError::usage(format!(
                "--around {f}: give a frequency in Hz, 0 or above"
            )));
        }
        if !(span.is_finite() && span > 0.0) {
            return Err(CliError::usage(format!(
                "--span {span}: give a positive width in Hz"
            )));
        }
        let (lo, hi) = ((f - span / 2.0).max(0.0), f + span / 2.0);
        for s in &mut series {
            s.lines.retain(|l| l.freq_hz >= lo && l.freq_hz <= hi);
        }
        return Ok((series, Some((lo, hi)), format!("{lo:.1} to {hi:.1} Hz")));
    }
    let Some(st) = a.stage else {
        return Ok((series, None, String::new()));
    };
    let k = a.harmonic;
    let own = own_fault[usize::from(st) - 1];
    for s in &mut series {
        s.lines.retain(|l| own_line(l, st, k, own));
    }
    let freqs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.lines.iter().filter(|l| l.amplitude > 0.0))
        .map(|l| l.freq_hz)
        .filter(|f| f.is_finite())
        .collect();
    if freqs.is_empty() {
        return Err(CliError::usage(format!(
            "--stage {st} --harmonic {k}: no line of that stage and mesh harmonic to draw"
        )));
    }
    let lo = freqs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = freqs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.06).max(hi * 1e-3).max(1e-9);
    Ok((
        series,
        Some(((lo - pad).max(0.0), hi + pad)),
        format!(
            "stage {st}, mesh harmonic k = {k} and its sidebands{}, {:.2} to {:.2} Hz",
            if st == 2 {
                " (without the stage-1 orders the lumped stage 2 carries)"
            } else {
                ""
            },
            (lo - pad).max(0.0),
            hi + pad
        ),
    ))
}

fn as_i32(v: &Value) -> i32 {
    v.as_f64().unwrap_or(0.0) as i32
}

/// The series of one job of a dataset.
fn dataset_series(dir: &Path, job: u64, model: PlotModel) -> Result<Drawn, CliError> {
    let manifest = require_dataset(dir).map_err(store_error)?;
    let names = column_names(dir, "jobs").map_err(store_error)?;
    let groups: Vec<String> = (1..=2)
        .map(|s| jobs::STAGE_GROUP.for_stage(s))
        .filter(|c| names.contains(c))
        .collect();
    let faults: Vec<String> = (1..=2)
        .map(|s| jobs::STAGE_FAULT.for_stage(s))
        .filter(|c| names.contains(c))
        .collect();
    let mut cols = vec![jobs::JOB_ID.name, jobs::STATUS.name, jobs::ERROR.name];
    cols.extend(groups.iter().map(|s| s.as_str()));
    cols.extend(faults.iter().map(|s| s.as_str()));
    let jobs =
        read_table(dir, "jobs", &cols, |r| r[0].as_u64() == Some(job)).map_err(store_error)?;
    let Some(row) = jobs.rows.first() else {
        return Err(CliError::usage(format!(
            "--job {job}: {} has no finished job {job} ({} jobs in the sweep)",
            dir.display(),
            manifest.job_count
        )));
    };
    if row[1] != Value::Str(Status::Ok.as_str().into()) {
        return Err(CliError::usage(format!(
            "--job {job}: the job is {} in {} ({}); it has no lines",
            row[1].display(),
            dir.display(),
            row[2].display()
        )));
    }
    let t = read_table(dir, "sidebands", &LINE_COLUMNS, |r| {
        r[0].as_u64() == Some(job)
    })
    .map_err(store_error)?;
    let mut by_model: BTreeMap<String, Vec<Line>> = BTreeMap::new();
    for r in &t.rows {
        by_model.entry(r[1].display()).or_default().push(
            Line {
                stage: as_i32(&r[2]) as u8,
                k: as_i32(&r[3]),
                q: as_i32(&r[4]),
                l: as_i32(&r[5]),
                r: as_i32(&r[6]),
                freq_hz: r[7].as_f64().unwrap_or(f64::NAN),
                amplitude: r[8].as_f64().unwrap_or(0.0),
                phase_rad: r[9].as_f64().unwrap_or(0.0),
                phasing: r[10].as_f64().unwrap_or(0.0),
                ..Default::default()
            }
            .alone(),
        );
    }
    let mut series = Vec::new();
    for m in ModelKind::all() {
        let name = m.as_str();
        if let (true, Some(lines)) = (model.includes(m), by_model.remove(name)) {
            let marker = if series.is_empty() {
                Marker::Stem
            } else {
                Marker::Circle
            };
            series.push(Series {
                name: name.into(),
                lines,
                marker,
            });
        }
    }
    if series.is_empty() {
        return Err(CliError::usage(format!(
            "--model: {} holds no {} lines for job {job}",
            dir.display(),
            match model {
                PlotModel::Phenomenological => ModelKind::Phenomenological.as_str(),
                PlotModel::Lumped => ModelKind::Lumped.as_str(),
                PlotModel::Both => "",
            }
        )));
    }
    let mut own_fault = [false; 2];
    for (c, v) in faults.iter().zip(&row[3 + groups.len()..]) {
        let stage = if c.starts_with("stage2") { 1 } else { 0 };
        own_fault[stage] = matches!(v, Value::Str(f)
            if f == FaultMember::Sun.as_str() || f.starts_with(FaultMember::Planet.as_str()));
    }
    let groups_text = groups
        .iter()
        .zip(&row[3..])
        .filter(|(_, v)| **v != Value::Null)
        .map(|(c, v)| format!("{} group {}", c.trim_end_matches("_group"), v.display()))
        .collect::<Vec<_>>()
        .join(", ");
    Ok(Drawn {
        title: format!("{}: job {job}", manifest.name),
        subtitle: format!("{groups_text} ({})", dir.display()),
        series,
        own_fault,
        stages: groups.len(),
    })
}

/// What a spectrum figure draws, before a zoom.
struct Drawn {
    title: String,
    subtitle: String,
    series: Vec<Series>,
    /// Per stage: it has a sun or planet tooth fault of its own (its lines `r != 0` are its
    /// own fault orders, not stage 1's carried through the shaft).
    own_fault: [bool; 2],
    /// The design's stage count (1 or 2).
    stages: usize,
}

fn map(a: &PlotMapArgs) -> Result<(), CliError> {
    Format::of(&a.out).map_err(plot_error)?;
    check_floor(a.level.floor_db)?;
    let line = parse_line(&a.line)?;
    let q = MapQuery {
        x: a.x.clone(),
        y: a.y.clone(),
        line,
        stage: a.stage,
        model: ModelKind::from(a.model).as_str().into(),
        agg: match a.agg {
            Aggregate::Mean => Agg::Mean,
            Aggregate::Max => Agg::Max,
            Aggregate::Min => Agg::Min,
        },
        filters: a.filters.clone(),
        sensor: a.value.sensor,
        value: a.value.value.into(),
    };
    let data = map_data(&a.dataset, &q).map_err(|e| CliError::usage(e.to_string()))?;
    let floor = a.level.db.then_some(a.level.floor_db);
    let fig = data.figure(&q, floor, (a.size.0, a.size.1));
    fig.render(&a.out).map_err(plot_error)?;
    eprintln!("gearsweep: wrote {}", a.out.display());
    Ok(())
}
