//! The inner loops of the harmonic balance, compiled twice: for the baseline x86-64 target and,
//! chosen at run time where the CPU has it, for AVX2 (wider vectors for the same operations:
//! no fused multiply-add, no reordered sums, so both give identical numbers).

use super::C64;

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
    /// `y += a x`.
    fn axpy(a: C64, x: &[C64], y: &mut [C64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += a * xi;
        }
    }
}

kernel! {
    /// `y += a x`, `a` real.
    fn axpy_real(a: f64, x: &[C64], y: &mut [C64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            yi.re += a * xi.re;
            yi.im += a * xi.im;
        }
    }
}

kernel! {
    /// `y[j] += a (x[j] + z[j])`, `a` real.
    fn axpy2_real(a: f64, x: &[C64], z: &[C64], y: &mut [C64]) {
        for ((yi, xi), zi) in y.iter_mut().zip(x).zip(z) {
            yi.re += a * (xi.re + zi.re);
            yi.im += a * (xi.im + zi.im);
        }
    }
}

kernel! {
    /// `y += g * x` elementwise.
    fn mul_add(g: &[C64], x: &[C64], y: &mut [C64]) {
        for ((yi, gi), xi) in y.iter_mut().zip(g).zip(x) {
            yi.re += gi.re * xi.re - gi.im * xi.im;
            yi.im += gi.re * xi.im + gi.im * xi.re;
        }
    }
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
    /// `acc_re += s re`, `acc_im += s im`.
    fn accumulate(s: f64, re: &[f64], im: &[f64], acc_re: &mut [f64], acc_im: &mut [f64]) {
        for (a, r) in acc_re.iter_mut().zip(re) {
            *a += s * r;
        }
        for (a, i) in acc_im.iter_mut().zip(im) {
            *a += s * i;
        }
    }
}

kernel! {
    /// `sum conj(a) b`, in four interleaved partial sums.
    fn dot(a: &[C64], b: &[C64]) -> C64 {
        let mut re = [0.0; 4];
        let mut im = [0.0; 4];
        let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
        let (ra, rb) = (ca.remainder(), cb.remainder());
        for (x, y) in ca.zip(cb) {
            for j in 0..4 {
                re[j] += x[j].re * y[j].re + x[j].im * y[j].im;
                im[j] += x[j].re * y[j].im - x[j].im * y[j].re;
            }
        }
        for (x, y) in ra.iter().zip(rb) {
            re[0] += x.re * y.re + x.im * y.im;
            im[0] += x.re * y.im - x.im * y.re;
        }
        C64::new((re[0] + re[1]) + (re[2] + re[3]), (im[0] + im[1]) + (im[2] + im[3]))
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
        let mut y = v(13, 0.9);
        let y0 = y.clone();
        let a = C64::new(0.4, -1.2);
        axpy(a, &x, &mut y);
        for j in 0..13 {
            assert!((y[j] - (y0[j] + a * x[j])).norm() < 1e-15);
        }
        let mut y = y0.clone();
        axpy2_real(0.3, &x, &z, &mut y);
        for j in 0..13 {
            assert!((y[j] - (y0[j] + 0.3 * (x[j] + z[j]))).norm() < 1e-15);
        }
        let mut y = y0.clone();
        mul_add(&g, &x, &mut y);
        for j in 0..13 {
            assert!((y[j] - (y0[j] + g[j] * x[j])).norm() < 1e-15);
        }
        let mut y = y0.clone();
        mul_by(&g, &mut y, true);
        for j in 0..13 {
            assert!((y[j] - y0[j] * g[j].conj()).norm() < 1e-15);
        }
        let d: C64 = x.iter().zip(&g).map(|(a, b)| a.conj() * b).sum();
        assert!((dot(&x, &g) - d).norm() < 1e-13);
    }
}
