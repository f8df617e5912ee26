//! The discretisation of a world's observed values into one tabular state.

use qcm_algebra::Sign;

use crate::RlError;

/// How one observed variable is cut into bins.
#[derive(Debug, Clone, PartialEq)]
pub enum Bins {
    /// A quantity cut at these edges (strictly increasing, finite): `n` edges give `n + 1` bins,
    /// a value on an edge goes to the bin above it. No edges: one bin (the variable is ignored).
    Edges(Vec<f64>),
    /// An angle in degrees cut into `sectors` equal sectors, the first centred on 0 (so "facing"
    /// is one bin) and the values wrapped, so -180 and 180 share a bin.
    Angle {
        /// How many sectors (at least 1).
        sectors: u32,
    },
    /// A variable valued by signs: three bins, `-`, `0` and `+` (a value's sign).
    Sign,
}

impl Bins {
    /// How many bins.
    pub fn len(&self) -> u64 {
        match self {
            Bins::Edges(edges) => edges.len() as u64 + 1,
            Bins::Angle { sectors } => u64::from(*sectors),
            Bins::Sign => 3,
        }
    }

    /// Whether there are no bins (never: every variant has at least one).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bin of a value, in `0..self.len()`. A value that is not a number goes to bin 0.
    pub fn bin(&self, x: f64) -> u64 {
        if x.is_nan() {
            return 0;
        }
        match self {
            Bins::Edges(edges) => edges.partition_point(|&e| e <= x) as u64,
            Bins::Angle { sectors } => {
                let width = 360.0 / f64::from(*sectors);
                // Shifting by half a sector puts the sector centred on 0 at the start.
                let shifted = (x + width / 2.0).rem_euclid(360.0);
                ((shifted / width) as u64).min(u64::from(*sectors) - 1)
            }
            Bins::Sign => match Sign::of(x) {
                Sign::Minus => 0,
                Sign::Zero => 1,
                Sign::Plus => 2,
            },
        }
    }
}

/// Maps a world's observed values (in the world's order) to one tabular state: the bins of every
/// variable, numbered in mixed radix (the first variable varies slowest).
///
/// ```
/// use qcm_rl::{Bins, Discretiser};
///
/// // A distance cut at 0.25 and 1.0 m, a bearing in four sectors, a yes/no flag.
/// let d = Discretiser::new(vec![
///     Bins::Edges(vec![0.25, 1.0]),
///     Bins::Angle { sectors: 4 },
///     Bins::Sign,
/// ])?;
/// assert_eq!(d.n_states(), 3 * 4 * 3);
/// assert_eq!(d.bins_of(&[0.5, 170.0, 1.0]), vec![1, 2, 2]);
/// assert_eq!(d.bins_of(&[0.5, -179.0, 1.0]), vec![1, 2, 2]);
/// # Ok::<(), qcm_rl::RlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Discretiser {
    bins: Vec<Bins>,
    n_states: u64,
}

impl Discretiser {
    /// A discretiser with one [`Bins`] per observed variable, in the world's order. Errors: edges
    /// that are not finite or not strictly increasing, an angle of no sectors, more states than
    /// a `u64` counts.
    pub fn new(bins: Vec<Bins>) -> Result<Discretiser, RlError> {
        let mut n_states: u64 = 1;
        for (var_idx, b) in bins.iter().enumerate() {
            match b {
                Bins::Edges(edges) => {
                    if edges.iter().any(|e| !e.is_finite())
                        || edges.windows(2).any(|w| w[0] >= w[1])
                    {
                        return Err(RlError::BadEdges { var_idx });
                    }
                }
                Bins::Angle { sectors: 0 } => return Err(RlError::NoSectors { var_idx }),
                Bins::Angle { .. } | Bins::Sign => {}
            }
            n_states = n_states
                .checked_mul(b.len())
                .ok_or(RlError::TooManyStates)?;
        }
        Ok(Discretiser { bins, n_states })
    }

    /// The bins of every variable.
    pub fn bins(&self) -> &[Bins] {
        &self.bins
    }

    /// How many tabular states there are (most are never visited).
    pub fn n_states(&self) -> u64 {
        self.n_states
    }

    /// The bin of every value (values beyond the discretiser's variables are ignored).
    pub fn bins_of(&self, values: &[f64]) -> Vec<u64> {
        self.bins
            .iter()
            .zip(values)
            .map(|(b, &x)| b.bin(x))
            .collect()
    }

    /// The state of the values, in `0..self.n_states()`.
    pub fn state(&self, values: &[f64]) -> u64 {
        self.bins
            .iter()
            .zip(values)
            .fold(0, |state, (b, &x)| state * b.len() + b.bin(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_angles_and_signs_bin_as_documented() {
        let edges = Bins::Edges(vec![0.0, 1.0]);
        assert_eq!(
            [-0.5, 0.0, 0.5, 1.0, 7.0].map(|x| edges.bin(x)),
            [0, 1, 1, 2, 2]
        );
        let angle = Bins::Angle { sectors: 4 };
        // Sectors of 90 degrees: [-45, 45), [45, 135), [135, 225) wrapped, [225, 315).
        assert_eq!(
            [0.0, 44.0, 46.0, 180.0, -180.0, -100.0, -44.0].map(|x| angle.bin(x)),
            [0, 0, 1, 2, 2, 3, 0]
        );
        assert_eq!([-2.0, 0.0, 1.0].map(|x| Bins::Sign.bin(x)), [0, 1, 2]);
        assert_eq!(Bins::Edges(vec![]).len(), 1);
    }

    #[test]
    fn bad_bins_are_errors_naming_the_variable() {
        assert!(matches!(
            Discretiser::new(vec![Bins::Sign, Bins::Edges(vec![1.0, 1.0])]),
            Err(RlError::BadEdges { var_idx: 1 })
        ));
        assert!(matches!(
            Discretiser::new(vec![Bins::Angle { sectors: 0 }]),
            Err(RlError::NoSectors { var_idx: 0 })
        ));
        let huge = vec![Bins::Angle { sectors: u32::MAX }; 3];
        assert!(matches!(
            Discretiser::new(huge),
            Err(RlError::TooManyStates)
        ));
    }

    #[test]
    fn states_are_numbered_in_mixed_radix() {
        let d = Discretiser::new(vec![Bins::Edges(vec![1.0]), Bins::Sign]).expect("valid");
        assert_eq!(d.n_states(), 6);
        assert_eq!(d.state(&[0.0, -1.0]), 0);
        assert_eq!(d.state(&[0.0, 1.0]), 2);
        assert_eq!(d.state(&[2.0, 0.0]), 4);
    }
}
