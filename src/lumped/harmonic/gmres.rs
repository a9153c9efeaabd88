//! Restarted GMRES over the reals on the contact-space operator ([`Operator`]): with the
//! operator's real inner product every scalar of the iteration is real, so the iterates keep
//! the mirror symmetry of the kept halves (modified Gram-Schmidt, Givens rotations).

use super::complex::{C64, ZERO};
use super::config::HbSettings;
use super::error::HbError;
use super::kernels::{axpy_f64, reals, reals_mut};
use super::operator::Operator;
use super::pool;

/// Restarted GMRES on `op x = b` from `x`; returns (iterations, relative residual).
///
/// It stops at the relative residual [`HbSettings::gmres_tol`], or, with `probe > 0`, as soon
/// as the residual is `probe` times the starting one (a correction to a warm start known to
/// that relative accuracy), whichever comes first. A full solve confirms its residual with
/// one more product; a probe returns GMRES's own estimate. A zero start takes no product.
///
/// With the operator's real inner product every scalar of the iteration is real, so the
/// iterates keep the mirror symmetry of the kept halves.
pub(super) fn gmres(
    op: &Operator,
    b: &[C64],
    x: &mut [C64],
    s: &HbSettings,
    probe: f64,
) -> Result<(usize, f64), HbError> {
    let n = b.len();
    let bn = op.norm(b);
    let mut target = s.gmres_tol;
    if bn == 0.0 {
        x.fill(ZERO);
        return Ok((0, 0.0));
    }
    let m = s.restart.max(2);
    // The iteration's vectors go back to the thread's pool at every exit.
    // Each is written in full before it is read (`apply` overwrites its output and scratch).
    let mut bufs = Bufs {
        work: pool::take_dirty(n),
        ax: pool::take_dirty(n),
        v: vec![pool::take_dirty(n)],
    };
    let Bufs { work, ax, v } = &mut bufs;
    let mut its = 0;
    // A zero start has the residual b: no product needed.
    let mut zero_start = x.iter().all(|z| *z == ZERO);
    loop {
        if zero_start {
            v[0].copy_from_slice(b);
            zero_start = false;
        } else {
            op.apply(x, ax, work);
            for ((r, b), a) in v[0].iter_mut().zip(b).zip(ax.iter()) {
                *r = b - a;
            }
        }
        let beta = op.norm(&v[0]);
        if !beta.is_finite() {
            return Err(HbError::NonFinite);
        }
        let rel = beta / bn;
        if its == 0 && probe > 0.0 {
            target = target.max(probe * rel);
        }
        if rel <= target {
            return Ok((its, rel));
        }
        if its >= s.max_iterations {
            return Err(HbError::NotConverged {
                iterations: its,
                residual: rel,
            });
        }
        let inv = 1.0 / beta;
        v[0].iter_mut().for_each(|z| *z *= inv);
        let mut h = vec![vec![ZERO; m]; m + 1]; // h[row][col]
        let mut cs = vec![ZERO; m];
        let mut sn = vec![ZERO; m];
        let mut g = vec![ZERO; m + 1];
        g[0] = C64::new(beta, 0.0);
        let mut j = 0;
        while j < m && its < s.max_iterations {
            if v.len() <= j + 1 {
                v.push(pool::take_dirty(n));
            }
            let (head, tail) = v.split_at_mut(j + 1);
            let w = &mut tail[0];
            op.apply(&head[j], w, work);
            // Modified Gram-Schmidt, each step's axpy fused with the next step's projection
            // (the same numbers as one pass each, one read of `w` less). Every scalar of the
            // iteration is real (the operator's inner product).
            let mut hij = op.dot(&head[0], w).re;
            let mut hn = 0.0;
            for i in 0..=j {
                h[i][j] = C64::new(hij, 0.0);
                if i < j {
                    hij = op.axpy_dot(-hij, &head[i], w, &head[i + 1]);
                } else {
                    hn = op.axpy_norm(-hij, &head[i], w);
                }
            }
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
            // A full solve aims below its target so that the confirming product passes.
            let aim = if probe > 0.0 { target } else { 0.1 * target };
            if g[j].norm() / bn <= aim || hn == 0.0 {
                break;
            }
            let inv = 1.0 / hn;
            w.iter_mut().for_each(|z| *z *= inv);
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
            axpy_f64(yi.re, reals(&v[i]), reals_mut(x));
        }
        // A probe's answer is judged to about `probe` relative accuracy: the residual
        // GMRES estimates is enough, without a product to confirm it (a full solve
        // confirms its residual at the top of the loop).
        let estimate = g[j].norm() / bn;
        if probe > 0.0 && estimate <= target {
            return Ok((its, estimate));
        }
    }
}

/// GMRES's vectors (work, product, Krylov basis), returned to the pool when dropped.
struct Bufs {
    work: Vec<C64>,
    ax: Vec<C64>,
    v: Vec<Vec<C64>>,
}

impl Drop for Bufs {
    fn drop(&mut self) {
        pool::give(std::mem::take(&mut self.work));
        pool::give(std::mem::take(&mut self.ax));
        for v in self.v.drain(..) {
            pool::give(v);
        }
    }
}
