//! What the sensor on the ring reads of each planet: the transfer path from a planet's
//! ring contact to the sensor, per stage, built once per design ([`SensorPath`]) and used by
//! every model that reads the sensor (the phenomenological lines and their synthesis, the
//! harmonic balance's lines and steady-state signal, the Newmark record).
//!
//! - [`path`]: [`TransferPath`] (a path's gain over one carrier revolution and its Fourier
//!   coefficients) and [`Path`], the paths a stage can have.
//! - [`hann`]: the Hann lobe of width `window_factor Tc / N` (the paper's transmission
//!   window; `sensor.path = "window"`, the default).
//! - [`cosine`]: every planet seen all the time with gain `((1 + cos theta) / 2)^p`
//!   (`sensor.path = "cosine"`).
//! - [`fixed`]: a sensor fixed to the housing: its [`fixed::Direction`], its place per stage
//!   ([`fixed::FixedStage`]) and the quasi-static rigid ring the phenomenological model reads
//!   it through ([`fixed::QuasiStaticRing`]).
//! - [`stage`]: [`StagePath`] (one stage's path to one sensor, its planets' weights and
//!   angles, the phase reference, the stage's sensor gain, whether the path has a moving and
//!   a fixed part) and [`SensorPath`] (every stage's, per sensor).
//!
//! Several sensors (`sensor.angles_deg`): sensor `j` of stage `S` sits at
//! `sensor_angle_deg_S + angles_deg[j]`, measured in the carrier's direction of rotation;
//! every model reads each sensor through its own [`SensorPath::of_sensor`].
//!
//! A new kind of path is a new type implementing [`TransferPath`] and a variant of [`Path`];
//! the models read it through [`StagePath`] and need no change of their own.

pub mod cosine;
pub mod fixed;
pub mod hann;
pub mod path;
pub mod route;
pub mod stage;

pub use cosine::CosinePath;
pub use hann::HannWindow;
pub use path::{Path, TransferPath};
pub use stage::{SensorPath, StagePath};
