//! Triangulating a region of a plane bounded by given edges, exactly on the plane
//! (algorithms.md §6.2: the symmetry plane re-meshed around the layers' band, and the plane
//! that closes a half model).
//!
//! The region is bounded by loop edges between existing points (the band's outer polylines,
//! the edges the plane shares with a farfield, a body's open rim). The points are mapped to
//! 2D by dropping the plane's dominant axis ([`Plane::to_2d`]), a constrained Delaunay
//! triangulation of them with the edges as constraints is built with the `spade` crate
//! (exact predicates), and Delaunay refinement (Ruppert/Chew, with a minimum angle and a
//! largest area) adds interior points. The refinement never splits a constraint edge
//! (`keep_constraint_edges`), so the boundary of the result is exactly the given edges and
//! every triangle that shares one conforms to what lies beyond it (the band's quads, the
//! farfield's triangles). Sizes grade from the loop edges: the angle limit keeps neighbouring
//! triangles of similar size, and the largest area is [`PlaneMeshParams::max_area_factor`]
//! times that of the equilateral triangle on the longest loop edge. The region is told from the rest by parity: a face is inside when
//! reaching it from outside the convex hull crosses an odd number of constraint edges.
//!
//! New points are put on the plane by [`Plane::from_2d`]: for an axis-aligned plane the
//! dropped coordinate is the plane's, bit for bit; for a general plane it is solved from the
//! plane equation (on the plane up to rounding).

use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};
use strata_mesh::plane::Plane;
use strata_mesh::VertexId;

/// Parameters of [`mesh_plane_region`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneMeshParams {
    /// Smallest interior angle the refinement aims at (degrees; spade's default is 30, more
    /// than about 33 may not terminate).
    pub min_angle_deg: f64,
    /// Largest triangle area, as a multiple of the equilateral triangle on the longest loop
    /// edge (0.5: the triangles far from the body are about as large as the tetrahedra the
    /// fill puts there; a half sphere meshed with its symmetry plane has half the cells of
    /// the mirrored full sphere within 1 %).
    pub max_area_factor: f64,
    /// Largest number of points the refinement may add, per loop point.
    pub max_points_per_loop_point: usize,
}

impl Default for PlaneMeshParams {
    fn default() -> Self {
        Self { min_angle_deg: 25.0, max_area_factor: 0.5, max_points_per_loop_point: 40 }
    }
}

/// What went wrong in [`mesh_plane_region`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlaneMeshError {
    /// A point is not finite or out of the range the triangulation accepts.
    #[error("point {vertex} cannot be triangulated: {reason}")]
    BadPoint {
        /// The point (input id).
        vertex: u32,
        /// spade's reason.
        reason: String,
    },
    /// Two loop points have the same coordinates in the plane.
    #[error("points {a} and {b} coincide in the plane")]
    Coincident {
        /// One point.
        a: u32,
        /// The other.
        b: u32,
    },
    /// A loop edge crosses another or passes through a loop point.
    #[error("loop edge {a}-{b} crosses another loop edge or passes through a loop point")]
    Crossing {
        /// One end.
        a: u32,
        /// The other end.
        b: u32,
    },
    /// A point added inside the region fell on a loop edge (a triangle too thin to split).
    #[error("a point added inside the region fell on a loop edge")]
    SplitLoopEdge,
    /// No triangle is inside the loops.
    #[error("the loops enclose no region")]
    Empty,
}

/// A triangulated plane region: the new points and the triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlaneRegionMesh {
    /// Points added inside the region (on the plane, [`Plane::from_2d`]).
    pub new_points: Vec<[f64; 3]>,
    /// Triangles over point ids: `< points.len()` for the input points, `points.len() + k`
    /// for `new_points[k]`; oriented so that their normal has the sign of `fluid_normal`.
    pub tris: Vec<[VertexId; 3]>,
    /// Whether the refinement finished within its point budget (otherwise the triangles are
    /// valid but some are below the angle limit).
    pub refinement_complete: bool,
}

/// Triangulates the region of `plane` bounded by `edges` (pairs of ids into `points`, each
/// edge once, in any orientation; their points on the plane): see the module doc. The
/// triangles' boundary is exactly `edges`: no point is added on them. `fluid_normal` gives
/// the side the triangles face.
pub fn mesh_plane_region(
    points: &[[f64; 3]],
    edges: &[[VertexId; 2]],
    plane: &Plane,
    fluid_normal: [f64; 3],
    params: &PlaneMeshParams,
) -> Result<PlaneRegionMesh, PlaneMeshError> {
    // the loop points, ascending, with their handles
    let mut loop_pts: Vec<u32> = edges.iter().flat_map(|e| [e[0].0, e[1].0]).collect();
    loop_pts.sort_unstable();
    loop_pts.dedup();
    let mut cdt: Cdt = ConstrainedDelaunayTriangulation::new();
    let mut handle_of = std::collections::HashMap::with_capacity(loop_pts.len());
    // the input id of each spade vertex (loop points first, in spade's index order)
    let mut id_of_handle: Vec<u32> = Vec::with_capacity(loop_pts.len());
    for &v in &loop_pts {
        let q = plane.to_2d(points[v as usize]);
        let h = cdt
            .insert(Point2::new(q[0], q[1]))
            .map_err(|e| PlaneMeshError::BadPoint { vertex: v, reason: format!("{e:?}") })?;
        if h.index() < id_of_handle.len() {
            return Err(PlaneMeshError::Coincident { a: id_of_handle[h.index()], b: v });
        }
        id_of_handle.push(v);
        handle_of.insert(v, h);
    }
    let mut max_len2: f64 = 0.0;
    for e in edges {
        let (a, b) = (handle_of[&e[0].0], handle_of[&e[1].0]);
        if !cdt.can_add_constraint(a, b) {
            return Err(PlaneMeshError::Crossing { a: e[0].0, b: e[1].0 });
        }
        let made = cdt.try_add_constraint(a, b);
        if made.len() != 1 {
            return Err(PlaneMeshError::Crossing { a: e[0].0, b: e[1].0 });
        }
        let (p, q) = (plane.to_2d(points[e[0].idx()]), plane.to_2d(points[e[1].idx()]));
        max_len2 = max_len2.max((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2));
    }
    let max_area = params.max_area_factor * 3f64.sqrt() / 4.0 * max_len2;
    let refine = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .keep_constraint_edges()
        .with_angle_limit(AngleLimit::from_deg(params.min_angle_deg))
        .with_max_allowed_area(max_area)
        .with_max_additional_vertices(params.max_points_per_loop_point * loop_pts.len());
    let result = cdt.refine(refine);
    if cdt.num_constraints() != edges.len() {
        return Err(PlaneMeshError::SplitLoopEdge);
    }
    let excluded: std::collections::HashSet<_> = result.excluded_faces.iter().copied().collect();
    let np = points.len() as u32;
    let mut new_points = Vec::new();
    let mut new_id: Vec<u32> = vec![u32::MAX; cdt.num_vertices()];
    for (i, &v) in id_of_handle.iter().enumerate() {
        new_id[i] = v;
    }
    // spade's fixed inner faces are counter-clockwise in 2D; the 2D map is counter-clockwise
    // seen from the +drop-axis side, so they face +normal[drop] there
    let k = plane.drop_axis();
    let flip = fluid_normal[k] < 0.0;
    let mut tris = Vec::new();
    for f in cdt.fixed_inner_faces() {
        if excluded.contains(&f) {
            continue;
        }
        let face = cdt.face(f);
        let vs = face.vertices();
        let mut t = [VertexId(0); 3];
        for (c, vh) in vs.iter().enumerate() {
            let h = vh.fix().index();
            if new_id[h] == u32::MAX {
                let p = vh.position();
                new_id[h] = np + new_points.len() as u32;
                new_points.push(plane.from_2d([p.x, p.y]));
            }
            t[c] = VertexId(new_id[h]);
        }
        if flip {
            t.swap(1, 2);
        }
        tris.push(t);
    }
    if tris.is_empty() {
        return Err(PlaneMeshError::Empty);
    }
    Ok(PlaneRegionMesh { new_points, tris, refinement_complete: result.refinement_complete })
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

#[cfg(test)]
mod tests {
    use super::*;
    use strata_predicates::{orient2d, Sign};

    /// A square with a square hole on z = 1: the triangles cover the ring (area), point the
    /// given way, keep every loop edge unsplit (each used by exactly one triangle), and the
    /// new points lie on z = 1 bit for bit.
    #[test]
    fn square_ring_is_triangulated_inside_its_loops() {
        let mut points = Vec::new();
        let mut edges = Vec::new();
        for (r, n) in [(4.0, 8), (1.0, 12)] {
            let first = points.len() as u32;
            for i in 0..n {
                // square of half-size r, n points around
                let t = i as f64 / n as f64 * 4.0;
                let (side, u) = (t.floor() as i32, t - t.floor());
                let p = match side {
                    0 => [-r + 2.0 * r * u, -r],
                    1 => [r, -r + 2.0 * r * u],
                    2 => [r - 2.0 * r * u, r],
                    _ => [-r, r - 2.0 * r * u],
                };
                points.push([p[0], p[1], 1.0]);
                edges.push([VertexId(first + i), VertexId(first + (i + 1) % n)]);
            }
        }
        let plane = Plane::axis_aligned(2, 1.0);
        let m = mesh_plane_region(&points, &edges, &plane, [0.0, 0.0, -1.0], &PlaneMeshParams::default()).unwrap();
        assert!(m.refinement_complete);
        let all: Vec<[f64; 3]> = points.iter().chain(&m.new_points).copied().collect();
        assert!(m.new_points.iter().all(|p| p[2] == 1.0));
        let mut area = 0.0;
        for t in &m.tris {
            let [a, b, c] = t.map(|v| [all[v.idx()][0], all[v.idx()][1]]);
            assert_eq!(orient2d(a, b, c), Sign::Negative, "faces -z");
            area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
        }
        assert!((area - (64.0 - 4.0)).abs() < 1e-9, "{area}");
        let mut count = std::collections::HashMap::new();
        for t in &m.tris {
            for e in 0..3 {
                let (a, b) = (t[e].0.min(t[(e + 1) % 3].0), t[e].0.max(t[(e + 1) % 3].0));
                *count.entry((a, b)).or_insert(0) += 1;
            }
        }
        for e in &edges {
            let key = (e[0].0.min(e[1].0), e[0].0.max(e[1].0));
            assert_eq!(count.get(&key), Some(&1), "loop edge {key:?}");
        }
        let boundary = count.values().filter(|&&c| c == 1).count();
        assert_eq!(boundary, edges.len(), "no other boundary edge");
    }

    /// Crossing loops are refused, not triangulated.
    #[test]
    fn crossing_loops_are_refused() {
        let points = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
        let edges = [[VertexId(0), VertexId(1)], [VertexId(2), VertexId(3)]];
        let plane = Plane::axis_aligned(2, 0.0);
        let e = mesh_plane_region(&points, &edges, &plane, [0.0, 0.0, 1.0], &PlaneMeshParams::default());
        assert!(matches!(e, Err(PlaneMeshError::Crossing { .. })), "{e:?}");
    }
}
