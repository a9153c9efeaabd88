//! The dense kernels of the fast integrator: triangular sweeps, the matrix-vector product
//! (AVX2 + FMA where the processor has it) and the small LU solve.

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

/// `b <- L^-1 b` with `lt = L^T` row-major (column sweeps: vectorisable axpys).
#[inline(always)]
pub(super) fn solve_lower(lt: &[f64], n: usize, b: &mut [f64]) {
    for j in 0..n {
        let x = b[j] / lt[j * n + j];
        b[j] = x;
        let col = &lt[j * n + j + 1..(j + 1) * n];
        for (bi, lij) in b[j + 1..].iter_mut().zip(col) {
            *bi -= lij * x;
        }
    }
}

/// `b <- L^-T b` with `l` row-major (row sweeps: vectorisable axpys).
#[inline(always)]
pub(super) fn solve_upper_t(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let x = b[i] / l[i * n + i];
        b[i] = x;
        let row = &l[i * n..i * n + i];
        for (bj, lij) in b[..i].iter_mut().zip(row) {
            *bj -= lij * x;
        }
    }
}

/// `y = A x` for a dense row-major `rows x cols` matrix, with the AVX2 + FMA kernel when
/// `simd` (the caller checked the processor) and portable code otherwise.
#[inline(always)]
pub(super) fn mat_vec(simd: bool, a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    assert!(a.len() >= rows * cols && x.len() >= cols && y.len() >= rows);
    #[cfg(target_arch = "x86_64")]
    {
        if simd {
            // SAFETY: `simd` is set only where AVX2 and FMA were detected; the lengths are
            // checked above.
            unsafe { mat_vec_avx2(a, rows, cols, x, y) };
            return;
        }
    }
    let _ = simd;
    for i in 0..rows {
        let row = &a[i * cols..(i + 1) * cols];
        let mut acc = [0.0f64; 4];
        let mut j = 0;
        while j + 4 <= cols {
            for u in 0..4 {
                acc[u] += row[j + u] * x[j + u];
            }
            j += 4;
        }
        let mut t = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        for jj in j..cols {
            t += row[jj] * x[jj];
        }
        y[i] = t;
    }
}

/// The AVX2 + FMA kernel of [`mat_vec`]: four rows at a time, so each load of `x` serves
/// four fused multiply-adds, with one horizontal reduction per four rows.
///
/// # Safety
/// The processor must support AVX2 and FMA; `a`, `x`, `y` must hold `rows * cols`, `cols`
/// and `rows` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mat_vec_avx2(a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    use std::arch::x86_64::*;
    let cb = cols / 4 * 4;
    let (ap, xp) = (a.as_ptr(), x.as_ptr());
    let mut i = 0;
    while i + 4 <= rows {
        let p = [
            ap.add(i * cols),
            ap.add((i + 1) * cols),
            ap.add((i + 2) * cols),
            ap.add((i + 3) * cols),
        ];
        let (mut s0, mut s1, mut s2, mut s3) = (
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
        );
        let mut j = 0;
        while j < cb {
            let xv = _mm256_loadu_pd(xp.add(j));
            s0 = _mm256_fmadd_pd(_mm256_loadu_pd(p[0].add(j)), xv, s0);
            s1 = _mm256_fmadd_pd(_mm256_loadu_pd(p[1].add(j)), xv, s1);
            s2 = _mm256_fmadd_pd(_mm256_loadu_pd(p[2].add(j)), xv, s2);
            s3 = _mm256_fmadd_pd(_mm256_loadu_pd(p[3].add(j)), xv, s3);
            j += 4;
        }
        // [s0, s1, s2, s3] summed lane-wise: hadd pairs, then add the 128-bit halves.
        let t0 = _mm256_hadd_pd(s0, s1);
        let t1 = _mm256_hadd_pd(s2, s3);
        let sum = _mm256_add_pd(
            _mm256_permute2f128_pd(t0, t1, 0x20),
            _mm256_permute2f128_pd(t0, t1, 0x31),
        );
        let mut out = [0.0f64; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), sum);
        for (r, o) in out.iter().enumerate() {
            let mut t = *o;
            for jj in cb..cols {
                t += *p[r].add(jj) * x[jj];
            }
            y[i + r] = t;
        }
        i += 4;
    }
    for ii in i..rows {
        let row = &a[ii * cols..(ii + 1) * cols];
        y[ii] = row.iter().zip(x).map(|(p, q)| p * q).sum();
    }
}

/// Solves `h x = b` in place (LU with partial pivoting); false if singular.
#[inline(always)]
pub(super) fn lu_solve(h: &mut [f64], r: usize, piv: &mut [usize], b: &mut [f64]) -> bool {
    for k in 0..r {
        let mut p = k;
        let mut best = h[k * r + k].abs();
        for i in k + 1..r {
            let v = h[i * r + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..r {
                h.swap(k * r + j, p * r + j);
            }
            b.swap(k, p);
        }
        let d = h[k * r + k];
        for i in k + 1..r {
            let f = h[i * r + k] / d;
            if f != 0.0 {
                h[i * r + k] = f;
                for j in k + 1..r {
                    h[i * r + j] -= f * h[k * r + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..r).rev() {
        let mut acc = b[k];
        for j in k + 1..r {
            acc -= h[k * r + j] * b[j];
        }
        b[k] = acc / h[k * r + k];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both kernels of `mat_vec` (AVX2 + FMA where the processor has it, portable otherwise)
    /// equal a naive sum to 1e-13 relative, on shapes with and without tails of 4.
    #[test]
    fn mat_vec_kernels_match_a_naive_product() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        #[cfg(target_arch = "x86_64")]
        let simd = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let simd = false;
        for (rows, cols) in [(72, 72), (12, 12), (5, 7), (1, 1), (9, 3), (16, 33), (3, 8)] {
            let a: Vec<f64> = (0..rows * cols).map(|_| next()).collect();
            let x: Vec<f64> = (0..cols).map(|_| next()).collect();
            for use_simd in [false, simd] {
                let mut y = vec![f64::NAN; rows];
                mat_vec(use_simd, &a, rows, cols, &x, &mut y);
                for i in 0..rows {
                    let exact: f64 = (0..cols).map(|j| a[i * cols + j] * x[j]).sum();
                    let scale: f64 = (0..cols).map(|j| (a[i * cols + j] * x[j]).abs()).sum();
                    assert!(
                        (y[i] - exact).abs() <= 1e-13 * scale.max(1e-300),
                        "{rows}x{cols} simd {use_simd} row {i}: {} vs {exact}",
                        y[i]
                    );
                }
            }
        }
    }
}
