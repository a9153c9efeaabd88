//! One harmonic-balance job: the setup of a design, the solve on one lattice and the growth
//! of the lattice until the lines settle (the parent module's docs, sections Method and
//! Truncation).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::complex::C64;
use super::config::HbSettings;
use super::error::HbError;
use super::gmres::gmres;
use super::lattice::Lattice;
use super::operator::Operator;
use super::pool;
use super::sensor::{read_sensor, sensor_lines};
use super::stability::margin_of;
use super::state::{ContactSolution, HbOutcome, Modal, RingModes};
use super::steady::SteadyState;
use crate::gearbox::Design;
use crate::lumped::assembly::{Assembly, MeshKind};
use crate::lumped::damping::{damping, Damping};
use crate::lumped::modes::Mode;
use crate::lumped::system::System;
use crate::spectrum::{Line, OutputRange};

/// How far a growth probe's residual falls before its change of the lines is read.
const PROBE: f64 = 1e-3;

/// Solves for the contact deflections on the rectangle `|k| <= orders[0]`, `|l| <= orders[1]`
/// (lattice frequencies `k base_hz[0] + l base_hz[1]`; stage-0 contacts vary along `k`, the
/// others along `l`), warm-started from `start` if given.
#[doc(hidden)]
pub fn solve_contacts(
    asm: &Assembly,
    modes: &[Mode],
    damping: &Damping,
    base_hz: [f64; 2],
    orders: [usize; 2],
    start: Option<&ContactSolution>,
    settings: &HbSettings,
) -> Result<ContactSolution, HbError> {
    let modal = Modal::new(asm, modes, damping);
    let lattice = Lattice::rectangle(orders[0], orders[1]);
    solve_on(
        asm,
        &modal,
        (base_hz, [1, 1]),
        &lattice,
        start,
        None,
        settings,
        0.0,
    )
    .map(|(sol, _)| sol)
}

/// Solves on `lattice` (orders of `base.0[axis]`, which is `fm / base.1[axis]` on an axis
/// refined for a tooth fault, [`refined`]) from `start` (reusing the blocks of `previous`);
/// `probe > 0` stops GMRES once the starting residual has fallen by that factor ([`gmres`]).
#[allow(clippy::too_many_arguments)]
fn solve_on(
    asm: &Assembly,
    modal: &Modal,
    base: ([f64; 2], [u32; 2]),
    lattice: &Lattice,
    start: Option<&ContactSolution>,
    previous: Option<&Operator>,
    settings: &HbSettings,
    probe: f64,
) -> Result<(ContactSolution, Operator), HbError> {
    let r = asm.contacts.len();
    let op = Operator::new(asm, modal, base.0, base.1, lattice, previous);
    // The kept half of the lattice (the rest are the conjugate mirrors), the centre last.
    let nh = op.nh;
    // The static deflections at the mean stiffness, at (0, 0) only.
    let mut b = pool::take(op.len());
    let p00 = nh - 1;
    debug_assert_eq!(lattice.index(0, 0), Some(p00));
    for i in 0..modal.w.len() {
        let s = modal.f[i] / (modal.w[i] * modal.w[i]);
        for m in 0..r {
            b[m * nh + p00] += C64::new(s * modal.a[i * r + m], 0.0);
        }
    }
    if b.iter().any(|z| !z.is_finite()) || !op.finite() {
        return Err(HbError::NonFinite);
    }
    // Solve for the dynamic part `e = d - b` (`b`: the static deflections at the mean
    // stiffness), `e + G Gamma e = -G Gamma b`, so that rounding scales with the dynamic
    // response, not with the static one (the planet phasing cancels lines to that level).
    // Both written in full by `apply`.
    let mut rhs = pool::take_dirty(op.len());
    let mut work = pool::take_dirty(op.len());
    op.apply_sparse(&b, &mut rhs, &mut work);
    for (y, bb) in rhs.iter_mut().zip(&b) {
        *y = bb - *y; // exact at (0, 0), where Gamma b vanishes
    }
    // A warm start writes every kept point below; a cold one starts from zero.
    let mut e = match start {
        Some(_) => pool::take_dirty(op.len()),
        None => pool::take(op.len()),
    };
    if let Some(st) = start {
        let snp = st.lattice.points();
        for (k, l, p) in lattice.iter().take(nh) {
            // One lookup per point (zero outside the previous lattice).
            let Some(q) = st.lattice.index(k, l) else {
                for m in 0..r {
                    e[m * nh + p] = -b[m * nh + p];
                }
                continue;
            };
            for m in 0..r {
                e[m * nh + p] = st.d[m * snp + q] - b[m * nh + p];
            }
        }
    }
    let (iterations, residual) = gmres(&op, &rhs, &mut e, settings, probe)?;
    let forces = op.dynamic_forces(&e, &b);
    let f = op.expand(&forces);
    pool::give(forces);
    for (ei, bi) in e.iter_mut().zip(&b) {
        *ei += bi;
    }
    let d = op.expand(&e);
    for v in [e, b, rhs, work] {
        pool::give(v);
    }
    let sol = ContactSolution {
        lattice: lattice.clone(),
        r,
        d,
        f,
        iterations,
        residual,
    };
    Ok((sol, op))
}

/// Runs the lumped model of a design by harmonic balance and returns its lines (the same
/// lines, in the same order, as [`crate::lumped::newmark::run`]).
pub fn run(d: &Design, range: &OutputRange) -> Result<HbOutcome, HbError> {
    run_with(d, range, &HbSettings::default())
}

/// [`run`] with explicit tolerances.
pub fn run_with(d: &Design, range: &OutputRange, s: &HbSettings) -> Result<HbOutcome, HbError> {
    steady_state_with(d, range, s).map(|st| st.outcome)
}

/// [`run`]'s steady state, kept for its time signal ([`SteadyState::sensor`]).
pub fn steady_state(d: &Design, range: &OutputRange) -> Result<SteadyState, HbError> {
    steady_state_with(d, range, &HbSettings::default())
}

fn steady_state_with(
    d: &Design,
    range: &OutputRange,
    s: &HbSettings,
) -> Result<SteadyState, HbError> {
    let setup = Setup::new(d)?;
    let (asm, modal, base_hz, z, ring) = (
        &setup.sys.assembly,
        &setup.modal,
        setup.base_hz,
        setup.z,
        &setup.ring,
    );
    let two = d.stages.len() == 2;
    // The stability check is the healthy waveforms' (mesh harmonics of `fm`); the fault's
    // own orders are not checked.
    let (margin, stage, harmonic, f1_hz, f2_hz) = margin_of(asm, modal, setup.mesh_hz);
    if margin < s.stability_margin {
        return Err(HbError::Unstable {
            stage,
            harmonic,
            f1_hz,
            f2_hz,
            margin,
            limit: s.stability_margin,
        });
    }
    let hmax = |st: usize| {
        asm.contacts
            .iter()
            .filter(|c| c.stage == st)
            .map(|c| c.waveform.harmonics())
            .max()
            .unwrap_or(0)
    };
    // The lattice: the stiffness harmonics plus the output's orders along each axis (the
    // first-order response), the output's orders plus one across (the mixed orders the lines
    // read). The lattice grows by a quarter of the stiffness harmonics along each axis and one
    // order across until its lines differ from the previous lattice's by at most `tol` of the
    // strongest line.
    let (h1, h2) = (hmax(0), if two { hmax(1) } else { 0 });
    let out = range.harmonics.max(range.intermod) as usize + 1;
    let mut shape = [
        h1 + range.harmonics as usize + 1,
        if two { h2 + out } else { 0 },
        if two { out } else { 0 },
    ];
    let step = [
        (h1 / 8).max(2),
        if two { (h2 / 8).max(2) } else { 0 },
        usize::from(two),
    ];
    if setup.refined() {
        let points = refined_plus(shape, z).points();
        if points > s.max_fault_points {
            let stage = if z[0] > 1 { 1 } else { 2 };
            return Err(HbError::Fault {
                stage,
                why: format!(
                    "its orders of fm / {} make a first lattice of {points} points, more than {}",
                    z[stage as usize - 1],
                    s.max_fault_points
                ),
            });
        }
    }
    let mut iterations = 0;
    let mut solve = |shape: [usize; 3],
                     start: Option<&(ContactSolution, Operator, Vec<Line>)>,
                     probe: f64|
     -> Result<(ContactSolution, Operator, Vec<Line>), HbError> {
        let lattice = refined_plus(shape, z);
        if lattice.points() > s.max_points {
            return Err(HbError::Truncation {
                k1: lattice.k_max(),
                l2: lattice.l_max(),
                points: lattice.points(),
            });
        }
        let (sol, op) = solve_on(
            asm,
            modal,
            (base_hz, z),
            &lattice,
            start.map(|p| &p.0),
            start.map(|p| &p.1),
            s,
            probe,
        )?;
        iterations += sol.iterations;
        let lines = sensor_lines(d, range, asm, &sol, ring, s.reading, z);
        if lines
            .iter()
            .any(|l| !l.amplitude.is_finite() || !l.phase_rad.is_finite())
        {
            return Err(HbError::NonFinite);
        }
        Ok((sol, op, lines))
    };
    // The change is measured on the mesh lines `k >= 1`: the cross-stage lines `k = 0` read
    // the same lattice terms through other window orders, and leaving them out keeps where
    // the growth stops (so every `k >= 1` line) what it was before they were listed.
    let change_of = |new: &[Line], old: &[Line]| {
        let top = new
            .iter()
            .filter(|l| l.k != 0)
            .map(|l| l.amplitude)
            .fold(0.0, f64::max);
        let diff = new
            .iter()
            .zip(old)
            .filter(|(a, _)| a.k != 0)
            .map(|(a, b)| (phasor(a) - phasor(b)).norm())
            .fold(0.0, f64::max);
        if top > 0.0 {
            diff / top
        } else {
            0.0
        }
    };
    // Each growth is first a probe: the grown lattice's correction to the current solution,
    // solved only until its residual has fallen by `PROBE` (the change of the lines is then
    // known to about that relative accuracy, plenty to compare it with `tol`). If the lines
    // changed by at most `tol`, the current, fully converged solution is the answer (its
    // truncation error is the change); otherwise the probe is converged in full and grown
    // again.
    let mut current = solve(shape, None, 0.0)?;
    let change = loop {
        for (v, g) in shape.iter_mut().zip(step) {
            *v += g;
        }
        let probe = solve(shape, Some(&current), PROBE)?;
        let change = change_of(&probe.2, &current.2);
        if change <= s.tol {
            break change;
        }
        current = solve(shape, Some(&probe), 0.0)?;
    };
    let (sol, _, mut lines) = current;
    read_sensor(d, range, asm, &sol, ring, z, &mut lines);
    let outcome = HbOutcome {
        lines,
        k1: sol.lattice.k_max() / z[0] as usize,
        l2: sol.lattice.l_max() / z[1] as usize,
        fault_teeth: z,
        points: sol.lattice.points(),
        iterations,
        residual: sol.residual,
        truncation_change: change,
        stability_margin: margin,
        dof: asm.n,
        contacts: asm.contacts.len(),
    };
    let ring = ring
        .iter()
        .map(|&m| (asm.contacts[m].stage, asm.contacts[m].planet, m))
        .collect();
    Ok(SteadyState {
        outcome,
        solution: sol,
        ring,
        base_hz,
        ring_modes: RingModes::new(asm, &setup.sys.modes, modal),
        ring_motion: std::sync::OnceLock::new(),
    })
}

/// The lines of a design's steady state on a given lattice (no growth, no stability check).
#[doc(hidden)]
pub fn lines_on(
    d: &Design,
    range: &OutputRange,
    lattice: &Lattice,
    s: &HbSettings,
) -> Result<(Vec<Line>, usize), HbError> {
    let setup = Setup::new(d)?;
    let asm = &setup.sys.assembly;
    let (sol, _) = solve_on(
        asm,
        &setup.modal,
        (setup.base_hz, setup.z),
        lattice,
        None,
        None,
        s,
        0.0,
    )?;
    let mut lines = sensor_lines(d, range, asm, &sol, &setup.ring, s.reading, setup.z);
    read_sensor(d, range, asm, &sol, &setup.ring, setup.z, &mut lines);
    Ok((lines, sol.iterations))
}

/// What every harmonic-balance solve of a design starts from.
pub(super) struct Setup {
    /// The modal decomposition (one per job).
    pub(super) sys: System,
    /// The elastic modes' contact participations, with the system's damping (the Newmark
    /// job's, without its time plan, whose record limit HB does not have).
    pub(super) modal: Modal,
    /// The stages' mesh frequencies (0 for one stage).
    pub(super) mesh_hz: [f64; 2],
    /// Per axis, the teeth `Z` of the stage's faulty member (1 without a fault): the axis
    /// counts orders of `fm / Z` ([`refined`](super::refined)).
    pub(super) z: [u32; 2],
    /// The lattice's base frequencies, `mesh_hz / z`.
    pub(super) base_hz: [f64; 2],
    /// The ring contacts (the sensor's).
    pub(super) ring: Vec<usize>,
}

impl Setup {
    pub(super) fn new(d: &Design) -> Result<Setup, HbError> {
        let sys = System::new(d);
        let damping = damping(d, &sys);
        let modal = Modal::new(&sys.assembly, &sys.modes, &damping);
        let mesh_hz = [
            d.stages[0].mesh_hz,
            d.stages.get(1).map_or(0.0, |s| s.mesh_hz),
        ];
        let mut z = [1u32; 2];
        let grid = crate::spectrum::FrequencyGrid::with_faults(d);
        for (a, st) in d.stages.iter().enumerate().take(2) {
            if let Some(f) = &st.fault {
                // The sensor reads a refined axis's orders in units of the line grid's f0:
                // `Zr fc / Z` must be a whole number of them (the grid is refined for sun and
                // planet faults; a ring fault's `Z = Zr` gives `fc`).
                let cu = if a == 0 { grid.p } else { grid.r };
                if (i64::from(st.ring_teeth) * cu) % i64::from(f.teeth.max(1)) != 0 {
                    return Err(HbError::Fault {
                        stage: st.index,
                        why: "its orders are not on the line grid".into(),
                    });
                }
                z[a] = f.teeth.max(1);
            }
        }
        let base_hz = [mesh_hz[0] / f64::from(z[0]), mesh_hz[1] / f64::from(z[1])];
        let ring = (0..sys.assembly.contacts.len())
            .filter(|&m| sys.assembly.contacts[m].kind == MeshKind::Ring)
            .collect();
        Ok(Setup {
            sys,
            modal,
            mesh_hz,
            z,
            base_hz,
            ring,
        })
    }

    /// Whether an axis is refined for a tooth fault.
    fn refined(&self) -> bool {
        self.z.iter().any(|&v| v > 1)
    }
}

/// The plus of `shape = [K1, L2, T]` (in mesh orders) on axes refined by `z`: every order
/// of `fm / z` up to `K1 z` along `k` and `L2 z` along `l`, the band across `T z` of that
/// axis's orders wide; [`Lattice::plus`] without refinement.
pub(super) fn refined_plus(shape: [usize; 3], z: [u32; 2]) -> Lattice {
    let (z0, z1) = (z[0] as usize, z[1] as usize);
    let (k1, l2) = (shape[0] * z0, shape[1] * z1);
    let (t_rows, t_cols) = (shape[2] * z1, shape[2] * z0);
    Lattice::new(
        (0..=l2)
            .map(|l| if l <= t_rows { k1 } else { t_cols.min(k1) })
            .collect(),
    )
}

/// A line's complex coefficient `amplitude e^{j phase}`.
fn phasor(l: &Line) -> C64 {
    C64::from_polar(l.amplitude, l.phase_rad)
}
