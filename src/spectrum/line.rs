//! The line type, the output range and the phasing threshold (conventions: [`super`]).

/// Which lines to compute: mesh harmonics `k = 1..=harmonics` (and `k = 0` for the
/// cross-stage lines `l = 1..=intermod` of a stage with other-stage orders), carrier sidebands
/// `q = -sidebands..=sidebands`, stage-2 mesh harmonics `l = -intermod..=intermod` modulating
/// stage 1, and for a stage with a sun or planet tooth fault the fault orders
/// `r = -faults..=faults` ([`crate::gearbox::fault`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputRange {
    /// Mesh harmonics `K` (`k = 1..=K`). The models' mesh vibration holds these harmonics.
    pub harmonics: u32,
    /// Carrier sidebands `Q` (`q = -Q..=Q`).
    pub sidebands: u32,
    /// Intermodulation orders `L` (`l = -L..=L`); also the harmonics of the stage-2
    /// modulation of stage 1.
    pub intermod: u32,
    /// Fault orders `R` (`r = -R..=R`) of a stage with a sun or planet tooth fault.
    pub faults: u32,
}

impl Default for OutputRange {
    fn default() -> Self {
        OutputRange {
            harmonics: 3,
            sidebands: 6,
            intermod: 3,
            faults: DEFAULT_FAULT_ORDERS,
        }
    }
}

/// Fault orders of the default output range.
pub const DEFAULT_FAULT_ORDERS: u32 = 6;

/// Largest orders accepted (beyond them the line count is not useful).
pub const MAX_ORDER: u32 = 1000;

/// An output order outside its allowed range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{setting} = {value}: must be from {lo} to {hi}")]
pub struct RangeError {
    /// Which order: `harmonics`, `sidebands`, `intermod` or `faults`.
    pub setting: &'static str,
    /// The value given.
    pub value: i64,
    /// Smallest allowed value.
    pub lo: u32,
    /// Largest allowed value ([`MAX_ORDER`]).
    pub hi: u32,
}

impl OutputRange {
    /// The range of the given orders, checked: `harmonics` from 1, `sidebands` and
    /// `intermod` from 0, each at most [`MAX_ORDER`]. The one check of specs and the CLI.
    pub fn new(harmonics: i64, sidebands: i64, intermod: i64) -> Result<Self, RangeError> {
        let order = |setting, value: i64, lo: u32| {
            if value < i64::from(lo) || value > i64::from(MAX_ORDER) {
                Err(RangeError {
                    setting,
                    value,
                    lo,
                    hi: MAX_ORDER,
                })
            } else {
                Ok(value as u32)
            }
        };
        Ok(OutputRange {
            harmonics: order("harmonics", harmonics, 1)?,
            sidebands: order("sidebands", sidebands, 0)?,
            intermod: order("intermod", intermod, 0)?,
            faults: DEFAULT_FAULT_ORDERS,
        })
    }

    /// The range with `faults` fault orders, checked like the other orders (0 to
    /// [`MAX_ORDER`]).
    pub fn with_faults(self, faults: i64) -> Result<Self, RangeError> {
        if faults < 0 || faults > i64::from(MAX_ORDER) {
            return Err(RangeError {
                setting: "faults",
                value: faults,
                lo: 0,
                hi: MAX_ORDER,
            });
        }
        Ok(OutputRange {
            faults: faults as u32,
            ..self
        })
    }

    /// Lines per job at most, counting the fault orders of both stages (for sizing buffers
    /// and row groups of sweeps that may have faults).
    pub fn line_count_with_faults(&self, stages: usize) -> usize {
        self.line_count(stages) * (2 * self.faults as usize + 1)
    }

    /// Number of lines of a gearbox with `stages` stages (before filtering), fault orders
    /// aside: `H (2S + 1)` for one stage; for two, stage 1's `H (2S + 1) (2I + 1)` and its
    /// cross-stage lines `(0, q, l > 0)`, `(2S + 1) I`, and stage 2's `H (2S + 1)` (`H`
    /// harmonics, `S` sidebands, `I` intermodulation orders).
    pub fn line_count(&self, stages: usize) -> usize {
        let kq = self.harmonics as usize * (2 * self.sidebands as usize + 1);
        match stages {
            1 => kq,
            _ => kq * (2 * self.intermod as usize + 1) + self.cross_stage_count() + kq,
        }
    }

    /// Lines of the lumped model for `stages` stages: stage 2 of two also has the stage-1
    /// orders `l` and its own cross-stage lines ([`super::LineList::lumped`]), so both stages
    /// have `H (2S + 1) (2I + 1) + (2S + 1) I`: `2 (2S + 1) (H (2I + 1) + I)` lines for two.
    pub fn lumped_line_count(&self, stages: usize) -> usize {
        let kq = self.harmonics as usize * (2 * self.sidebands as usize + 1);
        match stages {
            1 => kq,
            _ => 2 * (kq * (2 * self.intermod as usize + 1) + self.cross_stage_count()),
        }
    }

    /// Cross-stage lines `(0, q, l)`, `q = -S..=S`, `l = 1..=I`, of one stage with
    /// other-stage orders, fault orders aside: `(2S + 1) I`.
    pub fn cross_stage_count(&self) -> usize {
        (2 * self.sidebands as usize + 1) * self.intermod as usize
    }
}

/// Phasing factors at or below this are zero to rounding: such lines are cancelled by the
/// planet phasing and are not written by default.
pub const ZERO_PHASING: f64 = 1e-9;

/// One spectral line: its origin's own contribution (`amplitude`, `phase_rad`) and what its
/// sensor reads at its frequency (`sensor_amplitude`, `sensor_phase_rad`: every term of the
/// model at that frequency, both stages and every label; `shared` rows of the table meet
/// there). A line made alone reads its own contribution ([`Line::alone`]) until the model
/// fills the sensor reading ([`super::reading`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Line {
    /// 1 or 2: the stage whose mesh the line belongs to.
    pub stage: u8,
    /// Mesh harmonic of that stage (0: a cross-stage line, the other stage's order `l > 0`
    /// seen through this stage).
    pub k: i32,
    /// Carrier sideband order of that stage.
    pub q: i32,
    /// Mesh harmonic of the other stage (0 when none).
    pub l: i32,
    /// Order of the stage's fault frequency (0 for fault-free lines; see
    /// [`crate::gearbox::fault`]); on a lumped stage-2 line of a design whose stage 2 has no
    /// sun or planet fault, the order of stage 1's, carried through the shaft.
    pub r: i32,
    /// Frequency in the inertial frame, Hz.
    pub freq_hz: f64,
    /// Single-sided amplitude.
    pub amplitude: f64,
    /// Phase, rad, in `(-pi, pi]`.
    pub phase_rad: f64,
    /// Planet phasing factor `P = |sum W_i e^{-j phase_i}| / sum W_i` in `[0, 1]`.
    pub phasing: f64,
    /// The sensor's index (0 with one sensor).
    pub sensor: u8,
    /// What the sensor reads at the line's frequency: single-sided amplitude.
    pub sensor_amplitude: f64,
    /// ... and its phase, rad, in `(-pi, pi]`.
    pub sensor_phase_rad: f64,
    /// How many rows of the table (this line's job, model and sensor) share the frequency
    /// (1 for a line alone).
    pub shared: u16,
}

impl Line {
    /// The line read alone: the sensor reads its own contribution (`shared = 1`).
    pub fn alone(mut self) -> Line {
        self.sensor_amplitude = self.amplitude;
        self.sensor_phase_rad = self.phase_rad;
        self.shared = 1;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_are_checked_at_both_ends() {
        assert_eq!(
            OutputRange::new(3, 6, 3),
            Ok(OutputRange {
                harmonics: 3,
                sidebands: 6,
                intermod: 3,
                faults: DEFAULT_FAULT_ORDERS,
            })
        );
        assert!(OutputRange::new(1, 0, 0).is_ok());
        assert!(OutputRange::new(1000, 1000, 1000).is_ok());
        let e = OutputRange::new(0, 6, 3).unwrap_err();
        assert_eq!(e.to_string(), "harmonics = 0: must be from 1 to 1000");
        assert_eq!(OutputRange::new(3, -1, 3).unwrap_err().setting, "sidebands");
        assert_eq!(OutputRange::new(3, 6, 1001).unwrap_err().value, 1001);
        assert!(OutputRange::new(3, 6, i64::MAX).is_err());
        let r = OutputRange::default();
        assert_eq!(r.with_faults(0).unwrap().faults, 0);
        assert_eq!(r.with_faults(-1).unwrap_err().setting, "faults");
        assert_eq!(r.with_faults(1001).unwrap_err().value, 1001);
    }
}
