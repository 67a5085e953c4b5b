//! Writes the built-in model next to both shared CFD fields, aligned on the ramp's top edge, as CSV
//! under /tmp, plus a small matplotlib script that draws the comparison picture of `docs/wind.md`:
//!
//! ```text
//! cargo run --release -p aosoar-wind --example cfd_compare   # [CFD dir, default ../shared/data/ojf-cfd]
//! .venv/bin/python /tmp/aosoar_wind_plot.py docs/img/wind_cfd_comparison.png
//! ```
//!
//! CSV columns: x, z (tunnel frame, m), CFD u, w, model u, w (m/s), model TI, model jet edge z.
//! The CFD ramp's top edge is found from its solid cells as in `tests/cfd_validation.rs`.
use aosoar_wind::{BuiltinWind, WindSource, repository_config};
use std::io::Write;
use std::sync::Arc;

const PLOT: &str = r#"
import sys, numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
cases = [("/tmp/aosoar_wind_cmp_21.3.csv", 21.3, 8.5), ("/tmp/aosoar_wind_cmp_25.2.csv", 25.2, 8.0)]
fig, ax = plt.subplots(2, 3, figsize=(15, 8), constrained_layout=True)
for r, (f, s, U) in enumerate(cases):
    d = np.loadtxt(f, delimiter=",", skiprows=1)
    nx = int(np.sum(d[:, 1] == d[0, 1])); X = d[:, 0].reshape(-1, nx); Z = d[:, 1].reshape(-1, nx)
    cs = np.hypot(d[:, 2], d[:, 3]).reshape(-1, nx) / U; ms = np.hypot(d[:, 4], d[:, 5]).reshape(-1, nx) / U
    ca = np.degrees(np.arctan2(d[:, 3], -d[:, 2])).reshape(-1, nx); ma = np.degrees(np.arctan2(d[:, 5], -d[:, 4])).reshape(-1, nx)
    xt = -2.44 * np.cos(np.radians(s)); zt = 2.44 * np.sin(np.radians(s))
    for c, (v, t) in enumerate([(cs, "CFD speed / U"), (ms, "model speed / U")]):
        im = ax[r, c].contourf(X, Z, v, levels=np.linspace(0, 1.7, 18), cmap="viridis")
        ax[r, c].set_title(f"{s} deg, {U} m/s: {t}"); ax[r, c].set_aspect("equal")
        ax[r, c].add_patch(plt.Rectangle((xt - 1, zt + 0.3), 2.5, 1.2, fill=False, ec="w", ls="--"))
        ax[r, c].plot([0, xt], [0, zt], "w-", lw=2)
    fig.colorbar(im, ax=ax[r, 1])
    e = np.where((cs > 0.8), ma - ca, np.nan)
    im2 = ax[r, 2].contourf(X, Z, e, levels=np.linspace(-8, 8, 17), cmap="RdBu_r", extend="both")
    ax[r, 2].set_title("flow angle model - CFD, deg (CFD jet core)"); ax[r, 2].set_aspect("equal")
    ax[r, 2].add_patch(plt.Rectangle((xt - 1, zt + 0.3), 2.5, 1.2, fill=False, ec="k", ls="--"))
    ax[r, 2].plot([0, xt], [0, zt], "k-", lw=2)
    fig.colorbar(im2, ax=ax[r, 2])
for a in ax.flat:
    a.set_xlabel("x (tunnel, upstream), m"); a.set_ylabel("z, m")
fig.savefig(sys.argv[1], dpi=80)
print("wrote", sys.argv[1])
"#;

fn main() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/data/ojf-cfd"));
    for (file, slope, speed) in [
        ("2d_ojf_213_8.5.csv", 21.3, 8.5),
        ("2d_ojf_252_8.0.csv", 25.2, 8.0),
    ] {
        let out = format!("/tmp/aosoar_wind_cmp_{slope}.csv");
        compare(&dir.join(file).display().to_string(), slope, speed, &out);
    }
    std::fs::write("/tmp/aosoar_wind_plot.py", PLOT).unwrap();
    eprintln!(
        "plot with: .venv/bin/python /tmp/aosoar_wind_plot.py docs/img/wind_cfd_comparison.png"
    );
}

fn compare(path: &str, slope: f64, speed: f64, out: &str) {
    let (g, p) = repository_config().unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    let rows: Vec<[f64; 4]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            [f[0], f[1], f[2], f[3]]
        })
        .collect();
    let nx = rows.iter().take_while(|r| r[1] == rows[0][1]).count();
    let nz = rows.len() / nx;
    let h = rows[1][0] - rows[0][0];
    let solid = |ix: usize, iz: usize| {
        let r = rows[iz * nx + ix];
        r[2] == 0.0 && r[3] == 0.0
    };
    let lip = g.lip_height_m;
    let mut pts = vec![];
    for ix in 0..nx {
        let mut iz = 0;
        while iz + 1 < nz && solid(ix, iz + 1) && solid(ix, iz) {
            iz += 1;
        }
        let zs = rows[iz * nx][1] + 0.5 * h;
        if solid(ix, iz) && zs > lip + 0.1 && zs < lip + 2.0 {
            pts.push((rows[ix][0], zs));
        }
    }
    let inner = &pts[2..pts.len() - 2];
    let n = inner.len() as f64;
    let mx = inner.iter().map(|p| p.0).sum::<f64>() / n;
    let mz = inner.iter().map(|p| p.1).sum::<f64>() / n;
    let m = inner.iter().map(|p| (p.0 - mx) * (p.1 - mz)).sum::<f64>()
        / inner.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let xe = pts[0].0 - 0.5 * h;
    let ze = mz + m * (xe - mx);
    let (xt, zt) = g.ramp_top_edge(slope);
    let (xo, zo) = (xe - xt, ze - zt);
    let b = Arc::new(BuiltinWind::new(g, p).unwrap());
    let mut s = WindSource::from_arc(b).sampler();
    s.set_conditions(speed, slope);
    let mut f = std::io::BufWriter::new(std::fs::File::create(out).unwrap());
    writeln!(f, "x,z,cfd_u,cfd_w,model_u,model_w,model_ti,edge_z").unwrap();
    for r in &rows {
        let (x, z) = (r[0] - xo, r[1] - zo);
        let v = s.mean([x, 0.0, z]).velocity;
        let ti = s.turbulence_intensity([x, 0.0, z]);
        writeln!(
            f,
            "{x},{z},{},{},{},{},{ti},{}",
            -r[2],
            r[3],
            v[0],
            v[2],
            s.jet_upper_edge_z(x)
        )
        .unwrap();
    }
    eprintln!("top edge CFD ({xe:.3}, {ze:.3}) -> model ({xt:.3}, {zt:.3}); wrote {out}");
}
