//! The closed loop over a world: sense, plan, choose one sign per action variable, act, and
//! record the subgoal chain.

use qcm_algebra::{Condition, Domain, Interval, OperatingRegion, Sign, SignSet};
use qcm_drive::{Choice, Controller, Persistence};
use qcm_model::{Model, RegionIdx, RelId, VarId, VarKind};
use qcm_plan::{Goal, Plan, PlanOptions, Planner, Replanner, State, explain, why_not};
use qcm_world::World;

use crate::bind::Binding;
use crate::chain::{ActionSign, ChainEntry};

/// Options of the loop; every field documents its default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentOptions {
    /// The planner's options (default: [`PlanOptions::default`]; the loop sets `step_s` from
    /// the world when it is `None`).
    pub plan: PlanOptions,
    /// When a controller keeps its previous sign (default [`Persistence::SameSubgoal`]).
    pub persistence: Persistence,
    /// Revising the model as it runs (default `Some(2)`): when a discrete value changes under a
    /// row of an action's that its region says cannot change it that way (a turn that presses
    /// the bumper where the model says turns press nothing), and the same happens this many
    /// times at the same place, the row may give that sign there from then on, for the rest of
    /// the run ([`AgentRun::revisions`]). The place is qualitative: every relation's active
    /// region, on the variables the step held still (a turn sweeps the bearings, not the
    /// distances); and the revision holds only near where the change was last seen (within
    /// [`PLACE_S`] of the fastest change of each quantity held still), in a narrowed copy of
    /// the region listed before it ([`Model::widen_within`]). A change
    /// that no action is a parent of (a reflex, a latch, the world's perturbation) is not
    /// revised. The other way round too: where a row of an action's is sure to change a
    /// discrete value (a press, a grip) at a rate learned from samples (the row's evidence; a
    /// hand-written rate is not tested), and the run has worked that row in
    /// that region, in all, so long without the change that its rate makes the wait unlikely
    /// (under 1% for events that come at that rate at random, [`MISSED`]), the row may give 0
    /// from then on (the planner no longer counts on it there), as long as another row or region
    /// still gives that change for sure. And a quantity that an action moves against every
    /// sign of its row, steadily, for longer than noise can fake ([`FLOW_WINDOW_S`],
    /// [`FLOW_SHARE`], [`FLOW_STEADY`]; a carried object driven away from where the model says
    /// driving brings it), is a surprise too, revised only over the values the stretch went
    /// through. `None` never revises.
    pub revise_after: Option<u32>,
    /// Holding on against turning to and fro (default 40 steps; 0 never holds): when an action's
    /// sign has been the opposite of the step before at each of the last [`CHATTER_STEPS`]
    /// steps (turn left, turn right, turn left, ...) and the plan reverses it once more, the run
    /// keeps the sign asked then for this many more steps, whatever the plan asks, as long as
    /// the plan asks that action for some sign ([`AgentRun::holds`]). Two subgoals whose regions each send the robot into the other's
    /// (a bearing between two regions on either side of ahead, one reachable only through a
    /// stretch where a learned model never saw that turn) otherwise hold it there for the rest
    /// of the run; a plan that is not of two minds never reverses an action at every step.
    pub chatter_hold: u32,
    /// Steps after which the run stops and fails (default 3000).
    pub max_steps: u64,
    /// Whether a plan is reused while the abstract state stays the same (default `true`; see
    /// [`Replanner`]): the run is the same either way, `false` plans in full at every step (the
    /// reference, and the speed it is measured against).
    pub reuse_plans: bool,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions {
            plan: PlanOptions::default(),
            persistence: Persistence::default(),
            revise_after: Some(2),
            chatter_hold: 40,
            max_steps: 3000,
            reuse_plans: true,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every goal state held.
    Attained,
    /// The step budget ran out first.
    BudgetSpent,
    /// The planner found no action and nothing the world does by itself.
    NoPlan,
    /// The world ended the episode first.
    EpisodeOver,
}

impl Outcome {
    /// The outcome as the reports write it.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Attained => "goal attained",
            Outcome::BudgetSpent => "step budget spent",
            Outcome::NoPlan => "no plan",
            Outcome::EpisodeOver => "episode over",
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentRun {
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u64,
    /// Every change of the active subgoal or of the actions, as it happened (fold it with
    /// [`crate::fold_corrections`] for the paper's reading).
    pub chain: Vec<ChainEntry>,
    /// When there was no plan: why, one line per blocked branch.
    pub why_not: Vec<String>,
    /// Steps at which a sensed value was missing and its last value stood in for it.
    pub n_missing: u64,
    /// The revisions of the model made while running ([`AgentOptions::revise_after`]), in order.
    pub revisions: Vec<Revision>,
    /// The holds against turning to and fro ([`AgentOptions::chatter_hold`]), in order.
    pub holds: Vec<Hold>,
}

/// How many steps in a row an action's sign must reverse before the run holds it (see
/// [`AgentOptions::chatter_hold`]).
pub const CHATTER_STEPS: usize = 6;

/// A hold against turning to and fro: from `step` on, `action` kept `sign` (see
/// [`AgentOptions::chatter_hold`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The step at which the hold began.
    pub step: u64,
    /// The action held.
    pub action: VarId,
    /// The sign it kept.
    pub sign: Sign,
}

/// Per action, the signs of the last steps and a hold in progress (see
/// [`AgentOptions::chatter_hold`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Chatter {
    /// The signs executed at the last [`CHATTER_STEPS`] steps, oldest first.
    last: std::collections::VecDeque<Option<Sign>>,
    /// Steps of the hold left, and the sign held.
    hold: (u32, Option<Sign>),
}

impl Chatter {
    /// The sign to execute when the plan asks for `asked`: the held one during a hold. A hold of
    /// the sign asked now begins (returning `true`) where it reverses the last sign once more,
    /// after the signs reversed at each of the last [`CHATTER_STEPS`] steps.
    pub(crate) fn step(&mut self, asked: Option<Sign>, hold_for: u32) -> (Option<Sign>, bool) {
        let mut began = false;
        let sign = match asked {
            Some(_) if self.hold.0 > 0 => {
                self.hold.0 -= 1;
                self.hold.1
            }
            Some(now) => {
                let reverses = self.last.len() == CHATTER_STEPS
                    && now != Sign::Zero
                    && self
                        .last
                        .iter()
                        .rev()
                        .enumerate()
                        .all(|(j, s)| *s == Some(if j % 2 == 0 { -now } else { now }));
                if reverses && hold_for > 0 {
                    self.hold = (hold_for, Some(now));
                    began = true;
                }
                Some(now)
            }
            None => None,
        };
        if self.last.len() == CHATTER_STEPS {
            self.last.pop_front();
        }
        self.last.push_back(sign);
        (sign, began)
    }
}

/// A row of the model revised while running: it may give `sign` from `step` on.
#[derive(Debug, Clone, PartialEq)]
pub struct Revision {
    /// The step after which it was made.
    pub step: u64,
    /// The relation.
    pub relation: RelId,
    /// Its region, in the model the run started with.
    pub region: RegionIdx,
    /// The row (one sign per parent).
    pub row: Vec<Sign>,
    /// The sign it may give too.
    pub sign: Sign,
    /// Where it may give it, when not over the whole region: the part of the region at the
    /// place it was seen, near where it was last seen (the conditions of the revised copy).
    pub within: Option<OperatingRegion<VarId>>,
}

/// Runs the closed loop on `world` until the goal holds, the plan runs out, the episode ends or
/// the budget is spent. `on_step(world, entry)` is called after every step with the index of the
/// chain entry active at that step.
///
/// A missing observation is planned with its last value (the world said nothing new); while a
/// value has never been seen, the agent waits (every action idle) for it.
///
/// The plan is made again only when the abstract state changes ([`Replanner`]), and only as far
/// as the controllers read it: the choices, and so the run, are those of planning every step
/// ([`AgentOptions::reuse_plans`]).
pub fn run<W: World>(
    world: &mut W,
    binding: &Binding,
    model: &Model,
    goal: &Goal,
    options: &AgentOptions,
    mut on_step: impl FnMut(&W, Option<usize>),
) -> AgentRun {
    let mut plan_options = options.plan;
    if plan_options.step_s.is_none() {
        plan_options.step_s = Some(world.step_s());
    }
    // The model as revised so far (copied at the first revision), and the surprises seen with
    // how often.
    let mut current = std::borrow::Cow::Borrowed(model);
    let mut surprises = Surprises::default();
    let mut waits = Waits::default();
    let mut flows = Flows::default();
    let mut revisions = Vec::new();
    // For each relation, the region of `model` each of its listed regions is, or is part of
    // (a revision where it was seen lists a narrowed copy of a region).
    let mut origin: Vec<Vec<usize>> = model
        .relations()
        .iter()
        .map(|r| (0..r.regions.len()).collect())
        .collect();
    let mut holds = Vec::new();
    let mut chatter = vec![Chatter::default(); binding.actions.len()];
    // The state and the signs of the last step (buffers kept from step to step).
    let mut prev = State::from_fn(model, |_| None);
    let mut prev_signs: Vec<Option<Sign>> = Vec::new();
    let actions: Vec<Option<VarId>> = binding.actions.clone();
    let mut controllers: Vec<Option<Controller>> = actions
        .iter()
        .map(|a| a.map(|id| Controller::new(id, options.persistence)))
        .collect();
    // The state planned with: every observed value's last report (none until the first).
    let mut state = State::from_fn(model, |_| None);
    // The controllers as they were before choosing (to choose again from a whole plan), and
    // whether each chose last time (had a choice it may keep).
    let mut saved = controllers.clone();
    let mut had_choice = vec![false; controllers.len()];
    let mut chain: Vec<ChainEntry> = Vec::new();
    let mut last_var: Option<VarId> = None;
    let mut steps = 0u64;
    let mut n_missing = 0u64;
    let mut why = Vec::new();
    let outcome = 'run: loop {
        let revision = {
            let model: &Model = &current;
            let planner = Planner::with_options(model, plan_options);
            let mut replanner = Replanner::new(&planner, goal);
            let choose =
                |controllers: &mut [Option<Controller>], plan: &Plan| -> Vec<Option<Choice>> {
                    controllers
                        .iter_mut()
                        .map(|c| c.as_mut().and_then(|c| c.choose(model, plan)))
                        .collect()
                };
            // Whether the last step's state and signs are held, for a surprise.
            let mut stepped = false;
            let outcome = loop {
                let sensed = world.sense();
                let mut missing = false;
                for (id, index) in &binding.observed {
                    match sensed.get(*index).copied().flatten() {
                        Some(value) => state.set(*id, value),
                        None => missing = true,
                    }
                }
                n_missing += u64::from(missing);
                let stepped_now = std::mem::take(&mut stepped);
                let step = Step {
                    model,
                    binding,
                    before: &prev,
                    after: &state,
                    signs: &prev_signs,
                    step_s: world.step_s(),
                };
                let against = if stepped_now && options.revise_after.is_some() {
                    flows.step(&step)
                } else {
                    None
                };
                if let Some(after) = options.revise_after
                    && stepped_now
                    && let Some((r, swept)) = surprise(model, binding, &prev, &state, &prev_signs)
                        .map(|r| (r, None))
                        .or(against.map(|(r, swept)| (r, Some(swept))))
                {
                    let still = held_still(model, binding, &prev, &prev_signs);
                    let place = place_of(model, &prev, &still);
                    if surprises.count(&r, &place) >= after {
                        // A flow's sign turns with what the step moves (a turn swings a carried
                        // load nearer on one side, away on the other): it is revised only over
                        // the values its stretch went through.
                        let swept = swept.map(|box_| moved_in(model, &box_, &still));
                        let within =
                            place
                                .and(&near(model, &prev, &still))
                                .and_then(|w| match &swept {
                                    Some(s) => w.and(s),
                                    None => Some(w),
                                });
                        break Err((r, Some(within.unwrap_or(place))));
                    }
                }
                if options.revise_after.is_some()
                    && stepped_now
                    && let Some(r) = waits.missed(&step)
                {
                    break Err((r, None));
                }
                // A value never seen yet has no last value to stand in for it: wait (idle) until
                // every observed variable has been reported once, within the budget.
                if binding
                    .observed
                    .iter()
                    .any(|(id, _)| state.get(*id).is_none())
                {
                    if steps >= options.max_steps {
                        break Ok(Outcome::BudgetSpent);
                    }
                    world.step(&vec![None; actions.len()]);
                    steps += 1;
                    on_step(world, chain.len().checked_sub(1));
                    continue;
                }
                let fresh;
                let (mut plan, complete) = if options.reuse_plans {
                    let known = replanner.known(&state);
                    (known.plan, known.complete)
                } else {
                    fresh = planner.plan(goal, &state);
                    (&fresh, true)
                };
                if plan.attained {
                    break Ok(Outcome::Attained);
                }
                if steps >= options.max_steps {
                    break Ok(Outcome::BudgetSpent);
                }
                if world.episode_over() {
                    break Ok(Outcome::EpisodeOver);
                }
                saved.clone_from(&controllers);
                let mut choices = choose(&mut controllers, plan);
                // Of a plan known only by its first proposals, a controller's choice stands when
                // it kept its last proposal (the first that matches, so one among them) or took
                // the first one with no last choice to keep (Off keeps none); otherwise the whole
                // plan is needed.
                let stands = |c: &Option<Choice>, had: &bool| {
                    c.as_ref().is_some_and(|c| {
                        c.persisted || options.persistence == Persistence::Off || !had
                    })
                };
                if !complete
                    && !choices
                        .iter()
                        .zip(&had_choice)
                        .all(|(c, had)| stands(c, had))
                {
                    controllers.clone_from(&saved);
                    plan = replanner.plan(&state);
                    choices = choose(&mut controllers, plan);
                }
                for (had, c) in had_choice.iter_mut().zip(&choices) {
                    *had = c.is_some();
                }
                let mut signs: Vec<_> =
                    choices.iter().map(|c| c.as_ref().map(|c| c.sign)).collect();
                for ((sign, chatter), action) in signs.iter_mut().zip(&mut chatter).zip(&actions) {
                    let (executed, began) = chatter.step(*sign, options.chatter_hold);
                    if let (true, Some(action), Some(sign)) = (began, action, executed) {
                        holds.push(Hold {
                            step: steps,
                            action: *action,
                            sign,
                        });
                    }
                    *sign = executed;
                }
                let first = choices.iter().flatten().next();
                if first.is_none() && !plan.blocked.is_empty() && plan.waiting.is_empty() {
                    why = plan.blocked.iter().map(|b| why_not(model, b)).collect();
                    break Ok(Outcome::NoPlan);
                }
                if let Some(choice) = first {
                    let active = choice.proposal.active_subgoal(model);
                    // The actions chosen, by name, compared with the last entry's without building
                    // a list.
                    let chosen = || {
                        actions
                            .iter()
                            .zip(&signs)
                            .filter_map(|(a, s)| Some((model.name((*a)?), (*s)?)))
                    };
                    match chain.last_mut() {
                        // A range and then the tighter target inside it on the same variable, with
                        // the same actions, is one stretch of behaviour: one entry, named after the
                        // subgoal that ends it.
                        Some(entry)
                            if last_var == Some(active.var())
                                && entry.actions.len() == chosen().count()
                                && (entry.actions.iter().zip(chosen())).all(
                                    |(a, (name, sign))| a.action == name && a.sign == sign,
                                ) =>
                        {
                            entry.target = active.target();
                        }
                        _ => chain.push(ChainEntry {
                            step: steps,
                            var: model.name(active.var()).to_owned(),
                            target: active.target(),
                            actions: chosen()
                                .map(|(action, sign)| ActionSign {
                                    action: action.to_owned(),
                                    sign,
                                })
                                .collect(),
                            says: explain(model, &choice.proposal),
                            corrections: 0,
                        }),
                    }
                    last_var = Some(active.var());
                }
                if options.revise_after.is_some() {
                    prev.clone_from(&state);
                    prev_signs.clone_from(&signs);
                    stepped = true;
                }
                world.step(&signs);
                steps += 1;
                on_step(world, chain.len().checked_sub(1));
            };
            match outcome {
                Ok(outcome) => break 'run outcome,
                Err(r) => r,
            }
        };
        let ((relation, region, row, sign), within) = revision;
        let RegionIdx::Listed(i) = region else {
            continue;
        };
        // A change seen against the model is revised where it was seen (`within`: the place the
        // surprises were counted at, near where the last one was), not over the whole region: a
        // turn that presses the bumper at a wall does not press it everywhere. A sure change
        // that did not come is revised over its region.
        let n_before = current.relation(relation).regions.len();
        let revised = match &within {
            Some(within) => current
                .to_mut()
                .widen_within(relation, region, &row, sign, within)
                .is_some(),
            None => current.to_mut().widen(relation, region, &row, sign),
        };
        // What the flows did so far was read against the model before the revision.
        flows = Flows::default();
        if !revised {
            continue;
        }
        let narrowed = current.relation(relation).regions.len() > n_before;
        if narrowed {
            // The narrowed copy is listed at `i`, the rest of the region after it.
            let of = &mut origin[relation.index()];
            of.insert(i, of[i]);
            surprises.shift(relation, i);
            waits.shift(relation, i);
        }
        revisions.push(Revision {
            step: steps,
            relation,
            region: RegionIdx::Listed(origin[relation.index()][i]),
            row,
            sign,
            within: within.map(|_| current.relation(relation).regions[i].when.clone()),
        });
    };
    AgentRun {
        outcome,
        steps,
        chain,
        why_not: why,
        n_missing,
        revisions,
        holds,
    }
}

/// A surprise: a relation, its region, a row and the sign seen.
type Surprise = (RelId, RegionIdx, Vec<Sign>, Sign);

/// The surprises of a run, each with the place it was seen at ([`place_of`]), and how often.
#[derive(Default)]
struct Surprises(Vec<(SeenIn, u32)>);

/// A surprise with the place it was seen at.
type SeenIn = (Surprise, OperatingRegion<VarId>);

/// `region` after a region was listed before it at index `at` of the relation `rel`.
fn shifted(rel: RelId, at: usize, (r, region): (RelId, RegionIdx)) -> RegionIdx {
    match region {
        RegionIdx::Listed(j) if r == rel && j >= at => RegionIdx::Listed(j + 1),
        other => other,
    }
}

/// For each variable (by index), whether the model says a step from `before` under the
/// actions' `signs` held it still: its change relation gives only 0 for the row the step worked
/// (or nothing in the model moves it).
fn held_still(
    model: &Model,
    binding: &Binding,
    before: &State,
    signs: &[Option<Sign>],
) -> Vec<bool> {
    model
        .ids()
        .map(|v| {
            let Some(relation) = model.var(v).change.and_then(|c| model.relation_for(c)) else {
                return true;
            };
            relation.active(|k| before.get(k)).is_some_and(|region| {
                row_of(binding, relation, before, signs)
                    .and_then(|row| relation.table(region)?.eval(&row))
                    .is_some_and(|out| out == SignSet::from(Sign::Zero))
            })
        })
        .collect()
}

/// Where a step from `before` was taken, qualitatively, as one region: every relation's active
/// region there, each condition kept only on a variable the step held `still` ([`held_still`]).
/// What the step itself moved it swept through, and is no place: a turn that pressed the bumper
/// at a wall did so at that wall, at whatever bearing the turn had reached.
fn place_of(model: &Model, before: &State, still: &[bool]) -> OperatingRegion<VarId> {
    model
        .relations()
        .iter()
        .filter_map(|rel| rel.region(rel.active(|v| before.get(v))?))
        .fold(OperatingRegion { conditions: vec![] }, |acc, r| {
            let held = OperatingRegion {
                conditions: r
                    .when
                    .conditions
                    .iter()
                    .filter(|(v, _)| still[v.index()])
                    .copied()
                    .collect(),
            };
            // Each holds at `before`, so together they do (closed ranges): never empty.
            acc.and(&held).unwrap_or(acc)
        })
}

/// How near to where a surprise was last seen a revision holds ([`AgentOptions::revise_after`]):
/// each quantity the step held still (but an angle) within what it moves in this many seconds
/// at the fastest rate the model declares for its change, either side of its value there.
pub const PLACE_S: f64 = 2.0;

/// The values near those at `before` of every (non-angle) quantity that a step from there held
/// `still`: within what its fastest declared rate of change covers in [`PLACE_S`]. A learned
/// model places a wall by few landmarks, if any; a place where the robot was seen is finer than
/// its qualitative cell. A quantity without a declared rate is not bounded.
fn near(model: &Model, before: &State, still: &[bool]) -> OperatingRegion<VarId> {
    let conditions = model
        .ids()
        .filter(|&v| {
            let var = model.var(v);
            var.kind == VarKind::State && !var.angle && still[v.index()]
        })
        .filter_map(|v| {
            let x = before.get(v)?;
            let relation = model.var(v).change.and_then(|c| model.relation_for(c))?;
            let rate = relation
                .regions
                .iter()
                .flat_map(|r| r.rates.iter().map(|(_, rate)| rate.per_s))
                .fold(0.0, f64::max);
            let d = rate * PLACE_S;
            let mut range = Interval::new(x - d, x + d).ok()?;
            if let Domain::Continuous(domain) = model.var(v).domain {
                range = range.intersection(&domain)?;
            }
            (rate > 0.0 && d.is_finite()).then_some((v, Condition::InRange(range)))
        })
        .collect();
    OperatingRegion { conditions }
}

impl Surprises {
    /// Keeps the counts true after a region was listed at index `at` of the relation `rel`.
    fn shift(&mut self, rel: RelId, at: usize) {
        for (((r, region, _, _), _), _) in &mut self.0 {
            *region = shifted(rel, at, (*r, *region));
        }
    }

    /// Counts `surprise`, seen at `place` ([`place_of`]); returns how often it has now been
    /// seen there. The same surprise at the same place again: the model, not the world's
    /// chance, is wrong there.
    fn count(&mut self, surprise: &Surprise, place: &OperatingRegion<VarId>) -> u32 {
        let key = (surprise.clone(), place.clone());
        match self.0.iter_mut().find(|(seen, _)| *seen == key) {
            Some((_, n)) => {
                *n += 1;
                *n
            }
            None => {
                self.0.push((key, 1));
                1
            }
        }
    }
}

/// How unlikely a wait must be before a sure change that does not come is revised: the run has
/// worked the row, in all, for `-ln(MISSED)` times its expected time between changes (4.6 of
/// them for 1%).
pub const MISSED: f64 = 0.01;

/// The time each (relation, region, row) sure to change a discrete value has been worked without
/// the change, over the run.
#[derive(Default)]
struct Waits(Vec<(WaitKey, f64)>);

/// A row of a region of a relation.
type WaitKey = (RelId, RegionIdx, Vec<Sign>);

/// One step of the run, as a revision reads it: from `before` to `after` under the actions'
/// `signs`, `step_s` long.
struct Step<'a> {
    model: &'a Model,
    binding: &'a Binding,
    before: &'a State,
    after: &'a State,
    signs: &'a [Option<Sign>],
    step_s: f64,
}

impl Waits {
    /// Keeps the waits true after a region was listed at index `at` of the relation `rel`.
    fn shift(&mut self, rel: RelId, at: usize) {
        for ((r, region, _), _) in &mut self.0 {
            *region = shifted(rel, at, (*r, *region));
        }
    }

    /// Counts the step from `before` to `after` (under the actions' `signs`, `step_s` long) for
    /// every discrete value whose change the row is sure of in its region (one sign, not 0, at a
    /// declared rate): the wait grows where the value did not change, and ends where it changed.
    /// Returns a revision (the row may give 0) for the first wait grown past what the rate makes
    /// likely ([`MISSED`]).
    fn missed(&mut self, step: &Step<'_>) -> Option<Surprise> {
        let (model, binding, before) = (step.model, step.binding, step.before);
        for (k, x, y) in discrete_steps(model, binding, before, step.after) {
            let Some((rel, relation, region, row)) = worked(model, binding, k, before, step.signs)
            else {
                continue;
            };
            let RegionIdx::Listed(i) = region else {
                continue;
            };
            let Some(sure) = relation
                .table(region)
                .and_then(|t| t.eval(&row))
                .and_then(|o| o.single())
            else {
                continue;
            };
            let next = Sign::of(f64::from(Sign::of(x).value() + sure.value()));
            let here = &relation.regions[i];
            let rate = here.rate(&row).map_or(0.0, |r| r.per_s);
            // A rate measured from samples (a learned row's evidence), not one written by hand:
            // a declared rate is a designer's round figure, not a frequency to test a wait by.
            let measured = here.measured(&row);
            if sure == Sign::Zero || !model.signs_of(k).contains(next) || rate <= 0.0 || !measured {
                continue;
            }
            let key = (rel, region, row);
            let at = match self.0.iter().position(|(seen, _)| *seen == key) {
                Some(at) => at,
                None => {
                    self.0.push((key, 0.0));
                    self.0.len() - 1
                }
            };
            if Sign::of(y - x) == sure {
                self.0[at].1 = 0.0;
                continue;
            }
            self.0[at].1 += step.step_s;
            // Only a row the relation can spare: another row or region still gives the sign for
            // sure, so the planner is left a way to bring the change about.
            let spare = || {
                let row = &self.0[at].0.2;
                relation.regions.iter().enumerate().any(|(j, r)| {
                    r.table
                        .inverse(sure)
                        .iter()
                        .any(|other| j != i || other != row)
                })
            };
            if self.0[at].1 * rate > -MISSED.ln() && spare() {
                let (key, _) = self.0.swap_remove(at);
                return Some((key.0, key.1, key.2, Sign::Zero));
            }
        }
        None
    }
}

/// How long a flow must have gone against its row before it counts as a surprise
/// ([`AgentOptions::revise_after`]): longer than sensor noise and a step's jitter can fake.
pub const FLOW_WINDOW_S: f64 = 0.5;

/// The least share of its row's declared rate at which a flow that went against the row counts
/// as a surprise ([`AgentOptions::revise_after`]): near a landmark, where a learned border sits a few degrees off the
/// true one, a flow goes the other way slowly.
pub const FLOW_SHARE: f64 = 0.5;

/// The least share of a stretch's steps that must each have moved its quantity the way the
/// stretch went ([`AgentOptions::revise_after`]): a flow the model has wrong goes the other way step after step;
/// noise on a slow change goes either way.
pub const FLOW_STEADY: f64 = 0.8;

/// A step that moves a quantity by more than this many times the most its fastest declared rate
/// covers in a step is the world's doing (a push, an object moved), not a flow: the stretch
/// starts again after it ([`AgentOptions::revise_after`]).
pub const FLOW_JUMP: f64 = 5.0;

/// For each observed quantity (by index), the stretch of steps its change relation has been
/// worked under one row of one region, and the net change over it.
#[derive(Default)]
struct Flows(Vec<Option<Stretch>>);

/// The range of each variable's value over some steps (by index; `None` for one that is not a
/// quantity, or had no value).
type Swept = Vec<Option<(f64, f64)>>;

/// Steps under one row of one region of a quantity's change relation.
struct Stretch {
    /// The relation, its region and the row.
    at: (RelId, RegionIdx, Vec<Sign>),
    /// How long, in seconds.
    seconds: f64,
    /// The quantity's net change over them (the short way round for an angle).
    net: f64,
    /// The range of every observed quantity over them.
    swept: Swept,
    /// How many steps of the stretch moved the quantity up, and how many down.
    ups: u32,
    downs: u32,
}

impl Flows {
    /// Counts the step from `before` to `after` (under the actions' `signs`, `step_s` long) for
    /// every observed quantity whose change an action is a parent of. Returns a surprise (the
    /// row may give the sign seen) for the first quantity that has moved against every sign its
    /// row gives for at least [`FLOW_WINDOW_S`], at no less than [`FLOW_SHARE`] of the row's
    /// declared rate and that way at most steps ([`FLOW_STEADY`]): a drive that carries the
    /// object away from where the model says it brings it nearer. A row without a declared
    /// rate, or a quantity held (0 seen where the model says it moves: a robot stopped at a
    /// wall), is not judged; a jump ([`FLOW_JUMP`]) starts the stretch again.
    fn step(&mut self, step: &Step<'_>) -> Option<(Surprise, Swept)> {
        let &Step {
            model,
            binding,
            before,
            after,
            signs,
            step_s,
        } = step;
        let n = model.ids().count();
        if self.0.len() < n {
            self.0.resize_with(n, || None);
        }
        // Every quantity's value after the step, read once for all the stretches.
        let now = quantities(model, after);
        let mut found = None;
        for (k, _) in &binding.observed {
            let var = model.var(*k);
            let slot = &mut self.0[k.index()];
            let (VarKind::State, Some(x), Some(y)) = (var.kind, before.get(*k), after.get(*k))
            else {
                *slot = None;
                continue;
            };
            let Some((rel, relation, region, row)) = worked(model, binding, *k, before, signs)
            else {
                *slot = None;
                continue;
            };
            let delta = if var.angle {
                qcm_model::wrap_deg(y - x)
            } else {
                y - x
            };
            let fastest = relation
                .regions
                .iter()
                .flat_map(|r| r.rates.iter().map(|(_, rate)| rate.per_s + rate.spread))
                .fold(0.0, f64::max);
            let at = (rel, region, row);
            let stretch = match slot {
                Some(s) if s.at == at && delta.abs() <= FLOW_JUMP * fastest * step_s => s,
                _ => slot.insert(Stretch {
                    at,
                    seconds: 0.0,
                    net: 0.0,
                    ups: 0,
                    downs: 0,
                    swept: quantities(model, before),
                }),
            };
            for (range, now) in stretch.swept.iter_mut().zip(&now) {
                *range = match (*range, *now) {
                    (Some((lo, hi)), Some((x, _))) => Some((lo.min(x), hi.max(x))),
                    _ => None,
                };
            }
            stretch.seconds += step_s;
            stretch.net += delta;
            match Sign::of(delta) {
                Sign::Plus => stretch.ups += 1,
                Sign::Minus => stretch.downs += 1,
                Sign::Zero => {}
            }
            let seconds = stretch.seconds;
            if found.is_some() || seconds < FLOW_WINDOW_S {
                continue;
            }
            let (rel, region, row) = &stretch.at;
            let seen = Sign::of(stretch.net);
            let steady = match seen {
                Sign::Plus => stretch.ups,
                Sign::Minus => stretch.downs,
                Sign::Zero => 0,
            };
            let (Some(out), Some(rate)) = (
                relation.table(*region).and_then(|t| t.eval(row)),
                relation.region(*region).and_then(|r| r.rate(row)),
            ) else {
                continue;
            };
            if seen != Sign::Zero
                && f64::from(steady) >= FLOW_STEADY * (seconds / step_s)
                && !out.contains(seen)
                && !out.contains(Sign::Zero)
                && stretch.net.abs() >= FLOW_SHARE * rate.per_s * seconds
            {
                found = Some(((*rel, *region, row.clone(), seen), stretch.swept.clone()));
            }
        }
        found
    }
}

/// Every quantity's value in `state` as a range of one value (by index; `None` for a variable
/// that is not a quantity, or has no value).
fn quantities(model: &Model, state: &State) -> Swept {
    model
        .ids()
        .map(|v| {
            let x = state
                .get(v)
                .filter(|_| model.var(v).kind == VarKind::State)?;
            Some((x, x))
        })
        .collect()
}

/// The ranges of a stretch ([`Flows`]) of the quantities its steps moved (not held `still`), as
/// conditions: where the flow went against its row. An angle's range that spans more than half
/// a turn (it went round through 180) is left out.
fn moved_in(model: &Model, swept: &[Option<(f64, f64)>], still: &[bool]) -> OperatingRegion<VarId> {
    let conditions = model
        .ids()
        .zip(swept)
        .filter(|(v, _)| !still.get(v.index()).copied().unwrap_or(true))
        .filter_map(|(v, range)| {
            let (lo, hi) = (*range)?;
            let range = Interval::new(lo, hi)
                .ok()
                .filter(|_| !model.var(v).angle || hi - lo <= 180.0)?;
            Some((v, Condition::InRange(range)))
        })
        .collect();
    OperatingRegion { conditions }
}

/// Each observed discrete value with its values before and after a step.
fn discrete_steps<'a>(
    model: &'a Model,
    binding: &'a Binding,
    before: &'a State,
    after: &'a State,
) -> impl Iterator<Item = (VarId, f64, f64)> + 'a {
    binding.observed.iter().filter_map(move |(k, _)| {
        (model.var(*k).kind == qcm_model::VarKind::Discrete)
            .then(|| Some((*k, before.get(*k)?, after.get(*k)?)))
            .flatten()
    })
}

/// The change relation of `k`, its id, the region active in `before` and the row the step
/// worked (the actions chosen, the other parents' signs before it), where an action is a parent
/// of it (a change no action causes is the world's, not the model's to revise).
fn worked<'m>(
    model: &'m Model,
    binding: &Binding,
    k: VarId,
    before: &State,
    signs: &[Option<Sign>],
) -> Option<(RelId, &'m qcm_model::Relation, RegionIdx, Vec<Sign>)> {
    let change = model.var(k).change?;
    let (rel, relation) = (model.relation_id_for(change)?, model.relation_for(change)?);
    let region = relation.active(|v| before.get(v))?;
    if !relation
        .parents
        .iter()
        .any(|p| binding.actions.contains(&Some(*p)))
    {
        return None;
    }
    Some((
        rel,
        relation,
        region,
        row_of(binding, relation, before, signs)?,
    ))
}

/// The row of `relation` a step worked: the actions chosen, the other parents' signs before it.
fn row_of(
    binding: &Binding,
    relation: &qcm_model::Relation,
    before: &State,
    signs: &[Option<Sign>],
) -> Option<Vec<Sign>> {
    relation
        .parents
        .iter()
        .map(
            |p| match binding.actions.iter().position(|a| *a == Some(*p)) {
                Some(i) => signs.get(i).copied().flatten(),
                None => before.get(*p).map(Sign::of),
            },
        )
        .collect()
}

/// A discrete value that changed against the model: the relation of its change, the region
/// active before the step, the row the step worked (the actions chosen, the other parents'
/// signs before it), and the sign seen, where the row does not allow it.
fn surprise(
    model: &Model,
    binding: &Binding,
    before: &State,
    after: &State,
    signs: &[Option<Sign>],
) -> Option<Surprise> {
    for (k, x, y) in discrete_steps(model, binding, before, after) {
        let seen = Sign::of(y - x);
        if seen == Sign::Zero {
            continue;
        }
        // Only what an action of the robot's brings about is the model's to revise: a change
        // no action causes (a reflex, a latch, the world's perturbation) is left to the world.
        let Some((rel, relation, region, row)) = worked(model, binding, k, before, signs) else {
            continue;
        };
        if relation
            .table(region)
            .and_then(|t| t.eval(&row))
            .is_some_and(|out| !out.contains(seen))
        {
            return Some((rel, region, row, seen));
        }
    }
    None
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use qcm_plan::{Subgoal, Target};
    use qcm_tank::{Tank, TankParams, TankSetup};

    /// The loop that reuses plans takes the steps and writes the chain that planning every step
    /// does, from many starts of the tank, for goals on one and on both of its values.
    #[test]
    fn reusing_plans_changes_no_run() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/tank.ron");
        let model = qcm_model::load_file(path).unwrap();
        let approx = |name, value, tolerance| {
            Subgoal::new(&model, name, Target::Approx { value, tolerance }).unwrap()
        };
        let goals = [
            Goal(vec![approx("level", 0.8, 0.01)]),
            Goal(vec![approx("temp", 45.0, 1.0)]),
            Goal(vec![approx("level", 0.8, 0.01), approx("temp", 45.0, 1.0)]),
            Goal(vec![approx("level", 0.2, 0.01), approx("temp", 30.0, 1.0)]),
        ];
        let mut n_runs = 0;
        for goal in &goals {
            for level_m in [0.1, 0.35, 0.5, 0.9] {
                for temp_c in [20.0, 40.0, 60.0] {
                    let setup = TankSetup { level_m, temp_c };
                    let tank = Tank::new(TankParams::default(), setup).unwrap();
                    let binding = Binding::new(&model, &tank).unwrap();
                    let runs: Vec<AgentRun> = [true, false]
                        .into_iter()
                        .map(|reuse_plans| {
                            let options = AgentOptions {
                                reuse_plans,
                                ..AgentOptions::default()
                            };
                            let mut tank = tank.clone();
                            run(&mut tank, &binding, &model, goal, &options, |_, _| {})
                        })
                        .collect();
                    let (reused, every) = (&runs[0], &runs[1]);
                    assert_eq!(reused, every, "{goal:?} from {setup:?}");
                    n_runs += usize::from(every.steps > 10);
                }
            }
        }
        assert!(n_runs > 20, "too few runs took steps: {n_runs}");
    }

    /// A model with the valve's rows swapped over the middle of the tank (draining fills it):
    /// the run drains to fill, sees the level fall step after step for longer than the window
    /// and revises that row to the sign seen, where it was seen; without revisions it drains
    /// the tank to the bottom and stays there.
    #[test]
    fn a_flow_that_goes_against_its_row_is_revised_after_the_window() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/tank.ron");
        let source = std::fs::read_to_string(path).unwrap();
        let right =
            r#"(when: [("level", In(0.001, 0.999))], table: {"-": "-", "0": "0", "+": "+"}"#;
        let wrong =
            r#"(when: [("level", In(0.001, 0.999))], table: {"-": "+", "0": "0", "+": "-"}"#;
        assert_eq!(source.matches(right).count(), 1);
        let model = qcm_model::load_str(&source.replace(right, wrong), path).unwrap();
        let goal = Goal(vec![
            Subgoal::new(
                &model,
                "level",
                Target::Approx {
                    value: 0.8,
                    tolerance: 0.01,
                },
            )
            .unwrap(),
        ]);
        let setup = TankSetup {
            level_m: 0.5,
            temp_c: 20.0,
        };
        let tank = Tank::new(TankParams::default(), setup).unwrap();
        let binding = Binding::new(&model, &tank).unwrap();
        let run_with = |revise_after| {
            let options = AgentOptions {
                revise_after,
                max_steps: 600,
                ..AgentOptions::default()
            };
            run(
                &mut tank.clone(),
                &binding,
                &model,
                &goal,
                &options,
                |_, _| {},
            )
        };
        let revised = run_with(Some(2));
        let first = revised.revisions.first().expect("a revision");
        let d_level = model.relation_id_for(model.id("d_level").unwrap()).unwrap();
        assert_eq!(
            (
                first.relation,
                first.region,
                first.row.as_slice(),
                first.sign
            ),
            (
                d_level,
                RegionIdx::Listed(1),
                [Sign::Minus].as_slice(),
                Sign::Minus
            )
        );
        // After the window and two steps against the row, not before.
        let window = (FLOW_WINDOW_S / tank.step_s()).ceil() as u64;
        assert!(
            (window..window + 4).contains(&first.step),
            "revised at step {}, window {window} steps",
            first.step
        );
        // Only over the levels the stretch went through, from the start down.
        let level = model.id("level").unwrap();
        let within = first.within.as_ref().expect("revised where it was seen");
        let swept = within.conditions.iter().find(|(v, _)| *v == level);
        assert!(
            matches!(swept, Some((_, Condition::InRange(r))) if r.max() == 0.5 && r.min() > 0.45),
            "{within:?}"
        );
        let unrevised = run_with(None);
        assert!(unrevised.revisions.is_empty());
        assert_ne!(unrevised.outcome, Outcome::Attained);
    }

    #[test]
    fn an_action_reversed_at_every_step_is_held_and_one_that_is_not_never() {
        use Sign::{Minus, Plus, Zero};
        let mut chatter = Chatter::default();
        let asked = [Plus, Minus, Plus, Minus, Plus, Minus];
        for sign in asked {
            assert_eq!(chatter.step(Some(sign), 3), (Some(sign), false));
        }
        // The seventh reversal in a row: the sign asked now is held, for three more steps,
        // whatever the plan asks, while it asks something.
        assert_eq!(chatter.step(Some(Plus), 3), (Some(Plus), true));
        assert_eq!(chatter.step(Some(Minus), 3), (Some(Plus), false));
        assert_eq!(chatter.step(None, 3), (None, false));
        assert_eq!(chatter.step(Some(Minus), 3), (Some(Plus), false));
        assert_eq!(chatter.step(Some(Zero), 3), (Some(Plus), false));
        assert_eq!(chatter.step(Some(Minus), 3), (Some(Minus), false));

        // A plan that turns two steps each way, or pauses, is never held; nor with no hold.
        let mut steady = Chatter::default();
        for sign in [
            Plus, Plus, Minus, Minus, Plus, Plus, Minus, Minus, Plus, Zero, Minus, Plus,
        ] {
            assert_eq!(steady.step(Some(sign), 3), (Some(sign), false));
        }
        let mut off = Chatter::default();
        for k in 0..20 {
            let sign = if k % 2 == 0 { Plus } else { Minus };
            assert_eq!(off.step(Some(sign), 0), (Some(sign), false));
        }
    }
}
