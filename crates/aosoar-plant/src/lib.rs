//! The AOSoar plant: the Eclipson model C in the TU Delft Open Jet Facility with the soaring ramp.
//!
//! Frames: the tunnel frame (origin at the nozzle exit plane, on the jet's centre line, at the
//! height of the nozzle's lower lip; x upstream, z up, y left) for positions, velocities and the
//! wind; the body frame FRD for forces, moments and rates; the local NED frame (tunnel x, -y, -z)
//! for the attitude quaternion and Euler angles. SI units unless a name says otherwise.
//!
//! Modules, one per physical idea: [`aero`], [`propulsion`], [`actuators`], [`sensors`],
//! [`rigid_body`] (equations of motion and the RK4 integrator), [`aircraft`] (airframe plus
//! propeller), [`trim`], [`faults`] (what a fault does to the aircraft and its air), [`plant`]
//! (one tick). The wind is the `aosoar-wind` crate and the world
//! geometry the `aosoar-geometry` crate.

pub mod actuators;
pub mod aero;
pub mod aircraft;
pub mod config;
pub mod equilibria;
pub mod faults;
pub mod plant;
pub mod propulsion;
pub mod rigid_body;
pub mod sensors;
pub mod trim;

pub use aosoar_config::{ConfigError, TunnelGeometry};
pub use aosoar_geometry::Obstacle;
pub use aosoar_wind::{WindSampler, WindSource};
pub use config::{ConfigPaths, PlantConfig};
pub use plant::{FlightEnd, InitialState, Plant};
