//! 2-D (x-z) potential flow of the open jet over the ramp, with free streamlines.
//!
//! Model: incompressible, irrotational flow of the jet, described by the stream function psi with
//! `u = -d psi/dz`, `w = d psi/dx` (the jet flows towards -x), `laplace(psi) = 0`. The jet is the
//! strip between two streamlines: psi = 0 along the lower boundary (nozzle floor, ramp plate, then
//! the free streamline that leaves the ramp's top edge) and psi = 1 along the upper one (nozzle
//! ceiling, then the free streamline from the upper lip). Solved at unit flux per unit nozzle height,
//! i.e. unit mean (nominal) nozzle speed; the field is linear in that speed.
//!
//! Free streamlines (Kirchhoff/Helmholtz): the air outside the jet is at rest, so by Bernoulli the
//! speed along a free streamline follows the outside pressure. Below the jet (the closed separated
//! region) it is one constant q_f (unknown: the jet's contraction); above it the hall pressure
//! exceeds the far one by `Cp0 q_f^2/2 e(s)` near the nozzle face (see `SolveSettings`), so
//! `q = q_f sqrt(1 - Cp0 e(s))`; with Cp0 = 0 this is the classic constant-pressure jet. They are
//! found by trial and error on a boundary-fitted grid (the classic approach of e.g. Southwell &
//! Vaisey 1946, Jeppson 1970 for free-surface seepage and jets): solve psi for the current
//! boundaries, compare the speed along each free boundary with its target, move the boundary
//! outward where it is too fast (the local jet is too thin: `dh/h = q/q_f - 1`), smooth, repeat.
//!
//! Grid: vertical columns at x_i (fine near the ramp, stretched upstream and downstream), each cut
//! into `rows` equal cells between z_lo(x_i) and z_hi(x_i). Laplace is discretised in conservative
//! form in the computational coordinates (xi = column, eta = row) with the metric terms of the
//! mapping (Thompson, Warsi & Mastin, *Numerical Grid Generation*, 1985, eq. for the Laplacian in
//! general curvilinear coordinates), a 9-point stencil solved by banded LU (`banded.rs`).

use crate::banded::BandMatrix;

/// Geometry of one 2-D solve (tunnel frame, m).
#[derive(Debug, Clone, Copy)]
pub struct JetGeometry {
    pub nozzle_height: f64,
    pub hinge_x: f64,
    pub top_x: f64,
    pub top_z: f64,
    pub upstream_length: f64,
    pub downstream_length: f64,
}

/// Solver settings (from `SolverParams`).
#[derive(Debug, Clone, Copy)]
pub struct SolveSettings {
    pub dx_fine: f64,
    pub rows: usize,
    pub max_iterations: usize,
    pub tolerance: f64,
    pub relaxation: f64,
    /// Hall pressure at the upper lip over the far-downstream one, `Cp0` in units of the
    /// far free-streamline dynamic pressure; decays as `exp(-s / hall_pressure_length)`.
    pub lip_pressure_coefficient: f64,
    pub hall_pressure_length: f64,
}

/// A converged (or best) free-streamline solution at unit nominal speed.
#[derive(Debug, Clone)]
pub struct JetSolution {
    /// Column positions, increasing (downstream end first).
    pub x: Vec<f64>,
    pub z_lo: Vec<f64>,
    pub z_hi: Vec<f64>,
    /// Cells across the jet.
    pub rows: usize,
    /// Velocity (u, w) at node (i, j), index i * (rows + 1) + j, for unit nominal speed.
    pub vel: Vec<[f64; 2]>,
    /// Stream function at the nodes (0 lower boundary, 1 upper).
    pub psi: Vec<f64>,
    /// Free-streamline speed far downstream, in units of the nominal speed.
    pub q_free: f64,
    /// Speed along the upper free streamline over `q_free`, per column (1 where not free).
    pub upper_ratio: Vec<f64>,
    /// Column of the upper lip (x = 0) and of the ramp's top edge.
    pub i_lip: usize,
    pub i_top: usize,
    pub iterations: usize,
    /// Largest |q/q_f - 1| on the free streamlines (outside the first cells after separation).
    pub speed_spread: f64,
}

impl JetSolution {
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> usize {
        i * (self.rows + 1) + j
    }

    /// Column interval containing `x` and the weight of the right column.
    pub fn column(&self, x: f64) -> Option<(usize, f64)> {
        let n = self.x.len();
        if !(x >= self.x[0] && x <= self.x[n - 1]) {
            return None;
        }
        let i = match self.x.partition_point(|&xi| xi <= x) {
            0 => 0,
            k => (k - 1).min(n - 2),
        };
        Some((i, (x - self.x[i]) / (self.x[i + 1] - self.x[i])))
    }

    /// Boundaries (z_lo, z_hi) at `x`, linear between columns.
    pub fn bounds(&self, x: f64) -> Option<(f64, f64)> {
        let (i, t) = self.column(x)?;
        Some((
            self.z_lo[i] + t * (self.z_lo[i + 1] - self.z_lo[i]),
            self.z_hi[i] + t * (self.z_hi[i + 1] - self.z_hi[i]),
        ))
    }

    /// Potential velocity (u, w) at (x, z) for unit nominal speed; None outside the jet.
    pub fn velocity(&self, x: f64, z: f64) -> Option<[f64; 2]> {
        let (i, t) = self.column(x)?;
        let lo = self.z_lo[i] + t * (self.z_lo[i + 1] - self.z_lo[i]);
        let hi = self.z_hi[i] + t * (self.z_hi[i + 1] - self.z_hi[i]);
        if !(z >= lo && z <= hi) {
            return None;
        }
        let e = (z - lo) / (hi - lo) * self.rows as f64;
        let j = (e.floor() as usize).min(self.rows - 1);
        let s = e - j as f64;
        let v = |ii, jj| self.vel[self.node(ii, jj)];
        let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i, j + 1), v(i + 1, j + 1));
        let mut out = [0.0; 2];
        for k in 0..2 {
            out[k] = (1.0 - t) * (1.0 - s) * a[k]
                + t * (1.0 - s) * b[k]
                + (1.0 - t) * s * c[k]
                + t * s * d[k];
        }
        Some(out)
    }
}

/// Column positions: uniform `dx` on the pieces between the fixed points near the ramp, stretched
/// geometrically (ratio 1.1) to the inflow and outflow ends. Returns (x, index of x=0, of top).
fn columns(g: &JetGeometry, dx: f64) -> (Vec<f64>, usize, usize) {
    let x_out = -g.downstream_length;
    let x_in = g.upstream_length;
    let fine_lo = (g.top_x - 2.0).max(x_out + 1.0);
    let fine_hi = 0.6f64.min(x_in - 0.5);
    let mut pts = vec![fine_lo, g.top_x];
    if g.hinge_x > g.top_x + 1e-9 && g.hinge_x < -1e-9 {
        pts.push(g.hinge_x);
    }
    pts.push(0.0);
    pts.push(fine_hi);
    let mut x = vec![];
    for w in pts.windows(2) {
        let n = ((w[1] - w[0]) / dx).ceil().max(1.0) as usize;
        for k in 0..n {
            x.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
        }
    }
    x.push(fine_hi);
    // Stretch upstream.
    let mut h = dx;
    let mut xe = fine_hi;
    while xe < x_in - 1e-9 {
        h *= 1.1;
        xe = (xe + h).min(x_in);
        if x_in - xe < 0.5 * h {
            xe = x_in;
        }
        x.push(xe);
    }
    // Stretch downstream.
    let mut down = vec![];
    let (mut h, mut xe) = (dx, fine_lo);
    while xe > x_out + 1e-9 {
        h *= 1.1;
        xe = (xe - h).max(x_out);
        if xe - x_out < 0.5 * h {
            xe = x_out;
        }
        down.push(xe);
    }
    down.reverse();
    down.extend(x);
    let x = down;
    let find = |v: f64| {
        x.iter()
            .enumerate()
            .min_by(|a, b| (a.1 - v).abs().total_cmp(&(b.1 - v).abs()))
            .unwrap()
            .0
    };
    let (i0, it) = (find(0.0), find(g.top_x));
    (x, i0, it)
}

/// Run after a separation point over which boundary updates fade in (Gaussian), m: the free
/// streamline starts tangent to the wall it leaves (smooth separation, Brillouin-Villat: a finite
/// speed at a sharp edge), and the grid cannot resolve the edge's own flow closer than that.
const SEPARATION_FADE_M: f64 = 0.15;

/// Solve the free-streamline jet for one ramp geometry.
pub fn solve(g: &JetGeometry, st: &SolveSettings) -> JetSolution {
    let (x, i_lip, i_top) = columns(g, st.dx_fine);
    let ni = x.len();
    let nj = st.rows;
    let h0 = g.nozzle_height;
    let slope = (g.top_z / (g.hinge_x - g.top_x)).atan();
    // Initial guess: both free streamlines leave tangent to their wall and turn, over ~0.5 m, to
    // a third of the ramp's deflection; the jet keeps its thickness.
    let th_inf = slope / 3.0;
    let fs = |s: f64, th0: f64| {
        // z offset after a run s of a streamline whose angle relaxes th0 -> th_inf (length 0.5 m).
        let l = 0.5;
        s * th_inf.tan() + (th0 - th_inf).tan() * l * (1.0 - (-s / l).exp())
    };
    let mut z_lo = vec![0.0; ni];
    let mut z_hi = vec![h0; ni];
    for i in 0..ni {
        let xi = x[i];
        if xi < g.top_x {
            z_lo[i] = g.top_z + fs(g.top_x - xi, slope);
        } else if xi < g.hinge_x {
            z_lo[i] = (g.hinge_x - xi) * slope.tan();
        }
        if xi < 0.0 {
            z_hi[i] = h0 + fs(-xi, 0.0);
        }
    }
    let fade = |s: f64| 1.0 - (-(s / SEPARATION_FADE_M).powi(2)).exp();
    // Upper free streamline: Bernoulli with the hall pressure p_a(s) = p_inf + Cp0 q_inf e(s),
    // e(s) = exp(-s/l) shifted and rescaled to reach 0 at the outflow (where the jet is uniform, so
    // both edges must be at one speed): q(s) = q_f sqrt(1 - Cp0 e(s)). The lower free streamline
    // bounds the closed separated region and stays at one pressure.
    let e_out = (-(g.downstream_length) / st.hall_pressure_length).exp();
    let g_up: Vec<f64> = x
        .iter()
        .map(|&xi| {
            if xi < 0.0 {
                let e = ((xi / st.hall_pressure_length).exp() - e_out) / (1.0 - e_out);
                (1.0 - st.lip_pressure_coefficient * e.max(0.0)).sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let mut psi = vec![0.0; ni * (nj + 1)];

    let mut spread = f64::INFINITY;
    let mut iterations = 0;
    // Best iterate so far: (spread, z_lo, z_hi, psi, q_free).
    type Iterate = (f64, Vec<f64>, Vec<f64>, Vec<f64>, f64);
    let mut best: Option<Iterate> = None;
    for it in 0..st.max_iterations {
        iterations = it + 1;
        solve_psi(&x, &z_lo, &z_hi, nj, &mut psi);
        // Speeds along the free boundaries: |grad psi| = |psi_z| sqrt(1 + m^2), times the flux h0.
        let speed = |i: usize, upper: bool| {
            let hcol = (z_hi[i] - z_lo[i]) / nj as f64;
            let k = |j: usize| psi[i * (nj + 1) + j];
            let d = if upper {
                (3.0 * k(nj) - 4.0 * k(nj - 1) + k(nj - 2)) / 2.0
            } else {
                (-3.0 * k(0) + 4.0 * k(1) - k(2)) / 2.0
            };
            let zb = if upper { &z_hi } else { &z_lo };
            let m = (zb[(i + 1).min(ni - 1)] - zb[i.saturating_sub(1)])
                / (x[(i + 1).min(ni - 1)] - x[i.saturating_sub(1)]);
            h0 * (d / hcol).abs() * (1.0 + m * m).sqrt()
        };
        let qu: Vec<f64> = (0..i_lip).map(|i| speed(i, true) / g_up[i]).collect();
        let ql: Vec<f64> = (0..i_top).map(|i| speed(i, false)).collect();
        // q_f: length-weighted mean over both free streamlines.
        let (mut sw, mut sq) = (0.0, 0.0);
        for i in 1..i_lip {
            let w = x[i] - x[i - 1];
            sw += w;
            sq += w * qu[i];
        }
        for i in 1..i_top {
            let w = x[i] - x[i - 1];
            sw += w;
            sq += w * ql[i];
        }
        let q_free = sq / sw;
        // Convergence measure: skip the two cells next to each separation point (corner).
        spread = 0.0;
        for (i, q) in qu.iter().enumerate() {
            if -x[i] > SEPARATION_FADE_M {
                spread = f64::max(spread, (q / q_free - 1.0).abs());
            }
        }
        for (i, q) in ql.iter().enumerate() {
            if g.top_x - x[i] > SEPARATION_FADE_M {
                spread = f64::max(spread, (q / q_free - 1.0).abs());
            }
        }
        if best.as_ref().is_none_or(|b| spread < b.0) {
            best = Some((spread, z_lo.clone(), z_hi.clone(), psi.clone(), q_free));
        }
        if spread < st.tolerance {
            break;
        }
        // Boundary update, two scales. Long waves (longer than the jet) respond like a channel,
        // `dh/h = q/q_f - 1`, so the smoothed error moves the boundary by half the jet height
        // times it; short waves respond like a thin strip next to the boundary, so the rest of the
        // error moves it by one cell height times it (the first grid line held fixed).
        let mut ru = vec![0.0; i_lip];
        let mut rl = vec![0.0; i_top];
        for i in 0..i_lip {
            ru[i] = qu[i] / q_free - 1.0;
        }
        for i in 0..i_top {
            rl[i] = ql[i] / q_free - 1.0;
        }
        let su = gauss_smooth(&x[..i_lip], &ru, 0.5 * h0);
        let sl = gauss_smooth(&x[..i_top], &rl, 0.5 * h0);
        for i in 0..i_lip {
            let h = z_hi[i] - z_lo[i];
            let d = st.relaxation * (0.5 * h * su[i] + h / nj as f64 * (ru[i] - su[i]));
            z_hi[i] += fade(-x[i]) * d.clamp(-0.05 * h, 0.05 * h);
        }
        for i in 0..i_top {
            let h = z_hi[i] - z_lo[i];
            let d = st.relaxation * (0.5 * h * sl[i] + h / nj as f64 * (rl[i] - sl[i]));
            z_lo[i] -= fade(g.top_x - x[i]) * d.clamp(-0.05 * h, 0.05 * h);
        }
    }
    let (s, zl, zh, p, q) = best.unwrap();
    spread = spread.min(s);
    let vel = node_velocities(&x, &zl, &zh, nj, &p, h0);
    JetSolution {
        x,
        z_lo: zl,
        z_hi: zh,
        rows: nj,
        vel,
        psi: p,
        q_free: q,
        upper_ratio: g_up,
        i_lip,
        i_top,
        iterations,
        speed_spread: spread,
    }
}

/// Gaussian-weighted average of `r` over the columns `x` (width `w`, m), normalised by the weights
/// that fall inside the free part (no mirroring at its ends).
fn gauss_smooth(x: &[f64], r: &[f64], w: f64) -> Vec<f64> {
    let n = x.len();
    let mut dx = vec![0.0; n];
    for i in 0..n {
        dx[i] = 0.5 * (x[(i + 1).min(n - 1)] - x[i.saturating_sub(1)]);
    }
    (0..n)
        .map(|i| {
            let (mut sw, mut s) = (0.0, 0.0);
            for k in 0..n {
                let t = (x[k] - x[i]) / w;
                if t.abs() < 3.0 {
                    let g = (-0.5 * t * t).exp() * dx[k];
                    sw += g;
                    s += g * r[k];
                }
            }
            s / sw
        })
        .collect()
}

/// Solve laplace(psi) = 0 on the column grid; psi = 0 on row 0, 1 on the top row, linear in eta
/// on the first and last columns (uniform parallel flow there).
pub fn solve_psi(x: &[f64], z_lo: &[f64], z_hi: &[f64], nj: usize, psi: &mut [f64]) {
    let ni = x.len();
    let zz = |i: usize, j: usize| z_lo[i] + (z_hi[i] - z_lo[i]) * j as f64 / nj as f64;
    let known = |i: usize, j: usize| -> Option<f64> {
        if j == 0 {
            Some(0.0)
        } else if j == nj {
            Some(1.0)
        } else if i == 0 || i == ni - 1 {
            Some(j as f64 / nj as f64)
        } else {
            None
        }
    };
    let m = nj - 1;
    let n = (ni - 2) * m;
    let id = |i: usize, j: usize| (i - 1) * m + (j - 1);
    let mut a = BandMatrix::zeros(n, m + 1, m + 1);
    let mut b = vec![0.0; n];
    for i in 1..ni - 1 {
        for j in 1..nj {
            let row = id(i, j);
            let mut put = |ii: usize, jj: usize, c: f64| match known(ii, jj) {
                Some(v) => b[row] -= c * v,
                None => a.add(row, id(ii, jj), c),
            };
            // xi-faces i+1/2 (sgn +1) and i-1/2 (sgn -1): F = a psi_xi - b psi_eta.
            for (il, ir, sgn) in [(i, i + 1, 1.0), (i - 1, i, -1.0)] {
                let xx = x[ir] - x[il];
                let zx = zz(ir, j) - zz(il, j);
                let ze = 0.25 * ((zz(ir, j + 1) - zz(ir, j - 1)) + (zz(il, j + 1) - zz(il, j - 1)));
                let ca = sgn * ze / xx;
                let cb = -sgn * 0.25 * zx / xx;
                put(ir, j, ca);
                put(il, j, -ca);
                put(ir, j + 1, cb);
                put(il, j + 1, cb);
                put(ir, j - 1, -cb);
                put(il, j - 1, -cb);
            }
            // eta-faces j+1/2 and j-1/2: G = c psi_eta - d psi_xi.
            for (jl, jr, sgn) in [(j, j + 1, 1.0), (j - 1, j, -1.0)] {
                let xx = 0.5 * (x[i + 1] - x[i - 1]);
                let zx = 0.25 * (zz(i + 1, jr) + zz(i + 1, jl) - zz(i - 1, jr) - zz(i - 1, jl));
                let ze = zz(i, jr) - zz(i, jl);
                let cc = sgn * (xx * xx + zx * zx) / (xx * ze);
                let cd = -sgn * 0.25 * zx / xx;
                put(i, jr, cc);
                put(i, jl, -cc);
                put(i + 1, jr, cd);
                put(i + 1, jl, cd);
                put(i - 1, jr, -cd);
                put(i - 1, jl, -cd);
            }
        }
    }
    let ok = a.factor_solve(&mut b);
    debug_assert!(ok, "stream-function matrix is singular");
    for i in 0..ni {
        for j in 0..=nj {
            psi[i * (nj + 1) + j] = match known(i, j) {
                Some(v) => v,
                None => b[id(i, j)],
            };
        }
    }
}

/// Node velocities from psi by the chain rule of the mapping: psi_z = psi_eta / z_eta,
/// psi_x = (psi_xi - psi_z z_xi) / x_xi; u = -psi_z, w = psi_x (times the flux h0).
fn node_velocities(
    x: &[f64],
    z_lo: &[f64],
    z_hi: &[f64],
    nj: usize,
    psi: &[f64],
    h0: f64,
) -> Vec<[f64; 2]> {
    let ni = x.len();
    let zz = |i: usize, j: usize| z_lo[i] + (z_hi[i] - z_lo[i]) * j as f64 / nj as f64;
    let p = |i: usize, j: usize| psi[i * (nj + 1) + j];
    let mut out = vec![[0.0; 2]; ni * (nj + 1)];
    for i in 0..ni {
        let (il, ir) = (i.saturating_sub(1), (i + 1).min(ni - 1));
        for j in 0..=nj {
            let (d_eta_p, d_eta_z) = if j == 0 {
                (
                    (-3.0 * p(i, 0) + 4.0 * p(i, 1) - p(i, 2)) / 2.0,
                    (-3.0 * zz(i, 0) + 4.0 * zz(i, 1) - zz(i, 2)) / 2.0,
                )
            } else if j == nj {
                (
                    (3.0 * p(i, nj) - 4.0 * p(i, nj - 1) + p(i, nj - 2)) / 2.0,
                    (3.0 * zz(i, nj) - 4.0 * zz(i, nj - 1) + zz(i, nj - 2)) / 2.0,
                )
            } else {
                (
                    (p(i, j + 1) - p(i, j - 1)) / 2.0,
                    (zz(i, j + 1) - zz(i, j - 1)) / 2.0,
                )
            };
            let scale = (ir - il) as f64;
            let d_xi_p = (p(ir, j) - p(il, j)) / scale;
            let d_xi_z = (zz(ir, j) - zz(il, j)) / scale;
            let d_xi_x = (x[ir] - x[il]) / scale;
            let pz = d_eta_p / d_eta_z;
            let px = (d_xi_p - pz * d_xi_z) / d_xi_x;
            out[i * (nj + 1) + j] = [-pz * h0, px * h0];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(slope_deg: f64) -> JetGeometry {
        let s = slope_deg.to_radians();
        JetGeometry {
            nozzle_height: 2.85,
            hinge_x: 0.0,
            top_x: -2.44 * s.cos(),
            top_z: 2.44 * s.sin(),
            upstream_length: 3.0,
            downstream_length: 12.0,
        }
    }

    fn settings() -> SolveSettings {
        SolveSettings {
            dx_fine: 0.05,
            rows: 30,
            max_iterations: 200,
            tolerance: 0.005,
            relaxation: 0.8,
            lip_pressure_coefficient: 0.0,
            hall_pressure_length: 1.5,
        }
    }

    #[test]
    fn free_jet_without_ramp_stays_uniform() {
        let sol = solve(&geometry(0.0), &settings());
        assert!((sol.q_free - 1.0).abs() < 1e-3, "{}", sol.q_free);
        for v in &sol.vel {
            assert!((v[0] + 1.0).abs() < 1e-3 && v[1].abs() < 1e-3, "{v:?}");
        }
    }

    #[test]
    fn mass_is_conserved_through_every_section() {
        let sol = solve(&geometry(23.2), &settings());
        let nj = sol.rows;
        for i in (0..sol.x.len()).step_by(7) {
            // Flux through the vertical section: integral of -u dz (trapezoid over the rows).
            let dz = (sol.z_hi[i] - sol.z_lo[i]) / nj as f64;
            let q: f64 = (0..nj)
                .map(|j| -0.5 * (sol.vel[sol.node(i, j)][0] + sol.vel[sol.node(i, j + 1)][0]) * dz)
                .sum();
            assert!((q / 2.85 - 1.0).abs() < 0.02, "x = {}: flux {q}", sol.x[i]);
        }
    }

    #[test]
    fn no_flow_through_the_ramp() {
        let sol = solve(&geometry(23.2), &settings());
        let s = 23.2f64.to_radians();
        let n = [-s.sin(), -s.cos()]; // unit normal of the plate (up and upstream... pointing out)
        for k in 1..20 {
            let x = sol.x[sol.i_top] * k as f64 / 20.0;
            let z = -x * s.tan() + 1e-9;
            let v = sol.velocity(x, z).unwrap();
            let vn = v[0] * n[0] + v[1] * n[1];
            let speed = v[0].hypot(v[1]);
            assert!(
                vn.abs() < 0.03 * speed.max(0.3),
                "x {x}: vn {vn}, speed {speed}"
            );
        }
    }

    #[test]
    fn free_streamline_speed_is_constant_or_follows_the_hall_pressure() {
        for (slope, cp0) in [(15.0, 0.0), (23.2, 0.0), (30.0, 0.0), (23.2, 0.25)] {
            let st = SolveSettings {
                lip_pressure_coefficient: cp0,
                hall_pressure_length: 4.0,
                ..settings()
            };
            let sol = solve(&geometry(slope), &st);
            assert!(
                sol.speed_spread < settings().tolerance,
                "slope {slope}: spread {} after {} iterations",
                sol.speed_spread,
                sol.iterations
            );
            // The jet speeds up (contracts) and is deflected upwards.
            assert!(sol.q_free > 1.05 && sol.q_free < 1.8, "{}", sol.q_free);
            assert!(sol.z_lo[0] > sol.z_lo[sol.i_top]);
            // With an excess hall pressure at the lip the jet leaves the lip slower.
            let g0 = sol.upper_ratio[sol.i_lip - 1];
            assert!((g0 - (1.0 - cp0).sqrt()).abs() < 0.01, "{g0}");
        }
    }
}
