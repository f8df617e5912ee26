//! What the planner returns: plans, proposals with their chains, blocked branches and why, and
//! the state and options the traversal reads.

use std::cell::RefCell;

use qcm_algebra::Sign;
use qcm_model::{Model, RegionIdx, RelId, VarId};

use crate::goal::{Subgoal, Target};
use crate::replan::Guard;

/// Current values of the observed variables, indexed by [`VarId::index`].
#[derive(Debug, PartialEq, Default)]
pub struct State {
    values: Vec<Option<f64>>,
}

impl Clone for State {
    fn clone(&self) -> State {
        State {
            values: self.values.clone(),
        }
    }

    /// Copies into the values already held, without allocating (a loop that keeps the last
    /// step's state does so every step).
    fn clone_from(&mut self, source: &State) {
        self.values.clone_from(&source.values);
    }
}

impl State {
    /// A state with a value for every observed variable that `value` knows by name.
    pub fn from_fn(model: &Model, mut value: impl FnMut(&str) -> Option<f64>) -> State {
        let mut values = vec![None; model.variables().len()];
        for id in model.observed() {
            values[id.index()] = value(model.name(id));
        }
        State { values }
    }

    /// The value of a variable, if known.
    pub fn get(&self, id: VarId) -> Option<f64> {
        self.values.get(id.index()).copied().flatten()
    }

    /// Sets the value of a variable.
    pub fn set(&mut self, id: VarId, value: f64) {
        if let Some(slot) = self.values.get_mut(id.index()) {
            *slot = Some(value);
        }
    }
}

/// One traversal's inputs: the state, and the goal states that a subgoal must not break for
/// good. It reads as the state. While a [`crate::Replanner`] plans, every reading of the state
/// that is not a function of the state's cells is recorded in `guards`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Walk<'a> {
    pub(crate) state: &'a State,
    /// Values that stand in for the state's (a predicted state), the last of a variable first.
    pub(crate) overlay: &'a [(VarId, f64)],
    pub(crate) goal: &'a [Subgoal],
    /// The goal states that hold in `state`, in goal order.
    pub(crate) attained: &'a [Subgoal],
    /// Whether each goal state holds, in goal order.
    pub(crate) holding: &'a [bool],
    /// The goal states' variables and indices, sorted: the goal states on a variable.
    pub(crate) by_var: &'a [(VarId, usize)],
    pub(crate) guards: Option<&'a RefCell<Vec<(usize, Guard)>>>,
}

impl<'a> Walk<'a> {
    /// A walk of `state` with no goal and no guards.
    pub(crate) fn of(state: &'a State) -> Walk<'a> {
        Walk {
            state,
            overlay: &[],
            goal: &[],
            attained: &[],
            holding: &[],
            by_var: &[],
            guards: None,
        }
    }

    /// The value of a variable: the overlay's, else the state's.
    pub(crate) fn get(&self, id: VarId) -> Option<f64> {
        match self.overlay.iter().rev().find(|(k, _)| *k == id) {
            Some((_, x)) => Some(*x),
            None => self.state.get(id),
        }
    }

    /// The goal states on `var`, in goal order.
    pub(crate) fn goal_on(&self, var: VarId) -> impl Iterator<Item = Subgoal> + '_ {
        let from = self.by_var.partition_point(|(k, _)| *k < var);
        self.by_var[from..]
            .iter()
            .take_while(move |(k, _)| *k == var)
            .map(|(_, i)| self.goal[*i])
    }

    /// Records a guard when guards are being recorded, with the number of proposals the plan
    /// held when it was read (none of those depends on it); a guard read again is kept where it
    /// was first read.
    pub(crate) fn record(&self, plan: &Plan, guard: impl FnOnce() -> Guard) {
        if let Some(guards) = self.guards {
            let guard = guard();
            let mut guards = guards.borrow_mut();
            if !guards.iter().any(|(_, g)| *g == guard) {
                guards.push((plan.proposals.len(), guard));
            }
        }
    }
}

impl std::ops::Deref for Walk<'_> {
    type Target = State;
    fn deref(&self) -> &State {
        self.state
    }
}

/// How a link of a chain was derived from the link before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Via {
    /// The original goal state.
    Goal,
    /// One step up from a value to its change: to reach the target the value must move this way.
    Change,
    /// The inverse of the active truth table of a relation (the paper's Qinverse).
    Inverse {
        /// The relation.
        relation: RelId,
        /// Its active region.
        region: RegionIdx,
    },
    /// A condition of the operating region where the relation yields the needed sign (the
    /// paper's getContext): the state must first move into that region.
    Context {
        /// The relation.
        relation: RelId,
        /// The region to enter.
        region: RegionIdx,
    },
    /// Face the target before approaching it (the reach rule, or the paper's anti-orbit rule), from the distance's
    /// declared bearing.
    AntiOrbit,
    /// A condition of the operating region that lets the value pass a landmark on its own axis
    /// between it and its target: where the value stands now the change has the needed sign, but
    /// beyond `at` (other values as they are) it would not, so the way is cleared first.
    Ahead {
        /// The change relation.
        relation: RelId,
        /// The region that lets the value pass.
        region: RegionIdx,
        /// The landmark the value could not pass otherwise.
        at: f64,
    },
    /// The value before this link has a declared derivative (this link's variable), and the
    /// derivative is pushed this way because of the energy the second-order chain has (see
    /// [`PlanOptions::momentum`]): short of reaching the target (a swing that builds it up),
    /// enough, or too much (braking, not to run past it).
    Momentum {
        /// The derivative's change relation, whose rates give the acceleration.
        relation: RelId,
        /// What the pair's energy is for the target.
        energy: Energy,
    },
}

/// What a second-order chain's energy is for its target ([`Via::Momentum`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Energy {
    /// Pushing toward the target from now on would not get the value there: it swings.
    Short,
    /// Pushing toward the target from now on gets the value there.
    Enough,
    /// Moving toward the target, the value would run past its far side unless it brakes now.
    TooMuch,
}

/// One link of a subgoal chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The subgoal.
    pub subgoal: Subgoal,
    /// How it follows from the previous link.
    pub via: Via,
}

/// An action sign the planner proposes, with the chain from the original goal down to it: its explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    /// The action variable.
    pub action: VarId,
    /// The sign proposed for it.
    pub sign: Sign,
    /// From the original goal state (first) to the action (last).
    pub chain: Vec<Link>,
}

impl Proposal {
    /// The deepest subgoal on an observed value: what the action is working on now (the entry
    /// of the paper's list of subgoals).
    pub fn active_subgoal(&self, model: &Model) -> Subgoal {
        self.chain
            .iter()
            .rev()
            .map(|l| l.subgoal)
            .find(|s| s.is_on_value(model))
            .or(self.chain.first().map(|l| l.subgoal))
            .unwrap_or(Subgoal {
                var: self.action,
                target: Target::Sign(self.sign),
            })
    }
}

/// Why a branch of the traversal found no action.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// Nothing in the model changes this variable.
    NoRelation,
    /// No operating region of the relation yields the needed sign deterministically.
    NoRegionYields {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
    },
    /// Only the `otherwise` part of the context space yields the sign, and it is not a region a
    /// planner can aim at.
    OnlyOtherwiseYields {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
    },
    /// The state has no value for a variable the traversal needs.
    NoValue {
        /// The variable.
        var: VarId,
    },
    /// The action cannot take the sign.
    ActionCannot {
        /// The sign needed.
        sign: Sign,
    },
    /// The subgoal is already on the chain: following it again would loop.
    Loop,
    /// The chain reached [`PlanOptions::max_depth`] links.
    TooDeep,
    /// Every region that yields the needed sign breaks another goal state that the model could
    /// not restore afterwards (a latch, a grip nothing releases): the goals conflict.
    Conflict {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
        /// The goal state every way breaks.
        goal: Subgoal,
    },
    /// The state meets every condition of the region that yields the sign, but sits on a
    /// landmark that an earlier-listed region owns, and nothing moves it off.
    OnLandmark,
    /// The target asks for a magnitude that a relation on signs cannot give (a value set by an
    /// instantaneous relation can only be steered to a sign).
    BeyondSigns,
}

/// A branch of the traversal that ended without an action.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocked {
    /// From the original goal state to the subgoal that could not be served.
    pub chain: Vec<Link>,
    /// Why.
    pub reason: Reason,
}

/// What the planner returns for one state: the proposals of every goal state not yet attained.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// Proposed actions, in traversal order: goal states in order, region conditions in the order
    /// the model lists them.
    pub proposals: Vec<Proposal>,
    /// Branches that found no action, loops among them.
    pub blocked: Vec<Blocked>,
    /// Branches that need no action: a relation without parents yields the needed sign where
    /// the state is (a reflex or a latch), so the world brings it about by itself.
    pub waiting: Vec<Vec<Link>>,
    /// Whether every goal state holds.
    pub attained: bool,
}

impl Plan {
    /// Records a branch that found no action.
    pub(crate) fn block(&mut self, chain: &[Link], reason: Reason) {
        self.blocked.push(Blocked {
            chain: chain.to_vec(),
            reason,
        });
    }
}

/// Options of the traversal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// The paper's anti-orbit rule: before approaching a distance that declares a `bearing`, face
    /// it to within this many units of the bearing (degrees for an orientation). `None`: off
    /// (the default). When set, it replaces [`PlanOptions::reach`].
    pub anti_orbit_tolerance: Option<f64>,
    /// The principled answer to the orbit problem (the default): a distance that declares a
    /// `bearing` is a pair of polar coordinates of one point, and driving on along the heading
    /// brings the distance no lower than `d * |sin(bearing)|`, the offset of the point from the
    /// line. So before the distance is approached, the bearing is brought to within
    /// `asin(b / 2d)` of 0, where `b` is the largest distance the target accepts, as soon as the
    /// line misses the target by more than `b` (aiming at half of it and accepting all of it is
    /// the hysteresis that keeps the robot from correcting every step); no closer than
    /// half the turn one control step makes (from the bearing's rate and [`PlanOptions::step_s`]).
    /// Along a straight line `d * sin(bearing)` does not change, so once faced the robot drives
    /// on without correcting. `false` with no anti-orbit tolerance: the distance is approached
    /// at whatever bearing it has (the paper's orbit).
    pub reach: bool,
    /// The control period in seconds, for the finest bearing the reach rule asks for (`None`:
    /// no floor).
    pub step_s: Option<f64>,
    /// The finest bearing, in degrees, the reach rule asks for whatever the control period
    /// allows: a deadband for bearings that noisy sensors make flicker (about twice their noise's
    /// standard deviation); default 0.
    pub face_floor_deg: f64,
    /// Longest chain followed before the branch is cut as a loop (default 64).
    pub max_depth: usize,
    /// Second-order chains (the default): a value whose model declares a `derivative` (a
    /// position and its velocity) is moved through the energy of the pair, not region by region.
    /// The derivative's change relation, with its rates, is an acceleration along the value's
    /// axis. The derivative is pushed toward the target, except while the value moves away from
    /// it without the energy to come back over what lies ahead (pushing toward it from then on,
    /// the potential of that acceleration, each rate less its spread, would not stay below
    /// `v²/2` all the way): then it is pushed on the way it points, a swing that builds up
    /// energy (see `momentum.rs`); and moving toward a target whose far side lies inside the
    /// domain, it brakes where braking from then on would stop it only beyond that side, until
    /// it would stop before the target's middle.
    /// `false`: the paper's traversal, which oscillates at the foot
    /// of a slope the action cannot climb. Where the value is, the region must determine a row
    /// with a rate for each way pushed, or the paper's traversal is used.
    pub momentum: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            anti_orbit_tolerance: None,
            reach: true,
            step_s: None,
            face_floor_deg: 0.0,
            max_depth: 64,
            momentum: true,
        }
    }
}
