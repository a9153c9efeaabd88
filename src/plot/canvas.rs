//! What every figure shares: the error and file formats, the embedded font, colours, atomic
//! writes, the drawing backends, titles and legend entries.

use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// A figure that could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlotError {
    /// The output file name does not end in `.svg` or `.png`.
    #[error("{path}: the figure's file name must end in .svg or .png")]
    Extension {
        /// The output path.
        path: String,
    },
    /// The output path has no file name.
    #[error("{path}: not a file name")]
    NotAFile {
        /// The output path.
        path: String,
    },
    /// The output path's directory does not exist.
    #[error("{path}: directory {dir} does not exist")]
    NoDirectory {
        /// The output path.
        path: String,
        /// Its directory.
        dir: String,
    },
    /// The figure size is outside 200..10000 x 150..10000 pixels.
    #[error("{width}x{height}: width 200..10000 and height 150..10000 pixels")]
    Size {
        /// Width asked for, pixels.
        width: u32,
        /// Height asked for, pixels.
        height: u32,
    },
    /// Drawing or writing failed.
    #[error("{path}: cannot write the figure: {message}")]
    Write {
        /// The figure.
        path: String,
        /// What failed.
        message: String,
    },
    /// Nothing to draw.
    #[error("{0}")]
    Empty(String),
}

/// The image format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl Format {
    /// The format named by a path's extension (`.svg` or `.png`, any case).
    pub fn of(path: &Path) -> Result<Format, PlotError> {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::Extension {
                path: path.display().to_string(),
            }),
        }
    }
}

/// Registers the embedded font as plotters' `sans-serif` family (once per process).
pub(crate) fn fonts() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The bytes are a valid TrueType font shipped with the source; registration of
        // valid bytes cannot fail.
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            DEJAVU_SANS,
        );
    });
}

/// Colour of a stage's lines (1-based), the same in every figure.
pub(crate) fn stage_colour(stage: u8) -> RGBColor {
    match stage {
        1 => RGBColor(0x1f, 0x77, 0xb4),
        2 => RGBColor(0xd6, 0x27, 0x28),
        _ => RGBColor(0x2c, 0xa0, 0x2c),
    }
}

/// The viridis colour map at `t` in `[0, 1]` (9 anchors, linear between them).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Draws with `draw` into a temporary file next to `path`, then renames it into place.
pub(crate) fn write_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl Fn(Backend<'_>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    if size.0 < 200 || size.1 < 150 || size.0 > 10_000 || size.1 > 10_000 {
        return Err(PlotError::Size {
            width: size.0,
            height: size.1,
        });
    }
    let name = path.file_name().ok_or_else(|| PlotError::NotAFile {
        path: path.display().to_string(),
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(PlotError::NoDirectory {
            path: path.display().to_string(),
            dir: dir.display().to_string(),
        });
    }
    let ext = if format == Format::Svg { "svg" } else { "png" };
    let tmp = dir.join(format!(
        ".{}.{}.tmp.{ext}",
        name.to_string_lossy(),
        std::process::id()
    ));
    fonts();
    let fail = |message: String| PlotError::Write {
        path: path.display().to_string(),
        message,
    };
    let result = match format {
        Format::Svg => draw(Backend::Svg(&tmp)),
        Format::Png => draw(Backend::Png(&tmp)),
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e.to_string())
    })
}

/// A figure plotters draws on any backend ([`render_to`]).
pub(crate) trait Draw {
    /// Pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String>;
}

/// Draws `fig` to `path` (atomically, [`write_atomic`]), or fails with `empty` (why there is
/// nothing to draw) without touching the file.
pub(crate) fn render_to<F: Draw>(
    fig: &F,
    path: &Path,
    empty: Option<String>,
) -> Result<(), PlotError> {
    if let Some(why) = empty {
        return Err(PlotError::Empty(format!("{}: {why}", path.display())));
    }
    let size = fig.size();
    write_atomic(path, size, |backend| {
        with_backend!(backend, size, |root| fig.draw(&root))
    })
}

/// A white page with the title block; returns the area below it.
pub(crate) fn titled_page<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    subtitle: &str,
) -> Result<plotters::prelude::DrawingArea<DB, plotters::coord::Shift>, String> {
    use plotters::prelude::*;
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, body) = root.split_vertically(58);
    title_block(&top, title, subtitle).map_err(|e| e.to_string())?;
    Ok(body)
}

/// How a legend entry shows its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Swatch {
    /// A filled square.
    Square,
    /// An open circle.
    Circle,
    /// A filled triangle (the fault-line mark).
    Triangle,
}

/// One legend entry at pixel `(x0, y)` of `root`: the swatch, then the text.
pub(crate) fn legend_entry<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    (x0, y): (i32, i32),
    colour: RGBColor,
    swatch: Swatch,
    text: &str,
) -> Result<(), String> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    match swatch {
        Swatch::Square => root
            .draw(&Rectangle::new(
                [(x0, y - 6), (x0 + 12, y + 6)],
                colour.filled(),
            ))
            .map_err(e)?,
        Swatch::Circle => root
            .draw(&Circle::new((x0 + 6, y), 5, colour.stroke_width(1)))
            .map_err(e)?,
        Swatch::Triangle => root
            .draw(&Polygon::new(
                vec![(x0, y + 5), (x0 + 12, y + 5), (x0 + 6, y - 5)],
                colour.filled(),
            ))
            .map_err(e)?,
    }
    root.draw(&Text::new(
        text.to_string(),
        (x0 + 18, y),
        ("sans-serif", 13)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(e)
}

/// Where a figure is drawn (the figure modules open the plotters backend themselves).
pub(crate) enum Backend<'a> {
    /// An SVG file.
    Svg(&'a Path),
    /// A PNG file.
    Png(&'a Path),
}

/// Runs `$body` with `$root` bound to a drawing area of the backend, then presents it.
macro_rules! with_backend {
    ($backend:expr, $size:expr, |$root:ident| $body:expr) => {{
        use plotters::prelude::*;
        match $backend {
            $crate::plot::canvas::Backend::Svg(p) => {
                let $root = SVGBackend::new(p, $size).into_drawing_area();
                $body?;
                $root.present().map_err(|e| e.to_string())
            }
            $crate::plot::canvas::Backend::Png(p) => {
                let $root = BitMapBackend::new(p, $size).into_drawing_area();
                $body?;
                $root.present().map_err(|e| e.to_string())
            }
        }
    }};
}
pub(crate) use with_backend;

/// Round tick values within `[lo, hi]`: the multiples of a 1-2-5 step (`1, 2, 5 x 10^n`),
/// the smallest such step at least a fifth of the range (so two to six ticks, at least two),
/// with the step. `lo < hi`, both finite; otherwise no tick.
pub(crate) fn round_ticks(lo: f64, hi: f64) -> (Vec<f64>, f64) {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return (Vec::new(), 0.0);
    }
    let raw = (hi - lo) / 5.0;
    let mut e = raw.log10().floor();
    let step = loop {
        let p = 10f64.powf(e);
        if let Some(m) = [1.0, 2.0, 5.0]
            .into_iter()
            .find(|m| m * p >= raw * (1.0 - 1e-12))
        {
            break m * p;
        }
        e += 1.0;
    };
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|i| i as f64 * step).collect(), step)
}

/// A tick label of `v`, a multiple of `step`, with the digits the step needs and no more
/// (`0.25`, `1500`, `1.25e-5`, `-40`).
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if v == 0.0 {
        return "0".into();
    }
    let se = step.abs().log10().floor();
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (-se).max(0.0) as usize;
        return format!("{v:.decimals$}");
    }
    let ve = a.log10().floor();
    let digits = (ve - se).max(0.0) as usize;
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// A compact number for labels (`1.5e8`, `152`, `0.25`).
pub(crate) fn short_number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{x:.3e}");
        // 1.500e8 -> 1.5e8
        if let Some((m, e)) = s.split_once('e') {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            return format!("{m}e{e}");
        }
        return s;
    }
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A title line and a smaller subtitle line, centred.
pub(crate) fn title_block<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    subtitle: &str,
) -> Result<(), plotters::prelude::DrawingAreaErrorKind<DB::ErrorType>> {
    use plotters::prelude::*;
    let (w, _) = area.dim_in_pixel();
    let centre = |size| {
        ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top))
    };
    area.draw(&Text::new(title.to_string(), (w as i32 / 2, 8), centre(20)))?;
    area.draw(&Text::new(
        subtitle.to_string(),
        (w as i32 / 2, 34),
        centre(14),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_multiples_of_a_1_2_5_step_within_the_range() {
        assert_eq!(
            round_ticks(0.0, 1.0),
            (vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0], 0.2)
        );
        let (t, s) = round_ticks(0.0137, 0.0391);
        assert_eq!(s, 0.01);
        assert_eq!(t.len(), 2);
        let (t, s) = round_ticks(-80.0, 0.0);
        assert_eq!((t.first(), t.last(), s), (Some(&-80.0), Some(&0.0), 20.0));
        let (t, s) = round_ticks(1.21e8, 4.93e8);
        assert_eq!(s, 1e8);
        assert_eq!(t, [2e8, 3e8, 4e8]);
        assert!(round_ticks(1.0, 1.0).0.is_empty());
        assert_eq!(tick_label(0.6000000000000001, 0.2), "0.6");
        assert_eq!(tick_label(3e8, 1e8), "3e8");
        assert_eq!(tick_label(1.25e-5, 5e-8), "1.25e-5");
        assert_eq!(tick_label(1.255e-5, 5e-8), "1.255e-5");
        assert_eq!(tick_label(-40.0, 20.0), "-40");
        assert_eq!(tick_label(1e-17, 0.2), "0");
    }
}
