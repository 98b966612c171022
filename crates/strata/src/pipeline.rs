//! The pipeline: prepare the surface, march the layers, build the farfield, fill with tets,
//! merge, check. Every stage is a function with typed inputs and outputs; the CLI calls them in
//! order and writes files.

use std::time::Instant;

use serde::Serialize;
use serde_json::{json, Value};
use strata_layers::{LayerOutput, LayerParams, StopReason};
use strata_mesh::{BoundaryKind, SurfaceMesh, VertexId, VolumeMesh};
use strata_remesh::{RemeshParams, RemeshStats};
use strata_tet::{TetOutput, TetParams};

use crate::check::{quality_json, volume_check, VolumeCheck};
use crate::domain::{Domain, OpenDomain};
use crate::failure::{layer_elements, tet_elements, DebugMesh, Failure, Stage, Surface};
use crate::farfield::{build_farfield, FarfieldSpec};
use crate::flow::Stack;
use crate::info::surface_report;
use crate::merge::{append_boundary, append_fill, compact_surface};
use crate::sizing::{wake_regions, Wake};
use crate::Error;

/// Number of divisions per edge of a farfield box built by strata. The tet fill grades the
/// sizes from the body to this farfield spacing.
pub const FARFIELD_DIVISIONS: usize = 8;

/// How the patches of the input are used.
#[derive(Clone, Debug, Default)]
pub struct PatchRoles {
    /// Patches that are viscous walls; empty: every patch that is not symmetry or farfield.
    pub walls: Vec<String>,
    /// Patches that are symmetry planes.
    pub symmetry: Vec<String>,
    /// Patches that are farfield, besides those named `farfield` and those of an outer
    /// boundary ([`crate::domain`]).
    pub farfield: Vec<String>,
    /// `--symmetry-plane`: the plane an open half model is cut on ([`crate::symmetry`]).
    pub symmetry_plane: Option<strata_mesh::plane::Plane>,
    /// The farfield of a half model (cut at its symmetry plane; `box:K` only, see
    /// [`crate::symmetry::close_half_model`]).
    pub half_farfield: FarfieldSpec,
}

/// All parameters of `strata mesh`.
#[derive(Clone, Debug, Default)]
pub struct MeshParams {
    /// Boundary-layer parameters.
    pub layers: LayerParams,
    /// Tetrahedral fill parameters.
    pub tet: TetParams,
    /// Farfield to build when the input has none.
    pub farfield: FarfieldSpec,
    /// Patch roles.
    pub roles: PatchRoles,
    /// Where the layer stack came from, for the report (`None`: `layers` as given).
    pub stack: Option<Stack>,
    /// A refinement region behind every body, added to `tet.regions`.
    pub wake: Option<Wake>,
    /// Remesh the walls before anything else (`--remesh`); `None`: keep the input's triangles.
    pub remesh: Option<RemeshRequest>,
    /// Told when the merge and the check start (the layers and the fill report through
    /// `layers.progress` and `tet.progress`).
    pub progress: strata_mesh::progress::Progress,
    /// Per-patch layer settings (case file `[patch."NAME"]`), in file order.
    pub patch_rules: Vec<crate::patches::PatchRule>,
}

/// What `--remesh [H]` asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RemeshRequest {
    /// Target edge length (input units); `None`: the remesher's default
    /// ([`strata_remesh::RemeshParams::target_edge`]: equilateral triangles of the remeshed
    /// patches' area, as many as they had).
    pub target_edge: Option<f64>,
    /// The thickness of the last boundary layer over the transition ratio,
    /// `h0·μ^(n_l−1) / min(T, 1)`, when the layers follow and h0 is given
    /// ([`RemeshRequest::for_layers`]): the wall spacing is kept at least
    /// [`LAYER_SPACING_MARGIN`] times this, where the surface curves too and in the default
    /// target, so that the layers reach their full count before the transition rule stops
    /// them.
    pub layer_spacing: Option<f64>,
}

/// The wall spacing of a remeshed surface is at least this many times the last layer's
/// thickness over the transition ratio: the front spacing seen by the transition rule is the
/// mean of edges between 4/5 and 4/3 of the target.
pub const LAYER_SPACING_MARGIN: f64 = 1.25;

impl RemeshRequest {
    /// The request for a remesh followed by boundary layers of parameters `p`.
    pub fn for_layers(target_edge: Option<f64>, p: &LayerParams) -> RemeshRequest {
        let last = p.first_height.map(|h0| h0 * p.growth.powi(p.num_layers.saturating_sub(1) as i32));
        let ratio = p.transition_ratio.min(1.0);
        let layer_spacing = last.map(|h| h / ratio).filter(|h| h.is_finite() && *h > 0.0);
        RemeshRequest { target_edge, layer_spacing }
    }
}

/// What [`remesh_walls`] did.
#[derive(Clone, Debug)]
pub struct RemeshSummary {
    /// The remesher's statistics (counts, quality before and after, Hausdorff distance).
    pub stats: RemeshStats,
    /// Whether the target edge length was given (`false`: the default was used).
    pub target_given: bool,
    /// The layer spacing the request carried ([`RemeshRequest::layer_spacing`]).
    pub layer_spacing: Option<f64>,
    /// The patches kept as they were (farfield and symmetry), by name.
    pub kept_patches: Vec<String>,
    /// Seconds taken, the re-validation included.
    pub seconds: f64,
}

/// A surface ready for meshing, with what was done to it.
#[derive(Clone, Debug)]
pub struct PreparedSurface {
    /// The surface with patch kinds set and every shell's normals pointing into the fluid.
    pub surface: SurfaceMesh,
    /// Its shells and how they nest.
    pub domain: Domain,
    /// Messages for the user (flipped shells, patches made farfield, ...).
    pub warnings: Vec<String>,
    /// The half model closed by strata (half farfield and symmetry plane), if any.
    pub half_model: Option<crate::symmetry::HalfModel>,
}

/// Sets patch kinds from the roles (a patch named `farfield`, `far_field` or `far-field` is a
/// farfield), validates the surface (closed, manifold, consistently oriented, no degenerate,
/// duplicate or intersecting triangle) and sets up the domain from how its shells nest
/// ([`crate::domain::set_up`]; `open` says where the fluid is when no shell bounds it).
pub fn prepare_surface(
    file: &str,
    mut s: SurfaceMesh,
    roles: &PatchRoles,
    open: OpenDomain,
) -> Result<PreparedSurface, Error> {
    if s.tris.is_empty() {
        return Err(Error::InvalidSurface {
            file: file.into(),
            reason: "the surface has no triangles".into(),
            elements: Vec::new(),
        });
    }
    let mut named = assign_patch_kinds(file, &mut s, roles)?;
    let mut warnings = Vec::new();
    let planes = crate::symmetry::symmetry_planes(file, &mut s, &mut warnings)?;
    if roles.symmetry_plane.is_none() {
        // a half model closed by its symmetry patch is checked as given first
        check_meshable(file, &s)?;
    }
    let half_model = crate::symmetry::close_half_model(
        file,
        &mut s,
        &planes,
        roles.symmetry_plane,
        roles.half_farfield,
        FARFIELD_DIVISIONS,
        &mut warnings,
    )?;
    if half_model.is_some() {
        named.resize(s.patches.len(), true);
        check_meshable(file, &s)?;
    }
    let domain = crate::domain::set_up(file, &mut s, &named, open)?;
    warnings.extend(domain.warnings.iter().cloned());
    Ok(PreparedSurface { surface: s, domain, warnings, half_model })
}

/// Remeshes a prepared surface (feature-preserving isotropic remeshing with projection onto
/// it, [`strata_remesh::remesh`]) and prepares the result again with the same roles, which
/// validates it like any input (closed, manifold, oriented, not self-intersecting). Every
/// patch is remeshed except farfield and symmetry patches: a farfield or wind tunnel the user
/// made keeps its triangles (its spacing is the user's choice and the fill grades from it),
/// and so does every edge it shares with a wall. Patch borders and edges sharper than
/// [`strata_remesh::FEATURE_ANGLE_DEG`] are kept as feature lines; corners stay in place.
pub fn remesh_walls(
    file: &str,
    prepared: &PreparedSurface,
    roles: &PatchRoles,
    open: OpenDomain,
    req: &RemeshRequest,
) -> Result<(PreparedSurface, RemeshSummary), Error> {
    let t = Instant::now();
    let s = &prepared.surface;
    let frozen: Vec<bool> =
        s.patches.iter().map(|p| matches!(p.kind, BoundaryKind::Farfield | BoundaryKind::Symmetry)).collect();
    let kept_patches = s.patches.iter().zip(&frozen).filter(|(_, f)| **f).map(|(p, _)| p.name.clone()).collect();
    let floor = req.layer_spacing.map(|h| LAYER_SPACING_MARGIN * h);
    let target_edge = match (req.target_edge, floor) {
        (Some(h), _) => Some(h),
        (None, Some(f)) => Some(strata_remesh::default_target_edge(s, &frozen).max(f)),
        (None, None) => None,
    };
    let params = RemeshParams { target_edge, min_edge: floor, frozen, ..RemeshParams::default() };
    let out = strata_remesh::remesh(s, &params).map_err(|cause| Error::Remesh { file: file.into(), cause })?;
    // a half model is closed already: its farfield and symmetry plane were kept as they were
    let again_roles = PatchRoles { symmetry_plane: None, ..roles.clone() };
    let mut again = prepare_surface(file, out.surface, &again_roles, open)?;
    let mut warnings = prepared.warnings.clone();
    warnings.append(&mut again.warnings);
    again.warnings = warnings;
    again.half_model = prepared.half_model.clone();
    let summary = RemeshSummary {
        stats: out.stats,
        target_given: req.target_edge.is_some(),
        layer_spacing: req.layer_spacing,
        kept_patches,
        seconds: t.elapsed().as_secs_f64(),
    };
    Ok((again, summary))
}

/// The `remesh` part of the report.
pub fn remesh_json(r: &RemeshSummary) -> Value {
    let st = &r.stats;
    let frac = if st.size > 0.0 { st.hausdorff / st.size } else { 0.0 };
    json!({
        "target_edge": st.target_edge,
        "target_edge_given": r.target_given,
        "layer_spacing": r.layer_spacing,
        "feature_angle_deg": strata_remesh::FEATURE_ANGLE_DEG,
        "feature_edges_in": st.feature_edges,
        "kept_patches": r.kept_patches,
        "triangles_in": st.triangles_in,
        "triangles_out": st.triangles_out,
        "quality_in": {"min": st.quality_in.min, "mean": st.quality_in.mean},
        "quality_out": {"min": st.quality_out.min, "mean": st.quality_out.mean},
        "hausdorff": st.hausdorff,
        "hausdorff_fraction_of_size": frac,
        "hausdorff_at": st.hausdorff_at,
        "hausdorff_sampling": format!(
            "two-sided, exact nearest-point distances from barycentric-grid samples of every remeshed triangle \
             of each surface to the other, sample spacing {} x the target edge",
            strata_remesh::HAUSDORFF_SPACING
        ),
        "size": st.size,
        "splits": st.splits,
        "collapses": st.collapses,
        "flips": st.flips,
        "seconds": r.seconds,
    })
}

/// The surface stage of `strata mesh` and `strata layers`: [`prepare_surface`], then, when
/// asked, [`remesh_walls`]. A failure names its stage (validate or remesh) and carries the
/// input to look at.
pub fn surface_stage(
    file: &str,
    s: SurfaceMesh,
    roles: &PatchRoles,
    open: OpenDomain,
    remesh: Option<&RemeshRequest>,
) -> Result<(PreparedSurface, Option<RemeshSummary>), Failure> {
    let prepared = prepare_surface(file, s.clone(), roles, open)
        .map_err(|e| Failure::new(Stage::Validate, e).with_marked("input", &s, Surface::Input))?;
    let Some(req) = remesh else { return Ok((prepared, None)) };
    let (remeshed, summary) = remesh_walls(file, &prepared, roles, open, req).map_err(|e| {
        Failure::new(Stage::Remesh, e).with_debug("input", DebugMesh::Surface(prepared.surface.clone()))
    })?;
    Ok((remeshed, Some(summary)))
}

/// Sets the kind of every patch from `roles` and names; returns which patches the user named.
fn assign_patch_kinds(file: &str, s: &mut SurfaceMesh, roles: &PatchRoles) -> Result<Vec<bool>, Error> {
    let names: Vec<String> = s.patches.iter().map(|p| p.name.clone()).collect();
    let find = |n: &String| {
        names.iter().position(|m| m == n).ok_or_else(|| Error::UnknownPatch {
            file: file.into(),
            name: n.clone(),
            available: names.join(", "),
        })
    };
    let ids = |l: &[String]| l.iter().map(find).collect::<Result<Vec<usize>, _>>();
    let (sym, walls, far) = (ids(&roles.symmetry)?, ids(&roles.walls)?, ids(&roles.farfield)?);
    for (i, p) in s.patches.iter_mut().enumerate() {
        let lname = p.name.to_ascii_lowercase();
        p.kind = if sym.contains(&i) {
            BoundaryKind::Symmetry
        } else if far.contains(&i) || lname == "farfield" || lname == "far_field" || lname == "far-field" {
            BoundaryKind::Farfield
        } else if walls.is_empty() || walls.contains(&i) {
            BoundaryKind::Wall
        } else {
            BoundaryKind::InviscidWall
        };
    }
    Ok((0..s.patches.len()).map(|i| sym.contains(&i) || walls.contains(&i) || far.contains(&i)).collect())
}

/// Refuses a surface that is open, non-manifold, inconsistently oriented, or has degenerate,
/// duplicate or intersecting triangles, naming the first offenders and their coordinates.
fn check_meshable(file: &str, s: &SurfaceMesh) -> Result<(), Error> {
    use crate::failure::{Element, Surface::Input};
    let (report, pairs) = surface_report(file, s)?;
    let tri = |f: usize| Element::triangle(s, f, Input);
    let fail = |reason: String, elements: Vec<Option<Element>>| {
        Err(Error::InvalidSurface { file: file.into(), reason, elements: elements.into_iter().flatten().collect() })
    };
    if !report.open_edges.is_empty() {
        let e = report.open_edges.items[0];
        let t = s.tris[e.face().idx()];
        let (a, b) = (t[e.edge()], t[(e.edge() + 1) % 3]);
        return fail(
            format!(
                "the surface is not closed: {} open edges, the first between vertices {a} and {b} of triangle {}",
                report.open_edges.total,
                e.face()
            ),
            vec![tri(e.face().idx()), Element::edge(s, a, b, Input)],
        );
    }
    if !report.non_manifold_edges.is_empty() {
        let [a, b] = report.non_manifold_edges.items[0];
        return fail(
            format!(
                "the surface is not manifold: {} edges are used by more than two triangles, the first between vertices {a} and {b}",
                report.non_manifold_edges.total
            ),
            vec![Element::edge(s, a, b, Input)],
        );
    }
    if !report.non_manifold_vertices.is_empty() {
        let v = report.non_manifold_vertices.items[0];
        return fail(format!("the surface is not manifold at vertex {v}"), vec![Element::vertex(s, v, Input)]);
    }
    if !report.inconsistent_edges.is_empty() {
        let [a, b] = report.inconsistent_edges.items[0];
        return fail(
            format!(
                "the surface is not consistently oriented: triangles {} and {} disagree ({} such edges)",
                a.face(),
                b.face(),
                report.inconsistent_edges.total
            ),
            vec![tri(a.face().idx()), tri(b.face().idx())],
        );
    }
    if !report.degenerate_tris.is_empty() {
        let f = report.degenerate_tris.items[0];
        return fail(
            format!("triangle {f} is degenerate (zero area); {} such triangles", report.degenerate_tris.total),
            vec![tri(f.idx())],
        );
    }
    if !report.duplicate_tris.is_empty() {
        let (a, b) = report.duplicate_tris.items[0];
        return fail(
            format!("triangles {a} and {b} are duplicates; {} such pairs", report.duplicate_tris.total),
            vec![tri(a.idx()), tri(b.idx())],
        );
    }
    if let Some(&(a, b)) = pairs.first() {
        let topo = strata_mesh::topology::SurfaceTopology::build(s)
            .map_err(|e| Error::Topology { file: file.into(), cause: e })?;
        let (ca, cb) = (topo.tri_component[a.idx()], topo.tri_component[b.idx()]);
        let shells = if ca == cb {
            format!(" (within shell {ca})")
        } else {
            format!(": shells {} and {} intersect or touch", ca.min(cb), ca.max(cb))
        };
        return fail(
            format!("triangles {a} and {b} intersect{shells}; {} intersecting pairs", pairs.len()),
            vec![tri(a.idx()), tri(b.idx())],
        );
    }
    Ok(())
}

/// The wall mask (per patch) of a prepared surface.
pub fn wall_mask(s: &SurfaceMesh) -> Vec<bool> {
    s.patches.iter().map(|p| p.kind == BoundaryKind::Wall).collect()
}

/// Boundary layers of a prepared surface.
pub fn layers(s: &SurfaceMesh, params: &LayerParams) -> Result<LayerOutput, Error> {
    Ok(strata_layers::generate_layers(s, &wall_mask(s), params)?)
}

/// The layer cells alone as a closed, checkable mesh, and its check: their open side is the
/// cap, so the boundary is the walls plus the cap triangles (a patch `layer_cap` of their own).
/// Where a wall triangle grew no cell at all (all its nodes stopped at layer 0) it is its own
/// cap, listed twice with opposite orientations and no cell behind it: both are dropped.
pub fn layer_region(s: &SurfaceMesh, lay: &LayerOutput) -> (VolumeMesh, VolumeCheck) {
    let mut out = lay.mesh.clone();
    let cap_patch = strata_mesh::PatchId::from_idx(out.patches.len());
    out.patches.push(strata_mesh::Patch::new("layer_cap", BoundaryKind::Outflow));
    let walls = wall_mask(s);
    for (t, p) in lay.cap.tris.iter().zip(&lay.cap.tri_patch) {
        // non-wall input triangles in the cap are input boundary, not cap
        let is_input_nonwall =
            lay.cap.patches.get(p.idx()).is_some_and(|q| s.patches.iter().zip(&walls).any(|(sp, w)| !w && sp == q));
        if !is_input_nonwall {
            // the cap faces the remaining fluid; as a boundary of the layer mesh it faces in
            out.bnd_tris.push([t[0], t[2], t[1]]);
            out.bnd_tri_patch.push(cap_patch);
        }
    }
    let out = crate::merge::compact_volume(crate::merge::drop_zero_thickness_faces(out));
    let check = volume_check(&out);
    (out, check)
}

/// The result of the tetrahedral fill of a closed surface.
#[derive(Clone, Debug)]
pub struct FillOutput {
    /// The tets; the first points are those of the input surface (same ids, unused ones
    /// included), the rest interior points.
    pub mesh: VolumeMesh,
    /// The fill's own output (statistics).
    pub tet: TetOutput,
}

/// Fills the closed surface `s` (all shells, normals into the domain) with tetrahedra.
/// The returned mesh keeps the surface point ids and has the surface triangles as its boundary.
pub fn fill(s: &SurfaceMesh, params: &TetParams) -> Result<FillOutput, Failure> {
    let c = compact_surface(s);
    let tet = strata_tet::tetrahedralize_surface(&c.surface, params).map_err(|e| {
        // compaction renumbers points only: triangle ids are those of `s`
        let elements = tet_elements(&e, &c.surface, Surface::Fill);
        let mut f = Failure::new(Stage::Fill, e.into());
        f.elements = elements;
        f.with_marked("fill_surface", &c.surface, Surface::Fill)
    })?;
    let mut mesh = VolumeMesh { points: s.points.clone(), ..Default::default() };
    append_fill(&mut mesh, &tet.mesh, &c.original);
    let ids: Vec<VertexId> = (0..s.points.len()).map(VertexId::from_idx).collect();
    append_boundary(&mut mesh, s, &ids);
    Ok(FillOutput { mesh, tet })
}

/// A body surface with a farfield around it, when the surface has no farfield patch.
pub fn with_farfield(s: &SurfaceMesh, spec: FarfieldSpec) -> SurfaceMesh {
    if s.patches.iter().any(|p| p.kind == BoundaryKind::Farfield) {
        return s.clone();
    }
    let (lo, hi) = s.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
    let mut out = s.clone();
    out.append(&build_farfield(lo, hi, spec, FARFIELD_DIVISIONS));
    out
}

/// The whole mesh and what was measured on the way.
#[derive(Clone, Debug)]
pub struct MeshOutput {
    /// The merged, checked mesh.
    pub mesh: VolumeMesh,
    /// The verdict of `check` on it.
    pub check: VolumeCheck,
    /// The layer stage's output (cells moved into `mesh`).
    pub layers: LayerOutput,
    /// The fill's statistics.
    pub tet: TetOutput,
    /// Seconds per stage.
    pub timings: Vec<(&'static str, f64)>,
    /// Warnings.
    pub warnings: Vec<String>,
    /// The slip planes re-meshed around the layers' band.
    pub planes: Vec<crate::symmetry::PlaneClosure>,
}

/// Boundary layers, farfield, tetrahedral fill and merge of a prepared surface. A failure
/// names its stage and elements and carries the meshes that show it ([`Failure::debug`]).
pub fn mesh(prepared: &PreparedSurface, params: &MeshParams) -> Result<MeshOutput, Failure> {
    let s = &prepared.surface;
    let mut timings = Vec::new();
    let walls = wall_mask(s);
    let (lo, hi) = s.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
    let needs_farfield = !s.patches.iter().any(|p| p.kind == BoundaryKind::Farfield);
    let far = needs_farfield.then(|| build_farfield(lo, hi, params.farfield, FARFIELD_DIVISIONS));
    let mut warnings = prepared.warnings.clone();
    let mut tet_params = params.tet.clone();
    if let Some(w) = &params.wake {
        let wake = wake_regions(s, &prepared.domain, w).map_err(|e| Failure::new(Stage::Params, e))?;
        tet_params.regions.extend(wake);
    }
    // Layers, then the tets of the domain they leave (the cap — the final front plus the
    // non-wall input triangles — and the farfield when the input has none). A cap face the fill
    // cannot recover lowers the layer limit of its columns by one and the layers are marched
    // again, at most MAX_FILL_RETRIES times.
    let (limits_by_patch, layer_params) = patch_layer_settings(prepared, params)?;
    let mut limits: Vec<u32> = limits_by_patch;
    let mut attempt = 0;
    let (mut t_layers, mut t_tet) = (0.0, 0.0);
    let (mut lay, domain, c, tet, (plane_tris, planes)) = loop {
        let t = Instant::now();
        let mut lay = strata_layers::generate_layers_with_limits(s, &walls, &layer_params, &limits)
            .map_err(|e| layer_failure(e, s, &warnings))?;
        let closed = crate::symmetry::close_planes(s, &mut lay).map_err(|e| plane_failure(e, s, &lay, &warnings))?;
        t_layers += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut domain = lay.cap.clone();
        if let Some(f) = &far {
            domain.append(f);
        }
        let c = compact_surface(&domain);
        let result = strata_tet::tetrahedralize_surface(&c.surface, &tet_params);
        t_tet += t.elapsed().as_secs_f64();
        match result {
            Ok(tet) => break (lay, domain, c, tet, closed),
            Err(strata_tet::TetError::UnrecoverableFace { tri })
                if attempt < MAX_FILL_RETRIES
                    && lower_layer_limits(&lay, tri as usize, s.points.len(), &mut limits) =>
            {
                attempt += 1;
                warnings.push(format!(
                    "the tet fill could not recover cap triangle {tri}: its layer columns stop one layer earlier \
                     (retry {attempt} of {MAX_FILL_RETRIES})"
                ));
            }
            Err(e) => return Err(fill_failure(e, s, &lay, &c.surface, &warnings)),
        }
    };
    timings.push(("layers", t_layers));
    timings.push(("tet", t_tet));

    let t = Instant::now();
    params.progress.report("merge", 0, 0);
    let mut merged = std::mem::take(&mut lay.mesh);
    // Domain points past the cap's are the farfield's: give them ids in the merged mesh.
    let cap_len = lay.cap.points.len();
    let mut map: Vec<VertexId> = Vec::with_capacity(c.original.len());
    let mut far_ids = Vec::new();
    for &o in &c.original {
        if o.idx() < cap_len {
            map.push(o);
        } else {
            let id = VertexId::from_idx(merged.points.len());
            merged.points.push(domain.points[o.idx()]);
            map.push(id);
            far_ids.push((o.idx() - cap_len, id));
        }
    }
    append_fill(&mut merged, &tet.mesh, &map);
    // Boundary: the wall triangles are already there; add the non-wall input triangles and
    // the farfield.
    // (the planes the layers marched in: their re-meshed triangles, over mesh point ids)
    let mut non_wall =
        SurfaceMesh { points: Vec::new(), tris: Vec::new(), tri_patch: Vec::new(), patches: s.patches.clone() };
    let remeshed: Vec<bool> = (0..s.patches.len()).map(|p| lay.planes.iter().any(|b| b.patch.idx() == p)).collect();
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        if !walls[p.idx()] && !remeshed[p.idx()] {
            non_wall.tris.push(*t);
            non_wall.tri_patch.push(*p);
        }
    }
    let ids: Vec<VertexId> = (0..s.points.len()).map(VertexId::from_idx).collect();
    append_boundary(&mut merged, &non_wall, &ids);
    let plane_surface = SurfaceMesh {
        points: Vec::new(),
        tris: plane_tris.iter().map(|x| x.0).collect(),
        tri_patch: plane_tris.iter().map(|x| x.1).collect(),
        patches: s.patches.clone(),
    };
    let mesh_ids: Vec<VertexId> = (0..merged.points.len()).map(VertexId::from_idx).collect();
    append_boundary(&mut merged, &plane_surface, &mesh_ids);
    if let Some(f) = &far {
        let mut fmap = vec![VertexId::NONE; f.points.len()];
        for (i, id) in far_ids {
            fmap[i] = id;
        }
        append_boundary(&mut merged, f, &fmap);
    }
    if !lay.planes.is_empty() {
        // the interior points of the planes' triangles before their re-meshing are unused
        merged = crate::merge::compact_volume(merged);
    }
    timings.push(("merge", t.elapsed().as_secs_f64()));

    let t = Instant::now();
    params.progress.report("check", 0, 0);
    let check = volume_check(&merged);
    timings.push(("check", t.elapsed().as_secs_f64()));
    if !check.is_valid() {
        let mut f = Failure::new(Stage::Check, Error::InvalidResult { reason: check.report.to_string() })
            .with_debug("mesh", DebugMesh::Volume(merged));
        f.warnings = warnings;
        return Err(f);
    }
    Ok(MeshOutput { mesh: merged, check, layers: lay, tet, timings, warnings, planes })
}

/// A failure of the re-meshing of a slip plane around its band.
pub fn plane_failure(
    e: strata_remesh::plane::PlaneMeshError,
    s: &SurfaceMesh,
    lay: &LayerOutput,
    warnings: &[String],
) -> Failure {
    let mut f = Failure::new(Stage::Layers, Error::Params(format!("re-meshing a slip plane around the layers: {e}")));
    f.warnings = warnings.to_vec();
    f.with_debug("layers", DebugMesh::Volume(lay.mesh.clone())).with_debug("input", DebugMesh::Surface(s.clone()))
}

/// The per-vertex layer limits and the layer parameters with per-vertex first heights and growths that
/// `params.patch_rules` give on the prepared surface ([`crate::patches`]).
fn patch_layer_settings(prepared: &PreparedSurface, params: &MeshParams) -> Result<(Vec<u32>, LayerParams), Failure> {
    let mut lp = params.layers.clone();
    if params.patch_rules.is_empty() {
        return Ok((Vec::new(), lp));
    }
    let s = &prepared.surface;
    let walls = wall_mask(s);
    let per = crate::patches::resolve("case file [patch] sections", s, &params.patch_rules)
        .map_err(|e| Failure::new(Stage::Params, e))?;
    let h0 = lp.resolve(s, &walls).map_err(|e| layer_failure(e, s, &prepared.warnings))?.first_height;
    lp.vertex_first_height = crate::patches::vertex_first_heights(s, &walls, &per, h0);
    lp.vertex_growth = crate::patches::vertex_growths(s, &walls, &per, lp.growth, lp.num_layers);
    Ok((crate::patches::vertex_layer_limits(s, &walls, &per), lp))
}

/// A failure of the layer stage on surface `s`: the elements it names, the input marked.
pub fn layer_failure(e: strata_layers::LayerError, s: &SurfaceMesh, warnings: &[String]) -> Failure {
    let elements = layer_elements(&e, s);
    let mut f = Failure::new(Stage::Layers, e.into());
    f.elements = elements;
    f.warnings = warnings.to_vec();
    f.with_marked("input", s, Surface::Input)
}

/// A failure of the fill of `domain` (the cap of `lay` and what closes it): the elements it
/// names, the fill surface marked with the region around them, the layers and the input.
pub fn fill_failure(
    e: strata_tet::TetError,
    s: &SurfaceMesh,
    lay: &LayerOutput,
    domain: &SurfaceMesh,
    warnings: &[String],
) -> Failure {
    let elements = tet_elements(&e, domain, Surface::Fill);
    let mut f = Failure::new(Stage::Fill, e.into());
    f.elements = elements;
    f.warnings = warnings.to_vec();
    f.with_marked("fill_surface", domain, Surface::Fill)
        .with_debug("layers", DebugMesh::Volume(lay.mesh.clone()))
        .with_debug("input", DebugMesh::Surface(s.clone()))
}

/// How many times [`mesh`] marches the layers again after the fill reports an unrecoverable
/// cap face.
pub const MAX_FILL_RETRIES: usize = 3;

/// Lowers by one the layer limit (per surface vertex, `limits` grown to `num_surface_points`
/// with no limit) of every wall node whose column top is a vertex of cap triangle `cap_tri` and
/// that has at least one layer. Returns false when nothing could be lowered (a face that is not
/// a cap front face, or columns already at 0 layers): retrying would not change the cap.
pub fn lower_layer_limits(lay: &LayerOutput, cap_tri: usize, num_surface_points: usize, limits: &mut Vec<u32>) -> bool {
    let Some(t) = lay.cap.tris.get(cap_tri) else { return false };
    if limits.len() < num_surface_points {
        limits.resize(num_surface_points, u32::MAX);
    }
    let mut changed = false;
    for (n, &k) in lay.node_layers.iter().enumerate() {
        let top = lay.columns.row(n).last().copied();
        if k == 0 || !top.is_some_and(|v| t.contains(&v)) {
            continue;
        }
        let v = lay.node_vertex[n].idx();
        if v < limits.len() && k - 1 < limits[v] {
            limits[v] = k - 1;
            changed = true;
        }
    }
    changed
}

/// A wall node whose layers stopped for a reason of its own geometry, not because the stack
/// was complete (`max_layers`), a limit was imposed (`limited`) or a neighbour stopped
/// (`layer_jump`, `non_manifold`): where coverage is lost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Seed {
    /// The surface vertex.
    pub vertex: usize,
    /// Why it stopped ([`StopReason::as_str`]).
    pub reason: &'static str,
    /// Layers it reached.
    pub layers: u32,
    /// Its position on the wall.
    pub point: [f64; 3],
}

/// Whether a stop reason makes a seed (see [`Seed`]).
pub fn is_seed(r: StopReason) -> bool {
    !matches!(r, StopReason::MaxLayers | StopReason::Limited | StopReason::LayerJump | StopReason::NonManifold)
}

/// The seeds of a layer run, lowest layer first, then by vertex.
pub fn layer_seeds(l: &LayerOutput) -> Vec<Seed> {
    let mut out: Vec<Seed> = (0..l.node_vertex.len())
        .filter(|&n| is_seed(l.node_stop[n]))
        .map(|n| {
            let v = l.node_vertex[n].idx();
            // the cap keeps the layer points (`cap.points == mesh.points`, surface points first)
            // after the pipeline has moved the cells out
            let point = l.cap.points.get(v).copied().unwrap_or([f64::NAN; 3]);
            Seed { vertex: v, reason: l.node_stop[n].as_str(), layers: l.node_layers[n], point }
        })
        .collect();
    out.sort_by_key(|x| (x.layers, x.vertex));
    out
}

/// Point fields for the written mesh (`num_points` points, the wall's surface points first with
/// their own ids): `layers`, the layers reached at each wall point, and `stop_reason`, the
/// index of its [`StopReason`] in [`StopReason::ALL`]; −1 off the wall. The VTU and VTK
/// writers carry them, so that ParaView colours the wall by either.
pub fn wall_point_fields(l: &LayerOutput, num_points: usize) -> [(&'static str, Vec<i32>); 2] {
    let mut layers = vec![-1; num_points];
    let mut reason = vec![-1; num_points];
    for (n, v) in l.node_vertex.iter().enumerate() {
        if let Some(x) = layers.get_mut(v.idx()) {
            *x = l.node_layers[n] as i32;
            reason[v.idx()] = StopReason::ALL.iter().position(|&r| r == l.node_stop[n]).map_or(-1, |k| k as i32);
        }
    }
    [("layers", layers), ("stop_reason", reason)]
}

/// At most this many seeds are listed in a report (all are counted).
pub const MAX_REPORTED_SEEDS: usize = 1000;

/// The `layers` part of the report.
pub fn layers_json(l: &LayerOutput) -> Value {
    let st = &l.stats;
    let reasons: serde_json::Map<String, Value> =
        st.stop_reason_counts.iter().map(|(r, n)| (r.as_str().to_string(), json!(n))).collect();
    let seeds = layer_seeds(l);
    json!({
        "wall_nodes": st.wall_nodes,
        "full_layer_fraction": st.full_layer_fraction,
        "mean_layers": st.mean_layers,
        "min_layers": st.min_layers,
        "max_layers": st.max_layers,
        "stop_reasons": reasons,
        "seeds": {"count": seeds.len(), "nodes": &seeds[..seeds.len().min(MAX_REPORTED_SEEDS)]},
        "squeezed": {"nodes": st.squeezed_nodes, "min_factor": st.min_squeeze},
        "fans": fans_json(&st.fans),
    })
}

/// The fans and the layers of the ridge, ridge-end and corner vertices (part of `layers`).
fn fans_json(f: &strata_layers::fans::FanStats) -> Value {
    let layers = |(n, min, mean): (usize, u32, f64)| json!({"vertices": n, "min_layers": min, "mean_layers": mean});
    json!({
        "fan_vertices": f.fan_vertices,
        "fan_corners": f.fan_corners,
        "fan_nodes": f.fan_nodes,
        "fan_strips": f.fan_strips,
        "cells": {"tet": f.fan_tets, "corner_tet": f.fan_corner_tets, "pyramid": f.fan_pyramids, "prism": f.fan_prisms},
        "tet_min_dihedral_deg": f.fan_min_dihedral_deg,
        "tet_mean_min_dihedral_deg": f.fan_mean_min_dihedral_deg,
        "prism_min_scaled_aspect_ratio": f.fan_prism_min_rho,
        "prism_mean_scaled_aspect_ratio": f.fan_prism_mean_rho,
        "ridge": layers(f.ridge_layers),
        "ridge_end": layers(f.ridge_end_layers),
        "corner": layers(f.corner_layers),
        "retries": f.retries,
    })
}

/// The `symmetry` part of the report: which patches are symmetry planes, the half model
/// strata closed (if any), and per slip plane the layers marched in, its band and re-meshed
/// triangles.
pub fn symmetry_json(prepared: &PreparedSurface, planes: &[crate::symmetry::PlaneClosure]) -> Value {
    let s = &prepared.surface;
    let patches: Vec<&str> =
        s.patches.iter().filter(|p| p.kind == BoundaryKind::Symmetry).map(|p| p.name.as_str()).collect();
    let (quads, tris): (usize, usize) = planes.iter().fold((0, 0), |a, p| (a.0 + p.band_quads, a.1 + p.band_triangles));
    json!({
        "patches": patches,
        "half_model": prepared.half_model,
        "band_quads": quads,
        "band_triangles": tris,
        "planes": planes,
    })
}

/// The `params` part of the report for the layers; `stack` says where the first height, count
/// and growth came from (y+, a total thickness, ...).
pub fn layer_params_json(l: &LayerOutput, stack: Option<&Stack>) -> Value {
    let p = &l.params_used;
    let stack_height = crate::flow::stack_height(p.first_height, p.growth, p.num_layers);
    json!({
        "first_height": p.first_height,
        "first_height_derived": p.first_height_derived,
        "growth": p.growth,
        "layers": p.num_layers,
        "gap_fraction": p.gap_fraction,
        // JSON has no infinity: the disabled rule is written as the string "inf"
        "transition_ratio": if p.transition_ratio.is_finite() { json!(p.transition_ratio) } else { json!("inf") },
        "body_size": p.body_size,
        "stack_height": stack_height,
        "stack": stack,
    })
}

/// The `input` part of the report.
pub fn input_json(s: &SurfaceMesh) -> Value {
    let counts = s.patch_tri_counts();
    let walls = wall_mask(s);
    let wall_tris: usize = counts.iter().zip(&walls).filter(|(_, w)| **w).map(|(n, _)| n).sum();
    let patches: serde_json::Map<String, Value> = s
        .patches
        .iter()
        .zip(&counts)
        .map(|(p, n)| (p.name.clone(), json!({"kind": p.kind.as_str(), "triangles": n})))
        .collect();
    json!({"points": s.points.len(), "triangles": s.tris.len(), "wall_triangles": wall_tris, "patches": patches})
}

/// The `cells` part of the report.
pub fn cells_json(m: &VolumeMesh) -> Value {
    json!({"tet": m.tets.len(), "pyramid": m.pyramids.len(), "prism": m.prisms.len(), "hex": m.hexes.len()})
}

/// The full report of `strata mesh` (architecture.md §4); `extra_timings` adds read/write.
pub fn mesh_report(
    prepared: &PreparedSurface,
    out: &MeshOutput,
    params_in: &MeshParams,
    remesh: Option<&RemeshSummary>,
    extra_timings: &[(&str, f64)],
) -> Value {
    let mut timings = serde_json::Map::new();
    let mut total = 0.0;
    for (k, v) in extra_timings.iter().copied().chain(out.timings.iter().copied()) {
        timings.insert(k.to_string(), json!(v));
        total += v;
    }
    timings.insert("total".into(), json!(total));
    let mut params = layer_params_json(&out.layers, params_in.stack.as_ref());
    params["size_growth"] = json!(params_in.tet.size_growth);
    params["refinement_regions"] = json!(params_in.tet.regions.len());
    params["wake"] = json!(params_in.wake);
    params["patch_settings"] = json!(params_in.patch_rules);
    if let Some(r) = remesh {
        params["remesh_target_edge"] = json!(r.stats.target_edge);
    }
    let mut report = json!({
        "status": "ok",
        "input": input_json(&prepared.surface),
        "domain": prepared.domain.shells,
        "params": params,
        "cells": cells_json(&out.mesh),
        "points": out.mesh.points.len(),
        "layers": layers_json(&out.layers),
        "symmetry": symmetry_json(prepared, &out.planes),
        "quality": quality_json(&out.check.quality),
        "tet": tet_json(&out.tet),
        "timings_s": timings,
        "warnings": out.warnings,
    });
    report["layers"]["by_feature"] =
        crate::features::layers_by_feature_json(&prepared.surface, &wall_mask(&prepared.surface), &out.layers);
    if let Some(r) = remesh {
        report["remesh"] = remesh_json(r);
    }
    report
}

/// The `tet` part of the report.
pub fn tet_json(t: &TetOutput) -> Value {
    json!({
        "steiner_points_interior": t.steiner_interior,
        "steiner_points_boundary": t.steiner_boundary,
        "dihedral_min_deg": t.min_dihedral_deg,
        "dihedral_max_deg": t.max_dihedral_deg,
        "below_5_deg": t.num_below_5deg,
        "refinement_points": t.refine_points,
        "faces_present_initially": t.faces_present_initially,
        "faces_by_flips": t.faces_by_flips,
        "faces_by_cavity": t.faces_by_cavity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::box_surface;

    /// The retry step: the columns under a cap face lose exactly one layer on the next march
    /// and say why; a face past the cap, or a face whose limits are already lowered, changes
    /// nothing.
    #[test]
    fn lowered_limits_stop_the_columns_of_a_cap_face_one_layer_earlier() {
        let s = box_surface([0.0; 3], [1.0; 3], 6);
        let p = LayerParams { first_height: Some(1e-3), num_layers: 5, ..Default::default() };
        let walls = wall_mask(&s);
        let first = strata_layers::generate_layers(&s, &walls, &p).unwrap();
        assert_eq!(first.stats.full_layer_fraction, 1.0);
        let mut limits = Vec::new();
        assert!(!lower_layer_limits(&first, first.cap.tris.len(), s.points.len(), &mut limits));
        let face = 7;
        assert!(lower_layer_limits(&first, face, s.points.len(), &mut limits));
        let lowered: Vec<usize> = (0..s.points.len()).filter(|&v| limits[v] != u32::MAX).collect();
        assert_eq!(lowered.len(), 3);
        assert!(lowered.iter().all(|&v| limits[v] == 4));
        // the same face again: the same limits, nothing new
        let again = limits.clone();
        assert!(!lower_layer_limits(&first, face, s.points.len(), &mut limits));
        assert_eq!(again, limits);

        let second = strata_layers::generate_layers_with_limits(&s, &walls, &p, &limits).unwrap();
        for (n, v) in second.node_vertex.iter().enumerate() {
            if lowered.contains(&v.idx()) {
                assert_eq!(second.node_layers[n], 4, "node {n}");
                assert_eq!(second.node_stop[n], StopReason::Limited);
            } else {
                assert!(second.node_layers[n] >= 4, "criterion 4 keeps neighbours within one layer");
            }
        }
        assert_eq!(strata_mesh::quality::summarize(&second.mesh).num_inverted, 0);
        // the cap face over the lowered columns is no longer the old one
        let old: Vec<[VertexId; 3]> = first.cap.tris.clone();
        assert_ne!(old[face], second.cap.tris[face]);
        // the whole pipeline still gives a valid mesh with the limits' fields in place
        let prepared = prepare_surface("box", s.clone(), &PatchRoles::default(), OpenDomain::Farfield).unwrap();
        let mp = MeshParams { layers: p.clone(), ..Default::default() };
        let out = mesh(&prepared, &mp).unwrap();
        assert!(out.check.is_valid(), "{}", out.check.report);
    }
}
