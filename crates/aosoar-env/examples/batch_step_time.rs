//! The wall time of one batch step: 8 envs on one thread, decisions of the given length (s),
//! the minimum of five rounds of `steps` steps.
//!
//! `cargo run --release -p aosoar-env --example batch_step_time -- [DECISION_S] [STEPS]`
use aosoar_autopilot::ControllerConfig;
use aosoar_env::batch::{ActionMode, Batch, StepBuffers};
use aosoar_env::task::Task;
use aosoar_plant::config::PlantConfig;
use std::sync::Arc;
fn main() {
    let period: f64 = std::env::args().nth(1).map_or(0.02, |s| s.parse().unwrap());
    let steps: usize = std::env::args().nth(2).map_or(200, |s| s.parse().unwrap());
    let plant = Arc::new(PlantConfig::default_config());
    let wind = plant.builtin_wind().unwrap();
    let mut task = Task::load("default").unwrap();
    task.decision_period_s = period;
    let n = 8;
    let mut b = Batch::new(
        task,
        plant,
        ControllerConfig::default_config(),
        wind,
        true,
        ActionMode::Delta,
        n,
        1,
    );
    let mut out = StepBuffers::new(n);
    b.reset(1, &mut out.obs).unwrap();
    let actions = vec![0.0; 2 * n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        for _ in 0..steps {
            b.step(&actions, out.step_out()).unwrap();
        }
        best = best.min(t.elapsed().as_secs_f64() / steps as f64);
    }
    println!("{:.2} us per step ({})", best * 1e6, out.obs[0]);
}
