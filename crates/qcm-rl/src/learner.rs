//! Tabular Q-learning and Dyna-Q over any [`World`], and the greedy policy they learn.

use std::collections::HashMap;

use qcm_algebra::Sign;
use qcm_world::{ActionVar, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Discretiser, RlError, RlOptions};

/// Every joint action of the world: one sign per action variable, from the signs each allows,
/// in the order of the variables and of [`Sign::ALL`].
pub fn joint_actions(vars: &[ActionVar]) -> Vec<Vec<Option<Sign>>> {
    vars.iter().fold(vec![Vec::new()], |joints, var| {
        joints
            .iter()
            .flat_map(|joint| {
                var.signs.iter().map(move |sign| {
                    let mut next = joint.clone();
                    next.push(Some(sign));
                    next
                })
            })
            .collect()
    })
}

/// The action values of the visited states. States never updated are not stored: they read as
/// [`RlOptions::initial_q`].
#[derive(Debug, Clone, Default)]
struct QTable {
    rows: HashMap<u64, Vec<f64>>,
}

/// What the tabular model of Dyna-Q remembers of one (state, action): the last reward and next
/// state seen, and whether it ended the episode.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    reward: f64,
    next: u64,
    terminal: bool,
}

/// The episode in progress.
#[derive(Debug)]
struct Episode<W> {
    world: W,
    /// The last value of every observed variable (a missing value keeps its last one; one never
    /// seen is 0).
    values: Vec<f64>,
    steps: u64,
}

/// What training has done so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Progress {
    /// Environment steps taken.
    pub env_steps: u64,
    /// Episodes begun.
    pub episodes: u64,
    /// Episodes that reached the goal.
    pub successes: u64,
    /// The environment steps at the end of the first episode that reached the goal.
    pub first_success: Option<u64>,
    /// Planning updates done (Dyna-Q).
    pub planning_updates: u64,
}

/// A Q-learning or Dyna-Q learner ([`RlOptions::planning_updates`]) for worlds of type `W`.
///
/// Training goes on in calls to [`Trainer::train_until`], each of which finishes the decision it
/// is in, so the same options give the same learner whatever the calls' step counts (the
/// checkpoints at which a caller looks at the policy change nothing).
#[derive(Debug)]
pub struct Trainer<W> {
    discretiser: Discretiser,
    options: RlOptions,
    actions: Vec<Vec<Option<Sign>>>,
    q: QTable,
    /// Dyna-Q's model, and the (state, action) pairs it holds in the order first seen, from
    /// which planning draws.
    model: HashMap<(u64, u32), Outcome>,
    seen: Vec<(u64, u32)>,
    rng: ChaCha8Rng,
    episode: Option<Episode<W>>,
    progress: Progress,
}

/// A step's values with missing ones replaced by the last ones.
fn fill(values: &mut [f64], sensed: &[Option<f64>]) -> Result<(), RlError> {
    if sensed.len() != values.len() {
        return Err(RlError::WrongArity {
            expected: values.len(),
            got: sensed.len(),
        });
    }
    for (slot, x) in values.iter_mut().zip(sensed) {
        if let Some(x) = x {
            *slot = *x;
        }
    }
    Ok(())
}

/// The seed of episode `idx` of a run seeded `seed` (SplitMix64 of the pair), so that episodes
/// do not share starts with the run of the next seed.
pub fn episode_seed(seed: u64, idx: u64) -> u64 {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(idx.wrapping_add(1).wrapping_mul(0xBF58_476D_1CE4_E5B9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The index of the best of `values`, ties broken at random.
fn argmax(values: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties: Vec<usize> = (0..values.len()).filter(|&i| values[i] == best).collect();
    match ties.len() {
        0 | 1 => ties.first().copied().unwrap_or(0),
        n => ties[rng.random_range(0..n)],
    }
}

impl<W: World> Trainer<W> {
    /// A learner that knows nothing yet, for a world with these action variables and the
    /// observed variables the discretiser cuts.
    pub fn new(
        discretiser: Discretiser,
        action_vars: &[ActionVar],
        options: RlOptions,
    ) -> Result<Trainer<W>, RlError> {
        options.check()?;
        let actions = joint_actions(action_vars);
        if actions.first().is_none_or(|a| a.is_empty()) {
            return Err(RlError::NoActions);
        }
        Ok(Trainer {
            discretiser,
            options,
            actions,
            q: QTable::default(),
            model: HashMap::new(),
            seen: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(options.seed),
            episode: None,
            progress: Progress::default(),
        })
    }

    /// What training has done so far.
    pub fn progress(&self) -> Progress {
        self.progress
    }

    /// How many states have been updated.
    pub fn n_visited(&self) -> usize {
        self.q.rows.len()
    }

    /// The greedy policy of the values learned so far.
    pub fn greedy(&self) -> Greedy<'_> {
        Greedy {
            discretiser: &self.discretiser,
            actions: &self.actions,
            q: &self.q,
            hold_steps: self.options.hold_steps,
        }
    }

    /// Trains until at least `env_steps` environment steps have been taken in all (the decision
    /// under way is finished). Every episode's world comes from `new_world(seed)`, with the
    /// episode's [`episode_seed`]; it ends when `goal` holds of the observed values (in the
    /// world's order, a missing value replaced by its last one), when the world says so, or after
    /// [`RlOptions::episode_steps`].
    pub fn train_until(
        &mut self,
        new_world: &mut impl FnMut(u64) -> W,
        goal: &impl Fn(&[f64]) -> bool,
        env_steps: u64,
    ) -> Result<Progress, RlError> {
        while self.progress.env_steps < env_steps {
            self.decide(new_world, goal)?;
        }
        Ok(self.progress)
    }

    /// One decision: choose, hold the action, update, plan.
    fn decide(
        &mut self,
        new_world: &mut impl FnMut(u64) -> W,
        goal: &impl Fn(&[f64]) -> bool,
    ) -> Result<(), RlError> {
        let mut episode = match self.episode.take() {
            Some(episode) => episode,
            None => {
                let seed = episode_seed(self.options.seed, self.progress.episodes);
                self.progress.episodes += 1;
                let mut world = new_world(seed);
                let mut values = vec![0.0; self.discretiser.bins().len()];
                fill(&mut values, &world.sense())?;
                Episode {
                    world,
                    values,
                    steps: 0,
                }
            }
        };
        let state = self.discretiser.state(&episode.values);
        let action = if self
            .rng
            .random_bool(self.options.epsilon(self.progress.env_steps))
        {
            self.rng.random_range(0..self.actions.len())
        } else {
            let row = self.row(state);
            argmax(&row, &mut self.rng)
        };
        let mut reached = false;
        let mut held = 0u32;
        while held < self.options.hold_steps {
            episode.world.step(&self.actions[action]);
            held += 1;
            episode.steps += 1;
            fill(&mut episode.values, &episode.world.sense())?;
            reached = goal(&episode.values);
            if reached
                || episode.world.episode_over()
                || episode.steps >= self.options.episode_steps
            {
                break;
            }
        }
        self.progress.env_steps += u64::from(held);
        let reward = f64::from(held).mul_add(
            -self.options.step_cost,
            if reached {
                self.options.goal_reward
            } else {
                0.0
            },
        );
        let terminal = reached || episode.world.episode_over();
        let outcome = Outcome {
            reward,
            next: self.discretiser.state(&episode.values),
            terminal,
        };
        let action_idx = action as u32;
        self.update(state, action_idx, outcome);
        if self.options.planning_updates > 0 {
            if self.model.insert((state, action_idx), outcome).is_none() {
                self.seen.push((state, action_idx));
            }
            for _ in 0..self.options.planning_updates {
                let (s, a) = self.seen[self.rng.random_range(0..self.seen.len())];
                if let Some(&remembered) = self.model.get(&(s, a)) {
                    self.update(s, a, remembered);
                }
            }
            self.progress.planning_updates += u64::from(self.options.planning_updates);
        }
        if reached {
            self.progress.successes += 1;
            self.progress
                .first_success
                .get_or_insert(self.progress.env_steps);
        }
        if !terminal && episode.steps < self.options.episode_steps {
            self.episode = Some(episode);
        }
        Ok(())
    }

    /// The action values of a state (the initial value where it was never updated).
    fn row(&self, state: u64) -> Vec<f64> {
        self.q
            .rows
            .get(&state)
            .cloned()
            .unwrap_or_else(|| vec![self.options.initial_q; self.actions.len()])
    }

    /// The one-step Q-learning update of (state, action) toward the reward and the best value of
    /// the next state (none past a terminal one).
    fn update(&mut self, state: u64, action: u32, outcome: Outcome) {
        let next_best = if outcome.terminal {
            0.0
        } else {
            self.q
                .rows
                .get(&outcome.next)
                .map_or(self.options.initial_q, |row| {
                    row.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                })
        };
        let target = self.options.discount.mul_add(next_best, outcome.reward);
        let (n_actions, initial) = (self.actions.len(), self.options.initial_q);
        let row = self
            .q
            .rows
            .entry(state)
            .or_insert_with(|| vec![initial; n_actions]);
        let q = &mut row[action as usize];
        *q += self.options.learning_rate * (target - *q);
    }
}

/// The greedy policy of a [`Trainer`]'s values: in each state the action of the highest value,
/// ties (a state never visited has nothing but ties) broken at random.
#[derive(Debug, Clone, Copy)]
pub struct Greedy<'t> {
    discretiser: &'t Discretiser,
    actions: &'t [Vec<Option<Sign>>],
    q: &'t QTable,
    hold_steps: u32,
}

impl Greedy<'_> {
    /// The joint action for the observed values (missing ones already replaced).
    pub fn act(&self, values: &[f64], rng: &mut ChaCha8Rng) -> &[Option<Sign>] {
        let state = self.discretiser.state(values);
        let idx = match self.q.rows.get(&state) {
            Some(row) => argmax(row, rng),
            None => rng.random_range(0..self.actions.len()),
        };
        &self.actions[idx]
    }

    /// Runs the policy in `world` (each decision held for the training's
    /// [`RlOptions::hold_steps`]) until `goal` holds, the world ends the episode, or `max_steps`
    /// steps are spent. Returns the steps it took to the goal (0 when it holds at the start), or
    /// `None`. `seed` seeds the ties.
    pub fn run<W: World>(
        &self,
        mut world: W,
        goal: &impl Fn(&[f64]) -> bool,
        max_steps: u64,
        seed: u64,
    ) -> Result<Option<u64>, RlError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut values = vec![0.0; self.discretiser.bins().len()];
        fill(&mut values, &world.sense())?;
        let mut steps = 0u64;
        while !goal(&values) {
            if steps >= max_steps || world.episode_over() {
                return Ok(None);
            }
            let action = self.act(&values, &mut rng).to_vec();
            for _ in 0..self.hold_steps {
                world.step(&action);
                steps += 1;
                fill(&mut values, &world.sense())?;
                if goal(&values) || steps >= max_steps || world.episode_over() {
                    break;
                }
            }
        }
        Ok(Some(steps))
    }

    /// Runs the policy once from each world (start pose) in turn, as [`Greedy::run`] with the
    /// world's index as the seed of its ties, and returns the steps each took to the goal.
    pub fn evaluate<W: World>(
        &self,
        worlds: impl IntoIterator<Item = W>,
        goal: &impl Fn(&[f64]) -> bool,
        max_steps: u64,
    ) -> Result<Vec<Option<u64>>, RlError> {
        worlds
            .into_iter()
            .enumerate()
            .map(|(idx, world)| self.run(world, goal, max_steps, idx as u64))
            .collect()
    }
}
