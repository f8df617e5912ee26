//! Closed-loop speed against the simulator's own: the canonical scenario's agent loop (sense,
//! plan, choose, act every control step), the simulator alone replaying the same actions through
//! the same world interface (the limit the loop can approach), and the scenario run end to end
//! (the loop plus the reference run and the report).
//!
//! Simulated seconds per wall second are the steps times the control period over the time
//! criterion reports; `cargo xtask bench-report` prints them.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use qcm_agent::{AgentOptions, Binding};
use qcm_algebra::Sign;
use qcm_plan::PlanOptions;
use qcm_scenario::{RobotWorld, Scenario};
use qcm_world::World;

/// The scenario's world, binding and loop options, as `qcm_scenario::run` builds them.
fn setup(scenario: &Scenario) -> Option<(RobotWorld, Binding, AgentOptions)> {
    let spec = &scenario.file.spec;
    let world = qcm_sim::World::new(spec.world, spec.layout).ok()?;
    let robot = RobotWorld {
        world,
        action: spec.control.action.clone(),
    };
    let binding = Binding::new(&scenario.model, &robot).ok()?;
    let control = &spec.control;
    let options = AgentOptions {
        plan: PlanOptions {
            anti_orbit_tolerance: control.anti_orbit_deg,
            reach: control.reach,
            step_s: Some(spec.world.dt_s),
            face_floor_deg: control.face_floor_deg,
            ..PlanOptions::default()
        },
        persistence: control.persistence,
        revise_after: (control.revise_after > 0).then_some(control.revise_after),
        chatter_hold: control.chatter_hold,
        max_steps: spec.max_steps,
        reuse_plans: true,
    };
    Some((robot, binding, options))
}

/// A world that records the actions it is given, to replay them without the agent.
struct Recording {
    inner: RobotWorld,
    actions: Vec<Vec<Option<Sign>>>,
}

impl World for Recording {
    fn observed(&self) -> Vec<String> {
        self.inner.observed()
    }
    fn actions(&self) -> Vec<qcm_world::ActionVar> {
        self.inner.actions()
    }
    fn sense(&mut self) -> Vec<Option<f64>> {
        self.inner.sense()
    }
    fn step(&mut self, actions: &[Option<Sign>]) {
        self.actions.push(actions.to_vec());
        self.inner.step(actions);
    }
    fn step_s(&self) -> f64 {
        self.inner.step_s()
    }
    fn episode_over(&self) -> bool {
        self.inner.episode_over()
    }
}

fn bench_closed_loop(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/pick_and_place.ron"
    );
    let Ok(scenario) = Scenario::load(path) else {
        return;
    };
    let Some((robot, binding, options)) = setup(&scenario) else {
        return;
    };
    // One run to learn the actions (and the step count) that the simulator alone replays.
    let mut recording = Recording {
        inner: robot.clone(),
        actions: Vec::new(),
    };
    qcm_agent::run(
        &mut recording,
        &binding,
        &scenario.model,
        &scenario.goal,
        &options,
        |_, _| {},
    );
    let actions = recording.actions;
    let n_steps = actions.len() as u64;

    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n_steps));
    // The limit: sense and step through the world interface, the loop's actions replayed.
    group.bench_function(BenchmarkId::new("simulator_alone", n_steps), |b| {
        b.iter(|| {
            let mut world = robot.clone();
            let mut sum = 0.0;
            for step in &actions {
                sum += black_box(world.sense()).len() as f64;
                world.step(step);
            }
            sum
        })
    });
    // The loop as it runs, and planning in full at every step (the same run, as before plans
    // were reused).
    for (name, reuse_plans) in [
        ("agent_loop", true),
        ("agent_loop_planning_every_step", false),
    ] {
        let options = AgentOptions {
            reuse_plans,
            ..options
        };
        group.bench_function(BenchmarkId::new(name, n_steps), |b| {
            b.iter(|| {
                let mut world = robot.clone();
                let model = &scenario.model;
                qcm_agent::run(
                    &mut world,
                    &binding,
                    model,
                    &scenario.goal,
                    &options,
                    |_, _| {},
                )
                .steps
            })
        });
    }
    // The name the README's earlier numbers used: the scenario run end to end.
    group.bench_function("pick_and_place", |b| {
        b.iter(|| qcm_scenario::run(&scenario).map(|r| r.report.steps))
    });
    group.finish();
}

criterion_group!(benches, bench_closed_loop);
criterion_main!(benches);
