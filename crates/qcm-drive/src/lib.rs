//! Drive control (the paper's section 5.2): choosing one action among those the planner proposes,
//! and turning the Drive sign into wheel commands.
//!
//! - [`Controller`] picks, for one action variable, the sign to execute from a [`qcm_plan::Plan`]:
//!   the first proposal in traversal order, unless [`Persistence`] keeps the previous choice.
//! - [`drive_skill`] maps the Drive sign to normalised wheel commands: `0` forward, `-` turn left
//!   in place, `+` turn right in place.
//!
//! The paper's third part, the anti-orbit rule, adds a subgoal, so it lives in the planner
//! ([`qcm_plan::PlanOptions::anti_orbit_tolerance`]). This crate knows no simulator: wheel
//! commands are plain numbers in [-1, 1] for whatever robot runs them.
//!
//! ```
//! use qcm_algebra::Sign;
//! use qcm_drive::{drive_skill, Wheels};
//! assert_eq!(drive_skill(Some(Sign::Minus)), Wheels { left: -1.0, right: 1.0 });
//! assert_eq!(drive_skill(None), Wheels { left: 0.0, right: 0.0 });
//! ```

use qcm_algebra::Sign;
use qcm_model::{Model, VarId};
use qcm_plan::{Plan, Proposal, Subgoal};
use serde::{Deserialize, Serialize};

/// Normalised wheel commands, each in [-1, 1]; (1, 1) is full speed forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheels {
    /// Left wheel.
    pub left: f64,
    /// Right wheel.
    pub right: f64,
}

/// The drive skill: the Drive sign to wheel commands. `None` (nothing proposed) stops.
pub fn drive_skill(drive: Option<Sign>) -> Wheels {
    let (left, right) = match drive {
        Some(Sign::Zero) => (1.0, 1.0),
        Some(Sign::Minus) => (-1.0, 1.0),
        Some(Sign::Plus) => (1.0, -1.0),
        None => (0.0, 0.0),
    };
    Wheels { left, right }
}

/// When to keep the action chosen at the previous step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Persistence {
    /// Always take the first proposal.
    Off,
    /// The paper's rule as printed: keep the previous action while any proposal still has it.
    /// With several goal branches alive at once this lets a lower branch hold on to the robot.
    AnyProposal,
    /// Keep the previous action while the subgoal it served still proposes it (the default): a
    /// subgoal being worked on is finished, and when it is done the first proposal takes over,
    /// instead of whichever other subgoal happens to share the last sign.
    #[default]
    SameSubgoal,
}

/// The action chosen at one step.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The sign executed.
    pub sign: Sign,
    /// The proposal it came from, with its chain.
    pub proposal: Proposal,
    /// Whether persistence kept it.
    pub persisted: bool,
}

/// Chooses, step after step, the sign of one action variable.
#[derive(Debug, Clone)]
pub struct Controller {
    action: VarId,
    persistence: Persistence,
    previous: Option<(Sign, Subgoal)>,
}

impl Controller {
    /// A controller for `action` with the given persistence.
    pub fn new(action: VarId, persistence: Persistence) -> Controller {
        Controller {
            action,
            persistence,
            previous: None,
        }
    }

    /// The action variable this controller drives.
    pub fn action(&self) -> VarId {
        self.action
    }

    /// Picks the sign for this step from the plan's proposals for the action; `None` when nothing
    /// is proposed for it.
    pub fn choose(&mut self, model: &Model, plan: &Plan) -> Option<Choice> {
        let mine: Vec<&Proposal> = plan
            .proposals
            .iter()
            .filter(|p| p.action == self.action)
            .collect();
        let kept = self.previous.and_then(|(sign, subgoal)| {
            mine.iter().copied().find(|p| {
                p.sign == sign
                    && match self.persistence {
                        Persistence::Off => false,
                        Persistence::AnyProposal => true,
                        Persistence::SameSubgoal => p.active_subgoal(model) == subgoal,
                    }
            })
        });
        let persisted = kept.is_some();
        let chosen = kept.or_else(|| mine.first().copied());
        self.previous = chosen.map(|p| (p.sign, p.active_subgoal(model)));
        chosen.map(|p| Choice {
            sign: p.sign,
            proposal: p.clone(),
            persisted,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use qcm_plan::{Goal, Planner, State, Target};

    /// Driving forward (0) brings `x` and `w` to 0; turning right (+) raises `y`.
    const MODEL: &str = r#"(
        name: "three_branches",
        actions: [(name: "drive")],
        states: [(name: "x"), (name: "y"), (name: "w")],
        relations: [
            (target: "d_x", parents: ["drive"], regions: [(when: [], table: {"-": "0", "0": "-", "+": "0"})]),
            (target: "d_w", parents: ["drive"], regions: [(when: [], table: {"-": "0", "0": "-", "+": "0"})]),
            (target: "d_y", parents: ["drive"], regions: [(when: [], table: {"-": "-", "0": "0", "+": "+"})]),
        ],
    )"#;

    /// The plan for the goal [y -> 1, x -> 0, w -> 0], in that priority.
    fn plan(model: &Model, x: f64, y: f64, w: f64) -> Plan {
        let approx = |name, value| {
            Subgoal::new(
                model,
                name,
                Target::Approx {
                    value,
                    tolerance: 0.1,
                },
            )
            .unwrap()
        };
        let goal = Goal(vec![approx("y", 1.0), approx("x", 0.0), approx("w", 0.0)]);
        let state = State::from_fn(model, |n| {
            Some(match n {
                "x" => x,
                "y" => y,
                _ => w,
            })
        });
        Planner::new(model).plan(&goal, &state)
    }

    fn run(mode: Persistence, states: &[(f64, f64, f64)]) -> Vec<(Sign, bool)> {
        let model = qcm_model::load_str(MODEL, "inline.ron").unwrap();
        let mut controller = Controller::new(model.id("drive").unwrap(), mode);
        states
            .iter()
            .map(|&(x, y, w)| {
                controller
                    .choose(&model, &plan(&model, x, y, w))
                    .map(|c| (c.sign, c.persisted))
                    .unwrap()
            })
            .collect()
    }

    #[test]
    fn a_new_higher_goal_waits_for_the_running_subgoal_except_without_persistence() {
        // x is being driven to 0 when y (higher priority, turn right) becomes pending.
        let steps = [(1.0, 1.0, 0.0), (1.0, 0.0, 0.0)];
        assert_eq!(
            run(Persistence::Off, &steps),
            vec![(Sign::Zero, false), (Sign::Plus, false)]
        );
        assert_eq!(
            run(Persistence::AnyProposal, &steps),
            vec![(Sign::Zero, false), (Sign::Zero, true)]
        );
        assert_eq!(
            run(Persistence::SameSubgoal, &steps),
            vec![(Sign::Zero, false), (Sign::Zero, true)]
        );
    }

    #[test]
    fn only_the_paper_rule_lets_another_subgoal_hold_on_to_a_shared_sign() {
        // x reaches 0; y (turn right) and w (forward) are pending. Forward was the last action.
        let steps = [(1.0, 1.0, 1.0), (0.0, 0.0, 1.0)];
        assert_eq!(
            run(Persistence::AnyProposal, &steps),
            vec![(Sign::Zero, false), (Sign::Zero, true)]
        );
        assert_eq!(
            run(Persistence::SameSubgoal, &steps),
            vec![(Sign::Zero, false), (Sign::Plus, false)]
        );
    }

    #[test]
    fn nothing_proposed_stops_the_wheels() {
        let model = qcm_model::load_str(MODEL, "inline.ron").unwrap();
        let mut controller = Controller::new(model.id("drive").unwrap(), Persistence::default());
        let choice = controller.choose(&model, &plan(&model, 0.0, 1.0, 0.0));
        assert!(choice.is_none());
        assert_eq!(
            drive_skill(choice.map(|c| c.sign)),
            Wheels {
                left: 0.0,
                right: 0.0
            }
        );
    }
}
