//! The curious explorer: autonomous, model-driven exploration of any [`World`].
//!
//! Every so often it learns a model from what it has recorded so far. It then picks what it
//! knows least, and uses the planner on its own model to get there:
//!
//! - a truth-table row of the learned model with the least support (never observed rows first),
//!   inside its operating region: reach the region, then try the row's action;
//! - a part of a value's range it has rarely been in: reach it.
//!
//! When the model fails to predict a step (the active row said one sign and another came), the
//! surprise brings the next relearning forward. When no plan reaches the chosen target within a
//! while, the target is set aside and it babbles for a moment.
//!
//! It reads nothing but the world's observed values and its own model: no simulator internals,
//! no ground truth.

use qcm_algebra::{Condition, Interval, Sign};
use qcm_drive::{Controller, Persistence};
use qcm_learn::{LearnOptions, Trace, learn};
use qcm_model::spec::ModelSpec;
use qcm_model::{Model, VarId, VarKind};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};
use qcm_world::World;
use rand_chacha::ChaCha8Rng;

use crate::explore::{Babble, Chooser};

/// Steps between two relearnings (fewer after surprises).
const RELEARN_EVERY: usize = 400;
/// Surprises that bring relearning forward.
const SURPRISES_TO_RELEARN: u32 = 25;
/// Steps given to reach one target before it is set aside.
const PATIENCE: u32 = 500;
/// Steps an untried action is held once its region is reached.
const TRY_STEPS: u32 = 25;
/// Bins per continuous value for the novelty count.
const N_BINS: usize = 6;
/// How often a target may be set aside before it is given up.
const SET_ASIDE_LIMIT: u32 = 2;

/// What the explorer is after.
#[derive(Debug, Clone)]
struct Quest {
    goal: Goal,
    /// The action (index into the world's actions) and the sign to try once the goal holds
    /// (`None`: just being there is the point).
    try_action: Option<(usize, Sign)>,
    key: String,
}

/// The curious explorer (see the module documentation), a [`Chooser`] for
/// [`crate::explore_world`].
#[derive(Debug)]
pub struct Curious {
    schema: ModelSpec,
    /// The world's observed variables and actions, in its order.
    observed: Vec<String>,
    actions: Vec<String>,
    model: Option<Model>,
    learned: Option<ModelSpec>,
    learned_at: usize,
    surprises: u32,
    quest: Option<Quest>,
    steps_on_quest: u32,
    trying: u32,
    set_aside: Vec<(String, u32)>,
    babble: Babble,
    babbling: u32,
    /// One controller per world action the learned model knows.
    controllers: Vec<Option<Controller>>,
    /// The observed variable (index into the world's) whose change the last step's row
    /// predicted, and the sign.
    last_prediction: Option<(usize, Sign)>,
}

impl Curious {
    /// A curious explorer of `world`, learning models of `schema` (a model whose variables are
    /// kept and whose relations are learned).
    pub fn new(world: &impl World, schema: ModelSpec) -> Curious {
        let actions: Vec<String> = world.actions().into_iter().map(|a| a.name).collect();
        Curious {
            schema,
            observed: world.observed(),
            controllers: vec![None; actions.len()],
            actions,
            model: None,
            learned: None,
            learned_at: 0,
            surprises: 0,
            quest: None,
            steps_on_quest: 0,
            trying: 0,
            set_aside: Vec::new(),
            babble: Babble::new(world),
            babbling: 200,
            last_prediction: None,
        }
    }

    fn relearn(&mut self, trace: &Trace) {
        self.learned_at = trace.n_rows();
        self.surprises = 0;
        self.learned = learn(&self.schema, trace, &LearnOptions::default())
            .ok()
            .map(|l| l.spec);
        self.model = self
            .learned
            .as_ref()
            .and_then(|spec| Model::from_spec(spec).ok());
        self.controllers = self
            .actions
            .iter()
            .map(|name| {
                let id = self.model.as_ref()?.id(name)?;
                Some(Controller::new(id, Persistence::SameSubgoal))
            })
            .collect();
        self.quest = None;
    }

    /// The least-known thing worth a visit, skipping what was set aside too often.
    fn next_quest(&self, trace: &Trace) -> Option<Quest> {
        let model = self.model.as_ref()?;
        self.row_quests(model)
            .into_iter()
            .chain(self.novelty_quests(model, trace))
            .filter(|(_, q)| {
                self.set_aside
                    .iter()
                    .filter(|(k, _)| *k == q.key)
                    .map(|(_, n)| *n)
                    .sum::<u32>()
                    < SET_ASIDE_LIMIT
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, q)| q)
    }

    /// Rows of the learned model whose one parent is an action, scored by their support (rows
    /// never observed score 0).
    fn row_quests(&self, model: &Model) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        let Some(spec) = &self.learned else {
            return quests;
        };
        for (relation, relation_spec) in model.relations().iter().zip(&spec.relations) {
            let [parent] = relation.parents.as_slice() else {
                continue;
            };
            let Some(action) = self.actions.iter().position(|a| a == model.name(*parent)) else {
                continue;
            };
            for (region_idx, (region, region_spec)) in relation
                .regions
                .iter()
                .zip(&relation_spec.regions)
                .enumerate()
            {
                let Some(goal) = region_goal(model, &region.when.conditions) else {
                    continue;
                };
                for sign in model.signs_of(*parent).iter() {
                    let support = region_spec
                        .evidence
                        .get(&sign.to_string())
                        .map_or(0.0, |e| e.support as f64);
                    let key = format!("{}#{region_idx}#{sign}", model.name(relation.target));
                    quests.push((
                        support,
                        Quest {
                            goal: goal.clone(),
                            try_action: Some((action, sign)),
                            key,
                        },
                    ));
                }
            }
        }
        quests
    }

    /// Bins of continuous values, scored by how often the trace has been in them.
    fn novelty_quests(&self, model: &Model, trace: &Trace) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        for id in model.observed() {
            let var = model.var(id);
            if var.kind != VarKind::State {
                continue;
            }
            let Some(col) = trace.column(&var.name) else {
                continue;
            };
            let values: Vec<f64> = trace
                .episodes
                .iter()
                .flatten()
                .map(|row| row[col])
                .collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                });
            if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let width = (hi - lo) / N_BINS as f64;
            let mut counts = [0usize; N_BINS];
            for v in &values {
                counts[(((v - lo) / width) as usize).min(N_BINS - 1)] += 1;
            }
            for (bin, count) in counts.iter().enumerate() {
                let (min, max) = (lo + width * bin as f64, lo + width * (bin + 1) as f64);
                let Ok(range) = Interval::new(min, max) else {
                    continue;
                };
                let Ok(subgoal) = Subgoal::new(model, &var.name, Target::Range(range)) else {
                    continue;
                };
                let score = *count as f64 / values.len().max(1) as f64 * 100.0;
                quests.push((
                    score,
                    Quest {
                        goal: Goal(vec![subgoal]),
                        try_action: None,
                        key: format!("{}#{bin}", var.name),
                    },
                ));
            }
        }
        quests
    }

    /// The value of an observed variable now, by name.
    fn value(&self, sensed: &[Option<f64>], name: &str) -> Option<f64> {
        let at = self.observed.iter().position(|n| n == name)?;
        sensed.get(at).copied().flatten()
    }

    /// Counts a surprise when the previous step's change contradicts the row the model used.
    fn check_prediction(&mut self, sensed: &[Option<f64>], trace: &Trace) {
        let Some((at, predicted)) = self.last_prediction.take() else {
            return;
        };
        let Some(last) = trace.episodes.last().and_then(|e| e.last()) else {
            return;
        };
        let name = &self.observed[at];
        let (Some(col), Some(now)) = (trace.column(name), sensed.get(at).copied().flatten()) else {
            return;
        };
        if Sign::of_with_deadband(now - last[col], 1e-6) != predicted {
            self.surprises += 1;
        }
    }

    /// Remembers what the active row of the first relation driven by one action alone predicts
    /// for the change of its value under `signs`.
    fn predict(&mut self, model: &Model, state: &State, signs: &[Option<Sign>]) {
        self.last_prediction = None;
        for id in model.observed() {
            let (Some(change), Some(at)) = (
                model.var(id).change,
                self.observed.iter().position(|n| n == model.name(id)),
            ) else {
                continue;
            };
            let Some(relation) = model.relation_for(change) else {
                continue;
            };
            let [parent] = relation.parents.as_slice() else {
                continue;
            };
            let Some(sign) = self
                .actions
                .iter()
                .position(|a| a == model.name(*parent))
                .and_then(|i| signs.get(i).copied().flatten())
            else {
                continue;
            };
            let Some(region) = relation.active(|k| state.get(k)) else {
                continue;
            };
            if let Some(predicted) = relation
                .table(region)
                .and_then(|t| t.eval(&[sign]))
                .and_then(|s| s.single())
            {
                self.last_prediction = Some((at, predicted));
                return;
            }
        }
    }

    /// Gives up the quest for now, counting it set aside unless it was done, and babbles.
    fn set_quest_aside(&mut self, quest: &Quest, done: bool) {
        if !done {
            match self.set_aside.iter_mut().find(|(k, _)| *k == quest.key) {
                Some(slot) => slot.1 += 1,
                None => self.set_aside.push((quest.key.clone(), 1)),
            }
        }
        self.quest = None;
        self.babbling = 30;
    }
}

/// A goal that puts the state inside a region.
fn region_goal(model: &Model, conditions: &[(VarId, Condition)]) -> Option<Goal> {
    let mut goal = Vec::new();
    for (var, condition) in conditions {
        let target = match condition {
            Condition::InRange(range) => Target::Range(*range),
            Condition::SignIn(signs) => Target::Sign(signs.single()?),
        };
        goal.push(Subgoal::on(model, *var, target).ok()?);
    }
    Some(Goal(goal))
}

impl Chooser for Curious {
    fn reset(&mut self, rng: &mut ChaCha8Rng) {
        self.quest = None;
        self.last_prediction = None;
        self.babble.reset(rng);
    }

    fn choose(
        &mut self,
        sensed: &[Option<f64>],
        rng: &mut ChaCha8Rng,
        trace: &Trace,
    ) -> Vec<Option<Sign>> {
        let due = trace.n_rows() >= self.learned_at + RELEARN_EVERY
            || self.surprises >= SURPRISES_TO_RELEARN;
        if due && trace.n_rows() > 100 {
            self.relearn(trace);
        }
        if self.babbling > 0 {
            self.babbling -= 1;
            return self.babble.choose(sensed, rng, trace);
        }
        let Some(model) = self.model.clone() else {
            return self.babble.choose(sensed, rng, trace);
        };
        self.check_prediction(sensed, trace);
        if self.quest.is_none() {
            self.quest = self.next_quest(trace);
            self.steps_on_quest = 0;
            self.trying = 0;
        }
        let Some(quest) = self.quest.clone() else {
            self.babbling = 60;
            return self.babble.choose(sensed, rng, trace);
        };
        let state = State::from_fn(&model, |name| self.value(sensed, name));
        let planner = Planner::with_options(
            &model,
            PlanOptions {
                anti_orbit_tolerance: Some(2.0),
                ..PlanOptions::default()
            },
        );
        let plan = planner.plan(&quest.goal, &state);
        self.steps_on_quest += 1;
        let mut signs: Vec<Option<Sign>> = vec![None; self.actions.len()];
        if plan.attained {
            if let Some((action, sign)) = quest.try_action
                && self.trying < TRY_STEPS
            {
                self.trying += 1;
                signs[action] = Some(sign);
            }
        } else if self.steps_on_quest < PATIENCE {
            for (slot, controller) in signs.iter_mut().zip(&mut self.controllers) {
                *slot = controller
                    .as_mut()
                    .and_then(|c| c.choose(&model, &plan))
                    .map(|c| c.sign);
            }
        }
        if signs.iter().any(Option::is_some) {
            self.predict(&model, &state, &signs);
            signs
        } else {
            self.set_quest_aside(&quest, plan.attained && quest.try_action.is_some());
            self.babble.choose(sensed, rng, trace)
        }
    }
}
