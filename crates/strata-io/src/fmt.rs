//! Deterministic, exactly round-tripping float formatting for the ASCII writers, and the
//! appending forms the chunked writers use ([`push_f64`], [`push_u64`]).

use std::fmt;
use std::io::Write;

/// Formats `f64` values with Rust's shortest round-trip algorithm: plain decimal for
/// `1e-5 <= |x| < 1e16` (and zero), scientific (`1.5e-7`) otherwise. Parsing the text back with
/// any correctly rounding reader gives the same bits.
pub(crate) struct Num;

/// A formatted float.
pub(crate) struct F(pub f64);

impl fmt::Display for F {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl Num {
    pub fn new() -> Self {
        Num
    }
    #[inline]
    pub fn f(&mut self, x: f64) -> F {
        F(x)
    }
}

/// Appends `x` as [`F`] formats it.
#[inline]
pub(crate) fn push_f64(b: &mut Vec<u8>, x: f64) -> std::io::Result<()> {
    write!(b, "{}", F(x))
}

/// `"00" "01" ... "99"`: two digits per division by 100.
const PAIRS: [u8; 200] = {
    let mut t = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        t[2 * i] = b'0' + (i / 10) as u8;
        t[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    t
};

/// Appends the decimal digits of `x`, the same bytes as `{}` formatting.
#[inline]
pub(crate) fn push_u64(b: &mut Vec<u8>, mut x: u64) {
    let mut d = [0u8; 20];
    let mut i = d.len();
    while x >= 100 {
        let r = 2 * (x % 100) as usize;
        x /= 100;
        i -= 2;
        d[i..i + 2].copy_from_slice(&PAIRS[r..r + 2]);
    }
    if x >= 10 {
        let r = 2 * x as usize;
        i -= 2;
        d[i..i + 2].copy_from_slice(&PAIRS[r..r + 2]);
    } else {
        i -= 1;
        d[i] = b'0' + x as u8;
    }
    b.extend_from_slice(&d[i..]);
}

/// Appends ` x` for each `x` of `xs` (a space before each number).
#[inline]
pub(crate) fn push_spaced(b: &mut Vec<u8>, xs: impl IntoIterator<Item = u64>) {
    for x in xs {
        b.push(b' ');
        push_u64(b, x);
    }
}

/// Appends the three coordinates of `p` as [`F`] formats them, separated by spaces.
#[inline]
pub(crate) fn push_point(b: &mut Vec<u8>, p: &[f64; 3]) -> std::io::Result<()> {
    push_f64(b, p[0])?;
    b.push(b' ');
    push_f64(b, p[1])?;
    b.push(b' ');
    push_f64(b, p[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn round_trips() {
        for x in [0.0, -0.0, 1.0, 0.1, 1e-300, -3.5e20, 123456.789, f64::MIN_POSITIVE, 1e-5, 9.999e15] {
            let s = F(x).to_string();
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }

    #[test]
    fn integers_as_display_writes_them() {
        let edges = (0..20).flat_map(|k| [10u64.pow(k) - 1, 10u64.pow(k), 10u64.pow(k) + 1]);
        for x in [0, 1, 9, 10, 99, 100, 4096, 1 << 31, u32::MAX as u64, u64::MAX].into_iter().chain(edges) {
            let mut b = Vec::new();
            push_u64(&mut b, x);
            assert_eq!(b, x.to_string().as_bytes());
        }
    }
}
