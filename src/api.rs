//! The library's entry points for programs that embed cutsim (the Python package is one): the
//! pipeline's own steps, on a file or on a mesh held in memory, with `eval`'s settings and rows.
//! Nothing here computes what the pipeline does not: [`load`] and [`solid`] are `eval`'s reading
//! and repair, [`Solid::cut`] its plane search and cut (retries included), [`evaluate_file`] and
//! [`evaluate_many`] its rows, as `metrics.json` holds them. Errors carry the command line's
//! messages.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

pub use crate::cli::settings::Setting;
pub use crate::cut::{CutLoop, LoopKind};
pub use crate::mesh::{Axis, Mesh};
pub use crate::plane::{Plane, PlaneMethod};

use crate::eval::{self, EvalConfig, PlaneCut, Source};
use crate::mesh::load::check_raw;
use crate::mesh::{read_mesh_z_up, Frame, MeshError, PreparedMesh, DEFAULT_MAX_INPUT_MB};
use crate::plane::find_halving_plane;

/// The seed of the seeded plane search (`box`) when none is given, as `eval --seed`'s default.
pub const DEFAULT_SEED: u64 = crate::eval::DEFAULT_SEED;

/// The settings of an evaluation, checked as `cutsim eval` checks its flags.
#[derive(Debug, Clone, Default)]
pub struct Settings(EvalConfig);

impl Settings {
    /// The settings named after `eval`'s long flags (`max_tilt` for `--max-tilt`), or the command
    /// line's message for a bad one.
    pub fn from_flags(settings: &[(String, Setting)]) -> Result<Self, String> {
        crate::cli::settings::eval_config(settings).map(Self)
    }
}

/// Which step refused the input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Reading, welding or repairing the mesh: it does not bound a solid.
    Mesh,
    /// No closed cut: the plane misses the object, or no plane gives a closed section.
    Cut,
}

/// Why a step failed, with the command line's message (a file's errors start with its path).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// The step.
    pub kind: ErrorKind,
    /// What went wrong and what to do about it.
    pub message: String,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl Error {
    fn mesh(error: MeshError, file: Option<&Path>) -> Self {
        let message = match file {
            Some(path) => format!("{}: {error}", path.display()),
            None => error.to_string(),
        };
        Self { kind: ErrorKind::Mesh, message }
    }
}

impl From<eval::EvalError> for Error {
    fn from(error: eval::EvalError) -> Self {
        let kind = match error {
            eval::EvalError::Mesh(_) => ErrorKind::Mesh,
            _ => ErrorKind::Cut,
        };
        Self { kind, message: error.to_string() }
    }
}

/// A mesh as `eval` prepares it (welded, repaired, outward), kept prepared so that it can be cut
/// along many planes without preparing it again.
#[derive(Debug, Clone)]
pub struct Solid {
    /// The prepared mesh, in its unit frame.
    prepared: PreparedMesh,
    frame: Frame,
    /// The up axis it was turned z-up from (z for a mesh given in memory).
    pub up: Axis,
}

impl Solid {
    fn new((prepared, frame): (PreparedMesh, Frame), up: Axis) -> Self {
        Self { prepared, frame, up }
    }

    /// The prepared mesh in the input's coordinates.
    pub fn mesh(&self) -> Mesh {
        let mut mesh = self.prepared.mesh.clone();
        self.frame.mesh_to_file(&mut mesh);
        mesh
    }

    /// Repairs and suspicions, one sentence each (the row's `warnings`).
    pub fn warnings(&self) -> &[String] {
        &self.prepared.warnings
    }

    /// Connected components.
    pub fn shells(&self) -> usize {
        self.prepared.shells
    }

    /// Closed as read, before any hole was filled.
    pub fn closed(&self) -> bool {
        self.prepared.closed
    }

    /// Holes were filled or triangles turned.
    pub fn repaired(&self) -> bool {
        self.prepared.repaired
    }

    /// Enclosed volume in the input's units³.
    pub fn volume(&self) -> Result<f64, Error> {
        self.frame.checked_volume(self.prepared.mass.volume).map_err(|e| Error::mesh(e, None))
    }

    /// The halving plane by `method` (seeded by `seed` for `box`). [`PlaneMethod::Robot`] chooses
    /// by the robot's plans, which only an evaluation makes ([`evaluate_mesh`]): here it is the
    /// exact plane, where that search starts.
    pub fn halving_plane(&self, method: PlaneMethod, seed: u64) -> HalvingPlane {
        let search = find_halving_plane(&self.prepared.mesh, &self.prepared.mass, method, seed);
        HalvingPlane {
            plane: search.plane.to_file(&self.frame),
            evaluations: search.evaluations,
            re_v_pct: search.relative_error * 100.0,
        }
    }

    /// The two closed halves along `plane`, or along the exact halving plane, tried again with
    /// `eval`'s other candidates when its section is degenerate.
    pub fn cut(&self, plane: Option<Plane>) -> Result<Halves, Error> {
        let config = EvalConfig::default();
        let (PlaneCut { search, mut cut, retries, .. }, resolved) = match plane {
            Some(plane) => eval::cut_at(&self.prepared, plane.to_unit(&self.frame), &config)?,
            None => {
                let mut prepared = self.prepared.clone();
                let cut = eval::plane_and_cut(&mut prepared, &config)?;
                // The solid this cut resolved, if it was not resolved before.
                let newly_resolved = prepared.resolved && !self.prepared.resolved;
                (cut, newly_resolved.then_some(prepared))
            }
        };
        let solid = resolved.as_ref().unwrap_or(&self.prepared);
        cut.to_file(&self.frame);
        let volume = self.frame.checked_volume(solid.mass.volume).map_err(|e| Error::mesh(e, None))?;
        let plane = HalvingPlane {
            plane: search.plane.to_file(&self.frame),
            evaluations: search.evaluations,
            re_v_pct: (cut.volume_above - cut.volume_below).abs() / volume * 100.0,
        };
        Ok(Halves {
            above: cut.above,
            below: cut.below,
            loops: cut.loops,
            plane,
            retries,
            cap_area: cut.cap_area,
            volume,
            volume_above: cut.volume_above,
            volume_below: cut.volume_below,
            warnings: solid.warnings.clone(),
        })
    }
}

/// Reads and prepares the mesh file at `path` as `eval` does, turned z-up from `up` (default: its
/// format's up axis).
pub fn load(path: &Path, up: Option<Axis>) -> Result<Solid, Error> {
    let error = |e| Error::mesh(e, Some(path));
    let (raw, up) = read_mesh_z_up(path, DEFAULT_MAX_INPUT_MB, up).map_err(error)?;
    Ok(Solid::new(eval::prepare_in_unit_frame(raw).map_err(error)?, up))
}

/// `mesh` (in its own coordinates, not turned) checked and prepared as `eval` prepares a file's.
pub fn solid(mesh: Mesh) -> Result<Solid, Error> {
    check_raw(&mesh).map_err(|e| Error::mesh(e, None))?;
    Ok(Solid::new(eval::prepare_in_unit_frame(mesh).map_err(|e| Error::mesh(e, None))?, Axis::Z))
}

/// A halving plane and what it took to find it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalvingPlane {
    /// `n·x = d` in the mesh's coordinates.
    pub plane: Plane,
    /// How many times the volume on one side was computed (0 for a plane given to [`Solid::cut`]).
    pub evaluations: usize,
    /// |V_above − V_below| / V in % (eq. 4 of the thesis): the search's own, or the halves' after
    /// [`Solid::cut`].
    pub re_v_pct: f64,
}

/// Two closed halves of a solid and their section, in the mesh's coordinates.
#[derive(Debug, Clone)]
pub struct Halves {
    /// The part with `n·x ≥ d`, closed by its cap.
    pub above: Mesh,
    /// The part with `n·x ≤ d`, closed by its cap.
    pub below: Mesh,
    /// The section's loops.
    pub loops: Vec<CutLoop>,
    /// The plane cut; its `re_v_pct` is the halves'.
    pub plane: HalvingPlane,
    /// Planes tried after the chosen one could not be cut (`plane_retries`).
    pub retries: u64,
    /// Area of one cap.
    pub cap_area: f64,
    /// Volumes of the repaired solid and of its halves.
    pub volume: f64,
    /// Volume of `above`.
    pub volume_above: f64,
    /// Volume of `below`.
    pub volume_below: f64,
    /// The repair's warnings, and the resolving of a surface that intersects itself.
    pub warnings: Vec<String>,
}

/// The row `cutsim eval PATH` writes for `path` (its `metrics.json` object, timings aside),
/// exported as `--export` asks.
pub fn evaluate_file(path: &Path, settings: &Settings) -> Row {
    let input = eval::Input { path: path.to_path_buf(), object: eval::object_name(path) };
    Row(eval::evaluate_input(&input, &settings.0))
}

/// The row of a mesh held in memory, named `object`: its `file` is empty, its up axis z unless
/// the settings' `up` says otherwise. `--export` writes its files under `object`'s name.
pub fn evaluate_mesh(mesh: Mesh, object: &str, settings: &Settings) -> Row {
    Row(eval::evaluate_exported(Source::Mesh(mesh), object, &settings.0))
}

/// The rows `cutsim eval PATHS…` writes, in its order and with its object names (directories
/// searched as it searches them), evaluated on `jobs` threads, with a progress bar when `progress`
/// and stderr is a terminal.
/// Once `cancel` is set no further object starts, and the answer is `None`; the error is the
/// command line's for inputs it cannot list or that hold no mesh.
pub fn evaluate_many(
    paths: &[PathBuf],
    settings: &Settings,
    jobs: usize,
    progress: bool,
    cancel: &AtomicBool,
) -> Result<Option<Batch>, String> {
    let collected = eval::collect_inputs(paths).map_err(|e| format!("{e:#}"))?;
    if collected.inputs.is_empty() {
        return Err(eval::no_inputs_message(paths));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start the worker threads: {e}"))?;
    let progress = eval::progress_bar(collected.inputs.len() as u64, !progress);
    let rows: Vec<Option<Row>> = pool.install(|| {
        collected
            .inputs
            .par_iter()
            .map(|input| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                progress.set_message(input.object.clone());
                let row = Row(eval::evaluate_input(input, &settings.0));
                progress.inc(1);
                Some(row)
            })
            .collect()
    });
    progress.finish_and_clear();
    let skipped = collected.skipped_line();
    Ok(rows.into_iter().collect::<Option<Vec<Row>>>().map(|rows| Batch { rows, skipped }))
}

/// The rows of a batch, and what its directories held that is not a mesh.
#[derive(Debug, Clone)]
pub struct Batch {
    /// One row per input, in the command line's order.
    pub rows: Vec<Row>,
    /// `skipped 3 files: 2 .urdf, 1 .dae` (the line `eval` prints), when a directory held files
    /// cutsim does not read.
    pub skipped: Option<String>,
}

/// One object's row of the results table: serialised, it is that object in `metrics.json`, with
/// its fields in the table's order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct Row(crate::record::Row);

impl Row {
    /// The object failed (`status` is `error`).
    pub fn failed(&self) -> bool {
        self.0.status == crate::record::Status::Error
    }

    /// Why the object failed, empty when it did not.
    pub fn error(&self) -> &str {
        &self.0.error
    }

    /// The stage it failed in (`load`, `plane`, `cut`, `path`, `robot`, `export`), if it failed.
    pub fn error_stage(&self) -> Option<&'static str> {
        self.0.error_stage.map(|stage| stage.as_str())
    }
}
