//! The shipped families and their variants. Each variant states its analytic volume and a
//! relative tolerance that is either exact rounding (polyhedra), the closed-form error of a lathe
//! polyhedron (see `build::lathe_polyhedron_volume`), a rigorous inscribed-sphere bound
//! (icosphere), or, for shapes without a closed-form mesh volume, the a-posteriori estimate
//! `|V(n) − V(n/2)| / V`, which bounds the error `e(n)` whenever it shrinks like `n^-p`, p ≥ 1.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Point2, Point3, Vector3};

use super::build::{
    append, arc, densify, lathe, lathe_loop, lathe_polyhedron_volume, mapped, polygon_area, prism, reversed,
    Profile,
};
use super::fish::Fish;
use super::sphere::{
    icosphere, inscribed_sphere_bound, superellipsoid, superellipsoid_volume, Bumps, BLOB_BUMPS,
};
use super::tube::{Banana, TorusKnot};
use super::Generated;
use crate::mesh::volume::signed_volume;
use crate::mesh::Mesh;

/// Rounding allowance of the signed-volume sum itself, relative.
const ROUNDING: f64 = 1e-12;

/// Used when the mesh is too coarse to estimate its error from a coarser one: no claim at all.
const NO_ESTIMATE: f64 = 1.0;

fn generated(
    family: &'static str,
    name: &str,
    mesh: Mesh,
    analytic_volume: f64,
    volume_tolerance: f64,
) -> Generated {
    Generated { name: name.to_string(), mesh, analytic_volume, volume_tolerance, family }
}

/// Tolerance of a lathe object: the known polyhedron volume against the analytic one.
fn lathe_tolerance(polyhedron_volume: f64, analytic: f64) -> f64 {
    (1.0 - polyhedron_volume / analytic).abs() + ROUNDING
}

/// A-posteriori tolerance from the same shape at half the detail (when that is still valid).
fn halving_tolerance(fine: &Mesh, coarse: Option<Mesh>, analytic: f64) -> f64 {
    match coarse {
        Some(coarse) => ((signed_volume(fine) - signed_volume(&coarse)) / analytic).abs() + ROUNDING,
        None => NO_ESTIMATE,
    }
}

/// The profile of a sphere of `radius` centred at height `z0`: `m` steps from pole to pole, the
/// poles put exactly on the axis (cos(±π/2) is not exactly 0 in floating point).
fn sphere_profile(radius: f64, z0: f64, m: usize) -> Profile {
    let mut profile = arc([0.0, z0], radius, -FRAC_PI_2, FRAC_PI_2, m);
    let last = profile.len() - 1;
    profile[0] = [0.0, z0 - radius];
    profile[last] = [0.0, z0 + radius];
    profile
}

/// Latitude steps of a sphere with `n` segments around: square-ish quads at the equator.
fn half(n: usize) -> usize {
    (n / 2).max(2)
}

/// Icosphere level whose triangle count is closest to a uv sphere's `n²` at the same resolution.
fn icosphere_level(n: usize) -> u32 {
    let mut level = 0;
    while 20 * 4usize.pow(level + 1) <= n * n {
        level += 1;
    }
    level
}

fn outline(points: &[[f64; 2]]) -> Vec<Point2<f64>> {
    points.iter().map(|&[x, y]| Point2::new(x, y)).collect()
}

pub(crate) fn cube() -> Vec<Generated> {
    let square = outline(&[[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]);
    vec![generated("cube", "cube", prism(&square, -0.5, 0.5), 1.0, ROUNDING)]
}

pub(crate) fn cuboid() -> Vec<Generated> {
    let rectangle = outline(&[[-1.5, -1.0], [1.5, -1.0], [1.5, 1.0], [-1.5, 1.0]]);
    vec![generated("box", "box_3_2_1", prism(&rectangle, -0.5, 0.5), 6.0, ROUNDING)]
}

pub(crate) fn uv_sphere(n: usize) -> Vec<Generated> {
    let profile = sphere_profile(1.0, 0.0, half(n));
    let analytic = 4.0 / 3.0 * PI;
    let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), analytic);
    vec![generated("uv_sphere", "uv_sphere", lathe(&profile, n), analytic, tolerance)]
}

pub(crate) fn icosphere_family(n: usize) -> Vec<Generated> {
    let mesh = icosphere(icosphere_level(n), 1.0);
    let tolerance = inscribed_sphere_bound(&mesh, 1.0) + ROUNDING;
    vec![generated("icosphere", "icosphere", mesh, 4.0 / 3.0 * PI, tolerance)]
}

/// Ellipsoids are unit uv spheres stretched along the axes: an affine map multiplies every volume
/// by the same factor, so the relative error is the unit sphere's.
pub(crate) fn ellipsoid(n: usize) -> Vec<Generated> {
    let profile = sphere_profile(1.0, 0.0, half(n));
    let unit = 4.0 / 3.0 * PI;
    let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), unit);
    [("ellipsoid_3_2_1", [1.5, 1.0, 0.5]), ("ellipsoid_1_1_3", [0.5, 0.5, 1.5])]
        .into_iter()
        .map(|(name, [a, b, c])| {
            let mesh = mapped(lathe(&profile, n), |p| Point3::new(a * p.x, b * p.y, c * p.z));
            generated("ellipsoid", name, mesh, unit * a * b * c, tolerance)
        })
        .collect()
}

pub(crate) fn superellipsoid_family(n: usize) -> Vec<Generated> {
    [
        ("superellipsoid_rounded_box", [1.0, 1.0, 1.0], 0.25),
        ("superellipsoid_pillow", [1.2, 1.0, 0.6], 1.5),
        ("superellipsoid_star", [1.0, 1.0, 1.0], 3.0),
    ]
    .into_iter()
    .map(|(name, axes, e)| {
        let mesh = superellipsoid(axes, e, n);
        let analytic = superellipsoid_volume(axes, e);
        let coarse = (n / 2 >= 8).then(|| superellipsoid(axes, e, n / 2));
        let tolerance = halving_tolerance(&mesh, coarse, analytic);
        generated("superellipsoid", name, mesh, analytic, tolerance)
    })
    .collect()
}

pub(crate) fn torus(n: usize) -> Vec<Generated> {
    [("torus_r3", 1.5, 0.5), ("torus_r1_5", 1.2, 0.8), ("torus_r8", 2.0, 0.25)]
        .into_iter()
        .map(|(name, major, minor)| {
            // Square-ish quads on the outer equator, but never fewer than n/4 segments, which
            // would leave a thin ring's tube far coarser than its length.
            let m = ((n as f64 * minor / major).round() as usize).max(n / 4).max(4);
            let mut profile = arc([major, 0.0], minor, 0.0, TAU, m);
            profile.pop();
            let analytic = 2.0 * PI * PI * major * minor * minor;
            let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), analytic);
            generated("torus", name, lathe_loop(&profile, n), analytic, tolerance)
        })
        .collect()
}

pub(crate) fn capsule(n: usize) -> Vec<Generated> {
    let radius = 0.5;
    [("capsule_short", 0.5), ("capsule_long", 3.0)]
        .into_iter()
        .map(|(name, straight)| {
            let quarter = half(n).div_ceil(2);
            let mut profile = arc([0.0, -straight / 2.0], radius, -FRAC_PI_2, 0.0, quarter);
            profile[0] = [0.0, -straight / 2.0 - radius];
            let side =
                densify(&[[radius, -straight / 2.0], [radius, straight / 2.0]], TAU * radius / n as f64);
            profile.extend_from_slice(&side[1..]);
            let mut top = arc([0.0, straight / 2.0], radius, 0.0, FRAC_PI_2, quarter);
            let last = top.len() - 1;
            top[last] = [0.0, straight / 2.0 + radius];
            profile.extend_from_slice(&top[1..]);
            let analytic = PI * radius * radius * straight + 4.0 / 3.0 * PI * radius.powi(3);
            let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), analytic);
            generated("capsule", name, lathe(&profile, n), analytic, tolerance)
        })
        .collect()
}

pub(crate) fn cylinder(n: usize) -> Vec<Generated> {
    [("cylinder_barrel", 0.5, 1.0), ("cylinder_rod", 0.2, 2.0), ("cylinder_coin", 1.0, 0.1)]
        .into_iter()
        .map(|(name, radius, height)| {
            let (z0, z1) = (-height / 2.0, height / 2.0);
            let corners = [[0.0, z0], [radius, z0], [radius, z1], [0.0, z1]];
            let profile = densify(&corners, TAU * radius / n as f64);
            let analytic = PI * radius * radius * height;
            let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), analytic);
            generated("cylinder", name, lathe(&profile, n), analytic, tolerance)
        })
        .collect()
}

pub(crate) fn cone(n: usize) -> Vec<Generated> {
    [("cone", 0.5, 1.0), ("cone_flat", 1.0, 0.4)]
        .into_iter()
        .map(|(name, radius, height)| {
            let corners = [[0.0, 0.0], [radius, 0.0], [0.0, height]];
            let profile = densify(&corners, TAU * radius / n as f64);
            let analytic = PI * radius * radius * height / 3.0;
            let tolerance = lathe_tolerance(lathe_polyhedron_volume(&profile, n), analytic);
            generated("cone", name, lathe(&profile, n), analytic, tolerance)
        })
        .collect()
}

pub(crate) fn blob(seed: u64, n: usize) -> Vec<Generated> {
    let level = icosphere_level(n);
    // Distinct but seed-derived streams for the two variants.
    [("blob_mild", seed, 0.3), ("blob_strong", seed ^ 0x5DEE_CE66_D1CE_4E5B, 0.6)]
        .into_iter()
        .map(|(name, stream, relief)| {
            let bumps = Bumps::new(stream, BLOB_BUMPS, relief, 1.0);
            let mesh = bumps.displace(icosphere(level, 1.0));
            let analytic = bumps.volume();
            let coarse = (level >= 3).then(|| bumps.displace(icosphere(level - 1, 1.0)));
            let tolerance = halving_tolerance(&mesh, coarse, analytic);
            generated("blob", name, mesh, analytic, tolerance)
        })
        .collect()
}

pub(crate) fn star_prism() -> Vec<Generated> {
    let (outer, inner, thickness) = (1.0, 0.4, 0.3);
    let star: Vec<Point2<f64>> = (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { outer } else { inner };
            let a = FRAC_PI_2 + PI * k as f64 / 5.0;
            Point2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    // Ten triangles centre–tip–notch, each of area ½·R·r·sin(π/5).
    let analytic = 5.0 * outer * inner * (PI / 5.0).sin() * thickness;
    let mesh = prism(&star, -thickness / 2.0, thickness / 2.0);
    vec![generated("star_prism", "star_prism", mesh, analytic, ROUNDING)]
}

pub(crate) fn banana(n: usize) -> Vec<Generated> {
    let shape = Banana { bend: 2.0, sweep: 1.8, a_max: 0.35 };
    let counts = |n: usize| ((n / 2).max(3), ((n / 2).max(3) * 8 / 5).max(4));
    let (m, steps) = counts(n);
    let mesh = shape.mesh(m, steps);
    let coarse = (n / 2 >= 8).then(|| {
        let (m, steps) = counts(n / 2);
        shape.mesh(m, steps)
    });
    let tolerance = halving_tolerance(&mesh, coarse, shape.volume());
    vec![generated("banana", "banana", mesh, shape.volume(), tolerance)]
}

pub(crate) fn u_shape() -> Vec<Generated> {
    [("u_shape", 2.0, 2.0, 0.5, 0.8), ("u_shape_narrow", 1.2, 2.4, 0.3, 0.6)]
        .into_iter()
        .map(|(name, width, height, wall, depth)| {
            let u = outline(&[
                [0.0, 0.0],
                [width, 0.0],
                [width, height],
                [width - wall, height],
                [width - wall, wall],
                [wall, wall],
                [wall, height],
                [0.0, height],
            ]);
            let u: Vec<Point2<f64>> =
                u.iter().map(|p| Point2::new(p.x - width / 2.0, p.y - height / 2.0)).collect();
            let analytic = polygon_area(&u) * depth;
            // The closed form, independent of the shoelace sum above.
            debug_assert!(
                (analytic - (width * height - (width - 2.0 * wall) * (height - wall)) * depth).abs() < 1e-12
            );
            generated("u_shape", name, prism(&u, -depth / 2.0, depth / 2.0), analytic, ROUNDING)
        })
        .collect()
}

pub(crate) fn hollow_sphere(n: usize) -> Vec<Generated> {
    [("hollow_sphere_t0_4", 1.0, 0.6), ("hollow_sphere_t0_1", 1.0, 0.9)]
        .into_iter()
        .map(|(name, outer, inner)| {
            let (po, pi) = (sphere_profile(outer, 0.0, half(n)), sphere_profile(inner, 0.0, half(n)));
            let mut mesh = lathe(&po, n);
            append(&mut mesh, &reversed(lathe(&pi, n)));
            let analytic = 4.0 / 3.0 * PI * (outer.powi(3) - inner.powi(3));
            let polyhedron = lathe_polyhedron_volume(&po, n) - lathe_polyhedron_volume(&pi, n);
            generated("hollow_sphere", name, mesh, analytic, lathe_tolerance(polyhedron, analytic))
        })
        .collect()
}

pub(crate) fn two_spheres(n: usize) -> Vec<Generated> {
    let (r1, r2, gap) = (1.0, 0.5, 0.3);
    let (p1, p2) = (sphere_profile(r1, 0.0, half(n)), sphere_profile(r2, 0.0, half(n)));
    let shift = |dx: f64| move |p: Point3<f64>| p + Vector3::new(dx, 0.0, 0.0);
    let mut mesh = mapped(lathe(&p1, n), shift(-r1 - gap / 2.0));
    append(&mut mesh, &mapped(lathe(&p2, n), shift(r2 + gap / 2.0)));
    let analytic = 4.0 / 3.0 * PI * (r1.powi(3) + r2.powi(3));
    let polyhedron = lathe_polyhedron_volume(&p1, n) + lathe_polyhedron_volume(&p2, n);
    vec![generated("two_spheres", "two_spheres", mesh, analytic, lathe_tolerance(polyhedron, analytic))]
}

/// The (2,3) knot (trefoil) on the torus R = 2, r = 1, with a tube of radius 0.25: the closest
/// approach of distant strands and the smallest curvature radius both stay well above it (a
/// unit test measures them).
pub(crate) const KNOT: TorusKnot = TorusKnot { p: 2.0, q: 3.0, major: 2.0, minor: 1.0 };
pub(crate) const KNOT_TUBE: f64 = 0.25;

pub(crate) fn torus_knot(n: usize) -> Vec<Generated> {
    let length = KNOT.length();
    let counts = |n: usize| {
        let m = (n / 3).max(3);
        (m, (m as f64 * length / (TAU * KNOT_TUBE)).round() as usize)
    };
    let (m, rings) = counts(n);
    let mesh = KNOT.tube(KNOT_TUBE, m, rings);
    let analytic = PI * KNOT_TUBE * KNOT_TUBE * length;
    let coarse = (n / 2 >= 16).then(|| {
        let (m, rings) = counts(n / 2);
        KNOT.tube(KNOT_TUBE, m, rings)
    });
    let tolerance = halving_tolerance(&mesh, coarse, analytic);
    vec![generated("torus_knot", "torus_knot_2_3", mesh, analytic, tolerance)]
}

/// About 1.2 long and 0.06 thick: 1/20 of its length.
const FISH: Fish = Fish { body: 0.5, girth: 0.2, tail: 0.3, half_thickness: 0.03 };

pub(crate) fn fish(n: usize) -> Vec<Generated> {
    let counts = |n: usize| (2 * n, (n / 4).max(2));
    let (around, rings) = counts(n);
    let mesh = FISH.mesh(around, rings);
    // The tail lobes are resolved only from ~32 points around on: no estimate below that.
    let coarse = (n / 2 >= 16).then(|| {
        let (around, rings) = counts(n / 2);
        FISH.mesh(around, rings)
    });
    let tolerance = halving_tolerance(&mesh, coarse, FISH.volume());
    vec![generated("fish", "fish", mesh, FISH.volume(), tolerance)]
}
