//! Procedural test objects of many proportions, curvatures and convexities (the thesis asked for
//! "dynamically generated 3D objects"). Every object is a closed, outward, welded mesh that knows
//! its analytic volume and how far its discretisation may lie from it, so the rest of the pipeline
//! can be checked against ground truth. `resolution` is the number of segments around a full
//! circle of the object; other counts follow from it. A seed fixes the random shapes (blobs).

mod build;
mod families;
mod fish;
pub mod hostile;
mod quadrature;

mod sphere;
mod tube;

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::mesh::obj::write_obj;
use crate::mesh::Mesh;

#[cfg(test)]
pub(crate) use sphere::Bumps;
pub use sphere::{bumpy_sphere, icosphere};

/// One generated object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Generated {
    /// File stem, e.g. `torus_r3`: unique across all families.
    pub name: String,
    pub mesh: Mesh,
    /// Volume of the ideal (smooth) shape.
    pub analytic_volume: f64,
    /// Bound on `|signed_volume(mesh) − analytic_volume| / analytic_volume`.
    pub volume_tolerance: f64,
    /// The family that made it (one of [`family_names`]).
    pub family: &'static str,
}

/// Errors of the generator; each says what was wrong and what is accepted.
#[derive(Debug, Error, PartialEq)]
pub(crate) enum GenerateError {
    #[error("unknown object family '{name}'; known families: {}", known.join(", "))]
    UnknownFamily { name: String, known: Vec<String> },
    #[error("resolution {value} is out of range {min}..={max} (segments around a full circle)")]
    ResolutionOutOfRange { value: u32, min: u32, max: u32 },
    #[error("'{}' exists and is not a directory; give a directory for the generated objects", .0.display())]
    NotADirectory(PathBuf),
    #[error("cannot write '{}': {message}", path.display())]
    Io { path: PathBuf, kind: std::io::ErrorKind, message: String },
    /// The file could not be written or replaced (a planted link is refused); the message names it.
    #[error("{0}")]
    Write(String),
}

impl GenerateError {
    fn io(path: &Path, error: std::io::Error) -> Self {
        Self::Io { path: path.to_path_buf(), kind: error.kind(), message: error.to_string() }
    }
}

/// Builds every variant of one family from the seed and the resolution.
type FamilyBuilder = fn(u64, usize) -> Vec<Generated>;

/// Every family with its builder, in the order [`generate_all`] produces them. A new family is
/// one line here.
const FAMILIES: &[(&str, FamilyBuilder)] = &[
    ("cube", |_, _| families::cube()),
    ("box", |_, _| families::cuboid()),
    ("uv_sphere", |_, n| families::uv_sphere(n)),
    ("icosphere", |_, n| families::icosphere_family(n)),
    ("ellipsoid", |_, n| families::ellipsoid(n)),
    ("superellipsoid", |_, n| families::superellipsoid_family(n)),
    ("torus", |_, n| families::torus(n)),
    ("capsule", |_, n| families::capsule(n)),
    ("cylinder", |_, n| families::cylinder(n)),
    ("cone", |_, n| families::cone(n)),
    ("blob", families::blob),
    ("star_prism", |_, _| families::star_prism()),
    ("banana", |_, n| families::banana(n)),
    ("u_shape", |_, _| families::u_shape()),
    ("hollow_sphere", |_, n| families::hollow_sphere(n)),
    ("two_spheres", |_, n| families::two_spheres(n)),
    ("torus_knot", |_, n| families::torus_knot(n)),
    ("fish", |_, n| families::fish(n)),
];

/// Every family name, in the order [`generate_all`] produces them.
pub(crate) fn family_names() -> impl Iterator<Item = &'static str> {
    FAMILIES.iter().map(|(name, _)| *name)
}

/// Smallest accepted resolution: a square around each circle, the coarsest closed lathe.
pub(crate) const MIN_RESOLUTION: u32 = 4;
/// Largest accepted resolution: a sphere then has ~4 million triangles (about 250 MB of OBJ).
pub(crate) const MAX_RESOLUTION: u32 = 2048;

/// The resolution of the shipped test set: every object gets between 12 and ~20k triangles and
/// the whole set stays well under 15 MB of OBJ text.
pub(crate) const DEFAULT_RESOLUTION: u32 = 80;

/// All variants of one family. `seed` only affects seeded families (the blobs); `resolution` is
/// the number of segments around a full circle, in `MIN_RESOLUTION..=MAX_RESOLUTION`. Polyhedral
/// families (cube, box, star prism, U shape) ignore it.
pub(crate) fn generate_family(
    family: &str,
    seed: u64,
    resolution: u32,
) -> Result<Vec<Generated>, GenerateError> {
    if !(MIN_RESOLUTION..=MAX_RESOLUTION).contains(&resolution) {
        return Err(GenerateError::ResolutionOutOfRange {
            value: resolution,
            min: MIN_RESOLUTION,
            max: MAX_RESOLUTION,
        });
    }
    let Some((_, build)) = FAMILIES.iter().find(|(name, _)| *name == family) else {
        return Err(GenerateError::UnknownFamily {
            name: family.to_string(),
            known: family_names().map(str::to_string).collect(),
        });
    };
    Ok(build(seed, resolution as usize))
}

/// The variants of the named families in the given order (all families when empty).
/// Every name is checked before anything is built.
pub(crate) fn generate_all(
    families: &[String],
    seed: u64,
    resolution: u32,
) -> Result<Vec<Generated>, GenerateError> {
    let names: Vec<&str> = if families.is_empty() {
        family_names().collect()
    } else {
        families.iter().map(String::as_str).collect()
    };
    if let Some(unknown) = names.iter().find(|n| !family_names().any(|f| f == **n)) {
        return generate_family(unknown, seed, resolution);
    }
    let mut all = Vec::new();
    for name in names {
        all.extend(generate_family(name, seed, resolution)?);
    }
    Ok(all)
}

/// The comment on top of each written file: what made it and how to make it again.
fn provenance(g: &Generated, seed: u64, resolution: u32) -> String {
    format!(
        "cutsim generated object '{}': family {}, seed {seed}, resolution {resolution}\n\
         analytic volume {:?}, relative volume tolerance {:?}\n\
         reproduce with: cutsim generate DIR --family {} --seed {seed} --resolution {resolution}",
        g.name, g.family, g.analytic_volume, g.volume_tolerance, g.family
    )
}

/// Writes `<dir>/<name>.obj` for every object (creating `dir` if needed) and returns the paths.
pub(crate) fn write_set(
    dir: &Path,
    generated: &[Generated],
    seed: u64,
    resolution: u32,
) -> Result<Vec<PathBuf>, GenerateError> {
    if dir.exists() && !dir.is_dir() {
        return Err(GenerateError::NotADirectory(dir.to_path_buf()));
    }
    std::fs::create_dir_all(dir).map_err(|e| GenerateError::io(dir, e))?;
    generated
        .iter()
        .map(|g| {
            let path = dir.join(format!("{}.obj", g.name));
            // Formatting in memory cannot fail halfway; only the one write below can.
            let mut text = Vec::new();
            write_obj(&g.mesh, &provenance(g, seed, resolution), &mut text)
                .map_err(|e| GenerateError::io(&path, e))?;
            // Through a fresh temporary and a rename, never through a link planted at `path`.
            crate::files::write_replacing(&path, &text)
                .map_err(|e| GenerateError::Write(format!("{e:#}")))?;
            Ok(path)
        })
        .collect()
}

#[cfg(test)]
mod tests;
