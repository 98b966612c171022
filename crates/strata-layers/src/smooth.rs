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
use strata_mesh::geom::{add, dist, dot, normalize, scale, sub};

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
/// With more than `1 / DENSE_CHANGED_DIVISOR` of the nodes changed, the next work list is
/// found by one pass over the nodes instead of from the neighbourhoods of the changed ones.
pub const DENSE_CHANGED_DIVISOR: usize = 8;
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
    d_nb: Vec<f64>,
    changed_list: Vec<u32>,
    in_work: Vec<bool>,
    work: Vec<u32>,
    res: Vec<([f64; 3], f64)>,
}

/// Smooths `front.node_dir` of the active nodes in place.
pub fn smooth_directions(front: &mut Front, geo: &FrontGeometry, t: &LayerTuning) {
    smooth_directions_with(front, geo, t, &mut SmoothScratch::default());
}

/// [`smooth_directions`] with caller-owned work arrays (same result for any `scratch`).
pub fn smooth_directions_with(front: &mut Front, geo: &FrontGeometry, t: &LayerTuning, scratch: &mut SmoothScratch) {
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
        d_nb,
        changed_list,
        in_work,
        work,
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
            let d0 = front.node_dir[i];
            let m0 = front
                .node_faces
                .row(i)
                .iter()
                .map(|&f| dot(d0, geo.face_normal[f as usize]))
                .fold(f64::INFINITY, f64::min);
            floor[i] = sin_margin.max(sin_cap.min(m0));
            let slack = m0.clamp(-1.0, 1.0).asin() - floor[i].clamp(-1.0, 1.0).asin();
            cos_slack[i] = if slack > 0.0 { slack.cos() } else { 2.0 };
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
    // `terms[term_start[i]..term_start[i + 1]]`.
    smoothable.clear();
    smoothable.resize(nn, false);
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
        // the distances to the neighbours, computed once per node; with e = 0 only whether
        // their mean is NaN or 0 matters, which the squared distances tell alike (sqrt keeps
        // NaN, 0 and +inf, and a sum of non-negative terms is 0 only when each is)
        d_nb.clear();
        let mean_d = if e == 0.0 {
            nbrs.iter().map(|j| dot(sub(pi, front.node_pos[j.idx()]), sub(pi, front.node_pos[j.idx()]))).sum::<f64>()
        } else {
            d_nb.extend(nbrs.iter().map(|j| dist(pi, front.node_pos[j.idx()])));
            d_nb.iter().sum::<f64>() / nbrs.len().max(1) as f64
        };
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
            let wij = if e == 0.0 {
                1.0
            } else {
                let kk = d_nb[k] / mean_d;
                let kk = kk.max(1e-6);
                if e == 2.0 {
                    kk * kk
                } else if e == -2.0 {
                    1.0 / (kk * kk)
                } else {
                    kk.powf(e)
                }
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
        for &(j, wk) in &terms[term_start[i] as usize..term_start[i + 1] as usize] {
            acc = add(acc, scale(dirs[j as usize], wk));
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
        }
        // the nodes `update` does not skip: smoothable, and changed or next to a changed node
        work.clear();
        if changed_list.len() > nn / DENSE_CHANGED_DIVISOR {
            // many changed nodes: one pass over the nodes, in node order, each looking for a
            // changed node among itself and its neighbours (`node_nbrs` is symmetric, so this
            // is the same set as the neighbourhoods of the changed nodes)
            for &c in changed_list.iter() {
                in_work[c as usize] = true;
            }
            let is_changed = &*in_work;
            work.extend((0..nn as u32).filter(|&i| {
                let i = i as usize;
                smoothable[i] && (is_changed[i] || front.node_nbrs.row(i).iter().any(|j| is_changed[j.idx()]))
            }));
            for &c in changed_list.iter() {
                in_work[c as usize] = false;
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
            // in node order: a scan of the marks when the list is dense, a sort when it is sparse
            if work.len() > nn / DENSE_WORK_DIVISOR {
                work.clear();
                work.extend((0..nn as u32).filter(|&i| in_work[i as usize]));
                in_work.iter_mut().for_each(|m| *m = false);
            } else {
                for &j in work.iter() {
                    in_work[j as usize] = false;
                }
                work.sort_unstable();
            }
        }
        {
            let (dirs, fr) = (&front.node_dir, &*front);
            // Jacobi: each node reads only the previous iterate, so the parallel sweep is
            // deterministic (no reduction order enters the result).
            work.par_iter().with_min_len(min_chunk).map(|&i| update(i as usize, dirs, fr)).collect_into_vec(res);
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
