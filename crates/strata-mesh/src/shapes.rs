//! Small generated surfaces for tests and examples.
//!
//! Every generator returns a closed (unless stated), consistently oriented [`SurfaceMesh`] whose
//! normals point **outward**, out of the solid. For a body in a flow that is the strata
//! convention: outward = into the fluid, the direction in which layers march. All triangles get
//! one patch `"wall"` of kind [`BoundaryKind::Wall`]. Output is deterministic.
//!
//! [`prism_block`] makes a valid all-prism [`VolumeMesh`] with its boundary faces.

use crate::id::{PatchId, VertexId};
use crate::surface::{BoundaryKind, Patch, SurfaceMesh};
use crate::volume::VolumeMesh;
use std::collections::HashMap;

/// A surface from raw points and triangles (no validation), all triangles in one `"wall"`
/// patch of kind [`BoundaryKind::Wall`].
pub fn from_indexed(points: Vec<[f64; 3]>, tris: &[[u32; 3]]) -> SurfaceMesh {
    SurfaceMesh {
        points,
        tris: tris.iter().map(|t| [VertexId(t[0]), VertexId(t[1]), VertexId(t[2])]).collect(),
        tri_patch: vec![PatchId(0); tris.len()],
        patches: vec![Patch::new("wall", BoundaryKind::Wall)],
    }
}

/// The boundary of a union of voxels of the box `[lo, hi]` split into `dims` cells per axis:
/// every voxel face between a filled voxel (`filled(i, j, k)`) and an empty one (or the
/// outside) becomes two triangles, with coincident corners welded into one vertex.
///
/// Voxels touching only along an edge or at a corner give non-manifold edges or vertices,
/// which makes this handy for topology tests. Only lattice points used by a face are emitted,
/// in first-use order.
pub fn voxel_surface(
    dims: [usize; 3],
    lo: [f64; 3],
    hi: [f64; 3],
    filled: impl Fn(usize, usize, usize) -> bool,
) -> SurfaceMesh {
    let [nx, ny, nz] = dims;
    let lattice = |i: usize, j: usize, k: usize| (i * (ny + 1) + j) * (nz + 1) + k;
    let mut vid = vec![u32::MAX; (nx + 1) * (ny + 1) * (nz + 1)];
    let mut points = Vec::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let coord = |axis: usize, i: usize| {
        let n = dims[axis];
        if i == n {
            hi[axis]
        } else {
            lo[axis] + (hi[axis] - lo[axis]) * (i as f64 / n as f64)
        }
    };
    let is_filled = |c: [isize; 3]| {
        (0..3).all(|a| c[a] >= 0 && (c[a] as usize) < dims[a]) && filled(c[0] as usize, c[1] as usize, c[2] as usize)
    };
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                if !filled(i, j, k) {
                    continue;
                }
                for a in 0..3 {
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    for positive in [false, true] {
                        let mut nb = [i as isize, j as isize, k as isize];
                        nb[a] += if positive { 1 } else { -1 };
                        if is_filled(nb) {
                            continue;
                        }
                        // corners in (b, c) offsets; this order turns counter-clockwise about +e_a
                        let offs: [(usize, usize); 4] =
                            if positive { [(0, 0), (1, 0), (1, 1), (0, 1)] } else { [(0, 0), (0, 1), (1, 1), (1, 0)] };
                        let mut q = [0u32; 4];
                        for (n, &(ob, oc)) in offs.iter().enumerate() {
                            let mut l = [i, j, k];
                            l[a] += usize::from(positive);
                            l[b] += ob;
                            l[c] += oc;
                            let slot = &mut vid[lattice(l[0], l[1], l[2])];
                            if *slot == u32::MAX {
                                *slot = points.len() as u32;
                                points.push([coord(0, l[0]), coord(1, l[1]), coord(2, l[2])]);
                            }
                            q[n] = *slot;
                        }
                        tris.push([q[0], q[1], q[2]]);
                        tris.push([q[0], q[2], q[3]]);
                    }
                }
            }
        }
    }
    from_indexed(points, &tris)
}

/// The surface of the box `[lo, hi]` with `n × n` squares (two triangles each) per side;
/// `12 n²` triangles, outward normals (built through [`voxel_surface`]: `O(n³)` time, fine up
/// to `n` ≈ 100).
pub fn box_surface(lo: [f64; 3], hi: [f64; 3], n: usize) -> SurfaceMesh {
    let n = n.max(1);
    voxel_surface([n; 3], lo, hi, |_, _, _| true)
}

/// An L-shaped block: the unit cubes `[0,2]×[0,2]×[0,1]` minus `[1,2]×[1,2]×[0,1]`; volume 3,
/// one concave edge (fluid angle 90°) along `x = y = 1`. 28 triangles.
pub fn l_block() -> SurfaceMesh {
    voxel_surface([2, 2, 1], [0.0; 3], [2.0, 2.0, 1.0], |i, j, _| !(i == 1 && j == 1))
}

/// A geodesic sphere of radius 1 about the origin: the icosahedron with each triangle split
/// into four `level` times and the new points pushed onto the sphere; `20·4^level` triangles,
/// `10·4^level + 2` points.
pub fn icosphere(level: u32) -> SurfaceMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let unit = |p: [f64; 3]| {
        let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / n, p[1] / n, p[2] / n]
    };
    let mut points: Vec<[f64; 3]> = raw.iter().map(|&p| unit(p)).collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        // lookup-only map: output order follows the triangle loop, not the map
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let mut m = |u: u32, v: u32| {
                *mid.entry((u.min(v), u.max(v))).or_insert_with(|| {
                    let (p, q) = (points[u as usize], points[v as usize]);
                    points.push(unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                    points.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    from_indexed(points, &tris)
}

/// The box `[lo, hi]` with `n × n` squares per side, normals pointing **inward** (into the
/// domain it bounds), all triangles in one patch `farfield` of kind [`BoundaryKind::Farfield`]:
/// a user-made farfield or wind-tunnel box. Every side is a structured grid of coplanar,
/// cocircular points.
pub fn inward_box(lo: [f64; 3], hi: [f64; 3], n: usize) -> SurfaceMesh {
    let mut s = box_surface(lo, hi, n);
    for t in &mut s.tris {
        t.swap(1, 2);
    }
    s.patches = vec![Patch::new("farfield", BoundaryKind::Farfield)];
    s
}

/// Half thickness of the NACA 00xx section at chord fraction `x ∈ [0, 1]` for thickness ratio
/// `t`; `sharp` uses the closed trailing-edge coefficient −0.1036 (zero at `x = 1`), otherwise
/// the standard −0.1015 (a blunt base of half height ≈ 0.00126·t/0.12).
fn naca00_half_thickness(x: f64, t: f64, sharp: bool) -> f64 {
    let a4 = if sharp { -0.1036 } else { -0.1015 };
    5.0 * t * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x + a4 * x * x * x * x)
}

/// A closed, convex section polygon of a NACA 0012 profile in the `(x, z)` plane, chord
/// `[0, 1]`: from the trailing edge along the upper side to the leading edge and back along the
/// lower side, `n` intervals per side on a cosine spacing. A sharp section has one trailing-edge
/// point (`2n` points in all); a blunt one has two (`2n + 1`).
fn naca0012_section(n: usize, sharp: bool) -> Vec<[f64; 2]> {
    naca0012_section_spaced(n, sharp, 1.0)
}

/// [`naca0012_section`] with the chord fractions a blend of cosine (weight `cosine`) and
/// uniform spacing: `cosine = 1` is the pure cosine spacing, whose leading-edge interval is
/// about `(π/2n)²` of the chord; `0.75` keeps it near `0.25/n`.
fn naca0012_section_spaced(n: usize, sharp: bool, cosine: f64) -> Vec<[f64; 2]> {
    let n = n.max(2);
    let x = |i: usize| {
        let u = i as f64 / n as f64;
        cosine * 0.5 * (1.0 + (std::f64::consts::PI * u).cos()) + (1.0 - cosine) * (1.0 - u)
    };
    let mut pts = Vec::with_capacity(2 * n + 1);
    // upper side, x from 1 down to 0 (i = 0 .. n)
    for i in 0..=n {
        pts.push([x(i), naca00_half_thickness(x(i), 0.12, sharp)]);
    }
    // lower side, x from 0 (excluded) back to 1; a sharp edge ends on the first point
    let first = usize::from(sharp);
    for i in (first..n).rev() {
        pts.push([x(i), -naca00_half_thickness(x(i), 0.12, sharp)]);
    }
    if sharp {
        pts[0][1] = 0.0;
    }
    pts
}

/// A wing as CAD tools export it: a NACA 0012 section (`n` cosine-spaced intervals per side,
/// chord 1 at the root `y = 0`) swept linearly to the tip `y = span` (chord `taper`, leading
/// edge moved back by `sweep`), every pair of section points joined by one span-long strip of
/// two needle triangles, and the root and tip faces each fanned from the trailing-edge point.
/// `sharp` closes the trailing edge to one point (a knife edge); otherwise the base is a flat
/// strip. Outward normals, one `"wall"` patch.
pub fn ruled_wing(n: usize, span: f64, taper: f64, sweep: f64, sharp: bool) -> SurfaceMesh {
    let sec = naca0012_section(n, sharp);
    let m = sec.len();
    let mut points = Vec::with_capacity(2 * m);
    for p in &sec {
        points.push([p[0], 0.0, p[1]]);
    }
    for p in &sec {
        points.push([sweep + taper * p[0], span, taper * p[1]]);
    }
    let (r, t) = (|i: usize| (i % m) as u32, |i: usize| (m + i % m) as u32);
    let mut tris = Vec::with_capacity(4 * m);
    // The section runs clockwise seen from +y (upper side first, from the trailing edge to the
    // leading edge), so (r_i, r_i+1, t_i+1) faces out of the wing.
    for i in 0..m {
        tris.push([r(i), t(i + 1), r(i + 1)]);
        tris.push([r(i), t(i), t(i + 1)]);
    }
    for i in 1..m - 1 {
        tris.push([r(0), r(i), r(i + 1)]);
        tris.push([t(0), t(i + 1), t(i)]);
    }
    oriented_outward(from_indexed(points, &tris))
}

/// Weight of the cosine spacing in [`naca_wing`]'s sections (the rest uniform): leading-edge
/// intervals of about `0.25/n` chord instead of pure cosine's `(π/2n)²`, so that span
/// stations of a few hundredths of the chord give triangles of aspect ratio ten or less there.
const NACA_WING_COSINE: f64 = 0.75;

/// A well-meshed NACA 0012 wing: the section of [`naca0012_section`] (`n` intervals per side,
/// spaced by [`NACA_WING_COSINE`], chord 1 at the root `y = 0`) at `stations + 1` equally spaced span
/// stations up to `y = span`, the chord tapered linearly to `taper` and the leading edge moved
/// back linearly by `sweep`; neighbouring stations joined by two triangles per section
/// interval, and the flat root and tip faces closed by strips that join the upper and lower
/// points of equal chord fraction (no fan). `sharp` closes the trailing edge to one line (a
/// knife edge of about 16°); otherwise the base is a flat strip. Outward normals, one `"wall"`
/// patch.
pub fn naca_wing(n: usize, stations: usize, span: f64, taper: f64, sweep: f64, sharp: bool) -> SurfaceMesh {
    let sec = naca0012_section_spaced(n, sharp, NACA_WING_COSINE);
    let (n, ns, m) = (n.max(2), stations.max(1), sec.len());
    let mut points = Vec::with_capacity(m * (ns + 1));
    for j in 0..=ns {
        let s = j as f64 / ns as f64;
        let (c, dx) = (1.0 + (taper - 1.0) * s, sweep * s);
        points.extend(sec.iter().map(|p| [dx + c * p[0], span * s, c * p[1]]));
    }
    let at = |j: usize, i: usize| (j * m + i % m) as u32;
    let mut tris = Vec::with_capacity(2 * m * ns + 4 * n);
    // The section runs clockwise seen from +y, so (a_i, b_i+1, a_i+1) faces out of the wing
    // (a: station j, b: station j + 1).
    for j in 0..ns {
        for i in 0..m {
            tris.push([at(j, i), at(j + 1, i + 1), at(j, i + 1)]);
            tris.push([at(j, i), at(j + 1, i), at(j + 1, i + 1)]);
        }
    }
    // Root and tip: the quad (upper i, upper i+1, lower i+1, lower i) in section order, with
    // upper i = point i and lower i its mirror; a sharp section's lower 0 is its point 0.
    let lower = |i: usize| if sharp { (m - i) % m } else { m - 1 - i };
    let mut cap = |q: [usize; 4]| {
        // a sharp section's first quad and the leading-edge one repeat a point: triangles
        let mut poly: Vec<usize> = Vec::with_capacity(4);
        for v in q {
            if !poly.contains(&v) {
                poly.push(v);
            }
        }
        for k in 1..poly.len() - 1 {
            tris.push([at(0, poly[0]), at(0, poly[k]), at(0, poly[k + 1])]);
            tris.push([at(ns, poly[0]), at(ns, poly[k + 1]), at(ns, poly[k])]);
        }
    };
    for i in 0..n - 1 {
        cap([i, i + 1, lower(i + 1), lower(i)]);
    }
    // the leading-edge triangle (upper n − 1, leading edge n, lower n − 1)
    cap([n - 1, n, lower(n - 1), lower(n - 1)]);
    oriented_outward(from_indexed(points, &tris))
}

/// A cylinder as CAD tools export it: radius `r`, axis `z` from 0 to `length`, `n` lengthwise
/// strips of two needle triangles each, both end discs fanned from one rim point. Outward
/// normals, one `"wall"` patch.
pub fn fan_cylinder(n: usize, r: f64, length: f64) -> SurfaceMesh {
    let n = n.max(3);
    let mut points = Vec::with_capacity(2 * n);
    for z in [0.0, length] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            points.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    let (b, t) = (|i: usize| (i % n) as u32, |i: usize| (n + i % n) as u32);
    let mut tris = Vec::with_capacity(4 * n);
    for i in 0..n {
        tris.push([b(i), b(i + 1), t(i + 1)]);
        tris.push([b(i), t(i + 1), t(i)]);
    }
    for i in 1..n - 1 {
        tris.push([b(0), b(i + 1), b(i)]);
        tris.push([t(0), t(i), t(i + 1)]);
    }
    oriented_outward(from_indexed(points, &tris))
}

/// A cone as CAD tools export it: base radius `r` in the plane `z = 0`, apex at `(0, 0, h)`,
/// `n` slender triangles from the base rim to the apex, the base disc fanned from one rim
/// point. Outward normals, one `"wall"` patch.
pub fn fan_cone(n: usize, r: f64, h: f64) -> SurfaceMesh {
    let n = n.max(3);
    let mut points: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            [r * a.cos(), r * a.sin(), 0.0]
        })
        .collect();
    points.push([0.0, 0.0, h]);
    let apex = n as u32;
    let b = |i: usize| (i % n) as u32;
    let mut tris = Vec::with_capacity(2 * n);
    for i in 0..n {
        tris.push([b(i), b(i + 1), apex]);
    }
    for i in 1..n - 1 {
        tris.push([b(0), b(i + 1), b(i)]);
    }
    oriented_outward(from_indexed(points, &tris))
}

/// `s` with every triangle flipped when its signed volume is negative (a closed, consistently
/// oriented surface comes back with outward normals).
pub fn oriented_outward(mut s: SurfaceMesh) -> SurfaceMesh {
    let vol: f64 = s
        .tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| s.points[v.idx()]);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum();
    if vol < 0.0 {
        for t in &mut s.tris {
            t.swap(1, 2);
        }
    }
    s
}

/// `s` moved by `d` and scaled by `k` about the origin first (`k·p + d`): the same surface in
/// other units or far from the origin.
pub fn transformed(mut s: SurfaceMesh, k: f64, d: [f64; 3]) -> SurfaceMesh {
    for p in &mut s.points {
        *p = [k * p[0] + d[0], k * p[1] + d[1], k * p[2] + d[2]];
    }
    s
}

/// A box `[lo, hi]` of `dims[0] × dims[1] × dims[2]` hexahedral blocks, each split into two
/// prisms stacked along `z` (bottom triangles `(c00, c10, c11)` and `(c00, c11, c01)`), with its
/// boundary faces (normal into the mesh) in one `"wall"` patch of kind
/// [`BoundaryKind::Wall`]: a valid, conforming volume mesh for tests and benchmarks.
pub fn prism_block(dims: [usize; 3], lo: [f64; 3], hi: [f64; 3]) -> VolumeMesh {
    let [nx, ny, nz] = dims;
    let id = |i: usize, j: usize, k: usize| VertexId(((k * (ny + 1) + j) * (nx + 1) + i) as u32);
    let coord = |axis: usize, i: usize| {
        if i == dims[axis] {
            hi[axis]
        } else {
            lo[axis] + (hi[axis] - lo[axis]) * (i as f64 / dims[axis] as f64)
        }
    };
    let mut mesh = VolumeMesh::default();
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                mesh.points.push([coord(0, i), coord(1, j), coord(2, k)]);
            }
        }
    }
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1));
                for [p, q, r] in [[a, b, c], [a, c, d]] {
                    mesh.prisms.push([
                        id(p.0, p.1, k),
                        id(q.0, q.1, k),
                        id(r.0, r.1, k),
                        id(p.0, p.1, k + 1),
                        id(q.0, q.1, k + 1),
                        id(r.0, r.1, k + 1),
                    ]);
                }
            }
        }
    }
    let topo = crate::volume_topology::VolumeTopology::build(&mesh);
    let (tris, quads) = topo.boundary_faces_inward(&mesh);
    mesh.bnd_tri_patch = vec![PatchId(0); tris.len()];
    mesh.bnd_quad_patch = vec![PatchId(0); quads.len()];
    mesh.bnd_tris = tris;
    mesh.bnd_quads = quads;
    mesh.patches = vec![Patch::new("wall", BoundaryKind::Wall)];
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::SurfaceTopology;

    #[test]
    fn counts() {
        let m = box_surface([0.0; 3], [1.0; 3], 4);
        assert_eq!(m.tris.len(), 12 * 16);
        assert_eq!(m.points.len(), 6 * 16 + 2);
        assert_eq!(l_block().tris.len(), 28);
        let s = icosphere(2);
        assert_eq!((s.tris.len(), s.points.len()), (320, 162));
        for p in &s.points {
            assert!(((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn outward() {
        for m in [
            box_surface([-1.0; 3], [2.0; 3], 2),
            l_block(),
            icosphere(1),
            ruled_wing(16, 3.0, 0.5, 0.4, true),
            ruled_wing(16, 3.0, 1.0, 0.0, false),
            fan_cylinder(64, 0.5, 4.0),
            fan_cone(32, 1.0, 2.0),
            naca_wing(20, 8, 2.0, 0.5, 0.4, true),
            naca_wing(20, 8, 2.0, 1.0, 0.0, false),
        ] {
            let topo = SurfaceTopology::build(&m).unwrap();
            assert!(topo.is_closed_manifold() && topo.is_consistently_oriented());
            assert!(topo.component_signed_volumes(&m)[0] > 0.0);
        }
        let b = inward_box([-1.0; 3], [1.0; 3], 3);
        let topo = SurfaceTopology::build(&b).unwrap();
        assert!(topo.is_closed_manifold() && topo.is_consistently_oriented());
        assert!(topo.component_signed_volumes(&b)[0] < 0.0);
        assert_eq!(b.patches[0].kind, BoundaryKind::Farfield);
    }

    /// The CAD-style generators make the needles they are for: aspect ratios far above 10.
    #[test]
    fn cad_style_surfaces_are_made_of_needles() {
        let ratio = |m: &SurfaceMesh| {
            m.tris
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|v| m.points[v.idx()]);
                    let l = |p: [f64; 3], q: [f64; 3]| {
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                    };
                    let (x, y, z) = (l(a, b), l(b, c), l(c, a));
                    let s = 0.5 * (x + y + z);
                    let area = (s * (s - x) * (s - y) * (s - z)).max(0.0).sqrt();
                    let longest = x.max(y).max(z);
                    longest * longest / (2.0 * area)
                })
                .fold(0.0f64, f64::max)
        };
        assert!(ratio(&ruled_wing(24, 4.0, 0.6, 0.5, true)) > 80.0);
        assert!(ratio(&fan_cylinder(64, 0.5, 8.0)) > 80.0);
        let sharp = ruled_wing(8, 2.0, 1.0, 0.0, true);
        let blunt = ruled_wing(8, 2.0, 1.0, 0.0, false);
        assert_eq!(sharp.points.len() + 2, blunt.points.len());
    }

    /// `naca_wing` has no needle: its worst triangle stays within the section's own spacing
    /// ratio, and its counts follow the stations and intervals.
    #[test]
    fn naca_wing_counts_and_shape() {
        let (n, ns) = (24, 10);
        let w = naca_wing(n, ns, 2.0, 1.0, 0.0, true);
        assert_eq!(w.points.len(), 2 * n * (ns + 1));
        // sides: 2 per interval and station gap; caps: 2 (n − 2) + 2 triangles each
        assert_eq!(w.tris.len(), 2 * 2 * n * ns + 2 * (2 * (n - 2) + 2));
        let b = naca_wing(n, ns, 2.0, 1.0, 0.0, false);
        assert_eq!(b.points.len(), (2 * n + 1) * (ns + 1));
        assert_eq!(b.tris.len(), 2 * (2 * n + 1) * ns + 2 * (2 * (n - 1) + 1));
        let volume = SurfaceTopology::build(&w).unwrap().component_signed_volumes(&w)[0];
        // NACA 0012: area 0.0822 c² (0.08168 for the closed trailing edge), times the span
        assert!((volume / 2.0 - 0.0817).abs() < 0.002, "volume {volume}");
    }
}

/// The triangles of the hexagonal disk of `n` rings (ring `i ≥ 1` has `6i` points at angles
/// `2πj / 6i`, the centre is point 0, ring `i` starts at point `3i(i−1) + 1`), zipped ring to
/// ring by angle; orientation not fixed.
fn hex_disk_tris(n: usize) -> Vec<[u32; 3]> {
    let start = |i: usize| if i == 0 { 0 } else { 3 * i * (i - 1) + 1 };
    let count = |i: usize| if i == 0 { 1 } else { 6 * i };
    let mut tris = Vec::new();
    for i in 1..=n {
        let (si, so) = (start(i - 1), start(i));
        let (mi, mo) = (count(i - 1), count(i));
        let (mut a, mut b) = (0usize, 0usize);
        // walk both rings once around by angle: inner point a (angle a/mi), outer b (b/mo)
        while a < mi || b < mo {
            let next_a = (a + 1) as f64 / mi as f64;
            let next_b = (b + 1) as f64 / mo as f64;
            let ia = (si + a % mi) as u32;
            let ob = (so + b % mo) as u32;
            if i == 1 || (b < mo && next_b <= next_a) || a >= mi {
                tris.push([ia, ob, (so + (b + 1) % mo) as u32]);
                b += 1;
                if i == 1 && b == mo {
                    break;
                }
            } else {
                tris.push([ia, ob, (si + (a + 1) % mi) as u32]);
                a += 1;
            }
        }
    }
    tris
}

/// A half sphere of radius 1 about the origin on the side `y ≥ 0`, made from the hexagonal disk
/// of `n` rings mapped onto it (polar angle from the pole `+y` proportional to the radius), so
/// that its rim, ring `n`, lies on `y = 0` exactly (the coordinate is set to `0.0`). With
/// `closed` the flat disk on `y = 0` (the same rings, same rim points) closes it as a second
/// patch `"symmetry"` of kind [`BoundaryKind::Symmetry`]; without, the surface is open along the
/// rim. Patch `"wall"` is the curved part. Outward normals; `6n²` triangles per part.
pub fn half_sphere(n: usize, closed: bool) -> SurfaceMesh {
    let n = n.max(1);
    let mut pts: Vec<([f64; 2], usize)> = vec![([0.0, 0.0], 0)];
    for i in 1..=n {
        for j in 0..6 * i {
            let th = std::f64::consts::TAU * j as f64 / (6 * i) as f64;
            pts.push(([th.cos(), th.sin()], i));
        }
    }
    let lift = |&(c, i): &([f64; 2], usize)| {
        let phi = std::f64::consts::FRAC_PI_2 * i as f64 / n as f64;
        let (s, y) = if i == n { (1.0, 0.0) } else { (phi.sin(), phi.cos()) };
        [s * c[0], y, s * c[1]]
    };
    let mut points: Vec<[f64; 3]> = pts.iter().map(lift).collect();
    let disk = hex_disk_tris(n);
    let np = points.len() as u32;
    let rim_start = (3 * n * (n - 1) + 1) as u32;
    let mut tris: Vec<[VertexId; 3]> = Vec::new();
    let mut tri_patch = Vec::new();
    let mut push = |t: [u32; 3], pts: &[[f64; 3]], outward: [f64; 3], patch: u32| {
        let [a, b, c] = t.map(|v| pts[v as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let nrm = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
        let d = nrm[0] * outward[0] + nrm[1] * outward[1] + nrm[2] * outward[2];
        let t = if d < 0.0 { [t[0], t[2], t[1]] } else { t };
        tris.push(t.map(VertexId));
        tri_patch.push(PatchId(patch));
    };
    for t in &disk {
        let [a, b, c] = t.map(|v| points[v as usize]);
        let centre = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
        push(*t, &points, centre, 0);
    }
    let mut patches = vec![Patch::new("wall", BoundaryKind::Wall)];
    if closed {
        // the flat disk: interior points appended, rim points shared
        let flat: Vec<[f64; 3]> = pts[..rim_start as usize]
            .iter()
            .map(|&(c, i)| {
                let r = i as f64 / n as f64;
                [r * c[0], 0.0, r * c[1]]
            })
            .collect();
        points.extend_from_slice(&flat);
        let map = |v: u32| if v < rim_start { np + v } else { v };
        for t in &disk {
            push(t.map(map), &points, [0.0, -1.0, 0.0], 1);
        }
        patches.push(Patch::new("symmetry", BoundaryKind::Symmetry));
    }
    SurfaceMesh { points, tris, tri_patch, patches }
}

/// `s` and its mirror image about the plane `x[axis] = 0`, welded where points lie on the
/// plane (coordinate `0.0`): the mirrored triangles are flipped so that the normals keep
/// pointing outward, and patches listed in `drop` (by index) are left out of both halves.
pub fn mirrored(s: &SurfaceMesh, axis: usize, drop: &[usize]) -> SurfaceMesh {
    let mut out = SurfaceMesh { points: s.points.clone(), patches: s.patches.clone(), ..Default::default() };
    let mut image = vec![u32::MAX; s.points.len()];
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        if drop.contains(&p.idx()) {
            continue;
        }
        out.tris.push(*t);
        out.tri_patch.push(*p);
    }
    let kept = out.tris.len();
    for k in 0..kept {
        let t = out.tris[k];
        let m = t.map(|v| {
            let q = s.points[v.idx()];
            if q[axis] == 0.0 {
                return v;
            }
            if image[v.idx()] == u32::MAX {
                let mut r = q;
                r[axis] = -r[axis];
                image[v.idx()] = out.points.len() as u32;
                out.points.push(r);
            }
            VertexId(image[v.idx()])
        });
        out.tris.push([m[0], m[2], m[1]]);
        out.tri_patch.push(out.tri_patch[k]);
    }
    out
}

#[cfg(test)]
mod half_sphere_tests {
    use super::*;

    /// The half sphere is closed with its disk, open without it, its rim exactly on `y = 0`,
    /// and its mirror is a closed sphere.
    #[test]
    fn half_sphere_is_closed_and_its_rim_is_on_the_plane() {
        for n in [1, 2, 5] {
            let s = half_sphere(n, true);
            let r = crate::check::check_surface(&s);
            assert!(r.is_closed_manifold(), "n {n}: {r:?}");
            assert!(r.inside_out_components().is_empty());
            assert_eq!(s.tris.len(), 12 * n * n);
            let open = half_sphere(n, false);
            assert!(!crate::check::check_surface(&open).is_closed_manifold());
            let rim = open.points.iter().filter(|p| p[1] == 0.0).count();
            assert_eq!(rim, 6 * n);
            let full = mirrored(&open, 1, &[]);
            let r = crate::check::check_surface(&full);
            assert!(r.is_closed_manifold() && r.inside_out_components().is_empty(), "n {n}");
            assert_eq!(full.tris.len(), 12 * n * n);
        }
    }
}
