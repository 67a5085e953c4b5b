//! Physics tests of the plant against the paper (../shared/seed/aosoar-paper.tex) and against
//! physics. Tolerances are the model's requirements (from the paper, docs/physics.md) or follow
//! from the numerics.

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::{SearchWindow, band_thickness, soaring_equilibria};
use aosoar_plant::plant::{FlightEnd, Plant, hover_start};
use aosoar_plant::rigid_body::tunnel_to_ned;
use aosoar_plant::trim::{GlidePolar, glide, powered};
use aosoar_plant::{Obstacle, WindSource};
use nalgebra::{UnitQuaternion, Vector3};
use std::sync::{Arc, OnceLock};

fn cfg() -> Arc<PlantConfig> {
    static C: OnceLock<Arc<PlantConfig>> = OnceLock::new();
    C.get_or_init(|| Arc::new(PlantConfig::default_config()))
        .clone()
}

fn wind() -> WindSource {
    static W: OnceLock<WindSource> = OnceLock::new();
    W.get_or_init(|| {
        let c = cfg();
        c.builtin_wind().unwrap()
    })
    .clone()
}

fn polar() -> &'static GlidePolar {
    static P: OnceLock<GlidePolar> = OnceLock::new();
    P.get_or_init(|| GlidePolar::standard(&cfg()))
}

#[test]
fn glide_polar_minimum_sink_near_9_1_mps() {
    let (v, s) = polar().minimum_sink();
    println!("minimum sink {s:.3} m/s at {v:.3} m/s");
    assert!(
        (v - 9.1).abs() <= 0.2,
        "paper: minimum sink near 9.1 m/s, got {v}"
    );
    // `aero.induced_k` is fitted to put it at 9.1 m/s exactly; rounded to four digits in the
    // config it moves it by < 0.01 m/s. A larger shift means the fit no longer holds.
    assert!(
        (v - 9.1).abs() <= 0.02,
        "the fit of aero.induced_k (configs/aircraft.toml) gives {v} m/s, not 9.1"
    );
}

#[test]
fn windmilling_raises_the_sink_rate_past_9_8_mps() {
    let (_, s_min) = polar().minimum_sink();
    let s = polar().sink_rate(10.3);
    println!("sink at 10.3 m/s: {s:.3} (min {s_min:.3})");
    assert!(
        s >= 1.3 * s_min,
        "sink at 10.3 m/s must be >= 30 % above the minimum"
    );
}

#[test]
fn bare_jet_hold_needs_38_percent_throttle() {
    let t = powered(&cfg(), 8.5, 0.0).unwrap();
    println!(
        "bare jet 8.5 m/s trim: throttle {:.2} %, pitch {:.2} deg",
        100.0 * t.throttle,
        t.pitch_rad.to_degrees()
    );
    assert!((100.0 * t.throttle - 38.0).abs() <= 4.0);
    // `propulsion.max_rev_per_s` is fitted to give 38 % exactly; rounded to 0.1 rev/s in the
    // config it moves the trim by < 0.02 %. A larger shift means the fit no longer holds.
    assert!(
        (100.0 * t.throttle - 38.0).abs() <= 0.1,
        "the fit of propulsion.max_rev_per_s (configs/aircraft.toml) gives {:.2} %, not 38",
        100.0 * t.throttle
    );
}

/// The trim is an equilibrium of the simulated dynamics too: started at the bare-jet trim in the
/// jet's core (no turbulence), the aircraft's acceleration is ~0 and it stays put for a while.
#[test]
fn bare_jet_trim_is_an_equilibrium_of_the_simulation() {
    let c = cfg();
    let t = powered(&c, 8.5, 0.0).unwrap();
    let start = Vector3::new(-1.0, 0.0, 1.6);
    let init = hover_start(start, t.pitch_rad, t.elevator_rad, t.throttle);
    let mut plant = Plant::new(c.clone(), &wind(), init, 8.5, 0.0, 1).unwrap();
    plant.set_turbulence(false);
    let u = plant.wind_at_aircraft().mean_t;
    assert!((u.x + 8.5).abs() < 0.1, "jet core speed {u}");
    let cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: t.throttle,
    };
    for _ in 0..100 {
        assert_eq!(plant.step(&cmd), None);
    }
    // 0.2 s at trim: drift stays within what the small residual wind non-uniformity explains.
    let s = plant.state();
    println!(
        "after 0.2 s: dx {:.4} dz {:.4} m, v {:?}",
        s.position_t.x - start.x,
        s.position_t.z - start.z,
        s.velocity_t
    );
    assert!(s.velocity_t.norm() < 0.05, "velocity {:?}", s.velocity_t);
}

/// Energy: in a steady power-off glide in still air the total energy falls at the drag's power,
/// W * sink rate (what the trim says).
#[test]
fn glide_loses_energy_at_the_rate_the_polar_says() {
    let c = cfg();
    let v = 9.5;
    let t = glide(&c, v).unwrap();
    let mut init = hover_start(
        Vector3::new(-11.0, 0.0, 3.5),
        t.pitch_rad,
        t.elevator_rad,
        0.0,
    );
    let gamma = t.gamma_rad;
    init.body.velocity_t = Vector3::new(v * gamma.cos(), 0.0, v * gamma.sin());
    let mut plant = Plant::new(c.clone(), &wind(), init, 0.0, 20.0, 2).unwrap();
    plant.set_turbulence(false);
    let cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: 0.0,
    };
    let m = c.aircraft.mass.mass_kg;
    let g = c.simulation.gravity_mps2;
    let energy = |p: &Plant| {
        let s = p.state();
        0.5 * m * s.velocity_t.norm_squared() + m * g * s.position_t.z
    };
    let e0 = energy(&plant);
    for _ in 0..250 {
        assert_eq!(plant.step(&cmd), None);
    }
    let rate = (energy(&plant) - e0) / 0.5;
    let expected = -m * g * t.sink_rate_mps;
    println!("dE/dt {rate:.4} W, expected {expected:.4} W");
    assert!((rate - expected).abs() < 0.01 * expected.abs());
}

fn stable_points(jet: f64, slope: f64) -> Vec<(f64, f64)> {
    let c = cfg();
    let mut s = wind().sampler();
    s.set_conditions(jet, slope);
    let (x_top, z_top) = c.tunnel.ramp_top_edge(slope);
    soaring_equilibria(polar(), &s, &c.tunnel, slope, &SearchWindow::default())
        .into_iter()
        .filter(|e| e.stable)
        .map(|e| (e.x_m - x_top, e.z_m - z_top))
        .filter(|(dx, dz)| *dx >= -1.0 && *dx <= 1.5 && *dz >= 0.0 && *dz <= 1.5)
        .collect()
}

/// Paper Sec. V: at 8.5 m/s and 23.2 deg the zero-throttle equilibria lie near the top
/// edge (1 m behind to 1.5 m ahead of it, at most 1.5 m above), in a band 5-30 cm tall (paper:
/// 10-20 cm) where |excess updraft| < 0.1 m/s. What holds, and is asserted: a band of stable
/// equilibria crosses the whole window ahead of the edge (one on every vertical line from the edge
/// to 1.5 m ahead), and over the first metre ahead of it, where the paper's aircraft soared ("near
/// the top edge, not further back"), every one of them lies in a band 5-30 cm tall. What does
/// not hold, and is printed (`-- --nocapture`): behind
/// the edge the equilibria lie in the crest's shear layer, in bands mostly under 5 cm, and that
/// line goes on past 1 m behind (75 points, 0.2-0.8 cm); 1-1.5 m ahead the band thins to 4.6 cm
/// (docs/physics.md).
#[test]
fn a_band_5_to_30_cm_tall_crosses_the_window_ahead_of_the_top_edge() {
    let all = bands(&wind(), 8.5, 23.2);
    let thick = |p: &(f64, f64, f64)| (0.05..=0.30).contains(&p.2);
    for (name, a, b) in [
        ("more than 1 m behind", f64::MIN, -1.0),
        ("1 m behind to the edge", -1.0, 0.0),
        ("the edge to 1 m ahead", 0.0, 1.0),
        ("1 to 1.5 m ahead", 1.0, 1.5),
        ("more than 1.5 m ahead", 1.5, f64::MAX),
    ] {
        let v: Vec<_> = all.iter().filter(|p| p.0 >= a && p.0 < b).collect();
        println!(
            "{name}: {} stable equilibria, {} in a band 5-30 cm tall",
            v.len(),
            v.iter().filter(|p| thick(p)).count()
        );
    }
    for k in 0..=15 {
        let dx = 0.1 * k as f64;
        assert!(
            all.iter().any(|p| (p.0 - dx).abs() < 0.011 && p.1 <= 1.5),
            "no stable equilibrium {dx:.1} m ahead of the edge"
        );
    }
    let first_metre: Vec<_> = all.iter().filter(|p| p.0 >= 0.0 && p.0 < 1.0).collect();
    assert!(first_metre.len() >= 20);
    for p in &first_metre {
        assert!(thick(p), "band {:.3} m at {:+.2} m from the edge", p.2, p.0);
    }
}

/// Stable equilibria up to 1.5 m above the edge, `(dx, dz, band)` relative to the top edge, with
/// the band thickness (|excess| < 0.1 m/s at fixed x), for any wind source.
fn bands(source: &WindSource, jet: f64, slope: f64) -> Vec<(f64, f64, f64)> {
    let c = cfg();
    let mut s = source.sampler();
    s.set_conditions(jet, slope);
    let (x_top, z_top) = c.tunnel.ramp_top_edge(slope);
    soaring_equilibria(polar(), &s, &c.tunnel, slope, &SearchWindow::default())
        .into_iter()
        .filter(|e| e.stable && e.z_m - z_top <= 1.5)
        .map(|e| {
            let band = band_thickness(polar(), &s, e.x_m, e.z_m, 0.1);
            (e.x_m - x_top, e.z_m - z_top, band)
        })
        .collect()
}

/// The band targets that the model misses (docs/physics.md), measured the same way on the
/// two shared CFD fields themselves, with the same polar, at 8.5 m/s: the CFD misses them too.
/// Its stable equilibria also go on more than 1 m behind the edge (the crest's shear layer) and
/// more than 1.5 m ahead of it; behind the edge its bands are also mostly under 5 cm (the shear
/// layer, where the excess changes sign within a few cm; the CFD's grid is 5 cm); and its band
/// 0.3-0.8 m ahead of the edge also rises from 21.3 to 25.2 deg rather than moving upstream. What
/// the model does in those places is asserted to be what the CFD does; the printed table gives
/// both. Skips with a message where `../shared/data/ojf-cfd` (or `AOSOAR_CFD_DIR`) is absent.
#[test]
fn where_the_band_misses_the_issues_window_the_cfd_fields_miss_it_too() {
    let dir = aosoar_config::cfd_dir();
    if !dir.join("2d_ojf_213_8.5.csv").exists() {
        println!(
            "SKIPPED: CFD folder {} not found (set AOSOAR_CFD_DIR to run this comparison)",
            dir.display()
        );
        return;
    }
    let c = cfg();
    let mut ahead_height = vec![];
    for (file, csv_speed, slope) in [
        ("2d_ojf_213_8.5.csv", 8.5, 21.3),
        ("2d_ojf_252_8.0.csv", 8.0, 25.2),
    ] {
        let field = aosoar_wind::GriddedWind::from_csv(
            &dir.join(file),
            csv_speed,
            c.csv_grid.x_origin_m,
            c.csv_grid.z_origin_m,
            c.tunnel.clone(),
            c.wind.clone(),
        )
        .unwrap();
        let cfd = WindSource::new(field);
        for (name, source) in [("CFD", &cfd), ("model", &wind())] {
            let all = bands(source, 8.5, slope);
            let region =
                |a: f64, b: f64| -> Vec<_> { all.iter().filter(|p| p.0 >= a && p.0 < b).collect() };
            let (far_behind, behind) = (region(f64::MIN, -1.0), region(-1.0, 0.0));
            let (far_ahead, ahead) = (region(1.5, f64::MAX), region(0.3, 0.8));
            let thick_behind = behind
                .iter()
                .filter(|p| (0.05..=0.30).contains(&p.2))
                .count();
            println!(
                "{slope} deg, {name}: {} stable equilibria up to 1.5 m above the edge; more than \
                 1 m behind {}, more than 1.5 m ahead {}; 1 m behind to the edge {} ({} in a \
                 band 5-30 cm tall)",
                all.len(),
                far_behind.len(),
                far_ahead.len(),
                behind.len(),
                thick_behind
            );
            assert!(!far_behind.is_empty(), "{name} {slope}: none > 1 m behind");
            assert!(!far_ahead.is_empty(), "{name} {slope}: none > 1.5 m ahead");
            assert!(
                !behind.is_empty() && 2 * thick_behind < behind.len(),
                "{name} {slope}: {thick_behind} of {} behind the edge in 5-30 cm",
                behind.len()
            );
            if !ahead.is_empty() {
                ahead_height.push((
                    name,
                    slope,
                    mean(&ahead.iter().map(|p| p.1).collect::<Vec<_>>()),
                ));
            }
        }
    }
    println!("band height 0.3-0.8 m ahead of the edge: {ahead_height:?}");
    for name in ["CFD", "model"] {
        let h: Vec<f64> = ahead_height
            .iter()
            .filter(|a| a.0 == name)
            .map(|a| a.2)
            .collect();
        assert!(h.len() == 2 && h[1] > h[0], "{name}: {h:?}");
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Paper Sec. V: more wind, the soaring spot lower.
#[test]
fn faster_jet_moves_the_band_down() {
    let at = |jet: f64| {
        let p = stable_points(jet, 23.2);
        mean(
            &p.iter()
                .filter(|(dx, _)| dx.abs() <= 0.5)
                .map(|p| p.1)
                .collect::<Vec<_>>(),
        )
    };
    let (z85, z98) = (at(8.5), at(9.8));
    println!("band height over the edge: {z85:.3} m at 8.5, {z98:.3} m at 9.8 m/s");
    assert!(z98 < z85);
}

/// Paper Sec. IV-B and V say the soaring spot moved forward (upstream) as the slope grew. What the
/// model gives (and the shared CFD fields with this polar give too, docs/physics.md) is a band that
/// rises with the slope: more deflection, so the flow angle that matches the glide angle lies
/// higher. This test pins that behaviour; the paper's "forward" is not reproduced (see the notes).
#[test]
fn steeper_slope_raises_the_band() {
    let at = |slope: f64| {
        let p = stable_points(8.5, slope);
        mean(
            &p.iter()
                .filter(|(dx, _)| (0.3..=0.8).contains(dx))
                .map(|p| p.1)
                .collect::<Vec<_>>(),
        )
    };
    let (z1, z2) = (at(22.1), at(25.2));
    println!(
        "band height 0.3-0.8 m ahead of the edge: {z1:.3} m at 22.1 deg, {z2:.3} m at 25.2 deg"
    );
    assert!(z2 > z1);
}

#[test]
fn the_pitot_reads_the_gust_at_a_point_and_the_airframe_flies_in_its_span_average() {
    // A point probe sees the whole gust; the wing averages u and w over its span (the plant's
    // `span_average_factor`), v acts on the fin at its point value.
    let mut c = (*cfg()).clone();
    c.aircraft.sensors.airspeed_noise_mps = 0.0;
    let k = aosoar_wind::span_average_factor(
        c.aircraft.geometry.span_m,
        c.wind.turbulence.length_scale_m,
    );
    let c = Arc::new(c);
    let t = powered(&c, 8.5, 0.0).unwrap();
    let init = hover_start(
        Vector3::new(-1.0, 0.0, 1.6),
        t.pitch_rad,
        t.elevator_rad,
        t.throttle,
    );
    let mut p = Plant::new(c.clone(), &wind(), init, 8.5, 0.0, 5).unwrap();
    let cmd = ActuatorCommand {
        throttle: t.throttle,
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
    };
    let mut largest_u = 0.0f64;
    for _ in 0..300 {
        // The tick's air is sampled, in body axes, at the attitude it starts from.
        let r_bt = p.state().rotation_tb().transpose();
        assert_eq!(p.step(&cmd), None);
        let (s, w) = (p.state(), p.wind_at_aircraft());
        let (point_b, felt_b) = (r_bt * w.point_gust_t, r_bt * w.gust_t);
        let expected = Vector3::new(k * point_b.x, point_b.y, k * point_b.z);
        assert!((felt_b - expected).norm() < 1e-12, "{felt_b} vs {expected}");
        let v_air_b = s
            .attitude_nb
            .inverse_transform_vector(&tunnel_to_ned(&(s.velocity_t - w.mean_t - w.point_gust_t)));
        assert!((p.readings().airspeed_mps - v_air_b.x).abs() < 1e-12);
        largest_u = largest_u.max(point_b.x.abs());
    }
    assert!(
        largest_u > 1e-3,
        "the jet core's turbulence gives gusts ({largest_u} m/s)"
    );
}

#[test]
fn same_seed_same_flight_bit_for_bit() {
    let c = cfg();
    let t = powered(&c, 8.5, 0.0).unwrap();
    let run = |seed: u64| {
        let init = hover_start(
            Vector3::new(-1.0, 0.0, 1.6),
            t.pitch_rad,
            t.elevator_rad,
            t.throttle,
        );
        let mut p = Plant::new(c.clone(), &wind(), init, 8.5, 0.0, seed).unwrap();
        let cmd = ActuatorCommand {
            throttle: t.throttle,
            surfaces: Surfaces {
                elevator: t.elevator_rad,
                ..Default::default()
            },
        };
        let mut trace = Vec::new();
        for _ in 0..200 {
            p.step(&cmd);
            let s = p.state();
            trace.push((
                s.position_t,
                s.attitude_nb,
                p.readings().gyro_rad_s,
                p.readings().airspeed_mps,
            ));
        }
        trace
    };
    let a = run(11);
    let b = run(11);
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.0 == y.0 && x.1 == y.1 && x.2 == y.2 && x.3.to_bits() == y.3.to_bits())
    );
    assert_ne!(a.last().unwrap().0, run(12).last().unwrap().0);
}

#[test]
fn flying_into_the_ramp_is_a_crash_named_ramp() {
    let c = cfg();
    let (x_top, z_top) = c.tunnel.ramp_top_edge(23.2);
    // Wings level 0.3 m above the slope halfway down, diving at 3 m/s.
    let x = 0.5 * x_top;
    let mut init = hover_start(Vector3::new(x, 0.0, 0.5 * z_top + 0.3), 0.0, 0.0, 0.0);
    init.body.velocity_t = Vector3::new(0.0, 0.0, -3.0);
    let mut p = Plant::new(c, &wind(), init, 8.5, 23.2, 3).unwrap();
    let end = (0..500).find_map(|_| p.step(&ActuatorCommand::default()));
    assert_eq!(end, Some(FlightEnd::Crash(Obstacle::Ramp)));
    assert_eq!(end.unwrap().reason(), "crash: ramp");
}

#[test]
fn non_finite_state_ends_the_flight_with_its_reason() {
    let c = cfg();
    let mut init = hover_start(Vector3::new(-1.0, 0.0, 1.6), 0.0, 0.0, 0.0);
    init.body.omega_b = Vector3::new(1e160, 0.0, 0.0);
    let mut p = Plant::new(c, &wind(), init, 8.5, 23.2, 4).unwrap();
    let end = (0..10).find_map(|_| p.step(&ActuatorCommand::default()));
    assert_eq!(end, Some(FlightEnd::NonFinite));
    // It stays ended and the state it reports is the last one.
    assert_eq!(
        p.step(&ActuatorCommand::default()),
        Some(FlightEnd::NonFinite)
    );
}

#[test]
fn flying_out_of_the_top_of_the_jet_is_left_jet() {
    let c = cfg();
    let mut init = hover_start(Vector3::new(-1.0, 0.0, 2.6), 0.0, 0.0, 0.0);
    init.body.velocity_t = Vector3::new(0.0, 0.0, 5.0);
    init.body.attitude_nb = UnitQuaternion::identity();
    let mut p = Plant::new(c, &wind(), init, 8.5, 23.2, 5).unwrap();
    p.set_turbulence(false);
    let end = (0..1000).find_map(|_| p.step(&ActuatorCommand::default()));
    assert_eq!(end, Some(FlightEnd::LeftJet));
}

#[test]
fn invalid_conditions_are_rejected_with_key_and_range() {
    let c = cfg();
    let init = hover_start(Vector3::new(-1.0, 0.0, 1.6), 0.0, 0.0, 0.0);
    let e = Plant::new(c, &wind(), init, 8.5, 50.0, 0).err().unwrap();
    assert_eq!(e.key, "slope_deg");
    assert!(e.to_string().contains("[0, 45]"));
}

/// A zero-throttle equilibrium from `soaring_equilibria` is an equilibrium of the simulated
/// dynamics: started there in the trimmed glide for the local wind (no turbulence, power off),
/// the aircraft's acceleration is ~0 at first (it is unstable, so only the start is checked).
#[test]
fn soaring_equilibrium_is_an_equilibrium_of_the_simulation() {
    let c = cfg();
    let mut s = wind().sampler();
    s.set_conditions(8.5, 23.2);
    let (x_top, _) = c.tunnel.ramp_top_edge(23.2);
    let e = soaring_equilibria(polar(), &s, &c.tunnel, 23.2, &SearchWindow::default())
        .into_iter()
        .find(|e| e.stable && (e.x_m - (x_top + 0.5)).abs() < 0.011)
        .expect("an equilibrium 0.5 m ahead of the edge");
    let w = s.mean([e.x_m, 0.0, e.z_m]).velocity;
    let v = (w[0] * w[0] + w[2] * w[2]).sqrt();
    let gamma = (-w[2]).atan2(-w[0]);
    let t = glide(&c, v).unwrap();
    println!(
        "equilibrium x {:.3} z {:.3}: wind {v:.3} m/s at {:.2} deg, glide angle {:.2} deg",
        e.x_m,
        e.z_m,
        -gamma.to_degrees(),
        -t.gamma_rad.to_degrees()
    );
    assert!(
        (gamma - t.gamma_rad).abs() < 1e-3,
        "glide angle = flow angle at an equilibrium"
    );
    let init = hover_start(
        Vector3::new(e.x_m, 0.0, e.z_m),
        t.pitch_rad,
        t.elevator_rad,
        0.0,
    );
    let mut plant = Plant::new(c.clone(), &wind(), init, 8.5, 23.2, 6).unwrap();
    plant.set_turbulence(false);
    let cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: 0.0,
    };
    for _ in 0..25 {
        assert_eq!(plant.step(&cmd), None);
    }
    let st = plant.state();
    let accel = st.velocity_t / 0.05;
    println!(
        "mean acceleration over the first 50 ms: {:?} m/s^2, rates {:?}",
        accel, st.omega_b
    );
    assert!(accel.norm() < 0.1, "{accel:?}");
}

/// The standby position (paper Sec. IV-A: "requires approximately 20 % of the throttle"): the
/// trim there needs the asked throttle, and it lies above the zero-throttle band.
#[test]
fn standby_position_needs_the_asked_throttle() {
    use aosoar_plant::equilibria::standby_position;
    let c = cfg();
    let mut s = wind().sampler();
    s.set_conditions(8.5, 23.2);
    let (x, z) = standby_position(&c, &s, 23.2, 1.2, 0.20).expect("a standby position");
    let w = s.mean([x, 0.0, z]).velocity;
    let t = powered(&c, w[0].hypot(w[2]), (-w[2]).atan2(-w[0])).unwrap();
    let (x_top, z_top) = c.tunnel.ramp_top_edge(23.2);
    println!(
        "standby at {:.3} m ahead, {:.3} m above the edge: {:.2} % throttle",
        x - x_top,
        z - z_top,
        100.0 * t.throttle
    );
    assert!((t.throttle - 0.20).abs() < 1e-3);
    let band = stable_points(8.5, 23.2)
        .into_iter()
        .filter(|p| (p.0 - 1.2).abs() < 0.011)
        .map(|p| p.1)
        .fold(f64::NAN, f64::min);
    assert!(z - z_top > band);
}
