//! Configuration plumbing shared by every AOSoar crate: one error type that names the file, the key
//! and the allowed range; range checks; TOML loading; and the tunnel geometry, which both the wind
//! model and the world geometry read.
//!
//! Frame (used everywhere in AOSoar, "tunnel frame"): origin at the nozzle exit plane, on the jet's
//! centre line, at the height of the nozzle's lower lip; x points upstream (into the wind), z up,
//! y = z × x (to the left, seen from an aircraft facing the wind). Metres, seconds, radians unless
//! a name says otherwise (`slope_deg`).

mod geometry;

pub use geometry::{SLOPE_RANGE_DEG, TunnelGeometry};

use serde::de::DeserializeOwned;
use std::fmt;
use std::path::Path;

/// A configuration value that cannot be used, with where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The file the value was read from, when there is one.
    pub file: Option<String>,
    /// Dotted key, e.g. `aircraft.mass_kg`.
    pub key: String,
    /// What is wrong, including the allowed range where there is one.
    pub message: String,
    /// The values the key allows, where the check knows them (also in `message`).
    pub allowed: Option<Allowed>,
}

/// The values a configuration key allows.
#[derive(Debug, Clone, PartialEq)]
pub enum Allowed {
    /// From `min` to `max` (`min` itself excluded where `min_exclusive`).
    Range {
        min: f64,
        max: f64,
        min_exclusive: bool,
    },
    /// One of these names.
    OneOf(Vec<String>),
}

impl ConfigError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: None,
            key: key.into(),
            message: message.into(),
            allowed: None,
        }
    }

    /// Say which values the key allows.
    pub fn allowing(mut self, allowed: Allowed) -> Self {
        self.allowed = Some(allowed);
        self
    }

    /// Attach the file name (keeps an already attached one).
    pub fn in_file(mut self, file: impl AsRef<Path>) -> Self {
        if self.file.is_none() {
            self.file = Some(file.as_ref().display().to_string());
        }
        self
    }

    /// Prefix the key with the table it sits in (`"aircraft"` + `"mass_kg"`).
    pub fn in_table(mut self, table: &str) -> Self {
        if !table.is_empty() {
            self.key = if self.key.is_empty() {
                table.to_string()
            } else {
                format!("{table}.{}", self.key)
            };
        }
        self
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // An error of the whole file (it cannot be read or parsed) has no key to name.
        match (&self.file, self.key.is_empty()) {
            (Some(file), false) => write!(f, "{file}: {}: {}", self.key, self.message),
            (Some(file), true) => write!(f, "{file}: {}", self.message),
            (None, _) => write!(f, "{}: {}", self.key, self.message),
        }
    }
}

impl std::error::Error for ConfigError {}

/// `min <= value <= max`, finite. The error names the key, the value and the range.
pub fn check_range(key: &str, value: f64, min: f64, max: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("{value} is outside the allowed range [{min}, {max}]"),
        )
        .allowing(Allowed::Range {
            min,
            max,
            min_exclusive: false,
        }))
    }
}

/// `value > 0`, finite, and at most `max`.
pub fn check_positive(key: &str, value: f64, max: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("{value} is outside the allowed range (0, {max}]"),
        )
        .allowing(Allowed::Range {
            min: 0.0,
            max,
            min_exclusive: true,
        }))
    }
}

/// Parse a TOML document into `T`; an error names `origin` (a file name or `"<string>"`) and the key.
pub fn from_toml_str<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let key = e
            .span()
            .map(|s| {
                // Name the key the parser stopped on: the text of the offending line up to '='.
                let start = text[..s.start].rfind('\n').map_or(0, |i| i + 1);
                let line = &text[start..text[start..].find('\n').map_or(text.len(), |i| start + i)];
                line.split('=').next().unwrap_or("").trim().to_string()
            })
            .unwrap_or_default();
        ConfigError {
            file: Some(origin.to_string()),
            key,
            message: e.message().to_string(),
            allowed: None,
        }
    })
}

/// Read and parse a TOML file into `T`.
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new("", format!("cannot read the file: {e}")).in_file(path))?;
    from_toml_str(&text, &path.display().to_string())
}

/// The files of a configuration folder (a copy of `configs/`) the Rust crates read; a file
/// missing from a folder falls back to the built-in one. `tasks/` is a folder of its own.
pub const CONFIG_FILES: [&str; 6] = [
    "aircraft.toml",
    "tunnel.toml",
    "wind.toml",
    "simulation.toml",
    "controller.toml",
    "observation.toml",
];

/// The built-in `configs/tunnel.toml` (compiled in: the one copy of the defaults).
pub const BUILTIN_TUNNEL_TOML: &str = include_str!("../../../configs/tunnel.toml");

/// The repository's `configs/` folder: `$AOSOAR_CONFIG_DIR` if set, else the one in this checkout.
pub fn config_dir() -> std::path::PathBuf {
    match std::env::var_os("AOSOAR_CONFIG_DIR") {
        Some(dir) => dir.into(),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs"),
    }
}

/// The shared CFD fields of the tunnel (tests and calibration only, never copied into the
/// repository): `$AOSOAR_CFD_DIR` if set, else `../shared/data/ojf-cfd` beside this checkout.
pub fn cfd_dir() -> std::path::PathBuf {
    match std::env::var_os("AOSOAR_CFD_DIR") {
        Some(dir) => dir.into(),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/ojf-cfd"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_error_names_key_and_range() {
        let e = check_range("tunnel.slope_deg", 50.0, 0.0, 45.0)
            .unwrap_err()
            .in_file("configs/tunnel.toml");
        let s = e.to_string();
        assert!(s.contains("configs/tunnel.toml"), "{s}");
        assert!(s.contains("tunnel.slope_deg"), "{s}");
        assert!(s.contains("[0, 45]"), "{s}");
    }

    #[test]
    fn nan_is_out_of_every_range() {
        assert!(check_range("k", f64::NAN, -1e300, 1e300).is_err());
        assert!(check_positive("k", f64::NAN, 1.0).is_err());
        assert!(check_positive("k", 0.0, 1.0).is_err());
    }

    #[test]
    fn toml_type_error_names_file_and_key() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            mass_kg: f64,
        }
        let e = from_toml_str::<T>("mass_kg = \"heavy\"\n", "a.toml").unwrap_err();
        assert_eq!(e.file.as_deref(), Some("a.toml"));
        assert_eq!(e.key, "mass_kg");
    }
}
