//! Tuples of signs numbered in base 3: the rows of a truth table, the action tuples of a trace.

use crate::Sign;

/// The `3^len` tuples of `len` signs, each numbered in base 3 with `-` = 0, `0` = 1, `+` = 2
/// and the first sign most significant, so that numbers follow the tuples' order (`-` before
/// `0` before `+`, the first sign first). A truth table's rows and a trace's action tuples are
/// numbered this way, so one number means the same tuple everywhere.
///
/// ```
/// use qcm_algebra::{Sign, SignTuples};
///
/// let pairs = SignTuples::new(2);
/// assert_eq!(pairs.count(), 9);
/// assert_eq!(pairs.index(&[Sign::Plus, Sign::Minus]), Some(6));
/// assert_eq!(pairs.tuple(6), vec![Sign::Plus, Sign::Minus]);
/// assert_eq!(pairs.with_sign(6, 1, Sign::Zero), 7); // `+0`
/// assert_eq!(pairs.iter().next(), Some(vec![Sign::Minus, Sign::Minus]));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SignTuples {
    len: usize,
}

impl SignTuples {
    /// The tuples of `len` signs.
    pub const fn new(len: usize) -> SignTuples {
        SignTuples { len }
    }

    /// The number of signs in each tuple.
    pub const fn len(self) -> usize {
        self.len
    }

    /// Whether the tuples are empty ones: there is then exactly one tuple, `()`.
    pub const fn is_empty(self) -> bool {
        self.len == 0
    }

    /// How many tuples there are, `3^len`; saturates at `usize::MAX` (beyond 40 signs on a
    /// 64-bit machine), where the tuples can no longer all be numbered.
    pub fn count(self) -> usize {
        u32::try_from(self.len).map_or(usize::MAX, |len| 3usize.saturating_pow(len))
    }

    /// The number of a tuple of any length (its digits read in base 3).
    pub fn number(tuple: impl IntoIterator<Item = Sign>) -> usize {
        tuple.into_iter().fold(0, |idx, s| idx * 3 + Self::digit(s))
    }

    /// The number of `tuple`, or `None` when it does not hold `len` signs.
    pub fn index(self, tuple: &[Sign]) -> Option<usize> {
        (tuple.len() == self.len).then(|| Self::number(tuple.iter().copied()))
    }

    /// The tuple numbered `index` (its digits above `len` are ignored).
    pub fn tuple(self, mut index: usize) -> Vec<Sign> {
        let mut tuple = vec![Sign::Zero; self.len];
        for slot in tuple.iter_mut().rev() {
            *slot = Sign::ALL[index % 3];
            index /= 3;
        }
        tuple
    }

    /// The number of the tuple `index` with its sign at `position` replaced by `sign`.
    pub fn with_sign(self, index: usize, position: usize, sign: Sign) -> usize {
        let Some(stride) = self
            .len
            .checked_sub(position + 1)
            .and_then(|power| u32::try_from(power).ok())
            .map(|power| 3usize.saturating_pow(power))
        else {
            return index;
        };
        let digit = (index / stride) % 3;
        index - digit * stride + Self::digit(sign) * stride
    }

    /// Every tuple, in the order of their numbers.
    pub fn iter(self) -> impl Iterator<Item = Vec<Sign>> {
        (0..self.count()).map(move |index| self.tuple(index))
    }

    fn digit(sign: Sign) -> usize {
        match sign {
            Sign::Minus => 0,
            Sign::Zero => 1,
            Sign::Plus => 2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_tuples_are_inverse_and_ordered() {
        for len in 0..=4 {
            let tuples = SignTuples::new(len);
            let all: Vec<Vec<Sign>> = tuples.iter().collect();
            assert_eq!(all.len(), 3usize.pow(len as u32));
            // Lexicographic order of the tuples is the order of their numbers.
            assert!(all.windows(2).all(|w| w[0] < w[1]));
            for (index, tuple) in all.iter().enumerate() {
                assert_eq!(tuples.index(tuple), Some(index));
                for position in 0..len {
                    for sign in Sign::ALL {
                        let mut changed = tuple.clone();
                        changed[position] = sign;
                        assert_eq!(
                            tuples.index(&changed),
                            Some(tuples.with_sign(index, position, sign))
                        );
                    }
                }
            }
        }
        assert_eq!(SignTuples::new(2).index(&[Sign::Plus]), None);
        assert_eq!(
            SignTuples::new(0).iter().collect::<Vec<_>>(),
            vec![Vec::<Sign>::new()]
        );
        assert_eq!(SignTuples::new(100).count(), usize::MAX);
    }
}
