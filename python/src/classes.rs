//! The result classes (Solid, Plane, Loop, Cut), read-only views of the library's answers, and
//! the arguments that take them back (a Solid to cut, a Plane to cut along).

use std::sync::Arc;

use cutsim::api::{self, Mesh};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{mesh_arg, mesh_arrays};
use crate::errors::{library_error, warn_all};
use crate::worker::detached;

/// A solid as cutsim's eval prepares it: welded, repaired, outward; in the input's units, a file
/// turned z-up. Solid(vertices, faces) prepares arrays (or a trimesh.Trimesh); cutsim.load reads a
/// file. It stays prepared: cut(solid, plane) and halving_plane(solid) skip the repair.
#[pyclass(frozen, module = "cutsim")]
pub(crate) struct Solid {
    pub(crate) inner: Arc<api::Solid>,
    /// n×3 float64 vertex positions.
    #[pyo3(get)]
    pub(crate) vertices: Py<PyArray2<f64>>,
    /// m×3 int64 corner indices, counter-clockwise seen from outside.
    #[pyo3(get)]
    pub(crate) faces: Py<PyArray2<i64>>,
    /// Enclosed volume, the input's units³.
    #[pyo3(get)]
    pub(crate) volume: f64,
}

#[pymethods]
impl Solid {
    #[new]
    #[pyo3(signature = (vertices, faces = None))]
    fn py_new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mesh = mesh_arg(vertices, faces)?;
        let solid = detached(py, || {}, move || api::solid(mesh))?.map_err(library_error)?;
        Self::of(py, solid)
    }

    /// The file's up axis it was turned z-up from: "x", "y" or "z" (z for arrays).
    #[getter]
    fn up(&self) -> &'static str {
        self.inner.up.as_str()
    }

    /// The repairs and suspicions (each also issued as a cutsim.MeshWarning).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }

    /// Connected components.
    #[getter]
    fn shells(&self) -> usize {
        self.inner.shells()
    }

    /// Closed as read, before any hole was filled.
    #[getter]
    fn closed(&self) -> bool {
        self.inner.closed()
    }

    /// Holes were filled or triangles turned.
    #[getter]
    fn repaired(&self) -> bool {
        self.inner.repaired()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "cutsim.Solid({} vertices, {} faces, volume={}, shells={})",
            self.vertices.bind(py).shape()[0],
            self.faces.bind(py).shape()[0],
            self.volume,
            self.inner.shells()
        )
    }
}

impl Solid {
    pub(crate) fn of(py: Python<'_>, solid: api::Solid) -> PyResult<Self> {
        warn_all(py, solid.warnings())?;
        let (vertices, faces) = mesh_arrays(py, &solid.mesh())?;
        let volume = solid.volume().map_err(library_error)?;
        Ok(Self { inner: Arc::new(solid), vertices: vertices.unbind(), faces: faces.unbind(), volume })
    }
}

/// What to cut: a prepared cutsim.Solid, or arrays to prepare first.
pub(crate) enum Input {
    Solid(Arc<api::Solid>),
    Mesh(Mesh),
}

impl Input {
    pub(crate) fn of(vertices: &Bound<'_, PyAny>, faces: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        match (vertices.cast::<Solid>(), faces) {
            (Ok(solid), None) => Ok(Self::Solid(Arc::clone(&solid.get().inner))),
            _ => mesh_arg(vertices, faces).map(Self::Mesh),
        }
    }

    pub(crate) fn solid(self) -> Result<Arc<api::Solid>, api::Error> {
        match self {
            Self::Solid(solid) => Ok(solid),
            Self::Mesh(mesh) => api::solid(mesh).map(Arc::new),
        }
    }

    /// The warnings a solid given has issued already.
    pub(crate) fn issued(&self) -> Vec<String> {
        match self {
            Self::Solid(solid) => solid.warnings().to_vec(),
            Self::Mesh(_) => Vec::new(),
        }
    }
}

/// A plane n·x = offset: the halving plane found, or one to cut along.
#[pyclass(frozen, get_all, module = "cutsim")]
pub(crate) struct Plane {
    /// Unit normal (3 float64); "above" is the side it points to.
    pub(crate) normal: Py<PyArray1<f64>>,
    /// d of n·x = d.
    pub(crate) offset: f64,
    /// How many times the search computed the volume on one side (0 for a plane given).
    pub(crate) evaluations: usize,
    /// |V_above − V_below| / V in % (thesis eq. 4): the search's, or the halves' after cut().
    pub(crate) re_v_pct: f64,
}

#[pymethods]
impl Plane {
    /// Plane(normal, offset): the plane normal·x = offset; the normal need not be unit.
    #[new]
    fn new(py: Python<'_>, normal: [f64; 3], offset: f64) -> PyResult<Self> {
        let plane = unit_plane(normal, offset)?;
        Self::of(py, &api::HalvingPlane { plane, evaluations: 0, re_v_pct: f64::NAN })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let n: Vec<f64> = self.normal.bind(py).to_vec()?;
        Ok(format!("cutsim.Plane(normal=[{}, {}, {}], offset={})", n[0], n[1], n[2], self.offset))
    }
}

impl Plane {
    pub(crate) fn of(py: Python<'_>, found: &api::HalvingPlane) -> PyResult<Self> {
        let n = found.plane.normal;
        Ok(Self {
            normal: PyArray1::from_vec(py, vec![n.x, n.y, n.z]).unbind(),
            offset: found.plane.offset,
            evaluations: found.evaluations,
            re_v_pct: found.re_v_pct,
        })
    }
}

/// normal·x = offset with the normal made unit (and the offset with it).
pub(crate) fn unit_plane(normal: [f64; 3], offset: f64) -> PyResult<api::Plane> {
    let n = Vector3::from(normal);
    let length = n.norm();
    if !(length.is_finite() && length > 0.0 && offset.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "a plane needs a finite, non-zero normal and a finite offset, not {normal:?} and {offset}"
        )));
    }
    Ok(api::Plane { normal: n / length, offset: offset / length })
}

/// The plane argument: a cutsim.Plane, or (normal, offset).
pub(crate) fn plane_arg(plane: &Bound<'_, PyAny>) -> PyResult<api::Plane> {
    if let Ok(given) = plane.cast::<Plane>() {
        let given = given.get();
        let n: Vec<f64> = given.normal.bind(plane.py()).to_vec()?;
        return unit_plane([n[0], n[1], n[2]], given.offset);
    }
    let (normal, offset): ([f64; 3], f64) = plane.extract().map_err(|_| {
        PyTypeError::new_err("plane must be a cutsim.Plane or (normal, offset), normal three numbers")
    })?;
    unit_plane(normal, offset)
}

/// One closed loop of the section.
#[pyclass(frozen, get_all, module = "cutsim")]
pub(crate) struct Loop {
    /// k×3 float64 points, first not repeated, counter-clockwise seen from the normal's side.
    pub(crate) points: Py<PyArray2<f64>>,
    /// "outer" (a region's boundary), "hole", or "inside" (within other shells' material).
    pub(crate) kind: String,
    /// The solid (outer shell with its cavities) the loop bounds.
    pub(crate) solid: u32,
}

#[pymethods]
impl Loop {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "cutsim.Loop({}, {} points, solid={})",
            self.kind,
            self.points.bind(py).shape()[0],
            self.solid
        )
    }
}

/// Two closed halves and their section, in the input's coordinates.
#[pyclass(frozen, get_all, module = "cutsim")]
pub(crate) struct Cut {
    /// (vertices, faces) of the half with n·x ≥ d, closed by its cap.
    pub(crate) above: Py<PyTuple>,
    /// (vertices, faces) of the half with n·x ≤ d, closed by its cap.
    pub(crate) below: Py<PyTuple>,
    /// The section's loops.
    pub(crate) loops: Vec<Py<Loop>>,
    /// The plane cut; its re_v_pct is measured on the halves.
    pub(crate) plane: Py<Plane>,
    /// Planes tried after the first could not be cut (0 when it could).
    pub(crate) retries: u64,
    /// Area of one cap.
    pub(crate) cap_area: f64,
    /// Volume of the repaired solid.
    pub(crate) volume: f64,
    /// Volume of the half above.
    pub(crate) volume_above: f64,
    /// Volume of the half below.
    pub(crate) volume_below: f64,
    /// The repairs and suspicions (each also issued as a cutsim.MeshWarning).
    pub(crate) warnings: Vec<String>,
}

#[pymethods]
impl Cut {
    fn __repr__(&self) -> String {
        format!(
            "cutsim.Cut({} loops, volume_above={}, volume_below={}, cap_area={})",
            self.loops.len(),
            self.volume_above,
            self.volume_below,
            self.cap_area
        )
    }
}
