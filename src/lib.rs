//! # gearsweep
//!
//! A parallel parameter-sweep engine for the vibration of planetary gearboxes, after
//! N. Feki, M. Karray, M. T. Khabou, F. Chaari, M. Haddar, "Frequency analysis of a two-stage
//! planetary gearbox using two different methodologies", C. R. Mecanique 345 (2017).
//!
//! ## Conventions (stated once)
//! - SI units inside (m, kg, s, N, rad); angles at the interface in degrees (`*_deg`),
//!   frequencies in Hz (`*_hz`).
//! - Planet `n` of a stage sits at `psi_n` in the carrier frame, `psi_1 = 0`; rings are fixed;
//!   the sensor sits on the ring at angle 0 of the inertial frame.
//! - Kinematics: `fc = fs Zs / (Zs + Zr)`, `fp = Zr fc`, and carrier 1 drives sun 2
//!   (`fs2 = fc1`). The operating point is the input speed of sun 1.
//! - Spectral lines are single-sided amplitudes `A` and phases `phi` of the real signal
//!   `A cos(2 pi f t + phi)`, with `t = 0` the moment planet 1 of each stage is at
//!   `sensor_angle_deg` from the sensor (paper eq. 17). The time-shift theorem is applied with
//!   its correct sign, `e^{-j (k Zr + q) psi}` (the paper's eq. 23 flips it; its eq. 26 and
//!   tables do not).
//!
//! ## Modules
//! Dependencies point one way (`tests/integration/architecture.rs` checks it, between
//! modules and between files; `docs/ARCHITECTURE.md` has the map and where a change goes):
//! `cli -> {plot, analysis, sweep} -> store`, `sweep -> {phenomenological, lumped} -> sensor
//! -> spectrum -> gearbox -> {group, mesh, param, choice}`. The physics knows nothing of
//! Parquet, rayon or clap; the store knows nothing of sweeps; only the CLI names flags.
//! - [`mod@choice`]: closed sets of named options (`choice!`): each enum owns its names.
//! - [`gearbox`]: descriptions (the TOML format), presets, the parameter [`gearbox::registry`]
//!   (one entry per parameter path: kind, unit, meaning, domain, setter; `params`,
//!   validation, `--set`, sweep axes and column types derive from it), overrides,
//!   validation into a [`gearbox::Design`], the mounting check, and the local tooth faults
//!   ([`gearbox::fault`]: which member, the kinematic fault instants per planet contact).
//! - [`param`]: parameter kinds and typed values, shared by registry, sweep and store.
//! - [`group`]: the A/B/C/D classification (paper Table 1) and its tolerances.
//! - [`mesh`]: the helical mesh stiffness waveform.
//! - [`sensor`]: the transfer path from each planet's ring contact to the sensor (the Hann
//!   window today), built once per design and read by both models.
//! - [`spectrum`]: what both models share: the line type and output range, the frequency
//!   grid, and the line list (which lines exist, their frequencies and planet phasing).
//! - [`phenomenological`]: the analytic line spectrum (paper section 3) and its time-domain
//!   synthesis.
//! - [`lumped`]: the lumped-parameter model (paper section 2): assembly, modes (one
//!   eigensolve per job), damping, Newmark integration and the harmonic balance.
//! - [`models`]: the models' names (specs, CLI, the `model` column).
//! - [`sweep`]: specs, axes, the lazy plan, jobs, the rayon executor, plan estimates.
//! - [`store`]: the Parquet dataset: the column table, atomic parts, the unit sink, writer,
//!   manifest, locks, reading, status, diff.
//! - [`analysis`]: Sobol' indices and summaries of a line over a dataset.
//! - [`plot`]: spectrum figures, sweep maps, index bars and box plots.
//! - [`cli`]: the command line: arguments in, library calls, messages and exit codes out.

#![warn(missing_docs)]

pub mod analysis;
pub mod choice;
pub mod cli;
pub mod gearbox;
pub mod group;
pub mod lumped;
pub mod mesh;
pub mod models;
pub(crate) mod panics;
pub mod param;
pub mod phenomenological;
pub mod plot;
pub mod random;
pub mod sensor;
pub mod signal;
pub mod spectrum;
pub mod store;
pub mod sweep;
