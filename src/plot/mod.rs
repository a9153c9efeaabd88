//! Figures: line spectra like the paper's Figs. 3-6 ([`spectrum`]), sweep maps ([`map`],
//! whose cells [`map_data`] reads and aggregates from a dataset), Sobol' index bars and box
//! plots of a line's distribution ([`stats`]), drawn with plotters to SVG or PNG (chosen by
//! the file extension).
//!
//! Text is laid out and rasterised with DejaVu Sans embedded in the binary
//! (`assets/DejaVuSans.ttf`, Bitstream Vera licence in `assets/DejaVuSans-LICENSE.txt`), so no
//! system font library is needed. Files are written atomically: drawn to a temporary name in
//! the target directory, then renamed, so a failed figure leaves nothing behind and an old
//! figure of the same name is replaced whole or not at all.

mod canvas;
pub mod map;
pub mod map_data;
pub mod spectrum;
pub mod stats;

pub use canvas::{Format, PlotError};
