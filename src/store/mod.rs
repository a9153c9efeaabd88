//! The result dataset (docs/dataset.md): a directory of Parquet parts that pandas, polars
//! and DuckDB read as two tables, `jobs` and `sidebands`.
//!
//! - [`schema`]: the tables' columns and the column buffers workers fill.
//! - [`signals`]: the optional third table, each job's time signals (`[output] signals`).
//! - [`encode`]: row groups encoded outside the part writer (by the workers, in parallel).
//! - [`labels`]: label columns' chunk statistics made from their keys.
//! - [`part`]: atomic part files (temporary name, finish, fsync, rename, directory fsync).
//! - [`writer`]: the one writer (used by one worker at a time) that rolls part pairs over by
//!   size and age, their fsyncs and renames on a sync thread.
//! - [`dataset`]: the directory: manifest, per-shard lock, resume, cleanup.
//! - [`read`]: the committed parts read back as plain values (figures, status, diff).
//! - [`status`]: done, failed and missing jobs per shard.
//! - [`diff`]: two datasets compared job by job and line by line.
//!
//! Parts carry footer metadata `gearsweep.format_version` and `gearsweep.spec_hash`; they are
//! ZSTD-compressed Parquet 2 with chunk statistics, and dictionary-encoded strings.

pub mod columns;
pub mod dataset;
pub mod diff;
pub mod encode;
pub mod error;
pub mod filter;
pub mod labels;
pub mod lines;
pub mod part;
pub mod read;
pub mod schema;
pub mod share;
pub mod sidebands;
pub mod signals;
pub mod status;
pub mod writer;

/// Version of the dataset format (bump with a migration note when the contract changes).
///
/// - 1: the first contract.
/// - 2: `sidebands` gains `r int32` after `l`, the order of the stage's tooth-fault frequency
///   (0 for fault-free lines). `status`, `diff` and the figures read version-1 parts as
///   `r = 0`; a version-1 dataset is not resumed (CHANGELOG.md, format version 2).
/// - 3: `sidebands` gains the sensor reading after `phasing`: `sensor uint8`,
///   `sensor_amplitude float64`, `sensor_phase_rad float64`, `shared uint16`. `status`,
///   `diff` and the figures read older parts with one sensor whose rows are alone
///   (`sensor = 0`, `shared = 1`, the sensor columns copying `amplitude` and `phase_rad`);
///   an older dataset is not resumed (CHANGELOG.md, format version 3).
pub const FORMAT_VERSION: u32 = 3;

pub use error::StoreError;
