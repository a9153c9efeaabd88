//! `gearsweep classify`: the group of a planetary set and why, with the assembly checks its
//! tooth counts allow.
//!
//! The set is given by flags (`--ring-teeth`, `--planets`, `--spacing-deg`, optionally
//! `--sun-teeth` and `--planet-teeth`) or is a stage of a gearbox (`--preset` or `--gearbox`,
//! `--stage`, `--set` overrides as `spectrum` takes them). Refused (exit 2): a ring not larger
//! than the sun or the planets, and planets that do not fit the centre distance
//! (`|Zr - Zs - 2 Zp| > 2`, [`crate::gearbox::centre_distance`]); for a gearbox whose
//! `assembly` policy is `warn` or `ignore` the centre distance is reported as a finding
//! instead, as the other commands analyse such a design. Planets that cannot be mounted or
//! whose tips overlap are findings (exit 0), as before.

use super::args::ClassifyArgs;
use super::{emit, CliError};
use crate::gearbox::{
    self, centre_distance, check_planets, check_spacing, check_teeth, AssemblyPolicy, BodyName,
    InvalidField, Source, Tolerances,
};
use crate::group::{classify, equal_spacing_deg};

/// The set to classify, checked.
struct Set {
    zr: u32,
    zs: Option<u32>,
    zp: Option<u32>,
    spacing: Vec<f64>,
    tol: Tolerances,
    /// Whether a centre-distance problem refuses the set (not under a gearbox's `warn` or
    /// `ignore` policy).
    strict: bool,
}

fn usage(e: InvalidField) -> CliError {
    CliError::usage(format!("--{e}"))
}

fn tolerances(a: &ClassifyArgs, base: Tolerances) -> Result<Tolerances, CliError> {
    let tol = Tolerances {
        spacing_tol_deg: a.spacing_tol_deg.unwrap_or(base.spacing_tol_deg),
        phase_tol: a.phase_tol.unwrap_or(base.phase_tol),
    };
    if !(tol.spacing_tol_deg.is_finite() && tol.spacing_tol_deg > 0.0 && tol.spacing_tol_deg <= 1.0)
    {
        return Err(CliError::usage(format!(
            "--spacing-tol-deg = {}: must be greater than 0 and at most 1 deg",
            tol.spacing_tol_deg
        )));
    }
    if !(tol.phase_tol.is_finite() && tol.phase_tol > 0.0 && tol.phase_tol <= 0.25) {
        return Err(CliError::usage(format!(
            "--phase-tol = {}: must be greater than 0 and at most 0.25",
            tol.phase_tol
        )));
    }
    Ok(tol)
}

/// The set of the flags.
fn from_flags(a: &ClassifyArgs) -> Result<Set, CliError> {
    if !a.sets.is_empty() || a.stage.is_some() {
        return Err(CliError::usage(
            "--set and --stage apply to a gearbox: give --preset NAME or --gearbox FILE",
        ));
    }
    let tol = tolerances(a, Tolerances::default())?;
    // clap requires both without --preset/--gearbox.
    let zr = check_teeth("ring-teeth", a.ring_teeth.unwrap_or(0)).map_err(usage)?;
    let n = check_planets("planets", a.planets.unwrap_or(0)).map_err(usage)?;
    let spacing = match &a.spacing_deg {
        None => equal_spacing_deg(n),
        Some(v) => check_spacing("spacing-deg", &v.0, n, &tol).map_err(usage)?,
    };
    let zs = a
        .sun_teeth
        .map(|z| check_teeth("sun-teeth", z))
        .transpose()
        .map_err(usage)?;
    let zp = a
        .planet_teeth
        .map(|z| check_teeth("planet-teeth", z))
        .transpose()
        .map_err(usage)?;
    let smaller = |what: &str, z: u32| {
        CliError::usage(format!(
            "--ring-teeth = {zr}: the ring must have more teeth than the {what} ({z})"
        ))
    };
    if let Some(z) = zs.filter(|&z| zr <= z) {
        return Err(smaller(BodyName::Sun.as_str(), z));
    }
    if let Some(z) = zp.filter(|&z| zr <= z) {
        return Err(smaller("planets", z));
    }
    Ok(Set {
        zr,
        zs,
        zp,
        spacing,
        tol,
        strict: true,
    })
}

/// The set of a stage of a gearbox (validated as `spectrum` validates it), and the warnings
/// of its design.
fn from_gearbox(a: &ClassifyArgs) -> Result<(Set, Vec<String>), CliError> {
    let source = match (&a.preset, &a.gearbox) {
        (Some(p), _) => Source::Preset(p.clone()),
        (None, Some(f)) => Source::File(f.clone()),
        (None, None) => unreachable!("from_gearbox is called with a source"),
    };
    let d = gearbox::load(&source, &a.sets)?;
    let stage = a.stage.unwrap_or(1);
    let st = d
        .stages
        .get(usize::from(stage).wrapping_sub(1))
        .ok_or_else(|| {
            CliError::usage(format!(
                "--stage {stage}: {} has {} stage(s)",
                source.describe(),
                d.stages.len()
            ))
        })?;
    let warnings = gearbox::design_warnings(&d)
        .into_iter()
        .map(|w| format!("{}: {w}", source.describe()))
        .collect();
    Ok((
        Set {
            zr: st.ring_teeth,
            zs: Some(st.sun_teeth),
            zp: Some(st.planet_teeth),
            spacing: st.spacing_deg.clone(),
            tol: tolerances(a, d.tolerances)?,
            strict: d.assembly == AssemblyPolicy::Require,
        },
        warnings,
    ))
}

pub(super) fn run(a: &ClassifyArgs) -> Result<(), CliError> {
    let set = if a.preset.is_some() || a.gearbox.is_some() {
        let (set, warnings) = from_gearbox(a)?;
        for w in warnings {
            eprintln!("gearsweep: warning: {w}");
        }
        set
    } else {
        from_flags(a)?
    };
    let c = classify(set.zr, &set.spacing, &set.tol);
    let mut text = format!("group {}: {}\n", c.group, c.description());
    for r in &c.reasons() {
        text.push_str(&format!("  - {r}\n"));
    }
    if let (Some(zs), Some(zp)) = (set.zs, set.zp) {
        match centre_distance(zs, zp, set.zr) {
            Some(why) if set.strict => {
                return Err(CliError::usage(format!(
                    "Zs/Zp/Zr = {zs}/{zp}/{}: {why}",
                    set.zr
                )))
            }
            Some(why) => text.push_str(&format!("  - {why} (analysed: assembly is not require)\n")),
            None => text.push_str(&format!(
                "  - centre distance: Zr - Zs - 2 Zp = {} teeth, within what profile shift absorbs (|Zr - Zs - 2 Zp| <= {})\n",
                i64::from(set.zr) - i64::from(zs) - 2 * i64::from(zp),
                gearbox::MAX_TOOTH_DEFICIT
            )),
        }
    }
    if let Some(zs) = set.zs {
        let problems =
            gearbox::mounting_problems(zs, set.zr, &set.spacing, c.equal_spacing, &set.tol);
        for p in &problems {
            text.push_str(&format!("  - assembly: {p}\n"));
        }
        if problems.is_empty() {
            text.push_str(
                "  - assembly: every planet can be mounted ((Zs + Zr) psi / 360 is an integer)\n",
            );
        }
        if let Some(zp) = set.zp {
            match gearbox::tip_overlap(zs, zp, &set.spacing) {
                Some(p) => text.push_str(&format!("  - fit: {p}\n")),
                None => text.push_str("  - fit: neighbouring planets clear each other\n"),
            }
        }
    }
    emit(&text)
}
