//! `gearsweep modes`: natural frequencies, multiplicities and families.

use super::args::ModesArgs;
use super::spectrum::load_design;
use super::{emit, CliError};
use crate::lumped::modes::{degenerate_groups, modes};
use crate::lumped::Assembly;

/// Relative tolerance that groups frequencies of one family into one multiplicity.
pub const MULTIPLICITY_TOL: f64 = 1e-7;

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
