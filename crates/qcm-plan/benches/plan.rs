//! Planning cost per control step: one reverse traversal of the canonical model from states at
//! different points of the pick-and-place task, and how it scales with the model: generated
//! models of 1 to 1000 entities (Pole Coordinate Graph instances, as the canonical model's
//! `pcg` template) with a goal on one of them and on every one, and context chains 1 to 10 deep.
//! Sizes are in the benchmark names; `plan_entities/one_goal` should not grow with the model,
//! `plan_entities/every_goal` and `plan_contexts` should grow with the relations visited.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};

fn bench_plan(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/pick_and_place.ron"
    );
    let Ok(model) = qcm_model::load_file(path) else {
        return;
    };
    let Ok(goal) = Subgoal::new(
        &model,
        "dist_obj_green",
        Target::Approx {
            value: 0.0,
            tolerance: 0.02,
        },
    ) else {
        return;
    };
    let goal = Goal(vec![goal]);
    // The run's options: the reach rule with the control period of the simulator.
    let planner = Planner::with_options(
        &model,
        PlanOptions {
            step_s: Some(1.0 / 60.0),
            ..PlanOptions::default()
        },
    );
    // (name, holding, red_pressed, wall_there): the three phases of the task.
    let phases = [
        ("wall_closed", 0.0, 0.0, 1.0),
        ("fetch_object", 0.0, 1.0, 0.0),
        ("carry", 1.0, 1.0, 0.0),
    ];
    let mut group = c.benchmark_group("plan_step");
    for (name, holding, pressed, wall) in phases {
        let state = State::from_fn(&model, |var| match var {
            "holding" => Some(holding),
            "red_pressed" => Some(pressed),
            "wall_there" => Some(wall),
            "bumper" => Some(0.0),
            v if v.starts_with("or_") => Some(35.0),
            _ => Some(1.2),
        });
        group.bench_with_input(BenchmarkId::from_parameter(name), &state, |b, state| {
            b.iter(|| planner.plan(&goal, state))
        });
    }
    group.finish();
}

/// The momentum rule's cost: one plan of the swing world's model (a position with its velocity
/// as derivative) to get over the hill, from rest in the valley (short of energy), swinging
/// away, and with enough energy to arrive; and the paper's traversal from the same states.
fn bench_momentum(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/swing.ron");
    let Ok(model) = qcm_model::load_file(path) else {
        return;
    };
    let Ok(goal) = Subgoal::ranged(&model, "pos", 0.5, 0.6) else {
        return;
    };
    let goal = Goal(vec![goal]);
    let states = [
        ("at_rest", -0.5, 0.0),
        ("swinging_away", -0.7, -0.2),
        ("enough", -0.4, 0.45),
    ];
    let mut group = c.benchmark_group("plan_momentum");
    for momentum in [true, false] {
        let planner = Planner::with_options(
            &model,
            PlanOptions {
                momentum,
                ..PlanOptions::default()
            },
        );
        for (name, pos, vel) in states {
            let state = State::from_fn(&model, |var| match var {
                "pos" => Some(pos),
                _ => Some(vel),
            });
            let label = format!("{}/{name}", if momentum { "momentum" } else { "paper" });
            group.bench_with_input(BenchmarkId::from_parameter(label), &state, |b, state| {
                b.iter(|| planner.plan(&goal, state))
            });
        }
    }
    group.finish();
}

/// The model of `n` entities: each a Pole Coordinate Graph (a distance and its bearing, moved by
/// one drive action), as the canonical model's `pcg` template, with a bumper that stops every
/// distance while it touches.
fn entities_model(n: usize) -> String {
    let instances: String = (0..n)
        .map(|i| format!("(template: \"pcg\", args: {{\"e\": \"e{i}\"}}),"))
        .collect();
    format!(
        r#"(
    name: "entities",
    actions: [(name: "drive", values: "?")],
    templates: [(
        name: "pcg",
        params: ["e"],
        states: [
            (name: "dist_{{e}}", min: 0.0, bearing: "or_{{e}}"),
            (name: "or_{{e}}", min: -180.0, max: 180.0, angle: true),
        ],
        relations: [
            (target: "d_dist_{{e}}", parents: ["drive"], regions: [
                (when: [("bumper", Is("0")), ("or_{{e}}", In(-90.0, 90.0))], table: {{"-": "0", "0": "-", "+": "0"}}, rates: {{"0": (per_s: 0.25)}}),
                (when: [("bumper", Is("0")), ("or_{{e}}", In(90.0, 180.0))], table: {{"-": "0", "0": "+", "+": "0"}}, rates: {{"0": (per_s: 0.25)}}),
                (when: [("bumper", Is("0")), ("or_{{e}}", In(-180.0, -90.0))], table: {{"-": "0", "0": "+", "+": "0"}}, rates: {{"0": (per_s: 0.25)}}),
                (when: [("bumper", Is("+"))], table: {{"-": "0", "0": "0", "+": "0"}}),
            ]),
            (target: "d_or_{{e}}", parents: ["drive"], regions: [
                (when: [("or_{{e}}", In(0.0, 180.0))], table: {{"-": "-", "0": "+", "+": "+"}}, rates: {{"-": (per_s: 90.0), "0": (per_s: 10.0), "+": (per_s: 90.0)}}),
                (when: [("or_{{e}}", In(-180.0, 0.0))], table: {{"-": "-", "0": "-", "+": "+"}}, rates: {{"-": (per_s: 90.0), "0": (per_s: 10.0), "+": (per_s: 90.0)}}),
            ]),
        ],
    )],
    instances: [{instances}],
    discretes: [(name: "bumper", values: "0+")],
    relations: [(target: "d_bumper", parents: ["drive"], regions: [(when: [], table: {{"-": "-", "0": "0", "+": "-"}})])],
)"#
    )
}

/// A context chain `depth` deep: `x` rises under the action only where `c1` is `+`, `c1` only
/// where `c2` is, and so on; the last rises under the action alone. Every context starts at 0.
fn contexts_model(depth: usize) -> String {
    let discretes: String = (1..=depth)
        .map(|i| format!("(name: \"c{i}\", values: \"0+\"),"))
        .collect();
    let relations: String = (1..=depth)
        .map(|i| {
            let target = if i == 1 { "d_x".to_owned() } else { format!("d_c{}", i - 1) };
            format!(
                r#"(target: "{target}", parents: ["u"], regions: [(when: [("c{i}", Is("+"))], table: {{"0": "0", "+": "+"}}), (when: [("c{i}", Is("0"))], table: {{"0": "0", "+": "0"}})]),"#
            )
        })
        .chain(std::iter::once(format!(
            r#"(target: "d_c{depth}", parents: ["u"], regions: [(when: [], table: {{"0": "0", "+": "+"}})]),"#
        )))
        .collect();
    format!(
        r#"(name: "contexts", actions: [(name: "u", values: "0+")], states: [(name: "x")], discretes: [{discretes}], relations: [{relations}])"#
    )
}

fn bench_scaling(c: &mut Criterion) {
    let options = PlanOptions {
        step_s: Some(1.0 / 60.0),
        ..PlanOptions::default()
    };
    let reach = Target::Approx {
        value: 0.2,
        tolerance: 0.02,
    };
    let mut group = c.benchmark_group("plan_entities");
    for n in [1, 10, 100, 1000] {
        let model = qcm_model::load_str(&entities_model(n), "entities.ron")
            .unwrap_or_else(|e| panic!("the generated model of {n} entities: {e}"));
        // Every entity ahead and a little to the left, at different distances: each approach
        // faces first.
        let state = State::from_fn(&model, |name| {
            let i: f64 = name.rsplit('e').next()?.parse().ok()?;
            match name.split('_').next() {
                Some("dist") => Some(1.0 + i * 1e-3),
                Some("or") => Some(30.0),
                _ => None,
            }
        });
        let state = {
            let mut state = state;
            if let Some(bumper) = model.id("bumper") {
                state.set(bumper, 0.0);
            }
            state
        };
        let planner = Planner::with_options(&model, options);
        let goal_on = |i: usize| Subgoal::new(&model, &format!("dist_e{i}"), reach).ok();
        let Some(one) = goal_on(n - 1) else {
            return;
        };
        let Some(every) = (0..n).map(goal_on).collect::<Option<Vec<_>>>() else {
            return;
        };
        for (name, goal) in [("one_goal", Goal(vec![one])), ("every_goal", Goal(every))] {
            group.bench_with_input(BenchmarkId::new(name, n), &goal, |b, goal| {
                b.iter(|| planner.plan(goal, &state))
            });
        }
    }
    group.finish();
    let mut group = c.benchmark_group("plan_contexts");
    for depth in [1, 2, 5, 10] {
        let model = qcm_model::load_str(&contexts_model(depth), "contexts.ron")
            .unwrap_or_else(|e| panic!("the generated chain of {depth} contexts: {e}"));
        let state = State::from_fn(&model, |_| Some(0.0));
        let Ok(goal) = Subgoal::new(
            &model,
            "x",
            Target::Approx {
                value: 1.0,
                tolerance: 0.1,
            },
        ) else {
            return;
        };
        let goal = Goal(vec![goal]);
        let planner = Planner::with_options(&model, options);
        group.bench_with_input(BenchmarkId::from_parameter(depth), &goal, |b, goal| {
            b.iter(|| planner.plan(goal, &state))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_plan, bench_scaling, bench_momentum);
criterion_main!(benches);
