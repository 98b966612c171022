//! Unit tests of the fan constructions.

use super::*;
use crate::{generate_layers, LayerOutput, LayerParams};
use strata_mesh::check::check_volume;
use strata_mesh::shapes::box_surface;
use strata_mesh::{BoundaryKind, Patch};

fn fan_params(h0: f64, n: u32) -> LayerParams {
    let mut p = LayerParams { first_height: Some(h0), num_layers: n, ..Default::default() };
    p.tuning.fans = true;
    p
}

/// The layer region (cells, wall triangles under moved columns, every moved cap face) is
/// a valid, conforming, closed mesh by the strata-mesh checker (exact orient3d on every
/// sub-tetrahedron), and the cap is a closed, consistently oriented surface.
fn assert_valid(name: &str, s: &SurfaceMesh, out: &LayerOutput) {
    let mut m = out.mesh.clone();
    m.bnd_tris.clear();
    m.bnd_tri_patch.clear();
    m.patches.push(Patch::new("cap", BoundaryKind::Farfield));
    let cap_patch = PatchId((m.patches.len() - 1) as u32);
    let nw = s.tris.len();
    for (i, w) in s.tris.iter().enumerate() {
        let c = out.cap.tris[i];
        if c != *w {
            m.bnd_tris.push(*w);
            m.bnd_tri_patch.push(s.tri_patch[i]);
            m.bnd_tris.push([c[0], c[2], c[1]]);
            m.bnd_tri_patch.push(cap_patch);
        }
    }
    for c in &out.cap.tris[nw..nw + out.num_fan_faces] {
        m.bnd_tris.push([c[0], c[2], c[1]]);
        m.bnd_tri_patch.push(cap_patch);
    }
    let r = check_volume(&m);
    assert!(r.is_valid(), "{name}: {r}");
    let cr = strata_mesh::check::check_surface(&out.cap);
    assert!(cr.is_closed_manifold() && cr.inconsistent_edges.is_empty(), "{name}: cap {cr:?}");
}

/// A lens: two flat cones of height `h` on the unit circle (`n` points around, `rings`
/// rings from the axis), base to base: its rim is a closed knife edge of fluid angle
/// `360° − 2 atan(h)` with no end, and its apexes are smooth enough for one column.
fn lens(n: usize, rings: usize, h: f64) -> SurfaceMesh {
    two_cones(n, rings, h, |k, _| h * (1.0 - k as f64 / rings as f64))
}

/// Two cones base to base on the unit circle, mirrored in z = 0: apexes at `±apex`, `n` points
/// on each of the rings `k = 1 .. rings − 1` (radius `k / rings`, height `±z(k, i)` at point
/// `i`), and the rim (ring `rings`, at z = 0) shared by both; the lower cone wound the other way
/// round, normals out of the lens.
fn two_cones(n: usize, rings: usize, apex: f64, z: impl Fn(usize, usize) -> f64) -> SurfaceMesh {
    let mut points = vec![[0.0, 0.0, apex], [0.0, 0.0, -apex]];
    let ring = |k: usize, i: usize, up: bool| -> u32 {
        // ring k (1..=rings; `rings` is the rim, shared by both cones)
        if k == rings {
            (2 + (rings - 1) * 2 * n + i % n) as u32
        } else {
            (2 + ((k - 1) * 2 + usize::from(!up)) * n + i % n) as u32
        }
    };
    for k in 1..rings {
        for up in [true, false] {
            let r = k as f64 / rings as f64;
            for i in 0..n {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                let zk = z(k, i);
                points.push([r * a.cos(), r * a.sin(), if up { zk } else { -zk }]);
            }
        }
    }
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        points.push([a.cos(), a.sin(), 0.0]);
    }
    let mut tris = Vec::new();
    for up in [true, false] {
        let apex = u32::from(!up);
        for i in 0..n {
            // the lower cone is wound the other way round (one orientation for the lens)
            let mut push = |t: [u32; 3]| tris.push(if up { t } else { [t[0], t[2], t[1]] });
            push([apex, ring(1, i, up), ring(1, i + 1, up)]);
            for k in 1..rings {
                let (a0, a1, b0, b1) = (ring(k, i, up), ring(k, i + 1, up), ring(k + 1, i, up), ring(k + 1, i + 1, up));
                push([a0, b0, b1]);
                push([a0, b1, a1]);
            }
        }
    }
    strata_mesh::shapes::oriented_outward(strata_mesh::shapes::from_indexed(points, &tris))
}

/// A closed knife edge (fluid angle about 349°): every rim vertex is a fanned ridge node with
/// K = 6 (a 169° fan in steps of at most 30°), no corner; each strip is two pyramids and
/// their tets at its ends and three tets per interior prism; the fan faces are the outer
/// quads' halves. Valid and closed after one layer and after ten.
#[test]
fn knife_edge() {
    let n = 24;
    let s = lens(n, 3, 0.1);
    for layers in [1, 10] {
        let out = generate_layers(&s, &[true], &fan_params(1e-3, layers)).unwrap();
        let f = &out.stats.fans;
        assert_valid("lens", &s, &out);
        assert_eq!((f.fan_vertices, f.fan_corners, f.fan_strips), (n, 0, n), "{f:?}");
        assert_eq!(f.fan_nodes, n * 7, "{f:?}");
        assert_eq!((f.fan_pyramids, f.fan_tets, f.fan_corner_tets), (2 * n, (2 + 3 * 4) * n, 0), "{f:?}");
        assert_eq!(out.num_fan_faces, 2 * 6 * n);
        assert_eq!(out.stats.full_layer_fraction, 1.0, "{:?}", out.stats.stop_reason_counts);
        // the strip tets are as flat as the prisms beside them: h0 over the rim edge's length
        let thin = (1e-3 / (std::f64::consts::TAU / n as f64)).atan().to_degrees();
        assert!(f.fan_min_dihedral_deg > 0.25 * thin, "{f:?}");
    }
}

/// 90° box edges: the 5 inner vertices of each of the 12 edges of a 6 × 6 box are fanned
/// ridge nodes with K = 3 (90° in steps of at most 30°); every strip between two of them (4
/// per edge) is 2 pyramids and 2 + 3 tets, with 6 fan faces.
#[test]
fn box_edges() {
    let s = box_surface([0.0; 3], [1.0; 3], 6);
    let out = generate_layers(&s, &[true], &fan_params(1e-3, 1)).unwrap();
    let f = &out.stats.fans;
    assert_valid("box", &s, &out);
    assert_eq!(f.fan_vertices - f.fan_corners, 60, "{f:?}");
    // 6 strips per edge: 4 between ridge nodes, 2 between a ridge node and a corner
    assert_eq!(f.fan_strips, 12 * 6, "{f:?}");
    assert_eq!(f.fan_pyramids, 2 * 12 * 6, "{f:?}");
    assert_eq!(f.fan_tets - f.fan_corner_tets, (2 + 3) * 12 * 6, "{f:?}");
}

/// Box corners: each of the 8 corners is fanned from the spherical triangle of its three
/// face normals, three arcs of K = 3 around a centre column: 3 group columns, 6 arc columns
/// and the centre (10 columns), 9 corner tets and 9 fan faces per corner. With the 60 ridge
/// nodes' 4 columns each, the cap holds 72 strips × 6 + 8 × 9 fan faces. Every wall node
/// reaches the full count, corners included.
#[test]
fn box_corners() {
    let s = box_surface([0.0; 3], [1.0; 3], 6);
    for layers in [1, 5] {
        let out = generate_layers(&s, &[true], &fan_params(1e-3, layers)).unwrap();
        let f = &out.stats.fans;
        assert_valid("box", &s, &out);
        assert_eq!((f.fan_vertices, f.fan_corners), (68, 8), "{f:?}");
        assert_eq!(f.fan_nodes, 60 * 4 + 8 * 10, "{f:?}");
        assert_eq!(f.fan_corner_tets, 8 * 9, "{f:?}");
        assert_eq!(out.num_fan_faces, 72 * 6 + 8 * 9);
        assert_eq!(f.corner_layers, (8, layers, layers as f64), "{f:?}");
        assert_eq!(out.stats.full_layer_fraction, 1.0, "{:?}", out.stats.stop_reason_counts);
    }
}

/// A sharp trailing edge meeting a flat (blunt) tip: at each trailing-edge–tip corner three
/// ridges meet (the knife edge, about 164° between its group directions, and the two 90°
/// tip edges); the corner is fanned from its three runs (upper side, lower side, tip) and
/// marches on with its neighbours. Every cell valid, the cap closed, all wall nodes at the
/// full count after 10 layers.
#[test]
fn trailing_edge_meets_blunt_tip() {
    let s = strata_mesh::shapes::naca_wing(24, 6, 1.0, 1.0, 0.0, true);
    for layers in [1, 10] {
        let out = generate_layers(&s, &[true], &fan_params(1e-3, layers)).unwrap();
        let f = &out.stats.fans;
        assert_valid("wing", &s, &out);
        // the trailing-edge–tip corners, and at this coarse section the leading edge is a
        // ridge too, whose tip ends are corners of the same kind
        assert_eq!(f.fan_corners, 4, "{f:?}");
        assert_eq!(f.corner_layers, (4, layers, layers as f64), "{f:?}");
        // every ridge vertex (trailing and leading edges, tip outlines) is fanned
        assert_eq!(f.fan_vertices, f.ridge_layers.0 + 4, "{f:?}");
        // the strip tets are as flat as the prisms beside them: h0 over the span station's
        let thin = (1e-3f64 / (1.0 / 6.0)).atan().to_degrees();
        assert!(f.fan_min_dihedral_deg > 0.25 * thin, "{f:?}");
        assert_eq!(out.stats.full_layer_fraction, 1.0, "{:?}", out.stats.stop_reason_counts);
    }
}

/// A lens whose rim edge is sharp on one side and blunt on the other: the slope of both cones
/// next to the rim goes from `s_min` (at angle 0) to `s_max` (at angle π) and back, so the
/// rim is a ridge (fluid angle above 240°, slope below tan 60°) on an arc around angle 0 that
/// ends on both sides on a blunt edge: an open ridge with two ridge ends, like a sharp
/// trailing edge running into a rounded tip.
fn fading_lens(n: usize, s_min: f64, s_max: f64) -> SurfaceMesh {
    let slope = |i: usize| {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        s_min + (s_max - s_min) * 0.5 * (1.0 - a.cos())
    };
    // apexes at ±3, a ring at r = 1/3 (z = ±2) and one at r = 2/3 (z = ±slope / 3), the rim
    two_cones(n, 3, 3.0, |k, i| if k == 1 { 2.0 } else { slope(i) / 3.0 })
}

/// A sharp edge that fades into a blunt one (two ridge ends), like a sharp trailing edge
/// running into a rounded tip: with 72 rim vertices and the cones' slope at the rim from 0.1
/// to 2.5, the 44 rim vertices around angle 0 are a ridge and its two ends are single columns
/// closing the fans of their neighbours (module docs, *Ridge ends*). Every ridge vertex is
/// fanned (K = 6: 7 columns each), the 45 strips include the two at the ends, each a half-fan
/// of tets and two pyramids, and from the second layer on the elements at the closing columns
/// are split at them. After 10 layers every cell is valid and conforming, the cap closed, no
/// retry was needed, every wall node has the full count, as without fans.
#[test]
fn open_ridge_ends_on_a_rounded_tip() {
    let s = fading_lens(72, 0.1, 2.5);
    for layers in [1, 2, 10] {
        let on = generate_layers(&s, &[true], &fan_params(1e-3, layers)).unwrap();
        let f = &on.stats.fans;
        assert_valid("fading lens", &s, &on);
        assert_eq!((f.ridge_layers.0, f.ridge_end_layers.0), (44, 2), "{f:?}");
        assert_eq!((f.fan_vertices, f.fan_corners, f.fan_strips, f.retries), (44, 0, 45, 0), "{f:?}");
        assert_eq!(f.fan_nodes, 44 * 7, "{f:?}");
        // 43 strips between fans: 2 pyramids and 2 + 3 · 4 tets; 2 closing strips: 2 tets
        // per sideways prism (module docs, *Ridge ends*)
        assert_eq!((f.fan_pyramids, f.fan_tets), (2 * 43, 43 * 14 + 2 * 12), "{f:?}");
        assert_eq!(f.ridge_end_layers, (2, layers, layers as f64), "{f:?}");
        assert_eq!(on.stats.full_layer_fraction, 1.0, "{:?}", on.stats.stop_reason_counts);
    }
}

/// A sharp trailing edge ending on a blunt (flat) tip with the tip's outline below the ridge
/// angle (φ_fan = 300°: the knife edge, about 344°, is a ridge, the tip's 270° edges are not):
/// the trailing edge is an open ridge whose two ends, at root and tip, are single columns.
/// Its 5 inner vertices are fanned (K = 6), 6 strips (2 closing ones), and every layer is
/// valid, conforming and closed up to 10, every wall node at the full count.
#[test]
fn open_ridge_ends_on_a_blunt_tip() {
    let s = strata_mesh::shapes::naca_wing(24, 6, 1.0, 1.0, 0.0, true);
    for layers in [1, 2, 10] {
        let mut p = fan_params(1e-3, layers);
        p.tuning.fan_ridge_angle_deg = 300.0;
        let on = generate_layers(&s, &[true], &p).unwrap();
        let f = &on.stats.fans;
        assert_valid("wing", &s, &on);
        assert_eq!((f.ridge_layers.0, f.ridge_end_layers.0), (5, 2), "{f:?}");
        assert_eq!((f.fan_vertices, f.fan_strips, f.retries), (5, 6, 0), "{f:?}");
        assert_eq!(f.fan_nodes, 5 * 7, "{f:?}");
        assert_eq!((f.fan_pyramids, f.fan_tets), (2 * 4, 4 * 14 + 2 * 12), "{f:?}");
        assert_eq!(f.ridge_end_layers, (2, layers, layers as f64), "{f:?}");
        assert_eq!(on.stats.full_layer_fraction, 1.0, "{:?}", on.stats.stop_reason_counts);
    }
}

/// The closed knife edge of [`knife_edge`] with one rim vertex's first height made negative:
/// its planned fan would grow into the wall, so the planning check names it
/// ([`super::validate::planned_failures`], exact orient3d on the planned cells), the vertex
/// keeps one column, and so do its two neighbours (their strips closing on it would grow
/// into the wall): the other 21 are fanned (6 columns added to each), closed by them. With
/// the height left alone the plan is valid and fans the whole rim.
#[test]
fn fan_that_would_invert_keeps_one_column() {
    let n = 24;
    let s = lens(n, 3, 0.1);
    let t = fan_params(1e-3, 1).tuning;
    let rim0 = (2 + 2 * 2 * n) as u32;
    let mut front = Front::build(&s, &[true], 1e-3).unwrap();
    let mut excluded = vec![false; s.points.len()];
    let run = FanRun::plan_and_split(&s, &[true], &mut front, &t, &mut excluded);
    assert!(run.is_some() && excluded.iter().all(|&b| !b));
    let mut front = Front::build(&s, &[true], 1e-3).unwrap();
    let nn = front.num_nodes();
    let node = front.vertex_node[rim0 as usize].idx();
    front.node_h0[node] = -1e-3;
    let mut excluded = vec![false; s.points.len()];
    let run = FanRun::plan_and_split(&s, &[true], &mut front, &t, &mut excluded);
    assert!(run.is_some());
    assert!(excluded[rim0 as usize]);
    assert_eq!(excluded.iter().filter(|&&b| b).count(), 3);
    assert_eq!(front.num_nodes(), nn + 21 * 6);
    assert_eq!(front.vertex_node[rim0 as usize].idx(), node);
}
