//! From Python to the library and back: arrays (anything numpy can read as n×3) to a [`Mesh`],
//! keyword settings to `eval`'s flags, and meshes and rows to numpy arrays and dicts.

use std::borrow::Cow;

use cutsim::api::{self, Mesh, Setting, Settings};
use nalgebra::Point3;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The mesh of `(vertices, faces)`, or of `vertices.vertices` and `.faces` when `faces` is `None`
/// (a `trimesh.Trimesh`, or a `cutsim.Solid`).
pub(crate) fn mesh_arg(vertices: &Bound<'_, PyAny>, faces: Option<&Bound<'_, PyAny>>) -> PyResult<Mesh> {
    let (vertices, faces) = match faces {
        Some(faces) => (vertices.clone(), faces.clone()),
        None if vertices.hasattr("vertices")? && vertices.hasattr("faces")? => {
            (vertices.getattr("vertices")?, vertices.getattr("faces")?)
        }
        None => {
            return Err(PyTypeError::new_err(
                "give vertices and faces, or one object with .vertices and .faces (a trimesh.Trimesh)",
            ))
        }
    };
    let vertices: PyArrayLike2<f64, AllowTypeChange> = vertices
        .extract()
        .map_err(|e| PyValueError::new_err(format!("vertices must be an n×3 array of numbers: {e}")))?;
    let faces: PyArrayLike2<i64, AllowTypeChange> = faces
        .extract()
        .map_err(|e| PyValueError::new_err(format!("faces must be an m×3 array of integers: {e}")))?;
    for (what, shape) in [("vertices", vertices.shape()), ("faces", faces.shape())] {
        if shape[1] != 3 {
            return Err(PyValueError::new_err(format!(
                "{what} must have 3 columns, not {} (shape {shape:?})",
                shape[1]
            )));
        }
    }
    // Row-major copies only for arrays that are not contiguous already.
    let coordinates: Cow<[f64]> = match vertices.as_slice() {
        Ok(flat) => Cow::Borrowed(flat),
        Err(_) => Cow::Owned(vertices.as_array().iter().copied().collect()),
    };
    let corners: Cow<[i64]> = match faces.as_slice() {
        Ok(flat) => Cow::Borrowed(flat),
        Err(_) => Cow::Owned(faces.as_array().iter().copied().collect()),
    };
    let n = vertices.shape()[0];
    if u32::try_from(n).is_err() {
        return Err(PyValueError::new_err(format!(
            "{n} vertices are more than cutsim numbers ({})",
            u32::MAX
        )));
    }
    // One branch-free pass (a negative index is a huge u64), then the conversion without checks.
    let count = n as u64;
    if !corners.iter().fold(true, |ok, &i| ok & ((i as u64) < count)) {
        let (at, i) =
            corners.iter().enumerate().find(|&(_, &i)| i as u64 >= count).expect("one is out of range");
        return Err(PyValueError::new_err(format!(
            "faces[{}] has vertex index {i}, but the vertices are numbered 0 to {}",
            at / 3,
            n as i64 - 1
        )));
    }
    let positions = coordinates.chunks_exact(3).map(|p| Point3::new(p[0], p[1], p[2])).collect();
    let triangles = corners.chunks_exact(3).map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect();
    Ok(Mesh::new(positions, triangles))
}

/// `(vertices n×3 float64, faces m×3 int64)`.
pub(crate) type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

pub(crate) fn mesh_arrays<'py>(py: Python<'py>, mesh: &Mesh) -> PyResult<MeshArrays<'py>> {
    Ok((points_array(py, &mesh.positions)?, faces_array(py, &mesh.triangles)?))
}

pub(crate) fn points_array<'py>(
    py: Python<'py>,
    points: &[Point3<f64>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 3])
}

pub(crate) fn faces_array<'py>(
    py: Python<'py>,
    triangles: &[[u32; 3]],
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let flat: Vec<i64> = triangles.iter().flatten().map(|&i| i64::from(i)).collect();
    PyArray1::from_vec(py, flat).reshape([triangles.len(), 3])
}

/// The keyword settings as eval's flags: True/False for a switch, a value's text otherwise (a
/// sequence as its items joined by commas: at=(0.3, 0, 0.3)); None leaves a setting out.
pub(crate) fn settings_arg(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut flags = Vec::new();
    for (name, value) in settings.into_iter().flat_map(|d| d.iter()) {
        let name: String = name.extract()?;
        if value.is_none() {
            continue;
        }
        let setting = if let Ok(on) = value.cast::<pyo3::types::PyBool>() {
            Setting::Switch(on.is_true())
        } else if let Ok(text) = value.extract::<String>() {
            Setting::Value(text)
        } else if value.hasattr("__fspath__")? {
            Setting::Value(value.call_method0("__fspath__")?.str()?.to_string())
        } else if value.is_instance_of::<pyo3::types::PyList>() || value.is_instance_of::<PyTuple>() {
            let items: Vec<String> =
                value.try_iter()?.map(|v| Ok(v?.str()?.to_string())).collect::<PyResult<_>>()?;
            Setting::Value(items.join(","))
        } else {
            Setting::Value(value.str()?.to_string())
        };
        flags.push((name, setting));
    }
    Settings::from_flags(&flags).map_err(PyValueError::new_err)
}

/// A str or an os.PathLike: a path, not a mesh or a list of paths.
pub(crate) fn is_path(value: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(value.is_instance_of::<pyo3::types::PyString>() || value.hasattr("__fspath__")?)
}

/// A row as a dict (metrics.json's object).
pub(crate) fn row_dict<'py>(py: Python<'py>, row: &api::Row) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, row).map_err(|e| PyRuntimeError::new_err(format!("cannot convert the row: {e}")))
}
