//! The integration tests: one binary, so a library change relinks once.
//!
//! Tiers: a plain `cargo test` runs the fast tier (about 90 s of running on 2 cores); the slow
//! tests are `#[ignore = "slow: ..."]` and run with `cargo test -- --include-ignored`, as
//! `scripts/test.sh` (CI) does. A slow test that regenerates a stored reference under
//! `tests/data/` writes it back with `GEARSWEEP_BLESS=1`.
//!
//! Contents:
//! - [`aliasing`]: a signal rate below twice a line is said by signal, plan and run.
//! - [`analysis`]: line queries against the output range, undefined indices, printed tables
//!   (`--model both`, `--threshold-db`, units), `plot spectrum --stage`, `--where`.
//! - [`architecture`]: module and file dependencies point one way; names spelled once.
//! - [`cli`]: the real binary's outputs, exit codes and one-line errors.
//! - [`design`]: plausibility (centre distance, bodies from geometry, warnings), `classify` of
//!   a gearbox stage, group B's wording, a one-stage gearbox through every command.
//! - [`diff`]: `gearsweep diff` on equal runs and on every kind of difference.
//! - [`docs`]: the dataset and parameter docs list the code's tables; links resolve.
//! - [`faults`]: local tooth faults against the time signal's FFT and closed forms.
//! - [`fixed`]: the fixed transfer path (the ring's inertial acceleration) against Parker's
//!   rule, Newmark and its time signals.
//! - [`gearbox`]: kinematics, presets, assembly, overrides and validation.
//! - [`help`]: every `--help` against the code.
//! - [`interrupt`]: SIGINT, SIGTERM and SIGKILL during a run keep the finished jobs.
//! - [`lumped`]: the lumped model's modes, the Newmark integrators, the selection rule.
//! - [`lumped_harmonic`]: the harmonic balance against RK4, Newmark and the phasing.
//! - [`lumped_modal_table`]: natural frequencies against a published table.
//! - [`lumped_numerics`]: the lumped numbers depend on the gearbox only.
//! - [`lumped_statics`]: statics and geometry against closed forms.
//! - [`params`]: `gearsweep params --toml` reads back as its preset.
//! - [`paths`]: transfer paths (cosine, the stage gain, the fixed path's refusal) and
//!   several sensors against the FFT of their signals and shifted designs.
//! - [`phenomenological`]: the analytic model against independent computations.
//! - [`plan`]: `gearsweep plan` against real runs: rows, bytes, time, hints.
//! - [`plot`]: every figure rendered by the binary, parsed and counted.
//! - [`reliability`]: kills, write failures, concurrent processes, fuzzed specs.
//! - [`sensor_reading`]: the sensor reading against the FFT of the written signal and Newmark.
//! - [`shards`]: sharded sweeps in one shared directory.
//! - [`signal`]: `gearsweep signal` against the line table.
//! - [`signals_columns`]: the signals table carries the swept parameters' columns.
//! - [`signals_table`]: a sweep's `signals` table against its jobs' models.
//! - [`statistics`]: tolerance draws, Sobol' specs and the commands' errors.
//! - [`sweep`]: plans, specs, runs, resume, refusals end to end.
//! - [`crossstage`]: the cross-stage lines `k = 0` against Newmark, the steady-state
//!   signal's FFT, the kinematics and the closed-form counts.
//! - [`common`]: shared helpers (the binary, scratch directories, test designs).

mod aliasing;
mod analysis;
mod architecture;
mod cli;
mod common;
mod crossstage;
mod design;
mod diff;
mod docs;
mod faults;
mod fixed;
mod fixed_route;
mod gearbox;
mod help;
mod interrupt;
mod lumped;
mod lumped_harmonic;
mod lumped_modal_table;
mod lumped_numerics;
mod lumped_statics;
mod params;
mod paths;
mod phenomenological;
mod plan;
mod plot;
mod reliability;
mod sensor_reading;
mod shards;
mod signal;
mod signals_columns;
mod signals_table;
mod statistics;
mod sweep;
