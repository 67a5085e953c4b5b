//! Piecewise-linear schedules of a condition (jet speed or slope) against time; a step is two
//! knots at the same time.

use aosoar_config::ConfigError;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Schedule {
    /// (time s, value) knots, time non-decreasing.
    knots: Vec<(f64, f64)>,
}

impl Schedule {
    pub fn constant(value: f64) -> Self {
        Self {
            knots: vec![(0.0, value)],
        }
    }

    /// Knots `(t, value)`; times must be finite and non-decreasing, values finite and within
    /// `[min, max]`. `key` names the schedule in errors.
    pub fn new(knots: Vec<(f64, f64)>, key: &str, min: f64, max: f64) -> Result<Self, ConfigError> {
        if knots.is_empty() {
            return Err(ConfigError::new(
                key,
                "needs at least one (time, value) knot",
            ));
        }
        for (i, (t, v)) in knots.iter().enumerate() {
            if !t.is_finite() || *t < 0.0 {
                return Err(ConfigError::new(
                    format!("{key}[{i}]"),
                    format!("time {t} must be finite and >= 0"),
                ));
            }
            if !(v.is_finite() && *v >= min && *v <= max) {
                return Err(ConfigError::new(
                    format!("{key}[{i}]"),
                    format!("{v} is outside the allowed range [{min}, {max}]"),
                )
                .allowing(aosoar_config::Allowed::Range {
                    min,
                    max,
                    min_exclusive: false,
                }));
            }
            if i > 0 && *t < knots[i - 1].0 {
                return Err(ConfigError::new(
                    format!("{key}[{i}]"),
                    "times must not decrease",
                ));
            }
        }
        Ok(Self { knots })
    }

    pub fn value(&self, t: f64) -> f64 {
        let k = &self.knots;
        if t <= k[0].0 {
            return k[0].1;
        }
        // Last knot at or before t (a step's later knot wins).
        let i = k.partition_point(|&(tk, _)| tk <= t) - 1;
        if i + 1 >= k.len() {
            return k[i].1;
        }
        let (t0, v0) = k[i];
        let (t1, v1) = k[i + 1];
        if t1 <= t0 {
            v1
        } else {
            v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        }
    }

    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_and_steps() {
        let s = Schedule::new(
            vec![(0.0, 8.5), (10.0, 9.5), (20.0, 9.5), (20.0, 8.0)],
            "jet",
            0.0,
            30.0,
        )
        .unwrap();
        assert_eq!(s.value(-1.0), 8.5);
        assert!((s.value(5.0) - 9.0).abs() < 1e-12);
        assert_eq!(s.value(15.0), 9.5);
        assert_eq!(s.value(20.0), 8.0);
        assert_eq!(s.value(100.0), 8.0);
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(Schedule::new(vec![], "k", 0.0, 1.0).is_err());
        assert!(Schedule::new(vec![(1.0, 0.5), (0.5, 0.5)], "k", 0.0, 1.0).is_err());
        let e = Schedule::new(vec![(0.0, 50.0)], "slope_deg", 0.0, 45.0).unwrap_err();
        assert!(e.to_string().contains("[0, 45]"));
    }
}
