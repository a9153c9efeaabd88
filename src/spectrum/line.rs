//! The line type, the output range and the phasing threshold (conventions: [`super`]).

/// Which lines to compute: mesh harmonics `k = 1..=harmonics`, carrier sidebands
/// `q = -sidebands..=sidebands`, stage-2 mesh harmonics `l = -intermod..=intermod` modulating
/// stage 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputRange {
    /// Mesh harmonics `K` (`k = 1..=K`). The models' mesh vibration holds these harmonics.
    pub harmonics: u32,
    /// Carrier sidebands `Q` (`q = -Q..=Q`).
    pub sidebands: u32,
    /// Intermodulation orders `L` (`l = -L..=L`); also the harmonics of the stage-2
    /// modulation of stage 1.
    pub intermod: u32,
}

impl Default for OutputRange {
    fn default() -> Self {
        OutputRange {
            harmonics: 3,
            sidebands: 6,
            intermod: 3,
        }
    }
}

/// Largest orders accepted (beyond them the line count is not useful).
pub const MAX_ORDER: u32 = 1000;

impl OutputRange {
    /// Checks the orders; the error names the setting.
    pub fn validate(&self) -> Result<(), String> {
        if self.harmonics == 0 || self.harmonics > MAX_ORDER {
            return Err(format!(
                "harmonics = {}: must be from 1 to {MAX_ORDER}",
                self.harmonics
            ));
        }
        if self.sidebands > MAX_ORDER {
            return Err(format!(
                "sidebands = {}: must be from 0 to {MAX_ORDER}",
                self.sidebands
            ));
        }
        if self.intermod > MAX_ORDER {
            return Err(format!(
                "intermod = {}: must be from 0 to {MAX_ORDER}",
                self.intermod
            ));
        }
        Ok(())
    }

    /// Number of lines of a gearbox with `stages` stages (before filtering).
    pub fn line_count(&self, stages: usize) -> usize {
        let kq = self.harmonics as usize * (2 * self.sidebands as usize + 1);
        match stages {
            1 => kq,
            _ => kq * (2 * self.intermod as usize + 1) + kq,
        }
    }
}

/// Phasing factors at or below this are zero to rounding: such lines are cancelled by the
/// planet phasing and are not written by default.
pub const ZERO_PHASING: f64 = 1e-9;

/// One spectral line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// 1 or 2: the stage whose mesh the line belongs to.
    pub stage: u8,
    /// Mesh harmonic of that stage.
    pub k: i32,
    /// Carrier sideband order of that stage.
    pub q: i32,
    /// Mesh harmonic of the other stage (0 when none).
    pub l: i32,
    /// Frequency in the inertial frame, Hz.
    pub freq_hz: f64,
    /// Single-sided amplitude.
    pub amplitude: f64,
    /// Phase, rad, in `(-pi, pi]`.
    pub phase_rad: f64,
    /// Planet phasing factor `P = |sum W_i e^{-j phase_i}| / sum W_i` in `[0, 1]`.
    pub phasing: f64,
}
