//! `--plots DIR`, `--cut PLANE` and `--html FILE`: the figures of `strata::plots` written as
//! SVG files and as one HTML page, after the mesh and the report.

use std::path::Path;

use strata::failure::{Failure, Stage};
use strata::plots::{figures, html::report_page, Cut, FigureInput};
use strata::Error;

use crate::args::OutputFlags;

/// The cut plane of `--cut`, checked before any work is done.
pub(crate) fn cut_plane(out: &OutputFlags) -> Result<Option<Cut>, Failure> {
    out.cut
        .as_deref()
        .map(Cut::parse)
        .transpose()
        .map_err(|e| Failure::new(Stage::Params, Error::Params(format!("--cut: {e}"))))
}

/// Whether any picture was asked for.
pub(crate) fn wanted(out: &OutputFlags) -> bool {
    out.plots.is_some() || out.html.is_some()
}

fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text)
        .map_err(|e| Failure::new(Stage::Write, Error::Params(format!("{}: cannot write: {e}", path.display()))))
}

/// Draws the figures of `input` and writes `DIR/NAME.svg` for each (with `--plots`) and the
/// HTML page (with `--html`), naming `file` and holding `report`.
pub(crate) fn write_pictures(
    out: &OutputFlags,
    file: &str,
    report: &serde_json::Value,
    input: &FigureInput,
) -> Result<(), Failure> {
    if !wanted(out) {
        return Ok(());
    }
    let figs = figures(input);
    if let Some(dir) = &out.plots {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::new(
                Stage::Write,
                Error::Params(format!("{}: cannot create the plots directory: {e}", dir.display())),
            )
        })?;
        for f in &figs {
            write_file(&dir.join(format!("{}.svg", f.name)), &f.svg)?;
        }
    }
    if let Some(path) = &out.html {
        write_file(path, &report_page(file, report, &figs))?;
    }
    Ok(())
}
