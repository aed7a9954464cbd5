//! The Row's fields by name, in declaration order, taken from its serde form so that the CSV
//! columns, the JSON keys and the `check` metric names can never drift apart from `Row` itself.
//! Order comes from the serialised text (serde writes struct fields in declaration order), values
//! from `serde_json::to_value`, which keeps every `f64` bit-exact.

use std::sync::OnceLock;

use serde::de::{Deserialize, Deserializer, IgnoredAny, MapAccess, Visitor};
use serde_json::Value;

use super::Row;

/// The keys of a JSON object in the order they appear in the text.
struct KeyOrder(Vec<String>);

impl<'de> Deserialize<'de> for KeyOrder {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct KeysVisitor;
        impl<'de> Visitor<'de> for KeysVisitor {
            type Value = KeyOrder;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<KeyOrder, A::Error> {
                let mut keys = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    map.next_value::<IgnoredAny>()?;
                    keys.push(key);
                }
                Ok(KeyOrder(keys))
            }
        }
        deserializer.deserialize_map(KeysVisitor)
    }
}

/// Every field name of [`Row`], in declaration order (`object`, `file`, `status`, …).
pub(crate) fn row_field_names() -> &'static [String] {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(|| {
        // A Row always serialises (plain data, string keys), so a failure here is a bug in Row.
        let text = serde_json::to_string(&Row::new("x", "x")).expect("Row serialises to JSON");
        let keys: KeyOrder = serde_json::from_str(&text).expect("a Row serialises to a JSON object");
        keys.0
    })
}

/// The fields of `row` as `(name, value)` pairs in declaration order; `None` is `Value::Null`.
pub(crate) fn row_fields(row: &Row) -> Vec<(&'static str, Value)> {
    let mut map = match serde_json::to_value(row) {
        Ok(Value::Object(map)) => map,
        _ => unreachable!("a Row serialises to a JSON object"),
    };
    row_field_names().iter().map(|name| (name.as_str(), map.remove(name).unwrap_or(Value::Null))).collect()
}

/// `row` with every `-0.0` written as `0.0`: a plane normal's zero component would otherwise
/// print as `-0.0` in JSON and CSV, which readers take for a different number than `0.0`.
pub(crate) fn without_negative_zeros(row: Row) -> Row {
    let Ok(Value::Object(mut map)) = serde_json::to_value(&row) else {
        unreachable!("a Row serialises to a JSON object");
    };
    let mut changed = false;
    for value in map.values_mut() {
        if value.as_f64().is_some_and(|x| x == 0.0 && x.is_sign_negative()) {
            *value = Value::from(0.0);
            changed = true;
        }
    }
    if !changed {
        return row;
    }
    serde_json::from_value(Value::Object(map)).unwrap_or(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_declaration_order() {
        let names = row_field_names();
        assert_eq!(&names[..4], ["object", "file", "input_bytes", "input_sha256"]);
        assert_eq!(names.last().map(String::as_str), Some("error_stage"));
        assert!(names.iter().any(|n| n == "re_v_pct"));
    }

    #[test]
    fn negative_zeros_become_zeros_and_nothing_else_changes() {
        let mut row = Row::new("a", "a.obj");
        row.plane_nx = Some(-0.0);
        row.plane_ny = Some(-1e-300);
        row.plane_nz = Some(1.0);
        let fixed = without_negative_zeros(row.clone());
        assert!(fixed.plane_nx.unwrap().is_sign_positive());
        assert_eq!(fixed.plane_ny, row.plane_ny);
        assert_eq!(fixed.plane_nz, row.plane_nz);
        assert_eq!(serde_json::to_value(&fixed).unwrap()["plane_nx"].to_string(), "0.0");
    }

    #[test]
    fn every_column_is_documented() {
        let doc = include_str!("../../docs/columns.md");
        for name in row_field_names() {
            assert!(doc.contains(&format!("`{name}`")), "docs/columns.md does not describe `{name}`");
        }
    }

    #[test]
    fn values_keep_floats_exact() {
        let mut row = Row::new("a", "a.obj");
        row.re_v_pct = Some(1.234_567_890_123_456_7e-13);
        let fields = row_fields(&row);
        let (_, v) = fields.iter().find(|(n, _)| *n == "re_v_pct").unwrap();
        assert_eq!(v.as_f64(), Some(1.234_567_890_123_456_7e-13));
    }
}
