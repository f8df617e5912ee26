//! The closed loop over a world: sense, plan, choose one sign per action variable, act, and
//! record the subgoal chain.

use qcm_drive::{Controller, Persistence};
use qcm_model::{Model, VarId};
use qcm_plan::{Goal, PlanOptions, Planner, State, explain, why_not};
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
    /// Steps after which the run stops and fails (default 3000).
    pub max_steps: u64,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions {
            plan: PlanOptions::default(),
            persistence: Persistence::default(),
            max_steps: 3000,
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
}

/// Runs the closed loop on `world` until the goal holds, the plan runs out, the episode ends or
/// the budget is spent. `on_step(world, entry)` is called after every step with the index of the
/// chain entry active at that step.
///
/// A missing observation is planned with its last value (the world said nothing new); while a
/// value has never been seen, the agent waits (every action idle) for it.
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
    let planner = Planner::with_options(model, plan_options);
    let actions: Vec<Option<VarId>> = binding.actions.clone();
    let mut controllers: Vec<Option<Controller>> = actions
        .iter()
        .map(|a| a.map(|id| Controller::new(id, options.persistence)))
        .collect();
    let mut last: Vec<Option<f64>> = vec![None; model.variables().len()];
    let mut chain: Vec<ChainEntry> = Vec::new();
    let mut last_var: Option<VarId> = None;
    let mut steps = 0u64;
    let mut n_missing = 0u64;
    let mut why = Vec::new();
    let outcome = loop {
        let sensed = world.sense();
        let mut missing = false;
        for (id, index) in &binding.observed {
            match sensed.get(*index).copied().flatten() {
                Some(value) => last[id.index()] = Some(value),
                None => missing = true,
            }
        }
        n_missing += u64::from(missing);
        // A value never seen yet has no last value to stand in for it: wait (idle) until every
        // observed variable has been reported once, within the budget.
        if binding
            .observed
            .iter()
            .any(|(id, _)| last[id.index()].is_none())
        {
            if steps >= options.max_steps {
                break Outcome::BudgetSpent;
            }
            world.step(&vec![None; actions.len()]);
            steps += 1;
            on_step(world, chain.len().checked_sub(1));
            continue;
        }
        let state = State::from_fn(model, |name| model.id(name).and_then(|id| last[id.index()]));
        let plan = planner.plan(goal, &state);
        if plan.attained {
            break Outcome::Attained;
        }
        if steps >= options.max_steps {
            break Outcome::BudgetSpent;
        }
        if world.episode_over() {
            break Outcome::EpisodeOver;
        }
        let choices: Vec<_> = controllers
            .iter_mut()
            .map(|c| c.as_mut().and_then(|c| c.choose(model, &plan)))
            .collect();
        let first = choices.iter().flatten().next();
        if first.is_none() && !plan.blocked.is_empty() && plan.waiting.is_empty() {
            why = plan.blocked.iter().map(|b| why_not(model, b)).collect();
            break Outcome::NoPlan;
        }
        if let Some(choice) = first {
            let active = choice.proposal.active_subgoal(model);
            // The actions chosen, by name, compared with the last entry's without building a list.
            let chosen = || {
                actions
                    .iter()
                    .zip(&choices)
                    .filter_map(|(a, c)| Some((model.name((*a)?), c.as_ref()?.sign)))
            };
            match chain.last_mut() {
                // A range and then the tighter target inside it on the same variable, with the
                // same actions, is one stretch of behaviour: one entry, named after the subgoal
                // that ends it.
                Some(entry)
                    if last_var == Some(active.var())
                        && entry.actions.len() == chosen().count()
                        && (entry.actions.iter().zip(chosen()))
                            .all(|(a, (name, sign))| a.action == name && a.sign == sign) =>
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
        let signs: Vec<_> = choices.iter().map(|c| c.as_ref().map(|c| c.sign)).collect();
        world.step(&signs);
        steps += 1;
        on_step(world, chain.len().checked_sub(1));
    };
    AgentRun {
        outcome,
        steps,
        chain,
        why_not: why,
        n_missing,
    }
}
