//! The first-layer fan cells as keys (coordinate-free): the sideways prisms of a ridge strip
//! and their splits, the collapse of stopped columns, the corner tets (module docs of
//! [`super`], *First-layer cells*, *Ridge ends*, *Corners*).

use strata_mesh::geom::{dot, normalize};
use strata_mesh::{Csr, PatchId};

use super::tri_normal;
use crate::transition::{element, element_kind, Element};

/// One end of a strip: a fan (row `row` of the strip rows, read forwards or backwards; `fv`
/// is its fanned vertex) or one column.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(super) enum End {
    Fan { fv: u32, row: u32, rev: bool },
    Single { node: u32 },
}

/// The fan cells of one ridge edge.
#[derive(Copy, Clone, Debug)]
pub(super) struct Strip {
    /// `[u, w]`, the edge as face `F_L` traverses it.
    pub ends: [End; 2],
    /// Base vertices of `u` and `w`.
    pub base: [u32; 2],
    /// Index (0 or 1) of the low end (see the module docs).
    pub lo: usize,
    /// Number of sideways prisms.
    pub k: u32,
    /// Patch of the fan faces (that of `F_L`).
    pub patch: PatchId,
}

/// A cell point: a wall vertex, or the new point of a moving node.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(super) enum Key {
    Base(u32),
    Node(u32),
}

/// A first-layer fan cell.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(super) enum FanCell {
    Tet([Key; 4]),
    Pyramid([Key; 5]),
    /// A collapse the construction does not expect: makes the strip invalid.
    Invalid,
    /// Collapsed to nothing (no volume).
    Dropped,
}

/// The node of strip end `e` at fan index `t` (`rows`: the strip rows, each `k + 1` long).
pub(super) fn end_node(rows: &Csr<u32>, e: End, t: u32, k: u32) -> u32 {
    match e {
        End::Single { node } => node,
        End::Fan { row, rev, .. } => {
            let row = rows.row(row as usize);
            debug_assert_eq!(row.len() as u32, k + 1);
            row[if rev { (k - t) as usize } else { t as usize }]
        }
    }
}

/// The key of node `n`: its new point when it moves, else its base vertex.
#[inline]
pub(super) fn key_of(n: u32, moving: &[bool], base_of: &impl Fn(u32) -> u32) -> Key {
    if moving[n as usize] {
        Key::Node(n)
    } else {
        Key::Base(base_of(n))
    }
}

/// The six corners of sideways prism `t` of strip `s`, low end first, as keys.
pub(super) fn prism_keys(
    rows: &Csr<u32>,
    s: &Strip,
    t: u32,
    moving: &[bool],
    base_of: &impl Fn(u32) -> u32,
) -> [Key; 6] {
    let key = |n: u32| key_of(n, moving, base_of);
    let (l, h) = (s.lo, 1 - s.lo);
    let (ta, tb) = if s.lo == 0 { (t, t + 1) } else { (t + 1, t) };
    [
        Key::Base(s.base[l]),
        key(end_node(rows, s.ends[l], ta, s.k)),
        key(end_node(rows, s.ends[l], tb, s.k)),
        Key::Base(s.base[h]),
        key(end_node(rows, s.ends[h], ta, s.k)),
        key(end_node(rows, s.ends[h], tb, s.k)),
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

/// The cells of sideways prism `t` (collapsed where keys repeat), appended to `out`.
pub(super) fn prism_cells(s: &Strip, t: u32, p: &[Key; 6], out: &mut Vec<FanCell>) {
    let (keep, d15) = prism_split(s, t, p);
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
pub(super) fn prism_faces(s: &Strip, t: u32, p: &[Key; 6]) -> [Option<[Key; 3]>; 2] {
    let (_, d15) = prism_split(s, t, p);
    let tri = |a: usize, b: usize, c: usize| distinct3([p[a], p[b], p[c]]);
    if d15 {
        [tri(1, 2, 5), tri(1, 5, 4)]
    } else {
        [tri(1, 2, 4), tri(2, 5, 4)]
    }
}

/// A triangle of three distinct keys, else nothing.
#[inline]
pub(super) fn distinct3(k: [Key; 3]) -> Option<[Key; 3]> {
    (k[0] != k[1] && k[1] != k[2] && k[0] != k[2]).then_some(k)
}

/// A corner fan at wall vertex `base` (module docs, *Corners*): its columns `polygon`,
/// counter-clockwise seen from the fluid around the centre column `center`, give the tets
/// `(c, m', p_j', p_{j+1}')`, and their outer faces `(m', p_j', p_{j+1}')` are front.
#[derive(Clone, Debug)]
pub(super) struct CornerFan {
    /// Index of the corner in the fanned vertices (`fan_nodes` row).
    pub fv: u32,
    /// The corner's wall vertex.
    pub base: u32,
    /// Group columns in the cyclic order of the polygon.
    pub groups: Vec<u32>,
    /// Per arc `j` (from `groups[j]` to `groups[j + 1]`, cyclically): its interior columns in
    /// that order.
    pub arcs: Vec<Vec<u32>>,
    /// The centre column.
    pub center: u32,
    /// Patch of the corner's fan faces.
    pub patch: PatchId,
}

impl CornerFan {
    /// The boundary columns of the spherical polygon, counter-clockwise.
    pub fn polygon(&self) -> Vec<u32> {
        let mut p = Vec::new();
        for (g, arc) in self.groups.iter().zip(&self.arcs) {
            p.push(*g);
            p.extend_from_slice(arc);
        }
        p
    }

    /// The corner tets as keys (none when the corner does not move: its columns move together).
    pub fn tets(&self, moving: &[bool]) -> Vec<[Key; 4]> {
        if !moving[self.center as usize] {
            return Vec::new();
        }
        let p = self.polygon();
        let n = p.len();
        (0..n)
            .map(|j| [Key::Base(self.base), Key::Node(self.center), Key::Node(p[j]), Key::Node(p[(j + 1) % n])])
            .collect()
    }
}

/// A tet with four distinct keys, else nothing.
pub(super) fn collapse_tet(q: [Key; 4]) -> FanCell {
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
pub(super) fn collapse_pyramid(q: [Key; 5]) -> FanCell {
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
pub(super) fn slerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    let om = dot(a, b).clamp(-1.0, 1.0).acos();
    if om < SLERP_MIN_ANGLE {
        return a;
    }
    let (wa, wb) = (((1.0 - s) * om).sin() / om.sin(), (s * om).sin() / om.sin());
    normalize([wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2]]).unwrap_or(a)
}

/// Below this angle (rad) between its ends a slerp is its first end (the weights' `sin ω`
/// quotient loses its digits).
const SLERP_MIN_ANGLE: f64 = 1e-9;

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

/// The element of a front face split at its moving corner `k`, a single column closing a fan
/// (module docs of [`super`], *Ridge ends*), as local indices into `[bot_0, bot_1, bot_2,
/// top_0, top_1, top_2]`: every lateral quad on an edge at `k` is split by its diagonal from
/// `bot_k`. A prism becomes the pyramid on the quad opposite `k` with apex `bot_k` and the tet
/// `(bot_k, top_k, top_b, top_c)`; a pyramid with `k` on its base becomes the two tets of that
/// base diagonal; any other element is kept. Each cell is a sub-cell of the element (the
/// pyramid's four sub-tetrahedra and the tet are among a prism's twelve), so the split is
/// valid whenever the element is, and the quads it splits are only those at `k`'s column:
/// with every face at `k` split alike, the cells are conforming.
pub(crate) fn end_split(mv: [bool; 3], k: usize) -> [Option<Element<u8>>; 2] {
    match element(element_kind(mv), [0u8, 1, 2], [3u8, 4, 5]) {
        Some(Element::Prism(_)) => {
            let (a, b, c) = (k as u8, ((k + 1) % 3) as u8, ((k + 2) % 3) as u8);
            [Some(Element::Pyramid([b, b + 3, c + 3, c, a])), Some(Element::Tet([a, a + 3, b + 3, c + 3]))]
        }
        Some(Element::Pyramid(q)) => match (0..4).find(|&i| q[i] == k as u8) {
            Some(i) => {
                let b = |j: usize| q[(i + j) % 4];
                [Some(Element::Tet([b(0), b(1), b(2), q[4]])), Some(Element::Tet([b(0), b(2), b(3), q[4]]))]
            }
            None => [Some(Element::Pyramid(q)), None],
        },
        e => [e, None],
    }
}
