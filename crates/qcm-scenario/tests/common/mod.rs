//! What the scenario tests share: where the repository's files are, written once.

use std::path::{Path, PathBuf};

/// A file of the repository, from its path relative to the repository's root.
pub fn repo(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

/// The canonical scenario: the paper's task in its layout.
pub fn canonical() -> PathBuf {
    repo("scenarios/pick_and_place.ron")
}
