//! Property tests: the mean wind is finite everywhere for any slope, and the gridded loader
//! returns errors (never panics) on malformed input.

use aosoar_wind::{BuiltinWind, GriddedWind, WindSource, repository_config};
use proptest::prelude::*;
use std::sync::OnceLock;

fn builtin() -> WindSource {
    static B: OnceLock<WindSource> = OnceLock::new();
    B.get_or_init(|| {
        let (g, p) = repository_config().unwrap();
        WindSource::new(BuiltinWind::new(g, p).unwrap())
    })
    .clone()
}

proptest! {
    // Each new slope bin costs a solve (~0.15 s): keep the case count modest.
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn mean_is_finite_for_any_position_and_slope(
        slope in 0.0f64..45.0,
        speed in 0.0f64..30.0,
        pts in proptest::collection::vec((-1e4f64..1e4, -50.0f64..50.0, -1e3f64..1e3), 20),
        near in proptest::collection::vec((-9.0f64..1.0, -2.0f64..2.0, -1.0f64..6.0), 60),
    ) {
        let mut s = builtin().sampler();
        s.set_conditions(speed, slope);
        for (x, y, z) in pts.into_iter().chain(near) {
            let m = s.mean([x, y, z]);
            prop_assert!(m.velocity.iter().all(|v| v.is_finite()), "{:?} at {x},{y},{z}", m);
            prop_assert!(m.gradient.iter().flatten().all(|v| v.is_finite()));
            prop_assert!(s.turbulence_intensity([x, y, z]).is_finite());
            prop_assert!(s.jet_upper_edge_z(x).is_finite());
            // Bounded: the free-streamline speed is at most 2.6 U (45 deg, see
            // `examples/solve_sweep.rs`); the grid's corner flow at the lips and the crest peaks
            // above it (up to ~3.1 U at 45 deg), never without bound.
            let sp = m.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
            prop_assert!(sp <= 4.0 * speed + 1e-9, "{sp} at {x},{y},{z}");
        }
    }

    #[test]
    fn gridded_loader_errors_instead_of_panicking(
        rows in proptest::collection::vec(
            proptest::collection::vec(
                prop_oneof![
                    (-10.0f64..10.0).prop_map(|v| v.to_string()),
                    Just("NaN".to_string()),
                    Just("".to_string()),
                    Just("1e400".to_string()),
                    "[a-z,.]{0,4}",
                ],
                0..7,
            ),
            0..30,
        ),
        header in prop_oneof![Just("x,z,v_x,v_z,v_mag"), Just("x,z,v_x,v_z"), Just("z,x"), Just("")],
        speed in prop_oneof![Just(8.5f64), Just(0.0), Just(f64::NAN)],
    ) {
        let mut text = String::from(header);
        text.push('\n');
        for r in rows {
            text += &r.join(",");
            text.push('\n');
        }
        let (g, p) = repository_config().unwrap();
        let _ = GriddedWind::from_csv_str(&text, "random.csv", speed, (0.0, 0.0), g, p);
    }
}
