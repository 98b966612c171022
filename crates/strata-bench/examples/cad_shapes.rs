//! `cargo run --release -p strata-bench --example cad_shapes -- DIR`: writes the CAD-style test
//! surfaces of `strata_mesh::shapes` into DIR as binary STL, each alone (`NAME.stl`, one solid
//! `wall`) and inside a user-made structured-grid box (`NAME_in_box.stl`, solids `wall` and
//! `farfield`, the box normals pointing into the fluid), for trying `strata mesh` and
//! `strata tet` by hand on what CAD exports look like, and two well-meshed NACA 0012 wings
//! (sharp and blunt trailing edge) beside them.
use strata_mesh::shapes::{fan_cone, fan_cylinder, icosphere, inward_box, l_block, naca_wing, ruled_wing};
use strata_mesh::SurfaceMesh;

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: cad_shapes DIR");
        std::process::exit(2);
    };
    let dir = std::path::PathBuf::from(dir);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("{}: {e}", dir.display());
        std::process::exit(2);
    }
    let cases: Vec<(&str, SurfaceMesh)> = vec![
        ("strip_wing", ruled_wing(48, 4.0, 0.5, 0.6, false)),
        ("strip_wing_sharp", ruled_wing(48, 4.0, 0.5, 0.6, true)),
        ("fan_cylinder", fan_cylinder(64, 0.5, 4.0)),
        ("fan_cone", fan_cone(48, 1.0, 2.5)),
        ("sphere", icosphere(3)),
        ("l_block", l_block()),
        // well-meshed wings: 64 intervals per side, 60 span stations, span 3
        ("naca_wing_sharp", naca_wing(64, 60, 3.0, 0.6, 0.4, true)),
        ("naca_wing_blunt", naca_wing(64, 60, 3.0, 0.6, 0.4, false)),
    ];
    let opts = strata_io::WriteOptions { binary: true, ..Default::default() };
    for (name, body) in cases {
        let (lo, hi) = body.bounding_box().expect("generated surfaces are not empty");
        let ext = (0..3).map(|d| hi[d] - lo[d]).fold(0.0f64, f64::max);
        let m = 3.0 * ext;
        let far = inward_box([lo[0] - m, lo[1] - m, lo[2] - m], [hi[0] + m, hi[1] + m, hi[2] + m], 6);
        let mut dom = body.clone();
        dom.append(&far);
        for (file, s) in [(format!("{name}.stl"), &body), (format!("{name}_in_box.stl"), &dom)] {
            let path = dir.join(&file);
            if let Err(e) = strata_io::write_surface(&path, s, &opts) {
                eprintln!("{}: {e}", path.display());
                std::process::exit(2);
            }
            println!("{} ({} triangles)", path.display(), s.tris.len());
        }
    }
}
