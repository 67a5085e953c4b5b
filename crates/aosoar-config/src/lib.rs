//! Configuration plumbing shared by every AOSoar crate: one error type that names the file, the key
//! and the allowed range; range checks; TOML loading; and the tunnel geometry, which both the wind
//! model and the world geometry read.
//!
//! Frame (used everywhere in AOSoar, "tunnel frame"): origin at the nozzle exit plane, on the jet's
//! centre line, at the height of the nozzle's lower lip; x points upstream (into the wind), z up,
//! y = z × x (to the left, seen from an aircraft facing the wind). Metres, seconds, radians unless
//! a name says otherwise (`slope_deg`).

mod geometry;
pub mod strict;

pub use geometry::{SLOPE_RANGE_DEG, TunnelGeometry};

use serde::de::DeserializeOwned;
use std::fmt;
use std::path::{Path, PathBuf};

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
    let value: T = parse_toml(text, origin)?;
    // The second, strict reading refuses arrays longer than the fixed-length arrays they fill
    // (the first one drops the extra elements).
    if let Ok(doc) = toml::from_str::<toml::Value>(text)
        && let Err(e) = T::deserialize(strict::Strict {
            value: &doc,
            key: String::new(),
        })
        && e.length
    {
        return Err(ConfigError {
            file: Some(origin.to_string()),
            key: e.key,
            message: e.message,
            allowed: None,
        });
    }
    Ok(value)
}

fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| {
            let start = text[..s.start].rfind('\n').map_or(0, |i| i + 1);
            text[start..text[start..].find('\n').map_or(text.len(), |i| start + i)].trim()
        });
        // A missing key is reported on the table that lacks it (the whole file for the top
        // level): name the key itself, under that table's header if the span starts on one.
        let missing = e
            .message()
            .split_once("missing field `")
            .and_then(|(_, rest)| rest.split_once('`'))
            .map(|(field, _)| field.to_string());
        // The top level's span is empty, at the file's start.
        let whole_file = e.span().is_some_and(|s| s.start == 0 && s.end == 0);
        let header = line
            .filter(|l| !whole_file && l.starts_with('[') && !l.starts_with("[["))
            .map(|l| {
                l.trim_start_matches('[')
                    .split(']')
                    .next()
                    .unwrap_or("")
                    .trim()
            });
        let key = match (missing, header) {
            (Some(field), Some(table)) if !table.is_empty() => format!("{table}.{field}"),
            (Some(field), _) => field,
            // Else the key the parser stopped on: the offending line up to '=' (none on a
            // comment or a blank line).
            (None, _) => line
                .filter(|l| !l.starts_with('#'))
                .map(|l| l.split('=').next().unwrap_or("").trim().to_string())
                .unwrap_or_default(),
        };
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

/// The file `name` of a configuration folder: None if the folder has no entry of that name (the
/// built-in file stands in), the path if it is a file (or a symbolic link to one). An entry that
/// is there but is no file (a folder, a dangling link, a loop of links) is an error: falling back
/// to the built-in file would fly it without a word.
pub fn file_in(dir: &Path, name: &str) -> Result<Option<PathBuf>, ConfigError> {
    let path = dir.join(name);
    let refuse = |why: String| Err(ConfigError::new("", why).in_file(&path));
    match std::fs::symlink_metadata(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => refuse(format!("cannot read it: {e}")),
        Ok(link) => match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => Ok(Some(path)),
            Ok(m) if m.is_dir() => refuse("is a folder, not a file".into()),
            Ok(_) => refuse("is not a regular file".into()),
            Err(e) if link.file_type().is_symlink() => {
                refuse(format!("is a symbolic link that leads to no file ({e})"))
            }
            Err(e) => refuse(format!("cannot read it: {e}")),
        },
    }
}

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

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Doc {
        name: String,
        cost: Cost,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Cost {
        k1: f64,
    }

    /// A config file that is there but is no file is refused, not replaced by the built-in one.
    #[cfg(unix)]
    #[test]
    fn an_entry_that_is_no_file_is_refused() {
        let dir = std::env::temp_dir().join(format!("aosoar-file-in-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("wind.toml")).unwrap();
        std::fs::write(dir.join("tunnel.toml"), "").unwrap();
        std::os::unix::fs::symlink(dir.join("nowhere.toml"), dir.join("aircraft.toml")).unwrap();
        std::os::unix::fs::symlink(dir.join("b.toml"), dir.join("a.toml")).unwrap();
        std::os::unix::fs::symlink(dir.join("a.toml"), dir.join("b.toml")).unwrap();
        assert_eq!(file_in(&dir, "simulation.toml").unwrap(), None);
        assert_eq!(
            file_in(&dir, "tunnel.toml").unwrap(),
            Some(dir.join("tunnel.toml"))
        );
        for (name, why) in [
            ("wind.toml", "folder"),
            ("aircraft.toml", "symbolic link"),
            ("a.toml", "symbolic link"),
        ] {
            let e = file_in(&dir, name).unwrap_err();
            assert!(e.to_string().contains(why), "{e}");
            assert!(e.file.as_deref().is_some_and(|f| f.ends_with(name)), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An array longer than the fixed-length array it fills is refused, naming its key.
    #[test]
    fn extra_elements_of_a_fixed_length_array_are_refused() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        #[serde(rename_all = "snake_case")]
        enum Condition {
            Constant(f64),
            Knots(Vec<[f64; 2]>),
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Gains {
            att_gain: [f64; 3],
            jet: Condition,
            region: Option<[f64; 2]>,
        }
        let ok = "att_gain = [6, 6, 3]\njet = { knots = [[0, 8.5], [60, 9.0]] }\n";
        assert!(from_toml_str::<Gains>(ok, "g.toml").is_ok());
        for (text, key) in [
            (
                "att_gain = [6, 6, 3, 99]\njet = { constant = 8.5 }\n",
                "att_gain",
            ),
            (
                "att_gain = [6, 6, 3]\njet = { knots = [[0, 8.5, 1]] }\n",
                "jet.knots[0]",
            ),
            (
                "att_gain = [6, 6, 3]\njet = { constant = 8.5 }\nregion = [1, 2, 3]\n",
                "region",
            ),
        ] {
            let e = from_toml_str::<Gains>(text, "g.toml").unwrap_err();
            assert_eq!(e.key, key, "{e}");
            assert!(e.message.contains("expected"), "{e}");
        }
    }

    /// A missing key is named, under its table, not as the file's first line.
    #[test]
    fn a_missing_key_is_named_with_its_table() {
        let e =
            from_toml_str::<Doc>("# a comment first\n[cost]\nk1 = 1.0\n", "t.toml").unwrap_err();
        assert_eq!(e.key, "name", "{e}");
        let e = from_toml_str::<Doc>("[cost]\nk1 = 1.0\n", "t.toml").unwrap_err();
        assert_eq!(e.key, "name", "{e}");
        let e =
            from_toml_str::<Doc>("# c\nname = \"x\"\n[cost]\nk2 = 1.0\n", "t.toml").unwrap_err();
        assert!(
            e.key == "cost.k2" || e.key == "cost.k1" || e.key == "k2",
            "{e}"
        );
        let e = from_toml_str::<Doc>("# c\nname = \"x\"\n\n[cost]\n", "t.toml").unwrap_err();
        assert_eq!(e.key, "cost.k1", "{e}");
    }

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
