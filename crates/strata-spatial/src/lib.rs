//! Spatial queries for strata: a refittable BVH, exact triangle–triangle and segment–triangle
//! tests, ray casting and mesh self-intersection.
//!
//! # Entry points
//!
//! | what | API |
//! |---|---|
//! | BVH over arbitrary boxes | [`Bvh::build`] (binned SAH), [`Bvh::build_morton`] (linear BVH), [`Bvh::build_hlbvh`] (two-level), [`Bvh::build_with`], [`Bvh::refit`], [`Bvh::query_aabb`], [`Bvh::overlapping_pairs`], [`Bvh::overlapping_pairs_with`], [`Bvh::traverse_segment`], [`Bvh::traverse_nearest`] |
//! | BVH over triangles (points + `[u32; 3]`) | [`TriBvh::new`], [`TriBvh::with_method`], [`TriBvh::refit`], [`TriBvh::rebuild`] |
//! | pairs | [`TriBvh::overlapping_pairs`] (boxes), [`TriBvh::intersecting_pairs`] (exact, adjacency by vertex id), [`TriBvh::intersecting_pairs_involving`] (only pairs touching a subset), [`TriBvh::triangles_intersecting`] (an external triangle), [`TriBvh::intersecting_pairs_with`], [`soup_intersections`] |
//! | rays and segments | [`TriBvh::ray_first_hit`], [`TriBvh::segment_first_hit`], [`TriBvh::segment_hits`], [`TriBvh::segment_hits_any`] |
//! | nearest, proximity | [`TriBvh::closest_point`], [`closest_point_on_triangle`], [`TriBvh::pairs_within`], [`TriBvh::pairs_within_involving`], [`triangle_distance`], [`segment_segment_distance_squared`], [`Bvh::for_each_pair_within`] |
//! | exact primitives | [`triangles_intersect`], [`mesh_triangles_intersect`], [`segment_triangle`] → [`SegTriContact`], [`segments_intersect`], [`point_on_triangle`], [`is_degenerate_triangle`] |
//! | meshes | [`self_intersections`], [`try_self_intersections`], [`self_intersecting_faces`] |
//!
//! # For the boundary-layer marcher
//!
//! ```
//! use strata_spatial::{TriBvh, SegTriContact};
//! // front triangles + non-wall boundary, over one point array (here: two squares, 1 apart)
//! let mut points = vec![
//!     [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0],
//!     [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0],
//! ];
//! let tris = vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]];
//! let mut tree = TriBvh::new(&points, &tris)?;
//!
//! // (b) gap ray from vertex 0 along +z, ignoring the triangles around vertex 0
//! let ring = |t: u32| tris[t as usize].contains(&0);
//! let hit = tree.ray_first_hit(&points[0], &[0.0, 0.0, 1.0], 5.0, ring).expect("hits the top");
//! assert!(hit.tri >= 2 && (hit.t - 1.0).abs() < 1e-12);
//!
//! // (a) next layer: points move, topology stays: refit (O(n))
//! for p in &mut points[..4] { p[2] += 0.25; }
//! tree.refit(&points)?;
//!
//! // (c) exact intersections among faces; neighbours sharing a vertex/edge are exempt
//! assert!(tree.intersecting_pairs().is_empty());
//! assert!(tree.intersecting_pairs_involving(&[0, 1]).is_empty());
//!
//! // (d) marching segment old → new position against the faces, minus its own ring
//! let old = [0.25, 0.75, 0.9];
//! let new = [0.25, 0.75, 1.1];
//! let hits = tree.segment_hits(&old, &new, |_| false);
//! assert_eq!(hits.len(), 1);
//! assert_eq!(hits[0].contact, SegTriContact::Crossing);
//! # Ok::<(), strata_spatial::SpatialError>(())
//! ```
//!
//! # Design decisions
//!
//! - **Own BVH instead of parry3d-f64.** parry3d-f64 0.31 has a BVH with refit, but it brings
//!   about 25 crates (simba, rkyv, spade, glamx, …) into the build on 2 cores and its
//!   triangle–triangle test is approximate anyway. The tree here is a few hundred lines on flat
//!   arrays (56-byte nodes, primitive boxes copied in leaf order) with three builders:
//!   [`BuildMethod::Sah`] (binned SAH after Wald 2007: best trees, slowest build),
//!   [`BuildMethod::Morton`] (linear BVH: fastest build, ~1.45× slower rays) and the default
//!   [`BuildMethod::Hlbvh`] (SAH over Morton clusters of ≤ [`CLUSTER`] boxes, Morton inside:
//!   build close to Morton, rays ~1.15× of SAH). All refit in one reverse pass over the
//!   nodes. Figures (ONERA M6 fine, 135k triangles, thread CPU time on the shared, loaded
//!   2-core box, `cargo bench -p strata-spatial`): build SAH ≈ 75 ms, HLBVH ≈ 20 ms, Morton ≈
//!   12 ms (a third of it the sort); refit ≈ 4–8 ms; one million gap rays ≈ 1.45 s (SAH),
//!   1.65 s (HLBVH), 2.1 s (Morton). Rebuild ([`TriBvh::rebuild`]) when the motion is large
//!   compared with the triangle size.
//! - **Exact decisions, floating constructions.** Every "does it intersect" answer is made from
//!   signs of `strata_predicates::orient3d` / `orient2d` (Shewchuk's adaptive exact arithmetic)
//!   and exact comparisons; no epsilon. Hit parameters and nearest points are floating
//!   constructions. The BVH traversals are conservative, so the exact narrow phase sees every
//!   candidate.
//! - **Closed sets.** Triangles, segments and boxes are closed: touching counts as intersecting,
//!   except for the adjacency exemptions of [`mesh_triangles_intersect`].
//! - **Bad input.** Constructors validate (vertex ids in range, used points finite and within
//!   [`MAX_COORD`], so that the exact predicates cannot overflow) and return a
//!   [`SpatialError`]; queries with non-finite arguments return nothing; the mesh-level
//!   [`self_intersections`] skips invalid triangles (documented there). Nothing panics on bad
//!   input.
//! - **Determinism.** Builds and traversals are sequential and ordered; every returned list is
//!   sorted (pairs `(i, j)` with `i < j`).
#![deny(rustdoc::broken_intra_doc_links)]
#![forbid(unsafe_code)]
// Geometry code indexes x/y/z and corners by number on purpose.
#![allow(clippy::needless_range_loop)]

mod bvh;
mod distance;
mod ray;
mod seg_tri;
mod self_intersect;
mod tri_bvh;
mod tri_tri;

pub use bvh::{Aabb, BuildMethod, Bvh, RefitMap, CLUSTER, MAX_LEAF, NUM_BINS};
pub use distance::{segment_segment_distance_squared, triangle_distance};
pub use ray::{closest_point_on_triangle, Closest, Hit};
pub use seg_tri::{
    is_degenerate_triangle, point_on_triangle, segment_intersects_triangle, segment_triangle, segments_intersect,
    SegTriContact,
};
pub use self_intersect::{faces_of_pairs, self_intersecting_faces, self_intersections, try_self_intersections};
pub use tri_bvh::{soup_intersections, TriBvh, MAX_COORD};
pub use tri_tri::{mesh_triangles_intersect, triangles_intersect, Triangle, NO_VERTEX};

/// Errors of this crate.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SpatialError {
    /// A triangle references a vertex past the end of the point array.
    #[error("triangle {tri} references vertex {vertex}, but there are only {num_points} points")]
    VertexOutOfRange {
        /// The triangle.
        tri: u32,
        /// The vertex id.
        vertex: u32,
        /// Number of points given.
        num_points: usize,
    },
    /// A point used by a triangle has a NaN or infinite coordinate.
    #[error("point {index} has a non-finite coordinate")]
    NonFinitePoint {
        /// The point.
        index: u32,
    },
    /// A point used by a triangle has a coordinate beyond [`MAX_COORD`] in magnitude.
    #[error("point {index} has a coordinate beyond 1e100 in magnitude")]
    PointOutOfRange {
        /// The point.
        index: u32,
    },
    /// A box has a non-finite coordinate or `min > max` on some axis.
    #[error("box {index} is not a valid box (non-finite or min > max)")]
    InvalidBox {
        /// The box.
        index: u32,
    },
    /// [`Bvh::refit`] got a different number of boxes than the tree was built with.
    #[error("refit got {got} boxes for a tree built over {expected}")]
    LengthMismatch {
        /// Number of primitives of the tree.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// More primitives than the `u32` node layout supports (`2^31`).
    #[error("{0} primitives exceed the limit of 2^31")]
    TooMany(usize),
}
