//! One time step: the plain integrator (a dense factorisation per step) and the fast one
//! (one factorisation, a small capacitance solve per step).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::config::{Coefficients, NewmarkConfig};
use super::error::NewmarkError;
use super::kernels::{lu_solve, mat_vec, solve_lower, solve_upper_t};
use super::state::{next_time, State};
use crate::lumped::assembly::Assembly;
use crate::lumped::damping::RayleighDamping;
use nalgebra::{Cholesky, DMatrix, DVector};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gearbox::{load, Source};
    use crate::lumped::newmark::static_solution;
    use crate::lumped::System;

    /// The portable path of the fast step (forced, whatever the processor) equals the plain
    /// integrator as the dispatching path does (tests/integration/lumped.rs), to 1e-9 of the largest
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
}
