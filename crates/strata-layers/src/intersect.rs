//! Global intersection detection of the new front, every layer (algorithms.md §5.6; the
//! paper's "fast detection of local/global intersection", Ye et al. 2020 §1, §4.3).
//!
//! One triangle set with fixed ids for the whole run: the front faces (vertex id = node id) and
//! the non-wall boundary triangles other than the slip planes the layers slide along (those
//! are checked in 2D, [`crate::planes`]) (wall vertices mapped to their node, other vertices
//! after the nodes). Each front face gets the box of its *swept volume* (old face ∪
//! new face) and of the segments of the moving nodes it owns grown by their proximity radius,
//! each boundary triangle the box of its old and new position: every test below needs a point
//! of one box in the other. The candidate pairs are the pairs of overlapping boxes. Pairs of
//! triangles sharing a vertex always overlap and are about six per face: they are fixed by the
//! topology and read from lists built once (the pairs sharing an edge for the
//! triangle–triangle test, per node the triangles next to its owner face for the node tests).
//! The pairs sharing no vertex come from a Verlet list, as in molecular dynamics (L. Verlet,
//! Phys. Rev. 159, 98, 1967): every triangle has a *skin*, a box containing its box that
//! reaches some layers ahead along its corners' marching segments, and the list holds the
//! pairs sharing no vertex whose skins overlap, found by a self-overlap traversal of one
//! strata-spatial [`Bvh`] over the skins. While a box stays in its skin, the candidate pairs
//! are the listed pairs whose boxes overlap; a triangle whose box leaves its skin gets a new
//! skin and a new row of the list (a box query of the tree), or, when many do, everything is
//! rebuilt. The node tests of the fixed lists are filtered the same way, by node skins. Only
//! closed-box comparisons decide membership, so the pairs tested are exactly the pairs a
//! traversal of the current boxes gives. The exact narrow phase then runs, each test stopping
//! the offending moving nodes:
//!
//! 1. exact triangle–triangle intersection between new faces (one of them moving) and between
//!    new faces and the boundary, with the shared-edge exemption of
//!    [`mesh_triangles_intersect`]; faces sharing one vertex are ring neighbours whose folds
//!    invert an element and are caught exactly before → [`StopReason::Intersection`];
//! 2. sweep: the marching segment `[x, x']` of every moving node against the old and the new
//!    position of every candidate face not incident to it → [`StopReason::Intersection`];
//! 3. proximity: `x'` closer than `proximity_factor · h` to a new face approaching it (a
//!    boundary triangle, or a front face that `x'` lies in front of, that this layer brings
//!    closer to the node by a fifth of its step or more, and that is not a face of the node's
//!    2-ring moving alongside it, see [`approaching`]) → [`StopReason::Proximity`].
//!
//! A node's tests run from one owner face (its first face), whose swept box contains the
//! node's segment and proximity ball, so every needed pair is seen exactly once.

use std::sync::atomic::{AtomicU8, Ordering};

use rayon::prelude::*;
use strata_mesh::geom::{cross, dot, sub};
use strata_mesh::{Csr, SurfaceMesh};
use strata_predicates::{orient3d_filtered as orient3d, orient3d_semi_static_bound, orient3d_with_static_bound, Sign};
use strata_spatial::{
    closest_point_on_triangle, mesh_triangles_intersect, segment_intersects_triangle, Aabb, BuildMethod, Bvh, RefitMap,
};

use crate::front::{Front, StopReason};

/// Per-run state of the intersection checks.
pub struct IntersectionChecker {
    num_nodes: usize,
    num_front_faces: usize,
    /// Tentative points: node images, then the boundary-only points.
    points: Vec<[f64; 3]>,
    /// Committed points, same layout.
    old_points: Vec<[f64; 3]>,
    /// Triangles in the internal (Morton) order; the front faces come first.
    tris: Vec<[u32; 3]>,
    /// Triangles in the order of the ids the checker exposes (front face ids, then boundary).
    orig_tris: Vec<[u32; 3]>,
    /// Owner face of each node, internal id (`u32::MAX` for a node without faces).
    owner: Vec<u32>,
    /// Per front face (internal order) the nodes it owns, `owned[owned_start[f]..owned_start[f + 1]]`
    /// (fixed: the owner of a node never changes).
    owned_start: Vec<u32>,
    owned: Vec<u32>,
    /// The triangles (internal ids) at each point.
    inc: Csr<u32>,
    /// The tree over the triangle skins (refitted when they change), and its map for refits
    /// of a few triangles.
    bvh: Option<Bvh>,
    refit_map: RefitMap,
    proximity: f64,
    /// Per-node result of the last check (0 none, 2 intersection, 1 proximity).
    flag: Vec<AtomicU8>,
    /// Per triangle (internal order): a front face one of whose corners moves in the current
    /// check.
    face_moves: Vec<bool>,
    /// Per point its box in the current check: a moving node's `seg_r`, another point's
    /// position (set for the nodes of triangles).
    point_box: Vec<Aabb>,
    /// The tree box of each triangle in the current check, the union of its corners' point
    /// boxes (it contains the triangle at its old and new position and its owned nodes'
    /// `seg_r`).
    box_tree: Vec<Aabb>,
    pairs: Vec<(u32, u32)>,
    /// The pairs of triangles sharing a vertex are fixed (the topology never changes) and
    /// their boxes always overlap (they share a point), so the tree would report every one of
    /// them at every check, about six per face. They are tested from these lists instead and
    /// the tree only yields the pairs that share no vertex:
    ///
    /// * `edge_pairs`: every unordered pair (front face, triangle) sharing two or more
    ///   vertices (internal ids, once each), with the shared count: the only adjacent pairs
    ///   the triangle–triangle test looks at (one shared vertex is exempt);
    /// * per node `i`, `cand[cand_start[i]..cand_start[i + 1]]`: the triangles sharing a vertex
    ///   with the node's owner face but not containing `i`, i.e. the owner's adjacent pairs
    ///   whose node tests can run at all (a triangle containing the node is skipped by them).
    edge_pairs: Vec<EdgePair>,
    cand_start: Vec<u32>,
    cand: Vec<u32>,
    /// Verlet (skin) list of the broad phase. Every point has a *skin* box: a node's contains
    /// its committed position and, while it moves, the box `seg_r` of its segment grown by its
    /// proximity radius; a boundary-only point's is the point. A triangle's skin is the union
    /// of its corners' skins, so it contains the triangle's tree box while every node keeps
    /// its skin. `skin_pairs` holds every unordered pair of triangles sharing no vertex whose
    /// skins overlap, once each: while every node keeps its skin, two overlapping tree boxes
    /// have overlapping skins, so the candidate pairs are exactly the listed pairs whose boxes
    /// overlap (see [`IntersectionChecker::update_skins`]). `bvh` holds the triangle skins.
    point_skin: Vec<Aabb>,
    skin: Vec<Aabb>,
    skin_pairs: Vec<(u32, u32)>,
    /// The skins and lists hold for the committed points (false before the first check, and
    /// after a commit of points the last check did not see: everything is then rebuilt).
    skins_valid: bool,
    /// Moving nodes whose `seg_r` left their skin in this check (buffer); triangles whose skin
    /// changed, and their marks.
    violated: Vec<u32>,
    changed: Vec<u32>,
    in_changed: Vec<bool>,
    /// Number of full and of partial rebuilds of the skin list so far.
    skin_rebuilds: [usize; 2],
    /// The same for the node tests of the fixed lists: bit `j` of `near_mask[i]` is set when
    /// the skin of the `j`-th triangle `g` of node `i`'s `cand` row meets the node's skin (the
    /// triangles past the 64th of a row are always tested). A node test needs
    /// `seg_r ∩ new box(g)` or `seg ∩ old box(g)`, so while every node keeps its skin the node
    /// tests of the set bits are all those of `cand` that can find anything.
    near_mask: Vec<u64>,
    /// Nodes whose mask is to be recomputed (buffer), and their marks.
    dirty: Vec<u32>,
    in_dirty: Vec<bool>,
    /// How many of its current steps a new node skin reaches ahead: [`SKIN_AHEAD`], or less
    /// when fewer layers are left (see [`IntersectionChecker::set_layers_left`]).
    skin_ahead: f64,
    /// The last check of the current layer, for a re-check after stops (see
    /// [`IntersectionChecker::check_layer`]): whether it ran, and the moving flags and steps it
    /// saw (the images are in `points`).
    recheck: bool,
    last_moving: Vec<bool>,
    last_step: Vec<f64>,
    /// Per triangle: a corner stopped since the last check (a re-check tests only pairs with
    /// such a triangle); the list of them.
    in_stale: Vec<bool>,
    stale: Vec<u32>,
    /// Number of re-checks so far (for the tests).
    rechecks: usize,
}

/// A new skin of a node contains its moving position this many of its current steps ahead
/// (the front moves on along about the same directions, with growing steps)...
const SKIN_AHEAD: f64 = 12.0;
/// ... and is grown on every side by its proximity radius and this many of its steps, for the
/// turning of the directions and the growth of the radius.
const SKIN_MARGIN: f64 = 1.0;

/// When a check changes the skins of more than `1 / FULL_REBUILD_DIVISOR` of the triangles,
/// all skins and the whole list are rebuilt by one self-overlap traversal of the skin tree;
/// otherwise only the changed triangles' rows are, by one box query each.
const FULL_REBUILD_DIVISOR: usize = 8;

/// The union of three boxes of finite coordinates by plain comparisons (the same box as
/// [`Aabb::union`], which also has to pass over NaN; a zero may come out with the other sign,
/// which no comparison tells apart).
#[inline]
fn union3_finite(a: &Aabb, b: &Aabb, c: &Aabb) -> Aabb {
    let lo = |x: f64, y: f64| if y < x { y } else { x };
    let hi = |x: f64, y: f64| if y > x { y } else { x };
    Aabb {
        min: [0, 1, 2].map(|k| lo(lo(a.min[k], b.min[k]), c.min[k])),
        max: [0, 1, 2].map(|k| hi(hi(a.max[k], b.max[k]), c.max[k])),
    }
}

/// `inner ⊂ outer` (closed boxes).
#[inline]
fn box_contains(outer: &Aabb, inner: &Aabb) -> bool {
    (0..3).all(|k| outer.min[k] <= inner.min[k] && inner.max[k] <= outer.max[k])
}

/// The triangles share a corner.
#[inline]
fn share_vertex(ta: [u32; 3], tb: [u32; 3]) -> bool {
    ta.iter().any(|v| tb.contains(v))
}

/// A pair of triangles (internal ids, `a` a front face) sharing two or more vertices.
#[derive(Clone, Copy, Debug)]
struct EdgePair {
    a: u32,
    b: u32,
    shared: u8,
    /// For two triangles with distinct corners on one common edge: `[u, v, p, q]` with `(u, v)`
    /// the edge in `a`'s order and `p`, `q` the corners of `a` and `b` off it, so that
    /// [`triangles_meet_improperly`] is `orient3d(u, v, p, q) == 0 && mesh_triangles_intersect`
    /// (the same predicate on the same points); `u32::MAX` in `hinge[0]` otherwise.
    hinge: [u32; 4],
}

/// A moving node with its segment, as its owner face's node tests read it.
#[derive(Clone, Copy, Debug)]
struct Owned {
    node: u32,
    /// Committed and tentative position.
    x: [f64; 3],
    y: [f64; 3],
    /// Proximity radius.
    r: f64,
    /// Box of the segment, and that box grown by `max(r, 0)`.
    seg: Aabb,
    seg_r: Aabb,
}

/// The segment data of the moving node `i` (committed positions `old`, images `pts`, steps
/// `step`, proximity factor `prox`).
#[inline]
fn owned_at(old: &[[f64; 3]], pts: &[[f64; 3]], step: &[f64], prox: f64, i: usize) -> Owned {
    let (x, y) = (old[i], pts[i]);
    let seg = Aabb::from_points(&[x, y]);
    let r = prox * step[i];
    Owned { node: i as u32, x, y, r, seg, seg_r: seg.inflated(r.max(0.0)) }
}

/// Candidate pairs per parallel task of the narrow phase.
const PAIR_CHUNK: usize = 4096;

#[inline]
fn tri_of(p: &[[f64; 3]], t: [u32; 3]) -> [[f64; 3]; 3] {
    [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]]
}

/// [`mesh_triangles_intersect`] of the triangles `ta`, `tb` (ids into `p`, distinct corners)
/// sharing `shared` corners. Two triangles on a common edge meet only in that edge unless
/// their four corners are coplanar (exact `orient3d`, the first test of
/// [`mesh_triangles_intersect`] for this case): the common, non-coplanar case is decided here
/// without the general routine.
#[inline]
fn triangles_meet_improperly(p: &[[f64; 3]], ta: [u32; 3], tb: [u32; 3], shared: usize) -> bool {
    let distinct = |t: [u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    if shared == 2 && distinct(ta) && distinct(tb) {
        let a = ta.iter().position(|v| !tb.contains(v));
        let b = tb.iter().position(|v| !ta.contains(v));
        if let (Some(a), Some(b)) = (a, b) {
            let (u, v) = (ta[(a + 1) % 3], ta[(a + 2) % 3]);
            if orient3d(&p[u as usize], &p[v as usize], &p[ta[a] as usize], &p[tb[b] as usize]) != Sign::Zero {
                return false;
            }
        }
    }
    mesh_triangles_intersect(&tri_of(p, ta), ta, &tri_of(p, tb), tb)
}

/// Cosine of the largest angle between a 2-ring face's normal and a node's marching segment
/// for the face to count as moving alongside the node (30°).
const FAN_ALONGSIDE_COS: f64 = 0.866_025_403_784_438_6;

/// Smallest closing of a front face on a node, in units of the node's step, for the face to
/// count as approaching it in the proximity test (see [`approaching`]).
pub const PROXIMITY_MIN_CLOSING: f64 = 0.2;

/// Whether the close triangle `tg` (corners `g` at their new positions, `g_old` at the
/// committed ones; a front face when `is_front`) counts as a front approaching node `i`,
/// marching from `x` to `y`, for the proximity test; `dist` is the distance from `y` to `g`.
///
/// A boundary triangle always does. A front face does not when `y` is not strictly in front of
/// it (exact `orient3d`; front faces point into the fluid): a face moves along its normal, so
/// it closes in on a point ahead of it and recedes from one behind it (convex regions). Nor
/// does a face that this layer does not bring closer to the node: the proximity test is about
/// the room this layer takes from the tetrahedra, and a face whose distance to the node shrinks
/// by less than [`PROXIMITY_MIN_CLOSING`] steps (`dist(x, g_old) − dist(y, g) < 0.2 |y − x|`)
/// moves with the node's own sheet of the front: a neighbour across a sliver of the input
/// (a fan of needle triangles puts faces a sliver's width from a node that share no corner with
/// it, and keeps them there), or the node's own fan at a convex region. Nor does a face of the
/// node's topological 2-ring (it contains a front neighbour of the node) whose normal is within
/// 30° of the node's marching segment: that face belongs to the node's own fan and moves
/// alongside the node, and in a finely spaced convex region (leading edges, tips, noses) it
/// sits about one front spacing from `y` however far the front spreads, with `y` a hair in
/// front of it. Fronts facing each other across a gap or between two bodies (normals opposed,
/// closing at up to two steps per layer), a fold of the front beyond the node's fan, and the
/// fan across a concave edge (normal about square to the segment, closing at about one step)
/// keep the test; real crossings are caught by the exact tri–tri and sweep tests whatever this
/// says.
#[inline]
#[allow(clippy::too_many_arguments)]
fn approaching(
    front: &Front,
    i: usize,
    is_front: bool,
    tg: [u32; 3],
    g: &[[f64; 3]; 3],
    g_old: &[[f64; 3]; 3],
    x: &[f64; 3],
    y: &[f64; 3],
    dist: f64,
) -> bool {
    if !is_front {
        return true;
    }
    if orient3d(&g[0], &g[1], &g[2], y) != Sign::Positive {
        return false;
    }
    let d = sub(*y, *x);
    let step2 = dot(d, d);
    let nbrs = front.node_nbrs.row(i);
    if tg.iter().any(|&v| nbrs.iter().any(|m| m.0 == v)) {
        let n = cross(sub(g[1], g[0]), sub(g[2], g[0]));
        let nd = dot(n, d);
        if nd > 0.0 && nd * nd >= FAN_ALONGSIDE_COS * FAN_ALONGSIDE_COS * dot(n, n) * step2 {
            return false;
        }
    }
    let q_old = closest_point_on_triangle(x, g_old);
    let e = sub(q_old, *x);
    dot(e, e).sqrt() - dist >= PROXIMITY_MIN_CLOSING * step2.sqrt()
}

/// The Morton code (10 bits per axis) of the centroid of the triangle `a, b, c` in the box
/// `bb` (coordinates clamped to it; an axis of zero extent gives 0). Also the order of the
/// front's numbering ([`crate::generate_layers`]).
#[inline]
pub(crate) fn centroid_morton(bb: &Aabb, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> u64 {
    let spread = |v: u32| -> u64 {
        let mut x = v as u64 & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut code = 0;
    for k in 0..3 {
        let m = (a[k] + b[k] + c[k]) / 3.0;
        let ext = bb.max[k] - bb.min[k];
        let q = if ext > 0.0 { ((m - bb.min[k]) / ext * 1023.0).clamp(0.0, 1023.0) as u32 } else { 0 };
        code |= spread(q) << k;
    }
    code
}

/// Triangle ids `0..nf` then `nf..`, each part sorted by the Morton code (10 bits per axis)
/// of the centroid in the bounding box of all points, ties by id.
fn morton_order(points: &[[f64; 3]], tris: &[[u32; 3]], nf: usize) -> Vec<u32> {
    let bb = Aabb::from_points(points);
    let code = |t: &[u32; 3]| -> u64 {
        centroid_morton(&bb, points[t[0] as usize], points[t[1] as usize], points[t[2] as usize])
    };
    // (part, code, id) packed into one integer in that order of significance (codes have 30
    // bits): the same order as sorting the triples, with cheaper comparisons
    let mut keyed: Vec<u64> =
        tris.iter().enumerate().map(|(i, t)| (((i >= nf) as u64) << 62) | (code(t) << 32) | i as u64).collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|k| k as u32).collect()
}

/// The fixed adjacent pairs of the checker (see [`IntersectionChecker`]'s `edge_pairs` and
/// `cand`) for the triangles `tris` (front faces `0..nf` first), the points `0..num_points`
/// and the owner face of each node (`u32::MAX` for none), and the triangles at each point.
fn adjacent_pairs(
    tris: &[[u32; 3]],
    nf: usize,
    num_points: usize,
    owner: &[u32],
) -> (Vec<EdgePair>, Vec<u32>, Vec<u32>, Csr<u32>) {
    // the triangles at each point, ascending
    let inc = Csr::from_pairs(
        num_points,
        tris.iter().enumerate().flat_map(|(k, t)| t.iter().map(move |&v| (v as usize, k as u32))),
    );
    // the triangles other than f sharing a vertex with f, ascending, each with the mask of the
    // corners of f whose rows hold it (bit k: the triangle contains `tris[f][k]`): a merge of
    // the corners' rows (each ascending, as `Csr::from_pairs` keeps the order of the pairs)
    // without repeats. The mask gives the shared count (its bits, a repeated corner counted
    // as often as it repeats) and which corners of f a triangle contains, without comparing
    // corners.
    let adjacent = |f: usize, row: &mut Vec<u32>, masks: &mut Vec<u8>| {
        let t = tris[f];
        let mut r = [inc.row(t[0] as usize), inc.row(t[1] as usize), inc.row(t[2] as usize)];
        loop {
            let head = |r: &[u32]| r.first().copied().unwrap_or(u32::MAX);
            let g = head(r[0]).min(head(r[1])).min(head(r[2]));
            if g == u32::MAX {
                break;
            }
            let mut mask = 0u8;
            for (k, rk) in r.iter_mut().enumerate() {
                if rk.first() == Some(&g) {
                    mask |= 1 << k;
                    while rk.first() == Some(&g) {
                        *rk = &rk[1..];
                    }
                }
            }
            if g as usize != f {
                row.push(g);
                masks.push(mask);
            }
        }
    };
    let mut edge_pairs = Vec::new();
    // the rows of the front faces, kept for the owners' `cand` rows below
    let mut rows_start: Vec<u32> = Vec::with_capacity(nf + 1);
    let mut rows: Vec<u32> = Vec::with_capacity(13 * nf);
    let mut masks: Vec<u8> = Vec::with_capacity(13 * nf);
    for f in 0..nf {
        let s = rows.len();
        rows_start.push(s as u32);
        adjacent(f, &mut rows, &mut masks);
        for (&g, &m) in rows[s..].iter().zip(&masks[s..]) {
            let shared = m.count_ones() as usize;
            if shared >= 2 && (g as usize >= nf || g as usize > f) {
                let (ta, tb) = (tris[f], tris[g as usize]);
                let distinct = |t: [u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
                let mut hinge = [u32::MAX; 4];
                if shared == 2 && distinct(ta) && distinct(tb) {
                    let a = ta.iter().position(|v| !tb.contains(v));
                    let b = tb.iter().position(|v| !ta.contains(v));
                    if let (Some(a), Some(b)) = (a, b) {
                        hinge = [ta[(a + 1) % 3], ta[(a + 2) % 3], ta[a], tb[b]];
                    }
                }
                edge_pairs.push(EdgePair { a: f as u32, b: g, shared: shared as u8, hinge });
            }
        }
    }
    rows_start.push(rows.len() as u32);
    let mut cand_start = Vec::with_capacity(owner.len() + 1);
    let mut cand = Vec::with_capacity(10 * owner.len());
    for (i, &f) in owner.iter().enumerate() {
        cand_start.push(cand.len() as u32);
        if (f as usize) < nf {
            let f = f as usize;
            let (s, e) = (rows_start[f] as usize, rows_start[f + 1] as usize);
            // the corners of f that are node i (its owner face contains it): a triangle
            // contains i exactly when its mask has one of these bits
            let own = (0..3).filter(|&k| tris[f][k] == i as u32).fold(0u8, |m, k| m | 1 << k);
            if own != 0 {
                cand.extend(rows[s..e].iter().zip(&masks[s..e]).filter(|&(_, &m)| m & own == 0).map(|(&g, _)| g));
            } else {
                cand.extend(rows[s..e].iter().filter(|&&g| !tris[g as usize].contains(&(i as u32))));
            }
        }
    }
    cand_start.push(cand.len() as u32);
    (edge_pairs, cand_start, cand, inc)
}

impl IntersectionChecker {
    /// Sets up the checker for a front and the boundary triangles of `surface` whose patch has
    /// `walls[patch] == false` (the caller passes the walls, which are the front, together with
    /// the slip planes, which are checked in 2D).
    pub fn new(surface: &SurfaceMesh, walls: &[bool], front: &Front, proximity: f64) -> Self {
        let nn = front.num_nodes();
        let mut points = front.node_pos.clone();
        let mut extra = vec![u32::MAX; surface.points.len()];
        let mut tris: Vec<[u32; 3]> = front.faces.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect();
        for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
            if walls[p.idx()] {
                continue;
            }
            let mut ids = [0u32; 3];
            for k in 0..3 {
                let v = t[k].idx();
                let n = front.vertex_node[v];
                ids[k] = if n.is_some() {
                    n.0
                } else {
                    if extra[v] == u32::MAX {
                        extra[v] = points.len() as u32;
                        points.push(surface.points[v]);
                    }
                    extra[v]
                };
            }
            tris.push(ids);
        }
        // Internal triangle order: front faces, then boundary triangles, each part sorted along
        // a Morton curve of the centroids, so that the pairs of the broad phase touch nearby
        // memory. The results are per node and do not depend on the order.
        let nf = front.num_faces();
        let orig_tris = tris.clone();
        let order = morton_order(&points, &tris, nf);
        let tris: Vec<[u32; 3]> = order.iter().map(|&t| orig_tris[t as usize]).collect();
        let mut new_id = vec![0u32; order.len()];
        for (k, &t) in order.iter().enumerate() {
            new_id[t as usize] = k as u32;
        }
        let owner: Vec<u32> =
            (0..nn).map(|i| front.node_faces.row(i).first().map_or(u32::MAX, |&f| new_id[f as usize])).collect();
        let mut owned_start = vec![0u32; nf + 1];
        for &f in &owner {
            if f != u32::MAX {
                owned_start[f as usize + 1] += 1;
            }
        }
        for f in 0..nf {
            owned_start[f + 1] += owned_start[f];
        }
        let mut fill = owned_start.clone();
        let mut owned = vec![0u32; owned_start[nf] as usize];
        for (i, &f) in owner.iter().enumerate() {
            if f != u32::MAX {
                owned[fill[f as usize] as usize] = i as u32;
                fill[f as usize] += 1;
            }
        }
        let boxes: Vec<Aabb> = tris.iter().map(|t| Aabb::from_points(&tri_of(&points, *t))).collect();
        // The tree is refitted to the skins and only enumerates pairs and answers box queries:
        // a Morton-order tree does that about as well as an SAH one (same instruction counts
        // for the checks on ONERA M6) and builds several times faster. Its shape changes no
        // result.
        let bvh = Bvh::build_with(&boxes, BuildMethod::Morton).ok();
        let refit_map = bvh.as_ref().map(Bvh::refit_map).unwrap_or_default();
        let (edge_pairs, cand_start, cand, inc) = adjacent_pairs(&tris, nf, points.len(), &owner);
        let ntris = tris.len();
        let point_skin: Vec<Aabb> = points.iter().map(|p| Aabb::from_points(&[*p])).collect();
        Self {
            num_nodes: nn,
            num_front_faces: nf,
            old_points: points.clone(),
            points,
            tris,
            orig_tris,
            owner,
            owned_start,
            owned,
            inc,
            bvh,
            refit_map,
            proximity,
            flag: Vec::new(),
            face_moves: vec![false; ntris],
            point_box: point_skin.clone(),
            box_tree: vec![Aabb::EMPTY; ntris],
            pairs: Vec::new(),
            edge_pairs,
            cand_start,
            cand,
            point_skin,
            skin: boxes,
            skin_pairs: Vec::new(),
            skins_valid: false,
            violated: Vec::new(),
            changed: Vec::new(),
            in_changed: vec![false; ntris],
            skin_rebuilds: [0; 2],
            near_mask: vec![0; nn],
            dirty: Vec::new(),
            in_dirty: vec![false; nn],
            skin_ahead: SKIN_AHEAD,
            recheck: false,
            last_moving: Vec::new(),
            last_step: Vec::new(),
            in_stale: vec![false; ntris],
            stale: Vec::new(),
            rechecks: 0,
        }
    }

    /// Tells the checker that after the layer about to be checked, at most `left` layers
    /// follow, their steps growing by about `growth` each: a new node skin then reaches only
    /// as far ahead as those layers go, `min(SKIN_AHEAD, growth + growth² + … + growth^left)`
    /// current steps (no reach for the last layer), which keeps the skin list of the last
    /// layers, where the steps are largest, short. A node that goes further gets a new skin
    /// as usual. The skins only decide which pairs are kept in the list, never which pairs
    /// are tested, so this changes no result.
    pub fn set_layers_left(&mut self, left: u32, growth: f64) {
        let g = if growth >= 1.0 { growth } else { 1.0 };
        let (mut reach, mut s) = (0.0, 1.0);
        for _ in 0..left {
            s *= g;
            reach += s;
            if reach >= SKIN_AHEAD {
                break;
            }
        }
        self.skin_ahead = if reach < SKIN_AHEAD { reach } else { SKIN_AHEAD };
    }

    /// Appends `(node, reason)` for moving nodes whose tentative images `img` make the front
    /// intersect itself or the boundary, sweep through a face, or come too close to one.
    ///
    /// The broad phase (the listed pairs of the skin list whose boxes overlap, see
    /// [`IntersectionChecker::update_skins`]) collects the candidate pairs with a moving face
    /// into a reused buffer; the exact narrow phase then runs
    /// over the pairs in parallel chunks. A node's flag is the maximum over its tests
    /// (2 intersection, 1 proximity), merged with `fetch_max`, so the result does not depend
    /// on the thread count or the order of the pairs.
    ///
    /// A re-check of the same layer (no commit in between) in which nodes only stopped, the
    /// others keeping their images and steps, tests only the pairs with a triangle that has a
    /// corner stopped since the last check: every test reads only its triangles' corners (their
    /// points, moving flags and steps), so any other test gives what it gave in the last check,
    /// and that raised nothing on a node still moving (a raised node is stopped, and a test
    /// raises only its triangles' corners). The flags, so the stops, are those of a full check.
    pub fn check_layer(
        &mut self,
        front: &Front,
        img: &[[f64; 3]],
        moving: &[bool],
        stops: &mut Vec<(usize, StopReason)>,
    ) {
        let again = self.recheck && self.mark_stale(front, img, moving);
        self.recheck = false;
        if !self.prepare_nodes(front, img, moving) || self.update_skins(front, moving).is_none() {
            // the skins no longer hold for these images: rebuild them at the next check
            self.skins_valid = false;
            self.clear_stale();
            return;
        }
        if again {
            self.rechecks += 1;
            self.collect_stale_pairs();
        } else {
            self.collect_pairs();
        }
        self.narrow_phase(front, moving, again);
        self.clear_stale();
        self.recheck = true;
        self.last_moving.clear();
        self.last_moving.extend_from_slice(&moving[..self.num_nodes]);
        self.last_step.clear();
        self.last_step.extend_from_slice(&front.node_step[..self.num_nodes]);
        for (i, f) in self.flag.iter().enumerate() {
            match f.load(Ordering::Relaxed) {
                2 => stops.push((i, StopReason::Intersection)),
                1 => stops.push((i, StopReason::Proximity)),
                _ => {}
            }
        }
    }

    /// The per-node data of a check: the images as points, the nodes whose box left their
    /// skin (`violated`: a moving node's `seg_r`, another node's committed position) and the
    /// moving faces. `false` when the check is skipped: no tree, or a node of a triangle with a
    /// non-finite committed position or (moving) `seg_r` box (the checks in which a triangle
    /// of the front or the boundary gets an invalid tree box, e.g. for an infinite image).
    #[inline(never)]
    fn prepare_nodes(&mut self, front: &Front, img: &[[f64; 3]], moving: &[bool]) -> bool {
        let nn = self.num_nodes;
        self.points[..nn].copy_from_slice(&img[..nn]);
        if self.bvh.is_none() {
            return false;
        }
        self.violated.clear();
        let mut valid = true;
        let (old, pts, step, prox) = (&self.old_points, &self.points, &front.node_step, self.proximity);
        for i in 0..nn {
            if self.owner[i] == u32::MAX {
                continue;
            }
            let sk = &self.point_skin[i];
            let inside = if moving[i] {
                // `owned_at(..).seg_r` with comparisons that do not branch
                let (x, y, r) = (&old[i], &pts[i], (prox * step[i]).max(0.0));
                let (mut ok, mut ins) = (true, true);
                let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
                for k in 0..3 {
                    lo[k] = f64::INFINITY.min(x[k]).min(y[k]) - r;
                    hi[k] = f64::NEG_INFINITY.max(x[k]).max(y[k]) + r;
                    ok &= lo[k].is_finite() & hi[k].is_finite() & (lo[k] <= hi[k]);
                    ins &= (sk.min[k] <= lo[k]) & (hi[k] <= sk.max[k]);
                }
                valid &= ok;
                self.point_box[i] = Aabb { min: lo, max: hi };
                ins
            } else {
                let x = &old[i];
                let (mut ok, mut ins) = (true, true);
                for k in 0..3 {
                    ok &= x[k].is_finite();
                    ins &= (x[k] >= sk.min[k]) & (x[k] <= sk.max[k]);
                }
                valid &= ok;
                self.point_box[i] = Aabb { min: *x, max: *x };
                ins
            };
            if !inside {
                self.violated.push(i as u32);
            }
        }
        let (tris, nf) = (&self.tris, self.num_front_faces);
        for (f, m) in self.face_moves[..nf].iter_mut().enumerate() {
            let t = tris[f];
            *m = moving[t[0] as usize] || moving[t[1] as usize] || moving[t[2] as usize];
        }
        valid
    }

    /// The skin of node `i` for the current check: [`Self::node_skin`] of its segment when it
    /// moves, its committed position otherwise.
    #[inline]
    fn new_point_skin(&self, front: &Front, moving: &[bool], i: usize) -> Aabb {
        if moving[i] {
            Self::node_skin(
                &owned_at(&self.old_points, &self.points, &front.node_step, self.proximity, i),
                front.node_step[i],
                self.skin_ahead,
            )
        } else {
            Aabb::from_points(&[self.old_points[i]])
        }
    }

    /// A new skin of the moving node `o` (with step `step`): its segment, extended
    /// `ahead` times ahead ([`SKIN_AHEAD`] or less, see [`Self::set_layers_left`]), grown by
    /// its proximity radius and [`SKIN_MARGIN`] steps; no margin when `ahead` is 0 (the last
    /// layer: no later layer turns the directions, and the skin is about `seg_r`); `seg_r`
    /// itself when that overflows or misses `seg_r`.
    #[inline]
    fn node_skin(o: &Owned, step: f64, ahead: f64) -> Aabb {
        let (x, y) = (o.x, o.y);
        let mut sk = o.seg;
        sk.grow(&[0, 1, 2].map(|k| y[k] + ahead * (y[k] - x[k])));
        let margin = if ahead > 0.0 { SKIN_MARGIN } else { 0.0 };
        let m = o.r.max(0.0) + margin * step;
        let sk = if m.is_finite() { sk.inflated(m.max(0.0)) } else { sk };
        if sk.is_valid() && box_contains(&sk, &o.seg_r) {
            sk
        } else {
            o.seg_r
        }
    }

    /// Brings the skins, the skin list and the near masks up to date with the current check:
    /// afterwards every moving node's `seg_r` lies in its skin, every triangle's skin is the
    /// union of its corners', `skin_pairs` holds every unordered pair of triangles sharing no
    /// vertex whose skins overlap, once each, and the near masks match the skins.
    ///
    /// A moving node whose `seg_r` left its skin gets a new one ([`Self::node_skin`]); the
    /// triangles at it get new skins, their old pairs are dropped and their new ones are the
    /// triangles whose skins overlap the new skin (a query of the refitted skin tree; a pair
    /// of two changed triangles is added from the smaller id). Pairs of two unchanged
    /// triangles keep their membership. Many changed triangles (or the first check) rebuild
    /// everything instead, every node's skin included. Only closed-box comparisons decide: no
    /// pair is missed. `None` when the tree cannot take the skins (the check is skipped).
    #[inline(never)]
    fn update_skins(&mut self, front: &Front, moving: &[bool]) -> Option<()> {
        let nn = self.num_nodes;
        let ntris = self.tris.len();
        let full = if !self.skins_valid {
            true
        } else {
            if self.violated.is_empty() {
                return Some(());
            }
            self.changed.clear();
            for &i in &self.violated {
                for &f in self.inc.row(i as usize) {
                    if !self.in_changed[f as usize] {
                        self.in_changed[f as usize] = true;
                        self.changed.push(f);
                    }
                }
            }
            let full = self.changed.len() * FULL_REBUILD_DIVISOR > ntris;
            if full {
                for &f in &self.changed {
                    self.in_changed[f as usize] = false;
                }
            }
            full
        };
        let triangle_skin =
            |ps: &[Aabb], t: [u32; 3]| ps[t[0] as usize].union(&ps[t[1] as usize]).union(&ps[t[2] as usize]);
        if full {
            for i in 0..nn {
                self.point_skin[i] = self.new_point_skin(front, moving, i);
            }
            let (tris, point_skin) = (&self.tris, &self.point_skin);
            for (s, t) in self.skin.iter_mut().zip(tris) {
                *s = triangle_skin(point_skin, *t);
            }
            let bvh = self.bvh.as_mut()?;
            bvh.refit(&self.skin).ok()?;
            self.skin_rebuilds[0] += 1;
            let pairs = &mut self.skin_pairs;
            pairs.clear();
            bvh.for_each_overlapping_pair(|a, b| {
                if !share_vertex(tris[a as usize], tris[b as usize]) {
                    pairs.push((a, b));
                }
            });
            for i in 0..nn {
                self.near_mask[i] = self.mask_of(i);
            }
            self.skins_valid = true;
            return Some(());
        }
        for k in 0..self.violated.len() {
            let i = self.violated[k] as usize;
            self.point_skin[i] = self.new_point_skin(front, moving, i);
        }
        let (tris, point_skin) = (&self.tris, &self.point_skin);
        for &f in &self.changed {
            self.skin[f as usize] = triangle_skin(point_skin, tris[f as usize]);
        }
        let bvh = self.bvh.as_mut()?;
        bvh.refit_some(&mut self.refit_map, &self.changed, &self.skin).ok()?;
        self.skin_rebuilds[1] += 1;
        let in_c = &self.in_changed;
        self.skin_pairs.retain(|&(a, b)| !in_c[a as usize] && !in_c[b as usize]);
        for &f in &self.changed {
            let tf = tris[f as usize];
            let pairs = &mut self.skin_pairs;
            bvh.query_aabb(&self.skin[f as usize], |g| {
                if g != f && (!in_c[g as usize] || f < g) && !share_vertex(tf, tris[g as usize]) {
                    pairs.push((f, g));
                }
            });
        }
        // the masks to redo: the violated nodes' rows, and the rows holding a changed triangle
        // (`cand` rows are triangles sharing a vertex with the owner face)
        self.dirty.clear();
        for &i in &self.violated {
            if !self.in_dirty[i as usize] {
                self.in_dirty[i as usize] = true;
                self.dirty.push(i);
            }
        }
        let nf = self.num_front_faces;
        for &g in &self.changed {
            for &c in &self.tris[g as usize] {
                for &h in self.inc.row(c as usize) {
                    if (h as usize) < nf {
                        let h = h as usize;
                        for &i in &self.owned[self.owned_start[h] as usize..self.owned_start[h + 1] as usize] {
                            if !self.in_dirty[i as usize] {
                                self.in_dirty[i as usize] = true;
                                self.dirty.push(i);
                            }
                        }
                    }
                }
            }
        }
        for k in 0..self.dirty.len() {
            let i = self.dirty[k] as usize;
            self.near_mask[i] = self.mask_of(i);
            self.in_dirty[i] = false;
        }
        for &f in &self.changed {
            self.in_changed[f as usize] = false;
        }
        Some(())
    }

    /// The near mask of node `i` for the current skins.
    #[inline]
    fn mask_of(&self, i: usize) -> u64 {
        let ns = &self.point_skin[i];
        let row = &self.cand[self.cand_start[i] as usize..self.cand_start[i + 1] as usize];
        let mut m = 0u64;
        for (j, &g) in row.iter().take(64).enumerate() {
            if ns.overlaps(&self.skin[g as usize]) {
                m |= 1 << j;
            }
        }
        m
    }

    /// For a re-check: whether only stops happened since the last check (every moving node
    /// moved then, with the same image and step); if so, marks the triangles at the nodes
    /// stopped since (`in_stale`, `stale`).
    fn mark_stale(&mut self, front: &Front, img: &[[f64; 3]], moving: &[bool]) -> bool {
        let nn = self.num_nodes;
        if self.last_moving.len() != nn || self.last_step.len() != nn {
            return false;
        }
        let same = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| a[k].to_bits() == b[k].to_bits());
        for i in 0..nn {
            if moving[i]
                && !(self.last_moving[i]
                    && same(img[i], self.points[i])
                    && front.node_step[i].to_bits() == self.last_step[i].to_bits())
            {
                return false;
            }
        }
        for i in 0..nn {
            if self.last_moving[i] && !moving[i] {
                for &f in self.inc.row(i) {
                    if !self.in_stale[f as usize] {
                        self.in_stale[f as usize] = true;
                        self.stale.push(f);
                    }
                }
            }
        }
        true
    }

    fn clear_stale(&mut self) {
        for &f in &self.stale {
            self.in_stale[f as usize] = false;
        }
        self.stale.clear();
    }

    /// [`Self::collect_pairs`] for a re-check: only the pairs with a stale triangle, found by
    /// a query of the skin tree per stale triangle (the skins contain the tree boxes; a pair of
    /// two stale triangles from the smaller id).
    fn collect_stale_pairs(&mut self) {
        self.fill_box_tree();
        let tris = &self.tris;
        self.pairs.clear();
        let Some(bvh) = self.bvh.as_ref() else { return };
        let (bt, fm, st, pairs) = (&self.box_tree, &self.face_moves, &self.in_stale, &mut self.pairs);
        for &f in &self.stale {
            let (fi, tf) = (f as usize, tris[f as usize]);
            bvh.query_aabb(&self.skin[fi], |g| {
                let gi = g as usize;
                if g != f
                    && (!st[gi] || f < g)
                    && (fm[fi] | fm[gi])
                    && bt[fi].overlaps(&bt[gi])
                    && !share_vertex(tf, tris[gi])
                {
                    pairs.push((f.min(g), f.max(g)));
                }
            });
        }
    }

    /// Every triangle's tree box, the union of its corners' point boxes (finite in a check
    /// that gets this far), in one pass in internal order.
    fn fill_box_tree(&mut self) {
        let (tris, pb) = (&self.tris, &self.point_box);
        for (b, t) in self.box_tree.iter_mut().zip(tris) {
            *b = union3_finite(&pb[t[0] as usize], &pb[t[1] as usize], &pb[t[2] as usize]);
        }
    }

    /// The candidate pairs of the skin list (a moving face, overlapping tree boxes) into
    /// `pairs`. Every triangle's tree box is computed first, in one pass in internal order
    /// (the point boxes are finite in a check that gets this far): the listed pairs reach
    /// most triangles, several times each.
    #[inline(never)]
    fn collect_pairs(&mut self) {
        self.fill_box_tree();
        let (bt, fm, pairs) = (&self.box_tree, &self.face_moves, &mut self.pairs);
        pairs.clear();
        // a plain loop (the filtered `extend` compiles to a slower loop in some builds)
        for &(a, b) in &self.skin_pairs {
            let (i, j) = (a as usize, b as usize);
            if (fm[i] | fm[j]) && bt[i].overlaps(&bt[j]) {
                pairs.push((a, b));
            }
        }
    }

    /// The exact tests of a check (fixed lists, the near masks, `pairs`) into `flag`.
    #[inline(never)]
    fn narrow_phase(&mut self, front: &Front, moving: &[bool], stale_only: bool) {
        let nn = self.num_nodes;
        let nf = self.num_front_faces;
        self.flag.clear();
        self.flag.resize_with(nn, || AtomicU8::new(0));
        let (pts, old, tris) = (&self.points, &self.old_points, &self.tris);
        let (flag, face_moves) = (&self.flag, &self.face_moves);
        let (point_box, box_tree) = (&self.point_box, &self.box_tree);
        let (owned_start, owned) = (&self.owned_start, &self.owned);
        let (step, prox) = (&front.node_step, self.proximity);
        let own_of = |i: usize| owned_at(old, pts, step, prox, i);
        let raise = |i: usize, v: u8| {
            flag[i].fetch_max(v, Ordering::Relaxed);
        };
        // the node tests of the moving node `o` against triangle g (not containing it)
        let node_test = |o: &Owned, g: usize| {
            // g's tree box contains its old and new box, and seg ⊂ seg_r: without an overlap
            // neither box test below can pass (one box read instead of six points)
            if !o.seg_r.overlaps(&box_tree[g]) {
                return;
            }
            let tg = tris[g];
            let new_g = tri_of(pts, tg);
            let old_g = tri_of(old, tg);
            let new_box = Aabb::from_points(&new_g);
            let old_box = Aabb::from_points(&old_g);
            if !o.seg_r.overlaps(&new_box) && !o.seg.overlaps(&old_box) {
                return;
            }
            let i = o.node as usize;
            let fl = flag[i].load(Ordering::Relaxed);
            if fl == 2 {
                return;
            }
            let (x, y, r, seg_box) = (o.x, o.y, o.r, o.seg);
            // box prefilters (closed boxes: exact, never reject a real contact)
            if (seg_box.overlaps(&new_box) && segment_intersects_triangle(&x, &y, &new_g[0], &new_g[1], &new_g[2]))
                || (seg_box.overlaps(&old_box) && segment_intersects_triangle(&x, &y, &old_g[0], &old_g[1], &old_g[2]))
            {
                raise(i, 2);
                return;
            }
            if r > 0.0 && fl == 0 && new_box.distance_squared(&y) <= r * r {
                let q = closest_point_on_triangle(&y, &new_g);
                let d = sub(q, y);
                let d2 = dot(d, d);
                if d2 <= r * r && approaching(front, i, g < nf, tg, &new_g, &old_g, &x, &y, d2.sqrt()) {
                    raise(i, 1);
                }
            }
        };
        // node tests of face f's owned moving nodes against triangle g
        let node_tests = |f: usize, g: usize| {
            let tg = tris[g];
            for &n in &owned[owned_start[f] as usize..owned_start[f + 1] as usize] {
                if moving[n as usize] && !tg.contains(&n) {
                    node_test(&own_of(n as usize), g);
                }
            }
        };
        // a moved pair meeting improperly: stop the moving nodes of its moving faces
        let stop_pair = |a: usize, b: usize| {
            for f in [a, b] {
                if f < nf && face_moves[f] {
                    for &n in &tris[f] {
                        if moving[n as usize] {
                            raise(n as usize, 2);
                        }
                    }
                }
            }
        };
        // the union of the `seg_r` boxes of face f's owned moving nodes (empty for none)
        let own_box = |f: usize| {
            let mut ob = Aabb::EMPTY;
            if f < nf {
                for &n in &owned[owned_start[f] as usize..owned_start[f + 1] as usize] {
                    if moving[n as usize] {
                        ob = ob.union(&point_box[n as usize]);
                    }
                }
            }
            ob
        };
        // a pair from the tree (sharing no vertex)
        let pair_test = |a: usize, b: usize| {
            let (na, nb) = (Aabb::from_points(&tri_of(pts, tris[a])), Aabb::from_points(&tri_of(pts, tris[b])));
            if na.overlaps(&nb) && triangles_meet_improperly(pts, tris[a], tris[b], 0) {
                stop_pair(a, b);
            }
            // conservative box prefilter (closed boxes), then the exact tests
            // a node test of g needs `seg_r ∩ new box(g)` or `seg ∩ old box(g)`, and
            // seg ⊂ seg_r ⊂ own box: both imply that the own box meets g's swept box
            let swept = |g: usize, ng: &Aabb| Aabb::from_points(&tri_of(old, tris[g])).union(ng);
            if a < nf && own_box(a).overlaps(&swept(b, &nb)) {
                node_tests(a, b);
            }
            if b < nf && own_box(b).overlaps(&swept(a, &na)) {
                node_tests(b, a);
            }
        };
        // The adjacent pairs, from the fixed lists: the same tests as for the tree's pairs.
        // Two triangles sharing two vertices have overlapping new boxes (both contain those
        // points): the box gate of the tree's pairs always passes and is left out.
        // The hinge test's `orient3d` runs behind one static bound for the check: after
        // `update_skins` every point of a triangle (old and new position) lies in its point
        // skin, so in the root box of the skin tree, and any coordinate difference between
        // them is at most that box's extent ([`orient3d_semi_static_bound`] of its corners;
        // NaN, i.e. always the filtered test, when there is no tree or the extents are out of
        // the bound's range). The sign is exact either way.
        let hinge_bound = self
            .bvh
            .as_ref()
            .and_then(Bvh::root_aabb)
            .map_or(f64::NAN, |r| orient3d_semi_static_bound(&[r.min, r.max]));
        // in a re-check only the tests with a stale triangle run (see `check_layer`)
        let in_stale = &self.in_stale;
        let stale = |g: usize| !stale_only || in_stale[g];
        self.edge_pairs.par_chunks(PAIR_CHUNK).for_each(|chunk| {
            for e in chunk {
                let (a, b) = (e.a as usize, e.b as usize);
                if !(face_moves[a] || (b < nf && face_moves[b])) || !(stale(a) || stale(b)) {
                    continue;
                }
                let [u, v, p, q] = e.hinge;
                let meet = if u != u32::MAX {
                    orient3d_with_static_bound(
                        &pts[u as usize],
                        &pts[v as usize],
                        &pts[p as usize],
                        &pts[q as usize],
                        hinge_bound,
                    ) == Sign::Zero
                        && mesh_triangles_intersect(&tri_of(pts, tris[a]), tris[a], &tri_of(pts, tris[b]), tris[b])
                } else {
                    triangles_meet_improperly(pts, tris[a], tris[b], e.shared as usize)
                };
                if meet {
                    stop_pair(a, b);
                }
            }
        });
        let (cand_start, cand, near_mask, owner) = (&self.cand_start, &self.cand, &self.near_mask, &self.owner);
        (0..nn).into_par_iter().with_min_len(PAIR_CHUNK).for_each(|i| {
            if !moving[i] || owner[i] == u32::MAX {
                return;
            }
            let row = &cand[cand_start[i] as usize..cand_start[i + 1] as usize];
            let mut m = near_mask[i];
            if m == 0 && row.len() <= 64 {
                return;
            }
            let o = own_of(i);
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                if stale(row[j] as usize) {
                    node_test(&o, row[j] as usize);
                }
            }
            for &g in row.iter().skip(64) {
                if stale(g as usize) {
                    node_test(&o, g as usize);
                }
            }
        });
        self.pairs.par_chunks(PAIR_CHUNK).for_each(|chunk| {
            for &(a, b) in chunk {
                pair_test(a as usize, b as usize);
            }
        });
    }

    /// Called after a layer is committed: the old positions follow the front.
    pub fn commit_layer(&mut self, front: &Front) {
        self.recheck = false;
        // (the next check finds any committed position outside its node's skin)
        let nn = self.num_nodes;
        self.old_points[..nn].copy_from_slice(&front.node_pos[..nn]);
    }

    /// The committed front and the boundary (for the gap rays): the points and the triangles,
    /// whose ids below [`IntersectionChecker::num_front_faces`] are front faces.
    pub fn committed_mesh(&self) -> (&[[f64; 3]], &[[u32; 3]]) {
        (&self.old_points, &self.orig_tris)
    }

    /// Number of front faces (triangle ids below this are front faces).
    pub fn num_front_faces(&self) -> usize {
        self.num_front_faces
    }
}

#[cfg(test)]
mod tests;
