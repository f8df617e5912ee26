//! The robot simulator as a [`qcm_world::World`]: its observations by name, and one action
//! variable whose sign the drive skill turns into wheel commands.

use qcm_algebra::{Sign, SignSet};
use qcm_drive::drive_skill;
use qcm_sim::{Observation, WheelCommand, World};
use qcm_world::ActionVar;

/// The robot simulator seen through the world interface.
#[derive(Debug, Clone)]
pub struct RobotWorld {
    /// The simulator.
    pub world: World,
    /// The name of the action variable the drive skill executes (the scenario's
    /// `control.action`, `drive` by default).
    pub action: String,
}

impl qcm_world::World for RobotWorld {
    fn observed(&self) -> Vec<String> {
        Observation::NAMES.iter().map(|n| (*n).to_owned()).collect()
    }

    fn actions(&self) -> Vec<ActionVar> {
        vec![ActionVar {
            name: self.action.clone(),
            signs: SignSet::ANY,
        }]
    }

    /// What the sensors report, with the world's noise and dropped observations (exactly the
    /// observation when its faults are off).
    fn sense(&mut self) -> Vec<Option<f64>> {
        self.world.sense().values().to_vec()
    }

    /// The drive skill: `0` forward, `-` turn left, `+` turn right, `None` stop.
    fn step(&mut self, actions: &[Option<Sign>]) {
        let wheels = drive_skill(actions.first().copied().flatten());
        self.world
            .step(WheelCommand::new(wheels.left, wheels.right));
    }

    fn step_s(&self) -> f64 {
        self.world.params().dt_s
    }
}
