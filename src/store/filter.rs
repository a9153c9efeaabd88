//! `--where COLUMN=VALUE` filters on a dataset's jobs (`gearsweep plot map`, `summary`).
//!
//! A job matches `COLUMN=VALUE` when its value of the column equals `VALUE`: numbers within
//! a relative tolerance of [`WHERE_RTOL`] (`|x - v| <= 1e-9 max(|x|, |v|)`, so `1.2e9`,
//! `1200000000` and `1.2000000000001e9` all match a stored `1.2e9`, and an integer column
//! matches `150.0`), lists and text by their display (`[0, 118, 242]`, spaces ignored). When
//! no job matches, the error names the first filter that leaves none and lists the values
//! of its column among the jobs the earlier filters kept (up to [`LISTED`] of them, sorted),
//! as they can be typed back.

use crate::store::read::Value;
use std::cmp::Ordering;

/// Relative tolerance of a number in a `--where` filter.
pub const WHERE_RTOL: f64 = 1e-9;

/// Distinct values listed by a filter that matches nothing.
pub const LISTED: usize = 10;

/// Whether a jobs value equals a `--where` value (numbers within [`WHERE_RTOL`], relative).
pub fn matches(v: &Value, want: &str) -> bool {
    match (v.as_f64(), want.trim().parse::<f64>()) {
        (Some(x), Ok(y)) => (x - y).abs() <= WHERE_RTOL * x.abs().max(y.abs()),
        _ => v.display() == want.trim() || v.display().replace(' ', "") == want.replace(' ', ""),
    }
}

/// One filter, its column resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    /// The jobs column.
    pub column: String,
    /// The value, as given.
    pub value: String,
    /// The filter as given (`stage1.ring_mesh_stiffness=1.2e9`).
    pub given: String,
}

/// Splits a `--where` argument into its column (as given) and value.
pub fn split(f: &str) -> Result<(&str, &str), String> {
    f.split_once('=')
        .map(|(c, v)| (c.trim(), v.trim()))
        .ok_or_else(|| format!("--where '{f}': give COLUMN=VALUE"))
}

fn order(a: &Value, b: &Value) -> Ordering {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        _ => a.display().cmp(&b.display()),
    }
}

/// The rows matching every filter, filter `i`'s value at `row[at + i]`. `Err` (a one-line
/// message naming `what`, the dataset) when none does: the first filter that leaves no row,
/// and the values its column holds in the rows the earlier filters kept.
pub fn apply(
    rows: Vec<Vec<Value>>,
    filters: &[Filter],
    at: usize,
    what: &str,
) -> Result<Vec<Vec<Value>>, String> {
    let mut rows = rows;
    for (i, f) in filters.iter().enumerate() {
        let (keep, drop): (Vec<_>, Vec<_>) = rows
            .into_iter()
            .partition(|r| matches(&r[at + i], &f.value));
        if keep.is_empty() {
            let mut values: Vec<Value> = drop.iter().map(|r| r[at + i].clone()).collect();
            values.sort_by(order);
            values.dedup_by(|a, b| order(a, b) == Ordering::Equal);
            let shown: Vec<String> = values.iter().take(LISTED).map(Value::display).collect();
            let earlier = if i == 0 {
                String::new()
            } else {
                format!(
                    " with {}",
                    filters[..i]
                        .iter()
                        .map(|f| f.given.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            return Err(if values.is_empty() {
                format!("--where {}: {what} has no job{earlier}", f.given)
            } else {
                format!(
                    "--where {}: no job of {what}{earlier} has {} = {} (within {WHERE_RTOL:e} relative); its values: {}{}",
                    f.given,
                    f.column,
                    f.value,
                    shown.join(", "),
                    if values.len() > LISTED {
                        format!(", ... ({} distinct)", values.len())
                    } else {
                        String::new()
                    }
                )
            });
        }
        rows = keep;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn where_values_match_numbers_relatively_and_lists_by_text() {
        assert!(matches(&Value::Float(1e8), "1e8"));
        assert!(matches(&Value::Float(1e8 * (1.0 + 1e-12)), "100000000"));
        assert!(!matches(&Value::Float(1.0001e8), "1e8"));
        assert!(matches(&Value::Int(150), " 150 "));
        assert!(matches(&Value::Int(150), "150.0"));
        let l = Value::List(vec![0.0, 118.0, 242.0]);
        assert!(matches(&l, &l.display()));
        assert!(matches(&l, &l.display().replace(' ', "")));
        assert!(!matches(&l, "[0,120,240]"));
    }
}
