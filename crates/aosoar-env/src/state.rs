//! A single env's whole state as bytes: its episode (plant, autopilot, schedules, cost sums, the
//! RNGs of the turbulence and the sensors) and the stream its later episodes' seeds come from.
//! What `get_state`/`set_state` and pickling carry; restoring it continues the env bit for bit.
//!
//! The bytes are postcard (serde) of [`EnvState`] behind a header: they are for the same version
//! of AOSoar, and restoring checks the task and the configuration they were taken of.

use crate::batch::EpisodeSeeds;
use crate::episode::EpisodeState;
use serde::{Deserialize, Serialize};

/// The first bytes of every state, and the layout's version: a state of another layout is refused.
const MAGIC: &[u8; 12] = b"AOSoar-state";
const FORMAT: u32 = 1;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EnvState {
    /// The task's name: a state restores only into an env of that task.
    pub task: String,
    /// The episode being flown (None before the first reset).
    pub episode: Option<EpisodeState>,
    /// Where the later episodes' seeds come from (None before the first reset).
    pub seeds: Option<EpisodeSeeds>,
    /// Ticks flown in the episode (what the per-tick flight log counts).
    pub trace_ticks: u64,
}

impl EnvState {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&FORMAT.to_le_bytes());
        out.extend(postcard::to_stdvec(self).expect("an env state serialises"));
        out
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        let head = MAGIC.len() + 4;
        if bytes.len() < head || &bytes[..MAGIC.len()] != MAGIC {
            return Err("state: not an AOSoar env state (get_state() makes one)".into());
        }
        let format = u32::from_le_bytes(bytes[MAGIC.len()..head].try_into().expect("4 bytes"));
        if format != FORMAT {
            return Err(format!(
                "state: layout {format}, this AOSoar reads layout {FORMAT}: a state restores into \
                 the version that took it"
            ));
        }
        postcard::from_bytes(&bytes[head..]).map_err(|e| format!("state: cannot be read ({e})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::Episode;
    use crate::task::Task;
    use aosoar_autopilot::ControllerConfig;
    use aosoar_plant::config::PlantConfig;
    use std::sync::Arc;

    /// An episode restored from the bytes of another's state, into an episode of another seed
    /// and slope, flies on bit for bit as the original does: decisions and observations.
    #[test]
    fn a_restored_episode_continues_bit_for_bit() {
        let p = Arc::new(PlantConfig::default_config());
        let w = p.builtin_wind().unwrap();
        let c = ControllerConfig::default_config();
        let task = Task::load("default").unwrap();
        let mut a = Episode::new(&task, p.clone(), c, w.clone(), 11, true).unwrap();
        let sp = a.flight().setpoint();
        for k in 0..3 {
            a.step(sp[0] + 0.1 * k as f64, sp[2] - 0.1).unwrap();
        }
        let bytes = EnvState {
            task: task.name.clone(),
            episode: Some(a.snapshot()),
            seeds: Some(EpisodeSeeds::after(11)),
            trace_ticks: 0,
        }
        .to_bytes();
        let restored = EnvState::from_bytes(&bytes).unwrap();
        let mut b = Episode::new(&task, p, c, w, 12, true).unwrap();
        assert_ne!(b.observation(), a.observation());
        b.restore(restored.episode.as_ref().unwrap()).unwrap();
        assert_eq!(b.observation(), a.observation());
        for k in 0..3 {
            let x = sp[0] - 0.2 * k as f64;
            let (da, db) = (a.step(x, sp[2]).unwrap(), b.step(x, sp[2]).unwrap());
            assert_eq!(da, db);
            assert_eq!(a.observation(), b.observation());
        }
    }

    #[test]
    fn bytes_that_are_not_a_state_are_refused() {
        assert!(
            EnvState::from_bytes(b"nonsense")
                .unwrap_err()
                .contains("not an AOSoar")
        );
        let mut bytes = EnvState {
            task: "default".into(),
            episode: None,
            seeds: None,
            trace_ticks: 0,
        }
        .to_bytes();
        bytes[MAGIC.len()] = 9;
        assert!(
            EnvState::from_bytes(&bytes)
                .unwrap_err()
                .contains("layout 9")
        );
    }
}
