//! Marching directions of front nodes (Ye et al. 2020 §4.2; algorithms.md §1.2–§1.6).
//!
//! * Flat nodes: the normalised mean of the manifold normals.
//! * Strategy I: group the normals within 25°, average the group means.
//! * Strategy II: on the bisecting plane of the sharpest wedge, the middle of the exact
//!   visibility arc (Kallinderis & Ward's visibility cone, via the paper).
//! * Strategy III: the "most normal" normal of Aubry & Löhner, *Commun. Numer. Meth. Engng*
//!   24:1641–1652 (2008): the centre of the minimal spherical cap enclosing the normals, found
//!   combinatorially (caps fixed by two or three normals, as in Omega_h's `most_normal`), with
//!   the guard that a cap of a hemisphere or more means "no visible direction".
//! * Hill-climbing: I, II, III in order, keeping the visible candidate with the smallest
//!   `Q(d) = max ∠(d, n_i)`, leaving early once `Q < 30°`.

use strata_mesh::geom::{add, cross, dot, normalize, scale};

use crate::front::NodeClass;
use crate::params::LayerTuning;

/// `min_i d·n_i` (the sine of the visibility angle of `d`).
#[inline]
pub fn min_dot(d: [f64; 3], normals: &[[f64; 3]]) -> f64 {
    normals.iter().map(|n| dot(d, *n)).fold(f64::INFINITY, f64::min)
}

/// The quality `Q(d) = max_i ∠(d, n_i)` in degrees (lower is better).
#[inline]
pub fn q_angle_deg(d: [f64; 3], normals: &[[f64; 3]]) -> f64 {
    q_angle_from_min_dot(min_dot(d, normals))
}

/// [`q_angle_deg`] from the direction's [`min_dot`] with the normals.
#[inline]
pub fn q_angle_from_min_dot(md: f64) -> f64 {
    md.clamp(-1.0, 1.0).acos().to_degrees()
}

/// True when `d·n_i ≥ sin(margin)` for every normal.
#[inline]
pub fn is_visible(d: [f64; 3], normals: &[[f64; 3]], margin_deg: f64) -> bool {
    min_dot(d, normals) >= margin_deg.to_radians().sin()
}

/// Smallest warm-start allowance (degrees) for which [`warm_start_keeps`] decides by the
/// dot products alone; far above the rounding of `acos` and `to_degrees` (a few 1e-13°).
pub const WARM_SHORTCUT_MIN_DEG: f64 = 1e-6;

/// `q_angle_deg(prev) <= q_angle_deg(d) + allowance_deg` from `a = min_dot(prev, ·)` and
/// `b = min_dot(d, ·)`. When `a ≥ b` (after the clamp of [`q_angle_deg`]) `prev` is at least
/// as good: `acos` is decreasing and within an ulp of exact, so `Q(prev) ≤ Q(d)` up to a few
/// 1e-13°, which an allowance of at least [`WARM_SHORTCUT_MIN_DEG`] covers: the answer is
/// `true` without the two `acos`. Otherwise the angles are computed as before.
#[inline]
pub fn warm_start_keeps(a: f64, b: f64, allowance_deg: f64) -> bool {
    let (ca, cb) = (a.clamp(-1.0, 1.0), b.clamp(-1.0, 1.0));
    if allowance_deg >= WARM_SHORTCUT_MIN_DEG && ca >= cb {
        return true;
    }
    ca.acos().to_degrees() <= cb.acos().to_degrees() + allowance_deg
}

/// Normalised mean of the normals.
pub fn mean_normal(normals: &[[f64; 3]]) -> Option<[f64; 3]> {
    unit_of_sum(normals.iter().fold([0.0; 3], |a, n| add(a, *n)))
}

/// Squared length below which (inclusive) a sum of unit normals has no direction.
const MIN_SUM_SQ: f64 = 1e-24;

/// The direction of a sum of normals (as [`mean_normal`] takes it), `None` for a tiny sum.
#[inline]
pub fn unit_of_sum(s: [f64; 3]) -> Option<[f64; 3]> {
    let d = normalize(s)?;
    (dot(s, s) > MIN_SUM_SQ).then_some(d)
}

/// Strategy I: greedy grouping of the normals (in the given order) such that all members of a
/// group are less than `group_deg` apart; the result is the mean of the group means.
pub fn strategy_one(normals: &[[f64; 3]], group_deg: f64) -> Option<[f64; 3]> {
    const MAX: usize = 64;
    if normals.len() > MAX {
        return strategy_one_grouped(normals, group_deg);
    }
    // Same grouping and sums as `strategy_one_grouped`, without allocating: group ids per
    // normal, members summed in insertion (= index) order, groups in creation order.
    let c = group_deg.to_radians().cos();
    let mut gid = [0u8; MAX];
    let mut ng = 0u8;
    for (t, n) in normals.iter().enumerate() {
        let g = (0..ng).find(|&g| (0..t).filter(|&u| gid[u] == g).all(|u| dot(normals[u], *n) > c));
        gid[t] = g.unwrap_or_else(|| {
            ng += 1;
            ng - 1
        });
    }
    let mut s = [0.0; 3];
    for g in 0..ng {
        let sum = (0..normals.len()).filter(|&u| gid[u] == g).fold([0.0; 3], |a, u| add(a, normals[u]));
        // mean_normal of the group
        if let Some(d) = unit_of_sum(sum) {
            s = add(s, d);
        }
    }
    if dot(s, s) < MIN_SUM_SQ {
        return None;
    }
    normalize(s)
}

/// [`strategy_one`] with explicit groups (the reference; used for many normals).
fn strategy_one_grouped(normals: &[[f64; 3]], group_deg: f64) -> Option<[f64; 3]> {
    let c = group_deg.to_radians().cos();
    let mut groups: Vec<Vec<[f64; 3]>> = Vec::new();
    for n in normals {
        match groups.iter_mut().find(|g| g.iter().all(|m| dot(*m, *n) > c)) {
            Some(g) => g.push(*n),
            None => groups.push(vec![*n]),
        }
    }
    let reps: Vec<[f64; 3]> = groups.iter().filter_map(|g| mean_normal(g)).collect();
    let s = reps.iter().fold([0.0; 3], |a, n| add(a, *n));
    if dot(s, s) < MIN_SUM_SQ {
        return None;
    }
    normalize(s)
}

/// Strategy II: the direction on the bisecting plane of the sharpest wedge (the pair of normals
/// furthest apart) at the middle of the arc where `d·n_i ≥ sin(margin)` for every normal.
pub fn strategy_two(normals: &[[f64; 3]], margin_deg: f64) -> Option<[f64; 3]> {
    let k = normals.len();
    if k < 2 {
        return normals.first().copied();
    }
    let (mut ia, mut ib, mut worst) = (0, 1, f64::INFINITY);
    for i in 0..k {
        for j in i + 1..k {
            let d = dot(normals[i], normals[j]);
            if d < worst {
                worst = d;
                ia = i;
                ib = j;
            }
        }
    }
    let (na, nb) = (normals[ia], normals[ib]);
    let e1 = normalize(add(na, nb))?;
    let e2 = normalize(cross(na, nb))?;
    if dot(add(na, nb), add(na, nb)) < 1e-20 {
        return None; // cusp: n_a ≈ −n_b
    }
    let s = margin_deg.to_radians().sin();
    let pi = std::f64::consts::PI;
    let (mut lo, mut hi) = (-pi / 2.0, pi / 2.0);
    for n in normals {
        let a = dot(e1, *n);
        let b = dot(e2, *n);
        let r = a.hypot(b);
        if r < 1e-12 {
            if s > 0.0 {
                return None;
            }
            continue;
        }
        if s / r > 1.0 {
            return None;
        }
        let phi = b.atan2(a);
        let gamma = (s / r).acos();
        // The arc [phi - gamma, phi + gamma] has length <= π and [lo, hi] < π: at most one of the
        // 2π-shifted copies overlaps, and the overlap is one interval.
        let mut hit = false;
        for shift in [0.0, 2.0 * pi, -2.0 * pi] {
            let (al, ah) = (phi - gamma + shift, phi + gamma + shift);
            if ah >= lo && al <= hi {
                lo = lo.max(al);
                hi = hi.min(ah);
                hit = true;
                break;
            }
        }
        if !hit || lo > hi {
            return None;
        }
    }
    let th = 0.5 * (lo + hi);
    normalize(add(scale(e1, th.cos()), scale(e2, th.sin())))
}

/// Solves the 3×3 system with rows `m` and right-hand side `(1, 1, 1)` (Cramer's rule).
fn solve_ones(m: [[f64; 3]; 3]) -> Option<[f64; 3]> {
    let det = dot(m[0], cross(m[1], m[2]));
    if det.abs() < 1e-9 {
        return None;
    }
    // x = (m1×m2 + m2×m0 + m0×m1) / det for rhs of ones.
    let x = add(add(cross(m[1], m[2]), cross(m[2], m[0])), cross(m[0], m[1]));
    Some(scale(x, 1.0 / det))
}

/// Strategy III: Aubry & Löhner's most normal normal, the centre of the minimal spherical cap
/// enclosing all normals. `None` when the normals do not fit in an open hemisphere (then no
/// visible direction exists).
pub fn strategy_three(normals: &[[f64; 3]]) -> Option<[f64; 3]> {
    const TOL: f64 = 1e-10;
    let k = normals.len();
    match k {
        0 => return None,
        1 => return Some(normals[0]),
        _ => {}
    }
    let encloses = |c: [f64; 3], r: f64| normals.iter().all(|n| dot(c, *n) >= r - TOL);
    let mut best: Option<[f64; 3]> = None;
    let mut best_r = 0.0; // r = cos(cap radius); r <= 0 is a hemisphere or more: rejected
    for i in 0..k {
        for j in i + 1..k {
            let Some(c) = normalize(add(normals[i], normals[j])) else { continue };
            let r = dot(c, normals[i]);
            if r > best_r && encloses(c, r) {
                best_r = r;
                best = Some(c);
            }
        }
    }
    if best.is_some() {
        return best; // an enclosing diametral cap is minimal
    }
    for i in 0..k {
        for j in i + 1..k {
            for l in j + 1..k {
                let Some(x) = solve_ones([normals[i], normals[j], normals[l]]) else { continue };
                let Some(c) = normalize(x) else { continue };
                let r = dot(c, normals[i]);
                if r > best_r && encloses(c, r) {
                    best_r = r;
                    best = Some(c);
                }
            }
        }
    }
    // Among triple caps the *smallest enclosing* one is wanted, i.e. the one with the largest r
    // that encloses: the loop keeps exactly that.
    best
}

/// Which rule produced a direction (for diagnostics and tests).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub enum DirectionRule {
    /// Flat node: plain average.
    Flat,
    /// Strategy I.
    GroupMean,
    /// Strategy II.
    WedgeBisector,
    /// Strategy III.
    MostNormal,
}

/// The marching direction of a node from its manifold normals, or `None` when no visible
/// direction exists (the node stops with [`crate::StopReason::NoVisibleDirection`]).
pub fn marching_direction(
    normals: &[[f64; 3]],
    class: NodeClass,
    flat: bool,
    t: &LayerTuning,
) -> Option<([f64; 3], DirectionRule)> {
    marching_direction_min_dot(normals, class, flat, t).map(|(d, r, _)| (d, r))
}

/// [`marching_direction`] and [`min_dot`] of the direction with the normals (each candidate's
/// `min_dot` is computed once and gives both its quality and its visibility).
pub fn marching_direction_min_dot(
    normals: &[[f64; 3]],
    class: NodeClass,
    flat: bool,
    t: &LayerTuning,
) -> Option<([f64; 3], DirectionRule, f64)> {
    let margin = t.visibility_margin_deg;
    // `is_visible(d, normals, margin)` with the sine computed once
    let sin_margin = margin.to_radians().sin();
    // `q_angle_deg` from the `min_dot`
    if flat || class == NodeClass::Flat {
        if let Some(d) = mean_normal(normals) {
            let md = min_dot(d, normals);
            if md >= sin_margin && (flat || q_angle_from_min_dot(md) < t.early_exit_deg) {
                return Some((d, DirectionRule::Flat, md));
            }
        }
    }
    let mut best: Option<([f64; 3], DirectionRule, f64)> = None;
    let mut best_q = f64::INFINITY;
    let mut consider =
        |d: Option<[f64; 3]>, rule: DirectionRule, best: &mut Option<([f64; 3], DirectionRule, f64)>| -> bool {
            if let Some(d) = d {
                let md = min_dot(d, normals);
                // visible first: the angle only matters for a visible candidate
                if md >= sin_margin {
                    let q = q_angle_from_min_dot(md);
                    if q < best_q {
                        best_q = q;
                        *best = Some((d, rule, md));
                    }
                }
            }
            best_q < t.early_exit_deg
        };
    if consider(strategy_one(normals, t.group_angle_deg), DirectionRule::GroupMean, &mut best) {
        return best;
    }
    if consider(strategy_two(normals, margin), DirectionRule::WedgeBisector, &mut best) {
        return best;
    }
    consider(strategy_three(normals), DirectionRule::MostNormal, &mut best);
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n(v: [f64; 3]) -> [f64; 3] {
        normalize(v).unwrap()
    }
    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        dot(a, b) > 1.0 - tol
    }
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];

    #[test]
    fn strategy_one_without_allocation_is_the_reference() {
        for k in 1..20usize {
            for seed in 0..40usize {
                let ns: Vec<[f64; 3]> = (0..k)
                    .map(|i| {
                        let a = (seed * 31 + i * 7) as f64;
                        n([(a * 0.37).sin() * 0.6, (a * 0.73).cos() * 0.6, 1.0 - 0.2 * (seed % 5) as f64])
                    })
                    .collect();
                for deg in [5.0, 25.0, 60.0] {
                    let a = strategy_one(&ns, deg).map(|d| d.map(f64::to_bits));
                    let b = strategy_one_grouped(&ns, deg).map(|d| d.map(f64::to_bits));
                    assert_eq!(a, b, "k {k} seed {seed} deg {deg}");
                }
            }
        }
    }

    #[test]
    fn flat_node_averages() {
        let t = LayerTuning::default();
        let ns = [Z, n([0.01, 0.0, 1.0]), n([0.0, 0.01, 1.0])];
        let (d, rule) = marching_direction(&ns, NodeClass::Flat, true, &t).unwrap();
        assert_eq!(rule, DirectionRule::Flat);
        assert!(is_visible(d, &ns, 0.0));
    }

    #[test]
    fn convex_edge_90_bisects() {
        // two faces each side, many more triangles on one side: III is unbiased
        let ns = [Z, Z, Z, Z, X];
        let d3 = strategy_three(&ns).unwrap();
        assert!(close(d3, n([1.0, 0.0, 1.0]), 1e-12));
        let d2 = strategy_two(&ns, 2.0).unwrap();
        assert!(close(d2, n([1.0, 0.0, 1.0]), 1e-12));
        let d1 = strategy_one(&ns, 25.0).unwrap();
        assert!(close(d1, n([1.0, 0.0, 1.0]), 1e-12));
        let (d, _) = marching_direction(&ns, NodeClass::Convex, false, &LayerTuning::default()).unwrap();
        assert!((q_angle_deg(d, &ns) - 45.0).abs() < 1e-6);
    }

    #[test]
    fn concave_edge_90_bisects() {
        // same normals as a convex edge; the class only changes α and smoothing
        let ns = [Z, X, X];
        let (d, _) = marching_direction(&ns, NodeClass::Concave, false, &LayerTuning::default()).unwrap();
        assert!(close(d, n([1.0, 0.0, 1.0]), 1e-9));
    }

    #[test]
    fn cube_corner_most_normal() {
        let ns = [X, X, Y, Z, Z, Z];
        let d = strategy_three(&ns).unwrap();
        assert!(close(d, n([1.0, 1.0, 1.0]), 1e-12));
        let (d, _) = marching_direction(&ns, NodeClass::Convex, false, &LayerTuning::default()).unwrap();
        assert!((q_angle_deg(d, &ns) - 54.7356).abs() < 1e-3);
    }

    #[test]
    fn saddle_is_visible() {
        let ns = [n([1.0, 0.0, 1.0]), n([0.0, 1.0, 1.0]), n([-1.0, 0.0, 1.0]), n([0.0, -1.0, 1.0]), Z];
        let (d, _) = marching_direction(&ns, NodeClass::Saddle, false, &LayerTuning::default()).unwrap();
        assert!(close(d, Z, 1e-9));
    }

    #[test]
    fn knife_edge_uses_wedge() {
        // 10° wedge: normals 170° apart
        let a = n([(85f64).to_radians().cos(), 0.0, (85f64).to_radians().sin()]);
        let b = n([(85f64).to_radians().cos(), 0.0, -(85f64).to_radians().sin()]);
        let ns = [a, a, b, Y, a];
        // the y-normal is a tip face: still admits a visible direction
        let ns = &ns[..];
        let d2 = strategy_two(ns, 2.0).unwrap();
        assert!(is_visible(d2, ns, 2.0));
        let d3 = strategy_three(ns).unwrap();
        assert!(is_visible(d3, ns, 2.0));
        let (d, _) = marching_direction(ns, NodeClass::Convex, false, &LayerTuning::default()).unwrap();
        assert!(is_visible(d, ns, 2.0));
    }

    #[test]
    fn cusp_has_no_visible_direction() {
        let ns = [Z, [0.0, 0.0, -1.0], X];
        assert!(strategy_three(&ns).is_none());
        assert!(marching_direction(&ns, NodeClass::Convex, false, &LayerTuning::default()).is_none());
        // normals not in any open hemisphere
        let ns = [X, Y, Z, n([-1.0, -1.0, -1.0])];
        assert!(strategy_three(&ns).is_none());
    }

    /// The shortcut of [`warm_start_keeps`] gives the answer of the two angles, on random,
    /// equal, nearly equal and out-of-range dot products and several allowances.
    #[test]
    fn warm_start_shortcut_is_the_angle_test() {
        let mut u = crate::test_rng::xorshift(0x2545_f491_4f6c_dd1d);
        let mut rnd = || u() * 2.2 - 1.1;
        for _ in 0..200_000 {
            let a = rnd();
            let b = match (a * 1e6) as i64 % 4 {
                0 => a,
                1 => f64::from_bits(a.to_bits() + 1),
                2 => f64::from_bits(a.to_bits().wrapping_sub(3)),
                _ => rnd(),
            };
            for w in [1e-6, 1e-3, 0.5, 10.0] {
                let want = a.clamp(-1.0, 1.0).acos().to_degrees() <= b.clamp(-1.0, 1.0).acos().to_degrees() + w;
                assert_eq!(warm_start_keeps(a, b, w), want, "{a} {b} {w}");
            }
        }
    }
}
