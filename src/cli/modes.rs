//! `gearsweep modes`: natural frequencies, multiplicities and families.

use super::args::ModesArgs;
use super::spectrum::load_design;
use super::{emit, CliError};
use crate::gearbox::{BodyName, StageDesign};
use crate::lumped::modes::{degenerate_groups, modes};
use crate::lumped::Assembly;

/// Relative tolerance that groups frequencies of one family into one multiplicity.
pub const MULTIPLICITY_TOL: f64 = 1e-7;

/// The header line of a stage's bodies: mass, `I / R_b^2` and `J / R_b^2` of each, in kg,
/// exactly (shortest round-trip form), and where they came from (`stageS.bodies`).
fn bodies_line(st: &StageDesign) -> String {
    let each: Vec<String> = BodyName::all()
        .zip([st.carrier, st.ring, st.sun, st.planet])
        .map(|(n, b)| {
            format!(
                "{n} {} kg (I/Rb^2 {}, J/Rb^2 {})",
                b.mass_kg, b.i_over_rb2_kg, b.j_over_rb2_kg
            )
        })
        .collect();
    format!(
        "# stage {} bodies ({}): {}\n",
        st.index,
        st.body_source,
        each.join(", ")
    )
}

pub(super) fn run(a: &ModesArgs) -> Result<(), CliError> {
    let (design, _) = load_design(&a.gearbox)?;
    let asm = Assembly::new(&design);
    let ms = modes(&asm);
    let mut text = String::new();
    if a.csv {
        text.push_str("mode,frequency_hz,family\n");
        for (i, m) in ms.iter().enumerate() {
            text.push_str(&format!(
                "{},{},{}\n",
                i + 1,
                m.frequency_hz,
                m.family.as_str()
            ));
        }
    } else {
        text.push_str(&format!(
            "# {}: {} DOF\n",
            if design.name.is_empty() {
                "gearbox"
            } else {
                &design.name
            },
            asm.n
        ));
        for st in &design.stages {
            text.push_str(&bodies_line(st));
        }
        text.push_str(&format!(
            "{:>5} {:>16} {:>12}  {}\n",
            "mode", "frequency_hz", "multiplicity", "family"
        ));
        for (i, mult) in degenerate_groups(&ms, MULTIPLICITY_TOL) {
            let m = &ms[i];
            text.push_str(&format!(
                "{:>5} {:>16.6} {:>12}  {}\n",
                i + 1,
                m.frequency_hz,
                mult,
                m.family.as_str()
            ));
        }
    }
    emit(&text)
}
