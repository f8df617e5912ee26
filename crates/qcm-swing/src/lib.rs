//! A world that needs a swing: a cart on a track through a valley (the mountain car of Moore,
//! 1990, as Sutton and Barto pose it), a second-order system.
//!
//! - The cart's position `pos` (m) integrates its velocity `vel` (m/s).
//! - The velocity integrates the push (`push`: `+` right, `-` left, `0` none; a constant
//!   acceleration of `push_m_s2`) against the slope: the track's height is `sin(3 pos) / 3` in
//!   units where gravity pulls along the track with `-gravity_m_s2 * cos(3 pos)`.
//! - The slopes near the ends are steeper than the push can climb (at the defaults, where
//!   `|cos(3 pos)| > 0.4`): a cart at rest in the valley cannot push its way up to the hilltop on
//!   the right. It has to move away first, up the other side, and build up speed.
//! - The track ends at `min_m` and `max_m`: a cart that reaches an end stops there.
//!
//! It observes `pos` and `vel` and implements [`qcm_world::World`]. It is exact and deterministic.
//! [`pump`] is the classic energy-pumping controller, written for this world alone: it pushes the
//! way the cart moves, so every push adds energy, until the cart runs over the hilltop.
//!
//! ```
//! use qcm_algebra::Sign;
//! use qcm_swing::{Swing, SwingParams, SwingSetup, pump};
//! use qcm_world::World;
//!
//! let setup = SwingSetup { pos_m: -0.5, vel_m_s: 0.0 };
//! // Pushing right all the time, the cart never gets over the hill.
//! let mut cart = Swing::new(SwingParams::default(), setup)?;
//! for _ in 0..2000 {
//!     cart.step(&[Some(Sign::Plus)]);
//! }
//! assert!(cart.pos_m() < 0.5);
//! // Pumping energy in, it does.
//! let mut cart = Swing::new(SwingParams::default(), setup)?;
//! let steps = (0..2000).position(|_| {
//!     cart.advance(pump(cart.vel_m_s()));
//!     cart.pos_m() >= 0.5
//! });
//! assert!(steps.is_some());
//! # Ok::<(), qcm_swing::SwingError>(())
//! ```

use qcm_algebra::{Sign, SignSet};
use qcm_world::{ActionVar, World};
use serde::{Deserialize, Serialize};

/// The track and its physics; every field has a default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwingParams {
    /// Length of one step in seconds; default 0.1.
    pub dt_s: f64,
    /// Acceleration of a push, in m/s²; default 0.1.
    pub push_m_s2: f64,
    /// Gravity along the track at its steepest, in m/s²: the slope pulls with `-gravity_m_s2 *
    /// cos(3 pos)`; default 0.25.
    pub gravity_m_s2: f64,
    /// The left end of the track, in m; default -1.2.
    pub min_m: f64,
    /// The right end of the track, in m; default 0.6.
    pub max_m: f64,
}

impl Default for SwingParams {
    fn default() -> Self {
        SwingParams {
            dt_s: 0.1,
            push_m_s2: 0.1,
            gravity_m_s2: 0.25,
            min_m: -1.2,
            max_m: 0.6,
        }
    }
}

/// Where the cart starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingSetup {
    /// Position in m, on the track.
    pub pos_m: f64,
    /// Velocity in m/s.
    pub vel_m_s: f64,
}

/// Parameters or a setup the world cannot have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SwingError {
    /// A step, push or gravity that must be a positive finite number.
    #[error("`{field}` must be a positive finite number, not {value}")]
    NotPositive {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value that must be finite.
    #[error("`{field}` must be a finite number, not {value}")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A start off the track, or a track whose ends are the wrong way round.
    #[error("`{field}` must lie on the track, from {min_m} to {max_m} m, not {value}")]
    OffTrack {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The left end.
        min_m: f64,
        /// The right end.
        max_m: f64,
    },
}

/// The cart in the valley.
#[derive(Debug, Clone, PartialEq)]
pub struct Swing {
    params: SwingParams,
    pos_m: f64,
    vel_m_s: f64,
    step_count: u64,
}

/// The names of the observed variables, in the order [`World::sense`] reports them.
pub const OBSERVED: [&str; 2] = ["pos", "vel"];

impl Swing {
    /// Checks the parameters and the setup and puts the cart on the track at step 0.
    pub fn new(params: SwingParams, setup: SwingSetup) -> Result<Swing, SwingError> {
        for (field, value) in [
            ("dt_s", params.dt_s),
            ("push_m_s2", params.push_m_s2),
            ("gravity_m_s2", params.gravity_m_s2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SwingError::NotPositive { field, value });
            }
        }
        for (field, value) in [
            ("min_m", params.min_m),
            ("max_m", params.max_m),
            ("vel_m_s", setup.vel_m_s),
        ] {
            if !value.is_finite() {
                return Err(SwingError::NotFinite { field, value });
            }
        }
        let off_track = |field, value: f64| SwingError::OffTrack {
            field,
            value,
            min_m: params.min_m,
            max_m: params.max_m,
        };
        if params.max_m <= params.min_m {
            return Err(off_track("max_m", params.max_m));
        }
        if !(params.min_m..=params.max_m).contains(&setup.pos_m) {
            return Err(off_track("pos_m", setup.pos_m));
        }
        Ok(Swing {
            params,
            pos_m: setup.pos_m,
            vel_m_s: setup.vel_m_s,
            step_count: 0,
        })
    }

    /// The acceleration along the track at `pos_m` under a push of the given sign, in m/s².
    pub fn acceleration(params: &SwingParams, pos_m: f64, push: Sign) -> f64 {
        f64::from(push.value()) * params.push_m_s2 - params.gravity_m_s2 * (3.0 * pos_m).cos()
    }

    /// Advances one step under a push (semi-implicit Euler: the velocity first, then the
    /// position with the new velocity). A cart that reaches an end of the track stops there.
    pub fn advance(&mut self, push: Sign) {
        let p = self.params;
        self.vel_m_s += Swing::acceleration(&p, self.pos_m, push) * p.dt_s;
        self.pos_m += self.vel_m_s * p.dt_s;
        if self.pos_m <= p.min_m || self.pos_m >= p.max_m {
            self.pos_m = self.pos_m.clamp(p.min_m, p.max_m);
            self.vel_m_s = 0.0;
        }
        self.step_count += 1;
    }

    /// Position in m.
    pub fn pos_m(&self) -> f64 {
        self.pos_m
    }

    /// Velocity in m/s.
    pub fn vel_m_s(&self) -> f64 {
        self.vel_m_s
    }

    /// Steps taken since [`Swing::new`].
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// The parameters.
    pub fn params(&self) -> &SwingParams {
        &self.params
    }
}

/// The energy-pumping controller, written for this world alone: push the way the cart moves
/// (right from rest). Every push then does positive work, so the cart's energy grows each swing
/// until it runs over the hilltop. It knows the physics; it reads no model.
pub fn pump(vel_m_s: f64) -> Sign {
    if vel_m_s < 0.0 {
        Sign::Minus
    } else {
        Sign::Plus
    }
}

impl World for Swing {
    fn observed(&self) -> Vec<String> {
        OBSERVED.iter().map(|n| (*n).to_owned()).collect()
    }

    fn actions(&self) -> Vec<ActionVar> {
        vec![ActionVar {
            name: "push".to_owned(),
            signs: SignSet::ANY,
        }]
    }

    fn sense(&mut self) -> Vec<Option<f64>> {
        vec![Some(self.pos_m), Some(self.vel_m_s)]
    }

    /// `None` pushes nothing.
    fn step(&mut self, actions: &[Option<Sign>]) {
        self.advance(actions.first().copied().flatten().unwrap_or(Sign::Zero));
    }

    fn step_s(&self) -> f64 {
        self.params.dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cart(pos_m: f64, vel_m_s: f64) -> Swing {
        match Swing::new(SwingParams::default(), SwingSetup { pos_m, vel_m_s }) {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        }
    }

    /// Steps until the cart is at or past `goal_m` under `policy`, within `budget`.
    fn steps_to(
        mut c: Swing,
        goal_m: f64,
        budget: u64,
        policy: impl Fn(&Swing) -> Sign,
    ) -> Option<u64> {
        (1..=budget).find(|_| {
            c.advance(policy(&c));
            c.pos_m() >= goal_m
        })
    }

    #[test]
    fn pushing_toward_the_hilltop_alone_never_gets_there_from_the_valley() {
        for start in [-0.6, -0.5, -0.4] {
            assert_eq!(steps_to(cart(start, 0.0), 0.5, 5000, |_| Sign::Plus), None);
        }
    }

    #[test]
    fn pumping_energy_in_gets_over_the_hill_from_anywhere_in_the_valley() {
        for i in 0..=20 {
            let start = -0.6 + 0.01 * f64::from(i);
            let steps = steps_to(cart(start, 0.0), 0.5, 1000, |c| pump(c.vel_m_s()));
            assert!(steps.is_some_and(|n| n < 300), "from {start}: {steps:?}");
        }
    }

    #[test]
    fn the_slope_is_steeper_than_the_push_near_the_ends_and_gentle_in_the_valley() {
        let p = SwingParams::default();
        // Right of the valley's steep part, pushing right still decelerates.
        assert!(Swing::acceleration(&p, 0.0, Sign::Plus) < 0.0);
        // Left of it, pushing left still accelerates rightwards.
        assert!(Swing::acceleration(&p, -1.0, Sign::Minus) > 0.0);
        // At the valley's bottom the push decides.
        assert!(Swing::acceleration(&p, -std::f64::consts::FRAC_PI_6, Sign::Plus) > 0.0);
        assert!(Swing::acceleration(&p, -std::f64::consts::FRAC_PI_6, Sign::Minus) < 0.0);
    }

    #[test]
    fn the_cart_stops_at_the_ends_of_the_track() {
        let mut c = cart(-1.19, -0.5);
        c.advance(Sign::Minus);
        assert_eq!((c.pos_m(), c.vel_m_s()), (-1.2, 0.0));
        let mut c = cart(0.59, 0.5);
        c.advance(Sign::Plus);
        assert_eq!((c.pos_m(), c.vel_m_s()), (0.6, 0.0));
    }

    #[test]
    fn bad_setups_are_errors_naming_the_field() {
        let bad = Swing::new(
            SwingParams::default(),
            SwingSetup {
                pos_m: 1.0,
                vel_m_s: 0.0,
            },
        );
        assert!(matches!(
            bad,
            Err(SwingError::OffTrack { field: "pos_m", .. })
        ));
        let params = SwingParams {
            push_m_s2: -1.0,
            ..SwingParams::default()
        };
        let bad = Swing::new(
            params,
            SwingSetup {
                pos_m: 0.0,
                vel_m_s: 0.0,
            },
        );
        assert!(matches!(
            bad,
            Err(SwingError::NotPositive {
                field: "push_m_s2",
                ..
            })
        ));
        let bad = Swing::new(
            SwingParams::default(),
            SwingSetup {
                pos_m: 0.0,
                vel_m_s: f64::NAN,
            },
        );
        assert!(matches!(
            bad,
            Err(SwingError::NotFinite {
                field: "vel_m_s",
                ..
            })
        ));
    }
}
