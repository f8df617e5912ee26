//! The world interface: what an agent needs of a world to explore it, learn its model and plan
//! in it.
//!
//! A [`World`] names its observed variables and its action variables (with the signs each can
//! take), reports the current values (a value may be missing at a step), takes one sign per action
//! variable, advances by one step, and says when an episode has ended. It knows nothing of
//! qualitative models beyond signs, and nothing of robots: our 2D robot simulator is one world
//! (through an adapter in `qcm-scenario`), the process-control tank of `qcm-tank` another, and a
//! user's own simulator or a log replayed step by step can be a third.
//!
//! ```
//! use qcm_algebra::{Sign, SignSet};
//! use qcm_world::{ActionVar, World};
//!
//! /// A counter that a single action pushes up or down.
//! struct Counter { x: f64 }
//!
//! impl World for Counter {
//!     fn observed(&self) -> Vec<String> { vec!["x".to_owned()] }
//!     fn actions(&self) -> Vec<ActionVar> {
//!         vec![ActionVar { name: "push".to_owned(), signs: SignSet::ANY }]
//!     }
//!     fn sense(&mut self) -> Vec<Option<f64>> { vec![Some(self.x)] }
//!     fn step(&mut self, actions: &[Option<Sign>]) {
//!         self.x += f64::from(actions[0].map_or(0, Sign::value));
//!     }
//!     fn step_s(&self) -> f64 { 1.0 }
//! }
//!
//! let mut world = Counter { x: 0.0 };
//! world.step(&[Some(Sign::Plus)]);
//! assert_eq!(world.sense(), vec![Some(1.0)]);
//! assert!(!world.episode_over());
//! ```

use qcm_algebra::{Sign, SignSet};

/// An action variable of a world: its name and the signs it can take.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionVar {
    /// The name, as a model's action variable names it.
    pub name: String,
    /// The signs the world accepts for it.
    pub signs: SignSet,
}

/// A world an agent can observe and act in, one step at a time.
///
/// Names are the contract with a model: a model's observed variables and action variables are
/// bound to the world's by name. Values are in the world's own units (documented by the world).
pub trait World {
    /// The names of the observed variables, in the order [`World::sense`] reports them.
    fn observed(&self) -> Vec<String>;

    /// The action variables, in the order [`World::step`] takes their signs.
    fn actions(&self) -> Vec<ActionVar>;

    /// The values the agent's sensors report now, one per observed variable (`None`: missing
    /// this step). A world with noisy sensors may draw from its randomness here, so an agent
    /// calls it once per step.
    fn sense(&mut self) -> Vec<Option<f64>>;

    /// Advances the world by one step under one sign per action variable (in the order of
    /// [`World::actions`]); `None` where the agent has nothing to do with that action (the world
    /// idles it: a robot stops its wheels, a valve closes). A sign the action cannot take is the
    /// world's to treat (a world documents what it does; ours idle it).
    fn step(&mut self, actions: &[Option<Sign>]);

    /// Seconds of world time per step.
    fn step_s(&self) -> f64;

    /// Whether the current episode has ended (the world can no longer change, or it says so);
    /// `false` by default.
    fn episode_over(&self) -> bool {
        false
    }
}
