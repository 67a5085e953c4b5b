//! Acceptance test: the built-in wind model against both shared CFD fields (ANSYS Fluent, 2-D) of
//! the OJF ramp, in the region where soaring happens. Reads `../shared/data/ojf-cfd/` relative to
//! the repository root (override with `AOSOAR_CFD_DIR`); skips with a message when it is absent.
//!
//! Region: from 1 m behind to 1.5 m ahead of the ramp's top edge, 0.3 to 1.5 m above it, where the
//! CFD's own speed is at least 0.8 of the nominal jet speed (the jet core, defined from the CFD
//! alone). The CFD is aligned on the ramp's top edge, found from its solid (all-zero) cells.
//! Limits: flow-angle MAE <= 4 deg, speed MAE <= 12 % of the CFD speed.

use aosoar_config::TunnelGeometry;
use aosoar_wind::{BuiltinWind, WindParams, WindSource};
use std::sync::Arc;

#[derive(serde::Deserialize)]
struct TunnelFile {
    geometry: TunnelGeometry,
}

struct Cfd {
    x: Vec<f64>,
    z: Vec<f64>,
    vx: Vec<f64>,
    vz: Vec<f64>,
    nx: usize,
    h: f64,
}

fn read_cfd(path: &std::path::Path) -> Cfd {
    let text = std::fs::read_to_string(path).unwrap();
    let mut c = Cfd {
        x: vec![],
        z: vec![],
        vx: vec![],
        vz: vec![],
        nx: 0,
        h: 0.0,
    };
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
        c.x.push(f[0]);
        c.z.push(f[1]);
        c.vx.push(f[2]);
        c.vz.push(f[3]);
    }
    c.nx = c.z.iter().take_while(|&&z| z == c.z[0]).count();
    c.h = c.x[1] - c.x[0];
    c
}

/// The CFD ramp from its solid cells: per column the top of the solid rising from the bottom;
/// the ramp's columns are those whose solid reaches above the lip; a line fitted through the
/// surface (half a cell above the last solid node) gives slope, hinge and top edge.
/// Returns (edge x, edge z, slope deg, hinge x at the lip height, plate length).
fn cfd_ramp(c: &Cfd, lip_z: f64) -> (f64, f64, f64, f64, f64) {
    let nz = c.x.len() / c.nx;
    let solid = |ix: usize, iz: usize| {
        let k = iz * c.nx + ix;
        c.vx[k] == 0.0 && c.vz[k] == 0.0
    };
    let mut pts = vec![];
    for ix in 0..c.nx {
        let mut iz = 0;
        while iz + 1 < nz && solid(ix, iz + 1) && solid(ix, iz) {
            iz += 1;
        }
        let zs = c.z[iz * c.nx] + 0.5 * c.h;
        if solid(ix, iz) && zs > lip_z + 0.1 && zs < lip_z + 2.0 {
            pts.push((c.x[ix], zs));
        }
    }
    // Least squares through the inner points (the end columns are partial cells).
    let inner = &pts[2..pts.len() - 2];
    let n = inner.len() as f64;
    let (sx, sz) = inner.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, mz) = (sx / n, sz / n);
    let (sxx, sxz) = inner.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mx).powi(2), a.1 + (p.0 - mx) * (p.1 - mz))
    });
    let m = sxz / sxx;
    let line = |x: f64| mz + m * (x - mx);
    let x_edge = pts[0].0 - 0.5 * c.h;
    let z_edge = line(x_edge);
    let hinge = mx + (lip_z - mz) / m;
    let slope = (-m).atan().to_degrees();
    (
        x_edge,
        z_edge,
        slope,
        hinge,
        (hinge - x_edge).hypot(z_edge - lip_z),
    )
}

#[test]
fn builtin_model_matches_both_cfd_fields() {
    let dir = aosoar_config::cfd_dir();
    if !dir.join("2d_ojf_213_8.5.csv").exists() {
        println!(
            "SKIPPED: CFD folder {} not found (set AOSOAR_CFD_DIR to run the validation)",
            dir.display()
        );
        return;
    }
    let tunnel: TunnelFile =
        aosoar_config::load_toml(&aosoar_config::config_dir().join("tunnel.toml")).unwrap();
    let geo = tunnel.geometry;
    let params = WindParams::load(&aosoar_config::config_dir().join("wind.toml")).unwrap();
    let builtin = Arc::new(BuiltinWind::new(geo.clone(), params).unwrap());
    let source = WindSource::from_arc(builtin.clone());
    let mut failures = vec![];
    for (file, slope, speed) in [
        ("2d_ojf_213_8.5.csv", 21.3, 8.5),
        ("2d_ojf_252_8.0.csv", 25.2, 8.0),
    ] {
        let c = read_cfd(&dir.join(file));
        let lip = geo.lip_height_m;
        let (xe, ze, s_cfd, hinge, len) = cfd_ramp(&c, lip);
        println!(
            "{file}: CFD ramp slope {s_cfd:.2} deg, hinge at x_cfd {hinge:.3} (z_cfd {lip}), \
             length {len:.3} m, top edge at ({xe:.3}, {ze:.3})"
        );
        let t0 = std::time::Instant::now();
        let mut smp = source.sampler();
        smp.set_conditions(speed, slope);
        println!(
            "  solve + resample of the two slope bins: {:.3} s (bin field: {:.3} s)",
            t0.elapsed().as_secs_f64(),
            builtin.field(slope).solve_time_s
        );
        let (x_top, z_top) = geo.ramp_top_edge(slope);
        let (xo, zo) = (xe - x_top, ze - z_top);
        println!("  alignment: x = x_cfd - {xo:.3}, z = z_cfd - {zo:.3}");
        // [angle sum, speed sum, count] for all, ahead (x >= x_top), behind.
        let mut acc = [[0.0f64; 3]; 3];
        for k in 0..c.x.len() {
            let (x, z) = (c.x[k] - xo, c.z[k] - zo);
            let sp = c.vx[k].hypot(c.vz[k]);
            let inside = x >= x_top - 1.0 - 1e-9
                && x <= x_top + 1.5 + 1e-9
                && z >= z_top + 0.3 - 1e-9
                && z <= z_top + 1.5 + 1e-9;
            if !inside || sp < 0.8 * speed {
                continue;
            }
            let m = smp.mean([x, 0.0, z]).velocity;
            let (mu, mw) = (-m[0], m[2]);
            let da = (mw.atan2(mu) - c.vz[k].atan2(c.vx[k])).to_degrees().abs();
            let ds = (mu.hypot(mw) - sp).abs() / sp;
            for a in [0, if x >= x_top { 1 } else { 2 }] {
                acc[a][0] += da;
                acc[a][1] += ds;
                acc[a][2] += 1.0;
            }
        }
        for (a, name) in ["all", "ahead of the edge", "behind the edge"]
            .iter()
            .enumerate()
        {
            let n = acc[a][2].max(1.0);
            println!(
                "  {name:>18}: n = {:4}, flow-angle MAE {:.2} deg, speed MAE {:.1} %",
                acc[a][2],
                acc[a][0] / n,
                100.0 * acc[a][1] / n
            );
        }
        let n = acc[0][2];
        assert!(n > 500.0, "{file}: only {n} comparison points");
        let (ea, es) = (acc[0][0] / n, acc[0][1] / n);
        if ea > 4.0 {
            failures.push(format!("{file}: flow-angle MAE {ea:.2} deg > 4"));
        }
        if es > 0.12 {
            failures.push(format!("{file}: speed MAE {:.1} % > 12", 100.0 * es));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn gridded_cfd_field_reproduces_its_nodes() {
    let dir = aosoar_config::cfd_dir();
    let path = dir.join("2d_ojf_213_8.5.csv");
    if !path.exists() {
        println!("SKIPPED: {} not found (set AOSOAR_CFD_DIR)", path.display());
        return;
    }
    let (geo, params) = aosoar_wind::repository_config().unwrap();
    let (x_off, z_off) = (5.475, 0.55); // nozzle exit and lower lip in the CFD grid (docs/wind.md)
    let g = aosoar_wind::GriddedWind::from_csv(&path, 8.5, x_off, z_off, geo, params).unwrap();
    let mut s = WindSource::new(g).sampler();
    s.set_conditions(10.0, 21.3);
    let c = read_cfd(&path);
    for k in (0..c.x.len()).step_by(97) {
        let v = s.mean([c.x[k] - x_off, 0.0, c.z[k] - z_off]).velocity;
        let scale = 10.0 / 8.5;
        // f32 storage and the side layers' factor (1 - 1e-5 on the centre line 5 m downstream).
        let tol = 1e-4 * (c.vx[k] * scale).abs() + 1e-6;
        assert!(
            (v[0] + c.vx[k] * scale).abs() < tol,
            "u at node {k}: {} vs {}",
            v[0],
            -c.vx[k] * scale
        );
        assert!(
            (v[2] - c.vz[k] * scale).abs() < tol + 1e-4 * (c.vz[k] * scale).abs(),
            "w at node {k}"
        );
        if c.vx[k] == 0.0 && c.vz[k] == 0.0 {
            assert_eq!(v, [0.0; 3]);
        }
    }
    // Its upper jet edge: ~3.4 m above the floor at the nozzle (2.85 m above the lip), rising.
    let e0 = s.jet_upper_edge_z(-0.5);
    let e3 = s.jet_upper_edge_z(-3.0);
    assert!((e0 - 2.85).abs() < 0.2 && e3 > e0, "{e0} {e3}");
    assert!(s.turbulence_intensity([-2.0, 0.0, 1.5]) < 0.02);
}

/// Top-edge placement finds the shared fields' ramps where the table of `docs/wind.md` has them,
/// and the two fields load as one set through a task's `wind` spec, linear between their slopes.
#[test]
fn shared_fields_place_on_the_top_edge_and_make_a_set() {
    use aosoar_wind::{Grid, WindSpec};
    let dir = aosoar_config::cfd_dir();
    if !dir.join("2d_ojf_252_8.0.csv").exists() {
        println!(
            "SKIPPED: CFD folder {} not found (set AOSOAR_CFD_DIR)",
            dir.display()
        );
        return;
    }
    for (file, edge, slope) in [
        ("2d_ojf_213_8.5.csv", (3.225, 1.422), 21.11),
        ("2d_ojf_252_8.0.csv", (3.275, 1.585), 25.09),
    ] {
        let g = Grid::from_csv(&dir.join(file)).unwrap();
        let ((xe, ze), s) = g.ramp_top_edge().unwrap();
        assert!(
            (xe - edge.0).abs() < 1e-3 && (ze - edge.1).abs() < 2e-3 && (s - slope).abs() < 0.1,
            "{file}: ({xe}, {ze}), {s} deg"
        );
    }
    let (geo, params) = aosoar_wind::repository_config().unwrap();
    let builtin = Arc::new(BuiltinWind::new(geo.clone(), params.clone()).unwrap());
    #[derive(serde::Deserialize)]
    struct T {
        wind: WindSpec,
    }
    let spec: T = toml::from_str(
        r#"[wind]
fields = [{ path = "2d_ojf_252_8.0.csv", slope_deg = 25.2, jet_speed_mps = 8.0 },
          { path = "2d_ojf_213_8.5.csv", slope_deg = 21.3, jet_speed_mps = 8.5 }]"#,
    )
    .unwrap();
    let set = spec
        .wind
        .load(
            std::slice::from_ref(&dir),
            "t.toml",
            &geo,
            &params,
            &builtin,
        )
        .unwrap();
    assert_eq!(set.field().slope_range_deg(), (21.3, 25.2));
    let single = |file: &str, slope: f64, speed: f64| {
        let g = Grid::from_csv(&dir.join(file)).unwrap();
        let w = aosoar_wind::GriddedWind::new(
            &g,
            speed,
            Some(slope),
            aosoar_wind::Placement::TopEdge,
            geo.clone(),
            params.clone(),
            Some(&builtin),
        )
        .unwrap();
        let mut s = WindSource::new(w).sampler();
        s.set_conditions(9.0, slope);
        s
    };
    let (a, b) = (
        single("2d_ojf_213_8.5.csv", 21.3, 8.5),
        single("2d_ojf_252_8.0.csv", 25.2, 8.0),
    );
    let mut s = set.sampler();
    let p = [-1.5, 0.0, 2.0];
    s.set_conditions(9.0, 21.3);
    assert_eq!(s.mean(p).velocity, a.mean(p).velocity);
    s.set_conditions(9.0, 25.2);
    assert_eq!(s.mean(p).velocity, b.mean(p).velocity);
    s.set_conditions(9.0, 23.25);
    let (va, vb, v) = (a.mean(p).velocity, b.mean(p).velocity, s.mean(p).velocity);
    for i in [0, 2] {
        assert!(
            (v[i] - 0.5 * (va[i] + vb[i])).abs() < 1e-4,
            "{v:?} {va:?} {vb:?}"
        );
    }
}
