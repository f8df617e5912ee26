//! Q-learning and Dyna-Q on a 1-D corridor: both learn it, and Dyna-Q needs fewer real steps.

use qcm_algebra::{Sign, SignSet};
use qcm_rl::{Bins, Discretiser, RlOptions, Trainer};
use qcm_world::{ActionVar, World};

/// Cells 0 to `LENGTH - 1`; `-` moves one cell left, `+` one right, `0` stays.
const LENGTH: u32 = 20;

struct Corridor {
    x: f64,
    /// Report the position only every other step (a sensor that drops values).
    dropping: bool,
    steps: u64,
}

impl Corridor {
    fn at(x: u32) -> Corridor {
        Corridor {
            x: f64::from(x),
            dropping: false,
            steps: 0,
        }
    }
}

impl World for Corridor {
    fn observed(&self) -> Vec<String> {
        vec!["x".to_owned()]
    }
    fn actions(&self) -> Vec<ActionVar> {
        vec![ActionVar {
            name: "move".to_owned(),
            signs: SignSet::ANY,
        }]
    }
    fn sense(&mut self) -> Vec<Option<f64>> {
        vec![(!self.dropping || self.steps.is_multiple_of(2)).then_some(self.x)]
    }
    fn step(&mut self, actions: &[Option<Sign>]) {
        let push = f64::from(actions[0].map_or(0, Sign::value));
        self.x = (self.x + push).clamp(0.0, f64::from(LENGTH - 1));
        self.steps += 1;
    }
    fn step_s(&self) -> f64 {
        1.0
    }
}

fn at_the_end(values: &[f64]) -> bool {
    values[0] >= f64::from(LENGTH - 1)
}

fn cells() -> Discretiser {
    Discretiser::new(vec![Bins::Edges((1..LENGTH).map(f64::from).collect())]).expect("valid")
}

fn options(planning_updates: u32, seed: u64) -> RlOptions {
    RlOptions {
        hold_steps: 1,
        episode_steps: 200,
        epsilon_decay_steps: 2_000,
        learning_rate: 0.5,
        planning_updates,
        seed,
        ..RlOptions::default()
    }
}

/// Whether the greedy policy walks straight to the end from every cell.
fn solved(trainer: &Trainer<Corridor>) -> bool {
    let steps = trainer
        .greedy()
        .evaluate((0..LENGTH).map(Corridor::at), &at_the_end, 100)
        .expect("runs");
    let straight: Vec<Option<u64>> = (0..LENGTH)
        .map(|x| Some(u64::from(LENGTH - 1 - x)))
        .collect();
    steps == straight
}

/// Real steps until the greedy policy is optimal from every cell, checked every 50 steps, or
/// `None` within `budget`.
fn steps_to_solve(planning_updates: u32, seed: u64, budget: u64) -> Option<u64> {
    let mut trainer = Trainer::new(
        cells(),
        &Corridor::at(0).actions(),
        options(planning_updates, seed),
    )
    .expect("valid options");
    let mut new_world =
        |episode_seed: u64| Corridor::at((episode_seed % u64::from(LENGTH - 1)) as u32);
    let mut checkpoint = 0;
    while checkpoint < budget {
        checkpoint += 50;
        trainer
            .train_until(&mut new_world, &at_the_end, checkpoint)
            .expect("trains");
        if solved(&trainer) {
            return Some(trainer.progress().env_steps);
        }
    }
    None
}

#[test]
fn both_learn_the_corridor_and_dyna_q_needs_fewer_real_steps() {
    let seeds = 1..=5u64;
    let q: Vec<Option<u64>> = seeds
        .clone()
        .map(|s| steps_to_solve(0, s, 60_000))
        .collect();
    let dyna: Vec<Option<u64>> = seeds.map(|s| steps_to_solve(20, s, 60_000)).collect();
    assert!(q.iter().all(Option::is_some), "Q-learning: {q:?}");
    assert!(dyna.iter().all(Option::is_some), "Dyna-Q: {dyna:?}");
    let median = |v: &[Option<u64>]| {
        let mut v: Vec<u64> = v.iter().flatten().copied().collect();
        v.sort_unstable();
        v[v.len() / 2]
    };
    let (q, dyna) = (median(&q), median(&dyna));
    eprintln!(
        "real steps to solve the corridor (median of 5 seeds): Q-learning {q}, Dyna-Q {dyna}"
    );
    assert!(
        2 * dyna < q,
        "Dyna-Q should need far fewer real steps: {dyna} against Q-learning's {q}"
    );
}

#[test]
fn the_same_seed_gives_the_same_learner_whatever_the_checkpoints() {
    let run = |checkpoints: &[u64]| {
        let mut trainer = Trainer::new(cells(), &Corridor::at(0).actions(), options(5, 3))
            .expect("valid options");
        let mut new_world = |seed: u64| Corridor::at((seed % 7) as u32);
        for &c in checkpoints {
            trainer
                .train_until(&mut new_world, &at_the_end, c)
                .expect("trains");
        }
        let policy: Vec<Option<u64>> = (0..LENGTH)
            .map(|x| {
                trainer
                    .greedy()
                    .run(Corridor::at(x), &at_the_end, 100, 9)
                    .expect("runs")
            })
            .collect();
        (trainer.progress(), policy)
    };
    let once = run(&[3_000]);
    assert_eq!(once, run(&[100, 1_000, 2_999, 3_000]));
    assert!(once.0.env_steps >= 3_000 && once.0.first_success.is_some());
    let other_seed = {
        let mut trainer = Trainer::new(cells(), &Corridor::at(0).actions(), options(5, 4))
            .expect("valid options");
        let mut new_world = |seed: u64| Corridor::at((seed % 7) as u32);
        trainer
            .train_until(&mut new_world, &at_the_end, 3_000)
            .expect("trains")
    };
    assert_ne!(once.0, other_seed, "another seed explores differently");
}

#[test]
fn a_missing_value_keeps_its_last_one() {
    // The sensor drops every other value; with the last value kept the corridor is learned all
    // the same (by Q-learning: Dyna-Q's last-seen model would remember a stale value as where a
    // move led).
    let mut trainer =
        Trainer::new(cells(), &Corridor::at(0).actions(), options(0, 2)).expect("valid options");
    let mut new_world = |seed: u64| Corridor {
        dropping: true,
        ..Corridor::at((seed % u64::from(LENGTH - 1)) as u32)
    };
    trainer
        .train_until(&mut new_world, &at_the_end, 40_000)
        .expect("trains");
    // The goal shows a step late half the time, so the policy is judged on getting there.
    for x in 0..LENGTH {
        let world = Corridor {
            dropping: true,
            ..Corridor::at(x)
        };
        let steps = trainer
            .greedy()
            .run(world, &at_the_end, 100, 1)
            .expect("runs");
        assert!(
            steps.is_some_and(|s| s <= u64::from(2 * LENGTH)),
            "from {x}: {steps:?}"
        );
    }
}

#[test]
fn a_world_that_reports_too_few_values_is_an_error() {
    let two = Discretiser::new(vec![Bins::Sign, Bins::Sign]).expect("valid");
    let mut trainer =
        Trainer::new(two, &Corridor::at(0).actions(), options(0, 1)).expect("valid options");
    let err = trainer
        .train_until(&mut |_| Corridor::at(0), &at_the_end, 10)
        .expect_err("one value for two variables");
    assert_eq!(
        err.to_string(),
        "the world reports 1 observed values, the discretisation cuts 2"
    );
    let bad = RlOptions {
        discount: 1.5,
        ..RlOptions::default()
    };
    assert!(Trainer::<Corridor>::new(cells(), &Corridor::at(0).actions(), bad).is_err());
}
