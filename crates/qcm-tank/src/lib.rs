//! A process-control world that is not a robot: a tank of liquid with a fill/drain valve and a
//! heater near its bottom.
//!
//! - The valve (`valve`: `+` fills, `-` drains, `0` closed) moves the level at a constant flow;
//!   the level stays between empty and the rim (what would rise past the rim overflows).
//! - The heater (`heater`: `+` on, `0` off) warms the liquid only while the level is above it.
//! - The liquid loses heat toward the ambient temperature all the time (Newton's cooling), and
//!   inflow at the ambient temperature mixes in and cools a warm liquid.
//!
//! It observes `level` (m) and `temp` (°C) and implements [`qcm_world::World`]. It is exact and
//! deterministic: the same setup and signs give the same values bit for bit.
//!
//! ```
//! use qcm_algebra::Sign;
//! use qcm_tank::{Tank, TankParams, TankSetup};
//! use qcm_world::World;
//!
//! let mut tank = Tank::new(TankParams::default(), TankSetup { level_m: 0.1, temp_c: 20.0 })?;
//! // The level is below the heater: heating does nothing yet.
//! for _ in 0..50 {
//!     tank.step(&[None, Some(Sign::Plus)]);
//! }
//! assert_eq!(tank.temp_c(), 20.0);
//! // Fill above the heater, then heat.
//! while tank.level_m() <= 0.3 {
//!     tank.step(&[Some(Sign::Plus), None]);
//! }
//! tank.step(&[None, Some(Sign::Plus)]);
//! assert!(tank.temp_c() > 20.0);
//! # Ok::<(), qcm_tank::TankError>(())
//! ```

use qcm_algebra::{Sign, SignSet};
use qcm_world::{ActionVar, World};
use serde::{Deserialize, Serialize};

/// Sizes and rates of the tank; every field has a default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TankParams {
    /// Length of one step in seconds; default 0.1 (10 Hz).
    pub dt_s: f64,
    /// Height of the rim in metres: the level never rises past it; default 1.0.
    pub rim_m: f64,
    /// Height of the heater in metres: it warms the liquid only while the level is above it;
    /// default 0.3.
    pub heater_m: f64,
    /// Flow of the open valve, in metres of level per second, filling or draining; default 0.05.
    pub flow_m_s: f64,
    /// Warming by the heater, in °C per second, while the level is above it; default 2.0.
    pub heat_c_s: f64,
    /// Newton's cooling constant, per second: the liquid loses `cooling_per_s * (temp -
    /// ambient)` °C per second; default 0.02.
    pub cooling_per_s: f64,
    /// Ambient temperature in °C, also the temperature of the inflow; default 20.0.
    pub ambient_c: f64,
}

impl Default for TankParams {
    fn default() -> Self {
        TankParams {
            dt_s: 0.1,
            rim_m: 1.0,
            heater_m: 0.3,
            flow_m_s: 0.05,
            heat_c_s: 2.0,
            cooling_per_s: 0.02,
            ambient_c: 20.0,
        }
    }
}

/// Where the tank starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSetup {
    /// Level in metres, between 0 and the rim.
    pub level_m: f64,
    /// Temperature of the liquid in °C.
    pub temp_c: f64,
}

/// Parameters or a setup the tank cannot have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TankError {
    /// A size, rate or step that must be a positive finite number.
    #[error("`{field}` must be a positive finite number, not {value}")]
    NotPositive {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value that must be finite.
    #[error("`{field}` must be a finite number, not {value}")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A starting level outside the tank, or a heater above the rim.
    #[error("`{field}` must lie between 0 and the rim ({rim_m} m), not {value}")]
    OutsideTank {
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rim's height.
        rim_m: f64,
    },
}

/// The tank world.
#[derive(Debug, Clone, PartialEq)]
pub struct Tank {
    params: TankParams,
    level_m: f64,
    temp_c: f64,
    step_count: u64,
}

/// The names of the observed variables, in the order [`World::sense`] reports them.
pub const OBSERVED: [&str; 2] = ["level", "temp"];

impl Tank {
    /// Checks the parameters and the setup and builds the tank at step 0.
    pub fn new(params: TankParams, setup: TankSetup) -> Result<Tank, TankError> {
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(TankError::NotPositive { field, value })
            }
        };
        positive("dt_s", params.dt_s)?;
        positive("rim_m", params.rim_m)?;
        positive("heater_m", params.heater_m)?;
        positive("flow_m_s", params.flow_m_s)?;
        positive("heat_c_s", params.heat_c_s)?;
        positive("cooling_per_s", params.cooling_per_s)?;
        for (field, value) in [("ambient_c", params.ambient_c), ("temp_c", setup.temp_c)] {
            if !value.is_finite() {
                return Err(TankError::NotFinite { field, value });
            }
        }
        for (field, value) in [("heater_m", params.heater_m), ("level_m", setup.level_m)] {
            if !(value.is_finite() && (0.0..=params.rim_m).contains(&value)) {
                return Err(TankError::OutsideTank {
                    field,
                    value,
                    rim_m: params.rim_m,
                });
            }
        }
        Ok(Tank {
            params,
            level_m: setup.level_m,
            temp_c: setup.temp_c,
            step_count: 0,
        })
    }

    /// Advances one step with the valve and the heater set by signs (`+` fill, `-` drain, `0`
    /// closed; `+` on, anything else off).
    ///
    /// In order: the temperature changes by heating (if on and the level is above the heater),
    /// cooling toward ambient, and mixing with the inflow (if filling), at the level before the
    /// step; then the level moves by the flow and is clamped to the tank.
    pub fn advance(&mut self, valve: Sign, heater: Sign) {
        let p = self.params;
        let inflow_m_s = match valve {
            Sign::Plus if self.level_m < p.rim_m => p.flow_m_s,
            Sign::Minus if self.level_m > 0.0 => -p.flow_m_s,
            _ => 0.0,
        };
        let mut dtemp_c_s = -p.cooling_per_s * (self.temp_c - p.ambient_c);
        if heater == Sign::Plus && self.level_m > p.heater_m {
            dtemp_c_s += p.heat_c_s;
        }
        if inflow_m_s > 0.0 && self.level_m > 0.0 {
            // Fresh liquid at the ambient temperature mixes into what is there.
            dtemp_c_s += inflow_m_s / self.level_m * (p.ambient_c - self.temp_c);
        }
        self.temp_c += dtemp_c_s * p.dt_s;
        self.level_m = (self.level_m + inflow_m_s * p.dt_s).clamp(0.0, p.rim_m);
        self.step_count += 1;
    }

    /// Level in metres.
    pub fn level_m(&self) -> f64 {
        self.level_m
    }

    /// Temperature of the liquid in °C.
    pub fn temp_c(&self) -> f64 {
        self.temp_c
    }

    /// Steps taken since [`Tank::new`].
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// The parameters.
    pub fn params(&self) -> &TankParams {
        &self.params
    }
}

impl World for Tank {
    fn observed(&self) -> Vec<String> {
        OBSERVED.iter().map(|n| (*n).to_owned()).collect()
    }

    fn actions(&self) -> Vec<ActionVar> {
        vec![
            ActionVar {
                name: "valve".to_owned(),
                signs: SignSet::ANY,
            },
            ActionVar {
                name: "heater".to_owned(),
                signs: [Sign::Zero, Sign::Plus].into_iter().collect(),
            },
        ]
    }

    fn sense(&mut self) -> Vec<Option<f64>> {
        vec![Some(self.level_m), Some(self.temp_c)]
    }

    /// `None` closes the valve and turns the heater off.
    fn step(&mut self, actions: &[Option<Sign>]) {
        let valve = actions.first().copied().flatten().unwrap_or(Sign::Zero);
        let heater = actions.get(1).copied().flatten().unwrap_or(Sign::Zero);
        self.advance(valve, heater);
    }

    fn step_s(&self) -> f64 {
        self.params.dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tank(level_m: f64, temp_c: f64) -> Tank {
        match Tank::new(TankParams::default(), TankSetup { level_m, temp_c }) {
            Ok(t) => t,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn the_level_stays_between_empty_and_the_rim() {
        let mut t = tank(0.98, 20.0);
        for _ in 0..100 {
            t.advance(Sign::Plus, Sign::Zero);
        }
        assert_eq!(t.level_m(), 1.0);
        for _ in 0..1000 {
            t.advance(Sign::Minus, Sign::Zero);
        }
        assert_eq!(t.level_m(), 0.0);
    }

    #[test]
    fn the_heater_warms_only_above_it_and_the_liquid_cools_toward_ambient() {
        let mut low = tank(0.2, 20.0);
        low.advance(Sign::Zero, Sign::Plus);
        assert_eq!(low.temp_c(), 20.0);
        let mut high = tank(0.5, 20.0);
        high.advance(Sign::Zero, Sign::Plus);
        assert!((high.temp_c() - 20.2).abs() < 1e-12);
        let mut warm = tank(0.5, 60.0);
        warm.advance(Sign::Zero, Sign::Zero);
        assert!((warm.temp_c() - (60.0 - 0.02 * 40.0 * 0.1)).abs() < 1e-12);
    }

    #[test]
    fn filling_with_cold_liquid_cools_a_warm_tank() {
        let mut t = tank(0.5, 60.0);
        t.advance(Sign::Plus, Sign::Zero);
        let expected = 60.0 + (-0.02 * 40.0 + 0.05 / 0.5 * -40.0) * 0.1;
        assert!((t.temp_c() - expected).abs() < 1e-12);
    }

    #[test]
    fn bad_setups_are_errors_naming_the_field() {
        let bad = Tank::new(
            TankParams::default(),
            TankSetup {
                level_m: 1.5,
                temp_c: 20.0,
            },
        );
        assert!(matches!(
            bad,
            Err(TankError::OutsideTank {
                field: "level_m",
                ..
            })
        ));
        let params = TankParams {
            flow_m_s: 0.0,
            ..TankParams::default()
        };
        let bad = Tank::new(
            params,
            TankSetup {
                level_m: 0.5,
                temp_c: 20.0,
            },
        );
        assert!(matches!(
            bad,
            Err(TankError::NotPositive {
                field: "flow_m_s",
                ..
            })
        ));
    }
}
