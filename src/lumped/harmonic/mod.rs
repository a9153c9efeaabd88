//! The lumped model's periodic steady state by harmonic balance (HB), without time stepping.
//!
//! ## Method
//! In the carrier frames the stage-1 contacts vary at the stage-1 mesh frequency `fm1` and the
//! stage-2 contacts at `fm2`, so the steady state is `q(t) = sum_{k,l} Q_kl e^{j w_kl t}`,
//! `w_kl = 2 pi (k fm1 + l fm2)`. With `k_m(t) = k_mean_m sum_h c_h e^{-j 2 pi h lag_m}
//! e^{j 2 pi h fm t}` ([`crate::mesh::MeshStiffness::coefficient`]) the balance at `(k, l)` is
//!
//! `(K_mean - w^2 M + j w C) Q_kl + sum_m w_m g_m,kl = F delta_00`,
//! `g_m,kl = sum_{h != 0} gamma_m,h d_m,(k-h),l` (stage-1 contact; along `l` for stage 2),
//! `gamma_m,h = k_mean_m c_h e^{-j 2 pi h lag_m}`, `d_m,kl = w_m . Q_kl`.
//!
//! The unknowns are the `r` contact deflections `d_kl` (a few per planet), not the `n` DOFs:
//! with the mass-normalised modes `Phi` of `(K_mean, M)` the mean operator is diagonal,
//! `D_i(w) = w_i^2 - w^2 + j w c_i` with `c_i = 2 zeta w_i` (modal damping) or
//! `alpha + beta w_i^2` (Rayleigh), and
//!
//! `d_kl + G_kl g_kl = b_kl`, `G_kl = A^T D(w_kl)^-1 A`, `A = Phi^T W` (modes x contacts),
//! `b_kl = delta_00 A^T D(0)^-1 Phi^T F`.
//!
//! The rigid rotation is left out everywhere: the balanced load has no rigid component and no
//! contact deflects in it (`A` has no rigid row). The `r x r` blocks `G_kl` are formed once per
//! lattice point; a matrix-vector product is then a short convolution along `k` (stage-1
//! contacts) or `l` (stage-2 contacts) with real coefficients (the planet's lag is a phase
//! rotation applied before and after) and one `r x r` product per point
//! ([`operator`](self) module). The system is real in time, so its coefficients are
//! Hermitian (`x(-k, -l) = conj x(k, l)`): only the first half of the lattice is kept, and GMRES
//! runs over the reals with the whole lattice's inner product (modified Gram-Schmidt, Givens
//! rotations; half the work and memory of the complex problem, same iterates) to a relative
//! residual [`HbSettings::gmres_tol`]; an unconverged solve is an error ([`HbError::NotConverged`]),
//! never a spectrum. It is solved for the dynamic part `e = d - b` (`b`: the static
//! deflections at the mean stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales
//! with the dynamic response rather than the static one; the sensor's dynamic ring forces are
//! then `k_mean e + Gamma (b + e)` with no large static force subtracted. The damping is the
//! system's ([`super::damping::Damping`], as the Newmark job's), without its time plan.
//!
//! ## Truncation
//! The orders kept form a plus ([`Lattice::plus`]): rows `|l| <= T` reach `|k| <= K1`,
//! columns `|k| <= T` reach `|l| <= L2`, nothing else. The first-order response to a stage's
//! stiffness harmonics `h <= H` lies on its axis up to `H` plus the output's orders; a mixed
//! order `(k, l)` needs both stages' fluctuations and reaches the lines only through a second
//! product, so a thin band across each axis carries everything the lines see (measured on
//! the paper's cases: `T = 4` agrees with the full `101 x 101` rectangle to 2e-13 of the
//! strongest line, `T = 2` only to 1e-6). The first lattice is `K1 = H1 + K + 1`,
//! `L2 = H2 + O`, `T = O` (`K` the output's mesh harmonics, `O = max(K, L) + 1` with `L` its
//! intermodulation orders); it then grows by `max(H / 8, 2)` along each axis and one order
//! across until the lines change by at most [`HbSettings::tol`] of the strongest line. The
//! tolerance is on the lines, the job's output, so the truncation follows from it and not
//! from the output range (the range only sets where growth starts). Each growth reuses the
//! blocks `G` of the points it keeps and starts GMRES from the previous solution. A growth is
//! first a probe: GMRES on the grown lattice stops once the warm start's residual has fallen
//! by 1e-3, which gives the change of the lines to about that relative accuracy. If the change
//! is within the tolerance, the answer is the fully converged solution of the lattice before
//! the growth (its truncation error is that change, reported as
//! [`HbOutcome::truncation_change`]); otherwise the probe is converged in full and grown again.
//!
//! ## Sensor
//! As in [`super::newmark`]: per stage, `x_s(t) = sum_i W_i a(turns_i(t)) f_i(t)` over the
//! stage's ring contacts, `f_i` the dynamic ring force (total minus the static force at the
//! mean stiffness), `turns_i = fc t - theta / 2 pi - psi_i / 360`, `a = sum_q alpha_q
//! e^{j 2 pi q turns}` ([`HannWindow::alpha`](crate::sensor::HannWindow::alpha)). Ring-force term `(k', l')` of planet `i`
//! seen through window order `q'` lands at `k' fm1 + l' fm2 + q' fc` with the factor
//! `W_i alpha_q' e^{-j 2 pi q' (theta / 2 pi + psi_i / 360)}`. Line `(k, q, l)` of stage 1
//! takes every term with its label ([`Reading::Label`], the default): `l' = l` and
//! `q' = q + (k - k') Zr1` for every `k'` (the window's high orders carry the neighbouring
//! mesh harmonics onto the line, as they do in the sampled signal; they share the line's
//! planet phasing); a stage-2 line `(k, q, l)` takes the stage-2 terms `(l, l')` (`l` now the
//! stage-1 order, [`LineList::lumped`](crate::spectrum::LineList::lumped)) with `q' = q + (k - l') Zr2`. [`Reading::Bin`]
//! instead takes every term at the line's frequency whatever its label, as the FFT bin of the
//! Newmark record does; the two differ only where two labels of a stage share a frequency
//! (far down on stage 1; exactly on some stage-2 lines `l != 0` when `fm1` is commensurate
//! with the stage-2 carrier, as `3 fm1 = 1976 fc2` in case 2). The line is then folded
//! with [`fold_line`](crate::spectrum::fold_line), amplitude `2 |c|`, exactly as in
//! [`super::newmark`].
//!
//! ## Fixed path
//! The ring bodies' motion on the lattice, rebuilt from the contact solution through the
//! modes, carried into the inertial frame at a sensor on the housing
//! ([`fixed_lines`], [`fixed_signal`]; [`crate::lumped::fixed`]).
//!
//! ## Tooth faults
//! A stage with a tooth fault ([`crate::gearbox::fault`]) has its dips every `Z` mesh periods
//! (`Z` the faulty member's teeth: the sun's, the planet's, or the ring's, whose `fm / Zr` is
//! the carrier frequency), so its contacts vary at `fm / Z` and its axis counts orders of
//! `fm / Z` instead of `fm`: lattice order `n = k Z + r` is mesh harmonic `k` with fault order
//! `r`, and every order in between is kept. The plus grows with it (`K1 Z` along the axis, a
//! band `T Z` wide across it); its healthy contacts convolve at `n = +-h Z`, its faulty ones
//! with every order of their stiffness, complex and not even, the lowered mean included
//! (`refined` module). The blocks `G` are those of the finer frequencies; nothing else
//! changes. The sensor reads such a design by bin ([`Reading::Bin`], as the Newmark record's
//! FFT does): line `(k, q, l, r)` is at `index = (k Zr + q) fc / f0 + l ... + r f_fault / f0`
//! on the fault-refined grid ([`crate::spectrum::FrequencyGrid::with_faults`]), and a term
//! of order `n` at `n Zr fc / (Z f0)`. The stability check is the healthy waveforms' (orders of
//! `fm`); the fault's own orders are not checked. Measured against Newmark extrapolated to a
//! zero step (`cargo test --release --test integration faults:: -- --nocapture`): single-stage sun, planet
//! and ring faults of depth 0.3 agree to 4e-8 within 20 dB of the strongest line and 6e-7
//! within 60 dB; case 1 with a stage-1 sun fault to 5e-8 and 1.3e-6 on both stages.
//!
//! ## Stability
//! HB finds the periodic solution whether or not it is stable. Before solving, each stage's
//! principal and sum-type combination parametric resonances of the mean system's elastic modes
//! are checked to first order (method of multiple scales, [`parametric_margin`]); a design
//! inside or within [`HbSettings::stability_margin`] of an instability tongue is an error
//! ([`HbError::Unstable`]).

mod complex;
mod config;
mod error;
mod fixed;
mod gmres;
mod job;
mod kernels;
mod lattice;
mod operator;
mod pool;
mod refined;
mod sensor;
mod stability;
mod state;
mod steady;

pub use config::{HbSettings, Reading};
pub use error::HbError;
pub use fixed::{fixed_lines, fixed_lines_by, fixed_signal};
pub use job::{lines_on, run, run_with, solve_contacts, steady_state};
pub use lattice::Lattice;
pub use stability::parametric_margin;
pub use state::{ContactSolution, HbOutcome};
pub use steady::SteadyState;
