//! The contact-space operator of the harmonic balance on one [`Lattice`], and restarted GMRES.
//!
//! Vectors are contact-major, `x[m * points + p]`, so that both the mesh convolutions (along a
//! row for stage-1 contacts, between rows for stage-2 contacts) and the per-point products by
//! the blocks `G_p` run over contiguous memory.

use super::kernels::{
    accumulate, axpy, axpy2_real, axpy_real, dot, mul_add, mul_by, mul_into, norm,
};
use super::lattice::Lattice;
use super::{HbError, HbSettings, Modal, C64, ZERO};
use crate::lumped::assembly::Assembly;
use std::cell::RefCell;
use std::f64::consts::TAU;

/// Rows and columns up to this length are convolved by a plain loop.
const SHORT: usize = 24;

/// Points per block when forming `G`: the modes' inverses of a block stay in cache.
const CHUNK: usize = 64;

/// `x -> x + G Gamma x` on one lattice.
pub(super) struct Operator {
    /// The lattice.
    pub lattice: Lattice,
    /// Contacts.
    pub r: usize,
    /// Points.
    pub np: usize,
    /// `(a, b)`, `a <= b`: the entries of the symmetric blocks.
    pairs: Vec<(usize, usize)>,
    /// `G_ab` at every point: `g[pair * np + p]`.
    g: Vec<C64>,
    /// The contacts of each axis (`k`: stage-1 contacts, `l`: stage 2).
    contacts: [Vec<usize>; 2],
    /// Per contact: `k_mean c_h` for `h = 1..=H` (real, even in `h`).
    coef: Vec<Vec<f64>>,
    /// Per contact: `e^{j 2 pi n lag}` for `n = -N..=N` (`N` the lattice's largest order
    /// along the contact's axis), at `[n + N]`.
    rot: Vec<Vec<C64>>,
    /// The points column by column (`k` ascending, `l` ascending within a column), with each
    /// point's row index: stage-2 contacts are convolved along these.
    gather: Vec<(usize, usize)>,
    /// Per column: its first entry in `gather` and `L_k`.
    columns: Vec<(usize, usize)>,
    /// Mean stiffness per contact.
    k_mean: Vec<f64>,
    /// Two buffers of `np` values the convolutions reuse on every product.
    scratch: RefCell<[Vec<C64>; 2]>,
}

impl Operator {
    /// The operator on `lattice`; the blocks of the points `previous` has are copied from it
    /// (a block depends on its point's frequency only).
    pub(super) fn new(
        asm: &Assembly,
        modal: &Modal,
        base_hz: [f64; 2],
        lattice: &Lattice,
        previous: Option<&Operator>,
    ) -> Self {
        let r = asm.contacts.len();
        let np = lattice.points();
        let nm = modal.w.len();
        let pairs: Vec<(usize, usize)> = (0..r).flat_map(|a| (a..r).map(move |b| (a, b))).collect();
        // pm[pair * nm + i] = a_i,a a_i,b.
        let mut pm = vec![0.0; pairs.len() * nm];
        for (pi, &(a, b)) in pairs.iter().enumerate() {
            for i in 0..nm {
                pm[pi * nm + i] = modal.a[i * r + a] * modal.a[i * r + b];
            }
        }
        let mut g = vec![ZERO; pairs.len() * np];
        // G(-w) = conj(G(w)) (A is real): the points up to the middle, then the mirror.
        let half = np / 2 + 1;
        // The points whose blocks must be formed (the rest are copied), with their frequencies.
        let mut todo: Vec<(usize, f64)> = Vec::with_capacity(half);
        for (k, l, p) in lattice.iter().take(half) {
            match previous.and_then(|o| o.lattice.index(k, l).map(|q| (o, q))) {
                Some((o, q)) => {
                    for pi in 0..pairs.len() {
                        g[pi * np + p] = o.g[pi * o.np + q];
                    }
                }
                None => todo.push((p, TAU * (k as f64 * base_hz[0] + l as f64 * base_hz[1]))),
            }
        }
        let mut inv_re = vec![0.0; nm * CHUNK];
        let mut inv_im = vec![0.0; nm * CHUNK];
        let mut acc_re = [0.0; CHUNK];
        let mut acc_im = [0.0; CHUNK];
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
            for pi in 0..pairs.len() {
                acc_re[..n].fill(0.0);
                acc_im[..n].fill(0.0);
                let row = &pm[pi * nm..(pi + 1) * nm];
                for (i, &s) in row.iter().enumerate() {
                    if s == 0.0 {
                        continue;
                    }
                    accumulate(
                        s,
                        &inv_re[i * CHUNK..i * CHUNK + n],
                        &inv_im[i * CHUNK..i * CHUNK + n],
                        &mut acc_re[..n],
                        &mut acc_im[..n],
                    );
                }
                for j in 0..n {
                    g[pi * np + chunk[j].0] = C64::new(acc_re[j], acc_im[j]);
                }
            }
        }
        for pi in 0..pairs.len() {
            let v = &mut g[pi * np..(pi + 1) * np];
            for p in half..np {
                v[p] = v[np - 1 - p].conj();
            }
        }
        let mut contacts: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let mut coef = vec![Vec::new(); r];
        let mut rot = vec![Vec::new(); r];
        for axis in 0..2 {
            contacts[axis] = (0..r)
                .filter(|&m| (asm.contacts[m].stage == 0) == (axis == 0))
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
                    .map(|n| C64::from_polar(1.0, TAU * (n as f64 * c.lag).rem_euclid(1.0)))
                    .collect();
            }
        }
        let big_k = lattice.k_max() as i64;
        let big_l = lattice.l_max() as i64;
        let mut gather = Vec::with_capacity(np);
        let mut columns = Vec::with_capacity(2 * big_k as usize + 1);
        for k in -big_k..=big_k {
            let lk = lattice.column(k).unwrap_or(0);
            columns.push((gather.len(), lk));
            for l in -(lk as i64)..=lk as i64 {
                if let Some(p) = lattice.index(k, l) {
                    gather.push((p, (l + big_l) as usize));
                }
            }
        }
        Operator {
            scratch: RefCell::new([vec![ZERO; np], vec![ZERO; np]]),
            gather,
            columns,
            lattice: lattice.clone(),
            r,
            np,
            pairs,
            g,
            contacts,
            coef,
            rot,
            k_mean: asm.contacts.iter().map(|c| c.k_mean).collect(),
        }
    }

    /// Whether every block is finite.
    pub(super) fn finite(&self) -> bool {
        self.g.iter().all(|z| z.is_finite())
    }

    /// `gx = Gamma x`: the fluctuating contact forces (shifts along `k` within a row for
    /// stage-1 contacts, between rows for stage-2 contacts).
    ///
    /// `gamma_m,h = k_mean c_h e^{-j 2 pi h lag}` with real, even `c_h`: with `u_n = x_n
    /// e^{j 2 pi n lag}`, `sum_h gamma_h x_(n-h) = e^{-j 2 pi n lag} sum_h k_mean c_h u_(n-h)`,
    /// so the convolution itself runs with real coefficients.
    pub(super) fn fluctuation(&self, x: &[C64], gx: &mut [C64]) {
        let (np, lat) = (self.np, &self.lattice);
        gx.fill(ZERO);
        let mut scratch = self.scratch.borrow_mut();
        let [v, acc] = &mut *scratch;
        let big_k = lat.k_max();
        for &m in &self.contacts[0] {
            let (coef, rot) = (&self.coef[m], &self.rot[m]);
            for i in 0..lat.rows() {
                let (_, start, kh) = lat.row(i);
                let n = 2 * kh + 1;
                let base = m * np + start;
                let ro = &rot[big_k - kh..big_k + kh + 1];
                let u = &mut v[..n];
                mul_into(&x[base..base + n], ro, u);
                let dst = &mut gx[base..base + n];
                convolve(coef, u, dst);
                mul_by(ro, dst, true);
            }
        }
        // Stage-2 contacts: the same along each column, gathered into contiguous memory.
        for &m in &self.contacts[1] {
            let (coef, rot) = (&self.coef[m], &self.rot[m]);
            let xs = &x[m * np..(m + 1) * np];
            for (vi, &(p, i)) in v.iter_mut().zip(&self.gather) {
                *vi = xs[p] * rot[i];
            }
            acc.fill(ZERO);
            for &(c0, lk) in &self.columns {
                let n = 2 * lk + 1;
                convolve(coef, &v[c0..c0 + n], &mut acc[c0..c0 + n]);
            }
            let dst = &mut gx[m * np..(m + 1) * np];
            for (ai, &(p, i)) in acc.iter().zip(&self.gather) {
                dst[p] = ai * rot[i].conj();
            }
        }
    }

    /// `y = x + G Gamma x` (`gx`: scratch).
    pub(super) fn apply(&self, x: &[C64], y: &mut [C64], gx: &mut [C64]) {
        let np = self.np;
        self.fluctuation(x, gx);
        y.copy_from_slice(x);
        for (pi, &(a, b)) in self.pairs.iter().enumerate() {
            let g = &self.g[pi * np..(pi + 1) * np];
            mul_add(g, &gx[b * np..(b + 1) * np], &mut y[a * np..(a + 1) * np]);
            if a != b {
                mul_add(g, &gx[a * np..(a + 1) * np], &mut y[b * np..(b + 1) * np]);
            }
        }
    }

    /// The dynamic contact forces `k_mean e + Gamma (b + e)` for the dynamic part `e` and the
    /// static part `b` of the deflections (the static force `k_mean b` left out).
    pub(super) fn dynamic_forces(&self, e: &[C64], b: &[C64]) -> Vec<C64> {
        let np = self.np;
        let total: Vec<C64> = e.iter().zip(b).map(|(e, b)| e + b).collect();
        let mut f = vec![ZERO; e.len()];
        self.fluctuation(&total, &mut f);
        for m in 0..self.r {
            let k = self.k_mean[m];
            for (fi, ei) in f[m * np..(m + 1) * np]
                .iter_mut()
                .zip(&e[m * np..(m + 1) * np])
            {
                *fi += k * ei;
            }
        }
        f
    }
}

/// `dst[j] += sum_(s >= 1) c_s (u[j - s] + u[j + s])` over the `u` that exist (`c_s =
/// coef[s - 1]`).
fn convolve(coef: &[f64], u: &[C64], dst: &mut [C64]) {
    let n = u.len();
    if n <= SHORT {
        // Short rows and columns (most of a plus): a plain loop, no kernel calls.
        for j in 0..n {
            let mut acc = ZERO;
            for (h, &c) in coef.iter().enumerate().take(n - 1) {
                let s = h + 1;
                let mut pair = ZERO;
                if j >= s {
                    pair += u[j - s];
                }
                if j + s < n {
                    pair += u[j + s];
                }
                acc += c * pair;
            }
            dst[j] += acc;
        }
        return;
    }
    for (h, &c) in coef.iter().enumerate().take(n.saturating_sub(1)) {
        let s = h + 1;
        if n > 2 * s {
            // Both neighbours in the middle, one at each end.
            axpy2_real(c, &u[..n - 2 * s], &u[2 * s..], &mut dst[s..n - s]);
            axpy_real(c, &u[n - 2 * s..n - s], &mut dst[n - s..]);
            axpy_real(c, &u[s..2 * s], &mut dst[..s]);
        } else {
            axpy_real(c, &u[..n - s], &mut dst[s..]);
            axpy_real(c, &u[s..], &mut dst[..n - s]);
        }
    }
}

/// Restarted GMRES on `op x = b` from `x`; returns (iterations, relative residual).
pub(super) fn gmres(
    op: &Operator,
    b: &[C64],
    x: &mut [C64],
    s: &HbSettings,
) -> Result<(usize, f64), HbError> {
    let n = b.len();
    let bn = norm(b);
    if bn == 0.0 {
        x.fill(ZERO);
        return Ok((0, 0.0));
    }
    let m = s.restart.max(2);
    let mut work = vec![ZERO; n];
    let mut ax = vec![ZERO; n];
    let mut its = 0;
    // The Krylov basis, kept allocated across restarts.
    let mut v: Vec<Vec<C64>> = vec![vec![ZERO; n]];
    loop {
        op.apply(x, &mut ax, &mut work);
        for ((r, b), a) in v[0].iter_mut().zip(b).zip(&ax) {
            *r = b - a;
        }
        let beta = norm(&v[0]);
        if !beta.is_finite() {
            return Err(HbError::NonFinite);
        }
        let rel = beta / bn;
        if rel <= s.gmres_tol {
            return Ok((its, rel));
        }
        if its >= s.max_iterations {
            return Err(HbError::NotConverged {
                iterations: its,
                residual: rel,
            });
        }
        v[0].iter_mut().for_each(|z| *z /= beta);
        let mut h = vec![vec![ZERO; m]; m + 1]; // h[row][col]
        let mut cs = vec![ZERO; m];
        let mut sn = vec![ZERO; m];
        let mut g = vec![ZERO; m + 1];
        g[0] = C64::new(beta, 0.0);
        let mut j = 0;
        while j < m && its < s.max_iterations {
            if v.len() <= j + 1 {
                v.push(vec![ZERO; n]);
            }
            let (head, tail) = v.split_at_mut(j + 1);
            let w = &mut tail[0];
            op.apply(&head[j], w, &mut work);
            for i in 0..=j {
                let hij = dot(&head[i], w);
                h[i][j] = hij;
                axpy(-hij, &head[i], w);
            }
            let hn = norm(w);
            h[j + 1][j] = C64::new(hn, 0.0);
            // Apply the previous rotations, then make a new one.
            for i in 0..j {
                let t = cs[i].conj() * h[i][j] + sn[i].conj() * h[i + 1][j];
                h[i + 1][j] = -sn[i] * h[i][j] + cs[i] * h[i + 1][j];
                h[i][j] = t;
            }
            let (a, bb) = (h[j][j], h[j + 1][j]);
            let den = (a.norm_sqr() + bb.norm_sqr()).sqrt();
            if den == 0.0 || !den.is_finite() {
                return Err(HbError::NonFinite);
            }
            cs[j] = a / den;
            sn[j] = bb / den;
            h[j][j] = C64::new(den, 0.0);
            h[j + 1][j] = ZERO;
            g[j + 1] = -sn[j] * g[j];
            g[j] = cs[j].conj() * g[j];
            its += 1;
            j += 1;
            if g[j].norm() / bn <= 0.1 * s.gmres_tol || hn == 0.0 {
                break;
            }
            w.iter_mut().for_each(|z| *z /= hn);
        }
        // Back substitution.
        let mut y = vec![ZERO; j];
        for i in (0..j).rev() {
            let mut t = g[i];
            for k in i + 1..j {
                t -= h[i][k] * y[k];
            }
            y[i] = t / h[i][i];
        }
        for (i, yi) in y.iter().enumerate() {
            axpy(*yi, &v[i], x);
        }
    }
}
