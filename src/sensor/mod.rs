//! What the sensor on the ring reads of each planet: the transfer path from a planet's
//! ring contact to the sensor, per stage, built once per design ([`SensorPath`]) and used by
//! every model that reads the sensor (the phenomenological lines and their synthesis, the
//! harmonic balance's lines and steady-state signal, the Newmark record).
//!
//! - [`path`]: [`TransferPath`] (a path's gain over one carrier revolution and its Fourier
//!   coefficients) and [`Path`], the paths a stage can have.
//! - [`hann`]: the Hann lobe of width `window_factor Tc / N` (the paper's transmission
//!   window), today's only path.
//! - [`fixed`]: a sensor fixed to the housing: its [`fixed::Direction`], its place per stage
//!   ([`fixed::FixedStage`]) and the quasi-static rigid ring the phenomenological model reads
//!   it through ([`fixed::QuasiStaticRing`]).
//! - [`stage`]: [`StagePath`] (one stage's path, its planets' weights and angles, the phase
//!   reference) and [`SensorPath`] (every stage's).
//!
//! A new kind of path is a new type implementing [`TransferPath`] and a variant of [`Path`];
//! the models read it through [`StagePath`] and need no change of their own.

pub mod fixed;
pub mod hann;
pub mod path;
pub mod stage;

pub use hann::HannWindow;
pub use path::{Path, TransferPath};
pub use stage::{SensorPath, StagePath};
