//! Weighted Laplacian smoothing of the marching directions (Ye et al. 2020 §4.2;
//! algorithms.md §2), constrained so that it never breaks visibility.
//!
//! `N_i ← normalize((1−ω) N_i + ω Σ_j w_ij N_j / Σ_j w_ij)`, Jacobi, with
//! `k_ij = d_ij / mean_l d_il` and `w_ij = k_ij^e` at convex, `k_ij^{−e}` at concave and 1 at
//! flat and saddle centre nodes (e = 2 in the paper). After every iteration a node whose new
//! direction is not visible from its manifold (with the margin), or tilts more than
//! `smoothing_max_angle_deg` from a manifold normal (unless it started so), keeps its
//! previous one.
//! Stopped nodes neither move nor contribute. The weights are computed once per layer, so an
//! iteration costs one weighted sum and one visibility test per node.

use rayon::prelude::*;
use strata_mesh::geom::{add, dist, dot, normalize, scale};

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
/// A node with an incident fluid angle below this (degrees) is strongly concave.
pub const STRONG_CONCAVE_DEG: f64 = 150.0;

/// Per-node work arrays of [`smooth_directions_with`], kept across layers so that the layer
/// loop allocates (and the allocator maps and faults in) them once, not once per layer.
#[derive(Clone, Debug, Default)]
pub struct SmoothScratch {
    floor: Vec<f64>,
    cos_slack: Vec<f64>,
    init: Vec<[f64; 3]>,
    near_concave: Vec<bool>,
    ring: Vec<usize>,
    next_ring: Vec<usize>,
    row_w: Vec<(u32, f64)>,
    smoothable: Vec<bool>,
    terms: Vec<(u32, f64)>,
    term_start: Vec<u32>,
    /// Per node: the common weight of a row of all `node_nbrs` (weights 1, all active), or 0
    /// when the row is `terms`.
    uniform: Vec<f64>,
    d_nb: Vec<f64>,
    changed_list: Vec<u32>,
    in_work: Vec<bool>,
    work: Vec<u32>,
    /// The smoothable nodes after [`GLOBAL_ITERS`], in node order.
    cands: Vec<u32>,
    res: Vec<([f64; 3], f64)>,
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
    let nn = front.num_nodes();
    let w = t.direction_smoothing_weight;
    if t.direction_smoothing_iters == 0 || w == 0.0 {
        return;
    }
    let SmoothScratch {
        floor,
        cos_slack,
        init,
        near_concave,
        ring,
        next_ring,
        row_w,
        smoothable,
        terms,
        term_start,
        uniform,
        d_nb,
        changed_list,
        in_work,
        work,
        cands,
        res,
    } = scratch;
    let sin_margin = t.visibility_margin_deg.to_radians().sin();
    // Smoothing may tilt a direction up to `smoothing_max_angle_deg` from its manifold normals
    // (or keep the initial tilt when that is larger): pure Laplacian smoothing has no anchor
    // and would otherwise drift directions to the edge of visibility where few anchors exist.
    let sin_cap = (90.0 - t.smoothing_max_angle_deg).to_radians().sin();
    floor.clear();
    floor.resize(nn, sin_margin);
    // cos of the angular slack of the initial direction: any direction that close to it is
    // visible with the floor, which spares the per-face test in most updates.
    cos_slack.clear();
    cos_slack.resize(nn, 2.0);
    init.clear();
    init.extend_from_slice(&front.node_dir);
    for i in 0..nn {
        if front.is_active(i) {
            let m0 = min_dot[i];
            let fl = sin_margin.max(sin_cap.min(m0));
            floor[i] = fl;
            // the slack is asin(m0) − asin(floor), positive only when m0 > floor; its cosine
            // by cos(a − b) = cos a cos b + sin a sin b, with cos = √(1 − sin²) on [−90°, 90°]
            if m0 > fl {
                let (sa, sb) = (m0.clamp(-1.0, 1.0), fl.clamp(-1.0, 1.0));
                cos_slack[i] = ((1.0 - sa * sa).max(0.0).sqrt() * (1.0 - sb * sb).max(0.0).sqrt() + sa * sb).min(1.0);
            }
        }
    }
    // After GLOBAL_ITERS iterations only the nodes within CONCAVE_RINGS rings of a strongly
    // concave edge go on: that is where the long fan pays off; elsewhere (including the mildly
    // concave diagonals of triangulated convex surfaces) extra iterations only cost time.
    // Breadth-first from the strongly concave nodes, CONCAVE_RINGS rings through any node:
    // the cost follows the size of the region, not CONCAVE_RINGS sweeps over all nodes.
    near_concave.clear();
    near_concave.extend((0..nn).map(|i| front.is_active(i) && geo.phi_min[i] < STRONG_CONCAVE_DEG));
    ring.clear();
    ring.extend((0..nn).filter(|&i| near_concave[i]));
    next_ring.clear();
    for _ in 0..CONCAVE_RINGS {
        if ring.is_empty() {
            break;
        }
        next_ring.clear();
        for &i in ring.iter() {
            for j in front.node_nbrs.row(i) {
                if !near_concave[j.idx()] {
                    near_concave[j.idx()] = true;
                    next_ring.push(j.idx());
                }
            }
        }
        std::mem::swap(ring, next_ring);
    }
    // Per-layer weights (0 for stopped neighbours), normalised per row: per node its terms
    // (neighbour, weight) with a non-zero weight, in neighbour order:
    // `terms[term_start[i]..term_start[i + 1]]`, or for a row of equal weights over all of
    // `node_nbrs` (the usual flat node) just that weight, `uniform[i]`.
    smoothable.clear();
    smoothable.resize(nn, false);
    uniform.clear();
    uniform.resize(nn, 0.0);
    terms.clear();
    term_start.clear();
    for i in 0..nn {
        term_start.push(terms.len() as u32);
        if !front.is_active(i) {
            continue;
        }
        let nbrs = front.node_nbrs.row(i);
        let pi = front.node_pos[i];
        let e = match front.node_class[i] {
            NodeClass::Convex => t.direction_smoothing_exponent,
            NodeClass::Concave => -t.direction_smoothing_exponent,
            _ => 0.0,
        };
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
                    uniform[i] = s;
                } else if s != 0.0 {
                    terms.extend(nbrs.iter().filter(|j| front.is_active(j.idx())).map(|j| (j.0, s)));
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
        }
    }
    term_start.push(terms.len() as u32);
    // Active set: a node is revisited only while it or a neighbour still changes by more than
    // SMOOTH_TOL (Jacobi semantics are kept: every update reads the previous iterate). Each
    // iteration updates only the work list (the changed nodes and their neighbours), so its
    // cost follows the part of the front still moving, not the whole front.
    // The sweep starts at the non-flat nodes; flat ones join when a neighbour changes.
    changed_list.clear();
    changed_list
        .extend((0..nn as u32).filter(|&i| smoothable[i as usize] && front.node_class[i as usize] != NodeClass::Flat));
    in_work.clear();
    in_work.resize(nn, false);
    work.clear();
    let min_chunk = 1024;
    // One Jacobi update of node i from the iterate `dirs`:
    // (new direction, 1 − cos(change)), the change 0 when the old direction is kept; the node
    // changed when that exceeds SMOOTH_TOL.
    // Only called on the work list (smoothable, and changed or next to a changed node).
    let update = |i: usize, dirs: &[[f64; 3]], fr: &Front| -> ([f64; 3], f64) {
        let old = dirs[i];
        let mut acc = scale(old, 1.0 - w);
        let u = uniform[i];
        if u != 0.0 {
            for j in fr.node_nbrs.row(i) {
                acc = add(acc, scale(dirs[j.idx()], u));
            }
        } else {
            for &(j, wk) in &terms[term_start[i] as usize..term_start[i + 1] as usize] {
                acc = add(acc, scale(dirs[j as usize], wk));
            }
        }
        let Some(cand) = normalize(acc) else { return (old, 0.0) };
        if dot(cand, init[i]) >= cos_slack[i]
            || fr.node_faces.row(i).iter().all(|&f| dot(cand, geo.face_normal[f as usize]) >= floor[i])
        {
            let c = 1.0 - dot(cand, old);
            (cand, c)
        } else {
            (old, 0.0)
        }
    };
    let iters = t.direction_smoothing_iters;
    for it in 0..iters {
        if it == GLOBAL_ITERS {
            // Later iterations only near strongly concave nodes (the others keep their
            // direction and count as unchanged).
            for i in 0..nn {
                smoothable[i] &= near_concave[i];
            }
            cands.clear();
            cands.extend((0..nn as u32).filter(|&i| smoothable[i as usize]));
        }
        // the nodes `update` does not skip: smoothable, and changed or next to a changed node
        // (marks of the changed nodes' closed neighbourhoods, then in node order: a scan of
        // the marks, or after GLOBAL_ITERS of the candidates' marks, when the list is dense
        // against them, a sort when it is sparse)
        work.clear();
        let scan_len = if it < GLOBAL_ITERS { nn } else { cands.len() };
        // at most 1 + degree marks per changed node; about 8 on a triangulated surface
        if changed_list.len().saturating_mul(8) > scan_len / DENSE_WORK_DIVISOR {
            // dense: mark the closed neighbourhoods without tests, then one scan in node order
            for &c in changed_list.iter() {
                let c = c as usize;
                in_work[c] = true;
                for j in front.node_nbrs.row(c) {
                    in_work[j.idx()] = true;
                }
            }
            if it < GLOBAL_ITERS {
                for (i, m) in in_work.iter_mut().enumerate() {
                    if *m {
                        *m = false;
                        if smoothable[i] {
                            work.push(i as u32);
                        }
                    }
                }
            } else {
                // later iterations: every work node is one of the candidates
                work.extend(cands.iter().copied().filter(|&c| in_work[c as usize]));
                for &c in changed_list.iter() {
                    let c = c as usize;
                    in_work[c] = false;
                    for j in front.node_nbrs.row(c) {
                        in_work[j.idx()] = false;
                    }
                }
            }
        } else {
            for &c in changed_list.iter() {
                let c = c as usize;
                for j in std::iter::once(c).chain(front.node_nbrs.row(c).iter().map(|j| j.idx())) {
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
            let (dirs, fr) = (&front.node_dir, &*front);
            // Jacobi: each node reads only the previous iterate, so the parallel sweep is
            // deterministic (no reduction order enters the result).
            if work.len() < 2 * min_chunk || rayon::current_num_threads() == 1 {
                // one chunk anyway: the same values without the parallel plumbing
                res.clear();
                res.extend(work.iter().map(|&i| update(i as usize, dirs, fr)));
            } else {
                work.par_iter().with_min_len(min_chunk).map(|&i| update(i as usize, dirs, fr)).collect_into_vec(res);
            }
        }
        changed_list.clear();
        let mut done = true;
        for (&i, &(d, ch)) in work.iter().zip(res.iter()) {
            let i = i as usize;
            front.node_dir[i] = d;
            if ch > SMOOTH_TOL {
                changed_list.push(i as u32);
            }
            done &= ch <= SMOOTH_TOL;
        }
        if done {
            break;
        }
    }
}
