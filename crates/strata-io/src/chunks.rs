//! Output formatted in parallel and written in order.
//!
//! A section of `n` rows is cut into chunks of [`CHUNK_ROWS`] rows. Each chunk is formatted into
//! its own byte buffer on the rayon pool, and the buffers are written to one writer in row
//! order. The chunk boundaries depend only on `n`, and a row's bytes only on its index, so the
//! output is the same at any thread count.

use std::io::{self, Write};

use rayon::prelude::*;

/// Rows per chunk: large enough that a chunk costs far more than its scheduling, small enough
/// to share a section of a few thousand rows between threads.
pub(crate) const CHUNK_ROWS: usize = 4096;

/// Chunks formatted before any is written: the buffers held at once cover at most
/// `BATCH_CHUNKS * CHUNK_ROWS` rows (about 20 MB of text at 80 bytes a row).
const BATCH_CHUNKS: usize = 64;

/// Writes rows `0..n`, row `i` formatted by `row(buf, i)` (appending to `buf`, line end
/// included).
pub(crate) fn write_rows<W, F>(w: &mut W, n: usize, row: F) -> io::Result<()>
where
    W: Write + ?Sized,
    F: Fn(&mut Vec<u8>, usize) -> io::Result<()> + Sync,
{
    let batch = CHUNK_ROWS * BATCH_CHUNKS;
    // reused from batch to batch: fresh buffers of this size would be fresh pages to fault in
    let mut bufs: Vec<Vec<u8>> = Vec::new();
    for start in (0..n).step_by(batch) {
        let end = (start + batch).min(n);
        let chunks = (end - start).div_ceil(CHUNK_ROWS);
        if bufs.len() < chunks {
            bufs.resize_with(chunks, Vec::new);
        }
        bufs[..chunks].par_iter_mut().enumerate().try_for_each(|(c, b)| {
            let s = start + c * CHUNK_ROWS;
            b.clear();
            for i in s..(s + CHUNK_ROWS).min(end) {
                row(b, i)?;
            }
            Ok::<(), io::Error>(())
        })?;
        for b in &bufs[..chunks] {
            w.write_all(b)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbers(n: usize, threads: usize) -> Vec<u8> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut out = Vec::new();
        pool.install(|| write_rows(&mut out, n, |b, i| writeln!(b, "{i}"))).unwrap();
        out
    }

    #[test]
    fn rows_come_out_in_order_at_any_thread_count() {
        for n in [0, 1, CHUNK_ROWS - 1, CHUNK_ROWS, CHUNK_ROWS * BATCH_CHUNKS + 3] {
            let want: String = (0..n).map(|i| format!("{i}\n")).collect();
            assert_eq!(numbers(n, 1), want.as_bytes(), "n = {n}");
            assert_eq!(numbers(n, 2), want.as_bytes(), "n = {n}");
        }
    }

    #[test]
    fn an_error_in_a_row_is_returned() {
        let mut out = Vec::new();
        let r = write_rows(&mut out, 10_000, |_, i| if i == 5000 { Err(io::Error::other("bad row")) } else { Ok(()) });
        assert_eq!(r.unwrap_err().to_string(), "bad row");
    }
}
