//! The throttle command on its way to the motor: the autopilot's command as a servo pulse, and
//! the ESC that reads the pulse. The ESC switches the motor off below its start pulse and maps
//! its range onto the PWM duty cycle; how it drives the motor between PWM pulses is its drive
//! mode ([`EscDrive`]).

use serde::Deserialize;

/// How the ESC drives the motor between PWM pulses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EscDrive {
    /// Diode recovery: no current flows while the applied voltage is below the motor's back-EMF,
    /// so the motor adds no torque until its drive beats the speed the airflow spins it at.
    Freewheeling,
    /// Complementary PWM ("damped light"): the bridge also sinks current, so the motor is driven
    /// towards the speed the duty cycle commands, braking a rotor that spins faster.
    Braking,
}

/// `[propulsion.esc]` of `configs/aircraft.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EscParams {
    /// The pulse the autopilot sends at 0 % and at 100 % throttle, us.
    pub command_zero_us: f64,
    pub command_full_us: f64,
    /// The ESC's throttle range: the motor is off below `start_us`, at full duty from `full_us`.
    pub start_us: f64,
    pub full_us: f64,
    pub drive: EscDrive,
}

/// The ESC of one aircraft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Esc {
    zero_us: f64,
    us_per_throttle: f64,
    start_us: f64,
    duty_per_us: f64,
    pub drive: EscDrive,
}

impl Esc {
    pub fn new(p: &EscParams) -> Self {
        Self {
            zero_us: p.command_zero_us,
            us_per_throttle: p.command_full_us - p.command_zero_us,
            start_us: p.start_us,
            duty_per_us: 1.0 / (p.full_us - p.start_us),
            drive: p.drive,
        }
    }

    /// The servo pulse (us) for a throttle command (0..1).
    #[inline]
    pub fn pulse_us(&self, throttle: f64) -> f64 {
        self.zero_us + throttle.clamp(0.0, 1.0) * self.us_per_throttle
    }

    /// The PWM duty cycle (0..1) the ESC applies for a throttle command (0..1): zero below the
    /// start pulse, what the motor "receives".
    #[inline]
    pub fn duty(&self, throttle: f64) -> f64 {
        ((self.pulse_us(throttle) - self.start_us) * self.duty_per_us).clamp(0.0, 1.0)
    }

    /// The highest throttle command (0..1) that leaves the motor off.
    pub fn dead_command(&self) -> f64 {
        ((self.start_us - self.zero_us) / self.us_per_throttle).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn esc() -> Esc {
        Esc::new(&EscParams {
            command_zero_us: 1110.0,
            command_full_us: 1900.0,
            start_us: 1148.0,
            full_us: 1832.0,
            drive: EscDrive::Freewheeling,
        })
    }

    /// BLHeli's default range read with the reference airframe's pulses: the first 4.8 % of the
    /// command leave the motor off, and the duty saturates at 91.4 %.
    #[test]
    fn the_start_pulse_is_a_dead_zone_of_the_command() {
        let e = esc();
        assert!((e.dead_command() - 38.0 / 790.0).abs() < 1e-12);
        assert_eq!(e.duty(0.0), 0.0);
        assert_eq!(e.duty(0.048), 0.0);
        assert!(e.duty(0.05) > 0.0);
        assert_eq!(e.duty(0.92), 1.0);
        assert!((e.pulse_us(0.5) - 1505.0).abs() < 1e-12);
        let mut last = 0.0;
        for i in 0..=100 {
            let d = e.duty(i as f64 / 100.0);
            assert!(d >= last);
            last = d;
        }
    }
}
