//! Newmark integration of `M q'' + C q' + K(t) q = F` with `K(t) = K_s + sum_m k_m(t) w_m w_m^T`,
//! by default average acceleration (`gamma = 1/2`, `beta = 1/4`,
//! [`NewmarkConfig::average_acceleration`]).
//!
//! Each step solves `K_eff(t_{n+1}) q_{n+1} = F_{n+1} + M (a0 q + a2 v + a3 a) + C (a1 q + a4 v + a5 a)`
//! with `K_eff(t) = K(t) + a0 M + a1 C`, then `a_{n+1} = a0 (q_{n+1} - q) - a2 v - a3 a` and
//! `v_{n+1} = v + dt ((1 - gamma) a + gamma a_{n+1})`, where `a0 = 1 / (beta dt^2)`,
//! `a1 = gamma / (beta dt)`, `a2 = 1 / (beta dt)`, `a3 = 1 / (2 beta) - 1`,
//! `a4 = gamma / beta - 1`, `a5 = dt (gamma / beta - 2) / 2` (Bathe's notation; average
//! acceleration: `4 / dt^2`, `2 / dt`, `4 / dt`, 1, 1, 0). They are computed in one place,
//! from a [`NewmarkConfig`]. The stiffness and the force are those of `t_{n+1}` (not lagged by
//! a step). Unconditionally stable for `2 beta >= gamma >= 1/2`.
//!
//! - [`Fast`]: `K_eff(t) = K0 + W D(t) W^T` with `K0` at the mean mesh stiffness and
//!   `D = diag(k_m(t) - k_mean_m)`; `K0` is factorised once (Cholesky, then kept as the dense
//!   `K0^-1`, whose product vectorises) and each step solves the small `r x r` capacitance
//!   system of the Woodbury identity `x = y - Z (I + D G)^-1 D W^T y`, `y = K0^-1 b`,
//!   `Z = K0^-1 W`, `G = W^T Z`. Rayleigh damping ([`RayleighDamping`]) is folded into
//!   that one product (see `StiffnessDampingFold`); any other damping matrix (modal damping)
//!   costs one more dense product per step. The waveform is each contact's band-limited
//!   series (`mesh::MeshStiffness`).
//! - [`Plain`]: assembles and factorises the dense `K_eff(t)` every step (the reference).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::assembly::Assembly;
use super::damping::RayleighDamping;
use nalgebra::{Cholesky, DMatrix, DVector};

/// A numerical failure, with where it happened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewmarkError {
    /// The state stopped being finite or grew without bound.
    #[error("the integration diverged at t = {time:.6} s (step {step})")]
    Diverged {
        /// Time of the failing step, s.
        time: f64,
        /// Step number.
        step: u64,
    },
    /// The effective stiffness is not positive definite (its Cholesky factorisation failed).
    #[error("the effective stiffness is not positive definite at t = {time:.6} s (step {step})")]
    NotPositiveDefinite {
        /// Time, s (0 for the factorisation of `K0` in [`Fast::new`]).
        time: f64,
        /// Step number (0 for the factorisation of `K0` in [`Fast::new`]).
        step: u64,
    },
    /// The capacitance system `(I + D G) c = D W^T y` of the fast integrator did not converge
    /// by fixed-point iteration and its LU factorisation met a zero (or non-finite) pivot.
    #[error("capacitance system singular at t = {time:.6} s (step {step})")]
    CapacitanceSingular {
        /// Time of the failing step, s.
        time: f64,
        /// Step number.
        step: u64,
    },
}

/// Integration statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Steps taken.
    pub steps: u64,
    /// Factorisations of an `n x n` matrix.
    pub factorizations: u64,
    /// Fixed-point iterations of the capacitance system (fast integrator).
    pub capacitance_iterations: u64,
    /// Steps whose capacitance system was solved by LU instead.
    pub capacitance_fallbacks: u64,
}

/// Displacement, velocity and acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Displacements `q` (translations in m, rotations as base-circle displacements).
    pub q: Vec<f64>,
    /// Velocities `dq/dt`.
    pub v: Vec<f64>,
    /// Accelerations `d2q/dt2`.
    pub a: Vec<f64>,
}

/// The time one step after `t`: `(n + 1) dt` when `t` is step `n`'s time `n dt` (a state
/// started at `t = 0`), so that the times are the products, rounded once, and not a running
/// sum whose rounding accumulates (over the 10^6 steps of a tooth fault's long record the sum
/// drifts by up to 4e-10 s: a phase error of 4e-7 rad at the mesh frequency, which leaks the
/// mesh line into its neighbouring bins at 5e-7 of its amplitude, measured against the
/// harmonic balance); `t + dt` otherwise.
#[inline]
pub fn next_time(t: f64, dt: f64) -> f64 {
    let n = (t / dt).round();
    if (0.0..9.0e15).contains(&n) && n * dt == t {
        (n + 1.0) * dt
    } else {
        t + dt
    }
}

impl State {
    /// At rest at `t = 0` in displacement `q` (velocities and accelerations zero): the start
    /// from a static solution.
    pub fn at_rest(q: Vec<f64>) -> State {
        let n = q.len();
        State {
            t: 0.0,
            q,
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }
}

/// Newmark's two parameters and the time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkConfig {
    /// Newmark's `beta`: weight of the new acceleration in the displacement update
    /// (`q_{n+1} = q + dt v + dt^2 ((1/2 - beta) a + beta a_{n+1})`).
    pub beta: f64,
    /// Newmark's `gamma`: weight of the new acceleration in the velocity update
    /// (`v_{n+1} = v + dt ((1 - gamma) a + gamma a_{n+1})`); above 1/2 it damps numerically.
    pub gamma: f64,
    /// Time step, s.
    pub dt: f64,
}

impl NewmarkConfig {
    /// The average-acceleration (trapezoidal) rule, `beta = 1/4`, `gamma = 1/2`: second order,
    /// unconditionally stable, no numerical damping. The integrators' default.
    pub fn average_acceleration(dt: f64) -> Self {
        NewmarkConfig {
            beta: 0.25,
            gamma: 0.5,
            dt,
        }
    }

    /// The integration constants (the one place they are computed).
    fn coefficients(&self) -> Coefficients {
        let NewmarkConfig { beta, gamma, dt } = *self;
        Coefficients {
            dt,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: 0.5 * dt * (gamma / beta - 2.0),
            old_weight: 1.0 - gamma,
            new_weight: gamma,
        }
    }
}

/// The constants of one [`NewmarkConfig`] (module docs; Bathe's `a0..a5`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// Time step, s.
    dt: f64,
    /// `1 / (beta dt^2)`: of `M` in `K_eff` and of `q` in the mass term.
    a0: f64,
    /// `gamma / (beta dt)`: of `C` in `K_eff` and of `q` in the damping term.
    a1: f64,
    /// `1 / (beta dt)`: of `v` in the mass term.
    a2: f64,
    /// `1 / (2 beta) - 1`: of `a` in the mass term.
    a3: f64,
    /// `gamma / beta - 1`: of `v` in the damping term.
    a4: f64,
    /// `dt (gamma / beta - 2) / 2`: of `a` in the damping term.
    a5: f64,
    /// `1 - gamma`: weight of the old acceleration in the velocity update.
    old_weight: f64,
    /// `gamma`: weight of the new acceleration in the velocity update.
    new_weight: f64,
}

/// `K + a1 C + a0 M` in place: the effective stiffness of stiffness `k` (dense row-major).
fn add_effective_terms(asm: &Assembly, co: &Coefficients, c: &[f64], k: &mut [f64]) {
    let n = asm.n;
    for i in 0..n {
        for j in 0..n {
            k[i * n + j] += co.a1 * c[i * n + j];
        }
        k[i * n + i] += co.a0 * asm.mass[i];
    }
}

/// A sparse matrix in compressed rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Csr {
    start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    /// The non-zeros of a dense row-major `n x n` matrix.
    pub(crate) fn from_dense(a: &[f64], n: usize) -> Self {
        let mut start = vec![0];
        let mut col = Vec::new();
        let mut val = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if a[i * n + j] != 0.0 {
                    col.push(j);
                    val.push(a[i * n + j]);
                }
            }
            start.push(col.len());
        }
        Csr { start, col, val }
    }

    /// Row `i` times `x`.
    #[inline(always)]
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        self.col[a..b]
            .iter()
            .zip(&self.val[a..b])
            .map(|(&j, v)| v * x[j])
            .sum()
    }
}

/// The right-hand side `F + M (a0 q + a2 v + a3 a) + C (a1 q + a4 v + a5 a)`.
#[inline(always)]
fn rhs(
    asm: &Assembly,
    c: &Csr,
    co: &Coefficients,
    s: &State,
    scratch: &mut [f64],
    out: &mut [f64],
) {
    let n = asm.n;
    for i in 0..n {
        scratch[i] = co.a1 * s.q[i] + co.a4 * s.v[i] + co.a5 * s.a[i];
    }
    for i in 0..n {
        out[i] = asm.force[i]
            + asm.mass[i] * (co.a0 * s.q[i] + co.a2 * s.v[i] + co.a3 * s.a[i])
            + c.row_dot(i, scratch);
    }
}

/// The new acceleration and velocity from the new displacements `q1`, then `s <- (t1, q1)`.
#[inline(always)]
fn finish_step(
    co: &Coefficients,
    s: &mut State,
    q1: &[f64],
    t1: f64,
    step: u64,
) -> Result<(), NewmarkError> {
    let mut ok = true;
    for i in 0..s.q.len() {
        let a_new = co.a0 * (q1[i] - s.q[i]) - co.a2 * s.v[i] - co.a3 * s.a[i];
        s.v[i] += co.dt * (co.old_weight * s.a[i] + co.new_weight * a_new);
        s.a[i] = a_new;
        s.q[i] = q1[i];
        ok &= q1[i].is_finite() && q1[i].abs() < 1e6;
    }
    s.t = t1;
    if ok {
        Ok(())
    } else {
        Err(NewmarkError::Diverged { time: t1, step })
    }
}

/// The reference integrator: a dense factorisation per step.
#[derive(Debug, Clone)]
pub struct Plain<'a> {
    asm: &'a Assembly,
    c: Vec<f64>,
    c_sparse: Csr,
    co: Coefficients,
    /// Statistics.
    pub stats: Stats,
    scratch: Vec<f64>,
    b: Vec<f64>,
}

impl<'a> Plain<'a> {
    /// An integrator with the damping matrix `c` (dense row-major, e.g.
    /// [`RayleighDamping::matrix`]) and the scheme `config`.
    pub fn new(asm: &'a Assembly, c: Vec<f64>, config: NewmarkConfig) -> Self {
        let n = asm.n;
        Plain {
            asm,
            c_sparse: Csr::from_dense(&c, n),
            c,
            co: config.coefficients(),
            stats: Stats::default(),
            scratch: vec![0.0; n],
            b: vec![0.0; n],
        }
    }

    /// Advances `s` by one step.
    pub fn step(&mut self, s: &mut State) -> Result<(), NewmarkError> {
        let n = self.asm.n;
        let t1 = next_time(s.t, self.co.dt);
        rhs(
            self.asm,
            &self.c_sparse,
            &self.co,
            s,
            &mut self.scratch,
            &mut self.b,
        );
        let mut k = self.asm.k_at(t1);
        add_effective_terms(self.asm, &self.co, &self.c, &mut k);
        let step = self.stats.steps + 1;
        let chol = Cholesky::new(DMatrix::from_row_slice(n, n, &k))
            .ok_or(NewmarkError::NotPositiveDefinite { time: t1, step })?;
        let x = chol.solve(&DVector::from_column_slice(&self.b));
        self.stats.steps = step;
        self.stats.factorizations += 1;
        finish_step(&self.co, s, x.as_slice(), t1, step)
    }
}

/// The fast integrator: one factorisation, a small capacitance solve per step.
#[derive(Debug, Clone)]
pub struct Fast<'a> {
    asm: &'a Assembly,
    co: Coefficients,
    /// Statistics.
    pub stats: Stats,
    /// `K0^-1`, row-major (symmetrised). A dense product vectorises far better than the two
    /// triangular sweeps of a factor or the sparse gathers of the damping, which are chains of
    /// dependent or scattered operations.
    kinv: Vec<f64>,
    /// The Rayleigh damping folded into the product by `K0^-1` (zero with a damping matrix).
    fold: StiffnessDampingFold,
    /// A general damping matrix (modal damping), dense row-major, multiplied each step;
    /// `None` for Rayleigh damping (folded).
    c_dense: Option<Vec<f64>>,
    /// `C sv` of a general damping matrix.
    c_sv: Vec<f64>,
    /// Right-hand side and `s = a1 q + v`.
    b: Vec<f64>,
    sv: Vec<f64>,
    /// `Z^T = (K0^-1 W)^T`, row-major `r x n`.
    zt: Vec<f64>,
    /// `G = W^T Z`, `r x r`.
    g: Vec<f64>,
    y: Vec<f64>,
    gc: Vec<f64>,
    h: Vec<f64>,
    rhs_r: Vec<f64>,
    dk: Vec<f64>,
    k_now: Vec<f64>,
    c_prev: Vec<f64>,
    c_iter: Vec<f64>,
    piv: Vec<usize>,
    simd: bool,
}

/// `b <- L^-1 b` with `lt = L^T` row-major (column sweeps: vectorisable axpys).
#[inline(always)]
fn solve_lower(lt: &[f64], n: usize, b: &mut [f64]) {
    for j in 0..n {
        let x = b[j] / lt[j * n + j];
        b[j] = x;
        let col = &lt[j * n + j + 1..(j + 1) * n];
        for (bi, lij) in b[j + 1..].iter_mut().zip(col) {
            *bi -= lij * x;
        }
    }
}

/// `b <- L^-T b` with `l` row-major (row sweeps: vectorisable axpys).
#[inline(always)]
fn solve_upper_t(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let x = b[i] / l[i * n + i];
        b[i] = x;
        let row = &l[i * n..i * n + i];
        for (bj, lij) in b[..i].iter_mut().zip(row) {
            *bj -= lij * x;
        }
    }
}

/// The damping term `C sv` of the right-hand side, `sv = a1 q + a4 v + a5 a`, folded into the
/// one product by `K0^-1`. With `C = alpha M + beta K_mean` and
/// `K0 = (1 + a1 beta) K_mean + (a0 + a1 alpha) M`,
/// `K0^-1 C sv = direct sv + K0^-1 (mass M sv)`: the damping needs no product of its own.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StiffnessDampingFold {
    /// `beta / (1 + a1 beta)`: multiplies `sv`, added to `y = K0^-1 b` after the product.
    direct: f64,
    /// `alpha - beta (a0 + a1 alpha) / (1 + a1 beta)`: multiplies `M sv` in `b`, before the
    /// product (the mass-proportional damping minus what the stiffness-proportional part
    /// gives back through `K0^-1 K_mean`).
    mass: f64,
}

impl StiffnessDampingFold {
    fn new(damping: RayleighDamping, co: &Coefficients) -> Self {
        let RayleighDamping { alpha, beta } = damping;
        let (a0, a1) = (co.a0, co.a1);
        StiffnessDampingFold {
            direct: beta / (1.0 + a1 * beta),
            mass: alpha - beta * (a0 + a1 * alpha) / (1.0 + a1 * beta),
        }
    }
}

impl<'a> Fast<'a> {
    /// An integrator with Rayleigh damping `damping` (on the mean stiffness) and the scheme
    /// `config`; factorises `K0`. Uses the AVX2 + FMA kernels where the processor has them.
    pub fn new(
        asm: &'a Assembly,
        damping: RayleighDamping,
        config: NewmarkConfig,
    ) -> Result<Self, NewmarkError> {
        let co = config.coefficients();
        let c = damping.matrix(asm, &asm.k_mean());
        Self::build(
            asm,
            &c,
            StiffnessDampingFold::new(damping, &co),
            None,
            config,
        )
    }

    /// An integrator with any symmetric damping matrix `c` (dense row-major, e.g. modal
    /// damping) and the scheme `config`: one more dense product per step than Rayleigh.
    pub fn with_damping_matrix(
        asm: &'a Assembly,
        c: Vec<f64>,
        config: NewmarkConfig,
    ) -> Result<Self, NewmarkError> {
        let none = StiffnessDampingFold {
            direct: 0.0,
            mass: 0.0,
        };
        Self::build(asm, &c.clone(), none, Some(c), config)
    }

    fn build(
        asm: &'a Assembly,
        c: &[f64],
        fold: StiffnessDampingFold,
        c_dense: Option<Vec<f64>>,
        config: NewmarkConfig,
    ) -> Result<Self, NewmarkError> {
        let co = config.coefficients();
        let n = asm.n;
        let r = asm.contacts.len();
        let mut k0 = asm.k_mean();
        add_effective_terms(asm, &co, c, &mut k0);
        let chol = Cholesky::new(DMatrix::from_row_slice(n, n, &k0))
            .ok_or(NewmarkError::NotPositiveDefinite { time: 0.0, step: 0 })?;
        let lm = chol.l();
        let mut l = vec![0.0; n * n];
        let mut lt = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                l[i * n + j] = lm[(i, j)];
                lt[j * n + i] = lm[(i, j)];
            }
        }
        // Z = K0^-1 W column by column, stored transposed.
        let mut zt = vec![0.0; n * r];
        for (m, cont) in asm.contacts.iter().enumerate() {
            let col = &mut zt[m * n..(m + 1) * n];
            for (&i, &w) in cont.dofs.iter().zip(&cont.w) {
                col[i] += w;
            }
            solve_lower(&lt, n, col);
            solve_upper_t(&l, n, col);
        }
        // K0^-1 column by column (K0 X = I), symmetrised, then beta K0^-1 K_mean.
        let mut kinv = vec![0.0; n * n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            col.fill(0.0);
            col[j] = 1.0;
            solve_lower(&lt, n, &mut col);
            solve_upper_t(&l, n, &mut col);
            for i in 0..n {
                kinv[i * n + j] += 0.5 * col[i];
                kinv[j * n + i] += 0.5 * col[i];
            }
        }
        let mut g = vec![0.0; r * r];
        for (a, ca) in asm.contacts.iter().enumerate() {
            for b in 0..r {
                g[a * r + b] = ca
                    .dofs
                    .iter()
                    .zip(&ca.w)
                    .map(|(&i, &w)| w * zt[b * n + i])
                    .sum();
            }
        }
        Ok(Fast {
            asm,
            co,
            stats: Stats {
                factorizations: 1,
                ..Stats::default()
            },
            kinv,
            fold,
            c_dense,
            c_sv: vec![0.0; n],
            b: vec![0.0; n],
            sv: vec![0.0; n],
            zt,
            g,
            y: vec![0.0; n],
            gc: vec![0.0; r],
            h: vec![0.0; r * r],
            rhs_r: vec![0.0; r],
            dk: vec![0.0; r],
            k_now: asm.contacts.iter().map(|c| c.stiffness(0.0)).collect(),

            c_prev: vec![0.0; r],
            c_iter: vec![0.0; r],
            #[cfg(target_arch = "x86_64")]
            simd: std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"),
            #[cfg(not(target_arch = "x86_64"))]
            simd: false,
            piv: vec![0; r],
        })
    }

    /// Solves `(I + D G) c = D W^T y` (in `rhs_r`): fixed-point iterations
    /// `c <- D s - D G c`, which converge fast because `|D G|` is small (the mesh stiffness
    /// variation against `K0`, dominated by `4 M / dt^2`); LU with pivoting when they do not.
    #[inline(always)]
    fn capacitance_solve(&mut self, r: usize) -> bool {
        self.c_prev.copy_from_slice(&self.rhs_r);
        self.c_iter.copy_from_slice(&self.rhs_r);
        // Converged when no entry moves by more than 1e-15 of the largest entry of the
        // right-hand side `D W^T y` (the solution's scale: `|D G|` is small). A fixed scale
        // keeps the test free of a running maximum, which would chain the iterations' entries.
        let scale = self.c_prev.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let tol = 1e-15 * scale;
        for _ in 0..12 {
            mat_vec(self.simd, &self.g, r, r, &self.c_iter, &mut self.gc);
            let mut converged = true;
            for a in 0..r {
                let new = self.c_prev[a] - self.dk[a] * self.gc[a];
                converged &= (new - self.c_iter[a]).abs() <= tol;
                self.rhs_r[a] = new;
            }
            self.c_iter.copy_from_slice(&self.rhs_r);
            self.stats.capacitance_iterations += 1;
            if converged {
                return true;
            }
        }
        // Not converged: solve directly.
        self.stats.capacitance_fallbacks += 1;
        let (g, dk) = (&self.g, &self.dk);
        for a in 0..r {
            for b in 0..r {
                self.h[a * r + b] = dk[a] * g[a * r + b] + if a == b { 1.0 } else { 0.0 };
            }
        }
        self.rhs_r.copy_from_slice(&self.c_prev);
        lu_solve(&mut self.h, r, &mut self.piv, &mut self.rhs_r)
    }

    /// Makes [`Fast::step`] take the portable (non-AVX2) path even where the processor has
    /// AVX2 and FMA, so tests can check it.
    #[cfg(test)]
    pub(crate) fn force_scalar(&mut self) {
        self.simd = false;
    }

    /// Contact stiffnesses at the time of the last step.
    pub(crate) fn contact_stiffness(&self) -> &[f64] {
        &self.k_now
    }

    /// Advances `s` by one step. Allocates nothing. Uses AVX2 + FMA code where the processor
    /// has it (detected at run time; the same operations otherwise, rounded differently: the
    /// results agree to ~1e-15 relative, and are identical run to run on one machine).
    pub fn step(&mut self, s: &mut State) -> Result<(), NewmarkError> {
        #[cfg(target_arch = "x86_64")]
        {
            if self.simd {
                // SAFETY: `simd` is true only when the processor supports AVX2 and FMA
                // (checked in `new` with `is_x86_feature_detected!`).
                return unsafe { self.step_avx2(s) };
            }
        }
        self.step_impl(s)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn step_avx2(&mut self, s: &mut State) -> Result<(), NewmarkError> {
        self.step_impl(s)
    }

    #[inline(always)]
    fn step_impl(&mut self, s: &mut State) -> Result<(), NewmarkError> {
        let n = self.asm.n;
        let r = self.asm.contacts.len();
        let co = self.co;
        let t1 = next_time(s.t, co.dt);
        let step = self.stats.steps + 1;
        // y = K0^-1 (F + M (a0 q + a2 v + a3 a) + C sv), sv = a1 q + a4 v + a5 a, with the
        // damping folded into the one product (`StiffnessDampingFold`).
        let fold = self.fold;
        for i in 0..n {
            let sv = co.a1 * s.q[i] + co.a4 * s.v[i] + co.a5 * s.a[i];
            self.sv[i] = sv;
            self.b[i] = self.asm.force[i]
                + self.asm.mass[i]
                    * (co.a0 * s.q[i] + co.a2 * s.v[i] + co.a3 * s.a[i] + fold.mass * sv);
        }
        if let Some(c) = &self.c_dense {
            mat_vec(self.simd, c, n, n, &self.sv, &mut self.c_sv);
            for (bi, ci) in self.b.iter_mut().zip(&self.c_sv) {
                *bi += ci;
            }
        }
        mat_vec(self.simd, &self.kinv, n, n, &self.b, &mut self.y);
        for (yi, si) in self.y.iter_mut().zip(&self.sv) {
            *yi += fold.direct * si;
        }
        // Capacitance system (I + D G) c = D W^T y.
        for (m, cont) in self.asm.contacts.iter().enumerate() {
            self.k_now[m] = cont.stiffness(t1);
            self.dk[m] = self.k_now[m] - cont.k_mean;
            self.rhs_r[m] = self.dk[m] * cont.deflection(&self.y);
        }
        if !self.capacitance_solve(r) {
            return Err(NewmarkError::CapacitanceSingular { time: t1, step });
        }
        // q1 = y - Z c (in place in y), column by column.
        for (m, &cm) in self.rhs_r.iter().enumerate() {
            let col = &self.zt[m * n..(m + 1) * n];
            for (yi, z) in self.y.iter_mut().zip(col) {
                *yi -= z * cm;
            }
        }
        self.stats.steps = step;
        let q1 = std::mem::take(&mut self.y);
        let res = finish_step(&co, s, &q1, t1, step);
        self.y = q1;
        res
    }
}

/// `y = A x` for a dense row-major `rows x cols` matrix, with the AVX2 + FMA kernel when
/// `simd` (the caller checked the processor) and portable code otherwise.
#[inline(always)]
fn mat_vec(simd: bool, a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    assert!(a.len() >= rows * cols && x.len() >= cols && y.len() >= rows);
    #[cfg(target_arch = "x86_64")]
    {
        if simd {
            // SAFETY: `simd` is set only where AVX2 and FMA were detected; the lengths are
            // checked above.
            unsafe { mat_vec_avx2(a, rows, cols, x, y) };
            return;
        }
    }
    let _ = simd;
    for i in 0..rows {
        let row = &a[i * cols..(i + 1) * cols];
        let mut acc = [0.0f64; 4];
        let mut j = 0;
        while j + 4 <= cols {
            for u in 0..4 {
                acc[u] += row[j + u] * x[j + u];
            }
            j += 4;
        }
        let mut t = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        for jj in j..cols {
            t += row[jj] * x[jj];
        }
        y[i] = t;
    }
}

/// The AVX2 + FMA kernel of [`mat_vec`]: four rows at a time, so each load of `x` serves
/// four fused multiply-adds, with one horizontal reduction per four rows.
///
/// # Safety
/// The processor must support AVX2 and FMA; `a`, `x`, `y` must hold `rows * cols`, `cols`
/// and `rows` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mat_vec_avx2(a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    use std::arch::x86_64::*;
    let cb = cols / 4 * 4;
    let (ap, xp) = (a.as_ptr(), x.as_ptr());
    let mut i = 0;
    while i + 4 <= rows {
        let p = [
            ap.add(i * cols),
            ap.add((i + 1) * cols),
            ap.add((i + 2) * cols),
            ap.add((i + 3) * cols),
        ];
        let (mut s0, mut s1, mut s2, mut s3) = (
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
        );
        let mut j = 0;
        while j < cb {
            let xv = _mm256_loadu_pd(xp.add(j));
            s0 = _mm256_fmadd_pd(_mm256_loadu_pd(p[0].add(j)), xv, s0);
            s1 = _mm256_fmadd_pd(_mm256_loadu_pd(p[1].add(j)), xv, s1);
            s2 = _mm256_fmadd_pd(_mm256_loadu_pd(p[2].add(j)), xv, s2);
            s3 = _mm256_fmadd_pd(_mm256_loadu_pd(p[3].add(j)), xv, s3);
            j += 4;
        }
        // [s0, s1, s2, s3] summed lane-wise: hadd pairs, then add the 128-bit halves.
        let t0 = _mm256_hadd_pd(s0, s1);
        let t1 = _mm256_hadd_pd(s2, s3);
        let sum = _mm256_add_pd(
            _mm256_permute2f128_pd(t0, t1, 0x20),
            _mm256_permute2f128_pd(t0, t1, 0x31),
        );
        let mut out = [0.0f64; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), sum);
        for (r, o) in out.iter().enumerate() {
            let mut t = *o;
            for jj in cb..cols {
                t += *p[r].add(jj) * x[jj];
            }
            y[i + r] = t;
        }
        i += 4;
    }
    for ii in i..rows {
        let row = &a[ii * cols..(ii + 1) * cols];
        y[ii] = row.iter().zip(x).map(|(p, q)| p * q).sum();
    }
}

/// Solves `h x = b` in place (LU with partial pivoting); false if singular.
#[inline(always)]
fn lu_solve(h: &mut [f64], r: usize, piv: &mut [usize], b: &mut [f64]) -> bool {
    for k in 0..r {
        let mut p = k;
        let mut best = h[k * r + k].abs();
        for i in k + 1..r {
            let v = h[i * r + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..r {
                h.swap(k * r + j, p * r + j);
            }
            b.swap(k, p);
        }
        let d = h[k * r + k];
        for i in k + 1..r {
            let f = h[i * r + k] / d;
            if f != 0.0 {
                h[i * r + k] = f;
                for j in k + 1..r {
                    h[i * r + j] -= f * h[k * r + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..r).rev() {
        let mut acc = b[k];
        for j in k + 1..r {
            acc -= h[k * r + j] * b[j];
        }
        b[k] = acc / h[k * r + k];
    }
    true
}

/// Static solution of `K(t) q = F` for a drivetrain with a rigid-body mode `phi` (or none):
/// solved as `(K + M phi phi^T M mu) q = F` with `F` free of the rigid component, so the
/// solution has none either.
pub fn static_solution(asm: &Assembly, t: f64, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    solve_static(asm, asm.k_at(t), phi)
}

/// The static solution at the mean mesh stiffness, `K_mean q = F` (rigid mode fixed as in
/// [`static_solution`]): the same for every planet of a symmetric design, unlike the
/// solution at one instant, where each planet's mesh sits at another point of its waveform.
pub fn mean_static_solution(asm: &Assembly, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    solve_static(asm, asm.k_mean(), phi)
}

fn solve_static(asm: &Assembly, mut k: Vec<f64>, phi: Option<&[f64]>) -> Option<Vec<f64>> {
    let n = asm.n;
    if let Some(phi) = phi {
        let mu = k.iter().step_by(n + 1).cloned().fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                k[i * n + j] += mu * asm.mass[i] * phi[i] * asm.mass[j] * phi[j];
            }
        }
    }
    let chol = Cholesky::new(DMatrix::from_row_slice(n, n, &k))?;
    Some(
        chol.solve(&DVector::from_column_slice(&asm.force))
            .as_slice()
            .to_vec(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gearbox::{load, Source};
    use crate::lumped::System;

    /// The portable path of the fast step (forced, whatever the processor) equals the plain
    /// integrator as the dispatching path does (tests/lumped.rs), to 1e-9 of the largest
    /// displacement over 1500 steps of both paper cases.
    #[test]
    fn scalar_fast_newmark_equals_the_plain_one() {
        for preset in ["feki2017-case1", "feki2017-case2"] {
            let d = load(&Source::Preset(preset.into()), &[]).unwrap();
            let sys = System::new(&d);
            let asm = &sys.assembly;
            let damping = RayleighDamping {
                alpha: 9.0,
                beta: 1.8e-5,
            };
            let config = NewmarkConfig::average_acceleration(1.26e-4);
            let q0 = static_solution(asm, 0.0, sys.rigid_mode()).unwrap();
            let start = State::at_rest(q0);
            let (mut a, mut b) = (start.clone(), start);
            let mut fast = Fast::new(asm, damping, config).unwrap();
            fast.force_scalar();
            assert!(!fast.simd);
            let mut plain = Plain::new(asm, damping.matrix(asm, &asm.k_mean()), config);
            let mut worst = 0.0_f64;
            for _ in 0..1500 {
                fast.step(&mut a).unwrap();
                plain.step(&mut b).unwrap();
                let scale = b.q.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                let err =
                    a.q.iter()
                        .zip(&b.q)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0, f64::max);
                worst = worst.max(err / scale);
            }
            assert!(worst < 1e-9, "{preset}: {worst}");
            assert_eq!(fast.stats.steps, 1500);
        }
    }

    /// Both kernels of `mat_vec` (AVX2 + FMA where the processor has it, portable otherwise)
    /// equal a naive sum to 1e-13 relative, on shapes with and without tails of 4.
    #[test]
    fn mat_vec_kernels_match_a_naive_product() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        #[cfg(target_arch = "x86_64")]
        let simd = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let simd = false;
        for (rows, cols) in [(72, 72), (12, 12), (5, 7), (1, 1), (9, 3), (16, 33), (3, 8)] {
            let a: Vec<f64> = (0..rows * cols).map(|_| next()).collect();
            let x: Vec<f64> = (0..cols).map(|_| next()).collect();
            for use_simd in [false, simd] {
                let mut y = vec![f64::NAN; rows];
                mat_vec(use_simd, &a, rows, cols, &x, &mut y);
                for i in 0..rows {
                    let exact: f64 = (0..cols).map(|j| a[i * cols + j] * x[j]).sum();
                    let scale: f64 = (0..cols).map(|j| (a[i * cols + j] * x[j]).abs()).sum();
                    assert!(
                        (y[i] - exact).abs() <= 1e-13 * scale.max(1e-300),
                        "{rows}x{cols} simd {use_simd} row {i}: {} vs {exact}",
                        y[i]
                    );
                }
            }
        }
    }
}
