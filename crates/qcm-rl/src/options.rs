//! The hyperparameters of Q-learning and Dyna-Q, each with its default.

use crate::RlError;

/// The hyperparameters. Times are in environment steps (the world's own steps) unless a field
/// says *decisions*: a decision holds its action for [`RlOptions::hold_steps`] steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RlOptions {
    /// The learning rate α of every update, in (0, 1] (default 0.1).
    pub learning_rate: f64,
    /// The discount γ per decision, in [0, 1] (default 0.99).
    pub discount: f64,
    /// ε at the start: the chance of a random action instead of the greedy one (default 1.0).
    pub epsilon_start: f64,
    /// ε once the schedule is over (default 0.05).
    pub epsilon_end: f64,
    /// Environment steps over which ε falls linearly from `epsilon_start` to `epsilon_end`
    /// (default 200,000).
    pub epsilon_decay_steps: u64,
    /// The reward for reaching the goal; the episode ends there (default 1.0).
    pub goal_reward: f64,
    /// The cost of one environment step, subtracted from the reward (default 0.0001, so a
    /// 10,000-step wander costs as much as the goal pays).
    pub step_cost: f64,
    /// Environment steps a decision holds its action (default 10, a sixth of a second in a
    /// 60 Hz world): tabular learning over single steps of a fast world would have to carry the
    /// reward back over thousands of updates. 1 is the textbook agent.
    pub hold_steps: u32,
    /// Environment steps before an episode is cut and a new one begins from a new world
    /// (default 2400, the episode of qcm's exploration). A cut episode bootstraps (a time limit
    /// is not a terminal state).
    pub episode_steps: u64,
    /// Planning updates per decision from the learned tabular model: 0 is Q-learning, more is
    /// Dyna-Q (default 0).
    pub planning_updates: u32,
    /// The value of a (state, action) never updated (default 0.0: optimistic, since every step
    /// costs, so the untried looks best).
    pub initial_q: f64,
    /// The seed of every random choice (ε, ties, planning samples, episode seeds; default 1).
    pub seed: u64,
}

impl Default for RlOptions {
    fn default() -> RlOptions {
        RlOptions {
            learning_rate: 0.1,
            discount: 0.99,
            epsilon_start: 1.0,
            epsilon_end: 0.05,
            epsilon_decay_steps: 200_000,
            goal_reward: 1.0,
            step_cost: 0.0001,
            hold_steps: 10,
            episode_steps: 2400,
            planning_updates: 0,
            initial_q: 0.0,
            seed: 1,
        }
    }
}

impl RlOptions {
    /// Tabular Q-learning with the defaults.
    pub fn q_learning() -> RlOptions {
        RlOptions::default()
    }

    /// Dyna-Q with `planning_updates` updates per decision and otherwise the defaults.
    pub fn dyna_q(planning_updates: u32) -> RlOptions {
        RlOptions {
            planning_updates,
            ..RlOptions::default()
        }
    }

    /// ε after `env_steps` steps of training.
    pub fn epsilon(&self, env_steps: u64) -> f64 {
        if env_steps >= self.epsilon_decay_steps {
            return self.epsilon_end;
        }
        let done = env_steps as f64 / self.epsilon_decay_steps as f64;
        self.epsilon_start + (self.epsilon_end - self.epsilon_start) * done
    }

    /// Checks every field's range.
    pub fn check(&self) -> Result<(), RlError> {
        let bad = |field: &'static str, expected: &'static str| {
            Err(RlError::BadOption { field, expected })
        };
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        if !(self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return bad("learning_rate", "in (0, 1]");
        }
        if !unit(self.discount) {
            return bad("discount", "in [0, 1]");
        }
        if !unit(self.epsilon_start) || !unit(self.epsilon_end) {
            return bad("epsilon_start and epsilon_end", "in [0, 1]");
        }
        if !(self.goal_reward.is_finite()
            && self.step_cost.is_finite()
            && self.initial_q.is_finite())
        {
            return bad("goal_reward, step_cost and initial_q", "finite");
        }
        if self.hold_steps == 0 {
            return bad("hold_steps", "at least 1");
        }
        if self.episode_steps == 0 {
            return bad("episode_steps", "at least 1");
        }
        Ok(())
    }
}
