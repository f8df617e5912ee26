//! The world's random streams: one ChaCha8 generator per seed, step and purpose, and the draws made from them.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a stream is drawn for; the discriminant is part of the key, so it must not change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Purpose {
    /// The sensor noise and dropouts of a step.
    Sensing = 1,
    /// The slip and the chances of the perturbations of a step.
    Step = 2,
    /// Where a moved object goes.
    MoveObject = 3,
    /// Which way a push goes.
    Push = 4,
    /// Which way a knocked object flies.
    Knock = 5,
}

/// The stream of `purpose` at `step_idx`: a ChaCha8 generator keyed by the seed (key bytes 0 to
/// 7, little-endian), the step (bytes 8 to 15) and the purpose (bytes 16 to 23).
///
/// Deriving a fresh stream per step, instead of keeping one generator in the world, makes every
/// draw a function of the world's step count alone: sensing twice in one step reads the same
/// values, and how often the caller senses never changes the trajectory.
pub(crate) fn stream(seed: u64, step_idx: u64, purpose: Purpose) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&step_idx.to_le_bytes());
    key[16..24].copy_from_slice(&(purpose as u64).to_le_bytes());
    ChaCha8Rng::from_seed(key)
}

/// A uniform draw in [0, 1).
pub(crate) fn unit(rng: &mut ChaCha8Rng) -> f64 {
    rng.random::<f64>()
}

/// A standard normal draw (Box-Muller, from two uniform draws).
pub(crate) fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let radius = (-2.0 * (1.0 - unit(rng)).ln()).sqrt();
    let angle = std::f64::consts::TAU * unit(rng);
    radius * angle.cos()
}
