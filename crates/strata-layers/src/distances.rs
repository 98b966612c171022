//! Marching distances (Ye et al. 2020 §4.3; algorithms.md §4.1, §4.2, §4.5).
//!
//! `h_i = α_i μ^{m−1} h_{i,0}`. The corner factor reads the paper's β twice: the case split is
//! the signed fluid angle (the node class), the magnitude is the visibility angle, so with
//! `θ_max = Q(d)`: `α = 1 + sin θ_max` (concave), `1 − sin θ_max` (convex), `1` (flat, saddle),
//! clamped to `[α_min, α_max]` and smoothed in log space over the 1-ring (Jacobi).
//! A node whose next height exceeds `transition_ratio ×` its local front spacing stops
//! (isotropic transition to the tetrahedra).

use crate::classify::FrontGeometry;
use crate::directions::q_angle_deg;
use crate::front::{Front, NodeClass, StopReason};
use crate::params::ResolvedParams;

/// The corner factor α for a node class and the node's `Q(d)` in degrees, clamped.
pub fn corner_factor(class: NodeClass, q_deg: f64, alpha_min: f64, alpha_max: f64) -> f64 {
    let s = q_deg.to_radians().sin().clamp(0.0, 1.0);
    let a = match class {
        NodeClass::Concave => 1.0 + s,
        NodeClass::Convex => 1.0 - s,
        NodeClass::Flat | NodeClass::Saddle => 1.0,
    };
    a.clamp(alpha_min, alpha_max)
}

/// Computes `front.node_step` for the active nodes of layer `m` (1-based) and stops the nodes
/// that reach the isotropic transition.
pub fn compute_steps(front: &mut Front, geo: &FrontGeometry, m: u32, p: &ResolvedParams) {
    let nn = front.num_nodes();
    let t = &p.tuning;
    let mut log_a = vec![0.0; nn];
    let mut normals: Vec<[f64; 3]> = Vec::with_capacity(16);
    for i in 0..nn {
        if !front.is_active(i) {
            continue;
        }
        let class = front.node_class[i];
        // α of flat and saddle nodes does not depend on Q(d): skip the angle
        let q = if matches!(class, NodeClass::Concave | NodeClass::Convex) {
            normals.clear();
            normals.extend(front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]));
            q_angle_deg(front.node_dir[i], &normals)
        } else {
            0.0
        };
        // ln(1) = +0 exactly (flat and saddle nodes, unclamped): skip the logarithm
        let a = corner_factor(class, q, t.alpha_min, t.alpha_max);
        log_a[i] = if a == 1.0 { 0.0 } else { a.ln() };
    }
    let mut next = log_a.clone();
    let active: Vec<bool> = (0..nn).map(|i| front.is_active(i)).collect();
    for _ in 0..t.distance_smoothing_iters {
        for i in 0..nn {
            if !active[i] {
                continue;
            }
            let (mut s, mut c) = (0.0, 0usize);
            for j in front.node_nbrs.row(i) {
                if active[j.idx()] {
                    s += log_a[j.idx()];
                    c += 1;
                }
            }
            if c > 0 {
                next[i] = 0.5 * log_a[i] + 0.5 * s / c as f64;
            }
        }
        log_a.copy_from_slice(&next);
    }
    let grow = p.growth.powi(m as i32 - 1);
    for i in 0..nn {
        if !front.is_active(i) {
            continue;
        }
        // exp(±0) = 1 exactly: skip the exponential where smoothing left α = 1
        let a = if log_a[i] == 0.0 { 1.0 } else { log_a[i].exp() }.clamp(t.alpha_min, t.alpha_max);
        let h = a * grow * front.node_h0[i];
        front.node_step[i] = h;
        if h > p.transition_ratio * geo.spacing[i] {
            front.stop(i, StopReason::Transition);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
