//! The agent loop over any [`qcm_world::World`]: bind a model to a world by name, then plan,
//! choose, act and record the subgoal chain step after step ([`run`]); or explore the world with a
//! policy and record a trace for the learner ([`explore_world`]).
//!
//! It depends on the world interface, the model, the planner, the drive control and the learner's
//! trace format, and on no simulator: the same code drives our robot, the tank of `qcm-tank`, or a
//! user's own world. What is particular to one world (a scripted tour that reads a simulator's
//! ground truth, drawing a run) stays with that world's composer.
//!
//! ```
//! use qcm_agent::{AgentOptions, Binding, Outcome, run};
//! use qcm_plan::{Goal, Subgoal, Target};
//!
//! let model = qcm_model::load_str(r#"(
//!     name: "tank",
//!     actions: [(name: "valve"), (name: "heater", values: "0+")],
//!     states: [(name: "level", min: 0.0, max: 1.0), (name: "temp")],
//!     relations: [
//!         (target: "d_level", parents: ["valve"], regions: [(when: [], table: {"-": "-", "0": "0", "+": "+"})]),
//!     ],
//! )"#, "tank.ron").unwrap();
//! let mut tank = qcm_tank::Tank::new(
//!     qcm_tank::TankParams::default(),
//!     qcm_tank::TankSetup { level_m: 0.2, temp_c: 20.0 },
//! ).unwrap();
//! let binding = Binding::new(&model, &tank).unwrap();
//! let goal = Goal(vec![Subgoal::new(&model, "level", Target::Approx { value: 0.5, tolerance: 0.01 }).unwrap()]);
//! let done = run(&mut tank, &binding, &model, &goal, &AgentOptions::default(), |_, _| {});
//! assert_eq!(done.outcome, Outcome::Attained);
//! assert!((tank.level_m() - 0.5).abs() <= 0.01);
//! ```

mod bind;
mod chain;
mod curious;
mod explore;
mod run;

pub use bind::{BindError, Binding};
pub use chain::{ActionSign, ChainEntry, FoldedChain, fold_corrections, worked_on};
pub use curious::Curious;
pub use explore::{Babble, Chooser, explore_world};
pub use run::{
    AgentOptions, AgentRun, CHATTER_STEPS, FLOW_JUMP, FLOW_SHARE, FLOW_STEADY, FLOW_WINDOW_S, Hold,
    MISSED, Outcome, PLACE_S, Revision, run,
};
