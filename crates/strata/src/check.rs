//! `strata check` of a volume mesh: validity and conformity
//! ([`strata_mesh::check::check_volume`]) plus the quality summary
//! ([`strata_mesh::quality::summarize`]), computed in one fused pass
//! ([`strata_mesh::check::check_volume_with_quality`]).

use serde_json::{json, Value};
use strata_mesh::check::{check_volume_with_quality, VolumeReport};
use strata_mesh::quality::{QualitySummary, Stats};
use strata_mesh::VolumeMesh;

/// The verdict on a volume mesh.
#[derive(Clone, Debug)]
pub struct VolumeCheck {
    /// Validity, conformity and boundary checks.
    pub report: VolumeReport,
    /// Quality measures.
    pub quality: QualitySummary,
}

/// Checks a volume mesh.
pub fn volume_check(mesh: &VolumeMesh) -> VolumeCheck {
    let (report, quality) = check_volume_with_quality(mesh);
    VolumeCheck { report, quality }
}

/// `min`, `max`, `mean` of a [`Stats`] as JSON (`null` when empty).
pub fn stats_json(s: &Stats) -> Value {
    if s.count == 0 {
        return Value::Null;
    }
    json!({"min": s.min, "max": s.max, "mean": s.mean(), "count": s.count})
}

/// The quality part of the report (architecture.md §4 keys).
pub fn quality_json(q: &QualitySummary) -> Value {
    json!({
        "inverted": q.num_inverted,
        "prism_scaled_aspect_ratio": {
            "min": if q.prism_rho.count > 0 { json!(q.prism_rho.min) } else { Value::Null },
            "mean": if q.prism_rho.count > 0 { json!(q.prism_rho.mean()) } else { Value::Null },
            "below_0_2": q.prism_rho_low,
            "below_0_2_fraction": q.prism_rho_low_fraction,
        },
        "prism_equiangle_skewness": {
            "max": if q.prism.skewness.count > 0 { json!(q.prism.skewness.max) } else { Value::Null },
            "above_0_9": q.prism_skew_poor,
            "above_0_9_fraction": q.prism_skew_poor_fraction,
        },
        "tet_dihedral_deg": {
            "min": if q.tet_dihedral_min_deg.count > 0 { json!(q.tet_dihedral_min_deg.min) } else { Value::Null },
            "max": if q.tet_dihedral_max_deg.count > 0 { json!(q.tet_dihedral_max_deg.max) } else { Value::Null },
        },
        "scaled_jacobian_min": {
            "tet": stats_json(&q.tet.scaled_jacobian),
            "pyramid": stats_json(&q.pyramid.scaled_jacobian),
            "prism": stats_json(&q.prism.scaled_jacobian),
        },
        "equiangle_skewness": {
            "tet": stats_json(&q.tet.skewness),
            "pyramid": stats_json(&q.pyramid.skewness),
            "prism": stats_json(&q.prism.skewness),
        },
    })
}

impl VolumeCheck {
    /// Valid and conforming with a valid boundary.
    pub fn is_valid(&self) -> bool {
        self.report.is_valid()
    }

    /// Human-readable summary: the report and the quality figures.
    pub fn summary_text(&self) -> String {
        let q = &self.quality;
        let mut s = self.report.to_string();
        s.push_str(&format!("  inverted cells: {}\n", q.num_inverted));
        if q.prism.count > 0 {
            s.push_str(&format!(
                "  prisms: scaled aspect ratio min {:.4}, {:.3} % below 0.2; equiangle skewness max {:.4}, {:.3} % above 0.9\n",
                q.prism_rho.min,
                100.0 * q.prism_rho_low_fraction,
                q.prism.skewness.max,
                100.0 * q.prism_skew_poor_fraction
            ));
        }
        if q.tet.count > 0 {
            s.push_str(&format!(
                "  tets: dihedral angles {:.3}° .. {:.3}°, equiangle skewness max {:.4}\n",
                q.tet_dihedral_min_deg.min, q.tet_dihedral_max_deg.max, q.tet.skewness.max
            ));
        }
        if q.pyramid.count > 0 {
            s.push_str(&format!(
                "  pyramids: scaled Jacobian min {:.4}, equiangle skewness max {:.4}\n",
                q.pyramid.scaled_jacobian.min, q.pyramid.skewness.max
            ));
        }
        s
    }

    /// The report as JSON.
    pub fn to_json(&self) -> Value {
        let r = &self.report;
        let list = |total: usize, items: Vec<String>| json!({"count": total, "first": items});
        json!({
            "valid": r.is_valid(),
            "conforming": r.is_conforming(),
            "boundary_valid": r.is_boundary_valid(),
            "points": r.num_points,
            "cells": {"tet": r.num_cells[0], "pyramid": r.num_cells[1], "prism": r.num_cells[2], "hex": r.num_cells[3]},
            "boundary_faces": r.num_boundary_faces,
            "inverted_cells": list(r.inverted_cells.total, r.inverted_cells.items.iter().map(|c| c.to_string()).collect()),
            "degenerate_cells": list(r.degenerate_cells.total, r.degenerate_cells.items.iter().map(|c| c.to_string()).collect()),
            "nonconforming_faces": list(r.nonconforming_faces.total, r.nonconforming_faces.items.iter().map(|c| format!("{c:?}")).collect()),
            "overused_faces": r.overused_faces.total,
            "misoriented_interior_faces": r.misoriented_interior_faces.total,
            "duplicate_cells": r.duplicate_cells.total,
            "uncovered_boundary_faces": r.uncovered_boundary_faces.total,
            "stray_boundary_faces": r.stray_boundary_faces.total,
            "misoriented_boundary_faces": r.misoriented_boundary_faces.total,
            "open_boundary_edges": r.open_boundary_edges.total,
            "unused_points": r.unused_points.total,
            "quality": quality_json(&self.quality),
        })
    }
}

/// Orients every listed boundary face of `mesh` like the cell face it lies on, normal into the
/// mesh (the internal convention). Formats such as Gmsh MSH orient boundary elements by their
/// CAD surface, not by the volume, so meshes read from files go through this before
/// [`volume_check`]. Faces that match no cell boundary face are left as they are (the check
/// reports them). Returns the number of faces turned around.
pub fn orient_boundary_faces(mesh: &mut VolumeMesh) -> usize {
    use strata_mesh::volume_topology::{face_key, VolumeTopology};
    let topo = VolumeTopology::build(mesh);
    let (tris, quads) = topo.boundary_faces_inward(mesh);
    let mut inward: Vec<([u32; 4], Vec<strata_mesh::VertexId>)> =
        tris.iter().map(|t| (face_key(t), t.to_vec())).chain(quads.iter().map(|q| (face_key(q), q.to_vec()))).collect();
    inward.sort_unstable_by_key(|e| e.0);
    let find = |vs: &[strata_mesh::VertexId]| {
        let k = face_key(vs);
        inward.binary_search_by(|e| e.0.cmp(&k)).ok().map(|i| &inward[i].1)
    };
    let mut flipped = 0;
    for t in &mut mesh.bnd_tris {
        if let Some(w) = find(t) {
            if strata_mesh::volume_topology::is_reversed_cycle(w, t) {
                t.copy_from_slice(w);
                flipped += 1;
            }
        }
    }
    for q in &mut mesh.bnd_quads {
        if let Some(w) = find(q) {
            if strata_mesh::volume_topology::is_reversed_cycle(w, q) {
                q.copy_from_slice(w);
                flipped += 1;
            }
        }
    }
    flipped
}
