//! The marching front: the paper's node list `L_n` and face list `L_f` (Ye et al. 2020, §4.1)
//! as struct-of-arrays.
//!
//! A front node is one column of the boundary layer. Today every wall vertex owns exactly one
//! node; the arrays are indexed by [`NodeId`], not by vertex, so that a surface vertex can later
//! own several columns (multi-normals at ridges, algorithms.md §3) without changing the march.
//! The front topology (faces around a node, neighbour nodes, face adjacency) is built once from
//! the wall triangles and never changes: a front face always maps to exactly one face
//! (algorithms.md §5.1, §5.8).

use strata_mesh::{Csr, FaceId, NodeId, PatchId, SurfaceMesh, VertexId};

use crate::error::LayerError;

/// Why a node stopped marching. Stopping is data for the report, not an error.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum StopReason {
    /// Criterion 1: the maximum layer count was reached (the normal outcome).
    MaxLayers,
    /// Isotropic transition: the next layer would be thicker than the local front spacing.
    Transition,
    /// Criterion 2: an element at the node would be inverted (ρ(p) < 0 or a non-positive
    /// sub-tetrahedron).
    Inverted,
    /// §5.4: an element at the node has ρ below the removal threshold (0.1).
    Quality,
    /// Criterion 3: a new front face at the node intersects the front or the non-wall boundary,
    /// or its marching segment sweeps through a face.
    Intersection,
    /// Proximity: the new point would come too close to a non-incident front face.
    Proximity,
    /// Criterion 4: a neighbour stopped an earlier layer (layer counts differ by ≤ 1).
    LayerJump,
    /// §1.2: no visible marching direction exists (and multi-normals are not available yet).
    NoVisibleDirection,
    /// The node lies on a wall edge shared with a non-wall boundary that is not planar, or on
    /// three or more planes (nodes next to planar non-wall patches march in the plane,
    /// [`crate::planes`]).
    Boundary,
    /// A manifold face of the node is degenerate (zero area).
    DegenerateFace,
    /// The non-manifold repair stopped the node.
    NonManifold,
    /// A per-node layer limit given by the caller was reached (the pipeline lowers the limit
    /// of the nodes of a cap face the tet fill could not recover, then marches again).
    Limited,
}

impl StopReason {
    /// All reasons, in report order.
    pub const ALL: [StopReason; 12] = [
        StopReason::MaxLayers,
        StopReason::Transition,
        StopReason::Inverted,
        StopReason::Quality,
        StopReason::Intersection,
        StopReason::Proximity,
        StopReason::LayerJump,
        StopReason::NoVisibleDirection,
        StopReason::Boundary,
        StopReason::DegenerateFace,
        StopReason::NonManifold,
        StopReason::Limited,
    ];
    /// Report key (snake case).
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::MaxLayers => "max_layers",
            StopReason::Transition => "transition",
            StopReason::Inverted => "inverted",
            StopReason::Quality => "quality",
            StopReason::Intersection => "intersection",
            StopReason::Proximity => "proximity",
            StopReason::LayerJump => "layer_jump",
            StopReason::NoVisibleDirection => "no_visible_direction",
            StopReason::Boundary => "boundary",
            StopReason::DegenerateFace => "degenerate_face",
            StopReason::NonManifold => "non_manifold",
            StopReason::Limited => "limited",
        }
    }
    /// Index into [`StopReason::ALL`].
    pub fn index(self) -> usize {
        StopReason::ALL.iter().position(|&r| r == self).unwrap_or(0)
    }
}

/// State of a front node.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub enum NodeState {
    /// Still marching.
    Active,
    /// Stopped for good.
    Stopped(StopReason),
}

/// Geometric class of a front node (algorithms.md §1.1).
#[derive(Copy, Clone, PartialEq, Eq, Debug, Default)]
pub enum NodeClass {
    /// All manifold normals within the flat angle, or mean fluid angle within tolerance of 180°.
    #[default]
    Flat,
    /// Mean fluid angle above 180° + δ (outside edge of a box).
    Convex,
    /// Mean fluid angle below 180° − δ (inside corner).
    Concave,
    /// Both convex and concave incident edges (saddle).
    Saddle,
}

/// The front, struct-of-arrays.
#[derive(Clone, Debug)]
pub struct Front {
    /// Surface vertex each node's column grows from.
    pub node_base: Vec<VertexId>,
    /// Current top vertex of each column (an id into the output points).
    pub node_top: Vec<VertexId>,
    /// Current position of each node (= output point of `node_top`).
    pub node_pos: Vec<[f64; 3]>,
    /// Unit marching direction for the current layer.
    pub node_dir: Vec<[f64; 3]>,
    /// Marching distance for the current layer.
    pub node_step: Vec<f64>,
    /// First-layer height of each node (h0, lowered by the gap rule).
    pub node_h0: Vec<f64>,
    /// Growth ratio μ of each node's stack when per-vertex values are given
    /// ([`crate::LayerParams::vertex_growth`]); empty: the global μ everywhere. See
    /// [`Front::growth`].
    pub node_growth: Vec<f64>,
    /// Factor (≤ 1) on the heights of each node's remaining layers after it was squeezed
    /// before a collision stop ([`crate::squeeze`]); empty: 1 everywhere. See
    /// [`Front::squeeze`].
    pub node_squeeze: Vec<f64>,
    /// Layers completed.
    pub node_layer: Vec<u32>,
    /// Active or stopped (with the reason).
    pub node_state: Vec<NodeState>,
    /// Geometric class in the current layer.
    pub node_class: Vec<NodeClass>,
    /// Front faces (normal into the fluid), as node triples.
    pub faces: Vec<[NodeId; 3]>,
    /// Source wall triangle of each front face.
    pub face_src: Vec<FaceId>,
    /// Patch of each front face.
    pub face_patch: Vec<PatchId>,
    /// Across local edge `e = (v[e], v[(e+1)%3])` of each face: the neighbouring face and its
    /// local edge, packed `3*g + e'`.
    pub face_adj: Vec<[u32; 3]>,
    /// Front faces around each node.
    pub node_faces: Csr<u32>,
    /// Neighbour nodes (joined by a front edge), sorted.
    pub node_nbrs: Csr<NodeId>,
    /// Node of each surface vertex (`NodeId::NONE` off the wall).
    pub vertex_node: Vec<NodeId>,
}

impl Front {
    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.node_base.len()
    }
    /// Number of front faces.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }
    /// True while node `n` marches.
    #[inline]
    pub fn is_active(&self, n: usize) -> bool {
        self.node_state[n] == NodeState::Active
    }
    /// The growth ratio of node `n`'s stack: its own if per-vertex values are set, else `global`.
    #[inline]
    pub fn growth(&self, n: usize, global: f64) -> f64 {
        self.node_growth.get(n).copied().unwrap_or(global)
    }

    /// The factor on node `n`'s layer heights from squeezing ([`crate::squeeze`]), 1 when
    /// it was never squeezed.
    #[inline]
    pub fn squeeze(&self, n: usize) -> f64 {
        self.node_squeeze.get(n).copied().unwrap_or(1.0)
    }

    /// Stops node `n` (no-op when already stopped).
    #[inline]
    pub fn stop(&mut self, n: usize, r: StopReason) {
        if self.node_state[n] == NodeState::Active {
            self.node_state[n] = NodeState::Stopped(r);
        }
    }

    /// Builds the front from the wall triangles (`walls[patch]`), checking the input.
    /// Nodes on wall edges shared with a non-wall triangle start stopped ([`StopReason::Boundary`]);
    /// [`crate::planes::SlipPlanes::build`] re-activates those that can march in a plane.
    pub fn build(surface: &SurfaceMesh, walls: &[bool], h0: f64) -> Result<Front, LayerError> {
        let np = surface.points.len();
        for (i, p) in surface.points.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(LayerError::NonFiniteCoordinate { vertex: i as u32 });
            }
        }
        let is_wall = |f: usize| walls[surface.tri_patch[f].idx()];
        for (f, t) in surface.tris.iter().enumerate() {
            let ok = t.iter().all(|v| v.idx() < np)
                && t[0] != t[1]
                && t[1] != t[2]
                && t[0] != t[2]
                && surface.tri_patch.get(f).is_some_and(|p| p.idx() < walls.len());
            if !ok {
                return Err(LayerError::MalformedTriangle { tri: f as u32 });
            }
        }
        // Nodes and faces.
        let mut vertex_node = vec![NodeId::NONE; np];
        let mut node_base = Vec::new();
        let mut faces = Vec::new();
        let mut face_src = Vec::new();
        let mut face_patch = Vec::new();
        for (f, t) in surface.tris.iter().enumerate() {
            if !is_wall(f) {
                continue;
            }
            let mut fn_ = [NodeId::NONE; 3];
            for k in 0..3 {
                let v = t[k].idx();
                if !vertex_node[v].is_some() {
                    vertex_node[v] = NodeId::from_idx(node_base.len());
                    node_base.push(t[k]);
                }
                fn_[k] = vertex_node[v];
            }
            faces.push(fn_);
            face_src.push(FaceId::from_idx(f));
            face_patch.push(surface.tri_patch[f]);
        }
        if faces.is_empty() {
            return Err(LayerError::NoWall);
        }
        let nn = node_base.len();
        // Edge table over all surface triangles: (min, max, tri, local edge), sorted. A
        // counting sort on the smaller vertex, then a sort of each (short) row by the rest:
        // the order of one sort of the whole table (the entries are distinct).
        let by_min = Csr::from_pairs(
            np,
            surface.tris.iter().enumerate().flat_map(|(f, t)| {
                (0..3).map(move |e| {
                    let (a, b) = (t[e].0, t[(e + 1) % 3].0);
                    (a.min(b) as usize, (a.max(b), f as u32, e as u8))
                })
            }),
        );
        let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(by_min.data.len());
        let mut row: Vec<(u32, u32, u8)> = Vec::with_capacity(16);
        for a in 0..np {
            row.clear();
            row.extend_from_slice(by_min.row(a));
            row.sort_unstable();
            edges.extend(row.iter().map(|&(b, f, e)| (a as u32, b, f, e)));
        }
        // Map surface triangle -> front face index.
        let mut tri_face = vec![u32::MAX; surface.tris.len()];
        for (i, s) in face_src.iter().enumerate() {
            tri_face[s.idx()] = i as u32;
        }
        let mut face_adj = vec![[u32::MAX; 3]; faces.len()];
        let mut boundary_vertex = vec![false; np];
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
                j += 1;
            }
            let group = &edges[i..j];
            let nwall = group.iter().filter(|g| is_wall(g.2 as usize)).count();
            if nwall > 0 {
                let (a, b) = (group[0].0, group[0].1);
                if group.len() != 2 {
                    return Err(LayerError::NonManifoldWallEdge { a, b, count: group.len() as u32 });
                }
                // consistent orientation: the two triangles traverse the edge in opposite senses
                let dir = |g: &(u32, u32, u32, u8)| surface.tris[g.2 as usize][g.3 as usize].0 == a;
                if dir(&group[0]) == dir(&group[1]) {
                    return Err(LayerError::NonManifoldWallEdge { a, b, count: 2 });
                }
                if nwall == 2 {
                    let (f0, e0) = (tri_face[group[0].2 as usize], group[0].3 as u32);
                    let (f1, e1) = (tri_face[group[1].2 as usize], group[1].3 as u32);
                    face_adj[f0 as usize][e0 as usize] = 3 * f1 + e1;
                    face_adj[f1 as usize][e1 as usize] = 3 * f0 + e0;
                } else {
                    boundary_vertex[a as usize] = true;
                    boundary_vertex[b as usize] = true;
                }
            }
            i = j;
        }
        // A wall vertex that touches a non-wall triangle only at a vertex is also a boundary node.
        for (f, t) in surface.tris.iter().enumerate() {
            if !is_wall(f) {
                for v in t {
                    boundary_vertex[v.idx()] = true;
                }
            }
        }
        let node_faces =
            Csr::from_pairs(nn, faces.iter().enumerate().flat_map(|(f, t)| t.iter().map(move |n| (n.idx(), f as u32))));
        // the neighbours of a node are the other corners of its faces, sorted, each once
        let mut node_nbrs: Csr<NodeId> = Csr::new();
        let mut row: Vec<NodeId> = Vec::with_capacity(32);
        for i in 0..nn {
            row.clear();
            for &f in node_faces.row(i) {
                row.extend(faces[f as usize].iter().copied().filter(|n| n.idx() != i));
            }
            row.sort_unstable();
            row.dedup();
            node_nbrs.push_row(&row);
        }
        let node_pos: Vec<[f64; 3]> = node_base.iter().map(|v| surface.points[v.idx()]).collect();
        let node_state = node_base
            .iter()
            .map(
                |v| if boundary_vertex[v.idx()] { NodeState::Stopped(StopReason::Boundary) } else { NodeState::Active },
            )
            .collect();
        Ok(Front {
            node_top: node_base.clone(),
            node_base,
            node_pos,
            node_dir: vec![[0.0; 3]; nn],
            node_step: vec![0.0; nn],
            node_h0: vec![h0; nn],
            node_squeeze: Vec::new(),
            node_growth: Vec::new(),
            node_layer: vec![0; nn],
            node_state,
            node_class: vec![NodeClass::Flat; nn],
            faces,
            face_src,
            face_patch,
            face_adj,
            node_faces,
            node_nbrs,
            vertex_node,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::{box_surface, icosphere};

    /// The neighbour lists are those of one sort of both directions of every face edge.
    #[test]
    fn node_neighbours_are_the_sorted_edge_table() {
        use strata_mesh::shapes::l_block;
        for s in [box_surface([0.0; 3], [1.0; 3], 5), icosphere(2), l_block()] {
            let f = Front::build(&s, &[true], 1e-3).unwrap();
            let mut nb: Vec<(usize, NodeId)> = Vec::new();
            for t in &f.faces {
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    nb.push((a.idx(), b));
                    nb.push((b.idx(), a));
                }
            }
            nb.sort_unstable();
            nb.dedup();
            let want = Csr::from_pairs(f.num_nodes(), nb.iter().copied());
            assert_eq!(f.node_nbrs.num_rows(), want.num_rows());
            for i in 0..f.num_nodes() {
                assert_eq!(f.node_nbrs.row(i), want.row(i), "node {i}");
            }
        }
    }

    /// The front's adjacency is the one of a plain sort of the edge table: every interior edge
    /// pairs two faces that share it, traversed in opposite senses, both ways.
    #[test]
    fn face_adjacency_is_symmetric_and_shares_the_edge() {
        for s in [box_surface([0.0; 3], [1.0; 3], 5), icosphere(2)] {
            let f = Front::build(&s, &[true], 1e-3).unwrap();
            for (g, t) in f.faces.iter().enumerate() {
                for e in 0..3 {
                    let adj = f.face_adj[g][e];
                    assert_ne!(adj, u32::MAX, "closed surface: face {g} edge {e}");
                    let (h, eh) = ((adj / 3) as usize, (adj % 3) as usize);
                    assert_eq!(f.face_adj[h][eh], 3 * g as u32 + e as u32);
                    let u = f.faces[h];
                    assert_eq!((t[e], t[(e + 1) % 3]), (u[(eh + 1) % 3], u[eh]));
                }
            }
        }
    }
}
