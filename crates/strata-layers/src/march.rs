//! The layer loop (Ye et al. 2020 §4.4–§4.5; algorithms.md §5.5 "layer loop").
//!
//! ```text
//! for m in 1..=n_l:
//!     criterion 4 (a neighbour stopped before the previous layer ⇒ stop)
//!     front geometry, classification, directions (+ visibility), smoothing, distances
//!     tentative images x' = x + h·d of the active nodes
//!     repeat:                                   // local fixed point; only ever stops nodes
//!         check every element of a face touching a changed node (exact validity, ρ)
//!         global intersection / sweep / proximity checks of the new front
//!         stop the offending nodes; rebuild their faces (prism → pyramid → tet)
//!     commit: new points, cells, front update
//! ```
//! The rebuild loop terminates because every pass stops at least one node or ends.

use std::time::Instant;

use strata_mesh::geom::{add, scale};
use strata_mesh::{VertexId, VolumeMesh};

use rayon::prelude::*;

use crate::classify::{classify_with_flat, FrontGeometry};
use crate::directions::{marching_direction_with, min_dot, warm_start_keeps, DirectionLimits};
use crate::distances::{compute_steps_with, StepScratch};
use crate::fans::FanRun;
use crate::front::{Front, NodeClass, NodeState, StopReason};
use crate::gaps::apply_gap_rule;
use crate::intersect::IntersectionChecker;
use crate::params::ResolvedParams;
use crate::planes::SlipPlanes;
use crate::repair::RepairMarks;
use crate::smooth::{reuse_smoothing, smooth_directions_prepared, SmoothScratch};
use crate::squeeze::SqueezeMarks;
use crate::transition::{
    check_face_for_stop, corner_relative_rhos, element, element_kind, lateral, prism_certified_from_laterals, Element,
    Lateral, NOT_MOVING,
};

/// A growing node with at most this many growing neighbours is a tower and stops.
pub const TOWER_NEIGHBOURS: usize = 1;

/// Outcome of the per-node class and direction computation of one layer.
enum NodeDirection {
    Degenerate,
    Invisible(crate::front::NodeClass),
    /// Class, direction and its `min_dot` with the node's face normals.
    Dir(crate::front::NodeClass, [f64; 3], f64),
}

/// Wall-clock time spent in each stage (seconds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayerTimings {
    /// Geometry, classification, directions and smoothing.
    pub directions: f64,
    /// Gap detection (ray casting).
    pub gaps: f64,
    /// Distances.
    pub distances: f64,
    /// Element checks and local rebuilds.
    pub elements: f64,
    /// Global intersection checks.
    pub intersections: f64,
    /// Before the layer loop: parameters, front, output mesh and intersection checker.
    pub setup: f64,
    /// Per layer: the commit of points and cells and the checker's update to the new front.
    pub commit: f64,
    /// After the layer loop: columns, cap surface, statistics.
    pub finish: f64,
    /// Total of [`crate::generate_layers`].
    pub total: f64,
}

/// Criterion 4 (Ye et al. 2020 §4.5 (4); algorithms.md §5.5), applied at the start of a layer:
/// an active node stops when a neighbour has completed fewer layers than it has. Every active
/// node has completed the same number of layers, so this stops exactly the nodes next to a
/// column that stopped in an earlier layer, i.e. one that would be two layers behind after
/// this one. A neighbour that stopped but is only one layer behind after this layer (it
/// stopped during the previous layer's build, or right now) does not stop the node yet.
/// Returns the number of nodes stopped.
pub(crate) fn criterion_four(front: &mut Front) -> usize {
    let nn = front.num_nodes();
    let mut stop = Vec::new();
    for i in 0..nn {
        if front.is_active(i) && front.node_nbrs.row(i).iter().any(|j| front.node_layer[j.idx()] < front.node_layer[i])
        {
            stop.push(i);
        }
    }
    for &i in &stop {
        front.stop(i, StopReason::LayerJump);
    }
    stop.len()
}

/// Runs the layer loop on `front`, appending points and cells to `mesh`.
/// Returns the number of nodes whose first height the gap rule lowered. Each layer appends
/// the points of the nodes that move in it, in node order (a node moves in layers
/// `1..=node_layer[n]`: nodes only stop), which is what [`crate::columns_from_layers`] relies on.
// the layer loop's state is its arguments: the front, the output, the parameters, the checker,
// the timings and the three optional constraints (limits, fans, slip planes)
#[allow(clippy::too_many_arguments)]
pub(crate) fn march(
    front: &mut Front,
    mesh: &mut VolumeMesh,
    p: &ResolvedParams,
    checker: &mut IntersectionChecker,
    timings: &mut LayerTimings,
    limits: &[u32],
    mut fans: Option<&mut FanRun>,
    planes: &mut SlipPlanes,
) -> usize {
    let mut gap_limited = 0;
    let mut nn = front.num_nodes();
    let mut nf = front.num_faces();
    let t = &p.tuning;
    let mut geo = FrontGeometry::default();
    let mut img = vec![[0.0; 3]; nn];
    let mut moving = vec![false; nn];
    // per node: its lateral edge `img − pos` (`NOT_MOVING` where it does not move)
    let mut lat: Vec<Lateral> = vec![NOT_MOVING; nn];
    let mut dirty_face = vec![false; nf];
    // work arrays kept across the layers
    let mut smooth_scratch = SmoothScratch::default();
    let mut step_scratch = StepScratch::default();
    let mut active_now: Vec<bool> = Vec::with_capacity(nn);
    let mut outcome: Vec<NodeDirection> = Vec::with_capacity(nn);
    // the active nodes of a layer that take the general direction path
    let mut general: Vec<u32> = Vec::with_capacity(nn);
    // per active node: `min_dot` of its direction with its face normals (for the smoothing)
    let mut dir_min_dot = vec![0.0; nn];
    let mut new_top: Vec<VertexId> = Vec::with_capacity(nn);
    let mut stops: Vec<(usize, StopReason)> = Vec::new();
    // per node: whether its direction repair was tried in this layer (crate::repair)
    let mut repairs = RepairMarks::new(nn);
    // per node: its squeezes in this layer (crate::squeeze)
    let mut squeezes = SqueezeMarks::new(nn);
    // nodes on slip planes march in them (planes): their directions are not repaired
    let mut in_plane = vec![false; nn];
    for n in planes.nodes() {
        in_plane[n.idx()] = true;
    }
    // the output's reservation made (see `commit_cells`)
    let mut reserved = false;
    // the fans change the front's nodes and faces after the first layer
    let mut topology_changed = false;
    // the intersection skin looks ahead as far as the fastest-growing stack goes
    let max_growth = front.node_growth.iter().copied().fold(p.growth, f64::max);
    for m in 1..=p.num_layers {
        p.progress.report("layers", u64::from(m - 1), u64::from(p.num_layers));
        let t0 = Instant::now();
        if topology_changed {
            (nn, nf) = (front.num_nodes(), front.num_faces());
            img.resize(nn, [0.0; 3]);
            moving.resize(nn, false);
            lat.resize(nn, NOT_MOVING);
            dir_min_dot.resize(nn, 0.0);
            dirty_face.resize(nf, false);
            repairs.resize(nn);
            squeezes.resize(nn);
            in_plane.resize(nn, false);
        }
        // first layer: the fans' interior columns are placed, not directed (crate::fans)
        let (fan1, fans_later) = if m == 1 { (fans.as_deref_mut(), None) } else { (None, fans.as_deref()) };
        // caller's per-node limits (indexed by surface vertex): a node at its limit stops
        if !limits.is_empty() {
            for i in 0..nn {
                let v = front.node_base[i].idx();
                if front.is_active(i) && limits.get(v).is_some_and(|&l| l < m) {
                    front.stop(i, StopReason::Limited);
                }
            }
        }
        criterion_four(front);
        if let Some(fr) = &fan1 {
            fr.park(front);
        }
        // Non-manifold front repair, "towers" (algorithms.md §5.7): a column still growing
        // with at most `TOWER_NEIGHBOURS` growing neighbours would leave a spike of one or two
        // faces standing out of the front.
        active_now.clear();
        active_now.extend((0..nn).map(|i| front.is_active(i)));
        for i in 0..nn {
            if active_now[i]
                && front.node_nbrs.row(i).iter().filter(|j| active_now[j.idx()]).count() <= TOWER_NEIGHBOURS
            {
                front.stop(i, StopReason::NonManifold);
            }
        }
        if !(0..nn).any(|i| front.is_active(i)) {
            break;
        }
        FrontGeometry::compute_for_layer(front, &mut geo, t.flat_angle_deg);
        if let Some(fr) = fan1.as_deref().or(fans_later) {
            fr.fan_spacing(&mut geo.spacing);
        }
        planes.node_spacing(front, &mut geo);
        // Class and direction per node: a pure function of the front and its geometry.
        // A node whose direction is its mean normal, found by the geometry pass, takes it in a
        // plain loop: a flat node with that mean visible (the usual case), and a node that is
        // not flat but classified flat by its angles, with no degenerate face and the mean
        // visible and within the early-exit angle (what `marching_direction` gives it). The
        // warm start needs the normals, so then every node takes the general path. The general
        // path runs on its nodes (in node order) in parallel, given the geometry pass's mean;
        // all results are applied per node (same bits for any thread count).
        let lim = DirectionLimits::new(t);
        let sin_margin = lim.sin_margin;
        let warm = m > 1 && t.warm_start_deg > 0.0;
        let mean_ready = |i: usize| {
            let md = geo.flat_min_dot[i];
            !warm
                && md >= sin_margin
                && (geo.flat[i]
                    || (!geo.degenerate[i]
                        && classify_with_flat(false, geo.beta[i], geo.phi_min[i], geo.phi_max[i], t)
                            == NodeClass::Flat
                        && lim.exits_early(md)))
        };
        general.clear();
        for i in 0..nn {
            if !front.is_active(i) {
                continue;
            }
            if mean_ready(i) {
                front.node_class[i] = NodeClass::Flat;
                front.node_dir[i] = geo.flat_dir[i];
                dir_min_dot[i] = geo.flat_min_dot[i];
            } else {
                general.push(i as u32);
            }
        }
        {
            let (fr, geo) = (&*front, &geo);
            general
                .par_iter()
                .with_min_len(128)
                .map_init(
                    || Vec::with_capacity(16),
                    |normals: &mut Vec<[f64; 3]>, &i| {
                        let i = i as usize;
                        if geo.degenerate[i] {
                            return NodeDirection::Degenerate;
                        }
                        normals.clear();
                        normals.extend(fr.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]));
                        let flat = geo.flat[i];
                        let class = classify_with_flat(flat, geo.beta[i], geo.phi_min[i], geo.phi_max[i], t);
                        let mean = Some((geo.flat_dir[i], geo.flat_min_dot[i]));
                        match marching_direction_with(normals, class, flat, &lim, mean) {
                            Some((d, _, md)) => {
                                // Warm start: keep last layer's smoothed direction while it stays
                                // visible and not much worse than the fresh one, so that the
                                // smoothing accumulates over the layers.
                                let prev = fr.node_dir[i];
                                let a = if warm { min_dot(prev, normals) } else { 0.0 };
                                let keep = warm && a >= sin_margin && warm_start_keeps(a, md, t.warm_start_deg);
                                if keep {
                                    NodeDirection::Dir(class, prev, a)
                                } else {
                                    NodeDirection::Dir(class, d, md)
                                }
                            }
                            None => NodeDirection::Invisible(class),
                        }
                    },
                )
                .collect_into_vec(&mut outcome);
        }
        for (&i, o) in general.iter().zip(outcome.drain(..)) {
            let i = i as usize;
            match o {
                NodeDirection::Degenerate => front.stop(i, StopReason::DegenerateFace),
                NodeDirection::Invisible(c) => {
                    front.node_class[i] = c;
                    front.stop(i, StopReason::NoVisibleDirection);
                }
                NodeDirection::Dir(c, d, a) => {
                    front.node_class[i] = c;
                    front.node_dir[i] = d;
                    dir_min_dot[i] = a;
                }
            }
        }
        // nodes on slip planes march in them (algorithms.md §6.1)
        planes.constrain_directions(front, &geo, &mut dir_min_dot, sin_margin);
        if (m - 1) % t.direction_smoothing_period.max(1) == 0 || std::mem::take(&mut topology_changed) {
            smooth_directions_prepared(front, &geo, t, &mut smooth_scratch, &dir_min_dot);
        } else {
            reuse_smoothing(front, &geo, t, &mut smooth_scratch, &dir_min_dot);
        }
        planes.reproject(front, &geo, sin_margin);
        let mut t1 = Instant::now();
        timings.directions += (t1 - t0).as_secs_f64();
        if m == 1 && p.gap_fraction > 0.0 {
            let (points, tris) = checker.committed_mesh();
            gap_limited = apply_gap_rule(front, &geo, points, tris, p);
            let tg = Instant::now();
            timings.gaps += (tg - t1).as_secs_f64();
            t1 = tg;
        }
        compute_steps_with(front, &geo, m, p, &mut step_scratch);
        if let Some(fr) = &fan1 {
            fr.place_interior(front, &mut dir_min_dot);
        }
        let t2 = Instant::now();
        timings.distances += (t2 - t1).as_secs_f64();
        for i in 0..nn {
            moving[i] = front.is_active(i);
            img[i] = if moving[i] {
                add(front.node_pos[i], scale(front.node_dir[i], front.node_step[i]))
            } else {
                front.node_pos[i]
            };
        }
        planes.snap_images(front, &mut img, &moving);
        for i in 0..nn {
            lat[i] = if moving[i] { lateral(front.node_pos[i], img[i]) } else { NOT_MOVING };
        }
        // Local fixed point: check elements, stop nodes, rebuild.
        for f in 0..nf {
            dirty_face[f] = front.faces[f].iter().any(|n| moving[n.idx()]);
        }
        repairs.new_layer();
        squeezes.new_layer();
        let mut passes = 0;
        checker.set_layers_left(p.num_layers - m, max_growth);
        loop {
            let te = Instant::now();
            stops.clear();
            check_dirty_faces(
                front,
                &geo,
                &img,
                &lat,
                &moving,
                &mut dirty_face,
                t.quality_stop,
                &dir_min_dot,
                fans_later,
                &mut stops,
            );
            if let Some(fr) = &fan1 {
                fr.check_cells(front, &img, &moving, &mut stops);
            }
            if stops.is_empty() {
                // Towers created by this layer's stops (a moving node whose moving neighbours
                // all stopped in the rebuild passes) would leave a spike in the cap.
                for i in 0..nn {
                    if moving[i]
                        && !fan1.as_ref().is_some_and(|fr| fr.is_interior(i))
                        && front.node_nbrs.row(i).iter().filter(|j| moving[j.idx()]).count() <= TOWER_NEIGHBOURS
                    {
                        stops.push((i, StopReason::NonManifold));
                    }
                }
            }
            let ti = Instant::now();
            timings.elements += (ti - te).as_secs_f64();
            if stops.is_empty() {
                match &fan1 {
                    Some(fr) => fr.check_intersections(checker, &img, &moving, &mut stops),
                    None => checker.check_layer(front, &img, &moving, &mut stops),
                }
                if stops.is_empty() && !planes.is_empty() {
                    planes.check_band(&mesh.points, front, &img, &moving, &mut stops);
                }
                timings.intersections += ti.elapsed().as_secs_f64();
            }
            passes += 1;
            if stops.is_empty() {
                break;
            }
            stops.sort_unstable();
            // Before an element stop, the node looks for a direction whose cells all pass
            // (crate::repair).
            if fan1.is_none() {
                repairs.repair_before_stops(
                    front,
                    &geo,
                    &mut img,
                    &mut lat,
                    &moving,
                    &mut dirty_face,
                    &mut stops,
                    t.quality_stop,
                    &dir_min_dot,
                    sin_margin,
                    &in_plane,
                );
                // before a collision stop, the node takes a shorter step (crate::squeeze)
                if t.squeeze {
                    squeezes.squeeze_before_stops(
                        front,
                        &mut img,
                        &mut lat,
                        &moving,
                        &mut dirty_face,
                        &mut stops,
                        &in_plane,
                    );
                }
            }
            for &(i, r) in &stops {
                if moving[i] {
                    moving[i] = false;
                    img[i] = front.node_pos[i];
                    lat[i] = NOT_MOVING;
                    front.stop(i, r);
                    for &f in front.node_faces.row(i) {
                        dirty_face[f as usize] = true;
                    }
                }
            }
            if passes >= t.max_rebuild_passes {
                // Budget exhausted: stop every node still touching a dirty face (always valid:
                // a face with no moving node builds nothing).
                for f in 0..nf {
                    if dirty_face[f] {
                        for n in front.faces[f] {
                            let i = n.idx();
                            if moving[i] {
                                moving[i] = false;
                                img[i] = front.node_pos[i];
                                lat[i] = NOT_MOVING;
                                front.stop(i, StopReason::Quality);
                            }
                        }
                    }
                }
                // faces next to these may now be invalid; re-run the element checks only
                for f in 0..nf {
                    dirty_face[f] = front.faces[f].iter().any(|n| moving[n.idx()]);
                }
            }
            if let Some(fr) = &fan1 {
                fr.sync_stops(front, &mut moving, &mut img, &mut lat, &mut dirty_face);
            }
        }
        // Commit.
        let tc = Instant::now();
        planes.before_commit(front);
        let owned = match (&fan1, fans_later) {
            (Some(fr), _) => Some(fr.owned_faces(front, &moving)),
            (None, Some(fr)) => fr.split_faces(front, &moving),
            (None, None) => None,
        };
        let old_top = (fan1.is_none() && owned.is_some()).then(|| front.node_top.clone());
        let layers_left = (p.num_layers - m + 1) as usize;
        commit_cells(front, mesh, &moving, &img, &mut new_top, layers_left, &mut reserved, owned.as_deref());
        if let (Some(fr), Some(old), Some(own)) = (fans_later, &old_top, &owned) {
            fr.commit_split_cells(front, mesh, &moving, old, own);
        }
        planes.commit_band(front, mesh, &moving);
        checker.commit_layer(front);
        if let Some(fr) = fan1 {
            fr.commit_cells(front, mesh, &moving, owned.as_deref().unwrap_or(&[]));
            fr.finish_first_layer(front, &moving, checker);
            topology_changed = true;
        }
        timings.commit += tc.elapsed().as_secs_f64();
        // a run whose seeds touch fans is made again without them (crate::fans, *Fallback*):
        // the rest of this one would be thrown away
        if fans.as_deref().is_some_and(|fr| fr.seeded(front, p.num_layers)) {
            break;
        }
    }
    for i in 0..front.num_nodes() {
        if front.node_state[i] == NodeState::Active {
            front.node_state[i] = NodeState::Stopped(StopReason::MaxLayers);
        }
    }
    gap_limited
}

/// The element checks of one rebuild pass: every dirty face is checked (and cleaned); a face
/// whose element would be inverted stops its worst node, one with a corner below the removal
/// threshold ([`quality_threshold`] of its node's `visibility`, the `min_dot` of its direction
/// before smoothing) the worst such corner's node (pushed to `stops`). `lat[i]` is node `i`'s [`Lateral`] (`img[i] − pos`, or `NOT_MOVING`):
/// a face whose prism [`prism_certified_from_laterals`] certifies stops nothing (what
/// [`check_face_for_stop`] would say); every other face takes [`check_face_for_stop`]. From the
/// second layer on, an element at a single column closing a fan is judged by the cells it is
/// split into ([`FanRun::split_valid`]).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn check_dirty_faces(
    front: &Front,
    geo: &FrontGeometry,
    img: &[[f64; 3]],
    lat: &[Lateral],
    moving: &[bool],
    dirty_face: &mut [bool],
    quality_stop: f64,
    visibility: &[f64],
    fans: Option<&FanRun>,
    stops: &mut Vec<(usize, StopReason)>,
) {
    let nf = front.num_faces();
    for f in 0..nf {
        if !dirty_face[f] {
            continue;
        }
        dirty_face[f] = false;
        let fc = front.faces[f];
        let top = [img[fc[0].idx()], img[fc[1].idx()], img[fc[2].idx()]];
        let lats = [lat[fc[0].idx()], lat[fc[1].idx()], lat[fc[2].idx()]];
        // the usual case: a prism certified from the per-node lateral edges
        if prism_certified_from_laterals(
            &top,
            &lats,
            geo.face_l2[f],
            geo.face_shape[f],
            geo.face_normal[f],
            quality_stop,
        ) {
            continue;
        }
        let mv = [moving[fc[0].idx()], moving[fc[1].idx()], moving[fc[2].idx()]];
        let bot = [front.node_pos[fc[0].idx()], front.node_pos[fc[1].idx()], front.node_pos[fc[2].idx()]];
        // the bottom face is the committed front: its shape and normal are the layer's
        // (`None` also for a face certified to stop nothing)
        let Some(mut c) = check_face_for_stop(bot, top, mv, geo.face_shape[f], geo.face_normal[f], quality_stop) else {
            continue;
        };
        // an element split at a single column closing a fan is valid by its split cells
        // (crate::fans, *Ridge ends*)
        if !c.valid && fans.is_some_and(|fr| fr.split_valid(&fc, bot, top, moving)) {
            c.valid = true;
        }
        if !c.valid || c.worst_rho < 0.0 {
            stops.push((fc[c.worst].idx(), StopReason::Inverted));
        } else if c.worst_rel_rho < quality_stop {
            let vis = [visibility[fc[0].idx()], visibility[fc[1].idx()], visibility[fc[2].idx()]];
            let rel = corner_relative_rhos(bot, top, mv, geo.face_shape[f], geo.face_normal[f]);
            if let Some(k) = quality_stop_corner(rel, vis, quality_stop) {
                stops.push((fc[k].idx(), StopReason::Quality));
            }
        }
    }
}

/// Share of a node's visibility sine (the `min_dot` of its direction before smoothing) that
/// its corners' relative ρ must reach when that is below `quality_stop`.
pub const QUALITY_VISIBILITY_SHARE: f64 = 0.5;

/// The removal threshold of a corner (algorithms.md §5.4) whose node's direction, before
/// smoothing, has visibility sine `visibility`: `quality_stop`, or
/// [`QUALITY_VISIBILITY_SHARE`]` × visibility` when that is smaller. At the bottom face the
/// relative ρ of a lateral edge along the node's direction is its cosine with that face's
/// normal, at least the visibility sine; at a node whose wall admits no less oblique direction
/// (a needle apex, a knife edge: the visibility sine is the sine of the wall's half angle
/// there) a fixed threshold would stop the column on the shape of the wall alone, whatever
/// the layer adds. The threshold keeps judging what the layer adds: a lateral edge tilted
/// away from the node's direction, a top face that degrades.
#[inline]
pub fn quality_threshold(quality_stop: f64, visibility: f64) -> f64 {
    quality_stop.min(QUALITY_VISIBILITY_SHARE * visibility.max(0.0))
}

/// The corner of a face to stop for quality: among the moving corners whose relative ρ
/// (`rel`, `+∞` where a corner does not move) is below [`quality_threshold`] of its node's
/// visibility `vis`, the one with the smallest relative ρ (the first on ties); `None` when no
/// corner is below. Where every threshold is `quality_stop` this is the worst corner of
/// [`check_face_for_stop`] whenever that one is below `quality_stop`.
fn quality_stop_corner(rel: [f64; 3], vis: [f64; 3], quality_stop: f64) -> Option<usize> {
    let mut worst: Option<usize> = None;
    for k in 0..3 {
        if rel[k] < quality_threshold(quality_stop, vis[k]) && worst.is_none_or(|w| rel[k] < rel[w]) {
            worst = Some(k);
        }
    }
    worst
}

/// The commit of one layer's cells: a new point per moving node (appended to the mesh, in
/// node order), the element of every face, and the front moved to the new points.
/// `layers_left` counts this layer and the ones after it; `reserved` tells whether the output
/// has been reserved for the rest of the march. The faces of `skip` (fan ends in the first
/// layer, [`FanRun::owned_faces`]; faces at a closing column later, [`FanRun::split_faces`])
/// build no cell here.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn commit_cells(
    front: &mut Front,
    mesh: &mut VolumeMesh,
    moving: &[bool],
    img: &[[f64; 3]],
    new_top: &mut Vec<VertexId>,
    layers_left: usize,
    reserved: &mut bool,
    skip: Option<&[bool]>,
) {
    let (nn, nf) = (front.num_nodes(), front.num_faces());
    new_top.clear();
    new_top.extend_from_slice(&front.node_top);
    // The moving nodes and the prisms only become fewer from layer to layer (nodes only
    // stop), so this layer's counts times the layers left bound what the rest of the march
    // appends: reserved once (in the first layer that builds), instead of growing by
    // doubling (copies, and pages touched twice).
    // Later layers' reservations would be no-ops (their counts are at most this layer's), so
    // the counts are made only until the first layer that builds.
    if !*reserved {
        let new_points = moving.iter().filter(|&&b| b).count();
        let new_prisms =
            front.faces.iter().filter(|fc| moving[fc[0].idx()] && moving[fc[1].idx()] && moving[fc[2].idx()]).count();
        mesh.points.reserve(new_points * layers_left);
        mesh.prisms.reserve(new_prisms * layers_left);
        *reserved = new_points > 0;
    }
    for i in 0..nn {
        if moving[i] {
            new_top[i] = VertexId::from_idx(mesh.points.len());
            mesh.points.push(img[i]);
        }
    }
    for f in 0..nf {
        if skip.is_some_and(|s| s[f]) {
            continue;
        }
        let fc = front.faces[f];
        let (a, b, c) = (fc[0].idx(), fc[1].idx(), fc[2].idx());
        let mv = [moving[a], moving[b], moving[c]];
        if mv[0] & mv[1] & mv[2] {
            // the usual case: `element(FaceElement::Prism, ..)`
            mesh.prisms.push([
                front.node_top[a],
                front.node_top[b],
                front.node_top[c],
                new_top[a],
                new_top[b],
                new_top[c],
            ]);
            continue;
        }
        let bot = [front.node_top[a], front.node_top[b], front.node_top[c]];
        let top = [new_top[a], new_top[b], new_top[c]];
        match element(element_kind(mv), bot, top) {
            Some(Element::Prism(c)) => mesh.prisms.push(c),
            Some(Element::Pyramid(c)) => mesh.pyramids.push(c),
            Some(Element::Tet(c)) => mesh.tets.push(c),
            None => {}
        }
    }
    for i in 0..nn {
        if moving[i] {
            front.node_top[i] = new_top[i];
            front.node_pos[i] = img[i];
            front.node_layer[i] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::box_surface;

    /// The per-corner removal rule: with every visibility at least twice `quality_stop` it
    /// stops the corner the fixed threshold stops (the smallest relative ρ, when below
    /// `quality_stop`); a corner whose node sees its faces only at a small visibility sine is
    /// held to half of it, and a corner above its own threshold never stops, even when it is
    /// the worst of the face.
    #[test]
    fn quality_threshold_follows_the_visibility() {
        let q = 0.1;
        assert_eq!(quality_threshold(q, 1.0), q);
        assert_eq!(quality_threshold(q, 0.2), q);
        assert_eq!(quality_threshold(q, 0.1), 0.05);
        assert_eq!(quality_threshold(q, f64::NEG_INFINITY), 0.0);
        let wide = [1.0, 0.5, 0.2];
        assert_eq!(quality_stop_corner([0.5, 0.09, 0.08], wide, q), Some(2));
        assert_eq!(quality_stop_corner([0.05, 0.09, 0.05], wide, q), Some(0));
        assert_eq!(quality_stop_corner([0.5, 0.1, f64::INFINITY], wide, q), None);
        // corner 1 at a needle apex (visibility 0.0995): 0.09 passes its threshold 0.0498
        let apex = [1.0, 0.0995, 1.0];
        assert_eq!(quality_stop_corner([0.5, 0.09, 0.5], apex, q), None);
        assert_eq!(quality_stop_corner([0.095, 0.04, 0.5], apex, q), Some(1));
        assert_eq!(quality_stop_corner([0.095, 0.06, 0.5], apex, q), Some(0));
    }

    /// Hand-made cascade: one column stopped two layers back stops its ring (and only its
    /// ring); a column that stopped only one layer back, or a stopped neighbour with the same
    /// layer count, stops nobody yet.
    #[test]
    fn criterion_four_is_not_over_eager() {
        let s = box_surface([0.0; 3], [1.0; 3], 6);
        let mut f = Front::build(&s, &[true], 1e-3).unwrap();
        let nn = f.num_nodes();
        // every node active with 3 layers; node 0 stopped after 2 (a transition stop in layer 3)
        f.node_layer.iter_mut().for_each(|l| *l = 3);
        f.node_layer[0] = 2;
        f.node_state[0] = NodeState::Stopped(StopReason::Transition);
        // node a far from 0 stopped in the current layer's start (same layer count 3)
        let ring0: Vec<usize> = f.node_nbrs.row(0).iter().map(|j| j.idx()).collect();
        let far = (0..nn)
            .find(|&i| {
                i != 0
                    && !ring0.contains(&i)
                    && f.node_nbrs.row(i).iter().all(|j| !ring0.contains(&j.idx()) && j.idx() != 0)
            })
            .unwrap();
        f.node_state[far] = NodeState::Stopped(StopReason::Quality);
        let stopped = criterion_four(&mut f);
        assert_eq!(stopped, ring0.len());
        for i in 0..nn {
            let want = ring0.contains(&i);
            assert_eq!(f.node_state[i] == NodeState::Stopped(StopReason::LayerJump), want, "node {i}");
        }
        // the far node's neighbours are one layer behind it after this layer at most: still active
        for j in f.node_nbrs.row(far) {
            assert!(f.is_active(j.idx()));
        }
        // next layer: the ring has 3 layers, the rest built a 4th; now the second ring stops
        for i in 0..nn {
            if f.is_active(i) {
                f.node_layer[i] = 4;
            }
        }
        let before: Vec<bool> = (0..nn).map(|i| f.is_active(i)).collect();
        criterion_four(&mut f);
        for i in 0..nn {
            if before[i] {
                let behind = f.node_nbrs.row(i).iter().any(|j| f.node_layer[j.idx()] < 4);
                assert_eq!(!f.is_active(i), behind, "node {i}");
            }
        }
    }
}
