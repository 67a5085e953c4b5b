//! Faults of the aircraft and of the air it flies in, as the plant applies them: a motor cut off
//! its battery, a sagging battery, a servo stuck where it was, an elevator with less effect, a
//! discrete gust. The plant knows no schedule: the flight sets these when its fault plan says
//! (`aosoar_flight::faults`); a plant starts, and resets, with none.

use crate::aero::Surfaces;
use nalgebra::Vector3;

/// The control surfaces, in the order of [`PlantFaults::stuck_rad`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    Elevator,
    AileronLeft,
    AileronRight,
    Rudder,
}

impl Surface {
    pub const ALL: [Surface; 4] = [
        Surface::Elevator,
        Surface::AileronLeft,
        Surface::AileronRight,
        Surface::Rudder,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Surface::Elevator => "elevator",
            Surface::AileronLeft => "aileron_left",
            Surface::AileronRight => "aileron_right",
            Surface::Rudder => "rudder",
        }
    }

    /// This surface's deflection in `s`, rad.
    pub fn get(self, s: &Surfaces) -> f64 {
        match self {
            Surface::Elevator => s.elevator,
            Surface::AileronLeft => s.aileron_left,
            Surface::AileronRight => s.aileron_right,
            Surface::Rudder => s.rudder,
        }
    }

    fn get_mut(self, s: &mut Surfaces) -> &mut f64 {
        match self {
            Surface::Elevator => &mut s.elevator,
            Surface::AileronLeft => &mut s.aileron_left,
            Surface::AileronRight => &mut s.aileron_right,
            Surface::Rudder => &mut s.rudder,
        }
    }
}

/// The faults acting on the plant now. The default is none: a plant without faults flies bit
/// for bit as it did before faults existed (every fault's code is skipped when it is off).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantFaults {
    /// The motor is cut off: the ESC receives zero throttle whatever is commanded, the bridge is
    /// open and the propeller windmills in the airflow (or stands, held by the motor's friction).
    pub motor_failed: bool,
    /// The battery's open-circuit voltage, V (None: `propulsion.motor.battery_voltage_v` of
    /// `configs/aircraft.toml`). The `chain` model's motor runs on it; the `curve` model has no
    /// battery: its rotor speed is proportional to the throttle and a DC motor's to its voltage,
    /// so its throttle is scaled by the voltage over the nominal one.
    pub battery_voltage_v: Option<f64>,
    /// Surfaces held at these deflections (rad) whatever is commanded: a servo stuck where it
    /// was, in [`Surface`] order.
    pub stuck_rad: [Option<f64>; 4],
    /// The elevator's aerodynamic effect (lift and pitching moment of its deflection) over the
    /// intact one's: a damaged or partly separated surface, 0..1.
    pub elevator_effectiveness: f64,
    /// A discrete gust added to the wind at the aircraft, tunnel frame, m/s. Uniform over the
    /// airframe (the gusts flown are metres long, the span 1.1 m): it adds no rotation of the air.
    pub gust_t: Vector3<f64>,
}

impl Default for PlantFaults {
    fn default() -> Self {
        Self {
            motor_failed: false,
            battery_voltage_v: None,
            stuck_rad: [None; 4],
            elevator_effectiveness: 1.0,
            gust_t: Vector3::zeros(),
        }
    }
}

impl PlantFaults {
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// That every value can be flown: a voltage > 0, an effectiveness in 0..1, finite values.
    pub fn check(&self) -> Result<(), aosoar_config::ConfigError> {
        if let Some(v) = self.battery_voltage_v {
            aosoar_config::check_positive("faults.battery_voltage_v", v, 100.0)?;
        }
        aosoar_config::check_range(
            "faults.elevator_effectiveness",
            self.elevator_effectiveness,
            0.0,
            1.0,
        )?;
        for (s, v) in Surface::ALL.iter().zip(self.stuck_rad) {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(aosoar_config::ConfigError::new(
                    format!("faults.stuck_rad.{}", s.name()),
                    "must be finite",
                ));
            }
        }
        if !self.gust_t.iter().all(|v| v.is_finite()) {
            return Err(aosoar_config::ConfigError::new(
                "faults.gust_t",
                "must be finite",
            ));
        }
        Ok(())
    }

    /// Hold the stuck surfaces where they stuck (after the servos have moved).
    pub fn hold_stuck(&self, s: &mut Surfaces) {
        for surface in Surface::ALL {
            if let Some(v) = self.stuck_rad[surface.index()] {
                *surface.get_mut(s) = v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stuck_surfaces_are_held_and_the_others_left() {
        let mut f = PlantFaults::default();
        assert!(f.is_none());
        f.stuck_rad[Surface::Rudder.index()] = Some(0.1);
        let mut s = Surfaces {
            elevator: -0.05,
            rudder: 0.3,
            ..Default::default()
        };
        f.hold_stuck(&mut s);
        assert_eq!((s.elevator, s.rudder), (-0.05, 0.1));
        assert_eq!(Surface::Rudder.get(&s), 0.1);
        assert!(!f.is_none());
    }

    #[test]
    fn values_that_cannot_be_flown_are_refused_naming_them() {
        let f = PlantFaults {
            elevator_effectiveness: 1.5,
            ..Default::default()
        };
        assert_eq!(f.check().unwrap_err().key, "faults.elevator_effectiveness");
        let f = PlantFaults {
            battery_voltage_v: Some(-1.0),
            ..Default::default()
        };
        assert_eq!(f.check().unwrap_err().key, "faults.battery_voltage_v");
    }
}
