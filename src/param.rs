//! Parameter values as data: the four kinds a parameter can have and a typed value of each.
//!
//! This is the lowest layer of the parameter system. [`crate::gearbox::registry`] says which
//! kind every parameter path has; sweeps carry [`ParamValue`]s per job (not TOML values with a
//! path re-parsed per job); the store derives each swept parameter's Parquet column type from
//! its [`ParamKind`]. Nothing here knows of gearboxes, sweeps or Parquet.

use serde::Serialize;
use std::fmt;

/// The value type of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ParamKind {
    /// An integer (`int64` column).
    Integer,
    /// A float (`float64` column).
    Float,
    /// A string, possibly one of a fixed set of choices (`string` column).
    String,
    /// A list of floats (`list<float64>` column).
    FloatList,
}

impl ParamKind {
    /// How the kind is named in messages ("an integer", "a number", ...).
    pub(crate) fn article_name(self) -> &'static str {
        match self {
            ParamKind::Integer => "an integer",
            ParamKind::Float => "a number",
            ParamKind::String => "a string",
            ParamKind::FloatList => "a list of numbers",
        }
    }

    /// How the kind is named in `gearsweep params`.
    pub fn name(self) -> &'static str {
        match self {
            ParamKind::Integer => "integer",
            ParamKind::Float => "float",
            ParamKind::String => "string",
            ParamKind::FloatList => "list<float>",
        }
    }

    /// Converts a TOML value to a value of this kind: integers are accepted where floats are
    /// expected (also inside lists), nothing else is converted. `None` when the value has
    /// another type.
    pub fn from_toml(self, v: &toml::Value) -> Option<ParamValue> {
        use toml::Value as T;
        match (self, v) {
            (ParamKind::Integer, T::Integer(i)) => Some(ParamValue::Int(*i)),
            (ParamKind::Float, T::Integer(i)) => Some(ParamValue::Float(*i as f64)),
            (ParamKind::Float, T::Float(f)) => Some(ParamValue::Float(*f)),
            (ParamKind::String, T::String(s)) => Some(ParamValue::Text(s.clone())),
            (ParamKind::FloatList, T::Array(a)) => a
                .iter()
                .map(|x| match x {
                    T::Integer(i) => Some(*i as f64),
                    T::Float(f) => Some(*f),
                    _ => None,
                })
                .collect::<Option<Vec<f64>>>()
                .map(ParamValue::List),
            _ => None,
        }
    }
}

/// A typed parameter value. Serialises as the plain JSON/TOML value (an integer, a float, a
/// list of floats or a string), so a spec's resolved form reads as it was written.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// An integer parameter's value.
    Int(i64),
    /// A float parameter's value.
    Float(f64),
    /// A list parameter's value (planet angles, load shares, mesh harmonics).
    List(Vec<f64>),
    /// A string parameter's value (a name, or one of a parameter's choices).
    Text(String),
}

impl ParamValue {
    /// The kind of this value.
    pub fn kind(&self) -> ParamKind {
        match self {
            ParamValue::Int(_) => ParamKind::Integer,
            ParamValue::Float(_) => ParamKind::Float,
            ParamValue::List(_) => ParamKind::FloatList,
            ParamValue::Text(_) => ParamKind::String,
        }
    }

    /// The integer, for an integer value.
    pub fn as_int(&self) -> Option<i64> {
        match self {
            ParamValue::Int(i) => Some(*i),
            _ => None,
        }
    }

    /// The number, for an integer or float value.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Int(i) => Some(*i as f64),
            ParamValue::Float(x) => Some(*x),
            _ => None,
        }
    }

    /// The list, for a list value.
    pub fn as_list(&self) -> Option<&[f64]> {
        match self {
            ParamValue::List(v) => Some(v),
            _ => None,
        }
    }

    /// The text, for a string value.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            ParamValue::Text(s) => Some(s),
            _ => None,
        }
    }

    /// The value as TOML (what a user would write after `--set PATH=`).
    pub fn to_toml(&self) -> toml::Value {
        match self {
            ParamValue::Int(i) => toml::Value::Integer(*i),
            ParamValue::Float(x) => toml::Value::Float(*x),
            ParamValue::List(v) => {
                toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
            }
            ParamValue::Text(s) => toml::Value::String(s.clone()),
        }
    }
}

impl fmt::Display for ParamValue {
    /// As TOML would write it (`152`, `230000000.0`, `[0.0, 118.0, 242.0]`, `"warn"`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_toml())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_widen_to_floats_but_nothing_else_converts() {
        let i = toml::Value::Integer(3);
        assert_eq!(ParamKind::Float.from_toml(&i), Some(ParamValue::Float(3.0)));
        assert_eq!(ParamKind::Integer.from_toml(&i), Some(ParamValue::Int(3)));
        assert_eq!(ParamKind::Integer.from_toml(&toml::Value::Float(3.0)), None);
        assert_eq!(ParamKind::String.from_toml(&i), None);
        let list: toml::Value = "v = [0, 118.5]".parse::<toml::Table>().unwrap()["v"].clone();
        assert_eq!(
            ParamKind::FloatList.from_toml(&list),
            Some(ParamValue::List(vec![0.0, 118.5]))
        );
        let bad: toml::Value = "v = [0, \"x\"]".parse::<toml::Table>().unwrap()["v"].clone();
        assert_eq!(ParamKind::FloatList.from_toml(&bad), None);
    }

    #[test]
    fn values_serialise_as_plain_json() {
        let vals = vec![
            ParamValue::Int(150),
            ParamValue::Float(2.3e8),
            ParamValue::List(vec![0.0, 120.0]),
            ParamValue::Text("warn".into()),
        ];
        assert_eq!(
            serde_json::to_string(&vals).unwrap(),
            r#"[150,230000000.0,[0.0,120.0],"warn"]"#
        );
        // The same JSON a toml::Value of the same content gives (spec hashes stay stable).
        let as_toml: Vec<toml::Value> = vals.iter().map(ParamValue::to_toml).collect();
        assert_eq!(
            serde_json::to_string(&as_toml).unwrap(),
            serde_json::to_string(&vals).unwrap()
        );
    }
}
