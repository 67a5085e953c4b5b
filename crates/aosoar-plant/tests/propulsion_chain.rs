//! Physics tests of the `chain` propulsion model (`configs/chain/`): its calibration against the
//! paper and the behaviour of the drive train (ESC dead zone, freewheeling plateau, windmilling
//! onset, rotor dynamics, braking).

use aosoar_plant::config::PlantConfig;
use aosoar_plant::propulsion::{EscDrive, Propulsion};
use aosoar_plant::trim::{GlidePolar, glide, powered};
use std::sync::OnceLock;

fn chain() -> &'static PlantConfig {
    static C: OnceLock<PlantConfig> = OnceLock::new();
    C.get_or_init(|| {
        PlantConfig::load_folder(&aosoar_config::config_dir().join("chain"))
            .expect("configs/chain loads")
    })
}

fn propulsion(c: &PlantConfig) -> Propulsion {
    Propulsion::new(&c.aircraft.propulsion, c.simulation.air_density_kgm3)
}

/// Paper, Sec. IV-A: 38 % holds position in the bare 8.5 m/s jet (the motor's KV is fitted to it).
#[test]
fn bare_jet_hold_needs_38_percent() {
    let t = powered(chain(), 8.5, 0.0).unwrap();
    println!("chain: bare jet 8.5 m/s trim {:.2} %", 100.0 * t.throttle);
    assert!((100.0 * t.throttle - 38.0).abs() <= 0.1);
}

/// Paper, Sec. III-C: minimum sink near 9.1 m/s, and the sink rate rising sharply where the
/// propeller starts windmilling (the friction torque is fitted to put the start at 9.8 m/s).
#[test]
fn glide_polar_has_its_minimum_at_9_1_and_rises_sharply_past_9_8() {
    let c = chain();
    let polar = GlidePolar::new(c, 7.0, 14.0, 0.01);
    let (v, s) = polar.minimum_sink();
    let rise = polar.sink_rate(10.3) / s - 1.0;
    println!(
        "chain: minimum sink {s:.3} m/s at {v:.2} m/s; +{:.0} % at 10.3 m/s",
        100.0 * rise
    );
    assert!((v - 9.1).abs() <= 0.2, "{v}");
    assert!(rise >= 0.3, "{rise}");
    // The idle rotor at rest in the glide: held by its friction below 9.8 m/s, turned above.
    let p = propulsion(c);
    let axial = |v: f64| v * glide(c, v).unwrap().alpha_rad.cos();
    assert_eq!(p.steady_rev_per_s(0.0, axial(9.7)), 0.0);
    assert!(p.steady_rev_per_s(0.0, axial(9.9)) > 0.0);
}

/// The ESC's start pulse leaves the first 4.8 % of the command without effect; beyond it a
/// freewheeling ESC adds nothing until its drive beats the back-EMF of the windmilling rotor:
/// at 11 m/s (the band's airspeed) the thrust is the windmilling drag up to ~26 % of command.
#[test]
fn the_motor_does_nothing_below_the_back_emf_of_the_windmilling_rotor() {
    let c = chain();
    let p = propulsion(c);
    let v = 11.0;
    let idle = p.thrust_torque(0.0, p.steady_rev_per_s(0.0, v), v).0;
    assert!(idle < 0.0);
    assert_eq!(p.motor_throttle(0.047), 0.0);
    assert!(p.motor_throttle(0.05) > 0.0);
    let mut first_thrust = None;
    for i in 0..=60 {
        let throttle = i as f64 / 100.0;
        let t = p
            .thrust_torque(throttle, p.steady_rev_per_s(throttle, v), v)
            .0;
        if throttle <= 0.2 {
            assert!((t - idle).abs() < 1e-9, "{throttle}: {t} vs {idle}");
        }
        if t > idle + 1e-6 && first_thrust.is_none() {
            first_thrust = Some(throttle);
        }
    }
    let first = first_thrust.unwrap();
    println!(
        "chain: at 11 m/s the command first changes the thrust at {:.0} %",
        100.0 * first
    );
    assert!((0.2..0.35).contains(&first), "{first}");
}

/// A braking ESC drives the windmilling rotor down towards the commanded speed: just above the
/// start pulse the rotor turns slower than it freewheels.
#[test]
fn a_braking_esc_slows_the_windmilling_rotor() {
    let mut c = chain().clone();
    c.aircraft.propulsion.esc.drive = EscDrive::Braking;
    let braking = propulsion(&c);
    let free = propulsion(chain());
    let (v, throttle) = (11.0, 0.08);
    let (nb, nf) = (
        braking.steady_rev_per_s(throttle, v),
        free.steady_rev_per_s(throttle, v),
    );
    println!("chain at 11 m/s, 8 %: braking {nb:.1} rev/s, freewheeling {nf:.1} rev/s");
    assert!(nb < 0.5 * nf, "{nb} vs {nf}");
}

/// The rotor's speed, stepped at the plant's tick from rest, settles where the steady balance
/// puts it, driven and windmilling (the stalled blades of a rotor starting from rest in the
/// airflow turn it up slowly: 20 s are given).
#[test]
fn the_stepped_rotor_settles_at_its_steady_speed() {
    let c = chain();
    let p = propulsion(c);
    for (throttle, v) in [(0.38, 8.5), (0.6, 0.0), (0.0, 11.0), (0.15, 11.0)] {
        let mut n = 0.0;
        for _ in 0..10_000 {
            n = p.step_rotor(throttle, n, v, c.dt_s());
        }
        let steady = p.steady_rev_per_s(throttle, v);
        assert!(
            (n - steady).abs() < 0.01 * steady.max(1.0),
            "{throttle} at {v} m/s: stepped {n}, steady {steady}"
        );
    }
}
