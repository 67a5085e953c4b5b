//! The plant's configuration: the aircraft (`configs/aircraft.toml`), the tunnel
//! (`configs/tunnel.toml`), the wind model (`configs/wind.toml`) and the simulation
//! (`configs/simulation.toml`). The repository's files are compiled in as the defaults; any of
//! them can be replaced by a file on disk. Every value is validated when loaded.

use aosoar_config::{ConfigError, TunnelGeometry, check_positive, check_range, from_toml_str};
use aosoar_geometry::BoxPart;
use aosoar_wind::WindParams;
use serde::Deserialize;
use std::path::{Path, PathBuf};

const DEFAULT_AIRCRAFT: &str = include_str!("../../../configs/aircraft.toml");
const DEFAULT_TUNNEL: &str = aosoar_config::BUILTIN_TUNNEL_TOML;
const DEFAULT_WIND: &str = aosoar_wind::BUILTIN_WIND_TOML;
const DEFAULT_SIMULATION: &str = include_str!("../../../configs/simulation.toml");

/// The text of a built-in configuration file (`aircraft.toml`, `tunnel.toml`, `wind.toml`,
/// `simulation.toml`), the one a folder without that file reads.
pub fn builtin_file(name: &str) -> Option<&'static str> {
    match name {
        "aircraft.toml" => Some(DEFAULT_AIRCRAFT),
        "tunnel.toml" => Some(DEFAULT_TUNNEL),
        "wind.toml" => Some(DEFAULT_WIND),
        "simulation.toml" => Some(DEFAULT_SIMULATION),
        _ => None,
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    pub mass_kg: f64,
    pub ixx_kgm2: f64,
    pub iyy_kgm2: f64,
    pub izz_kgm2: f64,
    pub ixz_kgm2: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WingGeometry {
    pub wing_area_m2: f64,
    pub span_m: f64,
    pub mean_chord_m: f64,
}

/// Non-dimensional aerodynamic coefficients (body FRD, angles in rad, rates as p b/2V etc.).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroCoefficients {
    pub cl0: f64,
    pub cl_alpha_per_rad: f64,
    pub cl_q: f64,
    pub cl_de_per_rad: f64,
    pub cl_flap_per_rad: f64,
    pub stall_alpha_rad: f64,
    pub stall_blend_per_rad: f64,
    pub cd0: f64,
    pub induced_k: f64,
    pub cy_beta_per_rad: f64,
    pub cy_dr_per_rad: f64,
    pub cm0: f64,
    pub cm_alpha_per_rad: f64,
    pub cm_q: f64,
    pub cm_de_per_rad: f64,
    pub cl_beta_per_rad: f64,
    pub cl_p: f64,
    pub cl_r: f64,
    pub cl_da_per_rad: f64,
    pub cl_dr_per_rad: f64,
    pub cn_beta_per_rad: f64,
    pub cn_p: f64,
    pub cn_r: f64,
    pub cn_da_per_rad: f64,
    pub cn_dr_per_rad: f64,
}

pub use crate::propulsion::PropulsionParams;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    pub servo_time_constant_s: f64,
    pub servo_rate_limit_deg_s: f64,
    pub elevator_limit_deg: f64,
    pub aileron_limit_deg: f64,
    pub rudder_limit_deg: f64,
    pub motor_time_constant_s: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    pub gyro_noise_rad_s: f64,
    pub gyro_bias_rad_s: f64,
    pub accel_noise_mps2: f64,
    pub accel_bias_mps2: f64,
    pub airspeed_noise_mps: f64,
    pub mocap_noise_m: f64,
    /// Size of the motion-capture marker set, m: the attitude's noise is the position's over it.
    pub mocap_marker_baseline_m: f64,
    pub mocap_rate_hz: f64,
    pub mocap_latency_s: f64,
}

/// `configs/aircraft.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftConfig {
    pub mass: MassProperties,
    pub geometry: WingGeometry,
    pub aero: AeroCoefficients,
    pub propulsion: PropulsionParams,
    pub actuators: ActuatorParams,
    pub sensors: SensorParams,
    pub collider: Vec<BoxPart>,
}

/// `configs/simulation.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationParams {
    pub tick_hz: f64,
    pub air_density_kgm3: f64,
    pub gravity_mps2: f64,
    /// How far inside the jet's core and from solids a setpoint must be, m.
    pub setpoint_margin_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulationFile {
    simulation: SimulationParams,
}

/// Where the tunnel frame's origin lies in a gridded CSV field's coordinates, m.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvGrid {
    pub x_origin_m: f64,
    pub z_origin_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TunnelFile {
    geometry: TunnelGeometry,
    csv_grid: CsvGrid,
}

/// Everything the plant reads.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    pub aircraft: AircraftConfig,
    pub tunnel: TunnelGeometry,
    pub csv_grid: CsvGrid,
    pub wind: WindParams,
    pub simulation: SimulationParams,
}

/// Which files to read; `None` means the repository's default (compiled in).
#[derive(Debug, Clone, Default)]
pub struct ConfigPaths {
    pub aircraft: Option<PathBuf>,
    pub tunnel: Option<PathBuf>,
    pub wind: Option<PathBuf>,
    pub simulation: Option<PathBuf>,
}

impl ConfigPaths {
    /// All four files from one folder (`aircraft.toml`, `tunnel.toml`, `wind.toml`,
    /// `simulation.toml`); a file missing from the folder falls back to the default, an entry
    /// that is no file is refused ([`aosoar_config::file_in`]).
    pub fn from_dir(dir: &Path) -> Result<Self, ConfigError> {
        let pick = |name: &str| aosoar_config::file_in(dir, name);
        Ok(Self {
            aircraft: pick("aircraft.toml")?,
            tunnel: pick("tunnel.toml")?,
            wind: pick("wind.toml")?,
            simulation: pick("simulation.toml")?,
        })
    }
}

fn read(
    path: &Option<PathBuf>,
    default: &str,
    default_name: &str,
) -> Result<(String, String), ConfigError> {
    match path {
        None => Ok((
            default.to_string(),
            format!("configs/{default_name} (built in)"),
        )),
        Some(p) => std::fs::read_to_string(p)
            .map(|t| (t, p.display().to_string()))
            .map_err(|e| ConfigError::new("", format!("cannot read the file: {e}")).in_file(p)),
    }
}

impl PlantConfig {
    /// The repository's configuration, as compiled in.
    pub fn default_config() -> Self {
        Self::load(&ConfigPaths::default()).expect("the built-in configuration is valid")
    }

    /// The built-in wind model of this tunnel and wind configuration (its slope bins are solved
    /// on first use and shared by every clone).
    pub fn builtin_wind(&self) -> Result<aosoar_wind::WindSource, ConfigError> {
        Ok(aosoar_wind::WindSource::from_arc(self.builtin_model()?))
    }

    /// The built-in wind model itself (gridded fields fall back to it outside their grids).
    pub fn builtin_model(&self) -> Result<std::sync::Arc<aosoar_wind::BuiltinWind>, ConfigError> {
        let model = aosoar_wind::BuiltinWind::new(self.tunnel.clone(), self.wind.clone())?;
        Ok(std::sync::Arc::new(model))
    }

    /// [`PlantConfig::load`] of a configuration folder (`ConfigPaths::from_dir`); a path that
    /// is not a folder is an error, not the built-in files (which stand in for missing ones).
    pub fn load_folder(dir: &Path) -> Result<Self, ConfigError> {
        if !dir.is_dir() {
            return Err(ConfigError::new(
                "config",
                format!("{} is not a folder of TOML files", dir.display()),
            ));
        }
        Self::load(&ConfigPaths::from_dir(dir)?)
    }

    /// Load and validate; an error names the file, the key and the allowed range.
    pub fn load(paths: &ConfigPaths) -> Result<Self, ConfigError> {
        let (text, origin) = read(&paths.aircraft, DEFAULT_AIRCRAFT, "aircraft.toml")?;
        let aircraft: AircraftConfig = from_toml_str(&text, &origin)?;
        aircraft.validate().map_err(|e| e.in_file(&origin))?;

        let (text, origin) = read(&paths.tunnel, DEFAULT_TUNNEL, "tunnel.toml")?;
        let tunnel: TunnelFile = from_toml_str(&text, &origin)?;
        tunnel
            .geometry
            .validate()
            .map_err(|e| e.in_table("geometry").in_file(&origin))?;
        let g = &tunnel.csv_grid;
        check_range("x_origin_m", g.x_origin_m, -100.0, 100.0)
            .and_then(|_| check_range("z_origin_m", g.z_origin_m, -100.0, 100.0))
            .map_err(|e| e.in_table("csv_grid").in_file(&origin))?;

        let (text, origin) = read(&paths.wind, DEFAULT_WIND, "wind.toml")?;
        let wind: WindParams = from_toml_str(&text, &origin)?;
        wind.validate().map_err(|e| e.in_file(&origin))?;

        // The wind is solved over the field's x range and the solver's domain (beyond its
        // outflow the wind is still air): the ramp lying flat must end inside both, with room for
        // the flow past the crest (1 m).
        let (x_top, _) = tunnel.geometry.ramp_top_edge(0.0);
        for (table, key, x_end) in [
            ("field", "x_min_m", wind.field.x_min_m),
            (
                "solver",
                "downstream_length_m",
                -wind.solver.downstream_length_m,
            ),
        ] {
            if x_top - 1.0 <= x_end {
                return Err(ConfigError::new(
                    key,
                    format!(
                        "the wind must reach at least 1 m past the ramp's top edge lying flat \
                         (x = {x_top:.2} m, tunnel.toml geometry.ramp_length_m and \
                         ramp_hinge_x_m), and it ends at x = {x_end} m"
                    ),
                )
                .in_table(table)
                .in_file(&origin));
            }
        }

        let (text, origin) = read(&paths.simulation, DEFAULT_SIMULATION, "simulation.toml")?;
        let sim: SimulationFile = from_toml_str(&text, &origin)?;
        sim.simulation
            .validate()
            .map_err(|e| e.in_table("simulation").in_file(&origin))?;

        Ok(Self {
            aircraft,
            tunnel: tunnel.geometry,
            csv_grid: tunnel.csv_grid,
            wind,
            simulation: sim.simulation,
        })
    }

    /// The fixed step, s.
    pub fn dt_s(&self) -> f64 {
        1.0 / self.simulation.tick_hz
    }
}

impl SimulationParams {
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("tick_hz", self.tick_hz, 50.0, 10_000.0)?;
        check_range("air_density_kgm3", self.air_density_kgm3, 0.5, 1.5)?;
        check_range("gravity_mps2", self.gravity_mps2, 9.0, 10.0)?;
        check_range("setpoint_margin_m", self.setpoint_margin_m, 0.0, 1.0)?;
        Ok(())
    }
}

impl AircraftConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        let m = &self.mass;
        let t = |e: ConfigError, table: &str| e.in_table(table);
        (|| {
            check_positive("mass_kg", m.mass_kg, 100.0)?;
            check_positive("ixx_kgm2", m.ixx_kgm2, 100.0)?;
            check_positive("iyy_kgm2", m.iyy_kgm2, 100.0)?;
            check_positive("izz_kgm2", m.izz_kgm2, 100.0)?;
            // A physical inertia tensor: Ixx Izz > Ixz^2 and the triangle inequalities.
            let bound = (m.ixx_kgm2 * m.izz_kgm2).sqrt();
            check_range("ixz_kgm2", m.ixz_kgm2, -bound, bound)?;
            // The error names the moment that exceeds the sum of the other two.
            let (a, b, c) = (m.ixx_kgm2, m.iyy_kgm2, m.izz_kgm2);
            let too_large = [
                ("ixx_kgm2", b + c < a),
                ("iyy_kgm2", a + c < b),
                ("izz_kgm2", a + b < c),
            ];
            if let Some((key, _)) = too_large.iter().find(|(_, exceeds)| *exceeds) {
                return Err(ConfigError::new(
                    *key,
                    format!(
                        "principal moments (ixx, iyy, izz) = ({a}, {b}, {c}) kg m^2 violate the \
                         triangle inequality: this one exceeds the sum of the other two"
                    ),
                ));
            }
            Ok(())
        })()
        .map_err(|e| t(e, "mass"))?;
        let g = &self.geometry;
        (|| {
            check_positive("wing_area_m2", g.wing_area_m2, 10.0)?;
            check_positive("span_m", g.span_m, 10.0)?;
            check_positive("mean_chord_m", g.mean_chord_m, 5.0)
        })()
        .map_err(|e| t(e, "geometry"))?;
        let a = &self.aero;
        (|| {
            check_range("cl0", a.cl0, -1.0, 1.5)?;
            check_range("cl_alpha_per_rad", a.cl_alpha_per_rad, 1.0, 7.0)?;
            check_range("cl_q", a.cl_q, 0.0, 30.0)?;
            check_range("cl_de_per_rad", a.cl_de_per_rad, -2.0, 2.0)?;
            check_range("cl_flap_per_rad", a.cl_flap_per_rad, -3.0, 3.0)?;
            check_range("stall_alpha_rad", a.stall_alpha_rad, 0.05, 0.6)?;
            check_range("stall_blend_per_rad", a.stall_blend_per_rad, 1.0, 500.0)?;
            check_range("cd0", a.cd0, 0.001, 0.5)?;
            check_range("induced_k", a.induced_k, 0.0, 1.0)?;
            check_range("cy_beta_per_rad", a.cy_beta_per_rad, -3.0, 0.0)?;
            check_range("cy_dr_per_rad", a.cy_dr_per_rad, -2.0, 2.0)?;
            check_range("cm0", a.cm0, -0.5, 0.5)?;
            check_range("cm_alpha_per_rad", a.cm_alpha_per_rad, -5.0, 0.0)?;
            check_range("cm_q", a.cm_q, -100.0, 0.0)?;
            check_range("cm_de_per_rad", a.cm_de_per_rad, -5.0, 0.0)?;
            check_range("cl_beta_per_rad", a.cl_beta_per_rad, -1.0, 0.2)?;
            check_range("cl_p", a.cl_p, -3.0, 0.0)?;
            check_range("cl_r", a.cl_r, -1.0, 1.0)?;
            check_range("cl_da_per_rad", a.cl_da_per_rad, 0.0, 2.0)?;
            check_range("cl_dr_per_rad", a.cl_dr_per_rad, -1.0, 1.0)?;
            check_range("cn_beta_per_rad", a.cn_beta_per_rad, 0.0, 1.0)?;
            check_range("cn_p", a.cn_p, -1.0, 1.0)?;
            check_range("cn_r", a.cn_r, -3.0, 0.0)?;
            check_range("cn_da_per_rad", a.cn_da_per_rad, -1.0, 1.0)?;
            check_range("cn_dr_per_rad", a.cn_dr_per_rad, -1.0, 0.0)
        })()
        .map_err(|e| t(e, "aero"))?;
        self.propulsion.validate().map_err(|e| t(e, "propulsion"))?;
        let act = &self.actuators;
        (|| {
            check_positive("servo_time_constant_s", act.servo_time_constant_s, 1.0)?;
            check_positive("servo_rate_limit_deg_s", act.servo_rate_limit_deg_s, 5000.0)?;
            check_positive("elevator_limit_deg", act.elevator_limit_deg, 60.0)?;
            check_positive("aileron_limit_deg", act.aileron_limit_deg, 60.0)?;
            check_positive("rudder_limit_deg", act.rudder_limit_deg, 60.0)?;
            check_positive("motor_time_constant_s", act.motor_time_constant_s, 2.0)
        })()
        .map_err(|e| t(e, "actuators"))?;
        let s = &self.sensors;
        (|| {
            check_range("gyro_noise_rad_s", s.gyro_noise_rad_s, 0.0, 1.0)?;
            check_range("gyro_bias_rad_s", s.gyro_bias_rad_s, 0.0, 1.0)?;
            check_range("accel_noise_mps2", s.accel_noise_mps2, 0.0, 10.0)?;
            check_range("accel_bias_mps2", s.accel_bias_mps2, 0.0, 10.0)?;
            check_range("airspeed_noise_mps", s.airspeed_noise_mps, 0.0, 5.0)?;
            check_range("mocap_noise_m", s.mocap_noise_m, 0.0, 0.5)?;
            check_range(
                "mocap_marker_baseline_m",
                s.mocap_marker_baseline_m,
                0.01,
                2.0,
            )?;
            check_range("mocap_rate_hz", s.mocap_rate_hz, 1.0, 5000.0)?;
            check_range("mocap_latency_s", s.mocap_latency_s, 0.0, 1.0)
        })()
        .map_err(|e| t(e, "sensors"))?;
        if self.collider.is_empty() {
            return Err(ConfigError::new("collider", "at least one box is needed"));
        }
        for (i, part) in self.collider.iter().enumerate() {
            for (k, h) in part.half_extents_m.iter().enumerate() {
                check_positive(&format!("collider[{i}].half_extents_m[{k}]"), *h, 5.0)?;
            }
            for (k, c) in part.center_m.iter().enumerate() {
                check_range(&format!("collider[{i}].center_m[{k}]"), *c, -5.0, 5.0)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_loads() {
        let c = PlantConfig::default_config();
        assert_eq!(c.aircraft.mass.mass_kg, 0.716);
        assert!((c.dt_s() - 0.002).abs() < 1e-15);
    }

    #[test]
    fn negative_mass_names_file_key_and_range() {
        let dir = std::env::temp_dir().join(format!("aosoar-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("aircraft.toml");
        let text = DEFAULT_AIRCRAFT.replace("mass_kg = 0.716", "mass_kg = -0.716");
        std::fs::write(&path, text).unwrap();
        let e = PlantConfig::load(&ConfigPaths::from_dir(&dir).unwrap()).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("aircraft.toml"), "{s}");
        assert_eq!(e.key, "mass.mass_kg");
        assert!(s.contains("(0, 100]"), "{s}");
    }

    #[test]
    fn unknown_key_is_an_error() {
        let text = DEFAULT_SIMULATION.replace("tick_hz", "tick_rate_hz");
        let r: Result<SimulationFile, _> = from_toml_str(&text, "simulation.toml");
        assert!(r.is_err());
    }

    /// A moment larger than the sum of the other two is named by its own key.
    #[test]
    fn the_moment_that_breaks_the_triangle_inequality_is_named() {
        for (key, moments) in [
            ("ixx_kgm2", [0.5, 0.1, 0.1]),
            ("iyy_kgm2", [0.1, 0.5, 0.1]),
            ("izz_kgm2", [0.1, 0.1, 0.5]),
        ] {
            let mut a = PlantConfig::load(&ConfigPaths::default()).unwrap().aircraft;
            [a.mass.ixx_kgm2, a.mass.iyy_kgm2, a.mass.izz_kgm2] = moments;
            a.mass.ixz_kgm2 = 0.0;
            let e = a.validate().unwrap_err();
            assert_eq!(e.key, format!("mass.{key}"), "{e}");
        }
    }
}
