//! What is suspicious about a valid design, one sentence each ([`design_warnings`]): the
//! commands print them on stderr (`spectrum`, `signal`, `modes`, `plot spectrum`, `classify`
//! of a gearbox, and `plan` and `run` for a sweep's base design), nothing refuses them.
//!
//! - A mesh frequency above [`MAX_MESH_HZ`] (20 kHz, the top of the audible band and beyond
//!   any accelerometer of a gearbox survey): most often an rpm typed as Hz
//!   (`input_speed_hz = 1500` for 1500 rpm = 25 Hz).
//! - Bodies made for other gears: a stage whose carrier, ring, sun or planet has the mass and
//!   inertias of a preset's body (a file that `extends` a preset, a spec's `[gearbox]` table,
//!   `--set`) while its tooth counts, module or face width differ from that preset stage's,
//!   under `bodies = "as-given"`. The lumped model then uses the preset's masses (2500 kg for
//!   the case-1 carrier) for gears of another size; `stageS.bodies = "from-geometry"` sizes
//!   them from the geometry ([`super::bodies`]). A design whose bodies are those of a preset
//!   stage with the same geometry (case 2's stage 1 with case 1's bodies: Table 2 gives one set
//!   for both) is not warned about.

use super::design::{Design, StageDesign};
use super::invalid::fmt_value;
use super::model::{Body, BodyName, BodySource};
use super::presets::{preset, PRESET_NAMES};

/// Mesh frequencies above this warn, Hz.
pub const MAX_MESH_HZ: f64 = 20_000.0;

/// The warnings of a valid design (module docs), each naming its stage.
pub fn design_warnings(d: &Design) -> Vec<String> {
    let mut out = Vec::new();
    for s in &d.stages {
        if s.mesh_hz > MAX_MESH_HZ {
            out.push(format!(
                "stage {}: the mesh frequency {:.1} kHz is above {:.0} kHz (input_speed_hz = {}): \
                 is the input speed an rpm? {} rpm is input_speed_hz = {}",
                s.index,
                s.mesh_hz / 1e3,
                MAX_MESH_HZ / 1e3,
                fmt_value(d.input_speed_hz),
                fmt_value(d.input_speed_hz),
                fmt_value(d.input_speed_hz / 60.0)
            ));
        }
        if let Some(w) = borrowed_bodies(s) {
            out.push(w);
        }
    }
    out
}

/// Mass and inertias of a body (what `bodies = "from-geometry"` replaces).
fn inertia(b: &Body) -> [f64; 3] {
    [b.mass_kg, b.i_over_rb2_kg, b.j_over_rb2_kg]
}

/// What a stage's bodies are sized by: tooth counts `Zs`, `Zp`, `Zr`, module and face width,
/// m.
type Sizing = (u32, u32, u32, f64, f64);

/// The sizing of a stage.
fn sizing(s: &StageDesign) -> Sizing {
    (
        s.sun_teeth,
        s.planet_teeth,
        s.ring_teeth,
        s.geometry.normal_module_m,
        s.geometry.face_width_m,
    )
}

fn bodies(s: &StageDesign) -> [Body; 4] {
    [s.carrier, s.ring, s.sun, s.planet]
}

/// The warning of a stage whose bodies are a preset stage's while its geometry is not.
fn borrowed_bodies(s: &StageDesign) -> Option<String> {
    if s.body_source != BodySource::AsGiven {
        return None;
    }
    let mut kept: Option<(&str, Vec<usize>, Sizing)> = None;
    for name in PRESET_NAMES {
        let Some(Ok(p)) = preset(name).map(|g| g.validate()) else {
            continue;
        };
        let Some(ps) = p.stages.get(usize::from(s.index) - 1) else {
            continue;
        };
        let same: Vec<usize> = (0..4)
            .filter(|&b| inertia(&bodies(s)[b]) == inertia(&bodies(ps)[b]))
            .collect();
        if same.is_empty() {
            continue;
        }
        if sizing(ps) == sizing(s) {
            // The bodies are that preset's, for the very same gears.
            return None;
        }
        kept.get_or_insert((name, same, sizing(ps)));
    }
    let (name, same, (zs, zp, zr, m, b)) = kept?;
    let list: Vec<String> = same
        .iter()
        .map(|&i| {
            format!(
                "{} {} kg",
                BodyName::NAMES[i],
                fmt_value(bodies(s)[i].mass_kg)
            )
        })
        .collect();
    let g = &s.geometry;
    Some(format!(
        "stage {}: the lumped model's {} are preset {name}'s, sized for {zs}/{zp}/{zr} teeth, \
         module {:.2} mm, face width {:.1} mm, but this stage has {}/{}/{} teeth, module {:.2} mm, \
         face width {:.1} mm; set stage{}.bodies = \"{}\" to size them from the geometry (or \
         give stage{}.BODY.mass_kg and the inertias)",
        s.index,
        list.join(", "),
        m * 1e3,
        b * 1e3,
        s.sun_teeth,
        s.planet_teeth,
        s.ring_teeth,
        g.normal_module_m * 1e3,
        g.face_width_m * 1e3,
        s.index,
        BodySource::FromGeometry.as_str(),
        s.index
    ))
}
