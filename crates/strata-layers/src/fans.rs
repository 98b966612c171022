//! Multi-normals (fans) at sharp convex ridges (algorithms.md §3; Ye et al. 2020 §4.2 and
//! their ref. [34]; Aubry & Löhner, "Generation of viscous grids at ridges and corners",
//! IJNME 2009; the consistent prism splitting of Dompierre, Labbé, Vallet, Camarero,
//! "How to subdivide pyramids, prisms and hexahedra into tetrahedra", IMR 1999).
//!
//! # When (§3.1)
//!
//! A wall edge is a *ridge edge* when it is convex (the far vertex of one face lies strictly
//! below the other face's plane, exact `orient3d`) and its fluid angle exceeds
//! `LayerTuning::fan_ridge_angle_deg` (φ_fan, 240° by default: a box edge has 270°, a sharp
//! trailing edge about 345°). The trigger is geometric only, so every node along a ridge
//! curve decides alike. A node with exactly two ridge edges whose faces, split at them into
//! two groups (§3.2), each admit a visible direction with the visibility margin, and whose
//! group directions are less than [`MAX_FAN_ANGLE_DEG`] apart, is *fanned*. Nodes with one
//! ridge edge (a ridge that ends on a smooth part of the wall: a trailing edge meeting a
//! blunt tip) and nodes with three or more (corners) keep one column; they close the fans
//! of their fanned neighbours (see *Ridge ends* below).
//!
//! # Normals (§3.2–§3.3)
//!
//! A fanned node owns `K + 1` columns: `d_0` (its node before the split) grows on the faces
//! of group 0 (the group of its lowest-numbered face), `d_K` on those of group 1, and the
//! `K − 1` interior columns grow along `slerp(d_0, d_K, t / K)`. `d_0` and `d_K` are the
//! layer loop's ordinary directions of the two half-manifolds (most-normal normal, smoothing
//! among their own neighbours). `K = ⌈angle / fan_step_deg⌉ ≥ 2` is the largest over the
//! ridge curve (the fanned nodes joined by ridge edges), so neighbouring fans match. All
//! columns of a fanned node take the smallest first-layer step of its two group columns,
//! unshortened by α (§3.3), and they move or stop together in the first layer.
//!
//! # First-layer cells (§3.3)
//!
//! On a ridge edge `(u, w)` (traversed `u → w` by face `F_L`, whose side is `t = 0`), the
//! first layer builds for `t = 0 … K − 1` the sideways prism `(u, u_t, u_{t+1} | w, w_t,
//! w_{t+1})`, written with its *low end* first (the end whose lateral quads `Q_t = (u, w, w_t,
//! u_t)` take their diagonal from its base vertex: the end with one column if there is one,
//! else the end with the smaller vertex id, i.e. the smallest global index of `Q_t`). In that
//! numbering (`strata_mesh::cell::PRISM`, base corners 0 and 3):
//!
//! * the end prisms keep the quad they share with the wall prism of `F_L` (t = 0) or `F_R`
//!   (t = K − 1) as a pyramid base: keeping face `(0,1,4,3)` gives the pyramid
//!   `(0,3,4,1; 5)` and the tet `(0,1,2,5)`, keeping `(2,0,3,5)` gives `(2,5,3,0; 4)` and
//!   `(0,1,2,4)`; the outer quad's diagonal is then forced through the apex;
//! * interior prisms become three tets, `(0,3,4,5)` and the two on the outer quad `(1,2,5,4)`,
//!   whose diagonal starts at its vertex with the smallest global index (node order is point
//!   order in a layer). The three diagonals of every prism never form a cycle (two meet at
//!   corner 0), so each split is a valid one (Dompierre et al.).
//!
//! The triangles `(u, u_t, u_{t+1})` are shared by the two ridge edges of a fanned node, and
//! the halves of the outer quads become front faces (oriented like the outer quad, away from
//! the wall). From the second layer on they are ordinary front faces: ordinary prisms, the
//! same checks, the same criterion 4. Every cell is checked by exact `orient3d` on its
//! sub-tetrahedra; a fan whose cells are not all valid stops its node (all of its columns),
//! and a stopped column collapses the cells it is part of: a cell point is a *key*, the base
//! vertex for a corner that does not move, and a cell with repeated keys keeps its distinct
//! part (a pyramid with one collapsed base edge is the tet of the other corners, anything
//! flatter is dropped, as are front faces with a repeated corner).
//!
//! # Ridge ends
//!
//! A ridge edge with one fanned end `w` and one single-column end `s` (a ridge end, a corner,
//! or a node that could not be fanned) is the same strip with all of `s`'s fan points equal
//! to its one column `s'`: the strip's low end is `s`, the end prisms collapse to the
//! pyramids `(s, w, w_0', s'; w_1')` and `(…, w_K'; w_{K−1}')`, the interior ones to the tets
//! `(s, w, w_t', w_{t+1}')` and `(s, s', w_{t+1}', w_t')`, and the front gets the triangles
//! `(s', w_{t+1}', w_t')`: a closed half-fan around the end node. When `s` does not move
//! (a corner that stops) the pyramids become tets and the strip is `K` tets `(s, w, w_t',
//! w_{t+1}')`. From layer 2 on `s` is an ordinary node whose manifold holds these fan faces.
//!
//! # Corners
//!
//! Corners (three or more ridge edges) are not fanned yet: they keep one column, which closes
//! their ridges as ridge ends do (it marches when a visible direction exists, e.g. along the
//! diagonal of a cube corner, and stops otherwise).
//!
//! # Intersections in the first layer
//!
//! The global checks of the first layer ([`crate::intersect`]) run on the front as it was
//! before the split, each fanned node standing for its fan at its middle column's image; from
//! the second layer on the checker is rebuilt on the front with its fan faces and runs exactly.

use strata_mesh::geom::{dot, normalize, sub};
use strata_mesh::{Csr, FaceId, NodeId, PatchId, SurfaceMesh, VertexId, VolumeMesh};
use strata_predicates::{orient3d, Sign};

use crate::directions::{min_dot, strategy_three};
use crate::front::{Front, NodeState, StopReason};
use crate::intersect::IntersectionChecker;
use crate::params::LayerTuning;
use crate::quality::{pyramid_valid, tet_valid};
use crate::transition::{Lateral, NOT_MOVING};

/// Group directions further apart than this (deg) are not fanned: the slerp between nearly
/// opposite directions is ill-conditioned (a zero-thickness knife edge).
pub const MAX_FAN_ANGLE_DEG: f64 = 175.0;

/// Class of a wall vertex by its ridge edges (for the report).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub enum RidgeClass {
    /// No ridge edge.
    None,
    /// On a ridge (two ridge edges); fanned or not.
    Ridge,
    /// One ridge edge: where a ridge ends on a smoother part of the wall.
    RidgeEnd,
    /// Three or more ridge edges.
    Corner,
}

/// One end of a strip: a fanned node (its fan read forwards or backwards) or one column.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum End {
    Fan { fv: u32, rev: bool },
    Single { node: u32 },
}

/// The fan cells of one ridge edge.
#[derive(Copy, Clone, Debug)]
struct Strip {
    /// `[u, w]`, the edge as face `F_L` traverses it.
    ends: [End; 2],
    /// Base vertices of `u` and `w`.
    base: [u32; 2],
    /// Index (0 or 1) of the low end (see the module docs).
    lo: usize,
    /// Number of sideways prisms.
    k: u32,
    /// Patch of the fan faces (that of `F_L`).
    patch: PatchId,
}

/// A cell point: a wall vertex, or the new point of a moving node.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum Key {
    Base(u32),
    Node(u32),
}

/// A first-layer fan cell.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum FanCell {
    Tet([Key; 4]),
    Pyramid([Key; 5]),
    /// A collapse the construction does not expect: makes the strip invalid.
    Invalid,
    /// Collapsed to nothing (no volume).
    Dropped,
}

/// Summary of the fans of a run (part of [`crate::LayerStats`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FanStats {
    /// Wall vertices whose fan was built (moved in the first layer).
    pub fan_vertices: usize,
    /// Columns of those vertices.
    pub fan_nodes: usize,
    /// Ridge edges with fan cells.
    pub fan_strips: usize,
    /// First-layer fan tetrahedra.
    pub fan_tets: usize,
    /// First-layer fan pyramids.
    pub fan_pyramids: usize,
    /// Smallest dihedral angle (deg) of the fan tets and of the pyramids' base splits.
    pub fan_min_dihedral_deg: f64,
    /// Mean over the fan cells of their smallest dihedral angle (deg).
    pub fan_mean_min_dihedral_deg: f64,
    /// Prisms grown on fan faces (layers 2 and up).
    pub fan_prisms: usize,
    /// Smallest ρ of those prisms.
    pub fan_prism_min_rho: f64,
    /// Mean ρ of those prisms.
    pub fan_prism_mean_rho: f64,
    /// Layers of the wall vertices on ridges (two ridge edges): count, min, mean.
    pub ridge_layers: (usize, u32, f64),
    /// The same for ridge ends (one ridge edge).
    pub ridge_end_layers: (usize, u32, f64),
    /// The same for corners (three or more ridge edges).
    pub corner_layers: (usize, u32, f64),
}

/// The fans of a run: the plan made on the unsplit front, then the state of the first layer.
pub struct FanRun<'a> {
    surface: &'a SurfaceMesh,
    walls: &'a [bool],
    proximity: f64,
    /// The front before the split (the first layer's intersection checks run on it).
    front0: Front,
    /// Per fanned vertex: its nodes `d_0 … d_K` (in the split front).
    fan_nodes: Csr<u32>,
    strips: Vec<Strip>,
    /// Per node of the split front: its fanned vertex (`u32::MAX` for none).
    node_fan: Vec<u32>,
    /// Per node of the split front: an interior fan column (placed, not directed, in layer 1).
    interior: Vec<bool>,
    /// Per node of the split front: the single column at the end of a strip (see *Ridge ends*).
    end_node: Vec<bool>,
    /// Class of every surface vertex.
    pub(crate) vertex_class: Vec<RidgeClass>,
    /// Per layer-1 fan cell kind counts and dihedral figures.
    cells: (usize, usize, f64, f64, usize),
    /// After the first layer: the fan faces (final node ids), for the report.
    fan_faces: Vec<[u32; 3]>,
    /// After the first layer: the nodes of built fans (final ids).
    fan_node_final: Vec<bool>,
    built_vertices: usize,
    built_strips: usize,
}

/// Ridge classes of every surface vertex of a front (fans or not: the report uses them).
fn ridge_edges(front: &Front, phi_fan: f64) -> Vec<bool> {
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

fn tri_normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    normalize(strata_mesh::geom::cross(sub(b, a), sub(c, a))).unwrap_or([0.0; 3])
}

/// Ridge edges per node (each edge once from each end).
fn ridge_counts(front: &Front, ridge: &[bool]) -> Vec<u32> {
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

/// The two face groups at node `i` (components of its faces joined across its non-ridge
/// edges): `Some(group of each face of node_faces.row(i))` when there are exactly two.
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

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

impl<'a> FanRun<'a> {
    /// Plans the fans of `front` (the unsplit front, before the first layer) and splits it:
    /// `None` when no node is fanned (the front is then unchanged).
    pub fn plan_and_split(
        surface: &'a SurfaceMesh,
        walls: &'a [bool],
        front: &mut Front,
        t: &LayerTuning,
    ) -> Option<FanRun<'a>> {
        let ridge = ridge_edges(front, t.fan_ridge_angle_deg);
        let r = ridge_counts(front, &ridge);
        let vertex_class = vertex_classes(front, surface.points.len(), t.fan_ridge_angle_deg);
        let nn = front.num_nodes();
        let sin_margin = t.visibility_margin_deg.to_radians().sin();
        // candidates: two ridge edges, two visible groups not too far apart
        let mut groups: Vec<Option<(Vec<u8>, f64)>> = vec![None; nn];
        for i in 0..nn {
            if r[i] != 2 || !front.is_active(i) {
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
        // ridge curves: fanned nodes joined by ridge edges; one K per curve
        let mut parent: Vec<u32> = (0..nn as u32).collect();
        for (f, tri) in front.faces.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[e].idx(), tri[(e + 1) % 3].idx());
                if ridge[3 * f + e] && groups[a].is_some() && groups[b].is_some() {
                    let (ra, rb) = (find(&mut parent, a as u32), find(&mut parent, b as u32));
                    if ra != rb {
                        parent[ra.max(rb) as usize] = ra.min(rb);
                    }
                }
            }
        }
        let step = t.fan_step_deg.max(1.0);
        let mut k_root = vec![2u32; nn];
        for i in 0..nn {
            if let Some((_, angle)) = &groups[i] {
                let k = ((angle / step).ceil() as u32).max(2);
                let root = find(&mut parent, i as u32) as usize;
                k_root[root] = k_root[root].max(k);
            }
        }
        let fanned: Vec<usize> = (0..nn).filter(|&i| groups[i].is_some()).collect();
        if fanned.is_empty() {
            return None;
        }
        let front0 = front.clone();
        // split: d_0 keeps the node, d_1 … d_K are appended (interior ones first, d_K last)
        let mut fan_nodes: Csr<u32> = Csr::new();
        let mut group1: Csr<u32> = Csr::new();
        let mut fv_of = vec![u32::MAX; nn];
        let mut kk = vec![0u32; nn];
        for &i in &fanned {
            let k = k_root[find(&mut parent, i as u32) as usize];
            kk[i] = k;
            let mut row = vec![i as u32];
            for _ in 0..k {
                row.push(append_node_like(front, i));
            }
            fv_of[i] = fan_nodes.num_rows() as u32;
            fan_nodes.push_row(&row);
            let (comp, _) = groups[i].as_ref()?;
            let g1: Vec<u32> =
                front0.node_faces.row(i).iter().zip(comp).filter(|(_, &c)| c == 1).map(|(&f, _)| f).collect();
            let dk = NodeId(row[k as usize]);
            for &f in &g1 {
                for n in front.faces[f as usize].iter_mut() {
                    if n.idx() == i {
                        *n = dk;
                    }
                }
            }
            group1.push_row(&g1);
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
                let end = |n: usize| -> End {
                    if fv_of[n] == u32::MAX {
                        End::Single { node: n as u32 }
                    } else {
                        let fv = fv_of[n];
                        End::Fan { fv, rev: group1.row(fv as usize).contains(&(f as u32)) }
                    }
                };
                let ends = [end(ends_n[0]), end(ends_n[1])];
                let base = [front0.node_base[ends_n[0]].0, front0.node_base[ends_n[1]].0];
                let lo = match ends {
                    [End::Single { .. }, _] => 0,
                    [_, End::Single { .. }] => 1,
                    _ => usize::from(base[1] < base[0]),
                };
                let k = ends_n.iter().map(|&n| kk[n]).max().unwrap_or(2);
                strips.push(Strip { ends, base, lo, k, patch: front0.face_patch[f] });
            }
        }
        rebuild_topology(front);
        let nn2 = front.num_nodes();
        let mut node_fan = vec![u32::MAX; nn2];
        let mut interior = vec![false; nn2];
        let mut end_node = vec![false; nn2];
        for s in &strips {
            for e in s.ends {
                if let End::Single { node } = e {
                    end_node[node as usize] = true;
                }
            }
        }
        for fv in 0..fan_nodes.num_rows() {
            let row = fan_nodes.row(fv);
            for (t, &n) in row.iter().enumerate() {
                node_fan[n as usize] = fv as u32;
                interior[n as usize] = t > 0 && t + 1 < row.len();
            }
        }
        Some(FanRun {
            surface,
            walls,
            proximity: t.proximity_factor,
            front0,
            fan_nodes,
            strips,
            node_fan,
            interior,
            end_node,
            vertex_class,
            cells: (0, 0, f64::INFINITY, 0.0, 0),
            fan_faces: Vec::new(),
            fan_node_final: Vec::new(),
            built_vertices: 0,
            built_strips: 0,
        })
    }

    /// Whether node `i` is an interior fan column in the first layer (it has no faces yet, so
    /// the tower rule does not apply to it).
    #[inline]
    pub fn is_interior(&self, i: usize) -> bool {
        self.interior.get(i).copied().unwrap_or(false)
    }

    /// First layer, before the directions: the interior columns take no part in the per-node
    /// stages (they have no faces); they are parked as stopped and placed by
    /// [`FanRun::place_interior`].
    pub fn park(&self, front: &mut Front) {
        for (i, &b) in self.interior.iter().enumerate() {
            if b && front.is_active(i) {
                front.node_state[i] = NodeState::Stopped(StopReason::MaxLayers);
            }
        }
    }

    /// First layer, after the distances: every fan with both group columns active gets its
    /// interior columns back, along `slerp(d_0, d_K, t / K)`, and every column of the fan the
    /// smaller group step and first height; a fan with a stopped group column stops whole.
    pub fn place_interior(&self, front: &mut Front, dir_min_dot: &mut [f64]) {
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            let (a, b) = (row[0] as usize, row[row.len() - 1] as usize);
            let k = row.len() - 1;
            if front.is_active(a) && front.is_active(b) {
                let h = front.node_step[a].min(front.node_step[b]);
                let h0 = front.node_h0[a].min(front.node_h0[b]);
                let (d0, d1) = (front.node_dir[a], front.node_dir[b]);
                for (t, &n) in row.iter().enumerate() {
                    let n = n as usize;
                    if t > 0 && t < k {
                        front.node_state[n] = NodeState::Active;
                        front.node_dir[n] = slerp(d0, d1, t as f64 / k as f64);
                        dir_min_dot[n] = 1.0;
                    }
                    front.node_step[n] = h;
                    front.node_h0[n] = h0;
                }
            } else {
                let r = [a, b]
                    .iter()
                    .find_map(|&n| match front.node_state[n] {
                        NodeState::Stopped(r) => Some(r),
                        NodeState::Active => None,
                    })
                    .unwrap_or(StopReason::NoVisibleDirection);
                for &n in row {
                    front.node_state[n as usize] = NodeState::Stopped(r);
                }
            }
        }
    }

    /// First layer, after each round of stops: the columns of a fan move or stop together.
    pub fn sync_stops(
        &self,
        front: &mut Front,
        moving: &mut [bool],
        img: &mut [[f64; 3]],
        lat: &mut [Lateral],
        dirty_face: &mut [bool],
    ) {
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            if row.iter().all(|&n| moving[n as usize]) || row.iter().all(|&n| !moving[n as usize]) {
                continue;
            }
            let r = row
                .iter()
                .find_map(|&n| match front.node_state[n as usize] {
                    NodeState::Stopped(r) => Some(r),
                    NodeState::Active => None,
                })
                .unwrap_or(StopReason::Quality);
            for &n in row {
                let n = n as usize;
                if moving[n] {
                    moving[n] = false;
                    img[n] = front.node_pos[n];
                    lat[n] = NOT_MOVING;
                    front.stop(n, r);
                    for &f in front.node_faces.row(n) {
                        dirty_face[f as usize] = true;
                    }
                }
            }
        }
    }

    /// The node of strip end `e` at fan index `t`.
    fn end_node(&self, e: End, t: u32, k: u32) -> u32 {
        match e {
            End::Single { node } => node,
            End::Fan { fv, rev } => {
                let row = self.fan_nodes.row(fv as usize);
                let kf = (row.len() - 1) as u32;
                debug_assert_eq!(kf, k);
                row[if rev { (kf - t) as usize } else { t as usize }]
            }
        }
    }

    /// The six corners of sideways prism `t` of strip `s`, low end first, as keys.
    fn prism_keys(&self, s: &Strip, t: u32, moving: &[bool], base_of: impl Fn(u32) -> u32) -> [Key; 6] {
        let key = |n: u32| if moving[n as usize] { Key::Node(n) } else { Key::Base(base_of(n)) };
        let (l, h) = (s.lo, 1 - s.lo);
        let (ta, tb) = if s.lo == 0 { (t, t + 1) } else { (t + 1, t) };
        [
            Key::Base(s.base[l]),
            key(self.end_node(s.ends[l], ta, s.k)),
            key(self.end_node(s.ends[l], tb, s.k)),
            Key::Base(s.base[h]),
            key(self.end_node(s.ends[h], ta, s.k)),
            key(self.end_node(s.ends[h], tb, s.k)),
        ]
    }

    /// Which quad of prism `t` is kept (`Some(0)`: face `(0,1,4,3)`, `Some(1)`: `(2,0,3,5)`),
    /// and the outer diagonal of an interior prism (`true`: `1–5`).
    fn prism_split(s: &Strip, t: u32, p: &[Key; 6]) -> (Option<u8>, bool) {
        // face (0,1,4,3) is Q_t when the low end is u, Q_{t+1} when it is w; a single-column
        // low end keeps no quad (its wall cells split them, see *Ridge ends*)
        let keep = if matches!(s.ends[s.lo], End::Single { .. }) {
            None
        } else if t == 0 {
            Some(if s.lo == 0 { 0 } else { 1 })
        } else if t + 1 == s.k {
            Some(if s.lo == 0 { 1 } else { 0 })
        } else {
            None
        };
        let id = |k: Key| match k {
            Key::Node(n) => n as u64,
            Key::Base(v) => (v as u64) << 32,
        };
        let diag15 = id(p[1]).min(id(p[5])) < id(p[2]).min(id(p[4]));
        match keep {
            Some(0) => (keep, true),
            Some(_) => (keep, false),
            None => (None, diag15),
        }
    }

    /// The cells of sideways prism `t` (collapsed where keys repeat).
    fn prism_cells(s: &Strip, t: u32, p: &[Key; 6], out: &mut Vec<FanCell>) {
        let (keep, d15) = Self::prism_split(s, t, p);
        let tet = |a: usize, b: usize, c: usize, d: usize| collapse_tet([p[a], p[b], p[c], p[d]]);
        match keep {
            Some(0) => {
                out.push(collapse_pyramid([p[0], p[3], p[4], p[1], p[5]]));
                out.push(tet(0, 1, 2, 5));
            }
            Some(_) => {
                out.push(collapse_pyramid([p[2], p[5], p[3], p[0], p[4]]));
                out.push(tet(0, 1, 2, 4));
            }
            None => {
                out.push(tet(0, 3, 4, 5));
                if d15 {
                    out.push(tet(0, 1, 2, 5));
                    out.push(tet(0, 1, 5, 4));
                } else {
                    out.push(tet(0, 1, 2, 4));
                    out.push(tet(0, 2, 5, 4));
                }
            }
        }
        out.retain(|c| *c != FanCell::Dropped);
    }

    /// The front faces on the outer quad of prism `t` (outward), without collapsed ones.
    fn prism_faces(s: &Strip, t: u32, p: &[Key; 6]) -> [Option<[Key; 3]>; 2] {
        let (_, d15) = Self::prism_split(s, t, p);
        let tri = |a: usize, b: usize, c: usize| {
            let k = [p[a], p[b], p[c]];
            (k[0] != k[1] && k[1] != k[2] && k[0] != k[2]).then_some(k)
        };
        if d15 {
            [tri(1, 2, 5), tri(1, 5, 4)]
        } else {
            [tri(1, 2, 4), tri(2, 5, 4)]
        }
    }

    /// First layer, in every rebuild pass: the fan cells at the current images; a strip with an
    /// invalid cell stops its moving fanned ends (their whole fans, see
    /// [`FanRun::sync_stops`]), or its moving single end when it has no moving fan.
    pub fn check_cells(&self, front: &Front, img: &[[f64; 3]], moving: &[bool], stops: &mut Vec<(usize, StopReason)>) {
        let mut cells = Vec::new();
        let pos = |k: Key| match k {
            Key::Base(v) => self.surface.points[v as usize],
            Key::Node(n) => img[n as usize],
        };
        for fc in &front.faces {
            let ends: Vec<usize> = fc.iter().map(|n| n.idx()).filter(|&n| self.end_node[n] && moving[n]).collect();
            if ends.len() >= 2 {
                stops.push((ends.iter().copied().max().unwrap_or(0), StopReason::Inverted));
            }
        }
        for s in &self.strips {
            let mut ok = true;
            for t in 0..s.k {
                cells.clear();
                let p = self.prism_keys(s, t, moving, |n| front.node_base[n as usize].0);
                Self::prism_cells(s, t, &p, &mut cells);
                ok &= cells.iter().all(|c| match *c {
                    FanCell::Tet(q) => tet_valid(&q.map(pos)),
                    FanCell::Pyramid(q) => pyramid_valid(&q.map(pos)),
                    FanCell::Invalid => false,
                    FanCell::Dropped => true,
                });
            }
            if ok {
                continue;
            }
            let mut any_fan = false;
            for e in s.ends {
                if let End::Fan { fv, .. } = e {
                    let n0 = self.fan_nodes.row(fv as usize)[0] as usize;
                    if moving[n0] {
                        stops.push((n0, StopReason::Inverted));
                        any_fan = true;
                    }
                }
            }
            if !any_fan {
                for e in s.ends {
                    if let End::Single { node } = e {
                        if moving[node as usize] {
                            stops.push((node as usize, StopReason::Inverted));
                        }
                    }
                }
            }
        }
    }

    /// First layer: the global intersection checks on the unsplit front (each fanned node at
    /// its middle column's image); stops map back to every column of the vertex.
    pub fn check_intersections(
        &self,
        checker: &mut IntersectionChecker,
        img: &[[f64; 3]],
        moving: &[bool],
        stops: &mut Vec<(usize, StopReason)>,
    ) {
        let nn0 = self.front0.num_nodes();
        let mut img0 = img[..nn0].to_vec();
        let mut mov0 = moving[..nn0].to_vec();
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            let mid = row[row.len() / 2] as usize;
            img0[row[0] as usize] = img[mid];
            mov0[row[0] as usize] = moving[mid];
        }
        let mut s0 = Vec::new();
        checker.check_layer(&self.front0, &img0, &mov0, &mut s0);
        for (n, r) in s0 {
            match self.node_fan.get(n).copied() {
                Some(fv) if fv != u32::MAX => {
                    stops.extend(self.fan_nodes.row(fv as usize).iter().map(|&m| (m as usize, r)))
                }
                _ => stops.push((n, r)),
            }
        }
    }

    /// First layer: the wall faces whose cells [`FanRun::commit_cells`] builds (those at a
    /// moving strip-end column).
    pub fn owned_faces(&self, front: &Front, moving: &[bool]) -> Vec<bool> {
        front.faces.iter().map(|fc| fc.iter().any(|n| self.end_node[n.idx()] && moving[n.idx()])).collect()
    }

    /// The first-layer cell of wall face `fc` at the moving strip-end column `s` (local corner
    /// `k`): the face's element with every quad on an edge at `s` split by its diagonal from
    /// `s`'s base vertex (so that it matches the strip tets, see *Ridge ends*): a prism
    /// becomes the pyramid on the opposite quad with apex `s` and the tet `(s, s', y', z')`, a
    /// pyramid with `s` on its base the two tets of that diagonal. Valid whenever the element
    /// is (its validity checks every split).
    fn end_face_cells(
        bot: [VertexId; 3],
        top: [VertexId; 3],
        mv: [bool; 3],
        k: usize,
        mesh: &mut VolumeMesh,
    ) -> [usize; 2] {
        use crate::transition::{element, element_kind, Element};
        match element(element_kind(mv), bot, top) {
            Some(Element::Prism(_)) => {
                let (a, b, c) = (k, (k + 1) % 3, (k + 2) % 3);
                let p = [bot[a], bot[b], bot[c], top[a], top[b], top[c]];
                mesh.pyramids.push([p[1], p[4], p[5], p[2], p[0]]);
                mesh.tets.push([p[0], p[3], p[4], p[5]]);
                [1, 1]
            }
            Some(Element::Pyramid(q)) => match (0..4).find(|&i| q[i] == bot[k]) {
                Some(i) => {
                    let b = |j: usize| q[(i + j) % 4];
                    mesh.tets.push([b(0), b(1), b(2), q[4]]);
                    mesh.tets.push([b(0), b(2), b(3), q[4]]);
                    [2, 0]
                }
                None => {
                    mesh.pyramids.push(q);
                    [0, 1]
                }
            },
            Some(Element::Tet(q)) => {
                mesh.tets.push(q);
                [1, 0]
            }
            None => [0, 0],
        }
    }

    /// First layer, after the commit of the wall cells (`front.node_top` holds the new points):
    /// the fan cells and the cells of the faces of [`FanRun::owned_faces`] (`old_top`: the
    /// tops before the commit).
    pub fn commit_cells(&mut self, front: &Front, mesh: &mut VolumeMesh, moving: &[bool], owned: &[bool]) {
        for (f, fc) in front.faces.iter().enumerate() {
            if !owned[f] {
                continue;
            }
            let bot = fc.map(|n| front.node_base[n.idx()]);
            let top = fc.map(|n| front.node_top[n.idx()]);
            let mv = fc.map(|n| moving[n.idx()]);
            if let Some(k) = (0..3).find(|&k| self.end_node[fc[k].idx()] && mv[k]) {
                Self::end_face_cells(bot, top, mv, k, mesh);
            }
        }
        let mut cells = Vec::new();
        let vid = |k: Key| match k {
            Key::Base(v) => VertexId(v),
            Key::Node(n) => front.node_top[n as usize],
        };
        let (mut tets, mut pyrs, mut min_d, mut sum_d, mut nd) = (0, 0, f64::INFINITY, 0.0, 0);
        for s in &self.strips {
            let mut any = false;
            for t in 0..s.k {
                cells.clear();
                let p = self.prism_keys(s, t, moving, |n| front.node_base[n as usize].0);
                Self::prism_cells(s, t, &p, &mut cells);
                for c in &cells {
                    let d = match *c {
                        FanCell::Tet(q) => {
                            let v = q.map(vid);
                            mesh.tets.push(v);
                            tets += 1;
                            min_dihedral_deg(&v.map(|x| mesh.points[x.idx()]))
                        }
                        FanCell::Pyramid(q) => {
                            let v = q.map(vid);
                            mesh.pyramids.push(v);
                            pyrs += 1;
                            let p = v.map(|x| mesh.points[x.idx()]);
                            min_dihedral_deg(&[p[0], p[1], p[2], p[4]]).min(min_dihedral_deg(&[p[0], p[2], p[3], p[4]]))
                        }
                        FanCell::Invalid | FanCell::Dropped => continue,
                    };
                    any = true;
                    min_d = f64::min(min_d, d);
                    sum_d += d;
                    nd += 1;
                }
            }
            self.built_strips += usize::from(any);
        }
        self.cells = (tets, pyrs, min_d, sum_d, nd);
    }

    /// After the first layer: a fan that did not move merges back into its first column, the
    /// other columns go, the fan faces join the front, the topology and the intersection
    /// checker are rebuilt.
    pub fn finish_first_layer(&mut self, front: &mut Front, moving: &[bool], checker: &mut IntersectionChecker) {
        let nn = front.num_nodes();
        let mut keep = vec![true; nn];
        let mut merge: Vec<u32> = (0..nn as u32).collect();
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            if moving[row[0] as usize] {
                self.built_vertices += 1;
                continue;
            }
            for &n in &row[1..] {
                keep[n as usize] = false;
                merge[n as usize] = row[0];
            }
        }
        for f in front.faces.iter_mut() {
            for n in f.iter_mut() {
                *n = NodeId(merge[n.idx()]);
            }
        }
        // fan faces, keys mapped to nodes: a base key is the vertex's (first) node
        let mut new_faces: Vec<([u32; 3], PatchId)> = Vec::new();
        for s in &self.strips {
            for t in 0..s.k {
                let p = self.prism_keys(s, t, moving, |n| front.node_base[n as usize].0);
                for tri in Self::prism_faces(s, t, &p).into_iter().flatten() {
                    let node = |k: Key| match k {
                        Key::Node(n) => merge[n as usize],
                        Key::Base(v) => front.vertex_node[v as usize].0,
                    };
                    let tn = tri.map(node);
                    if tn[0] != tn[1] && tn[1] != tn[2] && tn[0] != tn[2] {
                        new_faces.push((tn, s.patch));
                    }
                }
            }
        }
        // compact the nodes (order kept: the removed ones never moved, so the points of the
        // remaining ones stay in node order)
        let mut new_id = vec![u32::MAX; nn];
        let mut c = 0u32;
        for i in 0..nn {
            if keep[i] {
                new_id[i] = c;
                c += 1;
            }
        }
        retain_nodes(front, &keep);
        for f in front.faces.iter_mut() {
            for n in f.iter_mut() {
                *n = NodeId(new_id[n.idx()]);
            }
        }
        for v in front.vertex_node.iter_mut() {
            if v.is_some() {
                *v = NodeId(new_id[v.idx()]);
            }
        }
        self.fan_node_final = vec![false; front.num_nodes()];
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            if moving[row[0] as usize] {
                for &n in row {
                    self.fan_node_final[new_id[n as usize] as usize] = true;
                }
            }
        }
        self.fan_faces.clear();
        for (tn, patch) in new_faces {
            let tn = tn.map(|n| new_id[n as usize]);
            self.fan_faces.push(tn);
            front.faces.push(tn.map(NodeId));
            front.face_src.push(FaceId::NONE);
            front.face_patch.push(patch);
        }
        rebuild_topology(front);
        *checker = IntersectionChecker::new(self.surface, self.walls, front, self.proximity);
    }

    /// The fan part of the report, after the march (`columns` of the final front's nodes).
    pub fn stats(&self, front: &Front, points: &[[f64; 3]], columns: &Csr<VertexId>) -> FanStats {
        let (tets, pyrs, min_d, sum_d, nd) = self.cells;
        let (mut np, mut min_rho, mut sum_rho) = (0usize, f64::INFINITY, 0.0);
        for f in &self.fan_faces {
            let l = f.iter().map(|&n| front.node_layer[n as usize]).min().unwrap_or(0) as usize;
            for k in 2..=l {
                let c = |j: usize, kk: usize| points[columns.row(f[j] as usize)[kk].idx()];
                let p = [c(0, k - 1), c(1, k - 1), c(2, k - 1), c(0, k), c(1, k), c(2, k)];
                let rho = strata_mesh::quality::prism_scaled_aspect_ratio(&p);
                np += 1;
                min_rho = min_rho.min(rho);
                sum_rho += rho;
            }
        }
        let mut st = class_layers(front, &self.vertex_class);
        st.fan_vertices = self.built_vertices;
        st.fan_nodes = self.fan_node_final.iter().filter(|&&b| b).count();
        st.fan_strips = self.built_strips;
        st.fan_tets = tets;
        st.fan_pyramids = pyrs;
        st.fan_min_dihedral_deg = if nd > 0 { min_d } else { 0.0 };
        st.fan_mean_min_dihedral_deg = if nd > 0 { sum_d / nd as f64 } else { 0.0 };
        st.fan_prisms = np;
        st.fan_prism_min_rho = if np > 0 { min_rho } else { 0.0 };
        st.fan_prism_mean_rho = if np > 0 { sum_rho / np as f64 } else { 0.0 };
        st
    }
}

/// The layers of the ridge, ridge-end and corner vertices (a vertex's layers are the fewest of
/// its columns).
pub fn class_layers(front: &Front, class: &[RidgeClass]) -> FanStats {
    let mut layers = vec![u32::MAX; class.len()];
    for (n, v) in front.node_base.iter().enumerate() {
        layers[v.idx()] = layers[v.idx()].min(front.node_layer[n]);
    }
    let summary = |c: RidgeClass| {
        let ls: Vec<u32> =
            class.iter().zip(&layers).filter(|(k, &l)| **k == c && l != u32::MAX).map(|(_, &l)| l).collect();
        let n = ls.len();
        (n, ls.iter().copied().min().unwrap_or(0), ls.iter().map(|&l| l as f64).sum::<f64>() / n.max(1) as f64)
    };
    FanStats {
        ridge_layers: summary(RidgeClass::Ridge),
        ridge_end_layers: summary(RidgeClass::RidgeEnd),
        corner_layers: summary(RidgeClass::Corner),
        ..Default::default()
    }
}

/// A tet with four distinct keys, else nothing.
fn collapse_tet(q: [Key; 4]) -> FanCell {
    for a in 0..4 {
        for b in a + 1..4 {
            if q[a] == q[b] {
                return FanCell::Dropped;
            }
        }
    }
    FanCell::Tet(q)
}

/// A pyramid with five distinct keys; with one collapsed base edge the tet of the other
/// corners (same orientation: it is one of the base splits); flatter ones are dropped.
fn collapse_pyramid(q: [Key; 5]) -> FanCell {
    let mut distinct = 0;
    for a in 0..5 {
        if (0..a).all(|b| q[b] != q[a]) {
            distinct += 1;
        }
    }
    match distinct {
        5 => FanCell::Pyramid(q),
        4 => {
            let apex_free = (0..4).all(|b| q[b] != q[4]);
            match (0..4).find(|&i| q[i] == q[(i + 1) % 4]) {
                Some(i) if apex_free => FanCell::Tet([q[(i + 1) % 4], q[(i + 2) % 4], q[(i + 3) % 4], q[4]]),
                _ => FanCell::Invalid,
            }
        }
        _ => FanCell::Dropped,
    }
}

/// Spherical linear interpolation between unit vectors (angle below 180°).
fn slerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    let om = dot(a, b).clamp(-1.0, 1.0).acos();
    if om < 1e-9 {
        return a;
    }
    let (wa, wb) = (((1.0 - s) * om).sin() / om.sin(), (s * om).sin() / om.sin());
    normalize([wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2]]).unwrap_or(a)
}

/// Smallest dihedral angle (deg) of a tetrahedron.
pub fn min_dihedral_deg(p: &[[f64; 3]; 4]) -> f64 {
    let faces = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
    let n: Vec<[f64; 3]> = faces.iter().map(|f| tri_normal(p[f[0]], p[f[1]], p[f[2]])).collect();
    let mut m = 180.0f64;
    for a in 0..4 {
        for b in a + 1..4 {
            let ang = 180.0 - dot(n[a], n[b]).clamp(-1.0, 1.0).acos().to_degrees();
            m = m.min(ang);
        }
    }
    m
}

/// Appends a node that copies node `i`'s state (same base, position, layer); returns its id.
fn append_node_like(front: &mut Front, i: usize) -> u32 {
    let id = front.num_nodes() as u32;
    front.node_base.push(front.node_base[i]);
    front.node_top.push(front.node_top[i]);
    front.node_pos.push(front.node_pos[i]);
    front.node_dir.push(front.node_dir[i]);
    front.node_step.push(front.node_step[i]);
    front.node_h0.push(front.node_h0[i]);
    front.node_layer.push(front.node_layer[i]);
    front.node_state.push(front.node_state[i]);
    front.node_class.push(front.node_class[i]);
    id
}

/// Keeps the nodes with `keep[i]` in order (their per-node arrays; faces are remapped by the
/// caller).
fn retain_nodes(front: &mut Front, keep: &[bool]) {
    fn r<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
        let mut k = 0;
        v.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }
    r(&mut front.node_base, keep);
    r(&mut front.node_top, keep);
    r(&mut front.node_pos, keep);
    r(&mut front.node_dir, keep);
    r(&mut front.node_step, keep);
    r(&mut front.node_h0, keep);
    r(&mut front.node_layer, keep);
    r(&mut front.node_state, keep);
    r(&mut front.node_class, keep);
}

/// Recomputes the front's faces around each node, neighbours and face adjacency from
/// `front.faces` (an edge pairs the two faces that traverse it in opposite senses; an edge
/// used once, or otherwise, has no neighbour).
pub(crate) fn rebuild_topology(front: &mut Front) {
    let nn = front.num_nodes();
    let faces = &front.faces;
    front.node_faces =
        Csr::from_pairs(nn, faces.iter().enumerate().flat_map(|(f, t)| t.iter().map(move |n| (n.idx(), f as u32))));
    let mut nbrs: Csr<NodeId> = Csr::new();
    let mut row: Vec<NodeId> = Vec::with_capacity(32);
    for i in 0..nn {
        row.clear();
        for &f in front.node_faces.row(i) {
            row.extend(faces[f as usize].iter().copied().filter(|n| n.idx() != i));
        }
        row.sort_unstable();
        row.dedup();
        nbrs.push_row(&row);
    }
    front.node_nbrs = nbrs;
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * faces.len());
    for (f, t) in faces.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e].0, t[(e + 1) % 3].0);
            edges.push((a.min(b), a.max(b), f as u32, e as u8));
        }
    }
    edges.sort_unstable();
    let mut adj = vec![[u32::MAX; 3]; faces.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j == i + 2 {
            let (g0, g1) = (edges[i], edges[i + 1]);
            let fwd = |g: (u32, u32, u32, u8)| faces[g.2 as usize][g.3 as usize].0 == g.0;
            if fwd(g0) != fwd(g1) {
                adj[g0.2 as usize][g0.3 as usize] = 3 * g1.2 + g1.3 as u32;
                adj[g1.2 as usize][g1.3 as usize] = 3 * g0.2 + g0.3 as u32;
            }
        }
        i = j;
    }
    front.face_adj = adj;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generate_layers, LayerOutput, LayerParams};
    use strata_mesh::check::check_volume;
    use strata_mesh::shapes::box_surface;
    use strata_mesh::{BoundaryKind, Patch};

    fn fan_params(h0: f64, n: u32) -> LayerParams {
        let mut p = LayerParams { first_height: Some(h0), num_layers: n, ..Default::default() };
        p.tuning.fans = true;
        p
    }

    /// The layer region (cells, wall triangles under moved columns, every moved cap face) is
    /// a valid, conforming, closed mesh by the strata-mesh checker (exact orient3d on every
    /// sub-tetrahedron), and the cap is a closed, consistently oriented surface.
    fn assert_valid(name: &str, s: &SurfaceMesh, out: &LayerOutput) {
        let mut m = out.mesh.clone();
        m.bnd_tris.clear();
        m.bnd_tri_patch.clear();
        m.patches.push(Patch::new("cap", BoundaryKind::Farfield));
        let cap_patch = PatchId((m.patches.len() - 1) as u32);
        let nw = s.tris.len();
        for (i, w) in s.tris.iter().enumerate() {
            let c = out.cap.tris[i];
            if c != *w {
                m.bnd_tris.push(*w);
                m.bnd_tri_patch.push(s.tri_patch[i]);
                m.bnd_tris.push([c[0], c[2], c[1]]);
                m.bnd_tri_patch.push(cap_patch);
            }
        }
        for c in &out.cap.tris[nw..nw + out.num_fan_faces] {
            m.bnd_tris.push([c[0], c[2], c[1]]);
            m.bnd_tri_patch.push(cap_patch);
        }
        let r = check_volume(&m);
        assert!(r.is_valid(), "{name}: {r}");
        let cr = strata_mesh::check::check_surface(&out.cap);
        assert!(cr.is_closed_manifold(), "{name}: cap {cr:?}");
    }

    #[test]
    fn box_edges_and_corners() {
        let s = box_surface([0.0; 3], [1.0; 3], 6);
        let out = generate_layers(&s, &[true], &fan_params(1e-3, 5)).unwrap();
        let f = &out.stats.fans;
        eprintln!("{f:?} {:?}", out.stats.stop_reason_counts);
        assert_valid("box", &s, &out);
        // 12 edges with 5 inner vertices each; K = 3 (90° in steps of at most 30°)
        assert_eq!(f.fan_vertices, 60);
        assert_eq!(f.fan_nodes, 60 * 4);
        assert_eq!(out.stats.full_layer_fraction, 1.0);
    }
}
