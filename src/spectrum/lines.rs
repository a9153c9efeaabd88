//! Which lines a design has for an output range: their orders, frequency index and planet
//! phasing (the part of a line both models share).
//!
//! Stage 1 of two has the lines `(k, q, l)` for `k = 1..=K, q = -Q..=Q, l = -L..=L`; a single
//! stage has `(k, q, 0)`. Stage 2 has `(k, q, 0)` in the phenomenological model
//! ([`LineList::new`]) and `(k, q, l)` in the lumped model ([`LineList::lumped`]), where the
//! stage-2 ring forces also carry the stage-1 mesh orders through the shaft: `l` is then the
//! order of the stage-1 mesh frequency, at `index = (k Zr2 + q) fc2 / f0 + l Zr1 fc1 / f0`,
//! with the stage-2 phasing of `(k, q)` (the stage-1 order reaches every stage-2 planet through
//! the same shaft, so it adds no planet phase). A stage with a sun or planet tooth fault also
//! has the fault orders `r` (`FaultPhasing`); in the lumped list, stage 2 without such a
//! fault of its own carries stage 1's orders the same way (`(k, q, l, r)` at `index + r
//! f_fault1 / f0`, no planet phase: `FaultPhasing::carried`). Stage 2 with a fault of its
//! own has its own orders only. The frequency of `(k, q, l)` is `index f0` with
//! `index = (k Zr + q) fc / f0 + l Zr2 fc2 / f0` ([`FrequencyGrid`]), and its phasing sum is
//! `S = sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]}`, with the phasing factor
//! `P = |S| / sum W_i` in `[0, 1]`. `psi_i2`, the stage-2 angle that modulates stage-1
//! planet `i`, is planet `i`'s of stage 2 (`paired`) or 0 (`common`), after the design's
//! `phenomenological.intermod_pairing` (`auto`: `paired` when both stages have as many
//! planets).
//!
//! A stage with other-stage orders (stage 1 of two; stage 2 of two in the lumped list) also
//! has the cross-stage lines `(0, q, l)` for `q = -Q..=Q, l = 1..=L`: the other stage's mesh
//! order `l` seen through this stage's forces and window, at `index = q fc / f0 + l fm' / f0`.
//! Only `l > 0` is listed: `(0, -q, -l)` is the complex conjugate of `(0, q, l)` at the
//! opposite frequency, the same single-sided line. Their phasing is the formula above with
//! `k = 0` (the stage's order `n = q` with the other stage's `l`). In each stage the `k = 0`
//! lines come first, then `k = 1..=K` as before.

use super::grid::FrequencyGrid;
use super::line::{Line, OutputRange, ZERO_PHASING};
use crate::gearbox::{Design, IntermodPairing};
use rustfft::num_complex::Complex64;

/// `e^{-j angle}` for an angle in degrees, reduced exactly first.
fn cis_neg_deg(angle_deg: f64) -> Complex64 {
    let a = angle_deg.rem_euclid(360.0).to_radians();
    Complex64::new(a.cos(), -a.sin())
}

/// The phasing geometry of one stage, with its tables for one output range.
#[derive(Debug, Clone)]
pub(crate) struct StagePhasing {
    /// 1 or 2.
    pub(crate) index: u8,
    /// Ring teeth `Zr`.
    pub(crate) zr: i64,
    /// `fc / f0`.
    pub(crate) carrier_units: i64,
    /// Planet angles `psi_i`, degrees.
    pub(crate) spacing_deg: Vec<f64>,
    /// Load shares `W_i`.
    pub(crate) weights: Vec<f64>,
    /// `sum W_i`.
    pub(crate) weight_sum: f64,
    /// Ring teeth of the other stage's mesh that modulates this one (0 without modulation).
    pub(crate) mod_zr: i64,
    /// The other stage's `fc / f0`.
    pub(crate) mod_carrier_units: i64,
    /// `psi_i2` per planet (zeros without modulation).
    pub(crate) mod_spacing_deg: Vec<f64>,
    /// Mesh harmonics `K`.
    k_max: usize,
    /// Intermodulation orders of the stage's lines (`L` for stage 1 of two, else 0).
    l_max: i64,
    /// `e^{-j k Zr psi_i}`, `[i][k - 1]`.
    tab_k: Vec<Complex64>,
    /// `e^{-j q psi_i}`, `[i][q + Q]`.
    tab_q: Vec<Complex64>,
    /// `e^{-j l Zr2 psi_i2}`, `[i][l + L]`.
    tab_l: Vec<Complex64>,
    /// The stage's sun or planet fault; for stage 2 of the lumped list without one of its
    /// own, stage 1's, carried through the shaft ([`FaultPhasing::carried`]).
    pub(crate) fault: Option<FaultPhasing>,
}

/// The fault orders of a stage with a sun or planet tooth fault ([`crate::gearbox::fault`]).
///
/// Planet `i`'s mesh stiffness is scaled by `M_i(t) = 1 - d sum_c D(fm t - c) = sum_r
/// m_ir e^{j 2 pi r f_fault t}` (its contacts' dip trains), `m_i0 = 1 - d d_0 n_i` (`n_i`
/// contacts) and `m_ir = -d d_r sum_c e^{-j 2 pi r c / Z}`. A line `(k, q, l, r)` is written
/// `A_r S`: the amplitude factor `A_0 = max_i m_i0`, `A_r = -d d_r n` (`n` the contacts of a
/// faulty planet: 1 for the sun, 2 for a planet's two flanks), and the phasing sum
/// `S = sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]} u_ir` with `u_i0 = m_i0 / A_0`
/// and `u_ir = (1/n) sum_c e^{-j 2 pi r c / Z}`, so that `|S| <= sum W_i` and `P` stays in
/// `[0, 1]`.
#[derive(Debug, Clone)]
pub(crate) struct FaultPhasing {
    /// The fault.
    fault: crate::gearbox::FaultDesign,
    /// `f_fault / f0`.
    pub(crate) units: i64,
    /// Fault orders `R`.
    pub(crate) r_max: i64,
    /// `A_0 = max_i m_i0`.
    a0: f64,
    /// Contacts of a faulty planet `n`.
    contacts: f64,
    /// `u_ir`, `[i][r + R]`.
    tab: Vec<Complex64>,
    /// The orders are another stage's fault's, carried through the shaft (stage 2 of the
    /// lumped list, [`FaultPhasing::carried`]): `u_ir = 1` and `A_r = 1`.
    carried: bool,
}

impl FaultPhasing {
    fn new(fault: &crate::gearbox::FaultDesign, units: i64, r_max: i64) -> Self {
        let d0 = fault.dip_coefficient(0);
        let a0 = fault
            .centres
            .iter()
            .map(|c| 1.0 - fault.depth * d0 * c.len() as f64)
            .fold(0.0, f64::max);
        let contacts = fault.centres.iter().map(Vec::len).max().unwrap_or(1).max(1) as f64;
        let mut f = FaultPhasing {
            fault: fault.clone(),
            units,
            r_max,
            a0,
            contacts,
            tab: Vec::new(),
            carried: false,
        };
        f.tab = (0..fault.centres.len())
            .flat_map(|i| (-r_max..=r_max).map(move |r| (i, r)))
            .map(|(i, r)| f.unit_direct(i, r))
            .collect();
        f
    }

    /// The orders of stage 1's fault as stage 2 of the lumped model carries them (`units`
    /// the stage-1 fault frequency over `f0`). The faulty stage-1 mesh forces move the
    /// stage-1 carrier, which is the stage-2 sun: the dips reach every stage-2 planet through
    /// that one shaft, so, like the stage-1 mesh orders `l` on stage 2, they add no planet
    /// phase (`u_ir = 1`). The lumped model reads each line's amplitude from its own response;
    /// `A_r = 1` is never used for one.
    fn carried(
        fault: &crate::gearbox::FaultDesign,
        planets: usize,
        units: i64,
        r_max: i64,
    ) -> Self {
        let n = planets.max(1);
        FaultPhasing {
            fault: fault.clone(),
            units,
            r_max,
            a0: 1.0,
            contacts: 1.0,
            tab: vec![Complex64::new(1.0, 0.0); n * (2 * r_max as usize + 1)],
            carried: true,
        }
    }

    /// `A_r` for any order.
    pub(crate) fn amp(&self, r: i64) -> f64 {
        if self.carried {
            return 1.0;
        }
        if r == 0 {
            self.a0
        } else {
            -self.fault.depth * self.fault.dip_coefficient(r) * self.contacts
        }
    }

    /// `u_ir` (direct, any order).
    fn unit_direct(&self, i: usize, r: i64) -> Complex64 {
        if self.carried {
            return Complex64::new(1.0, 0.0);
        }
        let c = &self.fault.centres[i];
        if r == 0 {
            let m = 1.0 - self.fault.depth * self.fault.dip_coefficient(0) * c.len() as f64;
            return Complex64::new(if self.a0 > 0.0 { m / self.a0 } else { 0.0 }, 0.0);
        }
        let z = f64::from(self.fault.teeth);
        c.iter()
            .map(|&ci| cis_neg_deg(360.0 * (r as f64 * ci / z).rem_euclid(1.0)))
            .sum::<Complex64>()
            / self.contacts
    }

    /// `u_ir` from the table (`|r| <= R`).
    #[inline]
    fn unit(&self, i: usize, r: i64) -> Complex64 {
        self.tab[i * (2 * self.r_max as usize + 1) + (r + self.r_max) as usize]
    }
}

impl StagePhasing {
    /// `S = sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]} u_ir` (direct, any orders;
    /// `u_ir` the fault's, [`FaultPhasing`]; a stage without a fault has only `r = 0`).
    fn phasing_sum(&self, k: i64, q: i64, l: i64, r: i64) -> Complex64 {
        (0..self.spacing_deg.len())
            .map(|i| {
                let mut deg = ((k * self.zr + q) as f64 * self.spacing_deg[i]).rem_euclid(360.0);
                if l != 0 {
                    deg += (l * self.mod_zr) as f64 * self.mod_spacing_deg[i];
                }
                let u = match &self.fault {
                    Some(f) => f.unit_direct(i, r),
                    None if r == 0 => Complex64::new(1.0, 0.0),
                    None => Complex64::new(0.0, 0.0),
                };
                self.weights[i] * cis_neg_deg(deg) * u
            })
            .sum()
    }

    /// The line's fault amplitude factor `A_r` (1 without a fault at `r = 0`, else 0).
    fn fault_amp(&self, r: i64) -> f64 {
        match &self.fault {
            Some(f) => f.amp(r),
            None => f64::from(u8::from(r == 0)),
        }
    }
}

/// A stage's own sun or planet fault (a ring fault's passes are carrier orders, no `r`).
fn own_fault(s: &crate::gearbox::StageDesign) -> Option<&crate::gearbox::FaultDesign> {
    s.fault
        .as_ref()
        .filter(|f| f.member != crate::gearbox::FaultMember::Ring)
}

/// One line of a [`LineList`], before any model gives it an amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineTerm {
    /// 1 or 2: the stage whose mesh the line belongs to.
    pub stage: u8,
    /// Mesh harmonic of that stage, `0..=K` (`k = 0`: a cross-stage line, `l > 0`).
    pub k: i64,
    /// Carrier sideband order, `-Q..=Q`.
    pub q: i64,
    /// Stage-2 mesh harmonic modulating stage 1 (0 for stage 2 and a single stage).
    pub l: i64,
    /// Order of the stage's fault frequency (0 without a sun or planet fault; stage 1's on stage 2
    /// of a lumped list whose stage 2 has none, `FaultPhasing::carried`).
    pub r: i64,
    /// The fault's amplitude factor `A_r` (see `FaultPhasing`; 1 without a fault).
    pub fault_amp: f64,
    /// Frequency in units of `f0` (negative: the line folds, see [`super::fold_line`]).
    pub index: i64,
    /// Phasing sum `S = sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]} u_ir`.
    pub phasing_sum: Complex64,
    /// Phasing factor `P = |S| / sum W_i` in `[0, 1]`.
    pub phasing: f64,
}

impl LineTerm {
    /// The line with complex amplitude `c` (the coefficient of `e^{j 2 pi f t}`, `f = index
    /// f0`): single-sided amplitude `2 |c|`, the frequency folded to `|f|` with its phase
    /// ([`super::fold_line`]).
    pub fn line(&self, c: Complex64, f0: f64) -> Line {
        let (freq_hz, phase_rad) = super::fold_line(self.index, c, f0);
        Line {
            stage: self.stage,
            k: self.k as i32,
            q: self.q as i32,
            l: self.l as i32,
            r: self.r as i32,
            freq_hz,
            amplitude: 2.0 * c.norm(),
            phase_rad,
            phasing: self.phasing,
            ..Default::default()
        }
        .alone()
    }
}

/// The lines of one design for one output range.
#[derive(Debug, Clone)]
pub struct LineList {
    stages: Vec<StagePhasing>,
    grid: FrequencyGrid,
    range: OutputRange,
}

impl LineList {
    /// The lines of `design` for `range` in the phenomenological model (stage 2 without the
    /// stage-1 orders), with the planet tables precomputed.
    pub fn new(design: &Design, range: &OutputRange) -> Self {
        LineList::build(design, range, false)
    }

    /// The lines of `design` for `range` in the lumped model: stage 2 of two also has the
    /// lines `(k, q, l)`, `l` the stage-1 mesh order (see the module docs).
    pub fn lumped(design: &Design, range: &OutputRange) -> Self {
        LineList::build(design, range, true)
    }

    /// [`LineList::new`], taking the planet tables of `prev` (the list of an earlier design)
    /// that were made from the same inputs instead of computing them again: a sweep over one
    /// stage's geometry keeps the other stage's tables (and the intermodulation table of
    /// stage 1, which is stage 2's spacing), bit for bit what they would be.
    pub fn new_reusing(design: &Design, range: &OutputRange, prev: Option<LineList>) -> Self {
        LineList::build_reusing(design, range, false, prev)
    }

    fn build(design: &Design, range: &OutputRange, stage2_intermod: bool) -> Self {
        LineList::build_reusing(design, range, stage2_intermod, None)
    }

    fn build_reusing(
        design: &Design,
        range: &OutputRange,
        stage2_intermod: bool,
        mut prev: Option<LineList>,
    ) -> Self {
        let prev_q = prev.as_ref().map(|p| p.range.sidebands as i64);
        let grid = FrequencyGrid::with_faults(design);
        let k_max = range.harmonics as usize;
        let q_max = range.sidebands as i64;
        let two = design.stages.len() == 2;
        let l_max = if two { range.intermod as i64 } else { 0 };
        let paired = match design.phenomenological.intermod_pairing {
            IntermodPairing::Paired => true,
            IntermodPairing::Common => false,
            IntermodPairing::Auto => {
                two && design.stages[0].planets() == design.stages[1].planets()
            }
        };
        let carried = match design.stages.first().and_then(own_fault) {
            Some(f) if two && stage2_intermod => Some(FaultPhasing::carried(
                f,
                design.stages[1].planets(),
                grid.fault_units[0],
                range.faults as i64,
            )),
            _ => None,
        };
        let stages = design
            .stages
            .iter()
            .enumerate()
            .map(|(si, s)| {
                let n = s.planets();
                let (mod_zr, mod_carrier_units, mod_spacing_deg, lm) = if si == 0 && two {
                    let s2 = &design.stages[1];
                    let sp = if paired {
                        s2.spacing_deg.clone()
                    } else {
                        vec![0.0; n]
                    };
                    (i64::from(s2.ring_teeth), grid.r, sp, l_max)
                } else if si == 1 && stage2_intermod {
                    let zr1 = i64::from(design.stages[0].ring_teeth);
                    (zr1, grid.p, vec![0.0; n], l_max)
                } else {
                    (0, 0, vec![0.0; n], 0)
                };
                let zr = i64::from(s.ring_teeth);
                // Each table is a function of the inputs its test names (and of `n`, which
                // the spacing holds): taken from the previous list's stage when they match.
                let (mut old_k, mut old_q, mut old_l) = (None, None, None);
                if let Some(o) = prev.as_mut().and_then(|p| p.stages.get_mut(si)) {
                    let spacing = o.spacing_deg == s.spacing_deg;
                    if spacing && o.zr == zr && o.k_max == k_max {
                        old_k = Some(std::mem::take(&mut o.tab_k));
                    }
                    if spacing && prev_q == Some(q_max) {
                        old_q = Some(std::mem::take(&mut o.tab_q));
                    }
                    if o.spacing_deg.len() == n
                        && o.mod_spacing_deg == mod_spacing_deg
                        && o.mod_zr == mod_zr
                        && o.l_max == lm
                    {
                        old_l = Some(std::mem::take(&mut o.tab_l));
                    }
                }
                let tab_k = old_k.unwrap_or_else(|| {
                    s.spacing_deg
                        .iter()
                        .flat_map(|&psi| {
                            (1..=k_max as i64)
                                .map(move |k| cis_neg_deg(((k * zr) as f64 * psi) % 360.0))
                        })
                        .collect()
                });
                let tab_q = old_q.unwrap_or_else(|| {
                    s.spacing_deg
                        .iter()
                        .flat_map(|&psi| (-q_max..=q_max).map(move |q| cis_neg_deg(q as f64 * psi)))
                        .collect()
                });
                let tab_l = old_l.unwrap_or_else(|| {
                    mod_spacing_deg
                        .iter()
                        .flat_map(|&psi2| {
                            (-lm..=lm)
                                .map(move |l| cis_neg_deg(((l * mod_zr) as f64 * psi2) % 360.0))
                        })
                        .collect()
                });
                StagePhasing {
                    index: s.index,
                    zr,
                    carrier_units: if si == 0 { grid.p } else { grid.r },
                    spacing_deg: s.spacing_deg.clone(),
                    weights: s.load_share.clone(),
                    weight_sum: s.load_share.iter().sum(),
                    mod_zr,
                    mod_carrier_units,
                    mod_spacing_deg,
                    k_max,
                    l_max: lm,
                    tab_k,
                    tab_q,
                    tab_l,
                    fault: match (own_fault(s), &carried) {
                        (Some(f), _) => Some(FaultPhasing::new(
                            f,
                            grid.fault_units[si],
                            range.faults as i64,
                        )),
                        // Stage 2 of the lumped model, with no sun or planet fault of its
                        // own, carries stage 1's.
                        (None, Some(c)) if si == 1 => Some(c.clone()),
                        (None, _) => None,
                    },
                }
            })
            .collect();
        LineList {
            stages,
            grid,
            range: *range,
        }
    }

    /// The frequency grid.
    pub fn grid(&self) -> FrequencyGrid {
        self.grid
    }

    /// The output range.
    pub fn range(&self) -> OutputRange {
        self.range
    }

    /// The geometry of stage `stage` (1-based).
    pub(crate) fn stage(&self, stage: u8) -> &StagePhasing {
        &self.stages[stage as usize - 1]
    }

    /// Frequency of term `(k, q, l, r)` of a stage in units of `f0` (may be negative).
    pub fn freq_index(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> i64 {
        let s = self.stage(stage);
        let mut idx = (k * s.zr + q) * s.carrier_units;
        if l != 0 {
            idx += l * s.mod_zr * s.mod_carrier_units;
        }
        if let Some(f) = &s.fault {
            idx += r * f.units;
        }
        idx
    }

    /// Phasing sum `S` of term `(k, q, l, r)` of a stage, for any orders (direct, no tables).
    pub(crate) fn phasing_sum(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> Complex64 {
        self.stage(stage).phasing_sum(k, q, l, r)
    }

    /// The fault amplitude factor `A_r` of a stage's order `r` ([`FaultPhasing`]; 1 at
    /// `r = 0` and 0 elsewhere for a stage without a sun or planet fault).
    pub(crate) fn fault_amp(&self, stage: u8, r: i64) -> f64 {
        self.stage(stage).fault_amp(r)
    }

    /// Fault orders of a stage's lines (`R`; 0 without a sun or planet fault).
    pub fn fault_orders(&self, stage: u8) -> i64 {
        self.stage(stage).fault.as_ref().map_or(0, |f| f.r_max)
    }

    /// Planet phasing factor `P` of term `(k, q, l, r)` of a stage, for any orders.
    pub fn phasing(&self, stage: u8, k: i64, q: i64, l: i64, r: i64) -> f64 {
        let s = self.stage(stage);
        s.phasing_sum(k, q, l, r).norm() / s.weight_sum
    }

    /// Calls `f` on every line of the output range, in the output order: stage 1 `(k, q, l,
    /// r)` by `k` (`0..=K`), then `q`, then `l`, then `r`, then stage 2 the same (`l = 0`
    /// only in the phenomenological list, `r = 0` only without a sun or planet fault). The
    /// cross-stage rows `k = 0` come first in each stage and have `l = 1..=L` only (a stage
    /// without other-stage orders has none). Lines whose phasing factor is at or below
    /// [`ZERO_PHASING`] are skipped unless `keep_cancelled`. Allocates nothing.
    #[inline]
    pub(crate) fn for_each(&self, keep_cancelled: bool, mut f: impl FnMut(&LineTerm)) {
        let q_max = self.range.sidebands as i64;
        let nq = 2 * q_max as usize + 1;
        for s in &self.stages {
            let n = s.spacing_deg.len();
            let k_max = s.k_max;
            let lm = s.l_max;
            let nl = 2 * lm as usize + 1;
            let inv_w = 1.0 / s.weight_sum;
            let zero2 = (ZERO_PHASING * s.weight_sum).powi(2);
            let (rm, fault_units) = s.fault.as_ref().map_or((0, 0), |f| (f.r_max, f.units));
            for k in 0..=k_max {
                // k = 0: the other stage's orders l seen through this stage's forces, l > 0
                // only ((0, -q, -l, -r) is the conjugate of (0, q, l, r) at the opposite
                // frequency, the same line); none without other-stage orders (lm = 0).
                let l_lo = if k == 0 { 1 } else { -lm };
                for (qi, q) in (-q_max..=q_max).enumerate() {
                    for l in l_lo..=lm {
                        let li = (l + lm) as usize;
                        for r in -rm..=rm {
                            let mut sum = Complex64::new(0.0, 0.0);
                            for i in 0..n {
                                let kq = if k == 0 {
                                    s.tab_q[i * nq + qi]
                                } else {
                                    s.tab_k[i * k_max + k - 1] * s.tab_q[i * nq + qi]
                                };
                                let mut term = s.weights[i] * kq * s.tab_l[i * nl + li];
                                if let Some(f) = &s.fault {
                                    term *= f.unit(i, r);
                                }
                                sum += term;
                            }
                            // |sum| without hypot; cancelled lines stop at the squared test.
                            let sum2 = sum.re * sum.re + sum.im * sum.im;
                            if sum2 <= zero2 && !keep_cancelled {
                                continue;
                            }
                            let k = k as i64;
                            f(&LineTerm {
                                stage: s.index,
                                k,
                                q,
                                l,
                                r,
                                fault_amp: s.fault_amp(r),
                                index: (k * s.zr + q) * s.carrier_units
                                    + l * s.mod_zr * s.mod_carrier_units
                                    + r * fault_units,
                                phasing_sum: sum,
                                phasing: sum2.sqrt() * inv_w,
                            });
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gearbox::{load, Source};

    /// The tabulated phasing of every listed line equals the direct sum, and the list holds
    /// `OutputRange::line_count` lines with `keep_cancelled`.
    #[test]
    fn listed_phasing_equals_the_direct_sum() {
        let range = OutputRange::default();
        for preset in ["feki2017-case1", "feki2017-case2"] {
            let d = load(&Source::Preset(preset.into()), &[]).unwrap();
            let list = LineList::new(&d, &range);
            let mut count = 0;
            list.for_each(true, |t| {
                count += 1;
                let direct = list.phasing_sum(t.stage, t.k, t.q, t.l, t.r);
                assert!((t.phasing_sum - direct).norm() <= 1e-12, "{preset} {t:?}");
                assert_eq!(t.index, list.freq_index(t.stage, t.k, t.q, t.l, t.r));
            });
            assert_eq!(count, range.line_count(d.stages.len()), "{preset}");
            let mut kept = 0;
            list.for_each(false, |t| {
                kept += 1;
                assert!(t.phasing > ZERO_PHASING, "{preset} {t:?}");
            });
            assert!(kept < count, "{preset}: the phasing cancels some lines");
            // The lumped list: stage 2 also has the stage-1 orders, at l fm1 from its line,
            // with the phasing of its (k, q).
            let lumped = LineList::lumped(&d, &range);
            let mut n = 0;
            lumped.for_each(true, |t| {
                n += 1;
                assert_eq!(t.index, lumped.freq_index(t.stage, t.k, t.q, t.l, t.r));
                if t.stage == 2 {
                    let fm1 = i64::from(d.stages[0].ring_teeth) * lumped.grid().p;
                    assert_eq!(t.index, list.freq_index(2, t.k, t.q, 0, 0) + t.l * fm1);
                    assert!((t.phasing - list.phasing(2, t.k, t.q, 0, 0)).abs() < 1e-12);
                }
            });
            assert_eq!(n, range.lumped_line_count(d.stages.len()), "{preset}");
            // The cross-stage lines (0, q, l): l = 1..=L only, at q fc + l fm' of the other
            // stage, with the phasing of order q and the other stage's l.
            let (nq, l_max) = (2 * range.sidebands as usize + 1, range.intermod as i64);
            for (which, list) in [("lumped", &lumped), ("phenomenological", &list)] {
                let mut cross = [0usize; 2];
                list.for_each(true, |t| {
                    if t.k != 0 {
                        return;
                    }
                    cross[t.stage as usize - 1] += 1;
                    assert!(t.l >= 1 && t.l <= l_max, "{which} {t:?}");
                    let s = &d.stages[t.stage as usize - 1];
                    let o = &d.stages[2 - t.stage as usize];
                    let f = t.q as f64 * s.carrier_hz + t.l as f64 * o.mesh_hz;
                    let got = t.index as f64 * list.grid().base_hz;
                    assert!((got - f).abs() <= 1e-12 * f.abs(), "{which} {t:?}: {f}");
                    let direct = list.phasing_sum(t.stage, 0, t.q, t.l, 0);
                    assert!((t.phasing_sum - direct).norm() <= 1e-12, "{which} {t:?}");
                });
                let want = nq * l_max as usize;
                let stage2 = if which == "lumped" { want } else { 0 };
                assert_eq!(cross, [want, stage2], "{preset} {which}");
            }
        }
    }
}
