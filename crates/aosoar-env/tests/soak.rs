//! The soak's configurations, bounded for `cargo test`: any one number of the built-in
//! `aircraft.toml`, `controller.toml` or `simulation.toml` changed (negated, zeroed, made huge or
//! scaled by 1/4..4) is refused when loaded or at the start, or flies: never a panic, never a
//! non-finite observation, `info` or reward. `make soak` runs 10^4 such configurations.
//!
//! `cargo test --release -p aosoar-env --test soak`

mod common;

use aosoar_env::task::Task;
use aosoar_plant::config::PlantConfig;
use common::perturb::{Outcome, PERTURBED, Perturbation, fly_config, perturb};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn a_perturbed_configuration_is_refused_or_flies_finitely(
        file in 0..PERTURBED.len(),
        spot in 0usize..10_000,
        kind in 0u8..10,
        log4_factor in -1.0f64..1.0,
        seed in any::<u64>(),
        actions in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3),
    ) {
        let wind = PlantConfig::default_config().builtin_wind().unwrap();
        let mut task = Task::load("default").unwrap();
        task.decision_period_s = 0.5;
        let p = Perturbation { spot, kind, log4_factor };
        let mut texts: Vec<String> = PERTURBED.iter().map(|(_, t)| t.to_string()).collect();
        let (text, change) = perturb(&texts[file], &p);
        texts[file] = text;
        let dir = std::env::temp_dir().join(format!(
            "aosoar-soak-test-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let outcome = fly_config(&dir, &texts, &task, &wind, seed, &actions);
        let _ = std::fs::remove_dir_all(&dir);
        prop_assert!(
            !matches!(outcome, Outcome::Error | Outcome::Flown { non_finite: 1.., .. }),
            "{}: {change}: {outcome:?}",
            PERTURBED[file].0
        );
    }
}
