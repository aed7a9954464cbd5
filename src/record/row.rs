//! One row of the results table: everything measured about one object. The field names are the
//! output contract (docs/design.md, "Outputs"): CSV columns, JSON keys and `check` metric names alike.
//! A stage that did not run (an error earlier, or no robot) leaves its fields `None`, which CSV
//! writes as an empty cell and JSON as `null`.

use serde::{Deserialize, Serialize};

/// Whether the object went through the whole pipeline.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Status {
    /// Every stage that was asked for ran.
    #[default]
    Ok,
    /// A stage failed; `error` says why.
    Error,
}

/// Everything measured about one object. Adding a metric is adding a field here: CSV columns,
/// JSON keys, `check` metric names and the README's column table all follow this declaration.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Row {
    /// File stem of the object (`bunny` for `objects/bunny.obj`).
    pub object: String,
    /// The path as given on the command line.
    pub file: String,
    /// The input file's size in bytes and its SHA-256 (lowercase hex); `None` when it could not
    /// be read. `--resume` reuses a row only when both still match.
    pub input_bytes: Option<u64>,
    pub input_sha256: Option<String>,
    /// The file's up axis it was turned z-up from (`--up`, else its format's).
    pub input_up: Option<String>,
    pub status: Status,
    /// Why the object failed; empty when `status` is `ok`.
    pub error: String,
    /// Repairs and suspicions, `; `-separated in CSV.
    pub warnings: Vec<String>,

    // Mesh (after welding and repair).
    pub triangles: Option<u64>,
    pub vertices: Option<u64>,
    pub shells: Option<u64>,
    /// Closed as loaded, before any hole filling.
    pub closed: Option<bool>,
    /// Holes were filled or shells re-oriented.
    pub repaired: Option<bool>,
    /// Enclosed volume in file units³.
    pub volume: Option<f64>,

    // Halving plane, file coordinates: n·x = d.
    pub plane_method: Option<String>,
    pub plane_nx: Option<f64>,
    pub plane_ny: Option<f64>,
    pub plane_nz: Option<f64>,
    pub plane_d: Option<f64>,
    pub plane_evaluations: Option<u64>,
    /// Planes tried after the chosen one could not be cut (`plane::retry`); 0 when it could.
    pub plane_retries: Option<u64>,
    /// Normals the plane search compared (`robot`: screened, the exact plane's among them; 1 for
    /// the other methods), and how many of their planes were placed and planned in full.
    pub plane_candidates: Option<u64>,
    pub plane_planned: Option<u64>,
    pub plane_ms: Option<f64>,
    /// |V1 − V2| / V in %, thesis eq. 4.
    pub re_v_pct: Option<f64>,

    // Cut.
    /// (V_above + V_below − V) / V.
    pub volume_balance: Option<f64>,
    pub loops: Option<u64>,
    pub holes: Option<u64>,
    pub cap_triangles: Option<u64>,
    pub cap_area: Option<f64>,
    pub cut_ms: Option<f64>,

    // Robot. The object is placed by x_robot = Rz(yaw)·(transform_scale·x_file) + transform_t.
    pub transform_scale: Option<f64>,
    pub transform_yaw_deg: Option<f64>,
    pub transform_tx: Option<f64>,
    pub transform_ty: Option<f64>,
    pub transform_tz: Option<f64>,
    /// `fixed` or `auto`.
    pub placement: Option<String>,
    /// `none` or `turntable`.
    pub positioner: Option<String>,
    /// `analytic` or `ccd`: whose answers were executed.
    pub ik: Option<String>,
    /// Loops left out of the path (inside other material, or degenerate).
    pub dropped_loops: Option<u64>,
    pub targets: Option<u64>,
    pub feasible_pct: Option<f64>,
    /// The share the `exact` plane's plan executes (`exact` and `robot` rows): the gain of
    /// `robot` is `feasible_pct` minus this.
    pub exact_plane_feasible_pct: Option<f64>,
    /// The share of the chosen placement's targets feasible one at a time, which the placement
    /// search screens by; the plan executes `feasible_pct` of them.
    pub placement_feasible_pct: Option<f64>,
    pub skipped_targets: Option<u64>,
    pub infeasible_reach: Option<u64>,
    pub infeasible_range: Option<u64>,
    pub infeasible_collision: Option<u64>,
    pub infeasible_access: Option<u64>,
    /// Skipped cut targets by reason family (they sum to `skipped_targets`).
    pub skipped_reach: Option<u64>,
    pub skipped_range: Option<u64>,
    pub skipped_singular: Option<u64>,
    pub skipped_collision: Option<u64>,
    pub skipped_access: Option<u64>,
    /// Skipped cut targets by loop and reason (`joints.csv`'s reasons), loop by loop; in CSV
    /// `loop=0 reason=range:q3 targets=4; …`.
    #[serde(default)]
    pub skipped_reasons: Vec<SkippedReason>,
    pub mean_tool_distance_mm: Option<f64>,
    pub max_tool_distance_mm: Option<f64>,
    pub p95_tool_distance_mm: Option<f64>,
    pub reached_pct: Option<f64>,
    pub mean_orientation_error_deg: Option<f64>,
    pub max_orientation_error_deg: Option<f64>,
    /// Measured along every straight move (cut, back, plunge, retract), not only at the targets.
    pub max_path_deviation_mm: Option<f64>,
    pub mean_path_deviation_mm: Option<f64>,
    pub max_plane_deviation_mm: Option<f64>,
    pub max_direction_error_deg: Option<f64>,
    /// Straight moves between targets cut one after the other that could not be taken, and why.
    pub split_moves: Option<u64>,
    pub split_singular: Option<u64>,
    pub split_branch: Option<u64>,
    pub split_range: Option<u64>,
    pub split_collision: Option<u64>,
    pub split_reach: Option<u64>,
    pub limit_violations: Option<u64>,
    pub collisions: Option<u64>,
    pub colliding_poses: Option<u64>,
    pub cycle_time_s: Option<f64>,
    /// The part of the cycle with the needle in the material (the straight moves), and the highest
    /// speed and acceleration of any axis over the motion as shares of its limits.
    pub cut_time_s: Option<f64>,
    pub max_joint_speed_ratio: Option<f64>,
    pub max_joint_accel_ratio: Option<f64>,
    /// Feasible share the placement search expected, and its worst case nearby.
    pub placement_share_pct: Option<f64>,
    pub placement_worst_pct: Option<f64>,
    /// The closed form's and CCD's feasible shares, CCD's loss against the closed form, and
    /// their times per target.
    pub analytic_feasible_pct: Option<f64>,
    pub ccd_feasible_pct: Option<f64>,
    pub ccd_loss_pct: Option<f64>,
    pub analytic_per_target_ms: Option<f64>,
    pub ccd_per_target_ms: Option<f64>,
    pub placement_ms: Option<f64>,
    pub ik_ms: Option<f64>,

    pub load_ms: Option<f64>,
    pub total_ms: Option<f64>,

    /// The pipeline stage an error row failed in; empty when `status` is `ok`.
    pub error_stage: Option<Stage>,
}

/// The skipped cut targets of one loop that share one reason (`skipped_reasons`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct SkippedReason {
    /// The loop's index among the cut's loops (the `loop` of `loops.csv`).
    #[serde(rename = "loop")]
    pub loop_index: u64,
    /// `reach`, `range:q3`, `tilt`, `singular`, `branch`, `floor:<part>`, `collision:<part>`,
    /// `access:<why>`.
    pub reason: String,
    /// How many cut targets.
    pub targets: u64,
}

/// The pipeline stage an object failed in (`error_stage`), so a dataset's failures can be
/// counted by stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Stage {
    /// Reading, welding and repairing the mesh.
    Load,
    /// The halving-plane search.
    Plane,
    /// Splitting the mesh and closing the halves.
    Cut,
    /// Turning the loops into needle targets.
    Path,
    /// Placement, planning and tracking.
    Robot,
    /// Writing the per-object files of `--export`.
    Export,
}

impl Stage {
    /// Lower-case name, as in the `error_stage` column.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Load => "load",
            Self::Plane => "plane",
            Self::Cut => "cut",
            Self::Path => "path",
            Self::Robot => "robot",
            Self::Export => "export",
        }
    }
}

impl Row {
    /// A row with only its name filled in and `status = ok`; stages fill in the rest.
    pub(crate) fn new(object: impl Into<String>, file: impl Into<String>) -> Self {
        Self { object: object.into(), file: file.into(), ..Self::default() }
    }

    /// The error's first clause, without the file name it starts with (whoever shows it names
    /// the object), cut to `max_chars` characters with `…`; empty for a row without error.
    pub(crate) fn error_summary(&self, max_chars: usize) -> String {
        let text = self.error.strip_prefix(&format!("{}: ", self.file)).unwrap_or(&self.error);
        let clause = text.split("; ").next().unwrap_or(text);
        if clause.chars().count() > max_chars {
            format!("{}…", clause.chars().take(max_chars).collect::<String>())
        } else {
            clause.to_owned()
        }
    }

    /// Marks the row failed with `message`.
    pub(crate) fn fail(&mut self, message: impl Into<String>) {
        self.status = Status::Error;
        self.error = message.into();
    }

    /// Marks the row failed in `stage` with `message`.
    pub(crate) fn fail_in(&mut self, stage: Stage, message: impl Into<String>) {
        self.fail(message);
        self.error_stage = Some(stage);
    }
}
