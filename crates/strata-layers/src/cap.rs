//! The cap surface: the final front faces plus the untouched non-wall boundary triangles, the
//! closed surface that bounds the rest of the domain for the tetrahedral fill
//! (algorithms.md §0 pipeline step 4).

use strata_mesh::{PatchId, SurfaceMesh, VertexId};

use crate::front::Front;

/// Builds the cap. Its points are the layer mesh's points (same ids); its triangles are the
/// final front faces (normal away from the wall, into the remaining fluid), with the patch of
/// their wall triangle, in the order of the wall triangles in `surface` (by `face_src`,
/// whatever the front's own numbering), then the fan faces (`face_src` none, in front order,
/// [`crate::fans`]), followed by the non-wall triangles of the input with their patches.
pub fn build_cap(surface: &SurfaceMesh, walls: &[bool], front: &Front, points: &[[f64; 3]]) -> SurfaceMesh {
    let mut tris: Vec<[VertexId; 3]> = Vec::with_capacity(surface.tris.len());
    let mut tri_patch: Vec<PatchId> = Vec::with_capacity(surface.tris.len());
    // the front faces in the order of their wall triangles (`face_src`, distinct)
    let mut face_of_tri = vec![u32::MAX; surface.tris.len()];
    for (f, s) in front.face_src.iter().enumerate() {
        if s.is_some() {
            face_of_tri[s.idx()] = f as u32;
        }
    }
    let fan_faces = front.face_src.iter().enumerate().filter(|(_, s)| !s.is_some()).map(|(f, _)| f);
    for f in face_of_tri.into_iter().filter(|&f| f != u32::MAX).map(|f| f as usize).chain(fan_faces) {
        let t = front.faces[f];
        tris.push([front.node_top[t[0].idx()], front.node_top[t[1].idx()], front.node_top[t[2].idx()]]);
        tri_patch.push(front.face_patch[f]);
    }
    for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
        if !walls[p.idx()] {
            tris.push(*t);
            tri_patch.push(*p);
        }
    }
    SurfaceMesh { points: points.to_vec(), tris, tri_patch, patches: surface.patches.clone() }
}
