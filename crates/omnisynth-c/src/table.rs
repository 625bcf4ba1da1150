//! Synthesis tables: the embedded default, files, batch cost and bound queries.

use crate::guard::{deref, or, status, Failure, Outcome};
use crate::trajectory::{clear_out, hand_out, omnisynth_trajectory};
use crate::*;
use omnisynth::table::Table;
use omnisynth::Pose;
use std::ffi::CStr;
use std::sync::OnceLock;

/// A synthesis table (opaque): the embedded default
/// ([`omnisynth_table_embedded`]) or one loaded from a `.omt` file
/// ([`omnisynth_table_load`]). Immutable: safe to query from many threads.
pub struct omnisynth_table {
    held: Held,
}

/// Where a table's data lives.
enum Held {
    /// The library's static default table.
    Embedded(&'static Table),
    /// A table loaded from a file, owned by the handle.
    Owned(Box<Table>),
}

impl omnisynth_table {
    fn table(&self) -> &Table {
        match &self.held {
            Held::Embedded(t) => t,
            Held::Owned(t) => t,
        }
    }
}

/// The handle of the embedded table, created on first use.
static EMBEDDED: OnceLock<omnisynth_table> = OnceLock::new();

/// The default table embedded in the library (static: never free it, though
/// [`omnisynth_table_free`] on it is a harmless no-op). The first call
/// validates the table (a few milliseconds); NULL only if that fails (see
/// [`omnisynth_last_error`]).
#[no_mangle]
pub extern "C" fn omnisynth_table_embedded() -> *const omnisynth_table {
    or(
        || {
            let h = EMBEDDED
                .get_or_init(|| omnisynth_table { held: Held::Embedded(Table::embedded()) });
            Ok(h as *const omnisynth_table)
        },
        std::ptr::null(),
    )
}

/// Load and validate a `.omt` table file (magic, version, checksum, grid).
///
/// On success `*out` holds a new table (free it with
/// [`omnisynth_table_free`]); on failure `*out` is NULL and the status is
/// [`OMNISYNTH_ERR_IO`] (missing or unreadable file),
/// [`OMNISYNTH_ERR_INVALID_TABLE`] (corrupt), [`OMNISYNTH_ERR_UNSUPPORTED_VERSION`],
/// [`OMNISYNTH_ERR_IS_SHARD`], [`OMNISYNTH_ERR_INVALID_ARGUMENT`] (path not
/// UTF-8) or [`OMNISYNTH_ERR_NULL`].
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_table_load(
    path: *const c_char,
    out: *mut *mut omnisynth_table,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract on `out`.
        unsafe { clear_out(out)? };
        if path.is_null() {
            return Err(Failure::null("path"));
        }
        // SAFETY: non-NULL and NUL-terminated by contract.
        let path = unsafe { CStr::from_ptr(path) };
        let path = path.to_str().map_err(|_| {
            Failure::new(OMNISYNTH_ERR_INVALID_ARGUMENT, "table path is not valid UTF-8")
        })?;
        let table = Table::load(path)?;
        let raw = Box::into_raw(Box::new(omnisynth_table { held: Held::Owned(Box::new(table)) }));
        // SAFETY: checked non-NULL in `clear_out`.
        unsafe { out.write(raw) };
        Ok(())
    })
}

/// Free a table from [`omnisynth_table_load`] (NULL and the embedded table
/// are no-ops).
///
/// # Safety
/// `t` is NULL, the embedded table, or a loaded table not freed before.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_table_free(t: *mut omnisynth_table) {
    let _ = std::panic::catch_unwind(|| {
        if t.is_null() {
            return;
        }
        if EMBEDDED.get().is_some_and(|e| std::ptr::eq(e, t)) {
            return;
        }
        // SAFETY: `t` is a live handle by contract.
        if matches!(unsafe { &(*t).held }, Held::Embedded(_)) {
            return;
        }
        // SAFETY: a loaded table comes from `Box::into_raw` and is freed once.
        drop(unsafe { Box::from_raw(t) });
    });
}

/// Which batch query to run.
#[derive(Clone, Copy)]
enum Query {
    Cost,
    LowerBound,
}

/// The largest batch whose pose array fits the address space as a Rust slice.
const MAX_BATCH: usize = isize::MAX as usize / std::mem::size_of::<omnisynth_pose>();

/// The shared body of the batch queries.
///
/// # Safety
/// As for [`omnisynth_table_cost`].
unsafe fn batch(
    t: *const omnisynth_table,
    starts: *const omnisynth_pose,
    goals: *const omnisynth_pose,
    n: usize,
    out: *mut f64,
    query: Query,
) -> Outcome {
    // SAFETY: forwarded caller contract.
    let table = unsafe { deref(t, "t") }?.table();
    if n == 0 {
        return Ok(());
    }
    if goals.is_null() {
        return Err(Failure::null("goals"));
    }
    if out.is_null() {
        return Err(Failure::null("out"));
    }
    if n > MAX_BATCH {
        return Err(Failure::new(OMNISYNTH_ERR_INVALID_ARGUMENT, format!("n = {n} is too large")));
    }
    // SAFETY: non-NULL, `n` elements readable/writable by contract, n ≤ MAX_BATCH.
    let goals = unsafe { std::slice::from_raw_parts(goals, n) };
    // SAFETY: as above.
    let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
    let starts = if starts.is_null() {
        None
    } else {
        // SAFETY: as above.
        Some(unsafe { std::slice::from_raw_parts(starts, n) })
    };
    let mut first: Option<Failure> = None;
    for (i, (g, o)) in goals.iter().zip(out.iter_mut()).enumerate() {
        let s = starts.map_or(Pose::IDENTITY, |s| s[i].into());
        let g: Pose = (*g).into();
        let r = match query {
            Query::Cost => table.cost(&s, &g),
            Query::LowerBound => table.lower_bound(&s, &g),
        };
        *o = match r {
            Ok(v) => v,
            Err(e) => {
                if first.is_none() {
                    first = Some(Failure::from(e).context(format_args!("pair {i}")));
                }
                f64::NAN
            }
        };
    }
    first.map_or(Ok(()), Err)
}

/// Interpolated optimal time from `starts[i]` to `goals[i]` for `i < n`, into
/// `out[i]`: the table's trilinear interpolation inside its extent (|Δp| ≤ 12
/// model units for the embedded table), the exact solver outside it.
///
/// `starts` may be NULL (every start at the origin, heading 0). `goals` and
/// `out` may be NULL only when `n` is 0. Every pair is answered; a pair the
/// solver refuses ([`OMNISYNTH_ERR_NON_FINITE`]: a NaN or infinite
/// coordinate; [`OMNISYNTH_ERR_TOO_FAR`]: a goal more than 1e6 model units
/// from its start) gets NaN, and the status is that of the first failing
/// pair (its index is in the message, which is otherwise
/// [`omnisynth_solve`]'s for that pair).
///
/// # Safety
/// `t` is NULL or a live table; `starts` and `goals` are NULL or readable for
/// `n` poses; `out` is NULL or writable for `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_table_cost(
    t: *const omnisynth_table,
    starts: *const omnisynth_pose,
    goals: *const omnisynth_pose,
    n: usize,
    out: *mut f64,
) -> c_int {
    // SAFETY: forwarded caller contract.
    status(|| unsafe { batch(t, starts, goals, n, out, Query::Cost) })
}

/// A lower bound on the exact optimal time for each pair, admissible for A*
/// (it never exceeds the exact time). Arguments and errors as for
/// [`omnisynth_table_cost`]: the same pairs are refused, with the same
/// status and message.
///
/// # Safety
/// As for [`omnisynth_table_cost`].
#[no_mangle]
pub unsafe extern "C" fn omnisynth_table_lower_bound(
    t: *const omnisynth_table,
    starts: *const omnisynth_pose,
    goals: *const omnisynth_pose,
    n: usize,
    out: *mut f64,
) -> c_int {
    // SAFETY: forwarded caller contract.
    status(|| unsafe { batch(t, starts, goals, n, out, Query::LowerBound) })
}

/// The exact optimal trajectory from `start` to `goal`, re-solved from the
/// table: the same optimal time as [`omnisynth_solve`] (to 1e-9 relative,
/// tested), in a few microseconds where the table answers: a complete cell
/// set (the embedded table has cell sets) whose basins are all settled, or
/// corners that agree on one candidate; elsewhere, and outside its extent, it calls
/// [`omnisynth_solve`]'s solver. Errors as for [`omnisynth_solve`].
///
/// # Safety
/// `t` is NULL or a live table; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn omnisynth_table_solve(
    t: *const omnisynth_table,
    start: omnisynth_pose,
    goal: omnisynth_pose,
    out: *mut *mut omnisynth_trajectory,
) -> c_int {
    status(|| {
        // SAFETY: forwarded caller contract.
        unsafe { clear_out(out)? };
        // SAFETY: forwarded caller contract.
        let table = unsafe { deref(t, "t") }?.table();
        let traj = table.solve(&start.into(), &goal.into())?;
        // SAFETY: checked in `clear_out`.
        unsafe { hand_out(traj, out) };
        Ok(())
    })
}
