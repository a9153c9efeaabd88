//! The contacts of a stage with a tooth fault on the harmonic-balance lattice.
//!
//! A faulty stage's axis counts orders of `fm / Z` (`Z` the faulty member's teeth: the period
//! of the dip train, [`crate::lumped::assembly::ContactFault`]), not of `fm`: lattice order `n =
//! k Z + r` is mesh harmonic `k` with fault order `r`. Every contact of that stage is
//! convolved along the axis by its coefficients on that base
//! ([`Contact::coefficient_on`](crate::lumped::assembly::Contact::coefficient_on)):
//!
//! - a healthy contact by its mesh harmonics `h` at `n = +-h Z` (a sparse convolution, `2 H`
//!   taps);
//! - a faulty contact by every order: its stiffness `k_mean w(fm t - lag) (1 - depth
//!   dip(fm t - centre))` has complex coefficients that are not even in `n` (the dip sits
//!   where it sits on the waveform) and a mean that is not `k_mean` (the dip lowers it; the
//!   difference is convolved at `n = 0`, the mean system keeps `k_mean`). On each lattice
//!   line the convolution is exact: short lines directly, long ones by an FFT of the line
//!   padded so the linear convolution does not wrap (the coefficients reach `|n| <= 2 K` for
//!   a line of half-width `K`, so nothing is truncated but the lattice itself).
//!
//! The lattice lines are read whole (the mirrored points conjugated) and only the kept
//! points written, as in [`super::operator`].

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::complex::{C64, ZERO};
use super::lattice::Lattice;
use crate::lumped::assembly::Assembly;
use rustfft::{Fft, FftPlanner};
use std::cell::RefCell;
use std::collections::HashMap;
use std::f64::consts::TAU;
use std::sync::Arc;

/// Lines up to this length are convolved directly.
const DIRECT: usize = 96;

/// A forward and an inverse FFT of one size.
type FftPair = (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>);

/// One contact of a refined axis.
struct RefinedContact {
    /// The contact.
    m: usize,
    /// Its axis (0: `k`, 1: `l`).
    axis: usize,
    /// Healthy: `(n, gamma_n)` at `n = +-h Z`.
    taps: Vec<(i64, C64)>,
    /// Faulty: `gamma_n - k_mean delta_n0` for `n = -2N..=2N` at `[n + 2N]`.
    dense: Vec<C64>,
    /// Faulty: per long line half-width `K`, the FFT of its coefficients `|n| <= 2 K`
    /// placed at `[n + 2 K]` in `M` zeros.
    spectra: HashMap<usize, Vec<C64>>,
}

/// A lattice line: its half-width `K` and its points for own orders `-K..=K`.
struct Line {
    half: usize,
    points: Vec<usize>,
}

/// The refined-axis contacts of an operator.
pub(super) struct Refined {
    contacts: Vec<RefinedContact>,
    /// Lattice lines with at least one kept point, per axis.
    lines: [Vec<Line>; 2],
    /// `N` per axis: the lattice's largest order along it.
    extent: [usize; 2],
    /// FFTs by size: forward, inverse.
    ffts: HashMap<usize, FftPair>,
    /// Scratch: the line, its result and the FFT buffer.
    scratch: RefCell<(Vec<C64>, Vec<C64>, Vec<C64>)>,
}

/// The FFT size of a line of half-width `K`: the linear convolution of `2 K + 1` values with
/// `4 K + 1` coefficients, `6 K + 1` long, does not wrap.
fn fft_size(half: usize) -> usize {
    (6 * half + 2).next_power_of_two()
}

impl Refined {
    /// The contacts of the refined axes (`z[axis] > 1`: orders of `fm / z`) on `lattice`;
    /// `None` when no axis is refined.
    pub(super) fn new(asm: &Assembly, lattice: &Lattice, z: [u32; 2]) -> Option<Refined> {
        if z.iter().all(|&v| v <= 1) {
            return None;
        }
        let np = lattice.points();
        let nh = np / 2 + 1;
        let extent = [lattice.k_max(), lattice.l_max()];
        let mut lines: [Vec<Line>; 2] = [Vec::new(), Vec::new()];
        for i in 0..lattice.rows() {
            let (_, start, kh) = lattice.row(i);
            if start < nh {
                lines[0].push(Line {
                    half: kh,
                    points: (start..start + 2 * kh + 1).collect(),
                });
            }
        }
        for k in -(extent[0] as i64)..=extent[0] as i64 {
            let Some(lk) = lattice.column(k) else {
                continue;
            };
            let lk = lk as i64;
            let points: Vec<usize> = (-lk..=lk)
                .map(|l| lattice.index(k, l).expect("a column holds |l| <= L_k"))
                .collect();
            if points.iter().any(|&p| p < nh) {
                lines[1].push(Line {
                    half: lk as usize,
                    points,
                });
            }
        }
        let mut planner = FftPlanner::new();
        let mut ffts = HashMap::new();
        let mut contacts = Vec::new();
        for (m, c) in asm.contacts.iter().enumerate() {
            let axis = usize::from(c.stage != 0);
            let za = z[axis];
            if za <= 1 {
                continue;
            }
            let big_n = extent[axis] as i64;
            let mut rc = RefinedContact {
                m,
                axis,
                taps: Vec::new(),
                dense: Vec::new(),
                spectra: HashMap::new(),
            };
            if c.fault.is_none() {
                let zi = i64::from(za);
                for h in 1..=c.waveform.harmonics() as i64 {
                    if h * zi > 2 * big_n {
                        break;
                    }
                    for s in [h, -h] {
                        let ph = -TAU * (s as f64 * c.lag).rem_euclid(1.0);
                        let g = C64::from_polar(c.k_mean * c.waveform.coefficient(s), ph);
                        rc.taps.push((s * zi, g));
                    }
                }
            } else {
                rc.dense = (-2 * big_n..=2 * big_n)
                    .map(|n| {
                        let g = c.coefficient_on(za, n).unwrap_or(ZERO) * c.k_mean;
                        if n == 0 {
                            g - C64::new(c.k_mean, 0.0)
                        } else {
                            g
                        }
                    })
                    .collect();
                let halves: std::collections::BTreeSet<usize> = lines[axis]
                    .iter()
                    .map(|l| l.half)
                    .filter(|&h| 2 * h + 1 > DIRECT)
                    .collect();
                for half in halves {
                    let size = fft_size(half);
                    let (fwd, _) = ffts.entry(size).or_insert_with(|| {
                        (
                            planner.plan_fft_forward(size),
                            planner.plan_fft_inverse(size),
                        )
                    });
                    let mut spec = vec![ZERO; size];
                    let (h, bn) = (half as i64, big_n);
                    for n in -2 * h..=2 * h {
                        spec[(n + 2 * h) as usize] = rc.dense[(n + 2 * bn) as usize];
                    }
                    fwd.process(&mut spec);
                    rc.spectra.insert(half, spec);
                }
            }
            contacts.push(rc);
        }
        let longest = lines
            .iter()
            .flatten()
            .map(|l| l.points.len())
            .max()
            .unwrap_or(1);
        let biggest = ffts.keys().copied().max().unwrap_or(0);
        Some(Refined {
            contacts,
            lines,
            extent,
            ffts,
            scratch: RefCell::new((
                vec![ZERO; longest],
                vec![ZERO; longest],
                vec![ZERO; biggest],
            )),
        })
    }

    /// Whether contact `m` is convolved here (and not by the operator's own loops).
    pub(super) fn has(&self, m: usize) -> bool {
        self.contacts.iter().any(|c| c.m == m)
    }

    /// Adds these contacts' `Gamma x` to `gx` on the kept points (`nh` of `np`).
    pub(super) fn add_fluctuation(&self, x: &[C64], gx: &mut [C64], np: usize) {
        let nh = np / 2 + 1;
        let mut scratch = self.scratch.borrow_mut();
        let (u, y, buf) = &mut *scratch;
        for c in &self.contacts {
            let xs = &x[c.m * nh..(c.m + 1) * nh];
            let big_n = self.extent[c.axis] as i64;
            for line in &self.lines[c.axis] {
                let n = line.points.len();
                let h = line.half as i64;
                let (u, y) = (&mut u[..n], &mut y[..n]);
                for (uj, &p) in u.iter_mut().zip(&line.points) {
                    *uj = if p < nh { xs[p] } else { xs[np - 1 - p].conj() };
                }
                if u.iter().all(|v| *v == ZERO) {
                    continue;
                }
                y.fill(ZERO);
                if !c.taps.is_empty() {
                    for &(s, g) in &c.taps {
                        // y_j += g u_(j - s)
                        let s = s as isize;
                        for j in 0..n as isize {
                            let i = j - s;
                            if i >= 0 && i < n as isize {
                                y[j as usize] += g * u[i as usize];
                            }
                        }
                    }
                } else if n <= DIRECT {
                    for j in 0..n {
                        let mut acc = ZERO;
                        for i in 0..n {
                            acc += c.dense[(j as i64 - i as i64 + 2 * big_n) as usize] * u[i];
                        }
                        y[j] = acc;
                    }
                } else {
                    let size = fft_size(line.half);
                    let (fwd, inv) = &self.ffts[&size];
                    let spec = &c.spectra[&line.half];
                    let b = &mut buf[..size];
                    b.fill(ZERO);
                    b[..n].copy_from_slice(u);
                    fwd.process(b);
                    for (bi, si) in b.iter_mut().zip(spec) {
                        *bi *= si;
                    }
                    inv.process(b);
                    let scale = 1.0 / size as f64;
                    for j in 0..n {
                        // Output order k = j - K sits at k + 3 K = j + 2 K.
                        y[j] = b[j + 2 * h as usize] * scale;
                    }
                }
                let dst = &mut gx[c.m * nh..(c.m + 1) * nh];
                for (yj, &p) in y.iter().zip(&line.points) {
                    if p < nh {
                        dst[p] += *yj;
                    }
                }
            }
        }
    }
}
