//! Weighted Laplacian smoothing of the marching directions (Ye et al. 2020 §4.2;
//! algorithms.md §2), constrained so that it never breaks visibility.
//!
//! `N_i ← normalize((1−ω) N_i + ω Σ_j w_ij N_j / Σ_j w_ij)`, Jacobi, with
//! `k_ij = d_ij / mean_l d_il` and `w_ij = k_ij^e` at convex, `k_ij^{−e}` at concave and 1 at
//! flat and saddle centre nodes (e = 2 in the paper). After every iteration a node whose new
//! direction is not visible from its manifold (with the margin), or tilts more than
//! `smoothing_max_angle_deg` from a manifold normal (unless it started so), keeps its
//! previous one.
//! After the first [`GLOBAL_ITERS`] iterations only the nodes near strongly concave ones go
//! on, with a larger relaxation and proportionally fewer iterations
//! ([`LayerTuning::near_concave_smoothing_step`]); the global iterations may likewise take a
//! larger step and fewer iterations ([`LayerTuning::global_smoothing_step`], off by default).
//! Stopped nodes neither move nor contribute. The weights are computed once per layer, so an
//! iteration costs one weighted sum and one visibility test per node.
//! The full smoothing runs every [`LayerTuning::direction_smoothing_period`] layers; the
//! layers between carry its change over and repair it with a few global iterations
//! ([`reuse_smoothing`]).

use rayon::prelude::*;
use strata_mesh::geom::{add, dist, dot, normalize, scale, sub};
use strata_mesh::NodeId;

use crate::classify::FrontGeometry;
use crate::front::{Front, NodeClass};
use crate::params::LayerTuning;

/// Convergence tolerance on `1 − cos(change)` per iteration (about 0.1°, algorithms.md §2).
pub const SMOOTH_TOL: f64 = 1.5e-6;

/// Iterations over all nodes; later ones only near concave and saddle nodes.
pub const GLOBAL_ITERS: u32 = 10;
/// Rings around strongly concave nodes that keep smoothing after [`GLOBAL_ITERS`].
pub const CONCAVE_RINGS: usize = 10;
/// A work list longer than `1 / DENSE_WORK_DIVISOR` of the nodes is put in node order by a
/// scan of its marks (linear in the node count), a shorter one by sorting it (`k log k`).
/// 8 here (the smoothing's long near-concave phase has many mid-sized lists, cheaper to sort);
/// the log-α smoothing of the distances, with few and mostly dense lists, uses
/// [`crate::distances::DENSE_STEP_WORK_DIVISOR`].
pub const DENSE_WORK_DIVISOR: usize = 8;
/// When more than `1 / REACH_DIVISOR` of the nodes are within reach of the sweep (see
/// [`smooth_impl`]), every active node's row is built instead: the search for the reach then
/// costs more than the rows it would spare (about half a row per node searched).
pub const REACH_DIVISOR: usize = 2;
/// A node with an incident fluid angle below this (degrees) is strongly concave.
pub const STRONG_CONCAVE_DEG: f64 = 150.0;

/// Per-node work arrays of [`smooth_directions_with`], kept across layers so that the layer
/// loop allocates (and the allocator maps and faults in) them once, not once per layer.
#[derive(Clone, Debug, Default)]
pub struct SmoothScratch {
    floor: Vec<f64>,
    /// Per node, what its update reads besides the iterate (one cache line).
    node: Vec<NodeRow>,
    near_concave: Vec<bool>,
    ring: Vec<usize>,
    next_ring: Vec<usize>,
    row_w: Vec<(u32, f64)>,
    smoothable: Vec<bool>,
    terms: Vec<(u32, f64)>,
    d_nb: Vec<f64>,
    changed_list: Vec<u32>,
    in_work: Vec<bool>,
    /// Per node, the last iteration (counted from 1) in which it changed.
    stamp: Vec<u32>,
    work: Vec<u32>,
    /// The smoothable nodes after [`GLOBAL_ITERS`], in node order.
    cands: Vec<u32>,
    res: Vec<([f64; 3], f64)>,
    /// Per node, what the last full smoothing changed: its smoothed minus its initial
    /// direction (zero where it kept the initial one); see [`reuse_smoothing`].
    corr: Vec<[f64; 3]>,
    /// Per node, whether the iterations can reach it (its row is built); see [`RowScope`].
    reach: Vec<bool>,
    /// The nodes the sweep may start at, in node order (before the smoothable test).
    seeds: Vec<u32>,
    /// For full and for repair layers: the seed count when the last search for the reach
    /// went beyond its cap (`None` when it did not); the search is skipped until the seeds
    /// are halved. A cost guess only: the result does not depend on it.
    overflow: [Option<usize>; 2],
}

/// Which nodes get their row built: the plain path builds every active node's row; the
/// default only those the iterations can reach (same result, see [`smooth_impl`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowScope {
    /// The active nodes within reach of the sweep.
    Reach,
    /// Every active node (the plain path, for the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    All,
}

/// Per node, packed for the update: the initial direction, the cosine of its slack, and its
/// row: `uniform` the common weight of a row of all `node_nbrs` (weights 1, all active; then
/// `start..end` is the node's `node_nbrs` range), or 0 when the row is `terms[start..end]`.
#[derive(Clone, Copy, Debug, Default)]
struct NodeRow {
    init: [f64; 3],
    cos_slack: f64,
    uniform: f64,
    start: u32,
    end: u32,
}

/// What the updates of one layer's smoothing read besides the iterate: the rows (weights
/// scaled by ω), per node its [`NodeRow`] and the floor of its visibility (see
/// [`smooth_directions_prepared`]), and the front's neighbours, faces and face normals.
struct Rows<'a> {
    w: f64,
    node: &'a [NodeRow],
    terms: &'a [(u32, f64)],
    nbrs: &'a [NodeId],
    floor: &'a [f64],
    face_off: &'a [u32],
    faces: &'a [u32],
    face_normal: &'a [[f64; 3]],
}

impl Rows<'_> {
    /// Whether node i may take the direction `cand` (unit): visible with the floor.
    #[inline(always)]
    fn accepts(&self, i: usize, r: &NodeRow, cand: [f64; 3]) -> bool {
        accepts_with(r, self.floor, self.face_off, self.faces, self.face_normal, i, cand)
    }

    /// `acc` plus node i's row applied to the iterate (its neighbours' directions times their
    /// weights, added in row order).
    #[inline(always)]
    fn add_row(&self, mut acc: [f64; 3], r: &NodeRow, dirs: &[[f64; 3]]) -> [f64; 3] {
        let u = r.uniform;
        let (a, b) = (r.start as usize, r.end as usize);
        if u != 0.0 {
            for j in &self.nbrs[a..b] {
                acc = add(acc, scale(dirs[j.idx()], u));
            }
        } else {
            for &(j, wk) in &self.terms[a..b] {
                acc = add(acc, scale(dirs[j as usize], wk));
            }
        }
        acc
    }

    /// One Jacobi update of node i from the iterate `dirs`:
    /// (new direction, 1 − cos(change)), the change 0 when the old direction is kept; the node
    /// changed when that exceeds the iteration's tolerance.
    /// Only called on the work list (smoothable, and changed or next to a changed node).
    #[inline(always)]
    fn update(&self, i: usize, dirs: &[[f64; 3]]) -> ([f64; 3], f64) {
        let r = &self.node[i];
        let old = dirs[i];
        let acc = self.add_row(scale(old, 1.0 - self.w), r, dirs);
        let Some(cand) = normalize(acc) else { return (old, 0.0) };
        if self.accepts(i, r, cand) {
            let c = 1.0 - dot(cand, old);
            (cand, c)
        } else {
            (old, 0.0)
        }
    }

    /// [`Rows::update`] with f times the relaxation ω (f·ω ≤ 1); when that direction is not
    /// accepted, the plain step's (a node at the edge of its visible set creeps along it as
    /// with the plain steps, instead of stopping at the first long step that leaves it).
    #[inline(always)]
    fn update_long(&self, i: usize, dirs: &[[f64; 3]], f: f64) -> ([f64; 3], f64) {
        let r = &self.node[i];
        let old = dirs[i];
        // ω × the weighted mean of the neighbours
        let nb = self.add_row([0.0; 3], r, dirs);
        for g in [f, 1.0] {
            if let Some(cand) = normalize(add(scale(old, 1.0 - self.w * g), scale(nb, g))) {
                if self.accepts(i, r, cand) {
                    return (cand, 1.0 - dot(cand, old));
                }
            }
        }
        (old, 0.0)
    }
}

/// Smooths `front.node_dir` of the active nodes in place.
pub fn smooth_directions(front: &mut Front, geo: &FrontGeometry, t: &LayerTuning) {
    smooth_directions_with(front, geo, t, &mut SmoothScratch::default());
}

/// [`smooth_directions`] with caller-owned work arrays (same result for any `scratch`).
pub fn smooth_directions_with(front: &mut Front, geo: &FrontGeometry, t: &LayerTuning, scratch: &mut SmoothScratch) {
    let m0: Vec<f64> = (0..front.num_nodes())
        .map(|i| {
            if !front.is_active(i) {
                return 0.0;
            }
            let d0 = front.node_dir[i];
            front.node_faces.row(i).iter().map(|&f| dot(d0, geo.face_normal[f as usize])).fold(f64::INFINITY, f64::min)
        })
        .collect();
    smooth_directions_prepared(front, geo, t, scratch, &m0);
}

/// [`smooth_directions_with`] given, per active node `i`, `min_dot[i]` = the smallest
/// `front.node_dir[i] · n_f` over its faces `f` in `node_faces` order (as
/// [`crate::directions::min_dot`] folds it; the layer loop has it from the direction pass).
pub fn smooth_directions_prepared(
    front: &mut Front,
    geo: &FrontGeometry,
    t: &LayerTuning,
    scratch: &mut SmoothScratch,
    min_dot: &[f64],
) {
    smooth_impl(front, geo, t, scratch, min_dot, None, RowScope::Reach);
}

/// The smoothing, or with `repair = Some(k)` the layers between two full smoothings: the
/// rows as for a full one, the last full smoothing's change carried over to each node
/// (see [`reuse_smoothing`]), then `k` global iterations from there.
///
/// With [`RowScope::Reach`] only the rows the iterations can read are built: those of the
/// nodes within `g` rings (through any node) of the sweep's start, `g` the number of global
/// iterations, and of the near-concave nodes. The work list of iteration `t` (counted from 0)
/// is made of smoothable nodes next to (or equal to) nodes changed in iteration `t − 1`, which
/// were on its work list, so by induction it lies within `t + 1` rings of the start; after the
/// global iterations it lies among the near-concave nodes. A node beyond reach is never read,
/// and its row (or whether it is smoothable) decides nothing: same bits as
/// [`RowScope::All`].
fn smooth_impl(
    front: &mut Front,
    geo: &FrontGeometry,
    t: &LayerTuning,
    scratch: &mut SmoothScratch,
    min_dot: &[f64],
    repair: Option<u32>,
    scope: RowScope,
) {
    let nn = front.num_nodes();
    let w = t.direction_smoothing_weight;
    if t.direction_smoothing_iters == 0 || w == 0.0 {
        scratch.corr.clear();
        return;
    }
    let SmoothScratch {
        floor,
        node,
        near_concave,
        ring,
        next_ring,
        row_w,
        smoothable,
        terms,
        d_nb,
        changed_list,
        in_work,
        stamp,
        work,
        cands,
        res,
        corr,
        reach,
        seeds,
        overflow,
    } = scratch;
    let (sin_margin, sin_cap) = sin_margin_and_cap(t);
    // Only the rows built below are ever read (the work lists' nodes, the seeds, the change
    // of reached nodes), and a build sets every field: the arrays keep the last layer's
    // values elsewhere instead of being refilled.
    if floor.len() != nn || node.len() != nn {
        floor.clear();
        floor.resize(nn, sin_margin);
        node.clear();
        node.resize(nn, NodeRow::default());
    }
    // After GLOBAL_ITERS iterations only the nodes within CONCAVE_RINGS rings of a strongly
    // concave edge go on: that is where the long fan pays off; elsewhere (including the mildly
    // concave diagonals of triangulated convex surfaces) extra iterations only cost time.
    // Breadth-first from the strongly concave nodes, CONCAVE_RINGS rings through any node:
    // the cost follows the size of the region, not CONCAVE_RINGS sweeps over all nodes.
    // (Not needed by the repair iterations, which are all global.)
    near_concave.clear();
    ring.clear();
    if repair.is_none() {
        near_concave.extend((0..nn).map(|i| front.is_active(i) && geo.phi_min[i] < STRONG_CONCAVE_DEG));
        ring.extend((0..nn).filter(|&i| near_concave[i]));
    }
    grow_rings(front, near_concave, ring, next_ring, CONCAVE_RINGS as u32, usize::MAX);
    let iters = match repair {
        Some(k) => k.min(t.direction_smoothing_iters).min(GLOBAL_ITERS),
        None => t.direction_smoothing_iters,
    };
    // The near-concave iterations take a step f2 times the global one, relaxation f2·ω ≤ 1
    // (f2 ≥ 1), and 1/f2 as many of them: an iteration moves a node f2 times as far towards
    // its neighbours' mean, so f2 of the global steps take about one (for a slowly varying
    // field, (1 − ωλ)^f2 ≈ 1 − f2·ωλ per mode λ of the Laplacian, the modes that dominate
    // after the global iterations), and the fixed points (a direction parallel to its
    // neighbours' weighted mean) are those of any step. A node's change per iteration is then
    // about f2 times the global one: the convergence test compares `1 − cos` (quadratic in
    // the angle) with f2²·SMOOTH_TOL.
    let f2 = step_factor(t.near_concave_smoothing_step, w);
    // The global iterations likewise with the step f1 (relaxation f1·ω ≤ 1) and about 1/f1 as
    // many of them (rounded; see `LayerTuning::global_smoothing_step`).
    let f1 = step_factor(t.global_smoothing_step, w);
    let plain_global = iters.min(GLOBAL_ITERS);
    let g_iters = if f1 > 1.0 { (plain_global as f64 / f1).round().max(1.0) as u32 } else { plain_global };
    let iters =
        if iters > GLOBAL_ITERS { g_iters + ((iters - GLOBAL_ITERS) as f64 / f2).ceil() as u32 } else { g_iters };
    // Where the sweep may start: the active non-flat nodes and, in a repair layer, the active
    // nodes with a change to carry (those that turn out smoothable start it). Then the nodes
    // within reach (see above): `g_iters` rings from there, and the near-concave nodes.
    seeds.clear();
    for i in 0..nn {
        if front.is_active(i)
            && (front.node_class[i] != NodeClass::Flat
                || (repair.is_some() && corr.get(i).is_some_and(|c| *c != [0.0; 3])))
        {
            seeds.push(i as u32);
        }
    }
    let cap = nn / REACH_DIVISOR;
    let last_overflow = &mut overflow[repair.is_some() as usize];
    let mut all =
        scope == RowScope::All || seeds.len() > cap || last_overflow.is_some_and(|s| seeds.len().saturating_mul(2) > s);
    reach.clear();
    if !all {
        reach.resize(nn, false);
        ring.clear();
        for &i in seeds.iter() {
            reach[i as usize] = true;
            ring.push(i as usize);
        }
        let count = seeds.len() + grow_rings(front, reach, ring, next_ring, g_iters, cap - seeds.len());
        if repair.is_none() {
            for (r, &c) in reach.iter_mut().zip(near_concave.iter()) {
                *r |= c;
            }
        }
        // (the near-concave nodes are not counted: few, and most within reach anyway)
        *last_overflow = (count > cap).then_some(seeds.len());
        if count > cap {
            all = true;
            reach.clear();
        }
    } else if scope == RowScope::Reach && seeds.len() > cap {
        *last_overflow = Some(seeds.len());
    }
    // Per active node: the floor of its visibility and the cosine of its slack, and its
    // per-layer weights (0 for stopped neighbours), normalised per row: its terms
    // (neighbour, weight) with a non-zero weight, in neighbour order, or for a row of equal
    // weights over all of `node_nbrs` (the usual flat node) just that weight (`NodeRow`).
    smoothable.clear();
    smoothable.resize(nn, false);
    terms.clear();
    for i in 0..nn {
        if !front.is_active(i) || !(all || reach[i]) {
            continue;
        }
        let r = &mut node[i];
        r.init = front.node_dir[i];
        r.uniform = 0.0;
        (floor[i], r.cos_slack) = floor_and_slack(min_dot[i], sin_margin, sin_cap);
        let nbrs = front.node_nbrs.row(i);
        let pi = front.node_pos[i];
        let e = match front.node_class[i] {
            NodeClass::Convex => t.direction_smoothing_exponent,
            NodeClass::Concave => -t.direction_smoothing_exponent,
            _ => 0.0,
        };
        r.start = terms.len() as u32;
        r.end = r.start;
        if e == 0.0 {
            // Weights 1, each normalised to w / (active neighbours), and no distances: their
            // mean is neither NaN nor 0 at an active node (its face normals are non-zero, so
            // every neighbour, a corner of one of its faces, lies elsewhere; positions are
            // finite). With every neighbour active the row is `node_nbrs` itself.
            let cnt = nbrs.iter().filter(|j| front.is_active(j.idx())).count();
            if cnt > 0 {
                let s = w / cnt as f64;
                smoothable[i] = true;
                if cnt == nbrs.len() && s != 0.0 {
                    r.uniform = s;
                    r.start = front.node_nbrs.offsets[i];
                    r.end = front.node_nbrs.offsets[i + 1];
                } else if s != 0.0 {
                    terms.extend(nbrs.iter().filter(|j| front.is_active(j.idx())).map(|j| (j.0, s)));
                    r.end = terms.len() as u32;
                }
            }
            continue;
        }
        // the distances to the neighbours, computed once per node
        d_nb.clear();
        d_nb.extend(nbrs.iter().map(|j| dist(pi, front.node_pos[j.idx()])));
        let mean_d = d_nb.iter().sum::<f64>() / nbrs.len().max(1) as f64;
        if mean_d.is_nan() || mean_d <= 0.0 {
            continue;
        }
        row_w.clear();
        let mut wsum = 0.0;
        for (k, j) in nbrs.iter().enumerate() {
            if !front.is_active(j.idx()) {
                continue;
            }
            // powf(±2) as products (the default exponent; bit-identical to powf for ±2 is not
            // required, the weights are normalised right after)
            let kk = (d_nb[k] / mean_d).max(1e-6);
            let wij = if e == 2.0 {
                kk * kk
            } else if e == -2.0 {
                1.0 / (kk * kk)
            } else {
                kk.powf(e)
            };
            row_w.push((j.0, wij));
            wsum += wij;
        }
        if wsum > 0.0 {
            let s = w / wsum;
            smoothable[i] = true;
            terms.extend(row_w.iter().map(|&(j, x)| (j, x * s)).filter(|&(_, x)| x != 0.0));
            r.end = terms.len() as u32;
        }
    }
    // Active set: a node is revisited only while it or a neighbour still changes by more than
    // SMOOTH_TOL (Jacobi semantics are kept: every update reads the previous iterate). Each
    // iteration updates only the work list (the changed nodes and their neighbours), so its
    // cost follows the part of the front still moving, not the whole front.
    // The sweep starts at the non-flat nodes; flat ones join when a neighbour changes.
    changed_list.clear();
    if repair.is_some() {
        // Carry the last full smoothing's change over (halved, then quartered, when not
        // accepted). The sweep starts where the full one does (the non-flat nodes) and at the
        // nodes with a change to carry, accepted or not (their neighbours join as in any
        // iteration).
        // (a node that is not a seed has no change to carry and does not start the sweep)
        for &i in seeds.iter() {
            let i = i as usize;
            let c = corr.get(i).copied().unwrap_or([0.0; 3]);
            let carry = c != [0.0; 3];
            if carry {
                let r0 = front.node_dir[i];
                for g in [1.0, 0.5, 0.25] {
                    let Some(cand) = normalize(add(r0, scale(c, g))) else { break };
                    let (fo, fd) = (&front.node_faces.offsets, &front.node_faces.data);
                    if accepts_with(&node[i], floor, fo, fd, &geo.face_normal, i, cand) {
                        front.node_dir[i] = cand;
                        break;
                    }
                }
            }
            if smoothable[i] && (carry || front.node_class[i] != NodeClass::Flat) {
                changed_list.push(i as u32);
            }
        }
    } else {
        changed_list.extend(seeds.iter().copied().filter(|&i| smoothable[i as usize]));
    }
    in_work.clear();
    in_work.resize(nn, false);
    work.clear();
    let min_chunk = 1024;
    let (nbr_off, nbr_data) = (&front.node_nbrs.offsets[..], &front.node_nbrs.data[..]);
    let rows = Rows {
        w,
        node,
        terms,
        nbrs: nbr_data,
        floor,
        face_off: &front.node_faces.offsets,
        faces: &front.node_faces.data,
        face_normal: &geo.face_normal,
    };
    // local slices: the marks and lists are written through them without reloading the
    // vectors' pointers after every byte store
    let smoothable = &mut smoothable[..];
    let in_work = &mut in_work[..];
    // `stamp[i] == cur`: node i changed in the previous iteration (or starts the sweep)
    stamp.clear();
    stamp.resize(nn, 0);
    let stamp = &mut stamp[..];
    let mut cur = 1u32;
    for &c in changed_list.iter() {
        stamp[c as usize] = cur;
    }
    for it in 0..iters {
        // the step factor of this iteration, and whether it is a long one
        let f = if it < g_iters { f1 } else { f2 };
        let long = f > 1.0;
        let tol = SMOOTH_TOL * f * f;
        if it == g_iters {
            // Later iterations only near strongly concave nodes (the others keep their
            // direction and count as unchanged).
            for (s, &c) in smoothable.iter_mut().zip(near_concave.iter()) {
                *s &= c;
            }
            cands.clear();
            cands.extend((0..nn as u32).filter(|&i| smoothable[i as usize]));
        }
        // the nodes `update` does not skip, in node order: smoothable, and changed or next to
        // a changed node. The same list three ways, by its density against the nodes to scan
        // (after GLOBAL_ITERS the candidates): when at least half of them changed, by a scan
        // that reads the stamps of each node's closed neighbourhood (stopping at the first
        // changed one, mostly the node itself);
        // when dense, by marks of the changed nodes' closed neighbourhoods and a scan of the
        // marks; when sparse, from those neighbourhoods, sorted.
        work.clear();
        let scan_len = if it < g_iters { nn } else { cands.len() };
        // at most 1 + degree marks per changed node; about 8 on a triangulated surface
        let marks = changed_list.len().saturating_mul(8);
        if changed_list.len().saturating_mul(2) > scan_len {
            let st = &*stamp;
            let hit = |c: usize| {
                st[c] == cur
                    || nbr_data[nbr_off[c] as usize..nbr_off[c + 1] as usize].iter().any(|j| st[j.idx()] == cur)
            };
            if it < g_iters {
                for (i, &s) in smoothable.iter().enumerate() {
                    if s && hit(i) {
                        work.push(i as u32);
                    }
                }
            } else {
                // later iterations: every work node is one of the candidates
                for &c in cands.iter() {
                    if hit(c as usize) {
                        work.push(c);
                    }
                }
            }
        } else if marks > scan_len / DENSE_WORK_DIVISOR {
            for &c in changed_list.iter() {
                mark_closed(c as usize, nbr_off, nbr_data, smoothable, in_work);
            }
            if it < g_iters {
                for (i, m) in in_work.iter_mut().enumerate() {
                    if *m {
                        *m = false;
                        work.push(i as u32);
                    }
                }
            } else {
                // later iterations: every marked node is one of the candidates
                for &c in cands.iter() {
                    let m = &mut in_work[c as usize];
                    if *m {
                        *m = false;
                        work.push(c);
                    }
                }
            }
        } else {
            for &c in changed_list.iter() {
                let c = c as usize;
                if smoothable[c] && !in_work[c] {
                    in_work[c] = true;
                    work.push(c as u32);
                }
                for j in &nbr_data[nbr_off[c] as usize..nbr_off[c + 1] as usize] {
                    let j = j.idx();
                    if smoothable[j] && !in_work[j] {
                        in_work[j] = true;
                        work.push(j as u32);
                    }
                }
            }
            for &j in work.iter() {
                in_work[j as usize] = false;
            }
            work.sort_unstable();
        }
        {
            let dirs = &front.node_dir[..];
            // Jacobi: each node reads only the previous iterate, so the parallel sweep is
            // deterministic (no reduction order enters the result).
            if work.len() < 2 * min_chunk || rayon::current_num_threads() == 1 {
                // one chunk anyway: the same values without the parallel plumbing
                res.clear();
                if long {
                    res.extend(work.iter().map(|&i| rows.update_long(i as usize, dirs, f)));
                } else {
                    res.extend(work.iter().map(|&i| rows.update(i as usize, dirs)));
                }
            } else if long {
                work.par_iter()
                    .with_min_len(min_chunk)
                    .map(|&i| rows.update_long(i as usize, dirs, f))
                    .collect_into_vec(res);
            } else {
                work.par_iter().with_min_len(min_chunk).map(|&i| rows.update(i as usize, dirs)).collect_into_vec(res);
            }
        }
        if cur == u32::MAX {
            // (past 4·10⁹ iterations) the stamps start over
            stamp.fill(0);
            cur = 0;
        }
        cur += 1;
        changed_list.clear();
        let dirs = &mut front.node_dir[..];
        for (&i, &(d, ch)) in work.iter().zip(res.iter()) {
            dirs[i as usize] = d;
            if ch > tol {
                changed_list.push(i);
                stamp[i as usize] = cur;
            }
        }
        // Done when no node changed by more than the tolerance: a change is never NaN (an
        // update that finds a direction had a finite iterate, a kept one reports 0), so
        // "no change above tol" is "every change at most tol".
        if changed_list.is_empty() {
            break;
        }
    }
    if repair.is_some() {
        return;
    }
    // (a node beyond reach kept its direction: its change is that minus itself, as built)
    corr.clear();
    corr.extend((0..nn).map(|i| {
        if !front.is_active(i) {
            [0.0; 3]
        } else if all || reach[i] {
            sub(front.node_dir[i], node[i].init)
        } else {
            sub(front.node_dir[i], front.node_dir[i])
        }
    }));
}

/// Marks the nodes within `rings` rings of `ring` (already marked in `marks`) through any
/// node, ring by ring in node-neighbour order; returns how many it marked. Stops as soon as
/// that passes `cap` (after the node whose neighbours passed it). `ring` and `next` are work
/// lists.
fn grow_rings(
    front: &Front,
    marks: &mut [bool],
    ring: &mut Vec<usize>,
    next: &mut Vec<usize>,
    rings: u32,
    cap: usize,
) -> usize {
    let mut count = 0;
    next.clear();
    for _ in 0..rings {
        if ring.is_empty() {
            break;
        }
        next.clear();
        for &i in ring.iter() {
            for j in front.node_nbrs.row(i) {
                if !marks[j.idx()] {
                    marks[j.idx()] = true;
                    next.push(j.idx());
                }
            }
            if count + next.len() > cap {
                return count + next.len();
            }
        }
        count += next.len();
        std::mem::swap(ring, next);
    }
    count
}

/// Whether node i (its row `r`, its floor `floor[i]`) may take the direction `cand` (unit):
/// within the slack of its initial direction, or visible with the floor from each of its
/// faces (the floor is read only then: most candidates pass the slack test).
#[inline(always)]
fn accepts_with(
    r: &NodeRow,
    floor: &[f64],
    face_off: &[u32],
    faces: &[u32],
    face_normal: &[[f64; 3]],
    i: usize,
    cand: [f64; 3],
) -> bool {
    dot(cand, r.init) >= r.cos_slack || {
        let fl = floor[i];
        faces[face_off[i] as usize..face_off[i + 1] as usize].iter().all(|&f| dot(cand, face_normal[f as usize]) >= fl)
    }
}

/// The sines of the smoothing's visibility margin and of its tilt cap: smoothing may tilt a
/// direction up to `smoothing_max_angle_deg` from its manifold normals (or keep the initial
/// tilt when that is larger): pure Laplacian smoothing has no anchor and would otherwise drift
/// directions to the edge of visibility where few anchors exist.
fn sin_margin_and_cap(t: &LayerTuning) -> (f64, f64) {
    (t.visibility_margin_deg.to_radians().sin(), (90.0 - t.smoothing_max_angle_deg).to_radians().sin())
}

/// For a node whose initial direction has `min_dot` m0 with its face normals: the floor of
/// its visibility, `max(sin margin, min(sin cap, m0))`, and the cosine of the slack of the
/// initial direction (2 when there is none). Any direction that close to the initial one is
/// visible with the floor, which spares the per-face test in most updates. The slack is
/// asin(m0) − asin(floor), positive only when m0 > floor; its cosine by
/// cos(a − b) = cos a cos b + sin a sin b, with cos = √(1 − sin²) on [−90°, 90°].
#[inline]
fn floor_and_slack(m0: f64, sin_margin: f64, sin_cap: f64) -> (f64, f64) {
    let fl = sin_margin.max(sin_cap.min(m0));
    let mut cos_slack = 2.0;
    if m0 > fl {
        let (sa, sb) = (m0.clamp(-1.0, 1.0), fl.clamp(-1.0, 1.0));
        cos_slack = ((1.0 - sa * sa).max(0.0).sqrt() * (1.0 - sb * sb).max(0.0).sqrt() + sa * sb).min(1.0);
    }
    (fl, cos_slack)
}

/// The layers between two full smoothings ([`LayerTuning::direction_smoothing_period`]).
/// Each active node's fresh direction `r` (from the direction pass, `min_dot[i]` as for
/// [`smooth_directions_prepared`]) takes the change the last full smoothing made to that
/// node, `normalize(r + c)` with `c = s_k − r_k`, when that direction passes the smoothing's
/// own test (within the slack of `r`, or visible with the floor of `r`); else with `c/2`,
/// then `c/4`; else it keeps `r`. A node the last full smoothing did not move, or one that
/// was not active then, keeps `r`. Then `direction_smoothing_repair_iters` global Jacobi
/// iterations run from there, with this layer's rows and tests, starting at the non-flat
/// nodes and those with a change to carry (their neighbours join as in any iteration).
///
/// Why: the front moves little from one layer to the next, and the smoothing's change
/// `s − r` (the fan at concave and convex features, which the layers carry along) moves
/// less still, so the carried direction is close to what a full smoothing of this layer
/// would give. Where it is not (a rejected carry, a neighbour stopped or changed class
/// since), the repair iterations smooth it against its neighbours. No carried direction is
/// less visible than a smoothed one may be, and the element and intersection checks of the
/// layer run on it as on any other. The carried change never feeds the next one (each comes
/// from the last full smoothing), so the smoothing does not accumulate over the layers.
pub fn reuse_smoothing(
    front: &mut Front,
    geo: &FrontGeometry,
    t: &LayerTuning,
    scratch: &mut SmoothScratch,
    min_dot: &[f64],
) {
    smooth_impl(front, geo, t, scratch, min_dot, Some(t.direction_smoothing_repair_iters), RowScope::Reach);
}

/// The factor of a smoothing step `step` times the relaxation `w`, capped at relaxation 1: at
/// least 1, and 1 for a step at most 1 or NaN.
#[inline]
fn step_factor(step: f64, w: f64) -> f64 {
    let f = if step > 1.0 { (step * w).min(1.0) / w } else { 1.0 };
    f.max(1.0)
}

/// Marks the smoothable nodes of node c's closed neighbourhood.
#[inline(always)]
fn mark_closed(c: usize, nbr_off: &[u32], nbr_data: &[NodeId], smoothable: &[bool], marks: &mut [bool]) {
    marks[c] |= smoothable[c];
    for j in &nbr_data[nbr_off[c] as usize..nbr_off[c + 1] as usize] {
        let j = j.idx();
        marks[j] |= smoothable[j];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classify::classify_with_flat;
    use crate::directions::{marching_direction, min_dot};
    use strata_mesh::shapes::voxel_surface;

    /// The normals of node `i`'s faces.
    fn normals(front: &Front, geo: &FrontGeometry, i: usize) -> Vec<[f64; 3]> {
        front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]).collect()
    }

    /// A front on `[0,2]×[0,1]×[0,2]` minus `[1,2]×[0,1]×[1,2]` (`n` cells per unit length; one
    /// concave edge at x = z = 1), its planar nodes moved at random within their plane (the
    /// faces stay planar, the concave nodes' distance weights vary), with the layer loop's
    /// classes and unsmoothed directions; returns the front, its geometry and the directions'
    /// `min_dot`.
    fn concave_edge_front(n: usize, t: &LayerTuning) -> (Front, FrontGeometry, Vec<f64>) {
        concave_edge_front_seeded(n, t, 0x2545_f491_4f6c_dd1d)
    }

    /// [`concave_edge_front`] with the random moves drawn from `seed`.
    fn concave_edge_front_seeded(n: usize, t: &LayerTuning, seed: u64) -> (Front, FrontGeometry, Vec<f64>) {
        let s = voxel_surface([2 * n, n, 2 * n], [0.0; 3], [2.0, 1.0, 2.0], move |i, _, k| !(i >= n && k >= n));
        let mut front = Front::build(&s, &[true], 1e-3).unwrap();
        let mut geo = FrontGeometry::default();
        FrontGeometry::compute(&front, &mut geo);
        let mut rnd = crate::test_rng::xorshift(seed);
        let h = 0.25 / n as f64;
        for i in 0..front.num_nodes() {
            let ns = normals(&front, &geo, i);
            let (r0, r1, r2) = (rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            if ns.iter().all(|m| *m == ns[0]) {
                let v = [h * r0, h * r1, h * r2];
                let p = sub(v, scale(ns[0], dot(v, ns[0])));
                front.node_pos[i] = add(front.node_pos[i], p);
            }
        }
        let md = fresh_directions(&mut front, &mut geo, t);
        (front, geo, md)
    }

    /// The layer loop's geometry, classes and unsmoothed directions of `front`'s nodes (all
    /// active); returns the directions' `min_dot`.
    fn fresh_directions(front: &mut Front, geo: &mut FrontGeometry, t: &LayerTuning) -> Vec<f64> {
        FrontGeometry::compute_for_layer(front, geo, t.flat_angle_deg);
        let mut md = vec![0.0; front.num_nodes()];
        for i in 0..front.num_nodes() {
            assert!(front.is_active(i));
            let ns = normals(front, geo, i);
            let class = classify_with_flat(geo.flat[i], geo.beta[i], geo.phi_min[i], geo.phi_max[i], t);
            let (d, _) = marching_direction(&ns, class, geo.flat[i], t).unwrap();
            front.node_class[i] = class;
            front.node_dir[i] = d;
            md[i] = min_dot(d, &ns);
        }
        md
    }

    fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
        dot(a, b).clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// Smooths a copy of `front0` with `t` and checks that every direction is a unit vector,
    /// visible with the margin and within the tilt cap (or its initial tilt).
    fn smoothed_checked(front0: &Front, geo: &FrontGeometry, t: &LayerTuning, md: &[f64]) -> Vec<[f64; 3]> {
        let mut front = front0.clone();
        smooth_directions_prepared(&mut front, geo, t, &mut SmoothScratch::default(), md);
        check_directions(&front, geo, t, md);
        front.node_dir
    }

    /// Checks that every direction of `front` is a unit vector, visible with the margin and
    /// within the tilt cap (or its initial tilt, `md`).
    fn check_directions(front: &Front, geo: &FrontGeometry, t: &LayerTuning, md: &[f64]) {
        let (sin_margin, sin_cap) = sin_margin_and_cap(t);
        for i in 0..front.num_nodes() {
            let m = min_dot(front.node_dir[i], &normals(front, geo, i));
            assert!(m >= sin_margin.max(sin_cap.min(md[i])) - 1e-12, "node {i}: {m}");
            assert!((dot(front.node_dir[i], front.node_dir[i]) - 1.0).abs() < 1e-12);
        }
    }

    /// The largest and the mean angle (degrees) between two direction fields, and the largest
    /// angle between the first and `reference`.
    fn field_angles(a: &[[f64; 3]], b: &[[f64; 3]], reference: &[[f64; 3]]) -> (f64, f64, f64) {
        let (mut max, mut mean, mut moved) = (0.0f64, 0.0, 0.0f64);
        for i in 0..a.len() {
            let d = angle_deg(a[i], b[i]);
            max = max.max(d);
            mean += d / a.len() as f64;
            moved = moved.max(angle_deg(a[i], reference[i]));
        }
        (max, mean, moved)
    }

    /// The near-concave phase with the doubled step and half the iterations ends close to
    /// where the global step's full count of iterations does, on a concave edge where both
    /// move the directions by far more than they differ; and neither breaks visibility nor
    /// the tilt cap.
    #[test]
    fn doubled_near_concave_step_reaches_the_plain_iterations_result() {
        let base = LayerTuning::default();
        assert_eq!(base.near_concave_smoothing_step, 2.0);
        let (front0, geo, md) = concave_edge_front(16, &base);
        assert!((0..front0.num_nodes()).any(|i| geo.phi_min[i] < STRONG_CONCAVE_DEG));
        let results = [1.0, 2.0].map(|step| {
            smoothed_checked(&front0, &geo, &LayerTuning { near_concave_smoothing_step: step, ..base.clone() }, &md)
        });
        // without the near-concave phase: what it adds
        let t10 = LayerTuning { direction_smoothing_iters: GLOBAL_ITERS, ..base.clone() };
        let front10 = smoothed_checked(&front0, &geo, &t10, &md);
        let (diff, mean, phase) = field_angles(&results[0], &results[1], &front10);
        assert!(phase > 10.0, "the near-concave phase moves little: {phase}°");
        assert!(
            diff < 0.1 * phase && mean < 0.1,
            "doubled step {diff}° (mean {mean}°) from the plain one; the phase moves {phase}°"
        );
    }

    /// The global iterations with the step 1.6 (6 iterations of relaxation 0.8) end close to
    /// where the 10 plain ones (relaxation 0.5) do, on a front with concave and convex edges
    /// and corners where those move the directions by far more than the two differ, alone and
    /// followed by the near-concave phase; neither breaks visibility nor the tilt cap.
    #[test]
    fn global_step_reaches_the_plain_global_iterations_result() {
        let base = LayerTuning::default();
        let (front0, geo, md) = concave_edge_front(16, &base);
        for iters in [GLOBAL_ITERS, base.direction_smoothing_iters] {
            let results = [1.0, 1.6].map(|step| {
                let t = LayerTuning { global_smoothing_step: step, direction_smoothing_iters: iters, ..base.clone() };
                smoothed_checked(&front0, &geo, &t, &md)
            });
            let (diff, mean, moved) = field_angles(&results[0], &results[1], &front0.node_dir);
            assert!(moved > 10.0, "the plain iterations move little: {moved}°");
            assert!(
                diff < 0.1 * moved && mean < 0.2,
                "{iters} iterations: step 1.6 ends {diff}° (mean {mean}°) from the plain one; that moves {moved}°"
            );
        }
    }

    /// A step of 1 (or below, or NaN), near-concave or global, is the plain iteration: the same
    /// bits.
    #[test]
    fn unit_near_concave_step_is_the_plain_iteration() {
        let base = LayerTuning { near_concave_smoothing_step: 1.0, ..LayerTuning::default() };
        let (front0, geo, md) = concave_edge_front(8, &base);
        let mut want = front0.clone();
        smooth_directions_prepared(&mut want, &geo, &base, &mut SmoothScratch::default(), &md);
        for step in [0.5, f64::NAN] {
            for t in [
                LayerTuning { near_concave_smoothing_step: step, ..base.clone() },
                LayerTuning { global_smoothing_step: step, ..base.clone() },
            ] {
                let mut front = front0.clone();
                smooth_directions_prepared(&mut front, &geo, &t, &mut SmoothScratch::default(), &md);
                assert_eq!(front.node_dir, want.node_dir);
            }
        }
        assert_ne!(want.node_dir, front0.node_dir);
    }

    /// On the front the full smoothing ran on (same fresh directions), the carried-over
    /// change gives back the full smoothing's directions (to rounding: `acos` resolves about
    /// 1e-6° near 1); the repair iterations then move them a little further (less than a
    /// fifth of the smoothing's own mean change, a quarter of its largest), keeping
    /// visibility and the tilt cap.
    #[test]
    fn reuse_on_the_same_front_gives_back_the_full_smoothing() {
        let base = LayerTuning::default();
        let (front0, geo, md) = concave_edge_front(16, &base);
        let mut scratch = SmoothScratch::default();
        let mut full = front0.clone();
        smooth_directions_prepared(&mut full, &geo, &base, &mut scratch, &md);
        let (moved, moved_mean, _) = field_angles(&full.node_dir, &front0.node_dir, &front0.node_dir);
        assert!(moved > 10.0, "the smoothing moves little: {moved}°");
        let repair = base.direction_smoothing_repair_iters;
        for (k, max_deg, mean_deg) in [(0, 1e-5, 1e-6), (repair, 0.25 * moved, 0.2 * moved_mean)] {
            let t = LayerTuning { direction_smoothing_repair_iters: k, ..base.clone() };
            let mut front = front0.clone();
            reuse_smoothing(&mut front, &geo, &t, &mut scratch, &md);
            check_directions(&front, &geo, &t, &md);
            let (diff, mean, _) = field_angles(&front.node_dir, &full.node_dir, &front0.node_dir);
            assert!(diff < max_deg && mean < mean_deg, "repair {k}: {diff}° (mean {mean}°) from the full smoothing");
        }
    }

    /// One layer later (every node moved along its smoothed direction by a third of the cell
    /// size, the geometry, classes and fresh directions computed anew), the carried-over and
    /// repaired directions are visible and within the tilt cap, and far closer to a full
    /// smoothing of the new front than the fresh directions are (a fifth of their mean angle
    /// to it, a quarter of their largest).
    #[test]
    fn reuse_one_layer_later_stays_close_to_a_full_smoothing() {
        let t = LayerTuning::default();
        let (mut front, mut geo, md) = concave_edge_front(16, &t);
        let mut scratch = SmoothScratch::default();
        smooth_directions_prepared(&mut front, &geo, &t, &mut scratch, &md);
        let h = 0.02;
        for i in 0..front.num_nodes() {
            front.node_pos[i] = add(front.node_pos[i], scale(front.node_dir[i], h));
        }
        let md = fresh_directions(&mut front, &mut geo, &t);
        let fresh = front.node_dir.clone();
        let full = smoothed_checked(&front, &geo, &t, &md);
        reuse_smoothing(&mut front, &geo, &t, &mut scratch, &md);
        check_directions(&front, &geo, &t, &md);
        let (diff, mean, _) = field_angles(&front.node_dir, &full, &fresh);
        let (fresh_max, fresh_mean, _) = field_angles(&fresh, &full, &fresh);
        assert!(fresh_max > 10.0, "the smoothing moves little: {fresh_max}°");
        assert!(
            diff < 0.25 * fresh_max && mean < 0.2 * fresh_mean,
            "reused {diff}° (mean {mean}°) from a full smoothing; fresh {fresh_max}° (mean {fresh_mean}°)"
        );
    }

    /// The layer loop's classes and unsmoothed directions of `front`'s active nodes, a node
    /// without a visible direction stopped; returns the directions' `min_dot` (0 at stopped
    /// nodes).
    fn fresh_directions_stopping(front: &mut Front, geo: &mut FrontGeometry, t: &LayerTuning) -> Vec<f64> {
        FrontGeometry::compute_for_layer(front, geo, t.flat_angle_deg);
        let mut md = vec![0.0; front.num_nodes()];
        for i in 0..front.num_nodes() {
            if !front.is_active(i) {
                continue;
            }
            let ns = normals(front, geo, i);
            let class = classify_with_flat(geo.flat[i], geo.beta[i], geo.phi_min[i], geo.phi_max[i], t);
            front.node_class[i] = class;
            match marching_direction(&ns, class, geo.flat[i], t) {
                Some((d, _)) => {
                    front.node_dir[i] = d;
                    md[i] = min_dot(d, &ns);
                }
                None => front.stop(i, crate::front::StopReason::NoVisibleDirection),
            }
        }
        md
    }

    /// The bits of a direction field.
    fn bits(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
        v.iter().map(|d| d.map(f64::to_bits)).collect()
    }

    /// Building only the rows within reach of the sweep ([`RowScope::Reach`]) gives the same
    /// bits as building every active node's row (the plain path): the directions and the
    /// carried change of a full smoothing, then, one layer later, of a repair layer, on random
    /// concave-edge fronts (random sizes and in-plane moves, random stopped nodes) with random
    /// iteration counts and steps; and it does skip nodes on many of them.
    #[test]
    fn rows_within_reach_give_the_plain_paths_bits() {
        let base = LayerTuning::default();
        let mut rnd = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        let pick = |r: f64, xs: &[u32]| xs[((r * xs.len() as f64) as usize).min(xs.len() - 1)];
        let (mut skipped_full, mut skipped_repair) = (0, 0);
        let cases = 60;
        for case in 0..cases {
            let n = 3 + (rnd() * 37.0) as usize;
            let t = LayerTuning {
                direction_smoothing_iters: pick(rnd(), &[1, 3, GLOBAL_ITERS, 30, base.direction_smoothing_iters]),
                direction_smoothing_repair_iters: pick(rnd(), &[0, 1, 2, 3, 5]),
                global_smoothing_step: if rnd() < 0.3 { 1.6 } else { 1.0 },
                near_concave_smoothing_step: if rnd() < 0.3 { 1.0 } else { base.near_concave_smoothing_step },
                ..base.clone()
            };
            let seed = 0x2545_f491_4f6c_dd1d ^ (case as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let (mut front, mut geo, mut md) = concave_edge_front_seeded(n, &t, seed);
            let p_stop = 0.1 * rnd();
            for i in 0..front.num_nodes() {
                if rnd() < p_stop {
                    front.stop(i, crate::front::StopReason::Limited);
                }
            }
            let (mut sr, mut sa) = (SmoothScratch::default(), SmoothScratch::default());
            let mut fa = front.clone();
            smooth_impl(&mut front, &geo, &t, &mut sr, &md, None, RowScope::Reach);
            smooth_impl(&mut fa, &geo, &t, &mut sa, &md, None, RowScope::All);
            assert_eq!(bits(&front.node_dir), bits(&fa.node_dir), "case {case}: full smoothing");
            assert_eq!(bits(&sr.corr), bits(&sa.corr), "case {case}: carried change");
            let skips = |s: &SmoothScratch, f: &Front| {
                !s.reach.is_empty() && (0..f.num_nodes()).any(|i| f.is_active(i) && !s.reach[i])
            };
            skipped_full += skips(&sr, &front) as usize;
            // one layer later, a few more nodes stopped
            let h = 0.3 / n as f64;
            for i in 0..front.num_nodes() {
                front.node_pos[i] = add(front.node_pos[i], scale(front.node_dir[i], h));
                if rnd() < 0.5 * p_stop {
                    front.stop(i, crate::front::StopReason::Limited);
                }
            }
            md = fresh_directions_stopping(&mut front, &mut geo, &t);
            let mut fa = front.clone();
            let k = Some(t.direction_smoothing_repair_iters);
            smooth_impl(&mut front, &geo, &t, &mut sr, &md, k, RowScope::Reach);
            smooth_impl(&mut fa, &geo, &t, &mut sa, &md, k, RowScope::All);
            assert_eq!(bits(&front.node_dir), bits(&fa.node_dir), "case {case}: repair layer");
            skipped_repair += skips(&sr, &front) as usize;
        }
        assert!(skipped_full >= cases / 4 && skipped_repair >= cases / 4, "{skipped_full} {skipped_repair}");
    }
}
