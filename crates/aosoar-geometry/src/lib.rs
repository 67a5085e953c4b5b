//! The static geometry of the Open Jet Facility (floor, nozzle block, ramp, hall walls and
//! ceiling) as rapier colliders, the aircraft's collider as a compound of boxes, and a cheap
//! per-tick contact check.
//!
//! Frames (see `aosoar_config`): the **tunnel frame** has its origin at the nozzle exit plane, on
//! the jet's centre line, at the height of the nozzle's lower lip; x upstream (into the nozzle),
//! z up, y = z × x (left). The **body frame** of the aircraft is FRD: x forward (nose), y right
//! wing, z down, with its origin at the centre of gravity. A pose is the CG position in the
//! tunnel frame (m) plus `rotation_tb`, the rotation matrix taking body-frame vectors to
//! tunnel-frame vectors, indexed `rotation_tb[row][column]` (so `v_t[i] = Σ_j R[i][j] v_b[j]`);
//! level flight into the wind is `diag(1, -1, -1)`.
//!
//! [`World::check`] is meant to be called every 2 ms tick. It does not step a physics pipeline:
//! it runs an exact rapier/parry distance query only when the aircraft (or the ramp) may have
//! moved far enough since the last query to close the clearance that query found (conservative
//! advancement), so most ticks cost a few nanoseconds.
//!
//! # The obstacles
//! - floor, ceiling and the hall's side and end walls: 1 m thick slabs whose inner faces are
//!   the hall's (`z = -lip_height_m`, `hall_height_m` above it, `y = ±hall_width_m/2`,
//!   `x = -hall_length_m`), reaching past the hall so that its corners are closed;
//! - nozzle block: the box `0 <= x <= nozzle_block_depth_m` across the hall's width and height.
//!   The nozzle opening counts as closed at the exit plane, so any part reaching x = 0 hits it;
//! - ramp: the plate (a box of ramp_length × ramp_width × ramp_thickness whose upper surface
//!   passes through the hinge line at `(ramp_hinge_x_m, z = 0)` and rises downstream at the
//!   slope) plus the closed space under it, as in the CFD: the prism between the hinge line,
//!   the top edge and the floor (it reaches 0.5 m into the floor slab so it never goes flat).
//!   [`World::set_slope`] turns the plate about the hinge line and rebuilds the prism;
//! - the aircraft: a parry compound of the caller's boxes ([`BoxPart`]), in the body frame.
//!
//! # Cost (2 shared cores, `cargo bench -p aosoar-geometry --bench geometry`)
//! `check` on a typical trajectory (CG 0.3 m above the top edge, a few cm/s, small
//! oscillations) costs about 7 ns a tick: one exact query in 30 000 ticks. The exact query
//! (`clearance`, or `check` after `reset_cache`) costs 6–10 µs, mostly parry's cuboid-cuboid
//! closest points between the aircraft's boxes and the ramp plate; `set_slope` about 5 µs.

mod world;

pub use world::{CheckStats, Nearest, World};

/// Distance (m) at or below which the aircraft counts as touching an obstacle. Exact contact is
/// meaningless in floating point; a micrometre is far below anything the simulation resolves.
pub const TOUCH_TOLERANCE_M: f64 = 1e-6;

/// Safety margin (m) of the conservative advancement in [`World::check`]: the cached clearance
/// is trusted only while the motion bound stays below it by this much. It covers the rounding of
/// the exact query (GJK converges to ~1e-10 m here) and [`TOUCH_TOLERANCE_M`].
pub const REQUERY_MARGIN_M: f64 = 1e-4;

/// One box of the aircraft's collider, in the body frame (FRD, origin at the CG), m.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxPart {
    /// What the box stands for ("wing", "fuselage", ...); only for messages.
    pub name: String,
    /// Centre of the box in the body frame (FRD), m.
    pub center_m: [f64; 3],
    /// Half the box's size along the body axes (x forward, y right, z down), m; each > 0.
    pub half_extents_m: [f64; 3],
}

/// The static (or, for the ramp, slowly rotating) things the aircraft can hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Obstacle {
    /// The hall floor, z = -lip_height_m.
    Floor,
    /// The nozzle housing: everything with x >= 0 (the nozzle opening counts as closed at the
    /// exit plane, so flying into the jet's source is a crash too).
    NozzleBlock,
    /// The ramp plate and the closed space under it down to the floor.
    Ramp,
    /// The hall's side walls (y = ±hall_width_m/2) and its downstream end wall
    /// (x = -hall_length_m).
    HallWall,
    /// The hall's ceiling, hall_height_m above the floor.
    HallCeiling,
}

impl Obstacle {
    /// Every obstacle, in the order of [`Obstacle::index`].
    pub const ALL: [Obstacle; 5] = [
        Obstacle::Floor,
        Obstacle::NozzleBlock,
        Obstacle::Ramp,
        Obstacle::HallWall,
        Obstacle::HallCeiling,
    ];

    /// Lower-case name for messages: "floor", "nozzle block", "ramp", "hall wall", "hall ceiling".
    pub fn name(&self) -> &'static str {
        match self {
            Obstacle::Floor => "floor",
            Obstacle::NozzleBlock => "nozzle block",
            Obstacle::Ramp => "ramp",
            Obstacle::HallWall => "hall wall",
            Obstacle::HallCeiling => "hall ceiling",
        }
    }

    /// Position in [`Obstacle::ALL`] (stored in the colliders' `user_data`).
    pub fn index(&self) -> usize {
        *self as usize
    }
}

impl std::fmt::Display for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The aircraft touches or penetrates an obstacle.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// What it touches.
    pub obstacle: Obstacle,
    /// Index into the aircraft's parts (the slice given to [`World::new`]) of the part that
    /// touches; the deepest one when several do.
    pub part: usize,
    /// Penetration depth, m (>= 0; 0 when the part only touches the surface).
    pub depth_m: f64,
}

// The fixtures live with the integration tests and the bench; this lets them name the crate.
#[cfg(test)]
extern crate self as aosoar_geometry;
#[cfg(test)]
#[path = "../tests/support/mod.rs"]
mod support;
#[cfg(test)]
mod tests;
