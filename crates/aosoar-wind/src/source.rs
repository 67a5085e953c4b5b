//! The one interface every mean wind field implements, and the shared handle the plant, the
//! equilibria, the standby search and the env hold.
//!
//! A field of this tunnel is 2-D (x-z) and linear in the jet speed, so a [`WindField`] is a family
//! of fields at unit jet speed, one per node along the ramp's slope, linear between neighbouring
//! nodes; the built-in model has a node per slope bin (solved when first asked for), a set of
//! gridded fields a node per field. The mean wind at a point and time is the blend at the slope
//! of that time, times the jet speed of that time (the task's schedules give both); the sampler
//! ([`crate::WindSampler`]) does the lookup and laps the nozzle's side layers over it, and Dryden
//! turbulence is laid over any field by the plant.

use crate::field::Field;
use crate::params::WindParams;
use aosoar_config::TunnelGeometry;
use std::sync::Arc;

/// A mean wind field of the tunnel (tunnel frame, see `aosoar-config`).
pub trait WindField: Send + Sync {
    /// The tunnel the field is placed in (the sampler's side layers come from its nozzle).
    fn geometry(&self) -> &TunnelGeometry;

    /// The wind parameters (side layers, turbulence intensities) laid over the field.
    fn params(&self) -> &WindParams;

    /// The node at or below `slope_deg` and the weight of the node above it (0 on a node).
    fn bracket(&self, slope_deg: f64) -> (i64, f64);

    /// [`WindField::bracket`] at a jet speed too (m/s): what the sampler asks. A field whose
    /// nodes are at several jet speeds (a set of fields at one slope) brackets the jet speed;
    /// every other field ignores it (its nodes are at unit jet speed, the wind linear in it).
    fn bracket_at(&self, slope_deg: f64, _jet_speed_mps: f64) -> (i64, f64) {
        self.bracket(slope_deg)
    }

    /// Node `k`'s field at unit jet speed.
    fn node(&self, k: i64) -> Arc<Field>;

    /// The slopes the field holds data for, deg (lowest, highest); outside them `bracket` clamps.
    fn slope_range_deg(&self) -> (f64, f64);

    /// Where the field holds its own data at `slope_deg`: ((x_min, x_max), (z_min, z_max)) in the
    /// tunnel frame, m; None: everywhere (the built-in model covers the hall).
    fn coverage(&self, _slope_deg: f64) -> Option<((f64, f64), (f64, f64))> {
        None
    }

    /// The slopes of the nodes that hold their own data (deg); empty for the built-in model.
    fn node_slopes_deg(&self) -> Vec<f64> {
        vec![]
    }

    /// Make ready every node that slopes in `lo_deg..=hi_deg` use, so that no flight waits later.
    fn presolve(&self, _lo_deg: f64, _hi_deg: f64) {}

    /// One line for logs and errors: what the field is.
    fn describe(&self) -> String;
}

/// A shared, cheap-to-clone handle on a [`WindField`].
#[derive(Clone)]
pub struct WindSource(Arc<dyn WindField>);

impl WindSource {
    pub fn new(field: impl WindField + 'static) -> Self {
        Self(Arc::new(field))
    }

    pub fn from_arc<T: WindField + 'static>(field: Arc<T>) -> Self {
        Self(field)
    }

    pub fn field(&self) -> &dyn WindField {
        self.0.as_ref()
    }

    /// [`WindField::presolve`].
    pub fn presolve(&self, lo_deg: f64, hi_deg: f64) {
        self.0.presolve(lo_deg, hi_deg);
    }

    /// Whether two handles share one field.
    pub fn ptr_eq(&self, other: &WindSource) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl std::fmt::Debug for WindSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "WindSource({})", self.0.describe())
    }
}
