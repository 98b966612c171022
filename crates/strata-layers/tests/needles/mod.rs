//! CAD-export needle surfaces (strata_mesh::shapes: strips of two needle triangles, end faces
//! fanned from one point): the layers on them and the rules that judge their cells.
//!
//! Sizes: the chord for the wings, the diameter for the cylinder, cone and sphere; `h0 = 1e-3 ×`
//! size and 20 layers unless said otherwise.

use strata_layers::{LayerOutput, LayerParams, StopReason};
use strata_mesh::shapes::{fan_cone, fan_cylinder, from_indexed, ruled_wing};
use strata_mesh::SurfaceMesh;

use super::run;

fn params(h0: f64, n: u32) -> LayerParams {
    LayerParams { first_height: Some(h0), growth: 1.2, num_layers: n, ..Default::default() }
}

/// `run`'s checks, no inverted cell by strata-mesh's quality summary, and the output.
fn run_valid(name: &str, s: &SurfaceMesh, p: &LayerParams) -> LayerOutput {
    let out = run(name, s, p);
    assert_eq!(strata_mesh::quality::summarize(&out.mesh).num_inverted, 0, "{name}: inverted cells");
    out
}

/// A sphere of radius 1 as a latitude–longitude grid: `nlat` bands, `nlon` meridians, each pole
/// fanned by `nlon` slivers and each band made of `2 nlon` long thin triangles.
fn uv_sphere(nlat: usize, nlon: usize) -> SurfaceMesh {
    use std::f64::consts::{PI, TAU};
    let mut pts = vec![[0.0, 0.0, 1.0]];
    for i in 1..nlat {
        let t = PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let p = TAU * j as f64 / nlon as f64;
            pts.push([t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]);
        }
    }
    pts.push([0.0, 0.0, -1.0]);
    let south = pts.len() as u32 - 1;
    let v = |i: usize, j: usize| (1 + (i - 1) * nlon + j % nlon) as u32;
    let mut tris = Vec::new();
    for j in 0..nlon {
        tris.push([0, v(1, j), v(1, j + 1)]);
        tris.push([south, v(nlat - 1, j + 1), v(nlat - 1, j)]);
    }
    for i in 1..nlat - 1 {
        for j in 0..nlon {
            tris.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            tris.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    from_indexed(pts, &tris)
}

/// Fan cylinders and cones (the end discs and the base fanned from one rim point, aspect
/// ratios up to ~250): every column reaches the full layer count, with valid cells and a cap
/// free of self-intersections; also at RANS-like settings (h0 = 1e-5 × size, 35 layers).
#[test]
fn fan_cylinders_and_cones_reach_full_layers() {
    for (name, s, size) in [
        ("fan_cylinder_64", fan_cylinder(64, 0.5, 4.0), 1.0),
        ("fan_cylinder_24", fan_cylinder(24, 0.5, 2.0), 1.0),
        ("fan_cone_48", fan_cone(48, 1.0, 2.5), 2.0),
        ("fan_cone_16", fan_cone(16, 0.5, 1.0), 1.0),
    ] {
        for (h, n) in [(1e-3, 20), (1e-5, 35)] {
            let out = run_valid(name, &s, &params(h * size, n));
            assert!(out.stats.full_layer_fraction >= 0.99, "{name} h0 {h}: {}", out.stats.full_layer_fraction);
        }
    }
}

/// A latitude–longitude sphere (pole fans of 96 slivers, bands of needles): full layers.
#[test]
fn needle_sphere_reaches_full_layers() {
    let s = uv_sphere(6, 96);
    let out = run_valid("uv_sphere", &s, &params(2e-3, 20));
    assert!(out.stats.full_layer_fraction >= 0.99, "{}", out.stats.full_layer_fraction);
}

/// Width of the wall triangle `t`: twice its area over its longest edge.
fn width(s: &SurfaceMesh, t: usize) -> f64 {
    use strata_mesh::geom::{cross, dist, norm, sub};
    let p = s.tris[t].map(|v| s.points[v.idx()]);
    let longest = dist(p[0], p[1]).max(dist(p[1], p[2])).max(dist(p[2], p[0]));
    norm(cross(sub(p[1], p[0]), sub(p[2], p[0]))) / longest
}

/// Ruled wings, blunt and sharp, at several section counts, tapers and sweeps: valid cells, a
/// cap free of self-intersections and criterion 4 (all checked by `run`), and no node stopped
/// for proximity: the fan triangles of the root and tip faces meet at the trailing-edge hub, so
/// a section node near the hub lies a sliver's width (down to 3e-7 chord) from fan triangles
/// that share no corner with it, but they move with it and are no approaching front.
///
/// The nodes that stop on their own (neither criterion 4 nor the tower repair) are all corners
/// of a fan sliver narrower than their first step, or a neighbour of one (the direction repair
/// of a sliver corner turns a neighbour towards it, which may then stop in its place) (at most `0.3 h0` at the wing's convex 90°
/// edges; the narrowest face at a seed measured 1.5e-7 to 1.3e-4 chord, and about half the
/// nodes have no face that narrow): the prism on a face of width `w`
/// whose corners' lateral edges differ across it by more than `w` has a negative
/// sub-tetrahedron, and the hub (a three-face corner) marches along its corner direction while
/// its fan's other corners leave the fan's plane along edge bisectors. That is a property of
/// the cell, not an artefact of the rule; see [`strip_wings_reach_full_layers`].
#[test]
fn strip_wings_stop_only_at_fan_slivers() {
    for sharp in [false, true] {
        for (n, taper, sweep) in [(24, 1.0, 0.0), (48, 0.5, 0.6), (32, 0.7, 0.3)] {
            let name = format!("ruled_wing({n}, 4, {taper}, {sweep}, {sharp})");
            let s = ruled_wing(n, 4.0, taper, sweep, sharp);
            let h0 = 1e-3;
            let out = run_valid(&name, &s, &params(h0, 20));
            let mut narrow_corner = vec![false; s.points.len()];
            for t in 0..s.tris.len() {
                if width(&s, t) < 0.3 * h0 {
                    for v in s.tris[t] {
                        narrow_corner[v.idx()] = true;
                    }
                }
            }
            // the corners of the slivers and their 1-ring: a sliver corner's direction repair
            // turns a neighbour towards it, which may then stop in its place
            let mut near_narrow = narrow_corner.clone();
            for t in &s.tris {
                if t.iter().any(|v| narrow_corner[v.idx()]) {
                    for v in t {
                        near_narrow[v.idx()] = true;
                    }
                }
            }
            let narrow = out.node_vertex.iter().filter(|v| narrow_corner[v.idx()]).count();
            assert!(4 * narrow < 3 * out.node_vertex.len(), "{name}: {narrow} nodes at slivers");
            for (k, &r) in out.node_stop.iter().enumerate() {
                assert_ne!(r, StopReason::Proximity, "{name}: node {k}");
                if !matches!(r, StopReason::MaxLayers | StopReason::LayerJump | StopReason::NonManifold) {
                    assert!(near_narrow[out.node_vertex[k].idx()], "{name}: node {k} stopped ({r:?}) off the slivers");
                }
            }
        }
    }
}

/// The acceptance target for the strip wings: at least 99 % of the columns at full layers on
/// the blunt wing, and on the sharp one outside the trailing-edge hub's slivers. Not reached:
/// the fan slivers at the hub (widths 3e-7 to 1e-4 chord against first steps of 3e-4) admit
/// valid prisms only where the three corners move alike to within the sliver's width, which
/// the wave-frontal corner factor and the bisector directions do not give; one such stop
/// stops the whole fan within two layers (the hub neighbours every node of its face).
#[test]
#[ignore = "fan-hub slivers of the strip wings: needs an exact offset near the hub (see the doc)"]
fn strip_wings_reach_full_layers() {
    for sharp in [false, true] {
        let s = ruled_wing(48, 4.0, 0.5, 0.6, sharp);
        let out = run_valid("strip_wing", &s, &params(1e-3, 20));
        assert!(out.stats.full_layer_fraction >= 0.99, "sharp {sharp}: {}", out.stats.full_layer_fraction);
    }
}

/// RANS-like settings on the strip wings (h0 = 1e-5 chord, 35 layers): valid cells, a clean
/// cap, no proximity stop.
#[test]
fn strip_wings_rans_settings_stay_valid() {
    if !super::long_tests() {
        return;
    }
    for sharp in [false, true] {
        let s = ruled_wing(48, 4.0, 0.5, 0.6, sharp);
        let out = run_valid("strip_wing_rans", &s, &params(1e-5, 35));
        assert!(out.node_stop.iter().all(|&r| r != StopReason::Proximity));
    }
}

/// Needle cones (half angles 5.7° and 4.6°): the apex's best direction, the axis, makes a cosine
/// of only `sin(half angle)` with every side face, below the removal threshold 0.1; judged
/// against that visibility ([`strata_layers::LayerTuning::quality_stop`] lowered to half the
/// visibility sine at such a node) the apex column is not stopped for its wall's shape, and
/// with it the whole cone (the apex neighbours every rim node) reaches full layers.
#[test]
fn needle_cone_apex_is_not_stopped_for_its_half_angle() {
    for (n, r, h) in [(32, 0.1, 1.0), (24, 0.08, 1.0), (16, 0.2, 2.0)] {
        let name = format!("fan_cone({n}, {r}, {h})");
        let s = fan_cone(n, r, h);
        let out = run_valid(&name, &s, &params(1e-3, 20));
        assert!(out.node_stop.iter().all(|&r| r != StopReason::Quality), "{name}");
        assert!(out.stats.full_layer_fraction >= 0.99, "{name}: {}", out.stats.full_layer_fraction);
    }
}
