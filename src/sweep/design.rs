//! How a sweep's axes combine into jobs: the `design` of a spec.

crate::choice! {
    /// How axes combine into jobs.
    pub enum DesignKind {
        /// The cartesian product of the axes (the last axis varies fastest).
        Grid = "grid",
        /// Axes advance together (all of one length).
        Zip = "zip",
        /// Independent uniform samples.
        Random = "random",
        /// Latin hypercube samples (one sample per stratum of every axis).
        Lhs = "lhs",
        /// Scrambled Sobol points (at most 32 axes).
        Sobol = "sobol",
        /// Saltelli's cross-sampled Sobol points for first-order and total sensitivity
        /// indices: `samples` base rows of `D + 2` jobs each (`A`, `AB_1 .. AB_D`, `B`:
        /// SALib's order for `calc_second_order = False`), at most 16 axes.
        Saltelli = "saltelli",
    }
}

impl DesignKind {
    /// Whether the design samples the unit cube.
    pub fn sampled(self) -> bool {
        matches!(
            self,
            DesignKind::Random | DesignKind::Lhs | DesignKind::Sobol | DesignKind::Saltelli
        )
    }
}
