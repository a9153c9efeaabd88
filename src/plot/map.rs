//! A sweep map: one value per cell of a grid of two swept parameters, as a heatmap (viridis),
//! with the planetary-set groups A/B/C/D marked: a thick boundary wherever neighbouring cells
//! differ in group (cells without jobs draw no boundary), and the group letter in every cell
//! large enough to hold it. Cells without data (no job, or only failed jobs) are grey.

use super::canvas::{render_to, round_ticks, tick_label, title_block, viridis, Draw, PlotError};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A heatmap over a grid of `x_ticks.len() x y_ticks.len()` cells.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFigure {
    /// Title.
    pub title: String,
    /// Second line (line, model, aggregation).
    pub subtitle: String,
    /// Horizontal axis name.
    pub x_label: String,
    /// Vertical axis name.
    pub y_label: String,
    /// Column labels, left to right.
    pub x_ticks: Vec<String>,
    /// Row labels, bottom to top.
    pub y_ticks: Vec<String>,
    /// Cell values, row by row from the bottom: `values[j * nx + i]`.
    pub values: Vec<Option<f64>>,
    /// Cell groups (e.g. `"A"`, or `"A/B"` for two stages), same layout.
    pub groups: Vec<Option<String>>,
    /// Name of the value (colour bar).
    pub value_label: String,
    /// Pixels.
    pub size: (u32, u32),
}

/// Layout of the cells in pixels.
struct Grid {
    left: i32,
    top: i32,
    cw: f64,
    ch: f64,

    ny: usize,
}

impl Grid {
    /// Pixel rectangle of cell `(i, j)` (`j` from the bottom).
    fn cell(&self, i: usize, j: usize) -> ((i32, i32), (i32, i32)) {
        let x0 = self.left + (i as f64 * self.cw).round() as i32;
        let x1 = self.left + ((i + 1) as f64 * self.cw).round() as i32;
        let row = self.ny - 1 - j;
        let y0 = self.top + (row as f64 * self.ch).round() as i32;
        let y1 = self.top + ((row + 1) as f64 * self.ch).round() as i32;
        ((x0, y0), (x1, y1))
    }
}

impl MapFigure {
    /// Draws the map to `path` (`.svg` or `.png`).
    pub fn render(&self, path: &Path) -> Result<(), PlotError> {
        let (nx, ny) = (self.x_ticks.len(), self.y_ticks.len());
        let empty =
            if nx == 0 || ny == 0 || self.values.len() != nx * ny || self.groups.len() != nx * ny {
                Some("the map has no cells".to_string())
            } else if self.values.iter().all(|v| v.is_none()) {
                Some("no cell of the map has a value (no finished job has the line)".to_string())
            } else {
                None
            };
        render_to(self, path, empty)
    }
}

impl Draw for MapFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        use plotters::prelude::*;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (w, h) = root.dim_in_pixel();
        let (w, h) = (w as i32, h as i32);
        title_block(root, &self.title, &self.subtitle).map_err(e)?;
        let (nx, ny) = (self.x_ticks.len(), self.y_ticks.len());
        let ylab_w = self.y_ticks.iter().map(|t| t.len()).max().unwrap_or(1) as i32 * 7 + 16;
        let left = 36 + ylab_w;
        let (top, bottom, right) = (70, 80, 150);
        let g = Grid {
            left,
            top,
            cw: (w - left - right).max(nx as i32) as f64 / nx as f64,
            ch: (h - top - bottom).max(ny as i32) as f64 / ny as f64,

            ny,
        };
        let finite: Vec<f64> = self.values.iter().flatten().copied().collect();
        let mut lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let mut hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi - lo <= 1e-12 * hi.abs().max(1e-300) {
            // One value everywhere: a range around it (0 to 1 for zero, e.g. a cancelled line).
            if hi == 0.0 {
                hi = 1.0;
            } else {
                lo -= 0.05 * hi.abs();
                hi += 0.05 * hi.abs();
            }
        }
        let t = |v: f64| (v - lo) / (hi - lo);
        let grey = RGBColor(200, 200, 200);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let fill = match self.values[k] {
                    Some(v) => viridis(t(v)),
                    None => grey,
                };
                root.draw(&Rectangle::new(
                    {
                        let (a, b) = g.cell(i, j);
                        [a, b]
                    },
                    fill.filled(),
                ))
                .map_err(e)?;
            }
        }
        // Group letters where they fit, in black or white by the cell's brightness.
        if g.cw >= 18.0 && g.ch >= 16.0 {
            for j in 0..ny {
                for i in 0..nx {
                    let k = j * nx + i;
                    let Some(group) = &self.groups[k] else {
                        continue;
                    };
                    if (group.len() as f64) * 8.0 > g.cw {
                        continue;
                    }
                    let light = match self.values[k] {
                        Some(v) => {
                            let c = viridis(t(v));
                            0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64 > 140.0
                        }
                        None => true,
                    };
                    let colour = if light { BLACK } else { WHITE };
                    let ((x0, y0), (x1, y1)) = g.cell(i, j);
                    root.draw(&Text::new(
                        group.clone(),
                        ((x0 + x1) / 2, (y0 + y1) / 2),
                        ("sans-serif", 14)
                            .into_font()
                            .color(&colour)
                            .pos(Pos::new(HPos::Center, VPos::Center)),
                    ))
                    .map_err(e)?;
                }
            }
        }
        // Region boundaries between cells of different groups.
        let edge = BLACK.stroke_width(3);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let ((x0, y0), (x1, _)) = g.cell(i, j);
                let (_, (_, y1)) = g.cell(i, j);
                let differ =
                    |a: &Option<String>, b: &Option<String>| a.is_some() && b.is_some() && a != b;
                if i + 1 < nx && differ(&self.groups[k], &self.groups[k + 1]) {
                    root.draw(&PathElement::new(vec![(x1, y0), (x1, y1)], edge))
                        .map_err(e)?;
                }
                if j + 1 < ny && differ(&self.groups[k], &self.groups[k + nx]) {
                    root.draw(&PathElement::new(vec![(x0, y0), (x1, y0)], edge))
                        .map_err(e)?;
                }
            }
        }
        // Frame, ticks and axis names.
        let ((fx0, _), _) = g.cell(0, ny - 1);
        let (_, (fx1, fy1)) = g.cell(nx - 1, 0);
        root.draw(&Rectangle::new(
            [(fx0, top), (fx1, fy1)],
            BLACK.stroke_width(1),
        ))
        .map_err(e)?;
        let tick = ("sans-serif", 12).into_font().color(&BLACK);
        let every_x = (nx as f64 * 60.0 / (fx1 - fx0).max(1) as f64)
            .ceil()
            .max(1.0) as usize;
        for (i, label) in self.x_ticks.iter().enumerate() {
            if i % every_x != 0 {
                continue;
            }
            let ((x0, _), (x1, _)) = g.cell(i, 0);
            root.draw(&Text::new(
                label.clone(),
                ((x0 + x1) / 2, fy1 + 6),
                tick.clone().pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(e)?;
        }
        let every_y = (ny as f64 * 18.0 / (fy1 - top).max(1) as f64)
            .ceil()
            .max(1.0) as usize;
        for (j, label) in self.y_ticks.iter().enumerate() {
            if j % every_y != 0 {
                continue;
            }
            let ((_, y0), (_, y1)) = g.cell(0, j);
            root.draw(&Text::new(
                label.clone(),
                (fx0 - 6, (y0 + y1) / 2),
                tick.clone().pos(Pos::new(HPos::Right, VPos::Center)),
            ))
            .map_err(e)?;
        }
        let axis = ("sans-serif", 15).into_font().color(&BLACK);
        root.draw(&Text::new(
            self.x_label.clone(),
            ((fx0 + fx1) / 2, fy1 + 30),
            axis.clone().pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(e)?;
        root.draw(&Text::new(
            self.y_label.clone(),
            (14, (top + fy1) / 2),
            axis.clone()
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(e)?;
        // Colour bar.
        let (bx0, bx1) = (fx1 + 24, fx1 + 44);
        let steps = 64;
        for s in 0..steps {
            let y0 = fy1 - ((s + 1) as f64 * (fy1 - top) as f64 / steps as f64).round() as i32;
            let y1 = fy1 - (s as f64 * (fy1 - top) as f64 / steps as f64).round() as i32;
            let c = viridis((s as f64 + 0.5) / steps as f64);
            root.draw(&Rectangle::new([(bx0, y0), (bx1, y1)], c.filled()))
                .map_err(e)?;
        }
        // Ticks at round values (1-2-5 steps) within the bar's range.
        let (ticks, step) = round_ticks(lo, hi);
        for v in ticks {
            let y = fy1 - (t(v) * (fy1 - top) as f64).round() as i32;
            root.draw(&Text::new(
                tick_label(v, step),
                (bx1 + 5, y),
                tick.clone().pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(e)?;
        }
        root.draw(&Text::new(
            self.value_label.clone(),
            (w - 12, (top + fy1) / 2),
            ("sans-serif", 13)
                .into_font()
                .color(&BLACK)
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(e)?;
        Ok(())
    }
}
