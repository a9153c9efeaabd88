//! The sensor's lines from the ring-contact forces of a harmonic-balance steady state, by
//! label or by FFT bin ([`Reading`]); see the parent module's docs, section Sensor.

use super::complex::{C64, ZERO};
use super::config::Reading;
use super::state::ContactSolution;
use crate::gearbox::Design;
use crate::lumped::assembly::Assembly;
use crate::sensor::SensorPath;
use crate::spectrum::{Line, LineList, OutputRange};
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Per ring contact of a stage: its planet and its weighted terms along the stage's axis.
type WeightedRow = Vec<(usize, Vec<C64>)>;

/// The sensor lines by [`Reading::Label`] (the module docs): a line `(k, q, l)` of stage `s`
/// is `sum_i W_i sum_j alpha_(n - j Zr) e^{-j 2 pi (n - j Zr) theta_i} f_i(j, o)`, with
/// `n = k Zr + q` the line's carrier-frame order, `j` the stage's own mesh order of a ring
/// force term and `o` the other stage's (`o = l`). The phasor splits as `e^{-j 2 pi n
/// theta_i} e^{j 2 pi j Zr theta_i}`, so each planet's terms are weighted once per row and
/// each line takes one phasor per planet; the window coefficients are shared by the lines of
/// one `n`.
fn label_lines(
    d: &Design,
    range: &OutputRange,
    asm: &Assembly,
    sol: &ContactSolution,
    ring: &[usize],
    paths: &SensorPath<'_>,
    lines: &mut Vec<Line>,
) {
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let lat = &sol.lattice;
    let np = lat.points();
    let zr: Vec<i64> = d.stages.iter().map(|s| i64::from(s.ring_teeth)).collect();
    // theta_i in turns, per stage and planet.
    let theta: Vec<Vec<f64>> = paths
        .stages
        .iter()
        .map(|p| (0..p.planets()).map(|i| p.theta(i)).collect())
        .collect();
    // Weighted terms per (stage, other order o), per ring contact: `W_i e^{j 2 pi j Zr
    // theta_i} f_i(j, o)` for own orders j = -J..=J (J: the lattice's largest order along
    // the stage's axis), built on first use.
    let own_max = [lat.k_max() as i64, lat.l_max() as i64];
    let mut rows: HashMap<(usize, i64), WeightedRow> = HashMap::new();
    let mut alphas: HashMap<(usize, i64), Vec<f64>> = HashMap::new();
    list.for_each(true, |t| {
        let st = t.stage as usize - 1;
        let big_j = own_max[st.min(1)];
        let row = rows.entry((st, t.l)).or_insert_with(|| {
            ring.iter()
                .filter(|&&m| asm.contacts[m].stage == st)
                .map(|&m| {
                    let planet = asm.contacts[m].planet;
                    let w = paths.stages[st].weight(planet);
                    let th = theta[st][planet];
                    let v = (-big_j..=big_j)
                        .map(|j| {
                            let (k, l) = if st == 0 { (j, t.l) } else { (t.l, j) };
                            match lat.index(k, l) {
                                Some(p) => {
                                    let ph = TAU * ((j * zr[st]) as f64 * th).rem_euclid(1.0);
                                    w * C64::from_polar(1.0, ph) * sol.f[m * np + p]
                                }
                                None => ZERO,
                            }
                        })
                        .collect();
                    (planet, v)
                })
                .collect()
        });
        let n = t.k * zr[st] + t.q;
        let alpha = alphas.entry((st, n)).or_insert_with(|| {
            (-big_j..=big_j)
                .map(|j| paths.stages[st].alpha(n - j * zr[st]))
                .collect()
        });
        let mut c = ZERO;
        for (planet, v) in row.iter() {
            let mut s = ZERO;
            for (a, f) in alpha.iter().zip(v) {
                s += *a * f;
            }
            let ph = -TAU * (n as f64 * theta[st][*planet]).rem_euclid(1.0);
            c += C64::from_polar(1.0, ph) * s;
        }
        lines.push(t.line(c, f0));
    });
}

/// Sensor terms by frequency index modulo the carrier: (frequency index, contact, force).
type Terms = HashMap<i64, Vec<(i64, usize, C64)>>;

/// The sensor lines of the steady state `sol` (see the module docs), once per sensor: every
/// line of sensor 0, then every line of sensor 1, ... (`Line::sensor`; one solve, read
/// through each sensor's path). A lattice with an axis
/// refined for a tooth fault (`z != [1, 1]`) is read by bin whatever `reading` says: the
/// label reading has no refined axis, and the Newmark record's FFT reads bins too.
pub(super) fn sensor_lines(
    d: &Design,
    range: &OutputRange,
    asm: &Assembly,
    sol: &ContactSolution,
    ring: &[usize],
    reading: Reading,
    z: [u32; 2],
) -> Vec<Line> {
    let mut lines = Vec::with_capacity(range.lumped_line_count(d.stages.len()) * d.sensors());
    for j in 0..d.sensors() {
        let paths = SensorPath::of_sensor(d, j);
        let start = lines.len();
        match reading {
            Reading::Label if z == [1, 1] => {
                label_lines(d, range, asm, sol, ring, &paths, &mut lines)
            }
            _ => bin_lines(d, range, asm, sol, ring, z, &paths, &mut lines),
        }
        for l in &mut lines[start..] {
            l.sensor = j as u8;
        }
    }
    lines
}

/// The sensor lines by [`Reading::Bin`] of one sensor (its `paths`), appended to `lines`:
/// each line's stage read at its frequency ([`BinReader`]).
#[allow(clippy::too_many_arguments)]
fn bin_lines(
    d: &Design,
    range: &OutputRange,
    asm: &Assembly,
    sol: &ContactSolution,
    ring: &[usize],
    z: [u32; 2],
    paths: &SensorPath<'_>,
    lines: &mut Vec<Line>,
) {
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let mut reader = BinReader::new(d, paths.clone(), &list, asm, sol, ring, z);
    list.for_each(true, |t| {
        lines.push(t.line(reader.stage_at(t.stage as usize - 1, t.index), f0));
    });
}

/// Fills the sensor reading of `lines` (the steady state's, [`sensor_lines`]): every
/// ring-force term of both stages at each line's frequency, by bin ([`BinReader`]) through
/// the row's sensor, as the Newmark record's FFT reads it.
pub(super) fn read_sensor(
    d: &Design,
    range: &OutputRange,
    asm: &Assembly,
    sol: &ContactSolution,
    ring: &[usize],
    z: [u32; 2],
    lines: &mut [Line],
) {
    let list = LineList::lumped(d, range);
    let f0 = list.grid().base_hz;
    let mut readers: Vec<BinReader> = (0..d.sensors())
        .map(|j| BinReader::new(d, SensorPath::of_sensor(d, j), &list, asm, sol, ring, z))
        .collect();
    crate::spectrum::read_sensor(lines, f0, |sensor, index| {
        let reader = &mut readers[usize::from(sensor)];
        (0..d.stages.len())
            .map(|st| reader.stage_at(st, index))
            .sum()
    });
}

/// The sensor's reading by bin: every ring-force term whose frequency lies a whole number of
/// carrier orders from a frequency is carried onto it by that window order. An axis refined
/// for a tooth fault (`z > 1`) counts orders of `fm / z`, `Zr fc / z` in units of `f0` (a
/// whole number: the grid is refined for the fault).
struct BinReader<'d> {
    paths: SensorPath<'d>,
    /// Per stage: its carrier frequency in units of `f0`.
    units_c: [i64; 2],
    /// Per stage: its ring-force terms keyed by their frequency index modulo the carrier.
    terms: Vec<Terms>,
    /// Per stage: the window factors made so far.
    tables: Vec<FactorTable>,
    /// Per ring contact: its planet.
    planet: Vec<usize>,
}

impl<'d> BinReader<'d> {
    fn new(
        d: &'d Design,
        paths: SensorPath<'d>,
        list: &LineList,
        asm: &Assembly,
        sol: &ContactSolution,
        ring: &[usize],
        z: [u32; 2],
    ) -> Self {
        let grid = list.grid();
        // Frequencies in units of f0: fm1 = Zr1 p, fm2 = Zr2 r, fc1 = p, fc2 = r.
        let units_m = [
            i64::from(d.stages[0].ring_teeth) * grid.p / i64::from(z[0].max(1)),
            d.stages
                .get(1)
                .map_or(0, |s| i64::from(s.ring_teeth) * grid.r)
                / i64::from(z[1].max(1)),
        ];
        let units_c = [grid.p, grid.r];
        let mut terms: Vec<Terms> = vec![HashMap::new(); d.stages.len()];
        let np = sol.lattice.points();
        for &m in ring {
            let st = asm.contacts[m].stage;
            let uc = units_c[st];
            if uc <= 0 {
                continue;
            }
            for (k, l, p) in sol.lattice.iter() {
                let f = sol.f[m * np + p];
                if f != ZERO {
                    let idx = k * units_m[0] + l * units_m[1];
                    terms[st]
                        .entry(idx.rem_euclid(uc))
                        .or_default()
                        .push((idx, m, f));
                }
            }
        }
        // The factor `W_i alpha_q e^{-j 2 pi q theta_i}` of each planet and window order, the
        // same for every line and term that meet at `q`: made once (on first use) instead of
        // once per term (a refined axis puts thousands of terms in one residue class, and the
        // window coefficient and the phasor were most of the solve's time). The table spans
        // the orders that carry a term onto a listed line; others are made when asked.
        let (mut lo, mut hi) = (vec![i64::MAX; terms.len()], vec![i64::MIN; terms.len()]);
        list.for_each(true, |t| {
            let st = t.stage as usize - 1;
            lo[st] = lo[st].min(t.index.min(-t.index));
            hi[st] = hi[st].max(t.index.max(-t.index));
        });
        let tables = terms
            .iter()
            .enumerate()
            .map(|(st, by_class)| {
                let uc = units_c[st].max(1);
                let ats = by_class.values().flatten().map(|&(at, _, _)| at);
                let (amin, amax) = ats.fold((i64::MAX, i64::MIN), |(a, b), x| (a.min(x), b.max(x)));
                let (q0, q1) = if lo[st] > hi[st] || amin > amax {
                    (0, -1)
                } else {
                    (
                        (lo[st] - amax).div_euclid(uc),
                        (hi[st] - amin).div_euclid(uc) + 1,
                    )
                };
                let planets = paths.stages[st].planets();
                FactorTable {
                    q0,
                    len: (q1 - q0 + 1).max(0) as usize,
                    values: vec![None; planets * (q1 - q0 + 1).max(0) as usize],
                }
            })
            .collect();
        BinReader {
            paths,
            units_c,
            terms,
            tables,
            planet: asm.contacts.iter().map(|c| c.planet).collect(),
        }
    }

    /// Stage `st`'s (0-based) sensor coefficient at frequency `index f0`.
    fn stage_at(&mut self, st: usize, index: i64) -> C64 {
        let path = &self.paths.stages[st];
        let uc = self.units_c[st].max(1);
        let table = &mut self.tables[st];
        let mut c = ZERO;
        for &(at, m, f) in self.terms[st]
            .get(&index.rem_euclid(uc))
            .into_iter()
            .flatten()
        {
            // The window order that carries the term onto the frequency.
            let q = (index - at) / uc;
            let planet = self.planet[m];
            if let Some(v) = table.get(planet, q, || path.factor(planet, q)) {
                c += v * f;
            }
        }
        c
    }
}

/// Per planet and window order `q` (from `q0`), the sensor factor of [`BinReader`], made on
/// first use (`Some(None)`: the window has no such order).
struct FactorTable {
    q0: i64,
    len: usize,
    values: Vec<Option<Option<C64>>>,
}

impl FactorTable {
    fn get(&mut self, planet: usize, q: i64, make: impl FnOnce() -> Option<C64>) -> Option<C64> {
        let i = q - self.q0;
        if i < 0 || i as usize >= self.len {
            return make();
        }
        let slot = &mut self.values[planet * self.len + i as usize];
        *slot.get_or_insert_with(make)
    }
}
