//! One-shot timing of `prepare` on the hostile meshes (before/after figures).
#![allow(missing_docs)]
use cutsim::generate::hostile;
use std::time::Instant;
fn main() {
    let which: Vec<String> = std::env::args().skip(1).collect();
    let run = |name: &str, mesh: cutsim::mesh::Mesh| {
        if !which.is_empty() && !which.iter().any(|w| name.contains(w.as_str())) {
            return;
        }
        let t = Instant::now();
        let r = cutsim::mesh::prepare(mesh.clone());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        match r {
            Ok(p) => {
                let w: usize = p.warnings.iter().map(|w| w.len()).max().unwrap_or(0);
                println!(
                    "{name}: {ms:.1} ms, {} tris, {} shells, longest warning {w} chars, {} crossing",
                    mesh.triangles.len(),
                    p.shells,
                    p.crossing_shells.len()
                )
            }
            Err(e) => println!("{name}: {ms:.1} ms, error {e}"),
        }
    };
    run("weld_random", hostile::height_field(448, false));
    run("weld_colliding", hostile::height_field(448, true));
    run("grid_rotated", hostile::grid_box(400, &hostile::skew()));
    run("grid_axis", hostile::grid_box(400, &nalgebra::Rotation3::identity()));
    run("shells_concentric", hostile::concentric_shells(1000));
    run("shells_plates", hostile::tilted_plates(1000));
}
