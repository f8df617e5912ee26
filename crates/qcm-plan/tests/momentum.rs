//! The momentum rule on a second-order model of its own: a value `x` whose derivative is `v`, and
//! a slope on the right that the push cannot climb. The world the plans are tried in is the
//! model taken literally (each region's acceleration is its row's sign times its rate), so what
//! the rule should do is known exactly.
#![allow(clippy::unwrap_used)]

use qcm_algebra::Sign;
use qcm_model::Model;
use qcm_plan::{Energy, Goal, PlanOptions, Planner, Replanner, State, Subgoal, Via};

/// A track from -1 to 1: on the left slope everything accelerates rightwards, in the valley the
/// push decides (0.1 m/s²), on the right slope everything decelerates (by 0.2 m/s² at best,
/// pushing). Pushing right, the potential falls by 0.1 per metre across the valley and rises by
/// 0.2 per metre up the slope: from rest at x, the goal at 0.9 is reached when
/// 0.1 * (0.5 - x) > 0.2 * 0.4, that is from x < -0.3.
const MODEL: &str = r#"(
    name: "slope",
    actions: [(name: "push", values: "?")],
    states: [
        (name: "x", min: -1.0, max: 1.0, derivative: "v"),
        (name: "v"),
    ],
    relations: [
        (target: "d_x", parents: ["push"], regions: [
            (when: [("v", Is("+"))], table: {"-": "+", "0": "+", "+": "+"}),
            (when: [("v", Is("0"))], table: {"-": "?", "0": "?", "+": "?"}),
            (when: [("v", Is("-"))], table: {"-": "-", "0": "-", "+": "-"}),
        ]),
        (target: "d_v", parents: ["push"], regions: [
            (when: [("x", In(-1.0, -0.5))], table: {"-": "+", "0": "+", "+": "+"},
                rates: {"-": (per_s: 0.05), "0": (per_s: 0.15), "+": (per_s: 0.25)}),
            (when: [("x", In(-0.5, 0.5))], table: {"-": "-", "0": "0", "+": "+"},
                rates: {"-": (per_s: 0.1), "+": (per_s: 0.1)}),
            (when: [("x", In(0.5, 1.0))], table: {"-": "-", "0": "-", "+": "-"},
                rates: {"-": (per_s: 0.4), "0": (per_s: 0.3), "+": (per_s: 0.2)}),
        ]),
    ],
)"#;

fn model() -> Model {
    qcm_model::load_str(MODEL, "slope.ron").unwrap()
}

fn goal(model: &Model) -> Goal {
    Goal(vec![Subgoal::ranged(model, "x", 0.9, 1.0).unwrap()])
}

fn state(model: &Model, x: f64, v: f64) -> State {
    State::from_fn(model, |name| match name {
        "x" => Some(x),
        "v" => Some(v),
        _ => None,
    })
}

/// The first proposal's sign and what its momentum link says (`None`: no momentum link).
fn decision(planner: &Planner<'_>, model: &Model, x: f64, v: f64) -> (Sign, Option<Energy>) {
    let plan = planner.plan(&goal(model), &state(model, x, v));
    let first = &plan.proposals[0];
    let energy = first.chain.iter().find_map(|l| match l.via {
        Via::Momentum { energy, .. } => Some(energy),
        _ => None,
    });
    (first.sign, energy)
}

/// The model's own acceleration at `x` under `push`.
fn acceleration(model: &Model, x: f64, push: Sign) -> f64 {
    let relation = model.relation_for(model.id("d_v").unwrap()).unwrap();
    let region = relation
        .active(|k| (k == model.id("x").unwrap()).then_some(x))
        .unwrap();
    let listed = relation.region(region).unwrap();
    let sign = relation.table(region).unwrap().eval(&[push]).unwrap();
    let sign = sign.single().unwrap();
    listed
        .rate(&[push])
        .map_or(0.0, |r| f64::from(sign.value()) * r.per_s)
}

/// Runs the model world from rest at `x` for at most `budget` steps of 0.1 s: the steps until
/// the goal holds, and the pushes chosen (the first proposal, as a controller without
/// persistence takes it).
fn run(model: &Model, options: PlanOptions, x: f64, budget: u32) -> (Option<u32>, Vec<Sign>) {
    let planner = Planner::with_options(model, options);
    let goal = goal(model);
    let (mut x, mut v) = (x, 0.0);
    let mut pushes = Vec::new();
    for step in 0..budget {
        let plan = planner.plan(&goal, &state(model, x, v));
        if plan.attained {
            return (Some(step), pushes);
        }
        let push = plan.proposals.first().map_or(Sign::Zero, |p| p.sign);
        if pushes.last() != Some(&push) {
            pushes.push(push);
        }
        v += acceleration(model, x, push) * 0.1;
        x += v * 0.1;
        if !(-1.0..=1.0).contains(&x) {
            x = x.clamp(-1.0, 1.0);
            v = 0.0;
        }
    }
    (None, pushes)
}

#[test]
fn from_rest_the_first_push_is_toward_the_target_and_says_the_energy_is_short() {
    let model = model();
    let planner = Planner::new(&model);
    assert_eq!(
        decision(&planner, &model, 0.2, 0.0),
        (Sign::Plus, Some(Energy::Short))
    );
    // From -0.4 pushing right is enough.
    assert_eq!(
        decision(&planner, &model, -0.4, 0.0),
        (Sign::Plus, Some(Energy::Enough))
    );
}

#[test]
fn moving_away_without_the_energy_it_pushes_on_away_and_with_it_it_turns() {
    let model = model();
    let planner = Planner::new(&model);
    // From 0 the potential at the goal is 0.2 * 0.4 - 0.1 * 0.5 = 0.03 above the value's: it
    // needs v²/2 > 0.03. Moving left at 0.1 m/s (0.005): on, away.
    assert_eq!(
        decision(&planner, &model, 0.0, -0.1),
        (Sign::Minus, Some(Energy::Short))
    );
    // Moving left at 0.6 m/s (0.18): enough to turn and come back over the slope.
    assert_eq!(
        decision(&planner, &model, 0.0, -0.6),
        (Sign::Plus, Some(Energy::Enough))
    );
    // Moving toward the target, short of energy or not, it pushes toward it.
    assert_eq!(
        decision(&planner, &model, 0.0, 0.1),
        (Sign::Plus, Some(Energy::Short))
    );
    assert_eq!(
        decision(&planner, &model, 0.0, 0.6),
        (Sign::Plus, Some(Energy::Enough))
    );
}

/// Toward a target with a far side inside the track, the value brakes where braking from then
/// on would stop it only beyond that side.
#[test]
fn moving_toward_a_target_too_fast_it_brakes() {
    let model = model();
    let planner = Planner::new(&model);
    let goal = Goal(vec![Subgoal::approx(&model, "x", 0.0, 0.05).unwrap()]);
    let first = |x, v| {
        let plan = planner.plan(&goal, &state(&model, x, v));
        let p = &plan.proposals[0];
        let energy = p.chain.iter().find_map(|l| match l.via {
            Via::Momentum { energy, .. } => Some(energy),
            _ => None,
        });
        (p.sign, energy)
    };
    // At 0.4 m/s braking at 0.1 m/s² takes 0.8 m: from -0.4 it would stop at 0.4, past 0.05.
    assert_eq!(first(-0.4, 0.4), (Sign::Minus, Some(Energy::TooMuch)));
    // At 0.1 m/s it takes 0.05 m: on toward the target.
    assert_eq!(first(-0.4, 0.1), (Sign::Plus, Some(Energy::Enough)));
}

#[test]
fn the_rule_swings_over_the_slope_and_the_papers_traversal_never_gets_there() {
    let model = model();
    for start in [-0.2, 0.0, 0.2, 0.45] {
        let (steps, pushes) = run(&model, PlanOptions::default(), start, 3000);
        assert!(steps.is_some(), "from {start}: {pushes:?}");
        // Toward first, then away, then toward: at least one swing.
        assert!(pushes.len() >= 3, "from {start}: {pushes:?}");
        assert_eq!(pushes[0], Sign::Plus);
        assert_eq!(pushes.last(), Some(&Sign::Plus));
        let paper = PlanOptions {
            momentum: false,
            ..PlanOptions::default()
        };
        let (steps, pushes) = run(&model, paper, start, 3000);
        assert_eq!(
            steps, None,
            "the paper's traversal from {start}: {pushes:?}"
        );
    }
}

#[test]
fn without_rates_the_rule_stands_aside() {
    let text = MODEL.replace(r#"rates: {"-": (per_s: 0.1), "+": (per_s: 0.1)}"#, "");
    let model = qcm_model::load_str(&text, "no_rates.ron").unwrap();
    let plan = Planner::new(&model).plan(&goal(&model), &state(&model, 0.2, 0.0));
    assert!(
        plan.proposals
            .iter()
            .flat_map(|p| &p.chain)
            .all(|l| !matches!(l.via, Via::Momentum { .. }))
    );
}

/// The plan cache reads the rule's decision as a guard: along a run, every cached plan is the
/// planner's.
#[test]
fn the_replanner_gives_the_planners_plans_along_a_swing() {
    let model = model();
    let planner = Planner::new(&model);
    let goal = goal(&model);
    let mut replanner = Replanner::new(&planner, &goal);
    let (mut x, mut v) = (0.2, 0.0);
    for _ in 0..400 {
        let state = state(&model, x, v);
        let fresh = planner.plan(&goal, &state);
        assert_eq!(replanner.plan(&state), &fresh, "at x {x}, v {v}");
        let push = fresh.proposals.first().map_or(Sign::Zero, |p| p.sign);
        v += acceleration(&model, x, push) * 0.1;
        x = (x + v * 0.1).clamp(-1.0, 1.0);
    }
}
