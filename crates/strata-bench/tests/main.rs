//! Tests of strata-bench's TetGen file writers and parsers, and (when the `tetgen` binary is
//! installed) a cube-in-box round trip through TetGen; the robustness corpus ([`corpus`]), the
//! first caps whose recovery needs the advancing-front fill ([`cap_recovery`]) and the
//! boundary layers' full-layer coverage on its bodies ([`layer_coverage`]).
mod cap_recovery;
mod corpus;
mod layer_coverage;

use strata_bench::domain::{components, hole_points, inside_by_parity, inward_box, signed_volume, tri_rows};
use strata_bench::stats::tet_stats;
use strata_bench::tetgen_files::{node_text, parse_ele, parse_node, smesh_text, TetgenLog};
use strata_mesh::shapes::box_surface;
use strata_mesh::SurfaceMesh;

/// Unit cube (outward, 2×2 squares per side) inside the inward box [-1, 2]^3.
fn cube_in_box() -> (SurfaceMesh, SurfaceMesh) {
    let cube = box_surface([0.0; 3], [1.0; 3], 2);
    let mut dom = cube.clone();
    dom.append(&inward_box([-1.0; 3], [2.0; 3], 3));
    (cube, dom)
}

#[test]
fn node_roundtrip_is_exact() {
    let pts = vec![[0.1, 1.0 / 3.0, -2.5e-17], [1e300, -0.0, 7.0], [0.3, 0.7, f64::MIN_POSITIVE], [1.0, 2.0, 3.0]];
    let (back, first) = parse_node(&node_text(&pts)).unwrap();
    assert_eq!(first, 0);
    assert_eq!(back.len(), pts.len());
    for (a, b) in back.iter().zip(&pts) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
}

#[test]
fn ele_parser_handles_one_based_comments_and_attributes() {
    let node = "# comment\n4 3 0 1\n1 0 0 0 1\n2 1 0 0 1\n\n3 0 1 0 1 # c\n4 0 0 1 0\n";
    let (p, first) = parse_node(node).unwrap();
    assert_eq!(first, 1);
    assert_eq!(p[3], [0.0, 0.0, 1.0]);
    let ele = "1 4 1\n  1  1 2 3 4  7.0\n# done\n";
    let t = parse_ele(ele, first).unwrap();
    assert_eq!(t, vec![[0, 1, 2, 3]]);
    let s = tet_stats(&p, 4, t);
    assert_eq!(s.num_tets, 1);
    assert_eq!(s.num_below_5deg_all_boundary, 0);
    assert!((s.volume - 1.0 / 6.0).abs() < 1e-15);
    // the corner tet has right dihedral angles (90°) at the three axis edges
    assert!((s.max_dihedral_deg - 90.0).abs() < 1e-9, "{s:?}");
    assert!(parse_ele("2 4 0\n1 1 2 3 4\n", 1).is_err(), "truncated file must fail");
}

#[test]
fn smesh_layout_and_hole_point() {
    let (cube, dom) = cube_in_box();
    assert!((signed_volume(&cube.points, &tri_rows(&cube)) - 1.0).abs() < 1e-12);
    assert!((-signed_volume(&dom.points, &tri_rows(&dom)) - 26.0).abs() < 1e-12);
    assert_eq!(components(dom.points.len(), &tri_rows(&dom)).len(), 2);
    let holes = hole_points(&cube);
    assert_eq!(holes.len(), 1);
    let h = holes[0].expect("a verified hole point");
    assert!(h.iter().all(|&c| c > 0.0 && c < 1.0), "{h:?}");
    assert!(inside_by_parity(&cube.points, &tri_rows(&cube), h));
    assert!(!inside_by_parity(&cube.points, &tri_rows(&cube), [1.5, 0.5, 0.5]));

    let text = smesh_text(&dom.points, &tri_rows(&dom), &[h]);
    let data: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let np = dom.points.len();
    let nt = dom.tris.len();
    assert_eq!(data[0], format!("{np} 3 0 0"));
    assert_eq!(data[1 + np], format!("{nt} 0"));
    assert!(data[2 + np..2 + np + nt].iter().all(|l| l.starts_with("3 ") && l.split_whitespace().count() == 4));
    assert_eq!(data[2 + np + nt], "1");
    assert_eq!(data.last().copied(), Some("0"));
    let (p, _) = parse_node(&text).unwrap();
    assert_eq!(p, dom.points);
}

#[test]
fn tetgen_log_parsing() {
    let log = "Delaunizing vertices...\nDelaunay seconds:  5.1e-05\n  Point sorting seconds:  6e-06\n\nOutput seconds:  0.00024\nTotal running seconds:  0.000341\n\n  Mesh points: 8\n  Mesh tetrahedra: 6\n";
    let l = TetgenLog::parse(log);
    assert_eq!(l.seconds["Delaunay"], 5.1e-5);
    assert_eq!(l.mesh_tets, Some(6));
    assert_eq!(l.mesh_points, Some(8));
    assert!((l.compute_seconds().unwrap() - (0.000341 - 0.00024)).abs() < 1e-15);
}

#[test]
fn tetgen_cube_in_box_volume() {
    let Some(_) = strata_bench::proc::on_path("tetgen") else {
        println!("SKIPPED: tetgen not installed");
        return;
    };
    let (cube, dom) = cube_in_box();
    let dir = std::env::temp_dir().join(format!("strata-bench-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let holes: Vec<[f64; 3]> = hole_points(&cube).into_iter().flatten().collect();
    std::fs::write(dir.join("cib.smesh"), smesh_text(&dom.points, &tri_rows(&dom), &holes)).unwrap();
    let st =
        std::process::Command::new("tetgen").args(["-pY", "-Q", "-z", "cib.smesh"]).current_dir(&dir).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let (p, first) = parse_node(&std::fs::read_to_string(dir.join("cib.1.node")).unwrap()).unwrap();
    let t = parse_ele(&std::fs::read_to_string(dir.join("cib.1.ele")).unwrap(), first).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(first, 0);
    assert!(!t.is_empty());
    assert_eq!(p[..dom.points.len()], dom.points[..], "TetGen keeps the input points first, in order");
    let s = tet_stats(&p, dom.points.len(), t);
    assert_eq!(s.num_zero, 0);
    assert!(s.num_positive == 0 || s.num_negative == 0, "mixed orientations: {s:?}");
    let rel = (s.volume - 26.0).abs() / 26.0;
    assert!(rel < 1e-9, "volume {} vs 26 (rel {rel:e})", s.volume);
}
