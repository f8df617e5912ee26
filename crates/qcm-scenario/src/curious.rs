//! The curious policy: autonomous, model-driven exploration.
//!
//! Every so often the robot learns a model from what it has recorded so far. It then picks what
//! it knows least, and uses the planner on its own model to get there:
//!
//! - a truth-table row of the learned model with the least support (never observed rows first),
//!   inside its operating region: reach the region, then try the row's action;
//! - a part of a variable's range it has rarely been in: reach it.
//!
//! When the model fails to predict a step (the active row said one sign and another came), the
//! surprise brings the next relearning forward. When no plan reaches the chosen target within a
//! while, the target is set aside and the robot babbles for a moment.

use qcm_algebra::{Interval, Sign};
use qcm_drive::{Controller, Persistence};
use qcm_learn::{LearnOptions, Trace, learn};
use qcm_model::spec::ModelSpec;
use qcm_model::{Model, VarKind};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};
use qcm_sim::Observation;
use rand_chacha::ChaCha8Rng;

use crate::explore::{Babble, Chooser};
use crate::run::Scenario;

/// Steps between two relearnings (fewer after surprises).
const RELEARN_EVERY: usize = 400;
/// Surprises that bring relearning forward.
const SURPRISES_TO_RELEARN: u32 = 25;
/// Steps given to reach one target before it is set aside.
const PATIENCE: u32 = 500;
/// Steps an untried action is held once its region is reached.
const TRY_STEPS: u32 = 25;
/// Bins per continuous variable for the novelty count.
const N_BINS: usize = 6;

/// What the robot is after.
#[derive(Debug, Clone)]
struct Quest {
    goal: Goal,
    /// The action to try once the goal holds (`None`: just being there is the point).
    try_action: Option<Sign>,
    key: String,
}

pub(crate) struct Curious {
    schema: ModelSpec,
    action_name: String,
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
    controller: Option<Controller>,
    last_prediction: Option<(usize, Sign)>,
}

impl Curious {
    pub(crate) fn new(scenario: &Scenario, schema: ModelSpec) -> Curious {
        Curious {
            schema,
            action_name: scenario.model.name(scenario.action).to_owned(),
            model: None,
            learned: None,
            learned_at: 0,
            surprises: 0,
            quest: None,
            steps_on_quest: 0,
            trying: 0,
            set_aside: Vec::new(),
            babble: Babble::default(),
            babbling: 200,
            controller: None,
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
        self.controller = self
            .model
            .as_ref()
            .and_then(|m| m.id(&self.action_name))
            .map(|a| Controller::new(a, Persistence::SameSubgoal));
        self.quest = None;
    }

    /// The least-known thing worth a visit, skipping what was set aside too often.
    fn next_quest(&self, trace: &Trace) -> Option<Quest> {
        let model = self.model.as_ref()?;
        let spec_quests = self.row_quests(model);
        let novelty = self.novelty_quests(model, trace);
        spec_quests
            .into_iter()
            .chain(novelty)
            .filter(|(_, q)| {
                self.set_aside
                    .iter()
                    .filter(|(k, _)| *k == q.key)
                    .map(|(_, n)| *n)
                    .sum::<u32>()
                    < 2
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, q)| q)
    }

    /// Rows of the learned model, scored by their support (rows never observed score 0).
    fn row_quests(&self, model: &Model) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        let Some(spec) = &self.learned else {
            return quests;
        };
        for (relation, relation_spec) in model.relations().iter().zip(&spec.relations) {
            if relation.parents.len() != 1 || model.name(relation.parents[0]) != self.action_name {
                continue;
            }
            for (region_idx, (region, region_spec)) in relation
                .regions
                .iter()
                .zip(&relation_spec.regions)
                .enumerate()
            {
                let Some(goal) = region_goal(model, &region.when.conditions) else {
                    continue;
                };
                for sign in Sign::ALL {
                    let row = sign.to_string();
                    let support = region_spec
                        .evidence
                        .get(&row)
                        .map_or(0.0, |e| e.support as f64);
                    let key = format!("{}#{region_idx}#{sign}", model.name(relation.target));
                    quests.push((
                        support,
                        Quest {
                            goal: goal.clone(),
                            try_action: Some(sign),
                            key,
                        },
                    ));
                }
            }
        }
        quests
    }

    /// Bins of continuous variables, scored by how often the trace has been in them.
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

    /// Counts a surprise when the previous step's change contradicts the row the model used.
    fn check_prediction(&mut self, model: &Model, o: &Observation, trace: &Trace) {
        let Some((var_idx, predicted)) = self.last_prediction.take() else {
            return;
        };
        let Some(last) = trace.episodes.last().and_then(|e| e.last()) else {
            return;
        };
        let Some(id) = model.observed().nth(var_idx) else {
            return;
        };
        let (Some(col), Some(now)) = (trace.column(model.name(id)), o.get(model.name(id))) else {
            return;
        };
        let observed = Sign::of_with_deadband(now - last[col], 1e-6);
        if observed != predicted {
            self.surprises += 1;
        }
    }

    fn predict(&mut self, model: &Model, state: &State, sign: Sign) {
        self.last_prediction = None;
        for (var_idx, id) in model.observed().enumerate() {
            let Some(change) = model.var(id).change else {
                continue;
            };
            let Some(relation) = model.relation_for(change) else {
                continue;
            };
            if relation.parents.len() != 1 {
                continue;
            }
            let Some(region) = relation.active(|k| state.get(k)) else {
                continue;
            };
            if let Some(predicted) = relation
                .table(region)
                .and_then(|t| t.eval(&[sign]))
                .and_then(|s| s.single())
            {
                self.last_prediction = Some((var_idx, predicted));
                return;
            }
        }
    }
}

/// A goal that puts the state inside a region.
fn region_goal(
    model: &Model,
    conditions: &[(qcm_model::VarId, qcm_algebra::Condition)],
) -> Option<Goal> {
    let mut goal = Vec::new();
    for (var, condition) in conditions {
        let target = match condition {
            qcm_algebra::Condition::InRange(range) => Target::Range(*range),
            qcm_algebra::Condition::SignIn(signs) => Target::Sign(signs.single()?),
        };
        goal.push(Subgoal::on(model, *var, target).ok()?);
    }
    Some(Goal(goal))
}

impl Chooser for Curious {
    fn reset(&mut self, _: &mut ChaCha8Rng) {
        self.quest = None;
        self.last_prediction = None;
    }

    fn choose(&mut self, o: &Observation, rng: &mut ChaCha8Rng, trace: &Trace) -> Sign {
        let due = trace.n_rows() >= self.learned_at + RELEARN_EVERY
            || self.surprises >= SURPRISES_TO_RELEARN;
        if due && trace.n_rows() > 100 {
            self.relearn(trace);
        }
        if self.babbling > 0 {
            self.babbling -= 1;
            return self.babble.choose(o, rng, trace);
        }
        let Some(model) = self.model.clone() else {
            return self.babble.choose(o, rng, trace);
        };
        self.check_prediction(&model, o, trace);
        if self.quest.is_none() {
            self.quest = self.next_quest(trace);
            self.steps_on_quest = 0;
            self.trying = 0;
        }
        let Some(quest) = self.quest.clone() else {
            self.babbling = 60;
            return self.babble.choose(o, rng, trace);
        };
        let state = State::from_fn(&model, |name| o.get(name));
        let planner = Planner::with_options(
            &model,
            PlanOptions {
                anti_orbit_tolerance: Some(2.0),
                ..PlanOptions::default()
            },
        );
        let plan = planner.plan(&quest.goal, &state);
        self.steps_on_quest += 1;
        let sign = if plan.attained {
            match quest.try_action {
                Some(sign) if self.trying < TRY_STEPS => {
                    self.trying += 1;
                    Some(sign)
                }
                _ => None,
            }
        } else if self.steps_on_quest < PATIENCE {
            self.controller
                .as_mut()
                .and_then(|c| c.choose(&model, &plan))
                .map(|c| c.sign)
        } else {
            None
        };
        match sign {
            Some(sign) => {
                self.predict(&model, &state, sign);
                sign
            }
            None => {
                if !plan.attained || quest.try_action.is_none() {
                    let key = quest.key.clone();
                    match self.set_aside.iter_mut().find(|(k, _)| *k == key) {
                        Some(slot) => slot.1 += 1,
                        None => self.set_aside.push((key, 1)),
                    }
                }
                self.quest = None;
                self.babbling = 30;
                self.babble.choose(o, rng, trace)
            }
        }
    }
}
