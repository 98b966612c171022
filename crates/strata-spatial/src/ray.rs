//! Ray, segment and nearest-point queries on a [`TriBvh`].
//!
//! Which triangles a segment meets is decided exactly ([`segment_triangle`], on `orient3d`
//! signs); the traversal that proposes candidates is conservative (see
//! [`Bvh::traverse_segment`](crate::Bvh::traverse_segment)). The hit parameter `t` is a floating
//! construction: the Möller–Trumbore-style plane intersection `t = n·(a − o) / n·d`
//! (T. Möller, B. Trumbore, "Fast, minimum storage ray-triangle intersection", J. Graphics Tools
//! 2(1):21–28, 1997), clamped to the segment; in the coplanar case the entry point over the
//! triangle's edges (closest points of two segments, C. Ericson, "Real-Time Collision
//! Detection", 2005, §5.1.9).

use crate::seg_tri::{point_on_triangle, segment_triangle, segments_intersect, SegTriContact};
use crate::tri_bvh::TriBvh;
use crate::tri_tri::Triangle;

/// A segment or ray hit.
#[derive(Copy, Clone, PartialEq, Debug)]
pub struct Hit {
    /// The triangle hit (index into the triangles of the [`TriBvh`]).
    pub tri: u32,
    /// Hit parameter: for [`TriBvh::ray_first_hit`] the distance along the ray in units of the
    /// direction's length, in `[0, max_t]`; for the segment queries the fraction in `[0, 1]`
    /// from `a` to `b`. A floating-point construction (the decision that the triangle is hit is
    /// exact).
    pub t: f64,
    /// How the segment meets the triangle (exact).
    pub contact: SegTriContact,
}

/// Result of [`TriBvh::closest_point`].
#[derive(Copy, Clone, PartialEq, Debug)]
pub struct Closest {
    /// The nearest triangle (smallest id among equally near ones).
    pub tri: u32,
    /// The nearest point on it.
    pub point: [f64; 3],
    /// Its distance to the query point.
    pub dist: f64,
}

#[inline]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline]
fn axpy(a: &[f64; 3], s: f64, d: &[f64; 3]) -> [f64; 3] {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}
#[inline]
fn finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|x| x.is_finite())
}

/// Parameter `s ∈ [0, 1]` on `p1 → q1` of the closest approach to segment `p2 q2` (Ericson
/// 2005, §5.1.9).
fn closest_param_on_first(p1: &[f64; 3], q1: &[f64; 3], p2: &[f64; 3], q2: &[f64; 3]) -> f64 {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let a = dot(&d1, &d1);
    let e = dot(&d2, &d2);
    let f = dot(&d2, &r);
    if a <= 0.0 {
        return 0.0;
    }
    let c = dot(&d1, &r);
    if e <= 0.0 {
        return (-c / a).clamp(0.0, 1.0);
    }
    let b = dot(&d1, &d2);
    let denom = a * e - b * b;
    let mut s = if denom > 0.0 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
    let t = (b * s + f) / e;
    if t < 0.0 {
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    if s.is_finite() {
        s
    } else {
        0.0
    }
}

/// Fraction along `o → e` where the segment first meets the triangle it is known to meet.
fn hit_fraction(o: &[f64; 3], e: &[f64; 3], t: &Triangle, contact: SegTriContact) -> f64 {
    let d = sub(e, o);
    if contact != SegTriContact::Coplanar {
        let n = cross(&sub(&t[1], &t[0]), &sub(&t[2], &t[0]));
        let den = dot(&n, &d);
        let s = dot(&n, &sub(&t[0], o)) / den;
        if s.is_finite() {
            return s.clamp(0.0, 1.0);
        }
    }
    if point_on_triangle(o, &t[0], &t[1], &t[2]) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for k in 0..3 {
        let (u, v) = (&t[k], &t[(k + 1) % 3]);
        if segments_intersect(o, e, u, v) {
            best = best.min(closest_param_on_first(o, e, u, v));
        }
    }
    if best.is_finite() {
        best
    } else {
        0.0
    }
}

/// Closest point of triangle `a, b, c` to `p` (Ericson 2005, §5.1.5), robust to degenerate
/// triangles through the region tests ([`strata_mesh::geom::closest_point_on_triangle`]).
pub fn closest_point_on_triangle(p: &[f64; 3], t: &Triangle) -> [f64; 3] {
    strata_mesh::geom::closest_point_on_triangle(*p, t[0], t[1], t[2])
}

/// Slack on the pruning fraction so that near-equal hits (e.g. on a shared edge) are all seen
/// and the tie-break by id decides; a construction tolerance, not a decision.
const PRUNE_SLACK: f64 = 1e-9;

impl TriBvh {
    /// The first triangle met by the closed segment `a → b`, skipping triangles with
    /// `ignore(i) == true` (e.g. the ring of the vertex the segment starts from).
    ///
    /// The set of triangles met is decided exactly; among them the one with the smallest
    /// (floating) hit fraction `t ∈ [0, 1]` is returned, the smallest id on ties. `None` when
    /// nothing is met or an endpoint is not finite.
    pub fn segment_first_hit(&self, a: &[f64; 3], b: &[f64; 3], mut ignore: impl FnMut(u32) -> bool) -> Option<Hit> {
        if !finite3(a) || !finite3(b) {
            return None;
        }
        let mut best: Option<Hit> = None;
        self.bvh.traverse_segment(a, b, |i, _| {
            if ignore(i) {
                return None;
            }
            let t = self.tri_unchecked(i);
            let contact = segment_triangle(a, b, &t[0], &t[1], &t[2]);
            if !contact.intersects() {
                return None;
            }
            let s = hit_fraction(a, b, &t, contact);
            let better = match best {
                None => true,
                Some(h) => s < h.t || (s == h.t && i < h.tri),
            };
            if better {
                best = Some(Hit { tri: i, t: s, contact });
            }
            best.map(|h| h.t + PRUNE_SLACK)
        });
        best
    }

    /// The first triangle hit by the ray `origin + t·dir`, `t ∈ [0, max_t]`, skipping ignored
    /// triangles; `Hit::t` is in units of `dir` (the distance when `dir` is a unit vector).
    ///
    /// The ray is the exact segment from `origin` to the rounded point `origin + max_t·dir`
    /// ([`TriBvh::segment_first_hit`]). `None` for non-finite input, `max_t < 0` or a zero `dir`
    /// that meets nothing at `origin`.
    pub fn ray_first_hit(
        &self,
        origin: &[f64; 3],
        dir: &[f64; 3],
        max_t: f64,
        ignore: impl FnMut(u32) -> bool,
    ) -> Option<Hit> {
        if !max_t.is_finite() || max_t < 0.0 || !finite3(dir) {
            return None;
        }
        let end = axpy(origin, max_t, dir);
        let mut h = self.segment_first_hit(origin, &end, ignore)?;
        h.t *= max_t;
        Some(h)
    }

    /// Every triangle met by the closed segment `a → b` (ignored ones skipped), sorted by
    /// triangle id; `Hit::t` is the fraction along the segment. Exact decisions.
    pub fn segment_hits(&self, a: &[f64; 3], b: &[f64; 3], mut ignore: impl FnMut(u32) -> bool) -> Vec<Hit> {
        let mut out = Vec::new();
        if !finite3(a) || !finite3(b) {
            return out;
        }
        self.bvh.traverse_segment(a, b, |i, _| {
            if ignore(i) {
                return None;
            }
            let t = self.tri_unchecked(i);
            let contact = segment_triangle(a, b, &t[0], &t[1], &t[2]);
            if contact.intersects() {
                out.push(Hit { tri: i, t: hit_fraction(a, b, &t, contact), contact });
            }
            None
        });
        out.sort_unstable_by_key(|h| h.tri);
        out
    }

    /// True when the closed segment `a → b` meets any non-ignored triangle (exact; stops at the
    /// first one found).
    pub fn segment_hits_any(&self, a: &[f64; 3], b: &[f64; 3], mut ignore: impl FnMut(u32) -> bool) -> bool {
        if !finite3(a) || !finite3(b) {
            return false;
        }
        let mut found = false;
        self.bvh.traverse_segment(a, b, |i, _| {
            if found || ignore(i) {
                return None;
            }
            let t = self.tri_unchecked(i);
            if segment_triangle(a, b, &t[0], &t[1], &t[2]).intersects() {
                found = true;
                return Some(-1.0); // prunes everything left
            }
            None
        });
        found
    }

    /// The nearest non-ignored triangle to `p` within `max_dist` (floating point; ties to the
    /// smaller id). `None` when nothing is that close or `p` is not finite.
    pub fn closest_point(&self, p: &[f64; 3], max_dist: f64, ignore: impl FnMut(u32) -> bool) -> Option<Closest> {
        let mut stack = Vec::new();
        self.closest_point_pruned(p, max_dist, &mut stack, |_| true, ignore)
    }

    /// [`TriBvh::closest_point`] that enters a tree node only when `enter(node)` holds (nodes
    /// indexed as in [`Bvh::node_values`](crate::Bvh::node_values) of [`TriBvh::bvh`]), with
    /// `stack` the traversal's reusable work stack. When
    /// `enter` is false only for subtrees whose every triangle `ignore` skips, the answer is
    /// exactly that of [`TriBvh::closest_point`] (see
    /// [`Bvh::traverse_nearest_pruned`](crate::Bvh::traverse_nearest_pruned)).
    pub fn closest_point_pruned(
        &self,
        p: &[f64; 3],
        max_dist: f64,
        stack: &mut Vec<(u32, f64)>,
        enter: impl FnMut(u32) -> bool,
        mut ignore: impl FnMut(u32) -> bool,
    ) -> Option<Closest> {
        if !finite3(p) {
            return None;
        }
        let mut best: Option<(f64, u32, [f64; 3])> = None;
        self.bvh.traverse_nearest_pruned(p, max_dist, stack, enter, |i, _| {
            if ignore(i) {
                return None;
            }
            let q = closest_point_on_triangle(p, &self.tri_unchecked(i));
            let d = sub(&q, p);
            let d2 = dot(&d, &d);
            let better = match best {
                None => d2 <= max_dist * max_dist,
                Some((bd, bi, _)) => d2 < bd || (d2 == bd && i < bi),
            };
            if better {
                best = Some((d2, i, q));
            }
            Some(d2)
        });
        best.map(|(d2, tri, point)| Closest { tri, point, dist: d2.sqrt() })
    }
}
