//! Integration tests of strata-layers on generated and shared geometries.

mod needles;
mod planes;
mod squeeze;
mod support;

use strata_layers::StopReason;
use strata_layers::{generate_layers, LayerError, LayerParams};
use strata_mesh::shapes::{box_surface, voxel_surface};
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh};
use support::*;

fn run(name: &str, s: &SurfaceMesh, params: &LayerParams) -> strata_layers::LayerOutput {
    let walls = strata_layers::wall_mask(s);
    let out = generate_layers(s, &walls, params).unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!("{}", summary(name, &out));
    assert_eq!(count_invalid(&out), 0, "{name}: invalid cells");
    check_conformity(&out, s).unwrap_or_else(|e| panic!("{name}: {e}"));
    check_cap_closed(&out.cap).unwrap_or_else(|e| panic!("{name}: {e}"));
    check_layer_jumps(&out, s).unwrap_or_else(|e| panic!("{name}: {e}"));
    check_cascade_minimal(&out, s).unwrap_or_else(|e| panic!("{name}: {e}"));
    // Independent checker of strata-mesh on the layer region with its whole boundary listed:
    // the wall triangles under moved columns plus the cap's front faces that moved.
    let mut m = out.mesh.clone();
    m.bnd_tris.clear();
    m.bnd_tri_patch.clear();
    let wall_tris: Vec<_> =
        s.tris.iter().zip(&s.tri_patch).filter(|(_, p)| s.patches[p.idx()].kind == BoundaryKind::Wall).collect();
    m.patches.push(Patch::new("cap", BoundaryKind::Farfield));
    let cap_patch = PatchId((m.patches.len() - 1) as u32);
    for (i, (w, p)) in wall_tris.iter().enumerate() {
        let c = out.cap.tris[i];
        if c != **w {
            m.bnd_tris.push(**w);
            m.bnd_tri_patch.push(**p);
            m.bnd_tris.push([c[0], c[2], c[1]]); // the cap faces out of the layer region
            m.bnd_tri_patch.push(cap_patch);
        }
    }
    // the fan faces follow the wall triangles' front faces in the cap
    let nw = wall_tris.len();
    for c in &out.cap.tris[nw..nw + out.num_fan_faces] {
        m.bnd_tris.push([c[0], c[2], c[1]]);
        m.bnd_tri_patch.push(cap_patch);
    }
    let r = strata_mesh::check::check_volume(&m);
    assert_eq!(r.inverted_cells.total, 0, "{name}: mesh check inverted");
    assert_eq!(r.degenerate_cells.total, 0, "{name}: mesh check degenerate");
    assert_eq!(r.duplicate_cells.total, 0, "{name}: mesh check duplicates");
    assert_eq!(r.overused_faces.total, 0, "{name}: mesh check overused faces");
    assert_eq!(r.misoriented_interior_faces.total, 0, "{name}: mesh check misoriented");
    assert_eq!(r.nonconforming_faces.total, 0, "{name}: mesh check nonconforming");
    assert_eq!(r.uncovered_boundary_faces.total, 0, "{name}: mesh check uncovered boundary");
    assert_eq!(r.stray_boundary_faces.total, 0, "{name}: mesh check stray boundary");
    assert_eq!(r.misoriented_boundary_faces.total, 0, "{name}: mesh check misoriented boundary");
    for n in 0..out.node_layers.len() {
        let col = out.columns.row(n);
        assert_eq!(col.len() as u32, out.node_layers[n] + 1);
        assert_eq!(col[0], out.node_vertex[n]);
    }
    let (compact, map) = out.compact_cap();
    assert_eq!(compact.tris.len(), out.cap.tris.len());
    for (a, b) in compact.tris.iter().zip(&out.cap.tris) {
        for k in 0..3 {
            assert_eq!(map[a[k].idx()], b[k]);
            assert_eq!(compact.points[a[k].idx()], out.mesh.points[b[k].idx()]);
        }
    }
    let si = strata_spatial::self_intersections(&out.cap);
    assert!(si.is_empty(), "{name}: cap self-intersects: {:?}", &si[..si.len().min(5)]);
    out
}

fn long_tests() -> bool {
    std::env::var("STRATA_LONG_TESTS").is_ok_and(|v| v == "1")
}

fn body_params(size: f64) -> LayerParams {
    LayerParams { first_height: Some(1e-3 * size), growth: 1.2, num_layers: 20, ..Default::default() }
}

/// `[0,2]×[0,1]×[0,1] ∪ [0,1]×[0,1]×[1,2]`, `n` cells per unit length.
fn l_block(n: usize) -> SurfaceMesh {
    voxel_surface([2 * n, n, 2 * n], [0.0; 3], [2.0, 1.0, 2.0], move |i, _, k| !(i >= n && k >= n))
}

#[test]
fn unit_cube() {
    let s = box_surface([0.0; 3], [1.0; 3], 24);
    let out = run("unit_cube", &s, &body_params(1.0));
    assert!(out.stats.full_layer_fraction >= 0.95, "{}", out.stats.full_layer_fraction);
}

#[test]
fn l_block_concave_edge() {
    let s = l_block(16);
    let out = run("l_block", &s, &body_params(2.0));
    assert!(out.stats.full_layer_fraction >= 0.95, "{}", out.stats.full_layer_fraction);
}

#[test]
fn refuses_absurd_parameters() {
    let s = box_surface([0.0; 3], [1.0; 3], 2);
    for p in [
        LayerParams { first_height: Some(0.0), ..Default::default() },
        LayerParams { growth: 0.5, ..Default::default() },
        LayerParams { num_layers: 0, ..Default::default() },
        LayerParams { first_height: Some(f64::NAN), ..Default::default() },
    ] {
        assert!(matches!(generate_layers(&s, &[true], &p), Err(LayerError::InvalidParameter { .. })));
    }
    assert!(matches!(generate_layers(&s, &[], &LayerParams::default()), Err(LayerError::WallMaskLength { .. })));
    let out = generate_layers(&s, &[true], &LayerParams { num_layers: 3, ..Default::default() }).unwrap();
    assert!(out.params_used.first_height_derived);
    assert!((out.params_used.first_height - 1e-3).abs() < 1e-15); // 1e-3 × size wins
                                                                  // fine spacing: the spacing rule wins (S25 = 0.01 on this box, 1.2^19 = 31.9)
    let f = box_surface([0.0; 3], [1.0; 3], 100);
    let p = LayerParams::default().resolve(&f, &[true]).unwrap();
    assert!((p.first_height - 0.01 / 1.2f64.powi(19)).abs() < 1e-12, "{}", p.first_height);
}

#[test]
fn shared_sphere() {
    let Some(p) = shared("analytic/sphere.stl") else { return };
    let s = read_stl(&p);
    // README quick test: h0 = 1e-3 (R = 1), 20 layers: every column reaches 20 layers.
    let out = run("sphere", &s, &body_params(1.0));
    assert_eq!(out.stats.full_layer_fraction, 1.0);
    // h0 = 1e-3 × diameter: the last layers reach the isotropic transition (stop, not fail).
    let out = run("sphere_2e-3", &s, &body_params(2.0));
    assert!(out.stats.full_layer_fraction > 0.4);
}

#[test]
fn shared_cube_sharp() {
    let Some(p) = shared("analytic/cube_sharp.stl") else { return };
    let s = read_stl(&p);
    let out = run("cube_sharp", &s, &body_params(1.0));
    assert!(out.stats.full_layer_fraction >= 0.95, "{}", out.stats.full_layer_fraction);
}

#[test]
fn shared_naca_wing() {
    let Some(p) = shared("analytic/naca0012_wing_blunt.stl") else { return };
    let s = read_stl(&p);
    // README quick test (h0 = 1e-4, 25 layers): the sharp trailing edge (about 16°) still
    // admits a single visible direction; its prisms are oblique but valid.
    let out = run("naca0012", &s, &LayerParams { first_height: Some(1e-4), num_layers: 25, ..Default::default() });
    assert!(out.stats.full_layer_fraction > 0.95, "{}", out.stats.full_layer_fraction);
}

/// The fine convex leading edge (spacing 0.007 against late layer heights of 0.03) without the
/// transition rule: the faces of a node's own fan sit about one front spacing from its new
/// point and move alongside it; they are no approaching front, and no LE node stops with
/// `Proximity` (1450 nodes lost layers there, 600 of them by proximity, before).
#[test]
fn shared_naca_leading_edge_no_false_proximity() {
    let Some(p) = shared("analytic/naca0012_wing_blunt.stl") else { return };
    let s = read_stl(&p);
    let params =
        LayerParams { first_height: Some(1e-3), num_layers: 20, transition_ratio: f64::INFINITY, ..Default::default() };
    let out = run("naca0012_le", &s, &params);
    assert!(out.stats.full_layer_fraction >= 0.95, "{}", out.stats.full_layer_fraction);
    let le_proximity = (0..out.node_stop.len())
        .filter(|&n| out.node_stop[n] == StopReason::Proximity && out.mesh.points[out.node_vertex[n].idx()][0] < 0.1)
        .count();
    assert_eq!(le_proximity, 0);
}

#[test]
fn shared_two_spheres_gap() {
    let Some(p) = shared("analytic/two_spheres_gap.stl") else { return };
    let s = read_stl(&p);
    // the cap check in `run` (exact, both bodies in one surface) proves that the two layer
    // regions do not reach into each other
    let out = run("two_spheres", &s, &body_params(2.0));
    assert!(out.stats.min_layers >= 5, "{}", out.stats.min_layers);
    // the gap rule's clearance (one top layer per side inside ε1·d_G) keeps the facing stacks
    // apart at the default ε1 = 0.5: 45 % full layers without it, 95 % with it
    assert!(out.stats.gap_limited_nodes > 0);
    assert!(out.stats.full_layer_fraction > 0.9, "{}", out.stats.full_layer_fraction);
}

#[test]
fn long_cases() {
    if !long_tests() {
        return;
    }
    for (rel, h0, n) in [
        ("hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl", 1e-3, 15),
        ("onera_m6/onera_m6_full_coarse.stl", 0.05, 20),
        ("a319_wing_body_tail/a319_coarse.stl", 0.5, 20),
    ] {
        let Some(p) = shared(rel) else { continue };
        let s = read_stl(&p);
        run(rel, &s, &LayerParams { first_height: Some(h0), num_layers: n, ..Default::default() });
    }
}

fn count(out: &strata_layers::LayerOutput, r: StopReason) -> usize {
    out.node_stop.iter().filter(|&&x| x == r).count()
}

/// Isotropic transition with the stop of the paper (`transition_stops`): with h0 large
/// against the spacing, columns stop with `Transition`, pyramids/tets close them, and
/// criterion 4 keeps neighbours within one layer (checked in run).
#[test]
fn transition_and_criterion_four() {
    let s = box_surface([0.0; 3], [1.0; 3], 8); // spacing 0.125
    let mut params = LayerParams { first_height: Some(0.02), num_layers: 20, ..Default::default() };
    params.tuning.transition_stops = true;
    let out = run("transition", &s, &params);
    assert!(count(&out, StopReason::Transition) > 0);
    assert!(out.stats.full_layer_fraction < 0.5);
    // no transition at the default ratio with a tiny h0
    let out = run("no_transition", &s, &LayerParams { first_height: Some(1e-4), num_layers: 10, ..Default::default() });
    assert_eq!(out.stats.full_layer_fraction, 1.0);
}

/// The default growth cap at the isotropic transition, on a box of spacing 0.125 with
/// `transition_ratio` 0.25 (the cap starts at 0.031) and h0 = 0.02, 10 layers (geometric
/// stack h0 (μ^10 − 1)/(μ − 1) = 0.52, last layer 0.103): where the stop of the paper stops
/// columns, every column keeps its 10 layers, no layer is thicker than the geometric one, and
/// the cap holds the last layers well below it.
#[test]
fn transition_caps_growth() {
    let s = box_surface([0.0; 3], [1.0; 3], 8);
    let mut params =
        LayerParams { first_height: Some(0.02), num_layers: 10, transition_ratio: 0.25, ..Default::default() };
    params.tuning.transition_stops = true;
    let stopped = run("transition_stop", &s, &params);
    assert!(count(&stopped, StopReason::Transition) > 0);
    params.tuning.transition_stops = false;
    let out = run("transition_cap", &s, &params);
    assert_eq!(count(&out, StopReason::Transition), 0);
    assert_eq!(out.stats.full_layer_fraction, 1.0);
    // per column: its stack height and its last layer's thickness, sorted
    let (mut stacks, mut lasts) = (Vec::new(), Vec::new());
    for n in 0..out.node_layers.len() {
        let col = out.columns.row(n);
        let p = |k: usize| out.mesh.points[col[k].idx()];
        let len =
            |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        stacks.push((1..col.len()).map(|k| len(p(k - 1), p(k))).sum::<f64>());
        lasts.push(len(p(col.len() - 2), p(col.len() - 1)));
    }
    stacks.sort_by(f64::total_cmp);
    lasts.sort_by(f64::total_cmp);
    let (median_stack, median_last) = (stacks[stacks.len() / 2], lasts[lasts.len() / 2]);
    let (max_stack, max_last) = (stacks[stacks.len() - 1], lasts[lasts.len() - 1]);
    eprintln!("stack median {median_stack} max {max_stack}; last layer median {median_last} max {max_last}");
    // (α up to 2 lengthens concave columns; the box has none)
    assert!(max_stack <= 0.52 && max_last <= 0.104, "stack {max_stack}, last layer {max_last}");
    assert!(median_stack < 0.4 && median_last < 0.06, "stack {median_stack}, last layer {median_last}");
}

/// A wall next to a non-planar farfield patch: the border nodes stop (`Boundary`), the
/// farfield triangles go into the cap unchanged, and the layer region closes with
/// pyramids/tets. (Along a planar one the layers slide, see `planes`.)
#[test]
fn wall_with_non_wall_patch() {
    let mut s = box_surface([0.0; 3], [1.0; 3], 6);
    s.patches.push(Patch::new("far", BoundaryKind::Farfield));
    for (t, p) in s.tris.iter().zip(s.tri_patch.iter_mut()) {
        let z = t.iter().map(|v| s.points[v.idx()][2]).fold(f64::INFINITY, f64::min);
        let x = t.iter().map(|v| s.points[v.idx()][0]).fold(f64::INFINITY, f64::min);
        if z > 0.999 || (x > 0.999 && z > 0.8) {
            *p = PatchId(1); // top side and the top row of the side x = 1: not planar
        }
    }
    let out = run("mixed", &s, &LayerParams { first_height: Some(1e-3), num_layers: 5, ..Default::default() });
    assert!(count(&out, StopReason::Boundary) > 0);
    assert!(out.stats.num_pyramids + out.stats.num_tets > 0);
    let far = s.tri_patch.iter().filter(|p| p.0 == 1).count();
    assert_eq!(out.cap.tri_patch.iter().filter(|p| p.0 == 1).count(), far);
}

/// Two cubes 0.02 apart: the gap rule keeps the stacks apart with more layers than marching
/// blindly into the intersection checks.
#[test]
fn gap_rule_two_boxes() {
    let mut s = box_surface([0.0; 3], [1.0; 3], 10);
    s.append(&box_surface([1.02, 0.0, 0.0], [2.02, 1.0, 1.0], 10));
    let with = run("gap", &s, &LayerParams { first_height: Some(1e-3), num_layers: 20, ..Default::default() });
    let without = run(
        "no_gap",
        &s,
        &LayerParams { first_height: Some(1e-3), num_layers: 20, gap_fraction: 0.0, ..Default::default() },
    );
    assert!(
        with.stats.mean_layers > without.stats.mean_layers,
        "{} vs {}",
        with.stats.mean_layers,
        without.stats.mean_layers
    );
    assert!(with.stats.gap_limited_nodes > 0 && without.stats.gap_limited_nodes == 0);
    assert!(with.stats.min_first_height < 1e-3 && with.stats.min_first_height > 0.0);
    assert!(count(&without, StopReason::Intersection) + count(&without, StopReason::Proximity) > 0);
}

/// Same input, same output, bit for bit.
#[test]
fn deterministic() {
    let s = l_block(6);
    let p = body_params(2.0);
    let a = generate_layers(&s, &[true], &p).unwrap();
    let b = generate_layers(&s, &[true], &p).unwrap();
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.cap, b.cap);
    assert_eq!(a.node_stop, b.node_stop);
}

/// An open wall edge is refused with a typed error.
#[test]
fn open_wall_is_refused() {
    let mut s = box_surface([0.0; 3], [1.0; 3], 2);
    s.tris.pop();
    s.tri_patch.pop();
    assert!(matches!(
        generate_layers(&s, &[true], &LayerParams::default()),
        Err(LayerError::NonManifoldWallEdge { .. })
    ));
}

/// A closed wedge with a 1° knife edge: the edge nodes have no direction visible from both
/// faces with the 2° margin and stop with `NoVisibleDirection`; the rest still marches, and
/// everything stays valid.
#[test]
fn knife_edge_stops_without_visible_direction() {
    let t = 0.5f64.to_radians().tan();
    let pts = vec![
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0], // sharp edge A, B
        [1.0, 0.0, t],
        [1.0, 1.0, t], // top C, D
        [1.0, 0.0, -t],
        [1.0, 1.0, -t], // bottom E, F
    ];
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 2, 3],
        [0, 3, 1], // top
        [0, 1, 5],
        [0, 5, 4], // bottom
        [2, 4, 5],
        [2, 5, 3], // back
        [0, 4, 2], // y = 0
        [1, 3, 5], // y = 1
    ];
    // orient outward: positive signed volume
    let vol: f64 = tris
        .iter()
        .map(|t| {
            strata_mesh::geom::tet_volume([0.5, 0.5, 0.0], pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize])
        })
        .sum();
    if vol < 0.0 {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    let s = strata_mesh::shapes::from_indexed(pts, &tris);
    let out = run("knife", &s, &LayerParams { first_height: Some(1e-3), num_layers: 3, ..Default::default() });
    assert!(count(&out, StopReason::NoVisibleDirection) >= 2, "{:?}", out.node_stop);
}

fn fans_on(mut p: LayerParams) -> LayerParams {
    p.tuning.fans = true;
    p
}

/// Fans on the sharp cube at the README's quick-test and RANS settings: every edge vertex and
/// every corner is fanned, and every wall node (fan columns included) reaches the full layer
/// count.
#[test]
fn shared_cube_sharp_fans() {
    let Some(p) = shared("analytic/cube_sharp.stl") else { return };
    let s = read_stl(&p);
    for (h0, n) in [(1e-3, 20), (1e-5, 30)] {
        let params = fans_on(LayerParams { first_height: Some(h0), growth: 1.2, num_layers: n, ..Default::default() });
        let out = run("cube_sharp_fans", &s, &params);
        let f = &out.stats.fans;
        eprintln!("cube h0 {h0}: {f:?}");
        assert!(out.stats.full_layer_fraction >= 0.99, "{}", out.stats.full_layer_fraction);
        assert!(f.fan_vertices > 0 && f.fan_vertices - f.fan_corners == f.ridge_layers.0, "{f:?}");
        assert_eq!((f.corner_layers.0, f.fan_corners), (8, 8));
        assert!(f.ridge_layers.1 + 1 >= n && f.ridge_layers.2 >= 0.99 * n as f64, "{f:?}");
        assert_eq!(f.corner_layers.1, n, "{f:?}");
    }
}

/// Fans along the sharp trailing edge of the NACA 0012 wing with flat tips (README quick-test
/// and RANS settings): the trailing edge, the tip outlines and the trailing-edge–tip corners
/// are fanned, every cell is valid and conforming, the cap closed, and the wall nodes reach
/// the full layer count (corners included).
#[test]
fn shared_naca_wing_fans() {
    let Some(p) = shared("analytic/naca0012_wing_blunt.stl") else { return };
    let s = read_stl(&p);
    for (h0, n) in [(1e-4, 25), (4e-6, 30)] {
        let params = fans_on(LayerParams { first_height: Some(h0), growth: 1.2, num_layers: n, ..Default::default() });
        let out = generate_layers(&s, &strata_layers::wall_mask(&s), &params).unwrap();
        eprintln!("{}", summary("naca0012_fans", &out));
        let f = &out.stats.fans;
        eprintln!("naca h0 {h0}: {f:?}");
        assert_eq!(count_invalid(&out), 0);
        check_conformity(&out, &s).unwrap();
        check_cap_closed(&out.cap).unwrap();
        check_layer_jumps(&out, &s).unwrap();
        // every ridge vertex and corner is fanned
        assert!(f.fan_vertices > 0 && f.fan_vertices - f.fan_corners == f.ridge_layers.0, "{f:?}");
        assert!(f.fan_corners >= 2 && f.fan_corners == f.corner_layers.0, "{f:?}");
        assert!(out.stats.full_layer_fraction >= 0.99, "{}", out.stats.full_layer_fraction);
        assert_eq!(f.corner_layers.1, n, "{f:?}");
    }
}
