//! Planes, and the exact decision whether a set of points or a patch is planar (symmetry
//! planes and other slip planes, algorithms.md §6).

use crate::geom::{cross, dot, normalize, scale, sub};
use crate::{PatchId, SurfaceMesh};
use strata_predicates::{orient3d, Sign};

/// A plane `normal · x = offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal (for an axis-aligned plane the unit axis vector).
    pub normal: [f64; 3],
    /// `normal · x` on the plane (for an axis-aligned plane: the shared coordinate, exactly).
    pub offset: f64,
    /// `Some(k)` when every point of the patch has coordinate `k` equal to `offset`, bit for bit.
    pub axis: Option<usize>,
}

impl Plane {
    /// The axis-aligned plane `x[axis] = value`.
    pub fn axis_aligned(axis: usize, value: f64) -> Plane {
        let mut normal = [0.0; 3];
        normal[axis] = 1.0;
        Plane { normal, offset: value, axis: Some(axis) }
    }

    /// `p` put on the plane: the coordinate copied (axis-aligned), or the orthogonal projection.
    #[inline]
    pub fn snap(&self, p: [f64; 3]) -> [f64; 3] {
        match self.axis {
            Some(k) => {
                let mut q = p;
                q[k] = self.offset;
                q
            }
            None => sub(p, scale(self.normal, dot(self.normal, p) - self.offset)),
        }
    }

    /// The axis dropped to map the plane to 2D: the axis of an axis-aligned plane, otherwise
    /// the largest normal component (a projection along it is one to one on the plane).
    #[inline]
    pub fn drop_axis(&self) -> usize {
        self.axis.unwrap_or_else(|| {
            let a = self.normal.map(f64::abs);
            if a[0] >= a[1] && a[0] >= a[2] {
                0
            } else if a[1] >= a[2] {
                1
            } else {
                2
            }
        })
    }

    /// 2D coordinates of `p`: the two coordinates other than [`Plane::drop_axis`], in cyclic
    /// order (`(y, z)`, `(z, x)`, `(x, y)`), so that orient2d is counter-clockwise seen from
    /// the `+drop_axis` side.
    #[inline]
    pub fn to_2d(&self, p: [f64; 3]) -> [f64; 2] {
        let k = self.drop_axis();
        [p[(k + 1) % 3], p[(k + 2) % 3]]
    }

    /// The point of the plane with 2D coordinates `q` ([`Plane::to_2d`]): the dropped
    /// coordinate is the plane's offset (axis-aligned, exact) or solved from the plane equation.
    #[inline]
    pub fn from_2d(&self, q: [f64; 2]) -> [f64; 3] {
        let k = self.drop_axis();
        let mut p = [0.0; 3];
        p[(k + 1) % 3] = q[0];
        p[(k + 2) % 3] = q[1];
        p[k] = match self.axis {
            Some(_) => self.offset,
            None => (self.offset - self.normal[(k + 1) % 3] * q[0] - self.normal[(k + 2) % 3] * q[1]) / self.normal[k],
        };
        p
    }

    /// Same plane as `other` (axis-aligned with the same coordinate, or the same normal up to
    /// sign and the same offset).
    pub fn same_as(&self, other: &Plane) -> bool {
        match (self.axis, other.axis) {
            (Some(a), Some(b)) => a == b && self.offset == other.offset,
            _ => {
                let d = dot(self.normal, other.normal);
                (d == 1.0 && self.offset == other.offset) || (d == -1.0 && self.offset == -other.offset)
            }
        }
    }
}

/// The plane of a set of points, decided exactly: axis-aligned when every point shares one
/// coordinate bit for bit, otherwise the plane of three well-spread points (the first point,
/// the farthest from it, and the one spanning the largest triangle with both) when every
/// point is coplanar with them by exact `orient3d`. `None` for fewer than three points, all
/// collinear points or points off that plane.
pub fn plane_of_points(points: &[[f64; 3]]) -> Option<Plane> {
    let a = *points.first()?;
    for k in 0..3 {
        if points.iter().all(|p| p[k] == a[k]) {
            return Some(Plane::axis_aligned(k, a[k]));
        }
    }
    let d2 = |p: &[f64; 3]| dot(sub(*p, a), sub(*p, a));
    let b = *points.iter().max_by(|p, q| d2(p).total_cmp(&d2(q)))?;
    let area2 = |p: &[f64; 3]| {
        let c = cross(sub(b, a), sub(*p, a));
        dot(c, c)
    };
    let c = *points.iter().max_by(|p, q| area2(p).total_cmp(&area2(q)))?;
    let normal = normalize(cross(sub(b, a), sub(c, a)))?;
    if area2(&c) == 0.0 || points.iter().any(|p| orient3d(&a, &b, &c, p) != Sign::Zero) {
        return None;
    }
    Some(Plane { normal, offset: dot(normal, a), axis: None })
}

/// The plane of patch `patch` of `surface` ([`plane_of_points`] of the corners of its
/// triangles), `None` when it is not planar or has no triangle.
pub fn patch_plane(surface: &SurfaceMesh, patch: PatchId) -> Option<Plane> {
    let mut used = vec![false; surface.points.len()];
    let mut pts = Vec::new();
    for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
        if *p == patch {
            for v in t {
                if !std::mem::replace(&mut used[v.idx()], true) {
                    pts.push(surface.points[v.idx()]);
                }
            }
        }
    }
    plane_of_points(&pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Planarity is exact: an axis-aligned set is recognised bit for bit, a tilted plane by
    /// orient3d, and one point off by an ulp is not planar.
    #[test]
    fn planes_are_decided_exactly() {
        let pts = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [0.3, 0.7, 1.0]];
        let p = plane_of_points(&pts).unwrap();
        assert_eq!(p.axis, Some(2));
        assert_eq!(p.offset, 1.0);
        let tilted = [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 2.0]];
        let q = plane_of_points(&tilted).unwrap();
        assert_eq!(q.axis, None);
        let mut off = tilted;
        off[3][2] = f64::from_bits(2.0f64.to_bits() + 1);
        assert!(plane_of_points(&off).is_none());
        // 2D maps round-trip on the axis plane exactly
        let x = [0.25, 0.5, 1.0];
        assert_eq!(p.from_2d(p.to_2d(x)), x);
        assert_eq!(p.snap([0.25, 0.5, 1.0 + 1e-9]), x);
    }
}
