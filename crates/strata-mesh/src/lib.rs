//! The mesh data model of strata, with its topology, quality measures and checkers.
//!
//! Data:
//! - [`id`]: typed 32-bit handles ([`VertexId`], [`FaceId`], [`PatchId`], ...), [`FaceSide`].
//! - [`surface`]: the input [`SurfaceMesh`] with [`Patch`]es of a [`BoundaryKind`].
//! - [`cell`]: reference cells (tet, pyramid, prism, hex) defined once.
//! - [`volume`]: the mixed [`VolumeMesh`]; [`volume_topology`]: its face → cells map
//!   ([`volume_topology::VolumeTopology`], streaming [`volume_topology::visit_faces`]).
//! - [`csr`]: compressed rows; [`geom`]: small vector helpers for constructions and metrics.
//!
//! Algorithms and checks (entry points):
//! - [`SurfaceTopology::build`]: triangle adjacency with back-pointers, CCW vertex rings,
//!   open / non-manifold / inconsistent edges, non-manifold vertices, components; then
//!   [`SurfaceTopology::feature_edges`], [`SurfaceTopology::edge_dihedral_signed`],
//!   [`SurfaceTopology::component_signed_volumes`].
//! - [`quality`]: prism ρ, equiangle skewness, scaled Jacobians, tet dihedrals, exact validity;
//!   [`quality::summarize`] into a [`quality::QualitySummary`].
//! - [`check`]: [`check::check_surface`] → [`check::SurfaceReport`] and
//!   [`check::check_volume`] → [`check::VolumeReport`], typed reports with capped offender lists.
//! - [`shapes`]: generated closed surfaces (box, icosphere, L-block, voxel unions) with outward
//!   normals, and a valid prism block volume mesh, for tests.
//!
//! Nothing here reads files, prints, or panics on bad input; no cargo features.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod cell;
pub mod check;
pub mod csr;
pub mod geom;
pub mod id;
pub mod plane;
pub mod progress;
pub mod quality;
pub mod shapes;
pub mod shells;
pub mod surface;
pub mod topology;
pub mod volume;
pub mod volume_topology;

pub use cell::{CellDescriptor, CellKind};
pub use csr::Csr;
pub use id::{CellId, FaceId, FaceSide, NodeId, PatchId, VertexId};
pub use surface::{BoundaryKind, Patch, SurfaceMesh};
pub use topology::{SurfaceTopology, TopologyError};
pub use volume::{CellRef, VolumeMesh};
