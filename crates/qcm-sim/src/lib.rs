//! A deterministic 2D kinematic world for the pick-and-place experiment, stepped at a fixed rate (60 Hz by default).
//!
//! The world holds a differential-drive robot (a disc with a gripper ahead of it), a movable
//! object, a green location, a red button and a circular wall around the green location.
//! [`World::step`] applies one [`WheelCommand`]; [`World::observe`] reports the state as named
//! egocentric polar coordinates ([`Observation`]); accessors give absolute positions for drawing.
//!
//! Rules of the world:
//! - Kinematics: `v = forward_speed * (left + right) / 2`, `omega = turn_speed * (right - left) / 2`
//!   (right wheel faster turns left, counter-clockwise). Each step turns by `omega * dt` and moves
//!   `v * dt` along the midpoint heading. Headings are degrees in (-180, 180], 0 = +x.
//! - While the wall stands, the robot body cannot overlap the wall ring from either side, and it can
//!   never leave the arena: a step that would do either keeps its rotation but loses its translation.
//! - The grip reflex: when the object centre is within the gripper sensor of the gripper centre,
//!   the robot holds it, and a held object sits at the gripper centre. A held object that would
//!   overlap the wall or leave the arena is dropped at its last free position. A dropped object is
//!   gripped again only after it has been outside the gripper sensor once, so a drop at the wall
//!   is not undone on the next step.
//! - An object that is not held never moves (but for a perturbation): the robot body passes over
//!   it (no pushing).
//! - The button latches pressed when the gripper centre reaches it, and the wall is gone from then
//!   on (unless a perturbation closes it again).
//! - Collisions are checked per step, not swept; a move that would end on the other side of the
//!   standing wall counts as a collision too, so no step length lets anything pass through it.
//!
//! By default the world is exact. [`Faults`] (the `faults` field of [`WorldParams`]) adds, each
//! off by default:
//! - sensor faults, seen only through [`World::sense`], which returns a [`Sensed`] reading:
//!   Gaussian noise on distances and orientations, and variables missing at a given rate.
//!   [`World::observe`] stays the exact ground truth, for drawing, bounds and tests;
//! - actuation error inside [`World::step`]: a speed-scale error per wheel, and slip that takes
//!   a random fraction off each wheel's speed each step;
//! - perturbations at the end of a step, at a given step or by chance: the held object knocked
//!   out of the gripper, the object moved to a random free place, the robot pushed aside, the
//!   wall closing again.
//!
//! All randomness comes from ChaCha8 streams derived from [`Faults::seed`], the step count and the
//! kind of fault; the world holds no generator. So the same seed gives the same run bit for bit,
//! sensing never changes the world, and with every fault off nothing is drawn and the world runs
//! exactly as one without faults.
//!
//! Deliberately left out: anything qualitative (signs, models, plans, deadbands), any notion of
//! goals, what to do with a missing value, dynamics (mass, friction, acceleration), I/O and
//! rendering. The same parameters (seed included), layout and commands always give the same
//! states and the same sensed values, bit for bit.
//!
//! ```
//! use qcm_sim::{Layout, WheelCommand, World, WorldParams, math::Vec2};
//!
//! let layout = Layout {
//!     robot: Vec2::new(1.0, 1.0),
//!     heading_deg: 0.0,
//!     object: Vec2::new(1.0, 1.5),
//!     green: Vec2::new(2.3, 1.0),
//!     button: Vec2::new(1.5, 0.3),
//!     wall_open: false,
//! };
//! let mut world = World::new(WorldParams::default(), layout)?;
//! let before = world.observe();
//! world.step(WheelCommand::TURN_LEFT);
//! let after = world.observe();
//! // The object is 90 degrees to the left; turning left brings its bearing toward 0.
//! assert!((before.or_obj - 90.0).abs() < 1e-9);
//! assert!((after.or_obj - 88.5).abs() < 1e-9);
//! assert_eq!(world.robot(), layout.robot);
//! # Ok::<(), qcm_sim::SimError>(())
//! ```

mod error;
pub mod math;
mod observation;
mod params;
mod random;
mod world;

pub use error::SimError;
pub use observation::{Observation, Sensed};
pub use params::{Faults, Layout, WheelCommand, WorldParams};
pub use world::World;
