//! The contact-space operator of the harmonic balance on one [`Lattice`] (solved by
//! [`super::gmres`]).
//!
//! The system is real in time, so its coefficients are Hermitian: `x(-k, -l) = conj x(k, l)`.
//! The operator therefore keeps the first half of the lattice only (the points `p < nh`,
//! `nh = points / 2 + 1`, the centre `(0, 0)` last and real; the mirror of point `p` is
//! `points - 1 - p`), and GMRES runs over the reals with the inner product of the whole
//! lattice ([`Operator::dot`]): half the work and memory of the complex problem, same answer.
//!
//! Vectors are contact-major, `x[m * nh + p]`, so that both the mesh convolutions (along a
//! row for stage-1 contacts, between rows for stage-2 contacts) and the per-point products by
//! the blocks `G_p` run over contiguous memory.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::complex::{C64, ZERO};
use super::kernels::{
    axpy_dot_f64, axpy_norm2_f64, block_at, block_len, block_product, convolve_padded,
    convolve_rows, dot_f64, gram, mul_by, mul_into, reals, reals_mut,
};
use super::lattice::Lattice;
use super::pool;
use super::refined::Refined;
use super::state::Modal;
use crate::lumped::assembly::Assembly;
use std::cell::RefCell;
use std::f64::consts::TAU;

/// Rows and columns up to this length are convolved by a plain loop.
const SHORT: usize = 24;

/// Points per block when forming `G`: the modes' inverses of a block stay in cache.
const CHUNK: usize = 64;

/// `x.rem_euclid(1.0)` without the slow `fmod` call, number for number: `x - floor(x)` is the
/// one rounding of the same exact value, and a whole `x` keeps its sign on the zero (`-0.0`
/// for a negative one, as `rem_euclid` gives).
fn turns(x: f64) -> f64 {
    let t = x - x.floor();
    if t == 0.0 {
        0.0f64.copysign(x)
    } else {
        t
    }
}

/// `x -> x + G Gamma x` on one lattice.
pub(super) struct Operator {
    /// The lattice.
    pub lattice: Lattice,
    /// Contacts.
    pub r: usize,
    /// Points of the lattice.
    pub np: usize,
    /// Points kept, `np / 2 + 1` (the centre `(0, 0)` is point `nh - 1`).
    pub nh: usize,
    /// The pair of every `(a, b)`: `index[a r + b]`.
    index: Vec<usize>,
    /// `G_ab` at every kept point, two points at a time: `g[block_at(npairs, pair, p)]`.
    g: Vec<C64>,
    /// The contacts of each axis (`k`: stage-1 contacts, `l`: stage 2).
    contacts: [Vec<usize>; 2],
    /// Per contact: `k_mean c_h` for `h = 1..=H` (real, even in `h`).
    coef: Vec<Vec<f64>>,
    /// Per contact: `e^{j 2 pi n lag}` for `n = -N..=N` (`N` the lattice's largest order
    /// along the contact's axis), at `[n + N]`.
    rot: Vec<Vec<C64>>,
    /// The points of the columns `k <= 0`, along which stage-2 contacts are convolved, in
    /// blocks: the short columns of one length side by side, row by row (`l` ascending, then
    /// `k` ascending within a row), so that one convolution along `l` serves them all with
    /// long contiguous rows (a plus's columns `|k| > T`); a long column alone (`l`
    /// ascending), convolved in registers. Per point: the kept point that holds it (itself, or its mirror, then
    /// conjugated), its row index `l + L`, and what the convolution's result at the point
    /// writes ([`Write`]).
    gather: Vec<(usize, usize, Write)>,
    /// Per block: its first entry in `gather`, its rows `2 L_k + 1` and its columns (1 for a
    /// column-major long column).
    blocks: Vec<(usize, usize, usize)>,
    /// Mean stiffness per contact.
    k_mean: Vec<f64>,
    /// Two buffers of `np` values the convolutions reuse on every product (a column or the
    /// whole row `l = 0`, mirrors included).
    scratch: RefCell<[Vec<C64>; 3]>,
    /// The contacts of a refined axis (a stage with a tooth fault), convolved apart.
    refined: Option<Refined>,
}

/// Where the convolution of a gathered point goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Write {
    /// The point is kept: written there.
    Direct,
    /// The point's mirror is kept and no other column writes it: written there, conjugated.
    Mirror,
    /// The mirror is kept and written by this column's own kept point (column `k = 0`).
    Skip,
}

impl Drop for Operator {
    fn drop(&mut self) {
        pool::give(std::mem::take(&mut self.g));
        for v in std::mem::take(&mut *self.scratch.borrow_mut()) {
            pool::give(v);
        }
    }
}

impl Operator {
    /// The operator on `lattice`; the blocks of the points `previous` has are copied from it
    /// (a block depends on its point's frequency only). An axis with `z[axis] > 1` counts
    /// orders of `fm / z` (a stage with a tooth fault, `base_hz` already divided): its
    /// contacts are convolved by [`Refined`].
    pub(super) fn new(
        asm: &Assembly,
        modal: &Modal,
        base_hz: [f64; 2],
        z: [u32; 2],
        lattice: &Lattice,
        previous: Option<&Operator>,
    ) -> Self {
        let refined = Refined::new(asm, lattice, z);
        let r = asm.contacts.len();
        let np = lattice.points();
        let nh = np / 2 + 1;
        let nm = modal.w.len();
        let pairs: Vec<(usize, usize)> = (0..r).flat_map(|a| (a..r).map(move |b| (a, b))).collect();
        // pm[pair * nm + i] = a_i,a a_i,b.
        let mut pm = vec![0.0; pairs.len() * nm];
        for (pi, &(a, b)) in pairs.iter().enumerate() {
            for i in 0..nm {
                pm[pi * nm + i] = modal.a[i * r + a] * modal.a[i * r + b];
            }
        }
        // Every kept point's blocks are copied or formed below.
        let npairs = pairs.len();
        let mut g = pool::take_dirty(block_len(npairs, nh));
        if nh % 2 == 1 {
            // The second point of the last pair does not exist: zero, not stale.
            for pi in 0..npairs {
                g[block_at(npairs, pi, nh)] = ZERO;
            }
        }
        // The points whose blocks must be formed (the rest are copied: a kept point of this
        // lattice is a kept point of any lattice that has it), with their frequencies.
        let mut todo: Vec<(usize, f64)> = Vec::with_capacity(nh);
        for (k, l, p) in lattice.iter().take(nh) {
            match previous.and_then(|o| o.lattice.index(k, l).map(|q| (o, q))) {
                Some((o, q)) => {
                    for pi in 0..pairs.len() {
                        g[block_at(npairs, pi, p)] = o.g[block_at(npairs, pi, q)];
                    }
                }
                None => todo.push((p, TAU * (k as f64 * base_hz[0] + l as f64 * base_hz[1]))),
            }
        }
        let mut inv_re = vec![0.0; nm * CHUNK];
        let mut inv_im = vec![0.0; nm * CHUNK];
        let mut out_re = vec![0.0; pairs.len() * CHUNK];
        let mut out_im = vec![0.0; pairs.len() * CHUNK];
        for chunk in todo.chunks(CHUNK) {
            let n = chunk.len();
            for i in 0..nm {
                let (wi, ci) = (modal.w[i], modal.c[i]);
                for j in 0..n {
                    let w = chunk[j].1;
                    let (re, im) = (wi * wi - w * w, w * ci);
                    let d = re * re + im * im;
                    inv_re[i * CHUNK + j] = re / d;
                    inv_im[i * CHUNK + j] = -im / d;
                }
            }
            gram(
                &pm,
                nm,
                &inv_re,
                &inv_im,
                CHUNK,
                n,
                &mut out_re,
                &mut out_im,
            );
            for pi in 0..pairs.len() {
                for j in 0..n {
                    let o = pi * CHUNK + j;
                    g[block_at(npairs, pi, chunk[j].0)] = C64::new(out_re[o], out_im[o]);
                }
            }
        }
        let mut contacts: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let mut coef = vec![Vec::new(); r];
        let mut rot = vec![Vec::new(); r];
        for axis in 0..2 {
            contacts[axis] = (0..r)
                .filter(|&m| (asm.contacts[m].stage == 0) == (axis == 0))
                .filter(|&m| !refined.as_ref().is_some_and(|rf| rf.has(m)))
                .collect();
            let big_n = if axis == 0 {
                lattice.k_max()
            } else {
                lattice.l_max()
            } as i64;
            for &m in &contacts[axis] {
                let c = &asm.contacts[m];
                coef[m] = (1..=c.waveform.harmonics() as i64)
                    .map(|h| c.k_mean * c.waveform.coefficient(h))
                    .collect();
                rot[m] = (-big_n..=big_n)
                    .map(|n| C64::from_polar(1.0, TAU * turns(n as f64 * c.lag)))
                    .collect();
            }
        }
        let big_k = lattice.k_max() as i64;
        let big_l = lattice.l_max() as i64;
        let mut gather = Vec::with_capacity(np / 2 + lattice.l_max() + 1);
        // Columns k <= 0 by length L_k (ascending k within a length).
        let mut by_length: Vec<(usize, Vec<i64>)> = Vec::new();
        for k in -big_k..=0 {
            let lk = lattice.column(k).unwrap_or(0);
            match by_length.iter_mut().find(|(l, _)| *l == lk) {
                Some((_, ks)) => ks.push(k),
                None => by_length.push((lk, vec![k])),
            }
        }
        // A gathered point: the kept point holding (k, l), its row index, what it writes.
        let point = |k: i64, l: i64| {
            let p = lattice
                .index(k, l)
                .expect("a column holds its rows |l| <= L_k");
            let ri = (l + big_l) as usize;
            if p < nh {
                (p, ri, Write::Direct)
            } else {
                let w = if k == 0 { Write::Skip } else { Write::Mirror };
                (np - 1 - p, ri, w)
            }
        };
        let mut blocks = Vec::with_capacity(by_length.len());
        for (lk, ks) in &by_length {
            let (rows, ls) = (2 * lk + 1, -(*lk as i64)..=*lk as i64);
            if rows <= SHORT {
                // Short columns side by side: one convolution along l serves them all.
                blocks.push((gather.len(), rows, ks.len()));
                for l in ls {
                    gather.extend(ks.iter().map(|&k| point(k, l)));
                }
            } else {
                // Long columns one by one, each summed in registers.
                for &k in ks {
                    blocks.push((gather.len(), rows, 1));
                    gather.extend(ls.clone().map(|l| point(k, l)));
                }
            }
        }
        let longest_coef = coef.iter().map(Vec::len).max().unwrap_or(0);
        let longest = blocks.iter().map(|&(_, n, _)| n).max().unwrap_or(1);
        let scratch_len = (2 * lattice.half_width(0).unwrap_or(0) + 1)
            .max(gather.len())
            .max(longest);
        let mut index = vec![0; r * r];
        for (pi, &(a, b)) in pairs.iter().enumerate() {
            index[a * r + b] = pi;
            index[b * r + a] = pi;
        }
        Operator {
            index,
            scratch: RefCell::new([
                pool::take(scratch_len),
                pool::take(scratch_len),
                pool::take(scratch_len + 2 * longest_coef),
            ]),
            nh,
            gather,
            blocks,
            lattice: lattice.clone(),
            r,
            np,
            g,
            contacts,
            coef,
            rot,
            k_mean: asm.contacts.iter().map(|c| c.k_mean).collect(),
            refined,
        }
    }

    /// Whether every block is finite.
    pub(super) fn finite(&self) -> bool {
        self.g.iter().all(|z| z.is_finite())
    }

    /// The length of the vectors the operator works on (`contacts * nh`).
    pub(super) fn len(&self) -> usize {
        self.r * self.nh
    }

    /// `gx = Gamma x`: the fluctuating contact forces (shifts along `k` within a row for
    /// stage-1 contacts, between rows for stage-2 contacts), on the kept points.
    ///
    /// `gamma_m,h = k_mean c_h e^{-j 2 pi h lag}` with real, even `c_h`: with `u_n = x_n
    /// e^{j 2 pi n lag}`, `sum_h gamma_h x_(n-h) = e^{-j 2 pi n lag} sum_h k_mean c_h u_(n-h)`,
    /// so the convolution itself runs with real coefficients.
    ///
    /// Rows `l < 0` are kept whole; row `l = 0` is completed from its mirror half, convolved
    /// and its kept half written back. Stage-2 contacts run down the columns `k <= 0`
    /// (gathered in blocks of one length, convolved a block at a time), completed from
    /// mirrors; a column's result at a mirrored point is the conjugate of the result at the
    /// kept point of column `-k`, which is written so.
    pub(super) fn fluctuation(&self, x: &[C64], gx: &mut [C64]) {
        self.fluctuation_of(x, gx, false)
    }

    /// [`Operator::fluctuation`]; with `sparse`, rows and column blocks of `x` that are zero
    /// are skipped (their result is zero: the same numbers, less work for a sparse `x`).
    fn fluctuation_of(&self, x: &[C64], gx: &mut [C64], sparse: bool) {
        let zero = |z: &[C64]| sparse && z.iter().all(|c| *c == ZERO);
        let (nh, lat) = (self.nh, &self.lattice);
        gx.fill(ZERO);
        let mut scratch = self.scratch.borrow_mut();
        let [v, acc, pad] = &mut *scratch;
        let big_k = lat.k_max();
        let big_l = lat.l_max();
        for &m in &self.contacts[0] {
            let (coef, rot) = (&self.coef[m], &self.rot[m]);
            for i in 0..=big_l {
                let (_, start, kh) = lat.row(i);
                let n = 2 * kh + 1;
                let base = m * nh + start;
                let ro = &rot[big_k - kh..big_k + kh + 1];
                let u = &mut v[..n];
                // Row l = 0 keeps its half k <= 0.
                if zero(&x[base..base + if i < big_l { n } else { kh + 1 }]) {
                    continue;
                }
                if i < big_l {
                    mul_into(&x[base..base + n], ro, u);
                    let dst = &mut gx[base..base + n];
                    convolve(coef, u, dst, pad);
                    mul_by(ro, dst, true);
                } else {
                    // Row l = 0: k <= 0 kept (k = j - kh), k > 0 the conjugates of k < 0.
                    for j in 0..n {
                        let xj = if j <= kh {
                            x[base + j]
                        } else {
                            x[base + n - 1 - j].conj()
                        };
                        u[j] = xj * ro[j];
                    }
                    let a = &mut acc[..n];
                    a.fill(ZERO);
                    convolve(coef, u, a, pad);
                    for j in 0..=kh {
                        gx[base + j] = a[j] * ro[j].conj();
                    }
                }
            }
        }
        for &m in &self.contacts[1] {
            let (coef, rot) = (&self.coef[m], &self.rot[m]);
            let xs = &x[m * nh..(m + 1) * nh];
            for (vi, &(q, ri, w)) in v.iter_mut().zip(&self.gather) {
                let xq = if w == Write::Direct {
                    xs[q]
                } else {
                    xs[q].conj()
                };
                *vi = xq * rot[ri];
            }
            let ng = self.gather.len();
            acc[..ng].fill(ZERO);
            for &(c0, rows, cols) in &self.blocks {
                let n = rows * cols;
                if zero(&v[c0..c0 + n]) {
                    continue;
                }
                if cols == 1 {
                    convolve(coef, &v[c0..c0 + n], &mut acc[c0..c0 + n], pad);
                } else {
                    convolve_rows(
                        coef,
                        reals(&v[c0..c0 + n]),
                        reals_mut(&mut acc[c0..c0 + n]),
                        2 * cols,
                    );
                }
            }
            let dst = &mut gx[m * nh..(m + 1) * nh];
            for (ai, &(q, ri, w)) in acc.iter().zip(&self.gather) {
                match w {
                    Write::Direct => dst[q] = ai * rot[ri].conj(),
                    Write::Mirror => dst[q] = (ai * rot[ri].conj()).conj(),
                    Write::Skip => {}
                }
            }
        }
        if let Some(rf) = &self.refined {
            rf.add_fluctuation(x, gx, self.np);
        }
        self.real_centre(gx);
    }

    /// Sets the centre's imaginary parts to zero (they are zero but for rounding).
    fn real_centre(&self, x: &mut [C64]) {
        for m in 0..self.r {
            x[m * self.nh + self.nh - 1].im = 0.0;
        }
    }

    /// `y = x + G Gamma x` (`gx`: scratch).
    pub(super) fn apply(&self, x: &[C64], y: &mut [C64], gx: &mut [C64]) {
        self.apply_of(x, y, gx, false)
    }

    /// [`Operator::apply`] for a sparse `x` (the static deflections, at the centre only):
    /// the zero rows, column blocks and point pairs are skipped, with the same result.
    pub(super) fn apply_sparse(&self, x: &[C64], y: &mut [C64], gx: &mut [C64]) {
        self.apply_of(x, y, gx, true)
    }

    fn apply_of(&self, x: &[C64], y: &mut [C64], gx: &mut [C64], sparse: bool) {
        let nh = self.nh;
        self.fluctuation_of(x, gx, sparse);
        block_product(&self.g, &self.index, self.r, nh, x, gx, y, sparse);
        self.real_centre(y);
    }

    /// The inner product of the whole lattice, `sum_p conj(a_p) b_p` over all `np` points,
    /// from the kept halves: `2 Re` of the kept points' sum less the real centre's term. It is
    /// real for coefficients with the mirror symmetry, so GMRES runs with real scalars.
    pub(super) fn dot(&self, a: &[C64], b: &[C64]) -> C64 {
        let half = dot_f64(reals(a), reals(b));
        C64::new(2.0 * half - self.centre_dot(a, b), 0.0)
    }

    /// `y += a x` (real `a`), then [`Operator::dot`]`(z, y)` of the updated `y`, in one pass.
    pub(super) fn axpy_dot(&self, a: f64, x: &[C64], y: &mut [C64], z: &[C64]) -> f64 {
        let half = axpy_dot_f64(a, reals(x), reals_mut(y), reals(z));
        2.0 * half - self.centre_dot(z, y)
    }

    /// `y += a x` (real `a`), then [`Operator::norm`]`(y)` of the updated `y`, in one pass.
    pub(super) fn axpy_norm(&self, a: f64, x: &[C64], y: &mut [C64]) -> f64 {
        let half = axpy_norm2_f64(a, reals(x), reals_mut(y));
        (2.0 * half - self.centre_dot(y, y)).max(0.0).sqrt()
    }

    /// The real centre's term of [`Operator::dot`].
    fn centre_dot(&self, a: &[C64], b: &[C64]) -> f64 {
        let c = self.nh - 1;
        (0..self.r)
            .map(|m| a[m * self.nh + c].re * b[m * self.nh + c].re)
            .sum()
    }

    /// `sqrt(dot(x, x))`.
    pub(super) fn norm(&self, x: &[C64]) -> f64 {
        self.dot(x, x).re.max(0.0).sqrt()
    }

    /// The whole lattice's coefficients (`x[m * np + p]`) from the kept halves.
    pub(super) fn expand(&self, x: &[C64]) -> Vec<C64> {
        let (np, nh) = (self.np, self.nh);
        let mut out = pool::take_dirty(self.r * np); // written in full below
        for m in 0..self.r {
            let (src, dst) = (&x[m * nh..(m + 1) * nh], &mut out[m * np..(m + 1) * np]);
            dst[..nh].copy_from_slice(src);
            for p in nh..np {
                dst[p] = src[np - 1 - p].conj();
            }
        }
        out
    }

    /// The dynamic contact forces `k_mean e + Gamma (b + e)` for the dynamic part `e` and the
    /// static part `b` of the deflections (the static force `k_mean b` left out), kept points.
    pub(super) fn dynamic_forces(&self, e: &[C64], b: &[C64]) -> Vec<C64> {
        let nh = self.nh;
        let mut total = pool::take(e.len());
        for ((t, e), b) in total.iter_mut().zip(e).zip(b) {
            *t = e + b;
        }
        let mut f = pool::take(e.len());
        self.fluctuation(&total, &mut f);
        pool::give(total);
        for m in 0..self.r {
            let k = self.k_mean[m];
            for (fi, ei) in f[m * nh..(m + 1) * nh]
                .iter_mut()
                .zip(&e[m * nh..(m + 1) * nh])
            {
                *fi += k * ei;
            }
        }
        f
    }
}

/// `dst[j] += sum_(s >= 1) c_s (u[j - s] + u[j + s])` over the `u` that exist (`c_s =
/// coef[s - 1]`), `pad`: scratch.
///
/// A long `u` is copied between zeros (as many as the shifts that reach inside it), so the
/// convolution ([`convolve_padded`]) runs without a branch or a bound, each output summed in
/// registers over the shifts.
fn convolve(coef: &[f64], u: &[C64], dst: &mut [C64], pad: &mut Vec<C64>) {
    let n = u.len();
    let hm = coef.len().min(n.saturating_sub(1));
    if hm == 0 {
        return;
    }
    if n <= SHORT {
        // Short rows and columns (most of a plus): plain shifted loops over the neighbours
        // that exist (padding would double their work).
        for (h, &c) in coef.iter().enumerate().take(hm) {
            let s = h + 1;
            for (d, x) in dst[s..].iter_mut().zip(&u[..n - s]) {
                d.re += c * x.re;
                d.im += c * x.im;
            }
            for (d, x) in dst[..n - s].iter_mut().zip(&u[s..]) {
                d.re += c * x.re;
                d.im += c * x.im;
            }
        }
        return;
    }
    pad.clear();
    pad.resize(hm, ZERO);
    pad.extend_from_slice(u);
    pad.resize(n + 2 * hm, ZERO);
    convolve_padded(&coef[..hm], reals(pad), reals_mut(dst));
}

#[cfg(test)]
mod tests {
    use super::super::job::{refined_plus, Setup};
    use super::super::state::gamma;
    use super::*;
    use crate::gearbox::{load, Source};

    /// `turns` is `rem_euclid(1.0)` bit for bit, signed zeros included.
    #[test]
    fn turns_is_rem_euclid_bit_for_bit() {
        let mut xs = vec![
            0.0,
            -0.0,
            3.0,
            -3.0,
            -1e-20,
            1e-20,
            2.5,
            -2.5,
            1e15 + 0.3,
            -7.0 / 3.0,
        ];
        xs.extend((-400..400).map(|n| n as f64 * 0.123_456_789));
        xs.extend((-50..50).map(|n| n as f64 * -21.0 * 120.0 / 360.0));
        for x in xs {
            assert_eq!(turns(x).to_bits(), x.rem_euclid(1.0).to_bits(), "{x:e}");
        }
    }

    /// A vector on the whole lattice with the mirror symmetry (`x(-k,-l) = conj x(k,l)`).
    fn hermitian(lat: &Lattice, r: usize, seed: f64) -> Vec<C64> {
        let np = lat.points();
        let mut x = vec![ZERO; r * np];
        for m in 0..r {
            for (k, l, p) in lat.iter() {
                let t = seed + 0.37 * m as f64 + 0.11 * k as f64 + 0.53 * l as f64;
                let z = C64::new(t.sin() + 0.2 * (3.0 * t).cos(), (1.7 * t).cos());
                let q = np - 1 - p;
                if p < q {
                    x[m * np + p] = z;
                    x[m * np + q] = z.conj();
                } else if p == q {
                    x[m * np + p] = C64::new(z.re, 0.0);
                }
            }
        }
        x
    }

    /// The kept half of a whole-lattice vector.
    fn half(x: &[C64], r: usize, np: usize) -> Vec<C64> {
        let nh = np / 2 + 1;
        (0..r)
            .flat_map(|m| x[m * np..m * np + nh].iter().copied())
            .collect()
    }

    /// A stage with a tooth fault (its axis refined to orders of `fm / Z`): on the kept half,
    /// `Gamma x` equals its definition over the whole lattice with the contacts' coefficients
    /// on that base (`Contact::coefficient_on`, the mean `k_mean` taken off at `n = 0`), on
    /// rows long enough for the FFT path and short ones convolved directly, the stage-2
    /// contacts as before.
    #[test]
    fn the_refined_operator_matches_the_whole_lattice_definition() {
        let d = crate::gearbox::load(
            &Source::Preset("feki2017-case1".into()),
            &[
                "stage1.fault_member=\"sun\"".parse().unwrap(),
                "stage1.fault_depth=0.4".parse().unwrap(),
            ],
        )
        .unwrap();
        let setup = Setup::new(&d).unwrap();
        let asm = &setup.sys.assembly;
        let r = asm.contacts.len();
        let z = setup.z;
        assert_eq!(z, [21, 1]);
        let lat = refined_plus([6, 3, 1], z);
        assert!(lat.half_width(0).unwrap() > 96 && lat.half_width(2).unwrap() < 48);
        let op = Operator::new(asm, &setup.modal, setup.base_hz, z, &lat, None);
        let np = lat.points();
        let x = hermitian(&lat, r, 0.7);
        let mut gx = vec![ZERO; op.len()];
        op.fluctuation(&half(&x, r, np), &mut gx);
        let get = |m: usize, k: i64, l: i64| lat.index(k, l).map_or(ZERO, |p| x[m * np + p]);
        let big_k = lat.k_max() as i64;
        let mut worst: f64 = 0.0;
        for m in 0..r {
            let c = &asm.contacts[m];
            for (k, l, p) in lat.iter().take(op.nh) {
                let mut want = ZERO;
                if c.stage == 0 {
                    for n in -2 * big_k..=2 * big_k {
                        let mut g = c.coefficient_on(z[0], n).unwrap() * c.k_mean;
                        if n == 0 {
                            g -= C64::new(c.k_mean, 0.0);
                        }
                        want += g * get(m, k - n, l);
                    }
                } else {
                    let hmax = c.waveform.harmonics() as i64;
                    for h in (-hmax..=hmax).filter(|&h| h != 0) {
                        want += gamma(asm, m, h) * get(m, k, l - h);
                    }
                }
                worst = worst.max((gx[m * op.nh + p] - want).norm() / c.k_mean);
            }
        }
        assert!(worst < 1e-12, "worst {worst:e}");
    }

    /// On the kept half, `Gamma x` equals its definition summed over the whole lattice
    /// (`sum_h gamma_m,h x(k - h, l)` for stage-1 contacts, `x(k, l - h)` for stage 2, zero
    /// outside the lattice), and the inner product equals the whole lattice's.
    #[test]
    fn the_half_operator_matches_the_whole_lattice_definition() {
        let d = load(&Source::Preset("feki2017-case2".into()), &[]).unwrap();
        let setup = Setup::new(&d).unwrap();
        let asm = &setup.sys.assembly;
        let r = asm.contacts.len();
        for lat in [
            Lattice::plus(9, 7, 2),
            Lattice::rectangle(4, 3),
            Lattice::new(vec![5, 5, 1]),
        ] {
            let op = Operator::new(asm, &setup.modal, setup.base_hz, [1, 1], &lat, None);
            let np = lat.points();
            let x = hermitian(&lat, r, 0.3);
            let mut gx = vec![ZERO; op.len()];
            op.fluctuation(&half(&x, r, np), &mut gx);
            let get = |m: usize, k: i64, l: i64| lat.index(k, l).map_or(ZERO, |p| x[m * np + p]);
            let mut worst: f64 = 0.0;
            for m in 0..r {
                let hmax = asm.contacts[m].waveform.harmonics() as i64;
                for (k, l, p) in lat.iter().take(op.nh) {
                    let mut want = ZERO;
                    for h in -hmax..=hmax {
                        if h == 0 {
                            continue;
                        }
                        want += gamma(asm, m, h)
                            * if asm.contacts[m].stage == 0 {
                                get(m, k - h, l)
                            } else {
                                get(m, k, l - h)
                            };
                    }
                    let scale = asm.contacts[m].k_mean;
                    worst = worst.max((gx[m * op.nh + p] - want).norm() / scale);
                }
            }
            assert!(worst < 1e-12, "{lat:?}: worst {worst:e}");
            let y = hermitian(&lat, r, 1.9);
            let full: C64 = x.iter().zip(&y).map(|(a, b)| a.conj() * b).sum();
            let got = op.dot(&half(&x, r, np), &half(&y, r, np));
            assert!(
                (got - full).norm() < 1e-12 * full.norm().max(1.0),
                "{got} vs {full}"
            );
            assert_eq!(op.expand(&half(&x, r, np)), x);
            // The sparse product of a centre-only vector (the static deflections) equals the
            // dense one, number for number.
            let mut c = vec![ZERO; op.len()];
            for m in 0..r {
                c[m * op.nh + op.nh - 1] = C64::new(0.7 + m as f64, 0.0);
            }
            let (mut dense, mut sparse, mut w) = (
                vec![ZERO; op.len()],
                vec![ZERO; op.len()],
                vec![ZERO; op.len()],
            );
            op.apply(&c, &mut dense, &mut w);
            op.apply_sparse(&c, &mut sparse, &mut w);
            assert_eq!(dense, sparse);
            assert!(dense.iter().filter(|z| **z != ZERO).count() > r);
        }
    }
}
