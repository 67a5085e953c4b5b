//! Property tests of the conservative advancement in `World::check`: along random smooth
//! trajectories (bounded random walks of position, attitude and ramp slope, drifting towards an
//! obstacle) the cached check reports exactly the contacts the uncached exact query finds, and
//! the exact clearance never drops faster than the motion bound the cache relies on.

mod support;

use aosoar_geometry::{Contact, World};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;
use rapier3d_f64::math::{Matrix, Rotation, Vector};
use support::{aircraft, ojf, to_rows};

#[derive(Clone, Debug)]
struct Step {
    dp: [f64; 3],
    dtheta: [f64; 3],
    dslope_deg: f64,
}

#[derive(Clone, Debug)]
struct Walk {
    /// Which obstacle the walk starts near (see `start`).
    region: usize,
    offset: [f64; 3],
    euler: [f64; 3],
    slope_deg: f64,
    /// Added to the position every step, m.
    drift: [f64; 3],
    /// Added to the slope every step, deg.
    slope_drift_deg: f64,
    /// Scales the translation (drift and steps): 0 lets only the attitude and the ramp move.
    move_scale: f64,
    /// Scales the rotation steps: 0 lets only the position and the ramp move.
    turn_scale: f64,
    steps: Vec<Step>,
}

fn vec3(limit: f64) -> impl Strategy<Value = [f64; 3]> {
    [-limit..limit, -limit..limit, -limit..limit]
}

fn walk(steps: usize) -> impl Strategy<Value = Walk> {
    let step = (
        vec3(0.003),
        vec3(0.01),
        prop_oneof![3 => Just(0.0), 1 => -0.2..0.2f64],
    )
        .prop_map(|(dp, dtheta, dslope_deg)| Step {
            dp,
            dtheta,
            dslope_deg,
        });
    (
        0..8usize,
        vec3(0.1),
        (-0.5..0.5f64, -0.3..0.3f64, -3.2..3.2f64),
        0.0..45.0f64,
        (vec3(0.002), prop_oneof![Just(0.0), -0.1..0.1f64]),
        (
            prop_oneof![Just(0.0), Just(0.1), Just(1.0)],
            prop_oneof![Just(0.0), Just(1.0), Just(3.0)],
        ),
        prop::collection::vec(step, steps),
    )
        .prop_map(
            |(region, offset, euler, slope_deg, (drift, slope_drift_deg), scales, steps)| Walk {
                region,
                offset,
                euler: [euler.0, euler.1, euler.2],
                slope_deg,
                drift,
                slope_drift_deg,
                move_scale: scales.0,
                turn_scale: scales.1,
                steps,
            },
        )
}

/// A CG position a little away from one of the obstacles.
fn start(region: usize, slope_deg: f64) -> [f64; 3] {
    let g = ojf();
    let (x_top, z_top) = g.ramp_top_edge(slope_deg);
    let floor = g.floor_z();
    let ceiling = floor + g.hall_height_m;
    let tan = slope_deg.to_radians().tan();
    match region {
        0 => [-1.2, 0.0, 1.2 * tan + 0.15],           // over the plate
        1 => [x_top, 0.0, z_top + 0.1],               // over the top edge
        2 => [-5.0, 0.0, floor + 0.2],                // over the floor
        3 => [-0.6, 0.0, 1.5],                        // at the nozzle exit
        4 => [-6.0, 0.0, ceiling - 0.3],              // under the ceiling
        5 => [-6.0, 0.5 * g.hall_width_m - 0.7, 2.0], // by a side wall
        6 => [-g.hall_length_m + 0.6, 0.0, 2.0],      // by the end wall
        _ => [x_top + 1.0, 0.5 * g.ramp_width_m + 0.6, -0.3], // beside the ramp, low
    }
}

#[derive(Clone, Copy)]
struct Sample {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    slope_deg: f64,
    clearance_m: f64,
}

struct Outcome {
    contacts: usize,
    calls: u64,
    exact_queries: u64,
}

fn frobenius(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            s += (a[i][j] - b[i][j]).powi(2);
        }
    }
    s.sqrt()
}

fn same(a: Option<Contact>, b: Option<Contact>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            a.obstacle == b.obstacle && a.part == b.part && (a.depth_m - b.depth_m).abs() < 1e-12
        }
        _ => false,
    }
}

fn run(w: &Walk) -> Result<Outcome, TestCaseError> {
    let g = ojf();
    let mut world = World::new(&g, &aircraft(), w.slope_deg).unwrap();
    let reach = world.aircraft_reach_m();
    let ramp_reach = g.ramp_length_m.hypot(g.ramp_thickness_m);
    let s = start(w.region, w.slope_deg);
    let mut p = Vector::new(s[0] + w.offset[0], s[1] + w.offset[1], s[2] + w.offset[2]);
    // Attitude relative to level flight into the wind, body frame.
    let mut q = Rotation::from_euler(
        rapier3d_f64::glamx::EulerRot::ZYX,
        w.euler[2],
        w.euler[1],
        w.euler[0],
    );
    let level = Matrix::from_diagonal(Vector::new(1.0, -1.0, -1.0));
    let mut slope = w.slope_deg;
    // The previous step's pose, slope and exact clearance.
    let mut previous: Option<Sample> = None;
    let mut contacts = 0;
    for step in &w.steps {
        p += w.move_scale * (Vector::from_array(w.drift) + Vector::from_array(step.dp));
        let turn = w.turn_scale * Vector::from_array(step.dtheta);
        q = (q * Rotation::from_scaled_axis(turn)).normalize();
        slope = (slope + w.slope_drift_deg + step.dslope_deg).clamp(0.0, 45.0);
        world.set_slope(slope).unwrap();
        let position = p.to_array();
        let rotation = to_rows(level * Matrix::from_quat(q));

        let exact = world.contact(position, rotation);
        let cached = world.check(position, rotation);
        prop_assert!(
            same(exact, cached),
            "check {cached:?} but exact {exact:?} at {position:?}"
        );
        contacts += usize::from(exact.is_some());

        // The premise of the cache: the clearance drops no faster than the motion bound.
        let (d, _) = world.clearance(position, rotation);
        if let Some(s0) = previous {
            let dp = (Vector::from_array(position) - Vector::from_array(s0.position)).length();
            let bound = dp
                + reach * frobenius(&rotation, &s0.rotation)
                + ramp_reach * (slope - s0.slope_deg).to_radians().abs();
            prop_assert!(
                d >= s0.clearance_m - bound - 1e-9,
                "clearance {} -> {d} dropped by more than the bound {bound}",
                s0.clearance_m
            );
        }
        previous = Some(Sample {
            position,
            rotation,
            slope_deg: slope,
            clearance_m: d,
        });
    }
    let stats = world.stats();
    Ok(Outcome {
        contacts,
        calls: stats.calls,
        exact_queries: stats.exact_queries,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn cached_check_never_misses_a_contact(w in walk(300)) {
        run(&w)?;
    }
}

/// The walks above are only a test if they hit things and if the cache skips queries: check
/// both on a fixed sample.
#[test]
fn walks_reach_obstacles_and_the_cache_skips_queries() {
    let mut runner = TestRunner::deterministic();
    let strategy = walk(300);
    let (mut with_contact, mut calls, mut exact) = (0, 0, 0);
    let cases = 48;
    for _ in 0..cases {
        let w = strategy.new_tree(&mut runner).unwrap().current();
        let o = run(&w).unwrap();
        with_contact += usize::from(o.contacts > 0);
        calls += o.calls;
        exact += o.exact_queries;
    }
    assert!(
        with_contact * 4 >= cases,
        "{with_contact} of {cases} walks touched something"
    );
    assert!(with_contact < cases, "every walk touched something");
    assert!(exact * 2 < calls, "{exact} exact queries in {calls} checks");
    println!("{with_contact}/{cases} walks touched; {exact} exact queries in {calls} checks");
}
