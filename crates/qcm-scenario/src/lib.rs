//! The composing layer: loads a RON scenario and the world model it names, builds the
//! simulator, the planner and the drive controller, runs the closed loop, and renders what
//! happened (summary, subgoal chain, RON report, SVG drawing, DOT graph).
//!
//! This is the only library crate that sees every other one; `xtask` is a thin command line over it.
//! The mapping from the simulator to the model is by name: every observed variable of the model
//! must be an observation of the simulator, and the scenario names the action the drive skill executes.
//!
//! ```no_run
//! let scenario = qcm_scenario::Scenario::load("scenarios/pick_and_place.ron").unwrap();
//! let run = qcm_scenario::run(&scenario).unwrap();
//! print!("{}", qcm_scenario::summary(&run.report));
//! ```

mod bound;
mod chart;
pub mod compare;
mod curve;
mod error;
mod explore;
mod file;
mod layouts;
mod learning;
mod render;
mod robot;
mod run;
mod svg;
mod sweep;
mod working;

pub use bound::{Reference, pick_and_place_lower_bound, pick_and_place_reference};
pub use curve::{
    ChainStep, CurveOptions, CurvePoint, CurveSummary, StepsToWorking, chain_signature,
    curve_points_table, curve_summary, curve_svg, curve_table, learning_curve, policy_name,
    same_chain, steps_to_working,
};
pub use error::{ScenarioError, Style};
pub use explore::{Exploration, ExploreOptions, Policy, explore, schema_of};
pub use file::{ControlSpec, GoalSpec, ScenarioFile, ScenarioSpec, SwingSpec, TankSpec};
pub use layouts::{
    Clearances, LayoutClass, LayoutError, LayoutViolation, MAX_ATTEMPTS, check_layout, classify,
    random_layout, random_layouts,
};
pub use learning::{
    ExplorationFiles, diff_files, exploration_files, learn_files, learn_report, model_ron,
    schema_path_for,
};
pub use qcm_agent::{ChainEntry, fold_corrections};
pub use qcm_learn::LearnOptions;
pub use render::{action_text, chain_text, goal_text, report_ron, summary};
pub use robot::RobotWorld;
pub use run::{Report, Run, Scenario, TracePoint, run};
pub use svg::svg;
pub use sweep::{
    LayoutResult, STUCK_SHARE, STUCK_TAIL, layout_file_stem, layout_scenario_ron, relative_path,
    stuck_heading, stuck_on, stuck_table, sweep, sweep_csv, sweep_ron, sweep_table, with_layout,
};
pub use working::{
    Judgement, Judging, Start, StartKind, WORKING_LAYOUTS, WORKING_SEED, WORKING_SHARE, WorkingSet,
    WorkingSetError, WorkingVerdict, is_working, judge,
};
