//! Figures of design-space statistics: Sobol' index bars with their intervals
//! ([`SensitivityFigure`]) and box plots of a line's distribution per group of jobs
//! ([`DistFigure`]).

use super::canvas::{legend_entry, render_to, titled_page, Draw, PlotError, Swatch};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::RGBColor;
use std::path::Path;

/// Colour of first-order indices.
const S1_COLOUR: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
/// Colour of total indices.
const ST_COLOUR: RGBColor = RGBColor(0xff, 0x7f, 0x0e);

/// One parameter's bars.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexBars {
    /// Parameter path.
    pub param: String,
    /// First-order index and its 95% half-width.
    pub s1: (f64, f64),
    /// Total index and its 95% half-width.
    pub st: (f64, f64),
}

/// Bars of `S1` and `ST` per parameter with their 95% intervals as whiskers.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityFigure {
    /// Title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// The parameters, left to right.
    pub bars: Vec<IndexBars>,
    /// Pixels.
    pub size: (u32, u32),
}

/// One box: the 5th, 25th, 50th, 75th and 95th percentiles and the mean.
#[derive(Debug, Clone, PartialEq)]
pub struct DistBox {
    /// Label under the box (`group = A`, `stage1_ring_teeth = 150`).
    pub label: String,
    /// Jobs in the box.
    pub count: usize,
    /// `[p5, p25, p50, p75, p95]`.
    pub percentiles: [f64; 5],
    /// Mean (a dot).
    pub mean: f64,
}

/// Box plots: boxes from p25 to p75 with the median, whiskers from p5 to p95, the mean as a
/// dot.
#[derive(Debug, Clone, PartialEq)]
pub struct DistFigure {
    /// Title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// Value axis name.
    pub value_label: String,
    /// The boxes, left to right.
    pub boxes: Vec<DistBox>,
    /// Pixels.
    pub size: (u32, u32),
}

/// The value range of a chart holding `values`, with some room.
fn range(values: impl Iterator<Item = f64>, include: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = include
        .iter()
        .copied()
        .chain(values.filter(|v| v.is_finite()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * hi.abs().max(1e-300) {
        let d = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        lo -= d;
        hi += d;
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Category labels centred under `n` slots of width 1 from x = 0, drawn on the root.
fn category_labels<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    at: impl Fn(f64) -> (i32, i32),
    labels: &[String],
) -> Result<(), plotters::prelude::DrawingAreaErrorKind<DB::ErrorType>> {
    use plotters::prelude::*;
    let style = ("sans-serif", 14)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (i, text) in labels.iter().enumerate() {
        let (x, y) = at(i as f64 + 0.5);
        root.draw(&Text::new(text.clone(), (x, y + 8), style.clone()))?;
    }
    Ok(())
}

/// A chart of `n` categories (slots of width 1 from x = 0, labelled by [`category_labels`])
/// over `y`, its mesh drawn.
fn category_chart<'a, DB: plotters::prelude::DrawingBackend>(
    body: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    n: usize,
    (ylo, yhi): (f64, f64),
    y_desc: &str,
    y_label_width: u32,
) -> Result<
    plotters::prelude::ChartContext<
        'a,
        DB,
        plotters::prelude::Cartesian2d<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::types::RangedCoordf64,
        >,
    >,
    String,
> {
    use plotters::prelude::*;
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(body)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(y_label_width)
        .build_cartesian_2d(0.0..n as f64, ylo..yhi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

impl SensitivityFigure {
    /// Draws the figure to `path` (`.svg` or `.png`).
    pub fn render(&self, path: &Path) -> Result<(), PlotError> {
        let empty = self
            .bars
            .is_empty()
            .then(|| "no parameter to draw".to_string());
        render_to(self, path, empty)
    }
}

impl Draw for SensitivityFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        use plotters::prelude::*;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let body = titled_page(root, &self.title, &self.subtitle)?;
        let n = self.bars.len();
        let ends = self.bars.iter().flat_map(|b| {
            [
                b.s1.0 - b.s1.1,
                b.s1.0 + b.s1.1,
                b.st.0 - b.st.1,
                b.st.0 + b.st.1,
            ]
        });
        let (ylo, yhi) = range(ends, &[0.0, 1.0]);
        let mut chart = category_chart(&body, n, (ylo, yhi), "Sobol' index", 64)?;
        let whisker = |x: f64, (v, c): (f64, f64)| {
            let w = 0.04;
            vec![
                PathElement::new(vec![(x, v - c), (x, v + c)], BLACK.stroke_width(1)),
                PathElement::new(vec![(x - w, v - c), (x + w, v - c)], BLACK.stroke_width(1)),
                PathElement::new(vec![(x - w, v + c), (x + w, v + c)], BLACK.stroke_width(1)),
            ]
        };
        for (i, b) in self.bars.iter().enumerate() {
            let x = i as f64;
            for (x0, v, colour) in [(x + 0.14, b.s1, S1_COLOUR), (x + 0.52, b.st, ST_COLOUR)] {
                // An undefined index (NaN) draws no bar; an undefined interval no whisker.
                if v.0.is_nan() {
                    continue;
                }
                let v = (v.0, if v.1.is_nan() { 0.0 } else { v.1 });
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, 0.0), (x0 + 0.34, v.0)],
                        colour.filled(),
                    )))
                    .map_err(e)?;
                chart.draw_series(whisker(x0 + 0.17, v)).map_err(e)?;
            }
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 0.0), (n as f64, 0.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(e)?;
        let labels: Vec<String> = self.bars.iter().map(|b| b.param.clone()).collect();
        let at = |x: f64| chart.backend_coord(&(x, ylo));
        category_labels(root, at, &labels).map_err(e)?;
        // Legend, top right.
        let (w, _) = root.dim_in_pixel();
        let x0 = w as i32 - 330;
        for (i, (c, text)) in [
            (S1_COLOUR, "first order S1 (95% interval)"),
            (ST_COLOUR, "total ST (95% interval)"),
        ]
        .into_iter()
        .enumerate()
        {
            legend_entry(root, (x0, 80 + 20 * i as i32), c, Swatch::Square, text)?;
        }
        Ok(())
    }
}

impl DistFigure {
    /// Draws the figure to `path` (`.svg` or `.png`).
    pub fn render(&self, path: &Path) -> Result<(), PlotError> {
        let empty = self
            .boxes
            .is_empty()
            .then(|| "no ok job has values to draw".to_string());
        render_to(self, path, empty)
    }
}

impl Draw for DistFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        use plotters::prelude::*;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let body = titled_page(root, &self.title, &self.subtitle)?;
        let n = self.boxes.len();
        let (ylo, yhi) = range(
            self.boxes
                .iter()
                .flat_map(|b| b.percentiles.into_iter().chain([b.mean])),
            &[],
        );
        let mut chart = category_chart(&body, n, (ylo, yhi), &self.value_label, 80)?;
        let colour = S1_COLOUR;
        for (i, b) in self.boxes.iter().enumerate() {
            let (x, [p5, p25, p50, p75, p95]) = (i as f64 + 0.5, b.percentiles);
            let (hw, cap) = (0.22, 0.1);
            let stroke = BLACK.stroke_width(1);
            chart
                .draw_series([
                    Rectangle::new([(x - hw, p25), (x + hw, p75)], colour.mix(0.35).filled()),
                    Rectangle::new([(x - hw, p25), (x + hw, p75)], colour.stroke_width(2)),
                ])
                .map_err(e)?;
            chart
                .draw_series([
                    PathElement::new(vec![(x - hw, p50), (x + hw, p50)], BLACK.stroke_width(2)),
                    PathElement::new(vec![(x, p75), (x, p95)], stroke),
                    PathElement::new(vec![(x, p25), (x, p5)], stroke),
                    PathElement::new(vec![(x - cap, p95), (x + cap, p95)], stroke),
                    PathElement::new(vec![(x - cap, p5), (x + cap, p5)], stroke),
                ])
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, b.mean),
                    4,
                    ST_COLOUR.filled(),
                )))
                .map_err(e)?;
        }
        let labels: Vec<String> = self
            .boxes
            .iter()
            .map(|b| format!("{} ({})", b.label, b.count))
            .collect();
        let at = |x: f64| chart.backend_coord(&(x, ylo));
        category_labels(root, at, &labels).map_err(e)?;
        Ok(())
    }
}
