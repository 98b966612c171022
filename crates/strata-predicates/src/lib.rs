//! Exact geometric predicates for strata.
//!
//! Every combinatorial decision in strata (orientation, in-circle, in-sphere) goes through this
//! crate. The arithmetic is Shewchuk's adaptive exact arithmetic from the `robust` crate
//! (J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
//! Predicates", Discrete & Computational Geometry 18, 1997, doi:10.1007/PL00009321); the only
//! output is a [`Sign`].
//!
//! # Sign conventions (pinned by tests)
//! - [`orient2d`]`(a, b, c)` is `Positive` when `a, b, c` turn counter-clockwise.
//! - [`orient3d`]`(a, b, c, d)` is `Positive` when `d` lies on the side that the
//!   counter-clockwise normal `(b - a) × (c - a)` of `a, b, c` points to; equivalently the
//!   tetrahedron `a, b, c, d` has positive volume `((b-a)×(c-a))·(d-a) / 6`.
//! - [`incircle`]`(a, b, c, d)` is `Positive` when `d` lies strictly inside the circle through the
//!   counter-clockwise triangle `a, b, c`.
//! - [`insphere`]`(a, b, c, d, e)` is `Positive` when `e` lies strictly inside the sphere through
//!   the positively oriented tetrahedron `a, b, c, d`.
//!
//! # Symbolic perturbation
//! [`orient3d_sos`] and [`insphere_sos`] never return `Zero` for distinct points (and, for
//! `insphere_sos`, a non-degenerate tetrahedron): ties are broken by a symbolic perturbation keyed
//! by the caller's vertex indices (H. Edelsbrunner, E. P. Mücke, "Simulation of Simplicity",
//! ACM TOG 9(1), 1990, doi:10.1145/77635.77639, for orientation; a lifted-coordinate perturbation
//! as in O. Devillers, M. Teillaud, "Perturbations for Delaunay and weighted Delaunay 3D
//! triangulations", CGTA 44(3), 2011, doi:10.1016/j.comgeo.2010.06.003, for the in-sphere test).
//! The same index must always denote the same point, so that the perturbation is one global,
//! consistent one.
#![deny(rustdoc::broken_intra_doc_links)]
// The symbolic-perturbation predicates take the points and their indices side by side.
#![allow(clippy::too_many_arguments)]

use robust::{Coord, Coord3D};

/// The sign of an exact predicate.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
#[repr(i8)]
pub enum Sign {
    /// Strictly negative.
    Negative = -1,
    /// Exactly zero (degenerate configuration).
    Zero = 0,
    /// Strictly positive.
    Positive = 1,
}

impl Sign {
    /// The sign of a floating-point value (NaN counts as `Zero`).
    #[inline]
    pub fn of(v: f64) -> Sign {
        if v > 0.0 {
            Sign::Positive
        } else if v < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
    /// The opposite sign.
    #[inline]
    #[must_use]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
    /// `-1`, `0` or `1`.
    #[inline]
    pub fn as_i8(self) -> i8 {
        self as i8
    }
    /// Product of two signs.
    #[inline]
    #[must_use]
    pub fn times(self, other: Sign) -> Sign {
        match self.as_i8() * other.as_i8() {
            1 => Sign::Positive,
            -1 => Sign::Negative,
            _ => Sign::Zero,
        }
    }
    /// True for `Positive`.
    #[inline]
    pub fn is_positive(self) -> bool {
        self == Sign::Positive
    }
    /// True for `Negative`.
    #[inline]
    pub fn is_negative(self) -> bool {
        self == Sign::Negative
    }
    /// True for `Zero`.
    #[inline]
    pub fn is_zero(self) -> bool {
        self == Sign::Zero
    }
}

#[inline]
fn c2(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}
#[inline]
fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Exact 2D orientation: `Positive` when `a, b, c` turn counter-clockwise.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
}

/// Exact 3D orientation: `Positive` when the tetrahedron `a, b, c, d` has positive volume, i.e.
/// `d` lies on the side the normal `(b - a) × (c - a)` points to.
#[inline]
pub fn orient3d(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    // Shewchuk's orient3d is positive when d lies *below* (against the CCW normal): negate.
    Sign::of(-robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// Relative error bound of the semi-static filter of [`orient3d_all_positive`]: the determinant
/// of the differences to `d`, evaluated in double precision as Shewchuk's `orient3d` does, is
/// within `(7 + 56ε)ε · permanent` of the exact one (Shewchuk 1997, §4.3, bound A), and the
/// permanent is at most `6 · mx · my · mz` with `mx, my, mz` the largest absolute coordinate
/// differences per axis. `48ε` (ε = 2⁻⁵³) covers `42ε` with room for the rounding of the
/// bound itself.
const O3D_SEMI_STATIC: f64 = 48.0 * f64::EPSILON * 0.5;
/// Smallest / largest per-axis difference for which the filter's bound holds (no underflow or
/// overflow in the products; the limits of geogram's generated orient_3d filter).
const O3D_FILTER_MIN: f64 = 1.632_880_184_967_483e-98;
const O3D_FILTER_MAX: f64 = 5.599_361_855_444_509e101;

/// Relative error bound of stage A of Shewchuk's `orient3d` (J. R. Shewchuk, "Adaptive
/// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", DCG 18, 1997).
const O3D_BOUND_A: f64 = (7.0 + 56.0 * (f64::EPSILON * 0.5)) * (f64::EPSILON * 0.5);

/// [`orient3d`] with its floating-point stage inlined: the determinant in double precision
/// decides the sign when it clears Shewchuk's bound A times the permanent; otherwise the
/// adaptive exact [`orient3d`] runs. Always the same sign as [`orient3d`] (non-finite input
/// fails both tests and goes to the fallback). For hot loops that call it millions of times.
#[inline(always)]
pub fn orient3d_filtered(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    let adx = a[0] - d[0];
    let bdx = b[0] - d[0];
    let cdx = c[0] - d[0];
    let ady = a[1] - d[1];
    let bdy = b[1] - d[1];
    let cdy = c[1] - d[1];
    let adz = a[2] - d[2];
    let bdz = b[2] - d[2];
    let cdz = c[2] - d[2];
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let perm = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let bound = O3D_BOUND_A * perm;
    // Shewchuk's sign is positive when d is below the plane: negate for ours.
    if det > bound {
        Sign::Negative
    } else if -det > bound {
        Sign::Positive
    } else {
        orient3d(a, b, c, d)
    }
}

/// Shewchuk's stage-A `orient3d` determinant of the differences `ad = a − d`, `bd = b − d`,
/// `cd = c − d` (positive when `d` is on the negative side of `a, b, c` in strata's
/// convention). The one expression behind the bound-taking filters below, so that their
/// bounds (which assume exactly this evaluation order) hold for all of them.
#[inline(always)]
pub fn orient3d_det_of_differences(ad: [f64; 3], bd: [f64; 3], cd: [f64; 3]) -> f64 {
    let ([adx, ady, adz], [bdx, bdy, bdz], [cdx, cdy, cdz]) = (ad, bd, cd);
    adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy) + cdz * (adx * bdy - bdx * ady)
}

/// [`orient3d`] behind a caller's static bound: the sign of
/// [`orient3d_det_of_differences`] when it clears `bound` (an error bound of that evaluation
/// valid for the four points, e.g. from a bounding box of the whole point set), otherwise
/// [`orient3d_filtered`]. Always the same sign as [`orient3d`]; an infinite or NaN `bound`
/// always falls back.
#[inline(always)]
pub fn orient3d_with_static_bound(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], bound: f64) -> Sign {
    let det = orient3d_det_of_differences(
        [a[0] - d[0], a[1] - d[1], a[2] - d[2]],
        [b[0] - d[0], b[1] - d[1], b[2] - d[2]],
        [c[0] - d[0], c[1] - d[1], c[2] - d[2]],
    );
    // Shewchuk's sign is positive when d is below the plane: negate for ours.
    if det > bound {
        Sign::Negative
    } else if -det > bound {
        Sign::Positive
    } else {
        orient3d_filtered(a, b, c, d)
    }
}

/// Whether [`orient3d`]`(p[t[0]], p[t[1]], p[t[2]], p[t[3]])` is `Positive` for every `t` in
/// `tets` (e.g. the sub-tetrahedra of a cell with corners `p`); exact. One semi-static
/// bound serves every determinant: any coordinate difference between points of `p` is at
/// most the extent of their bounding box on that axis, so the bound of [`orient3d_filtered`]
/// computed from the three extents holds for each tetrahedron; a determinant within it goes
/// to the exact [`orient3d`]. Indices must be in range (panics otherwise, like slicing).
#[inline]
pub fn orient3d_all_positive(p: &[[f64; 3]], tets: &[[usize; 4]]) -> bool {
    if p.is_empty() {
        return tets.is_empty();
    }
    let eps = orient3d_semi_static_bound(p);
    tets.iter().all(|t| {
        let (a, b, c, d) = (&p[t[0]], &p[t[1]], &p[t[2]], &p[t[3]]);
        let (adx, ady, adz) = (a[0] - d[0], a[1] - d[1], a[2] - d[2]);
        let (bdx, bdy, bdz) = (b[0] - d[0], b[1] - d[1], b[2] - d[2]);
        let (cdx, cdy, cdz) = (c[0] - d[0], c[1] - d[1], c[2] - d[2]);
        orient3d_positive_with_bound([adx, ady, adz], [bdx, bdy, bdz], [cdx, cdy, cdz], eps, a, b, c, d)
    })
}

/// The semi-static bound of [`orient3d_all_positive`] for the points `p`: for any four of
/// them, Shewchuk's determinant of the differences to the fourth (as
/// [`orient3d_positive_with_bound`] evaluates it) is within this bound of the exact one. NaN
/// (every determinant then goes to the exact predicate) when `p` is empty, an extent is NaN or
/// outside the range where the bound holds.
#[inline]
pub fn orient3d_semi_static_bound(p: &[[f64; 3]]) -> f64 {
    let Some(first) = p.first() else { return f64::NAN };
    let (mut lo, mut hi) = (*first, *first);
    for q in p {
        for k in 0..3 {
            if q[k] < lo[k] {
                lo[k] = q[k];
            }
            if q[k] > hi[k] {
                hi[k] = q[k];
            }
        }
    }
    let (ex, ey, ez) = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let e_lo = if ex < ey { ex } else { ey };
    let e_lo = if e_lo < ez { e_lo } else { ez };
    let e_hi = if ex > ey { ex } else { ey };
    let e_hi = if e_hi > ez { e_hi } else { ez };
    // NaN extents fail the range test: every determinant then goes to the exact predicate
    if e_lo >= O3D_FILTER_MIN && e_hi <= O3D_FILTER_MAX {
        O3D_SEMI_STATIC * (ex * ey * ez)
    } else {
        f64::NAN
    }
}

/// Whether [`orient3d`]`(a, b, c, d)` is `Positive`, exactly, given the differences
/// `ad = a − d`, `bd = b − d`, `cd = c − d` (each computed as `x[k] − d[k]`) and a bound
/// `eps` from [`orient3d_semi_static_bound`] of a point set containing the four points (NaN:
/// always the exact predicate). For callers that share the differences between several
/// tetrahedra of one cell.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn orient3d_positive_with_bound(
    ad: [f64; 3],
    bd: [f64; 3],
    cd: [f64; 3],
    eps: f64,
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
) -> bool {
    // Shewchuk's expression (negative when d is on the positive side of a, b, c)
    let det = orient3d_det_of_differences(ad, bd, cd);
    if det < -eps {
        true
    } else if det > eps {
        false
    } else {
        orient3d(a, b, c, d) == Sign::Positive
    }
}

/// Exact in-circle test: `Positive` when `d` is strictly inside the circle through the
/// counter-clockwise triangle `a, b, c` (sign reversed for a clockwise triangle).
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Sign {
    Sign::of(robust::incircle(c2(a), c2(b), c2(c), c2(d)))
}

/// Exact in-sphere test: `Positive` when `e` is strictly inside the sphere through the positively
/// oriented (see [`orient3d`]) tetrahedron `a, b, c, d`; sign reversed for a negative one.
#[inline]
pub fn insphere(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> Sign {
    // Shewchuk's insphere is positive inside for *his* positive orientation, which is our
    // negative one: negate.
    Sign::of(-robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e)))
}

/// Sorts `idx` ascending (insertion sort, with the permutation applied to `perm`) and returns
/// the parity of the permutation as a `Sign` (`Positive` for even).
fn sort_with_parity<const N: usize>(idx: &mut [u32; N], perm: &mut [usize; N]) -> Sign {
    let mut parity = Sign::Positive;
    for i in 1..N {
        let mut j = i;
        while j > 0 && idx[j - 1] > idx[j] {
            idx.swap(j - 1, j);
            perm.swap(j - 1, j);
            parity = parity.flip();
            j -= 1;
        }
    }
    parity
}

/// `orient3d` with Simulation of Simplicity: never `Zero` when the four indices are distinct.
///
/// The points are perturbed as `p_i + (ε^(2^(3r-1)), ε^(2^(3r-2)), ε^(2^(3r-3)))` where `r` is
/// the rank of index `i` (Edelsbrunner & Mücke 1990, §4): the lowest index moves most. When the
/// exact determinant vanishes, the sign of the first non-vanishing coefficient of the expansion
/// in ε decides. Two equal indices return the exact sign (which is `Zero` for equal points).
pub fn orient3d_sos(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    ia: u32,
    ib: u32,
    ic: u32,
    id: u32,
) -> Sign {
    let s = orient3d(a, b, c, d);
    if s != Sign::Zero {
        return s;
    }
    let mut idx = [ia, ib, ic, id];
    if idx[0] == idx[1]
        || idx[0] == idx[2]
        || idx[0] == idx[3]
        || idx[1] == idx[2]
        || idx[1] == idx[3]
        || idx[2] == idx[3]
    {
        return Sign::Zero;
    }
    let pts = [a, b, c, d];
    let mut perm = [0usize, 1, 2, 3];
    let parity = sort_with_parity(&mut idx, &mut perm);
    let rows = [pts[perm[0]], pts[perm[1]], pts[perm[2]], pts[perm[3]]];
    // Our orient3d = -det4 of rows [x y z 1]; the perturbed det4 sign is found below.
    let det4 = det4_sos_sign(&rows);
    parity.times(det4).flip()
}

/// The sign of the perturbed 4×4 determinant `det [x y z 1]` of rows sorted by index, when the
/// unperturbed one vanishes.
///
/// The perturbation of row r (0-based), coordinate column c (0-based, 0..3) is
/// `ε^(2^(3(r+1) - (c+1)))`. A term of the expansion picks a set of (row, column) pairs with
/// distinct rows and columns among the coordinate columns; its ε-exponent is the sum of the
/// pairs' exponents (all distinct powers of two, so the order is total), and its coefficient is
/// the signed complementary minor. Terms are visited in increasing exponent.
fn det4_sos_sign(rows: &[&[f64; 3]; 4]) -> Sign {
    // exponent bit of (row r, col c): bit index 3r + (2 - c)
    // Enumerate subsets of the 12 bits in increasing value; keep those that form a partial
    // matching (one bit per row at most, one per column at most).
    for mask in 1u32..(1 << 12) {
        let mut row_col = [usize::MAX; 4];
        let mut used_cols = [false; 3];
        let mut ok = true;
        for bit in 0..12 {
            if mask & (1 << bit) != 0 {
                let r = bit / 3;
                let c = 2 - (bit % 3);
                if row_col[r] != usize::MAX || used_cols[c] {
                    ok = false;
                    break;
                }
                row_col[r] = c;
                used_cols[c] = true;
            }
        }
        if !ok {
            continue;
        }
        let s = term_sign(rows, &row_col);
        if s != Sign::Zero {
            return s;
        }
    }
    // Unreachable for a full matching of three pairs: the complementary minor is det[1] = 1.
    Sign::Zero
}

/// The sign of the coefficient of one perturbation term: `sign(σ) · det(minor)`, where the
/// permutation σ maps each row to its chosen column (the picked pairs, then the minor's rows in
/// order to the remaining columns in order) and the minor is the matrix with the picked rows and
/// columns removed (columns 0..3 are x, y, z; column 3 is the constant 1).
fn term_sign(rows: &[&[f64; 3]; 4], row_col: &[usize; 4]) -> Sign {
    let free_rows: Vec<usize> = (0..4).filter(|&r| row_col[r] == usize::MAX).collect();
    let mut col_used = [false; 4];
    for &c in row_col.iter().filter(|&&c| c != usize::MAX) {
        col_used[c] = true;
    }
    let free_cols: Vec<usize> = (0..4).filter(|&c| !col_used[c]).collect();
    // Permutation: row r -> column; free rows map to free columns in order.
    let mut sigma = [0usize; 4];
    let mut k = 0;
    for r in 0..4 {
        if row_col[r] != usize::MAX {
            sigma[r] = row_col[r];
        } else {
            sigma[r] = free_cols[k];
            k += 1;
        }
    }
    let perm_sign = permutation_sign(&sigma);
    let entry = |r: usize, c: usize| if c == 3 { 1.0 } else { rows[r][c] };
    let minor = match free_rows.len() {
        3 => {
            // columns: two coordinates and the constant 1 (always last among free columns)
            let (c0, c1) = (free_cols[0], free_cols[1]);
            debug_assert_eq!(free_cols[2], 3);
            let p = |r: usize| [entry(r, c0), entry(r, c1)];
            orient2d(p(free_rows[0]), p(free_rows[1]), p(free_rows[2]))
        }
        2 => {
            // det [[u0, 1], [u1, 1]] = u0 - u1, exact as a comparison
            let c0 = free_cols[0];
            let (u0, u1) = (entry(free_rows[0], c0), entry(free_rows[1], c0));
            compare(u0, u1)
        }
        1 => Sign::Positive,
        _ => Sign::Zero,
    };
    perm_sign.times(minor)
}

/// Exact sign of `u0 - u1`.
#[inline]
fn compare(u0: f64, u1: f64) -> Sign {
    if u0 > u1 {
        Sign::Positive
    } else if u0 < u1 {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

fn permutation_sign(sigma: &[usize; 4]) -> Sign {
    let mut inv = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            if sigma[i] > sigma[j] {
                inv += 1;
            }
        }
    }
    if inv % 2 == 0 {
        Sign::Positive
    } else {
        Sign::Negative
    }
}

/// `insphere` with symbolic perturbation: never `Zero` when the indices are distinct and
/// `a, b, c, d` is not flat.
///
/// The lifted coordinate `|p_i|²` of every point is perturbed by `ε^(N - i)` (a larger index
/// moves more; Devillers & Teillaud 2011). When the exact test vanishes, the points are visited by
/// decreasing index and the first one whose complementary orientation is non-zero decides.
pub fn insphere_sos(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
    ia: u32,
    ib: u32,
    ic: u32,
    id: u32,
    ie: u32,
) -> Sign {
    let s = insphere(a, b, c, d, e);
    if s != Sign::Zero {
        return s;
    }
    let pts = [a, b, c, d, e];
    let mut idx = [ia, ib, ic, id, ie];
    let mut perm = [0usize, 1, 2, 3, 4];
    let parity = sort_with_parity(&mut idx, &mut perm);
    for w in idx.windows(2) {
        if w[0] == w[1] {
            return Sign::Zero;
        }
    }
    let rows = [pts[perm[0]], pts[perm[1]], pts[perm[2]], pts[perm[3]], pts[perm[4]]];
    // det5 of rows [x y z |p|² 1] in sorted order; our insphere = -sign(det5) (pinned by the
    // test `insphere_matches_det5_convention`). Perturbing the lift of row r adds
    // δ_r · (-1)^(r + 3) · det4(other rows, [x y z 1]) with det4 = -orient3d(other rows).
    for r in (0..5).rev() {
        let others: Vec<&[f64; 3]> = (0..5).filter(|&k| k != r).map(|k| rows[k]).collect();
        let o = orient3d(others[0], others[1], others[2], others[3]);
        if o != Sign::Zero {
            let det4 = o.flip();
            let cof = if (r + 3) % 2 == 0 { det4 } else { det4.flip() };
            return parity.times(cof).flip();
        }
    }
    Sign::Zero
}

#[cfg(test)]
mod tests;
