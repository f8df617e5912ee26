//! Planning once per abstract state: a plan is reused for as long as nothing it was computed
//! from has changed in a way it reads.
//!
//! Almost everything the traversal reads of the state is qualitative: which side of each
//! landmark a value lies (the active regions, unmet conditions, signs, values on a landmark).
//! That is the state's *cells*: for each observed value, its place among the landmarks that the
//! model's conditions put on it and 0. A few readings are quantitative, and each is recorded as a
//! [`Guard`] while the plan is made, with what it gave:
//!
//! - whether a target holds, and how far a value is from one (the sign of the step and where it
//!   ends, which the look-ahead reads);
//! - the order of rows by the room they leave (the rate times room ranking);
//! - the reach rule's facing subgoal (the line's offset, the tolerance, the state predicted after
//!   the turn);
//! - the momentum rule's decision (the energy of a value and its derivative against the
//!   potential ahead).
//!
//! A later state with the same cells whose guards all give what they gave gets the same plan,
//! because the traversal is a deterministic function of what it reads. It is reused; anything
//! else is planned again. The plan is then identical, not approximately so.

use std::cell::RefCell;
use std::cmp::Ordering;

use qcm_algebra::{Condition, Sign};
use qcm_model::{RegionIdx, RelId, VarId};

use crate::goal::{Goal, Subgoal, Target, remaining};
use crate::momentum::Momentum;
use crate::plan::{Link, Plan, State, Walk};
use crate::planner::Planner;

/// A quantitative reading of the state made while planning, and what it gave.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Guard {
    /// Whether a subgoal holds ([`Planner::holds`]).
    Holds {
        /// The subgoal.
        subgoal: Subgoal,
        /// Whether it held.
        holds: bool,
    },
    /// How far a value is from a target, as far as the traversal reads it (see [`reached`]).
    Remaining {
        /// The variable.
        var: VarId,
        /// The target.
        target: Target,
        /// What was read.
        seen: Option<(Sign, u64, Sign)>,
    },
    /// The rows of a relation compared by the room they leave ([`Planner::rooms`]).
    Room {
        /// The relation.
        relation: RelId,
        /// Its active region.
        region: RegionIdx,
        /// The rows compared.
        rows: Vec<Vec<Sign>>,
        /// The region the chain was entering.
        entering: Option<(RelId, RegionIdx)>,
        /// How each pair of rows compared (see [`pairwise`]).
        order: Vec<Ordering>,
    },
    /// Whether each goal state holds, in goal order (read where a row may undo one that does).
    Holding(Vec<bool>),
    /// The reach rule's facing subgoal ([`Planner::face_candidate`]) and, when there was one,
    /// whether facing paid ([`Planner::pays_to_face`]).
    Face {
        /// The distance approached.
        var: VarId,
        /// Its change.
        change: VarId,
        /// The chain's last link when it was asked.
        last: Link,
        /// The facing subgoal.
        candidate: Option<Subgoal>,
        /// Whether it paid.
        pays: bool,
    },
    /// The momentum rule's decision for a value with a declared derivative
    /// ([`Planner::momentum_choice`]).
    Momentum {
        /// The value.
        var: VarId,
        /// Its target.
        target: Target,
        /// What the rule decided.
        choice: Option<Momentum>,
    },
}

impl Guard {
    /// Whether the reading gives in `state` what it gave when it was recorded.
    fn still(&self, planner: &Planner<'_>, goal: &Goal, state: &State) -> bool {
        match self {
            Guard::Holding(holding) => goal
                .0
                .iter()
                .map(|g| planner.holds(g, state))
                .eq(holding.iter().copied()),
            Guard::Holds { subgoal, holds } => planner.holds(subgoal, state) == *holds,
            Guard::Remaining { var, target, seen } => state.get(*var).is_some_and(|current| {
                let angle = planner.model().var(*var).angle;
                reached(current, remaining(*target, current, angle)) == *seen
            }),
            Guard::Room {
                relation,
                region,
                rows,
                entering,
                order,
            } => {
                let walk = Walk::of(state);
                let relation = planner.model().relation(*relation);
                pairwise(&planner.rooms(relation, *region, rows, *entering, &walk)) == *order
            }
            Guard::Face {
                var,
                change,
                last,
                candidate,
                pays,
            } => {
                let now = planner.face_candidate(*var, *change, *last, state);
                now == *candidate
                    && now.is_none_or(|c| planner.pays_to_face(&c, *change, state) == *pays)
            }
            Guard::Momentum {
                var,
                target,
                choice,
            } => planner.momentum_choice(*var, *target, &Walk::of(state)) == *choice,
        }
    }
}

/// What the traversal reads of the step from `current` to a target: its sign, the exact value
/// where it ends (`current + step`, the end of the look-ahead's stretches) and the sign of the end
/// against `current`.
pub(crate) fn reached(current: f64, step: Option<f64>) -> Option<(Sign, u64, Sign)> {
    step.map(|step| {
        let end = current + step;
        (Sign::of(step), end.to_bits(), Sign::of(end - current))
    })
}

/// How each pair of values compares, `(0, 1), (0, 2), .., (1, 2), ..`: a stable sort on them
/// gives the same order exactly when these do.
pub(crate) fn pairwise(values: &[f64]) -> Vec<Ordering> {
    let mut order = Vec::new();
    for (i, a) in values.iter().enumerate() {
        for b in &values[i + 1..] {
            order.push(a.total_cmp(b));
        }
    }
    order
}

/// A plan, and the cells and guards it was made under.
#[derive(Debug, Clone)]
struct Cached {
    cells: Vec<u32>,
    /// Each guard with the number of proposals the plan held when it was read.
    guards: Vec<(usize, Guard)>,
    plan: Plan,
    /// The plan's first proposals, when only they were known for a later state.
    prefix: Plan,
}

impl Cached {
    /// How many of the plan's first proposals are those of the plan for a state with these
    /// cells: `None` when the cells differ, `usize::MAX` when the whole plan is. The traversal
    /// only appends, so everything it proposed before the first guard that gives something else
    /// is proposed again.
    fn known(
        &self,
        cells: &[u32],
        planner: &Planner<'_>,
        goal: &Goal,
        state: &State,
    ) -> Option<usize> {
        if self.cells != cells {
            return None;
        }
        Some(
            self.guards
                .iter()
                .find(|(_, g)| !g.still(planner, goal, state))
                .map_or(usize::MAX, |(n_before, _)| *n_before),
        )
    }
}

/// How many recent plans are kept: a state often goes back to the cells it has just left (a
/// bearing flickering about 0).
const N_KEPT: usize = 2;

/// What is known of the plan for a state without planning it again ([`Replanner::known`]).
#[derive(Debug, Clone, Copy)]
pub struct Known<'a> {
    /// The plan (`complete`), or only its first proposals: exactly those the plan starts with,
    /// no blocked and no waiting branches.
    pub plan: &'a Plan,
    /// Whether `plan` is the whole plan.
    pub complete: bool,
}

/// A planner for one goal that plans again only when the abstract state changes: the plan it
/// returns is always the one [`Planner::plan`] returns for the same state, reused while the
/// state's cells and the guards it was made under are unchanged (see the module doc).
///
/// ```
/// use qcm_plan::{Goal, Planner, Replanner, State, Subgoal, Target};
/// let model = qcm_model::load_str(r#"(
///     name: "heater",
///     actions: [(name: "power", values: "0+")],
///     states: [(name: "temp")],
///     relations: [(target: "d_temp", parents: ["power"], regions: [(when: [], table: {"0": "-", "+": "+"})])],
/// )"#, "heater.ron").unwrap();
/// let goal = Goal(vec![Subgoal::new(&model, "temp", Target::Approx { value: 21.0, tolerance: 0.5 }).unwrap()]);
/// let planner = Planner::new(&model);
/// let mut replanner = Replanner::new(&planner, &goal);
/// for temp in [18.0, 18.5, 19.0] {
///     let state = State::from_fn(&model, |_| Some(temp));
///     assert_eq!(*replanner.plan(&state), planner.plan(&goal, &state));
/// }
/// assert_eq!((replanner.n_planned(), replanner.n_reused()), (1, 2));
/// ```
#[derive(Debug, Clone)]
pub struct Replanner<'p, 'm> {
    planner: &'p Planner<'m>,
    goal: Goal,
    /// Per observed variable: its index and the landmarks its values are compared with, sorted.
    landmarks: Vec<(VarId, Vec<f64>)>,
    /// The cells of the state being planned for.
    cells: Vec<u32>,
    /// The most recent plans, the latest first.
    cached: Vec<Cached>,
    n_planned: u64,
    n_reused: u64,
}

impl<'p, 'm> Replanner<'p, 'm> {
    /// A replanner for `goal` over `planner`'s model and options.
    pub fn new(planner: &'p Planner<'m>, goal: &Goal) -> Replanner<'p, 'm> {
        let model = planner.model();
        let landmarks = model
            .observed()
            .map(|id| {
                let mut marks = vec![0.0];
                // The narrowed conditions of learned event regions are read like conditions.
                let cores = planner.cores.iter().flatten().flatten().flatten();
                for (k, condition) in model
                    .relations()
                    .iter()
                    .flat_map(|r| &r.regions)
                    .flat_map(|r| &r.when.conditions)
                    .chain(cores)
                {
                    if let (true, Condition::InRange(range)) = (*k == id, condition) {
                        marks.extend([range.min(), range.max()]);
                    }
                }
                marks.sort_by(f64::total_cmp);
                marks.dedup();
                (id, marks)
            })
            .collect();
        Replanner {
            planner,
            goal: goal.clone(),
            landmarks,
            cells: Vec::new(),
            cached: Vec::with_capacity(N_KEPT),
            n_planned: 0,
            n_reused: 0,
        }
    }

    /// The plan for `state`: [`Planner::plan`] of the goal, computed again only when the
    /// abstract state has changed since it was last computed.
    pub fn plan(&mut self, state: &State) -> &Plan {
        self.fill_cells(state);
        let hit = self.cached.iter().position(|c| {
            c.known(&self.cells, self.planner, &self.goal, state) == Some(usize::MAX)
        });
        match hit {
            Some(i) => self.reuse(i),
            None => self.replan(state),
        }
        &self.cached[0].plan
    }

    /// What is known of the plan for `state` without planning: the whole plan when nothing it
    /// reads has changed, else its first proposals when a recent plan's are still the same (a
    /// plan known in part is never attained: a goal state that does not hold was traversed to
    /// propose them); the plan, planned again, when nothing is known.
    ///
    /// A controller that takes the first proposal, or keeps one it finds among them, needs no
    /// more than these; [`Self::plan`] gives the rest when it does.
    pub fn known(&mut self, state: &State) -> Known<'_> {
        self.fill_cells(state);
        let mut best: Option<(usize, usize)> = None;
        for (i, cached) in self.cached.iter().enumerate() {
            match cached.known(&self.cells, self.planner, &self.goal, state) {
                Some(usize::MAX) => {
                    best = Some((i, usize::MAX));
                    break;
                }
                Some(n) if n > 0 && best.is_none_or(|(_, m)| n > m) => best = Some((i, n)),
                _ => {}
            }
        }
        let Some((i, n_known)) = best else {
            self.replan(state);
            return Known {
                plan: &self.cached[0].plan,
                complete: true,
            };
        };
        self.reuse(i);
        let cached = &mut self.cached[0];
        if n_known == usize::MAX {
            return Known {
                plan: &cached.plan,
                complete: true,
            };
        }
        if cached.prefix.proposals.len() != n_known {
            cached.prefix = Plan {
                proposals: cached.plan.proposals[..n_known].to_vec(),
                attained: false,
                ..Plan::default()
            };
        }
        Known {
            plan: &cached.prefix,
            complete: false,
        }
    }

    /// How many calls planned in full.
    pub fn n_planned(&self) -> u64 {
        self.n_planned
    }

    /// How many calls reused a plan, or its first proposals.
    pub fn n_reused(&self) -> u64 {
        self.n_reused
    }

    fn fill_cells(&mut self, state: &State) {
        self.cells.clear();
        for (id, marks) in &self.landmarks {
            self.cells.push(cell(state.get(*id), marks));
        }
    }

    /// Moves the `i`th recent plan first.
    fn reuse(&mut self, i: usize) {
        self.cached[..=i].rotate_right(1);
        self.n_reused += 1;
    }

    /// Plans in full, and keeps the plan first.
    fn replan(&mut self, state: &State) {
        let guards = RefCell::new(Vec::new());
        let plan = self
            .planner
            .plan_recording(&self.goal, state, Some(&guards));
        // One plan per cells: an older one in the same cells has just failed a guard, and
        // keeping it would check its guards again at every step spent in these cells.
        let cells = &self.cells;
        self.cached.retain(|c| c.cells != *cells);
        self.cached.truncate(N_KEPT - 1);
        self.cached.insert(
            0,
            Cached {
                cells: self.cells.clone(),
                guards: guards.into_inner(),
                plan,
                prefix: Plan::default(),
            },
        );
        self.n_planned += 1;
    }
}

/// The place of `x` among sorted landmarks: `2i` between landmark `i - 1` and `i`, `2i + 1` on
/// landmark `i`; one value for a missing value and one for NaN.
fn cell(x: Option<f64>, landmarks: &[f64]) -> u32 {
    let Some(x) = x else {
        return u32::MAX;
    };
    if x.is_nan() {
        return u32::MAX - 1;
    }
    let below = landmarks.iter().take_while(|l| **l < x).count();
    let on = landmarks.get(below).is_some_and(|l| *l == x);
    u32::try_from(2 * below + usize::from(on)).unwrap_or(u32::MAX - 2)
}
