//! `gearsweep spectrum`: one design's line table. Amplitudes are single-sided: dimensionless
//! for the phenomenological model (relative to the mean mesh stiffness), N for the lumped
//! model (the dynamic ring force at the sensor; docs/models/conventions.md, amplitudes).

use super::args::{GearboxArgs, RangeArgs, SpectrumArgs};
use super::{emit, CliError};
use crate::gearbox::{load, Design, FaultMember, Source};
use crate::models::ModelKind;
use crate::spectrum::{Line, OutputRange};
use crate::store::columns::amplitude_unit;

/// Loads and validates the gearbox named by the arguments; infeasible designs are refused
/// under the `require` policy, warnings go to stderr.
pub(super) fn load_design(a: &GearboxArgs) -> Result<(Design, Source), CliError> {
    let source = match (&a.preset, &a.gearbox) {
        (Some(p), _) => Source::Preset(p.clone()),
        (None, Some(f)) => Source::File(f.clone()),
        (None, None) => return Err(CliError::usage("give --preset NAME or --gearbox FILE")),
    };
    let design = load(&source, &a.sets)?;
    for w in crate::gearbox::design_warnings(&design) {
        eprintln!("gearsweep: warning: {}: {w}", source.describe());
    }
    match design.feasibility() {
        Ok(warnings) => {
            for w in warnings {
                eprintln!("gearsweep: warning: {}: {w}", source.describe());
            }
        }
        Err(e) => {
            return Err(CliError::usage(format!(
                "{}: {e} (hint: --set assembly=warn analyses it anyway)",
                source.describe()
            )))
        }
    }
    Ok((design, source))
}

pub(super) fn output_range(r: &RangeArgs) -> Result<OutputRange, CliError> {
    OutputRange::new(r.harmonics.into(), r.sidebands.into(), r.intermod.into())
        .and_then(|o| o.with_faults(r.faults.into()))
        .map_err(|e| CliError::usage(format!("--{e}")))
}

fn header(d: &Design) -> String {
    let mut s = format!(
        "# {}: input speed {:.4} Hz\n",
        if d.name.is_empty() {
            "gearbox"
        } else {
            &d.name
        },
        d.input_speed_hz
    );
    for st in &d.stages {
        s.push_str(&format!(
            "# stage {}: Zs/Zp/Zr = {}/{}/{}, N = {}, spacing [{}] deg, group {}, fc = {:.4} Hz, fp = {:.4} Hz\n",
            st.index,
            st.sun_teeth,
            st.planet_teeth,
            st.ring_teeth,
            st.planets(),
            st.spacing_deg
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            st.classification.group,
            st.carrier_hz,
            st.mesh_hz
        ));
        if let Some(f) = &st.fault {
            let z = f64::from(f.teeth);
            s.push_str(&format!(
                "# stage {} fault: {} tooth{}, depth {}, width {} mesh periods, fault frequency fm / {} = {:.4} Hz{}\n",
                st.index,
                f.member.as_str(),
                if f.member == FaultMember::Planet {
                    format!(" of planet {}", f.planet + 1)
                } else {
                    String::new()
                },
                f.depth,
                f.width,
                f.teeth,
                st.mesh_hz / z,
                if f.member == FaultMember::Ring {
                    " (= fc: its lines are the carrier sidebands, r = 0)"
                } else {
                    ""
                }
            ));
        }
    }
    s
}

/// One model's lines as `spectrum` prints them, with the comment lines of its section.
struct Section {
    model: ModelKind,
    lines: Vec<Line>,
    note: String,
}

/// `--threshold-db`: the lines within `db` dB of the strongest line of the same stage (the
/// lines are one model's), and how many were left out. A stage whose lines are all zero keeps
/// them.
fn threshold(lines: Vec<Line>, db: f64) -> (Vec<Line>, usize) {
    let factor = 10f64.powf(-db.abs() / 20.0);
    let mut top = [0.0_f64; 2];
    for l in &lines {
        let t = &mut top[usize::from(l.stage.clamp(1, 2)) - 1];
        *t = t.max(l.amplitude);
    }
    let before = lines.len();
    let kept: Vec<Line> = lines
        .into_iter()
        .filter(|l| l.amplitude >= factor * top[usize::from(l.stage.clamp(1, 2)) - 1])
        .collect();
    let left = before - kept.len();
    (kept, left)
}

/// `gearsweep spectrum`: the line table of one or both models. A table has the design's
/// header, then a section per model: a comment naming the model and its amplitude unit
/// ([`amplitude_unit`]), the lumped solver's summary, the column header, the rows and their
/// count. CSV has one header and the rows of every model asked for (the `model` column tells
/// them apart), no comments.
pub(super) fn run(a: &SpectrumArgs) -> Result<(), CliError> {
    if let Some(db) = a.threshold_db {
        if !db.is_finite() {
            return Err(CliError::usage(format!(
                "--threshold-db {db}: give a level in dB, e.g. 60 (rows more than 60 dB below the strongest line of their model and stage are omitted)"
            )));
        }
    }
    let (design, _) = load_design(&a.gearbox)?;
    let range = output_range(&a.range)?;
    if a.model.includes(ModelKind::Phenomenological) {
        if let Some(why) = crate::sensor::route::phenomenological_refusal(&design) {
            return Err(CliError::usage(why));
        }
    }
    let mut sections = Vec::new();
    if a.model.includes(ModelKind::Phenomenological) {
        sections.push(Section {
            model: ModelKind::Phenomenological,
            lines: crate::phenomenological::fixed::route(&design, &range, a.all)
                .map_err(CliError::usage)?,
            note: String::new(),
        });
    }
    if a.model.includes(ModelKind::Lumped) {
        let o =
            crate::lumped::solve(&design, &range).map_err(|e| CliError::failure(e.to_string()))?;
        sections.push(Section {
            model: ModelKind::Lumped,
            lines: o.lines,
            note: format!(
                "# lumped by {}; every line written (phasing is the geometric factor)\n",
                o.summary
            ),
        });
    }
    let group = |l: &Line| design.stages[l.stage as usize - 1].classification.group;
    let mut text = String::new();
    if a.csv {
        text.push_str("model,stage,group,k,q,l,r,freq_hz,amplitude,phase_rad,phasing");
        {
            use crate::store::columns::sidebands::*;
            for c in [SENSOR, SENSOR_AMPLITUDE, SENSOR_PHASE_RAD, SHARED] {
                text.push(',');
                text.push_str(c.name);
            }
        }
        text.push('\n');
    } else {
        text.push_str(&header(&design));
    }
    for sec in sections {
        let model_name = sec.model.as_str();
        let (lines, left) = match a.threshold_db {
            Some(db) => threshold(sec.lines, db),
            None => (sec.lines, 0),
        };
        if a.csv {
            for l in &lines {
                text.push_str(&format!(
                    "{model_name},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    l.stage,
                    group(l),
                    l.k,
                    l.q,
                    l.l,
                    l.r,
                    l.freq_hz,
                    l.amplitude,
                    l.phase_rad,
                    l.phasing,
                    l.sensor,
                    l.sensor_amplitude,
                    l.sensor_phase_rad,
                    l.shared
                ));
            }
            continue;
        }
        let (unit, meaning) = amplitude_unit(sec.model);
        text.push_str(&format!(
            "# model {model_name}: amplitude in {unit} ({meaning})\n"
        ));
        text.push_str(&sec.note);
        {
            use crate::store::columns::sidebands::*;
            text.push_str(&format!(
                "{:>5} {:>5} {:>4} {:>5} {:>4} {:>4} {:>14} {:>13} {:>10} {:>8} {:>6} {:>16} {:>6}\n",
                STAGE.name,
                GROUP.name,
                K.name,
                Q.name,
                L.name,
                R.name,
                FREQ_HZ.name,
                AMPLITUDE.name,
                PHASE_RAD.name,
                PHASING.name,
                SENSOR.name,
                SENSOR_AMPLITUDE.name,
                SHARED.name
            ));
        }
        for l in &lines {
            text.push_str(&format!(
                "{:>5} {:>5} {:>4} {:>5} {:>4} {:>4} {:>14.6} {:>13.6e} {:>10.6} {:>8.6} {:>6} {:>16.6e} {:>6}\n",
                l.stage,
                group(l).as_str(),
                l.k,
                l.q,
                l.l,
                l.r,
                l.freq_hz,
                l.amplitude,
                l.phase_rad,
                l.phasing,
                l.sensor,
                l.sensor_amplitude,
                l.shared
            ));
        }
        match a.threshold_db {
            Some(db) => text.push_str(&format!(
                "# {} lines ({left} more than {} dB below the strongest {model_name} line of their stage omitted)\n",
                lines.len(),
                db.abs()
            )),
            None => text.push_str(&format!("# {} lines\n", lines.len())),
        }
    }
    emit(&text)
}
