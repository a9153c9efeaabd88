//! A local tooth fault of one stage (issue 16): which member carries it, and when the faulty
//! tooth meets each planet's meshes.
//!
//! ## The fault
//! One tooth of the sun, of one planet or of the ring loses stiffness over its contact: the
//! mesh stiffness of every mesh it enters is multiplied by `1 - d D(t)`, `d` the depth
//! (`stageS.fault_depth`, relative stiffness loss at the dip's centre, `0..=1`) and `D` a
//! train of raised-cosine dips of width `w` mesh periods (`stageS.fault_width`),
//! `h(x) = cos^2(pi x / w)` for `|x| < w / 2`, centred on the instants the faulty tooth is at
//! the middle of its contact. A raised cosine rather than a box: its Fourier coefficients
//! decay as `r^-3`, so a handful of fault orders carries the fault to rounding, where a box
//! would need `Z / w` times more.
//!
//! ## Kinematics (carrier frame, time in mesh periods `m = fm t`)
//! Planet `i` trails planet 1 by `psi_i` (it passes the sensor `psi_i / (360 fc)` later), so
//! its meshes lag planet 1's by `gamma_i = Zr psi_i / 360` mesh periods. The faulty tooth
//! of a member with `Z` teeth meets a given contact once every `Z` mesh periods: the fault
//! frequency is `f_fault = fm / Z` (sun `fm / Zs`, planet `fm / Zp`, ring `fm / Zr = fc`).
//! The dip centres `c` (mesh periods, modulo `Z`), with `theta_f = stageS.fault_angle_deg`:
//! - **sun**: every planet, once per `Zs` mesh periods. The sun turns one tooth per mesh
//!   period relative to the carrier, in the carrier's direction, so the faulty tooth (at
//!   `t = 0` `theta_f` short of planet 1's contact) reaches planet `i` at
//!   `c_i = Zs ((theta_f + 360 - psi_i) / 360 mod 1)`: with equal spacing the dip visits the
//!   planets in turn, `N fm / Zs` apart.
//! - **planet** (`stageS.fault_planet`, 1-based): that planet only, on both flanks: the ring
//!   contact at `c = gamma_p + Zp theta_f / 360` and the sun contact half a planet turn
//!   later, `c + Zp / 2` (the two contacts are diametrically opposite on the planet).
//! - **ring**: every planet, once per carrier turn: planet `i` passes the sensor at
//!   `m = Zr (theta_1 + psi_i) / 360` and the faulty tooth, `theta_f` further on (in the
//!   carrier's direction), at `c_i = Zr (theta_1 + psi_i + theta_f) / 360`.
//!
//! A fault of depth 0 (or member `none`) is no fault: the design has none
//! ([`crate::gearbox::StageDesign::fault`] is `None`) and its lines are the healthy ones.

crate::choice! {
    /// Which member of a stage carries the faulty tooth (the name in specs, the `params`
    /// listing and the jobs table).
    #[derive(Default)]
    pub enum FaultMember {
        /// No fault.
        #[default]
        None = "none",
        /// A sun tooth.
        Sun = "sun",
        /// A tooth of one planet (`fault_planet`).
        Planet = "planet",
        /// A ring tooth.
        Ring = "ring",
    }
}

/// A validated fault of one stage.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultDesign {
    /// The member (never [`FaultMember::None`]).
    pub member: FaultMember,
    /// The faulty planet, 0-based (planet faults; 0 otherwise).
    pub planet: usize,
    /// Relative stiffness loss at the dip's centre, in `(0, 1]`.
    pub depth: f64,
    /// Dip width, mesh periods.
    pub width: f64,
    /// Teeth of the faulty member `Z`: the dips of one contact repeat every `Z` mesh periods.
    pub teeth: u32,
    /// Per planet: the dip centres of its contacts (mesh periods, in `[0, Z)`); empty for a
    /// planet the fault never reaches.
    pub centres: Vec<Vec<f64>>,
}

impl FaultDesign {
    /// The fault of a stage with `teeth = [Zs, Zp, Zr]`, planets at `spacing_deg`, planet 1
    /// `sensor_angle_deg` from the sensor at `t = 0` (see the module docs).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        member: FaultMember,
        planet: usize,
        depth: f64,
        width: f64,
        angle_deg: f64,
        teeth: [u32; 3],
        spacing_deg: &[f64],
        sensor_angle_deg: f64,
    ) -> Option<FaultDesign> {
        if member == FaultMember::None || depth == 0.0 {
            return None;
        }
        let [zs, zp, zr] = teeth.map(f64::from);
        let turns = |deg: f64| (deg / 360.0).rem_euclid(1.0);
        let z = match member {
            FaultMember::Sun => zs,
            FaultMember::Planet => zp,
            _ => zr,
        };
        let wrap = |c: f64| {
            let c = c.rem_euclid(z);
            if c >= z {
                0.0
            } else {
                c
            }
        };
        let centres = spacing_deg
            .iter()
            .enumerate()
            .map(|(i, &psi)| match member {
                FaultMember::Sun => vec![wrap(zs * turns(angle_deg + 360.0 - psi))],
                FaultMember::Planet if i == planet => {
                    let c = zr * turns(psi) + zp * turns(angle_deg);
                    vec![wrap(c), wrap(c + 0.5 * zp)]
                }
                FaultMember::Planet => Vec::new(),
                _ => vec![wrap(zr * turns(sensor_angle_deg + psi + angle_deg))],
            })
            .collect();
        Some(FaultDesign {
            member,
            planet,
            depth,
            width,
            teeth: z as u32,
            centres,
        })
    }

    /// The dip train's relative width `w / Z` (its period is `Z` mesh periods).
    pub fn relative_width(&self) -> f64 {
        self.width / f64::from(self.teeth)
    }

    /// Fourier coefficient `d_r` of one contact's dip train `sum_n h(m - c - n Z) = sum_r d_r
    /// e^{j 2 pi r (m - c) / Z}` (`c = 0`): the raised cosine's, which is the Hann lobe's
    /// ([`crate::gearbox::fault`] module docs; the same closed form as the transmission
    /// window's).
    pub fn dip_coefficient(&self, r: i64) -> f64 {
        crate::mesh::hann_coefficient(self.relative_width(), r)
    }

    /// The dip train of planet `i` at mesh position `m` (mesh periods since `t = 0`):
    /// `sum over its contacts of h(m - c)`, in the time domain (for synthesis and Newmark).
    pub fn dips_at(&self, i: usize, m: f64) -> f64 {
        let z = f64::from(self.teeth);
        self.centres[i]
            .iter()
            .map(|&c| dip(m - c, self.width, z))
            .sum()
    }
}

/// A unit raised-cosine dip `cos^2(pi x / width)` (`|x| < width / 2`) repeating every
/// `period`, at `x` (any real; reduced to the nearest period).
pub(crate) fn dip(x: f64, width: f64, period: f64) -> f64 {
    let mut x = x.rem_euclid(period);
    if x > 0.5 * period {
        x -= period;
    }
    if x.abs() < 0.5 * width {
        let a = (std::f64::consts::PI * x / width).cos();
        a * a
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fault(member: FaultMember, planet: usize, width: f64, angle: f64) -> FaultDesign {
        FaultDesign::new(
            member,
            planet,
            0.3,
            width,
            angle,
            [21, 64, 150],
            &[0.0, 120.0, 240.0],
            10.0,
        )
        .unwrap()
    }

    /// The dip coefficients are the Fourier series of the time-domain dip train: the series
    /// summed to high order equals `dips_at`, and `d_0` is the dip's mean `w / (2 Z)`.
    #[test]
    fn dip_coefficients_are_the_fourier_series_of_the_dip_train() {
        for member in [FaultMember::Sun, FaultMember::Ring] {
            let f = fault(member, 0, 1.3, 17.0);
            let z = f64::from(f.teeth);
            assert!((f.dip_coefficient(0) - 1.3 / (2.0 * z)).abs() < 1e-15);
            let c = f.centres[1][0];
            for m in [c, c + 0.2, c - 0.6, c + 3.0, c + 0.5 * z] {
                let series: f64 = (-40_000i64..=40_000)
                    .map(|r| {
                        f.dip_coefficient(r)
                            * (std::f64::consts::TAU * r as f64 * (m - c) / z).cos()
                    })
                    .sum();
                // The tail beyond 40 000 orders of an r^-3 series: ~1e-9 for Z = 150.
                assert!(
                    (series - f.dips_at(1, m)).abs() < 1e-8,
                    "{member:?} m = {m}"
                );
            }
        }
    }

    /// The kinematics of the module docs: a sun fault visits the planets `Zs / N` mesh
    /// periods apart, in the order opposite to their numbering; a planet fault reaches its
    /// planet only, on two flanks `Zp / 2` apart; a ring fault is met by every planet once
    /// per carrier turn (`Zr` mesh periods), `Zr psi_i / 360` after planet 1.
    #[test]
    fn fault_instants_follow_the_kinematics() {
        let sun = fault(FaultMember::Sun, 0, 1.0, 0.0);
        assert_eq!(sun.teeth, 21);
        assert_eq!(sun.centres, vec![vec![0.0], vec![14.0], vec![7.0]]);
        let planet = fault(FaultMember::Planet, 1, 1.0, 0.0);
        assert_eq!(planet.teeth, 64);
        assert!(planet.centres[0].is_empty() && planet.centres[2].is_empty());
        // gamma_2 = 150 * 120 / 360 = 50, then half a planet turn later.
        assert_eq!(planet.centres[1], vec![50.0, 18.0]);
        let ring = fault(FaultMember::Ring, 0, 1.0, 5.0);
        assert_eq!(ring.teeth, 150);
        for (i, psi) in [0.0, 120.0, 240.0].iter().enumerate() {
            let want = (150.0 * (10.0 + psi + 5.0) / 360.0) % 150.0;
            assert!((ring.centres[i][0] - want).abs() < 1e-12, "{i}");
        }
        assert!(FaultDesign::new(
            FaultMember::Sun,
            0,
            0.0,
            1.0,
            0.0,
            [21, 64, 150],
            &[0.0],
            0.0
        )
        .is_none());
    }
}
