//! Closed-loop tests of the paper's controller on the simulated plant. Tolerances are the
//! controller's requirements (docs/control.md, "Requirements, measured"); durations are theirs
//! or say why.

use aosoar_autopilot::ControllerConfig;
use aosoar_flight::{CostGains, Flight, Schedule, Setup};
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::{SearchWindow, soaring_equilibria};
use aosoar_plant::trim::GlidePolar;
use aosoar_wind::WindSource;
use std::sync::{Arc, OnceLock};

fn plant() -> Arc<PlantConfig> {
    static C: OnceLock<Arc<PlantConfig>> = OnceLock::new();
    C.get_or_init(|| Arc::new(PlantConfig::default_config()))
        .clone()
}

fn wind() -> WindSource {
    static W: OnceLock<WindSource> = OnceLock::new();
    W.get_or_init(|| {
        let c = plant();
        c.builtin_wind().unwrap()
    })
    .clone()
}

fn setup(jet: Schedule, slope: Schedule, turbulence: bool) -> Setup {
    Setup {
        plant: plant(),
        controller: ControllerConfig::default_config(),
        wind: wind(),
        jet_speed_mps: jet,
        slope_deg: slope,
        cost_gains: CostGains::default(),
        turbulence,
    }
}

/// The standby position of the paper (Sec. IV-A: "requires approximately 20 % of the throttle"):
/// 1.2 m ahead of and 1.4 m above the top edge at 8.5 m/s and 23.2 deg, where the trim needs
/// 18.5 % (docs/control.md; the tasks' 20 % standby is 1.47 m above the edge there).
fn standby(slope: f64) -> [f64; 3] {
    let (x, z) = plant().tunnel.ramp_top_edge(slope);
    [x + 1.2, 0.0, z + 1.4]
}

/// A stable zero-throttle equilibrium `dx` ahead of the top edge.
fn equilibrium(jet: f64, slope: f64, dx: f64) -> [f64; 3] {
    let c = plant();
    let polar = GlidePolar::standard(&c);
    let mut s = wind().sampler();
    s.set_conditions(jet, slope);
    let (x_top, _) = c.tunnel.ramp_top_edge(slope);
    let e = soaring_equilibria(&polar, &s, &c.tunnel, slope, &SearchWindow::default())
        .into_iter()
        .filter(|e| e.stable && (e.x_m - x_top - dx).abs() < 0.011)
        .min_by(|a, b| a.z_m.total_cmp(&b.z_m))
        .expect("an equilibrium there");
    [e.x_m, 0.0, e.z_m]
}

struct Trace {
    t: Vec<f64>,
    err: Vec<f64>,
    throttle: Vec<f64>,
    end: Option<aosoar_plant::FlightEnd>,
}

fn fly(f: &mut Flight, seconds: f64) -> Trace {
    let mut tr = Trace {
        t: vec![],
        err: vec![],
        throttle: vec![],
        end: None,
    };
    tr.end = f
        .run(seconds, |f| {
            let s = f.sample();
            let e = (0..3)
                .map(|k| (s.position_m[k] - s.setpoint_m[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            tr.t.push(s.time_s);
            tr.err.push(e);
            tr.throttle.push(s.throttle_pct);
        })
        .unwrap();
    tr
}

fn max_after(tr: &Trace, t0: f64, v: &[f64]) -> f64 {
    tr.t.iter()
        .zip(v)
        .filter(|(t, _)| **t >= t0)
        .map(|(_, v)| *v)
        .fold(0.0, f64::max)
}

fn mean_between(tr: &Trace, t0: f64, t1: f64, v: &[f64]) -> f64 {
    let s: Vec<f64> =
        tr.t.iter()
            .zip(v)
            .filter(|(t, _)| **t >= t0 && **t < t1)
            .map(|(_, v)| *v)
            .collect();
    s.iter().sum::<f64>() / s.len() as f64
}

#[test]
fn bare_jet_hold_within_5_cm_on_38_percent() {
    let mut f = Flight::new(
        setup(Schedule::constant(8.5), Schedule::constant(0.0), true),
        [-1.5, 0.0, 1.4],
        1,
    )
    .unwrap();
    let tr = fly(&mut f, 30.0);
    assert_eq!(tr.end, None);
    let err = max_after(&tr, 10.0, &tr.err);
    let thr = mean_between(&tr, 10.0, 30.0, &tr.throttle);
    println!(
        "bare jet: max error after 10 s {:.3} m, mean throttle {thr:.2} %",
        err
    );
    assert!(err <= 0.05);
    assert!((thr - 38.0).abs() <= 4.0);
}

#[test]
fn standby_hold_within_5_cm() {
    let sp = standby(23.2);
    let mut f = Flight::new(
        setup(Schedule::constant(8.5), Schedule::constant(23.2), true),
        sp,
        2,
    )
    .unwrap();
    let tr = fly(&mut f, 30.0);
    assert_eq!(tr.end, None);
    let err = max_after(&tr, 10.0, &tr.err);
    let thr = mean_between(&tr, 10.0, 30.0, &tr.throttle);
    println!("standby: max error after 10 s {err:.3} m, mean throttle {thr:.2} %");
    assert!(err <= 0.05);
    assert!((thr - 20.0).abs() <= 5.0, "the standby needs about 20 %");
}

/// Required: placed at a zero-throttle equilibrium, the throttle settles below 1 % within 30 s and
/// stays there (5 s means, the search's averaging window), position held within 10 cm.
#[test]
fn zero_throttle_at_an_equilibrium() {
    // The requirement's 8.5 m/s and 23.2 deg, then the faster jets of `wind_sweep` (9.8 m/s) and of
    // `default`'s corner (10 m/s, 26 deg), whose equilibria need the nose 17-20 deg down
    // (pitch = alpha + flight path): the same gains hold them all.
    for (seed, jet, slope, dx) in [
        (3, 8.5, 23.2, 0.5),
        (4, 8.5, 23.2, 0.9),
        (5, 9.8, 23.2, 0.5),
        (6, 10.0, 26.0, 0.5),
    ] {
        let sp = equilibrium(jet, slope, dx);
        let mut f = Flight::new(
            setup(Schedule::constant(jet), Schedule::constant(slope), true),
            sp,
            seed,
        )
        .unwrap();
        let tr = fly(&mut f, 120.0);
        assert_eq!(tr.end, None);
        let worst = (6..24)
            .map(|k| mean_between(&tr, 5.0 * k as f64, 5.0 * (k + 1) as f64, &tr.throttle))
            .fold(0.0, f64::max);
        let err = max_after(&tr, 30.0, &tr.err);
        println!(
            "equilibrium at {jet} m/s, {slope} deg, {dx} m ahead of the edge: worst 5-s mean throttle after 30 s {worst:.2} %, max error {err:.3} m"
        );
        assert!(worst < 1.0);
        assert!(err <= 0.10);
    }
}

/// Required: a 0.3 m setpoint step in x or z settles within 5 s (within 5 cm, the hold
/// tolerance, and stays) without a crash.
#[test]
fn setpoint_steps_settle_within_5_s() {
    for (axis, d) in [(0, 0.3), (0, -0.3), (2, 0.3), (2, -0.3)] {
        // Around the standby position; 15 cm lower for the z steps, to keep +0.3 m inside the
        // jet core (`simulation.setpoint_margin_m` below its upper edge).
        let mut sp = standby(23.2);
        if axis == 2 {
            sp[2] -= 0.15;
        }
        let mut f = Flight::new(
            setup(Schedule::constant(8.5), Schedule::constant(23.2), true),
            sp,
            5,
        )
        .unwrap();
        fly(&mut f, 10.0);
        let mut target = sp;
        target[axis] += d;
        f.set_setpoint(target).unwrap();
        let tr = fly(&mut f, 10.0);
        assert_eq!(tr.end, None);
        let t_step = tr.t[0];
        let settle =
            tr.t.iter()
                .zip(&tr.err)
                .rev()
                .find(|(_, e)| **e > 0.05)
                .map_or(0.0, |(t, _)| t - t_step);
        println!("step {d:+} m in axis {axis}: settled after {settle:.2} s");

        assert!(settle <= 5.0);
    }
}

/// Required: changing the jet speed 8.5 -> 9.8 m/s or the slope in flight: no crash, and the
/// throttle rises where the setpoint stops being soarable.
#[test]
fn conditions_change_in_flight() {
    // Jet 8.5 -> 9.8 m/s over 20 s at a zero-throttle point: the band moves down, the setpoint
    // is left above it, the aircraft needs power.
    let sp = equilibrium(8.5, 23.2, 0.9);
    let jet = Schedule::new(vec![(0.0, 8.5), (60.0, 8.5), (80.0, 9.8)], "jet", 0.0, 30.0).unwrap();
    let mut f = Flight::new(setup(jet, Schedule::constant(23.2), true), sp, 6).unwrap();
    let tr = fly(&mut f, 140.0);
    assert_eq!(tr.end, None);
    let (before, after) = (
        mean_between(&tr, 40.0, 60.0, &tr.throttle),
        mean_between(&tr, 120.0, 140.0, &tr.throttle),
    );
    println!("jet 8.5 -> 9.8: throttle {before:.2} % -> {after:.2} %");
    // "Stops being soarable" by the benchmark's measure: from zero-throttle soaring (a mean under
    // 1 %) to more. (Whether the signal restarts AOSearch is its threshold's matter: 4.2 % is a
    // cost of ~40, under 43, docs/aosearch.md.)
    assert!(before < 1.0 && after > 1.0);
    // Slope stepped 25.2 -> 22.1 deg (the band drops below the setpoint) and back.
    let sp = equilibrium(8.5, 25.2, 0.9);
    let slope = Schedule::new(
        vec![
            (0.0, 25.2),
            (60.0, 25.2),
            (60.0, 22.1),
            (120.0, 22.1),
            (120.0, 25.2),
        ],
        "slope",
        0.0,
        45.0,
    )
    .unwrap();
    let mut f = Flight::new(setup(Schedule::constant(8.5), slope, true), sp, 7).unwrap();
    let tr = fly(&mut f, 180.0);
    assert_eq!(tr.end, None);
    let (before, during) = (
        mean_between(&tr, 40.0, 60.0, &tr.throttle),
        mean_between(&tr, 90.0, 120.0, &tr.throttle),
    );
    println!("slope 25.2 -> 22.1: throttle {before:.2} % -> {during:.2} %");
    assert!(before < 1.0 && during > 1.0);
}

/// Below the band the updraft exceeds the sink: at zero throttle the surplus must go into
/// climbing back to the band. Held there (the setpoint 10 and 20 cm under the band, 0.5 and 1.0 m
/// ahead of the edge, at the slopes of the band's lowest and highest), the aircraft must not turn
/// it into ground speed towards the nozzle, 0.9-1.4 m upstream (with the reference's `Wv = I` it
/// did: 4 of these 8 crashed there, the others ran 0.4-0.9 m upstream; with the outer loop's
/// `Wv = (1, 1, 0.5)` it climbs, drifting 0.15-0.49 m upstream; docs/control.md). Asserted: no
/// crash, and it stays out of the strip before the nozzle where the flight accepts no setpoint
/// (x > -`simulation.setpoint_margin_m`). 60 s: the surplus is spent within ~10 s, then it holds.
#[test]
fn surplus_below_the_band_is_climbed_not_run_upstream() {
    for slope in [23.2, 25.2] {
        for ahead in [0.5, 1.0] {
            let band = equilibrium(8.5, slope, ahead);
            for below in [0.1, 0.2] {
                let sp = [band[0], 0.0, band[2] - below];
                let mut f = Flight::new(
                    setup(Schedule::constant(8.5), Schedule::constant(slope), true),
                    sp,
                    11,
                )
                .unwrap();
                let mut max_dx = f64::MIN;
                let end = f
                    .run(60.0, |f| {
                        max_dx = max_dx.max(f.sample().position_m[0] - sp[0])
                    })
                    .unwrap();
                println!(
                    "slope {slope}, {ahead} m ahead, {below} m under the band: end {end:?}, \
                     furthest upstream {max_dx:+.2} m"
                );
                assert_eq!(end, None, "slope {slope}, {ahead} m ahead, {below} m under");
                assert!(
                    sp[0] + max_dx < -plant().simulation.setpoint_margin_m,
                    "ran {max_dx:.2} m upstream, to x = {:.2} m: slope {slope}, {ahead} m ahead, \
                     {below} m under",
                    sp[0] + max_dx
                );
            }
        }
    }
}

/// Required: 30 minutes with turbulence at the tunnel's levels, no crash and no NaN, for 20 seeds,
/// at the standby position and on the zero-throttle band (run on all cores).
#[test]
fn thirty_minutes_for_twenty_seeds() {
    let seeds: Vec<u64> = (100..120).collect();
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(seeds.len());
    let chunks: Vec<Vec<u64>> = (0..threads)
        .map(|i| seeds.iter().copied().skip(i).step_by(threads).collect())
        .collect();
    // Each seed at the standby (~20 % throttle) and on the zero-throttle band 0.5 m ahead of the
    // edge, where the ramp's turbulence is and the throttle sits at its lower bound.
    let places = [
        ("standby", standby(23.2)),
        ("band", equilibrium(8.5, 23.2, 0.5)),
    ];
    let results: Vec<(&str, u64, Option<aosoar_plant::FlightEnd>, f64)> =
        std::thread::scope(|sc| {
            let handles: Vec<_> = chunks
                .into_iter()
                .map(|chunk| {
                    sc.spawn(move || {
                        chunk
                            .into_iter()
                            .flat_map(|seed| places.map(|(place, sp)| (place, sp, seed)))
                            .map(|(place, sp, seed)| {
                                let mut f = Flight::new(
                                    setup(Schedule::constant(8.5), Schedule::constant(23.2), true),
                                    sp,
                                    seed,
                                )
                                .unwrap();
                                let mut worst: f64 = 0.0;
                                let end = f
                                    .run(1800.0, |f| {
                                        let s = f.sample();
                                        let e = (0..3)
                                            .map(|k| (s.position_m[k] - s.setpoint_m[k]).powi(2))
                                            .sum::<f64>()
                                            .sqrt();
                                        worst = worst.max(if e.is_finite() {
                                            e
                                        } else {
                                            f64::INFINITY
                                        });
                                    })
                                    .unwrap();
                                (place, seed, end, worst)
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap())
                .collect()
        });
    for (place, seed, end, worst) in &results {
        println!("{place} seed {seed}: end {end:?}, worst error {worst:.3} m");
    }
    assert_eq!(results.len(), 2 * seeds.len());
    assert!(
        results
            .iter()
            .all(|(_, _, end, worst)| end.is_none() && worst.is_finite())
    );
}

/// The outer loop's geofence stops the aircraft short of a setpoint beyond it, so such a
/// setpoint (or start) is refused, naming the fence's key; the bound follows the controller's
/// config, and the jet's reach (`setpoint_margin_m` from the exit plane) still applies.
#[test]
fn a_setpoint_ahead_of_the_geofence_is_refused() {
    let jet = || Schedule::constant(8.5);
    let slope = || Schedule::constant(0.0);
    let start = [-1.5, 0.0, 1.4];
    let mut f = Flight::new(setup(jet(), slope(), false), start, 1).unwrap();
    let fence = ControllerConfig::default_config().outer.fence_x_max_m;
    assert!(f.set_setpoint([fence - 0.01, 0.0, 1.4]).is_ok());
    let e = f
        .set_setpoint([fence + 0.05, 0.0, 1.4])
        .unwrap_err()
        .to_string();
    assert!(e.contains("geofence") && e.contains("fence_x_max_m"), "{e}");
    assert_eq!(f.setpoint(), [fence - 0.01, 0.0, 1.4]);
    assert!(Flight::new(setup(jet(), slope(), false), [fence + 0.05, 0.0, 1.4], 1).is_err());

    let mut moved = setup(jet(), slope(), false);
    moved.controller.outer.fence_x_max_m = -0.2;
    let mut f = Flight::new(moved, start, 1).unwrap();
    assert!(f.set_setpoint([fence + 0.05, 0.0, 1.4]).is_ok());
    let e = f.set_setpoint([-0.25, 0.0, 1.4]).unwrap_err().to_string();
    assert!(e.contains("jet's reach"), "{e}");
}
