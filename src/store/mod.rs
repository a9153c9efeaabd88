//! The result dataset (engine.md, contract): a directory of Parquet parts that pandas, polars
//! and DuckDB read as two tables, `jobs` and `sidebands`.
//!
//! - [`schema`]: the tables' columns and the column buffers workers fill.
//! - [`encode`]: row groups encoded off the writer thread (by the workers, in parallel).
//! - [`part`]: atomic part files (temporary name, finish, fsync, rename, directory fsync).
//! - [`writer`]: the single writer that rolls part pairs over by size and age.
//! - [`dataset`]: the directory: manifest, per-shard lock, resume, cleanup.
//! - [`read`]: the committed parts read back as plain values (figures, status, diff).
//! - [`status`]: done, failed and missing jobs per shard.
//! - [`diff`]: two datasets compared job by job and line by line.
//!
//! Parts carry footer metadata `gearsweep.format_version` and `gearsweep.spec_hash`; they are
//! ZSTD-compressed Parquet 2 with chunk statistics, and dictionary-encoded strings.

pub mod dataset;
pub mod diff;
pub mod encode;
pub mod part;
pub mod read;
pub mod schema;
pub mod status;
pub mod writer;

/// Version of the dataset format (bump with a migration note when the contract changes).
pub const FORMAT_VERSION: u32 = 1;

pub use part::StoreError;
