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

/// Half-width, on the cosine, of the band around a [`QLimit`]'s cosine inside which the angle
/// itself is computed: far above the rounding of the cosine, of `acos` and of `to_degrees`
/// (a few 1e-16 on the cosine, a few 1e-13° on the angle), so outside the band the cosine alone
/// gives the answer of the angle test.
pub const Q_COS_BAND: f64 = 1e-9;

/// A bound on the quality angle `Q(d)`, with its cosine computed once.
#[derive(Clone, Copy, Debug)]
pub struct QLimit {
    deg: f64,
    /// `cos(deg)`, or NaN (no shortcut) for a bound outside `[1e-3°, 179°]`.
    cos: f64,
}

impl QLimit {
    /// The bound `deg` (degrees).
    pub fn new(deg: f64) -> Self {
        let cos = if (1e-3..=179.0).contains(&deg) { deg.to_radians().cos() } else { f64::NAN };
        Self { deg, cos }
    }

    /// `q_angle_from_min_dot(md) < deg`. `acos` is decreasing with a slope of magnitude at
    /// least 1, so a cosine more than [`Q_COS_BAND`] above `cos(deg)` is an angle more than
    /// 1e-9 rad below `deg` (and below it likewise): the rounding cannot change the answer,
    /// and only a cosine inside the band needs the `acos`.
    #[inline]
    pub fn below(&self, md: f64) -> bool {
        let c = md.clamp(-1.0, 1.0);
        if c > self.cos + Q_COS_BAND {
            return true;
        }
        if c < self.cos - Q_COS_BAND {
            return false;
        }
        q_angle_from_min_dot(md) < self.deg
    }
}

/// The thresholds of [`marching_direction`], computed once from the tuning (the layer loop
/// makes them once per march instead of once per node).
#[derive(Clone, Copy, Debug)]
pub struct DirectionLimits {
    /// `sin` of the visibility margin: `d` is visible when `min_dot(d, ·) ≥ sin_margin`.
    pub sin_margin: f64,
    margin_deg: f64,
    group_deg: f64,
    /// `cos` of Strategy I's grouping angle.
    cos_group: f64,
    /// Cosine of a bit less than half the grouping angle: normals all closer than that to
    /// their mean are pairwise closer than the grouping angle, so Strategy I makes one group.
    cos_half_group: f64,
    early_exit: QLimit,
}

impl DirectionLimits {
    /// The limits of the tuning `t`.
    pub fn new(t: &LayerTuning) -> Self {
        Self {
            sin_margin: t.visibility_margin_deg.to_radians().sin(),
            margin_deg: t.visibility_margin_deg,
            group_deg: t.group_angle_deg,
            cos_group: t.group_angle_deg.to_radians().cos(),
            cos_half_group: crate::classify::flat_half_cos(t.group_angle_deg),
            early_exit: QLimit::new(t.early_exit_deg),
        }
    }

    /// `q_angle_from_min_dot(md) < early_exit_deg` (the hill climbing's early exit).
    #[inline]
    pub fn exits_early(&self, md: f64) -> bool {
        self.early_exit.below(md)
    }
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
    strategy_one_cos(normals, group_deg, group_deg.to_radians().cos())
}

/// [`strategy_one`] with `c = cos(group_deg)` given.
fn strategy_one_cos(normals: &[[f64; 3]], group_deg: f64, c: f64) -> Option<[f64; 3]> {
    const MAX: usize = 64;
    if normals.len() > MAX {
        return strategy_one_grouped(normals, group_deg);
    }
    // Same grouping and sums as `strategy_one_grouped`, without allocating: group ids per
    // normal, members summed in insertion (= index) order, groups in creation order.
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

/// [`strategy_one`] of normals that make one group, from their normalised mean `d` (as
/// [`mean_normal`] gives it): the mean of the one group mean.
#[inline]
fn strategy_one_of_one_group(d: [f64; 3]) -> Option<[f64; 3]> {
    let s = add([0.0; 3], d);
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
    marching_direction_with(normals, class, flat, &DirectionLimits::new(t), None)
}

/// [`marching_direction_min_dot`] with the limits given, and optionally `mean = (d, md)`: the
/// normals' [`mean_normal`] `d` and its [`min_dot`] `md`, as the layer loop's geometry pass has
/// them (`md = -inf`: not known). The same result, bit for bit, with or without `mean`: the
/// flat rule takes the mean given, and when every normal is within half the grouping angle of
/// it Strategy I makes one group, whose mean is that mean (the grouping is skipped).
pub fn marching_direction_with(
    normals: &[[f64; 3]],
    class: NodeClass,
    flat: bool,
    lim: &DirectionLimits,
    mean: Option<([f64; 3], f64)>,
) -> Option<([f64; 3], DirectionRule, f64)> {
    let sin_margin = lim.sin_margin;
    let mean = mean.filter(|&(_, md)| md != f64::NEG_INFINITY);
    if flat || class == NodeClass::Flat {
        let dm = match mean {
            Some(dm) => Some(dm),
            None => mean_normal(normals).map(|d| (d, min_dot(d, normals))),
        };
        if let Some((d, md)) = dm {
            if md >= sin_margin && (flat || lim.exits_early(md)) {
                return Some((d, DirectionRule::Flat, md));
            }
        }
    }
    let mut best: Option<([f64; 3], DirectionRule, f64)> = None;
    // the best visible candidate's `min_dot` and, once needed, its angle
    let mut best_q = f64::INFINITY;
    let mut consider =
        |d: Option<[f64; 3]>, rule: DirectionRule, best: &mut Option<([f64; 3], DirectionRule, f64)>| -> bool {
            if let Some(d) = d {
                let md = min_dot(d, normals);
                // visible first: the angle only matters for a visible candidate
                if md >= sin_margin {
                    // the first visible candidate wins without its angle when it exits early
                    if best.is_none() && lim.exits_early(md) {
                        *best = Some((d, rule, md));
                        return true;
                    }
                    let q = q_angle_from_min_dot(md);
                    if q < best_q {
                        best_q = q;
                        *best = Some((d, rule, md));
                    }
                }
            }
            best_q < lim.early_exit.deg
        };
    let one = match mean {
        Some((d, md)) if md > lim.cos_half_group => strategy_one_of_one_group(d),
        _ => strategy_one_cos(normals, lim.group_deg, lim.cos_group),
    };
    if consider(one, DirectionRule::GroupMean, &mut best) {
        return best;
    }
    if consider(strategy_two(normals, lim.margin_deg), DirectionRule::WedgeBisector, &mut best) {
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

    /// [`QLimit::below`] gives the answer of the angle, on random cosines, cosines right at
    /// the bound's cosine (within a few ulps and within the band), out-of-range ones, and
    /// bounds inside and outside the shortcut's range.
    #[test]
    fn q_limit_is_the_angle_test() {
        let mut u = crate::test_rng::xorshift(0x5851_f42d_4c95_7f2d);
        for deg in [0.0, 1e-4, 1e-3, 2.0, 30.0, 45.0, 89.9, 90.0, 120.0, 179.0, 180.0] {
            let lim = QLimit::new(deg);
            let c = deg.to_radians().cos();
            for k in 0..100_000 {
                let md = match k % 5 {
                    0 => u() * 2.4 - 1.2,
                    1 => f64::from_bits(c.to_bits().wrapping_add((u() * 64.0) as u64).wrapping_sub(32)),
                    2 => c + (u() - 0.5) * 4.0 * Q_COS_BAND,
                    3 => c + (u() - 0.5) * 1e-6,
                    _ => c + (u() - 0.5) * 1e-3,
                };
                assert_eq!(lim.below(md), q_angle_from_min_dot(md) < deg, "{deg} {md}");
            }
        }
    }

    /// The hill climbing as it was before [`DirectionLimits`]: every angle by `acos`, the
    /// thresholds from the tuning per call (the reference of the test below).
    fn reference_direction(
        normals: &[[f64; 3]],
        class: NodeClass,
        flat: bool,
        t: &LayerTuning,
    ) -> Option<([f64; 3], DirectionRule, f64)> {
        let sin_margin = t.visibility_margin_deg.to_radians().sin();
        if flat || class == NodeClass::Flat {
            if let Some(d) = mean_normal(normals) {
                let md = min_dot(d, normals);
                if md >= sin_margin && (flat || q_angle_from_min_dot(md) < t.early_exit_deg) {
                    return Some((d, DirectionRule::Flat, md));
                }
            }
        }
        let mut best = None;
        let mut best_q = f64::INFINITY;
        let candidates = [
            (strategy_one(normals, t.group_angle_deg), DirectionRule::GroupMean),
            (strategy_two(normals, t.visibility_margin_deg), DirectionRule::WedgeBisector),
            (strategy_three(normals), DirectionRule::MostNormal),
        ];
        for (d, rule) in candidates {
            if let Some(d) = d {
                let md = min_dot(d, normals);
                if md >= sin_margin {
                    let q = q_angle_from_min_dot(md);
                    if q < best_q {
                        best_q = q;
                        best = Some((d, rule, md));
                    }
                }
            }
            if best_q < t.early_exit_deg {
                break;
            }
        }
        best
    }

    /// Random sets of normals around a random axis, spread across the grouping and early-exit
    /// angles.
    fn random_normal_sets(seed: u64, count: usize) -> Vec<Vec<[f64; 3]>> {
        let mut rnd = crate::test_rng::xorshift(seed);
        (0..count)
            .map(|_| {
                let k = 1 + (rnd() * 9.0) as usize;
                let spread = (80.0 * rnd() * rnd()).to_radians();
                let axis = n([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]);
                (0..k)
                    .map(|_| {
                        let t = n(cross(axis, [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]));
                        let a = spread * rnd();
                        n(add(scale(axis, a.cos()), scale(t, a.sin())))
                    })
                    .collect()
            })
            .collect()
    }

    /// [`marching_direction_min_dot`] gives the reference's bits, and [`marching_direction_with`]
    /// gives them too with the mean
    /// given, with the mean marked unknown and without it, for every class and flat flag; the
    /// one-group shortcut of Strategy I (every normal within half the grouping angle of the
    /// mean) gives what the grouping gives, and is taken often.
    #[test]
    fn direction_with_the_mean_given_is_the_plain_direction() {
        let bits = |r: Option<([f64; 3], DirectionRule, f64)>| {
            r.map(|(d, rule, md)| (d.map(f64::to_bits), rule, md.to_bits()))
        };
        let (mut one_group, mut by_rule) = (0, [0usize; 4]);
        for t in
            [LayerTuning::default(), LayerTuning { group_angle_deg: 10.0, early_exit_deg: 5.0, ..Default::default() }]
        {
            let lim = DirectionLimits::new(&t);
            for ns in random_normal_sets(0x1234_5678_9abc_def1, 20_000) {
                let mean = mean_normal(&ns).map(|d| (d, min_dot(d, &ns)));
                if let Some((d, md)) = mean {
                    if md > lim.cos_half_group {
                        one_group += 1;
                        let a = strategy_one(&ns, t.group_angle_deg).map(|d| d.map(f64::to_bits));
                        assert_eq!(strategy_one_of_one_group(d).map(|d| d.map(f64::to_bits)), a, "{ns:?}");
                    }
                }
                for class in [NodeClass::Flat, NodeClass::Convex, NodeClass::Concave, NodeClass::Saddle] {
                    for flat in [false, true] {
                        let want = bits(reference_direction(&ns, class, flat, &t));
                        assert_eq!(bits(marching_direction_min_dot(&ns, class, flat, &t)), want, "{ns:?}");
                        assert_eq!(bits(marching_direction_with(&ns, class, flat, &lim, mean)), want, "{ns:?}");
                        let unknown = Some(([0.0; 3], f64::NEG_INFINITY));
                        assert_eq!(bits(marching_direction_with(&ns, class, flat, &lim, unknown)), want);
                        assert_eq!(bits(marching_direction_with(&ns, class, flat, &lim, None)), want);
                        if let Some((_, rule, _)) = marching_direction_min_dot(&ns, class, flat, &t) {
                            by_rule[rule as usize] += 1;
                        }
                    }
                }
            }
        }
        assert!(one_group > 5_000, "{one_group}");
        assert!(by_rule.iter().all(|&c| c > 100), "{by_rule:?}");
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
