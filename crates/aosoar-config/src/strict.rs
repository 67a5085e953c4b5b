//! A second reading of a parsed TOML document that refuses what the first one lets pass: an array
//! longer than the fixed-length array (`[f64; 3]`, a schedule knot `[t, v]`) it fills. serde reads
//! the first N elements of a sequence into `[T; N]` and leaves the rest unread, and `toml` drops
//! them, so `att_gain = [6, 6, 3, 99]` would load as `[6, 6, 3]` without a word. This reader walks
//! the same `toml::Value` the file parses to and checks every fixed-length array's length.

use serde::de::{self, DeserializeSeed, IntoDeserializer, Visitor};
use std::fmt;

/// An error of the strict reading: the dotted key of the offending value and what is wrong.
#[derive(Debug)]
pub struct StrictError {
    pub key: String,
    pub message: String,
    /// A length check failed (the only error the first reading cannot have caught).
    pub length: bool,
}

impl fmt::Display for StrictError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl std::error::Error for StrictError {}

impl de::Error for StrictError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        StrictError {
            key: String::new(),
            message: msg.to_string(),
            length: false,
        }
    }
}

/// A value of the document and where it is (`table.key[2]`).
pub struct Strict<'a> {
    pub value: &'a toml::Value,
    pub key: String,
}

impl<'a> Strict<'a> {
    fn at(&self, value: &'a toml::Value, key: String) -> Strict<'a> {
        Strict { value, key }
    }

    fn child_key(&self, name: &str) -> String {
        if self.key.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.key)
        }
    }
}

impl<'de, 'a> de::Deserializer<'de> for Strict<'a> {
    type Error = StrictError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StrictError> {
        match self.value {
            toml::Value::String(s) => visitor.visit_str(s),
            toml::Value::Integer(i) => visitor.visit_i64(*i),
            toml::Value::Float(x) => visitor.visit_f64(*x),
            toml::Value::Boolean(b) => visitor.visit_bool(*b),
            toml::Value::Datetime(d) => visitor.visit_string(d.to_string()),
            toml::Value::Array(items) => visitor.visit_seq(Seq {
                parent: &self,
                items: items.iter(),
                index: 0,
            }),
            toml::Value::Table(table) => visitor.visit_map(Map {
                parent: &self,
                entries: table.iter(),
                pending: None,
            }),
        }
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        if let toml::Value::Array(items) = self.value
            && items.len() != len
        {
            return Err(StrictError {
                key: self.key.clone(),
                message: format!("expected {len} values, got {}", items.len()),
                length: true,
            });
        }
        self.deserialize_any(visitor)
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StrictError> {
        // TOML has no null: a key that is there is `Some`.
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        match self.value {
            toml::Value::String(s) => visitor.visit_enum(s.as_str().into_deserializer()),
            toml::Value::Table(t) if t.len() == 1 => {
                let (variant, value) = t.iter().next().expect("one entry");
                visitor.visit_enum(Enum {
                    variant,
                    value: self.at(value, self.child_key(variant)),
                })
            }
            _ => self.deserialize_any(visitor),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq map struct identifier ignored_any
    }
}

struct Seq<'p, 'a> {
    parent: &'p Strict<'a>,
    items: std::slice::Iter<'a, toml::Value>,
    index: usize,
}

impl<'de> de::SeqAccess<'de> for Seq<'_, '_> {
    type Error = StrictError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, StrictError> {
        let Some(item) = self.items.next() else {
            return Ok(None);
        };
        let key = format!("{}[{}]", self.parent.key, self.index);
        self.index += 1;
        seed.deserialize(self.parent.at(item, key)).map(Some)
    }
}

struct Map<'p, 'a> {
    parent: &'p Strict<'a>,
    entries: toml::map::Iter<'a, String, toml::Value>,
    pending: Option<(&'a String, &'a toml::Value)>,
}

impl<'de> de::MapAccess<'de> for Map<'_, '_> {
    type Error = StrictError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, StrictError> {
        let Some((k, v)) = self.entries.next() else {
            return Ok(None);
        };
        self.pending = Some((k, v));
        seed.deserialize(k.as_str().into_deserializer()).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, StrictError> {
        let (k, v) = self.pending.take().expect("a key before its value");
        seed.deserialize(self.parent.at(v, self.parent.child_key(k)))
    }
}

struct Enum<'a> {
    variant: &'a str,
    value: Strict<'a>,
}

impl<'de, 'a> de::EnumAccess<'de> for Enum<'a> {
    type Error = StrictError;
    type Variant = Strict<'a>;

    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Strict<'a>), StrictError> {
        let v = seed.deserialize(self.variant.into_deserializer())?;
        Ok((v, self.value))
    }
}

impl<'de> de::VariantAccess<'de> for Strict<'_> {
    type Error = StrictError;

    fn unit_variant(self) -> Result<(), StrictError> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(
        self,
        seed: T,
    ) -> Result<T::Value, StrictError> {
        seed.deserialize(self)
    }

    fn tuple_variant<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        de::Deserializer::deserialize_tuple(self, len, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, StrictError> {
        de::Deserializer::deserialize_any(self, visitor)
    }
}
