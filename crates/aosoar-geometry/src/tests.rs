//! Unit tests of the obstacles and of `World::check`, on the OJF geometry of
//! `configs/tunnel.toml` and the four-box model of `tests/support`.

use crate::support::{LEVEL, aircraft, attitude, corners, ojf};
use crate::{Obstacle, World};

fn world(slope_deg: f64) -> World {
    World::new(&ojf(), &aircraft(), slope_deg).expect("valid world")
}

#[test]
fn names() {
    let names: Vec<_> = Obstacle::ALL.iter().map(|o| o.name()).collect();
    assert_eq!(
        names,
        ["floor", "nozzle block", "ramp", "hall wall", "hall ceiling"]
    );
    assert_eq!(Obstacle::Ramp.to_string(), "ramp");
}

#[test]
fn world_is_clone_and_send() {
    fn assert_clone_send<T: Clone + Send>() {}
    assert_clone_send::<World>();
}

#[test]
fn level_aircraft_half_a_metre_above_the_top_edge_is_clear() {
    let g = ojf();
    let mut w = world(23.2);
    let (x, z) = g.ramp_top_edge(23.2);
    let p = [x, 0.0, z + 0.5];
    assert!(w.check(p, LEVEL).is_none());
    let (d, o) = w.clearance(p, LEVEL);
    // The belly is 0.05 m below the CG and lies flat over the edge.
    assert_eq!(o, Obstacle::Ramp);
    assert!((d - 0.45).abs() < 1e-6, "clearance {d}");
    let n = w.nearest(p, LEVEL).unwrap();
    assert_eq!(aircraft()[n.part].name, "fuselage");
}

#[test]
fn top_edge_matches_the_config() {
    let g = ojf();
    let mut w = world(0.0);
    for slope in [0.0, 10.0, 23.2, 30.0, 45.0] {
        w.set_slope(slope).unwrap();
        let (x, z) = w.ramp_top_edge();
        let (xe, ze) = g.ramp_top_edge(slope);
        assert!((x - xe).abs() < 1e-12 && (z - ze).abs() < 1e-12, "{slope}");

        // A 2 mm probe 0.1 m downstream of and above the edge sees the edge itself.
        let probe = [crate::BoxPart {
            name: "probe".into(),
            center_m: [0.0; 3],
            half_extents_m: [0.001; 3],
        }];
        let wp = World::new(&g, &probe, slope).unwrap();
        let (d, o) = wp.clearance([xe - 0.1, 0.3, ze + 0.1], LEVEL);
        assert_eq!(o, Obstacle::Ramp);
        assert!((d - 0.099f64.hypot(0.099)).abs() < 1e-6, "{slope}: {d}");
    }
}

/// The CG height that puts the lowest corner of `part` `depth` m below the ramp's upper surface
/// (measured vertically), at this x, y and attitude.
fn height_for_depth(slope_deg: f64, part: usize, x: f64, r: &[[f64; 3]; 3], depth: f64) -> f64 {
    let g = ojf();
    let tan = slope_deg.to_radians().tan();
    corners(&aircraft()[part], [x, 0.0, 0.0], r)
        .iter()
        .map(|c| (g.ramp_hinge_x_m - c[0]) * tan - c[2])
        .fold(f64::NEG_INFINITY, f64::max)
        - depth
}

#[test]
fn a_wingtip_dipping_into_the_plate_touches_the_ramp() {
    let slope = 23.2;
    let mut w = world(slope);
    // 40 deg of right bank: the right wingtip hangs 0.34 m below the CG, far below the belly.
    let r = attitude(40f64.to_radians(), 0.0, 0.0);
    let x = -1.2;
    let z = height_for_depth(slope, 0, x, &r, 0.01);
    let c = w
        .check([x, 0.0, z], r)
        .expect("the wingtip is 1 cm into the ramp");
    assert_eq!(c.obstacle.name(), "ramp");
    assert_eq!(aircraft()[c.part].name, "wing");
    // 1 cm vertically is 1 cm * cos(slope) normal to the plate.
    assert!(c.depth_m > 0.008 && c.depth_m < 0.0095, "{c:?}");
    // 2 cm higher it is clear by about 1 cm.
    let z_clear = height_for_depth(slope, 0, x, &r, -0.01);
    assert!(w.check([x, 0.0, z_clear], r).is_none());
    let (d, o) = w.clearance([x, 0.0, z_clear], r);
    assert_eq!(o, Obstacle::Ramp);
    assert!((d - 0.01 * slope.to_radians().cos()).abs() < 1e-3, "{d}");
}

#[test]
fn floor_below() {
    let g = ojf();
    let mut w = world(23.2);
    // Far downstream of the ramp, belly 2 cm into the floor.
    let c = w.check([-8.0, 0.0, g.floor_z() + 0.03], LEVEL).unwrap();
    assert_eq!(c.obstacle.name(), "floor");
    assert_eq!(aircraft()[c.part].name, "fuselage");
    assert!((c.depth_m - 0.02).abs() < 1e-6, "{c:?}");
    let (d, o) = w.clearance([-8.0, 0.0, g.floor_z() + 0.15], LEVEL);
    assert_eq!(o, Obstacle::Floor);
    assert!((d - 0.10).abs() < 1e-6);
}

#[test]
fn flying_into_the_nozzle_hits_the_nozzle_block() {
    let mut w = world(23.2);
    // Nose 0.37 m ahead of the CG: in the nozzle opening, past the exit plane.
    let c = w.check([-0.2, 0.0, 1.5], LEVEL).unwrap();
    assert_eq!(c.obstacle.name(), "nozzle block");
    assert!((c.depth_m - 0.17).abs() < 1e-6, "{c:?}");
    // Beside the opening, on the housing, too.
    let c = w.check([-0.2, 2.0, 2.5], LEVEL).unwrap();
    assert_eq!(c.obstacle, Obstacle::NozzleBlock);
    // Just in front of the exit plane it is clear.
    let (d, o) = w.clearance([-0.5, 0.0, 1.5], LEVEL);
    assert_eq!(o, Obstacle::NozzleBlock);
    assert!((d - 0.13).abs() < 1e-6, "{d}");
}

#[test]
fn hall_ceiling_and_walls() {
    let g = ojf();
    let mut w = world(23.2);
    let ceiling = g.floor_z() + g.hall_height_m;
    // The fin's tip is 0.18 m above the CG.
    let c = w.check([-6.0, 0.0, ceiling - 0.15], LEVEL).unwrap();
    assert_eq!(c.obstacle.name(), "hall ceiling");
    assert_eq!(aircraft()[c.part].name, "fin");
    let c = w
        .check([-6.0, 0.5 * g.hall_width_m - 0.5, 2.0], LEVEL)
        .unwrap();
    assert_eq!(c.obstacle.name(), "hall wall");
    assert_eq!(aircraft()[c.part].name, "wing");
    let c = w.check([-g.hall_length_m + 0.4, 0.0, 2.0], LEVEL).unwrap();
    assert_eq!(c.obstacle, Obstacle::HallWall);
    // The middle of the hall is far from everything.
    let (d, _) = w.clearance([-7.0, 0.0, 3.0], LEVEL);
    assert!(d > 2.0);
}

#[test]
fn the_ramp_follows_set_slope() {
    let mut w = world(22.0);
    // Over the middle of the plate, belly at z = 0.75: above the 22 deg surface (at most
    // 0.675 under the fuselage), below the 26 deg one (0.815).
    let p = [-1.2, 0.0, 0.80];
    assert!(w.check(p, LEVEL).is_none());
    let (d, o) = w.clearance(p, LEVEL);
    assert_eq!(o, Obstacle::Ramp);
    assert!(d > 0.05, "{d}");
    w.set_slope(26.0).unwrap();
    assert_eq!(w.slope_deg(), 26.0);
    let c = w.check(p, LEVEL).expect("the ramp rose into the aircraft");
    assert_eq!(c.obstacle, Obstacle::Ramp);
    w.set_slope(22.0).unwrap();
    assert!(w.check(p, LEVEL).is_none());
}

#[test]
fn set_slope_matches_a_fresh_world() {
    let g = ojf();
    let mut w = world(0.0);
    let poses = [
        ([-1.0, 0.3, 0.6], attitude(0.1, 0.2, -0.3)),
        ([-2.3, -0.5, 1.2], attitude(-0.4, 0.1, 0.2)),
        ([-0.4, 1.0, 0.3], LEVEL),
        ([-2.8, 0.0, 0.2], attitude(0.0, -0.3, 0.0)),
    ];
    for slope in [5.0, 45.0, 12.5, 23.2, 0.0, 33.0] {
        w.set_slope(slope).unwrap();
        let fresh = World::new(&g, &aircraft(), slope).unwrap();
        for (p, r) in poses {
            let (a, oa) = w.clearance(p, r);
            let (b, ob) = fresh.clearance(p, r);
            assert!((a - b).abs() < 1e-12 && oa == ob, "{slope} {p:?}: {a} {b}");
        }
    }
}

#[test]
fn the_space_under_the_ramp_is_closed() {
    let g = ojf();
    let w = world(23.2);
    let (x_top, _) = g.ramp_top_edge(23.2);
    // Under the plate, above the floor: inside the ramp's solid.
    let c = w.contact([x_top + 0.8, 0.0, -0.2], LEVEL).unwrap();
    assert_eq!(c.obstacle, Obstacle::Ramp);
    // Beside the ramp (|y| > width/2) the same height is free.
    let (d, _) = w.clearance([x_top + 0.8, 2.0, -0.2], LEVEL);
    assert!(d > 0.1);
    // Just downstream of the top edge, under it: the closed space's vertical face.
    let (d, o) = w.clearance([x_top - 0.6, 0.0, 0.0], LEVEL);
    assert_eq!(o, Obstacle::Ramp);
    assert!((d - (0.6 - 0.37)).abs() < 1e-3, "{d}");
}

#[test]
fn check_reuses_the_last_query_until_the_motion_could_close_it() {
    let g = ojf();
    let mut w = world(23.2);
    let (x, z) = g.ramp_top_edge(23.2);
    let p = [x, 0.0, z + 0.5];
    for _ in 0..100 {
        assert!(w.check(p, LEVEL).is_none());
    }
    assert_eq!(w.stats().exact_queries, 1);
    // Creeping down 1 mm a tick from 0.45 m clearance: about one re-query per halving.
    let mut zc = z + 0.5;
    let mut hit = None;
    for k in 0..1000 {
        zc -= 0.001;
        if let Some(c) = w.check([x, 0.0, zc], LEVEL) {
            hit = Some((k, c));
            break;
        }
    }
    let (k, c) = hit.expect("it reaches the edge");
    assert_eq!(c.obstacle, Obstacle::Ramp);
    // The belly reaches the edge after 450 steps (to within the touch tolerance).
    assert!((449..=450).contains(&k), "{k}");
    assert!(w.stats().exact_queries < 40, "{:?}", w.stats());
    // A tiny slope change is in the bound; a large one forces a query.
    w.reset_cache();
    let p = [x, 0.0, z + 0.5];
    assert!(w.check(p, LEVEL).is_none());
    let before = w.stats().exact_queries;
    w.set_slope(23.21).unwrap();
    assert!(w.check(p, LEVEL).is_none());
    assert_eq!(w.stats().exact_queries, before);
    // 6.8 deg moves the plate's far corner by 0.29 m: still within the 0.45 m clearance.
    w.set_slope(30.0).unwrap();
    assert!(w.check(p, LEVEL).is_none());
    assert_eq!(w.stats().exact_queries, before);
    // 16.8 deg moves it by 0.72 m: the clearance can no longer be trusted.
    w.set_slope(40.0).unwrap();
    let _ = w.check(p, LEVEL);
    assert_eq!(w.stats().exact_queries, before + 1);
}

#[test]
fn non_finite_pose_is_no_contact_and_drops_the_cache() {
    let mut w = world(23.2);
    assert!(w.check([-6.0, 0.0, 2.0], LEVEL).is_none());
    assert!(w.check([f64::NAN, 0.0, 2.0], LEVEL).is_none());
    let (d, _) = w.clearance([f64::NAN, 0.0, 2.0], LEVEL);
    assert!(d.is_nan());
    let before = w.stats().exact_queries;
    assert!(w.check([-6.0, 0.0, 2.0], LEVEL).is_none());
    assert_eq!(w.stats().exact_queries, before + 1);
}

#[test]
fn validation() {
    let g = ojf();
    let e = World::new(&g, &aircraft(), 45.5).err().unwrap();
    assert_eq!(e.key, "slope_deg");
    assert!(e.message.contains("[0, 45]"), "{e}");
    let e = World::new(&g, &[], 20.0).err().unwrap();
    assert_eq!(e.key, "parts");
    let mut parts = aircraft();
    parts[2].half_extents_m[1] = 0.0;
    let e = World::new(&g, &parts, 20.0).err().unwrap();
    assert_eq!(e.key, "parts[2].half_extents_m");
    let mut parts = aircraft();
    parts[1].center_m[0] = f64::INFINITY;
    assert_eq!(
        World::new(&g, &parts, 20.0).err().unwrap().key,
        "parts[1].center_m"
    );
    let mut bad = g.clone();
    bad.ramp_length_m = -1.0;
    assert_eq!(
        World::new(&bad, &aircraft(), 20.0).err().unwrap().key,
        "ramp_length_m"
    );
    let mut w = world(20.0);
    assert_eq!(w.set_slope(-1.0).unwrap_err().key, "slope_deg");
    assert_eq!(w.slope_deg(), 20.0);
}
