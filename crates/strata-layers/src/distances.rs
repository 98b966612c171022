//! Marching distances (Ye et al. 2020 §4.3; algorithms.md §4.1, §4.2, §4.5).
//!
//! `h_i = α_i μ^{m−1} h_{i,0}`. The corner factor reads the paper's β twice: the case split is
//! the signed fluid angle (the node class), the magnitude is the visibility angle, so with
//! `θ_max = Q(d)`: `α = 1 + sin θ_max` (concave), `1 − sin θ_max` (convex), `1` (flat, saddle),
//! clamped to `[α_min, α_max]` and smoothed in log space over the 1-ring (Jacobi).
//! A node whose next height would exceed `transition_ratio ×` its local front spacing `S_i`
//! (the isotropic transition to the tetrahedra) marches with the height `transition_ratio ×
//! S_i` instead: its growth is capped there, its layer count kept ([`LayerTuning::transition_stops`]
//! restores the stop). The capped height is never above the geometric one, so a capped stack
//! is never taller than the stack asked for.
//!
//! [`LayerTuning::transition_stops`]: crate::params::LayerTuning::transition_stops

use crate::classify::FrontGeometry;
use crate::directions::q_angle_deg;
use crate::front::{Front, NodeClass, NodeState, StopReason};
use crate::params::ResolvedParams;

/// The corner factor α for a node class and the node's `Q(d)` in degrees, clamped.
pub fn corner_factor(class: NodeClass, q_deg: f64, alpha_min: f64, alpha_max: f64) -> f64 {
    // the sine only where it is used
    let s = || q_deg.to_radians().sin().clamp(0.0, 1.0);
    let a = match class {
        NodeClass::Concave => 1.0 + s(),
        NodeClass::Convex => 1.0 - s(),
        NodeClass::Flat | NodeClass::Saddle => 1.0,
    };
    a.clamp(alpha_min, alpha_max)
}

/// A work list of the log-α smoothing longer than `1 / DENSE_STEP_WORK_DIVISOR` of the nodes
/// is put in node order by a scan of its marks, a shorter one by sorting it.
pub const DENSE_STEP_WORK_DIVISOR: usize = 64;

/// The log-α smoothing runs as sweeps over every node when its initial non-zero values are
/// at least `1 / DENSE_SWEEP_DIVISOR` of the active nodes (with their neighbours, most of the
/// front), on work lists otherwise.
pub const DENSE_SWEEP_DIVISOR: usize = 8;

/// Per-node work arrays of [`compute_steps_with`], kept across layers.
#[derive(Clone, Debug, Default)]
pub struct StepScratch {
    log_a: Vec<f64>,
    next: Vec<f64>,
    active: Vec<bool>,
    normals: Vec<[f64; 3]>,
    /// Nodes that may hold a non-zero `log_a` in the current smoothing iteration.
    work: Vec<u32>,
    next_work: Vec<u32>,
    in_work: Vec<bool>,
    /// Per node: its number of active neighbours (the sweeps' divisor), `0` when stopped.
    divisor: Vec<f64>,
}

/// Computes `front.node_step` for the active nodes of layer `m` (1-based), capped at the
/// isotropic transition (or, with [`crate::params::LayerTuning::transition_stops`], stopping
/// the nodes that reach it).
pub fn compute_steps(front: &mut Front, geo: &FrontGeometry, m: u32, p: &ResolvedParams) {
    compute_steps_with(front, geo, m, p, &mut StepScratch::default());
}

/// [`compute_steps`] with caller-owned work arrays (same result for any `scratch`).
///
/// The log-α smoothing only visits the nodes that can be non-zero: an active node whose own
/// value and whose active neighbours' values are all `+0.0` gets `0.5·0 + 0.5·0/c = +0.0`
/// again, so each iteration updates the nodes holding a non-zero value and their neighbours
/// (in node order; the same values as the sweep over every node).
pub fn compute_steps_with(
    front: &mut Front,
    geo: &FrontGeometry,
    m: u32,
    p: &ResolvedParams,
    scratch: &mut StepScratch,
) {
    compute_steps_impl(front, geo, m, p, scratch, DENSE_SWEEP_DIVISOR);
}

/// [`compute_steps_with`] with the sweep threshold given (the tests run both smoothings).
fn compute_steps_impl(
    front: &mut Front,
    geo: &FrontGeometry,
    m: u32,
    p: &ResolvedParams,
    scratch: &mut StepScratch,
    sweep_divisor: usize,
) {
    let nn = front.num_nodes();
    let t = &p.tuning;
    let StepScratch { log_a, next, active, normals, work, next_work, in_work, divisor } = scratch;
    log_a.clear();
    log_a.resize(nn, 0.0);
    active.clear();
    active.extend(front.node_state.iter().map(|s| *s == NodeState::Active));
    // α of flat and saddle nodes does not depend on Q(d): one value for all of them
    let alpha_one = corner_factor(NodeClass::Flat, 0.0, t.alpha_min, t.alpha_max);
    // ln(1) = +0 exactly (unclamped): skip the logarithm
    let log_one = if alpha_one == 1.0 { 0.0 } else { alpha_one.ln() };
    work.clear();
    let mut num_active = 0;
    for (i, (&act, &class)) in active.iter().zip(&front.node_class).enumerate() {
        if !act {
            continue;
        }
        num_active += 1;
        let la = if matches!(class, NodeClass::Concave | NodeClass::Convex) {
            normals.clear();
            normals.extend(front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]));
            let a = corner_factor(class, q_angle_deg(front.node_dir[i], normals), t.alpha_min, t.alpha_max);
            if a == 1.0 {
                0.0
            } else {
                a.ln()
            }
        } else {
            log_one
        };
        log_a[i] = la;
        if la != 0.0 {
            work.push(i as u32);
        }
    }
    let nbrs = &front.node_nbrs;
    if work.len().saturating_mul(sweep_divisor) >= num_active && !work.is_empty() {
        // Many non-zero values: sweeps over every node, without the work lists. A stopped
        // node holds `+0.0`, so adding it to a neighbour sum changes nothing (the sums are
        // never `−0.0`: `ln α` of a clamped α ≠ 1 is far from the subnormals, and sums and
        // halves of such values are `+0.0` or far from zero): the sums over all neighbours
        // without a branch, divided by the number of active ones (counted once per layer;
        // 0 at a stopped node, which keeps its value).
        divisor.clear();
        divisor.extend(nbrs.offsets.windows(2).zip(active.iter()).map(|(w, &act)| {
            let row = &nbrs.data[w[0] as usize..w[1] as usize];
            if act {
                row.iter().filter(|j| active[j.idx()]).count() as f64
            } else {
                0.0
            }
        }));
        next.clear();
        next.resize(nn, 0.0);
        for _ in 0..t.distance_smoothing_iters {
            let rows = nbrs.offsets.windows(2).zip(divisor.iter());
            for ((w, &c), (out, &own)) in rows.zip(next.iter_mut().zip(log_a.iter())) {
                *out = if c > 0.0 {
                    let mut s = 0.0;
                    for j in &nbrs.data[w[0] as usize..w[1] as usize] {
                        s += log_a[j.idx()];
                    }
                    0.5 * own + 0.5 * s / c
                } else {
                    own
                };
            }
            std::mem::swap(log_a, next);
        }
    } else if !work.is_empty() {
        next.clear();
        next.extend_from_slice(log_a);
        in_work.clear();
        in_work.resize(nn, false);
        for _ in 0..t.distance_smoothing_iters {
            // the nodes to update: the non-zero ones and their neighbours, in node order
            next_work.clear();
            for &c in work.iter() {
                let c = c as usize;
                for j in std::iter::once(c).chain(nbrs.row(c).iter().map(|j| j.idx())) {
                    if active[j] && !in_work[j] {
                        in_work[j] = true;
                        next_work.push(j as u32);
                    }
                }
            }
            if next_work.len() > nn / DENSE_STEP_WORK_DIVISOR {
                next_work.clear();
                next_work.extend((0..nn as u32).filter(|&i| in_work[i as usize]));
            } else {
                next_work.sort_unstable();
            }
            for &i in next_work.iter() {
                let i = i as usize;
                in_work[i] = false;
                let (mut s, mut c) = (0.0, 0usize);
                for j in nbrs.row(i) {
                    if active[j.idx()] {
                        s += log_a[j.idx()];
                        c += 1;
                    }
                }
                if c > 0 {
                    next[i] = 0.5 * log_a[i] + 0.5 * s / c as f64;
                }
            }
            for &i in next_work.iter() {
                log_a[i as usize] = next[i as usize];
            }
            work.clear();
            work.extend(next_work.iter().copied().filter(|&i| log_a[i as usize] != 0.0));
            if work.is_empty() {
                break;
            }
        }
    }
    let ratio = p.transition_ratio;
    // μ^{m−1}: once for the layer unless the nodes have their own growth
    let grow = p.growth.powi(m as i32 - 1);
    // exp(±0) = 1 exactly: where smoothing left ln α = 0, α is 1 clamped
    for i in 0..nn {
        if !active[i] {
            continue;
        }
        let la = log_a[i];
        let a = if la == 0.0 { alpha_one } else { la.exp().clamp(t.alpha_min, t.alpha_max) };
        let g = if front.node_growth.is_empty() { grow } else { front.growth(i, p.growth).powi(m as i32 - 1) };
        let h = a * g * front.node_h0[i] * front.squeeze(i);
        front.node_step[i] = h;
        if h > ratio * geo.spacing[i] && t.transition_stops {
            front.stop(i, StopReason::Transition);
        }
    }
    if !t.transition_stops {
        cap_at_transition(front, geo, ratio, active, log_a, next);
    }
}

/// Jacobi sweeps of the smoothing of the transition cap ([`cap_at_transition`]). On A319
/// coarse at h0 = 0.5 mm, 20 layers, 3 sweeps (as for ln α) leave 130 inverted, intersecting
/// or too close columns on the finely meshed nose flanks, 6 or more none (the same columns as
/// without any transition rule).
pub const TRANSITION_CAP_SMOOTHING_ITERS: u32 = 8;

/// The growth cap at the isotropic transition: per active node the factor
/// `c = min(1, ratio × S_i / h_i)` that brings its step `h_i` down to `ratio ×` its front
/// spacing `S_i`, smoothed in log space by [`TRANSITION_CAP_SMOOTHING_ITERS`] Jacobi sweeps `ln c ← ½ ln c + ½ · mean of
/// the active neighbours' ln c` (as ln α), then applied: `h_i ← c̃_i · h_i`. The capped
/// steps follow the spacing, and the edge lengths of a surface mesh vary by tens of per cent
/// from node to node: applied node by node, the cap turns that noise into a rough step field
/// whose front wrinkles within a few layers once the steps are as long as the edges (A319 at
/// h0 = 0.5 mm: inverted and intersecting prisms on finely meshed parts of the nose, where
/// the uncapped steps march cleanly). The smoothed factor spreads each cap over a few rings
/// and lowers the neighbours' steps towards it; a node at the edge of a capped zone may keep
/// a step somewhat above `ratio × S_i`. Nothing happens (bit for bit) when no node is capped.
/// `log_c` and `next` are work arrays; `active` flags the active nodes.
fn cap_at_transition(
    front: &mut Front,
    geo: &FrontGeometry,
    ratio: f64,
    active: &[bool],
    log_c: &mut Vec<f64>,
    next: &mut Vec<f64>,
) {
    let nn = front.num_nodes();
    log_c.clear();
    log_c.resize(nn, 0.0);
    let mut capped = false;
    for i in 0..nn {
        let cap = ratio * geo.spacing[i];
        if active[i] && front.node_step[i] > cap {
            log_c[i] = (cap / front.node_step[i]).ln();
            capped = true;
        }
    }
    if !capped {
        return;
    }
    let nbrs = &front.node_nbrs;
    for _ in 0..TRANSITION_CAP_SMOOTHING_ITERS {
        next.clear();
        next.extend_from_slice(log_c);
        for i in 0..nn {
            if !active[i] {
                continue;
            }
            let (mut s, mut c) = (0.0, 0usize);
            for j in nbrs.row(i) {
                if active[j.idx()] {
                    s += log_c[j.idx()];
                    c += 1;
                }
            }
            if c > 0 {
                next[i] = 0.5 * log_c[i] + 0.5 * s / c as f64;
            }
        }
        std::mem::swap(log_c, next);
    }
    for i in 0..nn {
        if active[i] && log_c[i] != 0.0 {
            front.node_step[i] *= log_c[i].exp();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classify::classify_with_flat;
    use crate::directions::marching_direction;
    use crate::params::LayerParams;

    /// The distances by their definition: α per active node, `distance_smoothing_iters` Jacobi
    /// sweeps `ln α ← ½ ln α + ½ · mean of the active neighbours' ln α` over every active node,
    /// then `h = α μ^{m−1} h0` and the transition stop (the reference of the test below).
    fn reference_steps(front: &mut Front, geo: &FrontGeometry, m: u32, p: &ResolvedParams) {
        let t = &p.tuning;
        let nn = front.num_nodes();
        let mut log_a = vec![0.0; nn];
        for i in 0..nn {
            if front.is_active(i) {
                let ns: Vec<[f64; 3]> = front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]).collect();
                let a =
                    corner_factor(front.node_class[i], q_angle_deg(front.node_dir[i], &ns), t.alpha_min, t.alpha_max);
                log_a[i] = if a == 1.0 { 0.0 } else { a.ln() };
            }
        }
        for _ in 0..t.distance_smoothing_iters {
            let mut next = log_a.clone();
            for i in 0..nn {
                let (mut s, mut c) = (0.0, 0usize);
                for j in front.node_nbrs.row(i) {
                    if front.is_active(i) && front.is_active(j.idx()) {
                        s += log_a[j.idx()];
                        c += 1;
                    }
                }
                if c > 0 {
                    next[i] = 0.5 * log_a[i] + 0.5 * s / c as f64;
                }
            }
            log_a = next;
        }
        for i in 0..nn {
            if front.is_active(i) {
                let a = if log_a[i] == 0.0 { 1.0 } else { log_a[i].exp() }.clamp(t.alpha_min, t.alpha_max);
                front.node_step[i] = a * front.growth(i, p.growth).powi(m as i32 - 1) * front.node_h0[i];
                if front.node_step[i] > p.transition_ratio * geo.spacing[i] && t.transition_stops {
                    front.stop(i, StopReason::Transition);
                }
            }
        }
    }

    /// The sweeps over every node and the work lists give the same steps and stops, on fronts
    /// with convex and concave nodes, some nodes stopped, and those of the definition.
    #[test]
    fn sweeps_and_work_lists_agree() {
        use strata_mesh::shapes::{box_surface, l_block};
        let mut nonzero = 0;
        for s in [box_surface([0.0; 3], [1.0; 3], 6), l_block()] {
            let p = LayerParams::default().resolve(&s, &[true]).unwrap();
            let t = &p.tuning;
            let mut front = Front::build(&s, &[true], 1e-3).unwrap();
            for i in 0..front.num_nodes() {
                if (i * 7919) % 11 == 3 {
                    front.stop(i, StopReason::Quality);
                }
            }
            let mut geo = FrontGeometry::default();
            FrontGeometry::compute_for_layer(&front, &mut geo, t.flat_angle_deg);
            for i in 0..front.num_nodes() {
                if !front.is_active(i) {
                    continue;
                }
                let ns: Vec<[f64; 3]> = front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]).collect();
                let class = classify_with_flat(geo.flat[i], geo.beta[i], geo.phi_min[i], geo.phi_max[i], t);
                front.node_class[i] = class;
                front.node_dir[i] = marching_direction(&ns, class, geo.flat[i], t).unwrap().0;
                nonzero += matches!(class, NodeClass::Convex | NodeClass::Concave) as usize;
            }
            for m in [1, 3] {
                let (mut a, mut b) = (front.clone(), front.clone());
                let mut scratch = StepScratch::default();
                compute_steps_impl(&mut a, &geo, m, &p, &mut scratch, usize::MAX);
                compute_steps_impl(&mut b, &geo, m, &p, &mut scratch, 0);
                let bits = |f: &Front| f.node_step.iter().map(|h| h.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b));
                assert_eq!(a.node_state, b.node_state);
                let mut r = front.clone();
                reference_steps(&mut r, &geo, m, &p);
                assert_eq!(bits(&a), bits(&r));
                assert_eq!(a.node_state, r.node_state);
            }
        }
        assert!(nonzero > 0);
    }

    #[test]
    fn alpha_values() {
        assert!((corner_factor(NodeClass::Flat, 0.0, 0.3, 2.0) - 1.0).abs() < 1e-12);
        assert!((corner_factor(NodeClass::Concave, 45.0, 0.3, 2.0) - 1.7071).abs() < 1e-4);
        assert!((corner_factor(NodeClass::Convex, 45.0, 0.0001, 2.0) - 0.2929).abs() < 1e-4);
        assert!((corner_factor(NodeClass::Convex, 45.0, 0.3, 2.0) - 0.3).abs() < 1e-12); // clamped
        assert!((corner_factor(NodeClass::Saddle, 60.0, 0.3, 2.0) - 1.0).abs() < 1e-12);
        assert!((corner_factor(NodeClass::Concave, 90.0, 0.3, 1.5) - 1.5).abs() < 1e-12);
    }
}
