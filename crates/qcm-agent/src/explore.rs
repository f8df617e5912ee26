//! Exploring a world: a policy chooses the actions, and every step is recorded as a trace row
//! for the learner (the actions taken, then every observed variable of the model).

use qcm_algebra::Sign;
use qcm_learn::Trace;
use qcm_model::Model;
use qcm_world::World;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::bind::Binding;

/// A source of actions while exploring.
pub trait Chooser {
    /// One sign (or none: idle) per action of the world, in the world's order, from the values
    /// sensed now (in the world's order) and the trace so far.
    fn choose(
        &mut self,
        sensed: &[Option<f64>],
        rng: &mut ChaCha8Rng,
        trace: &Trace,
    ) -> Vec<Option<Sign>>;
    /// A new episode begins.
    fn reset(&mut self, rng: &mut ChaCha8Rng);
}

/// Babbling: each action takes a random sign it can take and holds it for a random 10 to 90
/// steps, independently of the others.
#[derive(Debug, Clone, Default)]
pub struct Babble {
    /// Per action: the sign held and the steps left.
    held: Vec<(Sign, u32)>,
    /// The signs each action can take, in the world's order.
    signs: Vec<Vec<Sign>>,
}

impl Babble {
    /// A babbler for a world's actions.
    pub fn new(world: &impl World) -> Babble {
        let signs: Vec<Vec<Sign>> = world
            .actions()
            .iter()
            .map(|a| a.signs.iter().collect())
            .collect();
        Babble {
            held: vec![(Sign::Zero, 0); signs.len()],
            signs,
        }
    }
}

impl Chooser for Babble {
    fn choose(
        &mut self,
        _sensed: &[Option<f64>],
        rng: &mut ChaCha8Rng,
        _trace: &Trace,
    ) -> Vec<Option<Sign>> {
        for (held, signs) in self.held.iter_mut().zip(&self.signs) {
            if held.1 == 0 && !signs.is_empty() {
                *held = (
                    signs[rng.random_range(0..signs.len())],
                    rng.random_range(10..90u32),
                );
            }
            held.1 = held.1.saturating_sub(1);
        }
        self.held.iter().map(|(sign, _)| Some(*sign)).collect()
    }

    fn reset(&mut self, _rng: &mut ChaCha8Rng) {
        for held in &mut self.held {
            held.1 = 0;
        }
    }
}

/// Records `steps` steps of exploration in episodes of `episode_steps`, each in a world that
/// `new_episode` builds (a random start, say; its error ends the exploration), with every random
/// choice drawn from `seed`.
///
/// The trace's columns are the model's action variables, then its observed variables (its
/// schema's order); a missing observation is written as its last value in the episode (the
/// first row of an episode needs every value). Each episode ends with a row of the state its
/// last step led to (with no action), so `steps` steps give `steps` changes to learn from. `progress` is told the steps done so far.
pub fn explore_world<W: World, E>(
    model: &Model,
    binding: &Binding,
    mut new_episode: impl FnMut(&mut ChaCha8Rng) -> Result<W, E>,
    chooser: &mut dyn Chooser,
    (steps, episode_steps, seed): (u64, u64, u64),
    progress: &mut dyn FnMut(u64),
) -> Result<Trace, E> {
    let columns: Vec<String> = model
        .actions()
        .chain(model.observed())
        .map(|id| model.name(id).to_owned())
        .collect();
    let mut trace = Trace::new(columns);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut done = 0u64;
    while done < steps {
        let mut world = new_episode(&mut rng)?;
        trace.step_s = Some(world.step_s());
        chooser.reset(&mut rng);
        trace.start_episode();
        let mut last: Vec<Option<f64>> = vec![None; binding.observed.len()];
        let sense = |world: &mut W, last: &mut Vec<Option<f64>>| {
            let sensed = world.sense();
            for (slot, (_, index)) in last.iter_mut().zip(&binding.observed) {
                if let Some(value) = sensed.get(*index).copied().flatten() {
                    *slot = Some(value);
                }
            }
            sensed
        };
        let row = |signs: &[Option<Sign>], last: &[Option<f64>]| -> Vec<f64> {
            let mut row: Vec<f64> = model
                .actions()
                .map(|id| {
                    let at = binding.actions.iter().position(|a| *a == Some(id));
                    let sign = at.and_then(|i| signs.get(i).copied().flatten());
                    f64::from(sign.map_or(0, Sign::value))
                })
                .collect();
            row.extend(last.iter().map(|v| v.unwrap_or(0.0)));
            row
        };
        for _ in 0..episode_steps.min(steps - done) {
            let sensed = sense(&mut world, &mut last);
            let signs = chooser.choose(&sensed, &mut rng, &trace);
            trace.push(row(&signs, &last));
            world.step(&signs);
            done += 1;
            progress(done);
            if world.episode_over() {
                break;
            }
        }
        // Where the last step led: the episode's final state, with nothing more done.
        sense(&mut world, &mut last);
        trace.push(row(&[], &last));
    }
    Ok(trace)
}
