//! The exact tests of the recovery: orientation with the axis-plane shortcut, segment against
//! triangle and segment, a tet against constraint triangles, coplanar overlap. Every answer is
//! decided by exact predicates (`orient3d`, `orient2d`), never by a tolerance.

use crate::flips::face_key;
use crate::tds::{EDGES, FACE_VERTS, GHOST};
use strata_predicates::orient3d_filtered;
use strata_predicates::{orient2d, Sign};

/// `orient3d` (exact): zero at once when the four points lie on one axis-aligned plane (the
/// same coordinate, exactly), the common degenerate case here (farfield box faces, symmetry
/// planes) that the floating-point filter cannot decide and that would otherwise take the
/// full exact evaluation; otherwise [`orient3d_filtered`].
#[inline]
pub(crate) fn o3d(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    if on_axis_plane(a, b, c, d) {
        return Sign::Zero;
    }
    orient3d_filtered(a, b, c, d)
}

/// True when the four points have one coordinate exactly equal (exact test).
#[inline]
pub(crate) fn on_axis_plane(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> bool {
    (0..3).any(|k| a[k] == b[k] && a[k] == c[k] && a[k] == d[k])
}

/// Exact: the open segment `pq` crosses the open triangle `abc` transversally.
#[inline]
pub fn seg_cross_tri(p: &[f64; 3], q: &[f64; 3], a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    let o1 = o3d(a, b, c, p);
    let o2 = o3d(a, b, c, q);
    if o1 == Sign::Zero || o2 == Sign::Zero || o1 == o2 {
        return false;
    }
    let s1 = o3d(p, q, a, b);
    if s1 == Sign::Zero {
        return false;
    }
    let s2 = o3d(p, q, b, c);
    if s2 != s1 {
        return false;
    }
    o3d(p, q, c, a) == s1
}

/// Like [`seg_cross_tri`] but also true when the segment passes through an edge or a vertex of
/// the triangle (closed triangle, open segment, transversal). The reference for the face tests
/// of [`row_touched`], which evaluates them sharing the orientations of the tet's edges.
#[cfg(test)]
pub(crate) fn seg_hits_tri_closed(p: &[f64; 3], q: &[f64; 3], a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    let o1 = o3d(a, b, c, p);
    let o2 = o3d(a, b, c, q);
    if o1 == Sign::Zero || o2 == Sign::Zero || o1 == o2 {
        return false;
    }
    let s = [o3d(p, q, a, b), o3d(p, q, b, c), o3d(p, q, c, a)];
    !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
}

pub(super) fn proj(p: &[f64; 3], k: usize) -> [f64; 2] {
    [p[(k + 1) % 3], p[(k + 2) % 3]]
}

/// Exact: the segments `ab` and `pq` (four distinct points) are coplanar and cross at a point
/// interior to both, or overlap collinearly.
pub(crate) fn seg_cross_seg(a: &[f64; 3], b: &[f64; 3], p: &[f64; 3], q: &[f64; 3]) -> bool {
    if o3d(a, b, p, q) != Sign::Zero {
        return false;
    }
    for k in 0..3 {
        let (a2, b2, p2, q2) = (proj(a, k), proj(b, k), proj(p, k), proj(q, k));
        let s1 = orient2d(a2, b2, p2);
        let s2 = orient2d(a2, b2, q2);
        let s3 = orient2d(p2, q2, a2);
        let s4 = orient2d(p2, q2, b2);
        if s1 == Sign::Zero && s2 == Sign::Zero && s3 == Sign::Zero && s4 == Sign::Zero {
            continue; // degenerate projection (or all collinear)
        }
        return s1 != s2 && s1 != Sign::Zero && s2 != Sign::Zero && s3 != s4 && s3 != Sign::Zero && s4 != Sign::Zero
            || (s1 == Sign::Zero || s2 == Sign::Zero || s3 == Sign::Zero || s4 == Sign::Zero)
                && touching(a2, b2, p2, q2);
    }
    // all four collinear: overlap if the intervals overlap
    let k = (0..3).max_by(|&i, &j| (a[i] - b[i]).abs().total_cmp(&(a[j] - b[j]).abs())).unwrap_or(0);
    let (lo1, hi1) = (a[k].min(b[k]), a[k].max(b[k]));
    let (lo2, hi2) = (p[k].min(q[k]), p[k].max(q[k]));
    lo1 < hi2 && lo2 < hi1
}

/// 2D: degenerate contact where one endpoint lies on the other segment's interior.
fn touching(a: [f64; 2], b: [f64; 2], p: [f64; 2], q: [f64; 2]) -> bool {
    let on = |x: [f64; 2], s: [f64; 2], t: [f64; 2]| {
        orient2d(s, t, x) == Sign::Zero
            && (x[0] - s[0]) * (x[0] - t[0]) <= 0.0
            && (x[1] - s[1]) * (x[1] - t[1]) <= 0.0
            && x != s
            && x != t
    };
    on(p, a, b) || on(q, a, b) || on(a, p, q) || on(b, p, q)
}

/// True when the (finite) tet `v` meets one of the triangles `tris` (an edge of the tet hits a
/// closed triangle transversally) or one of the segments `segs` (the segment crosses an edge
/// of the tet coplanarly, or hits a face of it).
pub(crate) fn row_touched(pts: &[[f64; 3]], v: &[u32; 4], tris: &[[u32; 3]], segs: &[(u32, u32)]) -> bool {
    if v.contains(&GHOST) {
        return false;
    }
    let p = |x: u32| &pts[x as usize];
    for tri in tris {
        // the side of each tet vertex once (4 orientations instead of 2 per edge); only the
        // edges with ends strictly on opposite sides can cross (seg_hits_tri_closed)
        let (ta, tb, tc) = (p(tri[0]), p(tri[1]), p(tri[2]));
        let side = v.map(|x| if tri.contains(&x) { Sign::Zero } else { o3d(ta, tb, tc, p(x)) });
        let pos = side.contains(&Sign::Positive);
        let neg = side.contains(&Sign::Negative);
        if !(pos && neg) {
            // a face of the tet in the triangle's plane, overlapping it, must go as well: the
            // tet's interior does not meet the triangle, but the face is not the triangle
            if side.iter().filter(|&&s| s == Sign::Zero).count() == 3 {
                let lv = side.iter().position(|&s| s != Sign::Zero).unwrap_or(0);
                let fv = FACE_VERTS[lv].map(|i| v[i]);
                if face_key(fv) != face_key(*tri) && coplanar_overlap(pts, tri, &fv) {
                    return true;
                }
            }
            continue;
        }
        for [i, j] in EDGES {
            if side[i] == Sign::Zero || side[j] == Sign::Zero || side[i] == side[j] {
                continue;
            }
            let (a, b) = (p(v[i]), p(v[j]));
            let s = [o3d(a, b, ta, tb), o3d(a, b, tb, tc), o3d(a, b, tc, ta)];
            if !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative)) {
                return true;
            }
        }
    }
    for &(a, b) in segs {
        let (pa, pb) = (p(a), p(b));
        // the orientation of the segment's line against each tet edge not at one of its ends, once:
        // it decides the coplanarity test of the edge and is one of the three tests of each face
        let mut eo = [None; 6];
        for (e, [i, j]) in EDGES.iter().enumerate() {
            let (x, y) = (v[*i], v[*j]);
            if x == a || x == b || y == a || y == b {
                continue;
            }
            let o = o3d(pa, pb, p(x), p(y));
            if o == Sign::Zero && seg_cross_seg(pa, pb, p(x), p(y)) {
                return true;
            }
            eo[e] = Some(o);
        }
        for fv in FACE_VERTS {
            let fv = [v[fv[0]], v[fv[1]], v[fv[2]]];
            if fv.contains(&a) || fv.contains(&b) {
                continue;
            }
            // seg_hits_tri_closed(pa, pb, face) with its line tests read from `eo`
            let s = [(fv[0], fv[1]), (fv[1], fv[2]), (fv[2], fv[0])].map(|(x, y)| {
                let i = v.iter().position(|&w| w == x).unwrap_or(0);
                let j = v.iter().position(|&w| w == y).unwrap_or(0);
                let e = EDGES.iter().position(|&[u, w]| (u, w) == (i.min(j), i.max(j))).unwrap_or(0);
                let o = eo[e].unwrap_or(Sign::Zero);
                if i < j {
                    o
                } else {
                    flip_sign(o)
                }
            });
            if s.contains(&Sign::Positive) && s.contains(&Sign::Negative) {
                continue;
            }
            let (f0, f1, f2) = (p(fv[0]), p(fv[1]), p(fv[2]));
            let o1 = o3d(f0, f1, f2, pa);
            let o2 = o3d(f0, f1, f2, pb);
            if o1 != Sign::Zero && o2 != Sign::Zero && o1 != o2 {
                return true;
            }
        }
    }
    false
}

/// Exact: the open triangles `t` and `f`, coplanar, overlap (share an interior point).
/// Decided in the axis projection where `t` projects to a non-degenerate triangle, by the
/// separating-axis test: two convex polygons have disjoint interiors iff the line through an
/// edge of one leaves the other entirely on its closed outer side.
pub(super) fn coplanar_overlap(pts: &[[f64; 3]], t: &[u32; 3], f: &[u32; 3]) -> bool {
    let Some(k) = (0..3).find(|&k| {
        let p = |x: u32| proj(&pts[x as usize], k);
        orient2d(p(t[0]), p(t[1]), p(t[2])) != Sign::Zero
    }) else {
        return false;
    };
    let p = |x: u32| proj(&pts[x as usize], k);
    let (a, b) = (t.map(p), f.map(p));
    let separates = |poly: &[[f64; 2]; 3], other: &[[f64; 2]; 3]| {
        let inner = orient2d(poly[0], poly[1], poly[2]);
        if inner == Sign::Zero {
            return true; // a degenerate projection has no interior to share
        }
        (0..3).any(|e| {
            let (u, w) = (poly[e], poly[(e + 1) % 3]);
            other.iter().all(|&x| {
                let s = orient2d(u, w, x);
                s == Sign::Zero || s != inner
            })
        })
    };
    !separates(&a, &b) && !separates(&b, &a)
}

/// The opposite sign.
#[inline]
pub(super) fn flip_sign(s: Sign) -> Sign {
    match s {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    }
}
