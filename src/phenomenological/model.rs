//! The analytic line spectrum of the phenomenological model (see the module docs).

use crate::gearbox::SensorSettings;
use crate::gearbox::{Design, FaultDesign, FaultMember, MeshVibration, StageDesign};
use crate::group::Group;
use crate::mesh::HelicalMesh;
use crate::sensor::{HannWindow, Path, StagePath, TransferPath};
use crate::spectrum::{fold_line, fold_term, phase_of, FrequencyGrid, Line, LineList, OutputRange};
use rustfft::num_complex::Complex64;

/// Per-stage amplitudes, precomputed for one output range (the planet geometry and phasing
/// are the [`LineList`]'s).
#[derive(Debug, Clone)]
struct StageModel {
    group: Group,
    /// The stage's moving transfer path to the sensor (`None`: a fixed path only, whose
    /// lines are all zero here).
    path: Option<Path>,
    /// The stage's sensor gain (`stageS.sensor_gain`).
    gain: f64,
    /// A ring tooth fault: it shapes every planet's window alike.
    ring_fault: Option<RingFault>,
    theta1: f64,
    /// `beta_k`, `k = 1..=K`.
    beta: Vec<Complex64>,
    /// `beta_0`, the mean of the stage's vibration signal `v` (the factor of its
    /// cross-stage lines `(0, q, l)`): 0, since `v` is a zero-mean fluctuation. Kept so that
    /// a model with a non-zero mean writes its `k = 0` lines through the same code.
    beta0: Complex64,
    /// `g_l`, `l = 1..=L` (empty: no intermodulation).
    g: Vec<Complex64>,
    /// `alpha_q e^{-j q theta_1}`, `[q + Q]`.
    alpha_q: Vec<Complex64>,
    /// Per mesh harmonic `k = -K..=K` (`[k + K]`): `sin` and `cos` of `pi rho k Zr` (the
    /// Hann lobe's `rho`; zeros for other paths) and `beta_k e^{j k Zr theta_1}`, for
    /// [`StageModel::window_sum`].
    kz_trig: Vec<(f64, f64, Complex64)>,
}

/// A ring tooth fault seen through the transfer path. Every planet passes the faulty
/// tooth `u_f` carrier turns after the sensor (the same for all planets: the tooth is fixed
/// like the sensor), so its signal is `a(u) (1 - d H(u - u_f))` with `H` the dip train in
/// carrier turns (raised cosines of width `rho_d = w / Zr`, one per turn): the fault only
/// reshapes the window, and the planet phasing of every line is the healthy one. The
/// reshaped window's coefficients are exact: `alpha'_q = alpha_q - d J_q` with
/// `J_q = int a(u) H(u - u_f) e^{-j 2 pi q u} du`, the product of two raised cosines
/// integrated term by term over their overlap ([`RingFault::coefficient`]). Through the
/// cosine path the same product is the path's finite exponential sum (integer power)
/// against each dip image in closed form, or the product integrated numerically
/// ([`crate::sensor::CosinePath::dip_coefficient`]): the tooth is seen wherever it is on the
/// ring.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RingFault {
    depth: f64,
    /// Dip width over the carrier period.
    rho_d: f64,
    /// Carrier turns from the sensor to the faulty tooth, in `[-1/2, 1/2)`.
    u_f: f64,
}

impl RingFault {
    /// The ring fault of stage `s` seen by the sensor at `sensor_rad` (planet 1's sensor
    /// angle at `t = 0`).
    fn of(s: &StageDesign, sensor_rad: f64) -> Option<RingFault> {
        let f = s.fault.as_ref()?;
        if f.member != FaultMember::Ring {
            return None;
        }
        let zr = f64::from(s.ring_teeth);
        let u = (f.centres[0][0] / zr - sensor_rad / std::f64::consts::TAU).rem_euclid(1.0);
        Some(RingFault {
            depth: f.depth,
            rho_d: f.width / zr,
            u_f: if u >= 0.5 { u - 1.0 } else { u },
        })
    }

    /// `J_q` for the window `w` (see the type's docs): `cos^2 = 1/2 + e^{2jx}/4 + e^{-2jx}/4`
    /// for both lobes gives nine exponentials, each integrated in closed form over each
    /// overlap of the window with an image of the dip.
    fn coefficient(&self, w: &HannWindow, q: i64) -> Complex64 {
        use std::f64::consts::{PI, TAU};
        let c = |a: i64| if a == 0 { 0.5 } else { 0.25 };
        let mut total = Complex64::new(0.0, 0.0);
        for n in -1..=1 {
            let uc = self.u_f + n as f64;
            let lo = (-0.5 * w.rho).max(uc - 0.5 * self.rho_d);
            let hi = (0.5 * w.rho).min(uc + 0.5 * self.rho_d);
            if lo >= hi {
                continue;
            }
            let (mid, len) = (0.5 * (lo + hi), hi - lo);
            for a in -1..=1i64 {
                for b in -1..=1i64 {
                    let omega = TAU * (a as f64 / w.rho + b as f64 / self.rho_d - q as f64);
                    let x = omega * len / TAU;
                    let sinc = if x == 0.0 {
                        1.0
                    } else {
                        (PI * x).sin() / (PI * x)
                    };
                    let phase = omega * mid - TAU * b as f64 * uc / self.rho_d;
                    total += Complex64::from_polar(c(a) * c(b) * len * sinc, phase);
                }
            }
        }
        total
    }

    /// `alpha'_q` of the path `p` reshaped by the dip.
    fn alpha(&self, p: &Path, q: i64) -> Complex64 {
        match p {
            Path::Hann(w) => Complex64::new(w.alpha(q), 0.0) - self.depth * self.coefficient(w, q),
            Path::Cosine(c) => {
                Complex64::new(c.alpha(q), 0.0)
                    - self.depth * c.dip_coefficient(self.rho_d, self.u_f, q)
            }
        }
    }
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
    fn l_max(&self) -> i64 {
        self.g.len() as i64
    }

    fn beta(&self, k: i64) -> Complex64 {
        match k {
            0 => self.beta0,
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

    /// The (reshaped, with a ring fault) path coefficient `alpha_q`, times the stage's
    /// sensor gain.
    fn alpha(&self, q: i64) -> Complex64 {
        path_alpha(self.path.as_ref(), self.ring_fault.as_ref(), self.gain, q)
    }

    /// Two-sided complex coefficient of term `(k, q, l)` with fault factor `fault_amp` and
    /// phasing sum `phasing_sum` (direct, any orders).
    fn term(&self, k: i64, q: i64, l: i64, fault_amp: f64, phasing_sum: Complex64) -> Complex64 {
        let a = self.alpha(q) * Complex64::from_polar(1.0, -(q as f64) * self.theta1);
        a * self.beta(k) * self.g(l) * fault_amp * phasing_sum
    }

    /// `sum_k alpha_(n - k Zr) e^{-j (n - k Zr) theta1} beta_k` over the mesh harmonics
    /// `k = -K..=K` (`k = 0` where the vibration has a mean): every term of carrier-frame
    /// order `n` but for its phasing and modulation. The plain Hann lobe at gain 1 takes its
    /// coefficients from the closed form with the sines of `pi rho (n - k Zr)` by angle
    /// addition (one sine per `n`, not per `k`): the sensor reading asks this for every row.
    fn window_sum(&self, n: i64, zr: i64, k_max: i64) -> Complex64 {
        let mut sum = if self.beta0 == Complex64::new(0.0, 0.0) {
            Complex64::new(0.0, 0.0)
        } else {
            self.alpha(n) * Complex64::from_polar(1.0, -(n as f64) * self.theta1) * self.beta0
        };
        match (&self.path, &self.ring_fault) {
            (Some(Path::Hann(w)), None) if self.gain == 1.0 => {
                use std::f64::consts::PI;
                let rho = w.rho;
                let (sn, cn) = (PI * rho * n as f64).sin_cos();
                let en = Complex64::from_polar(1.0, -(n as f64) * self.theta1);
                for k in (-k_max..=k_max).filter(|&k| k != 0) {
                    let q = n - k * zr;
                    let x = q as f64 * rho;
                    let (sk, ck, ek) = self.kz_trig[(k + k_max) as usize];
                    let a = if x.abs() < 1.5 || (x - x.round()).abs() <= 1e-9 * x.abs() {
                        w.alpha(q)
                    } else {
                        let sin_x = sn * ck - cn * sk;
                        0.5 * rho * sin_x / (PI * x) / (1.0 - x * x)
                    };
                    sum += a * (en * ek);
                }
            }
            _ => {
                for k in (-k_max..=k_max).filter(|&k| k != 0) {
                    let q = n - k * zr;
                    sum += self.alpha(q)
                        * Complex64::from_polar(1.0, -(q as f64) * self.theta1)
                        * self.beta(k);
                }
            }
        }
        sum
    }
}

/// `alpha_q` of the moving path `path` (0 without one), reshaped by a ring fault, times the
/// stage gain `gain` (multiplied only when it is not 1: the default is bit for bit the path's).
fn path_alpha(path: Option<&Path>, fault: Option<&RingFault>, gain: f64, q: i64) -> Complex64 {
    let Some(path) = path else {
        return Complex64::new(0.0, 0.0);
    };
    let a = match fault {
        Some(f) => f.alpha(path, q),
        None => Complex64::new(path.alpha(q), 0.0),
    };
    if gain == 1.0 {
        a
    } else {
        a * gain
    }
}

/// A class of terms of one carrier-frame order with its value: `(index, stage, n, l, r,
/// value)` ([`Model::coefficient_with`]).
type KnownClass = (i64, u8, i64, i64, i64, Complex64);

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.abs()
    } else {
        gcd(b, a % b)
    }
}

/// Everything of a design the phenomenological model reads ([`Model::new`] and its
/// [`LineList`]): two designs with equal inputs have identical spectra for any output range.
/// A sweep that varies only what the model does not read (mesh stiffness, masses, bearings,
/// lumped settings) computes its spectrum once per geometry and reuses it
/// ([`crate::sweep::job`]); a test varies every registry parameter and checks that equal
/// inputs mean equal spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInputs {
    stages: Vec<StageInputs>,
    intermod_depth: f64,
    pairing: crate::gearbox::IntermodPairing,
    sensor: SensorSettings,
}

#[derive(Debug, Clone, PartialEq)]
struct StageInputs {
    index: u8,
    sun_teeth: u32,
    ring_teeth: u32,
    spacing_deg: Vec<f64>,
    load_share: Vec<f64>,
    profile_contact_ratio: f64,
    overlap_ratio: f64,
    mesh_vibration: MeshVibration,
    window_factor: f64,
    sensor_gain: f64,
    sensor_angle_rad: f64,
    group: Group,
    carrier_hz: f64,
    fault: Option<FaultDesign>,
}

impl ModelInputs {
    /// The inputs of `design`.
    pub fn of(design: &Design) -> Self {
        ModelInputs {
            stages: design
                .stages
                .iter()
                .map(|s| StageInputs {
                    index: s.index,
                    sun_teeth: s.sun_teeth,
                    ring_teeth: s.ring_teeth,
                    spacing_deg: s.spacing_deg.clone(),
                    load_share: s.load_share.clone(),
                    profile_contact_ratio: s.profile_contact_ratio,
                    overlap_ratio: s.overlap_ratio,
                    mesh_vibration: s.mesh_vibration.clone(),
                    window_factor: s.window_factor,
                    sensor_gain: s.sensor_gain,
                    sensor_angle_rad: s.sensor_angle_rad,
                    group: s.classification.group,
                    carrier_hz: s.carrier_hz,
                    fault: s.fault.clone(),
                })
                .collect(),
            intermod_depth: design.phenomenological.intermod_depth,
            pairing: design.phenomenological.intermod_pairing,
            sensor: design.sensor.clone(),
        }
    }
}

/// The phenomenological model of one design for one output range.
#[derive(Debug, Clone)]
pub struct Model {
    /// Per sensor, per stage.
    sensors: Vec<Vec<StageModel>>,
    lines: LineList,
    /// Per stage: its tooth fault (for the synthesis).
    faults: Vec<Option<FaultDesign>>,
}

impl Model {
    /// Builds the model. The mesh vibrations hold `range.harmonics` harmonics, the stage-2
    /// modulation of stage 1 `range.intermod` harmonics.
    pub fn new(design: &Design, range: &OutputRange) -> Self {
        Model::new_reusing(design, range, None)
    }

    /// [`Model::new`], reusing the planet tables of `prev` (the model of an earlier design)
    /// that were made from the same inputs ([`LineList::new_reusing`]): the same model, with
    /// less work when a sweep changes one stage's geometry at a time.
    pub fn new_reusing(design: &Design, range: &OutputRange, prev: Option<Model>) -> Self {
        let lines = LineList::new_reusing(design, range, prev.map(|m| m.lines));
        let k_max = range.harmonics as usize;
        let q_max = range.sidebands as i64;
        let two = design.stages.len() == 2;
        let l_max = if two { range.intermod as usize } else { 0 };
        let depth = design.phenomenological.intermod_depth;
        let sensors = (0..design.sensors())
            .map(|j| {
                design
                    .stages
                    .iter()
                    .enumerate()
                    .map(|(si, s)| {
                        let g = if si == 0 && two {
                            mesh_coefficients(&design.stages[1], l_max)
                                .into_iter()
                                .map(|b| b * depth)
                                .collect()
                        } else {
                            Vec::new()
                        };
                        let sensor = StagePath::new(s, &design.sensor, j);
                        let path = sensor.path().copied();
                        let gain = sensor.stage_gain();
                        let theta1 = sensor.sensor_rad();
                        let ring_fault = RingFault::of(s, theta1);
                        let alpha_q = (-q_max..=q_max)
                            .map(|q| {
                                let a = path_alpha(path.as_ref(), ring_fault.as_ref(), gain, q);
                                a * Complex64::from_polar(1.0, -(q as f64) * theta1)
                            })
                            .collect();
                        let beta = mesh_coefficients(s, k_max);
                        let zr = i64::from(s.ring_teeth);
                        let rho = match path {
                            Some(Path::Hann(w)) => w.rho,
                            _ => 0.0,
                        };
                        let kz_trig = (-(k_max as i64)..=k_max as i64)
                            .map(|k| {
                                let b = match k {
                                    0 => Complex64::new(0.0, 0.0),
                                    k if k > 0 => beta[k as usize - 1],
                                    k => beta[(-k) as usize - 1].conj(),
                                };
                                let (sk, ck) =
                                    (std::f64::consts::PI * rho * (k * zr) as f64).sin_cos();
                                let e = Complex64::from_polar(1.0, (k * zr) as f64 * theta1);
                                (sk, ck, b * e)
                            })
                            .collect();
                        StageModel {
                            group: s.classification.group,
                            path,
                            gain,
                            ring_fault,
                            theta1,
                            beta,
                            beta0: Complex64::new(0.0, 0.0),
                            g,
                            alpha_q,
                            kz_trig,
                        }
                    })
                    .collect()
            })
            .collect();
        Model {
            sensors,
            lines,
            faults: design.stages.iter().map(|s| s.fault.clone()).collect(),
        }
    }

    /// The frequency grid.
    pub fn grid(&self) -> FrequencyGrid {
        self.lines.grid()
    }

    /// The output range the model was built for.
    pub fn range(&self) -> OutputRange {
        self.lines.range()
    }

    /// The group of stage `stage` (1-based).
    pub fn group(&self, stage: u8) -> Group {
        self.sensors[0][stage as usize - 1].group
    }

    /// How many sensors the model reads (`sensor.angles_deg`).
    pub fn sensors(&self) -> usize {
        self.sensors.len()
    }

    /// Frequency of term `(k, q, l, r)` of a stage in units of `f0` (may be negative).
    pub fn freq_index(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> i64 {
        self.lines.freq_index(stage, k, q, l, r)
    }

    /// Two-sided complex coefficient of term `(k, q, l, r)` of a stage at the first sensor,
    /// for any orders (`q` and `r` outside the output range included; `k` and `l` beyond the
    /// mesh harmonics give 0; `r != 0` gives 0 without a sun or planet fault).
    pub fn term(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> Complex64 {
        self.term_at_sensor(0, stage, k, q, l, r)
    }

    /// [`Model::term`] at sensor `sensor`.
    pub fn term_at_sensor(
        &self,
        sensor: usize,
        stage: u8,
        k: i64,
        q: i64,
        l: i64,
        r: i64,
    ) -> Complex64 {
        self.sensors[sensor][stage as usize - 1].term(
            k,
            q,
            l,
            self.lines.fault_amp(stage, r),
            self.lines.phasing_sum(stage, k, q, l, r),
        )
    }

    /// The single-sided line of term `(k, q, l, r)` of a stage, computed directly from the
    /// closed forms (no precomputed tables): the reference for [`Model::spectrum_into`].
    pub fn line(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> Line {
        let c = self.term(stage, k, q, l, r);
        let (freq_hz, phase_rad) =
            fold_line(self.freq_index(stage, k, q, l, r), c, self.grid().base_hz);
        Line {
            stage,
            k: k as i32,
            q: q as i32,
            l: l as i32,
            r: r as i32,
            freq_hz,
            amplitude: 2.0 * c.norm(),
            phase_rad,
            phasing: self.phasing(stage, k, q, l, r),
            ..Default::default()
        }
        .alone()
    }

    /// Planet phasing factor `P` of term `(k, q, l, r)` of a stage.
    pub fn phasing(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> f64 {
        self.lines.phasing(stage, k, q, l, r)
    }

    /// Fault orders of a stage's lines (`R` with a sun or planet fault, else 0).
    pub fn fault_orders(&self, stage: u8) -> i64 {
        self.lines.fault_orders(stage)
    }

    /// The paper's phase bookkeeping (Tables 3-5) of planet `planet` (0-based) for term
    /// `(k, q, l)`: the phases of terms (I) `k Zr psi_i`, (II) `q psi_i` and (III)
    /// `l Zr2 psi_i2`, in turns in `[0, 1)`. The term's exponent is `-2 pi` times their sum.
    pub fn phase_terms(&self, stage: u8, planet: usize, k: i64, q: i64, l: i64) -> [f64; 3] {
        let s = self.lines.stage(stage);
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
    ///
    /// With a sun or planet fault the fault orders `|r| <= FAULT_SUM` are summed too (the
    /// product of the window's and the dip's coefficients falls as `|r|^-6`).
    pub fn coefficient_at(&self, index: i64) -> Complex64 {
        self.coefficient_at_sensor(0, index)
    }

    /// [`Model::coefficient_at`] at sensor `sensor`.
    pub fn coefficient_at_sensor(&self, sensor: usize, index: i64) -> Complex64 {
        self.coefficient_with(sensor, index, &[])
    }

    /// [`Model::coefficient_at_sensor`], taking the value of every class of terms listed in
    /// `known` (sorted by index: `(index, stage, n, l, r, value)`, `value` the class's sum at
    /// `+index`) instead of computing it: the rows of a spectrum know their class's phasing.
    fn coefficient_with(&self, sensor: usize, index: i64, known: &[KnownClass]) -> Complex64 {
        /// Fault orders summed by [`Model::coefficient_at`].
        const FAULT_SUM: i64 = 4000;
        let mut total = Complex64::new(0.0, 0.0);
        let r2 = self.grid().r;
        for (s, stage) in self.sensors[sensor].iter().zip(1u8..) {
            let geo = self.lines.stage(stage);
            let k_max = s.beta.len() as i64;
            let lm = s.l_max();
            let (rm, fu) = geo.fault.as_ref().map_or((0, 0), |f| (FAULT_SUM, f.units));
            let cu = geo.carrier_units;
            // Only the orders `r` with `r fu = rem (mod cu)` land on a carrier sideband: one
            // in every `cu / gcd(fu, cu)`.
            let step = if fu == 0 { 1 } else { cu / gcd(fu, cu) };
            for l in -lm..=lm {
                let rem = index - l * geo.mod_zr * r2;
                let Some(r0) = (0..step).find(|r| (rem - r * fu) % cu == 0) else {
                    continue;
                };
                let first = r0 - (rm + r0).div_euclid(step) * step;
                let mut r = first;
                while r <= rm {
                    // Every term here has the carrier-frame order `n = k Zr + q`: one phasing
                    // sum and one fault factor for all mesh harmonics `k`.
                    let n = (rem - r * fu) / cu;
                    let amp = self.lines.fault_amp(stage, r);
                    let at = known.partition_point(|c| c.0 < index);
                    let hit = known[at..]
                        .iter()
                        .take_while(|c| c.0 == index)
                        .find(|c| (c.1, c.2, c.3, c.4) == (stage, n, l, r));
                    if let Some(c) = hit {
                        total += c.5;
                    } else if amp != 0.0 {
                        let common = s.g(l) * amp * self.lines.phasing_sum(stage, 0, n, l, r);
                        total += common * s.window_sum(n, geo.zr, k_max);
                    }
                    r += step;
                }
            }
        }
        total
    }

    /// Fills the sensor reading of `lines` (this model's rows, [`crate::spectrum::reading`]):
    /// every term of the model at each row's frequency for the row's sensor,
    /// [`Model::coefficient_at_sensor`].
    pub fn read_sensor(&self, lines: &mut [Line]) {
        self.read_sensor_with(lines, &mut Vec::new());
    }

    /// [`Model::read_sensor`] with the classes of the rows already known (`known[sensor]`,
    /// any order; sorted here).
    fn read_sensor_with(&self, lines: &mut [Line], known: &mut [Vec<KnownClass>]) {
        for k in known.iter_mut() {
            k.sort_unstable_by_key(|c| c.0);
        }
        crate::spectrum::read_sensor(lines, self.grid().base_hz, |sensor, index| {
            let j = usize::from(sensor);
            self.coefficient_with(j, index, known.get(j).map_or(&[][..], |k| &k[..]))
        });
    }

    /// Appends every line of the output range to `out` (the [`LineList`]'s, in its order),
    /// with its analytic amplitude and phase, once per sensor: every row of sensor 0, then
    /// every row of sensor 1, ... (`Line::sensor`). Lines with phasing factor at or below
    /// [`crate::spectrum::ZERO_PHASING`] are skipped unless `keep_cancelled`, and so are the
    /// lines the window zeroes exactly (`alpha_q = 0` at `q = +-2N, +-3N, ...` for the Hann
    /// lobe of width `Tc / N`; beyond `|q| > p` for the cosine path of integer power `p`),
    /// and the cross-stage lines `(0, q, l)` of stage 1 when its vibration has no mean
    /// (`beta_0 = 0`): all are zero by construction, not by the design's numbers. Each row's
    /// sensor reading is filled ([`Model::read_sensor`]).
    /// Allocates nothing beyond `out`'s growth.
    pub fn spectrum_into(&self, keep_cancelled: bool, out: &mut Vec<Line>) {
        let f0 = self.grid().base_hz;
        let q_max = self.range().sidebands as i64;
        let start = out.len();
        // Two passes: the lines with their complex coefficient (folded: conjugated at a
        // negative frequency) held in `amplitude` and `phase_rad`, then every amplitude and
        // phase in one loop of independent iterations (one phase after another in the first
        // loop, their latency was most of its time). The values are `fold_line`'s.
        let mut known: Vec<Vec<KnownClass>> = vec![Vec::new(); self.sensors.len()];
        for (j, sensor) in self.sensors.iter().enumerate() {
            let known = &mut known[j];
            self.lines.for_each(keep_cancelled, |t| {
                let s = &sensor[t.stage as usize - 1];
                let alpha = s.alpha_q[(t.q + q_max) as usize];
                if !keep_cancelled && alpha.re == 0.0 && alpha.im == 0.0 {
                    return;
                }
                if !keep_cancelled && t.fault_amp == 0.0 {
                    return; // a fault order the dip's spectrum zeroes exactly
                }
                let beta = if t.k == 0 {
                    // A cross-stage line (0, q, l): `beta_0 = 0` makes it zero by
                    // construction.
                    if !keep_cancelled && s.beta0.re == 0.0 && s.beta0.im == 0.0 {
                        return;
                    }
                    s.beta0
                } else {
                    s.beta[t.k as usize - 1]
                };
                let aqb = alpha * beta;
                // The same products in the same order as the rows always had (bit for bit).
                let c = aqb * s.g(t.l) * (t.fault_amp * t.phasing_sum);
                let common = s.g(t.l) * (t.fault_amp * t.phasing_sum);
                // The row's class: every term of its carrier-frame order `n` (the sensor
                // reads them all), on the positive-frequency side (conjugated with its orders
                // negated).
                let zr = self.lines.stage(t.stage).zr;
                let n = t.k * zr + t.q;
                let v = common * s.window_sum(n, zr, s.beta.len() as i64);
                known.push(if t.index < 0 {
                    (-t.index, t.stage, -n, -t.l, -t.r, v.conj())
                } else {
                    (t.index, t.stage, n, t.l, t.r, v)
                });
                let (freq, c) = fold_term(t.index, c, f0);
                out.push(Line {
                    stage: t.stage,
                    k: t.k as i32,
                    q: t.q as i32,
                    l: t.l as i32,
                    r: t.r as i32,
                    freq_hz: freq,
                    amplitude: c.re,
                    phase_rad: c.im,
                    phasing: t.phasing,
                    sensor: j as u8,
                    ..Default::default()
                });
            });
        }
        for l in &mut out[start..] {
            let (re, im) = (l.amplitude, l.phase_rad);
            l.amplitude = 2.0 * (re * re + im * im).sqrt();
            l.phase_rad = phase_of(Complex64::new(re, im));
        }
        self.read_sensor_with(&mut out[start..], &mut known);
    }

    /// Every line of the output range (see [`Model::spectrum_into`]).
    pub fn spectrum(&self, keep_cancelled: bool) -> Vec<Line> {
        let mut out =
            Vec::with_capacity(self.range().line_count(self.sensors[0].len()) * self.sensors.len());
        self.spectrum_into(keep_cancelled, &mut out);
        out
    }

    /// Per stage: `(fc / f0, Zr, spacing, weights, window, theta1, beta, mod, g)` for the
    /// synthesis of sensor `sensor`.
    pub(crate) fn synthesis_view(&self, sensor: usize) -> Vec<SynthStage<'_>> {
        self.sensors[sensor]
            .iter()
            .zip(1u8..)
            .map(|(s, stage)| {
                let geo = self.lines.stage(stage);
                SynthStage {
                    carrier_units: geo.carrier_units,
                    zr: geo.zr,
                    spacing_deg: &geo.spacing_deg,
                    weights: &geo.weights,
                    path: s.path,
                    gain: s.gain,
                    theta1: s.theta1,
                    beta: &s.beta,
                    mod_mesh_units: geo.mod_zr * self.grid().r,
                    mod_zr: geo.mod_zr,
                    mod_spacing_deg: &geo.mod_spacing_deg,
                    g: &s.g,
                    fault: self.faults[stage as usize - 1].as_ref(),
                }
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
    /// The moving path (`None`: nothing reaches the sensor here).
    pub path: Option<Path>,
    /// The stage's sensor gain.
    pub gain: f64,
    pub theta1: f64,
    pub beta: &'a [Complex64],
    pub mod_mesh_units: i64,
    pub mod_zr: i64,
    pub mod_spacing_deg: &'a [f64],
    pub g: &'a [Complex64],
    /// The stage's tooth fault (the dips are applied in the time domain).
    pub fault: Option<&'a FaultDesign>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gearbox::{load, registry, Override, Source};
    use crate::param::ParamKind;

    /// The spectrum cache's key is complete: every registry parameter of case 1, changed
    /// alone, either changes [`ModelInputs`] or leaves the spectrum bit for bit the same (so a
    /// sweep that reuses a spectrum for equal inputs writes what it would have computed).
    /// Parameters the model reads must change the key.
    #[test]
    fn equal_model_inputs_mean_equal_spectra_for_every_parameter() {
        let range = OutputRange::default();
        let base_sets: Vec<Override> = vec!["assembly=\"warn\"".parse().unwrap()];
        let base = load(&Source::Preset("feki2017-case1".into()), &base_sets).unwrap();
        let base_key = ModelInputs::of(&base);
        let base_lines = Model::new(&base, &range).spectrum(true);
        let mut changed_key = Vec::new();
        let mut tried = 0;
        for (p, shown) in registry::defaults() {
            let value = match p.kind() {
                ParamKind::Float => match shown.parse::<f64>() {
                    Ok(v) if v != 0.0 => format!("{:?}", v * 1.07),
                    Ok(_) => "0.25".to_string(),
                    Err(_) => continue,
                },
                ParamKind::Integer => match shown.parse::<i64>() {
                    Ok(v) => format!("{}", v + 1),
                    Err(_) => continue,
                },
                ParamKind::FloatList => match p.path() {
                    s if s.ends_with("spacing_deg") => "[0.0, 118.0, 242.0]".into(),
                    s if s.ends_with("load_share") => "[1.0, 0.9, 1.1]".into(),
                    s if s.ends_with("mesh_amplitudes") => "[0.5, 0.2, 0.1]".into(),
                    s if s.ends_with("mesh_phases_deg") => continue, // needs amplitudes
                    _ => "[3.0, 900.0]".into(),
                },
                ParamKind::String => match p.path() {
                    "phenomenological.intermod_pairing" => "\"common\"".into(),
                    "lumped.method" => "\"newmark\"".into(),
                    "lumped.damping" => "\"rayleigh\"".into(),
                    "name" => "\"other\"".into(),
                    _ => continue,
                },
            };
            let mut sets = base_sets.clone();
            sets.push(format!("{}={value}", p.path()).parse().unwrap());
            let Ok(d) = load(&Source::Preset("feki2017-case1".into()), &sets) else {
                continue; // an invalid value for this parameter
            };
            tried += 1;
            let key = ModelInputs::of(&d);
            if key == base_key {
                let lines = Model::new(&d, &range).spectrum(true);
                assert!(
                    lines == base_lines,
                    "{} = {value}: same model inputs, other lines",
                    p.path()
                );
            } else {
                changed_key.push(p.path().to_string());
            }
        }
        assert!(tried > 60, "{tried} parameters tried");
        for must in [
            "input_speed_hz",
            "stage1.ring_teeth",
            "stage1.spacing_deg",
            "stage1.load_share",
            "stage1.profile_contact_ratio",
            "stage2.sun_teeth",
            "stage1.sensor_angle_deg",
            "phenomenological.intermod_depth",
            "phenomenological.intermod_pairing",
        ] {
            assert!(
                changed_key.iter().any(|c| c == must),
                "{must} must change the key"
            );
        }
    }

    /// A model that takes the previous design's planet tables ([`Model::new_reusing`]) is the
    /// model built from scratch, every line bit for bit, along a sequence of designs that
    /// changes the inputs of each table in turn (and an output range), leaving the others.
    #[test]
    fn reusing_the_previous_tables_equals_building_from_scratch() {
        let wide = OutputRange::new(4, 8, 2).unwrap();
        let steps: &[(&[&str], bool)] = &[
            (&[], false),
            (&["stage1.ring_teeth=153"], false),
            (&["stage1.spacing_deg=[0.0, 118.0, 242.0]"], false),
            (&["stage2.spacing_deg=[0.0, 121.0, 239.5]"], false),
            (
                &[
                    "stage2.spacing_deg=[0.0, 121.0, 239.5]",
                    "stage2.ring_teeth=70",
                ],
                false,
            ),
            (&["stage2.ring_teeth=70"], false),
            (&["stage1.spacing_deg=[0.0, 118.0, 242.0]"], true),
            (&["phenomenological.intermod_pairing=\"common\""], true),
            (
                &[
                    "stage1.planets=4",
                    "stage1.spacing_deg=[0.0, 90.0, 180.0, 270.0]",
                ],
                true,
            ),
            (
                &[
                    "stage1.planets=4",
                    "stage1.spacing_deg=[0.0, 90.0, 181.0, 270.0]",
                ],
                false,
            ),
            (&[], false),
            (&["stage1.sensor_angle_deg=30.0"], false),
        ];
        let mut prev: Option<Model> = None;
        let mut reused = 0;
        for (sets, is_wide) in steps {
            let mut all: Vec<Override> = vec!["assembly=\"warn\"".parse().unwrap()];
            all.extend(sets.iter().map(|s| s.parse::<Override>().unwrap()));
            let d = load(&Source::Preset("feki2017-case1".into()), &all)
                .unwrap_or_else(|e| panic!("{sets:?}: {e}"));
            let range = if *is_wide {
                wide
            } else {
                OutputRange::default()
            };
            let fresh = Model::new(&d, &range);
            let had = prev.is_some();
            let m = Model::new_reusing(&d, &range, prev.take());
            reused += usize::from(had);
            let (a, b) = (m.spectrum(true), fresh.spectrum(true));
            assert_eq!(a.len(), b.len(), "{sets:?}");
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    x == y
                        && x.amplitude.to_bits() == y.amplitude.to_bits()
                        && x.phase_rad.to_bits() == y.phase_rad.to_bits(),
                    "{sets:?}: {x:?} != {y:?}"
                );
            }
            prev = Some(m);
        }
        assert_eq!(reused, steps.len() - 1);
    }
}
