//! A run config from Python: the TOML file (or the defaults) with keyword overrides merged
//! as tables, then parsed and checked by the environment crate's own `Config` (the trainer
//! reads the same files with the same code); the per-user box cache; the built-in surrogate.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use wakesteer_env::config::{Config, LagrangianConfig};

pub(crate) fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub(crate) fn runtime_err(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A Python value as TOML (a dict is a table: nested keys such as `wake={"deficit": ...}`).
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(toml::Value::Boolean(b));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(l) = v.downcast::<PyList>() {
        return Ok(toml::Value::Array(
            l.iter().map(|x| to_toml(&x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(l) = v.downcast::<PyTuple>() {
        return Ok(toml::Value::Array(
            l.iter().map(|x| to_toml(&x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(d) = v.downcast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    Err(value_err(format!("cannot use {v} in a config")))
}

/// Put `value` at `path` in `table`; tables merge key by key (an override of `env.wake`
/// keeps the file's other wake keys).
fn merge(table: &mut toml::Table, path: &[String], value: toml::Value) -> PyResult<()> {
    let (first, rest) = path.split_first().expect("a key");
    if rest.is_empty() {
        match (table.get_mut(first), value) {
            (Some(toml::Value::Table(old)), toml::Value::Table(new)) => {
                for (k, v) in new {
                    merge(old, &[k], v)?;
                }
            }
            (_, v) => {
                table.insert(first.clone(), v);
            }
        }
        return Ok(());
    }
    let sub = table
        .entry(first.clone())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let sub = sub
        .as_table_mut()
        .ok_or_else(|| value_err(format!("config: {first} is not a table")))?;
    merge(sub, rest, value)
}

const SECTIONS: [&str; 4] = ["env", "sac", "train", "lagrangian"];

/// The full path of an override key: `section.key[.sub...]`, or a bare `key[.sub...]` of
/// `env`, `sac`, `train` or `lagrangian` (the first that has it).
fn override_path(key: &str, value: &toml::Value) -> PyResult<Vec<String>> {
    let parts: Vec<String> = key.split('.').map(str::to_string).collect();
    if parts.iter().any(String::is_empty) {
        return Err(value_err(format!("config key {key:?}: empty part")));
    }
    if parts.len() >= 2 && SECTIONS.contains(&parts[0].as_str()) {
        return Ok(parts);
    }
    let mut defaults = toml::Table::try_from(Config::default()).map_err(runtime_err)?;
    defaults.insert(
        "lagrangian".into(),
        toml::Value::Table(
            toml::Table::try_from(LagrangianConfig::default()).map_err(runtime_err)?,
        ),
    );
    let has = |s: &str| {
        defaults
            .get(s)
            .and_then(|t| t.as_table())
            .is_some_and(|t| t.contains_key(&parts[0]))
    };
    // Keys left out of the saved config at their defaults: the section whose parser takes it.
    let takes = |s: &str| {
        let mut t = toml::Table::new();
        let mut inner = toml::Table::new();
        inner.insert(parts[0].clone(), value.clone());
        t.insert(s.to_string(), toml::Value::Table(inner));
        toml::Value::Table(t).try_into::<Config>().is_ok()
    };
    let section = SECTIONS
        .into_iter()
        .find(|s| has(s))
        .or_else(|| {
            (parts.len() == 1)
                .then(|| SECTIONS.into_iter().find(|s| takes(s)))
                .flatten()
        })
        .ok_or_else(|| value_err(format!("unknown config key {key:?}")))?;
    let mut path = vec![section.to_string()];
    path.extend(parts);
    Ok(path)
}

/// The per-user box cache: `$WAKESTEER_BOX_CACHE`, else `$XDG_CACHE_HOME/wakesteer/boxes`,
/// else `~/.cache/wakesteer/boxes`, else `boxes` in the temp folder.
fn user_box_cache() -> String {
    if let Some(d) = std::env::var_os("WAKESTEER_BOX_CACHE") {
        return d.to_string_lossy().into_owned();
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|d| !d.is_empty())
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    base.join("wakesteer").join("boxes").display().to_string()
}

/// The config file (or the defaults) with `overrides` applied (keys as in
/// [`override_path`], dict values merged as tables); unknown keys are refused by the config's
/// own parser and every value by `Config::validate`. The box cache is the per-user folder
/// unless the file gives an absolute path or the overrides give `box_cache`.
pub(crate) fn load_config(
    path: Option<&str>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Config> {
    let text = match path {
        Some(p) => std::fs::read_to_string(p).map_err(|e| value_err(format!("{p}: {e}")))?,
        None => String::new(),
    };
    let mut table: toml::Table = toml::from_str(&text).map_err(value_err)?;
    let mut cache_given = table
        .get("env")
        .and_then(|e| e.get("box_cache"))
        .and_then(|c| c.as_str())
        .is_some_and(|c| std::path::Path::new(c).is_absolute());
    if let Some(o) = overrides {
        for (k, v) in o.iter() {
            let key: String = k.extract()?;
            let value = to_toml(&v)?;
            let path = override_path(&key, &value)?;
            if path == ["env", "box_cache"] {
                cache_given = true;
            }
            merge(&mut table, &path, value)?;
        }
    }
    if !cache_given {
        merge(
            &mut table,
            &["env".into(), "box_cache".into()],
            toml::Value::String(user_box_cache()),
        )?;
    }
    let text = toml::to_string(&table).map_err(runtime_err)?;
    let mut cfg = Config::from_toml(&text).map_err(value_err)?;
    // Outside the repository the default surrogate path does not exist: use the copy built
    // into the module (the same file, bit for bit).
    let default = Config::default().env.surrogate;
    if cfg.env.surrogate == default && !std::path::Path::new(&cfg.env.surrogate).exists() {
        let dir = std::env::temp_dir().join(format!("wakesteer-{}", env!("CARGO_PKG_VERSION")));
        let file = dir.join("del_surrogate.bin");
        let stale = std::fs::read(&file).map_or(true, |b| b != SHIPPED_SURROGATE);
        if stale {
            std::fs::create_dir_all(&dir)
                .map_err(|e| runtime_err(format!("{}: {e}", dir.display())))?;
            // Write under a process-unique name, then rename (parallel workers).
            let tmp = dir.join(format!("del_surrogate.bin.{}", std::process::id()));
            std::fs::write(&tmp, SHIPPED_SURROGATE)
                .and_then(|_| std::fs::rename(&tmp, &file))
                .map_err(|e| runtime_err(format!("{}: {e}", file.display())))?;
        }
        cfg.env.surrogate = file.display().to_string();
    }
    Ok(cfg)
}

/// The repository's DEL surrogate, built in.
const SHIPPED_SURROGATE: &[u8] = include_bytes!("../../sim/data/del_surrogate.bin");
