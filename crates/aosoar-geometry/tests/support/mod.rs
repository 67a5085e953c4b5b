//! Fixtures shared by the unit tests, the property tests and the bench: the OJF geometry from
//! `configs/tunnel.toml`, a model of the aircraft's collider, attitudes and a typical trajectory.

#![allow(dead_code)]

use aosoar_config::TunnelGeometry;
use aosoar_geometry::BoxPart;
use rapier3d_f64::math::{Matrix, Rotation};

/// `configs/tunnel.toml`, as the simulator reads it.
pub fn ojf() -> TunnelGeometry {
    #[derive(serde::Deserialize)]
    struct File {
        geometry: TunnelGeometry,
    }
    let path = aosoar_config::config_dir().join("tunnel.toml");
    let file: File = aosoar_config::load_toml(&path).expect("configs/tunnel.toml");
    file.geometry
}

fn part(name: &str, center_m: [f64; 3], half_extents_m: [f64; 3]) -> BoxPart {
    BoxPart {
        name: name.to_string(),
        center_m,
        half_extents_m,
    }
}

/// The 1.1 m span model as four boxes (body frame FRD, m): wing (index 0), fuselage (1),
/// tailplane (2), fin (3). Its lowest point in level flight is the fuselage's belly, 0.05 m
/// below the CG.
pub fn aircraft() -> Vec<BoxPart> {
    vec![
        part("wing", [0.0, 0.0, -0.03], [0.082, 0.55, 0.012]),
        part("fuselage", [-0.05, 0.0, 0.0], [0.42, 0.04, 0.05]),
        part("tailplane", [-0.50, 0.0, -0.02], [0.06, 0.20, 0.006]),
        part("fin", [-0.50, 0.0, -0.10], [0.06, 0.006, 0.08]),
    ]
}

/// Level flight into the wind: body x upstream, body y (right wing) to -y, body z down.
pub const LEVEL: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];

/// Row-major matrix of a rotation.
pub fn to_rows(m: Matrix) -> [[f64; 3]; 3] {
    let c = m.to_cols_array_2d();
    [
        [c[0][0], c[1][0], c[2][0]],
        [c[0][1], c[1][1], c[2][1]],
        [c[0][2], c[1][2], c[2][2]],
    ]
}

/// The body→tunnel rotation for Euler angles (rad, z-y-x: yaw, then pitch, then roll) relative
/// to level flight into the wind: positive roll puts the right wing down, positive pitch the
/// nose up.
pub fn attitude(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    to_rows(attitude_matrix(roll, pitch, yaw))
}

pub fn attitude_matrix(roll: f64, pitch: f64, yaw: f64) -> Matrix {
    let level = Matrix::from_diagonal(rapier3d_f64::math::Vector::new(1.0, -1.0, -1.0));
    let body = Rotation::from_rotation_z(yaw)
        * Rotation::from_rotation_y(pitch)
        * Rotation::from_rotation_x(roll);
    level * Matrix::from_quat(body)
}

/// Apply a rotation matrix (row-major) to a body-frame vector.
pub fn rotate(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
    }
    out
}

/// The tunnel-frame corners of a part for a pose.
pub fn corners(part: &BoxPart, position: [f64; 3], r: &[[f64; 3]; 3]) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let b = [
                    part.center_m[0] + sx * part.half_extents_m[0],
                    part.center_m[1] + sy * part.half_extents_m[1],
                    part.center_m[2] + sz * part.half_extents_m[2],
                ];
                let t = rotate(r, b);
                out.push([position[0] + t[0], position[1] + t[1], position[2] + t[2]]);
            }
        }
    }
    out
}

/// A typical soaring trajectory at 500 Hz: the CG 0.3 m above the ramp's top edge, drifting a
/// few cm/s with small oscillations in height (±2 cm), roll and pitch (±3 deg) and yaw (±2 deg).
pub fn typical_trajectory(
    geometry: &TunnelGeometry,
    slope_deg: f64,
    ticks: usize,
) -> Vec<([f64; 3], [[f64; 3]; 3])> {
    let (x_top, z_top) = geometry.ramp_top_edge(slope_deg);
    let dt = 0.002;
    (0..ticks)
        .map(|k| {
            let t = k as f64 * dt;
            let deg = std::f64::consts::PI / 180.0;
            let position = [
                x_top + 0.05 * (0.2 * t).sin(),
                0.08 * (0.13 * t).sin(),
                z_top + 0.3 + 0.02 * (1.1 * t).sin(),
            ];
            let rotation = attitude(
                3.0 * deg * (1.7 * t).sin(),
                3.0 * deg * (1.3 * t + 0.5).sin(),
                2.0 * deg * (0.7 * t).sin(),
            );
            (position, rotation)
        })
        .collect()
}
