//! Manufacturing tolerances: Monte Carlo draws of parameter errors around every design point.
//!
//! ```toml
//! [tolerances]
//! replicates = 200                                   # draws per design point
//! seed = 7
//! "stage1.spacing_deg" = { sd = 0.02 }               # absolute, in the parameter's unit
//! "stage1.load_share" = { sd = 0.03 }
//! "stage1.ring_mesh_stiffness" = { rel_sd = 0.05 }   # relative to the design point's value
//! ```
//!
//! Every real-valued parameter (a number or a list of numbers) can take a tolerance. A draw
//! is normal: `x + sd z` (`sd`) or `x (1 + rel_sd z)` (`rel_sd`), `z ~ N(0, 1)`, with `x` the
//! design point's value (after its axes are set, so a spacing list follows a swept planet
//! count), element by element for lists. The first planet's angle is the reference (0 by
//! definition), so `spacing_deg` errors apply to every planet but the first.
//!
//! Jobs run over design points x replicates, the replicate fastest: job `id` is replicate
//! `id % R` of design point `id / R`. Each `z` is a pure function of `(seed, design point,
//! replicate, parameter, element)` (SplitMix64, Box-Muller), so a job is reproducible alone
//! and a replicate's draws do not depend on the other parameters toleranced. A standard
//! deviation of zero gives the nominal value exactly.
//!
//! Draws are not clipped: a draw that leaves a parameter's domain (a negative load share, two
//! planets out of order) makes that job `infeasible`, with the reason, like any bad design.

use super::spec_error::{Ctx, SpecError};
use crate::gearbox::{registry, Gearbox, Param};
use crate::param::{ParamKind, ParamValue};
use serde::Serialize;
use toml::{Table, Value};

/// How a toleranced parameter scatters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Spread {
    /// Standard deviation in the parameter's unit.
    Sd(f64),
    /// Standard deviation relative to the design point's value.
    RelSd(f64),
}

/// One toleranced parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tolerance {
    /// Parameter path, as written.
    pub param: String,
    /// Its spread.
    pub spread: Spread,
    /// The parameter's kind (a number or a list of numbers).
    #[serde(skip)]
    pub kind: ParamKind,
    /// The parameter, resolved once.
    #[serde(skip)]
    pub resolved: Param,
}

/// The `[tolerances]` table, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tolerances {
    /// Draws per design point.
    pub replicates: u64,
    /// Seed of the draws.
    pub seed: u64,
    /// The toleranced parameters, in key order (sorted by path: the order of their columns
    /// and of the draws' keys).
    pub entries: Vec<Tolerance>,
}

/// Most draws per design point.
pub const MAX_REPLICATES: i64 = 1_000_000;

/// Checks `[tolerances]` against the base gearbox (every parameter must exist in it).
pub(super) fn check_tolerances(
    ctx: &Ctx<'_>,
    t: Table,
    base: &Gearbox,
) -> Result<Tolerances, SpecError> {
    let mut replicates = None;
    let mut seed = 0u64;
    let mut entries = Vec::new();
    for (key, v) in t {
        let field = format!("tolerances.{key}");
        match key.as_str() {
            "replicates" => match v {
                Value::Integer(n) if (1..=MAX_REPLICATES).contains(&n) => {
                    replicates = Some(n as u64)
                }
                other => {
                    return Err(ctx.err(
                        field,
                        Some(other.to_string()),
                        format!("must be an integer from 1 to {MAX_REPLICATES}"),
                    ))
                }
            },
            "seed" => match v {
                Value::Integer(n) if n >= 0 => seed = n as u64,
                other => {
                    return Err(ctx.err(
                        field,
                        Some(other.to_string()),
                        "must be a non-negative integer",
                    ))
                }
            },
            path => entries.push(check_entry(ctx, &field, path, v, base)?),
        }
    }
    let Some(replicates) = replicates else {
        return Err(ctx.err(
            "tolerances.replicates",
            None,
            "missing: how many draws per design point (e.g. replicates = 200)",
        ));
    };
    if entries.is_empty() {
        return Err(ctx.err(
            "tolerances",
            None,
            "names no parameter; add e.g. \"stage1.spacing_deg\" = { sd = 0.02 }",
        ));
    }
    Ok(Tolerances {
        replicates,
        seed,
        entries,
    })
}

fn check_entry(
    ctx: &Ctx<'_>,
    field: &str,
    path: &str,
    v: Value,
    base: &Gearbox,
) -> Result<Tolerance, SpecError> {
    let resolved = registry::resolve(path).map_err(|e| ctx.err(field, None, e.to_string()))?;
    let kind = resolved.kind();
    if !matches!(kind, ParamKind::Float | ParamKind::FloatList) {
        return Err(ctx.err(
            field,
            None,
            format!(
                "tolerances apply to real-valued parameters; {path} is {}",
                kind.article_name()
            ),
        ));
    }
    if resolved.get(base).is_none() {
        return Err(ctx.err(field, None, "the base gearbox has no such stage or body"));
    }
    let Value::Table(t) = v else {
        return Err(ctx.err(
            field,
            Some(v.to_string()),
            "must be a table: { sd = X } (absolute) or { rel_sd = X } (relative)",
        ));
    };
    if t.len() != 1 {
        return Err(ctx.err(
            field,
            Some(Value::Table(t).to_string()),
            "give exactly one of sd (absolute) and rel_sd (relative)",
        ));
    }
    let (name, x) = t.into_iter().next().expect("one entry");
    let x = match x {
        Value::Integer(i) => i as f64,
        Value::Float(f) => f,
        other => {
            return Err(ctx.err(
                format!("{field}.{name}"),
                Some(other.to_string()),
                "must be a number",
            ))
        }
    };
    if !(x.is_finite() && x >= 0.0) {
        return Err(ctx.err(
            format!("{field}.{name}"),
            Some(x.to_string()),
            "a standard deviation must be finite and non-negative",
        ));
    }
    let spread = match name.as_str() {
        "sd" => Spread::Sd(x),
        "rel_sd" => Spread::RelSd(x),
        other => {
            return Err(ctx.err(
                format!("{field}.{other}"),
                None,
                "unknown key; use sd (absolute) or rel_sd (relative)",
            ))
        }
    };
    Ok(Tolerance {
        param: path.to_string(),
        spread,
        kind,
        resolved,
    })
}

pub use crate::random::normal;

impl Tolerance {
    /// Whether element `i` of the parameter's list is drawn (the first planet's angle is the
    /// reference and is not).
    fn drawn(&self, i: usize) -> bool {
        !(i == 0 && self.resolved.info().leaf() == "spacing_deg")
    }

    fn scatter(&self, x: f64, z: f64) -> f64 {
        match self.spread {
            Spread::Sd(sd) => x + sd * z,
            Spread::RelSd(r) => x * (1.0 + r * z),
        }
    }

    /// The drawn value of entry `entry` for replicate `replicate` of design point `point`,
    /// around the nominal value `nominal`.
    pub fn draw(
        &self,
        seed: u64,
        entry: usize,
        point: u64,
        replicate: u64,
        nominal: &ParamValue,
    ) -> ParamValue {
        let z = |i: usize| normal(seed, point, replicate, entry as u64, i as u64);
        match nominal {
            ParamValue::Float(x) => ParamValue::Float(self.scatter(*x, z(0))),
            ParamValue::List(xs) => ParamValue::List(
                xs.iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        if self.drawn(i) {
                            self.scatter(x, z(i))
                        } else {
                            x
                        }
                    })
                    .collect(),
            ),
            other => other.clone(),
        }
    }
}

impl Tolerances {
    /// Draws every toleranced parameter of replicate `replicate` of design point `point` on
    /// `gb` (the design point's gearbox) and returns the drawn values, in entry order.
    pub fn apply(
        &self,
        gb: &mut Gearbox,
        point: u64,
        replicate: u64,
    ) -> Result<Vec<ParamValue>, String> {
        let mut out = Vec::with_capacity(self.entries.len());
        for (e, t) in self.entries.iter().enumerate() {
            let nominal = t
                .resolved
                .get(gb)
                .ok_or_else(|| format!("{}: no such stage in this design", t.param))?;
            let v = t.draw(self.seed, e, point, replicate, &nominal);
            t.resolved.set(gb, &v).map_err(|e| e.to_string())?;
            out.push(v);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_draws_have_unit_moments_and_are_reproducible() {
        let n = 200_000;
        let z: Vec<f64> = (0..n).map(|i| normal(7, i / 100, i % 100, 0, 0)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        let kurt = z.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        // Standard errors: 1/sqrt(n) = 0.0022 (mean), sqrt(2/n) = 0.0032 (variance),
        // sqrt(24/n) = 0.011 (kurtosis 3).
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.06, "kurtosis {kurt}");
        let tail = z.iter().filter(|x| x.abs() > 1.959_963_984_540_054).count() as f64 / n as f64;
        assert!((tail - 0.05).abs() < 0.003, "two-sided 5% tail {tail}");
        assert_eq!(normal(7, 3, 4, 1, 2), normal(7, 3, 4, 1, 2));
        assert_ne!(normal(7, 3, 4, 1, 2), normal(7, 3, 4, 1, 3));
    }
}
