//! Layer coverage by feature class: how far the layers got at the trailing edges, ridges,
//! corners and valleys of the wall, measured apart from the smooth wall (issue acceptance
//! reports these separately, since one marching direction serves a smooth node and fails at a
//! sharp convex one).
//!
//! The class of a wall vertex comes from the fluid angles φ of its wall–wall edges
//! ([`SurfaceTopology::edge_dihedral_signed`]: 180° flat, above 180° convex), counting the
//! sharp edges (|φ − 180°| ≥ [`SHARP_EDGE_DEG`]):
//!
//! | class | rule |
//! |---|---|
//! | `corner` | three or more sharp edges, at least one convex |
//! | `trailing_edge` | otherwise, a convex edge with φ ≥ [`KNIFE_EDGE_DEG`] (a wedge of 60° or less) |
//! | `ridge` | otherwise, a sharp convex edge |
//! | `valley` | only sharp concave edges (junctions, inside corners) |
//! | `smooth` | no sharp edge |
//!
//! Edges between a wall and a non-wall patch are not counted: the class describes the wall.

use serde::Serialize;
use strata_layers::{LayerOutput, StopReason};
use strata_mesh::{FaceSide, SurfaceMesh, SurfaceTopology, VertexId};

/// An edge is sharp when its fluid angle differs from 180° by at least this (degrees).
pub const SHARP_EDGE_DEG: f64 = 30.0;

/// A convex edge with a fluid angle of at least this (degrees; the wedge is 360° − φ ≤ 60°) is a
/// trailing edge, chine or knife edge.
pub const KNIFE_EDGE_DEG: f64 = 300.0;

/// Feature class of a wall vertex (see the module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureClass {
    /// No sharp edge.
    Smooth,
    /// Only sharp concave edges.
    Valley,
    /// A sharp convex edge.
    Ridge,
    /// A convex knife edge (φ ≥ [`KNIFE_EDGE_DEG`]).
    TrailingEdge,
    /// Three or more sharp edges, one of them convex.
    Corner,
}

impl FeatureClass {
    /// Every class, in report order.
    pub const ALL: [FeatureClass; 5] = [
        FeatureClass::TrailingEdge,
        FeatureClass::Ridge,
        FeatureClass::Corner,
        FeatureClass::Valley,
        FeatureClass::Smooth,
    ];

    /// The report key.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureClass::Smooth => "smooth",
            FeatureClass::Valley => "valley",
            FeatureClass::Ridge => "ridge",
            FeatureClass::TrailingEdge => "trailing_edge",
            FeatureClass::Corner => "corner",
        }
    }
}

/// Sharp-edge tallies of one vertex.
#[derive(Copy, Clone, Default)]
struct Tally {
    convex: u32,
    concave: u32,
    knife: bool,
}

impl Tally {
    fn class(self) -> FeatureClass {
        if self.convex + self.concave >= 3 && self.convex > 0 {
            FeatureClass::Corner
        } else if self.knife {
            FeatureClass::TrailingEdge
        } else if self.convex > 0 {
            FeatureClass::Ridge
        } else if self.concave > 0 {
            FeatureClass::Valley
        } else {
            FeatureClass::Smooth
        }
    }
}

/// The feature class of every vertex of `s` (indexed by vertex; vertices off the wall are
/// `Smooth`), counting the edges whose both triangles are walls (`walls[patch]`). `None` when
/// the surface's topology cannot be built.
pub fn feature_classes(s: &SurfaceMesh, walls: &[bool]) -> Option<Vec<FeatureClass>> {
    let topo = SurfaceTopology::build(s).ok()?;
    let is_wall = |f: usize| s.tri_patch.get(f).is_some_and(|p| walls.get(p.idx()).copied().unwrap_or(false));
    let mut tally = vec![Tally::default(); s.points.len()];
    for (f, adj) in topo.tri_adj.iter().enumerate() {
        if !is_wall(f) {
            continue;
        }
        for (e, &tw) in adj.iter().enumerate() {
            let side = FaceSide::new(strata_mesh::FaceId::from_idx(f), e);
            // each edge once, from its smaller side, between two wall triangles
            if !tw.is_some() || tw < side || !is_wall(tw.face().idx()) {
                continue;
            }
            let Some(phi) = topo.edge_dihedral_signed(s, side) else { continue };
            let Some([a, b]) = SurfaceTopology::side_vertices(s, side) else { continue };
            if (phi - 180.0).abs() < SHARP_EDGE_DEG {
                continue;
            }
            for v in [a, b] {
                let t = &mut tally[v.idx()];
                if phi > 180.0 {
                    t.convex += 1;
                    t.knife |= phi >= KNIFE_EDGE_DEG;
                } else {
                    t.concave += 1;
                }
            }
        }
    }
    Some(tally.into_iter().map(Tally::class).collect())
}

/// Layer counts of the nodes of one feature class.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClassLayers {
    /// Nodes of the class.
    pub nodes: usize,
    /// Share of them at their layer target (the full count, or their patch's smaller limit).
    pub full_layer_fraction: f64,
    /// Smallest layer count.
    pub min_layers: u32,
    /// Mean layer count.
    pub mean_layers: f64,
}

/// Per feature class (in [`FeatureClass::ALL`] order, classes with no node left out): the layer
/// counts reached by the nodes of `lay` on surface `s` (the surface the layers were marched
/// on, with its wall mask `walls`).
pub fn layers_by_feature(s: &SurfaceMesh, walls: &[bool], lay: &LayerOutput) -> Vec<(FeatureClass, ClassLayers)> {
    let Some(class) = feature_classes(s, walls) else { return Vec::new() };
    let full = lay.params_used.num_layers;
    FeatureClass::ALL
        .iter()
        .filter_map(|&c| {
            let nodes: Vec<usize> =
                (0..lay.node_vertex.len()).filter(|&n| class.get(lay.node_vertex[n].idx()) == Some(&c)).collect();
            let layers: Vec<u32> = nodes.iter().map(|&n| lay.node_layers[n]).collect();
            let n = layers.len();
            (n > 0).then(|| {
                // at its target: the full count, or the limit its patch imposes
                let at_full = nodes
                    .iter()
                    .filter(|&&k| lay.node_layers[k] >= full || lay.node_stop[k] == StopReason::Limited)
                    .count();
                let sum: u64 = layers.iter().map(|&l| u64::from(l)).sum();
                let stats = ClassLayers {
                    nodes: n,
                    full_layer_fraction: at_full as f64 / n as f64,
                    min_layers: layers.iter().copied().min().unwrap_or(0),
                    mean_layers: sum as f64 / n as f64,
                };
                (c, stats)
            })
        })
        .collect()
}

/// The `layers.by_feature` part of the report: `{class: {nodes, full_layer_fraction,
/// min_layers, mean_layers}}`.
pub fn layers_by_feature_json(s: &SurfaceMesh, walls: &[bool], lay: &LayerOutput) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = layers_by_feature(s, walls, lay)
        .into_iter()
        .map(|(c, l)| (c.as_str().to_string(), serde_json::to_value(l).unwrap_or_default()))
        .collect();
    serde_json::Value::Object(map)
}

/// Vertex ids of class `c` (for tests and debug output).
pub fn vertices_of(class: &[FeatureClass], c: FeatureClass) -> Vec<VertexId> {
    class.iter().enumerate().filter(|(_, &k)| k == c).map(|(i, _)| VertexId::from_idx(i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::{box_surface, icosphere, inward_box, naca_wing};

    fn all_walls(s: &SurfaceMesh) -> Vec<bool> {
        vec![true; s.patches.len()]
    }

    #[test]
    fn a_sphere_is_smooth() {
        let s = icosphere(3);
        let c = feature_classes(&s, &all_walls(&s)).expect("closed sphere");
        assert!(c.iter().all(|&k| k == FeatureClass::Smooth));
    }

    #[test]
    fn a_box_has_eight_corners_and_ridges_between() {
        let s = box_surface([0.0; 3], [1.0, 2.0, 3.0], 4);
        let c = feature_classes(&s, &all_walls(&s)).expect("closed box");
        assert_eq!(vertices_of(&c, FeatureClass::Corner).len(), 8);
        // 12 edges of 4 segments: 3 interior vertices each
        assert_eq!(vertices_of(&c, FeatureClass::Ridge).len(), 12 * 3);
        assert_eq!(vertices_of(&c, FeatureClass::Smooth).len(), s.points.len() - 8 - 36);
        // seen from inside (a farfield box), the same edges are concave
        let c = feature_classes(&inward_box([0.0; 3], [1.0, 2.0, 3.0], 4), &[true]).expect("closed box");
        assert_eq!(vertices_of(&c, FeatureClass::Corner).len(), 0);
        assert_eq!(vertices_of(&c, FeatureClass::Valley).len(), 8 + 12 * 3);
    }

    #[test]
    fn a_sharp_wing_has_a_trailing_edge() {
        // taper 0.5 and sweep 0.5: the trailing edge is the straight line x = 1
        let s = naca_wing(24, 10, 4.0, 0.5, 0.5, true);
        let c = feature_classes(&s, &all_walls(&s)).expect("closed wing");
        let te = vertices_of(&c, FeatureClass::TrailingEdge);
        // the 9 inner stations' trailing-edge points
        assert_eq!(te.len(), 9);
        for v in &te {
            assert!((s.points[v.idx()][0] - 1.0).abs() < 1e-9, "{v:?} is not on the trailing edge");
        }
        // its two ends meet the flat root and tip faces: corners
        let corners = vertices_of(&c, FeatureClass::Corner);
        assert!(corners.iter().any(|v| s.points[v.idx()][1] == 0.0 && s.points[v.idx()][0] == 1.0));
        // the rest of the root and tip outlines are ridges (90° convex); on the sides only the
        // leading edge (z = 0), whose panels meet at about 40° at 24 intervals per side
        let ridges = vertices_of(&c, FeatureClass::Ridge);
        assert!(ridges.iter().all(|v| {
            let p = s.points[v.idx()];
            p[1] == 0.0 || p[1] == 4.0 || p[2] == 0.0
        }));
        assert_eq!(vertices_of(&c, FeatureClass::Valley).len(), 0);
    }
}
