//! strata: hybrid prism/tetrahedral mesh generation for viscous CFD.
//!
//! The facade over the workspace: parameters, the pipeline, the merge of layer and tet cells,
//! the report and one [`Error`] enum.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod check;
pub mod domain;
pub mod error;
pub mod failure;
pub mod farfield;
pub mod features;
pub mod flow;
pub mod info;
pub mod merge;
pub mod patches;
pub mod pipeline;
pub mod plots;
pub mod sizing;
pub mod symmetry;
pub mod validate;

pub use error::Error;

pub use strata_io as io;
pub use strata_layers as layers;
pub use strata_mesh as mesh;
pub use strata_remesh as remesh;
pub use strata_tet as tet;
