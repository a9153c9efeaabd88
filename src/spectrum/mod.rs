//! Spectral lines and the concepts both models share to compute them.
//!
//! A line is a term of the sensor signal `A cos(2 pi f t + phi)` labelled by the stage whose
//! mesh it belongs to and by its orders: stage-1 lines sit at `f = k fp1 + q fc1 + l fp2`,
//! stage-2 lines at `f = k fp2 + q fc2` (`l = 0`). `f` is reported as `|f|`; a term whose
//! formula gives a negative frequency is folded with its phase negated ([`fold_line`]).
//!
//! - [`arg`]: the phase of a line, `atan2` without libm (within 2 ulp).
//! - [`mod@line`]: [`Line`], the [`OutputRange`] of orders to compute, [`ZERO_PHASING`].
//! - [`grid`]: the [`FrequencyGrid`] (every line frequency is a multiple of one base
//!   frequency `f0`, the inverse of the sensor signal's period) and [`fold_line`].
//! - [`lines`]: the [`LineList`]: which lines a design has for an output range, their
//!   frequency index and planet phasing factor. The phenomenological model gives each its
//!   analytic amplitude; the lumped model reads each from the FFT of its simulated signal.
//! - [`reading`]: the sensor reading of a job's lines ([`read_sensor`]): what the sensor
//!   measures at each line's frequency, every term there summed.

pub mod arg;
pub mod grid;
pub mod line;
pub mod lines;
pub mod reading;

pub use grid::{fold_line, fold_term, phase_of, FrequencyGrid};
pub use line::{Line, OutputRange, RangeError, MAX_ORDER, ZERO_PHASING};
pub use lines::{LineList, LineTerm};
pub use reading::{read_sensor, sum_rows};
