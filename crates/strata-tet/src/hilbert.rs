//! Insertion order: Hilbert-curve sorting inside the rounds of a biased randomized insertion
//! order (BRIO).
//!
//! N. Amenta, S. Choi, G. Rote, "Incremental constructions con BRIO", SoCG 2003,
//! doi:10.1145/777792.777824: shuffle, then insert in rounds of geometrically growing size; inside
//! each round, sort along a space-filling curve (Y. Liu, J. Snoeyink, "A comparison of five
//! implementations of 3D Delaunay tessellation", 2005) so that point location walks are short.
//! The Hilbert key is computed with J. Skilling's transpose algorithm ("Programming the Hilbert
//! curve", AIP Conf. Proc. 707, 2004, doi:10.1063/1.1751381).

/// Bits per axis of the Hilbert grid.
const BITS: u32 = 21;

/// A small deterministic generator (SplitMix64; G. Steele, D. Lea, C. Flood, OOPSLA 2014).
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (n > 0).
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 11) as u128 * n as u128) >> 53) as usize
    }
    /// Uniform in `[0, 1)`.
    #[inline]
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The 63-bit Hilbert index of the integer point `x` (each coordinate < 2^21).
pub fn hilbert_index(x: [u32; 3]) -> u64 {
    hilbert_index_bits(x, BITS)
}

/// The Hilbert index of `x` on a grid of `2^bits` cells per axis (`1 <= bits <= 21`).
pub fn hilbert_index_bits(mut x: [u32; 3], bits: u32) -> u64 {
    // Skilling: axes to transpose.
    // Branch-free (masks instead of Skilling's tests of the bits, which are coin flips for
    // random points): the same transform.
    let m = 1u32 << (bits - 1);
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            // all ones when bit q of x[i] is set: invert the low bits of x[0]; else exchange
            // the low bits of x[0] and x[i] (nothing for i = 0)
            let set = 0u32.wrapping_sub((x[i] & q != 0) as u32);
            let t = (x[0] ^ x[i]) & p & !set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
        q >>= 1;
    }
    for i in 1..3 {
        x[i] ^= x[i - 1];
    }
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub((x[2] & q != 0) as u32);
        q >>= 1;
    }
    for xi in x.iter_mut() {
        *xi ^= t;
    }
    // Interleave the transposed bits, most significant first.
    let mut h = 0u64;
    for b in (0..bits).rev() {
        for xi in x.iter() {
            h = (h << 1) | ((xi >> b) & 1) as u64;
        }
    }
    h
}

/// Sorts `idx` (indices into `points`) along the Hilbert curve of the bounding box of the
/// referenced points. Ties break by index, so the order is deterministic.
pub fn hilbert_sort(points: &[[f64; 3]], idx: &mut [u32]) {
    if idx.len() < 2 {
        return;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in idx.iter() {
        let p = points[i as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    // about 8 grid cells per point on average, at least 4 bits: finer grids only cost time
    let bits = ((64 - (idx.len() as u64).leading_zeros()) / 3 + 2).clamp(4, BITS);
    let scale = if ext > 0.0 { ((1u64 << bits) - 1) as f64 / ext } else { 0.0 };
    let mut keyed: Vec<(u64, u32)> = idx
        .iter()
        .map(|&i| {
            let p = points[i as usize];
            let q = [((p[0] - lo[0]) * scale) as u32, ((p[1] - lo[1]) * scale) as u32, ((p[2] - lo[2]) * scale) as u32];
            (hilbert_index_bits(q, bits), i)
        })
        .collect();
    keyed.sort_unstable();
    for (d, (_, i)) in idx.iter_mut().zip(keyed) {
        *d = i;
    }
}

/// A BRIO order of `0..n`: a seeded shuffle, then rounds `[0, n/8^k)`… with each round's new
/// points Hilbert-sorted (the multiscale scheme; a round ratio of 1/8 as in CGAL's
/// `Multiscale_sort`).
///
/// The result is exactly that of [`hilbert_sort`] on each round ([`brio_order_reference`]),
/// computed faster: the keys are computed in one pass over the points in index order (the
/// rounds hold random subsets, so gathering a round's points missed the cache on every point),
/// each point with its round's grid, and large rounds are sorted by a stable radix sort on the
/// key (the points of a round are listed in index order, so ties stay in index order, the
/// tie-break of [`hilbert_sort`]).
pub fn brio_order(points: &[[f64; 3]], seed: u64) -> Vec<u32> {
    let n = points.len();
    let mut idx = shuffled(n, seed);
    let rounds = brio_rounds(n);
    if rounds.len() > u8::MAX as usize {
        // not reachable for n < 2^32 (about log8(n) rounds), kept for totality
        return brio_order_reference(points, seed);
    }
    let mut round_of = vec![0u8; n];
    for (r, &(s, e)) in rounds.iter().enumerate() {
        for &i in &idx[s..e] {
            round_of[i as usize] = r as u8;
        }
    }
    let nr = rounds.len();
    let mut lo = vec![[f64::INFINITY; 3]; nr];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; nr];
    for (p, &r) in points.iter().zip(&round_of) {
        let (l, h) = (&mut lo[r as usize], &mut hi[r as usize]);
        for k in 0..3 {
            l[k] = l[k].min(p[k]);
            h[k] = h[k].max(p[k]);
        }
    }
    // the grid of each round, as in hilbert_sort
    let grid: Vec<(u32, f64)> = rounds
        .iter()
        .enumerate()
        .map(|(r, &(s, e))| {
            let len = e - s;
            let ext = (0..3).map(|k| hi[r][k] - lo[r][k]).fold(0.0f64, f64::max);
            let bits = ((64 - (len as u64).leading_zeros()) / 3 + 2).clamp(4, BITS);
            let scale = if ext > 0.0 { ((1u64 << bits) - 1) as f64 / ext } else { 0.0 };
            (bits, scale)
        })
        .collect();
    let mut keyed: Vec<Vec<(u64, u32)>> = rounds.iter().map(|&(s, e)| Vec::with_capacity(e - s)).collect();
    for (i, (p, &r)) in points.iter().zip(&round_of).enumerate() {
        let r = r as usize;
        let (bits, scale) = grid[r];
        let l = &lo[r];
        let q = [((p[0] - l[0]) * scale) as u32, ((p[1] - l[1]) * scale) as u32, ((p[2] - l[2]) * scale) as u32];
        keyed[r].push((hilbert_index_bits(q, bits), i as u32));
    }
    let mut tmp = Vec::new();
    for (r, &(s, e)) in rounds.iter().enumerate() {
        if e - s < 2 {
            continue; // hilbert_sort leaves a single point alone
        }
        let k = &mut keyed[r];
        if k.len() > 4096 {
            radix_sort_by_key(k, &mut tmp, 3 * grid[r].0);
        } else {
            k.sort_unstable();
        }
        for (d, &(_, i)) in idx[s..e].iter_mut().zip(k.iter()) {
            *d = i;
        }
    }
    idx
}

/// The BRIO order by the definition: [`hilbert_sort`] on each round of the shuffle.
pub fn brio_order_reference(points: &[[f64; 3]], seed: u64) -> Vec<u32> {
    let mut idx = shuffled(points.len(), seed);
    for (s, e) in brio_rounds(points.len()) {
        hilbert_sort(points, &mut idx[s..e]);
    }
    idx
}

/// `0..n` shuffled by Fisher–Yates with a seeded [`SplitMix`].
fn shuffled(n: usize, seed: u64) -> Vec<u32> {
    let mut idx: Vec<u32> = (0..n as u32).collect();
    let mut rng = SplitMix(seed);
    for i in (1..n).rev() {
        let j = rng.below(i + 1);
        idx.swap(i, j);
    }
    idx
}

/// The BRIO rounds `(start, end)` of `0..n`, last round first.
fn brio_rounds(n: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut end = n;
    while end > 0 {
        let start = if end > 2048 { end / 8 } else { 0 };
        out.push((start, end));
        end = start;
    }
    out
}

/// Stable LSD radix sort of `v` by the low `key_bits` bits of the key (higher bits zero).
fn radix_sort_by_key(v: &mut Vec<(u64, u32)>, tmp: &mut Vec<(u64, u32)>, key_bits: u32) {
    tmp.clear();
    tmp.resize(v.len(), (0, 0));
    let mut shift = 0;
    while shift < key_bits {
        let mut count = [0usize; 257];
        for &(k, _) in v.iter() {
            count[((k >> shift) & 0xff) as usize + 1] += 1;
        }
        for d in 0..256 {
            count[d + 1] += count[d];
        }
        for &x in v.iter() {
            let d = ((x.0 >> shift) & 0xff) as usize;
            tmp[count[d]] = x;
            count[d] += 1;
        }
        std::mem::swap(v, tmp);
        shift += 8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Skilling's transform with its branches, as published (the reference of the
    /// branch-free [`hilbert_index_bits`]).
    fn hilbert_index_branchy(mut x: [u32; 3], bits: u32) -> u64 {
        let m = 1u32 << (bits - 1);
        let mut q = m;
        while q > 1 {
            let p = q - 1;
            for i in 0..3 {
                if x[i] & q != 0 {
                    x[0] ^= p;
                } else {
                    let t = (x[0] ^ x[i]) & p;
                    x[0] ^= t;
                    x[i] ^= t;
                }
            }
            q >>= 1;
        }
        for i in 1..3 {
            x[i] ^= x[i - 1];
        }
        let mut t = 0;
        let mut q = m;
        while q > 1 {
            if x[2] & q != 0 {
                t ^= q - 1;
            }
            q >>= 1;
        }
        for xi in x.iter_mut() {
            *xi ^= t;
        }
        let mut h = 0u64;
        for b in (0..bits).rev() {
            for xi in x.iter() {
                h = (h << 1) | ((xi >> b) & 1) as u64;
            }
        }
        h
    }

    #[test]
    fn branch_free_hilbert_is_skillings() {
        let mut rng = SplitMix(23);
        for bits in 1..=BITS {
            for _ in 0..5000 {
                let x = [0; 3].map(|_| (rng.next_u64() as u32) & ((1u32 << bits) - 1));
                assert_eq!(hilbert_index_bits(x, bits), hilbert_index_branchy(x, bits), "{x:?} {bits}");
            }
        }
    }

    #[test]
    fn hilbert_is_a_bijection_on_a_small_grid() {
        // On a 4x4x4 sub-grid at the top bits the keys must be distinct.
        let mut keys = Vec::new();
        for x in 0..4u32 {
            for y in 0..4u32 {
                for z in 0..4u32 {
                    let s = BITS - 2;
                    keys.push(hilbert_index([x << s, y << s, z << s]));
                }
            }
        }
        let n = keys.len();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), n);
    }

    #[test]
    fn hilbert_neighbours_are_adjacent_cells() {
        // Consecutive keys on a 8^3 grid are unit steps apart (curve continuity).
        let s = BITS - 3;
        let mut cells = Vec::new();
        for x in 0..8u32 {
            for y in 0..8u32 {
                for z in 0..8u32 {
                    cells.push((hilbert_index([x << s, y << s, z << s]), [x as i32, y as i32, z as i32]));
                }
            }
        }
        cells.sort_unstable();
        for w in cells.windows(2) {
            let d: i32 = (0..3).map(|k| (w[0].1[k] - w[1].1[k]).abs()).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
        }
    }

    #[test]
    fn brio_is_a_permutation() {
        let mut rng = SplitMix(7);
        let pts: Vec<[f64; 3]> = (0..5000).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        let mut o = brio_order(&pts, 1);
        o.sort_unstable();
        assert!(o.iter().enumerate().all(|(i, &v)| i as u32 == v));
    }
    #[test]
    fn fast_brio_equals_the_reference() {
        let mut rng = SplitMix(17);
        for &n in &[0usize, 1, 2, 5, 2047, 2049, 3000, 20_000, 150_000] {
            let mut pts: Vec<[f64; 3]> = (0..n).map(|_| [rng.unit(), rng.unit() * 3.0, rng.unit()]).collect();
            // duplicated coordinates and a degenerate axis: many equal keys
            for (k, p) in pts.iter_mut().enumerate() {
                if k % 3 == 0 {
                    *p = [(k % 7) as f64, 1.0, (k % 5) as f64];
                }
            }
            assert_eq!(brio_order(&pts, n as u64), brio_order_reference(&pts, n as u64), "n = {n}");
        }
        let flat: Vec<[f64; 3]> = (0..10_000).map(|k| [0.5, 0.5, (k % 100) as f64]).collect();
        assert_eq!(brio_order(&flat, 3), brio_order_reference(&flat, 3));
    }
}
