//! Propulsion: the throttle command's way to thrust, in one of two models
//! (`[propulsion] model` in `configs/aircraft.toml`).
//!
//! * `chain` (the default): the drive train as it is built. The command becomes a servo pulse;
//!   the ESC ([`esc`]) switches the motor off below its start pulse and sets the PWM duty; the
//!   motor on its battery ([`motor`]) turns duty and shaft speed into torque; the propeller
//!   ([`propeller`], a blade-element estimate over the driven, freewheeling and braked range)
//!   turns shaft speed and airspeed into thrust and torque; the rotor's speed follows from the
//!   torque balance with its inertia ([`rotor`]). The idle rotor is held by dry friction until
//!   the airflow turns it (the paper's sink-rate rise near 9.8 m/s: the non-folding propeller
//!   starts windmilling); the turning rotor's drag is the blade elements' scaled by the fitted
//!   `windmilling_drag_factor` (docs/physics.md: the estimate alone misses the paper's polar).
//! * `curve`: one curve of thrust against throttle and airspeed, with the rotor speed
//!   proportional to the throttle and an empirical windmilling drag ([`curve`]).
//!
//! The thrust line is the body x axis through the centre of gravity.

pub mod curve;
pub mod esc;
pub mod motor;
pub mod propeller;
pub mod rotor;

use aosoar_config::{ConfigError, check_positive, check_range};
use serde::Deserialize;

pub use curve::{CurveParams, CurvePropeller};
pub use esc::{Esc, EscDrive, EscParams};
pub use motor::{Motor, MotorParams};
pub use propeller::{BladeParams, Propeller};
pub use rotor::Rotor;

/// Which propulsion model flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PropulsionModel {
    Chain,
    Curve,
}

/// `[propulsion.rotor]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorParams {
    /// Propeller, hub and the motor's rotating bell about the shaft, kg m^2.
    pub inertia_kgm2: f64,
}

/// `[propulsion]` of `configs/aircraft.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropulsionParams {
    pub model: PropulsionModel,
    pub diameter_m: f64,
    /// The turning rotor's drag over the blade elements' estimate of it (`chain`).
    pub windmilling_drag_factor: f64,
    pub esc: EscParams,
    pub motor: MotorParams,
    pub propeller: BladeParams,
    pub rotor: RotorParams,
    pub curve: CurveParams,
}

impl PropulsionParams {
    /// Range checks; keys relative to `propulsion`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("diameter_m", self.diameter_m, 2.0)?;
        check_range(
            "windmilling_drag_factor",
            self.windmilling_drag_factor,
            1.0,
            10.0,
        )?;
        let e = &self.esc;
        (|| {
            check_range("command_zero_us", e.command_zero_us, 500.0, 2500.0)?;
            check_range(
                "command_full_us",
                e.command_full_us,
                e.command_zero_us + 100.0,
                2500.0,
            )?;
            check_range("start_us", e.start_us, 500.0, 2500.0)?;
            check_range("full_us", e.full_us, e.start_us + 100.0, 2500.0)
        })()
        .map_err(|e| e.in_table("esc"))?;
        let m = &self.motor;
        (|| {
            check_positive("kv_rpm_per_v", m.kv_rpm_per_v, 10_000.0)?;
            check_positive("winding_resistance_ohm", m.winding_resistance_ohm, 10.0)?;
            check_positive("current_limit_a", m.current_limit_a, 500.0)?;
            check_range("friction_torque_nm", m.friction_torque_nm, 0.0, 1.0)?;
            check_positive("battery_voltage_v", m.battery_voltage_v, 100.0)?;
            check_range(
                "battery_resistance_ohm",
                m.battery_resistance_ohm,
                0.0,
                10.0,
            )
        })()
        .map_err(|e| e.in_table("motor"))?;
        let b = &self.propeller;
        (|| {
            if !(1..=8).contains(&b.blades) {
                return Err(ConfigError::new(
                    "blades",
                    format!("{} must be 1-8", b.blades),
                ));
            }
            check_positive("pitch_m", b.pitch_m, 2.0)?;
            check_range("hub_radius_fraction", b.hub_radius_fraction, 0.0, 0.5)?;
            let (s, c) = (&b.stations_r_over_radius, &b.chord_over_radius);
            if s.len() < 2 || s.len() != c.len() {
                return Err(ConfigError::new(
                    "chord_over_radius",
                    format!(
                        "needs one chord per station and at least two ({} stations, {} chords)",
                        s.len(),
                        c.len()
                    ),
                ));
            }
            for (k, (x, y)) in s.iter().zip(c).enumerate() {
                check_range(&format!("stations_r_over_radius[{k}]"), *x, 0.0, 1.0)?;
                check_positive(&format!("chord_over_radius[{k}]"), *y, 1.0)?;
                if k > 0 && *x <= s[k - 1] {
                    return Err(ConfigError::new(
                        "stations_r_over_radius",
                        "must increase".to_string(),
                    ));
                }
            }
            check_positive("lift_slope_per_rad", b.lift_slope_per_rad, 10.0)?;
            check_range("zero_lift_alpha_deg", b.zero_lift_alpha_deg, -15.0, 5.0)?;
            check_positive("cd_min", b.cd_min, 0.5)?;
            check_range("cd_rise_per_rad2", b.cd_rise_per_rad2, 0.0, 20.0)?;
            check_positive("stall_alpha_deg", b.stall_alpha_deg, 45.0)?;
            check_positive("flat_plate_cn", b.flat_plate_cn, 3.0)
        })()
        .map_err(|e| e.in_table("propeller"))?;
        check_positive("rotor.inertia_kgm2", self.rotor.inertia_kgm2, 1.0)?;
        let p = &self.curve;
        (|| {
            check_range("ct0", p.ct0, 0.0, 0.5)?;
            check_range("j_zero_thrust", p.j_zero_thrust, 0.1, 3.0)?;
            check_range("cq0", p.cq0, 0.0, 0.1)?;
            check_range("cq_shape_exponent", p.cq_shape_exponent, 0.0, 2.0)?;
            check_positive("max_rev_per_s", p.max_rev_per_s, 2000.0)?;
            check_range(
                "esc_start_throttle_pct",
                p.esc_start_throttle_pct,
                0.0,
                50.0,
            )?;
            check_range("windmill_onset_mps", p.windmill_onset_mps, 0.0, 50.0)?;
            check_positive("windmill_onset_width_mps", p.windmill_onset_width_mps, 10.0)?;
            check_range("cd_windmill", p.cd_windmill, 0.0, 2.0)?;
            check_range(
                "windmill_unload_speed_exponent",
                p.windmill_unload_speed_exponent,
                0.5,
                16.0,
            )?;
            check_range(
                "windmill_unload_exponent",
                p.windmill_unload_exponent,
                0.5,
                4.0,
            )
        })()
        .map_err(|e| e.in_table("curve"))
    }
}

/// The propulsion of one aircraft in air of one density, its constants taken once.
#[derive(Debug, Clone)]
pub enum Propulsion {
    Chain(Rotor),
    Curve(CurvePropeller),
}

impl Propulsion {
    pub fn new(p: &PropulsionParams, rho: f64) -> Self {
        match p.model {
            PropulsionModel::Chain => Propulsion::Chain(Rotor {
                esc: Esc::new(&p.esc),
                motor: Motor::new(&p.motor),
                propeller: Propeller::new(
                    &p.propeller,
                    p.diameter_m,
                    p.windmilling_drag_factor,
                    rho,
                ),
                inertia_kgm2: p.rotor.inertia_kgm2,
            }),
            PropulsionModel::Curve => Propulsion::Curve(CurvePropeller::new(
                &curve::PropulsionParams {
                    diameter_m: p.diameter_m,
                    curve: p.curve.clone(),
                },
                rho,
            )),
        }
    }

    /// Thrust along body x (N, negative: drag) and the propeller's torque about the shaft (N m,
    /// positive resisting a driving motor) at throttle `throttle` (the ESC's input, 0..1), rotor
    /// speed `rev_per_s` (the `chain` model's state; the `curve` model derives it from the
    /// throttle) and axial airspeed `v_mps`.
    #[inline]
    pub fn thrust_torque(&self, throttle: f64, rev_per_s: f64, v_mps: f64) -> (f64, f64) {
        match self {
            Propulsion::Chain(r) => r.propeller.thrust_torque(rev_per_s, v_mps),
            Propulsion::Curve(c) => c.thrust_torque(throttle, v_mps),
        }
    }

    /// The rotor speed after one tick (the `chain` model); the `curve` model has none (0).
    #[inline]
    pub fn step_rotor(&self, throttle: f64, rev_per_s: f64, v_mps: f64, dt_s: f64) -> f64 {
        match self {
            Propulsion::Chain(r) => r.step(throttle, rev_per_s, v_mps, dt_s),
            Propulsion::Curve(_) => 0.0,
        }
    }

    /// The rotor speed a steady flight at this throttle and axial airspeed settles at.
    pub fn steady_rev_per_s(&self, throttle: f64, v_mps: f64) -> f64 {
        match self {
            Propulsion::Chain(r) => r.steady_rev_per_s(throttle, v_mps),
            Propulsion::Curve(_) => 0.0,
        }
    }

    /// The throttle the motor receives (0..1): the `chain` model's ESC duty cycle, the `curve`
    /// model's throttle above its start threshold, rescaled.
    #[inline]
    pub fn motor_throttle(&self, throttle: f64) -> f64 {
        match self {
            Propulsion::Chain(r) => r.esc.duty(throttle),
            Propulsion::Curve(c) => c.motor_throttle(throttle),
        }
    }

    /// Run the `chain` model's motor on a battery of `volts` (open circuit); the `curve` model
    /// has no battery (the plant scales its throttle instead, `faults::PlantFaults`).
    pub fn set_battery_voltage(&mut self, volts: f64) {
        if let Propulsion::Chain(r) = self {
            r.motor.set_battery_voltage(volts);
        }
    }

    /// Whether the motor's command is lagged by `actuators.motor_time_constant_s` (the `curve`
    /// model) or goes straight to the ESC, the rotor's inertia making the lag (`chain`).
    pub fn lagged_command(&self) -> bool {
        matches!(self, Propulsion::Curve(_))
    }
}
