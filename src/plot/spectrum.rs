//! A line-spectrum figure like the paper's Figs. 3-6: stems at the line frequencies, one colour
//! per stage, the strongest lines labelled by their orders `k,q,l` (`k,q,l,r` for a fault
//! line), linear or dB amplitude, and a second model overlaid as circles at its line tops.
//! Fault lines (`r != 0`, [`crate::gearbox::fault`]) carry a black triangle above their stem
//! ([`FAULT_MARK`]) and a legend entry.
//!
//! Each series is normalised to its own strongest line (the models' absolute scales differ:
//! the phenomenological amplitude is relative, the lumped one a force in N), so the figure
//! compares the shapes of the spectra. A line is drawn when its relative amplitude is at least
//! [`Scale::floor`]: `1e-3` on the linear scale, the dB floor (default -80 dB) on the dB
//! scale; lines below are left out (the lumped spectrum carries every line of the output
//! range down to the leakage floor).

use super::canvas::{
    legend_entry, stage_colour, title_block, with_backend, write_atomic, PlotError, Swatch,
};
use crate::spectrum::Line;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// The colour of the fault-line marks.
pub const FAULT_MARK: plotters::style::RGBColor = plotters::style::RGBColor(0, 0, 0);

/// How the series are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Stems from the baseline (the first model).
    Stem,
    /// Circles at the line tops (an overlaid model).
    Circle,
}

/// The amplitude axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Relative amplitude, 0 to 1.
    Linear,
    /// `20 log10` of the relative amplitude, from `floor` (negative) to 0 dB.
    Db {
        /// Lowest level drawn, dB.
        floor: f64,
    },
}

impl Scale {
    /// The smallest relative amplitude drawn.
    pub fn floor(&self) -> f64 {
        match self {
            Scale::Linear => 1e-3,
            Scale::Db { floor } => 10f64.powf(floor / 20.0),
        }
    }

    fn y(&self, rel: f64) -> f64 {
        match self {
            Scale::Linear => rel,
            Scale::Db { .. } => 20.0 * rel.log10(),
        }
    }
}

/// One model's lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name (the model).
    pub name: String,
    /// The lines.
    pub lines: Vec<Line>,
    /// How they are drawn.
    pub marker: Marker,
}

impl Series {
    /// The lines drawn, with their relative amplitudes (strongest first is not implied).
    pub fn visible(&self, scale: Scale) -> Vec<(&Line, f64)> {
        let max = self.lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        if max.is_nan() || max <= 0.0 || !max.is_finite() {
            return Vec::new();
        }
        self.lines
            .iter()
            .map(|l| (l, l.amplitude / max))
            .filter(|(l, r)| *r >= scale.floor() && l.freq_hz.is_finite() && l.freq_hz >= 0.0)
            .collect()
    }
}

/// A spectrum figure.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumFigure {
    /// Title (first line).
    pub title: String,
    /// Second line: the design (stages, groups).
    pub subtitle: String,
    /// The series; the first is labelled.
    pub series: Vec<Series>,
    /// Amplitude axis.
    pub scale: Scale,
    /// How many of the strongest lines of the first series carry a `k,q,l` label.
    pub labels: usize,
    /// The frequency axis, Hz (`None`: from 0 to just above the highest line). Lines outside
    /// are not drawn.
    pub window: Option<(f64, f64)>,
    /// Pixels.
    pub size: (u32, u32),
}

impl SpectrumFigure {
    /// Draws the figure to `path` (`.svg` or `.png`).
    pub fn render(&self, path: &Path) -> Result<(), PlotError> {
        let inside = |f: f64| self.window.is_none_or(|(lo, hi)| f >= lo && f <= hi);
        let freqs = || {
            self.series
                .iter()
                .flat_map(|s| s.visible(self.scale))
                .map(|(l, _)| l.freq_hz)
                .filter(|&f| inside(f))
        };
        let fmax = freqs().fold(0.0, f64::max);
        if freqs().next().is_none() || fmax.is_nan() || (self.window.is_none() && fmax <= 0.0) {
            return Err(PlotError::Empty(format!(
                "{}: no line to draw (every amplitude is zero or below the floor{})",
                path.display(),
                if self.window.is_some() {
                    ", or no line in the frequency window"
                } else {
                    ""
                }
            )));
        }
        let x = self.window.unwrap_or((0.0, fmax * 1.06));
        write_atomic(path, self.size, |backend| {
            with_backend!(backend, self.size, |root| self.draw(&root, x))
        })
    }

    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
        (xmin, xmax): (f64, f64),
    ) -> Result<(), String> {
        use plotters::prelude::*;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let inside = |f: f64| f >= xmin && f <= xmax;
        let (ylo, yhi, ydesc) = match self.scale {
            Scale::Linear => (0.0, 1.15, "relative amplitude"),
            Scale::Db { floor } => (floor, 8.0, "relative amplitude, dB"),
        };
        let (top, body) = root.split_vertically(58);
        title_block(&top, &self.title, &self.subtitle).map_err(e)?;
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(xmin..xmax, ylo..yhi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_max_light_lines(1)
            .x_desc("frequency, Hz")
            .y_desc(ydesc)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        let base = ylo;
        for s in &self.series {
            for (l, rel) in s.visible(self.scale) {
                if !inside(l.freq_hz) {
                    continue;
                }
                let c = stage_colour(l.stage);
                let y = self.scale.y(rel);
                match s.marker {
                    Marker::Stem => {
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(l.freq_hz, base), (l.freq_hz, y)],
                                c.stroke_width(2),
                            )))
                            .map_err(e)?;
                        if l.r != 0 {
                            chart
                                .draw_series(std::iter::once(TriangleMarker::new(
                                    (l.freq_hz, y),
                                    4,
                                    FAULT_MARK.filled(),
                                )))
                                .map_err(e)?;
                        }
                    }
                    Marker::Circle => {
                        chart
                            .draw_series(std::iter::once(Circle::new(
                                (l.freq_hz, y),
                                4,
                                c.stroke_width(1),
                            )))
                            .map_err(e)?;
                    }
                }
            }
        }
        // Labels: the strongest lines of the first series, skipping crowded ones.
        if let Some(first) = self.series.first() {
            let mut lines = first.visible(self.scale);
            lines.retain(|(l, _)| inside(l.freq_hz));
            lines.sort_by(|a, b| b.1.total_cmp(&a.1));
            let mut placed: Vec<f64> = Vec::new();
            let style = ("sans-serif", 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            for (l, rel) in lines {
                if placed.len() >= self.labels {
                    break;
                }
                if placed
                    .iter()
                    .any(|&f| (f - l.freq_hz).abs() < 0.035 * (xmax - xmin))
                {
                    continue;
                }
                placed.push(l.freq_hz);
                let dy = (yhi - ylo) * 0.012;
                let label = if l.r == 0 {
                    format!("{},{},{}", l.k, l.q, l.l)
                } else {
                    format!("{},{},{},{}", l.k, l.q, l.l, l.r)
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        label,
                        (l.freq_hz, self.scale.y(rel) + dy),
                        style.clone(),
                    )))
                    .map_err(e)?;
            }
        }
        // Legend: per (series, stage) present, top right: a filled square for stems, a
        // circle for circles.
        let mut entries = Vec::new();
        for s in &self.series {
            let mut stages: Vec<u8> = s.visible(self.scale).iter().map(|(l, _)| l.stage).collect();
            stages.sort_unstable();
            stages.dedup();
            for st in stages {
                let how = match s.marker {
                    Marker::Stem => "stems",
                    Marker::Circle => "circles",
                };
                entries.push((
                    stage_colour(st),
                    s.marker,
                    format!("stage {st}, {} ({how})", s.name),
                ));
            }
        }
        let (w, _) = root.dim_in_pixel();
        let x0 = w as i32 - 330;
        for (i, (c, marker, text)) in entries.iter().enumerate() {
            let y = 80 + 20 * i as i32;
            let swatch = match marker {
                Marker::Stem => Swatch::Square,
                Marker::Circle => Swatch::Circle,
            };
            legend_entry(root, (x0, y), *c, swatch, text)?;
        }
        let faults = self
            .series
            .iter()
            .filter(|s| s.marker == Marker::Stem)
            .flat_map(|s| s.visible(self.scale))
            .any(|(l, _)| l.r != 0 && inside(l.freq_hz));
        if faults {
            let y = 80 + 20 * entries.len() as i32;
            legend_entry(
                root,
                (x0, y),
                FAULT_MARK,
                Swatch::Triangle,
                "fault lines (r != 0): k fm + q fc + l fm' + r f_fault",
            )?;
        }
        Ok(())
    }
}

/// Whether `line` is one of stage `stage`'s own lines of mesh harmonic `k`, as
/// `gearsweep plot spectrum --stage S` draws them: the stage's lines `(k, q, l, r)` of that
/// harmonic, i.e. `k fm_S + q fc_S` and, on stage 1 of two, its stage-2 modulation
/// sidebands `l` and its own fault orders `r`. Stage 2 of the lumped model also carries
/// stage 1's mesh orders (`l != 0`) and, when stage 2 has no sun or planet fault of its own
/// (`own_fault` false), stage 1's fault orders (`r != 0`) through the shaft
/// ([`crate::spectrum::LineList::lumped`]); those sit near stage 1's lines, not in stage 2's
/// cluster, and are left out.
pub fn own_line(line: &Line, stage: u8, k: i32, own_fault: bool) -> bool {
    line.stage == stage
        && line.k == k
        && (stage == 1 || (line.l == 0 && (line.r == 0 || own_fault)))
}
