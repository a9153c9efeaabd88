//! `gearsweep classify`: the group of a planetary set and why.

use super::args::ClassifyArgs;
use super::{emit, CliError};
use crate::gearbox::{check_planets, check_spacing, check_teeth, Tolerances};
use crate::group::{classify, equal_spacing_deg};

pub(super) fn run(a: &ClassifyArgs) -> Result<(), CliError> {
    let bad = |e: crate::gearbox::InvalidField| CliError::usage(format!("--{e}"));
    let tol = Tolerances {
        spacing_tol_deg: a.spacing_tol_deg,
        phase_tol: a.phase_tol,
    };
    if !(tol.spacing_tol_deg.is_finite() && tol.spacing_tol_deg > 0.0 && tol.spacing_tol_deg <= 1.0)
    {
        return Err(CliError::usage(format!(
            "--spacing-tol-deg = {}: must be greater than 0 and at most 1 deg",
            a.spacing_tol_deg
        )));
    }
    if !(tol.phase_tol.is_finite() && tol.phase_tol > 0.0 && tol.phase_tol <= 0.25) {
        return Err(CliError::usage(format!(
            "--phase-tol = {}: must be greater than 0 and at most 0.25",
            a.phase_tol
        )));
    }
    let zr = check_teeth("ring-teeth", a.ring_teeth).map_err(bad)?;
    let n = check_planets("planets", a.planets).map_err(bad)?;
    let spacing = match &a.spacing_deg {
        None => equal_spacing_deg(n),
        Some(v) => check_spacing("spacing-deg", v, n, &tol).map_err(bad)?,
    };
    let c = classify(zr, &spacing, &tol);
    let mut text = format!("group {}: {}\n", c.group, c.group.description());
    for r in &c.reasons() {
        text.push_str(&format!("  - {r}\n"));
    }
    if let Some(zs) = a.sun_teeth {
        let zs = check_teeth("sun-teeth", zs).map_err(bad)?;
        let mut ok = true;
        for m in tol.mounting(zs, zr, &spacing) {
            if !m.mounts {
                ok = false;
                text.push_str(&format!(
                    "  - assembly: planet {} at {:.3} deg cannot be mounted: (Zs + Zr) psi / 360 = {:.3} is not an integer\n",
                    m.planet, m.psi_deg, m.value
                ));
            }
        }
        if ok {
            text.push_str(
                "  - assembly: every planet can be mounted ((Zs + Zr) psi / 360 is an integer)\n",
            );
        }
    }
    emit(&text)
}
