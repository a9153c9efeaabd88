//! The complex scalar of the harmonic balance's coefficients, shared by all its files.

use rustfft::num_complex::Complex64;

/// A complex coefficient.
pub(super) type C64 = Complex64;

/// The complex zero.
pub(super) const ZERO: C64 = C64 { re: 0.0, im: 0.0 };
