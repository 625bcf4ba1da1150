//! A table's records in memory that the OS may back with huge pages.
//!
//! A lookup or a seeded solve reads the eight records of one cell at a
//! random place in an array of several megabytes. In a stream of queries
//! among other work (a planner's, or full solves), each read misses the
//! cache and, with 4 KiB pages, the TLB too: the page walks cost more than
//! the reads. [`PagedRecords`] copies the records into an allocation aligned
//! to [`HUGE_PAGE`] and, on Linux, advises it `MADV_HUGEPAGE` before touching
//! it, so that transparent huge pages back it where the system allows them
//! (its `transparent_hugepage` mode `always` or `madvise`). The measured
//! gain and costs are in `docs/design-notes.md`.
//!
//! Elsewhere, for tables under [`MIN_PAGED_BYTES`] or over
//! [`MAX_PAGED_BYTES`], or when the allocation fails,
//! [`PagedRecords::copy_of`] declines and the records stay as they are. Where
//! huge pages are not granted the copy still works, on 4 KiB pages. All of
//! this module's `unsafe` (the library's only) is the allocation, the advice,
//! the copy and the slice view of it.

use super::record::NodeRecord;
use std::alloc::{alloc, dealloc, Layout};
use std::ptr::NonNull;

/// Size and alignment of a huge page (x86-64 and AArch64 with 4 KiB base pages).
pub const HUGE_PAGE: usize = 2 << 20;

/// Records smaller than this stay where they are: a table that fits in a
/// few base pages' worth of TLB entries gains nothing from the copy.
pub const MIN_PAGED_BYTES: usize = HUGE_PAGE;

/// Records larger than this stay where they are too: the copy briefly holds
/// the records twice, which a table near the machine's memory cannot afford
/// (the default table's records are 6.8 MB).
pub const MAX_PAGED_BYTES: usize = 256 << 20;

/// Records in a [`HUGE_PAGE`]-aligned allocation advised for huge pages (see
/// the module docs). Immutable after construction.
pub struct PagedRecords {
    ptr: NonNull<NodeRecord>,
    len: usize,
    layout: Layout,
}

// SAFETY: the allocation is owned by this value alone and never written
// after construction; sharing or sending it is sharing a `[NodeRecord]`.
unsafe impl Send for PagedRecords {}
// SAFETY: as above: only `&[NodeRecord]` views are handed out.
unsafe impl Sync for PagedRecords {}

impl PagedRecords {
    /// A copy of `records` in huge-page-advised memory, or `None` (off
    /// Linux, under [`MIN_PAGED_BYTES`] or over [`MAX_PAGED_BYTES`], or if
    /// the allocation fails).
    #[must_use]
    pub fn copy_of(records: &[NodeRecord]) -> Option<PagedRecords> {
        let bytes = std::mem::size_of_val(records);
        if !cfg!(target_os = "linux") || !(MIN_PAGED_BYTES..=MAX_PAGED_BYTES).contains(&bytes) {
            return None;
        }
        let size = bytes.checked_next_multiple_of(HUGE_PAGE)?;
        let layout = Layout::from_size_align(size, HUGE_PAGE).ok()?;
        // SAFETY: `layout` has a non-zero size (at least MIN_PAGED_BYTES).
        let ptr = NonNull::new(unsafe { alloc(layout) }.cast::<NodeRecord>())?;
        #[cfg(target_os = "linux")]
        {
            // SAFETY: `[ptr, ptr + size)` is the allocation just made, not
            // yet touched; the advice changes no contents, and its failure
            // (huge pages disabled) only leaves base pages.
            let _ = unsafe { libc::madvise(ptr.as_ptr().cast(), size, libc::MADV_HUGEPAGE) };
        }
        // SAFETY: the allocation holds `size ≥ bytes` bytes aligned for
        // `NodeRecord` (HUGE_PAGE is a multiple of its alignment), and does
        // not overlap `records`.
        unsafe { std::ptr::copy_nonoverlapping(records.as_ptr(), ptr.as_ptr(), records.len()) };
        Some(PagedRecords { ptr, len: records.len(), layout })
    }

    /// The records.
    #[must_use]
    pub fn as_slice(&self) -> &[NodeRecord] {
        // SAFETY: `ptr` holds `len` initialised records (copied in
        // `copy_of`), alive and unaliased by any `&mut` until `drop`.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl Drop for PagedRecords {
    fn drop(&mut self) {
        // SAFETY: allocated in `copy_of` with this layout, freed once.
        unsafe { dealloc(self.ptr.as_ptr().cast(), self.layout) };
    }
}

impl std::fmt::Debug for PagedRecords {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PagedRecords").field("len", &self.len).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records(n: usize) -> Vec<NodeRecord> {
        (0..n)
            .map(|i| NodeRecord { time: i as f32, theta0: -(i as f32), y0: 0.5, label: i as u32 })
            .collect()
    }

    /// The copy holds the records, aligned to a huge page; small tables are
    /// not copied.
    #[cfg(target_os = "linux")]
    #[test]
    fn copy_holds_the_records() {
        let big = records(MIN_PAGED_BYTES / NodeRecord::SIZE + 12_345);
        let p = PagedRecords::copy_of(&big).expect("a copy on Linux");
        assert_eq!(p.as_slice(), &big[..]);
        assert_eq!(p.as_slice().as_ptr() as usize % HUGE_PAGE, 0);
        assert!(PagedRecords::copy_of(&records(1000)).is_none());
        assert!(PagedRecords::copy_of(&[]).is_none());
    }

    /// Off Linux the records stay where they are.
    #[cfg(not(target_os = "linux"))]
    #[test]
    fn no_copy_off_linux() {
        assert!(PagedRecords::copy_of(&records(MIN_PAGED_BYTES / NodeRecord::SIZE + 1)).is_none());
    }
}
