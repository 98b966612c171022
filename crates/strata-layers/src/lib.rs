//! strata-layers: boundary-layer (prism) generation off viscous walls, after Ye, Liu, Chen,
//! Liu, Zheng, Pang, Chen, "Hybrid grid generation for viscous flow simulations in complex
//! geometries", *Advances in Aerodynamics* 2:17 (2020), §4, as read in
//! `shared/design/algorithms.md` §0–§5, with the advancing-layers idea of Löhner
//! ("Matching semi-structured and unstructured grids for Navier–Stokes calculations", AIAA
//! 1993) and the "most normal" normal of Aubry & Löhner (*Commun. Numer. Meth. Engng* 24, 2008).
//!
//! # Entry point
//!
//! [`generate_layers`]`(surface, walls, params) -> Result<`[`LayerOutput`]`, `[`LayerError`]`>`
//! marches one column per wall vertex (one direction per front node; with
//! [`LayerTuning::fans`], `K + 1` columns at a vertex on a sharp convex ridge, [`fans`]) off
//! the triangles whose patch has `walls[patch] == true`, and returns
//!
//! * [`LayerOutput::mesh`]: the layer cells (prisms, pyramids, tets) as a `VolumeMesh`; its
//!   points are all surface points first (same ids), then the new points; `bnd_tris` are all
//!   wall triangles with their patches (a wall triangle whose three columns never moved carries
//!   no cell and is also a cap face), then the band triangles, and `bnd_quads` the band quads;
//! * [`LayerOutput::cap`]: the closed surface bounding the rest of the domain for the tet
//!   fill: first the final front faces, one per wall triangle and in the order of the wall
//!   triangles in `surface.tris`, with the wall's patch, oriented away from the wall (into
//!   the remaining fluid); then the [`LayerOutput::num_fan_faces`] final fan faces (the
//!   front faces grown from the fans at sharp ridges, [`fans`]), with the patch of a wall
//!   triangle beside them; then the non-wall input triangles unchanged, except those of the
//!   slip planes the layers marched in (the re-meshed plane closes the cap, see
//!   [`LayerOutput::planes`]). Every front face, fan faces included, is made of column tops
//!   (`columns.row(n).last()`), so a cap triangle maps back to its columns by its vertices.
//!   `cap.points ==
//!   mesh.points` (unused points are allowed), so tet vertex ids are mesh point ids
//!   ([`LayerOutput::compact_cap`] gives a copy without unused points and the id map);
//! * per-node layer counts and [`StopReason`]s (node `n` grows from `node_vertex[n]`), and
//!   [`LayerStats`] (coverage, stop-reason counts, cell counts, timings);
//! * [`LayerOutput::planes`]: the slip planes ([`planes`]: planar non-wall patches along
//!   which the wall nodes next to them marched), each with its band (the layer cells' lateral
//!   faces on the plane, in `mesh.bnd_quads` / `mesh.bnd_tris` with the plane's patch) and the
//!   boundary of the plane region the layers leave, for the re-meshing of the plane.
//!
//! Parameters: [`LayerParams`] (`first_height` = `--first-height`, `growth` = `--growth`,
//! `num_layers` = `--layers`, `gap_fraction` = `--gap-fraction`, `transition_ratio`, and
//! [`LayerTuning`]); [`LayerParams::validate`] refuses absurd values with
//! [`LayerError::InvalidParameter`], [`LayerParams::resolve`] fills the defaults from the
//! surface (`h0 = 1e-3 ×` the largest wall bounding-box extent, lowered so that the last
//! layer stays below the isotropic transition on three quarters of the wall edges); what was
//! used is [`LayerOutput::params_used`].
//!
//! # Guarantees (checked by the tests on every case)
//!
//! * every cell is valid by exact `orient3d` on every sub-tetrahedron (prisms: all 12, i.e.
//!   all six 3-tet splits; pyramids: both base splits; tets);
//! * cells conform point to point; the layer region is bounded exactly by the wall triangles
//!   under moved columns and the moved cap faces; no quad is exposed (pyramids and tets close
//!   stopped columns, algorithms.md §5.1);
//! * the cap is closed, consistently oriented and free of self-intersections (exact tri-tri);
//! * neighbouring columns differ by at most one layer (criterion 4);
//! * the columns of nodes on an axis-aligned slip plane have the plane's coordinate bit for
//!   bit, and the band faces lie on the plane ([`planes`]);
//! * the output is deterministic (same input, same bits, any thread count).
//!
//! # The layer loop
//!
//! Per layer: criterion 4 and tower removal → front geometry and node classes
//! ([`classify`]) → directions: flat average, Strategies I/II/III with hill-climbing and a
//! visibility margin ([`directions`]) → bounded weighted Laplacian smoothing ([`smooth`]) →
//! gap rule on the first layer ([`gaps`]) → distances with α and the isotropic transition
//! ([`distances`]) → tentative images → local fixed point: exact element checks with node-wise
//! ρ ([`transition`], [`quality`]), in-pass tower repair, global intersection checks
//! ([`intersect`]); every pass only stops nodes, so it terminates → commit cells and front.
//!
//! # Deviations from the paper (each documented where it happens)
//!
//! * β is the signed fluid angle for the convex/concave split and the visibility angle for
//!   |cos β| in α (algorithms.md §4.2).
//! * The removal threshold 0.1 applies to ρ(p) divided by the shape of the element's bottom
//!   triangle, so poor input triangles do not stop their columns by themselves; at a node
//!   whose best direction sees its faces at a visibility sine below 0.2 (a needle apex, a
//!   knife edge) it is half that sine, so the wall's own angle
//!   does not stop the column either.
//! * Direction smoothing may tilt a direction at most 50° from a manifold normal (or keep its
//!   initial tilt when larger); unbounded Laplacian smoothing drifts to the visibility limit.
//! * The full direction smoothing runs every third layer (layers 1, 4, 7, ...); the layers
//!   between carry its change over to their fresh directions and repair it with two global
//!   iterations ([`smooth::reuse_smoothing`], `LayerTuning::direction_smoothing_period`).
//! * The isotropic transition caps a column's growth instead of stopping it: a node whose
//!   next layer would be thicker than `transition_ratio ×` its front spacing marches with
//!   that height (the cap smoothed over a few rings, [`distances`]), so it keeps its layer
//!   count. The near-wall layers, which carry the y+ of the setting, are the same either way;
//!   a stop would add nothing but a criterion-4 ramp of pyramids and tets around every such
//!   node (hundreds of columns losing layers on A319 at h0 = 0.5 mm, where 93 mm of stack
//!   meets 20 mm CAD faces; 6 % of the hemisphere-cylinder at its RANS setting, on the
//!   0.002 D edges of the aft-closure tip), while the capped layers are isotropic prisms,
//!   the cells a tet region would put there. A capped stack is never taller than the stack
//!   asked for. `LayerTuning::transition_stops` restores the stop.
//! * The gap rule only acts on an actual ray hit on a face that faces the ray.
//! * The proximity test (algorithms.md §5.6, item 3) counts a front face only when the layer
//!   brings it closer to the node by a fifth of the node's step or more
//!   ([`intersect::PROXIMITY_MIN_CLOSING`]): a face moving with the node's own sheet (a fan of
//!   needle triangles puts many a sliver's width from a node) takes no room from the tets.
//!
//! # Not yet
//!
//! Fans whose angle changes fast along a ridge (they are taken out, [`fans`] *Open ends*),
//! the multi-normal triggers other than the geometric one, fans together with slip
//! planes (with a slip plane the fans are not built), sliding along curved non-wall patches
//! (nodes on a wall edge shared with a non-planar non-wall patch stop with
//! [`StopReason::Boundary`], and criterion 4 ramps the layers up from there), non-manifold
//! walls (baffles). A surface vertex can already own several front nodes in the
//! data model ([`Front::node_base`]).
//!
//! # Modules
//! [`params`] (user parameters, defaults, validation), [`front`] (the SoA front, stop reasons),
//! [`classify`] (front geometry, flat/convex/concave/saddle), [`directions`] (Strategies I–III,
//! hill-climbing, visibility), [`smooth`] (weighted Laplacian of directions), [`distances`]
//! (α, growth, isotropic transition), [`gaps`] (ray-cast gap rule), [`transition`] (prism/pyramid/tet per face),
//! [`quality`] (exact validity, node-wise ρ), [`intersect`] (global intersection checks),
//! [`cap`] (the cap surface), [`fans`] (multi-normals at sharp convex ridges), [`planes`]
//! (slip planes: marching in them, the band).
#![deny(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]
// SoA code indexes parallel arrays by node / face number on purpose.
#![allow(clippy::needless_range_loop)]

pub mod cap;
pub mod classify;
pub mod directions;
pub mod distances;
pub mod error;
pub mod fans;
pub mod front;
pub mod gaps;
pub mod intersect;
mod march;
pub mod params;
pub mod planes;
pub mod quality;
mod repair;
pub mod smooth;
pub mod squeeze;
pub mod transition;

use std::time::Instant;

use strata_mesh::{SurfaceMesh, VolumeMesh};

pub use error::LayerError;
pub use front::{Front, NodeClass, NodeState, StopReason};
pub use march::LayerTimings;
pub use params::{LayerParams, LayerTuning, ResolvedParams};
pub use planes::{Plane, PlaneBand};

/// Summary figures of a run (for the report).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayerStats {
    /// Number of wall nodes (columns).
    pub wall_nodes: usize,
    /// Share of nodes that reached their layer target: `num_layers`, or the smaller limit
    /// imposed on their vertex (they stop with [`StopReason::Limited`] on reaching it).
    pub full_layer_fraction: f64,
    /// Mean layer count.
    pub mean_layers: f64,
    /// Smallest layer count.
    pub min_layers: u32,
    /// Largest layer count.
    pub max_layers: u32,
    /// Nodes per stop reason, in the order of [`StopReason::ALL`].
    pub stop_reason_counts: Vec<(StopReason, usize)>,
    /// Nodes whose first-layer height the gap rule lowered.
    pub gap_limited_nodes: usize,
    /// Smallest first-layer height used (after the gap rule).
    pub min_first_height: f64,
    /// Nodes squeezed before a collision stop ([`squeeze`]): their later layers are thinner
    /// than planned.
    pub squeezed_nodes: usize,
    /// Smallest squeeze factor on a node's heights (1 when none was squeezed).
    pub min_squeeze: f64,
    /// Cell counts.
    pub num_prisms: usize,
    /// Pyramids.
    pub num_pyramids: usize,
    /// Tetrahedra.
    pub num_tets: usize,
    /// Fans: nodes, cells by kind and their quality, and the layers of the ridge, ridge-end and
    /// corner vertices ([`fans::FanStats`]).
    pub fans: fans::FanStats,
    /// Stage timings.
    pub timings: LayerTimings,
}

/// Everything [`generate_layers`] produces.
#[derive(Clone, Debug)]
pub struct LayerOutput {
    /// The layer cells; points = surface points (same ids) then new points.
    pub mesh: VolumeMesh,
    /// The cap surface for the tet fill (`cap.points == mesh.points`).
    pub cap: SurfaceMesh,
    /// Surface vertex of each node (column), indexed like `node_layers`.
    pub node_vertex: Vec<strata_mesh::VertexId>,
    /// The column of each node: its surface vertex, then the point of every layer, bottom to
    /// top (`columns.row(n).len() == node_layers[n] + 1`; the last entry is the cap vertex).
    pub columns: strata_mesh::Csr<strata_mesh::VertexId>,
    /// Layers built per node.
    pub node_layers: Vec<u32>,
    /// Why each node stopped.
    pub node_stop: Vec<StopReason>,
    /// Number of fan faces in the cap, right after the wall triangles' front faces.
    pub num_fan_faces: usize,
    /// Summary figures.
    pub stats: LayerStats,
    /// The parameters used, defaults filled in.
    pub params_used: ResolvedParams,
    /// The slip planes the layers marched in (one per planar non-wall patch with a constrained
    /// node), with their bands; their patches' triangles are not in the cap.
    pub planes: Vec<PlaneBand>,
}

impl LayerOutput {
    /// The cap with only the points it uses: `(surface, map)` where `map[k]` is the id in
    /// [`LayerOutput::mesh`]`.points` of the compact surface's point `k` (ascending, so the
    /// order of the points is kept). For a tet mesher that rejects unused points.
    pub fn compact_cap(&self) -> (SurfaceMesh, Vec<strata_mesh::VertexId>) {
        let mut new_id = vec![u32::MAX; self.cap.points.len()];
        for t in &self.cap.tris {
            for v in t {
                new_id[v.idx()] = 0;
            }
        }
        let mut map = Vec::new();
        for (i, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = map.len() as u32;
                map.push(strata_mesh::VertexId::from_idx(i));
            }
        }
        let cap = SurfaceMesh {
            points: map.iter().map(|v| self.cap.points[v.idx()]).collect(),
            tris: self.cap.tris.iter().map(|t| t.map(|v| strata_mesh::VertexId(new_id[v.idx()]))).collect(),
            tri_patch: self.cap.tri_patch.clone(),
            patches: self.cap.patches.clone(),
        };
        (cap, map)
    }
}

/// The default wall mask: `true` for the patches of kind [`strata_mesh::BoundaryKind::Wall`].
pub fn wall_mask(surface: &SurfaceMesh) -> Vec<bool> {
    surface.patches.iter().map(|p| p.kind == strata_mesh::BoundaryKind::Wall).collect()
}

/// Generates the boundary layers off the triangles whose patch has `walls[patch] == true`.
///
/// Preconditions (checked, typed errors): finite coordinates, triangles referencing existing
/// points and patches, every wall edge shared by exactly two consistently oriented triangles,
/// `walls.len() == surface.patches.len()`, valid parameters ([`LayerParams::validate`]).
pub fn generate_layers(surface: &SurfaceMesh, walls: &[bool], params: &LayerParams) -> Result<LayerOutput, LayerError> {
    generate_layers_with_limits(surface, walls, params, &[])
}

/// [`generate_layers`] with a per-node layer limit: `limits[v]` caps the layer count of the
/// node on surface vertex `v` (such nodes stop with [`StopReason::Limited`]; criterion 4 then
/// applies around them as around any stopped node). An empty slice means no limit; vertices
/// past its end are not limited.
pub fn generate_layers_with_limits(
    surface: &SurfaceMesh,
    walls: &[bool],
    params: &LayerParams,
    limits: &[u32],
) -> Result<LayerOutput, LayerError> {
    let start = Instant::now();
    if walls.len() != surface.patches.len() {
        return Err(LayerError::WallMaskLength { expected: surface.patches.len(), got: walls.len() });
    }
    let rp = params.resolve(surface, walls)?;
    let mut front = build_front_in_locality_order(surface, walls, rp.first_height)?;
    if !params.vertex_growth.is_empty() {
        front.node_growth = (0..front.num_nodes())
            .map(|i| params.vertex_growth.get(front.node_base[i].idx()).copied().unwrap_or(rp.growth))
            .collect();
    }
    if !params.vertex_first_height.is_empty() {
        for i in 0..front.num_nodes() {
            if let Some(&h) = params.vertex_first_height.get(front.node_base[i].idx()) {
                front.node_h0[i] = h;
            }
        }
    }
    let mut slip = planes::SlipPlanes::build(surface, walls, &mut front);
    // walls and slip planes: the triangles the checks, the gap rays and the cap leave out
    let slip_mask = slip.patch_mask(surface.patches.len());
    let skipped: Vec<bool> = walls.iter().zip(&slip_mask).map(|(w, s)| *w || *s).collect();
    let mut mesh =
        VolumeMesh { points: surface.points.clone(), patches: surface.patches.clone(), ..Default::default() };
    for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
        if walls[p.idx()] {
            mesh.bnd_tris.push(*t);
            mesh.bnd_tri_patch.push(*p);
        }
    }
    let mut timings = LayerTimings::default();
    let new_checker = |f: &Front| intersect::IntersectionChecker::new(surface, &skipped, f, rp.tuning.proximity_factor);
    let mut checker = new_checker(&front);
    // ridge, ridge-end and corner vertices, for the report (with or without fans)
    let vertex_class = fans::vertex_classes(&front, surface.points.len(), rp.tuning.fan_ridge_angle_deg);
    // fans renumber the front after the first layer, which the slip planes' per-node state
    // does not follow: with a slip plane the fans are not built. A run whose seeds touch
    // fans marches again from the start without those fans (fans::FanRun::implicated), and
    // after fans::MAX_FAN_RETRIES such runs without any fan.
    let fans_on = rp.tuning.fans && slip.is_empty();
    let mut excluded = vec![false; if fans_on { surface.points.len() } else { 0 }];
    let initial = fans_on.then(|| (front.clone(), mesh.clone()));
    let mut retries = 0;
    timings.setup = start.elapsed().as_secs_f64();
    let (fan_run, gap_limited_nodes) = loop {
        let mut fan_run = if fans_on && retries <= fans::MAX_FAN_RETRIES {
            fans::FanRun::plan_and_split(surface, walls, &mut front, &rp.tuning, &mut excluded)
        } else {
            None
        };
        if let Some(fr) = fan_run.as_mut() {
            fr.final_run = retries == fans::MAX_FAN_RETRIES;
        }
        let gap_limited =
            march::march(&mut front, &mut mesh, &rp, &mut checker, &mut timings, limits, fan_run.as_mut(), &mut slip);
        let implicated = fan_run
            .as_ref()
            .filter(|fr| !fr.final_run)
            .map(|fr| fr.implicated(&front, rp.num_layers))
            .unwrap_or_default();
        match &initial {
            Some((front0, mesh0)) if !implicated.is_empty() => {
                for v in implicated {
                    excluded[v as usize] = true;
                }
                retries += 1;
                front = front0.clone();
                mesh = mesh0.clone();
                checker = new_checker(&front);
            }
            _ => {
                // a run with fans is kept only when its full-layer share is at least that of
                // the run without any (fans, *Fallback*)
                if let (Some(_), Some((front0, mesh0))) = (&fan_run, &initial) {
                    let (mut f2, mut m2) = (front0.clone(), mesh0.clone());
                    let mut c2 = new_checker(&f2);
                    let g2 = march::march(&mut f2, &mut m2, &rp, &mut c2, &mut timings, limits, None, &mut slip);
                    if fans::full_fraction(&f2, rp.num_layers) > fans::full_fraction(&front, rp.num_layers) {
                        (front, mesh) = (f2, m2);
                        retries = fans::MAX_FAN_RETRIES + 1;
                        break (None, g2);
                    }
                }
                break (fan_run, gap_limited);
            }
        }
    };
    let t_finish = Instant::now();
    let columns = columns_from_layers(&front.node_base, &front.node_layer, surface.points.len());
    let mut fan_stats = match &fan_run {
        Some(fr) => fr.stats(&front, &mesh.points, &columns),
        None => fans::class_layers(&front, &vertex_class),
    };
    fan_stats.retries = retries;
    let cap = cap::build_cap(surface, &skipped, &front, &mesh.points);
    let num_fan_faces = front.face_src.iter().filter(|s| !s.is_some()).count();
    let planes = slip.bands(&front);
    let node_stop: Vec<StopReason> = front
        .node_state
        .iter()
        .map(|s| match s {
            NodeState::Stopped(r) => *r,
            NodeState::Active => StopReason::MaxLayers,
        })
        .collect();
    let nn = front.num_nodes();
    let mut counts = vec![0usize; StopReason::ALL.len()];
    for r in &node_stop {
        counts[r.index()] += 1;
    }
    timings.finish = t_finish.elapsed().as_secs_f64();
    timings.total = start.elapsed().as_secs_f64();
    let stats = LayerStats {
        wall_nodes: nn,
        full_layer_fraction: (0..nn)
            .filter(|&i| front.node_layer[i] == rp.num_layers || node_stop[i] == StopReason::Limited)
            .count() as f64
            / nn.max(1) as f64,
        mean_layers: front.node_layer.iter().map(|&l| l as f64).sum::<f64>() / nn.max(1) as f64,
        min_layers: front.node_layer.iter().copied().min().unwrap_or(0),
        max_layers: front.node_layer.iter().copied().max().unwrap_or(0),
        stop_reason_counts: StopReason::ALL.iter().copied().zip(counts).collect(),
        gap_limited_nodes,
        min_first_height: front.node_h0.iter().copied().fold(f64::INFINITY, f64::min),
        squeezed_nodes: front.node_squeeze.iter().filter(|&&s| s < 1.0).count(),
        min_squeeze: front.node_squeeze.iter().copied().fold(1.0, f64::min),
        num_prisms: mesh.prisms.len(),
        num_pyramids: mesh.pyramids.len(),
        num_tets: mesh.tets.len(),
        fans: fan_stats,
        timings,
    };
    Ok(LayerOutput {
        mesh,
        cap,
        columns,
        node_vertex: front.node_base.clone(),
        node_layers: front.node_layer.clone(),
        node_stop,
        num_fan_faces,
        stats,
        params_used: rp,
        planes,
    })
}

/// [`Front::build`] with the nodes and faces numbered along a Morton curve: the wall
/// triangles are given to it sorted by the Morton code (10 bits per axis, in the bounding box
/// of the points) of their centroids, ties by index, so that a face's corners and a node's
/// neighbours and faces sit close together in memory whatever the order of the input (an STL
/// file's triangles are often scattered: on ONERA M6 fine the median index distance of the
/// two ends of an edge is 1,798 nodes in input order and 4 in this one). `face_src` names the
/// input triangles. Errors are those of [`Front::build`] on the input order, so they name the
/// input's elements.
fn build_front_in_locality_order(surface: &SurfaceMesh, walls: &[bool], h0: f64) -> Result<Front, LayerError> {
    let np = surface.points.len();
    let well_formed = surface.tri_patch.len() == surface.tris.len()
        && surface
            .tris
            .iter()
            .zip(&surface.tri_patch)
            .all(|(t, p)| t.iter().all(|v| v.idx() < np) && p.idx() < walls.len())
        && surface.points.iter().flatten().all(|c| c.is_finite());
    if !well_formed {
        return Front::build(surface, walls, h0);
    }
    let bb = strata_spatial::Aabb::from_points(&surface.points);
    let code = |t: &[strata_mesh::VertexId; 3]| -> u64 {
        let p = |k: usize| surface.points[t[k].idx()];
        intersect::centroid_morton(&bb, p(0), p(1), p(2))
    };
    // wall triangles by (code, index), then the others in input order
    let mut keyed: Vec<(bool, u64, u32)> = surface
        .tris
        .iter()
        .zip(&surface.tri_patch)
        .enumerate()
        .map(|(i, (t, p))| if walls[p.idx()] { (false, code(t), i as u32) } else { (true, 0, i as u32) })
        .collect();
    keyed.sort_unstable();
    let order: Vec<u32> = keyed.into_iter().map(|(_, _, i)| i).collect();
    let sorted = SurfaceMesh {
        points: surface.points.clone(),
        tris: order.iter().map(|&i| surface.tris[i as usize]).collect(),
        tri_patch: order.iter().map(|&i| surface.tri_patch[i as usize]).collect(),
        patches: surface.patches.clone(),
    };
    match Front::build(&sorted, walls, h0) {
        Ok(mut front) => {
            for s in &mut front.face_src {
                *s = strata_mesh::FaceId(order[s.idx()]);
            }
            Ok(front)
        }
        // the same input in its own order: the error names its triangles
        Err(e) => Err(Front::build(surface, walls, h0).err().unwrap_or(e)),
    }
}

/// The columns from the layer counts: node `n` moved in layers `1..=node_layer[n]` (nodes only
/// stop), and each layer appended the points of the nodes that moved in it, in node order,
/// after the points of the layers before (the first of layer 1 at `first_point`). So the
/// column of `n` is its base vertex, then its point of every layer `k` (the rank of `n` among
/// the nodes of layer `k`, after the points of layers `1..k`): the counting sort by node of the
/// `(node, vertex)` pairs in creation order, without recording them.
pub(crate) fn columns_from_layers(
    node_base: &[strata_mesh::VertexId],
    node_layer: &[u32],
    first_point: usize,
) -> strata_mesh::Csr<strata_mesh::VertexId> {
    let nn = node_base.len();
    let mut offsets = vec![0u32; nn + 1];
    for n in 0..nn {
        offsets[n + 1] = offsets[n] + 1 + node_layer[n];
    }
    let mut data = vec![strata_mesh::VertexId(0); offsets[nn] as usize];
    for n in 0..nn {
        data[offsets[n] as usize] = node_base[n];
    }
    // the nodes of layer k, in node order (shrinking from layer to layer)
    let mut nodes: Vec<u32> = (0..nn as u32).filter(|&n| node_layer[n as usize] >= 1).collect();
    let mut next = first_point as u32;
    let mut k = 1;
    while !nodes.is_empty() {
        for &n in &nodes {
            data[offsets[n as usize] as usize + k as usize] = strata_mesh::VertexId(next);
            next += 1;
        }
        nodes.retain(|&n| node_layer[n as usize] > k);
        k += 1;
    }
    strata_mesh::Csr { offsets, data }
}

#[cfg(test)]
mod columns_tests {
    use super::*;

    /// The columns rebuilt from the layer counts are the counting sort by node of the
    /// `(node, vertex)` pairs a march creates (base vertices first, then each layer's points
    /// in node order), for random monotone layer counts.
    #[test]
    fn columns_are_the_counting_sort_of_the_march_pairs() {
        let mut rnd = crate::test_rng::xorshift(0x1234_5678_9abc_def1);
        for nn in [1, 2, 7, 100] {
            let layers: Vec<u32> = (0..nn).map(|_| (rnd() * 6.0) as u32).collect();
            let base: Vec<strata_mesh::VertexId> = (0..nn).map(|n| strata_mesh::VertexId(3 * n as u32 + 1)).collect();
            let first = 3 * nn + 5;
            let mut pairs: Vec<(usize, strata_mesh::VertexId)> = base.iter().copied().enumerate().collect();
            let mut next = first as u32;
            for k in 1..=6 {
                for n in 0..nn {
                    if layers[n] >= k {
                        pairs.push((n, strata_mesh::VertexId(next)));
                        next += 1;
                    }
                }
            }
            let want = strata_mesh::Csr::from_pairs(nn, pairs.iter().copied());
            assert_eq!(columns_from_layers(&base, &layers, first), want);
        }
    }

    /// On a march with stops (per-vertex limits): every column ends at its node's top (the cap vertex), its
    /// points follow its layers upwards from the base, and every new point is in exactly one
    /// column.
    #[test]
    fn columns_of_a_march_end_at_the_tops() {
        let s = strata_mesh::shapes::l_block();
        let p = LayerParams { first_height: Some(0.02), num_layers: 8, ..Default::default() };
        // per-vertex limits make columns of many heights
        let limits: Vec<u32> = (0..s.points.len() as u32).map(|v| 2 + v % 7).collect();
        let out = generate_layers_with_limits(&s, &[true; 1].repeat(s.patches.len()), &p, &limits).unwrap();
        let np = s.points.len();
        let mut seen = vec![0u32; out.mesh.points.len()];
        let mut short = 0;
        for n in 0..out.node_vertex.len() {
            let col = out.columns.row(n);
            assert_eq!(col.len() as u32, out.node_layers[n] + 1);
            assert_eq!(col[0], out.node_vertex[n]);
            short += (out.node_layers[n] < 8) as usize;
            for w in col.windows(2) {
                assert!(w[1].idx() >= np && w[0] < w[1], "node {n}: {col:?}");
            }
            for v in &col[1..] {
                seen[v.idx()] += 1;
            }
        }
        assert!(seen[np..].iter().all(|&c| c == 1));
        assert!(short > 0);
        // the cap is made of the column tops
        let top: std::collections::HashSet<u32> =
            (0..out.node_vertex.len()).map(|n| out.columns.row(n).last().unwrap().0).collect();
        assert!(out.cap.tris.iter().take(s.tris.len()).flatten().all(|v| top.contains(&v.0)));
    }
}

/// Test helper: uniform numbers in [0, 1) from the xorshift64 generator with non-zero state `x`.
#[cfg(test)]
pub(crate) mod test_rng {
    pub(crate) fn xorshift(mut x: u64) -> impl FnMut() -> f64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::icosphere;

    /// The front is numbered along a Morton curve, whatever the input order; the outputs keep
    /// their contracts: the cap's first faces are the final front faces in the order of the
    /// wall triangles, each made of the tops of its corners' columns, and `face_src` names the
    /// input triangles.
    #[test]
    fn locality_order_keeps_the_cap_in_wall_triangle_order() {
        let mut s = icosphere(3);
        // scatter the triangles (a fixed permutation), keeping each triangle's corner order
        let mut rng = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        for i in (1..s.tris.len()).rev() {
            let j = (rng() * (i + 1) as f64) as usize;
            s.tris.swap(i, j);
            s.tri_patch.swap(i, j);
        }
        let front = build_front_in_locality_order(&s, &[true], 1e-3).unwrap();
        // the front's order is not the input's, and face_src maps it back exactly
        assert!(front.face_src.iter().enumerate().any(|(f, src)| src.idx() != f));
        for (f, src) in front.face_src.iter().enumerate() {
            let t = s.tris[src.idx()];
            assert_eq!(front.faces[f].map(|n| front.node_base[n.idx()]), t, "face {f}");
        }
        let p = LayerParams { first_height: Some(1e-3), num_layers: 3, ..Default::default() };
        let out = generate_layers(&s, &[true], &p).unwrap();
        assert!(out.stats.num_prisms > 0);
        let mut top = vec![strata_mesh::VertexId(u32::MAX); s.points.len()];
        for (n, v) in out.node_vertex.iter().enumerate() {
            top[v.idx()] = *out.columns.row(n).last().unwrap();
        }
        assert_eq!(out.cap.tris.len(), s.tris.len());
        for (k, t) in s.tris.iter().enumerate() {
            assert_eq!(out.cap.tris[k], t.map(|v| top[v.idx()]), "cap face {k}");
            assert_ne!(out.cap.tris[k], *t, "cap face {k} did not move");
        }
    }
}
