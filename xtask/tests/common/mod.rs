//! What the command-line tests share: the canonical scenario, named once.

/// The canonical scenario, relative to the repository's root (where the tests run `xtask`).
pub const CANONICAL: &str = "scenarios/pick_and_place.ron";
