//! Library errors as Python exceptions of `stratotether._errors`, with the message the command
//! line prints: the error and its causes joined by ": " (what `anyhow`'s `{:#}` shows).

use pyo3::prelude::*;
use std::error::Error;
use stratotether::plan::{PlanError, PlanErrorKind};

/// `error` and its causes, as the CLI prints them.
pub fn message(error: &dyn Error) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

/// A Python exception of class `class` (in `stratotether._errors`) with `text`.
pub fn raise(py: Python<'_>, class: &str, text: String) -> PyErr {
    match py.import("stratotether._errors").and_then(|m| m.getattr(class)) {
        Ok(cls) => PyErr::from_type(cls.cast_into().expect("an exception class"), text),
        Err(e) => e,
    }
}

/// The exception class a plan error belongs to.
pub fn class_of(error: &PlanError) -> &'static str {
    match error.kind() {
        PlanErrorKind::Scenario => "ScenarioError",
        PlanErrorKind::Option => "OptionError",
        PlanErrorKind::Wind => "WindFileError",
        PlanErrorKind::Output => "OutputError",
        PlanErrorKind::Run => "RunError",
    }
}

/// A plan error as its Python exception.
pub fn plan_error(py: Python<'_>, error: PlanError) -> PyErr {
    raise(py, class_of(&error), message(&error))
}

/// Converts plan results: `.map_err(to_py(py))`.
pub fn to_py(py: Python<'_>) -> impl Fn(PlanError) -> PyErr + '_ {
    move |e| plan_error(py, e)
}
