//! The Open Jet Facility with the soaring ramp, in the tunnel frame (see the crate docs).
//! Values come from `configs/tunnel.toml`, where each carries its unit and source.

use crate::{ConfigError, check_positive, check_range};
use serde::Deserialize;

/// Where the nozzle, the floor, the ramp and the hall are.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunnelGeometry {
    /// Nozzle exit height (z from 0 to this), m.
    pub nozzle_height_m: f64,
    /// Nozzle exit width (y from -w/2 to w/2), m.
    pub nozzle_width_m: f64,
    /// Height of the nozzle's lower lip above the hall floor, m (the floor is at z = -this).
    pub lip_height_m: f64,
    /// Depth of the nozzle block upstream of the exit plane, m (it fills x in [0, depth]).
    pub nozzle_block_depth_m: f64,
    /// Ramp plate length from hinge to top edge, m.
    pub ramp_length_m: f64,
    /// Ramp plate width (spanwise, centred on y = 0), m.
    pub ramp_width_m: f64,
    /// Ramp plate thickness, m (below its upper surface).
    pub ramp_thickness_m: f64,
    /// x of the ramp's hinge (on the lower lip's height, z = 0), m; 0 = at the nozzle exit.
    pub ramp_hinge_x_m: f64,
    /// Hall extent downstream of the nozzle exit, m (the hall ends at x = -this).
    pub hall_length_m: f64,
    /// Hall width, m (y from -w/2 to w/2).
    pub hall_width_m: f64,
    /// Hall height above the floor, m.
    pub hall_height_m: f64,
}

impl TunnelGeometry {
    /// Check every value; the error names the key and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("nozzle_height_m", self.nozzle_height_m, 10.0)?;
        check_positive("nozzle_width_m", self.nozzle_width_m, 10.0)?;
        check_range("lip_height_m", self.lip_height_m, 0.0, 5.0)?;
        check_range("nozzle_block_depth_m", self.nozzle_block_depth_m, 0.1, 20.0)?;
        check_positive("ramp_length_m", self.ramp_length_m, 10.0)?;
        check_positive("ramp_width_m", self.ramp_width_m, 10.0)?;
        check_positive("ramp_thickness_m", self.ramp_thickness_m, 0.5)?;
        check_range("ramp_hinge_x_m", self.ramp_hinge_x_m, -5.0, 0.0)?;
        check_range("hall_length_m", self.hall_length_m, 2.0, 100.0)?;
        check_range(
            "hall_width_m",
            self.hall_width_m,
            self.nozzle_width_m.max(self.ramp_width_m),
            100.0,
        )?;
        check_range(
            "hall_height_m",
            self.hall_height_m,
            self.lip_height_m + self.nozzle_height_m,
            100.0,
        )?;
        // The jet must flow over the ramp at every slope a flight may set (0-45 deg): its top
        // edge stays below the nozzle's upper lip, and inside the hall.
        let (_, z_top) = self.ramp_top_edge(crate::SLOPE_RANGE_DEG.1);
        if z_top >= self.nozzle_height_m {
            return Err(ConfigError::new(
                "ramp_length_m",
                format!(
                    "{} m puts the top edge {z_top:.2} m high at {} deg, at or above the nozzle's \
                     upper lip (nozzle_height_m = {} m): at most {:.2} m",
                    self.ramp_length_m,
                    crate::SLOPE_RANGE_DEG.1,
                    self.nozzle_height_m,
                    self.nozzle_height_m / crate::SLOPE_RANGE_DEG.1.to_radians().sin()
                ),
            ));
        }
        let (x_top, _) = self.ramp_top_edge(0.0);
        if x_top <= -self.hall_length_m {
            return Err(ConfigError::new(
                "ramp_length_m",
                format!(
                    "the ramp ({} m from the hinge at x = {} m) reaches past the hall's end \
                     (hall_length_m = {} m)",
                    self.ramp_length_m, self.ramp_hinge_x_m, self.hall_length_m
                ),
            ));
        }
        Ok(())
    }

    /// `(x, z)` of the ramp's top edge for a slope in degrees: the hinge plus the plate's length
    /// along the slope, rising downstream (towards -x).
    pub fn ramp_top_edge(&self, slope_deg: f64) -> (f64, f64) {
        let s = slope_deg.to_radians();
        (
            self.ramp_hinge_x_m - self.ramp_length_m * s.cos(),
            self.ramp_length_m * s.sin(),
        )
    }

    /// Height of the ramp's upper surface at `x` (None where the ramp is not below `x`).
    pub fn ramp_surface_z(&self, x: f64, slope_deg: f64) -> Option<f64> {
        let (x_top, _) = self.ramp_top_edge(slope_deg);
        if x <= self.ramp_hinge_x_m && x >= x_top {
            Some((self.ramp_hinge_x_m - x) * slope_deg.to_radians().tan())
        } else {
            None
        }
    }

    /// Floor height (z), m.
    pub fn floor_z(&self) -> f64 {
        -self.lip_height_m
    }
}

/// Allowed ramp slopes, deg (validated wherever a slope is set).
pub const SLOPE_RANGE_DEG: (f64, f64) = (0.0, 45.0);

#[cfg(test)]
mod tests {
    use super::*;

    fn ojf() -> TunnelGeometry {
        TunnelGeometry {
            nozzle_height_m: 2.85,
            nozzle_width_m: 2.85,
            lip_height_m: 0.55,
            nozzle_block_depth_m: 3.0,
            ramp_length_m: 2.44,
            ramp_width_m: 2.44,
            ramp_thickness_m: 0.018,
            ramp_hinge_x_m: 0.0,
            hall_length_m: 14.0,
            hall_width_m: 13.0,
            hall_height_m: 8.0,
        }
    }

    #[test]
    fn top_edge_lies_on_the_plate() {
        let g = ojf();
        let (x, z) = g.ramp_top_edge(23.2);
        assert!((x.hypot(z) - 2.44).abs() < 1e-12);
        assert!((z / -x - 23.2f64.to_radians().tan()).abs() < 1e-12);
        let zs = g.ramp_surface_z(x, 23.2).unwrap();
        assert!((zs - z).abs() < 1e-12);
        assert!(g.ramp_surface_z(x - 0.01, 23.2).is_none());
    }

    #[test]
    fn validate_rejects_negative_length() {
        let mut g = ojf();
        assert!(g.validate().is_ok());
        g.ramp_length_m = -1.0;
        let e = g.validate().unwrap_err();
        assert_eq!(e.key, "ramp_length_m");
    }

    #[test]
    fn validate_keeps_the_top_edge_under_the_upper_lip_at_every_slope() {
        // 2.85 m of nozzle: at 45 deg the plate may be at most 2.85 / sin 45 = 4.03 m long.
        let mut g = ojf();
        g.ramp_length_m = 4.0;
        assert!(g.validate().is_ok());
        g.ramp_length_m = 4.1;
        let e = g.validate().unwrap_err();
        assert_eq!(e.key, "ramp_length_m");
        assert!(e.message.contains("at most 4.03 m"), "{}", e.message);
        g.ramp_length_m = 2.44;
        g.hall_length_m = 2.0;
        assert!(
            g.validate()
                .unwrap_err()
                .message
                .contains("past the hall's end")
        );
    }
}
