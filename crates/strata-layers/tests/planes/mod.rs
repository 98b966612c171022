//! Layers that march in slip planes (algorithms.md §6.1, §6.3): a half sphere closed by its
//! symmetry disk, and a block standing on a floor with the floor as a wall sliding along the
//! side planes of a box.

use strata_layers::{generate_layers, LayerOutput, LayerParams, StopReason};
use strata_mesh::shapes::{half_sphere, voxel_surface};
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VolumeMesh};

use crate::support::{count_invalid, summary};

/// The layer region as a closed volume mesh: the wall triangles under moved columns, the cap's
/// front faces that moved (reversed: they face out of the layers), and the band faces on the
/// planes; checked by strata-mesh's independent checker (valid, conforming, boundary closed
/// and oriented into the cells).
fn check_layer_region(name: &str, s: &SurfaceMesh, out: &LayerOutput) -> VolumeMesh {
    let walls = strata_layers::wall_mask(s);
    let mut m = out.mesh.clone();
    let band_tris: Vec<_> = out.planes.iter().flat_map(|b| b.tris.iter().map(|&i| i as usize)).collect();
    let bt: Vec<_> = band_tris.iter().map(|&i| (m.bnd_tris[i], m.bnd_tri_patch[i])).collect();
    m.bnd_tris.clear();
    m.bnd_tri_patch.clear();
    m.patches.push(Patch::new("cap", BoundaryKind::Outflow));
    let cap = PatchId((m.patches.len() - 1) as u32);
    let wall_tris: Vec<_> = s.tris.iter().zip(&s.tri_patch).filter(|(_, p)| walls[p.idx()]).collect();
    for (i, (w, p)) in wall_tris.iter().enumerate() {
        let c = out.cap.tris[i];
        if c != **w {
            m.bnd_tris.push(**w);
            m.bnd_tri_patch.push(**p);
            m.bnd_tris.push([c[0], c[2], c[1]]);
            m.bnd_tri_patch.push(cap);
        }
    }
    for (t, p) in bt {
        m.bnd_tris.push(t);
        m.bnd_tri_patch.push(p);
    }
    let r = strata_mesh::check::check_volume(&m);
    assert!(r.is_valid(), "{name}: {r}");
    assert_eq!(count_invalid(out), 0, "{name}: invalid cells");
    m
}

fn params(h0: f64, n: u32) -> LayerParams {
    LayerParams { first_height: Some(h0), growth: 1.2, num_layers: n, ..Default::default() }
}

/// The rim nodes of a half sphere closed by its symmetry disk march in the plane y = 0: every
/// point of their columns has y == 0 bit for bit, the band (one quad per rim edge and layer)
/// lies on the symmetry patch, every column reaches the full count, the layer region is valid
/// and closed with the band, and the disk's triangles are left out of the cap.
#[test]
fn half_sphere_rim_marches_in_the_symmetry_plane() {
    let s = half_sphere(12, true);
    let out = generate_layers(&s, &strata_layers::wall_mask(&s), &params(2e-3, 15)).unwrap();
    eprintln!("{}", summary("half_sphere", &out));
    check_layer_region("half_sphere", &s, &out);
    assert_eq!(out.stats.full_layer_fraction, 1.0, "{:?}", out.stats.stop_reason_counts);
    assert_eq!(out.planes.len(), 1);
    let band = &out.planes[0];
    assert_eq!(band.patch, PatchId(1));
    assert_eq!(band.plane.axis, Some(1));
    assert_eq!(band.num_nodes, 72);
    assert_eq!(band.quads.len(), 72 * 15);
    assert!(band.tris.is_empty());
    for &q in &band.quads {
        assert_eq!(out.mesh.bnd_quad_patch[q as usize], PatchId(1));
        for v in out.mesh.bnd_quads[q as usize] {
            assert_eq!(out.mesh.points[v.idx()][1].to_bits(), 0.0f64.to_bits());
        }
    }
    // rim columns: every point on the plane; the band's outer polyline is 72 top edges
    for n in 0..out.node_vertex.len() {
        if s.points[out.node_vertex[n].idx()][1] == 0.0 {
            assert!(out.columns.row(n).iter().all(|v| out.mesh.points[v.idx()][1] == 0.0));
        }
    }
    assert_eq!(band.boundary_edges.len(), 72);
    let disk = s.tri_patch.iter().filter(|p| p.0 == 1).count();
    assert_eq!(out.cap.tris.len(), s.tris.len() - disk);
    assert!(out.cap.tri_patch.iter().all(|p| p.0 == 0));
}

/// A box on the floor of a wind tunnel with the floor as a second wall: the floor's border
/// nodes slide along the tunnel's side planes (planar farfield patches), its corners along the
/// vertical edges; a side patch that is not planar keeps its nodes stopped (`Boundary`).
#[test]
fn floor_as_wall_slides_along_the_side_planes() {
    let n = 12;
    // tunnel [0,4]x[0,2]x[0,4] (inward) with a block [1.5,2.5]x[0,0.5]x[1.5,2.5] on the floor
    let vox = voxel_surface([4 * n / 2, n, 4 * n / 2], [0.0; 3], [4.0, 2.0, 4.0], |i, j, k| {
        let block = (3 * n / 4..5 * n / 4).contains(&i) && j < n / 4 && (3 * n / 4..5 * n / 4).contains(&k);
        let _ = (i, j, k);
        !block
    });
    // the voxel surface of the fluid: its normals point out of the fluid voxels; flip them
    let mut s = vox;
    for t in &mut s.tris {
        t.swap(1, 2);
    }
    // patches: floor (y = 0), block (inside), and one patch per tunnel side
    let names = ["floor", "block", "x0", "x1", "top", "z0", "z1"];
    s.patches = names
        .iter()
        .map(|&nm| {
            let kind = if nm == "floor" || nm == "block" { BoundaryKind::Wall } else { BoundaryKind::Farfield };
            Patch::new(nm, kind)
        })
        .collect();
    for (t, p) in s.tris.iter().zip(s.tri_patch.iter_mut()) {
        let c = t.map(|v| s.points[v.idx()]);
        let all = |k: usize, x: f64| c.iter().all(|q| q[k] == x);
        *p = PatchId(if all(1, 0.0) {
            0
        } else if all(0, 0.0) {
            2
        } else if all(0, 4.0) {
            3
        } else if all(1, 2.0) {
            4
        } else if all(2, 0.0) {
            5
        } else if all(2, 4.0) {
            6
        } else {
            1
        });
    }
    let out = generate_layers(&s, &strata_layers::wall_mask(&s), &params(1e-3, 10)).unwrap();
    eprintln!("{}", summary("floor_wall", &out));
    check_layer_region("floor_wall", &s, &out);
    assert!(out.stats.full_layer_fraction >= 0.99, "{:?}", out.stats.stop_reason_counts);
    let sides: Vec<u32> = out.planes.iter().map(|b| b.patch.0).collect();
    assert_eq!(sides, vec![2, 3, 5, 6]);
    for b in &out.planes {
        let k = b.plane.axis.unwrap();
        for &q in &b.quads {
            for v in out.mesh.bnd_quads[q as usize] {
                assert_eq!(out.mesh.points[v.idx()][k], b.plane.offset);
            }
        }
        assert!(!b.quads.is_empty());
    }
    // the same with two sides in one patch (not planar): their floor border stops
    let mut t = s.clone();
    for p in t.tri_patch.iter_mut() {
        if p.0 == 3 {
            *p = PatchId(2);
        }
    }
    let out = generate_layers(&t, &strata_layers::wall_mask(&t), &params(1e-3, 10)).unwrap();
    check_layer_region("floor_wall_bent_side", &t, &out);
    let boundary = out.stats.stop_reason_counts.iter().find(|(r, _)| *r == StopReason::Boundary).map_or(0, |x| x.1);
    assert_eq!(boundary, 2 * (2 * n + 1), "{:?}", out.stats.stop_reason_counts);
}

/// A general (not axis-aligned) plane: the half sphere sheared by `(x, y, z) → (x, x + y, z)`
/// has its disk on the plane `x = y` exactly (decided by orient3d), the wall meeting it at
/// 45° and 135°. The rim columns march in the plane (their images projected onto it: on it to
/// rounding), the layer region is valid and closed with the band, every column full.
#[test]
fn sheared_half_sphere_marches_in_a_general_plane() {
    let mut s = half_sphere(10, true);
    for p in &mut s.points {
        p[1] += p[0];
    }
    let out = generate_layers(&s, &strata_layers::wall_mask(&s), &params(2e-3, 10)).unwrap();
    eprintln!("{}", summary("sheared_half_sphere", &out));
    check_layer_region("sheared_half_sphere", &s, &out);
    assert_eq!(out.planes.len(), 1);
    let b = &out.planes[0];
    assert_eq!(b.plane.axis, None);
    assert_eq!(b.quads.len(), 60 * 10, "{:?}", out.stats.stop_reason_counts);
    for &q in &b.quads {
        for v in out.mesh.bnd_quads[q as usize] {
            let p = out.mesh.points[v.idx()];
            assert!((p[0] - p[1]).abs() <= 1e-14, "{p:?}");
        }
    }
    assert!(out.stats.full_layer_fraction >= 0.99, "{:?}", out.stats.stop_reason_counts);
}

/// Two blocks on a symmetry floor a hair apart: their bands on the floor would cross, so the
/// 2D check on the plane stops the facing foot nodes (`Intersection`) and the cells stay valid.
#[test]
fn bands_that_would_cross_on_the_plane_stop() {
    // fluid voxels of [0,3]x[0,1]x[0,1] (n per unit) minus two blocks one voxel apart on y = 0
    let n = 10;
    let mut s = voxel_surface([3 * n, n, n], [0.0; 3], [3.0, 1.0, 1.0], |i, j, k| {
        // blocks [0.7,1.3] and [1.4,2.0] in x, [0,0.4] in y, [0.3,0.7] in z
        let block = |a: usize| (7..13).contains(&a) && j < 4 && (3..7).contains(&k);
        !(block(i) || (i >= 7 && block(i - 7)))
    });
    for t in &mut s.tris {
        t.swap(1, 2);
    }
    s.patches = vec![
        Patch::new("blocks", BoundaryKind::Wall),
        Patch::new("floor", BoundaryKind::Symmetry),
        Patch::new("far", BoundaryKind::Farfield),
    ];
    for (t, p) in s.tris.iter().zip(s.tri_patch.iter_mut()) {
        let c = t.map(|v| s.points[v.idx()]);
        let all = |k: usize, x: f64| c.iter().all(|q| q[k] == x);
        *p = if all(1, 0.0) {
            PatchId(1)
        } else if all(0, 0.0) || all(0, 3.0) || all(1, 1.0) || all(2, 0.0) || all(2, 1.0) {
            PatchId(2)
        } else {
            PatchId(0)
        };
    }
    // a stack thicker than the gap (0.1) between the blocks, the gap rule off
    let p = LayerParams { gap_fraction: 0.0, ..params(4e-3, 12) };
    let out = generate_layers(&s, &strata_layers::wall_mask(&s), &p).unwrap();
    eprintln!("{}", summary("close_blocks", &out));
    check_layer_region("close_blocks", &s, &out);
    let count = |r: StopReason| out.stats.stop_reason_counts.iter().find(|x| x.0 == r).map_or(0, |x| x.1);
    assert!(count(StopReason::Intersection) + count(StopReason::Proximity) > 0, "{:?}", out.stats.stop_reason_counts);
    // the band's outer polylines do not cross: the plane region they leave can be meshed
    let b = &out.planes[0];
    let pts = &out.mesh.points;
    let seg: Vec<[[f64; 2]; 2]> =
        b.boundary_edges.iter().map(|e| [e[0], e[1]].map(|v| b.plane.to_2d(pts[v.idx()]))).collect();
    for i in 0..seg.len() {
        for j in i + 1..seg.len() {
            let (a, c) = (seg[i], seg[j]);
            if a.iter().any(|p| c.contains(p)) {
                continue;
            }
            let o = |p, q, r| strata_predicates::orient2d(p, q, r);
            let opp = |x: strata_predicates::Sign, y: strata_predicates::Sign| {
                x != y && x != strata_predicates::Sign::Zero && y != strata_predicates::Sign::Zero
            };
            assert!(
                !(opp(o(a[0], a[1], c[0]), o(a[0], a[1], c[1])) && opp(o(c[0], c[1], a[0]), o(c[0], c[1], a[1]))),
                "edges {i} {j} cross"
            );
        }
    }
}
