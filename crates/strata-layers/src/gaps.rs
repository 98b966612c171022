//! Gap detection by ray casting and the gap-limited first-layer height (Ye et al. 2020 §4.3,
//! Algorithms 1–2; algorithms.md §4.3–§4.4). The paper's octree is replaced by strata-spatial's
//! BVH over the front and the non-wall boundary.
//!
//! For every active node `i`, rays leave `x_i` along its own direction and the directions of
//! its 1-ring. A hit counts only on a triangle that faces the ray (`dir · n < 0`: the fluid side
//! of an opposite wall or boundary), which rules out grazing along the node's own, coplanar
//! surface; the node's own faces are ignored. With `l_i` the expected stack height (the full
//! stack `h0 Σ μ^{m−1}`, but at most the isotropic height `H_i = (S_i μ − h0)/(μ − 1)` of
//! Algorithm 2), rays look `2 l_i` far; a hit at distance `d_G < 2 l_i` sets
//! `h_{i,0} = ε1 · d_G / Σ_{m=1..n_l} μ^{m−1}`.
//!
//! Addition: the nearest *opposing* face within reach whose front converges with this one
//! (see [`apply_gap_rule`]) also yields a gap distance; rays along the normals miss
//! side-by-side convex bodies, where the stacks still collide.
//!
//! Deviation from the paper: without a hit nothing changes (the paper's `D_i = 1` would give
//! `d_G = H_i`, which lowers h0 on every node where `H_i < 2 l_i` even without any gap).
//! Afterwards a gradient limiter keeps neighbouring first heights within a factor
//! [`GAP_GRADIENT`] (netgen's `LimitGrowthVectorLengths` does the same for growth vectors).

use rayon::prelude::*;
use strata_mesh::geom::{add, cross, dot, normalize, sub};
use strata_spatial::{Aabb, TriBvh};

use crate::classify::FrontGeometry;
use crate::front::Front;
use crate::params::ResolvedParams;

/// A face opposes a node's direction `d` when `d · n < −OPPOSING_COS`.
pub const OPPOSING_COS: f64 = 0.2;
/// The nearest-opposing-face search looks at most this many local spacings far (the rays
/// look the full `2 l_i`); it bounds the cost on coarse surfaces.
pub const GAP_SEARCH_SPACINGS: f64 = 10.0;
/// Smallest closing rate (in units of the marching speed) that counts as converging.
pub const MIN_CLOSING_RATE: f64 = 0.2;

/// Largest ratio of first heights between neighbouring nodes after the gap rule.
pub const GAP_GRADIENT: f64 = 1.3;
/// Clearance of the gap rule, in top layers per side: a gap-limited stack plus this many of
/// its top layers is `ε1 · d_G` (see the module docs).
pub const GAP_CLEARANCE_LAYERS: f64 = 1.0;

/// The triangles split by normal direction (24 cones: dominant axis and sign, then the signs
/// of the other two components), one [`TriBvh`] per cone, so that the nearest-opposing-face
/// search skips the cones whose every normal is certainly not opposing the node's direction
/// (above all the node's own surface, which the unsplit tree had to visit face by face).
/// Gives the same face as one search over the whole tree: local ids ascend with global ids,
/// and the merge keeps the smallest squared distance, ties to the smaller global id.
struct NormalBuckets {
    trees: Vec<(TriBvh, Vec<u32>, [f64; 3], f64)>,
    /// Per tree, the cone tests of [`NormalBuckets::any_facing`] and
    /// [`NormalBuckets::closest_opposing`].
    tests: Vec<(ConeTest, ConeTest)>,
    /// Per tree, its root box: the first test of each search, made here before the search
    /// sets up its stack (most cones of a curved body lie far from most nodes).
    roots: Vec<Aabb>,
    /// Per tree, per tree node (as [`strata_spatial::Bvh::node_values`] numbers them), the box
    /// of its faces' normals: [`NormalBuckets::closest_opposing`] does not enter a subtree
    /// whose every face is certainly not opposing (most of a cone's faces near a node, which
    /// never shrink the search radius).
    node_normals: Vec<Vec<NormalBox>>,
}

/// The componentwise range of a set of unit normals.
#[derive(Clone, Copy, Debug)]
struct NormalBox {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl NormalBox {
    fn of(n: [f64; 3]) -> Self {
        Self { lo: n, hi: n }
    }

    fn union(self, o: Self) -> Self {
        Self {
            lo: std::array::from_fn(|k| self.lo[k].min(o.lo[k])),
            hi: std::array::from_fn(|k| self.hi[k].max(o.hi[k])),
        }
    }

    /// For a finite `d`, at most the computed `dot(d, n)` of every normal `n` of the set, with
    /// no margin: the same three products and two sums in the same order as `dot`, each
    /// product replaced by the smaller of its values at the range's ends, which is at most the
    /// product's value at `n` (rounding is monotone, so each computed term, and then each
    /// computed sum, is at most the one of `dot(d, n)`).
    #[inline]
    fn min_dot(&self, d: &[f64; 3]) -> f64 {
        let m = |k: usize| (d[k] * self.lo[k]).min(d[k] * self.hi[k]);
        m(0) + m(1) + m(2)
    }
}

/// Margin (on a cosine) of [`ConeTest`]'s shortcut: far above the rounding of `acos`, `cos`
/// and the sums (a few 1e-16, at most 1e-13 with the bound on `t` below).
const CONE_COS_MARGIN: f64 = 1e-7;
/// [`ConeTest`] decides by the cosine only when `limit − rho` is at least this far from 0 and
/// π (where `acos(cos t)` is within `2e-16 / sin t` of `t`).
const CONE_MIN_ANGLE: f64 = 0.01;

/// `x.clamp(−1, 1).acos() + rho < limit`, with the same answer for every `x`, decided by
/// comparing `x` with `cos(limit − rho)` when it is more than [`CONE_COS_MARGIN`] away (since
/// `|acos'| ≥ 1`, `acos x` is then more than the margin away from `limit − rho`, far beyond
/// every rounding error), and by the `acos` only in between.
#[derive(Clone, Copy, Debug)]
struct ConeTest {
    rho: f64,
    limit: f64,
    /// `cos(limit − rho)`, or NaN when the shortcut is not used.
    thr: f64,
}

impl ConeTest {
    fn new(rho: f64, limit: f64) -> Self {
        let t = limit - rho;
        let thr =
            if (CONE_MIN_ANGLE..=std::f64::consts::PI - CONE_MIN_ANGLE).contains(&t) { t.cos() } else { f64::NAN };
        Self { rho, limit, thr }
    }

    /// `x.clamp(−1, 1).acos() + rho < limit`.
    #[inline]
    fn holds(&self, x: f64) -> bool {
        let xc = x.clamp(-1.0, 1.0);
        if xc > self.thr + CONE_COS_MARGIN {
            return true;
        }
        if xc < self.thr - CONE_COS_MARGIN {
            return false;
        }
        xc.acos() + self.rho < self.limit
    }
}

/// Padding of the shrunk search radius of [`NormalBuckets::closest_opposing`], relative to the
/// best distance so far plus, in absolute terms, to the query point's largest coordinate plus
/// the radius: a computed squared distance and a box's computed distance are within a few
/// ulps of those magnitudes of the exact ones (the closest point on a triangle is a
/// construction from coordinates of that size), far inside this.
const RADIUS_PAD: f64 = 1e-9;

/// The angle `any_facing` compares with: a margin on the right angle, generous against the
/// rounding of the two `acos`.
const FACING_LIMIT: f64 = std::f64::consts::FRAC_PI_2 - 1e-6;

/// The angle `closest_opposing` compares with: a cone whose every normal `n` has
/// `angle(n, d) < acos(−OPPOSING_COS) − margin` holds no opposing face.
fn opposing_limit() -> f64 {
    (-OPPOSING_COS).acos() - 1e-9
}

impl NormalBuckets {
    fn new(points: &[[f64; 3]], tris: &[[u32; 3]], normals: &[[f64; 3]]) -> Self {
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); 24];
        for (t, n) in normals.iter().enumerate() {
            if *n == [0.0; 3] {
                continue; // d·0 = 0 > −OPPOSING_COS: never opposing
            }
            let k = (0..3).max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(0);
            let (u, v) = ((k + 1) % 3, (k + 2) % 3);
            let b = 8 * k + 4 * (n[k] < 0.0) as usize + 2 * (n[u] < 0.0) as usize + (n[v] < 0.0) as usize;
            members[b].push(t as u32);
        }
        let mut trees = Vec::new();
        // per point: the cone that last used it and its id among that cone's points
        let mut seen: Vec<(u32, u32)> = vec![(u32::MAX, 0); points.len()];
        let mut local: Vec<[f64; 3]> = Vec::new();
        for (cone, ids) in members.into_iter().enumerate() {
            if ids.is_empty() {
                continue;
            }
            let sum = ids.iter().fold([0.0; 3], |a, &t| add(a, normals[t as usize]));
            let Some(c) = normalize(sum) else { continue };
            // cone half-angle, padded against the rounding of acos
            let rho =
                ids.iter().map(|&t| dot(c, normals[t as usize]).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max) + 1e-9;
            // The tree over the cone's own points only (a tree keeps a copy of its points; the
            // geometry, hence every query's answer, is the same as over all the points).
            local.clear();
            let sub_tris: Vec<[u32; 3]> = ids
                .iter()
                .map(|&t| {
                    tris[t as usize].map(|v| {
                        let s = &mut seen[v as usize];
                        if s.0 != cone as u32 {
                            *s = (cone as u32, local.len() as u32);
                            local.push(points[v as usize]);
                        }
                        s.1
                    })
                })
                .collect();
            if let Ok(tree) = TriBvh::new(&local, &sub_tris) {
                trees.push((tree, ids, c, rho));
            }
        }
        let opposing = opposing_limit();
        let tests = trees.iter().map(|t| (ConeTest::new(t.3, FACING_LIMIT), ConeTest::new(t.3, opposing))).collect();
        // a tree of a non-empty bucket has a root
        let roots = trees.iter().map(|t| t.0.bvh().root_aabb().unwrap_or(Aabb::EMPTY)).collect();
        let node_normals = trees
            .iter()
            .map(|(tree, ids, _, _)| {
                tree.bvh().node_values(|t| NormalBox::of(normals[ids[t as usize] as usize]), NormalBox::union)
            })
            .collect();
        Self { trees, tests, roots, node_normals }
    }

    /// True when a face outside `ring` that faces one of the rays (`d·n < 0` for some `d` in
    /// `dirs`) has a box overlapping `q`. With `q` the box of the rays' segments, `false`
    /// means no ray can hit anything: a hit face contains a point of a segment, so its box
    /// meets `q`. Cones whose every normal has `d·n > 0` for every `d` are skipped.
    /// The search stops at the first face found. (Skipping subtrees by their normal boxes, as
    /// [`NormalBuckets::closest_opposing`] does, was measured to cost more here than it saves,
    /// with the test over every ray direction or over their range: the box queries visit few
    /// nodes, about 300 instructions each on A319 fine.)
    fn any_facing(
        &self,
        q: &Aabb,
        ring: &[u32],
        dirs: &[[f64; 3]],
        normals: &[[f64; 3]],
        stack: &mut Vec<u32>,
    ) -> bool {
        // `acos(d·c) + rho < FACING_LIMIT` for every d: no face of the cone faces a ray
        for (((tree, ids, c, _), (test, _)), root) in self.trees.iter().zip(&self.tests).zip(&self.roots) {
            // the query's own root test, then the cone test
            if !root.overlaps(q) || dirs.iter().all(|d| test.holds(dot(*d, *c))) {
                continue;
            }
            let facing = |t: u32| {
                let g = ids[t as usize];
                !ring.contains(&g) && dirs.iter().any(|d| dot(*d, normals[g as usize]) < 0.0)
            };
            if tree.bvh().any_in_aabb(q, stack, facing) {
                return true;
            }
        }
        false
    }

    /// The hit distance `t` of [`TriBvh::ray_first_hit`]`(x, d, len, ignore)` over all faces,
    /// with `ignore(g) = ring.contains(g) || d·n_g ≥ 0` (only the faces facing the ray count):
    /// the smallest over the cones. A hit's `t` depends only on its triangle and the ray, so the
    /// smallest `t` of the per-cone first hits is the one of the whole tree. Cones whose every
    /// normal has `d·n > 0` (the [`NormalBuckets::any_facing`] cone test) and those whose root
    /// box the ray's segment misses are skipped.
    fn first_hit_t(&self, x: &[f64; 3], d: &[f64; 3], len: f64, ring: &[u32], normals: &[[f64; 3]]) -> Option<f64> {
        let mut best: Option<f64> = None;
        // the segment end exactly as `TriBvh::ray_first_hit` computes it
        let end = [x[0] + len * d[0], x[1] + len * d[1], x[2] + len * d[2]];
        let mut seg = Aabb::from_points(&[*x]);
        seg.grow(&end);
        let seg = seg.inflated(1e-9 * len.abs());
        for (((tree, ids, c, _), (test, _)), root) in self.trees.iter().zip(&self.tests).zip(&self.roots) {
            if !root.overlaps(&seg) || test.holds(dot(*d, *c)) {
                continue;
            }
            let ignore = |t: u32| {
                let g = ids[t as usize];
                ring.contains(&g) || dot(*d, normals[g as usize]) >= 0.0
            };
            if let Some(h) = tree.ray_first_hit(x, d, len, ignore) {
                best = Some(match best {
                    Some(b) if b <= h.t => b,
                    _ => h.t,
                });
            }
        }
        best
    }

    /// The nearest face within `radius` of `x` that is not in `ring` and opposes `d`
    /// (`d·n ≤ −OPPOSING_COS`), as [`TriBvh::closest_point`] over all faces would find it.
    /// Inside a cone the search skips the subtrees whose normal box gives `d·n > −OPPOSING_COS`
    /// for all their faces ([`NormalBox::min_dot`], exact): they hold only faces the search
    /// ignores, so it finds the same face ([`TriBvh::closest_point_pruned`]).
    fn closest_opposing(
        &self,
        x: &[f64; 3],
        d: &[f64; 3],
        radius: f64,
        ring: &[u32],
        normals: &[[f64; 3]],
        stack: &mut Vec<(u32, f64)>,
    ) -> Option<strata_spatial::Closest> {
        // a cone whose every normal n has angle(n, d) < acos(−OPPOSING_COS) − margin holds no
        // opposing face (d·n > −OPPOSING_COS with room for rounding): `acos(d·c) + rho <
        // opposing_limit()`
        let mut best: Option<(f64, u32, [f64; 3])> = None;
        let pad_abs = RADIUS_PAD * (x[0].abs().max(x[1].abs()).max(x[2].abs()) + radius);
        // `min_dot` bounds the computed `d·n` only for a finite `d`
        let prune = d.iter().all(|c| c.is_finite());
        for ((((tree, ids, c, _), (_, test)), root), boxes) in
            self.trees.iter().zip(&self.tests).zip(&self.roots).zip(&self.node_normals)
        {
            // the search's own root test (`traverse_nearest` starts at the root when its
            // squared distance is at most radius²), then the cone test
            // A face farther than the best one so far cannot win: the radius shrinks to it,
            // padded (see [`RADIUS_PAD`]) so that every face whose computed squared distance is
            // at most the best one (a tie is decided by the id below) is still found.
            let r = match best {
                Some((bd, _, _)) => radius.min(bd.sqrt() * (1.0 + RADIUS_PAD) + pad_abs),
                None => radius,
            };
            let reached = root.distance_squared(x) <= r * r; // false for NaN
            if !reached || test.holds(dot(*d, *c)) {
                continue;
            }
            let ignored = |t: u32| {
                let g = ids[t as usize];
                dot(*d, normals[g as usize]) > -OPPOSING_COS || ring.contains(&g)
            };
            // enter unless every face below certainly has d·n > −OPPOSING_COS (`min_dot` is
            // finite here: `d` is finite and the normals are unit or zero); everything for a
            // non-finite `d` (the plain `closest_point`)
            let enter = |node: u32| !prune || boxes[node as usize].min_dot(d) <= -OPPOSING_COS;
            if let Some(h) = tree.closest_point_pruned(x, r, stack, enter, ignored) {
                let g = ids[h.tri as usize];
                let v = sub(h.point, *x);
                let d2 = dot(v, v);
                let better = match best {
                    None => true,
                    Some((bd, bg, _)) => d2 < bd || (d2 == bd && g < bg),
                };
                if better {
                    best = Some((d2, g, h.point));
                }
            }
        }
        best.map(|(d2, tri, point)| strata_spatial::Closest { tri, point, dist: d2.sqrt() })
    }
}

/// Per worker of [`apply_gap_rule`]: a node's ray directions and the work stacks of the
/// nearest-opposing search and of [`NormalBuckets::any_facing`].
type Scratch = (Vec<[f64; 3]>, Vec<(u32, f64)>, Vec<u32>);

/// The unit normal of each triangle (zero for a degenerate one).
fn face_normals(pts: &[[f64; 3]], tris: &[[u32; 3]]) -> Vec<[f64; 3]> {
    tris.iter()
        .map(|t| {
            let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
            normalize(cross(sub(b, a), sub(c, a))).unwrap_or([0.0; 3])
        })
        .collect()
}

/// A node's geometric stack: first height `h0`, growth `μ` (the node's own, see
/// [`Front::node_growth`]) and `n` layers.
struct Stack {
    h0: f64,
    mu: f64,
    /// `h0 (μ^n − 1)/(μ − 1)`, the full stack height (`n h0` at μ = 1).
    height: f64,
    /// `Σ μ^k + GAP_CLEARANCE_LAYERS μ^(n−1)`: the gap-limited stack plus one top layer is
    /// `ε1 d_G` (see the module docs), so two facing stacks stay at least two top-layer heights
    /// apart even at ε1 = 0.5.
    gap_denominator: f64,
}

impl Stack {
    fn new(h0: f64, mu: f64, n: i32) -> Self {
        let sum_mu = if mu > 1.0 { (mu.powi(n) - 1.0) / (mu - 1.0) } else { n as f64 };
        Self { h0, mu, height: h0 * sum_mu, gap_denominator: sum_mu + GAP_CLEARANCE_LAYERS * mu.powi(n - 1) }
    }

    /// How far the stack reaches at front spacing `s`: its height, or the height where its
    /// layers reach the isotropic size `s` if that comes first.
    fn reach(&self, s: f64) -> f64 {
        let (h0, mu) = (self.h0, self.mu);
        let h_iso = if mu > 1.0 { ((s * mu - h0) / (mu - 1.0)).max(h0) } else { self.height };
        self.height.min(h_iso)
    }
}

/// Lowers `front.node_h0` where a gap is found, with the gaps measured to the triangles
/// `tris` over `points` (the committed front and the boundary). Returns the number of nodes
/// lowered. The rays and the nearest-opposing-face search both use per-cone hierarchies
/// (the normal buckets); none is built over all the triangles. Nothing changes (returns 0) when
/// a triangle references a missing point or a point of a triangle is not finite.
pub fn apply_gap_rule(
    front: &mut Front,
    geo: &FrontGeometry,
    points: &[[f64; 3]],
    tris: &[[u32; 3]],
    p: &ResolvedParams,
) -> usize {
    let valid = |v: u32| points.get(v as usize).is_some_and(|q| q.iter().all(|c| c.is_finite()));
    if tris.is_empty() || !tris.iter().all(|t| t.iter().all(|&v| valid(v))) {
        return 0;
    }
    let nn = front.num_nodes();
    let h0 = p.first_height;
    let n = p.num_layers as i32;
    let stack_of = |i: usize| Stack::new(h0, front.growth(i, p.growth), n);
    let normals = face_normals(points, tris);
    let buckets = NormalBuckets::new(points, tris, &normals);
    // Per node the gap distance d_G (a pure function of the committed front), in parallel;
    // the results are applied in node order, so any thread count gives the same bits.
    let gap_of = |(dirs, nearest_stack, box_stack): &mut Scratch, i: usize| -> f64 {
        if !front.is_active(i) {
            return f64::INFINITY;
        }
        let st = stack_of(i);
        let s = geo.spacing[i];
        let len = 2.0 * st.reach(s);
        let ring = front.node_faces.row(i);
        let x = front.node_pos[i];
        let mut d_g = f64::INFINITY;
        // Cheap exact prefilter: no face that faces a ray comes near any of the segments (the
        // usual case away from gaps) ⇒ no ray hits, skip them.
        dirs.clear();
        dirs.extend(
            std::iter::once(i)
                .chain(front.node_nbrs.row(i).iter().map(|j| j.idx()))
                .filter(|&j| front.is_active(j))
                .map(|j| front.node_dir[j]),
        );
        let dirs = &*dirs;
        let mut q = Aabb::from_points(&[x]);
        for d in dirs.iter() {
            // the segment end exactly as `TriBvh::ray_first_hit` computes it
            q.grow(&[x[0] + len * d[0], x[1] + len * d[1], x[2] + len * d[2]]);
        }
        let q = q.inflated(1e-9 * len);
        let rays_may_hit = buckets.any_facing(&q, ring, dirs, &normals, box_stack);
        for d in dirs.iter().filter(|_| rays_may_hit) {
            if let Some(t) = buckets.first_hit_t(&x, d, len, ring, &normals) {
                if t > 1e-9 * len {
                    d_g = d_g.min(t.max(p.tuning.gap_min_factor * len));
                }
            }
        }
        // Converging fronts that no ray sees (two convex bodies side by side, oblique gaps):
        // the nearest opposing face within reach; with u the unit vector towards its nearest
        // point q and closing rate c = (d_i − n_g)·u, the stacks meet at height |q − x|/c
        // each, i.e. a gap of d_G = 2|q − x|/c in the rule above. Diverging faces (a sharp
        // trailing edge) have c ≤ 0 and do not count. Since c ≤ |d_i − n_g| ≤ 2, a face
        // farther than the gap already found cannot lower it: the search radius is cut there.
        let d = front.node_dir[i];
        let radius = len.min(GAP_SEARCH_SPACINGS * s).min(d_g);
        if let Some(c) = buckets.closest_opposing(&x, &d, radius, ring, &normals, nearest_stack) {
            let v = sub(c.point, x);
            if let Some(u) = normalize(v) {
                let rate = dot(sub(d, normals[c.tri as usize]), u);
                if rate > MIN_CLOSING_RATE {
                    d_g = d_g.min(2.0 * c.dist / rate);
                }
            }
        }
        d_g
    };
    let gaps: Vec<f64> = (0..nn)
        .into_par_iter()
        .with_min_len(256)
        .map_init(|| (Vec::with_capacity(16), Vec::with_capacity(64), Vec::with_capacity(64)), gap_of)
        .collect();
    let mut lowered = 0;
    for i in 0..nn {
        if !front.is_active(i) {
            continue;
        }
        let st = Stack::new(h0, front.growth(i, p.growth), n);
        let len = 2.0 * st.reach(geo.spacing[i]);
        let d_g = gaps[i];
        if d_g < len {
            let h = p.gap_fraction * d_g / st.gap_denominator;
            if h < front.node_h0[i] {
                front.node_h0[i] = h;
                lowered += 1;
            }
        }
    }
    if lowered > 0 {
        // Gradient limiter (monotone: only lowers), Gauss–Seidel sweeps in index order.
        for _ in 0..50 {
            let mut changed = false;
            for i in 0..nn {
                let lim = front.node_nbrs.row(i).iter().map(|j| front.node_h0[j.idx()]).fold(f64::INFINITY, f64::min)
                    * GAP_GRADIENT;
                if lim < front.node_h0[i] {
                    front.node_h0[i] = lim;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    lowered
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::{box_surface, icosphere};

    /// The cosine shortcut of [`ConeTest`] gives the answer of the `acos` expression, on
    /// random cosines, cosines right at the threshold and its neighbours, and several cones.
    #[test]
    fn cone_test_is_the_acos_test() {
        let mut rnd = crate::test_rng::xorshift(0x853c_49e6_748f_ea9b);
        let mut shortcut = 0;
        for limit in [FACING_LIMIT, opposing_limit()] {
            for k in 0..400 {
                let rho = [0.0, 1e-9, 0.3, 0.7, 1.2, limit - 0.005, limit + 0.1][k % 7] + 0.01 * rnd();
                let test = ConeTest::new(rho, limit);
                for j in 0..500 {
                    let xv = match j % 4 {
                        0 => 2.2 * rnd() - 1.1,
                        1 => test.thr + (rnd() - 0.5) * 4.0 * CONE_COS_MARGIN,
                        2 => f64::from_bits((limit - rho).cos().to_bits().wrapping_add((j % 9) as u64).wrapping_sub(4)),
                        _ => (limit - rho).cos() + (rnd() - 0.5) * 1e-3,
                    };
                    let want = xv.clamp(-1.0, 1.0).acos() + rho < limit;
                    assert_eq!(test.holds(xv), want, "x {xv} rho {rho} limit {limit}");
                    shortcut += ((xv.clamp(-1.0, 1.0) - test.thr).abs() > CONE_COS_MARGIN) as usize;
                }
            }
        }
        assert!(shortcut > 100_000, "{shortcut}");
    }

    /// The cone-split search finds exactly the face (and distance) of one search over the
    /// whole tree, and the cone-split rays the first hit's distance, for many points,
    /// directions and radii.
    #[test]
    fn normal_buckets_match_the_plain_search() {
        let (pts, tris) = test_surface();
        let tree = TriBvh::new(&pts, &tris).unwrap();
        let normals = face_normals(&pts, &tris);
        let buckets = NormalBuckets::new(&pts, &tris, &normals);
        let (mut found, mut hits) = (0, 0);
        for (k, x) in pts.iter().enumerate().step_by(3) {
            let d = normalize([(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos(), 0.3]).unwrap();
            let ring: Vec<u32> = (0..tris.len() as u32).filter(|&t| tris[t as usize].contains(&(k as u32))).collect();
            for radius in [0.1, 0.5, 3.0] {
                let plain =
                    tree.closest_point(x, radius, |t| ring.contains(&t) || dot(d, normals[t as usize]) > -OPPOSING_COS);
                let split = buckets.closest_opposing(x, &d, radius, &ring, &normals, &mut Vec::new());
                match (plain, split) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        assert_eq!((a.tri, a.point, a.dist.to_bits()), (b.tri, b.point, b.dist.to_bits()));
                        found += 1;
                    }
                    (a, b) => panic!("point {k}: {a:?} vs {b:?}"),
                }
                // the rays: the first hit's distance over the whole tree, the node direction, its opposite and +x
                for dd in [d, d.map(|c| -c), [1.0, 0.0, 0.0]] {
                    let ignore = |t: u32| ring.contains(&t) || dot(dd, normals[t as usize]) >= 0.0;
                    let plain = tree.ray_first_hit(x, &dd, radius, ignore).map(|h| h.t.to_bits());
                    let split = buckets.first_hit_t(x, &dd, radius, &ring, &normals).map(f64::to_bits);
                    assert_eq!(plain, split, "point {k} radius {radius}");
                    hits += plain.is_some() as usize;
                }
            }
        }
        assert!(found > 50 && hits > 50, "{found} {hits}");
    }

    /// The bucketed surfaces of the tests: an icosphere and a box beside it.
    fn test_surface() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut s = icosphere(3);
        let mut b = box_surface([1.3, -0.5, -0.5], [2.3, 0.5, 0.5], 6);
        for p in &mut b.points {
            p[1] += 0.05;
        }
        s.append(&b);
        let tris = s.tris.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect();
        (s.points, tris)
    }

    /// [`NormalBox::min_dot`] is at most the computed `dot(d, n)` of every normal of the box,
    /// for random boxes of random unit normals and random directions (also the corner cases:
    /// a normal at a corner of its box, a box of one normal).
    #[test]
    fn min_dot_bounds_every_dot() {
        let mut rnd = crate::test_rng::xorshift(0x2545_f491_4f6c_dd1d);
        let mut unit = || loop {
            if let Some(u) = normalize([2.0 * rnd() - 1.0, 2.0 * rnd() - 1.0, 2.0 * rnd() - 1.0]) {
                break u;
            }
        };
        let mut tight = 0;
        for k in 0..4000 {
            let ns: Vec<[f64; 3]> = (0..1 + k % 5).map(|_| unit()).collect();
            let b = ns[1..].iter().fold(NormalBox::of(ns[0]), |b, &n| b.union(NormalBox::of(n)));
            for _ in 0..20 {
                let d = unit();
                let m = b.min_dot(&d);
                for n in &ns {
                    assert!(m <= dot(d, *n), "{m} {d:?} {n:?}");
                }
                tight += ns.iter().any(|n| m == dot(d, *n)) as usize;
            }
        }
        assert!(tight > 10_000, "{tight}");
    }

    /// The normal-pruned nearest-opposing search and the stopping `any_facing` give the
    /// answers of the plain searches over the whole tree (the face bit for bit), for random
    /// points near and between the surfaces, random directions (also NaN ones, which take the
    /// unpruned path), random rings and radii.
    #[test]
    fn pruned_searches_match_the_plain_ones() {
        let (pts, tris) = test_surface();
        let normals = face_normals(&pts, &tris);
        let tree = TriBvh::new(&pts, &tris).unwrap();
        let buckets = NormalBuckets::new(&pts, &tris, &normals);
        let mut rnd = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        let (mut stack, mut box_stack) = (Vec::new(), Vec::new());
        let (mut found, mut facing, mut not_facing) = (0, 0, 0);
        for k in 0..3000 {
            let x = [3.0 * rnd() - 1.0, 2.0 * rnd() - 1.0, 2.0 * rnd() - 1.0];
            // (an infinite direction is left out: the cone tests, older than the pruning, do
            // not follow the plain search's `inf·0 = NaN` there)
            let d = match k % 50 {
                0 => [f64::NAN, 0.0, 1.0],
                _ => normalize([2.0 * rnd() - 1.0, 2.0 * rnd() - 1.0, 2.0 * rnd() - 1.0]).unwrap_or([0.0, 0.0, 1.0]),
            };
            let ring: Vec<u32> = (0..k % 7).map(|_| (rnd() * tris.len() as f64) as u32).collect();
            let radius = [0.02, 0.1, 0.4, 1.5, 4.0][k % 5];
            let plain =
                tree.closest_point(&x, radius, |t| ring.contains(&t) || dot(d, normals[t as usize]) > -OPPOSING_COS);
            let split = buckets.closest_opposing(&x, &d, radius, &ring, &normals, &mut stack);
            match (plain, split) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    assert_eq!((a.tri, a.point, a.dist.to_bits()), (b.tri, b.point, b.dist.to_bits()), "case {k}");
                    found += 1;
                }
                (a, b) => panic!("case {k}: {a:?} vs {b:?}"),
            }
            // any_facing: the rays of `d` and two perturbed directions, `radius` long
            let dirs: Vec<[f64; 3]> = (0..3)
                .map(|j| if j == 0 { d } else { normalize(add(d, [0.3 * rnd(), -0.3 * rnd(), 0.2])).unwrap_or(d) })
                .collect();
            let mut q = Aabb::from_points(&[x]);
            for e in &dirs {
                q.grow(&add(x, e.map(|c| radius * c)));
            }
            let want = (0..tris.len() as u32).any(|t| {
                let bb = Aabb::from_points(&tris[t as usize].map(|v| pts[v as usize]));
                bb.overlaps(&q) && !ring.contains(&t) && dirs.iter().any(|e| dot(*e, normals[t as usize]) < 0.0)
            });
            assert_eq!(buckets.any_facing(&q, &ring, &dirs, &normals, &mut box_stack), want, "case {k}");
            if want {
                facing += 1;
            } else {
                not_facing += 1;
            }
        }
        assert!(found > 500 && facing > 300 && not_facing > 300, "{found} {facing} {not_facing}");
    }
}
