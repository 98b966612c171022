//! Farfield construction: a box or a (cube-projected) sphere around the body, with normals
//! pointing inward, toward the body (into the fluid).

use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};

/// The shape of a farfield built by strata.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum FarfieldSpec {
    /// An axis-aligned box extending `K` times the body's largest extent beyond it on every side.
    Box(f64),
    /// A sphere around the body centre with radius `K` times the body's largest extent (plus half
    /// the extent).
    Sphere(f64),
}

impl Default for FarfieldSpec {
    fn default() -> Self {
        FarfieldSpec::Box(5.0)
    }
}

impl FarfieldSpec {
    /// Parses `box:K` or `sphere:K` (K > 0).
    pub fn parse(s: &str) -> Option<Self> {
        let (kind, k) = s.split_once(':')?;
        let k: f64 = k.trim().parse().ok()?;
        if !(k.is_finite() && k > 0.0) {
            return None;
        }
        match kind.trim() {
            "box" => Some(FarfieldSpec::Box(k)),
            "sphere" => Some(FarfieldSpec::Sphere(k)),
            _ => None,
        }
    }
}

/// Builds the farfield surface around the bounding box `(lo, hi)` with `n` divisions per box
/// edge (structured, each square split into two triangles along alternating diagonals).
///
/// Triangles are oriented with normals pointing into the box (toward the body). The patch is
/// named `farfield` with kind [`BoundaryKind::Farfield`].
pub fn build_farfield(lo: [f64; 3], hi: [f64; 3], spec: FarfieldSpec, n: usize) -> SurfaceMesh {
    let n = n.max(1);
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max).max(f64::MIN_POSITIVE);
    let centre = [(lo[0] + hi[0]) * 0.5, (lo[1] + hi[1]) * 0.5, (lo[2] + hi[2]) * 0.5];
    let (blo, bhi) = match spec {
        FarfieldSpec::Box(k) | FarfieldSpec::Sphere(k) => {
            let m = k * ext;
            ([lo[0] - m, lo[1] - m, lo[2] - m], [hi[0] + m, hi[1] + m, hi[2] + m])
        }
    };
    let mut s = box_surface(blo, bhi, n);
    if let FarfieldSpec::Sphere(k) = spec {
        let r = k * ext + 0.5 * ext;
        for p in &mut s.points {
            let d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            *p = [centre[0] + d[0] * r / l, centre[1] + d[1] * r / l, centre[2] + d[2] * r / l];
        }
    }
    s.patches = vec![Patch::new("farfield", BoundaryKind::Farfield)];
    s
}

/// A closed box surface `[lo, hi]` with `n × n` squares per face, normals pointing **inward**.
pub(crate) fn box_surface(lo: [f64; 3], hi: [f64; 3], n: usize) -> SurfaceMesh {
    box_surface_divisions(lo, hi, [n; 3])
}

/// A closed box surface `[lo, hi]` with `dims[d]` divisions along axis `d` (each face's squares
/// split into two triangles along alternating diagonals), normals pointing **inward**. The
/// points of the faces `x[d] = lo[d]` and `x[d] = hi[d]` have that coordinate exactly.
pub(crate) fn box_surface_divisions(lo: [f64; 3], hi: [f64; 3], dims: [usize; 3]) -> SurfaceMesh {
    let dims = dims.map(|n| n.max(1));
    let [nx, ny, nz] = dims;
    // Lattice points on the box surface, indexed by (i, j, k), kept when on a face.
    let idx = |i: usize, j: usize, k: usize| (i * (ny + 1) + j) * (nz + 1) + k;
    let mut map = vec![u32::MAX; (nx + 1) * (ny + 1) * (nz + 1)];
    let mut points = Vec::new();
    for i in 0..=nx {
        for j in 0..=ny {
            for k in 0..=nz {
                if i == 0 || i == nx || j == 0 || j == ny || k == 0 || k == nz {
                    map[idx(i, j, k)] = points.len() as u32;
                    let t = |a: usize, d: usize| {
                        if a == dims[d] {
                            hi[d]
                        } else {
                            lo[d] + (hi[d] - lo[d]) * a as f64 / dims[d] as f64
                        }
                    };
                    points.push([t(i, 0), t(j, 1), t(k, 2)]);
                }
            }
        }
    }
    let mut tris = Vec::new();
    // For each axis d and side (0 or dims[d]), the face's squares. (u, v) are the other two
    // axes in cyclic order so that u × v = +e_d.
    for d in 0..3 {
        let (u, v) = ((d + 1) % 3, (d + 2) % 3);
        for side in [0, dims[d]] {
            for a in 0..dims[u] {
                for b in 0..dims[v] {
                    let corner = |da: usize, db: usize| {
                        let mut c = [0usize; 3];
                        c[d] = side;
                        c[u] = a + da;
                        c[v] = b + db;
                        VertexId(map[idx(c[0], c[1], c[2])])
                    };
                    let (p00, p10, p11, p01) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
                    // (p00, p10, p11) has normal +e_d; inward is +e_d on side 0, -e_d on the other.
                    let quad = if side == 0 { [p00, p10, p11, p01] } else { [p00, p01, p11, p10] };
                    if (a + b) % 2 == 0 {
                        tris.push([quad[0], quad[1], quad[2]]);
                        tris.push([quad[0], quad[2], quad[3]]);
                    } else {
                        tris.push([quad[0], quad[1], quad[3]]);
                        tris.push([quad[1], quad[2], quad[3]]);
                    }
                }
            }
        }
    }
    let tri_patch = vec![PatchId(0); tris.len()];
    SurfaceMesh { points, tris, tri_patch, patches: vec![Patch::new("farfield", BoundaryKind::Farfield)] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::geom::tet_volume;

    fn enclosed_volume(s: &SurfaceMesh) -> f64 {
        s.tris
            .iter()
            .map(|t| tet_volume([0.0; 3], s.points[t[0].idx()], s.points[t[1].idx()], s.points[t[2].idx()]))
            .sum()
    }

    #[test]
    fn box_is_closed_and_inward() {
        for n in [1, 2, 5] {
            let s = build_farfield([0.0; 3], [1.0; 3], FarfieldSpec::Box(1.0), n);
            assert_eq!(s.tris.len(), 12 * n * n);
            assert_eq!(s.points.len(), 6 * n * n + 2);
            // inward normals: the enclosed volume computed with outward convention is negative
            let v = enclosed_volume(&s);
            assert!((v + 27.0).abs() < 1e-9, "volume {v}");
            // every edge used exactly twice, in opposite directions
            let mut edges: Vec<(u32, u32)> =
                s.tris.iter().flat_map(|t| (0..3).map(move |e| (t[e].0, t[(e + 1) % 3].0))).collect();
            edges.sort();
            for w in edges.windows(2) {
                assert_ne!(w[0], w[1], "edge used twice in the same direction");
            }
            for &(a, b) in &edges {
                assert!(edges.binary_search(&(b, a)).is_ok());
            }
        }
    }

    #[test]
    fn sphere_farfield_is_inward() {
        let s = build_farfield([-1.0; 3], [1.0; 3], FarfieldSpec::Sphere(2.0), 6);
        assert!(enclosed_volume(&s) < 0.0);
        assert_eq!(FarfieldSpec::parse("sphere:3"), Some(FarfieldSpec::Sphere(3.0)));
        assert_eq!(FarfieldSpec::parse("box:0"), None);
        assert_eq!(FarfieldSpec::parse("cone:1"), None);
    }
}
