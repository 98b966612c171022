//! Multi-normals (fans) at sharp convex ridges and corners (algorithms.md §3; Ye et al. 2020
//! §4.2 and their ref. [34]; Aubry & Löhner, "Generation of viscous grids at ridges and
//! corners", IJNME 2009; the consistent prism splitting of Dompierre, Labbé, Vallet,
//! Camarero, "How to subdivide pyramids, prisms and hexahedra into tetrahedra", IMR 1999).
//!
//! # When (§3.1)
//!
//! A wall edge is a *ridge edge* when it is convex (the far vertex of one face lies strictly
//! below the other face's plane, exact `orient3d`) and its fluid angle exceeds
//! `LayerTuning::fan_ridge_angle_deg` (φ_fan, 240° by default: a box edge has 270°, a sharp
//! trailing edge about 345°). The trigger is geometric only, so every node along a ridge
//! curve decides alike. A node with exactly two ridge edges whose faces, split at them into
//! two groups (§3.2), each admit a visible direction with the visibility margin, and whose
//! group directions are less than [`MAX_FAN_ANGLE_DEG`] apart, is a fanned *ridge* node. A
//! node with three or more ridge edges (a box corner, the corner where a sharp trailing edge
//! meets a flat tip) whose faces, split at them into runs, each admit a visible direction,
//! with neighbouring runs less than [`MAX_FAN_ANGLE_DEG`] apart and a star-shaped polygon of
//! directions (see *Corners*), is a fanned *corner*. Nodes with one ridge edge (a ridge that
//! ends on a smooth part of the wall) and nodes that could not be fanned keep one column and
//! close the fans of their ridge neighbours (see *Ridge ends*, *Open ends*).
//!
//! # Normals (§3.2–§3.3)
//!
//! A fanned ridge node owns `K + 1` columns: `d_0` (its node before the split) grows on the
//! faces of group 0 (the group of its lowest-numbered face), `d_K` on those of group 1, and
//! the `K − 1` interior columns grow along `slerp(d_0, d_K, t / K)`. `d_0` and `d_K` are the
//! layer loop's ordinary directions of the two half-manifolds (most-normal normal, smoothing
//! among their own neighbours). `K = ⌈angle / fan_step_deg⌉ ≥ 2` is the largest over the
//! ridge curve (the ridge edges joined at fanned ridge nodes, with the arcs of the corners at
//! its ends), so neighbouring fans match. All columns of a fanned node take the smallest
//! first-layer step of its group columns, unshortened by α (§3.3), and they move or stop
//! together in the first layer.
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
//! The triangles `(u, u_t, u_{t+1})` are shared by the two ridge edges of a fanned ridge node
//! (or by a ridge edge and the corner tets, see *Corners*), and the halves of the outer quads
//! become front faces (oriented like the outer quad, away from the wall). From the second
//! layer on they are ordinary front faces: ordinary prisms, the same checks, the same
//! criterion 4. Every cell is checked by exact `orient3d` on its sub-tetrahedra; a fan whose
//! cells are not all valid stops its node (all of its columns), and a stopped column
//! collapses the cells it is part of: a cell point is a *key*, the base vertex for a corner
//! that does not move, and a cell with repeated keys keeps its distinct part (a pyramid with
//! one collapsed base edge is the tet of the other corners, anything flatter is dropped, as
//! are front faces with a repeated corner).
//!
//! # Corners (§3.2 step 5, §3.3 "Corner fan")
//!
//! At a corner `c` with `r ≥ 3` ridge edges, the faces in cyclic order split at the ridge
//! edges into `r` runs; run `j` grows on its own group column `g_j` (run 0 keeps the node),
//! directed by the layer loop like any node on its run's faces. The ridge edge between runs
//! `j` and `j + 1` carries a strip like any other, whose row at `c` is `g_j`, the `K_e − 1`
//! columns along `slerp(g_j, g_{j+1}, t / K_e)` and `g_{j+1}` (`K_e` the K of that edge's
//! ridge curve). These rows, one after the other, bound a spherical polygon of directions
//! (the Gauss image of the convex corner, its edges great-circle arcs); a centre column `m`,
//! along the normalised mean of the polygon's directions, triangulates it as a star: the
//! corner tets `(c, m', p_j', p_{j+1}')` for consecutive polygon columns `p_j`, counter-
//! clockwise seen from the fluid. Their faces `(c, m', p_j')` are shared by neighbouring
//! corner tets, their faces `(c, p_j', p_{j+1}')` are the end triangles of the strips, and
//! their outer faces `(m', p_j', p_{j+1}')` become front. All columns march the same height
//! `h`, so a corner tet is positive exactly when `det(m, p_j, p_{j+1}) > 0`: the plan takes a
//! corner only when its polygon of planned directions is star-shaped around its mean in
//! that sense (exact `orient3d` on the directions), which holds for the convex Gauss image of
//! a convex corner; the first layer checks every corner tet at its images (exact
//! `orient3d`), and a corner whose tets are not all valid stops whole.
//!
//! # Ridge ends
//!
//! A ridge edge with one fanned end `w` and one single-column end `s` is the same strip with
//! all of `s`'s fan points equal to its one column `s'`: the low end is `s`, so no quad is
//! kept, and every sideways prism collapses to the tets `(s, w, w_t', w_{t+1}')` and `(s, s',
//! w_{t+1}', w_t')` (2 K tets); the front gets the triangles `(s', w_{t+1}', w_t')`, a closed
//! half-fan around the end node. The wall cells at `s` split every quad at `s`'s column by
//! its diagonal from `s` ([`cells::end_split`]), which matches the strip tets.
//!
//! From the second layer on the prism on a half-fan face `(s', w_{t+1}', w_t')` is twisted:
//! with `e` along the ridge, `ε` the face's width at `w` (`h_1 Δθ`), `h` the second step and
//! `φ` the angle about `e` between `s`'s direction and `d_t`, its sub-tetrahedron `(s', s'',
//! w_t', w_{t+1}'')` has the sign of `ε cos φ − h sin φ`, negative for `tan φ > Δθ / μ`, and
//! `φ` sweeps half the fan angle on either side, so the prism is never valid as a prism.
//! The layer's elements at a moving closing column are therefore split at it as in the first
//! layer ([`cells::end_split`]: a prism becomes the pyramid on the quad opposite `s` with apex
//! `s`'s bottom point and the tet `(s, s^+, y^+, z^+)`; a pyramid with `s` on its base the
//! two tets of that diagonal), and judged by those cells ([`FanRun::split_valid`], exact
//! `orient3d`; the unsplit element's validity implies theirs, they are among its
//! sub-tetrahedra). The split tet of the half-fan prism only uses the *tops* of the fan
//! columns: in the frame of the proof, `det(s^+ − s', y^+ − s', z^+ − s')` is `h L (h_1 + h)
//! (sin θ_{t+1} − sin θ_t)` for a column of `s` along the fan's middle direction, ridge edge
//! length `L` and fan angles `θ_t` increasing within `(−90°, 90°)`: positive for every `t`,
//! `K` and layer height. All faces at `s` are split alike and the quads opposite `s` are kept,
//! so the cells are conforming; a face has at most one moving closing column (the first layer
//! stops the second of two on a wall face, and a fan face has one single end). Measured: the
//! sharp trailing edges ending on a flat tip below φ_fan and fading into a blunt edge (the
//! tests) keep every layer.
//!
//! # Open ends
//!
//! So open ridges are fanned like closed ones: a ridge that runs into a rounded tip, into a
//! junction, or past a node that could not be fanned ends on single columns that close the
//! fans. What still costs layers on an open ridge is the fan angle changing fast along it:
//! the lateral quads between column `t` of two neighbouring fans twist by the difference of
//! their angles, with the sign of the same expression, and a ridge that fades over few
//! vertices gets inverted fan prisms in the first layers; those fans are taken out by the
//! fallback.
//!
//! # Fallback
//!
//! A fan is built only where it does not cost layers:
//!
//! * at planning time every node of the split front gets its planned direction (the
//!   most-normal normal of its faces, visible with the margin; the placed columns from their
//!   fan's group columns) and its first height, and the strip cells, the corner tets and the
//!   wall cells at fan columns are checked at those images by exact `orient3d`
//!   ([`validate`]); a fanned vertex whose cells fail keeps one column (which opens its
//!   network), and the plan is made again until it is valid;
//! * after the march, a node that stopped for a reason of its own on a fanned vertex, or next
//!   to one ([`FanRun::implicated`]), names those vertices; the layer loop then runs again
//!   from the start without them ([`crate::generate_layers`]), at most [`MAX_FAN_RETRIES`]
//!   times. The layer loop ends a run as soon as a seed touches a fan ([`FanRun::seeded`]),
//!   so the runs made again cost the layers up to that seed; the last one
//!   ([`FanRun::final_run`]) marches to the end with the fans it has, seeds or not (fans
//!   taken out one after the other open new ridge ends, whose closing columns may seed in
//!   their turn: on the A319's fin the exclusions would creep down the trailing edge);
//! * a run with fans (without seeds at them, or the last one) is kept only when its
//!   full-layer share (fan columns counted as nodes, [`full_fraction`]) is at least that of a
//!   run without any fan, which is made for the comparison.
//!
//! # Transition
//!
//! A fan column's faces are as narrow as the fan's angular step times the stack height, not
//! as wide as the wall's triangles, so the isotropic transition rule (a node stops where its
//! next height exceeds its local front spacing, [`crate::distances`]) measures every fan
//! column, and every single column closing a fan, by the larger of its own spacing and that
//! of its wall vertex on the unsplit front ([`FanRun::fan_spacing`]): the fan's faces widen
//! with the stack, and once they are wider than the wall's triangles their own spacing holds.
//!
//! # Default: off
//!
//! `LayerTuning::fans` stays off by default. Measured with `scripts/feature_layers_matrix.sh`
//! (RANS and quick settings of each geometry's README), fans on give at least the full-layer
//! share of fans off on every case (the comparison of *Fallback* guarantees it), with no
//! inverted cell:
//!
//! * A319 (both meshes) keeps most of its fans, open trailing edges included (coarse RANS
//!   98.47 % against 98.36 %, quick 86.63 % against 85.79 %; fine 99.52 % against 99.50 %,
//!   94.83 % against 93.95 %), after up to 9 runs made again; ONERA M6 (both meshes) is
//!   kept without fans by the comparison (its fanned runs lose nodes at the tip's trailing
//!   edge); the HyTRV, the cube and both NACA 0012 wings keep their fans and the full count;
//! * checkMesh on the blunt NACA wing: max skewness 1.13 instead of 18.0 (no failed check
//!   besides aspect ratio); on the A319 coarse mesh 17.6 instead of 18.1 with 1,409 highly
//!   skewed faces instead of 2,317: the fans taken out by the fallback leave their ridges as
//!   they are without fans;
//! * the fan tets are slivers (min dihedral 0.03°, from strips as flat as the prisms beside
//!   them), and the prisms grown on fan faces have a low ρ and a high equiangle skewness by
//!   their shape (a fan face is as wide as the fan's angular step times the stack height and
//!   as long as a wall edge), so the shares of prisms with ρ < 0.2 and skewness > 0.9 rise on
//!   every fanned case (A319 coarse RANS 2.0 % → 7.1 %, cube RANS 0 % → 14 %);
//! * the runs made again cost time: A319 coarse RANS 20 s instead of 8 s, ONERA M6 fine 32 s
//!   instead of 11 s (with the run without fans made for the comparison).
//!
//! # Intersections in the first layer
//!
//! The global checks of the first layer ([`crate::intersect`]) run on the front as it was
//! before the split, each fanned node standing for its fan at its middle column's image (a
//! corner at its centre column's); from the second layer on the checker is rebuilt on the
//! front with its fan faces and runs exactly.

mod cells;
mod plan;
#[cfg(test)]
mod tests;
mod topology;
mod validate;

use strata_mesh::geom::{normalize, sub};
use strata_mesh::{Csr, FaceId, NodeId, PatchId, SurfaceMesh, VertexId, VolumeMesh};

pub use cells::min_dihedral_deg;
pub use plan::vertex_classes;
pub(crate) use topology::rebuild_topology;

use crate::classify::FrontGeometry;
use crate::front::{Front, NodeState, StopReason};
use crate::intersect::IntersectionChecker;
use crate::params::LayerTuning;
use crate::quality::{pyramid_valid, tet_valid};
use crate::transition::{Element, Lateral, NOT_MOVING};
use cells::{prism_cells, prism_faces, prism_keys, slerp, CornerFan, End, FanCell, Key, Strip};
use topology::retain_nodes;

/// Group directions further apart than this (deg) are not fanned: the slerp between nearly
/// opposite directions is ill-conditioned (a zero-thickness knife edge).
pub const MAX_FAN_ANGLE_DEG: f64 = 175.0;

/// Runs of the layer loop with fans made again without the fans their seeds touch
/// ([`FanRun::implicated`]) before the last run, without any fan (*Fallback*).
pub const MAX_FAN_RETRIES: u32 = 12;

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

/// Summary of the fans of a run (part of [`crate::LayerStats`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FanStats {
    /// Wall vertices whose fan was built (moved in the first layer), corners included.
    pub fan_vertices: usize,
    /// Of those, corners (three or more ridge edges).
    pub fan_corners: usize,
    /// Columns of those vertices.
    pub fan_nodes: usize,
    /// Ridge edges with fan cells.
    pub fan_strips: usize,
    /// First-layer fan tetrahedra (strip and corner tets).
    pub fan_tets: usize,
    /// Of those, corner tets.
    pub fan_corner_tets: usize,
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
    /// Runs of the layer loop made again without the fans their seeds touched (*Fallback*);
    /// above [`MAX_FAN_RETRIES`] the run without fans was kept.
    pub retries: u32,
}

/// The fans of a run: the plan made on the unsplit front, then the state of the first layer.
pub struct FanRun<'a> {
    surface: &'a SurfaceMesh,
    walls: &'a [bool],
    proximity: f64,
    /// The front before the split (the first layer's intersection checks run on it).
    front0: Front,
    /// Per fanned vertex: all its columns (in the split front), its original node first (a
    /// ridge fan: `d_0 … d_K`).
    fan_nodes: Csr<u32>,
    /// The strip rows (see [`cells::End::Fan`]).
    rows: Csr<u32>,
    strips: Vec<Strip>,
    corners: Vec<CornerFan>,
    /// Per fanned vertex: its corner (`u32::MAX` for a ridge fan).
    corner_of: Vec<u32>,
    /// Per node of the split front: its fanned vertex (`u32::MAX` for none).
    node_fan: Vec<u32>,
    /// Per node of the split front: an interior fan column (placed, not directed, in layer 1).
    interior: Vec<bool>,
    /// Per node of the split front: the single column at the end of a strip (see *Ridge ends*).
    end_node: Vec<bool>,
    /// Per node of the front from the second layer on: a single column closing a built fan
    /// (its elements are split, see *Ridge ends*).
    end_later: Vec<bool>,
    /// Per node of the current front: the spacing its transition rule measures (NaN: its own,
    /// see *Transition*).
    spacing: Vec<f64>,
    /// Class of every surface vertex.
    pub(crate) vertex_class: Vec<RidgeClass>,
    /// The layer-1 fan cells: tets, pyramids, smallest dihedral, sum of smallest dihedrals,
    /// cells measured, corner tets.
    cells: (usize, usize, f64, f64, usize, usize),
    /// After the first layer: the fan faces (final node ids), for the report.
    fan_faces: Vec<[u32; 3]>,
    /// After the first layer: the nodes of built fans (final ids).
    fan_node_final: Vec<bool>,
    built_vertices: usize,
    built_corners: usize,
    built_strips: usize,
    /// The last run with fans (*Fallback*): it marches to the end whatever its seeds, and
    /// goes to the comparison with the run without any fan.
    pub(crate) final_run: bool,
}

fn tri_normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    normalize(strata_mesh::geom::cross(sub(b, a), sub(c, a))).unwrap_or([0.0; 3])
}

/// The normalised sum of unit vectors (`None` when it vanishes).
fn mean_direction(d: &[[f64; 3]]) -> Option<[f64; 3]> {
    let mut s = [0.0; 3];
    for v in d {
        for k in 0..3 {
            s[k] += v[k];
        }
    }
    normalize(s)
}

/// The group columns of fanned vertex `fv`: `d_0` and `d_K` of a ridge fan, the run columns
/// of a corner (their directions are the layer loop's; the other columns are placed).
fn group_columns(fan_nodes: &Csr<u32>, corner_of: &[u32], corners: &[CornerFan], fv: usize) -> Vec<u32> {
    let row = fan_nodes.row(fv);
    match corner_of[fv] {
        u32::MAX => vec![row[0], row[row.len() - 1]],
        c => corners[c as usize].groups.clone(),
    }
}

/// The placed columns of fanned vertex `fv` with their directions, from the directions `dir`
/// of its group columns: a ridge fan's interior columns along `slerp(d_0, d_K, t / K)`, a
/// corner's arc columns along the slerps of its arcs and its centre along the normalised mean
/// of its polygon (appended to `out`).
fn placed_dirs(
    fan_nodes: &Csr<u32>,
    corner_of: &[u32],
    corners: &[CornerFan],
    fv: usize,
    dir: &impl Fn(u32) -> [f64; 3],
    out: &mut Vec<(u32, [f64; 3])>,
) {
    let row = fan_nodes.row(fv);
    match corner_of[fv] {
        u32::MAX => {
            let k = row.len() - 1;
            let (d0, d1) = (dir(row[0]), dir(row[k]));
            for (t, &n) in row.iter().enumerate().take(k).skip(1) {
                out.push((n, slerp(d0, d1, t as f64 / k as f64)));
            }
        }
        c => {
            let c = &corners[c as usize];
            let r = c.groups.len();
            let first = out.len();
            for (j, arc) in c.arcs.iter().enumerate() {
                let d0 = dir(c.groups[j]);
                let d1 = dir(c.groups[(j + 1) % r]);
                let k = arc.len() + 1;
                for (t, &n) in arc.iter().enumerate() {
                    out.push((n, slerp(d0, d1, (t + 1) as f64 / k as f64)));
                }
            }
            let poly: Vec<[f64; 3]> =
                c.groups.iter().map(|&g| dir(g)).chain(out[first..].iter().map(|d| d.1)).collect();
            out.push((c.center, mean_direction(&poly).unwrap_or(poly[0])));
        }
    }
}

impl<'a> FanRun<'a> {
    /// Plans the fans of `front` (the unsplit front, before the first layer) and splits it:
    /// `None` when no node is fanned (the front is then unchanged). The surface vertices with
    /// `excluded[v]` keep one column; so do those whose planned cells fail, which are added
    /// (*Fallback*).
    pub fn plan_and_split(
        surface: &'a SurfaceMesh,
        walls: &'a [bool],
        front: &mut Front,
        t: &LayerTuning,
        excluded: &mut [bool],
    ) -> Option<FanRun<'a>> {
        let vertex_class = vertex_classes(front, surface.points.len(), t.fan_ridge_angle_deg);
        let split = plan::plan_and_split(front, t, excluded)?;
        let nn2 = front.num_nodes();
        let mut node_fan = vec![u32::MAX; nn2];
        let mut interior = vec![false; nn2];
        let mut end_node = vec![false; nn2];
        for s in &split.strips {
            for e in s.ends {
                if let End::Single { node } = e {
                    end_node[node as usize] = true;
                }
            }
        }
        for fv in 0..split.fan_nodes.num_rows() {
            let row = split.fan_nodes.row(fv);
            let corner = split.corner_of[fv];
            for (t, &n) in row.iter().enumerate() {
                node_fan[n as usize] = fv as u32;
                interior[n as usize] = if corner == u32::MAX {
                    t > 0 && t + 1 < row.len()
                } else {
                    !split.corners[corner as usize].groups.contains(&n)
                };
            }
        }
        // the transition rule's spacing of every fan column and strip end: its vertex's on the
        // unsplit front
        let mut geo0 = FrontGeometry::default();
        FrontGeometry::compute(&split.front0, &mut geo0);
        let spacing = (0..nn2)
            .map(|n| {
                if node_fan[n] != u32::MAX || end_node[n] {
                    geo0.spacing[split.front0.vertex_node[front.node_base[n].idx()].idx()]
                } else {
                    f64::NAN
                }
            })
            .collect();
        Some(FanRun {
            surface,
            walls,
            proximity: t.proximity_factor,
            final_run: false,
            front0: split.front0,
            fan_nodes: split.fan_nodes,
            rows: split.rows,
            strips: split.strips,
            corners: split.corners,
            corner_of: split.corner_of,
            node_fan,
            interior,
            end_node,
            end_later: Vec::new(),
            spacing,
            vertex_class,
            cells: (0, 0, f64::INFINITY, 0.0, 0, 0),
            fan_faces: Vec::new(),
            fan_node_final: Vec::new(),
            built_vertices: 0,
            built_corners: 0,
            built_strips: 0,
        })
    }

    /// Whether node `i` is an interior fan column in the first layer (it has no faces yet, so
    /// the tower rule does not apply to it).
    #[inline]
    pub fn is_interior(&self, i: usize) -> bool {
        self.interior.get(i).copied().unwrap_or(false)
    }

    /// Every layer, after the front geometry: the spacing of the fan columns and of the
    /// single columns closing a fan is at least their wall vertex's (module docs,
    /// *Transition*).
    pub fn fan_spacing(&self, spacing: &mut [f64]) {
        for (s, &f) in spacing.iter_mut().zip(&self.spacing) {
            if !f.is_nan() {
                *s = s.max(f);
            }
        }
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

    /// First layer, after the distances: every fan with all group columns active gets its
    /// interior columns back (a ridge fan along `slerp(d_0, d_K, t / K)`, a corner along the
    /// slerps of its arcs and its centre along the mean of its polygon), and every column of
    /// the fan the smallest group step and first height; a fan with a stopped group column
    /// stops whole.
    pub fn place_interior(&self, front: &mut Front, dir_min_dot: &mut [f64]) {
        let mut dirs: Vec<(u32, [f64; 3])> = Vec::new();
        for fv in 0..self.fan_nodes.num_rows() {
            let row = self.fan_nodes.row(fv);
            let groups = group_columns(&self.fan_nodes, &self.corner_of, &self.corners, fv);
            if groups.iter().all(|&g| front.is_active(g as usize)) {
                let h = groups.iter().map(|&g| front.node_step[g as usize]).fold(f64::INFINITY, f64::min);
                let h0 = groups.iter().map(|&g| front.node_h0[g as usize]).fold(f64::INFINITY, f64::min);
                dirs.clear();
                placed_dirs(
                    &self.fan_nodes,
                    &self.corner_of,
                    &self.corners,
                    fv,
                    &|g| front.node_dir[g as usize],
                    &mut dirs,
                );
                for &(n, d) in &dirs {
                    let n = n as usize;
                    front.node_state[n] = NodeState::Active;
                    front.node_dir[n] = d;
                    dir_min_dot[n] = 1.0;
                }
                for &n in row {
                    front.node_step[n as usize] = h;
                    front.node_h0[n as usize] = h0;
                }
            } else {
                let r = groups
                    .iter()
                    .find_map(|&n| match front.node_state[n as usize] {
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

    /// First layer, in every rebuild pass: the fan cells at the current images; a strip with an
    /// invalid cell stops its moving fanned ends (their whole fans, see
    /// [`FanRun::sync_stops`]), or its moving single end when it has no moving fan; a corner
    /// with an invalid corner tet stops whole.
    pub fn check_cells(&self, front: &Front, img: &[[f64; 3]], moving: &[bool], stops: &mut Vec<(usize, StopReason)>) {
        let mut cells = Vec::new();
        let pos = |k: Key| match k {
            Key::Base(v) => self.surface.points[v as usize],
            Key::Node(n) => img[n as usize],
        };
        for c in &self.corners {
            if !c.tets(moving).iter().all(|q| tet_valid(&q.map(pos))) {
                stops.push((self.fan_nodes.row(c.fv as usize)[0] as usize, StopReason::Inverted));
            }
        }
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
                let p = prism_keys(&self.rows, s, t, moving, &|n| front.node_base[n as usize].0);
                prism_cells(s, t, &p, &mut cells);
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
            let mid = match self.corner_of[fv] {
                u32::MAX => row[row.len() / 2] as usize,
                c => self.corners[c as usize].center as usize,
            };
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

    /// The cells of front face `fc` at the moving closing column of local corner `k`
    /// ([`cells::end_split`]), `bot` and `top` its corners' points before and after the layer.
    fn end_face_cells(bot: [VertexId; 3], top: [VertexId; 3], mv: [bool; 3], k: usize, mesh: &mut VolumeMesh) {
        let v = |i: u8| if i < 3 { bot[i as usize] } else { top[i as usize - 3] };
        for e in cells::end_split(mv, k).into_iter().flatten() {
            match e {
                Element::Prism(q) => mesh.prisms.push(q.map(v)),
                Element::Pyramid(q) => mesh.pyramids.push(q.map(v)),
                Element::Tet(q) => mesh.tets.push(q.map(v)),
            }
        }
    }

    /// From the second layer on: the faces whose cells [`FanRun::commit_split_cells`] builds
    /// (those at a moving single column closing a built fan, see *Ridge ends*); `None` when
    /// there is no such column.
    pub fn split_faces(&self, front: &Front, moving: &[bool]) -> Option<Vec<bool>> {
        if !self.end_later.iter().any(|&b| b) {
            return None;
        }
        Some(front.faces.iter().map(|fc| self.split_corner(fc, moving).is_some()).collect())
    }

    /// From the second layer on: the corner of face `fc` at which its element is split, its
    /// first moving closing column (a face has at most one: the first layer stops the second
    /// of two on a wall face, and a fan face has one single end).
    #[inline]
    fn split_corner(&self, fc: &[NodeId; 3], moving: &[bool]) -> Option<usize> {
        (0..3).find(|&k| {
            let n = fc[k].idx();
            moving[n] && self.end_later.get(n).copied().unwrap_or(false)
        })
    }

    /// From the second layer on: whether the element of face `fc` (corner points `bot`,
    /// `top`) is valid as it is built, split at its closing column when it has one (exact
    /// `orient3d` on the cells of [`cells::end_split`]); `false` when it has none (the caller
    /// asks only about elements whose unsplit validity failed).
    pub fn split_valid(&self, fc: &[NodeId; 3], bot: [[f64; 3]; 3], top: [[f64; 3]; 3], moving: &[bool]) -> bool {
        let Some(k) = self.split_corner(fc, moving) else { return false };
        let mv = fc.map(|n| moving[n.idx()]);
        let v = |i: u8| if i < 3 { bot[i as usize] } else { top[i as usize - 3] };
        cells::end_split(mv, k).into_iter().flatten().all(|e| match e {
            Element::Prism(q) => crate::quality::prism_valid(&q.map(v)),
            Element::Pyramid(q) => pyramid_valid(&q.map(v)),
            Element::Tet(q) => tet_valid(&q.map(v)),
        })
    }

    /// From the second layer on, after the commit of the other faces' cells (`front.node_top`
    /// holds the new points, `old_top` the tops before the commit): the split cells of the
    /// faces of [`FanRun::split_faces`].
    pub fn commit_split_cells(
        &self,
        front: &Front,
        mesh: &mut VolumeMesh,
        moving: &[bool],
        old_top: &[VertexId],
        owned: &[bool],
    ) {
        for (f, fc) in front.faces.iter().enumerate() {
            if !owned[f] {
                continue;
            }
            if let Some(k) = self.split_corner(fc, moving) {
                let bot = fc.map(|n| old_top[n.idx()]);
                let top = fc.map(|n| front.node_top[n.idx()]);
                Self::end_face_cells(bot, top, fc.map(|n| moving[n.idx()]), k, mesh);
            }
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
                let p = prism_keys(&self.rows, s, t, moving, &|n| front.node_base[n as usize].0);
                prism_cells(s, t, &p, &mut cells);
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
        let mut corner_tets = 0;
        for c in &self.corners {
            for q in c.tets(moving) {
                let v = q.map(vid);
                mesh.tets.push(v);
                corner_tets += 1;
                let d = min_dihedral_deg(&v.map(|x| mesh.points[x.idx()]));
                min_d = f64::min(min_d, d);
                sum_d += d;
                nd += 1;
            }
        }
        self.cells = (tets + corner_tets, pyrs, min_d, sum_d, nd, corner_tets);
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
                self.built_corners += usize::from(self.corner_of[fv] != u32::MAX);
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
                let p = prism_keys(&self.rows, s, t, moving, &|n| front.node_base[n as usize].0);
                for tri in prism_faces(s, t, &p).into_iter().flatten() {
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
        for c in &self.corners {
            if !moving[c.center as usize] {
                continue;
            }
            let poly = c.polygon();
            let n = poly.len();
            for j in 0..n {
                let tri = [c.center, poly[j], poly[(j + 1) % n]].map(|x| merge[x as usize]);
                new_faces.push((tri, c.patch));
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
        let mut spacing = vec![f64::NAN; c as usize];
        for i in 0..nn {
            if keep[i] {
                spacing[new_id[i] as usize] = self.spacing[i];
            }
        }
        self.spacing = spacing;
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
        self.end_later = vec![false; front.num_nodes()];
        for s in &self.strips {
            let fan_moved = s.ends.iter().any(|e| match *e {
                End::Fan { fv, .. } => moving[self.fan_nodes.row(fv as usize)[0] as usize],
                End::Single { .. } => false,
            });
            for e in s.ends {
                if let End::Single { node } = e {
                    if fan_moved && moving[node as usize] {
                        self.end_later[new_id[node as usize] as usize] = true;
                    }
                }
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

    /// After the march: the fanned vertices to plan without a fan in another run (sorted). A
    /// *seed* is a node that stopped before `num_layers` for a reason of its own (not
    /// criterion 4, a tower or a caller's limit); a seed on a fanned vertex names that
    /// vertex, a seed on a wall neighbour of fanned vertices (a single column closing their
    /// fans, or a node whose cells they share) names those. Empty when no seed touches a fan.
    pub fn implicated(&self, front: &Front, num_layers: u32) -> Vec<u32> {
        let f0 = &self.front0;
        let fanned_node = |n0: usize| self.node_fan[n0] != u32::MAX;
        let mut out = Vec::new();
        for (n, s) in front.node_state.iter().enumerate() {
            let NodeState::Stopped(r) = *s else { continue };
            let own = !matches!(
                r,
                StopReason::MaxLayers | StopReason::LayerJump | StopReason::NonManifold | StopReason::Limited
            );
            if !own || front.node_layer[n] >= num_layers {
                continue;
            }
            let n0 = f0.vertex_node[front.node_base[n].idx()];
            if !n0.is_some() {
                continue;
            }
            if fanned_node(n0.idx()) {
                out.push(front.node_base[n].0);
            } else {
                out.extend(
                    f0.node_nbrs.row(n0.idx()).iter().filter(|m| fanned_node(m.idx())).map(|m| f0.node_base[m.idx()].0),
                );
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// After a layer: whether a seed touches a fan ([`FanRun::implicated`] not empty); the
    /// layer loop then ends early, since the run is made again.
    pub fn seeded(&self, front: &Front, num_layers: u32) -> bool {
        !self.final_run && !self.implicated(front, num_layers).is_empty()
    }

    /// The fan part of the report, after the march (`columns` of the final front's nodes).
    pub fn stats(&self, front: &Front, points: &[[f64; 3]], columns: &Csr<VertexId>) -> FanStats {
        let (tets, pyrs, min_d, sum_d, nd, corner_tets) = self.cells;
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
        st.fan_corners = self.built_corners;
        st.fan_corner_tets = corner_tets;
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

/// The share of the front's nodes (fan columns included) that reach `num_layers`, as
/// [`crate::LayerStats::full_layer_fraction`] reports it.
pub fn full_fraction(front: &Front, num_layers: u32) -> f64 {
    let full = front.node_layer.iter().filter(|&&l| l >= num_layers).count();
    full as f64 / front.num_nodes().max(1) as f64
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
