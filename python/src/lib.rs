//! The Python bindings of cutsim: they convert and nothing else. numpy arrays become the library's
//! [`Mesh`], keyword settings become `eval`'s flags ([`Settings::from_flags`]), and the library's
//! halves, planes and rows ([`cutsim::api`]) become arrays, small classes and dicts. Every call
//! runs on a worker thread with the GIL released, while this thread wakes every 50 ms to let
//! Ctrl-C through.

use std::ffi::CString;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use cutsim::api::{self, Axis, ErrorKind, Mesh, Setting, Settings};
use nalgebra::{Point3, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyRuntimeError, PyTypeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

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

fn library_error(error: api::Error) -> PyErr {
    match error.kind {
        ErrorKind::Mesh => MeshError::new_err(error.message),
        ErrorKind::Cut => CutError::new_err(error.message),
    }
}

/// Runs `work` on a worker thread with the GIL released; Ctrl-C (any pending signal) stops the
/// wait with its exception, after `interrupted` has been told.
fn detached<T: Send + 'static>(
    py: Python<'_>,
    interrupted: impl FnOnce(),
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (sender, receiver) = mpsc::channel();
    std::thread::Builder::new()
        .name("cutsim".into())
        .spawn(move || {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let _ = sender.send(outcome);
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut receiver = receiver;
    loop {
        // The receiver goes into the GIL-free closure and back (it may not be shared).
        let (answer, back) = py.detach(move || (receiver.recv_timeout(Duration::from_millis(50)), receiver));
        receiver = back;
        match answer {
            Ok(Ok(value)) => return Ok(value),
            Ok(Err(panic)) => {
                let what = panic
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| panic.downcast_ref::<&str>().copied())
                    .unwrap_or("unknown");
                return Err(PyRuntimeError::new_err(format!("internal error ({what}); please report it")));
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(signal) = py.check_signals() {
                    interrupted();
                    return Err(signal);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("the worker thread stopped without an answer"))
            }
        }
    }
}

/// The mesh of `(vertices, faces)`, or of `vertices.vertices` and `.faces` when `faces` is `None`
/// (a `trimesh.Trimesh`, or a `cutsim.Mesh`).
fn mesh_arg(vertices: &Bound<'_, PyAny>, faces: Option<&Bound<'_, PyAny>>) -> PyResult<Mesh> {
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
    let n = vertices.shape()[0];
    let positions: Vec<Point3<f64>> = match vertices.as_slice() {
        Ok(flat) => flat.chunks_exact(3).map(|p| Point3::new(p[0], p[1], p[2])).collect(),
        Err(_) => vertices.as_array().rows().into_iter().map(|p| Point3::new(p[0], p[1], p[2])).collect(),
    };
    let index = |k: usize, i: i64| {
        u32::try_from(i).ok().filter(|&i| (i as usize) < n).ok_or_else(|| {
            PyValueError::new_err(format!(
                "faces[{k}] has vertex index {i}, but the vertices are numbered 0 to {}",
                n as i64 - 1
            ))
        })
    };
    let triangle = |k: usize, t: [i64; 3]| Ok([index(k, t[0])?, index(k, t[1])?, index(k, t[2])?]);
    let triangles: PyResult<Vec<[u32; 3]>> = match faces.as_slice() {
        Ok(flat) => flat.chunks_exact(3).enumerate().map(|(k, t)| triangle(k, [t[0], t[1], t[2]])).collect(),
        Err(_) => faces
            .as_array()
            .rows()
            .into_iter()
            .enumerate()
            .map(|(k, t)| triangle(k, [t[0], t[1], t[2]]))
            .collect(),
    };
    Ok(Mesh::new(positions, triangles?))
}

/// `(vertices n×3 float64, faces m×3 int64)`.
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

fn mesh_arrays<'py>(py: Python<'py>, mesh: &Mesh) -> PyResult<MeshArrays<'py>> {
    Ok((points_array(py, &mesh.positions)?, faces_array(py, &mesh.triangles)?))
}

fn points_array<'py>(py: Python<'py>, points: &[Point3<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 3])
}

fn faces_array<'py>(py: Python<'py>, triangles: &[[u32; 3]]) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let flat: Vec<i64> = triangles.iter().flatten().map(|&i| i64::from(i)).collect();
    PyArray1::from_vec(py, flat).reshape([triangles.len(), 3])
}

fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<MeshWarning>();
    for warning in warnings {
        let message = CString::new(warning.replace('\0', " ")).expect("no NUL left");
        PyErr::warn(py, category.as_any(), &message, 2)?;
    }
    Ok(())
}

/// A solid as cutsim's eval prepares it: welded, repaired, outward; in the input's units, a file
/// turned z-up. Solid(vertices, faces) prepares arrays (or a trimesh.Trimesh); cutsim.load reads a
/// file. It stays prepared: cut(solid, plane) and halving_plane(solid) skip the repair.
#[pyclass(frozen, module = "cutsim")]
struct Solid {
    inner: Arc<api::Solid>,
    /// n×3 float64 vertex positions.
    #[pyo3(get)]
    vertices: Py<PyArray2<f64>>,
    /// m×3 int64 corner indices, counter-clockwise seen from outside.
    #[pyo3(get)]
    faces: Py<PyArray2<i64>>,
    /// Enclosed volume, the input's units³.
    #[pyo3(get)]
    volume: f64,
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
    fn of(py: Python<'_>, solid: api::Solid) -> PyResult<Self> {
        warn_all(py, solid.warnings())?;
        let (vertices, faces) = mesh_arrays(py, &solid.mesh())?;
        let volume = solid.volume().map_err(library_error)?;
        Ok(Self { inner: Arc::new(solid), vertices: vertices.unbind(), faces: faces.unbind(), volume })
    }
}

/// What to cut: a prepared cutsim.Solid, or arrays to prepare first.
enum Input {
    Solid(Arc<api::Solid>),
    Mesh(Mesh),
}

impl Input {
    fn of(vertices: &Bound<'_, PyAny>, faces: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        match (vertices.cast::<Solid>(), faces) {
            (Ok(solid), None) => Ok(Self::Solid(Arc::clone(&solid.get().inner))),
            _ => mesh_arg(vertices, faces).map(Self::Mesh),
        }
    }

    fn solid(self) -> Result<Arc<api::Solid>, api::Error> {
        match self {
            Self::Solid(solid) => Ok(solid),
            Self::Mesh(mesh) => api::solid(mesh).map(Arc::new),
        }
    }

    /// The warnings a solid given has issued already.
    fn issued(&self) -> Vec<String> {
        match self {
            Self::Solid(solid) => solid.warnings().to_vec(),
            Self::Mesh(_) => Vec::new(),
        }
    }
}

/// Issues the warnings not among `issued`.
fn warn_new(py: Python<'_>, warnings: &[String], issued: &[String]) -> PyResult<()> {
    let new: Vec<String> = warnings.iter().filter(|w| !issued.contains(w)).cloned().collect();
    warn_all(py, &new)
}

/// A plane n·x = offset: the halving plane found, or one to cut along.
#[pyclass(frozen, get_all, module = "cutsim")]
struct Plane {
    /// Unit normal (3 float64); "above" is the side it points to.
    normal: Py<PyArray1<f64>>,
    /// d of n·x = d.
    offset: f64,
    /// How many times the search computed the volume on one side (0 for a plane given).
    evaluations: usize,
    /// |V_above − V_below| / V in % (thesis eq. 4): the search's, or the halves' after cut().
    re_v_pct: f64,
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
    fn of(py: Python<'_>, found: &api::HalvingPlane) -> PyResult<Self> {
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
fn unit_plane(normal: [f64; 3], offset: f64) -> PyResult<api::Plane> {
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
fn plane_arg(plane: &Bound<'_, PyAny>) -> PyResult<api::Plane> {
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
struct Loop {
    /// k×3 float64 points, first not repeated, counter-clockwise seen from the normal's side.
    points: Py<PyArray2<f64>>,
    /// "outer" (a region's boundary), "hole", or "inside" (within other shells' material).
    kind: String,
    /// The solid (outer shell with its cavities) the loop bounds.
    solid: u32,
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
struct Cut {
    /// (vertices, faces) of the half with n·x ≥ d, closed by its cap.
    above: Py<PyTuple>,
    /// (vertices, faces) of the half with n·x ≤ d, closed by its cap.
    below: Py<PyTuple>,
    /// The section's loops.
    loops: Vec<Py<Loop>>,
    /// The plane cut; its re_v_pct is measured on the halves.
    plane: Py<Plane>,
    /// Planes tried after the first could not be cut (0 when it could).
    retries: u64,
    /// Area of one cap.
    cap_area: f64,
    /// Volume of the repaired solid.
    volume: f64,
    /// Volume of the half above.
    volume_above: f64,
    /// Volume of the half below.
    volume_below: f64,
    /// The repairs and suspicions (each also issued as a cutsim.MeshWarning).
    warnings: Vec<String>,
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

/// Reads a mesh file (OBJ, STL, PLY, OFF, glTF/GLB, told apart by content) and repairs it as
/// `cutsim eval` does: welded, cleaned, oriented outward, holes closed, self-intersections
/// resolved. Turned z-up from `up` ("x", "y" or "z"; default: the format's own, y for glTF).
/// Repairs are issued as cutsim.MeshWarning. Raises cutsim.MeshError with eval's message.
#[pyfunction]
#[pyo3(signature = (path, up = None))]
fn load(py: Python<'_>, path: PathBuf, up: Option<&str>) -> PyResult<Solid> {
    let up = up.map(str::parse::<Axis>).transpose().map_err(PyValueError::new_err)?;
    let solid = detached(py, || {}, move || api::load(&path, up))?.map_err(library_error)?;
    Solid::of(py, solid)
}

/// The plane that halves the solid's volume, after eval's repair. `method`: "exact" (through the
/// centroid, a root of V_above(n) − V/2 to machine precision), "box" (the 2020 thesis' Box complex
/// search, seeded by `seed`) or "normal:x,y,z" (this direction; the offset is solved). Pass
/// vertices (n×3) and faces (m×3), one object with .vertices and .faces (a trimesh.Trimesh), or
/// a cutsim.Solid (prepared already).
#[pyfunction]
#[pyo3(signature = (vertices, faces = None, method = "exact", seed = None))]
fn halving_plane(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    method: &str,
    seed: Option<u64>,
) -> PyResult<Plane> {
    let input = Input::of(vertices, faces)?;
    let method: api::PlaneMethod = method.parse().map_err(PyValueError::new_err)?;
    let seed = seed.unwrap_or(cutsim::api::DEFAULT_SEED);
    let issued = input.issued();
    let (found, warnings) = detached(
        py,
        || {},
        move || {
            let solid = input.solid()?;
            Ok::<_, api::Error>((solid.halving_plane(method, seed), solid.warnings().to_vec()))
        },
    )?
    .map_err(library_error)?;
    warn_new(py, &warnings, &issued)?;
    Plane::of(py, &found)
}

/// Splits the solid into two closed halves along `plane` (a cutsim.Plane or (normal, offset)),
/// or along its exact halving plane (with eval's other candidates when that section is
/// degenerate). The mesh is repaired as eval repairs it first; the halves, loops and volumes are
/// in the input's coordinates. Pass vertices (n×3) and faces (m×3), one object with .vertices
/// and .faces (a trimesh.Trimesh), or a cutsim.Solid, whose repair is done already (cut one
/// object along many planes that way). Raises cutsim.MeshError (not a solid) or cutsim.CutError
/// (the plane misses the object, or no closed section).
#[pyfunction]
#[pyo3(signature = (vertices, faces = None, plane = None))]
fn cut(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    plane: Option<&Bound<'_, PyAny>>,
) -> PyResult<Cut> {
    let input = Input::of(vertices, faces)?;
    let plane = plane.map(plane_arg).transpose()?;
    let issued = input.issued();
    let halves = detached(py, || {}, move || input.solid()?.cut(plane))?.map_err(library_error)?;
    warn_new(py, &halves.warnings, &issued)?;
    let half = |mesh: &Mesh| -> PyResult<Py<PyTuple>> {
        let (v, f) = mesh_arrays(py, mesh)?;
        Ok(PyTuple::new(py, [v.into_any(), f.into_any()])?.unbind())
    };
    let loops = halves
        .loops
        .iter()
        .map(|l| {
            let points = points_array(py, &l.points)?.unbind();
            Py::new(py, Loop { points, kind: l.kind.to_string(), solid: l.solid })
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Cut {
        above: half(&halves.above)?,
        below: half(&halves.below)?,
        loops,
        plane: Py::new(py, Plane::of(py, &halves.plane)?)?,
        retries: halves.retries,
        cap_area: halves.cap_area,
        volume: halves.volume,
        volume_above: halves.volume_above,
        volume_below: halves.volume_below,
        warnings: halves.warnings,
    })
}

/// The keyword settings as eval's flags: True/False for a switch, a value's text otherwise (a
/// sequence as its items joined by commas: at=(0.3, 0, 0.3)); None leaves a setting out.
fn settings_arg(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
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

/// A row as a dict (metrics.json's object).
fn row_dict<'py>(py: Python<'py>, row: &api::Row) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, row).map_err(|e| PyRuntimeError::new_err(format!("cannot convert the row: {e}")))
}

/// Evaluates one object as `cutsim eval` does and returns its row: the same keys and values as
/// an object of metrics.json (only the *_ms timings differ from run to run). `source` is a mesh file's path, or (vertices, faces),
/// or an object with .vertices and .faces (named `name`, default "mesh"; taken as z-up unless
/// up= says otherwise). The settings are eval's long flags with _ for -, checked as eval checks
/// them: evaluate("bunny.obj", no_robot=True), max_tilt=20, positioner="turntable",
/// export="scenes" (writes eval --export's files). A bad setting raises ValueError with eval's
/// message; an object that fails raises cutsim.MeshError, CutError or RobotError by the stage it
/// failed in, with the row as the exception's .row.
#[pyfunction]
#[pyo3(signature = (source, *, name = None, **settings))]
fn evaluate<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    name: Option<String>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = settings_arg(settings)?;
    let path = if source.is_instance_of::<pyo3::types::PyString>() || source.hasattr("__fspath__")? {
        Some(source.extract::<PathBuf>()?)
    } else {
        None
    };
    let row = match path {
        Some(path) => detached(py, || {}, move || api::evaluate_file(&path, &settings))?,
        None => {
            let mesh = match source.cast::<PyTuple>() {
                Ok(pair) if pair.len() == 2 => mesh_arg(&pair.get_item(0)?, Some(&pair.get_item(1)?))?,
                _ => mesh_arg(source, None)?,
            };
            let name = name.unwrap_or_else(|| "mesh".into());
            detached(py, || {}, move || api::evaluate_mesh(mesh, &name, &settings))?
        }
    };
    let dict = row_dict(py, &row)?;
    if !row.failed() {
        return Ok(dict);
    }
    let message = row.error().to_string();
    let error = match row.error_stage() {
        Some("load") => MeshError::new_err(message),
        Some("plane" | "cut") => CutError::new_err(message),
        Some("path" | "robot") => RobotError::new_err(message),
        _ => Error::new_err(message),
    };
    error.value(py).setattr("row", dict)?;
    Err(error)
}

/// The rows `cutsim eval PATHS...` writes, in its order and with its object names: files, or
/// directories searched recursively for mesh files. `jobs` worker threads (default: the number of
/// cores; rows do not depend on it). A failed object is a row with status "error", as in
/// metrics.json; pandas.DataFrame(rows) is the table of metrics.csv. Settings as for evaluate().
/// Ctrl-C stops the batch: no further object starts, and KeyboardInterrupt is raised at once.
#[pyfunction]
#[pyo3(signature = (paths, jobs = None, *, progress = true, **settings))]
fn evaluate_many<'py>(
    py: Python<'py>,
    paths: &Bound<'py, PyAny>,
    jobs: Option<usize>,
    progress: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let settings = settings_arg(settings)?;
    let paths: Vec<PathBuf> =
        if paths.is_instance_of::<pyo3::types::PyString>() || paths.hasattr("__fspath__")? {
            vec![paths.extract()?]
        } else {
            paths.try_iter()?.map(|p| p?.extract()).collect::<PyResult<_>>()?
        };
    let jobs = match jobs {
        Some(0) => return Err(PyValueError::new_err("jobs must be at least 1")),
        Some(jobs) => jobs,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    let rows = detached(
        py,
        || cancel.store(true, Ordering::Relaxed),
        move || api::evaluate_many(&paths, &settings, jobs, progress, &flag),
    )?
    .map_err(PyValueError::new_err)?
    .ok_or_else(|| PyRuntimeError::new_err("the batch was cancelled"))?;
    rows.iter().map(|row| row_dict(py, row)).collect()
}

/// cutsim: cut 3D objects exactly in half with a simulated robot arm, and measure how well it went.
#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add("Error", py.get_type::<Error>())?;
    module.add("MeshError", py.get_type::<MeshError>())?;
    module.add("CutError", py.get_type::<CutError>())?;
    module.add("RobotError", py.get_type::<RobotError>())?;
    module.add("MeshWarning", py.get_type::<MeshWarning>())?;
    module.add_class::<Solid>()?;
    module.add_class::<Plane>()?;
    module.add_class::<Loop>()?;
    module.add_class::<Cut>()?;
    module.add_function(wrap_pyfunction!(load, module)?)?;
    module.add_function(wrap_pyfunction!(halving_plane, module)?)?;
    module.add_function(wrap_pyfunction!(cut, module)?)?;
    module.add_function(wrap_pyfunction!(evaluate, module)?)?;
    module.add_function(wrap_pyfunction!(evaluate_many, module)?)?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
