//! Mass, bearing and mesh matrices of the lumped-parameter model (paper eqs. 2-14,
//! docs/models/lumped.md).
//!
//! ## Coordinates
//! Per stage: carrier, ring, sun, then the planets (paper eq. 4), 6 DOF each,
//! `(u, v, w, rho_x, rho_y, rho_z)`: translations along the carrier-frame axes and rotations
//! as base-circle displacements `rho = R_b * angle` (paper eq. 1; the carrier's `R_b` is the
//! carrier radius `a`, the radius of the planet centres). The radii come from the stage's
//! module and face width ([`crate::gearbox::StageGeometry`]: reference helix `beta`,
//! transverse pressure angle `alpha_t`, base helix `beta_b`, `a = (r_s + r_r) / 2`). Planet `n`
//! sits at `psi_n` (counter-clockwise); the carrier turns clockwise seen from `+z`, so planet
//! `n` trails planet 1 by `psi_n` and passes the sensor `psi_n Tc / 2 pi` later (as in the
//! phenomenological model). With a fixed ring the sun turns clockwise too.
//!
//! ## Meshes and the loaded flanks
//! Each mesh is a spring along its contact normal `n`, the direction of the force on the
//! planet (rank one per contact point). The input torque drives sun 1 clockwise, in its
//! direction of rotation (the gearbox is a reducer driven at sun 1), so the loaded flanks are
//! those of a clockwise-driving sun: sun-planet
//! `n = -(cos(beta_b) e_t(psi + alpha_t) + sin(beta_b) e_z)`, ring-planet
//! `n = -(cos(beta_b) e_t(psi - alpha_t) - sin(beta_b) e_z)`, with
//! `e_t(phi) = (-sin phi, cos phi, 0)` (the mirror image of the transverse lines of action of
//! Lin & Parker 1999, whose sun drives counter-clockwise; right-hand sun, the opposite axial
//! components cancel on a planet). Both normals point into the planet and push it clockwise,
//! so the deflection `delta = V_a . q_a - V_b . q_b`, `V_j = [n ; (P - O_j) x n / R_bj]`, is a
//! compression when positive, and every mesh of both stages is compressed in the static
//! solution (tests/integration/lumped_statics.rs).
//!
//! Contact points: the pitch point of the mesh on the line of action (on the sun's or the
//! ring's pitch circle, `r_w = (r_r - r_s) / 2` from the planet centre), at two axial stations
//! `z = +-b/4` of the face width `b`, each carrying half the mesh stiffness (the two-point
//! reduction of the contact line spread over the face). A single point on the line of centres
//! at mid-face would leave each planet's tilt about its own radial axis uncoupled and create
//! false degenerate modes. With `w+-` the two points' vectors,
//! `(k/2)(w+ w+^T + w- w-^T) = k (w w^T + t t^T)`, `w = (w+ + w-)/2` (the mean contact),
//! `t = (w+ - w-)/2` (the face twist). The time-varying stiffness `k(t)` acts on `w`; the
//! face-twist term keeps the mean stiffness (the contact-length variation is taken to change
//! the mesh's normal stiffness, not its twist stiffness), so each mesh is one rank-one varying
//! term and the mean stiffness is exactly that of the two-point contact. The mesh force is
//! `k w . q` (the sum over both points); its torque about the sun's (ring's) axis is
//! `R_b cos(beta_b) k w . q`.
//!
//! ## Supports and coupling
//! Carrier, ring and sun: bearings to ground, `diag(k_r, k_r, k_a, k_tilt, k_tilt, k_torsion)`
//! (paper eq. 8). Planets: translations to the carrier pin (`k_r`, `k_a` on the planet minus
//! the pin's motion `u_c + rho_c x e_r(psi)`), rotations `diag(k_tilt, k_tilt, k_torsion)` to
//! the frame (paper eq. 8). Stages: the shaft from carrier 1 to sun 2 (paper `K_c`), an axial
//! spring `K_a` (N/m) on `w_c1 - w_s2` and a torsional spring `K_t` (N m/rad) on the shaft
//! angles `theta_c1 - theta_s2 = rho_c1 / a_1 - rho_s2 / R_bs2`: in base-circle coordinates
//! `K_t [1/a_1^2, -1/(a_1 R_bs2); -1/(a_1 R_bs2), 1/R_bs2^2]`, so the shaft transmits the
//! carrier-1 torque to sun 2 without a gear ratio.
//!
//! ## Loads
//! `input_torque_nm` `T` on sun 1, clockwise: the force `-T / R_bs1` on `rho_z` of sun 1
//! (`T = C / r`, paper eq. 14), and the reaction on `rho_z` of the last carrier that leaves no
//! load on the drivetrain's rigid-body rotation (`T (1 + Zr1/Zs1) (1 + Zr2/Zs2)`
//! counter-clockwise for two stages). That reaction needs the rigid-body mode, so
//! [`Assembly::new`] leaves the load at zero and [`super::System`] applies it from the one
//! eigen decomposition of the job (this module does not depend on `lumped::modes`).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::gearbox::{Body, Design};
use crate::mesh::{HelicalMesh, MeshStiffness};
use rustfft::num_complex::Complex64;

/// Degrees of freedom per body.
pub const DOF: usize = 6;

/// What a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// The carrier.
    Carrier,
    /// The ring.
    Ring,
    /// The sun.
    Sun,
    /// Planet `n` (0-based).
    Planet(usize),
}

/// A body's place in the coordinate vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyIndex {
    /// Stage, 0-based.
    pub stage: usize,
    /// Kind.
    pub kind: BodyKind,
    /// Index of its first DOF.
    pub offset: usize,
}

/// Which mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// Sun-planet.
    Sun,
    /// Ring-planet.
    Ring,
}

/// One contact point of a mesh: a rank-one spring `k(t) w w^T`.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Stage, 0-based.
    pub stage: usize,
    /// Planet, 0-based.
    pub planet: usize,
    /// Sun or ring mesh.
    pub kind: MeshKind,
    /// DOF indices of the 12 non-zero entries of `w`.
    pub dofs: [usize; 12],
    /// The entries.
    pub w: [f64; 12],
    /// Mean stiffness of this contact point, N/m.
    pub k_mean: f64,
    /// Lag behind the stage's reference mesh, in mesh periods.
    pub lag: f64,
    /// Mesh frequency of the stage, Hz.
    pub mesh_hz: f64,
    /// The band-limited stiffness waveform (`k(t) / k_mean`).
    pub waveform: MeshStiffness,
    /// The tooth fault this contact's mesh meets (`None`: healthy).
    pub fault: Option<ContactFault>,
}

/// A tooth fault on one mesh ([`crate::gearbox::fault`]): the contact's stiffness is
/// multiplied by `1 - depth h(fm t - centre)` with `h` the raised-cosine dip of `width` mesh
/// periods, repeating every `teeth` mesh periods. The face-twist part of the mesh keeps its
/// mean stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactFault {
    /// Relative stiffness loss at the dip's centre.
    pub depth: f64,
    /// Dip width, mesh periods.
    pub width: f64,
    /// Period of the dips, mesh periods (the faulty member's teeth).
    pub teeth: f64,
    /// Dip centre, mesh periods in `[0, teeth)`.
    pub centre: f64,
}

impl ContactFault {
    /// `1 - depth h(m - centre)` at mesh position `m` (mesh periods since `t = 0`).
    #[inline(always)]
    pub fn factor(&self, m: f64) -> f64 {
        1.0 - self.depth * crate::gearbox::fault::dip(m - self.centre, self.width, self.teeth)
    }

    /// The Fourier coefficient `f_r` of [`ContactFault::factor`] on the fault's base
    /// frequency `fm / Z` (`Z = teeth`): `factor(m) = sum_r f_r e^{j 2 pi r m / Z}`, with
    /// `f_0 = 1 - depth d_0` and `f_r = -depth d_r e^{-j 2 pi r centre / Z}`, `d_r` the dip
    /// train's ([`crate::gearbox::FaultDesign::dip_coefficient`]: the raised cosine's, real
    /// and even). Complex and not even in `r` unless the dip is centred on `m = 0`.
    pub fn factor_coefficient(&self, r: i64) -> Complex64 {
        let d = crate::mesh::hann_coefficient(self.width / self.teeth, r);
        if r == 0 {
            return Complex64::new(1.0 - self.depth * d, 0.0);
        }
        let turns = (r as f64 * self.centre / self.teeth).rem_euclid(1.0);
        Complex64::from_polar(-self.depth * d, -std::f64::consts::TAU * turns)
    }
}

/// The fault the mesh `kind` of planet `p` of stage `s` meets: a sun fault on every sun mesh,
/// a ring fault on every ring mesh, a planet fault on both meshes of its planet (the ring side
/// first, the sun side half a planet turn later; [`crate::gearbox::FaultDesign::centres`]).
fn contact_fault(
    s: &crate::gearbox::StageDesign,
    p: usize,
    kind: MeshKind,
) -> Option<ContactFault> {
    use crate::gearbox::FaultMember;
    let f = s.fault.as_ref()?;
    let centre = match (f.member, kind) {
        (FaultMember::Sun, MeshKind::Sun) | (FaultMember::Ring, MeshKind::Ring) => f.centres[p][0],
        (FaultMember::Planet, MeshKind::Ring) if p == f.planet => f.centres[p][0],
        (FaultMember::Planet, MeshKind::Sun) if p == f.planet => f.centres[p][1],
        _ => return None,
    };
    Some(ContactFault {
        depth: f.depth,
        width: f.width,
        teeth: f64::from(f.teeth),
        centre,
    })
}

impl Contact {
    /// Stiffness at time `t`, N/m.
    #[inline(always)]
    pub fn stiffness(&self, t: f64) -> f64 {
        let m = self.mesh_hz * t;
        let k = self.k_mean * self.waveform.eval(m - self.lag);
        match &self.fault {
            Some(f) => k * f.factor(m),
            None => k,
        }
    }

    /// The Fourier coefficient of `k(t) / k_mean` at order `n` of `fm / z` (what a
    /// harmonic balance that carries the fault orders of a stage whose faulty member has `z`
    /// teeth convolves with; `z = 1` is the healthy lattice's base `fm`):
    /// `sum_h c_h e^{-j 2 pi h lag} f_(n - h z)`, with `c_h` the waveform's coefficients and
    /// `f_r` the fault factor's ([`ContactFault::factor_coefficient`]; `f_r = delta_r0` for a
    /// healthy contact, whose coefficients are then non-zero only at multiples of `z`). A
    /// faulty contact's `z` must be its fault's period, `teeth` (else `None`). The `n = 0`
    /// coefficient (the mean over the fault period) is not 1 on a faulty contact: the dip
    /// lowers the mean, by `depth d_0` and by where it falls on the waveform.
    pub fn coefficient_on(&self, z: u32, n: i64) -> Option<Complex64> {
        let zi = i64::from(z.max(1));
        let wave = |h: i64| {
            let turns = (h as f64 * self.lag).rem_euclid(1.0);
            Complex64::from_polar(self.waveform.coefficient(h), -std::f64::consts::TAU * turns)
        };
        match &self.fault {
            None => Some(if n % zi == 0 {
                wave(n / zi)
            } else {
                Complex64::new(0.0, 0.0)
            }),
            Some(f) if f.teeth == zi as f64 => {
                let big_h = self.waveform.harmonics() as i64;
                Some(
                    (-big_h..=big_h)
                        .map(|h| wave(h) * f.factor_coefficient(n - h * zi))
                        .sum(),
                )
            }
            Some(_) => None,
        }
    }

    /// `w . q`.
    #[inline(always)]
    pub(crate) fn deflection(&self, q: &[f64]) -> f64 {
        self.dofs.iter().zip(&self.w).map(|(&i, &w)| w * q[i]).sum()
    }

    /// Adds `k w w^T` to a dense row-major `n x n` matrix.
    pub(crate) fn add_to(&self, k: f64, mat: &mut [f64], n: usize) {
        for (a, &i) in self.dofs.iter().enumerate() {
            for (b, &j) in self.dofs.iter().enumerate() {
                mat[i * n + j] += k * self.w[a] * self.w[b];
            }
        }
    }
}

/// The assembled model: `M q'' + C q' + (K_s + sum_m k_m(t) w_m w_m^T) q = F`.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembly {
    /// DOF count.
    pub n: usize,
    /// Bodies in coordinate order.
    pub bodies: Vec<BodyIndex>,
    /// Diagonal of `M`.
    pub mass: Vec<f64>,
    /// Bearing and coupling stiffness, dense row-major (the mesh terms are kept apart).
    pub k_static: Vec<f64>,
    /// Mesh contacts whose stiffness varies (`k(t) w w^T`).
    pub contacts: Vec<Contact>,
    /// Constant rank-one mesh terms (face twist, `k_mean t t^T`).
    pub twists: Vec<Contact>,
    /// External load `F` (zero from [`Assembly::new`]; see [`super::System`]).
    pub force: Vec<f64>,
}

fn e_r(phi: f64) -> [f64; 3] {
    [phi.cos(), phi.sin(), 0.0]
}
fn e_t(phi: f64) -> [f64; 3] {
    [-phi.sin(), phi.cos(), 0.0]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl Assembly {
    /// Assembles a design, unloaded (`force` is zero): the balanced load needs the rigid-body
    /// mode, which [`super::System::new`] computes and applies.
    pub fn new(d: &Design) -> Assembly {
        let mut bodies = Vec::new();
        let mut offset = 0;
        for (si, s) in d.stages.iter().enumerate() {
            for kind in [BodyKind::Carrier, BodyKind::Ring, BodyKind::Sun]
                .into_iter()
                .chain((0..s.planets()).map(BodyKind::Planet))
            {
                bodies.push(BodyIndex {
                    stage: si,
                    kind,
                    offset,
                });
                offset += DOF;
            }
        }
        let n = offset;
        let body_of = |stage: usize, kind: BodyKind| {
            bodies
                .iter()
                .find(|b| b.stage == stage && b.kind == kind)
                .expect("body exists")
                .offset
        };
        let mut mass = vec![0.0; n];
        let mut k = vec![0.0; n * n];
        let mut contacts = Vec::new();
        let mut twists = Vec::new();
        for (si, s) in d.stages.iter().enumerate() {
            let bodies_of_stage = [
                (BodyKind::Carrier, s.carrier),
                (BodyKind::Ring, s.ring),
                (BodyKind::Sun, s.sun),
            ];
            for (kind, b) in bodies_of_stage {
                let o = body_of(si, kind);
                set_mass(&mut mass, o, &b);
                let diag = [
                    b.k_radial,
                    b.k_radial,
                    b.k_axial,
                    b.k_tilt,
                    b.k_tilt,
                    b.k_torsion,
                ];
                for (i, kd) in diag.iter().enumerate() {
                    k[(o + i) * n + o + i] += kd;
                }
            }
            let oc = body_of(si, BodyKind::Carrier);
            let or = body_of(si, BodyKind::Ring);
            let os = body_of(si, BodyKind::Sun);
            let g = &s.geometry;
            let alpha = g.pressure_rad;
            let (cb, sb) = (g.base_helix_rad.cos(), g.base_helix_rad.sin());
            // Contact stations at +-b/4 over each gear's base radius.
            let quarter_face = 0.25 * g.face_width_m;
            let series = MeshStiffness::new(
                HelicalMesh {
                    profile: s.profile_contact_ratio,
                    overlap: s.overlap_ratio,
                },
                d.lumped.mesh_harmonics as usize,
            );
            for p in 0..s.planets() {
                let op = body_of(si, BodyKind::Planet(p));
                let b = s.planet;
                set_mass(&mut mass, op, &b);
                // Rotations of the planet to the frame (paper eq. 8).
                for (i, kd) in [b.k_tilt, b.k_tilt, b.k_torsion].iter().enumerate() {
                    k[(op + 3 + i) * n + op + 3 + i] += kd;
                }
                let psi = s.spacing_deg[p].to_radians();
                let er = e_r(psi);
                // Planet bearing: planet translation minus pin motion u_c + rho_c x e_r.
                for (axis, kd) in [(0usize, b.k_radial), (1, b.k_radial), (2, b.k_axial)] {
                    let mut dofs = Vec::new();
                    let mut w = Vec::new();
                    dofs.push(op + axis);
                    w.push(1.0);
                    dofs.push(oc + axis);
                    w.push(-1.0);
                    // (rho_c x e_r)_axis = sum_j rho_cj (e_j x e_r)_axis
                    for j in 0..3 {
                        let mut ej = [0.0; 3];
                        ej[j] = 1.0;
                        let c = cross(ej, er)[axis];
                        if c.abs() > 0.0 {
                            dofs.push(oc + 3 + j);
                            w.push(-c);
                        }
                    }
                    for (a, &i) in dofs.iter().enumerate() {
                        for (bb, &j) in dofs.iter().enumerate() {
                            k[i * n + j] += kd * w[a] * w[bb];
                        }
                    }
                }
                // Meshes: sun-planet (a = sun) and ring-planet (a = ring). Loaded flanks of a
                // sun driving clockwise (module docs): the normal is the direction of the force
                // on the planet.
                let gamma_ring = f64::from(s.ring_teeth) * s.spacing_deg[p] / 360.0;
                let gamma_sun = -f64::from(s.sun_teeth) * s.spacing_deg[p] / 360.0;
                for (kind, oa, a_pitch, a_base, t, axial, k_mean, lag) in [
                    (
                        MeshKind::Sun,
                        os,
                        g.sun_pitch_m,
                        g.sun_base_m,
                        scale(e_t(psi + alpha), -1.0),
                        -sb,
                        s.sun_mesh_stiffness,
                        gamma_sun - s.sun_ring_phase,
                    ),
                    (
                        MeshKind::Ring,
                        or,
                        g.ring_pitch_m,
                        g.ring_base_m,
                        scale(e_t(psi - alpha), -1.0),
                        sb,
                        s.ring_mesh_stiffness,
                        gamma_ring,
                    ),
                ] {
                    let nrm = add(scale(t, cb), [0.0, 0.0, axial]);
                    // Pitch point relative to each centre, over that body's base radius: on
                    // the sun's (ring's) pitch circle, at r_w from the planet centre.
                    let ra = scale(er, a_pitch / a_base);
                    let rp = match kind {
                        MeshKind::Sun => scale(er, -g.planet_working_m / g.planet_base_m),
                        MeshKind::Ring => scale(er, g.planet_working_m / g.planet_base_m),
                    };
                    let side_vector = |side: f64| {
                        let za = side * quarter_face / a_base;
                        let zp = side * quarter_face / g.planet_base_m;
                        let mom_a = cross(add(ra, [0.0, 0.0, za]), nrm);
                        let mom_p = cross(add(rp, [0.0, 0.0, zp]), nrm);
                        let mut w = [0.0; 12];
                        for i in 0..3 {
                            w[i] = nrm[i];
                            w[3 + i] = mom_a[i];
                            w[6 + i] = -nrm[i];
                            w[9 + i] = -mom_p[i];
                        }
                        w
                    };
                    let (wp, wm) = (side_vector(1.0), side_vector(-1.0));
                    let mut dofs = [0usize; 12];
                    for i in 0..3 {
                        dofs[i] = oa + i;
                        dofs[3 + i] = oa + 3 + i;
                        dofs[6 + i] = op + i;
                        dofs[9 + i] = op + 3 + i;
                    }
                    let mut w = [0.0; 12];
                    let mut twist = [0.0; 12];
                    for i in 0..12 {
                        w[i] = 0.5 * (wp[i] + wm[i]);
                        twist[i] = 0.5 * (wp[i] - wm[i]);
                    }
                    // (k/2)(w+ w+^T + w- w-^T) = k (w w^T + t t^T): the face-twist term t keeps
                    // the mean stiffness, the mean-contact term w carries k(t).
                    twists.push(Contact {
                        stage: si,
                        planet: p,
                        kind,
                        dofs,
                        w: twist,
                        k_mean,
                        lag,
                        mesh_hz: s.mesh_hz,
                        waveform: MeshStiffness::constant(),
                        fault: None,
                    });
                    contacts.push(Contact {
                        stage: si,
                        planet: p,
                        kind,
                        dofs,
                        w,
                        k_mean,
                        lag,
                        mesh_hz: s.mesh_hz,
                        waveform: series.clone(),
                        fault: contact_fault(s, p, kind),
                    });
                }
            }
        }
        if d.stages.len() == 2 {
            // The shaft: K_a (w_c1 - w_s2)^2 / 2 + K_t (theta_c1 - theta_s2)^2 / 2 with
            // theta_c1 = rho_c1 / a_1 and theta_s2 = rho_s2 / R_bs2.
            let c1 = body_of(0, BodyKind::Carrier);
            let s2 = body_of(1, BodyKind::Sun);
            let (r_c1, r_s2) = (
                d.stages[0].geometry.carrier_m,
                d.stages[1].geometry.sun_base_m,
            );
            for (dof, kc, wc, ws) in [
                (2usize, d.coupling.axial_stiffness, 1.0, 1.0),
                (5, d.coupling.torsional_stiffness, 1.0 / r_c1, 1.0 / r_s2),
            ] {
                let (i, j) = (c1 + dof, s2 + dof);
                k[i * n + i] += kc * wc * wc;
                k[j * n + j] += kc * ws * ws;
                k[i * n + j] -= kc * wc * ws;
                k[j * n + i] -= kc * wc * ws;
            }
        }
        Assembly {
            n,
            bodies,
            mass,
            k_static: k,
            contacts,
            twists,
            force: vec![0.0; n],
        }
    }

    /// The mean stiffness `K_s + sum k_mean w w^T`, dense row-major.
    pub fn k_mean(&self) -> Vec<f64> {
        let mut k = self.k_static.clone();
        for c in self.contacts.iter().chain(&self.twists) {
            c.add_to(c.k_mean, &mut k, self.n);
        }
        k
    }

    /// The stiffness at time `t`.
    pub fn k_at(&self, t: f64) -> Vec<f64> {
        let mut k = self.k_static.clone();
        for c in &self.twists {
            c.add_to(c.k_mean, &mut k, self.n);
        }
        for c in &self.contacts {
            c.add_to(c.stiffness(t), &mut k, self.n);
        }
        k
    }

    /// Offset of a body.
    pub fn offset(&self, stage: usize, kind: BodyKind) -> Option<usize> {
        self.bodies
            .iter()
            .find(|b| b.stage == stage && b.kind == kind)
            .map(|b| b.offset)
    }

    /// Input torque on sun 1 (clockwise, as a force on the sun-1 base circle) and the reaction
    /// on the last carrier that balances it on the rigid-body mode `rigid` (mass-normalised; `None` when the supports leave none: no
    /// reaction).
    pub(crate) fn balanced_load(&self, d: &Design, rigid: Option<&[f64]>) -> Vec<f64> {
        let mut f = vec![0.0; self.n];
        let s1 = self.offset(0, BodyKind::Sun).expect("sun 1") + 5;
        let last = d.stages.len() - 1;
        let c_out = self
            .offset(last, BodyKind::Carrier)
            .expect("every stage has a carrier")
            + 5;
        // A clockwise (negative about +z) torque T: the force -T / R_bs1 on rho_z.
        f[s1] = -d.lumped.input_torque_nm / d.stages[0].geometry.sun_base_m;
        if let Some(phi) = rigid {
            if phi[c_out].abs() > 1e-12 {
                f[c_out] = -phi[s1] * f[s1] / phi[c_out];
            }
        }
        f
    }
}

fn set_mass(mass: &mut [f64], o: usize, b: &Body) {
    mass[o] = b.mass_kg;
    mass[o + 1] = b.mass_kg;
    mass[o + 2] = b.mass_kg;
    mass[o + 3] = b.i_over_rb2_kg;
    mass[o + 4] = b.i_over_rb2_kg;
    mass[o + 5] = b.j_over_rb2_kg;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coefficients on the fault's base `fm / Z` are the Fourier series of the stiffness
    /// the Newmark integrator steps through (`Contact::stiffness`, the dip evaluated in time):
    /// the FFT of `k(t) / k_mean` over one fault period `Z / fm`, for a faulty and a healthy
    /// contact of a stage with a sun fault, and a planet-fault contact off `m = 0`.
    #[test]
    fn fault_coefficients_are_the_series_of_the_stiffness_in_time() {
        use crate::gearbox::FaultMember;
        for (member, depth) in [(FaultMember::Sun, 0.4), (FaultMember::Planet, 0.7)] {
            let mut gb = crate::gearbox::preset("feki2017-case1").unwrap();
            gb.stage1.fault_member = member;
            gb.stage1.fault_planet = 2;
            gb.stage1.fault_depth = depth;
            gb.stage1.fault_width = 1.3;
            gb.stage1.fault_angle_deg = 23.0;
            let d = gb.validate().unwrap();
            let asm = Assembly::new(&d);
            let z = d.stages[0].fault.as_ref().unwrap().teeth;
            let faulty: Vec<&Contact> = asm.contacts.iter().filter(|c| c.fault.is_some()).collect();
            assert!(!faulty.is_empty());
            let healthy = asm
                .contacts
                .iter()
                .find(|c| c.stage == 0 && c.fault.is_none())
                .unwrap();
            let m = 1usize << 16;
            let fft = rustfft::FftPlanner::new().plan_fft_forward(m);
            for c in faulty.iter().copied().chain([healthy]) {
                // One fault period: Z mesh periods.
                let period = f64::from(z) / c.mesh_hz;
                let mut x: Vec<Complex64> = (0..m)
                    .map(|i| {
                        Complex64::new(c.stiffness(period * i as f64 / m as f64) / c.k_mean, 0.0)
                    })
                    .collect();
                fft.process(&mut x);
                let mut worst = 0.0f64;
                for n in -400i64..=400 {
                    let want = c.coefficient_on(z, n).unwrap();
                    let got = x[n.rem_euclid(m as i64) as usize] / m as f64;
                    worst = worst.max((got - want).norm());
                }
                eprintln!(
                    "{member:?} contact {:?}: worst {worst:.1e}",
                    (c.planet, c.kind)
                );
                // Measured about 1e-12 (the dip's aliasing at 2^16 samples a fault period).
                assert!(
                    worst < 1e-10,
                    "{member:?} contact {:?}: {worst:e}",
                    (c.planet, c.kind)
                );
            }
            // A faulty contact asked on another base has no answer.
            assert!(faulty[0].coefficient_on(z + 1, 0).is_none());
            // The factor's mean is 1 - depth d_0, d_0 = w / (2 Z) the dip train's mean.
            let f = faulty[0].fault.as_ref().unwrap();
            let f0 = f.factor_coefficient(0);
            assert!((f0.re - (1.0 - depth * 1.3 / (2.0 * f.teeth))).abs() < 1e-15 && f0.im == 0.0);
        }
    }
}
