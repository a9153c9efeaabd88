//! The inner loops of the harmonic balance, compiled twice: for the baseline x86-64 target and,
//! chosen at run time where the CPU has it, for AVX2 (wider vectors for the same operations:
//! no fused multiply-add, no reordered sums, so both give identical numbers), and the layout
//! of the blocks `G` they read ([`block_at`]).

use super::complex::C64;

/// Where the block entry of `pair` at point `p` is stored: the points in pairs, each pair of
/// points holding every block entry of both (`[pair][point of the two]`), so that the block
/// product reads its blocks in one stream.
pub(super) fn block_at(npairs: usize, pair: usize, p: usize) -> usize {
    (p / 2) * 2 * npairs + 2 * pair + p % 2
}

/// The length of the block storage of `nh` points.
pub(super) fn block_len(npairs: usize, nh: usize) -> usize {
    nh.div_ceil(2) * 2 * npairs
}

/// Defines `fn NAME(args)` that runs its body compiled for AVX2 when the CPU has it.
macro_rules! kernel {
    ($(#[$m:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$m])*
        #[inline]
        pub(super) fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn any($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    any($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2, the only requirement of `avx2`.
                    return unsafe { avx2($($arg),*) };
                }
            }
            any($($arg),*)
        }
    };
}

kernel! {
    /// `dst[j] += sum_s coef[s - 1] (up[j + 2 (H - s)] + up[j + 2 (H + s)])` over `s = 1..=H`
    /// (`H = coef.len()`), on interleaved reals: the symmetric convolution of a complex row
    /// padded with `H` zeros at each end (`up.len() = dst.len() + 4 H`). Sixteen reals (eight
    /// complex outputs) at a time are summed in registers over the shifts.
    fn convolve_padded(coef: &[f64], up: &[f64], dst: &mut [f64]) {
        let hm = coef.len();
        let n2 = dst.len();
        assert!(up.len() >= n2 + 4 * hm);
        let mut j = 0;
        // Sixteen reals (four vectors, four independent sums) per pass, then four, then one.
        while j + 16 <= n2 {
            conv_pass::<16>(coef, up, dst, j);
            j += 16;
        }
        while j + 4 <= n2 {
            conv_pass::<4>(coef, up, dst, j);
            j += 4;
        }
        while j < n2 {
            conv_pass::<1>(coef, up, dst, j);
            j += 1;
        }
    }
}

/// `W` outputs of [`convolve_padded`] from real `j` on, summed in registers over the shifts.
#[inline(always)]
fn conv_pass<const W: usize>(coef: &[f64], up: &[f64], dst: &mut [f64], j: usize) {
    let hm = coef.len();
    let mut acc = [0.0; W];
    for (s1, &c) in coef.iter().enumerate() {
        let s = s1 + 1;
        let lo = &up[j + 2 * (hm - s)..j + 2 * (hm - s) + W];
        let hi = &up[j + 2 * (hm + s)..j + 2 * (hm + s) + W];
        for t in 0..W {
            acc[t] += c * (lo[t] + hi[t]);
        }
    }
    for t in 0..W {
        dst[j + t] += acc[t];
    }
}

kernel! {
    /// The symmetric convolution along the rows of a row-major block of `u.len() / w` rows
    /// of `w` reals: `dst[i] += sum_s coef[s - 1] (u[i - s] + u[i + s])` over the rows
    /// `i +- s` that exist, each row an axpy of `w` contiguous reals (every column of the
    /// block at once).
    fn convolve_rows(coef: &[f64], u: &[f64], dst: &mut [f64], w: usize) {
        let nl = u.len() / w;
        assert!(u.len() == nl * w && dst.len() == u.len());
        for i in 0..nl {
            let d = &mut dst[i * w..(i + 1) * w];
            for (s1, &c) in coef.iter().enumerate().take(nl.saturating_sub(1)) {
                let s = s1 + 1;
                if i >= s {
                    for (dj, uj) in d.iter_mut().zip(&u[(i - s) * w..(i - s + 1) * w]) {
                        *dj += c * uj;
                    }
                }
                if i + s < nl {
                    for (dj, uj) in d.iter_mut().zip(&u[(i + s) * w..(i + s + 1) * w]) {
                        *dj += c * uj;
                    }
                }
            }
        }
    }
}

kernel! {
    /// `y += a x` over reals.
    fn axpy_f64(a: f64, x: &[f64], y: &mut [f64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += a * xi;
        }
    }
}

kernel! {
    /// `sum a b` over reals, in eight interleaved partial sums (a fixed order, so both
    /// compilations give the same number).
    fn dot_f64(a: &[f64], b: &[f64]) -> f64 {
        let mut s = [0.0; 8];
        let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
        let (ra, rb) = (ca.remainder(), cb.remainder());
        for (x, y) in ca.zip(cb) {
            for j in 0..8 {
                s[j] += x[j] * y[j];
            }
        }
        for (x, y) in ra.iter().zip(rb) {
            s[0] += x * y;
        }
        ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
    }
}

kernel! {
    /// `y += a x`, then `sum y z` (the updated `y`) exactly as [`dot_f64`] sums it: one
    /// modified Gram-Schmidt step and the next step's projection in one pass over `y`.
    fn axpy_dot_f64(a: f64, x: &[f64], y: &mut [f64], z: &[f64]) -> f64 {
        assert!(x.len() == y.len() && z.len() == y.len());
        let mut s = [0.0; 8];
        let n8 = y.len() / 8 * 8;
        let (y8, yr) = y.split_at_mut(n8);
        for ((yc, xc), zc) in y8
            .chunks_exact_mut(8)
            .zip(x.chunks_exact(8))
            .zip(z.chunks_exact(8))
        {
            for j in 0..8 {
                yc[j] += a * xc[j];
                s[j] += zc[j] * yc[j];
            }
        }
        for ((yi, xi), zi) in yr.iter_mut().zip(&x[n8..]).zip(&z[n8..]) {
            *yi += a * xi;
            s[0] += zi * *yi;
        }
        ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
    }
}

kernel! {
    /// `y += a x`, then `sum y y` (the updated `y`) exactly as [`dot_f64`] sums it.
    fn axpy_norm2_f64(a: f64, x: &[f64], y: &mut [f64]) -> f64 {
        assert!(x.len() == y.len());
        let mut s = [0.0; 8];
        let n8 = y.len() / 8 * 8;
        let (y8, yr) = y.split_at_mut(n8);
        for (yc, xc) in y8.chunks_exact_mut(8).zip(x.chunks_exact(8)) {
            for j in 0..8 {
                yc[j] += a * xc[j];
                s[j] += yc[j] * yc[j];
            }
        }
        for (yi, xi) in yr.iter_mut().zip(&x[n8..]) {
            *yi += a * xi;
            s[0] += *yi * *yi;
        }
        ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
    }
}

/// `y = x + G gx` on every kept point: `y[a nh + p] = x[a nh + p] + sum_b G_ab,p gx[b nh + p]`,
/// the sum over `b` in order, with `G_ab,p = g[block_at(npairs, idx[a r + b], p)]` (the
/// symmetric blocks stored once per pair, [`block_at`]). The AVX2 path takes two points at a
/// time, reads their blocks in one stream, shuffles `gx` once per point pair and uses no fused
/// multiply-add: both paths give identical numbers. With `sparse`, a point pair whose `gx` is
/// zero is copied (`y = x` there) without its products.
#[allow(clippy::too_many_arguments)]
pub(super) fn block_product(
    g: &[C64],
    idx: &[usize],
    r: usize,
    nh: usize,
    x: &[C64],
    gx: &[C64],
    y: &mut [C64],
    sparse: bool,
) {
    assert!(idx.len() == r * r && x.len() == r * nh && gx.len() == r * nh && y.len() == r * nh);
    let npairs = r * (r + 1) / 2;
    assert!(idx.iter().all(|&i| i < npairs) && g.len() >= nh.div_ceil(2) * 2 * npairs);
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    {
        if r <= MAX_AVX_CONTACTS && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2; the bounds were asserted above.
            unsafe { block_product_avx2(g, idx, r, npairs, nh, x, gx, y, sparse) };
            done = nh - nh % 2;
        }
    }
    block_product_scalar(g, idx, r, nh, x, gx, y, done);
}

/// [`block_product`] on the points from `from` on, one value at a time.
#[allow(clippy::too_many_arguments)]
fn block_product_scalar(
    g: &[C64],
    idx: &[usize],
    r: usize,
    nh: usize,
    x: &[C64],
    gx: &[C64],
    y: &mut [C64],
    from: usize,
) {
    let npairs = r * (r + 1) / 2;
    for p in from..nh {
        for a in 0..r {
            let mut acc = x[a * nh + p];
            for b in 0..r {
                let (gv, xv) = (g[block_at(npairs, idx[a * r + b], p)], gx[b * nh + p]);
                acc.re += gv.re * xv.re - gv.im * xv.im;
                acc.im += gv.re * xv.im + gv.im * xv.re;
            }
            y[a * nh + p] = acc;
        }
    }
}

/// Most contacts the AVX2 block product keeps in its stack buffers.
const MAX_AVX_CONTACTS: usize = 64;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn block_product_avx2(
    g: &[C64],
    idx: &[usize],
    r: usize,
    npairs: usize,
    nh: usize,
    x: &[C64],
    gx: &[C64],
    y: &mut [C64],
    sparse: bool,
) {
    use std::arch::x86_64::*;
    // `Complex<f64>` is `repr(C)` `{re, im}`: two complex values per 256-bit vector.
    let (gp, xp, gxp, yp) = (
        g.as_ptr() as *const f64,
        x.as_ptr() as *const f64,
        gx.as_ptr() as *const f64,
        y.as_mut_ptr() as *mut f64,
    );
    let mut gxv = [_mm256_setzero_pd(); MAX_AVX_CONTACTS];
    let mut gxs = [_mm256_setzero_pd(); MAX_AVX_CONTACTS];
    let mut p = 0;
    while p + 2 <= nh {
        let mut any = _mm256_setzero_pd();
        for b in 0..r {
            let v = _mm256_loadu_pd(gxp.add(2 * (b * nh + p)));
            gxv[b] = v;
            gxs[b] = _mm256_permute_pd(v, 0b0101); // [x.im, x.re]
            any = _mm256_or_pd(any, v);
        }
        if sparse && _mm256_testz_si256(_mm256_castpd_si256(any), _mm256_castpd_si256(any)) == 1 {
            // Every gx of the two points is +-0: y = x there.
            for a in 0..r {
                let o = 2 * (a * nh + p);
                _mm256_storeu_pd(yp.add(o), _mm256_loadu_pd(xp.add(o)));
            }
            p += 2;
            continue;
        }
        let base = gp.add(2 * block_at(npairs, 0, p));
        for a in 0..r {
            let mut acc = _mm256_loadu_pd(xp.add(2 * (a * nh + p)));
            let row = &idx[a * r..(a + 1) * r];
            for b in 0..r {
                // Both points' entries of the pair, side by side.
                let gv = _mm256_loadu_pd(base.add(4 * row[b]));
                let gr = _mm256_movedup_pd(gv); // [g.re, g.re]
                let gi = _mm256_permute_pd(gv, 0b1111); // [g.im, g.im]
                                                        // [g.re x.re - g.im x.im, g.re x.im + g.im x.re]
                let prod = _mm256_addsub_pd(_mm256_mul_pd(gr, gxv[b]), _mm256_mul_pd(gi, gxs[b]));
                acc = _mm256_add_pd(acc, prod);
            }
            _mm256_storeu_pd(yp.add(2 * (a * nh + p)), acc);
        }
        p += 2;
    }
}

/// The real and imaginary parts of complex values, interleaved.
pub(super) fn reals(x: &[C64]) -> &[f64] {
    // SAFETY: `Complex<f64>` is `repr(C)` `{re: f64, im: f64}`: `2 n` contiguous `f64`.
    unsafe { std::slice::from_raw_parts(x.as_ptr() as *const f64, 2 * x.len()) }
}

/// [`reals`], mutable.
pub(super) fn reals_mut(x: &mut [C64]) -> &mut [f64] {
    // SAFETY: as in `reals`; the borrow is exclusive.
    unsafe { std::slice::from_raw_parts_mut(x.as_mut_ptr() as *mut f64, 2 * x.len()) }
}

kernel! {
    /// `y *= g` elementwise, or by `conj(g)`.
    fn mul_by(g: &[C64], y: &mut [C64], conj: bool) {
        let s = if conj { -1.0 } else { 1.0 };
        for (yi, gi) in y.iter_mut().zip(g) {
            let gim = s * gi.im;
            let re = yi.re * gi.re - yi.im * gim;
            yi.im = yi.re * gim + yi.im * gi.re;
            yi.re = re;
        }
    }
}

kernel! {
    /// `y = x * g` elementwise.
    fn mul_into(x: &[C64], g: &[C64], y: &mut [C64]) {
        for ((yi, xi), gi) in y.iter_mut().zip(x).zip(g) {
            yi.re = xi.re * gi.re - xi.im * gi.im;
            yi.im = xi.re * gi.im + xi.im * gi.re;
        }
    }
}

kernel! {
    /// The blocks of one chunk of points: `out_re[pi * chunk + j] + j out_im[..] =
    /// sum_i pm[pi * nm + i] inv[i * chunk + j]` for the `n` points `j` of the chunk and every
    /// pair `pi` (`inv = inv_re + j inv_im`, the modes' inverse dynamic stiffnesses; modes
    /// whose weight is zero are skipped). Sixteen points at a time stay in registers over the
    /// sum, which runs over the modes in order.
    #[allow(clippy::too_many_arguments)]
    fn gram(
        pm: &[f64],
        nm: usize,
        inv_re: &[f64],
        inv_im: &[f64],
        chunk: usize,
        n: usize,
        out_re: &mut [f64],
        out_im: &mut [f64],
    ) {
        for (pi, row) in pm.chunks_exact(nm).enumerate() {
            let mut j0 = 0;
            while j0 < n {
                // Sixteen points (eight independent sums of four) per pass where they exist.
                let mut ar = [0.0; 16];
                let mut ai = [0.0; 16];
                let w = (n - j0).min(16);
                for (i, &s) in row.iter().enumerate() {
                    if s == 0.0 {
                        continue;
                    }
                    let o = i * chunk + j0;
                    if w == 16 {
                        let (re, im) = (&inv_re[o..o + 16], &inv_im[o..o + 16]);
                        for j in 0..16 {
                            ar[j] += s * re[j];
                            ai[j] += s * im[j];
                        }
                    } else {
                        for j in 0..w {
                            ar[j] += s * inv_re[o + j];
                            ai[j] += s * inv_im[o + j];
                        }
                    }
                }
                let o = pi * chunk + j0;
                out_re[o..o + w].copy_from_slice(&ar[..w]);
                out_im[o..o + w].copy_from_slice(&ai[..w]);
                j0 += 16;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(n: usize, s: f64) -> Vec<C64> {
        (0..n)
            .map(|i| C64::new((i as f64 * s).sin(), (i as f64 * s * 0.7).cos()))
            .collect()
    }

    #[test]
    fn kernels_match_their_definitions() {
        let (x, z, g) = (v(13, 0.3), v(13, 1.1), v(13, 2.3));
        let y = v(13, 0.9);
        let y0 = y.clone();
        let (xr, yr) = (reals(&x), reals(&y));
        let mut w = yr.to_vec();
        axpy_f64(-0.7, xr, &mut w);
        for j in 0..26 {
            assert!((w[j] - (yr[j] - 0.7 * xr[j])).abs() < 1e-15);
        }
        let d: f64 = xr.iter().zip(yr).map(|(a, b)| a * b).sum();
        assert!((dot_f64(xr, yr) - d).abs() < 1e-13);
        // The fused Gram-Schmidt steps: the axpy, then the dot of the updated vector, number
        // for number (lengths with and without a remainder of the eight-way sums).
        for n in [13, 16, 26] {
            let (xs, ys, zs) = (&reals(&x)[..n], &reals(&y)[..n], &reals(&z)[..n]);
            let mut fused = ys.to_vec();
            let got = axpy_dot_f64(0.37, xs, &mut fused, zs);
            let mut plain = ys.to_vec();
            axpy_f64(0.37, xs, &mut plain);
            assert_eq!(fused, plain);
            assert_eq!(got, dot_f64(&plain, zs));
            let mut fused = ys.to_vec();
            let got = axpy_norm2_f64(-1.3, xs, &mut fused);
            let mut plain = ys.to_vec();
            axpy_f64(-1.3, xs, &mut plain);
            assert_eq!(fused, plain);
            assert_eq!(got, dot_f64(&plain, &plain));
        }
        // The block convolution: every column of a row-major block convolved on its own.
        let coef3 = [0.5, -0.25, 0.125];
        for (rows, cols) in [(1usize, 3usize), (2, 1), (5, 2), (9, 4)] {
            let u = v(rows * cols, 0.61);
            let y0 = v(rows * cols, 1.7);
            let mut y = y0.clone();
            convolve_rows(&coef3, reals(&u), reals_mut(&mut y), 2 * cols);
            for c in 0..cols {
                for i in 0..rows {
                    let mut want = y0[i * cols + c];
                    for s in 1..=coef3.len() {
                        if i >= s {
                            want += coef3[s - 1] * u[(i - s) * cols + c];
                        }
                        if i + s < rows {
                            want += coef3[s - 1] * u[(i + s) * cols + c];
                        }
                    }
                    assert!((y[i * cols + c] - want).norm() < 1e-14, "{rows}x{cols}");
                }
            }
        }
        // The padded convolution against its definition, for rows shorter and longer than
        // the shifts.
        let coef = [0.7, -0.3, 0.11, 0.05, -0.02];
        for n in 1..=13 {
            let hm = coef.len();
            let mut up = vec![C64::new(0.0, 0.0); n + 2 * hm];
            up[hm..hm + n].copy_from_slice(&z[..n]);
            let mut y = y0[..n].to_vec();
            convolve_padded(&coef, reals(&up), reals_mut(&mut y));
            for j in 0..n {
                let mut want = y0[j];
                for s in 1..=hm {
                    for t in [j as i64 - s as i64, (j + s) as i64] {
                        if t >= 0 && (t as usize) < n {
                            want += coef[s - 1] * z[t as usize];
                        }
                    }
                }
                assert!((y[j] - want).norm() < 1e-14, "n = {n}, j = {j}");
            }
        }
        // The block product against its definition on odd and even point counts, and the
        // vector path against the scalar one, number for number.
        let r = 3;
        let npairs = r * (r + 1) / 2;
        let mut idx = vec![0; r * r];
        let mut pi = 0;
        for a in 0..r {
            for b in a..r {
                idx[a * r + b] = pi;
                idx[b * r + a] = pi;
                pi += 1;
            }
        }
        for nh in 1..=6usize {
            let g = v(nh.div_ceil(2) * 2 * npairs, 0.77);
            let (xs, gxs) = (v(r * nh, 0.41), v(r * nh, 1.9));
            let mut y = vec![C64::new(0.0, 0.0); r * nh];
            block_product(&g, &idx, r, nh, &xs, &gxs, &mut y, false);
            // The sparse path skips the point pairs whose gx is zero, with the same result.
            let mut holed = gxs.clone();
            for b in 0..r {
                for p in (0..nh).filter(|p| p % 4 < 2) {
                    holed[b * nh + p] = C64::new(0.0, 0.0);
                }
            }
            let (mut dense, mut sparse) = (y.clone(), y.clone());
            block_product(&g, &idx, r, nh, &xs, &holed, &mut dense, false);
            block_product(&g, &idx, r, nh, &xs, &holed, &mut sparse, true);
            assert_eq!(dense, sparse, "nh = {nh}");
            let mut z = vec![C64::new(9.0, 9.0); r * nh];
            block_product_scalar(&g, &idx, r, nh, &xs, &gxs, &mut z, 0);
            assert_eq!(y, z, "nh = {nh}");
            for p in 0..nh {
                for a in 0..r {
                    let mut want = xs[a * nh + p];
                    for b in 0..r {
                        want += g[block_at(npairs, idx[a * r + b], p)] * gxs[b * nh + p];
                    }
                    assert!((y[a * nh + p] - want).norm() < 1e-14, "nh = {nh}");
                }
            }
        }
        let mut y = y0.clone();
        mul_by(&g, &mut y, true);
        for j in 0..13 {
            assert!((y[j] - y0[j] * g[j].conj()).norm() < 1e-15);
        }
    }
}
