//! The lumped-parameter model (paper section 2, docs/models/lumped.md).
//!
//! - [`assembly`]: `M`, the bearing and coupling stiffness, the mesh contact points as rank-one
//!   springs with their time-varying stiffness (no load).
//! - [`mod@modes`]: natural frequencies and mode families of the mean system.
//! - [`damping`]: the system's damping (modal or Rayleigh), from the design, for both solvers.
//! - [`system`]: the assembly with its modes (one eigen decomposition) and the balanced load
//!   derived from their rigid-body mode.
//! - [`newmark`]: implicit Newmark integration, fast (one factorisation, rank-one updates) and
//!   plain (refactorising every step), and one job by it: time plan, integration, the sensor
//!   signal and its lines.
//! - [`harmonic`]: the same job's lines by harmonic balance (periodic steady state in the
//!   frequency domain, no time stepping).
//! - [`fixed`]: the fixed transfer path, the ring body's acceleration at a sensor on the
//!   housing in the inertial frame (the frame change both solvers read their ring motion
//!   through).

pub mod assembly;
pub mod damping;
pub mod fixed;
pub mod harmonic;
pub mod modes;
pub mod newmark;
pub mod solve;
pub mod system;

pub use assembly::Assembly;
pub use modes::{modes, Family, Mode};
pub use solve::solve;
pub use system::System;
