//! Reinforcement-learning baselines on the same world interface as qcm: tabular Q-learning with
//! ε-greedy exploration, and Dyna-Q (the same, with a learned tabular model and planning
//! updates).
//!
//! They are what a user would pick instead of a qualitative causal model, so they get the same
//! world (any [`qcm_world::World`]), the same actions (one sign per action variable, every joint
//! action of the signs each allows), the same observations (a [`Discretiser`] cuts each observed
//! value into bins: quantities at edges, angles in sectors, discrete variables by sign) and the
//! same kind of episodes (a caller's world factory, from an episode seed to a fresh world, so
//! episodes start from random start poses as qcm's exploration does). The task is a goal
//! predicate over the observed values: reaching it pays [`RlOptions::goal_reward`] and ends the
//! episode, every step costs [`RlOptions::step_cost`]. A missing value keeps its last one.
//!
//! The design decision: a decision holds its action for [`RlOptions::hold_steps`] steps (default
//! 10). In a 60 Hz world a task takes hundreds of steps, and one-step tabular learning would
//! have to carry the reward back over all of them; holding is the standard action repeat, and
//! `hold_steps: 1` is the textbook agent. Every hyperparameter is a field of [`RlOptions`] with
//! its default.
//!
//! Deliberately left out: function approximation (a tabular learner over the same observations
//! is the baseline the paper's claim is about), eligibility traces, prioritised sweeping, and
//! anything that reads a model or a variable by name. What a learned policy can explain is
//! nothing: it is a table of values.
//!
//! Everything is deterministic for [`RlOptions::seed`].
//!
//! ```
//! use qcm_algebra::{Sign, SignSet};
//! use qcm_rl::{Bins, Discretiser, RlOptions, Trainer};
//! use qcm_world::{ActionVar, World};
//!
//! /// A corridor of cells 0 to 9; the action moves one cell either way.
//! struct Corridor { x: f64 }
//!
//! impl World for Corridor {
//!     fn observed(&self) -> Vec<String> { vec!["x".to_owned()] }
//!     fn actions(&self) -> Vec<ActionVar> {
//!         vec![ActionVar { name: "move".to_owned(), signs: SignSet::ANY }]
//!     }
//!     fn sense(&mut self) -> Vec<Option<f64>> { vec![Some(self.x)] }
//!     fn step(&mut self, actions: &[Option<Sign>]) {
//!         let push = f64::from(actions[0].map_or(0, Sign::value));
//!         self.x = (self.x + push).clamp(0.0, 9.0);
//!     }
//!     fn step_s(&self) -> f64 { 1.0 }
//! }
//!
//! let cells = Discretiser::new(vec![Bins::Edges((1..10).map(f64::from).collect())])?;
//! let options = RlOptions { hold_steps: 1, epsilon_decay_steps: 2_000, ..RlOptions::dyna_q(10) };
//! let at_the_end = |values: &[f64]| values[0] >= 9.0;
//! let mut trainer = Trainer::new(cells, &Corridor { x: 0.0 }.actions(), options)?;
//! // Each episode starts in a cell the seed picks.
//! let mut new_world = |seed: u64| Corridor { x: (seed % 9) as f64 };
//! trainer.train_until(&mut new_world, &at_the_end, 5_000)?;
//! let steps = trainer.greedy().run(Corridor { x: 0.0 }, &at_the_end, 100, 1)?;
//! assert_eq!(steps, Some(9));
//! # Ok::<(), qcm_rl::RlError>(())
//! ```

mod discretise;
mod learner;
mod options;

pub use discretise::{Bins, Discretiser};
pub use learner::{Greedy, Progress, Trainer, episode_seed, joint_actions};
pub use options::RlOptions;

/// What a learner cannot be built or run with.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// Bin edges that are not finite or not strictly increasing.
    #[error("the bin edges of observed variable {var_idx} must be finite and strictly increasing")]
    BadEdges {
        /// The variable's index in the world's order.
        var_idx: usize,
    },
    /// An angle cut into no sectors.
    #[error("observed variable {var_idx} is an angle of no sectors; give it at least 1")]
    NoSectors {
        /// The variable's index in the world's order.
        var_idx: usize,
    },
    /// More tabular states than a `u64` counts.
    #[error("the discretisation has more states than 2^64")]
    TooManyStates,
    /// A world without actions (or an action variable that allows no sign).
    #[error("the world has no action to learn: every action variable must allow a sign")]
    NoActions,
    /// The world reports a different number of values than the discretiser cuts.
    #[error("the world reports {got} observed values, the discretisation cuts {expected}")]
    WrongArity {
        /// Variables the discretiser cuts.
        expected: usize,
        /// Values the world reported.
        got: usize,
    },
    /// A hyperparameter out of its range.
    #[error("{field} must be {expected}")]
    BadOption {
        /// The field.
        field: &'static str,
        /// Its range.
        expected: &'static str,
    },
}
