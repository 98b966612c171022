//! A bounding volume hierarchy over axis-aligned boxes: binned-SAH build, refit, overlap,
//! segment and nearest-point traversals.
//!
//! Build: top-down binned surface-area heuristic on box centroids (I. Wald, "On fast construction
//! of SAH-based bounding volume hierarchies", IEEE Symp. Interactive Ray Tracing 2007,
//! doi:10.1109/RT.2007.4342588), [`NUM_BINS`] bins along the widest centroid axis, leaves of at
//! most [`MAX_LEAF`] primitives. Storage is flat: one `Vec` of 56-byte nodes, children stored
//! next to each other after their parent, and the primitive boxes copied in leaf order.
//!
//! Refit: when the primitives move but keep their identity, [`Bvh::refit`] recomputes every box
//! bottom-up in one reverse pass over the node array (children always have larger indices than
//! their parent). The tree shape is kept, so its quality degrades slowly as things move; rebuild
//! when the motion is large compared with the primitive size.
//!
//! Overlap semantics: boxes are closed, so boxes that only touch overlap. All box computations
//! are exact comparisons on the stored coordinates; the traversal itself never misses a box pair
//! that overlaps.

use crate::SpatialError;

/// Number of SAH bins (Wald 2007 uses 16–32; 16 is plenty for meshes).
pub const NUM_BINS: usize = 16;
/// Largest number of primitives in a leaf.
pub const MAX_LEAF: usize = 4;

/// A closed axis-aligned box `[min, max]`.
#[derive(Copy, Clone, PartialEq, Debug)]
pub struct Aabb {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The empty box (`min = +inf`, `max = -inf`): the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };

    /// The box of the given points ([`Aabb::EMPTY`] for none).
    #[inline]
    pub fn from_points(pts: &[[f64; 3]]) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in pts {
            b.grow(p);
        }
        b
    }
    /// Enlarges the box to contain `p`.
    #[inline]
    pub fn grow(&mut self, p: &[f64; 3]) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(p[k]);
            self.max[k] = self.max[k].max(p[k]);
        }
    }
    /// The smallest box containing both.
    #[inline]
    #[must_use]
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: [self.min[0].min(o.min[0]), self.min[1].min(o.min[1]), self.min[2].min(o.min[2])],
            max: [self.max[0].max(o.max[0]), self.max[1].max(o.max[1]), self.max[2].max(o.max[2])],
        }
    }
    /// Closed boxes share a point (touching counts).
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min[0] <= o.max[0]
            && o.min[0] <= self.max[0]
            && self.min[1] <= o.max[1]
            && o.min[1] <= self.max[1]
            && self.min[2] <= o.max[2]
            && o.min[2] <= self.max[2]
    }
    /// The closed boxes come within `m ≥ 0` of each other on every axis (their `m`-inflated
    /// versions overlap, up to the rounding of `max + m`).
    #[inline]
    pub fn overlaps_within(&self, o: &Aabb, m: f64) -> bool {
        self.min[0] <= o.max[0] + m
            && o.min[0] <= self.max[0] + m
            && self.min[1] <= o.max[1] + m
            && o.min[1] <= self.max[1] + m
            && self.min[2] <= o.max[2] + m
            && o.min[2] <= self.max[2] + m
    }
    /// `p` lies in the closed box.
    #[inline]
    pub fn contains_point(&self, p: &[f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }
    /// The box grown by `d ≥ 0` on every side.
    #[inline]
    #[must_use]
    pub fn inflated(&self, d: f64) -> Aabb {
        Aabb {
            min: [self.min[0] - d, self.min[1] - d, self.min[2] - d],
            max: [self.max[0] + d, self.max[1] + d, self.max[2] + d],
        }
    }
    /// Half the surface area (`dx·dy + dy·dz + dz·dx`), the SAH weight; 0 for the empty box.
    #[inline]
    pub fn half_area(&self) -> f64 {
        let d = [self.max[0] - self.min[0], self.max[1] - self.min[1], self.max[2] - self.min[2]];
        if d[0] < 0.0 || d[1] < 0.0 || d[2] < 0.0 {
            return 0.0;
        }
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    }
    /// True for a box with finite coordinates and `min ≤ max` on every axis.
    #[inline]
    pub fn is_valid(&self) -> bool {
        (0..3).all(|k| self.min[k].is_finite() && self.max[k].is_finite() && self.min[k] <= self.max[k])
    }
    /// Squared distance from `p` to the box (0 inside).
    #[inline]
    pub fn distance_squared(&self, p: &[f64; 3]) -> f64 {
        let mut d2 = 0.0;
        for k in 0..3 {
            let d = (self.min[k] - p[k]).max(0.0).max(p[k] - self.max[k]);
            d2 += d * d;
        }
        d2
    }
    #[inline]
    fn centroid(&self, k: usize) -> f64 {
        0.5 * (self.min[k] + self.max[k])
    }
}

/// How [`Bvh::build_with`] builds the tree.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, Default)]
pub enum BuildMethod {
    /// Binned surface-area heuristic ([`Bvh::build`]): the best ray queries (about 1.45×
    /// faster than on a Morton tree, 1.15× than on an HLBVH one), about 4–6× slower to build.
    Sah,
    /// Morton-order linear BVH ([`Bvh::build_morton`]): fastest build (a few ms per 100k
    /// boxes), slower ray queries; pair enumeration is about as fast as on an SAH tree.
    Morton,
    /// Two-level HLBVH ([`Bvh::build_hlbvh`]): SAH over Morton clusters, Morton inside them.
    /// The default: builds almost as fast as [`BuildMethod::Morton`], queries almost as fast
    /// as on [`BuildMethod::Sah`].
    #[default]
    Hlbvh,
}

/// A node: an interior node (`count == 0`) has children `first` and `first + 1`; a leaf holds
/// the primitives `first .. first + count` of the leaf-ordered arrays.
#[derive(Copy, Clone, Debug)]
struct Node {
    bb: Aabb,
    first: u32,
    count: u32,
}

impl Node {
    #[inline]
    fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A bounding volume hierarchy over boxes, identified by their index `0..n` in the slice given to
/// [`Bvh::build`].
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Primitive id of each leaf slot.
    prim: Vec<u32>,
    /// Box of each leaf slot (copied for locality).
    prim_box: Vec<Aabb>,
}

/// Parent links and leaf slots of a [`Bvh`], with scratch space, for [`Bvh::refit_some`].
#[derive(Clone, Debug, Default)]
pub struct RefitMap {
    parent: Vec<u32>,
    leaf_of: Vec<u32>,
    slot_of: Vec<u32>,
    marked: Vec<bool>,
    work: Vec<u32>,
}

/// Traversal work stack capacity hint.
const STACK: usize = 64;

impl Bvh {
    /// Builds the tree over `boxes` (binned SAH, Wald 2007).
    ///
    /// # Errors
    /// [`SpatialError::InvalidBox`] for a box with a non-finite coordinate or `min > max`;
    /// [`SpatialError::TooMany`] beyond `2^31` boxes.
    pub fn build(boxes: &[Aabb]) -> Result<Bvh, SpatialError> {
        if boxes.len() >= (1usize << 31) {
            return Err(SpatialError::TooMany(boxes.len()));
        }
        if let Some(i) = boxes.iter().position(|b| !b.is_valid()) {
            return Err(SpatialError::InvalidBox { index: i as u32 });
        }
        let n = boxes.len();
        // Primitives travel with their box and centroid so that every pass is sequential.
        let mut items: Vec<Item> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| Item { bb: *b, c: [b.centroid(0), b.centroid(1), b.centroid(2)], id: i as u32 })
            .collect();
        let mut nodes: Vec<Node> = Vec::with_capacity(if n == 0 { 0 } else { 2 * n.div_ceil(2) });
        if n > 0 {
            let (bb, cb) = bounds(&items);
            nodes.push(Node { bb, first: 0, count: 0 });
            let mut stack: Vec<Pending> = vec![Pending { node: 0, start: 0, end: n, bb, cb }];
            while let Some(w) = stack.pop() {
                match split(&mut items[w.start..w.end], &w.bb, &w.cb, false) {
                    Some((mid, (lb, lc), (rb, rc))) => {
                        let left = nodes.len();
                        nodes[w.node] = Node { bb: w.bb, first: left as u32, count: 0 };
                        nodes.push(Node { bb: lb, first: 0, count: 0 });
                        nodes.push(Node { bb: rb, first: 0, count: 0 });
                        let m = w.start + mid;
                        stack.push(Pending { node: left + 1, start: m, end: w.end, bb: rb, cb: rc });
                        stack.push(Pending { node: left, start: w.start, end: m, bb: lb, cb: lc });
                    }
                    None => {
                        nodes[w.node] = Node { bb: w.bb, first: w.start as u32, count: (w.end - w.start) as u32 };
                    }
                }
            }
        }
        let prim = items.iter().map(|it| it.id).collect();
        let prim_box = items.iter().map(|it| it.bb).collect();
        Ok(Bvh { nodes, prim, prim_box })
    }

    /// Builds the tree over `boxes` by sorting box centroids along a 63-bit Morton curve and
    /// splitting ranges at the highest differing code bit (the "linear BVH": C. Lauterbach,
    /// M. Garland, S. Sengupta, D. Luebke, D. Manocha, "Fast BVH construction on GPUs",
    /// Eurographics 2009; split search as in T. Karras, "Maximizing parallelism in the
    /// construction of BVHs, octrees, and k-d trees", HPG 2012). About 4× faster to build than
    /// [`Bvh::build`], ray queries about 1.5× slower; meant for trees that are rebuilt often.
    ///
    /// # Errors
    /// As [`Bvh::build`].
    pub fn build_morton(boxes: &[Aabb]) -> Result<Bvh, SpatialError> {
        if boxes.len() >= (1usize << 31) {
            return Err(SpatialError::TooMany(boxes.len()));
        }
        if let Some(i) = boxes.iter().position(|b| !b.is_valid()) {
            return Err(SpatialError::InvalidBox { index: i as u32 });
        }
        let n = boxes.len();
        if n == 0 {
            return Ok(Bvh::default());
        }
        let (codes, prim) = morton_order(boxes);
        let prim_box: Vec<Aabb> = prim.iter().map(|&p| boxes[p as usize]).collect();
        let mut nodes: Vec<Node> = Vec::with_capacity(2 * n.div_ceil(2));
        nodes.push(Node { bb: Aabb::EMPTY, first: 0, count: 0 });
        emit_morton(&mut nodes, &codes, 0, 0, n, MAX_LEAF);
        let mut bvh = Bvh { nodes, prim, prim_box };
        bvh.refit_nodes();
        Ok(bvh)
    }

    /// Builds the tree in two levels, as in HLBVH (J. Pantaleoni, D. Luebke, "HLBVH:
    /// hierarchical LBVH construction for real-time ray tracing of dynamic geometry", HPG 2010;
    /// K. Garanzha, J. Pantaleoni, D. McAllister, "Simpler and faster HLBVH with work queues",
    /// HPG 2011): the boxes are sorted along the Morton curve and cut into clusters of at most
    /// [`CLUSTER`] consecutive boxes at Morton-bit boundaries; the clusters are organised by a
    /// binned SAH build (Wald 2007) and each cluster by the Morton split. Build cost close to
    /// [`Bvh::build_morton`], query quality close to [`Bvh::build`].
    ///
    /// # Errors
    /// As [`Bvh::build`].
    pub fn build_hlbvh(boxes: &[Aabb]) -> Result<Bvh, SpatialError> {
        if boxes.len() >= (1usize << 31) {
            return Err(SpatialError::TooMany(boxes.len()));
        }
        if let Some(i) = boxes.iter().position(|b| !b.is_valid()) {
            return Err(SpatialError::InvalidBox { index: i as u32 });
        }
        let n = boxes.len();
        if n == 0 {
            return Ok(Bvh::default());
        }
        let (codes, prim) = morton_order(boxes);
        let prim_box: Vec<Aabb> = prim.iter().map(|&p| boxes[p as usize]).collect();
        // Clusters: Morton ranges of at most CLUSTER boxes.
        let mut ranges: Vec<(u32, u32)> = Vec::with_capacity(2 * n / CLUSTER + 1);
        let mut stack: Vec<(usize, usize)> = vec![(0, n)];
        while let Some((s, e)) = stack.pop() {
            if e - s <= CLUSTER {
                ranges.push((s as u32, e as u32));
                continue;
            }
            let mid = morton_split(&codes, s, e);
            stack.push((mid, e));
            stack.push((s, mid));
        }
        let mut items: Vec<Item> = ranges
            .iter()
            .enumerate()
            .map(|(k, &(s, e))| {
                let bb = prim_box[s as usize..e as usize].iter().fold(Aabb::EMPTY, |a, b| a.union(b));
                Item { bb, c: [bb.centroid(0), bb.centroid(1), bb.centroid(2)], id: k as u32 }
            })
            .collect();
        let mut nodes: Vec<Node> = Vec::with_capacity(2 * n.div_ceil(2));
        let (bb, cb) = bounds(&items);
        nodes.push(Node { bb, first: 0, count: 0 });
        let mut pending: Vec<Pending> = vec![Pending { node: 0, start: 0, end: items.len(), bb, cb }];
        while let Some(w) = pending.pop() {
            match split(&mut items[w.start..w.end], &w.bb, &w.cb, true) {
                Some((mid, (lb, lc), (rb, rc))) => {
                    let left = nodes.len();
                    nodes[w.node] = Node { bb: w.bb, first: left as u32, count: 0 };
                    nodes.push(Node { bb: lb, first: 0, count: 0 });
                    nodes.push(Node { bb: rb, first: 0, count: 0 });
                    let m = w.start + mid;
                    pending.push(Pending { node: left + 1, start: m, end: w.end, bb: rb, cb: rc });
                    pending.push(Pending { node: left, start: w.start, end: m, bb: lb, cb: lc });
                }
                None => {
                    // one cluster: its Morton subtree hangs here
                    let (s, e) = ranges[items[w.start].id as usize];
                    emit_morton(&mut nodes, &codes, w.node, s as usize, e as usize, MAX_LEAF);
                }
            }
        }
        let mut bvh = Bvh { nodes, prim, prim_box };
        bvh.refit_nodes();
        Ok(bvh)
    }

    /// Builds with the given method.
    ///
    /// # Errors
    /// As [`Bvh::build`].
    pub fn build_with(boxes: &[Aabb], method: BuildMethod) -> Result<Bvh, SpatialError> {
        match method {
            BuildMethod::Sah => Bvh::build(boxes),
            BuildMethod::Morton => Bvh::build_morton(boxes),
            BuildMethod::Hlbvh => Bvh::build_hlbvh(boxes),
        }
    }

    /// Number of primitives.
    #[inline]
    pub fn len(&self) -> usize {
        self.prim.len()
    }
    /// True when there is no primitive.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.prim.is_empty()
    }
    /// Number of tree nodes.
    #[inline]
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// The box of everything, `None` when empty.
    pub fn root_aabb(&self) -> Option<Aabb> {
        self.nodes.first().map(|n| n.bb)
    }
    /// The current box of primitive `id` as last given to [`Bvh::build`] / [`Bvh::refit`]
    /// (linear search: for tests and diagnostics).
    pub fn primitive_box(&self, id: u32) -> Option<Aabb> {
        self.prim.iter().position(|&p| p == id).map(|k| self.prim_box[k])
    }

    /// Recomputes all boxes for moved primitives; `boxes[i]` is the new box of primitive `i`.
    /// The tree shape is kept.
    ///
    /// # Errors
    /// [`SpatialError::LengthMismatch`] when `boxes.len()` differs from the built size;
    /// [`SpatialError::InvalidBox`] for a non-finite or inverted box (the tree is then left
    /// unchanged).
    pub fn refit(&mut self, boxes: &[Aabb]) -> Result<(), SpatialError> {
        if boxes.len() != self.prim.len() {
            return Err(SpatialError::LengthMismatch { expected: self.prim.len(), got: boxes.len() });
        }
        if let Some(i) = boxes.iter().position(|b| !b.is_valid()) {
            return Err(SpatialError::InvalidBox { index: i as u32 });
        }
        for (slot, &p) in self.prim_box.iter_mut().zip(&self.prim) {
            *slot = boxes[p as usize];
        }
        self.refit_nodes();
        Ok(())
    }

    /// Like [`Bvh::refit`] with the new box of primitive `i` computed by `f(i)`; boxes are not
    /// validated (used by [`crate::TriBvh`], which validates points itself).
    pub(crate) fn refit_with(&mut self, mut f: impl FnMut(u32) -> Aabb) {
        for (slot, &p) in self.prim_box.iter_mut().zip(&self.prim) {
            *slot = f(p);
        }
        self.refit_nodes();
    }

    fn refit_nodes(&mut self) {
        for i in (0..self.nodes.len()).rev() {
            self.refit_node(i);
        }
    }

    /// Node `i`'s box from its primitives' boxes (a leaf) or its children's boxes.
    #[inline]
    fn refit_node(&mut self, i: usize) {
        let n = self.nodes[i];
        let bb = if n.is_leaf() {
            let s = n.first as usize;
            self.prim_box[s..s + n.count as usize].iter().fold(Aabb::EMPTY, |a, b| a.union(b))
        } else {
            let c = n.first as usize;
            self.nodes[c].bb.union(&self.nodes[c + 1].bb)
        };
        self.nodes[i].bb = bb;
    }

    /// The parent of every node and the leaf slot of every primitive, for
    /// [`Bvh::refit_some`] (valid for this tree's shape, which refits keep).
    pub fn refit_map(&self) -> RefitMap {
        let nn = self.nodes.len();
        let mut parent = vec![u32::MAX; nn];
        let mut leaf_of = vec![u32::MAX; self.prim.len()];
        let mut slot_of = vec![u32::MAX; self.prim.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            if n.is_leaf() {
                for s in n.first as usize..(n.first + n.count) as usize {
                    leaf_of[self.prim[s] as usize] = i as u32;
                    slot_of[self.prim[s] as usize] = s as u32;
                }
            } else {
                parent[n.first as usize] = i as u32;
                parent[n.first as usize + 1] = i as u32;
            }
        }
        RefitMap { parent, leaf_of, slot_of, marked: vec![false; nn], work: Vec::new() }
    }

    /// [`Bvh::refit`] for a change of the boxes of the primitives `ids` only (`boxes[i]` the
    /// new box of primitive `i`, the others as last given): only the leaves holding them and
    /// their ancestors are recomputed, in the same bottom-up order, so the tree is exactly
    /// the one a full refit gives. `map` is this tree's [`Bvh::refit_map`].
    ///
    /// # Errors
    /// As [`Bvh::refit`] (lengths, or an invalid box among `ids`; the tree is then left
    /// unchanged), and [`SpatialError::LengthMismatch`] for a map of another tree.
    pub fn refit_some(&mut self, map: &mut RefitMap, ids: &[u32], boxes: &[Aabb]) -> Result<(), SpatialError> {
        if boxes.len() != self.prim.len() {
            return Err(SpatialError::LengthMismatch { expected: self.prim.len(), got: boxes.len() });
        }
        if map.parent.len() != self.nodes.len() || map.leaf_of.len() != self.prim.len() {
            return Err(SpatialError::LengthMismatch { expected: self.nodes.len(), got: map.parent.len() });
        }
        for &i in ids {
            match boxes.get(i as usize) {
                Some(b) if b.is_valid() => {}
                _ => return Err(SpatialError::InvalidBox { index: i }),
            }
        }
        map.work.clear();
        for &i in ids {
            self.prim_box[map.slot_of[i as usize] as usize] = boxes[i as usize];
            let mut v = map.leaf_of[i as usize];
            while v != u32::MAX && !map.marked[v as usize] {
                map.marked[v as usize] = true;
                map.work.push(v);
                v = map.parent[v as usize];
            }
        }
        // children have larger indices than their parent: descending order is bottom-up
        map.work.sort_unstable_by(|a, b| b.cmp(a));
        for &v in &map.work {
            self.refit_node(v as usize);
            map.marked[v as usize] = false;
        }
        Ok(())
    }

    /// Calls `f(id)` for every primitive whose box overlaps the closed box `q`, in a
    /// deterministic (tree) order.
    pub fn query_aabb(&self, q: &Aabb, mut f: impl FnMut(u32)) {
        let mut stack: Vec<u32> = Vec::with_capacity(STACK);
        self.any_in_aabb(q, &mut stack, |id| {
            f(id);
            false
        });
    }

    /// True when `f(id)` holds for some primitive whose box overlaps the closed box `q` (one
    /// of those [`Bvh::query_aabb`] visits, in the same order); the search stops at the first
    /// one. `stack` is the work stack, cleared first (a caller making many queries keeps one
    /// and saves its allocation).
    pub fn any_in_aabb(&self, q: &Aabb, stack: &mut Vec<u32>, mut f: impl FnMut(u32) -> bool) -> bool {
        stack.clear();
        if self.nodes.is_empty() {
            return false;
        }
        stack.push(0);
        while let Some(ni) = stack.pop() {
            let n = &self.nodes[ni as usize];
            if !n.bb.overlaps(q) {
                continue;
            }
            if n.is_leaf() {
                let s = n.first as usize;
                for k in s..s + n.count as usize {
                    if self.prim_box[k].overlaps(q) && f(self.prim[k]) {
                        return true;
                    }
                }
            } else {
                stack.push(n.first + 1);
                stack.push(n.first);
            }
        }
        false
    }

    /// Calls `f(i, j)` once for every unordered pair of distinct primitives whose boxes come
    /// within `margin` of each other ([`Aabb::overlaps_within`]); `margin = 0` is
    /// [`Bvh::for_each_overlapping_pair`]. A negative or NaN margin visits nothing.
    pub fn for_each_pair_within(&self, margin: f64, mut f: impl FnMut(u32, u32)) {
        if self.nodes.is_empty() || margin.is_nan() || margin < 0.0 {
            return;
        }
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(STACK);
        stack.push((0, 0));
        while let Some((a, b)) = stack.pop() {
            let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
            if a == b {
                if na.is_leaf() {
                    let s = na.first as usize;
                    let e = s + na.count as usize;
                    for i in s..e {
                        for j in i + 1..e {
                            if self.prim_box[i].overlaps_within(&self.prim_box[j], margin) {
                                f(self.prim[i], self.prim[j]);
                            }
                        }
                    }
                } else {
                    let c = na.first;
                    stack.push((c, c + 1));
                    stack.push((c + 1, c + 1));
                    stack.push((c, c));
                }
                continue;
            }
            if !na.bb.overlaps_within(&nb.bb, margin) {
                continue;
            }
            self.descend_pair(a, b, &mut stack, |i, j| {
                if self.prim_box[i].overlaps_within(&self.prim_box[j], margin) {
                    f(self.prim[i], self.prim[j]);
                }
            });
        }
    }

    /// Calls `f(i, j)` once for every unordered pair of distinct primitives whose boxes overlap
    /// (`i < j` not guaranteed; the order is the traversal's, deterministic): the pairs of
    /// [`Bvh::for_each_pair_within`] at margin 0, with less work per node pair. The pairs inside one subtree come from a linear pass over
    /// the nodes (a node's two children, a leaf's primitives); the two-subtree descent tests a
    /// child pair before pushing it and splits the subtree with more primitives.
    pub fn for_each_overlapping_pair(&self, mut f: impl FnMut(u32, u32)) {
        let nn = self.nodes.len();
        if nn == 0 {
            return;
        }
        // primitives per subtree (children have larger indices than their parent)
        let mut size = vec![0u32; nn];
        for i in (0..nn).rev() {
            let n = &self.nodes[i];
            size[i] = if n.is_leaf() { n.count } else { size[n.first as usize] + size[n.first as usize + 1] };
        }
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(STACK);
        for n in &self.nodes {
            if n.is_leaf() {
                let s = n.first as usize;
                let e = s + n.count as usize;
                for i in s..e {
                    for j in i + 1..e {
                        if self.prim_box[i].overlaps(&self.prim_box[j]) {
                            f(self.prim[i], self.prim[j]);
                        }
                    }
                }
                continue;
            }
            let (l, r) = (n.first, n.first + 1);
            if !self.nodes[l as usize].bb.overlaps(&self.nodes[r as usize].bb) {
                continue;
            }
            stack.push((l, r));
            // every pair on the stack overlaps
            while let Some((a, b)) = stack.pop() {
                let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
                match (na.is_leaf(), nb.is_leaf()) {
                    (true, true) => {
                        let (sa, sb) = (na.first as usize, nb.first as usize);
                        for i in sa..sa + na.count as usize {
                            let bi = &self.prim_box[i];
                            if !bi.overlaps(&nb.bb) {
                                continue;
                            }
                            for j in sb..sb + nb.count as usize {
                                if bi.overlaps(&self.prim_box[j]) {
                                    f(self.prim[i], self.prim[j]);
                                }
                            }
                        }
                    }
                    _ => {
                        // split the one with more primitives (a leaf is never split)
                        let split_a = !na.is_leaf() && (nb.is_leaf() || size[a as usize] >= size[b as usize]);
                        let (split, other) = if split_a { (na, b) } else { (nb, a) };
                        let ob = &self.nodes[other as usize].bb;
                        for c in [split.first + 1, split.first] {
                            if self.nodes[c as usize].bb.overlaps(ob) {
                                stack.push((c, other));
                            }
                        }
                    }
                }
            }
        }
    }

    /// One step of a two-node traversal (`a` and `b` overlap): leaf × leaf calls `leaf(i, j)`
    /// with leaf slots, otherwise pushes child pairs (the non-leaf or larger node is split).
    #[inline]
    fn descend_pair(&self, a: u32, b: u32, stack: &mut Vec<(u32, u32)>, mut leaf: impl FnMut(usize, usize)) {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => {
                let (sa, sb) = (na.first as usize, nb.first as usize);
                for i in sa..sa + na.count as usize {
                    for j in sb..sb + nb.count as usize {
                        leaf(i, j);
                    }
                }
            }
            (true, false) => {
                stack.push((a, nb.first + 1));
                stack.push((a, nb.first));
            }
            (false, true) => {
                stack.push((na.first + 1, b));
                stack.push((na.first, b));
            }
            (false, false) => {
                if na.bb.half_area() >= nb.bb.half_area() {
                    stack.push((na.first + 1, b));
                    stack.push((na.first, b));
                } else {
                    stack.push((a, nb.first + 1));
                    stack.push((a, nb.first));
                }
            }
        }
    }

    /// All unordered pairs `(i, j)`, `i < j`, of primitives whose boxes overlap, sorted.
    pub fn overlapping_pairs(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        self.for_each_overlapping_pair(|i, j| out.push(if i < j { (i, j) } else { (j, i) }));
        out.sort_unstable();
        out
    }

    /// Calls `f(i, j)` for every primitive `i` of `self` and `j` of `other` whose boxes overlap.
    pub fn for_each_overlapping_pair_with(&self, other: &Bvh, mut f: impl FnMut(u32, u32)) {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return;
        }
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(STACK);
        stack.push((0, 0));
        while let Some((a, b)) = stack.pop() {
            let (na, nb) = (&self.nodes[a as usize], &other.nodes[b as usize]);
            if !na.bb.overlaps(&nb.bb) {
                continue;
            }
            match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    let (sa, sb) = (na.first as usize, nb.first as usize);
                    for i in sa..sa + na.count as usize {
                        for j in sb..sb + nb.count as usize {
                            if self.prim_box[i].overlaps(&other.prim_box[j]) {
                                f(self.prim[i], other.prim[j]);
                            }
                        }
                    }
                }
                (true, false) => {
                    stack.push((a, nb.first + 1));
                    stack.push((a, nb.first));
                }
                (false, true) => {
                    stack.push((na.first + 1, b));
                    stack.push((na.first, b));
                }
                (false, false) => {
                    if na.bb.half_area() >= nb.bb.half_area() {
                        stack.push((na.first + 1, b));
                        stack.push((na.first, b));
                    } else {
                        stack.push((a, nb.first + 1));
                        stack.push((a, nb.first));
                    }
                }
            }
        }
    }

    /// All pairs `(i in self, j in other)` with overlapping boxes, sorted.
    pub fn overlapping_pairs_with(&self, other: &Bvh) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        self.for_each_overlapping_pair_with(other, |i, j| out.push((i, j)));
        out.sort_unstable();
        out
    }

    /// Front-to-back traversal of the boxes met by the segment `a → b`.
    ///
    /// `f(id, s_max)` is called for the primitives whose (slightly inflated, see below) box the
    /// segment may meet at a parameter `s ∈ [0, s_max]` (`s` is the fraction along `a → b`); it
    /// returns a new, smaller `s_max` to prune the rest (e.g. the parameter of a hit) or `None`.
    ///
    /// Conservativeness: the slab test uses the error bound of T. Ize, "Robust BVH ray
    /// traversal", JCGT 2(2), 2013 (far distances scaled by `1 + 2γ₃`), and boxes are inflated by
    /// `4ε·(|a|∞ + |b|∞)` to cover the rounding of `b − a`, so a box that the exact segment
    /// meets is never skipped (extra candidates are possible and harmless).
    ///
    /// Nothing is visited when an endpoint is not finite.
    pub fn traverse_segment(&self, a: &[f64; 3], b: &[f64; 3], mut f: impl FnMut(u32, f64) -> Option<f64>) {
        if self.nodes.is_empty() || a.iter().chain(b.iter()).any(|x| !x.is_finite()) {
            return;
        }
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        // A zero direction component gets a huge finite inverse: the slab test then accepts
        // exactly the boxes whose slab contains a[k] (up to the inflation), without a branch.
        let inv: [f64; 3] = std::array::from_fn(|k| if d[k] == 0.0 { 1e300 } else { 1.0 / d[k] });
        let pos: [bool; 3] = std::array::from_fn(|k| inv[k] > 0.0);
        let amax = a.iter().chain(b.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
        let delta = 4.0 * f64::EPSILON * 2.0 * amax + f64::MIN_POSITIVE;
        let ize = 1.0 + 2.0 * GAMMA3;
        let mut s_max = 1.0f64;
        let slab = |bb: &Aabb, s_max: f64| -> Option<f64> {
            let mut t0 = 0.0f64;
            let mut t1 = s_max;
            for k in 0..3 {
                let (nb, fb) = if pos[k] {
                    (bb.min[k] - delta, bb.max[k] + delta)
                } else {
                    (bb.max[k] + delta, bb.min[k] - delta)
                };
                t0 = t0.max((nb - a[k]) * inv[k]);
                t1 = t1.min((fb - a[k]) * inv[k] * ize);
            }
            if t0 <= t1 {
                Some(t0)
            } else {
                None
            }
        };
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(STACK);
        if let Some(t) = slab(&self.nodes[0].bb, s_max) {
            stack.push((0, t));
        }
        while let Some((ni, t_enter)) = stack.pop() {
            if t_enter > s_max {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.is_leaf() {
                let s = n.first as usize;
                for k in s..s + n.count as usize {
                    if slab(&self.prim_box[k], s_max).is_some() {
                        if let Some(ns) = f(self.prim[k], s_max) {
                            s_max = s_max.min(ns);
                        }
                    }
                }
            } else {
                let (l, r) = (n.first, n.first + 1);
                let tl = slab(&self.nodes[l as usize].bb, s_max);
                let tr = slab(&self.nodes[r as usize].bb, s_max);
                match (tl, tr) {
                    (Some(x), Some(y)) => {
                        // push the farther first so the nearer is visited first
                        if x <= y {
                            stack.push((r, y));
                            stack.push((l, x));
                        } else {
                            stack.push((l, x));
                            stack.push((r, y));
                        }
                    }
                    (Some(x), None) => stack.push((l, x)),
                    (None, Some(y)) => stack.push((r, y)),
                    (None, None) => {}
                }
            }
        }
    }

    /// Best-first traversal for nearest-primitive queries.
    ///
    /// `f(id, best_d2)` is called for primitives whose box is within the current best squared
    /// distance of `p` (initially `max_dist²`); it returns the primitive's squared distance to
    /// `p`, or `None` to skip it. Children are visited nearest box first.
    pub fn traverse_nearest(&self, p: &[f64; 3], max_dist: f64, f: impl FnMut(u32, f64) -> Option<f64>) {
        let mut stack = Vec::with_capacity(STACK);
        self.traverse_nearest_pruned(p, max_dist, &mut stack, |_| true, f);
    }

    /// Per node (in the order of the node array, the root first), a value folded bottom-up: a
    /// leaf's is `merge` over `leaf(id)` of its primitives (in slot order), an interior node's
    /// `merge(left, right)` of its children's. Node indices are the ones that
    /// [`Bvh::traverse_nearest_pruned`] passes to its `enter`, so per-node bounds (e.g. of the
    /// primitives' normals) can prune whole subtrees there. Empty for an empty tree.
    pub fn node_values<T: Copy>(&self, mut leaf: impl FnMut(u32) -> T, mut merge: impl FnMut(T, T) -> T) -> Vec<T> {
        let n = self.nodes.len();
        // filled from the last node to the root: children have larger indices than their parent
        let mut rev: Vec<T> = Vec::with_capacity(n);
        for i in (0..n).rev() {
            let node = &self.nodes[i];
            let v = if node.is_leaf() {
                let s = node.first as usize;
                let ids = &self.prim[s..s + node.count as usize];
                let mut v = leaf(ids[0]);
                for &id in &ids[1..] {
                    v = merge(v, leaf(id));
                }
                v
            } else {
                let c = node.first as usize;
                merge(rev[n - 1 - c], rev[n - 2 - c])
            };
            rev.push(v);
        }
        rev.reverse();
        rev
    }

    /// [`Bvh::traverse_nearest`] that enters a node (the root included) only when `enter(node)`
    /// holds, with `node` indexed as in [`Bvh::node_values`] (`enter` is asked about the root
    /// and each child within the current best distance; it should be cheap and pure). When
    /// `enter` is false only for subtrees whose every primitive `f` skips (returns `None` for)
    /// without side effects, `f` sees exactly the calls, in the same order and with the same
    /// `best_d2`, that it would see in [`Bvh::traverse_nearest`] for the primitives it does not
    /// skip: the skipped primitives never lower the best distance, and dropping whole subtrees
    /// from the depth-first order keeps the order of the rest. `stack` is the traversal's work stack,
    /// cleared first (a caller making many queries keeps one and saves its allocation).
    pub fn traverse_nearest_pruned(
        &self,
        p: &[f64; 3],
        max_dist: f64,
        stack: &mut Vec<(u32, f64)>,
        mut enter: impl FnMut(u32) -> bool,
        mut f: impl FnMut(u32, f64) -> Option<f64>,
    ) {
        stack.clear();
        if self.nodes.is_empty() || max_dist.is_nan() || max_dist < 0.0 || p.iter().any(|x| !x.is_finite()) {
            return;
        }
        let mut best = max_dist * max_dist;
        if !enter(0) {
            return;
        }
        // The node to visit next: the nearer child goes here instead of on top of the stack
        // (`traverse_nearest` pushes it last and pops it at once, with `best` unchanged).
        let d0 = self.nodes[0].bb.distance_squared(p);
        let mut next = (d0 <= best).then_some((0u32, d0));
        while let Some((ni, dn)) = next.take().or_else(|| stack.pop()) {
            if dn > best {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.is_leaf() {
                let s = n.first as usize;
                for k in s..s + n.count as usize {
                    if self.prim_box[k].distance_squared(p) <= best {
                        if let Some(d2) = f(self.prim[k], best) {
                            best = best.min(d2);
                        }
                    }
                }
            } else {
                // `enter` is asked only about the children within reach; with both entered,
                // the nearer is visited first as in `traverse_nearest`
                let (l, r) = (n.first, n.first + 1);
                let kids = &self.nodes[l as usize..l as usize + 2];
                let dl = kids[0].bb.distance_squared(p);
                let dr = kids[1].bb.distance_squared(p);
                let el = dl <= best && enter(l);
                let er = dr <= best && enter(r);
                if el && er {
                    let (near, dnear, far, dfar) = if dl <= dr { (l, dl, r, dr) } else { (r, dr, l, dl) };
                    stack.push((far, dfar));
                    next = Some((near, dnear));
                } else if el {
                    next = Some((l, dl));
                } else if er {
                    next = Some((r, dr));
                }
            }
        }
    }

    /// Checks the tree invariants (every node box contains its children's or primitives' boxes,
    /// every primitive appears once). For tests; `Err` names the first violation.
    pub fn check(&self) -> Result<(), String> {
        let mut seen = vec![false; self.prim.len()];
        for &p in &self.prim {
            let slot = seen.get_mut(p as usize).ok_or_else(|| format!("primitive id {p} out of range"))?;
            if *slot {
                return Err(format!("primitive {p} twice"));
            }
            *slot = true;
        }
        let contains = |o: &Aabb, i: &Aabb| (0..3).all(|k| o.min[k] <= i.min[k] && o.max[k] >= i.max[k]);
        for (i, n) in self.nodes.iter().enumerate() {
            if n.is_leaf() {
                let s = n.first as usize;
                for b in &self.prim_box[s..s + n.count as usize] {
                    if !contains(&n.bb, b) {
                        return Err(format!("leaf {i} does not contain a primitive box"));
                    }
                }
            } else {
                let c = n.first as usize;
                if c <= i || c + 1 >= self.nodes.len() {
                    return Err(format!("node {i} has bad children {c}"));
                }
                if !contains(&n.bb, &self.nodes[c].bb) || !contains(&n.bb, &self.nodes[c + 1].bb) {
                    return Err(format!("node {i} does not contain its children"));
                }
            }
        }
        Ok(())
    }
}

/// Largest cluster of [`Bvh::build_hlbvh`].
pub const CLUSTER: usize = 32;

/// Morton codes of the box centroids (63 bits, quantised in the centroid bounds) and the
/// primitive ids, sorted by code then id.
fn morton_order(boxes: &[Aabb]) -> (Vec<u64>, Vec<u32>) {
    let mut cb = Aabb::EMPTY;
    for b in boxes {
        cb.grow(&[b.centroid(0), b.centroid(1), b.centroid(2)]);
    }
    let scale: [f64; 3] = std::array::from_fn(|k| {
        let e = cb.max[k] - cb.min[k];
        if e > 0.0 {
            ((1u64 << 21) - 1) as f64 / e
        } else {
            0.0
        }
    });
    let mut keyed: Vec<(u64, u32)> = boxes
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let q = |k: usize| (((b.centroid(k) - cb.min[k]) * scale[k]) as u64).min((1 << 21) - 1);
            (spread3(q(0)) | (spread3(q(1)) << 1) | (spread3(q(2)) << 2), i as u32)
        })
        .collect();
    keyed.sort_unstable();
    (keyed.iter().map(|k| k.0).collect(), keyed.iter().map(|k| k.1).collect())
}

/// Split position of the Morton range `s..e` (`e - s ≥ 2`): the first code with the highest
/// differing bit set (Karras 2012), or the middle when all codes are equal.
#[inline]
fn morton_split(codes: &[u64], s: usize, e: usize) -> usize {
    let (c0, c1) = (codes[s], codes[e - 1]);
    if c0 == c1 {
        return (s + e) / 2;
    }
    let bit = 63 - (c0 ^ c1).leading_zeros();
    let mask = !0u64 << bit;
    let key = c1 & mask;
    s + codes[s..e].partition_point(|&c| c & mask < key)
}

/// Emits the Morton subtree of the sorted range `s..e` into node `ni` (already allocated),
/// appending its descendants; boxes are left for [`Bvh::refit_nodes`].
fn emit_morton(nodes: &mut Vec<Node>, codes: &[u64], ni: usize, s: usize, e: usize, max_leaf: usize) {
    let mut stack: Vec<(usize, usize, usize)> = vec![(ni, s, e)];
    while let Some((ni, s, e)) = stack.pop() {
        if e - s <= max_leaf {
            nodes[ni] = Node { bb: Aabb::EMPTY, first: s as u32, count: (e - s) as u32 };
            continue;
        }
        let mid = morton_split(codes, s, e);
        let left = nodes.len();
        nodes[ni] = Node { bb: Aabb::EMPTY, first: left as u32, count: 0 };
        nodes.push(Node { bb: Aabb::EMPTY, first: 0, count: 0 });
        nodes.push(Node { bb: Aabb::EMPTY, first: 0, count: 0 });
        stack.push((left + 1, mid, e));
        stack.push((left, s, mid));
    }
}

/// Spreads the low 21 bits of `x` to every third bit (Morton encoding).
#[inline]
fn spread3(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// `γ₃ = 3ε / (1 − 3ε)` with `ε = 2⁻⁵³` (Pharr, Jakob, Humphreys, PBRT 3rd ed., §3.9).
const GAMMA3: f64 = 3.0 * (f64::EPSILON * 0.5) / (1.0 - 3.0 * (f64::EPSILON * 0.5));

/// A node waiting to be split: its primitive range, box and centroid box.
struct Pending {
    node: usize,
    start: usize,
    end: usize,
    bb: Aabb,
    cb: Aabb,
}

/// A primitive during the build.
#[derive(Copy, Clone)]
struct Item {
    bb: Aabb,
    c: [f64; 3],
    id: u32,
}

/// Box and centroid box of a set of primitives.
fn bounds(items: &[Item]) -> (Aabb, Aabb) {
    let mut bb = Aabb::EMPTY;
    let mut cb = Aabb::EMPTY;
    for it in items {
        bb = bb.union(&it.bb);
        cb.grow(&it.c);
    }
    (bb, cb)
}

/// (split position, (left box, left centroid box), (right box, right centroid box)).
type SplitResult = (usize, (Aabb, Aabb), (Aabb, Aabb));

/// Splits `ids` (a node's primitives, with box `bb` and centroid box `cb`) by binned SAH
/// (Wald 2007). Returns `None` for a leaf, else the split position (`ids` reordered in place)
/// and the children's boxes, which come from the bins (no extra pass).
fn split(ids: &mut [Item], bb: &Aabb, cb: &Aabb, force: bool) -> Option<SplitResult> {
    let n = ids.len();
    if n <= 1 || (n == 2 && !force) {
        return None;
    }
    let halve = |ids: &mut [Item]| {
        let mid = n / 2;
        let l = bounds(&ids[..mid]);
        let r = bounds(&ids[mid..]);
        Some((mid, l, r))
    };
    let ext = [cb.max[0] - cb.min[0], cb.max[1] - cb.min[1], cb.max[2] - cb.min[2]];
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    // (also catches a NaN extent, which valid boxes cannot produce)
    if ext[axis].is_nan() || ext[axis] <= 0.0 {
        // All centroids coincide: a leaf if small, else an arbitrary halving.
        return if n <= MAX_LEAF && !force { None } else { halve(ids) };
    }
    // Fewer bins for small nodes: the per-node sweep would dominate otherwise.
    let nb = n.min(NUM_BINS);
    let scale = nb as f64 / ext[axis];
    let lo = cb.min[axis];
    let mut cnt = [0u32; NUM_BINS];
    let mut bbs = [Aabb::EMPTY; NUM_BINS];
    let mut cbs = [Aabb::EMPTY; NUM_BINS];
    let bin_of = |it: &Item| (((it.c[axis] - lo) * scale) as usize).min(nb - 1);
    for it in ids.iter() {
        let b = bin_of(it);
        cnt[b] += 1;
        bbs[b] = bbs[b].union(&it.bb);
        cbs[b].grow(&it.c);
    }
    // Sweep: right-side areas and counts, then left to right.
    let mut right_area = [0.0f64; NUM_BINS];
    let mut right_cnt = [0u32; NUM_BINS];
    let mut acc = Aabb::EMPTY;
    let mut c = 0;
    for b in (1..nb).rev() {
        acc = acc.union(&bbs[b]);
        c += cnt[b];
        right_area[b] = acc.half_area();
        right_cnt[b] = c;
    }
    let mut best = (f64::INFINITY, 0usize);
    let mut accl = Aabb::EMPTY;
    let mut cl = 0u32;
    for b in 0..nb - 1 {
        accl = accl.union(&bbs[b]);
        cl += cnt[b];
        if cl == 0 || right_cnt[b + 1] == 0 {
            continue;
        }
        let cost = accl.half_area() * cl as f64 + right_area[b + 1] * right_cnt[b + 1] as f64;
        if cost < best.0 {
            best = (cost, b);
        }
    }
    let node_area = bb.half_area();
    // SAH with traversal cost 1, intersection cost 1: leaf cost n, split 1 + cost / area.
    if !force && n <= MAX_LEAF && (best.0.is_infinite() || node_area <= 0.0 || 1.0 + best.0 / node_area >= n as f64) {
        return None;
    }
    if best.0.is_infinite() {
        return halve(ids);
    }
    let split_bin = best.1;
    let (mut i, mut j) = (0usize, n);
    while i < j {
        if bin_of(&ids[i]) <= split_bin {
            i += 1;
        } else {
            j -= 1;
            ids.swap(i, j);
        }
    }
    if i == 0 || i == n {
        return halve(ids);
    }
    let (mut lb, mut lc, mut rb, mut rc) = (Aabb::EMPTY, Aabb::EMPTY, Aabb::EMPTY, Aabb::EMPTY);
    for b in 0..nb {
        if b <= best.1 {
            lb = lb.union(&bbs[b]);
            lc = lc.union(&cbs[b]);
        } else {
            rb = rb.union(&bbs[b]);
            rc = rc.union(&cbs[b]);
        }
    }
    Some((i, (lb, lc), (rb, rc)))
}
