//! The aircraft as a whole: airframe aerodynamics plus the propeller, as one force and moment on
//! the body, and its mass model.

use crate::actuators::Actuators;
use crate::aero::{Airframe, Wrench};
use crate::config::AircraftConfig;
use crate::propulsion::Propulsion;
use crate::rigid_body::MassModel;
use nalgebra::Vector3;

/// Total force and moment (body frame) for the air-relative velocity and rates.
pub fn total_wrench(
    a: &AircraftConfig,
    rho: f64,
    v_air_b: &Vector3<f64>,
    omega_air_b: &Vector3<f64>,
    act: &Actuators,
) -> Wrench {
    Aircraft::new(a, rho).wrench(v_air_b, omega_air_b, act)
}

/// Airframe and propulsion of one aircraft in air of one density, their constants taken once:
/// what the plant evaluates four times a tick.
#[derive(Debug, Clone)]
pub struct Aircraft {
    airframe: Airframe,
    propulsion: Propulsion,
}

impl Aircraft {
    pub fn new(a: &AircraftConfig, rho: f64) -> Self {
        Self {
            airframe: Airframe::new(&a.aero, &a.geometry, rho),
            propulsion: Propulsion::new(&a.propulsion, rho),
        }
    }

    /// `total_wrench` of this aircraft.
    #[inline]
    pub fn wrench(
        &self,
        v_air_b: &Vector3<f64>,
        omega_air_b: &Vector3<f64>,
        act: &Actuators,
    ) -> Wrench {
        // The propeller first: two values live across the airframe's libm calls, not six.
        let (thrust, torque) =
            self.propulsion
                .thrust_torque(act.throttle, act.rotor_rev_per_s, v_air_b.x);
        let mut w = self.airframe.wrench(v_air_b, omega_air_b, &act.surfaces);
        w.force.x += thrust;
        // The propeller turns clockwise seen from behind: its reaction rolls the airframe left.
        w.moment.x -= torque;
        w
    }
}

impl Aircraft {
    pub fn propulsion(&self) -> &Propulsion {
        &self.propulsion
    }

    pub fn propulsion_mut(&mut self) -> &mut Propulsion {
        &mut self.propulsion
    }
}

pub fn mass_model(a: &AircraftConfig, gravity_mps2: f64) -> MassModel {
    let m = &a.mass;
    MassModel::new(
        m.mass_kg,
        m.ixx_kgm2,
        m.iyy_kgm2,
        m.izz_kgm2,
        m.ixz_kgm2,
        gravity_mps2,
    )
}
