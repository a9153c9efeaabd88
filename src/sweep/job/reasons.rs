//! Why a run's jobs failed or were infeasible, counted by kind for the run's summary.
//!
//! The rule: jobs count together when their errors have the same [`JobErrorKind`] and the
//! same text but for its numbers. The summary of a group shows a number where every job of
//! the group has the same one (a constant of a formula, such as the 360 of
//! `(Zs + Zr) psi / 360`, a limit, a value the sweep does not vary) and `#` where they differ
//! (a value of the job: a planet's angle, a frequency, a swept tooth count), so only numbers
//! that are the job's are masked, whatever the message that carries them. A number is a run of
//! digits with its sign, decimal point and exponent; the digits of a name (`stage1`, `K1`) and
//! a stage's number (`stage 2`: where, not a value) are text, so failures of two stages count
//! apart.

use super::error::{JobError, JobErrorKind};
use crate::store::schema::Status;
use std::collections::hash_map::{Entry, HashMap};

/// The errors of a run's failed and infeasible jobs, counted by kind (see the module docs).
#[derive(Debug, Default)]
pub struct Reasons {
    /// Per kind and text around the numbers: the jobs with that error.
    groups: HashMap<(JobErrorKind, Vec<String>), Tally>,
}

/// The jobs of one group.
#[derive(Debug)]
struct Tally {
    /// Jobs.
    count: u64,
    /// The first job's error text.
    example: String,
    /// The first job's numbers, in order...
    numbers: Vec<String>,
    /// ... and whether another job of the group had another number there.
    varies: Vec<bool>,
}

/// One kind of reason, with its count.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasonCount {
    /// `failed` or `infeasible`.
    pub status: Status,
    /// Where the jobs stopped.
    pub kind: JobErrorKind,
    /// Their error text with `#` for each number that differs between them (a lone job's
    /// text as given).
    pub summary: String,
    /// One job's error text, as given.
    pub example: String,
    /// Jobs.
    pub count: u64,
}

impl Reasons {
    /// Counts one job's error.
    pub fn add(&mut self, error: &JobError) {
        let text = error.to_string();
        let (words, numbers) = split(&text);
        match self.groups.entry((error.kind, words)) {
            Entry::Occupied(mut o) => {
                let t = o.get_mut();
                t.count += 1;
                for (v, (a, b)) in t.varies.iter_mut().zip(t.numbers.iter().zip(&numbers)) {
                    *v |= a != b;
                }
            }
            Entry::Vacant(v) => {
                v.insert(Tally {
                    count: 1,
                    example: text,
                    varies: vec![false; numbers.len()],
                    numbers,
                });
            }
        }
    }

    /// Every kind, most frequent first (ties by text).
    pub fn sorted(&self) -> Vec<ReasonCount> {
        let mut v: Vec<ReasonCount> = self
            .groups
            .iter()
            .map(|((kind, words), t)| {
                let mut summary = words[0].clone();
                for ((n, varies), w) in t.numbers.iter().zip(&t.varies).zip(&words[1..]) {
                    summary.push_str(if *varies { "#" } else { n });
                    summary.push_str(w);
                }
                ReasonCount {
                    status: kind.status(),
                    kind: *kind,
                    summary,
                    example: t.example.clone(),
                    count: t.count,
                }
            })
            .collect();
        v.sort_by(|a, b| {
            (b.count.cmp(&a.count))
                .then_with(|| a.summary.cmp(&b.summary))
                .then_with(|| a.kind.cmp(&b.kind))
        });
        v
    }
}

/// `reason` cut at its numbers ([module docs](self)): the text between them (one more piece
/// than numbers) and the numbers.
fn split(reason: &str) -> (Vec<String>, Vec<String>) {
    let b = reason.as_bytes();
    let digit_at = |j: usize| b.get(j).is_some_and(u8::is_ascii_digit);
    let (mut words, mut numbers) = (Vec::new(), Vec::new());
    let (mut from, mut i) = (0, 0);
    while i < b.len() {
        let starts = (digit_at(i) || (matches!(b[i], b'-' | b'.') && digit_at(i + 1)))
            && !(i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
            && !reason[..i].ends_with("stage ");
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        loop {
            if digit_at(j) {
                j += 1;
            } else if matches!(b.get(j), Some(b'.' | b'e' | b'E')) && digit_at(j + 1) {
                j += 2;
            } else if matches!(b.get(j), Some(b'e' | b'E'))
                && matches!(b.get(j + 1), Some(b'-' | b'+'))
                && digit_at(j + 2)
            {
                j += 3;
            } else {
                break;
            }
        }
        words.push(reason[from..i].to_string());
        numbers.push(reason[i..j].to_string());
        (from, i) = (j, j);
    }
    words.push(reason[from..].to_string());
    (words, numbers)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::spec::ModelKind;
    use JobErrorKind::*;

    #[test]
    fn numbers_are_cut_out_but_names_and_stages_are_text() {
        let (words, numbers) =
            split("stage 2: stage1.ring_teeth = -4 at 239.976 deg (K1 = 3, 1.5e-3, 2E+5).");
        assert_eq!(numbers, ["-4", "239.976", "3", "1.5e-3", "2E+5"]);
        assert_eq!(
            words,
            [
                "stage 2: stage1.ring_teeth = ",
                " at ",
                " deg (K1 = ",
                ", ",
                ", ",
                ")."
            ]
        );
    }

    #[test]
    fn reasons_count_together_whatever_their_numbers() {
        let mount = |stage: u8, psi: f64, value: f64| {
            JobError::new(
                Unassemblable,
                format!("stage {stage}: planet 2 at {psi:.3} deg cannot be mounted: (Zs + Zr) psi / 360 = {value:.3} is not an integer"),
            )
        };
        let ring = |zr: u32| {
            JobError::new(
                Unassemblable,
                format!("stage 1: 3 equally spaced planets cannot be mounted: (Zs + Zr) / N = (21 + {zr}) / 3 = {:.3} is not an integer", f64::from(21 + zr) / 3.0),
            )
        };
        let teeth = |z: u32| {
            JobError::new(
                InvalidDesign,
                format!("stage1.ring_teeth = {z}: teeth must be an integer from 3 to 10000"),
            )
        };
        let panic = |id: u64| JobError::new(Panic, format!("injected failure in job {id}"));
        let gmres = JobError::new(
            Model(ModelKind::Lumped),
            "harmonic balance: GMRES did not converge (12 iterations, relative residual 1.234e-3)",
        );
        let mut r = Reasons::default();
        for e in [
            mount(1, 119.98, 57.324),
            ring(152),
            mount(1, 120.01, 57.339),
            ring(155),
            mount(2, 120.01, 57.339),
            ring(158),
            teeth(2),
            teeth(20_000),
            panic(1),
            panic(70),
            gmres.clone(),
        ] {
            r.add(&e);
        }
        let s = r.sorted();
        let got: Vec<(u64, &str)> = s.iter().map(|r| (r.count, r.summary.as_str())).collect();
        assert_eq!(
            got,
            [
                // The swept ring's teeth and the quotient differ; Zs = 21 and N = 3 do not.
                (3, "stage 1: 3 equally spaced planets cannot be mounted: (Zs + Zr) / N = (21 + #) / 3 = # is not an integer"),
                (2, "internal error (panic): injected failure in job #"),
                // Two angles, one planet; the formula's 360 stays.
                (2, "stage 1: planet 2 at # deg cannot be mounted: (Zs + Zr) psi / 360 = # is not an integer"),
                (2, "stage1.ring_teeth = #: teeth must be an integer from 3 to 10000"),
                // A lone job is shown whole.
                (1, gmres.to_string().as_str()),
                // Another stage counts apart.
                (1, "stage 2: planet 2 at 120.010 deg cannot be mounted: (Zs + Zr) psi / 360 = 57.339 is not an integer"),
            ]
        );
        assert_eq!(
            (s[0].status, s[0].kind),
            (Status::Infeasible, Unassemblable)
        );
        assert_eq!((s[1].status, s[1].kind), (Status::Failed, Panic));
        assert_eq!(s[2].example, mount(1, 119.98, 57.324).to_string());
        assert_eq!(s[4].kind, Model(ModelKind::Lumped));
    }
}
