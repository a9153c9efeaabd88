//! The fixed part of a sensor path routed into a job's rows (`sensor.path = "fixed"`,
//! `"window+fixed"`): the per-stage [`FixedStage`] of each sensor, and the row-by-row sum of
//! the window and the fixed rows with the sensor reading of both (docs/models/sensor.md).

use super::fixed::{Direction, FixedStage};
use crate::choice::Choice;
use crate::gearbox::{Design, SensorDirection};
use crate::spectrum::Line;

/// The fixed part of sensor `sensor`'s path per stage ([`crate::sensor::StagePath`]): its angle
/// (`stageS.sensor_angle_deg` plus `sensor.angles_deg[sensor]`) and gain
/// (`sensor.fixed_gain` times `stageS.sensor_gain`), `None` for a path without a fixed part.
/// `sensor.direction = "tangential"` is in the carrier's direction of rotation (clockwise
/// seen from `+z`), the opposite of [`Direction::Tangential`]'s sense: its gain is negated.
pub fn fixed_stages(d: &Design, sensor: usize) -> Option<Vec<FixedStage>> {
    let flip = match d.sensor.direction {
        SensorDirection::Radial => 1.0,
        SensorDirection::Tangential => -1.0,
    };
    d.stages
        .iter()
        .map(|s| {
            let p = crate::sensor::StagePath::new(s, &d.sensor, sensor);
            p.fixed_gain().map(|g| FixedStage {
                angle_rad: p.sensor_rad(),
                gain: flip * g,
            })
        })
        .collect()
}

/// The fixed path's direction of design `d` (`sensor.direction`).
pub fn fixed_direction(d: &Design) -> Direction {
    match d.sensor.direction {
        SensorDirection::Radial => Direction::Radial,
        SensorDirection::Tangential => Direction::Tangential,
    }
}

/// Routes the fixed part of `d`'s sensor path into the rows of a job: `window` are the
/// moving path's rows (every sensor's, [`LineList`](crate::spectrum::LineList) order per
/// sensor, their sensor reading filled) or `None` for `sensor.path = "fixed"`; `fixed(j,
/// stages, bin)` gives sensor `j`'s fixed rows in the same order, read by label (`bin =
/// false`: the row's own term) or by bin (`bin = true`: every term of the row's stage at its
/// frequency). A `"window+fixed"` row is the complex sum of the window row and the fixed row;
/// the sensor reading at a frequency is the window part's reading plus, per stage, the fixed
/// part's bin there.
pub fn route_fixed(
    d: &Design,
    f0: f64,
    window: Option<Vec<Line>>,
    mut fixed: impl FnMut(usize, &[FixedStage]) -> (Vec<Line>, Option<Vec<Line>>),
) -> Vec<Line> {
    use crate::spectrum::phase_of;
    use rustfft::num_complex::Complex64;
    use std::collections::HashMap;
    let index = |l: &Line| (l.sensor, (l.freq_hz / f0).round() as i64);
    let half = |a: f64, p: f64| 0.5 * Complex64::from_polar(a, p);
    let mut rows: Vec<Line> = Vec::new();
    // (sensor, index) -> the fixed part's two-sided coefficient; (sensor, index, stage) seen.
    let mut sums: HashMap<(u8, i64), Complex64> = HashMap::new();
    let mut seen: std::collections::HashSet<(u8, i64, u8)> = Default::default();
    for j in 0..d.sensors() {
        let stages = fixed_stages(d, j).unwrap_or_default();
        let (mut f, bins) = fixed(j, &stages);
        for l in &mut f {
            l.sensor = j as u8;
        }
        match bins {
            Some(bins) => {
                for mut l in bins {
                    l.sensor = j as u8;
                    let (s, x) = index(&l);
                    if seen.insert((s, x, l.stage)) {
                        *sums.entry((s, x)).or_default() += half(l.amplitude, l.phase_rad);
                    }
                }
            }
            None => {
                for l in &f {
                    *sums.entry(index(l)).or_default() += half(l.amplitude, l.phase_rad);
                }
            }
        }
        rows.extend(f);
    }
    if let Some(w) = window {
        assert_eq!(
            w.len(),
            rows.len(),
            "window and fixed rows differ in number"
        );
        let mut read: HashMap<(u8, i64), Complex64> = HashMap::new();
        for (r, w) in rows.iter_mut().zip(&w) {
            debug_assert_eq!(
                (r.sensor, r.stage, r.k, r.q, r.l),
                (w.sensor, w.stage, w.k, w.q, w.l)
            );
            read.insert(index(w), half(w.sensor_amplitude, w.sensor_phase_rad));
            let c = Complex64::from_polar(w.amplitude, w.phase_rad)
                + Complex64::from_polar(r.amplitude, r.phase_rad);
            r.amplitude = c.norm();
            r.phase_rad = phase_of(c);
            r.phasing = w.phasing;
        }
        for (key, c) in read {
            *sums.entry(key).or_default() += c;
        }
    }
    crate::spectrum::read_sensor(&mut rows, f0, |s, x| {
        sums.get(&(s, x)).copied().unwrap_or_default()
    });
    rows
}

/// Why the phenomenological model cannot read design `d`'s sensor, if it cannot: a fixed part
/// (`"fixed"`, `"window+fixed"`) with a ring tooth fault, whose fixed-path counterpart is not
/// derived (docs/models/sensor.md). One line naming `sensor.path`.
pub fn phenomenological_refusal(d: &Design) -> Option<String> {
    use crate::gearbox::FaultMember;
    let ring = d.stages.iter().position(|s| {
        s.fault
            .as_ref()
            .is_some_and(|f| f.member == FaultMember::Ring)
    });
    match ring {
        Some(s) if d.sensor.path.has_fixed() => Some(format!(
            "sensor.path = \"{}\": the phenomenological model's fixed path is not derived for a ring tooth fault (stage{}.fault); use the lumped model or a path without a fixed part",
            d.sensor.path.name(),
            s + 1
        )),
        _ => None,
    }
}

/// Why `gearsweep signal` (and `plot`) cannot synthesize design `d`'s sensor, if it cannot:
/// the fixed part's time signal is not routed into the signals yet. One line naming
/// `sensor.path`.
pub fn signal_refusal(d: &Design) -> Option<String> {
    d.sensor.path.has_fixed().then(|| {
        format!(
            "sensor.path = \"{}\": the time signal of the fixed path is not synthesized yet (its lines are: gearsweep spectrum, sweeps)",
            d.sensor.path.name()
        )
    })
}
