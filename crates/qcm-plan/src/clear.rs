//! Clearing a placed stop: the straight line of an approach must not run into a place where the
//! approach's own row undoes one of its sign conditions.
//!
//! A distance that declares a bearing is one polar coordinate of a point (see the reach rule).
//! When the change relation of a sign condition of the approach's region (the bumper that must
//! stay free) has a region that bounds such a distance and in which the approach's row moves the
//! condition out of its set (driving presses the bumper within a band round a point), that band
//! is a place to keep clear of: the line driven toward the target must pass the point farther
//! out than the band's outer bound. Where it would not, the robot turns to the tangent on the
//! side the target lies, and drives along it until the straight line clears; inside the band,
//! it turns until the point is a little behind its side, and drives out of the band that way.
//!
//! A barrier is such a place too: a region of another distance's change, bounded above on that
//! distance and holding with the point ahead, in which no row of the approach is known to bring
//! the point nearer (the learner's barriers: the pushes that reached it stopped there, as a
//! robot that drives at a place a standing wall surrounds stops at the wall, whether or not its
//! bumper taught it so). The line keeps clear of it the same way.
//! A point that no row moves in the robot's view where it is (a load carried in the gripper
//! turns with the robot) is no place to steer round: no tangent to it ever stays put.
//! Nothing here names a variable: the band, the point and its bearing come from the model's
//! regions and declarations.

use qcm_algebra::{Condition, Interval, Sign};
use qcm_model::{RegionIdx, Relation, VarId, wrap_deg};

use crate::goal::Target;
use crate::plan::Walk;
use crate::planner::Planner;
use crate::reach::{bearing_bound, row_for};

/// How much farther out than a band's outer bound the line is aimed (a share of the bound):
/// a line that passes just outside it is accepted, one that passes this much outside it aimed at.
const AIM: f64 = 1.2;

/// An approach whose straight line is checked: `relation`'s active `region`, working its rows
/// that give `desired` to `var`, whose declared bearing is `bearing`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Approach<'a> {
    pub(crate) var: VarId,
    pub(crate) bearing: VarId,
    pub(crate) relation: &'a Relation,
    pub(crate) region: RegionIdx,
    pub(crate) desired: Sign,
}

/// A band round a point that the approach must keep clear of.
#[derive(Debug, Clone, Copy)]
struct Band {
    /// The distance to the point.
    dist: VarId,
    /// The band's inner and outer bounds on that distance.
    inner: f64,
    outer: f64,
}

/// What clearing the bands asks of the approach, where some band matters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Clearing {
    /// The line as it is clears every band and is as near the target as clearing allows.
    AsItIs,
    /// Turn the target's bearing to this target first (the tangent past a band).
    Turn(Target),
    /// The straight line to the target clears every band but the line as it is does not:
    /// face the target.
    Face,
}

impl<'m> Planner<'m> {
    /// The bands that the approach must keep clear of at `state`: for each sign
    /// condition of the region, the regions of that condition's change in which every such row
    /// may move it out of its set in a way that stops the approach; and for each distance to
    /// another point, its barriers ([`Self::barriers`]).
    /// Each must bound one distance to another point than the target's (with a declared
    /// bearing) from above, and its other conditions must hold now. Bands on one distance are
    /// merged (the outermost bound).
    fn bands(&self, approach: Approach<'_>, state: &Walk<'_>) -> Vec<Band> {
        let Approach {
            var,
            bearing,
            relation,
            region,
            desired,
        } = approach;
        let RegionIdx::Listed(i) = region else {
            return Vec::new();
        };
        let rows = relation.regions[i].table.inverse(desired);
        if rows.is_empty() {
            return Vec::new();
        }
        let mut bands: Vec<Band> = Vec::new();
        for (k, condition) in &relation.regions[i].when.conditions {
            let (Condition::SignIn(signs), Some(x)) = (condition, state.get(*k)) else {
                continue;
            };
            let Some(change) = self.change_relation(*k) else {
                continue;
            };
            for stop in &change.regions {
                let stops = rows.iter().all(|row| {
                    let Some(outputs) =
                        row_for(change, relation, row).and_then(|sub| stop.table.eval(&sub))
                    else {
                        return false;
                    };
                    self.moves_out(*k, x, *signs, outputs, |next| {
                        !self.goes_on(relation, row, desired, (*k, next), state)
                    })
                });
                if !stops {
                    continue;
                }
                let Some(band) = self.placed(stop, var, bearing, state) else {
                    continue;
                };
                merge(&mut bands, band);
            }
        }
        for dist in self.model.ids() {
            for stop in self.barriers(dist, relation, &rows) {
                if let Some(band) = self
                    .placed(stop, var, bearing, state)
                    .filter(|b| b.dist == dist)
                {
                    merge(&mut bands, band);
                }
            }
        }
        bands
    }

    /// Whether some row of `bearing`'s change may move it where the state is: every known row
    /// of the active region leaving it at 0 says it may not, a row not known that it may, and
    /// so does a bearing whose change the model does not relate or place.
    fn may_turn(&self, bearing: VarId, state: &Walk<'_>) -> bool {
        let table = self
            .change_relation(bearing)
            .and_then(|r| r.active(|k| state.get(k)).and_then(|idx| r.table(idx)));
        table.is_none_or(|t| {
            !t.is_complete()
                || t.rows()
                    .any(|(_, out)| out.contains(Sign::Plus) || out.contains(Sign::Minus))
        })
    }

    /// The barriers on `dist`, a distance to another point than the target's (with a declared
    /// bearing), for the approach's `rows` of `relation`: the regions of its change that hold
    /// with the point ahead and where no such row is known to bring the point nearer, beyond
    /// where the pushes that reached them stopped (the rows unknown, or read from one stray
    /// sample that says otherwise; a row of a hand-written model, which declares no evidence,
    /// is known).
    fn barriers<'r>(
        &'r self,
        dist: VarId,
        relation: &'r Relation,
        rows: &'r [Vec<Sign>],
    ) -> impl Iterator<Item = &'m qcm_model::Region> + 'r {
        let point = self.model.var(dist).bearing;
        let change = point.and_then(|_| self.change_relation(dist));
        change.into_iter().flat_map(move |change| {
            change.regions.iter().filter(move |stop| {
                let ahead = stop.when.conditions.iter().all(|(v, c)| match c {
                    Condition::InRange(range) if Some(*v) == point => range.contains(0.0),
                    _ => true,
                });
                let nearer = rows.iter().any(|row| {
                    row_for(change, relation, row).is_some_and(|sub| {
                        stop.table.eval(&sub).is_some_and(|out| {
                            let stray = stop.agreeing(&sub).is_some_and(|n| n <= 1.0);
                            out.contains(Sign::Minus) || !stray
                        })
                    })
                });
                ahead && !nearer
            })
        })
    }

    /// The band a region places round another point: its one range, bounded above, on a
    /// distance to a point other than the target's (with a declared bearing), with every other
    /// condition holding now.
    fn placed(
        &self,
        stop: &qcm_model::Region,
        var: VarId,
        bearing: VarId,
        state: &Walk<'_>,
    ) -> Option<Band> {
        // The one bounded distance to another point, and every other condition holding.
        let placed: Vec<(VarId, Interval)> = stop
            .when
            .conditions
            .iter()
            .filter_map(|(v, c)| match c {
                Condition::InRange(range) => {
                    let point = self.model.var(*v).bearing?;
                    (*v != var && point != bearing && range.max().is_finite())
                        .then_some((*v, *range))
                }
                Condition::SignIn(_) => None,
            })
            .collect();
        let [(dist, range)] = placed[..] else {
            return None;
        };
        let point = self.model.var(dist).bearing;
        // A band that holds only within some bearing of straight ahead is entered by a
        // line that passes the point nearer than its outer bound times the sine of that
        // bearing (the bearing at which the line meets the outer bound).
        let within = stop
            .when
            .conditions
            .iter()
            .filter(|(v, _)| Some(*v) == point)
            .filter_map(|(_, c)| match c {
                Condition::InRange(range) => Some(bearing_bound(range)),
                Condition::SignIn(_) => None,
            })
            .fold(90.0, f64::min);
        let outer = range.max() * within.to_radians().sin();
        let rest_holds = stop.when.conditions.iter().all(|(v, c)| {
            *v == dist || Some(*v) == point || state.get(*v).is_some_and(|x| c.holds(x))
        });
        rest_holds.then_some(Band {
            dist,
            inner: range.min(),
            outer,
        })
    }

    /// What the approach must do to keep clear of the bands round other points
    /// ([`Self::bands`]); `None` where no band matters (the straight line to the target and the
    /// line as it is both clear them, or the model does not say enough), and the reach rule
    /// decides.
    pub(crate) fn clearing(&self, approach: Approach<'_>, state: &Walk<'_>) -> Option<Clearing> {
        let (var, bearing) = (approach.var, approach.bearing);
        let bands = self.bands(approach, state);
        if bands.is_empty() {
            return None;
        }
        let target = Polar::of(state.get(var)?, state.get(bearing)?);
        let points: Vec<(Band, Polar)> = bands
            .iter()
            .filter_map(|band| {
                let point = self.model.var(band.dist).bearing?;
                // A point that no row moves in the robot's view (a load carried ahead of it
                // turns with it) is passed by no line: the line cannot keep clear of it.
                if !self.may_turn(point, state) {
                    return None;
                }
                let at = Polar::of(state.get(band.dist)?, state.get(point)?);
                // A target inside the band is reached through it, whatever the band says; from
                // inside the band's hole no line helps.
                (target.gap(at) > band.outer && at.dist >= band.inner).then_some((*band, at))
            })
            .collect();
        if !blocked(&points, target, target.bearing) {
            return blocked(&points, target, 0.0).then_some(Clearing::Face);
        }
        // The nearest band across the straight line to the target: pass it on the side of the
        // line it lies, along the tangent aimed a little farther out than its bound; from
        // inside it, with the point a little behind that side (driving on leaves the band).
        let (band, at) = points
            .iter()
            .filter(|(band, at)| crosses(*band, *at, target, target.bearing))
            .min_by(|a, b| a.1.dist.total_cmp(&b.1.dist))?;
        let side = wrap_deg(at.bearing - target.bearing).signum();
        // The bearing of the point at which the line just clears, and the one aimed at.
        let (least, aim) = if at.dist <= band.outer {
            (90.0, 90.0 + (90.0 - (1.0 / AIM).asin().to_degrees()) / 4.0)
        } else {
            (
                (band.outer / at.dist).asin().to_degrees(),
                (band.outer * AIM / at.dist).min(1.0).asin().to_degrees(),
            )
        };
        let heading = wrap_deg(at.bearing - side * aim);
        if blocked(&points, target, heading) {
            return None;
        }
        // The approach must still work with the target at the bearing the tangent leaves it.
        let turned = [(bearing, wrap_deg(target.bearing - heading))];
        let then = Walk {
            overlay: &turned,
            ..*state
        };
        if !approach
            .relation
            .active(|k| then.get(k))
            .and_then(|r| approach.relation.table(r))
            .is_some_and(|t| t.can_yield(approach.desired))
        {
            return None;
        }
        // As the reach rule does: no band narrower than one turning step.
        let step = self.step_turn(bearing, state).unwrap_or(0.0);
        let tolerance = (aim - least).max(self.bearing_floor(step));
        let passes = wrap_deg(at.bearing).signum() == side
            && (least..=aim + tolerance).contains(&wrap_deg(at.bearing).abs());
        if passes && !blocked(&points, target, 0.0) {
            return Some(Clearing::AsItIs);
        }
        Some(Clearing::Turn(Target::Approx {
            value: wrap_deg(target.bearing - heading),
            tolerance,
        }))
    }
}

/// A point seen from the robot: its distance and its bearing in degrees (positive to the left).
#[derive(Debug, Clone, Copy)]
struct Polar {
    dist: f64,
    bearing: f64,
}

impl Polar {
    fn of(dist: f64, bearing: f64) -> Polar {
        Polar { dist, bearing }
    }

    /// How far along a line driven at `heading` (degrees from straight ahead) the point lies.
    fn ahead(self, heading: f64) -> f64 {
        self.dist * wrap_deg(self.bearing - heading).to_radians().cos()
    }

    /// How far from a line driven at `heading` the point lies.
    fn off(self, heading: f64) -> f64 {
        self.dist * wrap_deg(self.bearing - heading).to_radians().sin().abs()
    }

    /// The distance between two points.
    fn gap(self, other: Polar) -> f64 {
        let cos = wrap_deg(self.bearing - other.bearing).to_radians().cos();
        (self.dist.powi(2) + other.dist.powi(2) - 2.0 * self.dist * other.dist * cos)
            .max(0.0)
            .sqrt()
    }
}

/// Whether a line driven at `heading` enters `band` round the point `at` before it comes
/// level with the target.
fn crosses(band: Band, at: Polar, target: Polar, heading: f64) -> bool {
    let ahead = at.ahead(heading);
    if ahead <= 0.0 {
        return false;
    }
    if at.dist <= band.outer {
        return true;
    }
    let off = at.off(heading);
    off < band.outer && ahead - (band.outer.powi(2) - off.powi(2)).sqrt() < target.ahead(heading)
}

/// Whether a line driven at `heading` enters any of the bands.
fn blocked(points: &[(Band, Polar)], target: Polar, heading: f64) -> bool {
    points
        .iter()
        .any(|(band, at)| crosses(*band, *at, target, heading))
}

/// Adds `band` to `bands`, merged with one on the same distance (the outermost bound).
fn merge(bands: &mut Vec<Band>, band: Band) {
    match bands.iter_mut().find(|b| b.dist == band.dist) {
        Some(b) => {
            b.inner = b.inner.min(band.inner);
            b.outer = b.outer.max(band.outer);
        }
        None => bands.push(band),
    }
}
