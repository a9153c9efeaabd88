//! Sweep axes: a parameter and its levels, the value at a level or at a unit-cube point, and the
//! checks of an axis as written in a spec.

use super::design::DesignKind;
use super::spec_error::{Ctx, SpecError, MAX_JOBS};
use crate::gearbox::{check_value, registry, Param};
use crate::param::{ParamKind, ParamValue};
use serde::Deserialize;
use toml::Value;

/// The levels of an axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Levels {
    /// Explicit values, already of the parameter's type.
    Values(Vec<ParamValue>),
    /// A numeric range.
    Range {
        /// First value (inclusive).
        from: f64,
        /// Last value (inclusive).
        to: f64,
        /// Number of values (absent: continuous, sampled designs only).
        steps: Option<u64>,
        /// Geometric spacing (`scale = "log"`) instead of linear.
        log: bool,
    },
}

/// One axis of a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Axis {
    /// Parameter path, as written in the spec (`stage1.ring_teeth`).
    pub param: String,
    /// The parameter's type (from the registry).
    pub kind: ParamKind,
    /// The values the axis takes: a list, or a (discrete or continuous) range.
    pub levels: Levels,
    /// The parameter, resolved once for the whole sweep.
    #[serde(skip)]
    resolved: Param,
}

impl Axis {
    /// Number of discrete levels (`None` for a continuous range).
    pub fn len(&self) -> Option<u64> {
        match &self.levels {
            Levels::Values(v) => Some(v.len() as u64),
            Levels::Range { steps, .. } => *steps,
        }
    }

    /// Whether the axis has no level (never true for a checked spec).
    pub fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// Column name of the parameter (`.` replaced by `_`).
    pub fn column(&self) -> String {
        self.resolved.column()
    }

    /// The parameter, resolved against the registry.
    pub(crate) fn resolved(&self) -> &Param {
        &self.resolved
    }

    fn number(&self, x: f64) -> ParamValue {
        match self.kind {
            ParamKind::Integer => ParamValue::Int(x.round() as i64),
            _ => ParamValue::Float(x),
        }
    }

    /// Level `j` of a discrete axis.
    pub fn level(&self, j: u64) -> ParamValue {
        match &self.levels {
            Levels::Values(v) => v[j as usize].clone(),
            Levels::Range {
                from,
                to,
                steps,
                log,
            } => {
                let steps = steps.unwrap_or(1);
                let t = if steps <= 1 {
                    0.0
                } else {
                    j as f64 / (steps - 1) as f64
                };
                let x = if j + 1 == steps {
                    *to
                } else if *log {
                    from * (to / from).powf(t)
                } else {
                    from + (to - from) * t
                };
                self.number(if steps <= 1 { *from } else { x })
            }
        }
    }

    /// The warning of a range whose endpoints are equal (one line; `None` otherwise): its
    /// levels are all the same value, so with several steps the sweep repeats its jobs, and a
    /// continuous one samples a constant. `others` says whether the spec has other axes.
    pub fn warning(&self, others: bool) -> Option<String> {
        let Levels::Range {
            from, to, steps, ..
        } = &self.levels
        else {
            return None;
        };
        if from != to {
            return None;
        }
        let v = self.number(*from);
        match steps {
            Some(n) if *n > 1 => Some(format!(
                "axis {}: from = to = {v} with {n} steps gives {n} identical jobs{}",
                self.param,
                if others {
                    " (for each combination of the other axes)"
                } else {
                    ""
                }
            )),
            None => Some(format!(
                "axis {}: from = to = {v}: every sampled job takes the same value",
                self.param
            )),
            _ => None,
        }
    }

    /// The value at unit-cube coordinate `u` in `[0, 1)` (sampled designs).
    pub fn sample(&self, u: f64) -> ParamValue {
        match (&self.levels, self.len()) {
            (_, Some(n)) => self.level(((u * n as f64) as u64).min(n - 1)),
            (Levels::Range { from, to, log, .. }, None) => {
                if self.kind == ParamKind::Integer {
                    let (lo, hi) = (from.ceil(), to.floor());
                    let x = (lo + (u * (hi - lo + 1.0)).floor()).min(hi);
                    ParamValue::Int(x as i64)
                } else if *log {
                    ParamValue::Float(from * (to / from).powf(u))
                } else {
                    ParamValue::Float(from + (to - from) * u)
                }
            }
            (Levels::Values(_), None) => unreachable!("values axes are discrete"),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawAxis {
    param: String,
    #[serde(default)]
    values: Option<Vec<Value>>,
    #[serde(default)]
    range: Option<RawRange>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRange {
    from: f64,
    to: f64,
    #[serde(default)]
    steps: Option<i64>,
    #[serde(default)]
    scale: Option<String>,
}

pub(super) fn check_axis(
    ctx: &Ctx<'_>,
    i: usize,
    a: RawAxis,
    design: DesignKind,
) -> Result<Axis, SpecError> {
    let f = |name: &str| format!("axis[{i}].{name}");
    let resolved = registry::resolve(&a.param)
        .map_err(|m| ctx.err(f("param"), Some(format!("\"{}\"", a.param)), m.to_string()))?;
    let kind = resolved.kind();
    let levels = match (a.values, a.range) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(ctx.err(
                format!("axis[{i}]"),
                None,
                format!("give either values or range for {}", a.param),
            ))
        }
        (Some(values), None) => {
            if values.is_empty() {
                return Err(ctx.err(f("values"), Some("[]".into()), "needs at least one value"));
            }
            let mut out = Vec::with_capacity(values.len());
            for (j, v) in values.iter().enumerate() {
                let field = format!("axis[{i}].values[{j}]");
                let nv = kind.from_toml(v).ok_or_else(|| {
                    ctx.err(
                        &field,
                        Some(v.to_string()),
                        format!("{} takes {}", a.param, kind.article_name()),
                    )
                })?;
                check_value(&resolved, &nv).map_err(|e| {
                    ctx.err(
                        &field,
                        Some(e.value.clone()),
                        format!("{}: {}", a.param, e.reason),
                    )
                })?;
                out.push(nv);
            }
            Levels::Values(out)
        }
        (None, Some(r)) => {
            if !matches!(kind, ParamKind::Integer | ParamKind::Float) {
                return Err(ctx.err(
                    f("range"),
                    None,
                    format!("{} takes {}: use values", a.param, kind.article_name()),
                ));
            }
            if !(r.from.is_finite() && r.to.is_finite()) || r.to < r.from {
                return Err(ctx.err(
                    f("range"),
                    Some(format!("{{ from = {}, to = {} }}", r.from, r.to)),
                    "from and to must be finite with from <= to",
                ));
            }
            let log = match r.scale.as_deref() {
                None | Some("linear") => false,
                Some("log") => true,
                Some(s) => {
                    return Err(ctx.err(
                        f("range.scale"),
                        Some(format!("\"{s}\"")),
                        "must be \"linear\" or \"log\"",
                    ))
                }
            };
            if log && r.from <= 0.0 {
                return Err(ctx.err(
                    f("range.from"),
                    Some(r.from.to_string()),
                    "scale = \"log\" needs from > 0",
                ));
            }
            let steps = match r.steps {
                Some(s) if !(1..=MAX_JOBS as i64).contains(&s) => {
                    return Err(ctx.err(
                        f("range.steps"),
                        Some(s.to_string()),
                        "must be a positive integer",
                    ))
                }
                Some(s) => Some(s as u64),
                None if design.sampled() => None,
                None => {
                    return Err(ctx.err(
                        f("range.steps"),
                        None,
                        format!(
                        "design \"{}\" needs steps (only sampled designs take continuous ranges)",
                        design.as_str()
                    ),
                    ))
                }
            };
            for (name, x) in [("from", r.from), ("to", r.to)] {
                let v = if kind == ParamKind::Integer {
                    ParamValue::Int(x.round() as i64)
                } else {
                    ParamValue::Float(x)
                };
                check_value(&resolved, &v).map_err(|e| {
                    ctx.err(
                        f(&format!("range.{name}")),
                        Some(x.to_string()),
                        format!("{}: {}", a.param, e.reason),
                    )
                })?;
            }
            let axis = Axis {
                param: a.param.clone(),
                kind,
                levels: Levels::Range {
                    from: r.from,
                    to: r.to,
                    steps,
                    log,
                },
                resolved,
            };
            if kind == ParamKind::Integer {
                if let Some(n) = steps {
                    let limit = n.min(100_000);
                    for j in 0..limit {
                        let t = if n <= 1 {
                            0.0
                        } else {
                            j as f64 / (n - 1) as f64
                        };
                        let x = if log {
                            r.from * (r.to / r.from).powf(t)
                        } else {
                            r.from + (r.to - r.from) * t
                        };
                        if (x - x.round()).abs() > 1e-9 * x.abs().max(1.0) {
                            return Err(ctx.err(f("range"), Some(format!("{{ from = {}, to = {}, steps = {n} }}", r.from, r.to)), format!("{} takes integers, but step {j} is {x}; choose steps that land on integers, or use values", a.param)));
                        }
                    }
                } else if r.from.ceil() > r.to.floor() {
                    return Err(ctx.err(
                        f("range"),
                        None,
                        format!("no integer lies in [{}, {}]", r.from, r.to),
                    ));
                }
            }
            return Ok(axis);
        }
    };
    Ok(Axis {
        param: a.param,
        kind,
        levels,
        resolved,
    })
}
