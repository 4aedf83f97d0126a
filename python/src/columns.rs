//! JSON records as columns: each leaf of a record's JSON object (nested objects joined by `_`, as
//! the replay CSV names them) becomes a numpy float column (NaN where absent), a bool column or a
//! list of strings (None where absent). The values are the JSON's, so they equal the CLI's.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use std::collections::HashMap;

enum Column {
    /// Only nulls so far (this many).
    Unknown(usize),
    Number(Vec<f64>),
    Flag(Vec<Option<bool>>),
    Text(Vec<Option<String>>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Self::Unknown(n) => *n,
            Self::Number(v) => v.len(),
            Self::Flag(v) => v.len(),
            Self::Text(v) => v.len(),
        }
    }

    fn push_null(&mut self) {
        match self {
            Self::Unknown(n) => *n += 1,
            Self::Number(v) => v.push(f64::NAN),
            Self::Flag(v) => v.push(None),
            Self::Text(v) => v.push(None),
        }
    }

    fn push(&mut self, value: &Value) {
        if let Self::Unknown(n) = *self {
            *self = match value {
                Value::Bool(_) => Self::Flag(vec![None; n]),
                Value::Number(_) => Self::Number(vec![f64::NAN; n]),
                Value::Null => Self::Unknown(n),
                _ => Self::Text(vec![None; n]),
            };
        }
        match (self, value) {
            (_, Value::Null) | (Self::Unknown(_), _) => {}
            (Self::Number(v), Value::Number(x)) => v.push(x.as_f64().unwrap_or(f64::NAN)),
            (Self::Flag(v), Value::Bool(b)) => v.push(Some(*b)),
            (Self::Text(v), Value::String(s)) => v.push(Some(s.clone())),
            (Self::Text(v), other) => v.push(Some(other.to_string())),
            (column, _) => column.push_null(),
        }
        // A null pushed nothing above.
    }
}

/// Records gathered column by column, in the order their fields first appear.
#[derive(Default)]
pub struct Columns {
    names: Vec<String>,
    index: HashMap<String, usize>,
    columns: Vec<Column>,
    rows: usize,
    /// The JSON type (`string`, `boolean`, `number`) of fields that may be null throughout.
    types: HashMap<String, String>,
}

fn leaves<'v>(prefix: &str, value: &'v Value, out: &mut Vec<(String, &'v Value)>) {
    if let Value::Object(map) = value {
        for (key, v) in map {
            let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}_{key}") };
            if v.is_object() {
                leaves(&name, v, out);
            } else {
                out.push((name, v));
            }
        }
    }
}

impl Columns {
    /// Columns whose all-null fields take their type from `types` (name → JSON Schema type).
    pub fn with_types(types: HashMap<String, String>) -> Self {
        Self { types, ..Self::default() }
    }

    /// One more record (a JSON object).
    pub fn push(&mut self, record: &Value) {
        let mut cells = Vec::new();
        leaves("", record, &mut cells);
        for (name, value) in cells {
            let k = match self.index.get(&name) {
                Some(&k) => k,
                None => {
                    self.index.insert(name.clone(), self.names.len());
                    self.names.push(name);
                    self.columns.push(Column::Unknown(self.rows));
                    self.columns.len() - 1
                }
            };
            let column = &mut self.columns[k];
            if value.is_null() {
                column.push_null();
            } else {
                column.push(value);
            }
        }
        self.rows += 1;
        for column in &mut self.columns {
            while column.len() < self.rows {
                column.push_null();
            }
        }
    }

    /// The columns as a dict of numpy arrays and lists.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let out = PyDict::new(py);
        for (name, column) in self.names.into_iter().zip(self.columns) {
            match column {
                Column::Unknown(n) if self.types.get(&name).is_some_and(|t| t != "number" && t != "integer") => {
                    out.set_item(name, vec![None::<String>; n])?
                }
                Column::Unknown(n) => out.set_item(name, PyArray1::from_vec(py, vec![f64::NAN; n]))?,
                Column::Number(v) => out.set_item(name, PyArray1::from_vec(py, v))?,
                Column::Flag(v) => out.set_item(name, v)?,
                Column::Text(v) => out.set_item(name, v)?,
            }
        }
        Ok(out)
    }
}
