//! The aircraft as a whole: airframe aerodynamics plus the propeller, as one force and moment on
//! the body, and its mass model.

use crate::actuators::Actuators;
use crate::aero::{Wrench, airframe_wrench};
use crate::config::AircraftConfig;
use crate::propulsion::propeller;
use crate::rigid_body::MassModel;
use nalgebra::Vector3;

/// Total force and moment (body frame) for the air-relative velocity and rates.
#[inline]
pub fn total_wrench(
    a: &AircraftConfig,
    rho: f64,
    v_air_b: &Vector3<f64>,
    omega_air_b: &Vector3<f64>,
    act: &Actuators,
) -> Wrench {
    let mut w = airframe_wrench(
        &a.aero,
        &a.geometry,
        rho,
        v_air_b,
        omega_air_b,
        &act.surfaces,
    );
    let (thrust, torque) = propeller(&a.propulsion, rho, act.throttle, v_air_b.x);
    w.force.x += thrust;
    // The propeller turns clockwise seen from behind: its reaction rolls the airframe left.
    w.moment.x -= torque;
    w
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
