//! A design's assembly with its modes and its balanced load: the one eigen decomposition of a
//! lumped job.
//!
//! [`Assembly::new`] builds the matrices without the load; [`modes`] decomposes them once; the
//! balanced load (input force on sun 1, reaction on the last carrier) is derived from that
//! decomposition's rigid-body mode, and the same modes serve the time plan
//! ([`super::newmark::plan`]) and the static solution. Dependencies point one way:
//! `system -> modes -> assembly`.

use super::assembly::Assembly;
use super::modes::{modes, rigid_mode, Mode};
use crate::gearbox::Design;

/// A loaded assembly and the modes of its mean stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The matrices, with `force` set to the balanced load.
    pub assembly: Assembly,
    /// Every mode of `M` and the mean stiffness, by increasing frequency.
    pub modes: Vec<Mode>,
}

impl System {
    /// Assembles a design, decomposes it (once) and applies the balanced load.
    pub fn new(d: &Design) -> System {
        let mut assembly = Assembly::new(d);
        let modes = modes(&assembly);
        assembly.force = assembly.balanced_load(d, rigid_mode(&modes));
        System { assembly, modes }
    }

    /// The shape of the rigid-body mode (mass-normalised), if the supports leave one.
    pub fn rigid_mode(&self) -> Option<&[f64]> {
        rigid_mode(&self.modes)
    }
}
