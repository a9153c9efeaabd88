//! `gearsweep signal`: one design's sensor time signal, with a tachometer channel, written as
//! Parquet, WAV or CSV (chosen by the file's extension).
//!
//! - The sensor channel is the phenomenological model's time-domain signal
//!   ([`crate::phenomenological::synth::sample`]): every planet's windowed mesh vibration,
//!   the intermodulation and any tooth fault's dips, sampled at `t_n = n / rate`. Its
//!   spectrum is the model's line table: over one exact period `1 / f0` (`seconds = 1 / f0`,
//!   `rate = M f0`) the FFT's bins are the lines (a test checks it).
//! - The tachometer channel is a once-per-revolution pulse of the input shaft (sun 1): 1 during
//!   the first 5% of every revolution (rising edge at `t = n / input_speed_hz`), 0 otherwise.
//! - `--noise-snr-db X` adds white Gaussian noise of variance `P / 10^(X / 10)` to the sensor
//!   channel, `P` the mean power of the written noise-free samples; `--seed` makes it
//!   reproducible (the draw of sample `n` depends on the seed, the model, the dataset job (0
//!   for a preset or file) and `n` only: `--dataset DIR --job ID` with a sweep's seed gives
//!   the numbers of that sweep's `signals` row; [`crate::signal`]).
//! - Parquet: columns `time_s`, `sensor`, `tach` (float64, ZSTD), footer keys
//!   `gearsweep.signal.rate_hz`, `.seconds`, `.design`, `.groups`, `.fault`, `.noise_snr_db`,
//!   `.seed`. WAV: 32-bit float PCM, two channels (sensor, tach), the rate an integer. CSV:
//!   `time_s,sensor,tach` with shortest round-trip floats.
//! - Several sensors (`sensor.angles_deg`): one channel per sensor, named `sensor0`,
//!   `sensor1`, ... in sensor order in place of `sensor` (Parquet and CSV columns; WAV
//!   channels in that order, the tachometer last); one sensor keeps the names above. Each
//!   sensor's noise is drawn independently.
//! - The file is written to a temporary name beside it and renamed: a failed run leaves any
//!   old file as it was.
//!
//! `--model lumped` writes the lumped model's steady-state sensor signal: the ring contacts'
//! forces of the harmonic-balance solution, summed over its whole lattice in time, through
//! each planet's window ([`crate::lumped::harmonic::SteadyState::sensor`]); its FFT over one
//! period is the harmonic balance's lines by bin. (Whatever `lumped.method` says: the steady
//! state has no transient; a tooth fault's orders are on the lattice, [`crate::lumped::harmonic`]
//! section Tooth faults.)

use super::args::{GearboxArgs, ModelArg, SignalArgs};
use super::spectrum::{load_design, output_range};
use super::CliError;
use crate::gearbox::Design;
use crate::models::ModelKind;
use crate::spectrum::OutputRange;
use std::io::Write;
use std::path::Path;

enum Format {
    Parquet,
    Wav,
    Csv,
}

pub(super) fn run(a: &SignalArgs) -> Result<(), CliError> {
    let format = match a.out.extension().and_then(|e| e.to_str()) {
        Some("parquet") => Format::Parquet,
        Some("wav") => Format::Wav,
        Some("csv") => Format::Csv,
        _ => {
            return Err(CliError::usage(format!(
                "-o {}: give a .parquet, .wav or .csv file",
                a.out.display()
            )))
        }
    };
    let count = crate::signal::sample_count(a.rate, a.seconds)
        .map_err(|e| CliError::usage(format!("--{e}")))?;
    if matches!(format, Format::Wav) && (a.rate.fract() != 0.0 || a.rate > f64::from(u32::MAX)) {
        return Err(CliError::usage(format!(
            "--rate {}: a WAV file needs a whole number of samples per second",
            a.rate
        )));
    }
    if let Some(x) = a.noise_snr_db {
        if !x.is_finite() {
            return Err(CliError::usage(format!(
                "--noise-snr-db {x}: must be a finite number of dB"
            )));
        }
    }
    let (design, range) = design_of(a)?;
    let model = match a.model {
        ModelArg::Phenomenological => ModelKind::Phenomenological,
        ModelArg::Lumped => ModelKind::Lumped,
    };
    if let Some(why) = crate::sensor::route::signal_refusal(&design) {
        return Err(CliError::usage(why));
    }
    let mut sensors = crate::signal::sensors(&design, &range, model, a.rate, count)
        .map_err(|e| CliError::failure(format!("--model {}: {e}", model.as_str())))?;
    if let Some(snr) = a.noise_snr_db {
        for (j, x) in sensors.iter_mut().enumerate() {
            crate::signal::add_noise(x, snr, a.seed, a.job.unwrap_or(0), model, j);
        }
    }
    let names = channel_names(sensors.len());
    let tach = crate::signal::tach(&design, a.rate, count);
    // A rate that does not resolve the lines: the file is written, with a warning.
    let top = crate::signal::highest_line_hz(&design, &range, model);
    if 2.0 * top > a.rate {
        eprintln!(
            "gearsweep: warning: --rate {} Hz aliases the lines above the Nyquist frequency {} Hz (the highest is at {top:.1} Hz); use --rate above {:.0} Hz",
            a.rate,
            a.rate / 2.0,
            2.0 * top
        );
    }
    let time: Vec<f64> = (0..count).map(|n| n as f64 / a.rate).collect();
    let meta = metadata(a, &design);
    write_atomic(&a.out, |file| match format {
        Format::Csv => write_csv(file, &time, &names, &sensors, &tach),
        Format::Wav => write_wav(file, a.rate as u32, &sensors, &tach),
        Format::Parquet => write_parquet(file, &time, &names, &sensors, &tach, &meta),
    })
    .map_err(|e| CliError::failure(format!("{}: {e}", a.out.display())))?;
    eprintln!(
        "gearsweep: wrote {} ({count} samples at {} Hz, {} s; {})",
        a.out.display(),
        a.rate,
        a.seconds,
        meta.iter()
            .find(|(k, _)| k == "gearsweep.signal.groups")
            .map_or("", |(_, v)| v.as_str())
    );
    Ok(())
}

/// The design and output range: a preset or gearbox file with `--set`, or a dataset's job.
fn design_of(a: &SignalArgs) -> Result<(Design, OutputRange), CliError> {
    match (&a.dataset, a.job) {
        (Some(dir), Some(job)) => {
            let m = crate::store::read::require_dataset(dir)
                .map_err(|e| CliError::usage(e.to_string()))?;
            let spec = crate::sweep::Spec::parse(Path::new(&m.spec_file), &m.spec_text)
                .map_err(|e| CliError::usage(format!("{}: its spec: {e}", dir.display())))?;
            let plan = crate::sweep::plan::Plan::new(&spec);
            if job >= plan.len() {
                return Err(CliError::usage(format!(
                    "--job {job}: {} has jobs 0 to {}",
                    dir.display(),
                    plan.len().saturating_sub(1)
                )));
            }
            let ctx = crate::sweep::job::JobContext::new(&spec, &plan);
            let d = crate::sweep::job::design(&ctx, job).map_err(|e| {
                CliError::usage(format!("--job {job}: its design cannot be built: {e}"))
            })?;
            Ok((d, spec.output.range))
        }
        _ => {
            let g = GearboxArgs {
                preset: a.preset.clone(),
                gearbox: a.gearbox.clone(),
                sets: a.sets.clone(),
            };
            let (d, _) = load_design(&g)?;
            Ok((d, output_range(&a.range)?))
        }
    }
}

/// Footer keys of a Parquet signal: what it is a signal of.
fn metadata(a: &SignalArgs, d: &Design) -> Vec<(String, String)> {
    let groups = d
        .stages
        .iter()
        .map(|s| format!("stage {}: {}", s.index, s.classification.group))
        .collect::<Vec<_>>()
        .join(", ");
    let fault = d
        .stages
        .iter()
        .filter_map(|s| {
            s.fault.as_ref().map(|f| {
                format!(
                    "stage {}: {} depth {} width {}",
                    s.index,
                    f.member.as_str(),
                    f.depth,
                    f.width
                )
            })
        })
        .collect::<Vec<_>>()
        .join(", ");
    let key = |k: &str| format!("gearsweep.signal.{k}");
    vec![
        (key("rate_hz"), a.rate.to_string()),
        (key("seconds"), a.seconds.to_string()),
        (key("design"), d.name.clone()),
        (key("groups"), groups),
        (
            key("fault"),
            if fault.is_empty() {
                crate::gearbox::FaultMember::None.as_str().into()
            } else {
                fault
            },
        ),
        (
            key("noise_snr_db"),
            a.noise_snr_db.map_or("none".into(), |x| x.to_string()),
        ),
        (key("seed"), a.seed.to_string()),
    ]
}

/// The sensor channels' names: `sensor` with one sensor, `sensor0`, `sensor1`, ... with
/// several (`sensor.angles_deg`).
fn channel_names(sensors: usize) -> Vec<String> {
    const SENSOR: &str = "sensor";
    if sensors == 1 {
        vec![SENSOR.to_string()]
    } else {
        (0..sensors).map(|j| format!("{SENSOR}{j}")).collect()
    }
}

/// Writes `path` through a temporary file beside it, renamed once complete.
fn write_atomic(
    path: &Path,
    write: impl FnOnce(std::fs::File) -> Result<(), String>,
) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let file = std::fs::File::create(&tmp).map_err(|e| format!("cannot create: {e}"))?;
    if let Err(e) = write(file) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot rename into place: {e}")
    })
}

fn write_csv(
    file: std::fs::File,
    time: &[f64],
    names: &[String],
    sensors: &[Vec<f64>],
    tach: &[f64],
) -> Result<(), String> {
    let mut w = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| e.to_string();
    writeln!(w, "time_s,{},tach", names.join(",")).map_err(io)?;
    for (n, (t, p)) in time.iter().zip(tach).enumerate() {
        write!(w, "{t}").map_err(io)?;
        for x in sensors {
            write!(w, ",{}", x[n]).map_err(io)?;
        }
        writeln!(w, ",{p}").map_err(io)?;
    }
    w.into_inner()
        .map_err(|e| e.to_string())?
        .sync_all()
        .map_err(io)
}

/// 32-bit IEEE float PCM (format tag 3), interleaved channels: the sensors in order, then
/// the tachometer.
fn write_wav(
    file: std::fs::File,
    rate: u32,
    sensors: &[Vec<f64>],
    tach: &[f64],
) -> Result<(), String> {
    let io = |e: std::io::Error| e.to_string();
    let channels = sensors.len() as u16 + 1;
    let sensor = &sensors[0];
    let bytes_per_sample: u32 = 4;
    let data_len = sensor.len() as u64 * u64::from(channels) * u64::from(bytes_per_sample);
    if data_len + 50 > u64::from(u32::MAX) {
        return Err("too long for a WAV file (4 GiB); write Parquet instead".into());
    }
    let data_len = data_len as u32;
    let mut w = std::io::BufWriter::new(file);
    let mut header = Vec::with_capacity(58);
    header.extend_from_slice(b"RIFF");
    header.extend_from_slice(&(4 + 26 + 12 + 8 + data_len).to_le_bytes());
    header.extend_from_slice(b"WAVE");
    header.extend_from_slice(b"fmt ");
    header.extend_from_slice(&18u32.to_le_bytes());
    header.extend_from_slice(&3u16.to_le_bytes()); // IEEE float
    header.extend_from_slice(&channels.to_le_bytes());
    header.extend_from_slice(&rate.to_le_bytes());
    header.extend_from_slice(&(rate * u32::from(channels) * bytes_per_sample).to_le_bytes());
    header.extend_from_slice(&(channels * bytes_per_sample as u16).to_le_bytes());
    header.extend_from_slice(&32u16.to_le_bytes());
    header.extend_from_slice(&0u16.to_le_bytes()); // no extension
    header.extend_from_slice(b"fact");
    header.extend_from_slice(&4u32.to_le_bytes());
    header.extend_from_slice(&(sensor.len() as u32).to_le_bytes());
    header.extend_from_slice(b"data");
    header.extend_from_slice(&data_len.to_le_bytes());
    w.write_all(&header).map_err(io)?;
    for (n, p) in tach.iter().enumerate() {
        for x in sensors {
            w.write_all(&(x[n] as f32).to_le_bytes()).map_err(io)?;
        }
        w.write_all(&(*p as f32).to_le_bytes()).map_err(io)?;
    }
    w.into_inner()
        .map_err(|e| e.to_string())?
        .sync_all()
        .map_err(io)
}

fn write_parquet(
    file: std::fs::File,
    time: &[f64],
    names: &[String],
    sensors: &[Vec<f64>],
    tach: &[f64],
    meta: &[(String, String)],
) -> Result<(), String> {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use parquet::arrow::ArrowWriter;
    use parquet::basic::{Compression, ZstdLevel};
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use std::sync::Arc;
    let mut fields = vec![Field::new("time_s", DataType::Float64, false)];
    fields.extend(
        names
            .iter()
            .map(|n| Field::new(n, DataType::Float64, false)),
    );
    fields.push(Field::new("tach", DataType::Float64, false));
    let schema = Arc::new(Schema::new(fields));
    let mut columns: Vec<&[f64]> = vec![time];
    columns.extend(sensors.iter().map(Vec::as_slice));
    columns.push(tach);
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(1).map_err(|e| e.to_string())?,
        ))
        .set_key_value_metadata(Some(
            meta.iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ))
        .build();
    let mut w =
        ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(|e| e.to_string())?;
    const BATCH: usize = 1 << 20;
    for start in (0..time.len()).step_by(BATCH) {
        let end = (start + BATCH).min(time.len());
        let cols: Vec<ArrayRef> = columns
            .iter()
            .map(|c| Arc::new(Float64Array::from(c[start..end].to_vec())) as ArrayRef)
            .collect();
        let batch = RecordBatch::try_new(schema.clone(), cols).map_err(|e| e.to_string())?;
        w.write(&batch).map_err(|e| e.to_string())?;
    }
    let file = w.into_inner().map_err(|e| e.to_string())?;
    file.sync_all().map_err(|e| e.to_string())
}
