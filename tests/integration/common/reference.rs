//! Stored Newmark references (`tests/data/newmark/NAME.csv`): a design's Newmark lines at a
//! half and a quarter of its default step, three times its default transient, from which the
//! tests extrapolate to a zero step (Richardson, `(4 c_(dt/4) - c_(dt/2)) / 3`).
//!
//! Computing one takes 10-90 s, so the fast tier reads them ([`load`]) and the slow tier
//! recomputes each and checks it against the stored file ([`check_regenerated`]) to the
//! file's own `# rtol` (of the strongest line). `GEARSWEEP_BLESS=1` writes the recomputed
//! lines instead, for a deliberate change of the model.

use gearsweep::spectrum::Line;
use rustfft::num_complex::Complex64;
use std::path::PathBuf;

/// Tolerance written into new files: regenerated lines within this of the strongest.
const DEFAULT_RTOL: f64 = 1e-9;

/// A design's Newmark lines at a half and a quarter of its default step.
#[derive(Debug, Clone)]
pub struct NewmarkReference {
    /// Lines at half the default step.
    pub half: Vec<Line>,
    /// Lines at a quarter of the default step.
    pub quarter: Vec<Line>,
    /// Largest difference allowed between a regenerated line and the stored one, relative to
    /// the strongest line.
    pub rtol: f64,
}

impl NewmarkReference {
    /// The lines extrapolated to a zero step (second order Richardson), with the quarter
    /// step's labels, frequencies and phasing.
    pub fn extrapolated(&self) -> Vec<Line> {
        self.quarter
            .iter()
            .zip(&self.half)
            .map(|(q, h)| {
                let c = (4.0 * phasor(q) - phasor(h)) / 3.0;
                Line {
                    amplitude: c.norm(),
                    phase_rad: c.arg(),
                    ..*q
                }
            })
            .collect()
    }
}

/// The lines a stored reference holds, but for `feki2017-case1-cross-stage`: the mesh lines
/// `k >= 1` of a run, in its order. The references were stored before the cross-stage lines
/// `k = 0` were listed; regenerating them keeps every stored line bit for bit (the `k = 0`
/// lines are added rows only), and the `k = 0` lines of case 1 have a reference of their own.
pub fn mesh_lines(lines: &[Line]) -> Vec<Line> {
    lines.iter().filter(|l| l.k != 0).copied().collect()
}

/// A line's complex coefficient.
pub fn phasor(l: &Line) -> Complex64 {
    Complex64::from_polar(l.amplitude, l.phase_rad)
}

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/newmark")
        .join(format!("{name}.csv"))
}

/// The stored reference `name`; panics naming the file and line when it is missing or
/// malformed.
pub fn load(name: &str) -> NewmarkReference {
    let p = path(name);
    let text = std::fs::read_to_string(&p)
        .unwrap_or_else(|e| panic!("{}: {e} (regenerate: see common::reference)", p.display()));
    let mut rtol = None;
    let (mut half, mut quarter) = (Vec::new(), Vec::new());
    for (n, raw) in text.lines().enumerate() {
        let bad = |what: &str| -> ! { panic!("{}:{}: {what}: {raw}", p.display(), n + 1) };
        if let Some(v) = raw.strip_prefix("# rtol ") {
            rtol = Some(v.trim().parse::<f64>().unwrap_or_else(|_| bad("rtol")));
            continue;
        }
        if raw.starts_with('#') || raw.starts_with("stage,") || raw.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = raw.split(',').collect();
        if f.len() != 11 {
            bad("expected 11 fields");
        }
        let int = |i: usize| f[i].parse::<i32>().unwrap_or_else(|_| bad("integer"));
        let num = |i: usize| f[i].parse::<f64>().unwrap_or_else(|_| bad("number"));
        let base = Line {
            stage: int(0) as u8,
            k: int(1),
            q: int(2),
            l: int(3),
            r: int(4),
            freq_hz: num(5),
            phasing: num(6),
            amplitude: 0.0,
            phase_rad: 0.0,
            ..Default::default()
        };
        half.push(Line {
            amplitude: num(7),
            phase_rad: num(8),
            ..base
        });
        quarter.push(Line {
            amplitude: num(9),
            phase_rad: num(10),
            ..base
        });
    }
    NewmarkReference {
        half,
        quarter,
        rtol: rtol.unwrap_or_else(|| panic!("{}: no `# rtol` line", p.display())),
    }
}

/// Checks freshly computed Newmark lines against the stored reference `name` (same labels
/// and frequencies, every coefficient within the file's `rtol` of the strongest line), or
/// writes them with `GEARSWEEP_BLESS=1`. `about` describes the design for the file's header.
pub fn check_regenerated(name: &str, about: &str, half: &[Line], quarter: &[Line]) {
    assert_eq!(half.len(), quarter.len(), "{name}");
    if std::env::var_os("GEARSWEEP_BLESS").is_some_and(|v| v == "1") {
        write(name, about, half, quarter);
        eprintln!("{name}: written to {}", path(name).display());
        return;
    }
    let stored = load(name);
    assert_eq!(stored.half.len(), half.len(), "{name}: line count");
    let top = quarter.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    for (fresh, old) in [(half, &stored.half), (quarter, &stored.quarter)] {
        for (a, b) in fresh.iter().zip(old.iter()) {
            assert_eq!(
                (a.stage, a.k, a.q, a.l, a.r),
                (b.stage, b.k, b.q, b.l, b.r),
                "{name}: labels"
            );
            assert!(
                (a.freq_hz - b.freq_hz).abs() <= 1e-12 * b.freq_hz.abs().max(1.0),
                "{name}: frequency of {:?}",
                (a.stage, a.k, a.q, a.l, a.r)
            );
            worst = worst.max((phasor(a) - phasor(b)).norm() / top);
        }
    }
    eprintln!("{name}: regenerated against stored: worst {worst:.1e} of the strongest line");
    assert!(
        worst <= stored.rtol,
        "{name}: regenerated lines differ from {} by {worst:e} of the strongest line (rtol {:e}); \
         if the model changed on purpose, rerun with GEARSWEEP_BLESS=1",
        path(name).display(),
        stored.rtol
    );
}

fn write(name: &str, about: &str, half: &[Line], quarter: &[Line]) {
    use std::fmt::Write as _;
    let mut s = String::new();
    writeln!(s, "# Newmark reference {name}: {about}").unwrap();
    writeln!(
        s,
        "# Newmark lines at a half and a quarter of the default step, three times the default transient."
    )
    .unwrap();
    writeln!(
        s,
        "# Regenerated and checked by the slow tier (cargo test --release -- --ignored regenerate);"
    )
    .unwrap();
    writeln!(
        s,
        "# GEARSWEEP_BLESS=1 rewrites it. Regenerated lines must agree to rtol of the strongest line."
    )
    .unwrap();
    writeln!(s, "# rtol {DEFAULT_RTOL:e}").unwrap();
    writeln!(
        s,
        "stage,k,q,l,r,freq_hz,phasing,amp_half,phase_half,amp_quarter,phase_quarter"
    )
    .unwrap();
    for (h, q) in half.iter().zip(quarter) {
        writeln!(
            s,
            "{},{},{},{},{},{:e},{:e},{:e},{:e},{:e},{:e}",
            q.stage,
            q.k,
            q.q,
            q.l,
            q.r,
            q.freq_hz,
            q.phasing,
            h.amplitude,
            h.phase_rad,
            q.amplitude,
            q.phase_rad
        )
        .unwrap();
    }
    let p = path(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, s).unwrap();
}
