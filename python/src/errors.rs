//! cutsim's exceptions (the library's error kinds, and the stage a row failed in) and its warning
//! category, which carries each repair the mesh needed.

use std::ffi::CString;

use cutsim::api::{self, ErrorKind};
use pyo3::exceptions::{PyException, PyUserWarning};
use pyo3::prelude::*;

pyo3::create_exception!(cutsim, Error, PyException, "Base class of cutsim's errors.");

pyo3::create_exception!(
    cutsim,
    MeshError,
    Error,
    "The mesh does not bound a solid cutsim can repair, or its file cannot be read."
);

pyo3::create_exception!(
    cutsim,
    CutError,
    Error,
    "No closed cut: the plane misses the object, or no halving plane gives a closed section."
);

pyo3::create_exception!(
    cutsim,
    RobotError,
    Error,
    "The needle path, the placement or the robot's plan failed."
);

pyo3::create_exception!(cutsim, MeshWarning, PyUserWarning, "A repair or a suspicion about the mesh.");

pub(crate) fn library_error(error: api::Error) -> PyErr {
    match error.kind {
        ErrorKind::Mesh => MeshError::new_err(error.message),
        ErrorKind::Cut => CutError::new_err(error.message),
    }
}

/// Issues each of `warnings` as a cutsim.MeshWarning.
pub(crate) fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<MeshWarning>();
    warnings.iter().try_for_each(|warning| warn(py, &category, warning))
}

/// Issues `message` as a warning of `category`, attributed to the caller's line.
pub(crate) fn warn(py: Python<'_>, category: &Bound<'_, pyo3::types::PyType>, message: &str) -> PyResult<()> {
    let message = CString::new(message.replace('\0', " ")).expect("no NUL left");
    PyErr::warn(py, category.as_any(), &message, 2)
}

/// Issues the warnings not among `issued`.
pub(crate) fn warn_new(py: Python<'_>, warnings: &[String], issued: &[String]) -> PyResult<()> {
    let new: Vec<String> = warnings.iter().filter(|w| !issued.contains(w)).cloned().collect();
    warn_all(py, &new)
}
