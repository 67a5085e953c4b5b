//! [`World`]: the obstacles as standalone rapier colliders in a broad-phase BVH, queried through
//! rapier's `QueryPipeline` (never stepped), and the conservative-advancement cache of
//! [`World::check`].

use crate::{BoxPart, Contact, Obstacle, REQUERY_MARGIN_M, TOUCH_TOLERANCE_M};
use aosoar_config::{ConfigError, SLOPE_RANGE_DEG, TunnelGeometry, check_positive, check_range};
use rapier3d_f64::math::{Matrix, Pose, Rotation, Vector};
use rapier3d_f64::parry::query::{DefaultQueryDispatcher, QueryDispatcher};
use rapier3d_f64::parry::shape::{CompositeShapeRef, SharedShape};
use rapier3d_f64::prelude::{
    BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet, IntegrationParameters,
    QueryFilter, QueryPipeline, RigidBodySet,
};

/// Thickness (m) of the slabs standing for the floor, the walls and the ceiling. Only their inner
/// faces matter; a slab only has to be thicker than any part can get through it in one tick.
const SLAB_M: f64 = 1.0;

/// How far below the floor (m) the ramp's closed underside reaches. It overlaps the floor slab so
/// that the solid never degenerates (a 0 deg ramp over a floor at the lip's height would be flat).
const RAMP_BURY_M: f64 = 0.5;

/// Largest accepted aircraft part offset or half extent (m): a 1.1 m model is well inside.
const MAX_PART_M: f64 = 10.0;

/// The obstacles and the aircraft's collider, with the cache of [`World::check`].
///
/// All lengths are metres, all positions are in the tunnel frame (see the crate docs) unless a
/// name says body frame. `Clone` copies the cache too; a clone is independent.
#[derive(Clone)]
pub struct World {
    geometry: TunnelGeometry,
    slope_deg: f64,
    slope_rad: f64,
    /// Standalone (parent-less) colliders: they count as fixed and no rigid body is needed.
    colliders: ColliderSet,
    /// Empty; the query pipeline wants a body set to resolve collider parents.
    bodies: RigidBodySet,
    /// Holds the BVH over `colliders` that the query pipeline walks. It is refreshed by
    /// `BroadPhaseBvh::update` whenever the ramp moves, never by a physics step.
    broad_phase: BroadPhaseBvh,
    params: IntegrationParameters,
    ramp_plate: ColliderHandle,
    ramp_fill: ColliderHandle,
    /// The aircraft as one parry `Compound` of cuboids, in the body frame.
    aircraft: SharedShape,
    /// The same parts one by one (body-frame pose, cuboid), indexed like the caller's slice.
    parts: Vec<(Pose, SharedShape)>,
    /// Distance from the CG to the farthest box corner, m.
    reach_m: f64,
    /// Distance from the hinge line to the farthest point of the ramp that rotates about it, m.
    ramp_reach_m: f64,
    cache: Cache,
    stats: CheckStats,
}

/// The last exact query of [`World::check`]: where the aircraft and the ramp were, and how far
/// the aircraft may move from there before that query can no longer rule out a contact.
#[derive(Clone, Copy, Debug)]
struct Cache {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    slope_rad: f64,
    clearance_m: f64,
    /// `clearance_m` less [`REQUERY_MARGIN_M`] and less what the ramp may have moved since
    /// (kept up to date by `set_slope`, so `check` need not look at the slope); `-inf` when
    /// there is no usable query.
    trust_m: f64,
}

impl Cache {
    const EMPTY: Cache = Cache {
        position: [0.0; 3],
        rotation: [[0.0; 3]; 3],
        slope_rad: 0.0,
        clearance_m: 0.0,
        trust_m: f64::NEG_INFINITY,
    };
}

/// How often [`World::check`] had to run the exact query.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckStats {
    /// Calls to `check`.
    pub calls: u64,
    /// Calls that ran the exact rapier/parry query.
    pub exact_queries: u64,
}

/// The nearest obstacle found by the exact query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nearest {
    /// Distance between the aircraft and the obstacle, m (0 when they touch or overlap).
    pub distance_m: f64,
    /// The obstacle.
    pub obstacle: Obstacle,
    /// Index of the aircraft part closest to it.
    pub part: usize,
}

impl World {
    /// Build the obstacles from `geometry`, the aircraft's collider from `aircraft` (boxes in the
    /// body frame, FRD, m) and put the ramp at `slope_deg` (degrees, within
    /// [`aosoar_config::SLOPE_RANGE_DEG`]).
    ///
    /// Errors name the offending key: a `TunnelGeometry` key, `slope_deg`, `parts` (empty) or
    /// `parts[i].center_m` / `parts[i].half_extents_m` (not finite, or an extent not > 0).
    pub fn new(
        geometry: &TunnelGeometry,
        aircraft: &[BoxPart],
        slope_deg: f64,
    ) -> Result<Self, ConfigError> {
        geometry.validate()?;
        check_slope(slope_deg)?;
        let (parts, reach_m) = aircraft_parts(aircraft)?;
        let slope_rad = slope_deg.to_radians();

        let mut colliders = ColliderSet::new();
        for (obstacle, min, max) in static_slabs(geometry) {
            colliders.insert(slab_collider(obstacle, min, max));
        }
        let ramp_plate = colliders.insert(
            ColliderBuilder::new(ramp_plate_shape(geometry))
                .position(ramp_plate_pose(geometry, slope_rad))
                .user_data(Obstacle::Ramp.index() as u128),
        );
        let ramp_fill = colliders.insert(
            ColliderBuilder::new(ramp_fill_shape(geometry, slope_rad)?)
                .user_data(Obstacle::Ramp.index() as u128),
        );
        // Every collider is new: the broad phase must insert them all.
        let new_colliders: Vec<ColliderHandle> = colliders.take_modified().to_vec();

        let mut world = World {
            geometry: geometry.clone(),
            slope_deg,
            slope_rad,
            colliders,
            bodies: RigidBodySet::new(),
            broad_phase: BroadPhaseBvh::new(),
            params: IntegrationParameters::default(),
            ramp_plate,
            ramp_fill,
            aircraft: SharedShape::compound(parts.clone()),
            parts,
            reach_m,
            // The plate's far corners are the points farthest from the hinge line; the closed
            // space under the plate has its vertices within the plate's length of it.
            ramp_reach_m: geometry.ramp_length_m.hypot(geometry.ramp_thickness_m),
            cache: Cache::EMPTY,
            stats: CheckStats::default(),
        };
        world.refresh_broad_phase(&new_colliders);
        Ok(world)
    }

    /// Rotate the ramp about its hinge line to `slope_deg` (degrees, within
    /// [`aosoar_config::SLOPE_RANGE_DEG`]). Costs a convex hull and a BVH update (a few
    /// microseconds) when the slope changes, nothing when it is the same. The cache of
    /// [`World::check`] stays valid: the ramp's motion enters its bound.
    pub fn set_slope(&mut self, slope_deg: f64) -> Result<(), ConfigError> {
        check_slope(slope_deg)?;
        if slope_deg == self.slope_deg {
            return Ok(());
        }
        let slope_rad = slope_deg.to_radians();
        let fill = ramp_fill_shape(&self.geometry, slope_rad)?;
        let pose = ramp_plate_pose(&self.geometry, slope_rad);
        if let Some(plate) = self.colliders.get_mut(self.ramp_plate) {
            plate.set_position(pose);
        }
        if let Some(collider) = self.colliders.get_mut(self.ramp_fill) {
            collider.set_shape(fill);
        }
        self.refresh_broad_phase(&[self.ramp_plate, self.ramp_fill]);
        self.slope_deg = slope_deg;
        self.slope_rad = slope_rad;
        // Every point of the ramp is within ramp_reach * |Δslope| of where it was at the cached
        // query (the plate turns rigidly about the hinge line; the closed space under it is
        // convex, with vertices that move no more than the plate's far corners).
        let c = &mut self.cache;
        if c.trust_m > f64::NEG_INFINITY {
            c.trust_m = c.clearance_m
                - REQUERY_MARGIN_M
                - self.ramp_reach_m * (slope_rad - c.slope_rad).abs();
        }
        Ok(())
    }

    /// The ramp's slope, degrees.
    pub fn slope_deg(&self) -> f64 {
        self.slope_deg
    }

    /// The geometry the world was built from.
    pub fn geometry(&self) -> &TunnelGeometry {
        &self.geometry
    }

    /// Distance from the CG to the farthest corner of the aircraft's boxes, m.
    pub fn aircraft_reach_m(&self) -> f64 {
        self.reach_m
    }

    /// `(x, z)` of the ramp's top edge (tunnel frame, m), read back from the plate's collider.
    pub fn ramp_top_edge(&self) -> (f64, f64) {
        let g = &self.geometry;
        let plate = &self.colliders[self.ramp_plate];
        // The plate's local +x points from the top edge towards the hinge, local +z is the
        // upper surface's normal.
        let corner = plate.position().transform_point(Vector::new(
            -0.5 * g.ramp_length_m,
            0.0,
            0.5 * g.ramp_thickness_m,
        ));
        (corner.x, corner.z)
    }

    /// Called every 2 ms tick with the aircraft's pose (CG `position` in the tunnel frame, m;
    /// `rotation_tb` body→tunnel, row-major): `Some(contact)` when any part touches (within
    /// [`crate::TOUCH_TOLERANCE_M`]) or penetrates an obstacle.
    ///
    /// It runs the exact query only when the motion since the last exact query — of any
    /// aircraft point, bounded by `|Δposition| + reach · ‖ΔR‖_F`, plus the ramp's, bounded by
    /// its reach · |Δslope| — may have closed the clearance found then (less
    /// [`crate::REQUERY_MARGIN_M`]). It therefore reports exactly what [`World::contact`]
    /// would. A non-finite pose returns `None` (there is nothing to locate) and drops the cache.
    #[inline]
    pub fn check(&mut self, position: [f64; 3], rotation_tb: [[f64; 3]; 3]) -> Option<Contact> {
        self.stats.calls += 1;
        // Written so that a NaN bound (a non-finite pose) falls through to the exact query.
        if self.motion_bound(&position, &rotation_tb) < self.cache.trust_m {
            return None;
        }
        self.check_exact(position, rotation_tb)
    }

    /// The slow path of [`World::check`], kept out of line so that the fast path inlines small.
    #[inline(never)]
    fn check_exact(&mut self, position: [f64; 3], rotation_tb: [[f64; 3]; 3]) -> Option<Contact> {
        self.stats.exact_queries += 1;
        self.cache = Cache::EMPTY;
        let pose = to_pose(&position, &rotation_tb)?;
        let nearest = self.nearest_at(&pose)?;
        if nearest.distance_m > TOUCH_TOLERANCE_M {
            self.cache = Cache {
                position,
                rotation: rotation_tb,
                slope_rad: self.slope_rad,
                clearance_m: nearest.distance_m,
                trust_m: nearest.distance_m - REQUERY_MARGIN_M,
            };
            None
        } else {
            Some(self.contact_details(&pose, &nearest))
        }
    }

    /// The clearance (m) between the aircraft at this pose and the nearest obstacle, with that
    /// obstacle: the exact rapier/parry distance query, no caching. 0 when touching or
    /// overlapping; `(f64::NAN, Obstacle::Floor)` for a non-finite pose.
    pub fn clearance(&self, position: [f64; 3], rotation_tb: [[f64; 3]; 3]) -> (f64, Obstacle) {
        match self.nearest(position, rotation_tb) {
            Some(n) => (n.distance_m, n.obstacle),
            None => (f64::NAN, Obstacle::Floor),
        }
    }

    /// Like [`World::clearance`], also naming the aircraft part nearest to the obstacle.
    /// `None` for a non-finite pose.
    pub fn nearest(&self, position: [f64; 3], rotation_tb: [[f64; 3]; 3]) -> Option<Nearest> {
        self.nearest_at(&to_pose(&position, &rotation_tb)?)
    }

    /// The uncached contact test: what [`World::check`] reports, computed from scratch.
    pub fn contact(&self, position: [f64; 3], rotation_tb: [[f64; 3]; 3]) -> Option<Contact> {
        let pose = to_pose(&position, &rotation_tb)?;
        let nearest = self.nearest_at(&pose)?;
        (nearest.distance_m <= TOUCH_TOLERANCE_M).then(|| self.contact_details(&pose, &nearest))
    }

    /// Forget the last exact query: the next [`World::check`] runs one. Never needed for
    /// correctness (a jump of the aircraft or of the ramp shows in the motion bound); meant for
    /// a new flight, so that its first tick starts from a fresh query.
    pub fn reset_cache(&mut self) {
        self.cache = Cache::EMPTY;
    }

    /// How many of the calls to [`World::check`] ran the exact query.
    pub fn stats(&self) -> CheckStats {
        self.stats
    }

    /// An upper bound on how far any point of the aircraft can have moved since the cached
    /// query (the ramp's motion is in `Cache::trust_m`). Any aircraft point is `p + R·b`: its
    /// displacement is `Δp + ΔR·b`, and `|ΔR·b| <= ‖ΔR‖₂·|b| <= ‖ΔR‖_F·reach`. The Frobenius
    /// norm avoids an acos (ill-conditioned at small angles) and holds for any matrix,
    /// orthonormal or not; for a rotation by θ it is 2√2·sin(θ/2) <= √2·θ, a little looser than
    /// the angle itself.
    #[inline]
    fn motion_bound(&self, position: &[f64; 3], rotation: &[[f64; 3]; 3]) -> f64 {
        let c = &self.cache;
        let mut dp2 = 0.0;
        for (a, b) in position.iter().zip(&c.position) {
            dp2 += (a - b) * (a - b);
        }
        let mut dr2 = 0.0;
        for (a, b) in rotation
            .as_flattened()
            .iter()
            .zip(c.rotation.as_flattened())
        {
            dr2 += (a - b) * (a - b);
        }
        dp2.sqrt() + self.reach_m * dr2.sqrt()
    }

    fn query_pipeline(&self) -> QueryPipeline<'_> {
        self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        )
    }

    /// The exact query: the query pipeline, seen as a composite shape over all colliders, walks
    /// its BVH best-first for the collider nearest to the aircraft's compound.
    fn nearest_at(&self, pose: &Pose) -> Option<Nearest> {
        let pipeline = self.query_pipeline();
        let (leaf, distance) = CompositeShapeRef(&pipeline).distance_to_shape(
            &DefaultQueryDispatcher,
            pose,
            &*self.aircraft,
        )?;
        Some(Nearest {
            distance_m: distance.distance,
            obstacle: self.obstacle_of_leaf(leaf)?,
            // The aircraft is the second shape; its sub-shape id is the part's index.
            part: distance.subshape2 as usize,
        })
    }

    /// The deepest (part, obstacle) overlap at this pose; `nearest` when nothing overlaps (the
    /// aircraft only touches within the tolerance).
    fn contact_details(&self, pose: &Pose, nearest: &Nearest) -> Contact {
        let mut best = Contact {
            obstacle: nearest.obstacle,
            part: nearest.part,
            depth_m: 0.0,
        };
        let pipeline = self.query_pipeline();
        for (_, collider) in pipeline.intersect_shape(*pose, &*self.aircraft) {
            let Some(obstacle) = obstacle_of(collider.user_data) else {
                continue;
            };
            for (part, (part_pose, shape)) in self.parts.iter().enumerate() {
                let part_pose = *pose * *part_pose;
                let pos12 = part_pose.inv_mul(collider.position());
                if let Ok(Some(c)) =
                    DefaultQueryDispatcher.contact(&pos12, &**shape, collider.shape(), 0.0)
                {
                    let depth_m = (-c.dist).max(0.0);
                    if depth_m > best.depth_m {
                        best = Contact {
                            obstacle,
                            part,
                            depth_m,
                        };
                    }
                }
            }
        }
        best
    }

    fn obstacle_of_leaf(&self, leaf: u32) -> Option<Obstacle> {
        let (collider, _) = self.colliders.get_unknown_gen(leaf)?;
        obstacle_of(collider.user_data)
    }

    /// Bring the broad phase's BVH up to date with the given (new or moved) colliders.
    fn refresh_broad_phase(&mut self, changed: &[ColliderHandle]) {
        // The pair events would feed a narrow phase; there is none, only the BVH is wanted.
        let mut pair_events = Vec::new();
        self.broad_phase.update(
            &self.params,
            &self.colliders,
            &self.bodies,
            changed,
            &[],
            &mut pair_events,
        );
        // The collider set lists modified colliders for a physics pipeline to consume; with
        // none, drop the list (each collider enters it once, so this only tidies up).
        drop(self.colliders.take_modified());
    }
}

fn obstacle_of(user_data: u128) -> Option<Obstacle> {
    Obstacle::ALL.get(usize::try_from(user_data).ok()?).copied()
}

fn check_slope(slope_deg: f64) -> Result<(), ConfigError> {
    check_range("slope_deg", slope_deg, SLOPE_RANGE_DEG.0, SLOPE_RANGE_DEG.1)
}

/// The parts as (body-frame pose, cuboid), and the farthest corner's distance from the CG.
fn aircraft_parts(aircraft: &[BoxPart]) -> Result<(Vec<(Pose, SharedShape)>, f64), ConfigError> {
    if aircraft.is_empty() {
        return Err(ConfigError::new(
            "parts",
            "the aircraft needs at least one box part",
        ));
    }
    let mut parts = Vec::with_capacity(aircraft.len());
    let mut reach_m: f64 = 0.0;
    for (i, part) in aircraft.iter().enumerate() {
        for k in 0..3 {
            check_range(
                &format!("parts[{i}].center_m"),
                part.center_m[k],
                -MAX_PART_M,
                MAX_PART_M,
            )?;
            check_positive(
                &format!("parts[{i}].half_extents_m"),
                part.half_extents_m[k],
                MAX_PART_M,
            )?;
        }
        let [cx, cy, cz] = part.center_m;
        let [hx, hy, hz] = part.half_extents_m;
        // The farthest corner lies on the side of each axis the centre is offset to.
        reach_m = reach_m.max(Vector::new(cx.abs() + hx, cy.abs() + hy, cz.abs() + hz).length());
        parts.push((
            Pose::translation(cx, cy, cz),
            SharedShape::cuboid(hx, hy, hz),
        ));
    }
    Ok((parts, reach_m))
}

/// The floor, the walls, the ceiling and the nozzle block as (obstacle, min corner, max corner).
fn static_slabs(g: &TunnelGeometry) -> [(Obstacle, [f64; 3], [f64; 3]); 6] {
    let floor = g.floor_z();
    let ceiling = floor + g.hall_height_m;
    let x_end = -g.hall_length_m;
    let x_back = g.nozzle_block_depth_m;
    let w = 0.5 * g.hall_width_m;
    let t = SLAB_M;
    // The slabs reach a slab thickness past the hall on every side so the corners are closed.
    [
        (
            Obstacle::Floor,
            [x_end - t, -w - t, floor - t],
            [x_back + t, w + t, floor],
        ),
        (
            Obstacle::HallCeiling,
            [x_end - t, -w - t, ceiling],
            [x_back + t, w + t, ceiling + t],
        ),
        (
            Obstacle::HallWall,
            [x_end - t, w, floor - t],
            [x_back + t, w + t, ceiling + t],
        ),
        (
            Obstacle::HallWall,
            [x_end - t, -w - t, floor - t],
            [x_back + t, -w, ceiling + t],
        ),
        (
            Obstacle::HallWall,
            [x_end - t, -w - t, floor - t],
            [x_end, w + t, ceiling + t],
        ),
        // The nozzle opening counts as closed at the exit plane: entering the jet's source
        // ends a flight as surely as hitting the housing around it.
        (
            Obstacle::NozzleBlock,
            [0.0, -w, floor],
            [x_back, w, ceiling],
        ),
    ]
}

fn slab_collider(obstacle: Obstacle, min: [f64; 3], max: [f64; 3]) -> ColliderBuilder {
    let min = Vector::from_array(min);
    let max = Vector::from_array(max);
    let half = 0.5 * (max - min);
    ColliderBuilder::cuboid(half.x, half.y, half.z)
        .translation(0.5 * (max + min))
        .user_data(obstacle.index() as u128)
}

fn ramp_plate_shape(g: &TunnelGeometry) -> SharedShape {
    SharedShape::cuboid(
        0.5 * g.ramp_length_m,
        0.5 * g.ramp_width_m,
        0.5 * g.ramp_thickness_m,
    )
}

/// The plate's pose at `slope_rad`: a rotation about y by the slope (local +x then points from
/// the top edge to the hinge, local +z along the upper surface's normal), centred half a length
/// down the slope from the hinge and half a thickness below the upper surface.
fn ramp_plate_pose(g: &TunnelGeometry, slope_rad: f64) -> Pose {
    let (s, c) = slope_rad.sin_cos();
    let hinge = Vector::new(g.ramp_hinge_x_m, 0.0, 0.0);
    let up_slope = Vector::new(-c, 0.0, s);
    let normal = Vector::new(s, 0.0, c);
    let center = hinge + 0.5 * g.ramp_length_m * up_slope - 0.5 * g.ramp_thickness_m * normal;
    Pose::from_parts(center, Rotation::from_rotation_y(slope_rad))
}

/// The closed space under the plate (as in the CFD): the prism between the hinge line, the top
/// edge and (below the floor, overlapping its slab) the ground, across the ramp's width.
fn ramp_fill_shape(g: &TunnelGeometry, slope_rad: f64) -> Result<SharedShape, ConfigError> {
    let x_hinge = g.ramp_hinge_x_m;
    let (x_top, z_top) = g.ramp_top_edge(slope_rad.to_degrees());
    let z_bottom = g.floor_z() - RAMP_BURY_M;
    let w = 0.5 * g.ramp_width_m;
    let mut points = Vec::with_capacity(8);
    for y in [-w, w] {
        points.extend([
            Vector::new(x_hinge, y, 0.0),
            Vector::new(x_top, y, z_top),
            Vector::new(x_top, y, z_bottom),
            Vector::new(x_hinge, y, z_bottom),
        ]);
    }
    SharedShape::convex_hull(&points).ok_or_else(|| {
        ConfigError::new(
            "slope_deg",
            format!(
                "the ramp's solid cannot be built at {} deg",
                slope_rad.to_degrees()
            ),
        )
    })
}

/// The parry pose of a CG position and a row-major body→tunnel rotation matrix; `None` when
/// anything is not finite.
fn to_pose(position: &[f64; 3], rotation_tb: &[[f64; 3]; 3]) -> Option<Pose> {
    let finite = position.iter().all(|v| v.is_finite())
        && rotation_tb.iter().flatten().all(|v| v.is_finite());
    if !finite {
        return None;
    }
    debug_assert!(
        is_rotation(rotation_tb),
        "rotation_tb is not a rotation matrix: {rotation_tb:?}"
    );
    let r = rotation_tb;
    let m = Matrix::from_cols(
        Vector::new(r[0][0], r[1][0], r[2][0]),
        Vector::new(r[0][1], r[1][1], r[2][1]),
        Vector::new(r[0][2], r[1][2], r[2][2]),
    );
    Some(Pose::from_parts(
        Vector::from_array(*position),
        Rotation::from_mat3(&m).normalize(),
    ))
}

/// Orthonormal with determinant +1, to 1e-6.
fn is_rotation(r: &[[f64; 3]; 3]) -> bool {
    let rows = r.map(Vector::from_array);
    let mut ok = (rows[0].cross(rows[1]) - rows[2]).length() < 1e-6;
    for i in 0..3 {
        for j in 0..3 {
            let expected = if i == j { 1.0 } else { 0.0 };
            ok &= (rows[i].dot(rows[j]) - expected).abs() < 1e-6;
        }
    }
    ok
}
