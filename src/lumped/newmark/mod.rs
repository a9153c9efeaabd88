//! Newmark integration of `M q'' + C q' + K(t) q = F` with `K(t) = K_s + sum_m k_m(t) w_m w_m^T`,
//! by default average acceleration (`gamma = 1/2`, `beta = 1/4`,
//! [`NewmarkConfig::average_acceleration`]).
//!
//! Each step solves `K_eff(t_{n+1}) q_{n+1} = F_{n+1} + M (a0 q + a2 v + a3 a) + C (a1 q + a4 v + a5 a)`
//! with `K_eff(t) = K(t) + a0 M + a1 C`, then `a_{n+1} = a0 (q_{n+1} - q) - a2 v - a3 a` and
//! `v_{n+1} = v + dt ((1 - gamma) a + gamma a_{n+1})`, where `a0 = 1 / (beta dt^2)`,
//! `a1 = gamma / (beta dt)`, `a2 = 1 / (beta dt)`, `a3 = 1 / (2 beta) - 1`,
//! `a4 = gamma / beta - 1`, `a5 = dt (gamma / beta - 2) / 2` (Bathe's notation; average
//! acceleration: `4 / dt^2`, `2 / dt`, `4 / dt`, 1, 1, 0). They are computed in one place,
//! from a [`NewmarkConfig`]. The stiffness and the force are those of `t_{n+1}` (not lagged by
//! a step). Unconditionally stable for `2 beta >= gamma >= 1/2`.
//!
//! - [`Fast`]: `K_eff(t) = K0 + W D(t) W^T` with `K0` at the mean mesh stiffness and
//!   `D = diag(k_m(t) - k_mean_m)`; `K0` is factorised once (Cholesky, then kept as the dense
//!   `K0^-1`, whose product vectorises) and each step solves the small `r x r` capacitance
//!   system of the Woodbury identity `x = y - Z (I + D G)^-1 D W^T y`, `y = K0^-1 b`,
//!   `Z = K0^-1 W`, `G = W^T Z`. Rayleigh damping
//!   ([`RayleighDamping`](crate::lumped::damping::RayleighDamping)) is folded into that one
//!   product (see `StiffnessDampingFold`); any other damping matrix (modal damping) costs one
//!   more dense product per step. The waveform is each contact's band-limited
//!   series (`mesh::MeshStiffness`).
//! - [`Plain`]: assembles and factorises the dense `K_eff(t)` every step (the reference).
//!
//! ## Job
//! One lumped-parameter job ([`run`]): integrate, move to the sensor, read the lines. Its
//! time step, duration and damping ([`plan`]) follow from the design, never from the output
//! range:
//! - Mesh stiffness: each contact's band-limited series ([`crate::mesh::MeshStiffness`],
//!   `lumped.mesh_harmonics` harmonics, automatic by default).
//! - `dt`: [`crate::mesh::SAMPLES_PER_HARMONIC`] steps per period of the highest stiffness
//!   harmonic of any mesh, shortened so that a whole number of steps spans the record
//!   (`lumped.dt_s` overrides the bound). The Nyquist frequency is then above the products of
//!   stiffness and response harmonics, so the sampled meshes of the planets are exact shifts of
//!   one another and the planet phasing cancels what it cancels in the phenomenological model.
//! - Record: one full period `1 / f0` of the sensor signal (every line of both stages falls on
//!   an FFT bin: no leakage from the periodic steady state; it spans whole carrier revolutions
//!   of both stages, so sidebands `fc2` apart are resolved).
//! - Transient: [`TRANSIENT_DECAY_TIMES`] decay times `1 / (zeta w1)` of the lowest elastic
//!   mode, in whole steps (`lumped.transient_s` overrides), integrated from the static solution
//!   at the mean stiffness at `t = 0` and discarded.
//! - Damping: the system's ([`Damping`](crate::lumped::damping::Damping)), modal or Rayleigh.
//!
//! ## Sensor
//! The ring-planet dynamic mesh force of planet `i` (both contact points, minus its static
//! value) seen through the transmission window
//! ([`HannWindow`](crate::sensor::HannWindow), as in the phenomenological model): the
//! sensor signal is `x(t) = sum_stages x_s(t)`, `x_s(t) = sum_i W_i a(t - t1 - tau_i)
//! F_ri(t)` over the planets of stage `s`, sampled over the record. Each line
//! `(stage, k, q, l)` of the [`LineList`](crate::spectrum::LineList) is read from the FFT bin
//! of its frequency in its own stage's `x_s` and referred to `t = 0`, so a line of one stage
//! is not mixed with a line of the other stage at the same frequency (the sensor sees their
//! sum). `phasing` is the list's geometric factor.

//!
//! ## Fixed path
//! [`run_fixed`] also records the rings' `u, v, rho_z` ([`RingRecord`]); [`fixed_lines`] and
//! [`fixed_series`] carry each sample into the inertial frame at a sensor on the housing and
//! differentiate the one-period record twice in the frequency domain
//! ([`crate::lumped::fixed`]).

mod config;
mod error;
mod fixed;
mod job;
mod kernels;
mod state;
mod step;

pub use config::NewmarkConfig;
pub use error::{LumpedError, NewmarkError};
pub use fixed::{fixed_lines, fixed_series};
pub use job::{
    plan, run, run_fixed, Outcome, Plan, RingRecord, SensorSeries, INTERP_HALF_WIDTH,
    TRANSIENT_DECAY_TIMES,
};
pub use state::{mean_static_solution, next_time, static_solution, State};
pub use step::{Fast, Plain, Stats};
