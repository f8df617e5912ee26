//! Planning cost per control step: one reverse traversal of the canonical model from states at
//! different points of the pick-and-place task.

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

criterion_group!(benches, bench_plan);
criterion_main!(benches);
