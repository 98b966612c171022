//! Per-patch layer settings through `strata::pipeline::mesh`: a two-patch body and the A319
//! wing-body where one part takes 10 layers and the other 20 mesh validly, with criterion 4
//! across their border; `layers = 0` leaves a patch without cells; per-patch first heights and
//! growth ratios are used there, and graded across the border.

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
    PatchRule { pattern: pattern.into(), stack: PatchStack { layers, first_height, growth: None } }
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

/// The stack height of each wall node's column (sum of its segment lengths), per vertex.
fn stack_heights(s: &SurfaceMesh, out: &pipeline::MeshOutput) -> Vec<f64> {
    let l = &out.layers;
    let mut h = vec![0.0; s.points.len()];
    for (n, v) in l.node_vertex.iter().enumerate() {
        let col = l.columns.row(n);
        let p = |k: usize| out.mesh.points[col[k].idx()];
        let len = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
        h[v.idx()] = (1..col.len()).map(|k| len(p(k - 1), p(k))).sum();
    }
    h
}

/// Growth 1.3 on the wing against the global 1.1 on the fuselage, 10 layers of h0 2e-3 on the
/// unit sphere: the geometric stacks are 2e-3 (1.3^10 − 1)/0.3 = 0.0852 and
/// 2e-3 (1.1^10 − 1)/0.1 = 0.0319. Away from the border each patch's median stack is its own
/// (the convex sphere lengthens nothing: α = 1); across the border the stacks ramp without a
/// jump: along every wall edge the top-layer heights differ by at most the grade allowed to
/// the growth and the first height together (1.2² with some room for the smoothing).
#[test]
fn growth_per_patch_is_used_and_graded_across_the_border() {
    let mut params = MeshParams {
        patch_rules: vec![PatchRule {
            pattern: "wing".into(),
            stack: PatchStack { growth: Some(1.3), ..Default::default() },
        }],
        ..Default::default()
    };
    let s = two_patch_sphere();
    let prepared = pipeline::prepare_surface("sphere", s, &PatchRoles::default(), OpenDomain::Farfield).unwrap();
    params.layers.first_height = Some(2e-3);
    params.layers.num_layers = 10;
    params.layers.growth = 1.1;
    let out = pipeline::mesh(&prepared, &params).unwrap();
    let s = prepared.surface;
    assert!(out.check.is_valid(), "{}", out.check.report);
    assert_eq!(out.layers.stats.full_layer_fraction, 1.0);
    let (_, on) = per_vertex(&s, &out);
    let h = stack_heights(&s, &out);
    let median = |want: [bool; 2], lo: f64, hi: f64| {
        // vertices of one patch, well away from the border (|z| > 0.5 on the unit sphere)
        let mut v: Vec<f64> =
            (0..s.points.len()).filter(|&v| on[v] == want && s.points[v][2].abs() > 0.5).map(|v| h[v]).collect();
        v.sort_by(f64::total_cmp);
        let m = v[v.len() / 2];
        assert!(m > lo && m < hi, "{want:?}: median stack {m}");
    };
    median([false, true], 0.080, 0.090);
    median([true, false], 0.030, 0.034);
    let top = |v: usize| {
        let col = out.layers.columns.row(out.layers.node_vertex.iter().position(|x| x.idx() == v).unwrap());
        let (a, b) = (out.mesh.points[col[col.len() - 2].idx()], out.mesh.points[col[col.len() - 1].idx()]);
        (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
    };
    let mut worst: f64 = 1.0;
    for t in &s.tris {
        for k in 0..3 {
            let (a, b) = (t[k].idx(), t[(k + 1) % 3].idx());
            let (ta, tb) = (top(a), top(b));
            worst = worst.max(ta.max(tb) / ta.min(tb));
        }
    }
    assert!(worst < 1.2 * 1.2 * 1.1, "top layers of neighbours differ by {worst}");
}

/// The A319 wing-body-tail (../shared/geometry, patches `fuselage_faceN`, `wing_faceN`,
/// `htail_faceN`, `vtail_faceN`) with 10 layers on the fuselage and 20 elsewhere, h0 0.004 mm
/// (its README's RANS first height): a valid hybrid mesh; no fuselage vertex above 10 layers;
/// criterion 4 on every wall edge, the wing–body junction included; and at least 99 % of the
/// other vertices that criterion 4 lets reach 20 (10 or more edges from the fuselage) at 20.
/// Runs with `STRATA_LONG_TESTS=1` (about 25 s in release).
#[test]
fn wing_body_with_ten_layers_on_the_fuselage_and_twenty_on_the_wing() {
    if std::env::var("STRATA_LONG_TESTS").map_or(true, |v| v != "1") {
        eprintln!("SKIPPED: set STRATA_LONG_TESTS=1 for the A319 wing-body case");
        return;
    }
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/geometry/a319_wing_body_tail/a319_coarse.msh");
    if !path.exists() {
        eprintln!("SKIPPED: {} not found", path.display());
        return;
    }
    let s = strata::io::read_surface(&path).unwrap();
    let prepared = pipeline::prepare_surface("a319_coarse", s, &PatchRoles::default(), OpenDomain::Farfield).unwrap();
    let mut params = MeshParams { patch_rules: vec![rule("fuselage_*", Some(10), None)], ..Default::default() };
    params.layers.first_height = Some(0.004);
    params.layers.num_layers = 20;
    let out = pipeline::mesh(&prepared, &params).unwrap();
    let s = &prepared.surface;
    assert!(out.check.is_valid(), "{}", out.check.report);
    let l = &out.layers;
    let mut layers = vec![u32::MAX; s.points.len()];
    for (n, v) in l.node_vertex.iter().enumerate() {
        layers[v.idx()] = l.node_layers[n];
    }
    // per vertex: on a fuselage patch, on another patch
    let mut on = vec![[false; 2]; s.points.len()];
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        let k = usize::from(!s.patches[p.idx()].name.starts_with("fuselage_"));
        for v in t {
            on[v.idx()][k] = true;
        }
    }
    // edges from the nearest fuselage vertex (breadth-first over the wall edges)
    let mut nbrs = vec![Vec::new(); s.points.len()];
    for t in &s.tris {
        for k in 0..3 {
            nbrs[t[k].idx()].push(t[(k + 1) % 3].idx());
            nbrs[t[(k + 1) % 3].idx()].push(t[k].idx());
        }
    }
    let mut ring = vec![u32::MAX; s.points.len()];
    let mut queue: std::collections::VecDeque<usize> = (0..s.points.len()).filter(|&v| on[v][0]).collect();
    for &v in &queue {
        ring[v] = 0;
    }
    while let Some(v) = queue.pop_front() {
        for &w in &nbrs[v] {
            if ring[w] == u32::MAX {
                ring[w] = ring[v] + 1;
                queue.push_back(w);
            }
        }
    }
    let (mut wing, mut wing_full) = (0, 0);
    for v in 0..s.points.len() {
        if on[v][0] {
            assert!(layers[v] <= 10, "fuselage vertex {v} {:?}: {} layers", s.points[v], layers[v]);
        } else if on[v][1] && ring[v] >= 10 {
            wing += 1;
            wing_full += usize::from(layers[v] == 20);
        }
    }
    assert!(wing_full as f64 >= 0.99 * wing as f64, "{wing_full} of {wing} wing and tail vertices at 20");
    for t in &s.tris {
        for k in 0..3 {
            let (a, b) = (t[k].idx(), t[(k + 1) % 3].idx());
            assert!(layers[a].abs_diff(layers[b]) <= 1, "edge {a}-{b}: {} vs {}", layers[a], layers[b]);
        }
    }
    eprintln!("wing and tail vertices at 20: {wing_full} of {wing}; cells {:?}", out.mesh.num_cells());
}
