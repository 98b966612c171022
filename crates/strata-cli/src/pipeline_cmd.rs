//! `strata mesh`, `strata layers`, `strata tet`: read, run the stages, check, write.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde_json::json;
use strata::domain::OpenDomain;
use strata::failure::{DebugMesh, Failure, Stage, Surface};
use strata::farfield::FarfieldSpec;
use strata::flow::{Flow, Stack, StackSpec};
use strata::io::{MeshFile, MshVersion, WriteOptions};
use strata::layers::LayerParams;
use strata::mesh::SurfaceMesh;
use strata::pipeline::{self, MeshParams, PatchRoles, RemeshRequest, RemeshSummary};
use strata::plots::FigureInput;
use strata::sizing::Wake;
use strata::tet::TetParams;
use strata::Error;

use crate::args::{LayerFlags, LayersArgs, MeshArgs, OutputFlags, RemeshArgs, Switch, TetArgs};
use crate::Outcome;
use crate::{pictures, progress_ui};

fn read_surface(path: &Path) -> Result<SurfaceMesh, Failure> {
    let file = strata::io::read_any(path).map_err(|e| Failure::new(Stage::Read, e.into()))?;
    match file {
        MeshFile::Surface(s) => Ok(s),
        MeshFile::Volume(_) => Err(Failure::new(
            Stage::Read,
            Error::WrongKind { file: path.display().to_string(), what: "is a volume mesh; a surface is needed".into() },
        )),
    }
}

/// A failure before anything was read: bad flags or case file.
fn params_failure(e: anyhow::Error) -> Failure {
    Failure::new(Stage::Params, Error::Params(format!("{e:#}")))
}

/// Ends a failed run: the `--report` with status "failed", the `--debug` meshes, and the
/// error for the exit status. Nothing else is written.
fn failed(f: Failure, out: &OutputFlags) -> anyhow::Error {
    if let Some(p) = &out.report {
        if let Err(e) = write_report(Some(p), &f.report()) {
            eprintln!("strata: warning: {e:#}");
        }
    }
    if let Some(dir) = &out.debug {
        if let Err(e) = write_debug(dir, &f) {
            eprintln!("strata: warning: {e:#}");
        } else if !out.quiet && !f.debug.is_empty() {
            eprintln!("strata: the failure's meshes are in {}", dir.display());
        }
    }
    anyhow::Error::new(f)
}

/// After a successful layer run with `--debug DIR`: the seeds (nodes whose layers stopped
/// for a reason of their own) as `DIR/seeds.vtu`, with point data `layers` and `reason` (the
/// index of the stop reason in the report's `stop_reasons` order).
fn write_seeds(out: &OutputFlags, lay: &strata::layers::LayerOutput) -> Result<(), Failure> {
    let Some(dir) = &out.debug else { return Ok(()) };
    let fail = |e: Error| Failure::new(Stage::Write, e);
    std::fs::create_dir_all(dir)
        .map_err(|e| fail(Error::Params(format!("{}: cannot create the debug directory: {e}", dir.display()))))?;
    let seeds = pipeline::layer_seeds(lay);
    let points: Vec<[f64; 3]> = seeds.iter().map(|x| x.point).collect();
    let reason_index =
        |r: &str| strata::layers::StopReason::ALL.iter().position(|s| s.as_str() == r).unwrap_or(0) as f64;
    let fields = [
        ("layers", seeds.iter().map(|x| f64::from(x.layers)).collect()),
        ("reason", seeds.iter().map(|x| reason_index(x.reason)).collect()),
    ];
    strata::io::write_points_vtu(dir.join("seeds.vtu"), &points, &fields).map_err(|e| fail(e.into()))
}

/// Writes each debug mesh of `f` as `DIR/STEM.vtu`.
fn write_debug(dir: &Path, f: &Failure) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the debug directory", dir.display()))?;
    let opts = WriteOptions { boundary_faces: true, ..WriteOptions::default() };
    for (stem, m) in &f.debug {
        let path = dir.join(format!("{stem}.vtu"));
        match m {
            DebugMesh::Surface(s) => strata::io::write_surface(&path, s, &opts)?,
            DebugMesh::Volume(v) => strata::io::write_volume(&path, v, &opts)?,
        }
    }
    Ok(())
}

/// The writer options of a volume output, once its path is known to have a writer in this
/// build (so an unknown extension, or `.cgns` without CGNS support, fails before any meshing).
fn write_options(o: &OutputFlags) -> Result<WriteOptions> {
    strata::io::check_volume_output(&o.output)?;
    surface_write_options(o)
}

/// The writer options of a surface output (its format is checked by the writer).
fn surface_write_options(o: &OutputFlags) -> Result<WriteOptions> {
    let mut w = WriteOptions::default();
    match o.msh_version.as_deref() {
        None | Some("4.1") | Some("4") => {}
        Some("2.2") | Some("2") => w.msh_version = MshVersion::V22,
        Some(v) => bail!("--msh-version {v}: expected 4.1 or 2.2"),
    }
    Ok(w)
}

/// The layer parameters of the flags and the stack they resolve to (first height, count and
/// growth, with where each came from).
fn layer_params(f: &LayerFlags) -> Result<(LayerParams, Stack)> {
    let flow = match (f.yplus, f.reynolds, f.ref_length) {
        (Some(yplus), Some(reynolds), Some(ref_length)) => Some(Flow { yplus, reynolds, ref_length }),
        (None, None, None) => None,
        _ => bail!("--yplus needs --reynolds and --ref-length (or a [flow] section with all three)"),
    };
    let spec = StackSpec {
        first_height: f.first_height,
        flow,
        total_thickness: f.total_thickness,
        layers: f.layers,
        growth: f.growth,
    };
    let mut p = LayerParams::default();
    let stack = spec.resolve(&p).map_err(flag_error)?;
    stack.apply(&mut p);
    if let Some(e) = f.gap_fraction {
        p.gap_fraction = e;
    }
    if let Some(t) = f.transition_ratio {
        p.transition_ratio = t;
    }
    if let Some(s) = f.fans {
        p.tuning.fans = s.is_on();
    }
    p.tuning.transition_stops = f.transition_stop;
    p.validate().context("boundary-layer parameters")?;
    Ok((p, stack))
}

fn tet_params(size_growth: Option<f64>, max_steiner: Option<usize>, refine: &[String]) -> Result<TetParams> {
    let regions = refine.iter().map(|r| region(r)).collect::<Result<Vec<_>>>()?;
    let mut p = TetParams { max_steiner, regions, ..TetParams::default() };
    if let Some(g) = size_growth {
        if !(g.is_finite() && g >= 1.0) {
            bail!("--size-growth {g}: must be a finite number >= 1");
        }
        p.size_growth = g;
    }
    Ok(p)
}

/// A parameter error whose message already names its flag: kept as it is, since
/// [`params_failure`] adds the "invalid parameter" of [`Error::Params`] once.
fn flag_error(e: Error) -> anyhow::Error {
    match e {
        Error::Params(m) => anyhow::anyhow!(m),
        e => e.into(),
    }
}

fn region(spec: &str) -> Result<strata::tet::size_regions::Region> {
    strata::sizing::parse_region(spec).map_err(flag_error)
}

fn wake(spec: Option<&str>, size: Option<f64>) -> Result<Option<Wake>> {
    spec.map(|w| Wake::parse(w, size).map_err(flag_error)).transpose()
}

fn farfield(spec: Option<&str>) -> Result<FarfieldSpec> {
    match spec {
        None => Ok(FarfieldSpec::default()),
        Some(s) => {
            FarfieldSpec::parse(s).with_context(|| format!("--farfield {s}: expected box:K or sphere:K with K > 0"))
        }
    }
}

/// Sizes the global worker pool. The output does not depend on it (deterministic merges).
fn set_threads(n: Option<usize>) {
    if let Some(n) = n {
        // Fails only when the pool already exists (a second run in one process): keep it.
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build_global();
    }
}

/// A result line or a warning on stderr, unless `--quiet`.
fn say(quiet: bool, msg: &str) {
    if !quiet {
        eprintln!("{msg}");
    }
}

/// A progress line: only on a terminal, and not with `--quiet`.
fn progress(quiet: bool, msg: &str) {
    use std::io::IsTerminal;
    if !quiet && std::io::stderr().is_terminal() {
        eprintln!("{msg}");
    }
}

fn write_report(path: Option<&Path>, value: &serde_json::Value) -> Result<()> {
    if let Some(p) = path {
        let text = serde_json::to_string_pretty(value).context("serialising the report")?;
        std::fs::write(p, text + "\n").with_context(|| format!("{}: cannot write the report", p.display()))?;
    }
    Ok(())
}

/// `--remesh [H]` before layers of parameters `p`: `None` when absent; H must be a positive
/// length.
fn remesh_request(l: &LayerFlags, p: &LayerParams) -> Result<Option<RemeshRequest>> {
    match l.remesh {
        None => Ok(None),
        Some(h) => Ok(Some(RemeshRequest::for_layers(checked_remesh(h)?.target_edge, p))),
    }
}

fn checked_remesh(h: Option<f64>) -> Result<RemeshRequest> {
    if let Some(h) = h {
        if !(h.is_finite() && h > 0.0) {
            bail!("--remesh {h}: the target edge length must be a positive number");
        }
    }
    Ok(RemeshRequest { target_edge: h, layer_spacing: None })
}

/// The remesh line of the output.
fn remesh_line(file: &str, r: &RemeshSummary) -> String {
    let st = &r.stats;
    format!(
        "{file}: remeshed {} -> {} triangles at edge length {:.4e}{}; shape min {:.3} -> {:.3}, mean {:.3} -> {:.3}; \
         Hausdorff distance {:.3e} ({:.3} % of the size {:.4e}, at {:.4?})",
        st.triangles_in,
        st.triangles_out,
        st.target_edge,
        if r.target_given { "" } else { " (default)" },
        st.quality_in.min,
        st.quality_out.min,
        st.quality_in.mean,
        st.quality_out.mean,
        st.hausdorff,
        100.0 * st.hausdorff / st.size.max(f64::MIN_POSITIVE),
        st.size,
        st.hausdorff_at
    )
}

fn roles(l: &LayerFlags, farfield: FarfieldSpec) -> Result<PatchRoles> {
    let symmetry_plane = l
        .symmetry_plane
        .as_deref()
        .map(|p| {
            strata::symmetry::parse_plane(p)
                .with_context(|| format!("--symmetry-plane {p}: expected x=V, y=V, z=V or a,b,c,d"))
        })
        .transpose()?;
    Ok(PatchRoles {
        walls: l.wall.clone(),
        symmetry: l.symmetry.clone(),
        farfield: l.farfield_patch.clone(),
        symmetry_plane,
        half_farfield: farfield,
    })
}

pub(crate) fn mesh(a: MeshArgs) -> Result<Outcome> {
    set_threads(a.out.threads);
    let out = a.out.clone();
    run_mesh(a).map_err(|f| failed(f, &out))
}

fn run_mesh(mut a: MeshArgs) -> Result<Outcome, Failure> {
    let mut setup = || -> Result<(MeshParams, WriteOptions)> {
        if let Some(cfg) = a.config.clone() {
            apply_case_file(&cfg, &mut a)?;
        }
        let (lp, stack) = layer_params(&a.layers)?;
        let params = MeshParams {
            remesh: remesh_request(&a.layers, &lp)?,
            layers: lp,
            stack: Some(stack),
            tet: tet_params(a.size_growth, a.max_steiner, &a.refine)?,
            wake: wake(a.wake.as_deref(), a.wake_size)?,
            farfield: farfield(a.farfield.as_deref())?,
            roles: roles(&a.layers, farfield(a.farfield.as_deref())?)?,
            progress: Default::default(),
            patch_rules: a.patch_rules.clone(),
        };
        Ok((params, write_options(&a.out)?))
    };
    let (mut params, opts) = setup().map_err(params_failure)?;
    let cut = pictures::cut_plane(&a.out)?;
    let ui = progress_ui::Ui::new(a.out.quiet);
    params.layers.progress = ui.progress();
    params.tet.progress = ui.progress();
    params.progress = ui.progress();
    let file = a.input.display().to_string();
    let t = Instant::now();
    ui.stage("read");
    let s = read_surface(&a.input)?;
    let (prepared, remeshed) =
        pipeline::surface_stage(&file, s, &params.roles, OpenDomain::Farfield, params.remesh.as_ref())?;
    let t_read = t.elapsed().as_secs_f64() - remeshed.as_ref().map_or(0.0, |r| r.seconds);
    for w in &prepared.warnings {
        say(a.out.quiet, &format!("strata: warning: {w}"));
    }
    if let Some(r) = &remeshed {
        say(a.out.quiet, &remesh_line(&file, r));
    }
    progress(
        a.out.quiet,
        &format!("{file}: {} triangles; boundary layers, farfield, tetrahedra ...", prepared.surface.tris.len()),
    );
    let out = pipeline::mesh(&prepared, &params)?;
    let t = Instant::now();
    ui.stage("write");
    let fields = pipeline::wall_point_fields(&out.layers, out.mesh.points.len());
    write_mesh(&a.out.output, &out.mesh, &opts, &fields).map_err(|e| write_failure(e, &out.warnings))?;
    let t_write = t.elapsed().as_secs_f64();
    write_seeds(&a.out, &out.layers)?;
    let mut extra = vec![("read", t_read), ("write", t_write)];
    if let Some(r) = &remeshed {
        extra.push(("remesh", r.seconds));
    }
    let report = pipeline::mesh_report(&prepared, &out, &params, remeshed.as_ref(), &extra);
    write_report(a.out.report.as_deref(), &report).map_err(|e| write_failure_msg(e, &out.warnings))?;
    let walls = pipeline::wall_mask(&prepared.surface);
    let fig = FigureInput {
        mesh: &out.mesh,
        quality: &out.check.quality,
        layers: Some(&out.layers),
        surface: &prepared.surface,
        walls: &walls,
        cut,
    };
    pictures::write_pictures(&a.out, &file, &report, &fig)?;
    ui.finish();
    let c = &out.check.quality;
    say(
        a.out.quiet,
        &format!(
            "{}: {} points, {} tets, {} pyramids, {} prisms; {:.1} % of wall nodes at full layers; {} inverted",
            a.out.output.display(),
            out.mesh.points.len(),
            out.mesh.tets.len(),
            out.mesh.pyramids.len(),
            out.mesh.prisms.len(),
            100.0 * out.layers.stats.full_layer_fraction,
            c.num_inverted
        ),
    );
    Ok(Outcome::Ok)
}

/// Writes `mesh` with the wall's point fields (kept by the VTU and VTK writers).
fn write_mesh(
    path: &Path,
    mesh: &strata::mesh::VolumeMesh,
    opts: &WriteOptions,
    fields: &[(&str, Vec<i32>)],
) -> Result<(), strata::io::IoError> {
    let f: Vec<strata::io::PointField> =
        fields.iter().map(|(name, values)| strata::io::PointField { name, values }).collect();
    strata::io::write_volume_with_fields(path, mesh, opts, &f)
}

fn write_failure(e: strata::io::IoError, warnings: &[String]) -> Failure {
    let mut f = Failure::new(Stage::Write, e.into());
    f.warnings = warnings.to_vec();
    f
}

fn write_failure_msg(e: anyhow::Error, warnings: &[String]) -> Failure {
    let mut f = Failure::new(Stage::Write, Error::Params(format!("{e:#}")));
    f.warnings = warnings.to_vec();
    f
}

pub(crate) fn layers(a: LayersArgs) -> Result<Outcome> {
    set_threads(a.out.threads);
    let out = a.out.clone();
    run_layers(a).map_err(|f| failed(f, &out))
}

fn run_layers(a: LayersArgs) -> Result<Outcome, Failure> {
    let cut = pictures::cut_plane(&a.out)?;
    let file = a.input.display().to_string();
    let (mut lp, stack) = layer_params(&a.layers).map_err(params_failure)?;
    let opts = write_options(&a.out).map_err(params_failure)?;
    let req = remesh_request(&a.layers, &lp).map_err(params_failure)?;
    let ui = progress_ui::Ui::new(a.out.quiet);
    lp.progress = ui.progress();
    let t = Instant::now();
    ui.stage("read");
    let s = read_surface(&a.input)?;
    let roles = roles(&a.layers, FarfieldSpec::default()).map_err(params_failure)?;
    let (prepared, remeshed) = pipeline::surface_stage(&file, s, &roles, OpenDomain::Farfield, req.as_ref())?;
    let t_remesh = remeshed.as_ref().map_or(0.0, |r| r.seconds);
    let t_read = t.elapsed().as_secs_f64() - t_remesh;
    for w in &prepared.warnings {
        say(a.out.quiet, &format!("strata: warning: {w}"));
    }
    if let Some(r) = &remeshed {
        say(a.out.quiet, &remesh_line(&file, r));
    }
    let t = Instant::now();
    let mut lay = strata::layers::generate_layers(&prepared.surface, &pipeline::wall_mask(&prepared.surface), &lp)
        .map_err(|e| pipeline::layer_failure(e, &prepared.surface, &prepared.warnings))?;
    // the slip planes re-meshed around the band close the cap
    let (_, planes) = strata::symmetry::close_planes(&prepared.surface, &mut lay)
        .map_err(|e| pipeline::plane_failure(e, &prepared.surface, &lay, &prepared.warnings))?;
    let t_layers = t.elapsed().as_secs_f64();
    ui.stage("check");
    let (out, check) = pipeline::layer_region(&prepared.surface, &lay);
    let r = &check.report;
    let cells_ok = r.inverted_cells.is_empty()
        && r.degenerate_cells.is_empty()
        && r.out_of_range_cells.is_empty()
        && r.is_conforming();
    if !cells_ok {
        let e = Error::InvalidResult { reason: check.report.to_string() };
        return Err(Failure::new(Stage::Check, e).with_debug("layers", DebugMesh::Volume(out)));
    }
    if !r.is_boundary_valid() {
        // Where layers stopped at height zero the layer region is pinched to the wall, so its
        // boundary alone is not a closed manifold; the cells are valid and conforming, and the
        // full mesh (`strata mesh`) closes it with tetrahedra.
        say(
            a.out.quiet,
            &format!(
                "strata: warning: the layer region alone has {} open and {} unmatched boundary edges/faces where layers stopped at the wall",
                r.open_boundary_edges.total,
                r.uncovered_boundary_faces.total + r.stray_boundary_faces.total
            ),
        );
    }
    let t = Instant::now();
    ui.stage("write");
    let fields = pipeline::wall_point_fields(&lay, out.points.len());
    write_mesh(&a.out.output, &out, &opts, &fields).map_err(|e| write_failure(e, &prepared.warnings))?;
    if let Some(cap) = &a.cap {
        strata::io::write_surface(cap, &strata::merge::compact_surface(&lay.cap).surface, &opts)
            .map_err(|e| write_failure(e, &prepared.warnings))?;
    }
    let t_write = t.elapsed().as_secs_f64();
    write_seeds(&a.out, &lay)?;
    let total = t_read + t_remesh + t_layers + t_write;
    let mut report = json!({
        "status": "ok",
        "input": pipeline::input_json(&prepared.surface),
        "domain": prepared.domain.shells,
        "params": pipeline::layer_params_json(&lay, Some(&stack)),
        "cells": pipeline::cells_json(&out),
        "points": out.points.len(),
        "layers": pipeline::layers_json(&lay),
        "symmetry": pipeline::symmetry_json(&prepared, &planes),
        "quality": strata::check::quality_json(&check.quality),
        "timings_s": {"read": t_read, "remesh": t_remesh, "layers": t_layers, "write": t_write, "total": total},
        "warnings": prepared.warnings,
    });
    report["layers"]["by_feature"] =
        strata::features::layers_by_feature_json(&prepared.surface, &pipeline::wall_mask(&prepared.surface), &lay);
    if let Some(r) = &remeshed {
        report["remesh"] = pipeline::remesh_json(r);
    }
    write_report(a.out.report.as_deref(), &report).map_err(|e| write_failure_msg(e, &prepared.warnings))?;
    let walls = pipeline::wall_mask(&prepared.surface);
    let fig = FigureInput {
        mesh: &out,
        quality: &check.quality,
        layers: Some(&lay),
        surface: &prepared.surface,
        walls: &walls,
        cut,
    };
    pictures::write_pictures(&a.out, &file, &report, &fig)?;
    ui.finish();
    say(
        a.out.quiet,
        &format!(
            "{}: {} prisms, {} pyramids, {} tets; {:.1} % of {} wall nodes at full layers (mean {:.2}, min {})",
            a.out.output.display(),
            out.prisms.len(),
            out.pyramids.len(),
            out.tets.len(),
            100.0 * lay.stats.full_layer_fraction,
            lay.stats.wall_nodes,
            lay.stats.mean_layers,
            lay.stats.min_layers
        ),
    );
    Ok(Outcome::Ok)
}

pub(crate) fn tet(a: TetArgs) -> Result<Outcome> {
    set_threads(a.out.threads);
    let out = a.out.clone();
    run_tet(a).map_err(|f| failed(f, &out))
}

fn run_tet(a: TetArgs) -> Result<Outcome, Failure> {
    let file = a.surface.display().to_string();
    let mut tp = tet_params(a.size_growth, a.max_steiner, &a.refine).map_err(params_failure)?;
    let opts = write_options(&a.out).map_err(params_failure)?;
    let far = a.farfield.as_deref().map(|spec| farfield(Some(spec))).transpose().map_err(params_failure)?;
    let ui = progress_ui::Ui::new(a.out.quiet);
    tp.progress = ui.progress();
    let t = Instant::now();
    ui.stage("read");
    let s = read_surface(&a.surface)?;
    let roles = PatchRoles { farfield: a.farfield_patch.clone(), ..PatchRoles::default() };
    let open = if far.is_some() { OpenDomain::Farfield } else { OpenDomain::Inside };
    let prepared = pipeline::prepare_surface(&file, s.clone(), &roles, open)
        .map_err(|e| Failure::new(Stage::Validate, e).with_marked("input", &s, Surface::Input))?;
    for w in &prepared.warnings {
        say(a.out.quiet, &format!("strata: warning: {w}"));
    }
    let mut s = prepared.surface.clone();
    if let Some(spec) = far {
        s = pipeline::with_farfield(&s, spec);
    }
    let t_read = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let f = pipeline::fill(&s, &tp)?;
    let t_tet = t.elapsed().as_secs_f64();
    ui.stage("check");
    let check = strata::check::volume_check(&f.mesh);
    if !check.is_valid() {
        let e = Error::InvalidResult { reason: check.report.to_string() };
        return Err(Failure::new(Stage::Check, e).with_debug("mesh", DebugMesh::Volume(f.mesh)));
    }
    let t = Instant::now();
    ui.stage("write");
    strata::io::write_volume(&a.out.output, &f.mesh, &opts).map_err(|e| write_failure(e, &prepared.warnings))?;
    let t_write = t.elapsed().as_secs_f64();
    ui.finish();
    let report = json!({
        "status": "ok",
        "input": pipeline::input_json(&s),
        "domain": prepared.domain.shells,
        "params": {"size_growth": tp.size_growth, "refinement_regions": tp.regions.len()},
        "cells": pipeline::cells_json(&f.mesh),
        "points": f.mesh.points.len(),
        "quality": strata::check::quality_json(&check.quality),
        "tet": pipeline::tet_json(&f.tet),
        "timings_s": {"read": t_read, "tet": t_tet, "write": t_write, "total": t_read + t_tet + t_write},
        "warnings": prepared.warnings,
    });
    write_report(a.out.report.as_deref(), &report).map_err(|e| write_failure_msg(e, &prepared.warnings))?;
    say(
        a.out.quiet,
        &format!(
            "{}: {} points, {} tets; dihedral angles {:.2}°..{:.2}°",
            a.out.output.display(),
            f.mesh.points.len(),
            f.mesh.tets.len(),
            check.quality.tet_dihedral_min_deg.min,
            check.quality.tet_dihedral_max_deg.max
        ),
    );
    Ok(Outcome::Ok)
}

pub(crate) fn remesh(a: RemeshArgs) -> Result<Outcome> {
    set_threads(a.out.threads);
    let out = a.out.clone();
    run_remesh(a).map_err(|f| failed(f, &out))
}

fn run_remesh(a: RemeshArgs) -> Result<Outcome, Failure> {
    let file = a.input.display().to_string();
    let req = checked_remesh(a.size).map_err(params_failure)?;
    let opts = surface_write_options(&a.out).map_err(params_failure)?;
    let t = Instant::now();
    let s = read_surface(&a.input)?;
    let t_read = t.elapsed().as_secs_f64();
    let roles = PatchRoles { farfield: a.farfield_patch.clone(), ..PatchRoles::default() };
    let (prepared, remeshed) = pipeline::surface_stage(&file, s, &roles, OpenDomain::Farfield, Some(&req))?;
    let r =
        remeshed.ok_or_else(|| Failure::new(Stage::Remesh, Error::Params("the surface was not remeshed".into())))?;
    for w in &prepared.warnings {
        say(a.out.quiet, &format!("strata: warning: {w}"));
    }
    let t = Instant::now();
    strata::io::write_surface(&a.out.output, &prepared.surface, &opts)
        .map_err(|e| write_failure(e, &prepared.warnings))?;
    let t_write = t.elapsed().as_secs_f64();
    let report = json!({
        "status": "ok",
        "input": pipeline::input_json(&prepared.surface),
        "domain": prepared.domain.shells,
        "remesh": pipeline::remesh_json(&r),
        "timings_s": {"read": t_read, "remesh": r.seconds, "write": t_write, "total": t_read + r.seconds + t_write},
        "warnings": prepared.warnings,
    });
    write_report(a.out.report.as_deref(), &report).map_err(|e| write_failure_msg(e, &prepared.warnings))?;
    // the result line goes to stdout: it is what the command is for
    println!("{}", remesh_line(&a.out.output.display().to_string(), &r));
    Ok(Outcome::Ok)
}

/// The keys of a case file (`--config case.toml`); every key is optional and a flag given on
/// the command line wins over the file.
#[derive(serde::Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    first_height: Option<f64>,
    total_thickness: Option<f64>,
    flow: Option<FlowKeys>,
    growth: Option<f64>,
    layers: Option<u32>,
    gap_fraction: Option<f64>,
    transition_ratio: Option<f64>,
    fans: Option<bool>,
    farfield: Option<String>,
    size_growth: Option<f64>,
    max_steiner: Option<usize>,
    wall: Option<Vec<String>>,
    symmetry: Option<Vec<String>>,
    symmetry_plane: Option<String>,
    farfield_patches: Option<Vec<String>>,
    refine: Option<Vec<String>>,
    remesh: Option<RemeshKey>,
    wake: Option<WakeKeys>,
    patch: Option<std::collections::BTreeMap<String, PatchKeys>>,
}

/// A `[patch."NAME"]` section of a case file (`NAME` a glob).
#[derive(serde::Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct PatchKeys {
    layers: Option<u32>,
    first_height: Option<f64>,
    growth: Option<f64>,
}

/// The `[wake]` section of a case file.
#[derive(serde::Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct WakeKeys {
    axis: String,
    length: f64,
    half_angle: f64,
    size: Option<f64>,
}

/// The `[flow]` section of a case file: y+ at a Reynolds number and reference length.
#[derive(serde::Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct FlowKeys {
    yplus: Option<f64>,
    reynolds: Option<f64>,
    ref_length: Option<f64>,
}

/// The case file's `remesh` key: `remesh = true` (the default edge length) or `remesh = H`.
#[derive(serde::Deserialize, Debug, Clone, Copy)]
#[serde(untagged)]
enum RemeshKey {
    On(bool),
    Size(f64),
}

fn apply_case_file(path: &Path, a: &mut MeshArgs) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the case file", path.display()))?;
    let c: CaseFile = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim().replace('\n', " ")))?;
    let l = &mut a.layers;
    // a first height on the command line wins over the file's flow, and y+ there over the
    // file's first height
    let flag_height = l.first_height.is_some();
    if l.yplus.is_none() {
        l.first_height = l.first_height.or(c.first_height);
    }
    if let (false, Some(f)) = (flag_height, c.flow) {
        l.yplus = l.yplus.or(f.yplus);
        l.reynolds = l.reynolds.or(f.reynolds);
        l.ref_length = l.ref_length.or(f.ref_length);
    }
    l.total_thickness = l.total_thickness.or(c.total_thickness);
    l.growth = l.growth.or(c.growth);
    l.layers = l.layers.or(c.layers);
    l.gap_fraction = l.gap_fraction.or(c.gap_fraction);
    l.transition_ratio = l.transition_ratio.or(c.transition_ratio);
    if l.fans.is_none() {
        l.fans = c.fans.map(|on| if on { Switch::On } else { Switch::Off });
    }
    if l.wall.is_empty() {
        l.wall = c.wall.unwrap_or_default();
    }
    if l.symmetry.is_empty() {
        l.symmetry = c.symmetry.unwrap_or_default();
    }
    if l.farfield_patch.is_empty() {
        l.farfield_patch = c.farfield_patches.unwrap_or_default();
    }
    l.symmetry_plane = l.symmetry_plane.take().or(c.symmetry_plane);
    if l.remesh.is_none() {
        l.remesh = match c.remesh {
            None | Some(RemeshKey::On(false)) => None,
            Some(RemeshKey::On(true)) => Some(None),
            Some(RemeshKey::Size(h)) => Some(Some(h)),
        };
    }
    a.farfield = a.farfield.take().or(c.farfield);
    a.size_growth = a.size_growth.or(c.size_growth);
    a.max_steiner = a.max_steiner.or(c.max_steiner);
    if a.refine.is_empty() {
        a.refine = c.refine.unwrap_or_default();
    }
    a.patch_rules = c
        .patch
        .unwrap_or_default()
        .into_iter()
        .map(|(pattern, k)| strata::patches::PatchRule {
            pattern,
            stack: strata::patches::PatchStack { layers: k.layers, first_height: k.first_height, growth: k.growth },
        })
        .collect();
    if let (None, Some(w)) = (&a.wake, c.wake) {
        a.wake = Some(format!("{},{},{}", w.axis, w.length, w.half_angle));
        a.wake_size = a.wake_size.or(w.size);
    }
    Ok(())
}
