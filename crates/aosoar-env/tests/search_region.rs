//! The tasks' search regions against the physics: wherever a task may take the conditions, the
//! region its setpoints are kept in (the box around the top edge, raised to the clearance floor)
//! still holds stable zero-throttle equilibria, i.e. the band a search looks for is not hidden
//! by the safety margins. A box floor 0.3 m above the edge everywhere failed this at 9.5-10 m/s
//! and 21.5 deg (docs/aosearch.md).
//!
//! `cargo test --release -p aosoar-flight --test search_region -- --nocapture`

use aosoar_env::task::{Condition, Task};
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::{SearchWindow, soaring_equilibria};
use aosoar_plant::trim::GlidePolar;

/// The condition's range (its end points and the middle; a constant or a schedule's knots).
fn range(c: &Condition) -> Vec<f64> {
    match c {
        Condition::Constant(v) => vec![*v],
        Condition::Uniform([a, b]) => vec![*a, 0.5 * (a + b), *b],
        Condition::Knots(k) => {
            let lo = k.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
            let hi = k.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
            vec![lo, hi]
        }
    }
}

#[test]
fn every_task_keeps_stable_equilibria_inside_its_search_region() {
    let cfg = PlantConfig::default_config();
    let wind = cfg.builtin_wind().unwrap();
    let polar = GlidePolar::new(&cfg, 6.0, 16.0, 0.01);
    let g = &cfg.tunnel;
    for name in ["default", "wind_sweep", "slope_sweep"] {
        let task = Task::load(name).unwrap();
        let r = &task.search_region;
        assert!(
            r.clearance_m > 0.0,
            "{name}: the clearance is what is checked"
        );
        for jet in range(&task.conditions.jet_speed_mps) {
            for slope in range(&task.conditions.slope_deg) {
                let mut s = wind.sampler();
                s.set_conditions(jet, slope);
                let eq = soaring_equilibria(&polar, &s, g, slope, &SearchWindow::default());
                let ((x0, x1), (z0, z1)) = r.bounds(g, slope);
                let inside = eq
                    .iter()
                    .filter(|e| {
                        e.stable
                            && (x0..=x1).contains(&e.x_m)
                            && (z0..=z1).contains(&e.z_m)
                            && e.z_m >= r.floor_z(g, slope, e.x_m)
                    })
                    .count();
                let all = eq.iter().filter(|e| e.stable).count();
                println!(
                    "{name:12} jet {jet:4.1} m/s slope {slope:4.1} deg: {inside:3} of {all:3} stable equilibria inside the search region"
                );
                assert!(
                    inside > 0,
                    "{name}: no stable equilibrium left in the search region at {jet} m/s, {slope} deg"
                );
            }
        }
    }
}
