//! Generated configurations, shared by the soak (`examples/soak.rs`) and its bounded property
//! test (`tests/soak.rs`): one number of a built-in configuration file changed, then the folder
//! loaded as an env loads it and, when it loads, a few decisions flown from the standby.

use aosoar_autopilot::ControllerConfig;
use aosoar_env::episode::{ActionMode, Episode};
use aosoar_env::task::Task;
use aosoar_plant::config::{ConfigPaths, PlantConfig};
use aosoar_wind::WindSource;
use std::path::Path;
use std::sync::Arc;

/// The files perturbed: the tunnel and the wind are not (a wind model takes seconds to build).
pub const PERTURBED: [(&str, &str); 3] = [
    (
        "aircraft.toml",
        include_str!("../../../../configs/aircraft.toml"),
    ),
    (
        "controller.toml",
        include_str!("../../../../configs/controller.toml"),
    ),
    (
        "simulation.toml",
        include_str!("../../../../configs/simulation.toml"),
    ),
];

/// One change of a file: the `spot`-th number (modulo their count) of its `key = value` lines'
/// numbers, negated (kind 0), zeroed (1), made huge (2, x 1e6 + 1e6) or times
/// 4^`log4_factor` (any other kind).
#[derive(Debug, Clone, Copy)]
pub struct Perturbation {
    pub spot: usize,
    pub kind: u8,
    pub log4_factor: f64,
}

fn separator(c: char) -> bool {
    c == ',' || c == '[' || c == ']' || c.is_whitespace()
}

fn number(w: &str) -> Option<f64> {
    w.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// `text` with `p` applied, and what changed (`key old -> new`).
pub fn perturb(text: &str, p: &Perturbation) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let body = |l: &str| l.split('#').next().unwrap_or("").to_string();
    let mut spots = vec![];
    for (i, line) in lines.iter().enumerate() {
        if let Some((_, value)) = body(line).split_once('=') {
            for (k, w) in value.split(separator).enumerate() {
                if number(w).is_some() {
                    spots.push((i, k));
                }
            }
        }
    }
    let (li, wi) = spots[p.spot % spots.len()];
    let line = body(lines[li]);
    let (key, value) = line.split_once('=').expect("a key = value line");
    let old = number(value.split(separator).nth(wi).expect("the word")).expect("a number");
    let new = match p.kind {
        0 => -old,
        1 => 0.0,
        2 => old * 1e6 + 1e6,
        _ => old * 4f64.powf(p.log4_factor),
    };
    let value: String = value
        .split_inclusive(separator)
        .enumerate()
        .map(|(k, piece)| {
            let word = piece.trim_end_matches(separator);
            if k == wi && number(word).is_some() {
                format!("{new:e}{}", &piece[word.len()..])
            } else {
                piece.to_string()
            }
        })
        .collect();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    out[li] = format!("{key}={value}");
    (out.join("\n"), format!("{} {old} -> {new:e}", key.trim()))
}

/// What a generated configuration did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    RefusedAtLoad,
    RefusedAtStart,
    /// A decision failed with an error (not a refusal of its input).
    Error,
    Flown {
        ended: bool,
        non_finite: usize,
    },
}

/// Write `texts` (the [`PERTURBED`] files, in order) into `dir`, load them as an env's folder is
/// loaded and, when they load, fly `actions` (delta actions) of `task` from the standby of
/// `seed`'s episode in `wind`.
pub fn fly_config(
    dir: &Path,
    texts: &[String],
    task: &Task,
    wind: &WindSource,
    seed: u64,
    actions: &[(f64, f64)],
) -> Outcome {
    for ((name, _), text) in PERTURBED.iter().zip(texts) {
        std::fs::write(dir.join(name), text).expect("writing a configuration file");
    }
    let paths = ConfigPaths {
        aircraft: Some(dir.join("aircraft.toml")),
        simulation: Some(dir.join("simulation.toml")),
        ..Default::default()
    };
    let Ok(plant) = PlantConfig::load(&paths) else {
        return Outcome::RefusedAtLoad;
    };
    let Ok(controller) = ControllerConfig::load(&dir.join("controller.toml")) else {
        return Outcome::RefusedAtLoad;
    };
    if aosoar_flight::flight::check_timing(&plant, &controller).is_err()
        || task.check_ticks(plant.dt_s()).is_err()
    {
        return Outcome::RefusedAtLoad;
    }
    let Ok(mut e) = Episode::new(task, Arc::new(plant), controller, wind.clone(), seed, true)
    else {
        return Outcome::RefusedAtStart;
    };
    let mut non_finite = 0;
    for &(x, z) in actions {
        match e.step_action(x, z, ActionMode::Delta) {
            Ok(d) => {
                non_finite += e.observation().iter().filter(|v| !v.is_finite()).count()
                    + e.info().iter().filter(|v| !v.is_finite()).count()
                    + usize::from(!d.reward.is_finite());
                if d.terminated || d.truncated {
                    return Outcome::Flown {
                        ended: d.terminated,
                        non_finite,
                    };
                }
            }
            Err(_) => return Outcome::Error,
        }
    }
    Outcome::Flown {
        ended: false,
        non_finite,
    }
}
