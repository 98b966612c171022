//! Integration tests of the `strata` command line, through `strata_cli::run`.

mod bad_input;
mod cgns;
mod check_cmd;
mod domains;
mod failures;
mod flow;
mod info_cmd;
#[path = "../../strata-io/tests/openfoam.rs"]
mod openfoam;
mod pictures;
mod pipeline;
mod remesh_cmd;
mod sizing;
mod support;
mod symmetry;
