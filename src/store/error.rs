//! The store's error: what failed, naming the file.

use std::path::Path;

/// An I/O or encoding failure, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct StoreError {
    /// The file or directory.
    pub path: String,
    /// What failed.
    pub message: String,
}

impl StoreError {
    /// An error about `path`.
    pub fn new(path: &Path, message: impl std::fmt::Display) -> Self {
        StoreError {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// An Arrow error building a batch, as the store's.
pub fn batch_error(e: arrow_schema::ArrowError) -> StoreError {
    StoreError {
        path: "(batch)".into(),
        message: e.to_string(),
    }
}
