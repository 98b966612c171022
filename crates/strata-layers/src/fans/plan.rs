//! Planning the fans on the unsplit front (§3.1–§3.2): ridge edges, the face groups of
//! ridge and corner nodes, one `K` per ridge curve, and the split of the front into columns.

use strata_mesh::geom::dot;
use strata_mesh::{Csr, NodeId};
use strata_predicates::{orient3d, Sign};

use super::cells::{slerp, CornerFan, End, Strip};
use super::topology::{append_node_like, rebuild_topology};
use super::{tri_normal, RidgeClass, MAX_FAN_ANGLE_DEG};
use crate::directions::{min_dot, strategy_three};
use crate::front::Front;
use crate::params::LayerTuning;

/// Ridge flags per face side (`3 f + e`) of a front: convex (exact `orient3d`) with a fluid
/// angle above `phi_fan` (deg).
pub(super) fn ridge_edges(front: &Front, phi_fan: f64) -> Vec<bool> {
    let pos = &front.node_pos;
    let mut ridge = vec![false; 3 * front.num_faces()];
    for (f, t) in front.faces.iter().enumerate() {
        for e in 0..3 {
            let adj = front.face_adj[f][e];
            if adj == u32::MAX || (adj / 3) as usize <= f {
                continue;
            }
            let (g, eg) = ((adj / 3) as usize, (adj % 3) as usize);
            let r2 = front.faces[g][(eg + 2) % 3];
            let p = |n: NodeId| pos[n.idx()];
            let convex = orient3d(&p(t[0]), &p(t[1]), &p(t[2]), &p(r2)) == Sign::Negative;
            if !convex {
                continue;
            }
            let nf = tri_normal(p(t[0]), p(t[1]), p(t[2]));
            let u = front.faces[g];
            let ng = tri_normal(p(u[0]), p(u[1]), p(u[2]));
            let phi = 180.0 + dot(nf, ng).clamp(-1.0, 1.0).acos().to_degrees();
            if phi > phi_fan {
                ridge[3 * f + e] = true;
                ridge[3 * g + eg] = true;
            }
        }
    }
    ridge
}

/// Ridge edges per node (each edge once from each end).
pub(super) fn ridge_counts(front: &Front, ridge: &[bool]) -> Vec<u32> {
    let mut r = vec![0u32; front.num_nodes()];
    for (f, t) in front.faces.iter().enumerate() {
        for e in 0..3 {
            let adj = front.face_adj[f][e];
            if ridge[3 * f + e] && (adj / 3) as usize > f {
                r[t[e].idx()] += 1;
                r[t[(e + 1) % 3].idx()] += 1;
            }
        }
    }
    r
}

/// The class of every surface vertex from the ridge edges of `front`.
pub fn vertex_classes(front: &Front, num_points: usize, phi_fan: f64) -> Vec<RidgeClass> {
    let ridge = ridge_edges(front, phi_fan);
    let r = ridge_counts(front, &ridge);
    let mut out = vec![RidgeClass::None; num_points];
    for (n, &c) in r.iter().enumerate() {
        out[front.node_base[n].idx()] = match c {
            0 => RidgeClass::None,
            1 => RidgeClass::RidgeEnd,
            2 => RidgeClass::Ridge,
            _ => RidgeClass::Corner,
        };
    }
    out
}

/// The faces around node `i` in cyclic order, each with its local edge leaving `i` (`i →`
/// the face's next vertex), which the walk crosses to the next face. Seen from the fluid the
/// walk turns clockwise. `None` when the ring is open or not one cycle.
fn face_cycle(front: &Front, i: usize) -> Option<Vec<(u32, u8)>> {
    let row = front.node_faces.row(i);
    let f0 = *row.first()?;
    let mut out = Vec::with_capacity(row.len());
    let mut f = f0;
    loop {
        let k = front.faces[f as usize].iter().position(|n| n.idx() == i)?;
        out.push((f, k as u8));
        if out.len() > row.len() {
            return None;
        }
        let adj = front.face_adj[f as usize][k];
        if adj == u32::MAX {
            return None;
        }
        f = adj / 3;
        if f == f0 {
            break;
        }
    }
    (out.len() == row.len()).then_some(out)
}

/// The face groups at node `i` (components of its faces joined across its non-ridge edges):
/// `Some(group of each face of node_faces.row(i))` when there are exactly two.
fn two_groups(front: &Front, ridge: &[bool], i: usize) -> Option<Vec<u8>> {
    let row = front.node_faces.row(i);
    let mut comp: Vec<u8> = vec![u8::MAX; row.len()];
    let mut next = 0u8;
    for s in 0..row.len() {
        if comp[s] != u8::MAX {
            continue;
        }
        if next == 2 {
            return None;
        }
        comp[s] = next;
        let mut stack = vec![s];
        while let Some(a) = stack.pop() {
            let f = row[a] as usize;
            let k = front.faces[f].iter().position(|n| n.idx() == i)?;
            for e in [k, (k + 2) % 3] {
                let adj = front.face_adj[f][e];
                if adj == u32::MAX || ridge[3 * f + e] {
                    continue;
                }
                if let Some(b) = row.iter().position(|&g| g == adj / 3) {
                    if comp[b] == u8::MAX {
                        comp[b] = comp[a];
                        stack.push(b);
                    }
                }
            }
        }
        next += 1;
    }
    (next == 2).then_some(comp)
}

/// A corner as planned: its runs of faces between ridge edges, in the walk order of
/// [`face_cycle`], with their most-normal directions.
struct CornerPlan {
    node: usize,
    /// Faces of each run.
    runs: Vec<Vec<u32>>,
    dirs: Vec<[f64; 3]>,
    /// Per run `j`: the ridge edge after it (canonical side `3 f + e`, `f` the lower face),
    /// whether run `j`'s last face is that side's face, and the angle to run `j + 1`'s
    /// direction (deg).
    arcs: Vec<(u32, bool, f64)>,
}

/// The canonical side of a ridge edge: the side of its lower-numbered face.
fn canonical(front: &Front, f: u32, e: u8) -> (u32, bool) {
    let adj = front.face_adj[f as usize][e as usize];
    if adj / 3 > f {
        (3 * f + e as u32, true)
    } else {
        (adj, false)
    }
}

/// The corner plan of node `i` (three or more ridge edges): every run visible with the
/// margin, neighbouring runs less than [`MAX_FAN_ANGLE_DEG`] apart.
fn corner_plan(front: &Front, ridge: &[bool], i: usize, sin_margin: f64) -> Option<CornerPlan> {
    let cycle = face_cycle(front, i)?;
    let start = cycle.iter().position(|&(f, k)| ridge[3 * f as usize + k as usize])?;
    let n = cycle.len();
    let mut runs: Vec<Vec<u32>> = Vec::new();
    let mut arcs = Vec::new();
    let mut cur = Vec::new();
    for s in 1..=n {
        let (f, k) = cycle[(start + s) % n];
        cur.push(f);
        if ridge[3 * f as usize + k as usize] {
            runs.push(std::mem::take(&mut cur));
            let (c, own) = canonical(front, f, k);
            arcs.push((c, own, 0.0));
        }
    }
    let mut dirs = Vec::with_capacity(runs.len());
    for run in &runs {
        let normals: Vec<[f64; 3]> = run
            .iter()
            .map(|&f| {
                let u = front.faces[f as usize];
                tri_normal(front.node_pos[u[0].idx()], front.node_pos[u[1].idx()], front.node_pos[u[2].idx()])
            })
            .collect();
        let d = strategy_three(&normals)?;
        if min_dot(d, &normals) < sin_margin {
            return None;
        }
        dirs.push(d);
    }
    let r = runs.len();
    for j in 0..r {
        let angle = dot(dirs[j], dirs[(j + 1) % r]).clamp(-1.0, 1.0).acos().to_degrees();
        if angle >= MAX_FAN_ANGLE_DEG {
            return None;
        }
        arcs[j].2 = angle;
    }
    Some(CornerPlan { node: i, runs, dirs, arcs })
}

/// Whether the corner's polygon of planned directions (its group directions and the slerps
/// of its arcs, `k[j]` prisms on arc `j`) is star-shaped around its normalised mean, every
/// triangle `(m, p_j, p_{j+1})` counter-clockwise (exact `orient3d` on the directions).
fn corner_star_valid(c: &CornerPlan, k: &[u32]) -> bool {
    let r = c.dirs.len();
    let mut poly: Vec<[f64; 3]> = Vec::new();
    for j in 0..r {
        let (a, b) = (c.dirs[j], c.dirs[(j + 1) % r]);
        for t in 0..k[j] {
            poly.push(slerp(a, b, t as f64 / k[j] as f64));
        }
    }
    // the walk is clockwise seen from the fluid: reversed, counter-clockwise
    poly.reverse();
    let Some(m) = super::mean_direction(&poly) else { return false };
    let n = poly.len();
    (0..n).all(|j| orient3d(&[0.0; 3], &m, &poly[j], &poly[(j + 1) % n]) == Sign::Positive)
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

/// The plan applied: the split front's fans, strips and corners.
pub(super) struct Split {
    pub front0: Front,
    /// Per fanned vertex (ridge or corner): all its columns, its original node first.
    pub fan_nodes: Csr<u32>,
    /// The strip rows (`K + 1` columns each, see [`End::Fan`]).
    pub rows: Csr<u32>,
    pub strips: Vec<Strip>,
    pub corners: Vec<CornerFan>,
    /// Per fanned vertex: its corner index (`u32::MAX` for a ridge fan).
    pub corner_of: Vec<u32>,
}

/// Plans the fans of `front` (the unsplit front, before the first layer) and splits it:
/// `None` when no node is fanned (the front is then unchanged). The vertices with
/// `excluded[v]` keep one column, and so does every fanned vertex whose planned first-layer
/// cells fail ([`super::validate::planned_failures`]; they are added to `excluded`): the plan
/// is made again without them until its cells are valid (the exclusions only grow).
pub(super) fn plan_and_split(front: &mut Front, t: &LayerTuning, excluded: &mut [bool]) -> Option<Split> {
    let sin_margin = t.visibility_margin_deg.to_radians().sin();
    loop {
        let mut f = front.clone();
        let split = plan_once(&mut f, t, excluded)?;
        let mut grew = false;
        for v in super::validate::planned_failures(&f, &split, sin_margin) {
            grew |= !std::mem::replace(&mut excluded[v as usize], true);
        }
        if !grew {
            *front = f;
            return Some(split);
        }
    }
}

/// One plan of [`plan_and_split`], the vertices of `excluded` left out.
fn plan_once(front: &mut Front, t: &LayerTuning, excluded: &[bool]) -> Option<Split> {
    let ridge = ridge_edges(front, t.fan_ridge_angle_deg);
    let r = ridge_counts(front, &ridge);
    let nn = front.num_nodes();
    let nf = front.num_faces();
    let sin_margin = t.visibility_margin_deg.to_radians().sin();
    // ridge candidates: two ridge edges, two visible groups not too far apart
    let mut groups: Vec<Option<(Vec<u8>, f64)>> = vec![None; nn];
    let mut corner_plans: Vec<CornerPlan> = Vec::new();
    for i in 0..nn {
        if !front.is_active(i) || excluded.get(front.node_base[i].idx()).copied().unwrap_or(false) {
            continue;
        }
        if r[i] >= 3 {
            corner_plans.extend(corner_plan(front, &ridge, i, sin_margin));
            continue;
        }
        if r[i] != 2 {
            continue;
        }
        let Some(comp) = two_groups(front, &ridge, i) else { continue };
        let row = front.node_faces.row(i);
        let normals = |g: u8| -> Vec<[f64; 3]> {
            row.iter()
                .zip(&comp)
                .filter(|(_, &c)| c == g)
                .map(|(&f, _)| {
                    let u = front.faces[f as usize];
                    tri_normal(front.node_pos[u[0].idx()], front.node_pos[u[1].idx()], front.node_pos[u[2].idx()])
                })
                .collect()
        };
        let (n0, n1) = (normals(0), normals(1));
        let (Some(d0), Some(d1)) = (strategy_three(&n0), strategy_three(&n1)) else { continue };
        if min_dot(d0, &n0) < sin_margin || min_dot(d1, &n1) < sin_margin {
            continue;
        }
        let angle = dot(d0, d1).clamp(-1.0, 1.0).acos().to_degrees();
        if angle < MAX_FAN_ANGLE_DEG {
            groups[i] = Some((comp, angle));
        }
    }
    // ridge curves: slots 0..nn are nodes, nn + 3f + e ridge edges (canonical side); an edge
    // joins the ridge-fanned nodes at its ends; one K per curve, the largest asked for
    let mut parent: Vec<u32> = (0..(nn + 3 * nf) as u32).collect();
    for (f, tri) in front.faces.iter().enumerate() {
        for e in 0..3 {
            let adj = front.face_adj[f][e];
            if !ridge[3 * f + e] || (adj / 3) as usize <= f {
                continue;
            }
            let slot = (nn + 3 * f + e) as u32;
            for n in [tri[e].idx(), tri[(e + 1) % 3].idx()] {
                if groups[n].is_some() {
                    union(&mut parent, slot, n as u32);
                }
            }
        }
    }
    let step = t.fan_step_deg.max(1.0);
    let k_of = |angle: f64| ((angle / step).ceil() as u32).max(2);
    let mut k_root = vec![2u32; parent.len()];
    for i in 0..nn {
        if let Some((_, angle)) = &groups[i] {
            let root = find(&mut parent, i as u32) as usize;
            k_root[root] = k_root[root].max(k_of(*angle));
        }
    }
    for c in &corner_plans {
        for &(side, _, angle) in &c.arcs {
            let root = find(&mut parent, nn as u32 + side) as usize;
            k_root[root] = k_root[root].max(k_of(angle));
        }
    }
    let corner_k: Vec<Vec<u32>> = corner_plans
        .iter()
        .map(|c| c.arcs.iter().map(|a| root_k(&mut parent, &k_root, nn as u32 + a.0)).collect())
        .collect();
    let corner_plans: Vec<(CornerPlan, Vec<u32>)> =
        corner_plans.into_iter().zip(corner_k).filter(|(c, k)| corner_star_valid(c, k)).collect();
    let fanned: Vec<usize> = (0..nn).filter(|&i| groups[i].is_some()).collect();
    if fanned.is_empty() && corner_plans.is_empty() {
        return None;
    }
    let front0 = front.clone();
    // split. A ridge fan: d_0 keeps the node, d_1 … d_K are appended (interior ones first,
    // d_K last). A corner: run 0 keeps the node, the other runs' columns, the arcs' interior
    // columns and the centre are appended.
    let mut fan_nodes: Csr<u32> = Csr::new();
    let mut rows: Csr<u32> = Csr::new();
    let mut corner_of: Vec<u32> = Vec::new();
    let mut group1: Csr<u32> = Csr::new();
    let mut fv_of = vec![u32::MAX; nn];
    let reassign = |front: &mut Front, faces: &[u32], i: usize, to: u32| {
        for &f in faces {
            for n in front.faces[f as usize].iter_mut() {
                if n.idx() == i {
                    *n = NodeId(to);
                }
            }
        }
    };
    for &i in &fanned {
        let k = root_k(&mut parent, &k_root, i as u32);
        let mut row = vec![i as u32];
        for _ in 0..k {
            row.push(append_node_like(front, i));
        }
        fv_of[i] = fan_nodes.num_rows() as u32;
        fan_nodes.push_row(&row);
        rows.push_row(&row);
        corner_of.push(u32::MAX);
        let (comp, _) = groups[i].as_ref()?;
        let g1: Vec<u32> =
            front0.node_faces.row(i).iter().zip(comp).filter(|(_, &c)| c == 1).map(|(&f, _)| f).collect();
        reassign(front, &g1, i, row[k as usize]);
        group1.push_row(&g1);
    }
    // per canonical ridge side at a corner: (corner node, strip row, whether the row runs
    // from the canonical side's face)
    let mut corner_rows: Vec<(u32, u32, u32, bool)> = Vec::new();
    let mut corners = Vec::new();
    for (c, ks) in &corner_plans {
        let i = c.node;
        let fv = fan_nodes.num_rows() as u32;
        fv_of[i] = fv;
        let mut all = vec![i as u32];
        let mut gcols = vec![i as u32];
        for run in &c.runs[1..] {
            let g = append_node_like(front, i);
            reassign(front, run, i, g);
            gcols.push(g);
            all.push(g);
        }
        let rr = c.runs.len();
        let mut arcs = Vec::with_capacity(rr);
        for (j, &(side, own, _)) in c.arcs.iter().enumerate() {
            let interior: Vec<u32> = (1..ks[j]).map(|_| append_node_like(front, i)).collect();
            all.extend_from_slice(&interior);
            let mut row = vec![gcols[j]];
            row.extend_from_slice(&interior);
            row.push(gcols[(j + 1) % rr]);
            corner_rows.push((side, i as u32, rows.num_rows() as u32, own));
            rows.push_row(&row);
            arcs.push(interior);
        }
        let center = append_node_like(front, i);
        all.push(center);
        fan_nodes.push_row(&all);
        corner_of.push(corners.len() as u32);
        // the walk is clockwise seen from the fluid; the corner keeps its polygon
        // counter-clockwise: groups and arcs reversed, each arc read backwards
        let groups_ccw: Vec<u32> = gcols.iter().rev().copied().collect();
        let mut arcs_ccw: Vec<Vec<u32>> = Vec::with_capacity(rr);
        for j in 0..rr {
            // arc from groups_ccw[j] = gcols[rr-1-j] to groups_ccw[j+1] = gcols[rr-2-j]: the
            // walk's arc rr-2-j read backwards
            let a = &arcs[(2 * rr - 2 - j) % rr];
            arcs_ccw.push(a.iter().rev().copied().collect());
        }
        let patch = front0.face_patch[c.runs[0][0] as usize];
        corners.push(CornerFan { fv, base: front0.node_base[i].0, groups: groups_ccw, arcs: arcs_ccw, center, patch });
    }
    // strips on every ridge edge with a fanned end
    let mut strips = Vec::new();
    for (f, tri) in front0.faces.iter().enumerate() {
        for e in 0..3 {
            let adj = front0.face_adj[f][e];
            if !ridge[3 * f + e] || (adj / 3) as usize <= f {
                continue;
            }
            let ends_n = [tri[e].idx(), tri[(e + 1) % 3].idx()];
            if ends_n.iter().all(|&n| fv_of[n] == u32::MAX) {
                continue;
            }
            let side = (3 * f + e) as u32;
            let end = |n: usize| -> End {
                let fv = fv_of[n];
                if fv == u32::MAX {
                    return End::Single { node: n as u32 };
                }
                if corner_of[fv as usize] == u32::MAX {
                    End::Fan { fv, row: fv, rev: group1.row(fv as usize).contains(&(f as u32)) }
                } else {
                    // the corner's row runs from its run before this edge (the face leaving
                    // the corner across it); F_L is the canonical side's face
                    match corner_rows.iter().find(|r| r.0 == side && r.1 == n as u32) {
                        Some(&(_, _, row, own)) => End::Fan { fv, row, rev: !own },
                        // not reached: every ridge edge of a corner is one of its arcs
                        None => End::Single { node: n as u32 },
                    }
                }
            };
            let ends = [end(ends_n[0]), end(ends_n[1])];
            let base = [front0.node_base[ends_n[0]].0, front0.node_base[ends_n[1]].0];
            let lo = match ends {
                [End::Single { .. }, _] => 0,
                [_, End::Single { .. }] => 1,
                _ => usize::from(base[1] < base[0]),
            };
            let k = root_k(&mut parent, &k_root, nn as u32 + side);
            strips.push(Strip { ends, base, lo, k, patch: front0.face_patch[f] });
        }
    }
    rebuild_topology(front);
    Some(Split { front0, fan_nodes, rows, strips, corners, corner_of })
}

/// The `K` of the ridge curve of slot `slot` (a ridge-fanned node or a ridge edge).
fn root_k(parent: &mut [u32], k_root: &[u32], slot: u32) -> u32 {
    k_root[find(parent, slot) as usize]
}
