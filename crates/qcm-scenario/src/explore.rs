//! Exploration: drive the simulated robot with a policy and record a trace for the learner.
//!
//! Every episode starts from the scenario's layout with the robot at a random free pose (never
//! inside the standing wall's ring, from where it could reach nothing else), the button
//! unpressed and the wall as the layout has it. Policies:
//!
//! - `babble`: random Drive signs, each held for a random 10 to 90 steps;
//! - `guided`: a scripted tour of the interesting places, standing in for the paper's manual
//!   guidance (look around, go to the object, try to carry it to the green location while the
//!   wall stands, press the button, fetch the object again, bring it to the green location), with
//!   random babbling between the legs. It steers by the robot's own variables (the names and
//!   the geometry of this world), from what the sensors report;
//! - `curious`: autonomous, the agent's generic explorer ([`qcm_agent::Curious`]): it learns as it
//!   goes and plans with its own model toward what it knows least.
//!
//! `babble` and `curious` explore every world (the robot, the tank, a process); the guided tour
//! the robot's only.

use std::collections::VecDeque;

use qcm_algebra::Sign;
use qcm_drive::drive_skill;
use qcm_learn::Trace;
use qcm_model::spec::ModelSpec;
use qcm_sim::math::{Vec2, wrap_deg};
use qcm_sim::{Layout, Observation, WheelCommand, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;
use crate::run::Scenario;

/// How the robot chooses its actions while exploring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Policy {
    /// Random actions with persistence.
    Babble,
    /// A scripted tour of the interesting places.
    Guided,
    /// Autonomous, model-driven: learns as it goes and seeks what its model does not know.
    Curious,
}

impl std::str::FromStr for Policy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "babble" => Ok(Policy::Babble),
            "guided" => Ok(Policy::Guided),
            "curious" => Ok(Policy::Curious),
            other => Err(format!(
                "unknown policy `{other}` (use babble, guided or curious)"
            )),
        }
    }
}

/// Exploration options; every field documents its default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExploreOptions {
    /// Steps to record in all (no default: the caller says).
    pub steps: u64,
    /// The policy.
    pub policy: Policy,
    /// Seed of every random choice; the same seed gives the same trace (default 1).
    pub seed: u64,
    /// Steps per episode before the world is reset (default 2400, 40 s: about one guided tour).
    pub episode_steps: u64,
    /// The robot's world only: start every episode in a random layout (the sweep's generator,
    /// [`crate::random_layout`], from the exploration's own random stream), rather than in the
    /// scenario's layout with the robot and the object moved (default `false`). With the button
    /// and the green location always in one place, whatever stands in a fixed relation to
    /// them at a press or a grip (the green location's bearing when facing the button) is as
    /// good a context as the button's own bearing, and fails on every other layout.
    pub random_layouts: bool,
}

impl ExploreOptions {
    /// Options with the defaults for `steps` steps of `policy`.
    pub fn new(steps: u64, policy: Policy) -> ExploreOptions {
        ExploreOptions {
            steps,
            policy,
            seed: 1,
            episode_steps: 2400,
            random_layouts: false,
        }
    }
}

/// A recorded exploration: the trace and the schema that says what its columns are.
#[derive(Debug, Clone)]
pub struct Exploration {
    /// One row per step: the action taken, then every observed variable.
    pub trace: Trace,
    /// The scenario's model with its relations removed: the variables, their kinds and annotations.
    pub schema: ModelSpec,
}

/// The scenario's model without its relations: what a learner is told about the variables.
pub fn schema_of(scenario: &Scenario) -> ModelSpec {
    let mut schema = scenario.spec.without_relations();
    // Which state is another's derivative is structure too: the learner finds it in the trace.
    for state in &mut schema.states {
        state.derivative = None;
    }
    schema.doc = format!(
        "variables of {} (relations removed, to be learned)",
        scenario.spec.name
    );
    schema
}

/// A source of actions for one exploration run.
pub(crate) trait Chooser {
    /// The Drive sign for this step.
    fn choose(&mut self, observation: &Observation, rng: &mut ChaCha8Rng, trace: &Trace) -> Sign;
    /// A new episode begins.
    fn reset(&mut self, rng: &mut ChaCha8Rng);
}

/// Records `options.steps` steps of exploration; `progress` is told the steps done so far.
pub fn explore(
    scenario: &Scenario,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    if let Some(tank) = scenario.file.spec.tank {
        return explore_tank(scenario, tank, options, progress);
    }
    if let Some(swing) = scenario.file.spec.swing {
        return explore_swing(scenario, swing, options, progress);
    }
    if let Some(process) = &scenario.file.spec.process {
        return explore_process(scenario, process, options, progress);
    }
    let mut chooser: Box<dyn Chooser> = match options.policy {
        Policy::Babble => Box::new(Babble::default()),
        Policy::Guided => Box::new(Guided::default()),
        Policy::Curious => return explore_robot_generically(scenario, options, progress),
    };
    record(scenario, options, chooser.as_mut(), progress)
}

/// Explores the robot's world through the world interface, with the agent's generic explorer:
/// every episode starts at a random pose, as with the other policies.
fn explore_robot_generically(
    scenario: &Scenario,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    let spec = &scenario.file.spec;
    let action = scenario.model.name(scenario.action).to_owned();
    let first = crate::robot::RobotWorld {
        world: World::new(spec.world, spec.layout)
            .map_err(|e| scenario.invalid("layout", &e.to_string()))?,
        action: action.clone(),
    };
    explore_elsewhere(scenario, "layout", first, options, progress, |rng| {
        Ok(crate::robot::RobotWorld {
            world: random_start(scenario, options.random_layouts, rng)?,
            action: action.clone(),
        })
    })
}

/// Explores the tank world with the generic agent explorer: every episode starts at a random
/// level (anywhere in the tank) and a random temperature (from the ambient to 60 degrees above
/// it).
fn explore_tank(
    scenario: &Scenario,
    tank: crate::file::TankSpec,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    let params = tank.params;
    // The setup is checked once; a random start that does not fit falls back to it.
    let first = qcm_tank::Tank::new(params, tank.setup)
        .map_err(|e| scenario.invalid("tank", &e.to_string()))?;
    let fallback = first.clone();
    explore_elsewhere(scenario, "tank", first, options, progress, |rng| {
        let setup = random_tank_setup(&params, rng);
        Ok(qcm_tank::Tank::new(params, setup).unwrap_or_else(|_| fallback.clone()))
    })
}

/// A random start of the tank: a level anywhere in it, a temperature from the ambient to 60
/// degrees above it.
pub(crate) fn random_tank_setup(
    params: &qcm_tank::TankParams,
    rng: &mut ChaCha8Rng,
) -> qcm_tank::TankSetup {
    qcm_tank::TankSetup {
        level_m: rng.random_range(0.0..=params.rim_m),
        temp_c: params.ambient_c + rng.random_range(0.0..60.0),
    }
}

/// Explores the swing world with the generic agent explorer: every episode starts at a random
/// place on the track with a random velocity ([`random_swing_setup`]).
fn explore_swing(
    scenario: &Scenario,
    swing: crate::file::SwingSpec,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    let params = swing.params;
    let first = crate::run::swing_world(scenario, &swing)?;
    let fallback = first.clone();
    explore_elsewhere(scenario, "swing", first, options, progress, |rng| {
        let setup = random_swing_setup(&params, rng);
        Ok(qcm_swing::Swing::new(params, setup).unwrap_or_else(|_| fallback.clone()))
    })
}

/// A random start of the swing world: anywhere on the track, at up to 0.5 m/s either way.
pub(crate) fn random_swing_setup(
    params: &qcm_swing::SwingParams,
    rng: &mut ChaCha8Rng,
) -> qcm_swing::SwingSetup {
    qcm_swing::SwingSetup {
        pos_m: rng.random_range(params.min_m..=params.max_m),
        vel_m_s: rng.random_range(-0.5..=0.5),
    }
}

/// Explores a world in another process with the generic babbler: every episode is a new run of
/// the process (its own start).
fn explore_process(
    scenario: &Scenario,
    process: &crate::file::ProcessSpec,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    let first = crate::run::start_process(scenario, process)?;
    explore_elsewhere(scenario, "process", first, options, progress, |_| {
        crate::run::start_process(scenario, process)
    })
}

/// Exploring any world through the world interface, with the agent's generic explorers
/// (`babble` or `curious`): `first` tells the world's variables and actions, `new_episode`
/// builds each episode's world. The guided tour steers by the robot's variables, so it explores
/// the robot's world only; `field` is where the scenario names the world, for the error.
fn explore_elsewhere<W: qcm_world::World>(
    scenario: &Scenario,
    field: &str,
    first: W,
    options: &ExploreOptions,
    progress: &mut dyn FnMut(u64),
    new_episode: impl FnMut(&mut ChaCha8Rng) -> Result<W, ScenarioError>,
) -> Result<Exploration, ScenarioError> {
    let binding = qcm_agent::Binding::new(&scenario.model, &first)
        .map_err(|e| scenario.invalid("model", &e.to_string()))?;
    let mut chooser: Box<dyn qcm_agent::Chooser> = match options.policy {
        Policy::Babble => Box::new(qcm_agent::Babble::new(&first)),
        Policy::Curious => Box::new(qcm_agent::Curious::new(&first, schema_of(scenario))),
        Policy::Guided => {
            return Err(scenario.invalid(
                field,
                &format!(
                    "the guided tour steers by the robot's variables: it explores the robot's world only, not the {field} world (use babble or curious)"
                ),
            ));
        }
    };
    drop(first);
    let trace = qcm_agent::explore_world(
        &scenario.model,
        &binding,
        new_episode,
        chooser.as_mut(),
        (options.steps, options.episode_steps, options.seed),
        progress,
    )?;
    Ok(Exploration {
        trace,
        schema: schema_of(scenario),
    })
}

pub(crate) fn record(
    scenario: &Scenario,
    options: &ExploreOptions,
    chooser: &mut dyn Chooser,
    progress: &mut dyn FnMut(u64),
) -> Result<Exploration, ScenarioError> {
    let schema = schema_of(scenario);
    let model = &scenario.model;
    let action = scenario.action;
    let columns: Vec<String> = model
        .actions()
        .chain(model.observed())
        .map(|id| model.name(id).to_owned())
        .collect();
    let mut trace = Trace::new(columns.clone());
    trace.step_s = Some(scenario.file.spec.world.dt_s);
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut done = 0u64;
    while done < options.steps {
        let mut world = random_start(scenario, options.random_layouts, &mut rng)?;
        chooser.reset(&mut rng);
        trace.start_episode();
        let episode_steps = options.episode_steps.min(options.steps - done);
        // What the sensors report, a missing value carried over from the step before (at an
        // episode's first step, the start the explorer set up); what is recorded is what the
        // policy sees.
        let mut last = world.observe();
        for _ in 0..=episode_steps {
            let observation = world.sense().or_from(&last);
            last = observation;
            let sign = chooser.choose(&observation, &mut rng, &trace);
            let mut row = Vec::with_capacity(columns.len());
            for id in model.actions() {
                row.push(if id == action {
                    f64::from(sign.value())
                } else {
                    0.0
                });
            }
            for id in model.observed() {
                row.push(observation.get(model.name(id)).unwrap_or(0.0));
            }
            trace.push(row);
            let wheels = drive_skill(Some(sign));
            world.step(WheelCommand::new(wheels.left, wheels.right));
        }
        done += episode_steps;
        progress(done);
    }
    Ok(Exploration { trace, schema })
}

/// The scenario's world with the robot at a random pose that the world accepts.
fn random_start(
    scenario: &Scenario,
    random_layouts: bool,
    rng: &mut ChaCha8Rng,
) -> Result<World, ScenarioError> {
    let spec = &scenario.file.spec;
    let params = spec.world;
    if random_layouts {
        // A layout of its own seed, drawn from the exploration's stream: never one of the
        // working set's but by a chance of one in 2^64.
        let seed: u64 = rng.random();
        let world = crate::layouts::random_layout(&params, seed, 0)
            .ok()
            .and_then(|layout| World::new(params, layout).ok());
        if let Some(world) = world {
            return Ok(world);
        }
    }
    let margin = params.robot_radius_m + 0.05;
    let mut last_error = None;
    for _ in 0..200 {
        let point = |rng: &mut ChaCha8Rng, margin: f64| {
            Vec2::new(
                rng.random_range(margin..params.arena_m.x - margin),
                rng.random_range(margin..params.arena_m.y - margin),
            )
        };
        // The object is movable, so episodes also start with it elsewhere: what happens at a grip
        // then varies with everything but what causes it.
        let object = if rng.random_bool(0.5) {
            spec.layout.object
        } else {
            point(rng, 0.15)
        };
        let layout = Layout {
            robot: point(rng, margin),
            heading_deg: rng.random_range(-180.0..180.0),
            object,
            ..spec.layout
        };
        // Inside the standing wall's ring the robot can reach nothing but the wall for the
        // whole episode: not the button, not the object (11 of the 200 episodes of the guided
        // tours of seeds 1 to 20, 24,000 steps each, started there).
        let inside_ring =
            !layout.wall_open && layout.robot.distance(layout.green) < params.wall_inner_radius_m();
        if inside_ring {
            continue;
        }
        match World::new(params, layout) {
            Ok(world) => return Ok(world),
            Err(e) => last_error = Some(e),
        }
    }
    // The scenario's own layout is valid (it was checked when loaded) unless the world is not.
    World::new(params, spec.layout).map_err(|source| {
        let reason = last_error.unwrap_or(source);
        ScenarioError::World {
            at: scenario
                .file
                .locate(crate::run::sim_error_field(&reason))
                .into(),
            reason,
        }
    })
}

/// Random signs held for a random time.
#[derive(Debug, Default)]
pub(crate) struct Babble {
    sign: Option<Sign>,
    left: u32,
}

impl Chooser for Babble {
    fn choose(&mut self, _: &Observation, rng: &mut ChaCha8Rng, _: &Trace) -> Sign {
        if self.left == 0 || self.sign.is_none() {
            self.sign = Some(Sign::ALL[rng.random_range(0..3usize)]);
            self.left = rng.random_range(10..90u32);
        }
        self.left -= 1;
        self.sign.unwrap_or(Sign::Zero)
    }

    fn reset(&mut self, _: &mut ChaCha8Rng) {
        self.left = 0;
    }
}

/// One leg of the guided tour.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leg {
    /// Turn until the entity is this many degrees off straight ahead (a near miss to come).
    FaceOff(&'static str, f64),
    /// Hold a sign for some steps.
    Hold(Sign, u32),
    /// Turn toward an entity until facing it (`or` within 2 degrees).
    Face(&'static str),
    /// Drive forward until the distance is below the reach, or for at most some steps.
    Approach(&'static str, f64, u32),
    /// Random babbling for some steps.
    Babble(u32),
    /// Turn this way while the bumper is pressed (at most some steps): getting clear of what
    /// blocks an approach.
    Free(Sign, u32),
}

/// Steps the guided tour drives on once clear of what blocked an approach.
const DETOUR_STEPS: u32 = 40;

/// Steps the guided tour pushes on against what blocks an approach before it turns clear: the
/// samples that teach that the bumper stops the robot whatever it faces (without them, the
/// learned motion has no bumper context where the robot faces its target, and its plans drive
/// into the wall for ever).
const PUSH_STEPS: u32 = 30;

/// The scripted tour.
#[derive(Debug, Default)]
pub(crate) struct Guided {
    legs: VecDeque<Leg>,
    babble: Babble,
    steps_in_leg: u32,
    /// The way the tour turns to get clear of what blocks it, this episode.
    free_turn: Option<Sign>,
    /// Detours taken round what blocked an approach, this episode.
    detours: u32,
}

impl Chooser for Guided {
    fn reset(&mut self, rng: &mut ChaCha8Rng) {
        let turn = if rng.random_bool(0.5) {
            Sign::Minus
        } else {
            Sign::Plus
        };
        self.free_turn = Some(turn);
        self.detours = 0;
        let off = |rng: &mut ChaCha8Rng| {
            rng.random_range(12.0..35.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
        };
        let detour = |rng: &mut ChaCha8Rng| Leg::Babble(rng.random_range(20..120u32));
        self.legs = VecDeque::from(vec![
            Leg::Hold(turn, 240),
            detour(rng),
            // Near misses of the object and of the button: close, but not in the gripper.
            Leg::FaceOff("obj", off(rng)),
            Leg::Approach("obj", 0.3, 300),
            detour(rng),
            Leg::FaceOff("red", off(rng)),
            Leg::Approach("red", 0.3, 300),
            detour(rng),
            Leg::Face("obj"),
            Leg::Approach("obj", 0.21, 600),
            // Carrying the object against the standing wall, until it is dropped there.
            Leg::Face("green"),
            Leg::Approach("obj_green", 0.02, 600),
            detour(rng),
            Leg::Face("red"),
            Leg::Approach("red", 0.2, 600),
            Leg::Hold(-turn, 120),
            Leg::Face("obj"),
            Leg::Approach("obj", 0.21, 600),
            Leg::Face("green"),
            Leg::Approach("obj_green", 0.02, 600),
            Leg::Babble(600),
        ]);
        self.steps_in_leg = 0;
    }

    fn choose(&mut self, o: &Observation, rng: &mut ChaCha8Rng, trace: &Trace) -> Sign {
        loop {
            let Some(&leg) = self.legs.front() else {
                return self.babble.choose(o, rng, trace);
            };
            let value = |name: &str| o.get(name).unwrap_or(0.0);
            let sign = match leg {
                Leg::Hold(sign, n) => (self.steps_in_leg < n).then_some(sign),
                Leg::Babble(n) => {
                    (self.steps_in_leg < n).then(|| self.babble.choose(o, rng, trace))
                }
                Leg::FaceOff(e, target) => {
                    let error = wrap_deg(value(&format!("or_{e}")) - target);
                    (error.abs() > 2.0 && self.steps_in_leg < 400).then_some(if error > 0.0 {
                        Sign::Minus
                    } else {
                        Sign::Plus
                    })
                }
                Leg::Face(e) => {
                    let or = value(&format!("or_{e}"));
                    (or.abs() > 2.0 && self.steps_in_leg < 400).then_some(if or > 0.0 {
                        Sign::Minus
                    } else {
                        Sign::Plus
                    })
                }
                Leg::Approach(e, reach, n) => {
                    let held = value("holding") > 0.5;
                    let needs_object = e == "obj_green" && !held;
                    let going = value(&format!("dist_{e}")) > reach
                        && self.steps_in_leg < n
                        && !needs_object;
                    // Blocked on the way (by the standing wall, say): push on a moment (what
                    // teaches that the bumper stops the robot), turn clear, drive on a little,
                    // face the target again and go on approaching; a few times at most.
                    // Carrying the object to the wall is the lesson of that leg, so it stops.
                    if going && value("bumper") > 0.5 && e != "obj_green" && self.detours < 6 {
                        self.detours += 1;
                        for leg in [
                            Leg::Face(e),
                            Leg::Hold(Sign::Zero, DETOUR_STEPS),
                            Leg::Free(self.free_turn.unwrap_or(Sign::Plus), 200),
                            Leg::Hold(Sign::Zero, PUSH_STEPS),
                        ] {
                            self.legs.push_front(leg);
                        }
                        self.steps_in_leg = 0;
                        continue;
                    }
                    going.then_some(Sign::Zero)
                }
                Leg::Free(sign, n) => {
                    (value("bumper") > 0.5 && self.steps_in_leg < n).then_some(sign)
                }
            };
            match sign {
                Some(sign) => {
                    self.steps_in_leg += 1;
                    return sign;
                }
                None => {
                    self.legs.pop_front();
                    self.steps_in_leg = 0;
                }
            }
        }
    }
}
