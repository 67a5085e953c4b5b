//! The outer loop's WLS problem as the benchmarks pose it, shared by `benches/wls.rs` and
//! `examples/wls_count.rs` (included there by path).

/// Full-scale thrust command, 100 %.
pub const THRUST_MAX_CMD: f64 = 9600.0;
/// Full-thrust specific force, m/s^2 (estimate: ~10 N on 0.716 kg).
pub const THRUST_MAX_ACCEL: f64 = 14.0;

/// Outer-loop problem at an attitude and thrust: `G` is the Jacobian of the NED acceleration of
/// thrust along body -z, `a = -(T/m) R(phi, theta, psi) e_z`, against roll, pitch and thrust
/// command; the bounds are the increments to the attitude and thrust limits.
pub struct Outer {
    pub g: [f64; 9],
    pub u_min: [f64; 3],
    pub u_max: [f64; 3],
    pub u_pref: [f64; 3],
}

pub fn outer(phi: f64, theta: f64, psi: f64, thrust_cmd: f64) -> Outer {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (ss, cs) = psi.sin_cos();
    let k = THRUST_MAX_ACCEL / THRUST_MAX_CMD;
    let t = k * thrust_cmd;
    #[rustfmt::skip]
    let g = [
        -t * (-sp * st * cs + cp * ss), -t * cp * ct * cs, -k * (cp * st * cs + sp * ss),
        -t * (-sp * st * ss - cp * cs), -t * cp * ct * ss, -k * (cp * st * ss - sp * cs),
        t * sp * ct,                    t * cp * st,       -k * cp * ct,
    ];
    let max_bank = 0.78;
    let (pitch_min, pitch_max) = (-1.2, 0.4);
    Outer {
        g,
        u_min: [-max_bank - phi, pitch_min - theta, -thrust_cmd],
        u_max: [
            max_bank - phi,
            pitch_max - theta,
            THRUST_MAX_CMD - thrust_cmd,
        ],
        // Roll and pitch back to zero, thrust to (just below) zero.
        u_pref: [-phi, -theta, -thrust_cmd - 1.0],
    }
}

/// The published Paparazzi test case of `wls_alloc` (4 objectives, 6 inputs; in the reference
/// file): `G`, the increments' bounds around the current command, `v`, `Wv`, `Wu`.
pub struct Published {
    pub g: [f64; 24],
    pub du_min: [f64; 6],
    pub du_max: [f64; 6],
    pub v: [f64; 4],
    pub wv: [f64; 4],
    pub wu: [f64; 6],
}

pub fn published() -> Published {
    let u_c = [4614.0, 4210.0, 4210.0, 4614.0, 4210.0, 4210.0];
    #[rustfmt::skip]
    let g = [
        0.0, -0.015, 0.015, 0.0, -0.015, 0.015,
        0.015, -0.01, -0.01, 0.015, -0.01, -0.01,
        0.103, 0.103, 0.103, -0.103, -0.103, -0.103,
        -0.0009, -0.0009, -0.0009, -0.0009, -0.0009, -0.0009,
    ];
    Published {
        g,
        du_min: u_c.map(|x| -x),
        du_max: u_c.map(|x| 9600.0 - x),
        v: [240.0, -240.5658, 600.0, 1.8532],
        wv: [100.0, 100.0, 1.0, 10.0],
        wu: [1.0; 6],
    }
}
