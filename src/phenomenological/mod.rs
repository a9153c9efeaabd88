//! The phenomenological model (paper section 3, docs/models/phenomenological.md).
//!
//! The sensor on the ring sees, for planet `i` of stage `j` with `tau_i = psi_i Tc / 2 pi`,
//!
//! `x_ij(t) = W_i a_j(t - t1_j - tau_i) v_j(t - tau_i) [u_2(t - tau_i2')]`
//!
//! where `a_j` is the transmission window ([`crate::sensor::HannWindow`]), `v_j` the mesh vibration with the output
//! range's `K` harmonics (by default the relative fluctuation of the helical mesh stiffness,
//! [`crate::mesh`]; or explicit harmonics), `W_i` the load share, and, for stage 1 only,
//! `u_2(t) = 1 + d v_2(t)` the stage-2 mesh modulation (paper eq. 19) with `L` harmonics and
//! depth `d`. Expanding each factor in its Fourier series gives lines at
//! `f = k fp1 + q fc1 + l fp2` with the two-sided complex amplitude
//!
//! `C = alpha_q beta_k g_l e^{-j q theta_1} sum_i W_i e^{-j 2 pi [(k Zr1 + q) psi_i1 + l Zr2 psi_i2] / 2 pi}`
//!
//! (stage 2: `alpha_q beta_k e^{-j q theta_1} sum_i W_i e^{-j (k Zr2 + q) psi_i2}`), and the
//! real signal's single-sided line `2 |C| cos(2 pi f t + arg C)`. Which lines exist, their
//! frequencies (on the [`crate::spectrum::FrequencyGrid`]) and the planet phasing sum are the
//! [`crate::spectrum::LineList`]'s, shared with the lumped model; this model supplies
//! `alpha_q beta_k g_l e^{-j q theta_1}`.
//!
//! ## Fixed path
//! [`fixed::fixed_lines`]: the planets' mesh vibration through the quasi-static rigid ring
//! at a sensor on the housing ([`crate::sensor::fixed::QuasiStaticRing`]) instead of the
//! moving window.
//!
//! ## Choices
//! - `psi_i2` for stage-1 planet `i`: planet `i` of stage 2 (`paired`, the paper's reading,
//!   needs `N1 = N2`) or 0 for all (`common`); `auto` picks `paired` when `N1 = N2` (applied
//!   by the line list).
//! - Lines are terms: two `(k, q, l)` that fall on one frequency are two rows. The full
//!   spectrum at a frequency, every term included (also `|q| > Q`), is
//!   [`Model::coefficient_at`]; the time-domain synthesis ([`synth`]) checks it bin by bin.
//! - The paper's Tables 3-5 list the constructive `(k, q)` pairs of case 2 for `-3 <= q <= 3`
//!   as `(1,-2), (1,1), (2,-1), (3,-3), (3,0), (3,3)`; the rule `(k Zr1 + q) mod 3 = 0` also
//!   keeps `(2, 2)` (`2 * 152 + 2 = 306 = 3 * 102`), which the paper omits.

pub mod fixed;
mod model;
pub mod synth;

pub use model::{Model, ModelInputs};
