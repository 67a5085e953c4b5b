//! A 2-D (x-z) wind field on a regular grid, at unit jet speed, with the velocity gradient and the
//! turbulence intensity stored per node so that run-time sampling is one bilinear lookup.

// Index loops mirror the equations' subscripts.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

// Per node, eight f32 lanes: u, w, du/dx, du/dz, dw/dx, dw/dz (unit jet speed; gradients 1/m),
// TI, and a pad.

#[derive(Debug, Clone)]
pub struct Field {
    pub x0: f64,
    pub z0: f64,
    pub dx: f64,
    pub dz: f64,
    pub nx: usize,
    pub nz: usize,
    /// Node (ix, iz) at `(iz * nx + ix)`, eight f32 lanes each (a bin is ~2.4 MB).
    pub(crate) data: Vec<[f32; 8]>,
    /// Height of the jet's upper edge (free streamline) at the grid's x nodes, m.
    pub(crate) edge_z: Vec<f64>,
    /// TI used outside the grid.
    pub(crate) ti_outside: f64,
    /// What the wind is outside the grid: None, still air (the built-in model's grid covers the
    /// hall); a gridded field falls back to the built-in model at its slope.
    pub(crate) fallback: Option<Arc<Field>>,
    /// Wall time of the solve and resampling, s (0 for gridded fields).
    pub solve_time_s: f64,
    inv_dx: f64,
    inv_dz: f64,
    fx_max: f64,
    fz_max: f64,
}

/// Result of a lookup: velocity (u, w), gradient [[du/dx, du/dz], [dw/dx, dw/dz]], TI.
#[derive(Debug, Clone, Copy, Default)]
pub struct Local {
    pub vel: [f64; 2],
    pub grad: [[f64; 2]; 2],
    pub ti: f64,
}

impl Local {
    #[inline]
    pub(crate) fn from_lanes(o: &[f32; 8]) -> Self {
        Local {
            vel: [o[0] as f64, o[1] as f64],
            grad: [[o[2] as f64, o[3] as f64], [o[4] as f64, o[5] as f64]],
            ti: o[6] as f64,
        }
    }
}

impl Field {
    /// Build from node velocities (unit jet speed) and TI; gradients by central differences
    /// (one-sided at the grid's edges).
    pub(crate) fn from_nodes(
        (x0, z0, dx, dz, nx, nz): (f64, f64, f64, f64, usize, usize),
        vel: &[[f64; 2]],
        ti: &[f64],
        edge_z: Vec<f64>,
        ti_outside: f64,
    ) -> Self {
        let at = |ix: usize, iz: usize| vel[iz * nx + ix];
        let mut data = vec![[0f32; 8]; nx * nz];
        for iz in 0..nz {
            for ix in 0..nx {
                let (xl, xr) = (ix.saturating_sub(1), (ix + 1).min(nx - 1));
                let (zl, zr) = (iz.saturating_sub(1), (iz + 1).min(nz - 1));
                let hx = (xr - xl) as f64 * dx;
                let hz = (zr - zl) as f64 * dz;
                let v = at(ix, iz);
                let d = &mut data[iz * nx + ix];
                d[0] = v[0] as f32;
                d[1] = v[1] as f32;
                d[2] = ((at(xr, iz)[0] - at(xl, iz)[0]) / hx) as f32;
                d[3] = ((at(ix, zr)[0] - at(ix, zl)[0]) / hz) as f32;
                d[4] = ((at(xr, iz)[1] - at(xl, iz)[1]) / hx) as f32;
                d[5] = ((at(ix, zr)[1] - at(ix, zl)[1]) / hz) as f32;
                d[6] = ti[iz * nx + ix] as f32;
            }
        }
        Self {
            x0,
            z0,
            dx,
            dz,
            nx,
            nz,
            data,
            edge_z,
            ti_outside,
            fallback: None,
            solve_time_s: 0.0,
            inv_dx: 1.0 / dx,
            inv_dz: 1.0 / dz,
            fx_max: (nx - 1) as f64,
            fz_max: (nz - 1) as f64,
        }
    }

    /// Bilinear lookup; outside the grid the air is at rest (still hall air).
    #[inline]
    pub fn sample(&self, x: f64, z: f64) -> Local {
        Local::from_lanes(&self.lanes(x, z))
    }

    /// Cell and weights of (x, z): node index of the cell's lower-left corner and the fractions
    /// along x and z; None outside the grid (NaN included).
    #[inline]
    pub(crate) fn locate(&self, x: f64, z: f64) -> Option<(usize, f32, f32)> {
        let fx = (x - self.x0) * self.inv_dx;
        let fz = (z - self.z0) * self.inv_dz;
        if !(fx >= 0.0 && fz >= 0.0 && fx <= self.fx_max && fz <= self.fz_max) {
            return None;
        }
        let ix = (fx as usize).min(self.nx - 2);
        let iz = (fz as usize).min(self.nz - 2);
        Some((
            iz * self.nx + ix,
            (fx - ix as f64) as f32,
            (fz - iz as f64) as f32,
        ))
    }

    /// `(1 - w) a + w b` node by node (same grid).
    pub(crate) fn blend(a: &Field, b: &Field, w: f64) -> Field {
        debug_assert!(a.same_grid(b));
        let wf = w as f32;
        let data = a
            .data
            .iter()
            .zip(&b.data)
            .map(|(p, q)| {
                let mut o = [0f32; 8];
                for n in 0..8 {
                    o[n] = p[n] + wf * (q[n] - p[n]);
                }
                o
            })
            .collect();
        let edge_z = a
            .edge_z
            .iter()
            .zip(&b.edge_z)
            .map(|(p, q)| p + w * (q - p))
            .collect();
        let fallback = match (&a.fallback, &b.fallback) {
            (Some(p), Some(q)) if p.same_grid(q) => Some(Arc::new(Field::blend(p, q, w))),
            (p, _) => p.clone(),
        };
        Field {
            data,
            edge_z,
            fallback,
            solve_time_s: 0.0,
            ti_outside: a.ti_outside + w * (b.ti_outside - a.ti_outside),
            ..*a.header()
        }
    }

    /// The grid description with no data (to build a field on the same grid).
    fn header(&self) -> Box<Field> {
        Box::new(Field {
            x0: self.x0,
            z0: self.z0,
            dx: self.dx,
            dz: self.dz,
            nx: self.nx,
            nz: self.nz,
            data: vec![],
            edge_z: vec![],
            ti_outside: self.ti_outside,
            fallback: None,
            solve_time_s: 0.0,
            inv_dx: self.inv_dx,
            inv_dz: self.inv_dz,
            fx_max: self.fx_max,
            fz_max: self.fz_max,
        })
    }

    /// Same grid (so one `locate` serves both).
    pub(crate) fn same_grid(&self, o: &Field) -> bool {
        (self.x0, self.z0, self.dx, self.dz, self.nx, self.nz)
            == (o.x0, o.z0, o.dx, o.dz, o.nx, o.nz)
    }

    /// Values outside the grid: the fallback's, else still air.
    #[inline]
    pub(crate) fn outside(&self, x: f64, z: f64) -> [f32; 8] {
        if let Some(f) = &self.fallback {
            return f.lanes(x, z);
        }
        let mut o = [0f32; 8];
        o[6] = self.ti_outside as f32;
        o
    }

    /// The same field with `fallback` outside its grid.
    pub(crate) fn with_fallback(mut self, fallback: Option<Arc<Field>>) -> Self {
        self.fallback = fallback;
        self
    }

    /// Whether (x, z) is on the grid (its edges included).
    pub fn contains(&self, x: f64, z: f64) -> bool {
        self.locate(x, z).is_some()
    }

    /// The grid's extent: ((x_min, x_max), (z_min, z_max)), m.
    pub fn extent(&self) -> ((f64, f64), (f64, f64)) {
        (
            (self.x0, self.x0 + self.fx_max * self.dx),
            (self.z0, self.z0 + self.fz_max * self.dz),
        )
    }

    /// The interpolated node values as eight f32 lanes (so the blend vectorises).
    #[inline]
    pub(crate) fn lanes_at(&self, c: (usize, f32, f32)) -> [f32; 8] {
        let mut o = [0f32; 8];
        self.accumulate(c, 1.0, &mut o);
        o
    }

    /// `o += weight * (bilinear interpolation at cell c)`.
    #[inline]
    pub(crate) fn accumulate(&self, (k, tx, tz): (usize, f32, f32), weight: f32, o: &mut [f32; 8]) {
        let lo = &self.data[k..k + 2];
        let hi = &self.data[k + self.nx..k + self.nx + 2];
        let (wz0, wz1) = ((1.0 - tz) * weight, tz * weight);
        let w = [(1.0 - tx) * wz0, tx * wz0, (1.0 - tx) * wz1, tx * wz1];
        for n in 0..8 {
            o[n] += w[0] * lo[0][n] + w[1] * lo[1][n] + w[2] * hi[0][n] + w[3] * hi[1][n];
        }
    }

    #[inline]
    pub(crate) fn lanes(&self, x: f64, z: f64) -> [f32; 8] {
        match self.locate(x, z) {
            Some(c) => self.lanes_at(c),
            None => self.outside(x, z),
        }
    }

    /// Jet upper edge at `x` (linear between grid columns, clamped at the ends).
    pub fn upper_edge_z(&self, x: f64) -> f64 {
        let f = ((x - self.x0) / self.dx).clamp(0.0, (self.nx - 1) as f64);
        if f.is_nan() {
            return self.edge_z[0];
        }
        let i = (f as usize).min(self.nx - 2);
        let t = f - i as f64;
        self.edge_z[i] * (1.0 - t) + self.edge_z[i + 1] * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_is_exact_for_linear_fields() {
        let (nx, nz) = (5, 4);
        let mut vel = vec![[0.0; 2]; nx * nz];
        for iz in 0..nz {
            for ix in 0..nx {
                let (x, z) = (-1.0 + 0.5 * ix as f64, 2.0 + 0.25 * iz as f64);
                vel[iz * nx + ix] = [1.0 + 2.0 * x - 3.0 * z, 0.5 * x + z];
            }
        }
        let f = Field::from_nodes(
            (-1.0, 2.0, 0.5, 0.25, nx, nz),
            &vel,
            &vec![0.1; nx * nz],
            vec![0.0; nx],
            0.0,
        );
        let l = f.sample(0.3, 2.4);
        assert!((l.vel[0] - (1.0 + 0.6 - 7.2)).abs() < 1e-5);
        assert!((l.vel[1] - (0.15 + 2.4)).abs() < 1e-5);
        assert!((l.grad[0][0] - 2.0).abs() < 1e-5 && (l.grad[0][1] + 3.0).abs() < 1e-5);
        assert!((l.grad[1][0] - 0.5).abs() < 1e-5 && (l.grad[1][1] - 1.0).abs() < 1e-5);
        assert_eq!(f.sample(-2.0, 2.4).vel, [0.0; 2]);
        assert_eq!(f.sample(f64::NAN, 2.4).vel, [0.0; 2]);
    }
}
