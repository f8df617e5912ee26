//! The world that needs a swing, end to end: the hand-written model gets the cart over the hill
//! from every start in the valley, with the same loop as every world; the paper's traversal
//! (no momentum rule) never does; and the steps are of the order of the energy-pumping
//! controller written for this world alone.

use qcm_agent::{AgentOptions, Binding, Outcome};
use qcm_algebra::Sign;
use qcm_plan::{Goal, PlanOptions, Subgoal};
use qcm_scenario::{ExploreOptions, Policy, Scenario, explore};
use qcm_swing::{Swing, SwingParams, SwingSetup, pump};

mod common;

fn scenario(name: &str) -> Scenario {
    Scenario::load(common::repo("scenarios/swing").join(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Starts at rest across the valley (the mountain car's usual start range, -0.6 to -0.4 m).
fn starts() -> Vec<SwingSetup> {
    (0..=20)
        .map(|i| SwingSetup {
            pos_m: -0.6 + 0.01 * f64::from(i),
            vel_m_s: 0.0,
        })
        .collect()
}

/// The agent's run from `setup` to `goal` with the scenario's model: its outcome and steps.
fn agent(scenario: &Scenario, goal: &Goal, setup: SwingSetup, momentum: bool) -> (Outcome, u64) {
    let mut world = Swing::new(SwingParams::default(), setup).expect("a start on the track");
    let binding = Binding::new(&scenario.model, &world).expect("binds");
    let options = AgentOptions {
        plan: PlanOptions {
            momentum,
            ..PlanOptions::default()
        },
        max_steps: 2000,
        ..AgentOptions::default()
    };
    let done = qcm_agent::run(
        &mut world,
        &binding,
        &scenario.model,
        goal,
        &options,
        |_, _| {},
    );
    (done.outcome, done.steps)
}

/// The pumping controller's steps from `setup` until `done` holds, within 2000.
fn pumped(setup: SwingSetup, done: impl Fn(f64) -> bool) -> Option<u64> {
    let mut world = Swing::new(SwingParams::default(), setup).expect("a start on the track");
    (1..=2000).find(|_| {
        world.advance(pump(world.vel_m_s()));
        done(world.pos_m())
    })
}

fn median(mut xs: Vec<u64>) -> u64 {
    xs.sort_unstable();
    xs[xs.len() / 2]
}

/// The agent's steps from every start of [`starts`] (each must attain the goal), their median
/// and largest, printed with `--nocapture` beside the pumping controller's (the README's table).
fn steps_from_every_start(s: &Scenario, label: &str, pump: Option<&[u64]>) -> Vec<u64> {
    let steps: Vec<u64> = starts()
        .into_iter()
        .map(|setup| {
            let (outcome, n) = agent(s, &s.goal, setup, true);
            assert_eq!(outcome, Outcome::Attained, "{label} from {setup:?}");
            n
        })
        .collect();
    let largest = steps.iter().max().copied().unwrap_or(0);
    eprintln!(
        "{label}: median {} steps, largest {largest}",
        median(steps.clone())
    );
    if let Some(pump) = pump {
        let largest = pump.iter().max().copied().unwrap_or(0);
        eprintln!(
            "  the pumping controller: median {} steps, largest {largest}",
            median(pump.to_vec())
        );
    }
    steps
}

#[test]
fn the_cart_gets_over_the_hill_from_every_start_and_the_papers_traversal_never_does() {
    let s = scenario("over_the_hill.ron");
    let pump: Vec<u64> = starts()
        .into_iter()
        .map(|setup| pumped(setup, |x| x >= 0.5).expect("the pump gets there"))
        .collect();
    let steps = steps_from_every_start(&s, "over the hill, hand-written model", Some(&pump));
    for setup in starts() {
        // Without the momentum rule it climbs, rolls back, and climbs again, for ever.
        let (outcome, _) = agent(&s, &s.goal, setup, false);
        assert_ne!(
            outcome,
            Outcome::Attained,
            "the paper's traversal from {setup:?}"
        );
    }
    // Of the order of the controller written for this world (measured: README).
    assert!(
        median(steps.clone()) <= median(pump.clone()) * 5 / 4,
        "agent {steps:?}, pump {pump:?}"
    );
}

/// Up the left end, the pumping controller as written pushes right from rest; mirrored (left
/// from rest) it gets there from every start.
#[test]
fn the_cart_gets_up_the_left_end_too() {
    let s = scenario("up_the_left.ron");
    let mirrored: Vec<u64> = starts()
        .into_iter()
        .map(|setup| {
            let mut world = Swing::new(SwingParams::default(), setup).expect("a start");
            (1..=2000)
                .find(|_| {
                    world.advance(-pump(-world.vel_m_s()));
                    world.pos_m() <= -1.1
                })
                .expect("the mirrored pump gets there")
        })
        .collect();
    steps_from_every_start(&s, "up the left end, hand-written model", Some(&mirrored));
}

/// Then with a learned model: babbling in the swing world, the learner finds the slope's
/// landmarks, the rates, and that the position's rate of change is the velocity (the schema
/// does not say so), and the learned model swings over the hill and up the left end from every
/// start.
#[test]
fn a_model_learned_from_babbling_swings_over_the_hill_and_up_the_left_end() {
    let over = scenario("over_the_hill.ron");
    let options = ExploreOptions::new(20_000, Policy::Babble);
    let exploration = explore(&over, &options, &mut |_| {}).expect("explores");
    assert!(
        exploration
            .schema
            .states
            .iter()
            .all(|s| s.derivative.is_none())
    );
    let learned = common::with_learned(&over, &exploration);
    let pos = learned.model.id("pos").expect("pos");
    assert_eq!(learned.model.var(pos).derivative, learned.model.id("vel"));
    let label = "over the hill, learned from 20,000 babbling steps";
    steps_from_every_start(&learned, label, None);
    let left = scenario("up_the_left.ron")
        .with_model(learned.model.clone(), learned.spec.clone())
        .expect("binds");
    let label = "up the left end, learned from 20,000 babbling steps";
    steps_from_every_start(&left, label, None);
}

/// The swing is in the chain: the velocity is pushed away from the target first, then toward it.
#[test]
fn the_chain_shows_the_swing() {
    let s = scenario("over_the_hill.ron");
    let report = qcm_scenario::run(&s).expect("runs").report;
    let signs: Vec<String> = report
        .chain
        .iter()
        .map(|e| format!("{} {}", e.var, e.actions[0].sign))
        .collect();
    assert!(report.success);
    assert!(signs.len() >= 3, "{signs:?}");
    assert!(signs.iter().all(|e| e.starts_with("vel ")), "{signs:?}");
    assert!(signs.windows(2).all(|w| w[0] != w[1]), "{signs:?}");
    assert_eq!(signs.last().map(String::as_str), Some("vel +"), "{signs:?}");
}

/// Where no swing is needed, none is made: into the valley the cart is pushed straight there,
/// and brakes so as to come to rest in the target rather than run past it.
#[test]
fn no_swing_where_pushing_toward_the_target_gets_there() {
    let s = scenario("into_the_valley.ron");
    let report = qcm_scenario::run(&s).expect("runs").report;
    assert!(report.success);
    // Pushed straight there (16 steps from rest), braking on arrival: no swing away.
    assert_eq!(report.chain[0].actions[0].sign, Sign::Minus);
    assert!(report.steps <= 32, "{} steps", report.steps);
    let goal = Goal(vec![
        Subgoal::ranged(&s.model, "pos", -0.7, -0.6).expect("a goal on pos"),
    ]);
    let (outcome, _) = agent(
        &s,
        &goal,
        SwingSetup {
            pos_m: -0.3,
            vel_m_s: 0.0,
        },
        true,
    );
    assert_eq!(outcome, Outcome::Attained);
}

/// Any goal on the position, alone or with the velocity at rest (come to rest there), from
/// starts across the track at rest and moving either way: 18 targets (-1.15 to 0.55 m, within
/// 0.03 m) from 10 starts at 3 speeds, 1080 runs. Some of these ask the cart to be at rest on a
/// slope steeper than its push, which it can be only at the top of a swing: braking so that the
/// stop lands in the target's far half gets it there too.
#[test]
fn every_goal_on_the_track_is_attained_from_everywhere() {
    let s = scenario("over_the_hill.ron");
    let mut failed = Vec::new();
    for g in 0..18 {
        let target = -1.15 + 0.1 * f64::from(g);
        for start in 0..10 {
            for vel_m_s in [-0.3, 0.0, 0.3] {
                let setup = SwingSetup {
                    pos_m: -1.15 + 0.19 * f64::from(start),
                    vel_m_s,
                };
                let on_pos = Subgoal::approx(&s.model, "pos", target, 0.03).expect("pos");
                let at_rest = Subgoal::approx(&s.model, "vel", 0.0, 0.02).expect("vel");
                for goal in [vec![on_pos], vec![on_pos, at_rest]] {
                    let n_goals = goal.len();
                    let (outcome, _) = agent(&s, &Goal(goal), setup, true);
                    if outcome != Outcome::Attained {
                        failed.push((target, n_goals, setup));
                    }
                }
            }
        }
    }
    assert!(failed.is_empty(), "{} failed: {failed:?}", failed.len());
}

/// A goal on the position and on its derivative: come to rest at the bottom (-0.52 m, within
/// 0.03 m, at under 0.02 m/s). Braking gets the cart there from every start across the track at
/// rest.
#[test]
fn the_cart_parks_at_the_bottom_from_everywhere() {
    let s = scenario("park_at_the_bottom.ron");
    let mut steps = Vec::new();
    for i in 0..=16 {
        let pos_m = -1.1 + 0.1 * f64::from(i);
        if (pos_m + 0.52).abs() <= 0.03 {
            continue;
        }
        let setup = SwingSetup {
            pos_m,
            vel_m_s: 0.0,
        };
        let (outcome, n) = agent(&s, &s.goal, setup, true);
        assert_eq!(outcome, Outcome::Attained, "from {setup:?}");
        steps.push(n);
    }
    let largest = steps.iter().max().copied().unwrap_or(0);
    eprintln!(
        "park at the bottom: median {} steps, largest {largest}",
        median(steps)
    );
}
