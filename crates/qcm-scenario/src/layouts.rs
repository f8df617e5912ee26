//! Random layouts of the pick-and-place world, for sweeps: seeded with one random stream per
//! layout, every one accepted by the simulator and clear of the documented [`Clearances`], and
//! the [`LayoutClass`]es a sweep reports its success rate on.

use std::fmt;

use qcm_sim::math::Vec2;
use qcm_sim::{Layout, SimError, World, WorldParams};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Whole-layout attempts [`random_layout`] makes before it gives up. At the default sizes about a
/// third of the attempts are kept, so only sizes that leave (almost) no room reach it.
pub const MAX_ATTEMPTS: u32 = 10_000;

/// The clearances, in metres, that every layout [`random_layout`] draws keeps; each is computed
/// from the world's sizes (values at the defaults of [`WorldParams`] in brackets). A distance
/// equal to its clearance is allowed (touching is not overlapping, as in the simulator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearances {
    /// Least distance from the green location (the wall's centre) to each arena edge:
    /// `wall_outer_radius_m + 2 * robot_radius_m` (0.51), so the robot's body fits between the
    /// wall ring and the edge on every side, and a way around the wall always exists.
    pub green_to_edge_m: f64,
    /// Least distance from the robot centre to each arena edge: `robot_radius_m` (0.10), the
    /// body inside the arena.
    pub robot_to_edge_m: f64,
    /// Least distance from the robot centre to the green location:
    /// `wall_outer_radius_m + robot_radius_m` (0.41), the body outside the ring and clear of it.
    pub robot_to_green_m: f64,
    /// Least distance from the button and from the object to each arena edge:
    /// `gripper_offset_m + robot_radius_m` (0.30). The robot centre sits `gripper_offset_m`
    /// behind the gripper, so with the gripper on the target its body is inside the arena
    /// whichever way it faces.
    pub target_to_edge_m: f64,
    /// Least distance from the button and from the object to the green location:
    /// `wall_outer_radius_m + gripper_offset_m + robot_radius_m` (0.61), so that the gripper
    /// reaches them from outside the standing wall, the body clear of the ring, whichever way the
    /// robot faces.
    pub target_to_green_m: f64,
    /// Least distance between any two of the robot centre, the button and the object:
    /// `2 * robot_radius_m` (0.20), the robot's diameter.
    pub apart_m: f64,
}

impl Clearances {
    /// The clearances for a world of these sizes.
    pub fn of(params: &WorldParams) -> Clearances {
        let outer_m = params.wall_outer_radius_m();
        let body_m = params.robot_radius_m;
        Clearances {
            green_to_edge_m: outer_m + 2.0 * body_m,
            robot_to_edge_m: body_m,
            robot_to_green_m: outer_m + body_m,
            target_to_edge_m: params.gripper_offset_m + body_m,
            target_to_green_m: outer_m + params.gripper_offset_m + body_m,
            apart_m: 2.0 * body_m,
        }
    }
}

/// Why a layout is not one [`random_layout`] could have drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LayoutViolation {
    /// The layout starts with the wall open; generated layouts start with it closed.
    #[error("the wall is open")]
    WallOpen,
    /// The heading is outside (-180, 180].
    #[error("heading {heading_deg} deg is outside (-180, 180]")]
    Heading {
        /// The heading, degrees.
        heading_deg: f64,
    },
    /// An entity nearer an arena edge than its clearance.
    #[error("{entity} is {distance_m:.3} m from the arena edge, less than {need_m:.3} m")]
    NearEdge {
        /// `green`, `robot`, `button` or `object`.
        entity: &'static str,
        /// Its distance to the nearest edge, m.
        distance_m: f64,
        /// The clearance, m.
        need_m: f64,
    },
    /// An entity nearer the green location (the wall's centre) than its clearance.
    #[error("{entity} is {distance_m:.3} m from the green location, less than {need_m:.3} m")]
    NearWall {
        /// `robot`, `button` or `object`.
        entity: &'static str,
        /// Its distance to the green location, m.
        distance_m: f64,
        /// The clearance, m.
        need_m: f64,
    },
    /// Two of the robot, the button and the object nearer each other than the clearance.
    #[error("{a} and {b} are {distance_m:.3} m apart, less than {need_m:.3} m")]
    TooClose {
        /// The first entity.
        a: &'static str,
        /// The second entity.
        b: &'static str,
        /// Their distance, m.
        distance_m: f64,
        /// The clearance, m.
        need_m: f64,
    },
    /// The simulator refuses the layout or the sizes.
    #[error("the simulator refuses it: {0}")]
    Simulator(SimError),
}

/// A random layout could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LayoutError {
    /// Every attempt broke a clearance or was refused by the simulator: the world's sizes leave
    /// too little room (or are invalid).
    #[error(
        "no valid layout found for layout {index} in {attempts} attempts; the last one: {last}"
    )]
    NoRoom {
        /// The layout's index.
        index: usize,
        /// Attempts made.
        attempts: u32,
        /// Why the last attempt was rejected.
        last: LayoutViolation,
    },
}

/// Whether a distance falls short of its clearance (a NaN distance does).
fn short(distance_m: f64, need_m: f64) -> bool {
    distance_m.is_nan() || distance_m < need_m
}

/// Distance from `point` to the nearest edge of the arena (negative outside it).
fn edge_distance_m(params: &WorldParams, point: Vec2) -> f64 {
    point
        .x
        .min(point.y)
        .min(params.arena_m.x - point.x)
        .min(params.arena_m.y - point.y)
}

/// Checks that a layout keeps every [`Clearances`] of these sizes, starts with the wall closed
/// and a heading in (-180, 180], and that [`World::new`] accepts it.
pub fn check_layout(params: &WorldParams, layout: &Layout) -> Result<(), LayoutViolation> {
    let need = Clearances::of(params);
    if layout.wall_open {
        return Err(LayoutViolation::WallOpen);
    }
    let heading_in_range = layout.heading_deg > -180.0 && layout.heading_deg <= 180.0;
    if !heading_in_range {
        return Err(LayoutViolation::Heading {
            heading_deg: layout.heading_deg,
        });
    }
    let entities = [
        ("green", layout.green, need.green_to_edge_m, None),
        (
            "robot",
            layout.robot,
            need.robot_to_edge_m,
            Some(need.robot_to_green_m),
        ),
        (
            "button",
            layout.button,
            need.target_to_edge_m,
            Some(need.target_to_green_m),
        ),
        (
            "object",
            layout.object,
            need.target_to_edge_m,
            Some(need.target_to_green_m),
        ),
    ];
    for (entity, at, edge_m, green_m) in entities {
        let distance_m = edge_distance_m(params, at);
        if short(distance_m, edge_m) {
            return Err(LayoutViolation::NearEdge {
                entity,
                distance_m,
                need_m: edge_m,
            });
        }
        if let Some(need_m) = green_m {
            let distance_m = at.distance(layout.green);
            if short(distance_m, need_m) {
                return Err(LayoutViolation::NearWall {
                    entity,
                    distance_m,
                    need_m,
                });
            }
        }
    }
    let pairs = [
        ("robot", layout.robot, "button", layout.button),
        ("robot", layout.robot, "object", layout.object),
        ("button", layout.button, "object", layout.object),
    ];
    for (a, pa, b, pb) in pairs {
        let distance_m = pa.distance(pb);
        if short(distance_m, need.apart_m) {
            return Err(LayoutViolation::TooClose {
                a,
                b,
                distance_m,
                need_m: need.apart_m,
            });
        }
    }
    World::new(*params, *layout).map_err(LayoutViolation::Simulator)?;
    Ok(())
}

/// The random stream of layout `index`: a ChaCha8 generator keyed by the seed (bytes 0 to 7,
/// little-endian) and the index (bytes 8 to 15), so a layout depends on nothing else.
fn stream(seed: u64, index: usize) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&(index as u64).to_le_bytes());
    ChaCha8Rng::from_seed(key)
}

/// A uniform draw in `[lo, hi)`, or `lo` when the range is empty or reversed (the clearances
/// then reject the point, so no panic and no special case).
fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo).max(0.0) * rng.random::<f64>()
}

/// A point drawn uniformly among those at least `margin_m` from every arena edge.
fn point(rng: &mut ChaCha8Rng, params: &WorldParams, margin_m: f64) -> Vec2 {
    let x = uniform(rng, margin_m, params.arena_m.x - margin_m);
    let y = uniform(rng, margin_m, params.arena_m.y - margin_m);
    Vec2::new(x, y)
}

/// Layout `index` of the random layouts of `seed`: the green location, the robot, the button and
/// the object each uniform among the points that keep their distance to the arena edges, a
/// heading uniform in (-180, 180], and the wall closed. A draw that breaks any other clearance
/// of [`Clearances`] (to the green location, or between entities) is drawn again as a whole, so
/// layouts are uniform among those that pass [`check_layout`], which every returned one does.
///
/// The layout depends only on `params`, `seed` and `index` (each index has its own random
/// stream), so a sweep gives the same layouts on any number of threads and a prefix of a longer
/// sweep is the shorter one. After [`MAX_ATTEMPTS`] rejected draws it returns
/// [`LayoutError::NoRoom`] instead of trying forever.
///
/// ```
/// use qcm_scenario::{check_layout, random_layout};
/// use qcm_sim::WorldParams;
///
/// let params = WorldParams::default();
/// let layout = random_layout(&params, 1, 0)?;
/// assert_eq!(check_layout(&params, &layout), Ok(()));
/// assert_eq!(random_layout(&params, 1, 0)?, layout);
/// # Ok::<(), qcm_scenario::LayoutError>(())
/// ```
pub fn random_layout(params: &WorldParams, seed: u64, index: usize) -> Result<Layout, LayoutError> {
    let need = Clearances::of(params);
    let mut rng = stream(seed, index);
    let mut last = LayoutViolation::WallOpen;
    for _ in 0..MAX_ATTEMPTS {
        let green = point(&mut rng, params, need.green_to_edge_m);
        let robot = point(&mut rng, params, need.robot_to_edge_m);
        let button = point(&mut rng, params, need.target_to_edge_m);
        let object = point(&mut rng, params, need.target_to_edge_m);
        // `random_range` covers [-180, 180); its negative covers (-180, 180].
        let heading_deg = -rng.random_range(-180.0..180.0);
        let layout = Layout {
            robot,
            heading_deg,
            object,
            green,
            button,
            wall_open: false,
        };
        match check_layout(params, &layout) {
            Ok(()) => return Ok(layout),
            Err(violation) => last = violation,
        }
    }
    Err(LayoutError::NoRoom {
        index,
        attempts: MAX_ATTEMPTS,
        last,
    })
}

/// The first `n` layouts of `seed` (layout `i` is [`random_layout`]`(params, seed, i)`).
pub fn random_layouts(
    params: &WorldParams,
    seed: u64,
    n: usize,
) -> Result<Vec<Layout>, LayoutError> {
    (0..n).map(|i| random_layout(params, seed, i)).collect()
}

/// A kind of layout that a sweep reports its success rate on. A layout may be of several.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[non_exhaustive]
pub enum LayoutClass {
    /// None of the other classes.
    ClearWay,
    /// The wall is closed and the straight segment from the robot centre to the button passes
    /// within `wall_outer_radius_m + robot_radius_m` of the green location: driving straight at
    /// the button, the robot's body would hit the wall.
    WallRobotButton,
    /// The wall is closed and the straight segment from the button to the object passes within
    /// `wall_outer_radius_m + robot_radius_m` of the green location. The wall is gone once the
    /// button is pressed, so this matters only to a run that fetches the object first.
    WallButtonObject,
    /// The object lies within `gripper_offset_m + robot_radius_m + gripper_sensor_radius_m` of the
    /// robot's start or of the button. The robot cannot drive backwards, and after pressing the
    /// button its centre is about `gripper_offset_m` from it, so the object may lie beside or
    /// under the robot, nearer than the gripper reaches; the robot must leave and come back.
    ObjectClose,
}

impl LayoutClass {
    /// Every class, in the order tables list them.
    pub const ALL: [LayoutClass; 4] = [
        LayoutClass::ClearWay,
        LayoutClass::WallRobotButton,
        LayoutClass::WallButtonObject,
        LayoutClass::ObjectClose,
    ];

    /// The class in words, as tables print it.
    pub fn name(self) -> &'static str {
        match self {
            LayoutClass::ClearWay => "clear way",
            LayoutClass::WallRobotButton => "wall between robot and button",
            LayoutClass::WallButtonObject => "wall between button and object",
            LayoutClass::ObjectClose => "object close to the robot",
        }
    }
}

impl fmt::Display for LayoutClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Distance from `point` to the segment from `a` to `b`.
pub(crate) fn segment_distance_m(a: Vec2, b: Vec2, point: Vec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((point - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    point.distance(a + ab * t)
}

/// The classes of a layout in a world of these sizes, in the order of [`LayoutClass::ALL`];
/// `[ClearWay]` when it is of no other.
///
/// ```
/// use qcm_scenario::{LayoutClass, classify};
/// use qcm_sim::{Layout, WorldParams, math::Vec2};
///
/// // The button straight behind the wall, seen from the robot.
/// let layout = Layout {
///     robot: Vec2::new(0.5, 1.0),
///     heading_deg: 0.0,
///     object: Vec2::new(1.5, 0.3),
///     green: Vec2::new(1.5, 1.0),
///     button: Vec2::new(2.5, 1.0),
///     wall_open: false,
/// };
/// assert_eq!(classify(&WorldParams::default(), &layout), vec![LayoutClass::WallRobotButton]);
/// ```
pub fn classify(params: &WorldParams, layout: &Layout) -> Vec<LayoutClass> {
    let obstacle_m = params.wall_outer_radius_m() + params.robot_radius_m;
    let blocked =
        |a: Vec2, b: Vec2| !layout.wall_open && segment_distance_m(a, b, layout.green) < obstacle_m;
    let close_m = params.gripper_offset_m + params.robot_radius_m + params.gripper_sensor_radius_m;
    let mut classes = Vec::new();
    if blocked(layout.robot, layout.button) {
        classes.push(LayoutClass::WallRobotButton);
    }
    if blocked(layout.button, layout.object) {
        classes.push(LayoutClass::WallButtonObject);
    }
    if layout.object.distance(layout.robot) < close_m
        || layout.object.distance(layout.button) < close_m
    {
        classes.push(LayoutClass::ObjectClose);
    }
    if classes.is_empty() {
        classes.push(LayoutClass::ClearWay);
    }
    classes
}
