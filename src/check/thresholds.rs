//! The thresholds file: a `[default]` table of bounds for every object, `[objects.<name>]`
//! tables that override it per bound, and `expected_failures`, the objects known to fail. A bound
//! limits a number (`re_v_pct.max = 1e-10`) or pins a value (`status = "ok"`). Metric names and
//! value types are checked against `Row` itself; object names only against a run, where a name
//! that matches nothing is a warning (another dataset) or, with `--strict`, an error.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use super::{read, CheckError};
use crate::record::{row_field_names, Row};

/// Limits on one metric; any combination may be set.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct MetricBounds {
    /// The largest allowed value.
    pub max: Option<f64>,
    /// The smallest allowed value.
    pub min: Option<f64>,
    /// The value the field must have, in its JSON form (`"ok"`, `true`, `0`).
    pub equals: Option<Value>,
}

impl MetricBounds {
    /// `self` with every bound that `over` sets replaced by `over`'s.
    fn overridden_by(&self, over: &MetricBounds) -> MetricBounds {
        MetricBounds {
            max: over.max.or(self.max),
            min: over.min.or(self.min),
            equals: over.equals.clone().or_else(|| self.equals.clone()),
        }
    }
}

/// A parsed thresholds file: `[default]` bounds and `[objects.<name>]` overrides, the latter
/// replacing the default per bound (an object's `max` keeps the default's `min`).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Thresholds {
    pub default: BTreeMap<String, MetricBounds>,
    pub objects: BTreeMap<String, BTreeMap<String, MetricBounds>>,
    /// Objects known to fail: their failed checks are reported but do not fail the gate.
    pub expected_failures: Vec<String>,
}

/// The top-level key of the objects known to fail.
pub(crate) const EXPECTED_FAILURES: &str = "expected_failures";

/// What is wrong with a thresholds file (or its fit to the metrics).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum ThresholdsError {
    #[error("malformed TOML: {message}")]
    Syntax { message: String },
    #[error(
        "unknown table `{key}`: use [default], [objects.<name>] and expected_failures = [\"<name>\", …]"
    )]
    UnknownTable { key: String },
    #[error("unknown metric `{key}` in [{table}]; valid metrics: {valid}")]
    UnknownMetric { table: String, key: String, valid: String },
    #[error("`{key}` in [{table}]: {message}")]
    BadBound { table: String, key: String, message: String },
    #[error(
        "`expected_failures` must be a list of object names, e.g. expected_failures = [\"bunny\"]: {message}"
    )]
    BadExpectedFailures { message: String },
    #[error("[objects.{object}] names an object that is not in the metrics; objects there: {present}")]
    UnknownObject { object: String, present: String },
    #[error(
        "expected_failures names `{object}`, an object that is not in the metrics; objects there: {present}"
    )]
    UnknownExpectedFailure { object: String, present: String },
}

impl Thresholds {
    /// Parses a thresholds file's text. Metric names and value types are checked here, against
    /// `Row`'s own fields; object names only against a run ([`check_files`](super::check_files)).
    pub(crate) fn parse(text: &str) -> Result<Self, ThresholdsError> {
        let table: toml::Table = toml::from_str(text)
            .map_err(|e| ThresholdsError::Syntax { message: e.to_string().trim_end().to_string() })?;
        let mut thresholds = Thresholds::default();
        for (key, value) in &table {
            match (key.as_str(), value) {
                ("default", toml::Value::Table(bounds)) => {
                    thresholds.default = parse_bounds("default", bounds)?;
                }
                ("objects", toml::Value::Table(objects)) => {
                    for (object, bounds) in objects {
                        let name = format!("objects.{object}");
                        let toml::Value::Table(bounds) = bounds else {
                            return Err(ThresholdsError::BadBound {
                                table: "objects".into(),
                                key: object.clone(),
                                message: format!("must be a table: write [objects.{object}]"),
                            });
                        };
                        thresholds.objects.insert(object.clone(), parse_bounds(&name, bounds)?);
                    }
                }
                (EXPECTED_FAILURES, value) => thresholds.expected_failures = parse_names(value)?,
                _ => return Err(ThresholdsError::UnknownTable { key: key.clone() }),
            }
        }
        Ok(thresholds)
    }

    /// Reads and parses a thresholds file; errors name it and the line. Also returns where each
    /// key is, for errors found later (names that match no object of the run).
    pub(crate) fn load(path: &Path) -> Result<(Self, KeyLines), CheckError> {
        let text = read(path)?;
        let lines = KeyLines::of(&text);
        let thresholds = Self::parse(&text).map_err(|problem| CheckError::Thresholds {
            path: path.to_path_buf(),
            line: lines.of_error(&problem),
            problem,
        })?;
        Ok((thresholds, lines))
    }

    /// True when the file bounds nothing at all.
    pub(crate) fn is_empty(&self) -> bool {
        self.default.is_empty() && self.objects.values().all(BTreeMap::is_empty)
    }

    /// The bounds that apply to `object`: the default, overridden by its own table.
    pub(crate) fn for_object(&self, object: &str) -> BTreeMap<String, MetricBounds> {
        let mut bounds = self.default.clone();
        for (metric, over) in self.objects.get(object).into_iter().flatten() {
            let merged = bounds.get(metric).cloned().unwrap_or_default().overridden_by(over);
            bounds.insert(metric.clone(), merged);
        }
        bounds
    }
}

/// The line of every key of a thresholds file, from the TOML parser's spans: `("", "default")`
/// for a table, `("default", "re_v_pct")` for a metric, `("objects", "cube")` for an object's
/// table and `("objects.cube", "re_v_pct")` for its metrics.
#[derive(Debug, Clone, Default)]
pub(crate) struct KeyLines(BTreeMap<(String, String), usize>);

impl KeyLines {
    /// The key lines of `text`; empty when it is not valid TOML (its syntax error has a line).
    pub(crate) fn of(text: &str) -> Self {
        use toml::de::{DeTable, DeValue};
        let mut lines = BTreeMap::new();
        let Ok(root) = DeTable::parse(text) else { return Self(lines) };
        let line_at = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
        let mut add = |table: &str, key: &toml::Spanned<toml::de::DeString>| {
            lines.entry((table.to_string(), key.get_ref().to_string())).or_insert(line_at(key.span().start));
        };
        for (name, value) in root.get_ref().iter() {
            add("", name);
            let DeValue::Table(entries) = value.get_ref() else { continue };
            for (key, inner) in entries.iter() {
                add(name.get_ref(), key);
                if name.get_ref() == "objects" {
                    if let DeValue::Table(metrics) = inner.get_ref() {
                        let table = format!("objects.{}", key.get_ref());
                        metrics.iter().for_each(|(metric, _)| add(&table, metric));
                    }
                }
            }
        }
        Self(lines)
    }

    /// The line that `error` is about, when it is about one key.
    pub(crate) fn of_error(&self, error: &ThresholdsError) -> Option<usize> {
        error.key().and_then(|(table, key)| self.of_key(table, key))
    }

    /// The line of `key` in `table` (`""` for a top-level key).
    pub(crate) fn of_key(&self, table: &str, key: &str) -> Option<usize> {
        self.0.get(&(table.to_string(), key.to_string())).copied()
    }
}

impl ThresholdsError {
    /// The table and key the error is about, as [`KeyLines`] names them; none for a syntax error.
    pub(crate) fn key(&self) -> Option<(&str, &str)> {
        Some(match self {
            ThresholdsError::Syntax { .. } => return None,
            ThresholdsError::BadExpectedFailures { .. } | ThresholdsError::UnknownExpectedFailure { .. } => {
                ("", EXPECTED_FAILURES)
            }
            ThresholdsError::UnknownTable { key } => ("", key.as_str()),
            ThresholdsError::UnknownMetric { table, key, .. }
            | ThresholdsError::BadBound { table, key, .. } => (table.as_str(), key.as_str()),
            ThresholdsError::UnknownObject { object, .. } => ("objects", object.as_str()),
        })
    }
}

/// The object names of `expected_failures = ["a", "b"]`, each once.
fn parse_names(value: &toml::Value) -> Result<Vec<String>, ThresholdsError> {
    let bad = |message: String| ThresholdsError::BadExpectedFailures { message };
    let toml::Value::Array(items) = value else {
        return Err(bad(format!("got {}", value.type_str())));
    };
    let mut names: Vec<String> = Vec::with_capacity(items.len());
    for item in items {
        match item {
            toml::Value::String(name) if names.contains(name) => {
                return Err(bad(format!("`{name}` is listed twice")))
            }
            toml::Value::String(name) => names.push(name.clone()),
            other => return Err(bad(format!("got {} among them", other.type_str()))),
        }
    }
    Ok(names)
}

fn parse_bounds(
    table: &str,
    entries: &toml::Table,
) -> Result<BTreeMap<String, MetricBounds>, ThresholdsError> {
    let names = row_field_names();
    let mut out = BTreeMap::new();
    for (key, value) in entries {
        if key == EXPECTED_FAILURES {
            return Err(ThresholdsError::BadBound {
                table: table.to_string(),
                key: key.clone(),
                message: "a top-level key: move it above the first [table]".into(),
            });
        }
        if !names.iter().any(|n| n == key) {
            return Err(ThresholdsError::UnknownMetric {
                table: table.to_string(),
                key: key.clone(),
                valid: names.join(", "),
            });
        }
        let bad = |message: String| ThresholdsError::BadBound {
            table: table.to_string(),
            key: key.clone(),
            message,
        };
        let mut bounds = MetricBounds::default();
        match value {
            toml::Value::Table(limits) => {
                if !accepts(key, Value::from(1)) {
                    return Err(bad(format!(
                        "`max`/`min` need a numeric metric; pin this one with `{key} = <value>`"
                    )));
                }
                for (limit, number) in limits {
                    let number = match number {
                        toml::Value::Integer(i) => *i as f64,
                        toml::Value::Float(x) if x.is_finite() => *x,
                        // Every comparison with NaN is false, so `max = nan` would pass anything.
                        toml::Value::Float(x) => {
                            return Err(bad(format!("`{limit}` must be a finite number, got {x}")))
                        }
                        other => {
                            return Err(bad(format!("`{limit}` must be a number, got {}", other.type_str())))
                        }
                    };
                    match limit.as_str() {
                        "max" => bounds.max = Some(number),
                        "min" => bounds.min = Some(number),
                        _ => {
                            return Err(bad(format!(
                                "unknown bound `{limit}`: use `max`, `min`, or `{key} = <value>`"
                            )))
                        }
                    }
                }
            }
            toml::Value::String(_)
            | toml::Value::Integer(_)
            | toml::Value::Float(_)
            | toml::Value::Boolean(_) => {
                let json = toml_scalar_to_json(value);
                if let Err(message) = accepts_or_why(key, json.clone()) {
                    return Err(bad(format!("{} is not a valid value: {message}", value)));
                }
                bounds.equals = Some(json);
            }
            other => {
                return Err(bad(format!(
                    "expected a value or a table of `max`/`min`, got {}",
                    other.type_str()
                )))
            }
        }
        out.insert(key.clone(), bounds);
    }
    Ok(out)
}

fn toml_scalar_to_json(value: &toml::Value) -> Value {
    match value {
        toml::Value::String(s) => Value::from(s.as_str()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(x) => Value::from(*x),
        toml::Value::Boolean(b) => Value::from(*b),
        _ => Value::Null,
    }
}

/// Whether `Row`'s field `metric` can hold `value`, asked of serde itself: the field types are
/// then known without a second list of them to keep in step with `Row`.
fn accepts_or_why(metric: &str, value: Value) -> Result<(), String> {
    let Ok(Value::Object(mut map)) = serde_json::to_value(Row::new("x", "x")) else {
        unreachable!("a Row serialises to a JSON object");
    };
    map.insert(metric.to_string(), value);
    serde_json::from_value::<Row>(Value::Object(map)).map(drop).map_err(|e| e.to_string())
}

fn accepts(metric: &str, value: Value) -> bool {
    accepts_or_why(metric, value).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_object_bounds_override_the_default_per_bound() {
        let t = Thresholds::parse(
            "[default]\nreached_pct.min = 90\nreached_pct.max = 100\n\
             [objects.cube]\nreached_pct.min = 99.5\n",
        )
        .unwrap();
        let cube = &t.for_object("cube")["reached_pct"];
        assert_eq!((cube.min, cube.max), (Some(99.5), Some(100.0)));
        assert_eq!(t.for_object("bunny")["reached_pct"].min, Some(90.0));
    }

    #[test]
    fn unknown_metric_names_the_key_and_lists_the_valid_ones() {
        let err = Thresholds::parse("[default]\nre_v.max = 1e-10\n").unwrap_err();
        let ThresholdsError::UnknownMetric { table, key, valid } = &err else {
            panic!("{err:?}");
        };
        assert_eq!((table.as_str(), key.as_str()), ("default", "re_v"));
        assert!(valid.contains("re_v_pct") && valid.contains("mean_tool_distance_mm"));
        assert!(err
            .to_string()
            .starts_with("unknown metric `re_v` in [default]; valid metrics: object, file, input_bytes, input_sha256, input_up, status"));

        let err = Thresholds::parse("[objects.cube]\nvolume_ratio = 1\n").unwrap_err();
        assert!(matches!(err, ThresholdsError::UnknownMetric { ref table, .. } if table == "objects.cube"));
        let err = Thresholds::parse("[defaults]\n").unwrap_err();
        assert_eq!(err, ThresholdsError::UnknownTable { key: "defaults".into() });
    }

    #[test]
    fn bounds_must_fit_the_field() {
        for (text, needle) in [
            ("[default]\nstatus = \"okay\"", "unknown variant"),
            ("[default]\nplane_method.max = 3", "numeric metric"),
            ("[default]\nre_v_pct.maximum = 3", "unknown bound `maximum`"),
            ("[default]\nre_v_pct.max = \"small\"", "must be a number"),
            ("[default]\nclosed = 1", "not a valid value"),
        ] {
            let err = Thresholds::parse(text).unwrap_err();
            assert!(matches!(err, ThresholdsError::BadBound { .. }), "{text}: {err:?}");
            assert!(err.to_string().contains(needle), "{text}: {err}");
        }
        assert!(Thresholds::parse("[default]\nclosed = true\nloops = 1\nplane_method = \"exact\"").is_ok());
    }

    #[test]
    fn nan_and_infinite_bounds_are_errors() {
        for text in [
            "[default]\nre_v_pct.max = nan",
            "[default]\nre_v_pct.min = -inf",
            "[objects.a]\nloops.max = inf",
        ] {
            let err = Thresholds::parse(text).unwrap_err();
            assert!(err.to_string().contains("must be a finite number"), "{text}: {err}");
        }
    }

    #[test]
    fn errors_know_their_line() {
        let text = "# gate\n[default]\nstatus = \"ok\"\nre_v_pct.max = nan\n\n[objects.cube]\nloops = 1\nvolume_ratio.max = 2\n";
        let lines = KeyLines::of(text);
        assert_eq!(lines.of_error(&Thresholds::parse(text).unwrap_err()), Some(4));
        let unknown = Thresholds::parse(&text.replace("nan", "1")).unwrap_err();
        assert!(matches!(unknown, ThresholdsError::UnknownMetric { .. }), "{unknown:?}");
        assert_eq!(lines.of_error(&unknown), Some(8));
        let object = ThresholdsError::UnknownObject { object: "cube".into(), present: String::new() };
        assert_eq!(lines.of_error(&object), Some(6));
        assert_eq!(lines.of_error(&ThresholdsError::UnknownTable { key: "default".into() }), Some(2));
    }

    #[test]
    fn expected_failures_are_a_top_level_list_of_names() {
        let t = Thresholds::parse("expected_failures = [\"a\", \"b c\"]\n[default]\nloops = 1\n").unwrap();
        assert_eq!(t.expected_failures, ["a", "b c"]);
        for (text, needle) in [
            ("expected_failures = \"a\"", "got string"),
            ("expected_failures = [\"a\", 3]", "got integer among them"),
            ("expected_failures = [\"a\", \"a\"]", "`a` is listed twice"),
            ("[default]\nexpected_failures = [\"a\"]", "move it above the first [table]"),
        ] {
            let err = Thresholds::parse(text).unwrap_err();
            assert!(err.to_string().contains(needle), "{text}: {err}");
        }
        let text = "# gate\nexpected_failures = 1\n";
        assert_eq!(KeyLines::of(text).of_error(&Thresholds::parse(text).unwrap_err()), Some(2));
        assert!(Thresholds::parse("expected_failures = [\"a\"]").unwrap().is_empty(), "it bounds nothing");
    }

    #[test]
    fn a_file_of_comments_bounds_nothing() {
        assert!(Thresholds::parse("# nothing yet\n").unwrap().is_empty());
        assert!(Thresholds::parse("[default]\n[objects.cube]\n").unwrap().is_empty());
        assert!(!Thresholds::parse("[objects.cube]\nloops = 1").unwrap().is_empty());
    }
}
