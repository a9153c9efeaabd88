//! Mass, bearing and mesh matrices of the lumped-parameter model (paper eqs. 2-14,
//! physics.md section 4).
//!
//! ## Coordinates
//! Per stage: carrier, ring, sun, then the planets (paper eq. 4), 6 DOF each,
//! `(u, v, w, rho_x, rho_y, rho_z)`: translations along the carrier-frame axes and rotations
//! as base-circle displacements `rho = R_b * angle` (the carrier's `R_b` is the radius of the
//! planet centres). Planet `n` sits at `psi_n` (counter-clockwise); the carrier turns clockwise
//! seen from `+z`, so planet `n` trails planet 1 by `psi_n` and passes the sensor
//! `psi_n Tc / 2 pi` later (as in the phenomenological model).
//!
//! ## Meshes
//! Each mesh is a spring along its contact normal `n` (rank one per contact point):
//! sun-planet `n = cos(beta_b) e_t(psi - alpha) + sin(beta_b) e_z`, ring-planet
//! `n = cos(beta_b) e_t(psi + alpha) - sin(beta_b) e_z` (right-hand sun; the opposite axial
//! components cancel on a planet), with `e_t(phi) = (-sin phi, cos phi, 0)`: the transverse
//! lines of action of Lin & Parker (1999). The deflection is `V_a . q_a - V_b . q_b` with
//! `V_j = [n ; (P - O_j) x n / R_bj]`.
//!
//! Contact points: the pitch point of the mesh on the line of action, at two axial stations
//! `z = +-b/4` of the face width `b`, each carrying half the mesh stiffness (the two-point
//! reduction of the contact line spread over the face). A single point on the line of centres
//! at mid-face would leave each planet's tilt about its own radial axis uncoupled and create
//! false degenerate modes. With `w+-` the two points' vectors,
//! `(k/2)(w+ w+^T + w- w-^T) = k (w w^T + t t^T)`, `w = (w+ + w-)/2` (the mean contact),
//! `t = (w+ - w-)/2` (the face twist). The time-varying stiffness `k(t)` acts on `w`; the
//! face-twist term keeps the mean stiffness (the contact-length variation is taken to change the
//! mesh's normal stiffness, not its twist stiffness), so each mesh is one rank-one varying term
//! and the mean stiffness is exactly that of the two-point contact. Only ratios of lengths enter (`rho` units): `|P - O| / R_b =
//! 1 / cos(alpha)` at the pitch point, and `b / R_b = 2 (b / m_n) cos(beta) / (Z cos(alpha))`
//! with `b / m_n = pi eps_beta / sin(beta)` from the overlap ratio (10 for spur gears).
//!
//! ## Supports and coupling
//! Carrier, ring and sun: bearings to ground, `diag(k_r, k_r, k_a, k_tilt, k_tilt, k_torsion)`
//! (paper eq. 8). Planets: translations to the carrier pin (`k_r`, `k_a` on the planet minus
//! the pin's motion `u_c + rho_c x e_r(psi)`), rotations `diag(k_tilt, k_tilt, k_torsion)` to
//! the frame (paper eq. 8). Stages: `K_c = diag(0, 0, K_a, 0, 0, K_t)` between carrier 1 and
//! sun 2 acting on `w` and `rho_z` as in the paper's eq. 10 (both in base-circle units).
//!
//! ## Loads
//! `input_force_n` on `rho_z` of sun 1 (`T = C / r`, paper eq. 14) and the reaction on
//! `rho_z` of the last carrier that leaves no load on the drivetrain's rigid-body rotation.
//! That reaction needs the rigid-body mode, so [`Assembly::new`] leaves the load at zero and
//! [`super::System`] applies it from the one eigen decomposition of the job (this module does
//! not depend on `lumped::modes`).

// Dense numerical kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::gearbox::{Body, Design, StageDesign};
use crate::mesh::{HelicalMesh, MeshStiffness};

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
}

impl Contact {
    /// Stiffness at time `t`, N/m.
    pub fn stiffness(&self, t: f64) -> f64 {
        self.k_mean * self.waveform.eval(self.mesh_hz * t - self.lag)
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

/// Face width over normal module.
fn face_over_module(s: &StageDesign) -> f64 {
    if s.helix_rad > 1e-9 && s.overlap_ratio > 0.0 {
        std::f64::consts::PI * s.overlap_ratio / s.helix_rad.sin()
    } else {
        10.0
    }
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
            let alpha = s.pressure_rad;
            let beta = s.helix_rad;
            let (cb, sb) = (beta.cos(), beta.sin());
            let arm = 1.0 / alpha.cos();
            let bm = face_over_module(s);
            let half_face = |z: u32| 0.25 * 2.0 * bm * cb / (f64::from(z) * alpha.cos());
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
                // Meshes: sun-planet (a = sun) and ring-planet (a = ring).
                let gamma_ring = f64::from(s.ring_teeth) * s.spacing_deg[p] / 360.0;
                let gamma_sun = -f64::from(s.sun_teeth) * s.spacing_deg[p] / 360.0;
                for (kind, oa, za, t, axial, k_mean, lag) in [
                    (
                        MeshKind::Sun,
                        os,
                        s.sun_teeth,
                        e_t(psi - alpha),
                        sb,
                        s.sun_mesh_stiffness,
                        gamma_sun - s.sun_ring_phase,
                    ),
                    (
                        MeshKind::Ring,
                        or,
                        s.ring_teeth,
                        e_t(psi + alpha),
                        -sb,
                        s.ring_mesh_stiffness,
                        gamma_ring,
                    ),
                ] {
                    let nrm = add(scale(t, cb), [0.0, 0.0, axial]);
                    // Pitch point relative to each centre, over that gear's base radius.
                    let ra = scale(er, arm);
                    let rp = match kind {
                        MeshKind::Sun => scale(er, -arm),
                        MeshKind::Ring => scale(er, arm),
                    };
                    let side_vector = |side: f64| {
                        let mom_a = cross(add(ra, [0.0, 0.0, side * half_face(za)]), nrm);
                        let mom_p =
                            cross(add(rp, [0.0, 0.0, side * half_face(s.planet_teeth)]), nrm);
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
                    });
                }
            }
        }
        if d.stages.len() == 2 {
            let c1 = body_of(0, BodyKind::Carrier);
            let s2 = body_of(1, BodyKind::Sun);
            for (dof, kc) in [
                (2usize, d.coupling.axial_stiffness),
                (5, d.coupling.torsional_stiffness),
            ] {
                let (i, j) = (c1 + dof, s2 + dof);
                k[i * n + i] += kc;
                k[j * n + j] += kc;
                k[i * n + j] -= kc;
                k[j * n + i] -= kc;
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

    /// Input force on sun 1 and the reaction on the last carrier that balances it on the
    /// rigid-body mode `rigid` (mass-normalised; `None` when the supports leave none: no
    /// reaction).
    pub(crate) fn balanced_load(&self, d: &Design, rigid: Option<&[f64]>) -> Vec<f64> {
        let mut f = vec![0.0; self.n];
        let s1 = self.offset(0, BodyKind::Sun).expect("sun 1") + 5;
        let last = d.stages.len() - 1;
        let c_out = self.offset(last, BodyKind::Carrier).expect("carrier") + 5;
        f[s1] = d.lumped.input_force_n;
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
