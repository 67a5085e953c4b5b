//! The plant benchmarks' scenarios, shared by `benches/plant_tick.rs` and
//! `examples/tick_timing.rs` (included there by path). Both at 8.5 m/s and 23.2 deg.
//!
//! * `hover`: trimmed at the standby position (1.2 m ahead of the ramp's top edge, 20 % throttle,
//!   where the tasks start): the typical tick.
//! * `drift`: the bare-jet trim put 0.6 m over the ramp, which flies open loop into the nozzle
//!   block within ~1.6 s: the worst case for the geometry check, whose exact queries then run
//!   often, close to a surface.

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::standby_position;
use aosoar_plant::plant::{InitialState, hover_start, trimmed_hover};
use aosoar_plant::trim::powered;
use nalgebra::Vector3;

pub const JET_SPEED_MPS: f64 = 8.5;
pub const SLOPE_DEG: f64 = 23.2;

/// `(name, start, constant command)` of each scenario.
pub fn scenarios(cfg: &PlantConfig) -> Vec<(&'static str, InitialState, ActuatorCommand)> {
    let wind = cfg.builtin_wind().unwrap();
    let mut s = wind.sampler();
    s.set_conditions(JET_SPEED_MPS, SLOPE_DEG);
    let (x, z) = standby_position(cfg, &s, SLOPE_DEG, 1.2, 0.2).expect("a standby position");
    let (hover, hover_cmd) = trimmed_hover(cfg, &s, Vector3::new(x, 0.0, z)).unwrap();
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(SLOPE_DEG);
    let t = powered(cfg, JET_SPEED_MPS, 0.0).unwrap();
    let drift = hover_start(
        Vector3::new(x_top + 0.5, 0.0, z_top + 0.6),
        t.pitch_rad,
        t.elevator_rad,
        t.throttle,
    );
    let drift_cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: t.throttle,
    };
    vec![("hover", hover, hover_cmd), ("drift", drift, drift_cmd)]
}
