//! The pipeline for one object: load and repair, find the halving plane, cut, and with the robot
//! stage place, plan and track; it fills in a [`Row`] and hands back what `--export` writes, which
//! the batch exports. Any failure becomes the row's error (prefixed with the file) and its stage,
//! never a panic of the batch.

use std::path::Path;
use std::time::Instant;

use super::cell::RobotObject;
use super::error::EvalError;
use super::robot_plane::choose_plane;
use super::EvalConfig;
use crate::cut::{cut_mesh, CutError, CutResult, LoopKind};
use crate::export::Artifacts;
use crate::mesh::{self, Frame, Mesh, MeshError};
use crate::plane::retry::retry_planes;
use crate::plane::{find_halving_plane, Plane, PlaneMethod, PlaneSearch};
use crate::record::{without_negative_zeros, Row, Stage};

/// One object's row, and what `--export` writes when it was asked for and the object got that far.
pub(crate) struct Evaluated {
    /// The metrics.
    pub(crate) row: Row,
    /// The halves, path and motion; `None` without `--export` or after an error.
    pub(crate) artifacts: Option<Artifacts>,
}

/// Where an object's mesh comes from.
pub(crate) enum Source<'a> {
    /// A mesh file, read and turned z-up from its up axis.
    File(&'a Path),
    /// A mesh held in memory (the library's callers), turned z-up from `--up` (default z).
    Mesh(Mesh),
}

/// Evaluates the object in `path` under the name `object`.
pub(crate) fn evaluate_object(path: &Path, object: &str, config: &EvalConfig) -> Evaluated {
    evaluate_source(Source::File(path), object, config)
}

/// Evaluates the object of `source` under the name `object`; a mesh in memory has an empty
/// `file` column, and its errors name no file.
pub(crate) fn evaluate_source(source: Source, object: &str, config: &EvalConfig) -> Evaluated {
    let started = Instant::now();
    let file = match &source {
        Source::File(path) => path.display().to_string(),
        Source::Mesh(_) => String::new(),
    };
    let mut row = Row::new(object, &file);
    // The stage under way, so a panic is charged to it.
    let stage = std::cell::Cell::new(Stage::Load);
    // A bug must cost one row, not the batch: a panic becomes this object's error.
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_pipeline(source, config, &mut row, &stage)
    }));
    let error = match outcome {
        Ok(Ok(artifacts)) => {
            row.total_ms = Some(started.elapsed().as_secs_f64() * 1e3);
            return Evaluated { row: without_negative_zeros(row), artifacts };
        }
        Ok(Err(error)) => error,
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown");
            EvalError::Internal { stage: stage.get(), message: what.to_owned() }
        }
    };
    let message = if file.is_empty() { error.to_string() } else { format!("{file}: {error}") };
    row.fail_in(error.stage(), message);
    row.total_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    Evaluated { row: without_negative_zeros(row), artifacts: None }
}

/// The cut along `plane` (unit frame), given rather than searched: a degenerate section that
/// shows the surface intersects itself resolves the solid first (as [`plane_and_cut`] does), then
/// the same plane is cut again, and the resolved solid comes back with the cut; any other failure
/// is the answer.
pub(crate) fn cut_at(
    prepared: &mesh::PreparedMesh,
    plane: Plane,
    config: &EvalConfig,
) -> Result<(PlaneCut, Option<mesh::PreparedMesh>), EvalError> {
    let search = PlaneSearch { plane, evaluations: 0, elapsed_ms: 0.0, relative_error: f64::NAN };
    let started = Instant::now();
    let (cut, resolved) = match cut_mesh(prepared, &plane, config.on_plane_epsilon) {
        Err(e) if retryable(&e) && !prepared.resolved => {
            let resolved =
                mesh::resolve(prepared.clone()).map_err(|r| EvalError::Plane(format!("{e}; then: {r}")))?;
            (cut_mesh(&resolved, &plane, config.on_plane_epsilon)?, Some(resolved))
        }
        cut => (cut?, None),
    };
    let cut_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok((PlaneCut { search, cut, cut_ms, retries: 0 }, resolved))
}

/// The halving plane and the cut along it. A plane whose section is degenerate (loops that
/// cross, cut vertices that coincide, a cap that does not close) is not the end: the solid is
/// resolved first if it was not (the section showed the surface intersects itself), then the
/// candidates of `plane::retry` are tried in their order. Returns the search of the plane that
/// cut and how many planes failed before it; when every one fails, the error lists them.
pub(crate) fn plane_and_cut(
    prepared: &mut mesh::PreparedMesh,
    config: &EvalConfig,
) -> Result<PlaneCut, EvalError> {
    let cut = |prepared: &mesh::PreparedMesh, search: PlaneSearch, retries: u64| {
        let started = Instant::now();
        let cut = cut_mesh(prepared, &search.plane, config.on_plane_epsilon)?;
        let cut_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok::<_, CutError>(PlaneCut { search, cut, cut_ms, retries })
    };
    let search = find_halving_plane(&prepared.mesh, &prepared.mass, config.plane, config.seed);
    let mut first = search.plane;
    let mut failure = match cut(prepared, search, 0) {
        Ok(done) => return Ok(done),
        Err(e) if retryable(&e) => e,
        Err(e) => return Err(e.into()),
    };
    if !prepared.resolved {
        *prepared =
            mesh::resolve(prepared.clone()).map_err(|e| EvalError::Plane(format!("{failure}; then: {e}")))?;
        let search = find_halving_plane(&prepared.mesh, &prepared.mass, config.plane, config.seed);
        first = search.plane;
        failure = match cut(prepared, search, 0) {
            Ok(done) => return Ok(done),
            Err(e) => e,
        };
    }
    let mut tried = vec![format!("the {} plane: {failure}", config.plane.name())];
    let candidates = retry_planes(&prepared.mesh, &prepared.mass, config.plane, &first);
    for (k, candidate) in candidates.enumerate() {
        let what = candidate.what;
        match cut(prepared, candidate.search, k as u64 + 1) {
            Ok(done) => return Ok(done),
            Err(e) => tried.push(format!("{what}: {e}")),
        }
    }
    Err(EvalError::Plane(format!("no halving plane gives a closed cut; tried {}", tried.join("; "))))
}

/// The plane that cut, its cut, and how many planes failed before it.
pub(crate) struct PlaneCut {
    pub(crate) search: PlaneSearch,
    pub(crate) cut: CutResult,
    pub(crate) cut_ms: f64,
    pub(crate) retries: u64,
}

/// The row's mesh columns and warnings from `prepared` (unit frame); returns the volume in file
/// units.
fn describe_solid(row: &mut Row, prepared: &mesh::PreparedMesh, frame: &Frame) -> Result<f64, EvalError> {
    row.triangles = Some(prepared.mesh.triangles.len() as u64);
    row.vertices = Some(prepared.mesh.positions.len() as u64);
    row.shells = Some(prepared.shells as u64);
    row.closed = Some(prepared.closed);
    row.repaired = Some(prepared.repaired);
    row.warnings.clone_from(&prepared.warnings);
    let volume = frame.checked_volume(prepared.mass.volume)?;
    row.volume = Some(volume);
    Ok(volume)
}

/// Errors of a degenerate section, which another plane (or the resolved solid) may not have.
fn retryable(error: &CutError) -> bool {
    !matches!(error, CutError::OneSideEmpty { .. })
}

/// What welding, repair, the plane search and the cut hold at their peak beyond the raw mesh, per
/// raw triangle and vertex, with a margin: measured 106 B per triangle and 13 B per vertex on the
/// 1.31M-triangle icosphere, indexed and as an STL soup.
const PIPELINE_BYTES_PER_TRIANGLE: usize = 160;
const PIPELINE_BYTES_PER_VERTEX: usize = 24;

/// Checks the memory the mesh stages need, moves `raw` into its unit frame and prepares it there:
/// prepare, the plane search and the cut work in the unit frame, and their results go back to
/// file units through the frame returned.
pub(crate) fn prepare_in_unit_frame(mut raw: Mesh) -> Result<(mesh::PreparedMesh, Frame), MeshError> {
    let pipeline =
        PIPELINE_BYTES_PER_TRIANGLE * raw.triangles.len() + PIPELINE_BYTES_PER_VERTEX * raw.positions.len();
    mesh::headroom(pipeline, "mesh stages (weld, repair, plane search and cut)")?;
    let frame = Frame::of(&raw.positions)?;
    frame.mesh_to_unit(&mut raw);
    Ok((mesh::prepare(raw)?, frame))
}

/// The plane the object is cut along: file coordinates, the search that found it (unit
/// coordinates), and its cut (file coordinates).
pub(crate) struct ChosenPlane {
    pub(crate) plane: Plane,
    pub(crate) search: PlaneSearch,
    pub(crate) cut: CutResult,
    pub(crate) cut_ms: f64,
    pub(crate) retries: u64,
}

/// The row's plane and cut columns from `chosen` (`volume`: the object's, file units).
fn describe_cut(row: &mut Row, chosen: &ChosenPlane, method: PlaneMethod, volume: f64) {
    let (plane, search, cut) = (&chosen.plane, &chosen.search, &chosen.cut);
    row.plane_method = Some(method.name());
    row.plane_nx = Some(plane.normal.x);
    row.plane_ny = Some(plane.normal.y);
    row.plane_nz = Some(plane.normal.z);
    row.plane_d = Some(plane.offset);
    row.plane_evaluations = Some(search.evaluations as u64);
    row.plane_retries = Some(chosen.retries);
    row.plane_ms = Some(search.elapsed_ms);
    row.cut_ms = Some(chosen.cut_ms);
    // RE_V (eq. 4) from the two closed halves, not from the search.
    row.re_v_pct = Some((cut.volume_above - cut.volume_below).abs() / volume * 100.0);
    row.volume_balance = Some((cut.volume_above + cut.volume_below - volume) / volume);
    row.loops = Some(cut.loops.len() as u64);
    row.holes = Some(cut.loops.iter().filter(|l| l.kind == LoopKind::Hole).count() as u64);
    row.cap_triangles = Some(cut.cap_triangles as u64);
    row.cap_area = Some(cut.cap_area);
}

fn run_pipeline(
    source: Source,
    config: &EvalConfig,
    row: &mut Row,
    stage: &std::cell::Cell<Stage>,
) -> Result<Option<Artifacts>, EvalError> {
    let started = Instant::now();
    let raw = super::input::read_z_up(source, config, row)?;
    let (mut prepared, frame) = prepare_in_unit_frame(raw)?;
    row.load_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    describe_solid(row, &prepared, &frame)?;
    stage.set(Stage::Plane);
    let PlaneCut { search, mut cut, cut_ms, retries } = plane_and_cut(&mut prepared, config)?;
    // The cut may have resolved the solid.
    let volume = describe_solid(row, &prepared, &frame)?;
    stage.set(Stage::Cut);
    cut.to_file(&frame);
    let mut chosen = ChosenPlane { plane: search.plane.to_file(&frame), search, cut, cut_ms, retries };
    describe_cut(row, &chosen, config.plane, volume);
    row.plane_candidates = Some(1);
    let keep = config.export_dir.is_some();
    let robot = match &config.robot {
        Some(settings) => {
            stage.set(Stage::Path);
            let (object, path) = RobotObject::new(&prepared, &frame, settings, &chosen.plane, &chosen.cut)?;
            stage.set(Stage::Robot);
            let planned = object.plan(&path);
            row.plane_planned = Some(1);
            let (path, planned) = match config.plane {
                PlaneMethod::Robot => {
                    let exact = (chosen, path, planned);
                    let choice = choose_plane(&prepared, &frame, config, &object, exact, row)?;
                    chosen = choice.plane;
                    describe_cut(row, &chosen, config.plane, volume);
                    (choice.path, choice.planned)
                }
                PlaneMethod::Exact => {
                    row.exact_plane_feasible_pct = Some(planned.executed_pct());
                    (path, planned)
                }
                PlaneMethod::Box | PlaneMethod::Normal(_) => (path, planned),
            };
            warn_of_inside_loops(row, &chosen.cut);
            object.finish(&path, planned, keep, row)
        }
        None => {
            warn_of_inside_loops(row, &chosen.cut);
            None
        }
    };
    Ok(keep.then_some(Artifacts { plane: chosen.plane, cut: chosen.cut, robot }))
}

/// The warning of a cut whose loops lie inside other shells' material.
fn warn_of_inside_loops(row: &mut Row, cut: &CutResult) {
    let inside = cut.loops.iter().filter(|l| l.kind == LoopKind::Inside).count();
    if inside > 0 {
        row.warnings
            .push(format!("{inside} cut loops lie inside other shells' material and cannot be reached"));
    }
}
