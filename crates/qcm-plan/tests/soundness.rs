//! The planner is sound: over random states of the hand-written model and of a learned one, and
//! random goals, every link of every proposal is justified by the model, and a plan is attained
//! exactly when every goal state holds.
//!
//! What justifies a link, by how it follows from the link before it:
//!
//! - the first link is a goal state that does not hold yet;
//! - a change link asks a value's change for the sign that moves the value toward its target;
//! - an inverse link is a parent's sign in a row of the relation's *active* region whose output
//!   is exactly the sign asked of the relation's target;
//! - a context link (getContext) is, for a region that can give the sign while the active one
//!   cannot, one of its conditions that does not hold yet, or the change that moves a value off
//!   a landmark into it; a look-ahead link is a condition, not holding yet, of a region that
//!   gives the sign;
//! - a facing link is on the bearing the distance declares, and the robot does not face yet;
//! - the last link is the proposal's action and sign, a sign the action can take.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::sync::OnceLock;

use proptest::prelude::*;
use qcm_algebra::{Condition, Domain, Interval, Sign};
use qcm_model::{Model, VarId, VarKind, wrap_deg};
use qcm_plan::{Goal, Link, PlanOptions, Planner, State, Subgoal, Target, Via};

mod common;

fn load(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name);
    qcm_model::load_file(path).unwrap()
}

/// The hand-written model, loaded once for every case.
fn hand_written() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| load("pick_and_place.ron"))
}

/// A model learned from 48,000 guided steps, loaded once for every case.
fn learned() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| load("learned_guided.ron"))
}

/// A value in a variable's domain from a number in [0, 1): a sign of a discrete variable, a
/// point of a finite range, or a point of [-3, 3] (of [-180, 180] for an angle) otherwise.
fn value_in(model: &Model, id: VarId, unit: f64) -> f64 {
    let var = model.var(id);
    match var.domain {
        Domain::Signs(signs) => {
            let signs: Vec<Sign> = signs.iter().collect();
            let pick = ((unit * signs.len() as f64) as usize).min(signs.len() - 1);
            f64::from(signs[pick].value())
        }
        Domain::Continuous(range) if range.min().is_finite() && range.max().is_finite() => {
            range.min() + (range.max() - range.min()) * unit
        }
        Domain::Continuous(_) if var.angle => -180.0 + 360.0 * unit,
        Domain::Continuous(range) => range.nearest(-3.0 + 6.0 * unit),
    }
}

/// A value for each observed variable: one of its landmarks, or a value drawn in its domain.
fn state(model: &Model, picks: &[(bool, usize, f64)]) -> State {
    let marks = common::landmarks(model);
    let mut values = vec![None; model.variables().len()];
    for (id, &(on_landmark, which, unit)) in model.observed().zip(picks.iter().cycle()) {
        let marks = &marks[id.index()];
        values[id.index()] = Some(match model.var(id).kind {
            VarKind::Discrete => value_in(model, id, unit),
            _ if on_landmark && !marks.is_empty() => marks[which % marks.len()],
            _ => value_in(model, id, unit),
        });
    }
    State::from_fn(model, |name| {
        model.id(name).and_then(|id| values[id.index()])
    })
}

/// A goal state on an observed variable: an approximate value, a range, or a sign.
fn goal_state(model: &Model, (pick, kind, a, b): (usize, u8, f64, f64)) -> Subgoal {
    let ids: Vec<VarId> = model.observed().collect();
    let id = ids[pick % ids.len()];
    let var = model.var(id);
    let target = match (var.kind, kind % 3) {
        (VarKind::Discrete, _) | (_, 2) => Target::Sign(Sign::of(value_in(model, id, a))),
        (_, 0) => Target::Approx {
            value: value_in(model, id, a),
            tolerance: 0.01 + 0.2 * b,
        },
        _ => {
            let (lo, hi) = (value_in(model, id, a.min(b)), value_in(model, id, a.max(b)));
            Target::Range(Interval::new(lo, hi).unwrap())
        }
    };
    Subgoal::new(model, model.name(id), target).unwrap()
}

/// Whether a goal state holds, written from the targets' definitions (not the planner's).
fn holds(model: &Model, subgoal: &Subgoal, state: &State) -> bool {
    let var = model.var(subgoal.var());
    let Some(x) = state.get(subgoal.var()).filter(|_| var.is_observed()) else {
        return false;
    };
    match subgoal.target() {
        Target::Approx { value, tolerance } if var.angle => wrap_deg(value - x).abs() <= tolerance,
        Target::Approx { value, tolerance } => (value - x).abs() <= tolerance,
        Target::Range(range) => range.contains(x),
        Target::Sign(sign) => Sign::of(x) == sign,
    }
}

/// Whether `target` is what `condition` asks (a range, or a sign the condition admits).
fn asks(condition: &Condition, target: Target) -> bool {
    match (condition, target) {
        (Condition::InRange(range), Target::Range(wanted)) => *range == wanted,
        (Condition::SignIn(signs), Target::Sign(sign)) => signs.contains(sign),
        _ => false,
    }
}

/// The signs the previous link can ask of its variable's relation: its sign, or for a value
/// an instantaneous relation sets, any sign other than the one it has.
fn signs_asked(model: &Model, prev: &Subgoal, state: &State) -> Vec<Sign> {
    match prev.target() {
        Target::Sign(sign) if !model.var(prev.var()).is_observed() => vec![sign],
        _ => {
            let now = state.get(prev.var()).map(Sign::of);
            Sign::ALL.into_iter().filter(|s| Some(*s) != now).collect()
        }
    }
}

/// The signs of change that move a value toward its target: one, or both for an angle, which
/// reaches any target either way round (the planner goes the long way only where the model
/// knows no way to go the short one, which this check does not repeat).
fn toward_target(model: &Model, prev: &Subgoal, state: &State) -> Vec<Sign> {
    let var = model.var(prev.var());
    let Some(x) = state.get(prev.var()) else {
        return Vec::new();
    };
    let toward = |to: f64| Sign::of(to - x);
    match prev.target() {
        _ if var.angle => vec![Sign::Minus, Sign::Plus],
        Target::Approx { value, .. } => vec![toward(value)],
        Target::Range(range) => vec![toward(range.nearest(x))],
        Target::Sign(sign) => vec![Sign::of(f64::from(sign.value() - Sign::of(x).value()))],
    }
}

/// Why `link` is justified by the model after `prev`, or what is wrong with it.
fn justify(model: &Model, prev: &Subgoal, link: &Link, state: &State) -> Result<(), String> {
    let here = link.subgoal;
    let sign_of_link = match here.target() {
        Target::Sign(sign) => Some(sign),
        _ => None,
    };
    // A look-ahead link clears the way for the previous link's value: it is about the value's
    // change relation, and the sign that moves the value toward its target.
    let ahead = matches!(link.via, Via::Ahead { .. });
    let target_var = match ahead {
        true => model.var(prev.var()).change,
        false => Some(prev.var()),
    };
    let relation_of = |relation: qcm_model::RelId| {
        let relation = model.relation(relation);
        (Some(relation.target) == target_var)
            .then_some(relation)
            .ok_or("the relation is not the previous link's")
    };
    match link.via {
        Via::Goal => Err("a goal link inside a chain".into()),
        // The momentum rule's own test (`momentum.rs`) judges its decisions; here: the link is
        // about the previous value's declared derivative, pushed one way.
        Via::Momentum { .. } => {
            let ok = model.var(prev.var()).derivative == Some(here.var())
                && sign_of_link.is_some_and(|s| s != Sign::Zero);
            ok.then_some(())
                .ok_or_else(|| "a momentum link that is not to the value's derivative".into())
        }
        Via::Change => {
            let var = model.var(prev.var());
            if var.change != Some(here.var()) || holds(model, prev, state) {
                return Err("not the change of an unmet value".into());
            }
            let allowed = toward_target(model, prev, state);
            match sign_of_link {
                Some(sign) if sign != Sign::Zero && allowed.contains(&sign) => Ok(()),
                _ => Err(format!(
                    "change sign {sign_of_link:?}, the target lies {allowed:?}"
                )),
            }
        }
        Via::Inverse { relation, region } => {
            let relation = relation_of(relation)?;
            if relation.active(|k| state.get(k)) != Some(region) {
                return Err("the inverse of a region that is not active".into());
            }
            let table = relation.table(region).ok_or("no table")?;
            let sign = sign_of_link.ok_or("an inverse link without a sign")?;
            let position = relation
                .parents
                .iter()
                .position(|p| *p == here.var())
                .ok_or("not a parent of the relation")?;
            let justified = signs_asked(model, prev, state).into_iter().any(|asked| {
                table.inverse(asked).iter().any(|row| {
                    row[position] == sign && table.eval(row).and_then(|o| o.single()) == Some(asked)
                })
            });
            justified
                .then_some(())
                .ok_or_else(|| "no row of the active region gives the sign asked".into())
        }
        Via::Context { relation, region }
        | Via::Ahead {
            relation, region, ..
        } => {
            let rel = relation_of(relation)?;
            let chosen = rel.region(region).ok_or("context of the otherwise table")?;
            let asked = match ahead {
                true => toward_target(model, prev, state),
                false => signs_asked(model, prev, state),
            };
            if !asked.iter().any(|s| chosen.table.can_yield(*s)) {
                return Err("the region entered cannot give the sign".into());
            }
            // A learned event is sought where it happened: the link's range lies within the
            // condition and holds the middle of the stretch it shares with the range where the
            // region's events happened (the planner aims at the middle of that stretch, over two
            // control steps at least), and the value is not in it yet.
            let toward_core = chosen.when.conditions.iter().any(|(k, condition)| {
                let (Condition::InRange(range), Target::Range(target)) = (condition, here.target())
                else {
                    return false;
                };
                let happened = chosen.happened.iter().find(|(v, _)| v == k);
                *k == here.var()
                    && happened.is_some_and(|(_, h)| {
                        let middle = (range.min().max(h.min()) + range.max().min(h.max())) / 2.0;
                        target.min() >= range.min()
                            && target.max() <= range.max()
                            && target.contains(middle)
                    })
                    && !state.get(*k).is_some_and(|x| target.contains(x))
            });
            if matches!(link.via, Via::Context { .. }) && !toward_core {
                let active = rel.active(|k| state.get(k));
                let active_gives = active
                    .and_then(|a| rel.table(a))
                    .is_some_and(|t| asked.iter().any(|s| !t.inverse(*s).is_empty()));
                if active == Some(region) || active_gives {
                    return Err("getContext where the active region gives the sign".into());
                }
            }
            let unmet_condition = chosen.when.conditions.iter().any(|(k, condition)| {
                *k == here.var()
                    && asks(condition, here.target())
                    && !state.get(*k).is_some_and(|x| condition.holds(x))
            });
            // Off a landmark: the change that moves a value sitting on a bound into the range.
            let off_landmark = chosen.when.conditions.iter().any(|(k, condition)| {
                let (Condition::InRange(range), Some(x)) = (condition, state.get(*k)) else {
                    return false;
                };
                let inward = if x == range.min() {
                    Sign::Plus
                } else {
                    Sign::Minus
                };
                model.var(*k).change == Some(here.var())
                    && (x == range.min() || x == range.max())
                    && sign_of_link == Some(inward)
            });
            (unmet_condition || off_landmark || toward_core)
                .then_some(())
                .ok_or_else(|| {
                    "neither an unmet condition of the region nor off its landmark".into()
                })
        }
        Via::AntiOrbit => {
            if model.var(prev.var()).bearing != Some(here.var()) {
                return Err("facing a variable that is not the distance's bearing".into());
            }
            if holds(model, &here, state) {
                return Err("facing where the robot faces already".into());
            }
            Ok(())
        }
    }
}

fn check(
    model: &Model,
    picks: &[(bool, usize, f64)],
    goals: &[(usize, u8, f64, f64)],
    reach: bool,
) -> Result<(), TestCaseError> {
    let state = state(model, picks);
    let goal = Goal(goals.iter().map(|g| goal_state(model, *g)).collect());
    let options = PlanOptions {
        reach,
        step_s: Some(1.0 / 60.0),
        ..PlanOptions::default()
    };
    let plan = Planner::with_options(model, options).plan(&goal, &state);
    let shown = || {
        let goal: Vec<String> = goal.0.iter().map(|g| g.render(model)).collect();
        let state: Vec<(String, Option<f64>)> = model
            .observed()
            .map(|id| (model.name(id).to_owned(), state.get(id)))
            .collect();
        format!("goal {goal:?} in {state:?}")
    };
    let every_goal_holds = goal.0.iter().all(|g| holds(model, g, &state));
    prop_assert_eq!(plan.attained, every_goal_holds, "{}", shown());
    for proposal in &plan.proposals {
        let chain = &proposal.chain;
        let render = || qcm_plan::render_chain(model, chain);
        let first = chain.first().unwrap();
        prop_assert_eq!(first.via, Via::Goal);
        prop_assert!(goal.0.contains(&first.subgoal), "{}", render());
        prop_assert!(
            !holds(model, &first.subgoal, &state),
            "{}: the goal state holds",
            render()
        );
        for pair in chain.windows(2) {
            if let Err(why) = justify(model, &pair[0].subgoal, &pair[1], &state) {
                prop_assert!(
                    false,
                    "{}: in {}, the link {} unjustified: {}",
                    shown(),
                    render(),
                    pair[1].subgoal.render(model),
                    why
                );
            }
        }
        let last = chain.last().unwrap();
        prop_assert_eq!(last.subgoal.var(), proposal.action);
        prop_assert_eq!(last.subgoal.target(), Target::Sign(proposal.sign));
        prop_assert_eq!(model.var(proposal.action).kind, VarKind::Action);
        prop_assert!(model.signs_of(proposal.action).contains(proposal.sign));
    }
    Ok(())
}

fn picks() -> impl Strategy<Value = Vec<(bool, usize, f64)>> {
    prop::collection::vec((any::<bool>(), 0usize..16, 0.0f64..1.0), 16)
}

fn goals() -> impl Strategy<Value = Vec<(usize, u8, f64, f64)>> {
    prop::collection::vec((0usize..32, 0u8..3, 0.0f64..1.0, 0.0f64..1.0), 1..4)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn every_link_of_the_hand_written_models_plans_is_justified(
        picks in picks(), goals in goals(), reach in any::<bool>(),
    ) {
        check(hand_written(), &picks, &goals, reach)?;
    }

    #[test]
    fn every_link_of_the_learned_models_plans_is_justified(
        picks in picks(), goals in goals(), reach in any::<bool>(),
    ) {
        check(learned(), &picks, &goals, reach)?;
    }
}

fn kind(via: Via) -> &'static str {
    match via {
        Via::Goal => "goal",
        Via::Change => "change",
        Via::Inverse { .. } => "inverse",
        Via::Context { .. } => "context",
        Via::AntiOrbit => "facing",
        Via::Ahead { .. } => "ahead",
        Via::Momentum { .. } => "momentum",
    }
}

/// The checks above judge links of every kind: states and goals spread like the property's give
/// proposals whose chains hold change, inverse, context and facing links (so the property does
/// not pass by checking nothing).
#[test]
fn the_judged_plans_hold_every_kind_of_link() {
    let model = hand_written();
    let mut kinds: Vec<&str> = Vec::new();
    for seed in 0..200usize {
        let unit = |i: usize| ((seed * 7919 + i * 104_729) % 1000) as f64 / 1000.0;
        let picks: Vec<(bool, usize, f64)> = (0..16)
            .map(|i| ((seed + i) % 5 == 0, seed + i, unit(i)))
            .collect();
        let goals = [(seed, (seed % 3) as u8, unit(20), unit(21))];
        check(model, &picks, &goals, seed % 2 == 0).unwrap();
        let goal = Goal(goals.iter().map(|g| goal_state(model, *g)).collect());
        let plan = Planner::new(model).plan(&goal, &state(model, &picks));
        for link in plan.proposals.iter().flat_map(|p| &p.chain) {
            if !kinds.contains(&kind(link.via)) {
                kinds.push(kind(link.via));
            }
        }
    }
    for expected in ["goal", "change", "inverse", "context", "facing"] {
        assert!(kinds.contains(&expected), "no {expected} link in {kinds:?}");
    }
}
