//! Small exact meshes shared by the unit tests of the geometry modules.

use nalgebra::Point3;

use super::Mesh;

/// The unit cube [0,1]³, outward, 12 triangles.
pub(crate) fn cube() -> Mesh {
    box_mesh(Point3::origin(), Point3::new(1.0, 1.0, 1.0))
}

/// An axis-aligned box between `lo` and `hi`, outward, 12 triangles.
pub(crate) fn box_mesh(lo: Point3<f64>, hi: Point3<f64>) -> Mesh {
    let p = |x: bool, y: bool, z: bool| {
        Point3::new(if x { hi.x } else { lo.x }, if y { hi.y } else { lo.y }, if z { hi.z } else { lo.z })
    };
    let positions = vec![
        p(false, false, false),
        p(true, false, false),
        p(true, true, false),
        p(false, true, false),
        p(false, false, true),
        p(true, false, true),
        p(true, true, true),
        p(false, true, true),
    ];
    let triangles = vec![
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ];
    Mesh::new(positions, triangles)
}

/// The mesh without its two top (+z) triangles of a [`box_mesh`].
pub(crate) fn with_open_top(mut mesh: Mesh) -> Mesh {
    mesh.triangles.drain(2..4);
    mesh
}

pub(crate) use crate::generate::hostile::{merge, uv_sphere};

/// `count` thin plates (1 × 1 × 0.004) in a row along x, 0.02 apart, each turned 45° about y:
/// disjoint, but every plate's box overlaps those of about 35 neighbours, and their faces are
/// parallel, so crossing tests meet determinants that are zero up to rounding. Unlike
/// [`crate::generate::hostile::tilted_plates`], whose grid faces are welded by `prepare`, each
/// plate is one closed shell as it stands, so the nesting tests can use it without welding.
pub(crate) fn tilted_plates(count: u32) -> Mesh {
    let turn =
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), std::f64::consts::FRAC_PI_4);
    let plates: Vec<Mesh> = (0..count)
        .map(|k| {
            let mut plate = box_mesh(Point3::new(-0.5, -0.5, -0.002), Point3::new(0.5, 0.5, 0.002));
            for p in &mut plate.positions {
                *p = turn * *p + nalgebra::Vector3::new(0.02 * f64::from(k), 0.0, 0.0);
            }
            plate
        })
        .collect();
    merge(&plates)
}
