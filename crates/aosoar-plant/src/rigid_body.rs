//! 6-DOF rigid-body state and its equations of motion (Stevens, Lewis & Johnson, "Aircraft Control
//! and Simulation", 3rd ed., eqs. 1.7-18 to 1.7-21, flat non-rotating Earth).
//!
//! Position and velocity are kept in the tunnel frame (x upstream, y left, z up). The attitude is
//! the quaternion from the body frame (FRD) to the local north-east-down frame n, whose axes are
//! (x, -y, -z) of the tunnel: yaw 0 points the nose upstream, into the wind.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Tunnel <-> local NED: flip y and z (its own inverse).
#[inline]
pub fn tunnel_to_ned(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// Local NED -> tunnel (the same flip).
#[inline]
pub fn ned_to_tunnel(v: &Vector3<f64>) -> Vector3<f64> {
    tunnel_to_ned(v)
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigidBodyState {
    /// Centre of gravity, tunnel frame, m.
    pub position_t: Vector3<f64>,
    /// Velocity over ground, tunnel frame, m/s.
    pub velocity_t: Vector3<f64>,
    /// Body FRD -> local NED.
    pub attitude_nb: UnitQuaternion<f64>,
    /// Body rates, rad/s (FRD).
    pub omega_b: Vector3<f64>,
}

/// Time derivative of the state (the quaternion's as a raw 4-vector).
#[derive(Debug, Clone, Copy)]
pub struct StateDerivative {
    pub velocity_t: Vector3<f64>,
    pub acceleration_t: Vector3<f64>,
    pub attitude_rate: Quaternion<f64>,
    pub omega_dot_b: Vector3<f64>,
}

impl RigidBodyState {
    /// Matrix taking body vectors to tunnel-frame vectors.
    pub fn rotation_tb(&self) -> Matrix3<f64> {
        let r_nb = self.attitude_nb.to_rotation_matrix().into_inner();
        // T * R_nb with T = diag(1, -1, -1): flip rows 1 and 2.
        let mut m = r_nb;
        for j in 0..3 {
            m[(1, j)] = -m[(1, j)];
            m[(2, j)] = -m[(2, j)];
        }
        m
    }

    /// Roll, pitch, yaw (rad) of the body relative to the local NED frame.
    pub fn euler(&self) -> (f64, f64, f64) {
        self.attitude_nb.euler_angles()
    }

    /// `self + h * d`, with the quaternion renormalised.
    pub fn advanced(&self, d: &StateDerivative, h: f64) -> Self {
        let q = self.attitude_nb.into_inner() + d.attitude_rate * h;
        Self {
            position_t: self.position_t + d.velocity_t * h,
            velocity_t: self.velocity_t + d.acceleration_t * h,
            attitude_nb: UnitQuaternion::from_quaternion(q),
            omega_b: self.omega_b + d.omega_dot_b * h,
        }
    }

    pub fn is_finite(&self) -> bool {
        self.position_t.iter().all(|v| v.is_finite())
            && self.velocity_t.iter().all(|v| v.is_finite())
            && self.attitude_nb.coords.iter().all(|v| v.is_finite())
            && self.omega_b.iter().all(|v| v.is_finite())
    }
}

/// Mass and inertia of the body.
#[derive(Debug, Clone, Copy)]
pub struct MassModel {
    pub mass_kg: f64,
    /// Symmetric about the body's x-z plane (Ixy = Iyz = 0), as `new` builds it: `derivative`
    /// relies on it.
    pub inertia: Matrix3<f64>,
    pub inertia_inv: Matrix3<f64>,
    pub gravity_mps2: f64,
}

impl MassModel {
    pub fn new(mass_kg: f64, ixx: f64, iyy: f64, izz: f64, ixz: f64, gravity_mps2: f64) -> Self {
        let inertia = Matrix3::new(ixx, 0.0, -ixz, 0.0, iyy, 0.0, -ixz, 0.0, izz);
        let inertia_inv = inertia
            .try_inverse()
            .expect("validated inertia is positive definite");
        Self {
            mass_kg,
            inertia,
            inertia_inv,
            gravity_mps2,
        }
    }

    /// Newton-Euler for a body force and moment (body frame).
    pub fn derivative(
        &self,
        s: &RigidBodyState,
        force_b: &Vector3<f64>,
        moment_b: &Vector3<f64>,
    ) -> StateDerivative {
        let accel_n = s.attitude_nb * (force_b / self.mass_kg);
        let mut acceleration_t = ned_to_tunnel(&accel_n);
        acceleration_t.z -= self.gravity_mps2;
        let w = s.omega_b;
        let i_w = mul_symmetric_in_xz(&self.inertia, &w);
        let omega_dot_b = mul_symmetric_in_xz(&self.inertia_inv, &(moment_b - w.cross(&i_w)));
        let attitude_rate = quaternion_rate(s.attitude_nb.quaternion(), &w);
        StateDerivative {
            velocity_t: s.velocity_t,
            acceleration_t,
            attitude_rate,
            omega_dot_b,
        }
    }
}

/// `m * v` for a matrix symmetric about the body's x-z plane (the aircraft's plane of symmetry):
/// its xy and yz entries are zero (`MassModel::new`'s inertia, and so its inverse, exactly), and
/// the product skips those terms, each exactly zero.
#[inline]
fn mul_symmetric_in_xz(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    debug_assert!(
        m[(0, 1)] == 0.0 && m[(1, 0)] == 0.0 && m[(1, 2)] == 0.0 && m[(2, 1)] == 0.0,
        "inertia symmetric about the x-z plane"
    );
    Vector3::new(
        m[(0, 0)] * v.x + m[(0, 2)] * v.z,
        m[(1, 1)] * v.y,
        m[(2, 0)] * v.x + m[(2, 2)] * v.z,
    )
}

/// dq/dt = q (0, w) / 2, the Hamilton product written out for the pure quaternion (its scalar
/// part's terms are exactly zero); the factor 1/2 goes on w first, exact in binary.
#[inline]
fn quaternion_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    let (a, b, c) = (0.5 * w.x, 0.5 * w.y, 0.5 * w.z);
    let (qw, qx, qy, qz) = (q.w, q.i, q.j, q.k);
    Quaternion::new(
        -qx * a - qy * b - qz * c,
        qw * a + qy * c - qz * b,
        qw * b + qz * a - qx * c,
        qw * c + qx * b - qy * a,
    )
}

/// One classical fourth-order Runge-Kutta step of `f` (Butcher 1/6, 1/3, 1/3, 1/6).
pub fn rk4_step<F>(s: &RigidBodyState, h: f64, mut f: F) -> RigidBodyState
where
    F: FnMut(&RigidBodyState) -> StateDerivative,
{
    let k1 = f(s);
    let k2 = f(&s.advanced(&k1, 0.5 * h));
    let k3 = f(&s.advanced(&k2, 0.5 * h));
    let k4 = f(&s.advanced(&k3, h));
    let q = s.attitude_nb.into_inner()
        + (k1.attitude_rate + k2.attitude_rate * 2.0 + k3.attitude_rate * 2.0 + k4.attitude_rate)
            * (h / 6.0);
    RigidBodyState {
        position_t: s.position_t
            + (k1.velocity_t + 2.0 * k2.velocity_t + 2.0 * k3.velocity_t + k4.velocity_t)
                * (h / 6.0),
        velocity_t: s.velocity_t
            + (k1.acceleration_t
                + 2.0 * k2.acceleration_t
                + 2.0 * k3.acceleration_t
                + k4.acceleration_t)
                * (h / 6.0),
        attitude_nb: UnitQuaternion::from_quaternion(q),
        omega_b: s.omega_b
            + (k1.omega_dot_b + 2.0 * k2.omega_dot_b + 2.0 * k3.omega_dot_b + k4.omega_dot_b)
                * (h / 6.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> MassModel {
        MassModel::new(0.716, 0.05, 0.04, 0.049, 0.0, 9.81)
    }

    fn rest() -> RigidBodyState {
        RigidBodyState {
            position_t: Vector3::zeros(),
            velocity_t: Vector3::zeros(),
            attitude_nb: UnitQuaternion::identity(),
            omega_b: Vector3::zeros(),
        }
    }

    #[test]
    fn level_body_has_nose_upstream_and_belly_down() {
        let r = rest().rotation_tb();
        assert!((r * Vector3::x() - Vector3::x()).norm() < 1e-15);
        assert!(
            (r * Vector3::z() + Vector3::z()).norm() < 1e-15,
            "body z (down) is -z tunnel"
        );
        assert!(
            (r * Vector3::y() + Vector3::y()).norm() < 1e-15,
            "right wing is -y tunnel"
        );
    }

    #[test]
    fn inertia_and_its_inverse_keep_the_plane_of_symmetry() {
        let m = MassModel::new(0.716, 0.05, 0.04, 0.049, 0.003, 9.81);
        for a in [&m.inertia, &m.inertia_inv] {
            for (i, j) in [(0, 1), (1, 0), (1, 2), (2, 1)] {
                assert_eq!(a[(i, j)], 0.0);
            }
        }
        let v = Vector3::new(0.3, -1.2, 2.5);
        assert!((mul_symmetric_in_xz(&m.inertia_inv, &v) - m.inertia_inv * v).norm() < 1e-15);
    }

    #[test]
    fn quaternion_rate_is_half_the_hamilton_product() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        let w = Vector3::new(0.7, -0.4, 1.9);
        let full = q * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
        assert!((quaternion_rate(&q, &w).coords - full.coords).norm() < 1e-15);
    }

    #[test]
    fn free_fall_is_exact_to_rounding() {
        // Constant acceleration: RK4 integrates a quadratic exactly.
        let m = body();
        let mut s = rest();
        for _ in 0..500 {
            s = rk4_step(&s, 0.002, |x| {
                m.derivative(x, &Vector3::zeros(), &Vector3::zeros())
            });
        }
        assert!((s.position_t.z + 0.5 * 9.81).abs() < 1e-10);
        assert!((s.velocity_t.z + 9.81).abs() < 1e-10);
    }

    /// `ixz` is the product of inertia `+sum(m x z)` (Stevens & Lewis, Etkin, JSBSim), which
    /// enters the tensor with a minus sign: checked against a body made of point masses.
    #[test]
    fn the_product_of_inertia_is_the_sum_of_m_x_z() {
        let points = [
            (0.2, Vector3::new(0.3, 0.4, 0.05)),
            (0.2, Vector3::new(0.3, -0.4, 0.05)),
            (0.3, Vector3::new(-0.5, 0.0, -0.1)),
            (0.016, Vector3::new(0.4, 0.0, 0.02)),
        ];
        let tensor = points.iter().fold(Matrix3::zeros(), |acc, (m, r)| {
            acc + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * *m
        });
        let ixz: f64 = points.iter().map(|(m, r)| m * r.x * r.z).sum();
        assert!(ixz.abs() > 1e-3);
        let mass: f64 = points.iter().map(|(m, _)| m).sum();
        let model = MassModel::new(
            mass,
            tensor[(0, 0)],
            tensor[(1, 1)],
            tensor[(2, 2)],
            ixz,
            9.81,
        );
        assert!((model.inertia - tensor).norm() < 1e-15);
    }

    #[test]
    fn torque_free_spin_conserves_energy_and_momentum() {
        for ixz in [0.0, 0.004] {
            torque_free_spin_conserves(MassModel::new(0.716, 0.05, 0.04, 0.049, ixz, 9.81));
        }
    }

    fn torque_free_spin_conserves(m: MassModel) {
        let mut s = rest();
        s.omega_b = Vector3::new(3.0, 0.2, 1.0);
        let energy = |s: &RigidBodyState| 0.5 * s.omega_b.dot(&(m.inertia * s.omega_b));
        let momentum_n = |s: &RigidBodyState| s.attitude_nb * (m.inertia * s.omega_b);
        let (e0, h0) = (energy(&s), momentum_n(&s));
        let g0 = 9.81;
        let m0 = MassModel {
            gravity_mps2: 0.0,
            ..m
        };
        for _ in 0..5000 {
            s = rk4_step(&s, 0.002, |x| {
                m0.derivative(x, &Vector3::zeros(), &Vector3::zeros())
            });
        }
        assert!(g0 > 0.0);
        // RK4's local error is O(h^5): over 10 s at 2 ms the drift is far below 1e-6.
        assert!((energy(&s) - e0).abs() / e0 < 1e-6, "energy drift");
        assert!(
            (momentum_n(&s) - h0).norm() / h0.norm() < 1e-6,
            "momentum drift"
        );
    }
}
