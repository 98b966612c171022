//! Symmetry planes and half models (algorithms.md §6; architecture.md §4 `--symmetry`,
//! `--symmetry-plane`).
//!
//! * A symmetry patch must lie in a plane. Its points are put exactly on the plane when they
//!   are within [`PLANE_SNAP_TOLERANCE`] of an axis-aligned one (CAD exports leave a few
//!   points of a root face 1e-8 off `y = 0`; the move is reported), and a patch that is not
//!   planar after that (exactly, [`strata_mesh::plane::plane_of_points`]) is refused, naming
//!   the file and the patch.
//! * A **half model**: a body cut by a symmetry plane, in a farfield strata builds. Given open
//!   on the plane (`--symmetry-plane y=0`; every open edge must lie on the plane), or closed by
//!   its symmetry patch (`--symmetry PATCH` with no farfield in the input; the patch's
//!   triangles are removed). The farfield box of [`crate::farfield`] is cut at the plane (its
//!   face on the plane dropped) and the plane region between the box's rim and the body's
//!   open loops is triangulated exactly on the plane ([`strata_remesh::plane`]): the result
//!   is one closed shell, farfield + symmetry + walls, the fluid inside.
//! * After the layers, each plane the layers marched in is re-meshed around its band
//!   ([`close_planes`]): its triangles in the cap and in the final boundary are the
//!   triangulation of the region the band leaves, conforming to the band and to the farfield.

use serde::Serialize;
use strata_layers::LayerOutput;
use strata_mesh::geom::norm;
use strata_mesh::plane::{plane_of_points, Plane};
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};
use strata_remesh::plane::{mesh_plane_region, PlaneMeshParams};

use crate::farfield::{box_surface_divisions, FarfieldSpec};
use crate::Error;

/// Largest distance, as a fraction of the surface's bounding-box diagonal, at which a point of
/// a symmetry patch or of a half model's open rim is moved onto the nearby axis-aligned plane.
pub const PLANE_SNAP_TOLERANCE: f64 = 1e-9;

/// Parses a symmetry plane: `x=V`, `y=V`, `z=V`, or `a,b,c,d` for `a·x + b·y + c·z + d = 0`
/// (`(a, b, c)` not zero; a normal along an axis gives the axis-aligned plane).
pub fn parse_plane(s: &str) -> Option<Plane> {
    let s = s.trim();
    if let Some((axis, v)) = s.split_once('=') {
        let k = match axis.trim() {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => return None,
        };
        let v: f64 = v.trim().parse().ok()?;
        return v.is_finite().then(|| Plane::axis_aligned(k, v));
    }
    let c: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().ok()?;
    if c.len() != 4 || !c.iter().all(|x| x.is_finite()) {
        return None;
    }
    let n = [c[0], c[1], c[2]];
    let l = norm(n);
    if l == 0.0 {
        return None;
    }
    let nonzero: Vec<usize> = (0..3).filter(|&k| n[k] != 0.0).collect();
    if nonzero.len() == 1 {
        let k = nonzero[0];
        return Some(Plane::axis_aligned(k, -c[3] / n[k]));
    }
    Some(Plane { normal: n.map(|x| x / l), offset: -c[3] / l, axis: None })
}

/// The plane of the points `vs` of `s`, moving them onto an axis-aligned plane first when they
/// are all within the snap tolerance of one (the plane through the coordinate most of them
/// share, ties to the smaller); returns the plane and how many points moved and how far.
fn snap_to_plane(s: &mut SurfaceMesh, vs: &[usize]) -> Option<(Plane, usize, f64)> {
    let pts: Vec<[f64; 3]> = vs.iter().map(|&v| s.points[v]).collect();
    if let Some(p) = plane_of_points(&pts) {
        return Some((p, 0, 0.0));
    }
    let (lo, hi) = s.bounding_box()?;
    let tol = PLANE_SNAP_TOLERANCE * norm([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]);
    for k in 0..3 {
        let mut c: Vec<f64> = pts.iter().map(|p| p[k]).collect();
        c.sort_by(f64::total_cmp);
        // the most frequent value
        let (mut best, mut best_n, mut i) = (c[0], 0, 0);
        while i < c.len() {
            let j = i + c[i..].iter().take_while(|&&x| x == c[i]).count();
            if j - i > best_n {
                best = c[i];
                best_n = j - i;
            }
            i = j;
        }
        if pts.iter().all(|p| (p[k] - best).abs() <= tol) {
            let mut moved = 0;
            let mut far: f64 = 0.0;
            for &v in vs {
                let d = (s.points[v][k] - best).abs();
                if d > 0.0 {
                    moved += 1;
                    far = far.max(d);
                    s.points[v][k] = best;
                }
            }
            return Some((Plane::axis_aligned(k, best), moved, far));
        }
    }
    None
}

fn axis_name(k: usize) -> char {
    ['x', 'y', 'z'][k]
}

/// `y = 0` or `0.6·x + 0.8·y = 1.5`.
pub fn describe_plane(p: &Plane) -> String {
    match p.axis {
        Some(k) => format!("{} = {}", axis_name(k), p.offset),
        None => format!("{}·x + {}·y + {}·z = {}", p.normal[0], p.normal[1], p.normal[2], p.offset),
    }
}

/// The planes of the symmetry patches of `s` (patch order), their points snapped onto nearby
/// axis-aligned planes (with a warning); a non-planar symmetry patch is refused.
pub fn symmetry_planes(
    file: &str,
    s: &mut SurfaceMesh,
    warnings: &mut Vec<String>,
) -> Result<Vec<(PatchId, Plane)>, Error> {
    let mut out = Vec::new();
    for p in 0..s.patches.len() {
        if s.patches[p].kind != BoundaryKind::Symmetry {
            continue;
        }
        let vs = patch_vertices(s, PatchId::from_idx(p));
        let name = s.patches[p].name.clone();
        let Some((plane, moved, far)) = snap_to_plane(s, &vs) else {
            return Err(Error::InvalidSurface {
                file: file.into(),
                reason: format!("symmetry patch '{name}' does not lie in a plane"),
                elements: Vec::new(),
            });
        };
        if moved > 0 {
            warnings.push(format!(
                "{file}: {moved} points of symmetry patch '{name}' moved onto the plane {} (by at most {far:e})",
                describe_plane(&plane)
            ));
        }
        out.push((PatchId::from_idx(p), plane));
    }
    Ok(out)
}

fn patch_vertices(s: &SurfaceMesh, patch: PatchId) -> Vec<usize> {
    let mut used = vec![false; s.points.len()];
    let mut vs = Vec::new();
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        if *p == patch {
            for v in t {
                if !std::mem::replace(&mut used[v.idx()], true) {
                    vs.push(v.idx());
                }
            }
        }
    }
    vs
}

/// The edges of `s` used by one triangle only, each as its triangle traverses it.
fn open_edges(s: &SurfaceMesh) -> Vec<[VertexId; 2]> {
    let mut all: Vec<(u32, u32, u32, u32)> = Vec::new();
    for t in &s.tris {
        for e in 0..3 {
            let (a, b) = (t[e].0, t[(e + 1) % 3].0);
            all.push((a.min(b), a.max(b), a, b));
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
        if j - i == 1 {
            out.push([VertexId(all[i].2), VertexId(all[i].3)]);
        }
        i = j;
    }
    out
}

/// What [`close_half_model`] built.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HalfModel {
    /// The plane (`y = 0`, ...).
    pub plane: String,
    /// The symmetry patch closing it.
    pub patch: String,
    /// Triangles of the symmetry patch as built (before the layers).
    pub plane_triangles: usize,
    /// Triangles of the half farfield box.
    pub farfield_triangles: usize,
}

/// Makes a half model a closed domain (see the module doc): `s` has its symmetry patches
/// planar already ([`symmetry_planes`]). With `open_plane` the model must be open on it; else
/// the symmetry patches (on one axis-aligned plane) are removed and the model closed again.
/// Returns `None` (nothing done) when the model is not a half model: no symmetry plane, or a
/// farfield in the input (the symmetry patch then bounds the user's domain).
pub fn close_half_model(
    file: &str,
    s: &mut SurfaceMesh,
    planes: &[(PatchId, Plane)],
    open_plane: Option<Plane>,
    spec: FarfieldSpec,
    divisions: usize,
    warnings: &mut Vec<String>,
) -> Result<Option<HalfModel>, Error> {
    let has_far = s.patches.iter().any(|p| p.kind == BoundaryKind::Farfield);
    let bad = |reason: String| Error::InvalidSurface { file: file.into(), reason, elements: Vec::new() };
    let (plane, patch) = match open_plane {
        Some(p) => {
            if has_far {
                return Err(bad(format!(
                    "--symmetry-plane {}: the input has a farfield patch; a half model open on the plane gets a half farfield built by strata",
                    describe_plane(&p)
                )));
            }
            let name = (0..)
                .map(|k| if k == 0 { "symmetry".to_string() } else { format!("symmetry_{k}") })
                .find(|n| s.patches.iter().all(|q| &q.name != n))
                .unwrap_or_else(|| "symmetry".into());
            s.patches.push(Patch::new(name, BoundaryKind::Symmetry));
            (p, PatchId::from_idx(s.patches.len() - 1))
        }
        None => {
            if has_far || planes.is_empty() {
                return Ok(None);
            }
            let (patch, p) = planes[0];
            if let Some((q, other)) = planes.iter().find(|(_, q)| !q.same_as(&p)).map(|(a, q)| (q, a)) {
                return Err(bad(format!(
                    "symmetry patches '{}' ({}) and '{}' ({}) lie on different planes: a half model has one symmetry plane",
                    s.patches[patch.idx()].name,
                    describe_plane(&p),
                    s.patches[other.idx()].name,
                    describe_plane(q)
                )));
            }
            // the half model closed by its symmetry patches: drop them
            let keep: Vec<bool> = s.tri_patch.iter().map(|q| !planes.iter().any(|(sp, _)| sp == q)).collect();
            let mut k = 0;
            s.tris.retain(|_| {
                k += 1;
                keep[k - 1]
            });
            let mut k = 0;
            s.tri_patch.retain(|_| {
                k += 1;
                keep[k - 1]
            });
            (p, patch)
        }
    };
    let Some(k) = plane.axis else {
        return Err(bad(format!(
            "the half farfield is built for axis-aligned symmetry planes only, not {}; give the farfield in the input",
            describe_plane(&plane)
        )));
    };
    let c = plane.offset;
    // the open rim: on the plane (snapped when within the tolerance)
    let rim = open_edges(s);
    if rim.is_empty() {
        return Err(bad(format!("the model is not open on the symmetry plane {}", describe_plane(&plane))));
    }
    let (lo, hi) = s.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
    let tol = PLANE_SNAP_TOLERANCE * norm([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]);
    let mut moved = 0;
    for e in &rim {
        for v in e {
            let q = &mut s.points[v.idx()];
            if q[k] != c {
                if (q[k] - c).abs() > tol {
                    return Err(bad(format!(
                        "the model's open edge {}-{} does not lie on the symmetry plane {} (point {} at {:?})",
                        e[0],
                        e[1],
                        describe_plane(&plane),
                        v,
                        *q
                    )));
                }
                q[k] = c;
                moved += 1;
            }
        }
    }
    if moved > 0 {
        warnings
            .push(format!("{file}: {moved} points of the open rim moved onto the plane {}", describe_plane(&plane)));
    }
    // the side of the body
    let used = used_points(s);
    let above = used.iter().filter(|&&v| s.points[v][k] > c).count();
    let below = used.iter().filter(|&&v| s.points[v][k] < c).count();
    if above > 0 && below > 0 {
        return Err(bad(format!("the model lies on both sides of the symmetry plane {}", describe_plane(&plane))));
    }
    let side = if below > 0 { -1.0 } else { 1.0 };
    // the half box: the half on the body's side of the farfield box the mirrored full model
    // would get (its bounding box reflected at the plane), with half the divisions across
    let (mut lo, mut hi) = (lo, hi);
    if side > 0.0 {
        lo[k] = c - (hi[k] - c);
    } else {
        hi[k] = c + (c - lo[k]);
    }
    let ext = (0..3).map(|d| hi[d] - lo[d]).fold(0.0f64, f64::max).max(f64::MIN_POSITIVE);
    let m = match spec {
        FarfieldSpec::Box(kk) | FarfieldSpec::Sphere(kk) => kk * ext,
    };
    if matches!(spec, FarfieldSpec::Sphere(_)) {
        warnings.push("a half model gets a half farfield box (a sphere farfield is not cut at the plane)".into());
    }
    let (mut blo, mut bhi) = ([lo[0] - m, lo[1] - m, lo[2] - m], [hi[0] + m, hi[1] + m, hi[2] + m]);
    if side > 0.0 {
        blo[k] = c;
    } else {
        bhi[k] = c;
    }
    let mut dims = [divisions; 3];
    dims[k] = divisions.div_ceil(2);
    let mut far = box_surface_divisions(blo, bhi, dims);
    let on_plane = |t: &[VertexId; 3], pts: &[[f64; 3]]| t.iter().all(|v| pts[v.idx()][k] == c);
    let keep: Vec<bool> = far.tris.iter().map(|t| !on_plane(t, &far.points)).collect();
    let mut i = 0;
    far.tris.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    far.tri_patch.truncate(far.tris.len());
    let far_tris = far.tris.len();
    let base = s.points.len() as u32;
    let far_patch = PatchId::from_idx(s.patches.len());
    s.patches.push(Patch::new(
        (0..)
            .map(|k| if k == 0 { "farfield".to_string() } else { format!("farfield_{k}") })
            .find(|n| s.patches.iter().all(|q| &q.name != n))
            .unwrap_or_else(|| "farfield".into()),
        BoundaryKind::Farfield,
    ));
    s.points.extend_from_slice(&far.points);
    for t in &far.tris {
        s.tris.push(t.map(|v| VertexId(v.0 + base)));
        s.tri_patch.push(far_patch);
    }
    // the plane region between the box's rim and the body's rim
    let rim = open_edges(s);
    let mut normal = [0.0; 3];
    normal[k] = side;
    let region = mesh_plane_region(&s.points, &rim, &plane, normal, &PlaneMeshParams::default())
        .map_err(|e| bad(format!("closing the half model on {}: {e}", describe_plane(&plane))))?;
    s.points.extend_from_slice(&region.new_points);
    for t in &region.tris {
        s.tris.push(*t);
        s.tri_patch.push(patch);
    }
    compact_points(s);
    Ok(Some(HalfModel {
        plane: describe_plane(&plane),
        patch: s.patches[patch.idx()].name.clone(),
        plane_triangles: region.tris.len(),
        farfield_triangles: far_tris,
    }))
}

fn used_points(s: &SurfaceMesh) -> Vec<usize> {
    let mut used = vec![false; s.points.len()];
    for t in &s.tris {
        for v in t {
            used[v.idx()] = true;
        }
    }
    (0..s.points.len()).filter(|&v| used[v]).collect()
}

/// Drops the points no triangle uses, keeping the order of the rest.
fn compact_points(s: &mut SurfaceMesh) {
    let used = used_points(s);
    if used.len() == s.points.len() {
        return;
    }
    let mut new_id = vec![u32::MAX; s.points.len()];
    for (i, &v) in used.iter().enumerate() {
        new_id[v] = i as u32;
    }
    s.points = used.iter().map(|&v| s.points[v]).collect();
    for t in &mut s.tris {
        *t = t.map(|v| VertexId(new_id[v.idx()]));
    }
}

/// A boundary triangle with its patch.
pub type PatchTri = ([VertexId; 3], PatchId);

/// A plane re-meshed around its band after the layers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlaneClosure {
    /// Patch name.
    pub patch: String,
    /// Patch kind (`symmetry`, `farfield`, ...).
    pub kind: &'static str,
    /// The plane.
    pub plane: String,
    /// Wall nodes marching in it.
    pub nodes: usize,
    /// Band quads (prism sides).
    pub band_quads: usize,
    /// Band triangles (pyramid and tet sides).
    pub band_triangles: usize,
    /// Triangles of the re-meshed region.
    pub triangles: usize,
    /// Points added inside it.
    pub new_points: usize,
    /// Whether the refinement finished within its budget.
    pub refinement_complete: bool,
}

/// Re-meshes every plane the layers marched in around its band ([`LayerOutput::planes`]) and
/// closes the cap with it: the new points are appended to `lay.mesh.points` and
/// `lay.cap.points` alike, the triangles to the cap with the plane's patch. Returns the
/// triangles (for the final boundary, with their patches) and what was done per plane. A band
/// without any face (no column on it moved) gets the plane's own triangles back.
pub fn close_planes(
    s: &SurfaceMesh,
    lay: &mut LayerOutput,
) -> Result<(Vec<PatchTri>, Vec<PlaneClosure>), strata_remesh::plane::PlaneMeshError> {
    let mut tris = Vec::new();
    let mut info = Vec::new();
    for band in &lay.planes {
        let kind = s.patches[band.patch.idx()].kind.as_str();
        let name = s.patches[band.patch.idx()].name.clone();
        let mut closure = PlaneClosure {
            patch: name,
            kind,
            plane: describe_plane(&band.plane),
            nodes: band.num_nodes,
            band_quads: band.quads.len(),
            band_triangles: band.tris.len(),
            triangles: 0,
            new_points: 0,
            refinement_complete: true,
        };
        let start = tris.len();
        if band.quads.is_empty() && band.tris.is_empty() {
            for (t, p) in s.tris.iter().zip(&s.tri_patch) {
                if *p == band.patch {
                    tris.push((*t, *p));
                }
            }
        } else {
            let m = mesh_plane_region(
                &lay.mesh.points,
                &band.boundary_edges,
                &band.plane,
                band.fluid_normal,
                &PlaneMeshParams::default(),
            )?;
            lay.mesh.points.extend_from_slice(&m.new_points);
            lay.cap.points.extend_from_slice(&m.new_points);
            closure.new_points = m.new_points.len();
            closure.refinement_complete = m.refinement_complete;
            tris.extend(m.tris.iter().map(|t| (*t, band.patch)));
        }
        closure.triangles = tris.len() - start;
        for (t, p) in &tris[start..] {
            lay.cap.tris.push(*t);
            lay.cap.tri_patch.push(*p);
        }
        info.push(closure);
    }
    Ok((tris, info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_parse() {
        assert_eq!(parse_plane("y=0"), Some(Plane::axis_aligned(1, 0.0)));
        assert_eq!(parse_plane(" z = -2.5 "), Some(Plane::axis_aligned(2, -2.5)));
        assert_eq!(parse_plane("0,2,0,-3"), Some(Plane::axis_aligned(1, 1.5)));
        let p = parse_plane("3,4,0,-10").unwrap();
        assert_eq!(p.axis, None);
        assert!((p.offset - 2.0).abs() < 1e-15 && (p.normal[0] - 0.6).abs() < 1e-15);
        assert_eq!(parse_plane("w=1"), None);
        assert_eq!(parse_plane("0,0,0,1"), None);
        assert_eq!(parse_plane("1,2,3"), None);
    }
}
