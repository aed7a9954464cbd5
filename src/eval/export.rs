//! Per-object files written with `--export DIR`: the two closed halves as OBJ (file coordinates;
//! "above" is n·x > d) and the cut loops as CSV, so a half can be opened in any viewer and a loop
//! plotted without cutsim. With the robot, also the needle path and the joints per target (robot
//! frame), whose tips are forward kinematics of the written joints.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

use crate::cut::CutResult;
use crate::mesh::obj::write_obj;
use crate::path::{write_path_csv, Path as NeedlePath};
use crate::plane::Plane;
use crate::report::write_replacing;
use crate::robot::{write_joints_csv, Tracking};

/// Writes `<object>.above.obj`, `<object>.below.obj` and `<object>.loops.csv` into `dir`.
pub fn export_cut(dir: &Path, object: &str, plane: &Plane, cut: &CutResult) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the export directory {}", dir.display()))?;
    let n = plane.normal;
    for (side, mesh, relation) in [("above", &cut.above, ">"), ("below", &cut.below, "<")] {
        let comment = format!(
            "{object}: the half with n·x {relation}= d, n = ({:?}, {:?}, {:?}), d = {:?}; closed, written by cutsim",
            n.x, n.y, n.z, plane.offset
        );
        let mut bytes = Vec::new();
        write_obj(mesh, &comment, &mut bytes)?;
        write_replacing(&dir.join(format!("{object}.{side}.obj")), &bytes)?;
    }
    let mut csv = Vec::new();
    writeln!(csv, "loop,kind,solid,point,x,y,z")?;
    for (id, lp) in cut.loops.iter().enumerate() {
        for (i, p) in lp.points.iter().enumerate() {
            writeln!(csv, "{id},{},{},{i},{:?},{:?},{:?}", lp.kind, lp.solid, p.x, p.y, p.z)?;
        }
    }
    write_replacing(&dir.join(format!("{object}.loops.csv")), &csv)
}

/// Writes `<object>.path.csv` and `<object>.joints.csv` into `dir`.
pub fn export_robot(dir: &Path, object: &str, path: &NeedlePath, tracking: &Tracking) -> Result<()> {
    let mut bytes = Vec::new();
    write_path_csv(path, &mut bytes)?;
    write_replacing(&dir.join(format!("{object}.path.csv")), &bytes)?;
    let mut bytes = Vec::new();
    write_joints_csv(tracking, &mut bytes)?;
    write_replacing(&dir.join(format!("{object}.joints.csv")), &bytes)
}
