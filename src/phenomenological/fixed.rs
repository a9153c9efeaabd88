//! The phenomenological model's fixed path: each planet's mesh vibration seen through the
//! quasi-static rigid ring ([`QuasiStaticRing`], docs/models/sensor.md) instead of the moving
//! window. The model has no ring dynamics, so this is the ring's quasi-static deflection at a
//! sensor on the housing, in the model's own unit (a fraction of the mean mesh stiffness,
//! times the gain's unit `cos(beta_b) / k_r` of force to radial deflection): not an
//! acceleration. Its lines are the window path's with the window coefficient `alpha_q`
//! replaced by the gain's `a_q`: `q = +-1` only (radial), `q = 0, +-1` (tangential).

use super::model::Model;
use crate::gearbox::Design;
use crate::sensor::fixed::{Direction, FixedStage, QuasiStaticRing};
use crate::sensor::StagePath;
use crate::spectrum::{Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;

/// The fixed path's lines of the phenomenological model (every line of [`LineList::new`], in
/// its order; zero for `|q| > 1`), each stage read at `stages[S - 1]` (its angle and gain) in
/// `direction`. `None` for a design with a ring tooth fault: the fault reshapes the window
/// path's coefficients, and the fixed path's reshaping is not derived.
pub fn fixed_lines(
    d: &Design,
    range: &OutputRange,
    model: &Model,
    stages: &[FixedStage],
    direction: Direction,
) -> Option<Vec<Line>> {
    use crate::gearbox::FaultMember;
    if d.stages.iter().any(|s| {
        s.fault
            .as_ref()
            .is_some_and(|f| f.member == FaultMember::Ring)
    }) {
        return None;
    }
    let list = LineList::new(d, range);
    let f0 = list.grid().base_hz;
    let gains: Vec<QuasiStaticRing> = d
        .stages
        .iter()
        .map(|s| QuasiStaticRing::of(s, direction))
        .collect();
    let mut lines = Vec::with_capacity(range.line_count(d.stages.len()));
    list.for_each(true, |t| {
        let si = t.stage as usize - 1;
        let s = &d.stages[si];
        let c = if t.q.abs() <= 1 {
            // The window term is alpha_q e^{-j q theta_1} times the rest: swap the factor.
            let window = model.term(t.stage, t.k, t.q, t.l, t.r);
            let alpha = StagePath::of(d, si).alpha(t.q);
            let turn = Complex64::from_polar(
                1.0,
                -(t.q as f64) * (stages[si].angle_rad - s.sensor_angle_rad),
            );
            if alpha == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                window / alpha * gains[si].alpha(t.q) * turn * stages[si].gain
            }
        } else {
            Complex64::new(0.0, 0.0)
        };
        lines.push(t.line(c, f0));
    });
    Some(lines)
}

/// The phenomenological rows of design `d` whatever its sensor path (`sensor.path`): the
/// window or cosine rows ([`Model::spectrum`]) without a fixed part; with one, per sensor the
/// fixed rows ([`fixed_lines`]) for `"fixed"`, the window rows plus the fixed rows (row by
/// row, complex) for `"window+fixed"`, the sensor reading the window part's plus the fixed
/// rows' sum by frequency (complete: the fixed path has orders `|q| <= 1` only). Without
/// `keep_cancelled` the rows exactly zero are left out. `Err` (naming `sensor.path`) for a
/// fixed part with a ring tooth fault ([`crate::sensor::route::phenomenological_refusal`]).
pub fn route(d: &Design, range: &OutputRange, keep_cancelled: bool) -> Result<Vec<Line>, String> {
    use crate::gearbox::SensorPathKind;
    if !d.sensor.path.has_fixed() {
        return Ok(Model::new(d, range).spectrum(keep_cancelled));
    }
    if let Some(why) = crate::sensor::route::phenomenological_refusal(d) {
        return Err(why);
    }
    // The fixed lines swap the window factor of sensor 0 at the stage's own angle, gain 1.
    let mut base = d.clone();
    base.sensor.path = SensorPathKind::Window;
    base.sensor.angles_deg = vec![0.0];
    for s in &mut base.stages {
        s.sensor_gain = 1.0;
    }
    let model = Model::new(&base, range);
    let window = d
        .sensor
        .path
        .has_moving()
        .then(|| Model::new(d, range).spectrum(true));
    let f0 = LineList::new(d, range).grid().base_hz;
    let direction = crate::sensor::route::fixed_direction(d);
    let mut rows = crate::sensor::route::route_fixed(d, f0, window, |_, stages| {
        let rows = fixed_lines(&base, range, &model, stages, direction)
            .expect("no ring fault (refused above)");
        (rows, None)
    });
    if !keep_cancelled {
        rows.retain(|l| l.amplitude != 0.0);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::HelicalMesh;
    use rustfft::FftPlanner;
    use std::f64::consts::TAU;

    /// One stage (case 1's stage 1, group C spacing with unequal loads and a sensor angle):
    /// the FFT over one carrier period of the time signal `sum_i W_i g(u_i(t)) v(t - tau_i)`,
    /// synthesised from the mesh waveform's harmonics and the gain's closed form, equals the
    /// lines to 1e-12 of the strongest; with case 1's equal planets only Parker's lines are
    /// left (radial: none, `150 = 0 mod 3`; tangential: `q = 0`), the rest below 1e-12.
    #[test]
    fn the_lines_are_the_fft_of_the_quasi_static_signal() {
        let range = OutputRange::default();
        for (sets, equal) in [
            (
                vec![
                    "stage1.sun_teeth=30",
                    "stage1.planet_teeth=60",
                    "stage1.spacing_deg=[0, 108, 240]",
                    "stage1.load_share=[1.0, 0.8, 1.3]",
                    "stage1.sensor_angle_deg=25",
                ],
                false,
            ),
            (vec![], true),
        ] {
            let mut gb = crate::gearbox::preset("feki2017-case1").unwrap();
            gb.stage2 = None;
            let o: Vec<crate::gearbox::Override> =
                sets.iter().map(|s| s.parse().unwrap()).collect();
            crate::gearbox::overrides::apply(&mut gb, &o).unwrap();
            let d = gb.validate().unwrap();
            let s = &d.stages[0];
            let model = Model::new(&d, &range);
            let at = [FixedStage {
                angle_rad: s.sensor_angle_rad + 0.3,
                gain: 1.7,
            }];
            let mesh = HelicalMesh {
                profile: s.profile_contact_ratio,
                overlap: s.overlap_ratio,
            };
            let zr = i64::from(s.ring_teeth);
            let m = 4096;
            let fft = FftPlanner::new().plan_fft_forward(m);
            for direction in [Direction::Radial, Direction::Tangential] {
                let lines = fixed_lines(&d, &range, &model, &at, direction).unwrap();
                let g = QuasiStaticRing::of(s, direction);
                let mut x: Vec<Complex64> = (0..m)
                    .map(|n| {
                        let turns = n as f64 / m as f64; // carrier turns, t = turns / fc
                        let mut acc = 0.0;
                        for (i, psi) in s.spacing_deg.iter().enumerate() {
                            let u = turns - at[0].angle_rad / TAU - psi / 360.0;
                            let mut v = 0.0;
                            for k in 1..=range.harmonics as i64 {
                                let ph = TAU
                                    * (k as f64 * zr as f64 * turns
                                        - k as f64 * zr as f64 * psi / 360.0);
                                v += 2.0 * mesh.harmonic(k) * ph.cos();
                            }
                            acc += s.load_share[i] * g.value(u) * v;
                        }
                        Complex64::new(at[0].gain * acc, 0.0)
                    })
                    .collect();
                fft.process(&mut x);
                let top = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
                let mut worst = 0.0f64;
                let mut other = 0.0f64;
                for l in &lines {
                    let idx = (l.freq_hz / s.carrier_hz).round() as usize;
                    let c = 2.0 * x[idx] / m as f64;
                    worst = worst.max((c - Complex64::from_polar(l.amplitude, l.phase_rad)).norm());
                    let parker = match direction {
                        Direction::Radial => l.q.abs() == 1,
                        Direction::Tangential => l.q.abs() <= 1,
                    } && (i64::from(l.k) * zr + i64::from(l.q)).rem_euclid(3) == 0;
                    if !parker {
                        other = other.max(l.amplitude);
                    }
                }
                eprintln!("{sets:?} {direction:?}: FFT vs lines {worst:.1e}, top {top:.3e}, others {other:.1e}");
                // (case 1's radial lines are all rounding: measured against the window's scale.)
                assert!(
                    worst < 1e-12 * top.max(1e-2),
                    "{direction:?}: {worst:e} of {top:e}"
                );
                if equal {
                    // Case 1 radial has no line at all: measure against the tangential scale.
                    assert!(other < 1e-12, "{direction:?}: {other:e}");
                }
            }
        }
    }
}
