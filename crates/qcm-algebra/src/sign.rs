//! Signs (+, 0, -), sets of signs, and their qualitative arithmetic.

use std::fmt;
use std::ops::{Add, Mul, Neg};

/// The sign of a quantity or of its change: the only thing a qualitative model says about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sign {
    /// Negative, decreasing, written `-`.
    Minus,
    /// Zero, unchanged, written `0`.
    Zero,
    /// Positive, increasing, written `+`.
    Plus,
}

impl Sign {
    /// All three signs, in the order `-`, `0`, `+`.
    pub const ALL: [Sign; 3] = [Sign::Minus, Sign::Zero, Sign::Plus];

    /// The sign of `x`, with values within `deadband` of zero (inclusive) counted as zero.
    ///
    /// A NaN is counted as zero: a qualitative model has no sign for "not a number", and callers
    /// that read data reject NaN before it gets here.
    ///
    /// ```
    /// use qcm_algebra::Sign;
    /// assert_eq!(Sign::of_with_deadband(0.004, 0.01), Sign::Zero);
    /// assert_eq!(Sign::of_with_deadband(-0.5, 0.01), Sign::Minus);
    /// ```
    pub fn of_with_deadband(x: f64, deadband: f64) -> Sign {
        if x > deadband {
            Sign::Plus
        } else if x < -deadband {
            Sign::Minus
        } else {
            Sign::Zero
        }
    }

    /// The sign of `x` with no deadband.
    pub fn of(x: f64) -> Sign {
        Sign::of_with_deadband(x, 0.0)
    }

    /// The sign as -1, 0 or 1.
    pub fn value(self) -> i8 {
        match self {
            Sign::Minus => -1,
            Sign::Zero => 0,
            Sign::Plus => 1,
        }
    }

    /// The character the paper writes for the sign.
    pub fn as_char(self) -> char {
        match self {
            Sign::Minus => '-',
            Sign::Zero => '0',
            Sign::Plus => '+',
        }
    }

    /// Reads `+`, `0` or `-`.
    pub fn from_char(c: char) -> Option<Sign> {
        match c {
            '-' => Some(Sign::Minus),
            '0' => Some(Sign::Zero),
            '+' => Some(Sign::Plus),
            _ => None,
        }
    }

    /// Reads a row of signs such as `+0-`, one sign per character.
    pub fn parse_row(text: &str) -> Result<Vec<Sign>, ParseSignError> {
        text.chars()
            .map(|c| {
                Sign::from_char(c).ok_or_else(|| ParseSignError {
                    text: text.to_owned(),
                })
            })
            .collect()
    }

    /// Writes a row of signs as the paper does, one character per sign.
    pub fn format_row(row: &[Sign]) -> String {
        row.iter().map(|s| s.as_char()).collect()
    }
}

impl fmt::Display for Sign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.as_char())
    }
}

/// Text that is not a sign or a sign set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not a sign (use `+`, `0`, `-`, or `?` for any)")]
pub struct ParseSignError {
    /// The text that could not be read.
    pub text: String,
}

impl std::str::FromStr for Sign {
    type Err = ParseSignError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut chars = s.chars();
        match (chars.next().and_then(Sign::from_char), chars.next()) {
            (Some(sign), None) => Ok(sign),
            _ => Err(ParseSignError { text: s.to_owned() }),
        }
    }
}

impl Neg for Sign {
    type Output = Sign;
    fn neg(self) -> Sign {
        match self {
            Sign::Minus => Sign::Plus,
            Sign::Zero => Sign::Zero,
            Sign::Plus => Sign::Minus,
        }
    }
}

impl Mul for Sign {
    type Output = Sign;
    fn mul(self, rhs: Sign) -> Sign {
        match self.value() * rhs.value() {
            1 => Sign::Plus,
            -1 => Sign::Minus,
            _ => Sign::Zero,
        }
    }
}

impl Add for Sign {
    type Output = SignSet;
    /// Qualitative addition: `+` plus `-` is ambiguous, so the result is a set.
    fn add(self, rhs: Sign) -> SignSet {
        match (self, rhs) {
            (Sign::Zero, s) | (s, Sign::Zero) => SignSet::from(s),
            (a, b) if a == b => SignSet::from(a),
            _ => SignSet::ANY,
        }
    }
}

/// A set of signs: what is known about a sign when it is ambiguous.
///
/// Written as its signs in the order `-0+` (`0+` is "not negative"), `?` for all three and
/// `{}` for none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct SignSet(u8);

impl SignSet {
    /// No sign at all.
    pub const EMPTY: SignSet = SignSet(0);
    /// Any sign (`?`).
    pub const ANY: SignSet = SignSet(0b111);

    fn bit(sign: Sign) -> u8 {
        match sign {
            Sign::Minus => 0b001,
            Sign::Zero => 0b010,
            Sign::Plus => 0b100,
        }
    }

    /// Whether `sign` is in the set.
    pub fn contains(self, sign: Sign) -> bool {
        self.0 & SignSet::bit(sign) != 0
    }

    /// The set with `sign` added.
    pub fn with(self, sign: Sign) -> SignSet {
        SignSet(self.0 | SignSet::bit(sign))
    }

    /// Signs in either set.
    pub fn union(self, other: SignSet) -> SignSet {
        SignSet(self.0 | other.0)
    }

    /// Signs in both sets.
    pub fn intersection(self, other: SignSet) -> SignSet {
        SignSet(self.0 & other.0)
    }

    /// Whether the set holds no sign.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The number of signs in the set.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The one sign of a set that holds exactly one: a qualitatively deterministic value.
    pub fn single(self) -> Option<Sign> {
        let mut iter = self.iter();
        match (iter.next(), iter.next()) {
            (Some(sign), None) => Some(sign),
            _ => None,
        }
    }

    /// The signs of the set, in the order `-`, `0`, `+`.
    pub fn iter(self) -> impl Iterator<Item = Sign> {
        Sign::ALL.into_iter().filter(move |s| self.contains(*s))
    }

    /// Applies a sign function to every member.
    pub fn map(self, f: impl Fn(Sign) -> Sign) -> SignSet {
        self.iter().map(f).collect()
    }
}

impl From<Sign> for SignSet {
    fn from(sign: Sign) -> SignSet {
        SignSet(SignSet::bit(sign))
    }
}

impl FromIterator<Sign> for SignSet {
    fn from_iter<I: IntoIterator<Item = Sign>>(iter: I) -> SignSet {
        iter.into_iter().fold(SignSet::EMPTY, SignSet::with)
    }
}

impl Neg for SignSet {
    type Output = SignSet;
    fn neg(self) -> SignSet {
        self.map(|s| -s)
    }
}

impl Add for SignSet {
    type Output = SignSet;
    fn add(self, rhs: SignSet) -> SignSet {
        let mut out = SignSet::EMPTY;
        for a in self.iter() {
            for b in rhs.iter() {
                out = out.union(a + b);
            }
        }
        out
    }
}

impl Mul for SignSet {
    type Output = SignSet;
    fn mul(self, rhs: SignSet) -> SignSet {
        let mut out = SignSet::EMPTY;
        for a in self.iter() {
            for b in rhs.iter() {
                out = out.with(a * b);
            }
        }
        out
    }
}

impl fmt::Display for SignSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == SignSet::ANY {
            return write!(f, "?");
        }
        if self.is_empty() {
            return write!(f, "{{}}");
        }
        for sign in self.iter() {
            write!(f, "{sign}")?;
        }
        Ok(())
    }
}

impl std::str::FromStr for SignSet {
    type Err = ParseSignError;
    /// Reads `?`, or one or more distinct signs such as `0+`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "?" {
            return Ok(SignSet::ANY);
        }
        let signs = Sign::parse_row(s)?;
        let set: SignSet = signs.iter().copied().collect();
        if signs.is_empty() || set.len() != signs.len() {
            return Err(ParseSignError { text: s.to_owned() });
        }
        Ok(set)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn sign_sets_round_trip_through_text() {
        for text in ["-", "0", "+", "-0", "0+", "-+", "?"] {
            let set: SignSet = text.parse().unwrap();
            assert_eq!(set.to_string(), text);
        }
        assert!("++".parse::<SignSet>().is_err());
        assert!("x".parse::<SignSet>().is_err());
        assert!("".parse::<SignSet>().is_err());
    }

    #[test]
    fn deadband_is_inclusive() {
        assert_eq!(Sign::of_with_deadband(0.01, 0.01), Sign::Zero);
        assert_eq!(Sign::of_with_deadband(-0.0101, 0.01), Sign::Minus);
        assert_eq!(Sign::of(f64::NAN), Sign::Zero);
    }
}
