//! The scheme: Newmark's parameters, the time step and the integration constants computed
//! from them.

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
    pub(super) fn coefficients(&self) -> Coefficients {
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

/// The constants of one [`NewmarkConfig`] (the parent module's docs; Bathe's
/// `a0..a5`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Coefficients {
    /// Time step, s.
    pub(super) dt: f64,
    /// `1 / (beta dt^2)`: of `M` in `K_eff` and of `q` in the mass term.
    pub(super) a0: f64,
    /// `gamma / (beta dt)`: of `C` in `K_eff` and of `q` in the damping term.
    pub(super) a1: f64,
    /// `1 / (beta dt)`: of `v` in the mass term.
    pub(super) a2: f64,
    /// `1 / (2 beta) - 1`: of `a` in the mass term.
    pub(super) a3: f64,
    /// `gamma / beta - 1`: of `v` in the damping term.
    pub(super) a4: f64,
    /// `dt (gamma / beta - 2) / 2`: of `a` in the damping term.
    pub(super) a5: f64,
    /// `1 - gamma`: weight of the old acceleration in the velocity update.
    pub(super) old_weight: f64,
    /// `gamma`: weight of the new acceleration in the velocity update.
    pub(super) new_weight: f64,
}
