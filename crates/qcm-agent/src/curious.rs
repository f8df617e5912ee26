//! The curious explorer: autonomous, model-driven exploration of any [`World`].
//!
//! Every so often it learns a model from what it has recorded so far. It then sets itself an
//! exploration goal and uses the planner on its own model to get there. Its aims, in the order
//! it pursues them:
//!
//! 1. **events it has rarely caused**: a change of a discrete value (from any value to any
//!    other) seen fewer than [`FEW_EVENTS`] times, from the value it has now. Through a row of
//!    its model that may give the change: reach the row's region, then try the row's actions.
//!    Before any row gives it, back to where it happened: to the values (over the times it
//!    happened) of the quantity that the steps from which the change could start were least
//!    often as near, then the actions most often taken then. A change seen but never undone (a
//!    latch) waits for the second half of an episode: causing it ends what can be explored
//!    before it. For the same reason every other change is counted apart under each value of
//!    the latches (a grip before the wall is gone and one after it are two events): what can
//!    only be explored before a latch (carrying an object to a wall that still stands) is
//!    sought before it, and not left to chance;
//! 2. **the edges of its experience**: beyond the least and the greatest value of each quantity
//!    seen with the discrete values it has now, as far as the variable's declared range goes.
//!    Events happen at edges (contact, limits), and how far a value goes may hang on a discrete
//!    state (a carried object that a wall stops). An edge is scored by the steps that were
//!    there, divided by how many edge widths of the declared range its goal opens unseen: a
//!    distance seen no nearer than 0.5 m, whose declared range goes down to 0, comes before one
//!    whose far end has just been pushed one width further. In a discrete state it has rarely
//!    been in (under [`RARE_CONTEXT`] of the steps), the edges come first;
//! 3. **landmarks it is unsure of**: the band of a landmark's uncertainty, trying each action;
//! 4. **states its model predicted wrongly**: where a row it was sure of was contradicted, back
//!    to the region of that state, with the same actions;
//! 5. **rows it has rarely seen** (never observed rows first), inside their region;
//! 6. **ranges it has rarely been in**.
//!
//! The first aim that has a goal is pursued, except that one time in four another one is, so
//! that no aim starves. A goal that stops coming nearer is set aside for a while (one the model
//! has no plan for, until the next relearning), one reached rests for a while. A rare event
//! ends the quest and calls for relearning, and so do enough surprises; a relearning waits only
//! until the trace has grown by a sixteenth since the last, which keeps the cost of relearning
//! from scratch linear in the trace's length. While it follows a plan, an action the plan has
//! turned to and fro at every step is held for a while, as a run holds it
//! ([`crate::AgentOptions::chatter_hold`]).
//!
//! It reads nothing but the world's observed values and its own model (the variables' kinds,
//! declared ranges and bearings, its learned relations): no simulator internals, no ground
//! truth, no variable by name.

use qcm_algebra::{Condition, Domain, Interval, Sign};
use qcm_drive::{Controller, Persistence};
use qcm_learn::{LearnOptions, Trace, learn};
use qcm_model::spec::{ModelSpec, RelationSpec};
use qcm_model::{Model, RegionIdx, Relation, VarId, VarKind};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};
use qcm_world::World;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::explore::{Babble, Chooser};
use crate::run::Chatter;

/// Steps between two relearnings (fewer after surprises and rare events).
const RELEARN_EVERY: usize = 400;
/// A relearning waits until the trace has grown by at least this fraction (one part in this
/// many) since the last: with 24,000 steps of the robot's world, 2.5 times less time than
/// relearning whenever called for, with as many presses and grips (seeds 1 to 6).
const RELEARN_GROWTH: usize = 16;
/// Surprises that bring relearning forward.
const SURPRISES_TO_RELEARN: u32 = 25;
/// Steps given to reach one goal before it is set aside.
const PATIENCE: u32 = 500;
/// Steps without coming nearer the goal after which it is set aside.
const STALL_STEPS: u32 = 150;
/// Rows after which a goal reached may be chosen again.
const REST_ROWS: usize = 300;
/// Steps the actions of a row are tried once its region is reached.
const TRY_STEPS: u32 = 25;
/// A change of a discrete value seen fewer times than this is an event worth causing again.
const FEW_EVENTS: u32 = 12;
/// A discrete state (the signs of every discrete value) that less than this share of the steps
/// were in is rare: there the edges come first.
const RARE_CONTEXT: f64 = 0.1;
/// Share of a quantity's seen range, at either end, that counts as its edge.
const EDGE_SHARE: f64 = 0.04;
/// An edge is sought while fewer than this many steps were there.
const EDGE_FEW: usize = 100;
/// A row is sought while it has fewer samples than this.
const ROW_FEW: u64 = 20;
/// A landmark is unsure when its uncertainty is more than this share of its variable's seen
/// range.
const LANDMARK_UNSURE: f64 = 0.02;
/// A row is sure enough to be surprised by when this share of its samples agree.
const SURE_PURITY: f64 = 0.9;
/// Surprising states kept to revisit.
const SURPRISES_KEPT: usize = 8;
/// Bins per continuous value for the novelty count.
const N_BINS: usize = 6;
/// How often a goal may be set aside (within [`FORGET_ROWS`]) before it is left alone; a goal
/// the model has no plan for at all waits only for the next relearning.
const SET_ASIDE_LIMIT: usize = 2;
/// Rows after which a goal set aside may be tried again.
const FORGET_ROWS: usize = 6000;
/// Chance that a quest is drawn from another aim than the first one that has a goal.
const OTHER_AIM: f64 = 0.25;
/// Steps an action's sign is held once the plan has turned it to and fro (as a run holds it by
/// default, see [`crate::AgentOptions::chatter_hold`]): a goal whose plan sends the robot back
/// and forth across a landmark would otherwise be set aside as stalled, and never reached.
const CHATTER_HOLD: u32 = 40;

/// Why a goal is worth pursuing, in the order of pursuit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Aim {
    Event,
    Edge,
    Landmark,
    Surprise,
    Row,
    Novelty,
}

/// What the explorer is after.
#[derive(Debug, Clone)]
struct Quest {
    aim: Aim,
    goal: Goal,
    /// The actions (indices into the world's actions) and the signs to try once the goal holds
    /// (empty: just being there is the point).
    try_actions: Vec<(usize, Sign)>,
    key: String,
}

impl Quest {
    /// Just getting a value there, for `aim`.
    fn to(aim: Aim, subgoal: Subgoal, key: String) -> Quest {
        Quest {
            aim,
            goal: Goal(vec![subgoal]),
            try_actions: Vec::new(),
            key,
        }
    }
}

/// How often one change of a discrete value has been seen, and where.
#[derive(Debug, Clone, PartialEq)]
struct ChangeSeen {
    var: VarId,
    from: Sign,
    change: Sign,
    /// The values of the latches (see [`Curious::is_latch`]) it was counted under: a change of
    /// another value is counted apart before and after each latch, since what can be explored
    /// before a latch must be explored before it.
    given: Vec<(VarId, Sign)>,
    count: u32,
    /// The rows before each time it happened (episode, row), the first [`FEW_EVENTS`].
    at: Vec<(usize, usize)>,
}

impl ChangeSeen {
    /// The latches' values it was counted under, as signs (empty when none).
    fn given_text(&self) -> String {
        self.given.iter().map(|(_, sign)| sign.as_char()).collect()
    }

    /// Whether the latches have the values it was counted under, at a step whose values
    /// `value` gives.
    fn holds_given(&self, value: impl Fn(VarId) -> Option<f64>) -> bool {
        self.given
            .iter()
            .all(|(var, sign)| value(*var).is_some_and(|x| Sign::of(x) == *sign))
    }
}

/// A step whose change contradicted the model's row: the values before it and the actions.
#[derive(Debug, Clone)]
struct Surprise {
    /// The variable whose change was predicted wrongly.
    target: String,
    /// The sensed values before the step, in the world's order.
    sensed: Vec<Option<f64>>,
    signs: Vec<Option<Sign>>,
}

/// What was sensed before a step and the actions taken, in the world's orders.
type Step = (Vec<Option<f64>>, Vec<Option<Sign>>);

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
    /// Changes of the discrete values, counted in the trace at the last relearning.
    changes: Vec<ChangeSeen>,
    surprises: u32,
    kept_surprises: Vec<Surprise>,
    relearn_now: bool,
    quest: Option<Quest>,
    steps_on_quest: u32,
    trying: u32,
    /// Goals set aside, with the trace's row count when they were.
    set_aside: Vec<(String, usize)>,
    /// Goals reached lately, with the trace's row count when they were.
    reached: Vec<(String, usize)>,
    /// Goals the model had no plan for, until the next relearning.
    unplanned: Vec<String>,
    /// Steps since the episode began, and the median length of the episodes recorded before.
    episode_step: usize,
    episode_rows: Option<usize>,
    /// How near the quest's goal has come (see [`Curious::distance`]) and when it last came
    /// nearer.
    nearest: (f64, u32),
    babble: Babble,
    babbling: u32,
    /// One controller per world action the learned model knows.
    controllers: Vec<Option<Controller>>,
    /// Per world action, the signs the plan asked lately and a hold against turning to and fro.
    chatter: Vec<Chatter>,
    /// What the last step's rows predicted: the variable (index into the world's) whose
    /// change was predicted, and the sign.
    predictions: Vec<(usize, Sign)>,
    /// The sensed values and the actions of the last step, for a surprise.
    last_step: Option<Step>,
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
            chatter: vec![Chatter::default(); actions.len()],
            actions,
            model: None,
            learned: None,
            learned_at: 0,
            changes: Vec::new(),
            surprises: 0,
            kept_surprises: Vec::new(),
            relearn_now: false,
            quest: None,
            steps_on_quest: 0,
            trying: 0,
            set_aside: Vec::new(),
            reached: Vec::new(),
            unplanned: Vec::new(),
            episode_step: 0,
            episode_rows: None,
            nearest: (f64::INFINITY, 0),
            babble: Babble::new(world),
            babbling: 200,
            predictions: Vec::new(),
            last_step: None,
        }
    }

    fn relearn(&mut self, trace: &Trace) {
        self.learned_at = trace.n_rows();
        self.surprises = 0;
        self.relearn_now = false;
        self.unplanned.clear();
        let mut lengths: Vec<usize> = trace.episodes.iter().map(Vec::len).collect();
        lengths.pop();
        lengths.sort_unstable();
        self.episode_rows = lengths.get(lengths.len() / 2).copied();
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
        self.changes = self
            .model
            .as_ref()
            .map_or_else(Vec::new, |model| changes_seen(model, trace));
    }

    /// Whether a goal was set aside too often lately.
    fn is_set_aside(&self, key: &str, now: usize) -> bool {
        self.set_aside
            .iter()
            .filter(|(k, at)| k == key && at + FORGET_ROWS > now)
            .count()
            >= SET_ASIDE_LIMIT
            || self.unplanned.iter().any(|k| k == key)
            || self
                .reached
                .iter()
                .any(|(k, at)| k == key && at + REST_ROWS > now)
    }

    /// How far the state is from a goal: per goal state not met, 1 for a discrete value, the
    /// gap to its range as a share of the value's seen range for a quantity (the short way
    /// round for an angle).
    fn distance(&self, model: &Model, goal: &Goal, sensed: &[Option<f64>], trace: &Trace) -> f64 {
        goal.0
            .iter()
            .map(|subgoal| {
                let var = model.var(subgoal.var());
                let Some(x) = self.value(sensed, &var.name) else {
                    return 1.0;
                };
                match subgoal.target() {
                    Target::Range(range) if var.kind == VarKind::State => {
                        let gap = |bound: f64| {
                            if var.angle {
                                qcm_model::wrap_deg(x - bound).abs()
                            } else {
                                (x - bound).abs()
                            }
                        };
                        let inside = if var.angle {
                            range.contains(qcm_model::wrap_deg(x))
                        } else {
                            range.contains(x)
                        };
                        if inside {
                            0.0
                        } else {
                            let span = seen_range(trace, &var.name).map_or(1.0, |(lo, hi)| hi - lo);
                            gap(range.min()).min(gap(range.max())) / span
                        }
                    }
                    Target::Sign(sign) if var.kind == VarKind::Discrete => {
                        f64::from(u8::from(Sign::of(x) != sign))
                    }
                    _ => 0.0,
                }
            })
            .sum()
    }

    /// The next goal: the best of the first aim that has one, or now and then of another.
    fn next_quest(
        &self,
        sensed: &[Option<f64>],
        trace: &Trace,
        rng: &mut ChaCha8Rng,
    ) -> Option<Quest> {
        let model = self.model.as_ref()?;
        let spec = self.learned.as_ref()?;
        let now = trace.n_rows();
        let mut best: Vec<(f64, Quest)> = Vec::new();
        let context = self.discrete_context(model, sensed, trace);
        let in_context = trace
            .episodes
            .iter()
            .flatten()
            .filter(|row| context.iter().all(|(col, s)| Sign::of(row[*col]) == *s))
            .count();
        // In a discrete state it has rarely been in, the explorer first sees how far each value
        // goes there.
        let rare_context = (in_context as f64) < RARE_CONTEXT * trace.n_rows() as f64;
        let candidates = self
            .event_quests(model, spec, sensed)
            .into_iter()
            .chain(self.replay_quests(model, trace, sensed))
            .chain(edge_quests(model, trace, &context))
            .chain(self.surprise_quests(model))
            .chain(self.row_quests(model, spec))
            .chain(self.landmark_quests(model, spec, trace))
            .chain(novelty_quests(model, trace));
        for (score, quest) in candidates {
            if self.is_set_aside(&quest.key, now) {
                continue;
            }
            match best.iter_mut().find(|(_, q)| q.aim == quest.aim) {
                Some(slot) if slot.0 <= score => {}
                Some(slot) => *slot = (score, quest),
                None => best.push((score, quest)),
            }
        }
        best.sort_by_key(|(_, q)| (!(rare_context && q.aim == Aim::Edge), q.aim));
        if best.is_empty() {
            return None;
        }
        let pick = if best.len() > 1 && rng.random_bool(OTHER_AIM) {
            rng.random_range(1..best.len())
        } else {
            0
        };
        Some(best.swap_remove(pick).1)
    }

    /// The world's action index of each of a relation's parents, if they are all actions.
    fn action_parents(&self, model: &Model, relation: &Relation) -> Option<Vec<usize>> {
        relation
            .parents
            .iter()
            .map(|p| self.actions.iter().position(|a| a == model.name(*p)))
            .collect()
    }

    /// Rows that may give a change seen fewer than [`FEW_EVENTS`] times, scored by how often it
    /// was seen (then by the row's impurity).
    fn event_quests(
        &self,
        model: &Model,
        spec: &ModelSpec,
        sensed: &[Option<f64>],
    ) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        for seen in self.rare_changes(model, sensed) {
            let Some(change) = model.var(seen.var).change else {
                continue;
            };
            let Some(relation) = model.relation_for(change) else {
                continue;
            };
            let Some(parents) = self.action_parents(model, relation) else {
                continue;
            };
            let relation_spec = spec_of(spec, model.name(change));
            for (region_idx, region) in relation.regions.iter().enumerate() {
                let conditions = &region.when.conditions;
                let on_var = conditions.iter().find(|(v, _)| *v == seen.var);
                if on_var.is_some_and(|(_, c)| !c.holds(f64::from(seen.from.value()))) {
                    continue;
                }
                let Some(mut goal) = region_goal(model, conditions) else {
                    continue;
                };
                if on_var.is_none() {
                    let Ok(start) = Subgoal::on(model, seen.var, Target::Sign(seen.from)) else {
                        continue;
                    };
                    goal.0.insert(0, start);
                }
                for (row, out) in region.table.rows() {
                    if !out.contains(seen.change) {
                        continue;
                    }
                    let row_text = Sign::format_row(&row);
                    let purity = relation_spec
                        .and_then(|r| r.regions.get(region_idx))
                        .and_then(|r| r.evidence.get(&row_text))
                        .map_or(0.0, |e| e.purity);
                    quests.push((
                        f64::from(seen.count) + (1.0 - purity),
                        Quest {
                            aim: Aim::Event,
                            goal: goal.clone(),
                            try_actions: parents.iter().copied().zip(row).collect(),
                            key: format!(
                                "event#{}#{}{}{}#{region_idx}#{row_text}",
                                model.name(seen.var),
                                seen.from,
                                seen.change,
                                seen.given_text(),
                            ),
                        },
                    ));
                }
            }
        }
        quests
    }

    /// Changes seen fewer than [`FEW_EVENTS`] times that start from the value their variable
    /// has now (one that must first be undone is not sought).
    fn rare_changes<'a>(
        &'a self,
        model: &'a Model,
        sensed: &'a [Option<f64>],
    ) -> impl Iterator<Item = &'a ChangeSeen> + 'a {
        let early = self.episode_rows.is_some_and(|n| self.episode_step < n / 2);
        self.changes.iter().filter(move |c| {
            c.count < FEW_EVENTS
                && !(early && self.is_latch(c))
                && self
                    .value(sensed, model.name(c.var))
                    .is_some_and(|x| Sign::of(x) == c.from)
                && c.holds_given(|var| self.value(sensed, model.name(var)))
        })
    }

    /// Whether a change has been seen but never undone: a latch, as far as the explorer knows.
    /// Causing it ends for the episode what can be explored before it (a wall gone for good
    /// leaves nothing to learn about the wall), so latches wait for the second half of an
    /// episode.
    fn is_latch(&self, change: &ChangeSeen) -> bool {
        is_latch(&self.changes, change)
    }

    /// Where a change seen fewer than [`FEW_EVENTS`] times happened, for changes no row of the
    /// model gives yet: back to the value that was most unusual there (the quantity that the
    /// steps from which the change could start were least often as near as they were at the
    /// change), with the change's start value, then the actions taken when it happened.
    fn replay_quests(
        &self,
        model: &Model,
        trace: &Trace,
        sensed: &[Option<f64>],
    ) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        let rows_of = |at: &[(usize, usize)]| -> Vec<&Vec<f64>> {
            at.iter()
                .filter_map(|(e, r)| trace.episodes.get(*e)?.get(*r))
                .collect()
        };
        for seen in self.rare_changes(model, sensed).filter(|c| c.count > 0) {
            let Some(from_col) = trace.column(model.name(seen.var)) else {
                continue;
            };
            let given = model
                .var(seen.var)
                .change
                .and_then(|c| model.relation_for(c))
                .is_some_and(|r| {
                    r.regions.iter().any(|region| {
                        region
                            .table
                            .rows()
                            .any(|(_, out)| out.contains(seen.change))
                    })
                });
            if given {
                continue;
            }
            let rows = rows_of(&seen.at);
            let mut best: Option<(f64, VarId, f64, f64)> = None;
            for id in model.observed() {
                let var = model.var(id);
                if var.kind != VarKind::State || var.angle {
                    continue;
                }
                let (Some(col), Some((lo, hi))) =
                    (trace.column(&var.name), seen_range(trace, &var.name))
                else {
                    continue;
                };
                // Among the steps from which the change could have started.
                let mut column: Vec<f64> = trace
                    .episodes
                    .iter()
                    .flatten()
                    .filter(|r| Sign::of(r[from_col]) == seen.from)
                    .map(|r| r[col])
                    .collect();
                column.sort_by(f64::total_cmp);
                let margin = (hi - lo) * EDGE_SHARE / 2.0;
                let near = |x: f64| {
                    column.partition_point(|v| *v <= x + margin)
                        - column.partition_point(|v| *v < x - margin)
                };
                // The share of the trace that was as near a value as the change's rows were.
                let outlying = rows.iter().map(|r| near(r[col]) as f64).sum::<f64>()
                    / (rows.len().max(1) * column.len().max(1)) as f64;
                let (min, max) = rows
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                        (a.min(r[col]), b.max(r[col]))
                    });
                if best.is_none_or(|b| outlying < b.0) {
                    best = Some((outlying, id, min - margin, max + margin));
                }
            }
            let Some((_, id, min, max)) = best else {
                continue;
            };
            let (Some(there), Ok(start)) = (
                ranged(model, id, min, max),
                Subgoal::on(model, seen.var, Target::Sign(seen.from)),
            ) else {
                continue;
            };
            // The actions most often taken at the change.
            let try_actions = self
                .actions
                .iter()
                .enumerate()
                .filter_map(|(i, name)| {
                    let col = trace.column(name)?;
                    let mut votes = [0u32; 3];
                    for r in &rows {
                        votes[usize::from((Sign::of(r[col]).value() + 1) as u8)] += 1;
                    }
                    let most = (0..3).max_by_key(|s| votes[*s])?;
                    Some((i, Sign::ALL[most]))
                })
                .collect();
            quests.push((
                f64::from(seen.count) + 0.5,
                Quest {
                    aim: Aim::Event,
                    goal: Goal(vec![start, there]),
                    try_actions,
                    key: format!(
                        "replay#{}#{}{}{}",
                        model.name(seen.var),
                        seen.from,
                        seen.change,
                        seen.given_text(),
                    ),
                },
            ));
        }
        quests
    }

    /// The regions and actions of steps the model predicted wrongly, newest first.
    fn surprise_quests(&self, model: &Model) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        for (age, surprise) in self.kept_surprises.iter().rev().enumerate() {
            let Some(relation) = model
                .id(&surprise.target)
                .and_then(|v| model.relation_for(v))
            else {
                continue;
            };
            let Some(region) = relation.active(|k| self.value(&surprise.sensed, model.name(k)))
            else {
                continue;
            };
            let Some(goal) = relation
                .region(region)
                .and_then(|r| region_goal(model, &r.when.conditions))
            else {
                continue;
            };
            let try_actions = surprise
                .signs
                .iter()
                .enumerate()
                .filter_map(|(i, s)| Some((i, (*s)?)))
                .collect();
            quests.push((
                age as f64,
                Quest {
                    aim: Aim::Surprise,
                    goal,
                    try_actions,
                    key: format!("surprise#{}#{region:?}", surprise.target),
                },
            ));
        }
        quests
    }

    /// Rows of relations whose parents are all actions, with fewer than [`ROW_FEW`] samples
    /// (rows never observed score 0).
    fn row_quests(&self, model: &Model, spec: &ModelSpec) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        for relation in model.relations() {
            let Some(parents) = self.action_parents(model, relation) else {
                continue;
            };
            if parents.is_empty() {
                continue;
            }
            let relation_spec = spec_of(spec, model.name(relation.target));
            for (region_idx, region) in relation.regions.iter().enumerate() {
                let Some(goal) = region_goal(model, &region.when.conditions) else {
                    continue;
                };
                for (row, _) in region.table.rows() {
                    let row_text = Sign::format_row(&row);
                    let support = relation_spec
                        .and_then(|r| r.regions.get(region_idx))
                        .and_then(|r| r.evidence.get(&row_text))
                        .map_or(0, |e| e.support);
                    if support >= ROW_FEW {
                        continue;
                    }
                    quests.push((
                        support as f64,
                        Quest {
                            aim: Aim::Row,
                            goal: goal.clone(),
                            try_actions: parents.iter().copied().zip(row).collect(),
                            key: format!(
                                "row#{}#{region_idx}#{row_text}",
                                model.name(relation.target)
                            ),
                        },
                    ));
                }
            }
        }
        quests
    }

    /// The bands of landmarks whose uncertainty is more than [`LANDMARK_UNSURE`] of their
    /// variable's seen range, in relations of one action: each sign of the action tried there,
    /// the least sure first.
    fn landmark_quests(&self, model: &Model, spec: &ModelSpec, trace: &Trace) -> Vec<(f64, Quest)> {
        let mut quests = Vec::new();
        for relation in model.relations() {
            let Some(parents) = self.action_parents(model, relation) else {
                continue;
            };
            let [action] = parents.as_slice() else {
                continue;
            };
            let Some(relation_spec) = spec_of(spec, model.name(relation.target)) else {
                continue;
            };
            for landmark in &relation_spec.landmarks {
                let Some((lo, hi)) = seen_range(trace, &landmark.var) else {
                    continue;
                };
                let unsure = landmark.error / (hi - lo);
                if unsure <= LANDMARK_UNSURE {
                    continue;
                }
                let (min, max) = (
                    (landmark.value - landmark.error).max(lo),
                    (landmark.value + landmark.error).min(hi),
                );
                let Some(subgoal) = model
                    .id(&landmark.var)
                    .and_then(|id| ranged(model, id, min, max))
                else {
                    continue;
                };
                for sign in model.signs_of(relation.parents[0]).iter() {
                    quests.push((
                        -unsure,
                        Quest {
                            aim: Aim::Landmark,
                            goal: Goal(vec![subgoal]),
                            try_actions: vec![(*action, sign)],
                            key: format!("landmark#{}#{}#{sign}", landmark.var, landmark.value),
                        },
                    ));
                }
            }
        }
        quests
    }

    /// The trace's column and the sign now of every discrete observed variable.
    fn discrete_context(
        &self,
        model: &Model,
        sensed: &[Option<f64>],
        trace: &Trace,
    ) -> Vec<(usize, Sign)> {
        model
            .observed()
            .filter(|id| model.var(*id).kind == VarKind::Discrete)
            .filter_map(|id| {
                let name = model.name(id);
                Some((trace.column(name)?, Sign::of(self.value(sensed, name)?)))
            })
            .collect()
    }

    /// The value of an observed variable in `sensed`, by name.
    fn value(&self, sensed: &[Option<f64>], name: &str) -> Option<f64> {
        let at = self.observed.iter().position(|n| n == name)?;
        sensed.get(at).copied().flatten()
    }

    /// Compares the last step's changes with what its rows predicted: a contradiction is a
    /// surprise, kept to revisit. A change of a discrete value seen rarely ends the quest (it
    /// got somewhere new) and brings relearning forward.
    fn check_step(&mut self, sensed: &[Option<f64>], trace: &Trace) {
        let Some(last) = trace.episodes.last().and_then(|e| e.last()) else {
            return;
        };
        let before = |name: &str| trace.column(name).map(|col| last[col]);
        for (at, predicted) in std::mem::take(&mut self.predictions) {
            let name = &self.observed[at];
            let (Some(was), Some(now)) = (before(name), sensed.get(at).copied().flatten()) else {
                continue;
            };
            if Sign::of_with_deadband(now - was, 1e-6) != predicted {
                self.surprises += 1;
                if let Some((sensed, signs)) = &self.last_step {
                    self.kept_surprises
                        .retain(|s| s.target != format!("d_{name}"));
                    self.kept_surprises.push(Surprise {
                        target: format!("d_{name}"),
                        sensed: sensed.clone(),
                        signs: signs.clone(),
                    });
                    if self.kept_surprises.len() > SURPRISES_KEPT {
                        self.kept_surprises.remove(0);
                    }
                }
            }
        }
        let Some(model) = &self.model else {
            return;
        };
        for seen in self.changes.iter().filter(|c| c.count < FEW_EVENTS) {
            let name = model.name(seen.var);
            let (Some(was), Some(now)) = (before(name), self.value(sensed, name)) else {
                continue;
            };
            let given = seen.holds_given(|var| before(model.name(var)));
            if given && Sign::of(was) == seen.from && Sign::of(now - was) == seen.change {
                self.relearn_now = true;
                self.quest = None;
            }
        }
    }

    /// Remembers what the active rows of relations driven by actions alone predict for the
    /// changes of their values under `signs`, where the rows are sure.
    fn predict(&mut self, model: &Model, state: &State, signs: &[Option<Sign>]) {
        self.predictions.clear();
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
            let Some(parents) = self.action_parents(model, relation) else {
                continue;
            };
            let Some(row) = parents
                .iter()
                .map(|i| signs.get(*i).copied().flatten())
                .collect::<Option<Vec<Sign>>>()
            else {
                continue;
            };
            let Some(RegionIdx::Listed(region)) = relation.active(|k| state.get(k)) else {
                continue;
            };
            // Only a row the model is sure of can surprise it.
            let sure = self
                .learned
                .as_ref()
                .and_then(|spec| spec_of(spec, model.name(change)))
                .and_then(|r| r.regions.get(region))
                .and_then(|r| r.evidence.get(&Sign::format_row(&row)))
                .is_some_and(|e| e.support >= ROW_FEW && e.purity >= SURE_PURITY);
            if let Some(predicted) = relation.regions[region]
                .table
                .eval(&row)
                .and_then(|s| s.single())
                .filter(|_| sure)
            {
                self.predictions.push((at, predicted));
            }
        }
    }

    /// Gives up the quest for now, counting it set aside unless it was done, and babbles.
    fn set_quest_aside(&mut self, quest: &Quest, done: bool, now: usize) {
        if done {
            self.reached.push((quest.key.clone(), now));
            self.reached.retain(|(_, at)| at + REST_ROWS > now);
        } else if self.steps_on_quest <= 1 {
            // No plan at all: the next model may have one.
            self.unplanned.push(quest.key.clone());
        } else {
            self.set_aside.push((quest.key.clone(), now));
            self.set_aside.retain(|(_, at)| at + FORGET_ROWS > now);
        }
        if quest.aim == Aim::Surprise {
            self.kept_surprises
                .retain(|s| !quest.key.starts_with(&format!("surprise#{}#", s.target)));
        }
        self.quest = None;
        self.babbling = 30;
    }
}

/// The learned relation of `target` in `spec`.
fn spec_of<'s>(spec: &'s ModelSpec, target: &str) -> Option<&'s RelationSpec> {
    spec.relations.iter().find(|r| r.target == target)
}

/// How often each change of each discrete value (from every value to every other) happens
/// between two rows of an episode. A change of a value that is not a latch is counted apart
/// under each combination of the latches' values it started from (see [`ChangeSeen::given`]).
fn changes_seen(model: &Model, trace: &Trace) -> Vec<ChangeSeen> {
    let discrete: Vec<(VarId, usize)> = model
        .observed()
        .filter(|var| model.var(*var).kind == VarKind::Discrete)
        .filter_map(|var| Some((var, trace.column(model.name(var))?)))
        .collect();
    let count = |var: VarId, col: usize, from: Sign, to: Sign, given: &[(usize, Sign)]| {
        let mut change = ChangeSeen {
            var,
            from,
            change: Sign::of(f64::from(to.value() - from.value())),
            given: Vec::new(),
            count: 0,
            at: Vec::new(),
        };
        for (episode, rows) in trace.episodes.iter().enumerate() {
            for (row, w) in rows.windows(2).enumerate() {
                let under = given.iter().all(|(c, sign)| Sign::of(w[0][*c]) == *sign);
                if under && Sign::of(w[0][col]) == from && Sign::of(w[1][col]) == to {
                    change.count = change.count.saturating_add(1);
                    if change.at.len() < FEW_EVENTS as usize {
                        change.at.push((episode, row));
                    }
                }
            }
        }
        change
    };
    let mut changes = Vec::new();
    for &(var, col) in &discrete {
        let signs = model.signs_of(var);
        for from in signs.iter() {
            for to in signs.iter().filter(|s| *s != from) {
                changes.push(count(var, col, from, to, &[]));
            }
        }
    }
    let latches: Vec<(VarId, usize)> = discrete
        .iter()
        .copied()
        .filter(|(var, _)| {
            changes
                .iter()
                .any(|c| c.var == *var && is_latch(&changes, c))
        })
        .collect();
    if latches.is_empty() {
        return changes;
    }
    // The combinations of the latches' values the trace has been in.
    let mut states: Vec<Vec<(usize, Sign)>> = Vec::new();
    for row in trace.episodes.iter().flatten() {
        let state: Vec<(usize, Sign)> = latches
            .iter()
            .map(|(_, c)| (*c, Sign::of(row[*c])))
            .collect();
        if !states.contains(&state) {
            states.push(state);
        }
    }
    let mut apart: Vec<ChangeSeen> = changes
        .iter()
        .filter(|c| latches.iter().any(|(v, _)| *v == c.var))
        .cloned()
        .collect();
    for &(var, col) in discrete.iter().filter(|d| !latches.contains(d)) {
        let signs = model.signs_of(var);
        for from in signs.iter() {
            for to in signs.iter().filter(|s| *s != from) {
                for state in &states {
                    let mut under = count(var, col, from, to, state);
                    under.given = latches
                        .iter()
                        .zip(state)
                        .map(|((var, _), (_, sign))| (*var, *sign))
                        .collect();
                    apart.push(under);
                }
            }
        }
    }
    apart
}

/// Whether `change` has been seen but never undone among `changes` (see [`Curious::is_latch`]).
fn is_latch(changes: &[ChangeSeen], change: &ChangeSeen) -> bool {
    let to = Sign::of(f64::from(change.from.value() + change.change.value()));
    change.count > 0
        && changes
            .iter()
            .filter(|c| c.var == change.var && c.from == to && c.change == -change.change)
            .all(|c| c.count == 0)
}

/// The least and the greatest value of a column, if they differ.
fn seen_range(trace: &Trace, name: &str) -> Option<(f64, f64)> {
    let col = trace.column(name)?;
    let (lo, hi) = trace
        .episodes
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), row| {
            (lo.min(row[col]), hi.max(row[col]))
        });
    (hi > lo).then_some((lo, hi))
}

/// Beyond both ends of every quantity's range as seen with the discrete values they have now
/// (not an angle's, which has none), scored by how many steps were at that end. An end at the
/// limit of the variable's declared range is sought again while fewer than [`EDGE_FEW`] steps
/// were there.
///
/// The edges are those of the discrete state the explorer is in: how far a value goes may hang
/// on it (a carried object that a wall stops, where without the wall it goes on), and only going
/// there again under each shows which.
fn edge_quests(
    model: &Model,
    trace: &Trace,
    sensed_context: &[(usize, Sign)],
) -> Vec<(f64, Quest)> {
    let mut quests = Vec::new();
    let in_context = |row: &&Vec<f64>| {
        sensed_context
            .iter()
            .all(|(col, s)| Sign::of(row[*col]) == *s)
    };
    let context: String = sensed_context.iter().map(|(_, s)| s.as_char()).collect();
    for id in model.observed() {
        let var = model.var(id);
        if var.kind != VarKind::State || var.angle {
            continue;
        }
        let (Some(col), Some((all_lo, all_hi))) =
            (trace.column(&var.name), seen_range(trace, &var.name))
        else {
            continue;
        };
        let (lo, hi) = trace
            .episodes
            .iter()
            .flatten()
            .filter(in_context)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), row| {
                (lo.min(row[col]), hi.max(row[col]))
            });
        if hi <= lo {
            continue;
        }
        let width = (all_hi - all_lo) * EDGE_SHARE;
        let (floor, ceiling) = match var.domain {
            Domain::Continuous(range) => (range.min(), range.max()),
            Domain::Signs(_) => (f64::NEG_INFINITY, f64::INFINITY),
        };
        // The goal lies beyond the edge: at the end of the variable's declared range if it has
        // one (as far as the world lets it go), else as far again as the edge is wide.
        let low = if floor.is_finite() {
            (floor, floor + width / 4.0)
        } else {
            (lo - width, lo - width / 4.0)
        };
        let high = if ceiling.is_finite() {
            (ceiling - width / 4.0, ceiling)
        } else {
            (hi + width / 4.0, hi + width)
        };
        for (end, edge, goal) in [
            ("low", (lo, lo + width), low),
            ("high", (hi - width, hi), high),
        ] {
            let there = trace
                .episodes
                .iter()
                .flatten()
                .filter(in_context)
                .filter(|row| {
                    (edge.0..=edge.1).contains(&row[col]) || (goal.0..=goal.1).contains(&row[col])
                })
                .count();
            let beyond = goal.1 < lo || goal.0 > hi;
            if !beyond && there >= EDGE_FEW {
                continue;
            }
            let Some(subgoal) = ranged(model, id, goal.0, goal.1) else {
                continue;
            };
            // How much unseen range the goal opens, in edge widths: an edge is worth more the
            // more of the declared range lies beyond it unseen.
            let unseen = if end == "low" {
                lo - goal.0
            } else {
                goal.1 - hi
            };
            let key = format!("edge#{}#{end}#{context}", var.name);
            quests.push((
                there as f64 / (1.0 + unseen.max(0.0) / width),
                Quest::to(Aim::Edge, subgoal, key),
            ));
        }
    }
    quests
}

/// Bins of continuous values, scored by how often the trace has been in them.
fn novelty_quests(model: &Model, trace: &Trace) -> Vec<(f64, Quest)> {
    let mut quests = Vec::new();
    for id in model.observed() {
        let var = model.var(id);
        if var.kind != VarKind::State {
            continue;
        }
        let (Some(col), Some((lo, hi))) = (trace.column(&var.name), seen_range(trace, &var.name))
        else {
            continue;
        };
        let width = (hi - lo) / N_BINS as f64;
        let mut counts = [0usize; N_BINS];
        for row in trace.episodes.iter().flatten() {
            counts[(((row[col] - lo) / width) as usize).min(N_BINS - 1)] += 1;
        }
        for (bin, count) in counts.iter().enumerate() {
            let (min, max) = (lo + width * bin as f64, lo + width * (bin + 1) as f64);
            let Some(subgoal) = ranged(model, id, min, max) else {
                continue;
            };
            let share = *count as f64 / trace.n_rows().max(1) as f64;
            let key = format!("bin#{}#{bin}", var.name);
            quests.push((share, Quest::to(Aim::Novelty, subgoal, key)));
        }
    }
    quests
}

/// The goal state `min <= var <= max`, if that is a range.
fn ranged(model: &Model, var: VarId, min: f64, max: f64) -> Option<Subgoal> {
    let range = Interval::new(min, max).ok()?;
    Subgoal::on(model, var, Target::Range(range)).ok()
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
        self.episode_step = 0;
        self.predictions.clear();
        self.last_step = None;
        self.babble.reset(rng);
    }

    fn choose(
        &mut self,
        sensed: &[Option<f64>],
        rng: &mut ChaCha8Rng,
        trace: &Trace,
    ) -> Vec<Option<Sign>> {
        self.episode_step += 1;
        self.check_step(sensed, trace);
        // Whatever calls for it, a relearning waits until the trace has grown by a share since
        // the last: each learns from scratch, so relearning costs the trace's length times the
        // number of relearnings, and waiting for a share keeps that linear in the length.
        let since = trace.n_rows().saturating_sub(self.learned_at);
        let due =
            (since >= RELEARN_EVERY || self.surprises >= SURPRISES_TO_RELEARN || self.relearn_now)
                && since >= trace.n_rows() / RELEARN_GROWTH;
        if due && trace.n_rows() > 100 {
            self.relearn(trace);
        }
        let signs = self.choose_signs(sensed, rng, trace);
        self.last_step = Some((sensed.to_vec(), signs.clone()));
        signs
    }
}

impl Curious {
    fn choose_signs(
        &mut self,
        sensed: &[Option<f64>],
        rng: &mut ChaCha8Rng,
        trace: &Trace,
    ) -> Vec<Option<Sign>> {
        if self.babbling > 0 {
            self.babbling -= 1;
            return self.babble.choose(sensed, rng, trace);
        }
        let Some(model) = self.model.clone() else {
            return self.babble.choose(sensed, rng, trace);
        };
        if self.quest.is_none() {
            self.quest = self.next_quest(sensed, trace, rng);
            self.steps_on_quest = 0;
            self.trying = 0;
            self.nearest = (f64::INFINITY, 0);
            self.chatter.fill_with(Chatter::default);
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
        let distance = self.distance(&model, &quest.goal, sensed, trace);
        if distance < self.nearest.0 - 1e-3 {
            self.nearest = (distance, self.steps_on_quest);
        }
        let stalled = self.steps_on_quest > self.nearest.1 + STALL_STEPS;
        let mut signs: Vec<Option<Sign>> = vec![None; self.actions.len()];
        if plan.attained {
            if self.trying < TRY_STEPS {
                self.trying += 1;
                for (action, sign) in &quest.try_actions {
                    signs[*action] = Some(*sign);
                }
            }
        } else if self.steps_on_quest < PATIENCE && !stalled {
            for ((slot, controller), chatter) in signs
                .iter_mut()
                .zip(&mut self.controllers)
                .zip(&mut self.chatter)
            {
                let asked = controller
                    .as_mut()
                    .and_then(|c| c.choose(&model, &plan))
                    .map(|c| c.sign);
                *slot = chatter.step(asked, CHATTER_HOLD).0;
            }
        }
        if signs.iter().any(Option::is_some) {
            self.predict(&model, &state, &signs);
            signs
        } else {
            self.set_quest_aside(&quest, plan.attained, trace.n_rows());
            self.babble.choose(sensed, rng, trace)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A door that, once opened, stays open (a latch), and a lamp switched on and off.
    fn model() -> Model {
        qcm_model::load_str(
            r#"(
                name: "door",
                actions: [(name: "push", values: "0+")],
                discretes: [
                    (name: "open", values: "0+"),
                    (name: "lamp", values: "0+"),
                ],
                relations: [],
            )"#,
            "door.ron",
        )
        .expect("the test model loads")
    }

    fn trace(rows: &[[f64; 3]]) -> Trace {
        let mut trace = Trace::new(vec!["push".into(), "open".into(), "lamp".into()]);
        trace.start_episode();
        for row in rows {
            trace.push(row.to_vec());
        }
        trace
    }

    fn count(changes: &[ChangeSeen], model: &Model, name: &str, given: &str) -> Vec<u32> {
        let var = model.id(name).expect("a variable of the test model");
        changes
            .iter()
            .filter(|c| c.var == var && c.given_text() == given)
            .map(|c| c.count)
            .collect()
    }

    #[test]
    fn a_change_is_counted_apart_before_and_after_a_latch() {
        let model = model();
        // The lamp goes on and off twice with the door shut (the second time off as the door
        // opens, never to shut: a change counts under the values it started from), then on
        // once more with the door open.
        let rows = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
        ];
        let changes = changes_seen(&model, &trace(&rows));
        // The door's own opening (0 to +) and shutting (+ to 0), counted over the whole trace.
        assert_eq!(count(&changes, &model, "open", ""), vec![1, 0]);
        // The lamp's changes (on, then off), with the door shut and with it open.
        assert_eq!(count(&changes, &model, "lamp", "0"), vec![2, 2]);
        assert_eq!(count(&changes, &model, "lamp", "+"), vec![1, 0]);
        assert!(count(&changes, &model, "lamp", "").is_empty());
    }

    #[test]
    fn without_a_latch_every_change_is_counted_over_the_whole_trace() {
        let model = model();
        // The door opens and shuts again: it is no latch.
        let rows = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 1.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let changes = changes_seen(&model, &trace(&rows));
        assert_eq!(count(&changes, &model, "open", ""), vec![1, 1]);
        assert_eq!(count(&changes, &model, "lamp", ""), vec![2, 1]);
    }
}
