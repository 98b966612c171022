use super::*;
use crate::cell::CellKind;
use crate::shapes;
use crate::surface::{BoundaryKind, Patch};
use crate::volume_topology::VolumeTopology;

fn v(i: u32) -> VertexId {
    VertexId(i)
}

/// Fills the boundary faces of `m` from its cells (patch 0).
fn close_boundary(m: &mut VolumeMesh) {
    let topo = VolumeTopology::build(m);
    let (t, q) = topo.boundary_faces_inward(m);
    m.bnd_tri_patch = vec![PatchId(0); t.len()];
    m.bnd_quad_patch = vec![PatchId(0); q.len()];
    m.bnd_tris = t;
    m.bnd_quads = q;
    m.patches = vec![Patch::new("wall", BoundaryKind::Wall)];
}

/// A unit cube split into two prisms, a pyramid on its +x side, two tets on its top.
fn hybrid() -> VolumeMesh {
    let mut m = VolumeMesh {
        points: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
            [1.5, 0.5, 0.5],
            [0.5, 0.5, 1.5],
        ],
        ..Default::default()
    };
    m.prisms.push([v(0), v(1), v(2), v(4), v(5), v(6)]);
    m.prisms.push([v(0), v(2), v(3), v(4), v(6), v(7)]);
    m.pyramids.push([v(1), v(2), v(6), v(5), v(8)]);
    m.tets.push([v(4), v(5), v(6), v(9)]);
    m.tets.push([v(4), v(6), v(7), v(9)]);
    close_boundary(&mut m);
    m
}

#[test]
fn hybrid_is_valid() {
    let m = hybrid();
    let r = check_volume(&m);
    assert!(r.is_valid(), "{r}");
    assert_eq!(m.bnd_quads.len(), 3);
    assert_eq!(m.bnd_tris.len(), 2 + 4 + 4);
    let q = crate::quality::summarize(&m);
    assert_eq!(q.num_inverted, 0);
    assert_eq!((q.tet.count, q.pyramid.count, q.prism.count), (2, 1, 2));
}

#[test]
fn prism_block_is_valid() {
    let m = shapes::prism_block([3, 2, 4], [0.0; 3], [1.0, 1.0, 0.5]);
    let r = check_volume(&m);
    assert!(r.is_valid(), "{r}");
    assert_eq!(m.prisms.len(), 48);
    assert_eq!(m.bnd_tris.len(), 2 * 2 * 6);
    assert_eq!(m.bnd_quads.len(), 2 * (3 * 4 + 2 * 4));
}

#[test]
fn pushed_through_wall_is_inverted() {
    let mut m = hybrid();
    // top node 6 of prism 0 pushed below its bottom
    m.points[6][2] = -0.5;
    let r = check_volume(&m);
    assert!(!r.is_valid());
    assert!(r.inverted_cells.items.contains(&CellRef { kind: CellKind::Prism, index: 0 }), "{r}");
    assert!(r.to_string().contains("prism 0"));
    // a single prism column, top node just below the wall: only that prism
    let mut m = shapes::prism_block([1, 1, 1], [0.0; 3], [1.0; 3]);
    let top = m.prisms[0][4];
    m.points[top.idx()][2] = -1e-9;
    let r = check_volume(&m);
    assert_eq!(r.inverted_cells.items, vec![CellRef { kind: CellKind::Prism, index: 0 }]);
}

#[test]
fn quad_against_two_triangles() {
    let mut m = VolumeMesh {
        points: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
            [1.5, 0.5, 0.5],
        ],
        ..Default::default()
    };
    m.prisms.push([v(0), v(1), v(2), v(4), v(5), v(6)]);
    m.prisms.push([v(0), v(2), v(3), v(4), v(6), v(7)]);
    // the +x quad (1, 2, 6, 5) of prism 0 is met by two tets split along 1-6
    m.tets.push([v(1), v(2), v(6), v(8)]);
    m.tets.push([v(1), v(6), v(5), v(8)]);
    close_boundary(&mut m);
    let r = check_volume(&m);
    assert!(!r.is_conforming());
    assert_eq!(r.nonconforming_faces.total, 2, "{r}");
    for [q, t] in &r.nonconforming_faces.items {
        assert_eq!(q.cell, CellRef { kind: CellKind::Prism, index: 0 });
        assert_eq!(t.cell.kind, CellKind::Tet);
    }
    assert!(r.inverted_cells.is_empty());
}

#[test]
fn mismatched_diagonals() {
    // a unit cube [0,1]³ of 6 tets around the diagonal 0-6 (Kuhn split), next to a cube
    // [1,2]×[0,1]² split the same way but shifted, so the shared face x = 1 is split along
    // 1-6 on the left and along 2-5 on the right
    let mut m = VolumeMesh { points: Vec::new(), ..Default::default() };
    for x in 0..3 {
        for (y, z) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
            m.points.push([x as f64, y as f64, z as f64]);
        }
    }
    // point index: 4·x + corner, corners (y, z) = (0,0), (1,0), (1,1), (0,1)
    let p = |x: u32, c: u32| v(4 * x + c);
    // left cube: square x=0 and x=1 pairs; prisms along x split into tets consistently
    let left = [
        [p(0, 0), p(0, 1), p(0, 2), p(1, 0), p(1, 1), p(1, 2)],
        [p(0, 0), p(0, 2), p(0, 3), p(1, 0), p(1, 2), p(1, 3)],
    ];
    let right = [
        [p(1, 1), p(1, 2), p(1, 3), p(2, 1), p(2, 2), p(2, 3)],
        [p(1, 1), p(1, 3), p(1, 0), p(2, 1), p(2, 3), p(2, 0)],
    ];
    for pr in left.iter().chain(right.iter()) {
        // prism (a b c | d e f) with the bottom normal along -x: orient so cells are positive
        let [a, b, c, d, e, f] = *pr;
        for t in [[a, b, c, d], [b, c, d, e], [c, d, e, f]] {
            let pts: Vec<[f64; 3]> = t.iter().map(|q| m.points[q.idx()]).collect();
            let vol = crate::geom::tet_volume(pts[0], pts[1], pts[2], pts[3]);
            m.tets.push(if vol > 0.0 { t } else { [t[0], t[2], t[1], t[3]] });
        }
    }
    close_boundary(&mut m);
    // the listed boundary: everything but the interface x = 1
    let keep: Vec<bool> = m.bnd_tris.iter().map(|t| t.iter().any(|q| m.points[q.idx()][0] != 1.0)).collect();
    let with_interface = m.clone();
    m.bnd_tris = m.bnd_tris.iter().zip(&keep).filter(|(_, k)| **k).map(|(t, _)| *t).collect();
    m.bnd_tri_patch.truncate(m.bnd_tris.len());
    let r = check_volume(&m);
    assert!(r.inverted_cells.is_empty(), "{r}");
    assert!(!r.is_conforming());
    assert_eq!(r.nonconforming_faces.total, 2, "{r}");
    assert!(r.uncovered_boundary_faces.is_empty() && r.open_boundary_edges.is_empty(), "{r}");
    // listed as boundary, the four faces bound a (flat) tet-shaped void: not flagged
    let r = check_volume(&with_interface);
    assert!(r.nonconforming_faces.is_empty(), "{r}");
}

#[test]
fn duplicate_cell() {
    let mut m = hybrid();
    let p = m.prisms[0];
    m.prisms.push(p);
    let r = check_volume(&m);
    assert!(!r.is_valid());
    assert_eq!(
        r.duplicate_cells.items,
        vec![(CellRef { kind: CellKind::Prism, index: 0 }, CellRef { kind: CellKind::Prism, index: 2 })]
    );
    assert!(!r.overused_faces.is_empty());
    // a lone duplicated tet: two uses per face, same orientation
    let mut m = VolumeMesh { points: hybrid().points, ..Default::default() };
    m.tets.push([v(0), v(1), v(2), v(4)]);
    m.tets.push([v(0), v(1), v(2), v(4)]);
    let r = check_volume(&m);
    assert_eq!(r.duplicate_cells.total, 1);
    assert_eq!(r.misoriented_interior_faces.total, 4);
}

#[test]
fn open_and_wrong_boundaries() {
    let mut m = hybrid();
    m.bnd_tris.pop();
    m.bnd_tri_patch.pop();
    let r = check_volume(&m);
    assert!(!r.is_valid() && !r.is_boundary_valid());
    assert_eq!(r.uncovered_boundary_faces.total, 1);
    assert!(r.is_conforming());

    let mut m = hybrid();
    m.bnd_tris[0].swap(1, 2);
    m.bnd_tri_patch[1] = PatchId(7);
    // an interior face listed as boundary
    m.bnd_tris.push([v(4), v(6), v(5)]);
    m.bnd_tri_patch.push(PatchId(0));
    let r = check_volume(&m);
    assert_eq!(r.misoriented_boundary_faces.items, vec![0]);
    assert_eq!(r.bad_boundary_patches.items, vec![1]);
    assert_eq!(r.stray_boundary_faces.total, 1);

    // two tets touching only along an edge: the boundary is not edge-manifold there
    let mut m = VolumeMesh {
        points: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
        ],
        ..Default::default()
    };
    m.tets.push([v(0), v(1), v(2), v(3)]);
    m.tets.push([v(1), v(2), v(5), v(4)]);
    close_boundary(&mut m);
    let r = check_volume(&m);
    assert!(r.inverted_cells.is_empty(), "{r}");
    assert_eq!(r.open_boundary_edges.items, vec![[v(1), v(2)]]);
}

#[test]
fn garbage_volume_does_not_panic() {
    let mut m = hybrid();
    m.tets.push([v(0), v(1), v(2), v(99)]);
    m.pyramids.push([v(0), v(0), v(1), v(2), v(3)]);
    m.points.push([f64::NAN, 0.0, 0.0]);
    m.bnd_quads.push([v(0), v(1), v(2), v(100)]);
    m.bnd_tri_patch.clear();
    let r = check_volume(&m);
    assert!(!r.is_valid());
    assert_eq!(r.out_of_range_cells.total, 1);
    assert_eq!(r.degenerate_cells.total, 1);
    assert_eq!(r.non_finite_points.total, 1);
    assert_eq!(r.unused_points.total, 1);
    assert!(!r.unused_points.is_empty());
    assert_eq!(r.out_of_range_boundary_faces.total, 1);
    assert!(r.patch_len_mismatch);
    let _ = r.to_string();
    assert!(check_volume(&VolumeMesh::default()).is_valid());
}

#[test]
fn surface_reports() {
    let m = shapes::icosphere(2);
    let r = check_surface(&m);
    assert!(r.is_valid(), "{r}");
    assert_eq!(r.components.len(), 1);
    assert!(r.components[0].signed_volume > 0.0);
    assert!(r.inside_out_components().is_empty());

    let mut m = shapes::box_surface([0.0; 3], [1.0; 3], 2);
    for f in 0..m.tris.len() {
        m.flip_tri(FaceId::from_idx(f));
    }
    let r = check_surface(&m);
    assert!(r.is_valid());
    assert_eq!(r.inside_out_components(), vec![0]);

    let mut m = shapes::icosphere(1);
    let t = m.tris[3];
    m.tris.push(t); // duplicate
    m.tri_patch.push(PatchId(0));
    m.tris.push([v(0), v(1), v(0)]); // repeated vertex
    m.tri_patch.push(PatchId(3)); // bad patch
                                  // exactly collinear triangle on fresh points
    let n = m.points.len() as u32;
    m.points.extend_from_slice(&[[5.0, 5.0, 5.0], [6.0, 6.0, 6.0], [7.0, 7.0, 7.0], [f64::INFINITY, 0.0, 0.0]]);
    m.tris.push([v(n), v(n + 1), v(n + 2)]);
    m.tri_patch.push(PatchId(0));
    m.flip_tri(FaceId(0));
    let r = check_surface(&m);
    assert!(!r.is_valid());
    assert_eq!(r.duplicate_tris.items, vec![(FaceId(3), FaceId(80))]);
    assert_eq!(r.degenerate_tris.items, vec![FaceId(81), FaceId(82)]);
    assert_eq!(r.bad_patch_ids.items, vec![(FaceId(81), PatchId(3))]);
    assert_eq!(r.non_finite_points.items, vec![v(n + 3)]);
    assert_eq!(r.unused_points, 1);
    assert!(!r.non_manifold_edges.is_empty()); // the duplicate makes its edges triple
    assert!(!r.inconsistent_edges.is_empty());
    assert_eq!(r.self_intersections, None);
    let _ = r.to_string();

    let mut m = shapes::l_block();
    m.tris[0][1] = v(1000);
    let r = check_surface(&m);
    assert_eq!(r.out_of_range.items, vec![(FaceId(0), v(1000))]);
    assert!(r.components.is_empty() && !r.is_valid());
}

#[test]
fn larger_block_uses_several_face_ranges_and_matches_the_serial_order() {
    // 2·24³ = 27,648 prisms, 138,240 cell faces: several ranges of `par_fold_faces`.
    let n = 24;
    let m = shapes::prism_block([n, n, n], [0.0; 3], [1.0; 3]);
    let r = check_volume(&m);
    assert!(r.is_valid(), "{r}");
    // per side n² quads (x, y sides: 2 triangles' worth of prism sides) or 2n² triangles (z)
    assert_eq!(r.num_boundary_faces, 4 * n * n + 2 * 2 * n * n);
    let mut serial: Vec<Vec<CellFace>> = Vec::new();
    crate::volume_topology::visit_faces(&m, |u| serial.push(u.to_vec()));
    let (parts, skipped) =
        crate::volume_topology::par_fold_faces(&m, Vec::new, |a: &mut Vec<Vec<CellFace>>, u| a.push(u.to_vec()));
    assert!(skipped.is_empty());
    assert!(parts.len() > 1, "one range only");
    assert_eq!(parts.concat(), serial);
}

#[test]
fn fused_check_equals_the_separate_check_and_summary() {
    use crate::quality::summarize;
    let mut meshes = vec![hybrid(), shapes::prism_block([6, 5, 4], [0.0; 3], [1.0; 3])];
    // an inverted prism, a repeated vertex, a non-finite point and an out-of-range id
    let mut bad = shapes::prism_block([5, 5, 5], [0.0; 3], [1.0; 3]);
    let top = bad.prisms[3][3];
    bad.points[top.idx()][2] = -0.5;
    bad.prisms[7][1] = bad.prisms[7][0];
    let p = bad.prisms[20][4];
    bad.points[p.idx()][0] = f64::NAN;
    bad.prisms[30][2] = VertexId(1_000_000);
    meshes.push(bad);
    for m in &meshes {
        let (r, q) = check_volume_with_quality(m);
        assert_eq!(r, check_volume(m));
        assert_eq!(q, summarize(m));
    }
    assert!(!check_volume(&meshes[2]).is_valid());
}
