//! The fixed transfer path from a harmonic-balance steady state: the ring bodies' motion on
//! the lattice, carried into the inertial frame ([`crate::lumped::fixed`]), as lines
//! ([`fixed_lines`]) and as a time signal ([`fixed_signal`]).
//!
//! ## The ring's motion on the lattice
//! The solve keeps the contact deflections `d_m,kl` and the dynamic contact forces `f_m,kl`
//! (total minus the static force at the mean stiffness `k_m b_m`, `b` the static deflections
//! at `(0, 0)`). The fluctuating forces `g_m = Gamma d` (the balance's coupling term) are
//! `g_m,kl = f_m,kl + k_m (b_m delta_00 - d_m,kl)`, and the DOFs follow from the modal form of
//! the balance, `Q_kl = sum_i phi_i (phi_i . F delta_00 - sum_m a_im g_m,kl) / D_i(w_kl)`,
//! `D_i(w) = w_i^2 - w^2 + j w c_i`, read only at the rings' `u, v, rho_z`. The rigid rotation
//! is left out, as in the solve: the ring is held by its bearing and does not move in it.
//!
//! ## Lines
//! A lattice term `(k, l)` of stage `S`'s ring lands on the inertial frequencies `k fm1 +
//! l fm2 + q fcS`, `q = -1, 0, +1` ([`crate::lumped::fixed::inertial_terms`]). By
//! [`Reading::Label`] the line `(S, k, q, l)` of [`LineList::lumped`] takes the one term of its
//! label (stage 1: lattice `(k, l)`; stage 2: `(l, k)`, `l` the stage-1 order), zero for
//! `|q| > 1`; by [`Reading::Bin`] every term of that stage's ring at the line's frequency (as
//! the FFT of a record reads it). The lines are those of the window path, in its order, so
//! the two can be added row by row. Amplitude unit: m/s^2 (times [`FixedStage::gain`]).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::complex::{C64, ZERO};
use super::config::Reading;
use super::steady::SteadyState;
use crate::gearbox::Design;
use crate::lumped::fixed::{acceleration, inertial_terms, Direction, FixedStage};
use crate::spectrum::{Line, LineList, OutputRange};
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Per stage, the ring's carrier-frame coefficients `[u, v, rho_z]` at every lattice point
/// (the whole lattice, `[stage][dof][point]`), made once per steady state.
fn ring_motion(st: &SteadyState) -> &[[Vec<C64>; 3]] {
    st.ring_motion.get_or_init(|| make_ring_motion(st))
}

fn make_ring_motion(st: &SteadyState) -> Vec<[Vec<C64>; 3]> {
    let sol = &st.solution;
    let rm = &st.ring_modes;
    let lat = &sol.lattice;
    let np = lat.points();
    let r = sol.r;
    let nm = rm.w.len();
    let ns = rm.stages;
    // Static deflections b_m at (0, 0).
    let b: Vec<f64> = (0..r)
        .map(|m| {
            (0..nm)
                .map(|i| rm.f[i] * rm.a[i * r + m] / (rm.w[i] * rm.w[i]))
                .sum()
        })
        .collect();
    let mut out: Vec<[Vec<C64>; 3]> = (0..ns)
        .map(|_| [vec![ZERO; np], vec![ZERO; np], vec![ZERO; np]])
        .collect();
    let mut g = vec![ZERO; r];
    for (k, l, p) in lat.iter() {
        let centre = k == 0 && l == 0;
        for m in 0..r {
            let d = sol.d[m * np + p];
            let stat = if centre { b[m] } else { 0.0 };
            g[m] = sol.f[m * np + p] + rm.k_mean[m] * (C64::new(stat, 0.0) - d);
        }
        let w = TAU * (k as f64 * st.base_hz[0] + l as f64 * st.base_hz[1]);
        for i in 0..nm {
            let mut y = if centre { C64::new(rm.f[i], 0.0) } else { ZERO };
            for m in 0..r {
                y -= rm.a[i * r + m] * g[m];
            }
            let di = C64::new(rm.w[i] * rm.w[i] - w * w, w * rm.c[i]);
            let y = y / di;
            for s in 0..ns {
                for dof in 0..3 {
                    out[s][dof][p] += rm.shape[i * 3 * ns + 3 * s + dof] * y;
                }
            }
        }
    }
    out
}

/// The inertial acceleration terms of every stage's ring at its sensor: per stage, `(point,
/// q, index, coefficient)` with `index` the frequency in units of the line grid's `f0` and
/// the coefficient in m/s^2 (times the stage's gain).
fn acceleration_terms(
    d: &Design,
    st: &SteadyState,
    stages: &[FixedStage],
    direction: Direction,
) -> Vec<Vec<(usize, i64, i64, C64)>> {
    let grid = crate::spectrum::FrequencyGrid::with_faults(d);
    let f0 = grid.base_hz;
    let z = st.outcome.fault_teeth;
    let units_m = [
        i64::from(d.stages[0].ring_teeth) * grid.p / i64::from(z[0].max(1)),
        d.stages
            .get(1)
            .map_or(0, |s| i64::from(s.ring_teeth) * grid.r)
            / i64::from(z[1].max(1)),
    ];
    let units_c = [grid.p, grid.r];
    let motion = ring_motion(st);
    motion
        .iter()
        .enumerate()
        .map(|(s, m)| {
            let sensor = stages[s];
            let mut out = Vec::with_capacity(3 * m[0].len());
            for (k, l, p) in st.solution.lattice.iter() {
                let at = k * units_m[0] + l * units_m[1];
                for (q, c) in inertial_terms(m[0][p], m[1][p], m[2][p], sensor.angle_rad, direction)
                {
                    let index = at + q * units_c[s];
                    let a = acceleration(c, index as f64 * f0) * sensor.gain;
                    out.push((p, q, index, a));
                }
            }
            out
        })
        .collect()
}

/// The fixed path's lines of a steady state: the acceleration (m/s^2, times each stage's
/// [`FixedStage::gain`]) of stage `S`'s ring at its sensor `stages[S - 1]`, in `direction`, on
/// every line of [`LineList::lumped`] (the window path's rows, in its order). Read by label on
/// a healthy lattice (the harmonic balance's default), by bin on one refined for a tooth
/// fault ([`fixed_lines_by`]).
pub fn fixed_lines(
    d: &Design,
    range: &OutputRange,
    st: &SteadyState,
    stages: &[FixedStage],
    direction: Direction,
) -> Vec<Line> {
    fixed_lines_by(d, range, st, stages, direction, Reading::Label)
}

/// [`fixed_lines`] read by `reading` (a lattice refined for a tooth fault is read by bin
/// whatever `reading` says, as the window path's lines are).
pub fn fixed_lines_by(
    d: &Design,
    range: &OutputRange,
    st: &SteadyState,
    stages: &[FixedStage],
    direction: Direction,
    reading: Reading,
) -> Vec<Line> {
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let terms = acceleration_terms(d, st, stages, direction);
    let lat = &st.solution.lattice;
    let label = reading == Reading::Label && st.outcome.fault_teeth == [1, 1];
    let mut lines = Vec::with_capacity(range.lumped_line_count(d.stages.len()));
    if label {
        // (stage, point, q + 1) -> coefficient.
        let np = lat.points();
        let mut by_label = vec![ZERO; terms.len() * np * 3];
        for (s, ts) in terms.iter().enumerate() {
            for &(p, q, _, a) in ts {
                by_label[(s * np + p) * 3 + (q + 1) as usize] = a;
            }
        }
        list.for_each(true, |t| {
            let s = t.stage as usize - 1;
            let (k, l) = if s == 0 { (t.k, t.l) } else { (t.l, t.k) };
            let c = match lat.index(k, l) {
                Some(p) if t.q.abs() <= 1 && t.r == 0 => {
                    by_label[(s * np + p) * 3 + (t.q + 1) as usize]
                }
                _ => ZERO,
            };
            lines.push(t.line(c, f0));
        });
    } else {
        let bins: Vec<HashMap<i64, C64>> = terms
            .iter()
            .map(|ts| {
                let mut m: HashMap<i64, C64> = HashMap::new();
                for &(_, _, index, a) in ts {
                    *m.entry(index).or_insert(ZERO) += a;
                }
                m
            })
            .collect();
        list.for_each(true, |t| {
            let s = t.stage as usize - 1;
            let c = bins[s].get(&t.index).copied().unwrap_or(ZERO);
            lines.push(t.line(c, f0));
        });
    }
    lines
}

/// The fixed path's time signal of a steady state at `t_n = n / rate_hz`, `n = 0..count`: the
/// sum over stages of each ring's acceleration at its sensor (m/s^2, times each stage's
/// [`FixedStage::gain`]), every lattice term included (the static ring offset too, which
/// whirls at the carrier frequency when the planets' net force does not vanish). Its FFT over
/// one period `1 / f0` is [`fixed_lines_by`] with [`Reading::Bin`].
pub fn fixed_signal(
    d: &Design,
    st: &SteadyState,
    stages: &[FixedStage],
    direction: Direction,
    rate_hz: f64,
    count: usize,
) -> Vec<f64> {
    let lat = &st.solution.lattice;
    let (kmax, lmax) = (lat.k_max() as i64, lat.l_max() as i64);
    let terms = acceleration_terms(d, st, stages, direction);
    // Per stage and point, the coefficients at q = -1, 0, +1 (the carrier phasor applied per
    // sample).
    let np = lat.points();
    let coef: Vec<Vec<[C64; 3]>> = terms
        .iter()
        .map(|ts| {
            let mut v = vec![[ZERO; 3]; np];
            for &(p, q, _, a) in ts {
                v[p][(q + 1) as usize] = a;
            }
            v
        })
        .collect();
    let points: Vec<(i64, i64, usize)> = lat.iter().collect();
    let fm = st.base_hz;
    let fc: Vec<f64> = d.stages.iter().map(|s| s.carrier_hz).collect();
    let mut z1 = vec![ZERO; (2 * kmax + 1) as usize];
    let mut z2 = vec![ZERO; (2 * lmax + 1) as usize];
    let powers = |z: C64, out: &mut [C64], n: i64| {
        out[n as usize] = C64::new(1.0, 0.0);
        for j in 1..=n as usize {
            out[n as usize + j] = out[n as usize + j - 1] * z;
            out[n as usize - j] = out[n as usize + j].conj();
        }
    };
    (0..count)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let turns = |f: f64| {
                let u = f * t;
                TAU * (u - u.floor())
            };
            powers(C64::from_polar(1.0, turns(fm[0])), &mut z1, kmax);
            powers(C64::from_polar(1.0, turns(fm[1])), &mut z2, lmax);
            let mut acc = 0.0;
            for (s, cs) in coef.iter().enumerate() {
                let e = C64::from_polar(1.0, turns(fc[s]));
                let (em, ep) = (e.conj(), e);
                for &(k, l, p) in &points {
                    let [a, b, c] = cs[p];
                    let x = a * em + b + c * ep;
                    let z = z1[(k + kmax) as usize] * z2[(l + lmax) as usize];
                    acc += x.re * z.re - x.im * z.im;
                }
            }
            acc
        })
        .collect()
}
