//! The `wind` argument the envs and the physics queries take: `"model"`, a path to a TOML file
//! with a `wind` (its folder comes first for relative paths), or a mapping
//! `{"fields": [...], "placement": ...}` whose fields have a `"path"` or the arrays `"x"`, `"z"`,
//! `"u"`, `"w"`, and `"slope_deg"`, `"jet_speed_mps"` (optionally `"name"`). Read through
//! [`ArgValue`], so that the bindings only say how to look inside one of their values, and every
//! check and message is here.

use crate::context::{WindChoice, wind_from_path};
use crate::error::EnvError;
use aosoar_config::ConfigError;
use aosoar_wind::spec::FieldData;
use aosoar_wind::{FieldSpec, Grid, PlacementSpec, WindSpec};
use std::path::PathBuf;
use std::sync::Arc;

/// A value of the caller's language, as the `wind` argument is read from it; each method is
/// None where the value is not of that kind.
pub trait ArgValue: Sized {
    /// A path (a string or a path object).
    fn as_path(&self) -> Option<PathBuf>;
    fn as_number(&self) -> Option<f64>;
    fn as_text(&self) -> Option<String>;
    /// A float64 array, its entries in order.
    fn as_float_array(&self) -> Option<Vec<f64>>;
    fn as_list(&self) -> Option<Vec<Self>>;
    /// A mapping's entries in order (its keys as text).
    fn as_map(&self) -> Option<Vec<(String, Self)>>;
    /// The entry `key` of a mapping (of any kind).
    fn item(&self, key: &str) -> Option<Self>;
}

fn bad(key: &str, message: impl Into<String>) -> EnvError {
    EnvError::Config(ConfigError::new(key, message))
}

fn entry<'a, A>(map: &'a [(String, A)], key: &str) -> Option<&'a A> {
    map.iter().find(|(k, _)| k == key).map(|(_, v)| v)
}

/// The wind `w` names (the caller handles "none given").
pub fn wind_choice<A: ArgValue>(w: &A) -> Result<WindChoice, EnvError> {
    if let Some(path) = w.as_path() {
        return wind_from_path(&path);
    }
    let d = w.as_map().ok_or_else(|| {
        bad(
            "wind",
            "must be None, \"model\", a path to a TOML file with a `wind`, or a dict with \"fields\"",
        )
    })?;
    for (k, _) in &d {
        if !["fields", "placement"].contains(&k.as_str()) {
            return Err(bad(
                &format!("wind.{k}"),
                "unknown key; the keys are \"fields\" and \"placement\"",
            ));
        }
    }
    let placement = match entry(&d, "placement") {
        None => PlacementSpec::TopEdge,
        Some(p) if p.as_text().is_some_and(|s| s == "top_edge") => PlacementSpec::TopEdge,
        Some(p) => {
            let get = |k: &str| {
                p.item(k).and_then(|v| v.as_number()).ok_or_else(|| {
                    bad(
                        "wind.placement",
                        "must be \"top_edge\" or {\"x_origin_m\": ..., \"z_origin_m\": ...}",
                    )
                })
            };
            PlacementSpec::Origin {
                x_origin_m: get("x_origin_m")?,
                z_origin_m: get("z_origin_m")?,
            }
        }
    };
    let fields = entry(&d, "fields").ok_or_else(|| bad("wind.fields", "missing"))?;
    let fields = fields
        .as_list()
        .ok_or_else(|| bad("wind.fields", "must be a list of dicts"))?;
    let fields = fields
        .iter()
        .enumerate()
        .map(|(i, f)| field(i, f))
        .collect::<Result<_, _>>()?;
    Ok((WindSpec::Fields { fields, placement }, vec![]))
}

const FIELD_KEYS: [&str; 8] = [
    "path",
    "x",
    "z",
    "u",
    "w",
    "slope_deg",
    "jet_speed_mps",
    "name",
];

/// The `i`-th entry of `fields`.
fn field<A: ArgValue>(i: usize, f: &A) -> Result<FieldSpec, EnvError> {
    let key = format!("wind.fields[{i}]");
    let f = f.as_map().ok_or_else(|| bad(&key, "must be a dict"))?;
    let number = |k: &str| {
        entry(&f, k)
            .ok_or_else(|| bad(&format!("{key}.{k}"), "missing"))?
            .as_number()
            .ok_or_else(|| bad(&format!("{key}.{k}"), "must be a number"))
    };
    let array = |k: &str| {
        entry(&f, k)
            .ok_or_else(|| {
                bad(
                    &format!("{key}.{k}"),
                    "missing (give \"path\" or the arrays x, z, u, w)",
                )
            })?
            .as_float_array()
            .ok_or_else(|| bad(&format!("{key}.{k}"), "must be a float64 array"))
    };
    for (k, _) in &f {
        if !FIELD_KEYS.contains(&k.as_str()) {
            return Err(bad(
                &format!("{key}.{k}"),
                format!("unknown key; the keys are {}", FIELD_KEYS.join(", ")),
            ));
        }
    }
    let data = match entry(&f, "path") {
        Some(p) => FieldData::Path(
            p.as_path()
                .ok_or_else(|| bad(&format!("{key}.path"), "must be a path"))?,
        ),
        None => {
            let name = match entry(&f, "name") {
                Some(n) => n
                    .as_text()
                    .ok_or_else(|| bad(&format!("{key}.name"), "must be a string"))?,
                None => format!("wind.fields[{i}] (arrays)"),
            };
            let grid = Grid::from_arrays(
                &name,
                &array("x")?,
                &array("z")?,
                &array("u")?,
                &array("w")?,
            )?;
            FieldData::Grid(Arc::new(grid))
        }
    };
    Ok(FieldSpec {
        data,
        slope_deg: number("slope_deg")?,
        jet_speed_mps: number("jet_speed_mps")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plain value tree, standing in for the caller's language.
    #[derive(Clone)]
    enum V {
        Num(f64),
        Text(&'static str),
        Array(Vec<f64>),
        List(Vec<V>),
        Map(Vec<(&'static str, V)>),
    }

    impl ArgValue for V {
        fn as_path(&self) -> Option<PathBuf> {
            match self {
                V::Text(t) => Some(PathBuf::from(t)),
                _ => None,
            }
        }
        fn as_number(&self) -> Option<f64> {
            match self {
                V::Num(x) => Some(*x),
                _ => None,
            }
        }
        fn as_text(&self) -> Option<String> {
            match self {
                V::Text(t) => Some(t.to_string()),
                _ => None,
            }
        }
        fn as_float_array(&self) -> Option<Vec<f64>> {
            match self {
                V::Array(a) => Some(a.clone()),
                _ => None,
            }
        }
        fn as_list(&self) -> Option<Vec<Self>> {
            match self {
                V::List(l) => Some(l.clone()),
                _ => None,
            }
        }
        fn as_map(&self) -> Option<Vec<(String, Self)>> {
            match self {
                V::Map(m) => Some(m.iter().map(|(k, v)| (k.to_string(), v.clone())).collect()),
                _ => None,
            }
        }
        fn item(&self, key: &str) -> Option<Self> {
            self.as_map()?
                .into_iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
        }
    }

    fn key_of(e: EnvError) -> String {
        match e {
            EnvError::Config(c) => c.key,
            other => panic!("not a configuration error: {other}"),
        }
    }

    #[test]
    fn model_is_the_model_and_a_mapping_of_arrays_is_a_field() {
        assert!(matches!(
            wind_choice(&V::Text("model")).unwrap().0,
            WindSpec::Model
        ));
        let axis = V::Array(vec![0.0, 1.0, 2.0]);
        let values = V::Array(vec![-1.0; 9]);
        let field = V::Map(vec![
            ("x", axis.clone()),
            ("z", axis),
            ("u", values.clone()),
            ("w", values),
            ("slope_deg", V::Num(21.3)),
            ("jet_speed_mps", V::Num(8.5)),
        ]);
        let (spec, folders) = wind_choice(&V::Map(vec![
            ("fields", V::List(vec![field])),
            (
                "placement",
                V::Map(vec![
                    ("x_origin_m", V::Num(5.0)),
                    ("z_origin_m", V::Num(0.5)),
                ]),
            ),
        ]))
        .unwrap();
        assert!(folders.is_empty());
        let WindSpec::Fields { fields, placement } = spec else {
            panic!("fields expected")
        };
        assert_eq!(fields.len(), 1);
        assert_eq!((fields[0].slope_deg, fields[0].jet_speed_mps), (21.3, 8.5));
        assert_eq!(
            placement,
            PlacementSpec::Origin {
                x_origin_m: 5.0,
                z_origin_m: 0.5
            }
        );
    }

    #[test]
    fn each_mistake_names_its_key() {
        let cases = [
            (V::Num(1.0), "wind"),
            (V::Map(vec![("field", V::List(vec![]))]), "wind.field"),
            (V::Map(vec![]), "wind.fields"),
            (V::Map(vec![("fields", V::Num(1.0))]), "wind.fields"),
            (
                V::Map(vec![("fields", V::List(vec![V::Num(1.0)]))]),
                "wind.fields[0]",
            ),
            (
                V::Map(vec![(
                    "fields",
                    V::List(vec![V::Map(vec![("path", V::Num(1.0))])]),
                )]),
                "wind.fields[0].path",
            ),
            (
                V::Map(vec![("fields", V::List(vec![V::Map(vec![])]))]),
                "wind.fields[0].x",
            ),
            (
                V::Map(vec![
                    ("fields", V::List(vec![])),
                    ("placement", V::Text("middle")),
                ]),
                "wind.placement",
            ),
        ];
        for (value, key) in cases {
            assert_eq!(key_of(wind_choice(&value).unwrap_err()), key);
        }
    }
}
