//! Slip planes: layers that march inside a plane where a wall meets a planar non-wall patch
//! (algorithms.md §6.1, §6.3; Ye et al. 2020 §3 Step 4 and §5).
//!
//! A wall node on a wall edge shared with a triangle of a *planar* non-wall patch (a symmetry
//! plane, and likewise a planar inviscid wall, farfield, inflow or outflow patch) is a
//! constrained node:
//!
//! * its direction is the one of its wall faces only (the front holds only wall faces),
//!   projected into the plane; when that is not visible, the middle of the visibility arc of
//!   the 1D in-plane problem `d(θ) = cos θ e1 + sin θ e2` ([`in_plane_direction`]);
//! * a node on two planes marches along their intersection line, the sign chosen visible;
//! * after smoothing the direction is projected again (and the pre-smoothing one kept when the
//!   projection is no longer visible);
//! * its image is put on the plane exactly: for an axis-aligned plane the plane coordinate is
//!   copied (bit-exact, so every band point has the patch's coordinate); for a general plane the
//!   image is projected onto it (`x − (n·x − d) n`, exact only up to rounding).
//!
//! A node on a wall edge shared with a non-planar non-wall patch, or on three or more planes,
//! keeps stopping with [`StopReason::Boundary`].
//!
//! The lateral faces of the layer cells over the wall edges on a plane (quads of prisms,
//! triangles of pyramids and tets closing stopped columns) are boundary faces of the layer
//! mesh with the plane's patch: the **band** ([`PlaneBand`]). The gap rays and the global
//! intersection checks leave the plane triangles out (layers slide along them); instead the
//! band is checked in 2D on the plane, exactly (orient2d on the two coordinates that are not
//! the plane's dominant axis): the outer polyline of the band (the new edges over the wall
//! edges on the plane) must not cross itself, the in-plane marching segments of other nodes,
//! the band's committed outer polyline (a fold over the band) or the outer boundary of the
//! plane patch; a node at the end of an outer boundary edge along
//! an intersection line must stay within [`LINE_EDGE_SHARE`] of that edge. The nodes of a
//! crossing stop with [`StopReason::Intersection`].

use strata_mesh::geom::{add, cross, dot, normalize, scale, sub};
pub use strata_mesh::plane::{patch_plane, plane_of_points, Plane};
use strata_mesh::{NodeId, PatchId, SurfaceMesh, VertexId, VolumeMesh};
use strata_predicates::{orient2d, Sign};

use crate::classify::FrontGeometry;
use crate::directions::min_dot;
use crate::front::{Front, NodeState, StopReason};

/// Largest share of an outer boundary edge of a plane (an edge along the intersection line of
/// two planes, starting at a node that marches along that line) that the node's column may
/// cover: the rest stays for the re-meshed plane triangles at its end.
pub const LINE_EDGE_SHARE: f64 = 0.5;

/// The in-plane direction of a node with face normals `normals` on the plane with unit normal
/// `n` (algorithms.md §6.1): the projection of the normals' mean when its visibility sine
/// (`min_dot`) reaches `sin_margin`, otherwise the middle of the arc of in-plane directions
/// `d(θ) = cos θ e1 + sin θ e2` seeing every face (`e1` the projected mean, `e2 = n × e1`;
/// face `k` sees `d(θ)` on the open half circle around `atan2(n_k·e2, n_k·e1)`). Returns the
/// direction and its `min_dot`, or `None` when no in-plane direction reaches `sin_margin`.
pub fn in_plane_direction(normals: &[[f64; 3]], n: [f64; 3], sin_margin: f64) -> Option<([f64; 3], f64)> {
    let mean = normals.iter().fold([0.0; 3], |s, v| add(s, *v));
    let e1 = normalize(sub(mean, scale(n, dot(n, mean))))?;
    let md = min_dot(e1, normals);
    if md >= sin_margin {
        return Some((e1, md));
    }
    let e2 = cross(n, e1);
    let half = std::f64::consts::FRAC_PI_2;
    let (mut lo, mut hi) = (-std::f64::consts::PI, std::f64::consts::PI);
    for v in normals {
        let (a, b) = (dot(*v, e1), dot(*v, e2));
        if a == 0.0 && b == 0.0 {
            // a face normal along the plane normal sees every in-plane direction edge-on
            return None;
        }
        let phi = b.atan2(a);
        lo = lo.max(phi - half);
        hi = hi.min(phi + half);
    }
    if lo >= hi {
        return None;
    }
    let th = 0.5 * (lo + hi);
    let d = normalize(add(scale(e1, th.cos()), scale(e2, th.sin())))?;
    let md = min_dot(d, normals);
    (md >= sin_margin).then_some((d, md))
}

/// The direction along the intersection line of two planes (unit normals `n1`, `n2`) that
/// sees the faces `normals` best, with its `min_dot`; `None` when the planes are parallel or
/// neither sense reaches `sin_margin`.
pub fn line_direction(normals: &[[f64; 3]], n1: [f64; 3], n2: [f64; 3], sin_margin: f64) -> Option<([f64; 3], f64)> {
    let l = normalize(cross(n1, n2))?;
    let (a, b) = (min_dot(l, normals), min_dot(scale(l, -1.0), normals));
    let (d, md) = if a >= b { (l, a) } else { (scale(l, -1.0), b) };
    (md >= sin_margin).then_some((d, md))
}

/// A wall edge on a plane: local edge `edge` of front face `face`, on plane `plane`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PlaneEdge {
    face: u32,
    edge: u8,
    plane: u32,
}

/// The band of one plane patch after the march: its faces (in the layer mesh's boundary lists,
/// with the plane's patch) and the boundary of the plane region the layers leave.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneBand {
    /// The plane's patch.
    pub patch: PatchId,
    /// The plane.
    pub plane: Plane,
    /// The normal of the patch's triangles (into the fluid), unit: the re-meshed triangles
    /// take this orientation.
    pub fluid_normal: [f64; 3],
    /// Indices into the layer mesh's `bnd_quads` of the band quads (prism sides).
    pub quads: Vec<u32>,
    /// Indices into the layer mesh's `bnd_tris` of the band triangles (pyramid and tet sides).
    pub tris: Vec<u32>,
    /// The boundary of the plane region left by the layers, as edges of mesh points (any
    /// orientation, each once): the band's outer polylines (the top edges of the columns over
    /// the wall edges on the plane, the wall edge itself where neither column moved) and the
    /// patch's own boundary edges that are not on walls, where an edge along an intersection
    /// line starting at a marching node starts at that node's column top instead.
    pub boundary_edges: Vec<[VertexId; 2]>,
    /// Nodes on this plane (columns of the band).
    pub num_nodes: usize,
}

/// The slip-plane constraints of a front (see the module doc).
#[derive(Clone, Debug, Default)]
pub struct SlipPlanes {
    /// The planes (one per planar non-wall patch that shares an edge with a wall).
    planes: Vec<(PatchId, Plane, [f64; 3])>,
    /// Per node the planes it is on (`u32::MAX`: none), for the constrained nodes.
    node_planes: Vec<[u32; 2]>,
    /// The constrained nodes, ascending.
    nodes: Vec<u32>,
    /// The wall edges on a plane.
    edges: Vec<PlaneEdge>,
    /// Per plane: the patch's boundary edges not on walls (surface vertex ids).
    outer: Vec<Vec<[VertexId; 2]>>,
    /// Per constrained line node and plane: `(node, plane, far end)` of the outer boundary
    /// edge along the intersection line starting at the node's vertex.
    line_edges: Vec<(u32, u32, VertexId)>,
    /// Per constrained node (indexed like `nodes`): its direction before smoothing.
    pre_smooth: Vec<[f64; 3]>,
    /// Tops of the constrained nodes before a commit (indexed by node, only those set).
    old_top: Vec<VertexId>,
    /// Band faces so far, per plane: `(quad?, index)` into the mesh's boundary lists.
    band: Vec<Vec<(bool, u32)>>,
}

/// Sorted `(min, max, patch)` rows: the patch of a non-wall triangle on each edge.
type EdgePatches = Vec<(u32, u32, PatchId)>;

/// Patch of the non-wall triangle across each wall edge on the boundary of the wall, and the
/// non-wall patches at each vertex: sorted `(min, max, patch)` and `(vertex, patch)` tables.
fn non_wall_tables(surface: &SurfaceMesh, walls: &[bool]) -> (EdgePatches, Vec<(u32, PatchId)>) {
    let mut edges = Vec::new();
    let mut at_vertex = Vec::new();
    for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
        if walls[p.idx()] {
            continue;
        }
        for e in 0..3 {
            let (a, b) = (t[e].0, t[(e + 1) % 3].0);
            edges.push((a.min(b), a.max(b), *p));
            at_vertex.push((t[e].0, *p));
        }
    }
    edges.sort_unstable();
    at_vertex.sort_unstable();
    at_vertex.dedup();
    (edges, at_vertex)
}

impl SlipPlanes {
    /// Finds the slip planes of `surface` next to the walls of `front` and re-activates the
    /// nodes that can march in them (those [`Front::build`] stopped with
    /// [`StopReason::Boundary`] whose non-wall patches are all planar, on at most two distinct
    /// planes that are not parallel).
    pub fn build(surface: &SurfaceMesh, walls: &[bool], front: &mut Front) -> SlipPlanes {
        let nn = front.num_nodes();
        let (edge_patch, at_vertex) = non_wall_tables(surface, walls);
        let mut out = SlipPlanes { node_planes: vec![[u32::MAX; 2]; nn], ..Default::default() };
        // the planar patches touching a wall node
        let mut plane_of_patch: Vec<Option<u32>> = vec![None; surface.patches.len()];
        let mut touches = vec![false; surface.patches.len()];
        for &(v, p) in &at_vertex {
            touches[p.idx()] |= front.vertex_node[v as usize].is_some();
        }
        for p in (0..touches.len()).filter(|&p| touches[p]).map(PatchId::from_idx) {
            if let Some(pl) = patch_plane(surface, p) {
                let fluid = patch_fluid_normal(surface, p, &pl);
                plane_of_patch[p.idx()] = Some(out.planes.len() as u32);
                out.planes.push((p, pl, fluid));
            }
        }
        if out.planes.is_empty() {
            return out;
        }
        // the nodes: every non-wall patch at the vertex planar, at most two distinct planes
        for i in 0..nn {
            if front.node_state[i] != NodeState::Stopped(StopReason::Boundary) {
                continue;
            }
            let v = front.node_base[i].0;
            let lo = at_vertex.partition_point(|x| x.0 < v);
            let hi = at_vertex.partition_point(|x| x.0 <= v);
            let mut planes: Vec<u32> = Vec::new();
            let mut ok = hi > lo;
            for &(_, p) in &at_vertex[lo..hi] {
                match plane_of_patch[p.idx()] {
                    Some(k) => {
                        let pk = out.planes[k as usize].1;
                        if !planes.iter().any(|&j| out.planes[j as usize].1.same_as(&pk)) {
                            planes.push(k);
                        }
                    }
                    None => ok = false,
                }
            }
            if !ok || planes.len() > 2 {
                continue;
            }
            if planes.len() == 2 {
                let (a, b) = (out.planes[planes[0] as usize].1, out.planes[planes[1] as usize].1);
                if normalize(cross(a.normal, b.normal)).is_none() {
                    continue;
                }
            }
            out.node_planes[i] = [planes[0], planes.get(1).copied().unwrap_or(u32::MAX)];
            out.nodes.push(i as u32);
            front.node_state[i] = NodeState::Active;
        }
        // the wall edges on a plane (a front edge without a wall neighbour whose non-wall
        // triangle lies on a plane)
        for (f, (t, adj)) in front.faces.iter().zip(&front.face_adj).enumerate() {
            for e in 0..3 {
                if adj[e] != u32::MAX {
                    continue;
                }
                let (a, b) = (front.node_base[t[e].idx()].0, front.node_base[t[(e + 1) % 3].idx()].0);
                let key = (a.min(b), a.max(b));
                let k = edge_patch.partition_point(|x| (x.0, x.1) < key);
                if let Some(&(_, _, p)) = edge_patch.get(k).filter(|x| (x.0, x.1) == key) {
                    if let Some(pl) = plane_of_patch[p.idx()] {
                        out.edges.push(PlaneEdge { face: f as u32, edge: e as u8, plane: pl });
                    }
                }
            }
        }
        out.outer = out.planes.iter().map(|(p, _, _)| patch_outer_edges(surface, walls, *p)).collect();
        out.line_edges = out.find_line_edges(front, &edge_patch);
        out.pre_smooth = vec![[0.0; 3]; out.nodes.len()];
        out.old_top = vec![VertexId::NONE; nn];
        out.band = vec![Vec::new(); out.planes.len()];
        out
    }

    /// The patch mask of the plane patches the layers slide along (those with a constrained
    /// node): their triangles are left out of the gap rays, the intersection checks and the
    /// cap (the re-meshed plane replaces them, [`PlaneBand`]).
    pub fn patch_mask(&self, num_patches: usize) -> Vec<bool> {
        let mut m = vec![false; num_patches];
        for &i in &self.nodes {
            for k in self.node_planes[i as usize] {
                if k != u32::MAX {
                    m[self.planes[k as usize].0.idx()] = true;
                }
            }
        }
        m
    }

    /// Whether there is any constrained node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// For each line node (on two planes) and each of its planes: the outer boundary edge of
    /// that plane from the node's vertex along the intersection line, i.e. the one shared with
    /// a triangle of the other plane's patch (found in the table of non-wall edges, exactly),
    /// and its other end.
    fn find_line_edges(&self, front: &Front, edge_patch: &EdgePatches) -> Vec<(u32, u32, VertexId)> {
        let mut out = Vec::new();
        for &i in &self.nodes {
            let [a, b] = self.node_planes[i as usize];
            if b == u32::MAX {
                continue;
            }
            let v = front.node_base[i as usize];
            for (k, other) in [(a, b), (b, a)] {
                let other_patch = self.planes[other as usize].0;
                let found = self.outer[k as usize].iter().find_map(|e| {
                    let w = if e[0] == v {
                        e[1]
                    } else if e[1] == v {
                        e[0]
                    } else {
                        return None;
                    };
                    let key = (v.0.min(w.0), v.0.max(w.0), other_patch);
                    edge_patch.binary_search(&key).is_ok().then_some(w)
                });
                if let Some(w) = found {
                    out.push((i, k, w));
                }
            }
        }
        out
    }

    /// The front spacing of the constrained nodes (the mean length of their front edges): the
    /// geometry pass averages the interior edges only, and a node at the corner of two planes
    /// may have none.
    pub fn node_spacing(&self, front: &Front, geo: &mut FrontGeometry) {
        for &i in &self.nodes {
            let i = i as usize;
            let nb = front.node_nbrs.row(i);
            if nb.is_empty() {
                continue;
            }
            let x = front.node_pos[i];
            let sum: f64 = nb.iter().map(|j| strata_mesh::geom::dist(x, front.node_pos[j.idx()])).sum();
            geo.spacing[i] = sum / nb.len() as f64;
        }
    }

    /// Replaces the directions of the active constrained nodes by their in-plane (or in-line)
    /// directions, recording them for [`SlipPlanes::reproject`]; stops the nodes without one
    /// ([`StopReason::NoVisibleDirection`]). `dir_min_dot` receives their `min_dot`.
    pub fn constrain_directions(
        &mut self,
        front: &mut Front,
        geo: &FrontGeometry,
        dir_min_dot: &mut [f64],
        sin_margin: f64,
    ) {
        let mut normals: Vec<[f64; 3]> = Vec::with_capacity(16);
        for (k, &i) in self.nodes.iter().enumerate() {
            let i = i as usize;
            if !front.is_active(i) {
                continue;
            }
            normals.clear();
            normals.extend(front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]));
            let [a, b] = self.node_planes[i];
            let na = self.planes[a as usize].1.normal;
            let found = if b == u32::MAX {
                in_plane_direction(&normals, na, sin_margin)
            } else {
                line_direction(&normals, na, self.planes[b as usize].1.normal, sin_margin)
            };
            match found {
                Some((d, md)) => {
                    front.node_dir[i] = d;
                    dir_min_dot[i] = md;
                    self.pre_smooth[k] = d;
                }
                None => front.stop(i, StopReason::NoVisibleDirection),
            }
        }
    }

    /// After the direction smoothing: each active constrained node's direction projected into
    /// its plane (onto its line), or its direction before smoothing when the projection does
    /// not reach `sin_margin` with the node's faces.
    pub fn reproject(&self, front: &mut Front, geo: &FrontGeometry, sin_margin: f64) {
        let mut normals: Vec<[f64; 3]> = Vec::with_capacity(16);
        for (k, &i) in self.nodes.iter().enumerate() {
            let i = i as usize;
            if !front.is_active(i) {
                continue;
            }
            let d = front.node_dir[i];
            let [a, b] = self.node_planes[i];
            let na = self.planes[a as usize].1.normal;
            let p = if b == u32::MAX {
                normalize(sub(d, scale(na, dot(na, d))))
            } else {
                normalize(cross(na, self.planes[b as usize].1.normal)).map(|l| scale(l, dot(l, d).signum()))
            };
            normals.clear();
            normals.extend(front.node_faces.row(i).iter().map(|&f| geo.face_normal[f as usize]));
            front.node_dir[i] = match p {
                Some(p) if min_dot(p, &normals) >= sin_margin => p,
                _ => self.pre_smooth[k],
            };
        }
    }

    /// Puts the images of the moving constrained nodes on their planes ([`Plane::snap`]; on
    /// two axis-aligned planes both coordinates are copied, on a general line the image is
    /// projected onto the line through the node's position).
    pub fn snap_images(&self, front: &Front, img: &mut [[f64; 3]], moving: &[bool]) {
        for &i in &self.nodes {
            let i = i as usize;
            if !moving[i] {
                continue;
            }
            let [a, b] = self.node_planes[i];
            let pa = self.planes[a as usize].1;
            if b == u32::MAX {
                img[i] = pa.snap(img[i]);
                continue;
            }
            let pb = self.planes[b as usize].1;
            if pa.axis.is_some() && pb.axis.is_some() {
                img[i] = pb.snap(pa.snap(img[i]));
            } else if let Some(l) = normalize(cross(pa.normal, pb.normal)) {
                let x = front.node_pos[i];
                img[i] = add(x, scale(l, dot(sub(img[i], x), l)));
            }
        }
    }

    /// The 2D band check of one rebuild pass (see the module doc): pushes the moving nodes of
    /// crossing segments with [`StopReason::Intersection`].
    pub fn check_band(
        &self,
        surface_points: &[[f64; 3]],
        front: &Front,
        img: &[[f64; 3]],
        moving: &[bool],
        stops: &mut Vec<(usize, StopReason)>,
    ) {
        let mut flagged = vec![false; front.num_nodes()];
        for k in 0..self.planes.len() {
            let pl = self.planes[k].1;
            // segments: (end points in 2D, nodes (u32::MAX: none))
            let mut segs: Vec<([[f64; 2]; 2], [u32; 2])> = Vec::new();
            for e in self.edges.iter().filter(|e| e.plane as usize == k) {
                let t = front.faces[e.face as usize];
                let (a, b) = (t[e.edge as usize].idx(), t[(e.edge as usize + 1) % 3].idx());
                if moving[a] || moving[b] {
                    segs.push(([pl.to_2d(img[a]), pl.to_2d(img[b])], [a as u32, b as u32]));
                }
            }
            let num_new = segs.len();
            for &i in &self.nodes {
                let i = i as usize;
                let [a, b] = self.node_planes[i];
                if moving[i] && (a as usize == k || b as usize == k) {
                    segs.push(([pl.to_2d(front.node_pos[i]), pl.to_2d(img[i])], [i as u32, u32::MAX]));
                }
            }
            let num_moving = segs.len();
            // the band's current outer polyline (the committed tops over the wall edges)
            for e in self.edges.iter().filter(|e| e.plane as usize == k) {
                let t = front.faces[e.face as usize];
                let (a, b) = (t[e.edge as usize].idx(), t[(e.edge as usize + 1) % 3].idx());
                segs.push(([pl.to_2d(front.node_pos[a]), pl.to_2d(front.node_pos[b])], [a as u32, b as u32]));
            }
            for e in &self.outer[k] {
                let (p, q) = (surface_points[e[0].idx()], surface_points[e[1].idx()]);
                segs.push(([pl.to_2d(p), pl.to_2d(q)], [u32::MAX; 2]));
            }
            for (x, y) in crossing_pairs(&segs, num_moving) {
                // lateral segments against each other cannot cross (they start on the wall curve)
                if x >= num_new && y >= num_new && y < num_moving {
                    continue;
                }
                for s in [x, y] {
                    for n in segs[s].1 {
                        if n != u32::MAX && moving[n as usize] {
                            flagged[n as usize] = true;
                        }
                    }
                }
            }
        }
        // a line node stays within its share of the outer edge along its line
        for &(i, _, w) in &self.line_edges {
            let i = i as usize;
            if !moving[i] {
                continue;
            }
            let (x, y, end) = (front.node_pos[i], img[i], surface_points[w.idx()]);
            let (d, e) = (sub(y, x), sub(end, x));
            if dot(d, e) > LINE_EDGE_SHARE * dot(e, e) {
                flagged[i] = true;
            }
        }
        for (i, f) in flagged.into_iter().enumerate() {
            if f {
                stops.push((i, StopReason::Intersection));
            }
        }
    }

    /// Before a commit: the current tops of the nodes of the wall edges on a plane.
    pub fn before_commit(&mut self, front: &Front) {
        for e in &self.edges {
            let t = front.faces[e.face as usize];
            for n in [t[e.edge as usize], t[(e.edge as usize + 1) % 3]] {
                self.old_top[n.idx()] = front.node_top[n.idx()];
            }
        }
    }

    /// After a commit: the band faces of the layer (the lateral faces over the wall edges on
    /// a plane whose columns moved), appended to the mesh's boundary lists with the plane's
    /// patch, oriented into the layer cells as every boundary face (the outward lateral face
    /// `a b b' a'` of the cell over wall edge `a b` reversed).
    pub fn commit_band(&mut self, front: &Front, mesh: &mut VolumeMesh, moving: &[bool]) {
        for e in &self.edges {
            let t = front.faces[e.face as usize];
            let (a, b) = (t[e.edge as usize].idx(), t[(e.edge as usize + 1) % 3].idx());
            let (ta, tb) = (self.old_top[a], self.old_top[b]);
            let (na, nb) = (front.node_top[a], front.node_top[b]);
            let patch = self.planes[e.plane as usize].0;
            let face = match (moving[a], moving[b]) {
                (true, true) => {
                    mesh.bnd_quads.push([ta, na, nb, tb]);
                    mesh.bnd_quad_patch.push(patch);
                    (true, (mesh.bnd_quads.len() - 1) as u32)
                }
                (true, false) | (false, true) => {
                    let apex = if moving[a] { na } else { nb };
                    mesh.bnd_tris.push([ta, apex, tb]);
                    mesh.bnd_tri_patch.push(patch);
                    (false, (mesh.bnd_tris.len() - 1) as u32)
                }
                (false, false) => continue,
            };
            self.band[e.plane as usize].push(face);
        }
    }

    /// The bands after the march (planes with at least one constrained node).
    pub fn bands(&self, front: &Front) -> Vec<PlaneBand> {
        let mut out = Vec::new();
        for (k, &(patch, plane, fluid_normal)) in self.planes.iter().enumerate() {
            let num_nodes = self
                .nodes
                .iter()
                .filter(|&&i| {
                    let [a, b] = self.node_planes[i as usize];
                    a as usize == k || b as usize == k
                })
                .count();
            if num_nodes == 0 {
                continue;
            }
            let mut boundary_edges = Vec::new();
            for e in self.edges.iter().filter(|e| e.plane as usize == k) {
                let t = front.faces[e.face as usize];
                let (a, b) = (t[e.edge as usize], t[(e.edge as usize + 1) % 3]);
                boundary_edges.push([front.node_top[a.idx()], front.node_top[b.idx()]]);
            }
            for e in &self.outer[k] {
                let mut e = *e;
                for &(i, pk, w) in &self.line_edges {
                    let v = front.node_base[i as usize];
                    if pk as usize == k && ((e[0] == v && e[1] == w) || (e[1] == v && e[0] == w)) {
                        let top = front.node_top[i as usize];
                        e = if e[0] == v { [top, w] } else { [w, top] };
                    }
                }
                boundary_edges.push(e);
            }
            let (mut quads, mut tris) = (Vec::new(), Vec::new());
            for &(q, i) in &self.band[k] {
                if q {
                    quads.push(i);
                } else {
                    tris.push(i);
                }
            }
            out.push(PlaneBand { patch, plane, fluid_normal, quads, tris, boundary_edges, num_nodes });
        }
        out
    }

    /// The constrained node ids (ascending).
    pub fn nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.nodes.iter().map(|&i| NodeId(i))
    }
}

/// The unit normal of the patch's triangles: the plane normal with the sign of the largest
/// triangle's normal (a planar patch of a consistently oriented surface faces one side).
fn patch_fluid_normal(surface: &SurfaceMesh, patch: PatchId, plane: &Plane) -> [f64; 3] {
    let mut best = [0.0; 3];
    let mut best2 = 0.0;
    for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
        if *p != patch {
            continue;
        }
        let [a, b, c] = t.map(|v| surface.points[v.idx()]);
        let n = cross(sub(b, a), sub(c, a));
        let n2 = dot(n, n);
        if n2 > best2 {
            best2 = n2;
            best = n;
        }
    }
    if dot(best, plane.normal) < 0.0 {
        scale(plane.normal, -1.0)
    } else {
        plane.normal
    }
}

/// The boundary edges of patch `patch` (used by one of its triangles only) that are not wall
/// edges (the other triangle is not a wall triangle), in triangle order.
pub fn patch_outer_edges(surface: &SurfaceMesh, walls: &[bool], patch: PatchId) -> Vec<[VertexId; 2]> {
    // (min, max, is this patch, is a wall) of every triangle edge, sorted
    let mut all: Vec<(u32, u32, bool, bool, u32)> = Vec::new();
    for (f, (t, p)) in surface.tris.iter().zip(&surface.tri_patch).enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e].0, t[(e + 1) % 3].0);
            all.push((a.min(b), a.max(b), *p == patch, walls[p.idx()], (3 * f + e) as u32));
        }
    }
    all.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let mut j = i + 1;
        while j < all.len() && (all[j].0, all[j].1) == (all[i].0, all[i].1) {
            j += 1;
        }
        let g = &all[i..j];
        let mine = g.iter().filter(|x| x.2).count();
        if mine == 1 && !g.iter().any(|x| !x.2 && x.3) {
            let c = g.iter().find(|x| x.2).map_or(0, |x| x.4) as usize;
            let t = surface.tris[c / 3];
            out.push((c, [t[c % 3], t[(c % 3 + 1) % 3]]));
        }
        i = j;
    }
    out.sort_unstable_by_key(|x| x.0);
    out.into_iter().map(|x| x.1).collect()
}

/// The pairs `(x, y)`, `x < y`, of segments that cross properly (each segment's ends strictly
/// on opposite sides of the other's line, exact orient2d; segments with a common end point
/// never do), at least one of them among the first `num_moving`. A sweep over the segments
/// sorted by their lowest first coordinate keeps the work near the number of overlapping boxes.
fn crossing_pairs(segs: &[([[f64; 2]; 2], [u32; 2])], num_moving: usize) -> Vec<(usize, usize)> {
    let lo = |s: &[[f64; 2]; 2]| s[0][0].min(s[1][0]);
    let hi = |s: &[[f64; 2]; 2]| s[0][0].max(s[1][0]);
    let mut order: Vec<usize> = (0..segs.len()).collect();
    order.sort_by(|&a, &b| lo(&segs[a].0).total_cmp(&lo(&segs[b].0)).then(a.cmp(&b)));
    let mut out = Vec::new();
    for (r, &x) in order.iter().enumerate() {
        let hx = hi(&segs[x].0);
        for &y in &order[r + 1..] {
            if lo(&segs[y].0) > hx {
                break;
            }
            if x >= num_moving && y >= num_moving {
                continue;
            }
            let (sx, sy) = (&segs[x], &segs[y]);
            if !y_overlap(&sx.0, &sy.0) {
                continue;
            }
            if cross_properly(&sx.0, &sy.0) {
                out.push((x.min(y), x.max(y)));
            }
        }
    }
    out.sort_unstable();
    out
}

fn y_overlap(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> bool {
    a[0][1].min(a[1][1]) <= b[0][1].max(b[1][1]) && b[0][1].min(b[1][1]) <= a[0][1].max(a[1][1])
}

/// Segments `a`, `b` cross at a point interior to both (exact orient2d).
fn cross_properly(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> bool {
    let s = |p, q, r| orient2d(p, q, r);
    let (o1, o2) = (s(a[0], a[1], b[0]), s(a[0], a[1], b[1]));
    let (o3, o4) = (s(b[0], b[1], a[0]), s(b[0], b[1], a[1]));
    let opp =
        |x: Sign, y: Sign| (x == Sign::Positive && y == Sign::Negative) || (x == Sign::Negative && y == Sign::Positive);
    opp(o1, o2) && opp(o3, o4)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-plane direction: the projected mean when visible; for faces whose mean
    /// projects to a direction that one face sees edge-on, the middle of the arc.
    #[test]
    fn in_plane_directions_see_every_face() {
        let n = [0.0, 1.0, 0.0];
        // faces whose normals lean out of the plane: the projection is along +x
        let normals = [[0.8, 0.6, 0.0], [0.6, 0.0, 0.8], [0.6, 0.0, -0.8]];
        let (d, md) = in_plane_direction(&normals, n, 0.05).unwrap();
        assert!(d[1].abs() < 1e-15 && md > 0.5, "{d:?} {md}");
        // a wedge in the plane: normals (1, 0, 0.2)/.. and (-0.2, 0, 1)/..: arc middle
        let a = normalize([1.0, 0.0, 0.2]).unwrap();
        let b = normalize([-0.9, 0.0, 1.0]).unwrap();
        let (d, md) = in_plane_direction(&[a, b], n, 0.05).unwrap();
        assert!(md > 0.05 && dot(d, a) > 0.0 && dot(d, b) > 0.0);
        // opposed faces: nothing visible
        assert!(in_plane_direction(&[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], n, 0.05).is_none());
        // two planes: the line, in the visible sense
        let (l, _) = line_direction(&[[0.0, 0.0, 1.0]], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.05).unwrap();
        assert_eq!(l, [0.0, 0.0, 1.0]);
    }

    /// The 2D band check on the rim of a half sphere: images moved outward in the plane
    /// stop nothing; one rim node thrown across the disk makes its new outer edges cross the
    /// others, and it (with the nodes of the edges it crosses) stops.
    #[test]
    fn band_check_stops_crossing_outer_polylines() {
        let s = strata_mesh::shapes::half_sphere(3, true);
        let walls = [true, false];
        let mut front = Front::build(&s, &walls, 1e-3).unwrap();
        let slip = SlipPlanes::build(&s, &walls, &mut front);
        assert_eq!(slip.nodes.len(), 18);
        let moving: Vec<bool> = (0..front.num_nodes()).map(|i| front.is_active(i)).collect();
        let mut img: Vec<[f64; 3]> = front.node_pos.iter().map(|p| scale(*p, 1.01)).collect();
        slip.snap_images(&front, &mut img, &moving);
        let mut stops = Vec::new();
        slip.check_band(&s.points, &front, &img, &moving, &mut stops);
        assert!(stops.is_empty(), "{stops:?}");
        let a = slip.nodes[0] as usize;
        img[a] = scale(front.node_pos[a], -0.9);
        slip.check_band(&s.points, &front, &img, &moving, &mut stops);
        assert!(stops.iter().any(|&(i, r)| i == a && r == StopReason::Intersection), "{stops:?}");
    }

    /// Proper crossings only: touching at an end or sharing a node is no crossing.
    #[test]
    fn crossing_pairs_are_proper() {
        let segs = vec![
            ([[0.0, 0.0], [1.0, 1.0]], [0, 1]),
            ([[0.0, 1.0], [1.0, 0.0]], [2, 3]),
            ([[1.0, 1.0], [2.0, 0.0]], [1, 4]),
            ([[0.5, 0.5], [0.5, 2.0]], [u32::MAX; 2]),
        ];
        assert_eq!(crossing_pairs(&segs, 3), vec![(0, 1)]);
    }
}
