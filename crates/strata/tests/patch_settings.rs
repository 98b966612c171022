//! Per-patch layer settings through `strata::pipeline::mesh`: a two-patch body where one
//! patch takes 10 layers and the other 20 meshes validly, with criterion 4 across their
//! border; `layers = 0` leaves a patch without cells; per-patch first heights are used there.

use strata::domain::OpenDomain;
use strata::mesh::shapes::icosphere;
use strata::mesh::{BoundaryKind, FaceId, Patch, PatchId, SurfaceMesh};
use strata::patches::{PatchRule, PatchStack};
use strata::pipeline::{self, MeshParams, PatchRoles};

/// A unit sphere whose upper half (z > 0 at every vertex of a triangle) is patch `wing`, the
/// rest `fuselage`.
fn two_patch_sphere() -> SurfaceMesh {
    let mut s = icosphere(4);
    s.patches = vec![Patch::new("fuselage", BoundaryKind::Wall), Patch::new("wing", BoundaryKind::Wall)];
    for f in 0..s.tris.len() {
        if s.tri_points(FaceId::from_idx(f)).iter().all(|p| p[2] > 1e-9) {
            s.tri_patch[f] = PatchId::from_idx(1);
        }
    }
    s
}

fn mesh_with(rules: Vec<PatchRule>) -> (SurfaceMesh, pipeline::MeshOutput) {
    let s = two_patch_sphere();
    let prepared = pipeline::prepare_surface("sphere", s, &PatchRoles::default(), OpenDomain::Farfield).unwrap();
    let mut params = MeshParams { patch_rules: rules, ..Default::default() };
    params.layers.first_height = Some(2e-3);
    params.layers.num_layers = 20;
    let out = pipeline::mesh(&prepared, &params).unwrap();
    (prepared.surface, out)
}

fn rule(pattern: &str, layers: Option<u32>, first_height: Option<f64>) -> PatchRule {
    PatchRule { pattern: pattern.into(), stack: PatchStack { layers, first_height } }
}

/// Layers per surface vertex, and the patches around each vertex.
fn per_vertex(s: &SurfaceMesh, out: &pipeline::MeshOutput) -> (Vec<u32>, Vec<[bool; 2]>) {
    let l = &out.layers;
    let mut layers = vec![0; s.points.len()];
    for (n, v) in l.node_vertex.iter().enumerate() {
        layers[v.idx()] = l.node_layers[n];
    }
    let mut on = vec![[false; 2]; s.points.len()];
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        for v in t {
            on[v.idx()][p.idx()] = true;
        }
    }
    (layers, on)
}

#[test]
fn ten_and_twenty_layers_meet_with_criterion_four() {
    let (s, out) = mesh_with(vec![rule("fuse*", Some(10), None), rule("wing", Some(20), None)]);
    assert!(out.check.is_valid(), "{}", out.check.report);
    let (layers, on) = per_vertex(&s, &out);
    for v in 0..s.points.len() {
        match on[v] {
            [true, false] | [true, true] => assert!(layers[v] <= 10, "fuselage vertex {v}: {}", layers[v]),
            _ => {}
        }
    }
    // the wing reaches 20 away from the border, and neighbours differ by at most one layer
    assert_eq!(layers.iter().copied().max(), Some(20));
    let fuselage_full = (0..s.points.len()).filter(|&v| on[v] == [true, false] && layers[v] == 10).count();
    let fuselage = (0..s.points.len()).filter(|&v| on[v] == [true, false]).count();
    assert!(fuselage_full as f64 >= 0.99 * fuselage as f64, "{fuselage_full} of {fuselage} at 10");
    for t in &s.tris {
        for k in 0..3 {
            let (a, b) = (t[k].idx(), t[(k + 1) % 3].idx());
            assert!(layers[a].abs_diff(layers[b]) <= 1, "edge {a}-{b}: {} vs {}", layers[a], layers[b]);
        }
    }
}

#[test]
fn zero_layers_leave_a_patch_without_cells_and_first_heights_are_used() {
    let (s, out) = mesh_with(vec![rule("wing", Some(0), None)]);
    assert!(out.check.is_valid(), "{}", out.check.report);
    let (layers, on) = per_vertex(&s, &out);
    for v in 0..s.points.len() {
        if on[v][1] {
            assert_eq!(layers[v], 0, "wing vertex {v}");
        }
    }
    // no prism, pyramid or tet of the layers stands on a wing triangle: every layer cell's
    // vertices include none of the wing-only vertices
    let wing_only: Vec<bool> = on.iter().map(|o| *o == [false, true]).collect();
    for c in out.mesh.prisms.iter().map(|c| &c[..]).chain(out.mesh.pyramids.iter().map(|c| &c[..])) {
        assert!(c.iter().all(|v| v.idx() >= s.points.len() || !wing_only[v.idx()]), "layer cell on the wing: {c:?}");
    }
    // a thinner first layer on the fuselage: the report's smallest first height is it
    let (_, out) = mesh_with(vec![rule("fuselage", None, Some(5e-4))]);
    assert!(out.check.is_valid());
    assert!((out.layers.stats.min_first_height - 5e-4).abs() < 1e-12, "{}", out.layers.stats.min_first_height);
}

#[test]
fn a_pattern_matching_no_patch_is_refused() {
    let s = two_patch_sphere();
    let prepared = pipeline::prepare_surface("sphere", s, &PatchRoles::default(), OpenDomain::Farfield).unwrap();
    let params = MeshParams { patch_rules: vec![rule("nacelle*", Some(5), None)], ..Default::default() };
    let e = pipeline::mesh(&prepared, &params).unwrap_err().to_string();
    assert!(e.contains("nacelle*") && e.contains("fuselage, wing"), "{e}");
}
