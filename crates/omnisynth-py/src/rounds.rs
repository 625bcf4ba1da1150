//! Batches that Ctrl-C stops: rows are processed in rounds of about
//! [`ROUND`] with the GIL released, and between rounds the GIL is taken back
//! and Python's signal handlers run (`Python::check_signals`), so a
//! `KeyboardInterrupt` (or any exception a handler raises) ends the batch
//! within a round and a block of rows of SIGINT.
//!
//! Within a round every thread (or the calling thread alone, for small
//! batches) takes blocks of consecutive rows from one shared cursor until the
//! round's deadline, sizing its blocks to about [`BLOCK_TIME`] from the last
//! one's duration; a block once taken is finished. The rows done in a round
//! are therefore a prefix of the rows left, whatever the mix of cheap and
//! expensive rows, and the round ends at most one block after its deadline.

use pyo3::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How long a round runs before the signal handlers are run.
pub const ROUND: Duration = Duration::from_millis(20);

/// The duration a thread aims its blocks at.
pub const BLOCK_TIME: Duration = Duration::from_micros(500);

/// The largest block, in rows.
const MAX_BLOCK: usize = 1 << 16;

/// What a round needs: the rows, whether to use every thread, and the size
/// of the first block.
pub struct Rows {
    /// The number of rows.
    pub n: usize,
    /// Use every rayon thread (otherwise only the calling thread).
    pub parallel: bool,
    /// Rows in each thread's first block (later blocks are sized by time):
    /// small for rows that may each take milliseconds.
    pub first_block: usize,
}

/// One thread's share of a round: blocks of rows `cursor..`, until `deadline`,
/// `stop`, or the end; each block's result with its first row. Its blocks
/// start at `hint` rows, and the size it ends with is left in `hint` for the
/// next round.
fn take_blocks<B>(
    n: usize,
    cursor: &AtomicUsize,
    deadline: Instant,
    stop: &AtomicBool,
    hint: &AtomicUsize,
    block: &(dyn Fn(Range<usize>, &AtomicBool) -> B + Sync),
) -> Vec<(usize, B)> {
    let mut done = Vec::new();
    let mut size = hint.load(Ordering::Relaxed).max(1);
    // At least one block per thread and round, however late it starts.
    while !stop.load(Ordering::Relaxed) && (done.is_empty() || Instant::now() < deadline) {
        let first = cursor.fetch_add(size, Ordering::Relaxed);
        if first >= n {
            break;
        }
        let end = n.min(first + size);
        let t0 = Instant::now();
        done.push((first, block(first..end, stop)));
        let dt = t0.elapsed();
        if dt < BLOCK_TIME / 2 {
            size = (size * 2).min(MAX_BLOCK);
        } else if dt > BLOCK_TIME * 2 {
            size = (size / 2).max(1);
        }
    }
    hint.store(size, Ordering::Relaxed);
    done
}

/// Rows `at..rows.n` in blocks until `deadline` (or until a block sets
/// `stop`): the blocks done, in row order, covering rows `at..end` for the
/// `end` returned.
fn round<B: Send>(
    rows: &Rows,
    at: usize,
    deadline: Instant,
    hint: &AtomicUsize,
    block: &(dyn Fn(Range<usize>, &AtomicBool) -> B + Sync),
) -> (Vec<(usize, B)>, usize) {
    let cursor = AtomicUsize::new(at);
    let stop = AtomicBool::new(false);
    let mut blocks = if rows.parallel {
        let all = Mutex::new(Vec::new());
        rayon::broadcast(|_| {
            let mine = take_blocks(rows.n, &cursor, deadline, &stop, hint, block);
            all.lock().unwrap_or_else(|p| p.into_inner()).extend(mine);
        });
        all.into_inner().unwrap_or_else(|p| p.into_inner())
    } else {
        take_blocks(rows.n, &cursor, deadline, &stop, hint, block)
    };
    blocks.sort_unstable_by_key(|(first, _)| *first);
    // Every block taken was finished: the rows done are those below the cursor.
    let end = rows.n.min(cursor.into_inner());
    (blocks, end)
}

/// Run `block` over rows `0..rows.n` in rounds with the GIL released;
/// `consume(rows, results)` takes each round's blocks in row order (also
/// without the GIL) and may end the batch with `Err`. Between rounds the
/// signal handlers run: their exception ends the batch as the outer `Err`.
///
/// A block may set its `stop` flag (a panic, say): the round then ends once
/// the blocks already taken are finished, and `consume` sees them.
pub fn in_rounds<B: Send, E: Send>(
    py: Python<'_>,
    rows: Rows,
    block: impl Fn(Range<usize>, &AtomicBool) -> B + Sync,
    mut consume: impl FnMut(Range<usize>, Vec<(usize, B)>) -> Result<(), E> + Send,
) -> PyResult<Result<(), E>> {
    let mut at = 0;
    let hint = AtomicUsize::new(rows.first_block);
    while at < rows.n {
        let start = at;
        let r = py.detach(|| {
            let (blocks, end) = round(&rows, start, Instant::now() + ROUND, &hint, &block);
            consume(start..end, blocks).map(|()| end)
        });
        match r {
            Ok(end) => at = end,
            Err(e) => return Ok(Err(e)),
        }
        if at < rows.n {
            py.check_signals()?;
        }
    }
    Ok(Ok(()))
}
