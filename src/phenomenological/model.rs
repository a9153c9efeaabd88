//! The analytic line spectrum of the phenomenological model (see the module docs).

use super::window::HannWindow;
use crate::gearbox::{Design, IntermodPairing, MeshVibration, StageDesign};
use crate::group::Group;
use crate::mesh::HelicalMesh;
use crate::spectrum::{Line, OutputRange, ZERO_PHASING};
use rustfft::num_complex::Complex64;

/// `e^{-j angle}` for an angle in degrees, reduced exactly first.
fn cis_neg_deg(angle_deg: f64) -> Complex64 {
    let a = angle_deg.rem_euclid(360.0).to_radians();
    Complex64::new(a.cos(), -a.sin())
}

/// Frequency `|index| f0` and phase in `(-pi, pi]` of the single-sided line of a term with
/// two-sided coefficient `c` at `index f0` (a negative frequency folds with its phase negated).
pub fn fold(index: i64, c: Complex64, f0: f64) -> (f64, f64) {
    let (freq, phase) = if index < 0 {
        (-(index as f64) * f0, -c.arg())
    } else {
        (index as f64 * f0, c.arg())
    };
    let phase = if phase <= -std::f64::consts::PI {
        phase + std::f64::consts::TAU
    } else {
        phase
    };
    (freq, phase)
}

/// Every line frequency is an integer multiple of a base frequency `f0`: `fc1 = p f0`,
/// `fc2 = r f0` with `r / p = Zs2 / (Zs2 + Zr2)` in lowest terms. The sensor signal is periodic
/// with period `1 / f0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyGrid {
    /// `f0`, Hz.
    pub base_hz: f64,
    /// `fc1 / f0`.
    pub p: i64,
    /// `fc2 / f0` (0 for a single stage).
    pub r: i64,
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.abs()
    } else {
        gcd(b, a % b)
    }
}

impl FrequencyGrid {
    /// The grid of a design.
    pub fn new(design: &Design) -> Self {
        let fc1 = design.stages[0].carrier_hz;
        match design.stages.get(1) {
            None => FrequencyGrid {
                base_hz: fc1,
                p: 1,
                r: 0,
            },
            Some(s2) => {
                let zs = i64::from(s2.sun_teeth);
                let zsum = zs + i64::from(s2.ring_teeth);
                let g = gcd(zs, zsum);
                let p = zsum / g;
                FrequencyGrid {
                    base_hz: fc1 / p as f64,
                    p,
                    r: zs / g,
                }
            }
        }
    }
}

/// Per-stage data, precomputed for one output range.
#[derive(Debug, Clone)]
struct StageModel {
    index: u8,
    group: Group,
    zr: i64,
    /// `fc / f0`.
    carrier_units: i64,
    spacing_deg: Vec<f64>,
    weights: Vec<f64>,
    weight_sum: f64,
    window: HannWindow,
    theta1: f64,
    /// `beta_k`, `k = 1..=K`.
    beta: Vec<Complex64>,
    /// Stage-2 ring teeth and per-planet stage-2 angles of the modulation (stage 1 of two).
    mod_zr: i64,
    mod_spacing_deg: Vec<f64>,
    /// `g_l`, `l = 1..=L` (empty: no intermodulation).
    g: Vec<Complex64>,
    /// `e^{-j k Zr psi_i}`, `[i][k - 1]`.
    tab_k: Vec<Complex64>,
    /// `e^{-j q psi_i}`, `[i][q + Q]`.
    tab_q: Vec<Complex64>,
    /// `e^{-j l Zr2 psi_i2}`, `[i][l + L]`.
    tab_l: Vec<Complex64>,
    /// `alpha_q e^{-j q theta_1}`, `[q + Q]`.
    alpha_q: Vec<Complex64>,
}

fn mesh_coefficients(s: &StageDesign, count: usize) -> Vec<Complex64> {
    match &s.mesh_vibration {
        MeshVibration::Waveform => {
            let m = HelicalMesh {
                profile: s.profile_contact_ratio,
                overlap: s.overlap_ratio,
            };
            (1..=count as i64)
                .map(|k| Complex64::new(m.harmonic(k), 0.0))
                .collect()
        }
        MeshVibration::Explicit(h) => (0..count)
            .map(|k| match h.get(k) {
                Some(&(a, ph)) => Complex64::from_polar(0.5 * a, ph),
                None => Complex64::new(0.0, 0.0),
            })
            .collect(),
    }
}

impl StageModel {
    fn n(&self) -> usize {
        self.spacing_deg.len()
    }

    fn l_max(&self) -> i64 {
        self.g.len() as i64
    }

    fn beta(&self, k: i64) -> Complex64 {
        match k {
            0 => Complex64::new(0.0, 0.0),
            k if k > 0 => self.beta.get(k as usize - 1).copied().unwrap_or_default(),
            k => self
                .beta
                .get((-k) as usize - 1)
                .map(|b| b.conj())
                .unwrap_or_default(),
        }
    }

    fn g(&self, l: i64) -> Complex64 {
        match l {
            0 => Complex64::new(1.0, 0.0),
            l if l > 0 => self.g.get(l as usize - 1).copied().unwrap_or_default(),
            l => self
                .g
                .get((-l) as usize - 1)
                .map(|b| b.conj())
                .unwrap_or_default(),
        }
    }

    /// `sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]}` (direct, any orders).
    fn phasing_sum(&self, k: i64, q: i64, l: i64) -> Complex64 {
        (0..self.n())
            .map(|i| {
                let mut deg = ((k * self.zr + q) as f64 * self.spacing_deg[i]).rem_euclid(360.0);
                if l != 0 {
                    deg += (l * self.mod_zr) as f64 * self.mod_spacing_deg[i];
                }
                self.weights[i] * cis_neg_deg(deg)
            })
            .sum()
    }

    /// Two-sided complex coefficient of term `(k, q, l)` (direct, any orders).
    fn term(&self, k: i64, q: i64, l: i64) -> Complex64 {
        let a = self.window.alpha(q) * Complex64::from_polar(1.0, -(q as f64) * self.theta1);
        a * self.beta(k) * self.g(l) * self.phasing_sum(k, q, l)
    }
}

/// The phenomenological model of one design for one output range.
#[derive(Debug, Clone)]
pub struct Model {
    stages: Vec<StageModel>,
    grid: FrequencyGrid,
    range: OutputRange,
}

impl Model {
    /// Builds the model. The mesh vibrations hold `range.harmonics` harmonics, the stage-2
    /// modulation of stage 1 `range.intermod` harmonics.
    pub fn new(design: &Design, range: &OutputRange) -> Self {
        let grid = FrequencyGrid::new(design);
        let k_max = range.harmonics as usize;
        let q_max = range.sidebands as i64;
        let two = design.stages.len() == 2;
        let l_max = if two { range.intermod as usize } else { 0 };
        let paired = match design.phenomenological.intermod_pairing {
            IntermodPairing::Paired => true,
            IntermodPairing::Common => false,
            IntermodPairing::Auto => {
                two && design.stages[0].planets() == design.stages[1].planets()
            }
        };
        let depth = design.phenomenological.intermod_depth;
        let stages = design
            .stages
            .iter()
            .enumerate()
            .map(|(si, s)| {
                let n = s.planets();
                let modulated = si == 0 && two;
                let (mod_zr, mod_spacing_deg, g) = if modulated {
                    let s2 = &design.stages[1];
                    let sp = if paired {
                        s2.spacing_deg.clone()
                    } else {
                        vec![0.0; n]
                    };
                    let g = mesh_coefficients(s2, l_max)
                        .into_iter()
                        .map(|b| b * depth)
                        .collect();
                    (i64::from(s2.ring_teeth), sp, g)
                } else {
                    (0, vec![0.0; n], Vec::new())
                };
                let zr = i64::from(s.ring_teeth);
                let window = HannWindow {
                    rho: s.window_factor / n as f64,
                };
                let theta1 = s.sensor_angle_rad;
                let lm = g.len() as i64;
                let mut tab_k = Vec::with_capacity(n * k_max);
                let mut tab_q = Vec::with_capacity(n * (2 * q_max as usize + 1));
                let mut tab_l = Vec::with_capacity(n * (2 * lm as usize + 1));
                for (&psi, &psi2) in s.spacing_deg.iter().zip(&mod_spacing_deg) {
                    tab_k.extend(
                        (1..=k_max as i64).map(|k| cis_neg_deg(((k * zr) as f64 * psi) % 360.0)),
                    );
                    tab_q.extend((-q_max..=q_max).map(|q| cis_neg_deg(q as f64 * psi)));
                    tab_l.extend(
                        (-lm..=lm).map(|l| cis_neg_deg(((l * mod_zr) as f64 * psi2) % 360.0)),
                    );
                }
                let alpha_q = (-q_max..=q_max)
                    .map(|q| window.alpha(q) * Complex64::from_polar(1.0, -(q as f64) * theta1))
                    .collect();
                StageModel {
                    index: s.index,
                    group: s.classification.group,
                    zr,
                    carrier_units: if si == 0 { grid.p } else { grid.r },
                    weight_sum: s.load_share.iter().sum(),
                    weights: s.load_share.clone(),
                    spacing_deg: s.spacing_deg.clone(),
                    window,
                    theta1,
                    beta: mesh_coefficients(s, k_max),
                    mod_zr,
                    mod_spacing_deg,
                    g,
                    tab_k,
                    tab_q,
                    tab_l,
                    alpha_q,
                }
            })
            .collect();
        Model {
            stages,
            grid,
            range: *range,
        }
    }

    /// The frequency grid.
    pub fn grid(&self) -> FrequencyGrid {
        self.grid
    }

    /// The output range the model was built for.
    pub fn range(&self) -> OutputRange {
        self.range
    }

    /// Number of stages.
    pub fn stage_count(&self) -> usize {
        self.stages.len()
    }

    /// The group of stage `stage` (1-based).
    pub fn group(&self, stage: u8) -> Group {
        self.stages[stage as usize - 1].group
    }

    /// Frequency of term `(k, q, l)` of a stage in units of `f0` (may be negative).
    pub fn freq_index(&self, stage: u8, k: i64, q: i64, l: i64) -> i64 {
        let s = &self.stages[stage as usize - 1];
        let mut idx = (k * s.zr + q) * s.carrier_units;
        if l != 0 {
            idx += l * s.mod_zr * self.grid.r;
        }
        idx
    }

    /// Two-sided complex coefficient of term `(k, q, l)` of a stage, for any orders (`q`
    /// outside the output range included; `k` and `l` beyond the mesh harmonics give 0).
    pub fn term(&self, stage: u8, k: i64, q: i64, l: i64) -> Complex64 {
        self.stages[stage as usize - 1].term(k, q, l)
    }

    /// The single-sided line of term `(k, q, l)` of a stage, computed directly from the
    /// closed forms (no precomputed tables): the reference for [`Model::spectrum_into`].
    pub fn line(&self, stage: u8, k: i64, q: i64, l: i64) -> Line {
        let c = self.term(stage, k, q, l);
        let (freq_hz, phase_rad) = fold(self.freq_index(stage, k, q, l), c, self.grid.base_hz);
        Line {
            stage,
            k: k as i32,
            q: q as i32,
            l: l as i32,
            freq_hz,
            amplitude: 2.0 * c.norm(),
            phase_rad,
            phasing: self.phasing(stage, k, q, l),
        }
    }

    /// Planet phasing factor `P` of term `(k, q, l)` of a stage.
    pub fn phasing(&self, stage: u8, k: i64, q: i64, l: i64) -> f64 {
        let s = &self.stages[stage as usize - 1];
        s.phasing_sum(k, q, l).norm() / s.weight_sum
    }

    /// The paper's phase bookkeeping (Tables 3-5) of planet `planet` (0-based) for term
    /// `(k, q, l)`: the phases of terms (I) `k Zr psi_i`, (II) `q psi_i` and (III)
    /// `l Zr2 psi_i2`, in turns in `[0, 1)`. The term's exponent is `-2 pi` times their sum.
    pub fn phase_terms(&self, stage: u8, planet: usize, k: i64, q: i64, l: i64) -> [f64; 3] {
        let s = &self.stages[stage as usize - 1];
        let psi = s.spacing_deg[planet];
        let t = |x: f64| (x / 360.0).rem_euclid(1.0);
        [
            t((k * s.zr) as f64 * psi),
            t(q as f64 * psi),
            t((l * s.mod_zr) as f64 * s.mod_spacing_deg[planet]),
        ]
    }

    /// The full two-sided spectrum at frequency `index * f0`: the sum of every term of the
    /// signal at that frequency (all `q`, all signs of `k` and `l`). This is what an FFT of the
    /// synthesized signal measures.
    pub fn coefficient_at(&self, index: i64) -> Complex64 {
        let mut total = Complex64::new(0.0, 0.0);
        for s in &self.stages {
            let k_max = s.beta.len() as i64;
            let lm = s.l_max();
            for k in (-k_max..=k_max).filter(|&k| k != 0) {
                for l in -lm..=lm {
                    let rem = index - l * s.mod_zr * self.grid.r;
                    if rem % s.carrier_units == 0 {
                        let q = rem / s.carrier_units - k * s.zr;
                        total += s.term(k, q, l);
                    }
                }
            }
        }
        total
    }

    /// Appends every line of the output range to `out`: stage 1 `(k, q, l)` for
    /// `k = 1..=K, q = -Q..=Q, l = -L..=L`, then stage 2 `(k, q, 0)`. Lines with phasing factor
    /// at or below [`ZERO_PHASING`] are skipped unless `keep_cancelled`. Allocates nothing
    /// beyond `out`'s growth.
    pub fn spectrum_into(&self, keep_cancelled: bool, out: &mut Vec<Line>) {
        let f0 = self.grid.base_hz;
        let q_max = self.range.sidebands as i64;
        let nq = 2 * q_max as usize + 1;
        for s in &self.stages {
            let n = s.n();
            let k_max = s.beta.len();
            let lm = s.l_max();
            let nl = 2 * lm as usize + 1;
            let inv_w = 1.0 / s.weight_sum;
            let zero2 = (ZERO_PHASING * s.weight_sum).powi(2);
            for k in 1..=k_max {
                let beta = s.beta[k - 1];
                for (qi, q) in (-q_max..=q_max).enumerate() {
                    let aqb = s.alpha_q[qi] * beta;
                    for (li, l) in (-lm..=lm).enumerate() {
                        let mut sum = Complex64::new(0.0, 0.0);
                        for i in 0..n {
                            sum += s.weights[i]
                                * (s.tab_k[i * k_max + k - 1] * s.tab_q[i * nq + qi])
                                * s.tab_l[i * nl + li];
                        }
                        // |sum| without hypot; cancelled lines stop at the squared test.
                        let sum2 = sum.re * sum.re + sum.im * sum.im;
                        if sum2 <= zero2 && !keep_cancelled {
                            continue;
                        }
                        let phasing = sum2.sqrt() * inv_w;
                        let c = aqb * s.g(l) * sum;
                        let k = k as i64;
                        let idx = (k * s.zr + q) * s.carrier_units + l * s.mod_zr * self.grid.r;
                        let (freq, phase) = fold(idx, c, f0);
                        out.push(Line {
                            stage: s.index,
                            k: k as i32,
                            q: q as i32,
                            l: l as i32,
                            freq_hz: freq,
                            amplitude: 2.0 * (c.re * c.re + c.im * c.im).sqrt(),
                            phase_rad: phase,
                            phasing,
                        });
                    }
                }
            }
        }
    }

    /// Every line of the output range (see [`Model::spectrum_into`]).
    pub fn spectrum(&self, keep_cancelled: bool) -> Vec<Line> {
        let mut out = Vec::with_capacity(self.range.line_count(self.stages.len()));
        self.spectrum_into(keep_cancelled, &mut out);
        out
    }

    /// Per stage: `(fc / f0, Zr, spacing, weights, window, theta1, beta, mod, g)` for the
    /// synthesis.
    pub(crate) fn synthesis_view(&self) -> Vec<SynthStage<'_>> {
        self.stages
            .iter()
            .map(|s| SynthStage {
                carrier_units: s.carrier_units,
                zr: s.zr,
                spacing_deg: &s.spacing_deg,
                weights: &s.weights,
                window: s.window,
                theta1: s.theta1,
                beta: &s.beta,
                mod_mesh_units: s.mod_zr * self.grid.r,
                mod_zr: s.mod_zr,
                mod_spacing_deg: &s.mod_spacing_deg,
                g: &s.g,
            })
            .collect()
    }
}

/// What the time-domain synthesis needs of a stage.
pub(crate) struct SynthStage<'a> {
    pub carrier_units: i64,
    pub zr: i64,
    pub spacing_deg: &'a [f64],
    pub weights: &'a [f64],
    pub window: HannWindow,
    pub theta1: f64,
    pub beta: &'a [Complex64],
    pub mod_mesh_units: i64,
    pub mod_zr: i64,
    pub mod_spacing_deg: &'a [f64],
    pub g: &'a [Complex64],
}
