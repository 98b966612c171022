//! Squeezing before a collision stop (`strata_layers::squeeze`): fronts meeting over a narrow
//! concave notch keep their layer count with thinner stacks, and every cell stays valid.
use strata_layers::squeeze::MIN_SQUEEZE;
use strata_layers::{LayerParams, StopReason};
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};

use super::run;

/// The closed polygon of the block's section in the (y, z) plane, counter-clockwise: the
/// rectangle `[−1, 1] × [−1, 0]` with a V-notch of depth `depth` and half-width `half` in the
/// middle of its top edge, every edge split into pieces of about `h`.
fn notched_section(half: f64, depth: f64, h: f64) -> Vec<[f64; 2]> {
    let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 0.0], [half, 0.0], [0.0, -depth], [-half, 0.0], [-1.0, 0.0]];
    let mut out = Vec::new();
    for k in 0..corners.len() {
        let (a, b): ([f64; 2], [f64; 2]) = (corners[k], corners[(k + 1) % corners.len()]);
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / h).ceil().max(1.0) as usize;
        for j in 0..n {
            let t = j as f64 / n as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

/// The section extruded along x over `[0, length]` in `nx` slices, closed by two end caps
/// fanned from the point `(0, −0.9)` of the section (which sees every edge of it), with the
/// normals out of the block.
fn notched_block(half: f64, depth: f64, h: f64, length: f64, nx: usize) -> SurfaceMesh {
    let sec = notched_section(half, depth, h);
    let ns = sec.len();
    let mut points = Vec::new();
    for i in 0..=nx {
        let x = length * i as f64 / nx as f64;
        points.extend(sec.iter().map(|p| [x, p[0], p[1]]));
    }
    let v = |i: usize, j: usize| VertexId((i * ns + j % ns) as u32);
    let mut tris = Vec::new();
    for i in 0..nx {
        for j in 0..ns {
            // the section runs counter-clockwise about +x: (x, j) → (x, j+1) → (x+1, j+1) is outward
            tris.push([v(i, j), v(i, j + 1), v(i + 1, j + 1)]);
            tris.push([v(i, j), v(i + 1, j + 1), v(i + 1, j)]);
        }
    }
    for (i, outward_x) in [(0, false), (nx, true)] {
        let c = VertexId(points.len() as u32);
        points.push([length * i as f64 / nx as f64, 0.0, -0.9]);
        for j in 0..ns {
            let (a, b) = (v(i, j), v(i, j + 1));
            tris.push(if outward_x { [c, a, b] } else { [c, b, a] });
        }
    }
    let n = tris.len();
    SurfaceMesh { points, tris, tri_patch: vec![PatchId(0); n], patches: vec![Patch::new("block", BoundaryKind::Wall)] }
}

fn signed_volume(s: &SurfaceMesh) -> f64 {
    s.tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| s.points[v.idx()]);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum::<f64>()
        / 6.0
}

#[test]
fn fronts_meeting_in_a_narrow_notch_are_squeezed_not_stopped() {
    // a 40° notch 0.5 deep, edges of 0.05: the stacks (capped at the spacing by the
    // transition rule) meet inside it
    let s = notched_block(0.18, 0.5, 0.05, 1.0, 20);
    assert!(signed_volume(&s) > 0.0, "the block's normals point out of it");
    let mut params = LayerParams { first_height: Some(0.005), growth: 1.2, num_layers: 15, ..Default::default() };
    let squeezed = run("notch, squeezed", &s, &params);
    params.tuning.squeeze = false;
    let stopped = run("notch, stopped", &s, &params);
    let collisions = |o: &strata_layers::LayerOutput| {
        o.node_stop.iter().filter(|&&r| matches!(r, StopReason::Intersection | StopReason::Proximity)).count()
    };
    // without the squeeze the fronts' collisions in the notch stop nodes
    assert!(collisions(&stopped) > 0, "the notch makes the fronts meet");
    assert_eq!(stopped.stats.squeezed_nodes, 0);
    // with it, the colliding nodes keep their layer count with thinner stacks (`run` checks
    // every cell, the conformity and the closed cap)
    assert_eq!(collisions(&squeezed), 0);
    assert!(squeezed.stats.squeezed_nodes > 0);
    assert!(squeezed.stats.min_squeeze >= MIN_SQUEEZE && squeezed.stats.min_squeeze < 1.0);
    assert!(
        squeezed.stats.full_layer_fraction > stopped.stats.full_layer_fraction,
        "{} vs {}",
        squeezed.stats.full_layer_fraction,
        stopped.stats.full_layer_fraction
    );
}

#[test]
fn airliner_nose_step_and_junctions_squeeze_instead_of_stopping() {
    if !super::long_tests() {
        eprintln!("SKIPPED: set STRATA_LONG_TESTS=1 for the A319 squeeze case");
        return;
    }
    let Some(p) = super::shared("a319_wing_body_tail/a319_coarse.stl") else { return };
    let s = super::read_stl(&p);
    // the geometry README's quick-test setting: a 93 mm stack over millimetre steps
    let mut params = LayerParams { first_height: Some(0.5), growth: 1.2, num_layers: 20, ..Default::default() };
    let squeezed = run("a319 coarse, squeezed", &s, &params);
    params.tuning.squeeze = false;
    let stopped = run("a319 coarse, stopped", &s, &params);
    let collisions = |o: &strata_layers::LayerOutput| {
        o.node_stop.iter().filter(|&&r| matches!(r, StopReason::Intersection | StopReason::Proximity)).count()
    };
    assert!(collisions(&stopped) > 0);
    assert_eq!(collisions(&squeezed), 0);
    assert!(squeezed.stats.squeezed_nodes > 0);
    assert!(
        squeezed.stats.full_layer_fraction > stopped.stats.full_layer_fraction,
        "{} vs {}",
        squeezed.stats.full_layer_fraction,
        stopped.stats.full_layer_fraction
    );
}
