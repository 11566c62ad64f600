//! `docs/configuration.md` against the configuration structs: the table lists
//! exactly the keys the configuration has, with the defaults the parser fills
//! in and the bounds the validation enforces.

use std::collections::BTreeMap;
use std::path::Path;

use toml::Value;
use wbc_core::{ConfigError, ControllerConfig};

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// Tables whose keys are data (joint names), documented as one row.
const MAP_KEYS: [&str; 2] = ["joints.comfort", "stabilizer_variants"];

struct Row {
    key: String,
    default: String,
    bounds: String,
}

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn rows() -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(repo("docs/configuration.md"))?;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() != 6 {
            return Err(format!("a row of 6 cells expected: {line}").into());
        }
        rows.push(Row {
            key: cells[0].trim_matches('`').to_string(),
            default: cells[3].trim_matches('`').to_string(),
            bounds: cells[4].to_string(),
        });
    }
    Ok(rows)
}

/// Every leaf of a TOML table, by dotted key.
fn flatten(prefix: &str, value: &Value, out: &mut BTreeMap<String, Value>) {
    match value {
        Value::Table(t) if !MAP_KEYS.contains(&prefix) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        _ => {
            out.insert(prefix.to_string(), value.clone());
        }
    }
}

fn leaves(cfg: &ControllerConfig) -> Result<BTreeMap<String, Value>, Box<dyn std::error::Error>> {
    let mut out = BTreeMap::new();
    flatten(
        "",
        &toml::from_str::<Value>(&cfg.to_toml_string())?,
        &mut out,
    );
    Ok(out)
}

fn hoap3_text() -> Result<String, std::io::Error> {
    std::fs::read_to_string(repo("models/hoap3.toml"))
}

/// HOAP-3's file with only the sections that have no defaults.
fn required_only() -> Result<String, Box<dyn std::error::Error>> {
    let mut full: toml::Table = toml::from_str(&hoap3_text()?)?;
    full.retain(|k, _| k == "frames" || k == "feet");
    Ok(toml::to_string(&full)?)
}

#[test]
fn the_table_lists_every_key_once() -> TestResult {
    let documented: Vec<String> = rows()?.into_iter().map(|r| r.key).collect();
    let mut unique = documented.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), documented.len(), "a key is listed twice");
    let cfg = ControllerConfig::from_toml_str(&hoap3_text()?, "hoap3.toml")?;
    let actual: Vec<String> = leaves(&cfg)?.into_keys().collect();
    assert_eq!(unique, actual, "docs/configuration.md against the structs");
    Ok(())
}

#[test]
fn the_defaults_are_those_the_parser_fills_in() -> TestResult {
    let defaults = leaves(&ControllerConfig::from_toml_str(
        &required_only()?,
        "required",
    )?)?;
    let required = toml::from_str::<Value>(&required_only()?)?;
    let mut required_keys = BTreeMap::new();
    flatten("", &required, &mut required_keys);
    for row in rows()? {
        match row.default.as_str() {
            "required" => assert!(
                required_keys.contains_key(&row.key),
                "{} is documented as required",
                row.key
            ),
            "all joints" | "none" | "the paper's stack" => {
                assert!(!defaults.contains_key(&row.key), "{}", row.key)
            }
            "mid-range" => assert_eq!(
                defaults.get(&row.key),
                Some(&Value::Table(toml::Table::new())),
                "{}",
                row.key
            ),
            literal => {
                let documented: Value = toml::from_str::<toml::Table>(&format!("v = {literal}"))?
                    .remove("v")
                    .ok_or("no value")?;
                assert_eq!(defaults.get(&row.key), Some(&documented), "{}", row.key);
            }
        }
    }
    Ok(())
}

/// HOAP-3's configuration with `key` set to `value`, parsed and validated.
fn with(key: &str, value: f64) -> Result<Result<ControllerConfig, ConfigError>, toml::de::Error> {
    with_value(key, Value::Float(value))
}

/// [`with`] for a value of any TOML type.
fn with_value(
    key: &str,
    value: Value,
) -> Result<Result<ControllerConfig, ConfigError>, toml::de::Error> {
    let mut doc: Value = toml::from_str(&hoap3_text().map_err(serde::de::Error::custom)?)?;
    let mut slot = &mut doc;
    for part in key.split('.') {
        slot = match slot.get_mut(part) {
            Some(s) => s,
            None => return Err(serde::de::Error::custom(format!("no {key}"))),
        };
    }
    *slot = value;
    let text = toml::to_string(&doc).map_err(serde::de::Error::custom)?;
    Ok(ControllerConfig::from_toml_str(&text, "edited"))
}

fn refused(key: &str, value: f64) -> bool {
    match with(key, value) {
        Ok(Err(ConfigError::Invalid { field, .. })) => {
            assert_eq!(field, key, "the error names the key");
            true
        }
        Ok(Ok(_)) => false,
        other => panic!("{key} = {value}: {other:?}"),
    }
}

#[test]
fn the_bounds_are_those_the_validation_enforces() -> TestResult {
    let mut checked = 0;
    for row in rows()? {
        let key = row.key.as_str();
        let (accepted, refused_values): (Vec<f64>, Vec<f64>) = match row.bounds.as_str() {
            "> 0" => (vec![1e-6, 1.0], vec![0.0, -1.0, f64::NAN, f64::INFINITY]),
            ">= 0" => (vec![0.0, 1.0], vec![-1e-6, f64::NAN]),
            "[0, 1]" => (vec![0.0, 0.5, 1.0], vec![-1e-6, 1.0 + 1e-6, f64::NAN]),
            "[0, 0.5]" => (vec![0.0, 0.25, 0.5], vec![-1e-6, 0.5 + 1e-6, f64::NAN]),
            "[0, 0.05]" => (vec![0.0, 0.025, 0.05], vec![-1e-6, 0.05 + 1e-6, f64::NAN]),
            "[1e-6, 1]" => (
                vec![1e-6, 1e-3, 1.0],
                vec![0.0, 9e-7, 1.0 + 1e-9, 1e300, f64::NAN],
            ),
            "integer >= 1" => {
                let int = |v: i64| with_value(key, Value::Integer(v));
                assert!(matches!(int(1), Ok(Ok(_))), "{key} = 1");
                assert!(matches!(int(10), Ok(Ok(_))), "{key} = 10");
                assert!(
                    matches!(int(0), Ok(Err(ConfigError::Invalid { ref field, .. })) if field == key),
                    "{key} = 0"
                );
                // Negative and fractional values are refused by the parser.
                assert!(matches!(int(-1), Ok(Err(_))), "{key} = -1");
                assert!(matches!(with(key, 1.5), Ok(Err(_))), "{key} = 1.5");
                checked += 1;
                continue;
            }
            other => {
                assert!(
                    ["", "finite", "a frame of the model", "joints of the model"].contains(&other),
                    "{key}: bound {other:?} is neither numeric nor a known kind"
                );
                continue;
            }
        };
        for v in accepted {
            assert!(!refused(key, v), "{key} = {v} is within {}", row.bounds);
        }
        for v in refused_values {
            assert!(refused(key, v), "{key} = {v} is outside {}", row.bounds);
        }
        checked += 1;
    }
    assert!(checked > 30, "only {checked} rows with numeric bounds");
    Ok(())
}
