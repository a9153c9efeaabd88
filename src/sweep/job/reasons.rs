//! Why a run's jobs failed or were infeasible, counted by kind for the run's summary.

use crate::store::schema::Status;

/// The reasons of a run's failed and infeasible jobs, counted by kind: a reason's numbers are
/// replaced by `#` (a planet's angle, a frequency), so that jobs that fail the same way count
/// together; one full reason of each kind is kept as an example.
#[derive(Debug, Default)]
pub struct Reasons {
    counts: std::collections::HashMap<(Status, String), (u64, String)>,
}

/// One kind of reason, with its count.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasonCount {
    /// `failed` or `infeasible`.
    pub status: Status,
    /// The reason with its numbers replaced by `#`.
    pub kind: String,
    /// One reason of this kind, as given.
    pub example: String,
    /// Jobs.
    pub count: u64,
}

impl Reasons {
    /// Counts one job's reason.
    pub fn add(&mut self, status: Status, reason: &str) {
        let e = self
            .counts
            .entry((status, reason_kind(reason)))
            .or_insert_with(|| (0, reason.to_string()));
        e.0 += 1;
    }

    /// Every kind, most frequent first (ties by text).
    pub fn sorted(&self) -> Vec<ReasonCount> {
        let mut v: Vec<ReasonCount> = self
            .counts
            .iter()
            .map(|((status, kind), (count, example))| ReasonCount {
                status: *status,
                kind: kind.clone(),
                example: example.clone(),
                count: *count,
            })
            .collect();
        v.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.kind.cmp(&b.kind)));
        v
    }
}

/// A reason with its numbers (runs of digits, with their sign, point and exponent) replaced
/// by `#`, except stage numbers (`stage 1` stays `stage 1`).
pub fn reason_kind(reason: &str) -> String {
    let mut out = String::with_capacity(reason.len());
    let b = reason.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let starts = c.is_ascii_digit()
            || ((c == b'-' || c == b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && !out.ends_with("stage ") {
            let mut j = i + 1;
            while j < b.len()
                && (b[j].is_ascii_digit()
                    || b[j] == b'.'
                    || ((b[j] == b'e' || b[j] == b'E')
                        && b.get(j + 1)
                            .is_some_and(|n| n.is_ascii_digit() || *n == b'-')))
            {
                j += if b[j] == b'e' || b[j] == b'E' { 2 } else { 1 };
            }
            out.push('#');
            i = j;
        } else {
            let ch = reason[i..].chars().next().expect("in bounds");
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_count_together_whatever_their_numbers() {
        assert_eq!(
            reason_kind("stage 2: planet 3 at 239.976 deg cannot be mounted: 1.5e-3 is -4"),
            "stage 2: planet # at # deg cannot be mounted: # is #"
        );
        let mut r = Reasons::default();
        r.add(Status::Infeasible, "stage 1: planet 2 at 119.98 deg");
        r.add(Status::Infeasible, "stage 1: planet 2 at 120.01 deg");
        r.add(Status::Failed, "GMRES did not converge (12 iterations)");
        let s = r.sorted();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].status, s[0].count), (Status::Infeasible, 2));
        assert_eq!(s[0].example, "stage 1: planet 2 at 119.98 deg");
        assert_eq!(s[1].kind, "GMRES did not converge (# iterations)");
    }
}
