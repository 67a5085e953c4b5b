//! A task's `wind`: the built-in model (`wind = "model"`, the default) or gridded fields,
//!
//! ```toml
//! [wind]
//! placement = "top_edge"            # or { x_origin_m = 5.49, z_origin_m = 0.54 }
//! fields = [{ path = "2d_ojf_213_8.5.csv", slope_deg = 21.3, jet_speed_mps = 8.5 }]
//! ```
//!
//! read from TOML here and loaded into a [`WindSource`] by [`WindSpec::load`].

use crate::gridded::{FieldSet, Grid, GriddedWind, Placement, WindError};
use crate::source::WindSource;
use crate::{BuiltinWind, WindParams};
use aosoar_config::TunnelGeometry;
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where a field's data come from.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldData {
    /// A CSV file (`x,z,v_x,v_z`); a relative path is looked up in the folders
    /// [`WindSpec::load`] is given.
    Path(PathBuf),
    /// A grid given as arrays (from Python).
    Grid(Arc<Grid>),
}

/// One gridded field of a task's wind and the conditions it was made at.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    pub data: FieldData,
    pub slope_deg: f64,
    /// The jet speed the field was made at, m/s: the field is scaled by U / this.
    pub jet_speed_mps: f64,
}

/// Where a task's gridded fields lie in the tunnel frame ([`Placement`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PlacementSpec {
    #[default]
    TopEdge,
    Origin {
        x_origin_m: f64,
        z_origin_m: f64,
    },
}

/// A task's wind.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum WindSpec {
    #[default]
    Model,
    Fields {
        fields: Vec<FieldSpec>,
        placement: PlacementSpec,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldToml {
    path: PathBuf,
    slope_deg: f64,
    jet_speed_mps: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldsToml {
    fields: Vec<FieldToml>,
    #[serde(default)]
    placement: PlacementSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OriginToml {
    x_origin_m: f64,
    z_origin_m: f64,
}

impl<'de> Deserialize<'de> for PlacementSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PlacementSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""top_edge" or { x_origin_m = ..., z_origin_m = ... }"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "top_edge" => Ok(PlacementSpec::TopEdge),
                    other => Err(E::custom(format!(
                        r#"placement {other:?}: expected "top_edge" or {{ x_origin_m, z_origin_m }}"#
                    ))),
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<Self::Value, A::Error> {
                let o = OriginToml::deserialize(de::value::MapAccessDeserializer::new(m))?;
                Ok(PlacementSpec::Origin {
                    x_origin_m: o.x_origin_m,
                    z_origin_m: o.z_origin_m,
                })
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for WindSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WindSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""model" or a table { fields = [...], placement = ... }"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "model" => Ok(WindSpec::Model),
                    other => Err(E::custom(format!(
                        r#"wind {other:?}: expected "model" or a table {{ fields = [...] }}"#
                    ))),
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<Self::Value, A::Error> {
                let t = FieldsToml::deserialize(de::value::MapAccessDeserializer::new(m))?;
                Ok(WindSpec::Fields {
                    fields: t
                        .fields
                        .into_iter()
                        .map(|f| FieldSpec {
                            data: FieldData::Path(f.path),
                            slope_deg: f.slope_deg,
                            jet_speed_mps: f.jet_speed_mps,
                        })
                        .collect(),
                    placement: t.placement,
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// A file's version as the caches know it: its modification time and size (None if it cannot
/// be read), so that a field edited in the same process is read again.
pub fn file_stamp(path: &Path) -> Option<(std::time::SystemTime, u64)> {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

impl WindSpec {
    /// The wind this spec names. Relative paths are looked up in `folders`, in order (a task
    /// file's own folder, the configuration folder, the shared CFD folder); `origin` (the task's
    /// file) names the spec in errors. Gridded fields fall back to `builtin` outside their grids.
    pub fn load(
        &self,
        folders: &[PathBuf],
        origin: &str,
        geometry: &TunnelGeometry,
        params: &WindParams,
        builtin: &Arc<BuiltinWind>,
    ) -> Result<WindSource, WindError> {
        let (fields, placement) = match self {
            WindSpec::Model => return Ok(WindSource::from_arc(builtin.clone())),
            WindSpec::Fields { fields, placement } => (fields, placement),
        };
        let placement = match *placement {
            PlacementSpec::TopEdge => Placement::TopEdge,
            PlacementSpec::Origin {
                x_origin_m,
                z_origin_m,
            } => Placement::Origin {
                x_origin_m,
                z_origin_m,
            },
        };
        let mut winds = Vec::with_capacity(fields.len());
        for f in fields {
            let grid = match &f.data {
                FieldData::Grid(g) => g.clone(),
                FieldData::Path(p) => Arc::new(Grid::from_csv(&resolve(p, folders, origin)?)?),
            };
            winds.push(GriddedWind::new(
                &grid,
                f.jet_speed_mps,
                Some(f.slope_deg),
                placement,
                geometry.clone(),
                params.clone(),
                Some(builtin),
            )?);
        }
        if winds.len() == 1 {
            return Ok(WindSource::new(winds.pop().expect("one field")));
        }
        Ok(WindSource::new(FieldSet::new(winds, origin)?))
    }

    /// A key that changes when the spec or any of its files does (for caches of loaded fields).
    pub fn cache_key(&self, folders: &[PathBuf]) -> Option<String> {
        let WindSpec::Fields { fields, placement } = self else {
            return Some("model".into());
        };
        let mut key = format!("{placement:?}");
        for f in fields {
            let FieldData::Path(p) = &f.data else {
                return None;
            };
            let path = resolve(p, folders, "").ok()?;
            let stamp = file_stamp(&path);
            key += &format!(
                "|{}@{stamp:?}:{}:{}",
                path.display(),
                f.slope_deg.to_bits(),
                f.jet_speed_mps.to_bits()
            );
        }
        Some(key)
    }

    /// The `wind` of a TOML file (a task, or a file holding only `wind`), and its folder (where
    /// its relative paths are looked up first).
    pub fn from_toml_file(path: &Path) -> Result<(Self, PathBuf), WindError> {
        #[derive(Deserialize)]
        struct File {
            wind: Option<WindSpec>,
        }
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| WindError::new(&name, format!("cannot read the file: {e}")))?;
        let file: File = toml::from_str(&text).map_err(|e| WindError::new(&name, e.to_string()))?;
        let spec = file
            .wind
            .ok_or_else(|| WindError::new(&name, "no `wind` in the file"))?;
        let folder = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        Ok((spec, folder))
    }

    pub fn is_model(&self) -> bool {
        matches!(self, WindSpec::Model)
    }
}

/// `path` itself if absolute, else the first of `folders` that holds it.
fn resolve(path: &Path, folders: &[PathBuf], origin: &str) -> Result<PathBuf, WindError> {
    if path.is_absolute() {
        return if path.is_file() {
            Ok(path.to_path_buf())
        } else {
            Err(WindError::new(
                origin,
                format!("wind.fields: no file {}", path.display()),
            ))
        };
    }
    folders
        .iter()
        .map(|d| d.join(path))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            let looked: Vec<String> = folders.iter().map(|d| d.display().to_string()).collect();
            WindError::new(
                origin,
                format!(
                    "wind.fields: no file {} in {} (the shared CFD folder is $AOSOAR_CFD_DIR, else \
                     ../shared/data/ojf-cfd beside the checkout)",
                    path.display(),
                    looked.join(", ")
                ),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct T {
        #[serde(default)]
        wind: WindSpec,
    }

    fn parse(text: &str) -> Result<WindSpec, String> {
        toml::from_str::<T>(text)
            .map(|t| t.wind)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn model_is_the_default_and_fields_read_with_their_placement() {
        assert_eq!(parse("").unwrap(), WindSpec::Model);
        assert_eq!(parse("wind = \"model\"").unwrap(), WindSpec::Model);
        let w = parse(
            "[wind]\nfields = [{ path = \"a.csv\", slope_deg = 21.3, jet_speed_mps = 8.5 }]\n",
        )
        .unwrap();
        let WindSpec::Fields { fields, placement } = w else {
            panic!()
        };
        assert_eq!(placement, PlacementSpec::TopEdge);
        assert_eq!(fields[0].data, FieldData::Path("a.csv".into()));
        let w = parse(
            "[wind]\nplacement = { x_origin_m = 5.49, z_origin_m = 0.54 }\n\
             fields = [{ path = \"a.csv\", slope_deg = 21.3, jet_speed_mps = 8.5 }]\n",
        )
        .unwrap();
        assert!(matches!(
            w,
            WindSpec::Fields {
                placement: PlacementSpec::Origin {
                    x_origin_m: 5.49,
                    ..
                },
                ..
            }
        ));
    }

    #[test]
    fn bad_specs_say_what_is_expected() {
        let e = parse("wind = \"cfd\"").unwrap_err();
        assert!(e.contains("\"model\""), "{e}");
        let e = parse("[wind]\nfields = [{ path = \"a.csv\", slope_deg = 21.3 }]\n").unwrap_err();
        assert!(e.contains("jet_speed_mps"), "{e}");
        let e = parse(
            "[wind]\nplacement = \"edge\"\nfields = [{ path = \"a.csv\", slope_deg = 1, jet_speed_mps = 8 }]\n",
        )
        .unwrap_err();
        assert!(e.contains("top_edge"), "{e}");
        let e = parse("[wind]\nfield = []\n").unwrap_err();
        assert!(e.contains("field"), "{e}");
    }

    #[test]
    fn a_missing_file_names_where_it_was_sought() {
        let e = resolve(Path::new("nope.csv"), &["/tmp/a".into()], "t.toml").unwrap_err();
        assert!(
            e.to_string().starts_with("t.toml") && e.message.contains("/tmp/a"),
            "{e}"
        );
    }
}
