//! The Python bindings of cutsim: they convert and nothing else. numpy arrays become the library's
//! [`cutsim::api::Mesh`], keyword settings become `eval`'s flags
//! ([`cutsim::api::Settings::from_flags`]), and the library's
//! halves, planes and rows ([`cutsim::api`]) become arrays, small classes and dicts. Every call
//! runs on a worker thread with the GIL released, while this thread wakes every 50 ms to let
//! Ctrl-C through.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use cutsim::api::{self, Axis, Mesh};
use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

mod classes;
mod convert;
mod errors;
mod worker;

use classes::{plane_arg, Cut, Input, Loop, Plane, Solid};
use convert::{is_path, mesh_arg, mesh_arrays, points_array, row_dict, settings_arg};
use errors::{library_error, warn, warn_new, CutError, Error, MeshError, MeshWarning, RobotError};
use worker::detached;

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
/// search, seeded by `seed`) or "normal:x,y,z" (this direction; the offset is solved); the robot's
/// choice of plane, "robot", is made by its plans: evaluate(..., plane="robot"). Pass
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
    if method == api::PlaneMethod::Robot {
        return Err(PyValueError::new_err(
            "method 'robot' chooses the plane by what the robot executes: use \
             cutsim.evaluate(mesh, plane='robot'); halving_plane takes exact, box or normal:x,y,z",
        ));
    }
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

/// Evaluates one object as `cutsim eval` does and returns its row: the same keys and values as
/// an object of metrics.json (only the *_ms timings differ from run to run). `source` is a mesh
/// file's path, or (vertices, faces), or an object with .vertices and .faces (named `name`,
/// default "mesh"; taken as z-up unless up= says otherwise). The settings are eval's long flags
/// with _ for -, checked as eval checks them: no_robot=True, max_tilt=20, positioner="turntable",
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
    let path = if is_path(source)? { Some(source.extract::<PathBuf>()?) } else { None };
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
/// cores; rows do not depend on it). Files in the directories that are not meshes are named in a
/// UserWarning, as eval names them. A failed object is a row with status "error", as in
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
    let paths: Vec<PathBuf> = if is_path(paths)? {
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
    let batch = detached(
        py,
        || cancel.store(true, Ordering::Relaxed),
        move || api::evaluate_many(&paths, &settings, jobs, progress, &flag),
    )?
    .map_err(PyValueError::new_err)?
    .ok_or_else(|| PyRuntimeError::new_err("the batch was cancelled"))?;
    if let Some(line) = &batch.skipped {
        warn(py, &py.get_type::<PyUserWarning>(), line)?;
    }
    batch.rows.iter().map(|row| row_dict(py, row)).collect()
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
