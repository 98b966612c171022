//! Surface fills on generated shapes.
use crate::support::*;
use strata_mesh::shapes;
use strata_tet::{tetrahedralize_surface, TetError, TetParams};

#[test]
fn cube_in_box() {
    let body = shapes::box_surface([0.0; 3], [1.0; 3], 1);
    let (s, v) = body_in_box(&body, 10.0, 1);
    fill_and_check("cube_in_box", &s, v, &TetParams::default());
}

#[test]
fn cube_in_box_no_refine() {
    let body = shapes::box_surface([0.0; 3], [1.0; 3], 3);
    let (s, v) = body_in_box(&body, 10.0, 2);
    let out = fill_and_check("cube3_in_box", &s, v, &TetParams::default().with_refine(false).with_quality(false));
    assert_eq!(out.mesh.points.len(), s.points.len() + out.steiner_interior);
}

#[test]
fn lblock_in_box() {
    let body = shapes::l_block();
    let (s, v) = body_in_box(&body, 10.0, 1);
    fill_and_check("lblock_in_box", &s, v, &TetParams::default());
}

#[test]
fn icosphere_in_box() {
    let body = shapes::icosphere(3);
    let (s, v) = body_in_box(&body, 10.0, 2);
    fill_and_check("icosphere_in_box", &s, v, &TetParams::default());
}

#[test]
fn lone_outer_box() {
    let mut bx = shapes::box_surface([0.0; 3], [2.0, 1.0, 1.0], 2);
    for t in bx.tris.iter_mut() {
        t.swap(1, 2);
    }
    fill_and_check("lone_box", &bx, 2.0, &TetParams::default());
}

#[test]
fn thin_slab_aspect_1000() {
    // slab 1000 x 1000 x 1 split into n x n on the big faces: lateral triangles aspect ~ 1000/n
    let body = shapes::box_surface([0.0; 3], [1000.0, 1000.0, 1.0], 1);
    let (s, v) = body_in_box(&body, 3.0, 1);
    let out = fill_and_check("thin_slab", &s, v, &TetParams::default());
    assert!(out.mesh.tets.len() > 10);
}

#[test]
fn bad_inputs_are_typed() {
    let body = shapes::box_surface([0.0; 3], [1.0; 3], 1);
    let p = TetParams::default();
    // open surface
    let mut open = body.clone();
    open.tris.pop();
    open.tri_patch.pop();
    assert!(matches!(tetrahedralize_surface(&open, &p), Err(TetError::OpenSurface { .. })));
    // NaN
    let mut nan = body.clone();
    nan.points[3][1] = f64::NAN;
    assert!(matches!(tetrahedralize_surface(&nan, &p), Err(TetError::NonFinitePoint { vertex: 3 })));
    // huge coordinate
    let mut big = body.clone();
    big.points[2][0] = 1e60;
    assert!(matches!(tetrahedralize_surface(&big, &p), Err(TetError::CoordinateOutOfRange { vertex: 2 })));
    // degenerate triangle
    let mut deg = body.clone();
    deg.tris[0][1] = deg.tris[0][0];
    assert!(matches!(tetrahedralize_surface(&deg, &p), Err(TetError::DegenerateTriangle { tri: 0 })));
    // duplicated point (two shells sharing coordinates but not ids)
    let mut dup = body.clone();
    dup.append(&shapes::box_surface([0.0; 3], [1.0; 3], 1));
    assert!(matches!(tetrahedralize_surface(&dup, &p), Err(TetError::DuplicatePoint { .. })));
    // intersecting shells: two overlapping cubes in a box
    let mut two = shapes::box_surface([0.0; 3], [1.0; 3], 2);
    two.append(&shapes::box_surface([0.55, 0.45, 0.35], [1.5, 1.3, 1.2], 2));
    let (s, _) = body_in_box(&two, 10.0, 1);
    let r = tetrahedralize_surface(&s, &p);
    assert!(matches!(r, Err(TetError::UnrecoverableFace { .. }) | Err(TetError::InconsistentRegion { .. })), "{r:?}");
    // inside-out body (normals into the solid) inside a box: regions disagree
    let mut inv = body.clone();
    for t in inv.tris.iter_mut() {
        t.swap(1, 2);
    }
    let (s, _) = body_in_box(&inv, 10.0, 1);
    let r = tetrahedralize_surface(&s, &p);
    assert!(matches!(r, Err(TetError::InconsistentRegion { .. })), "{r:?}");
}

/// A block with a stepped cap: three steps of height `d` on top of the unit cube, so that the
/// step risers are triangles of aspect ratio ≥ 1000 (like the lateral faces of a stopped
/// boundary layer).
fn stepped_block(d: f64) -> strata_mesh::SurfaceMesh {
    let mut s = shapes::voxel_surface([4, 2, 5], [0.0; 3], [4.0, 2.0, 5.0], |i, _, k| {
        k < 2 || (k == 2 && i >= 1) || (k == 3 && i >= 2) || (k == 4 && i >= 3)
    });
    let zmap = [0.0, 0.5, 1.0, 1.0 + d, 1.0 + 2.0 * d, 1.0 + 3.0 * d];
    for p in s.points.iter_mut() {
        p[0] *= 0.25;
        p[1] *= 0.5;
        p[2] = zmap[p[2].round() as usize];
    }
    s
}

#[test]
fn stepped_cap_aspect_1000() {
    let d = 2.0e-4;
    let body = stepped_block(d);
    // check the stretch of the risers: longest/shortest edge of some triangle >= 1000
    let mut worst: f64 = 0.0;
    for t in &body.tris {
        let p = |i: usize| body.points[t[i].idx()];
        let l =
            |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let e = [l(p(0), p(1)), l(p(1), p(2)), l(p(2), p(0))];
        let r = e.iter().cloned().fold(0.0, f64::max) / e.iter().cloned().fold(f64::INFINITY, f64::min);
        worst = worst.max(r);
    }
    assert!(worst >= 1000.0, "aspect {worst}");
    let (s, v) = body_in_box(&body, 10.0, 2);
    let out = fill_and_check("stepped_cap", &s, v, &TetParams::default());
    assert_eq!(out.steiner_boundary, 0);
}

#[test]
fn inner_shell_cap_of_sphere() {
    // two nested shells: a sphere and, around it, a cube-shaped "cap" with the sphere's gap
    // not meshed (only between the cube and the farfield box): inner shell = cube with
    // outward normals, outer = box with inward normals
    let body = shapes::box_surface([-1.0; 3], [1.0; 3], 4);
    let (s, v) = body_in_box(&body, 6.0, 3);
    fill_and_check("cube4_in_box3", &s, v, &TetParams::default());
}

#[test]
fn two_bodies_in_box() {
    let mut body = shapes::icosphere(2);
    let mut other = shapes::box_surface([2.0, -0.5, -0.5], [3.0, 0.5, 0.5], 2);
    other.patches = body.patches.clone();
    body.append(&other);
    let (s, v) = body_in_box(&body, 5.0, 2);
    fill_and_check("two_bodies", &s, v, &TetParams::default());
}

fn rotate(s: &mut strata_mesh::SurfaceMesh, seed: u64) {
    let mut r = strata_tet::hilbert::SplitMix(seed);
    let (a, b, c) = (r.unit() * 6.3, r.unit() * 6.3, r.unit() * 6.3);
    let rz = |p: [f64; 3], t: f64| [p[0] * t.cos() - p[1] * t.sin(), p[0] * t.sin() + p[1] * t.cos(), p[2]];
    let rx = |p: [f64; 3], t: f64| [p[0], p[1] * t.cos() - p[2] * t.sin(), p[1] * t.sin() + p[2] * t.cos()];
    for p in s.points.iter_mut() {
        *p = rz(rx(rz(*p, a), b), c);
    }
}

#[test]
fn rotated_shapes_stress() {
    // rotations make the flat faces only nearly coplanar: a good stress for recovery
    let mut failures = Vec::new();
    for seed in 0..24u64 {
        let mut body = match seed % 4 {
            0 => shapes::box_surface([0.0; 3], [1.0; 3], 3),
            1 => shapes::l_block(),
            2 => stepped_block(1e-3),
            _ => shapes::icosphere(2),
        };
        rotate(&mut body, seed);
        let (s, v) = body_in_box(&body, 8.0, 2);
        match tetrahedralize_surface(&s, &TetParams::default().with_refine(seed % 2 == 0)) {
            Ok(out) => {
                let vol: f64 = out
                    .mesh
                    .tets
                    .iter()
                    .map(|t| {
                        let p = |i: usize| out.mesh.points[t[i].idx()];
                        strata_tet::tds::tet_volume(&p(0), &p(1), &p(2), &p(3))
                    })
                    .sum();
                assert!((vol - v).abs() / v < 1e-9, "seed {seed}: volume {vol} vs {v}");
            }
            Err(e) => failures.push((seed, e)),
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn deterministic_on_degenerate_input() {
    let body = shapes::box_surface([0.0; 3], [1.0; 3], 4);
    let (s, _) = body_in_box(&body, 4.0, 4);
    let a = tetrahedralize_surface(&s, &TetParams::default()).unwrap();
    let b = tetrahedralize_surface(&s, &TetParams::default()).unwrap();
    assert_eq!(a.mesh.points, b.mesh.points);
    assert_eq!(a.mesh.tets, b.mesh.tets);
}

#[test]
fn size_growth_controls_the_point_count() {
    let body = shapes::icosphere(3);
    let (s, v) = body_in_box(&body, 10.0, 1);
    let slow = fill_and_check("growth_1.2", &s, v, &TetParams::default());
    let fast = fill_and_check("growth_1.6", &s, v, &TetParams::default().with_size_growth(1.6));
    assert!(fast.refine_points * 2 < slow.refine_points, "{} vs {}", fast.refine_points, slow.refine_points);
    // sizes near the body follow the surface: the shortest interior-to-surface edge is not much
    // shorter than the surface edges
}

#[test]
fn verify_output_catches_broken_fills() {
    let body = shapes::box_surface([0.0; 3], [1.0; 3], 2);
    let (s, v) = body_in_box(&body, 10.0, 1);
    let out = fill_and_check("verify_cube", &s, v, &TetParams::default().with_refine(false));
    assert!(strata_tet::verify_output(&out.mesh, &s).is_ok());
    // an inverted tet
    let mut m = out.mesh.clone();
    m.tets[0].swap(0, 1);
    assert!(matches!(strata_tet::verify_output(&m, &s), Err(TetError::Internal(_))));
    // a missing tet: a surface triangle or an interior face loses its tet
    let mut m = out.mesh.clone();
    m.tets.pop();
    assert!(strata_tet::verify_output(&m, &s).is_err());
    // a duplicated tet: its faces are used three times
    let mut m = out.mesh.clone();
    let t = m.tets[3];
    m.tets.push(t);
    assert!(matches!(strata_tet::verify_output(&m, &s), Err(TetError::Internal(_))));
    // a surface triangle turned around: present, but on the wrong side
    let mut s2 = s.clone();
    s2.tris[5].swap(1, 2);
    assert!(matches!(strata_tet::verify_output(&out.mesh, &s2), Err(TetError::UnrecoverableFace { tri: 5 })));
}
