//! Transfer paths: how a planet's ring force reaches the sensor as the carrier turns.

use super::cosine::CosinePath;
use super::hann::HannWindow;

/// A transfer path from a planet's ring contact to the sensor: a gain that depends on the
/// carrier phase since the planet passed the sensor, periodic in one carrier revolution.
pub trait TransferPath {
    /// The gain at carrier phase `turns` (carrier revolutions since the planet passed the
    /// sensor).
    fn value(&self, turns: f64) -> f64;
    /// The gain's Fourier coefficient `alpha_q` over one carrier revolution,
    /// `gain(turns) = sum_q alpha_q e^{j 2 pi q turns}` (real: the paths are even).
    fn alpha(&self, q: i64) -> f64;
}

/// The moving transfer paths a stage can have (the part of `sensor.path` that turns with
/// the planets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Path {
    /// The paper's transmission window: a Hann lobe per carrier revolution.
    Hann(HannWindow),
    /// Every planet seen all the time with gain `((1 + cos theta) / 2)^p`.
    Cosine(CosinePath),
}

impl TransferPath for Path {
    fn value(&self, turns: f64) -> f64 {
        match self {
            Path::Hann(w) => w.value(turns),
            Path::Cosine(c) => c.value(turns),
        }
    }

    fn alpha(&self, q: i64) -> f64 {
        match self {
            Path::Hann(w) => w.alpha(q),
            Path::Cosine(c) => c.alpha(q),
        }
    }
}
