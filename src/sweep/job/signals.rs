//! A job's time signals (`[output] signals`): one `signals` row per model and sensor (sensor
//! 0, 1, ... of each model in turn).

use super::context::JobContext;
use crate::gearbox::Design;
use crate::lumped::solve::Outcome;
use crate::store::schema::JobRow;
use crate::store::signals::{SignalColumns, StageLabel};
use crate::sweep::spec::ModelKind;

/// Appends job `id`'s signal of each model to `into` (sweeps with `[output] signals`),
/// labelled by the row's stages; a model without a signal gets a warning in `row` instead, as
/// does a rate that aliases the lines written (the highest at `top_hz`). The lumped model's
/// signal is taken from its `lumped` outcome when that has one (no second solve).
pub fn push(
    ctx: &JobContext<'_>,
    id: u64,
    d: &Design,
    lumped: Option<&Outcome>,
    top_hz: f64,
    row: &mut JobRow,
    into: &mut SignalColumns,
) {
    let Some(sig) = &ctx.signals else {
        return;
    };
    let labels: Vec<Option<StageLabel>> = row
        .stages
        .iter()
        .enumerate()
        .map(|(s, st)| {
            st.map(|r| StageLabel {
                row: r,
                depth: d.stages[s].fault.as_ref().map_or(0.0, |f| f.depth),
            })
        })
        .collect();
    let tach = crate::signal::tach(d, sig.rate_hz, sig.samples);
    // The rate should resolve the lines written: say so when it aliases them.
    if 2.0 * top_hz > sig.rate_hz {
        let w = format!(
            "signals at {} Hz alias the lines above {} Hz (up to {top_hz:.1} Hz)",
            sig.rate_hz,
            sig.rate_hz / 2.0
        );
        row.add_warning(w);
        ctx.aliased
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    let steady = lumped.and_then(|o| o.steady.as_ref());
    // A faulty design's signal is its Newmark record's (as its lines are).
    let series = lumped
        .and_then(|o| o.series.as_ref())
        .filter(|_| d.has_fault());
    for &m in ctx.models {
        let signal = match (m, steady, series) {
            (ModelKind::Lumped, Some(st), _) => Ok((0..d.sensors())
                .map(|j| st.sensor_of(d, j, sig.rate_hz, sig.samples))
                .collect()),
            (ModelKind::Lumped, _, Some(series)) => Ok(series
                .iter()
                .map(|s| s.sample(sig.rate_hz, sig.samples))
                .collect()),
            _ => crate::signal::sensors(d, &ctx.range, m, sig.rate_hz, sig.samples),
        };
        match signal {
            Ok(channels) => {
                for (j, mut x) in channels.into_iter().enumerate() {
                    if let Some(snr) = sig.noise_snr_db {
                        crate::signal::add_noise(&mut x, snr, sig.seed, id, m, j);
                    }
                    into.push(
                        id,
                        m,
                        j as u8,
                        sig.rate_hz,
                        sig.noise_snr_db,
                        row.params.clone(),
                        labels.clone(),
                        x,
                        tach.clone(),
                    );
                }
            }
            // No row for this model; the jobs row says why.
            Err(e) => {
                let w = format!("no {} signal: {e}", m.as_str());
                row.add_warning(w);
            }
        }
    }
}
