//! `gearsweep params`: every parameter path with unit, type and default, from the registry.

use super::{emit, CliError};
use crate::gearbox::registry;

pub(super) fn run() -> Result<(), CliError> {
    let mut text = format!(
        "{:<36} {:<7} {:<12} {:<22} {}\n",
        "path", "unit", "type", "default (feki2017-case1)", "meaning"
    );
    for (p, default) in registry::defaults() {
        let info = p.info();
        text.push_str(&format!(
            "{:<36} {:<7} {:<12} {default:<22} {}\n",
            p.path(),
            info.unit,
            info.kind.name(),
            info.meaning()
        ));
    }
    emit(&text)
}
