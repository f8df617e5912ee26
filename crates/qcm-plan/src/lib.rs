//! Reverse-graph planning over contextual qualitative causal models: the paper's Algorithms 1
//! and 2, as section 5.1 of the paper describes them.
//!
//! From each goal state not yet attained, the planner walks the causal graph backwards: a target
//! on a value becomes a desired sign of its change; a desired sign goes through the inverse of the
//! active truth table to the signs its parents need, or, when the active operating region cannot
//! give it, to subgoals that move the state into a region that can; an action variable records the
//! proposed sign. Every [`Proposal`] carries its chain from the original goal down to the action,
//! with the relation used at every link: that chain is the explanation.
//!
//! The planner is generic: it knows variables only through the [`qcm_model::Model`] and names no
//! robot, entity or world. A [`Planner`] holds no state between calls: a plan is a pure function of
//! the model, the goal and the state. A [`Replanner`] reuses the last plan while the state has not
//! changed in any way the traversal reads, and so returns the same plans with less work. Choosing among proposals is the controller's job, not this crate's.

//!
//! Where to read: `planner.rs` is Algorithms 1 and 2 (the traversal, Qinverse, getContext);
//! `plan.rs` what a plan holds; `reach.rs` the face-first rules (the reach rule and the paper's
//! anti-orbit rule); `ahead.rs` the look-ahead and row room that learned models need;
//! `conflict.rs` the goal states that latch or conflict; `momentum.rs` second-order chains (a
//! value and its declared derivative) and the swing a slope needs; `explain.rs` the plain-language
//! renderings; `replan.rs` the [`Replanner`], which plans again only when the abstract state
//! changes and returns the same plans.

mod ahead;
mod clear;
mod conflict;
mod explain;
mod goal;
mod momentum;
mod plan;
mod planner;
mod reach;
mod replan;

pub use explain::{explain, phrase, render_chain, render_via, why_not};
pub use goal::{Goal, GoalError, Subgoal, Target};
pub use plan::{Blocked, Energy, Link, Plan, PlanOptions, Proposal, Reason, State, Via};
pub use planner::Planner;
pub use qcm_model::wrap_deg;
pub use replan::Replanner;
