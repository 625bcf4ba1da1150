//! The operating-system calls of large tables: a read-only mapping of a
//! table file and the records in it ([`MappedRecords`]), the release of a
//! mapping's resident pages, the free space of a file system, the
//! preallocation of a streaming build's file, and the process's memory as
//! `/proc` reports it.
//!
//! With [`pages`](super::pages), this module holds the library's `unsafe`:
//! the mapping (whose contents another process could change, see
//! [`map_read_only`]) and two libc calls on plain values.

use super::record::NodeRecord;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

/// A read-only shared mapping of the whole of `file`.
///
/// The mapping shows the file's current contents: if another process
/// changes the file *in place* while it is mapped, the bytes seen here
/// change too, and if it truncates the file, reading a page past the new
/// end raises `SIGBUS`. Replacing the file by renaming another over it (what
/// every omnisynth writer does) leaves this mapping on the old file, intact.
/// `docs/format.md` ("Memory-mapped tables") says so for users.
pub fn map_read_only(file: &File) -> std::io::Result<memmap2::Mmap> {
    // SAFETY: the mapping is read-only and private to this process's view;
    // what another process may do to the file is the documented caveat
    // above (the records are plain data: any bit pattern is a value).
    unsafe { memmap2::Mmap::map(file) }
}

/// A table's records in a read-only mapping of its file (see the
/// `internal::table::mapped` module); cloning shares the mapping.
#[derive(Clone)]
pub struct MappedRecords {
    map: Arc<memmap2::Mmap>,
    /// Byte offset of the payload in the file.
    offset: usize,
    /// Number of records.
    len: usize,
}

impl MappedRecords {
    /// The `len` records at byte `offset` of `map`. The caller has checked
    /// that they lie inside the mapping, aligned for [`NodeRecord`]
    /// (`mapped::read_mapped` does).
    #[must_use]
    pub fn new(map: Arc<memmap2::Mmap>, offset: usize, len: usize) -> MappedRecords {
        MappedRecords { map, offset, len }
    }

    /// The records.
    #[must_use]
    pub fn as_slice(&self) -> &[NodeRecord] {
        // Cannot fail: alignment and length were checked in `read_mapped`.
        bytemuck::cast_slice(&self.map[self.offset..self.offset + self.len * NodeRecord::SIZE])
    }
}

impl std::fmt::Debug for MappedRecords {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MappedRecords").field("len", &self.len).finish()
    }
}

/// Drop this process's resident pages of the read-only file mapping `map`
/// (`MADV_DONTNEED`): the pages stay in the page cache and are mapped again,
/// with the file's contents, when next read. What keeps a streaming build's
/// resident set bounded while its sweep reads the whole output through a
/// mapping. Best effort: where the advice is not supported nothing happens.
pub fn release_resident(map: &memmap2::Mmap) {
    #[cfg(unix)]
    {
        // SAFETY: `map` is a shared, read-only mapping of a file. Dropping
        // its page-table entries discards nothing (there are no private or
        // dirty pages); a later read maps the file's page again, so every
        // borrow of the mapping still sees the file's bytes.
        let _ = unsafe { map.unchecked_advise(memmap2::UncheckedAdvice::DontNeed) };
    }
    #[cfg(not(unix))]
    let _ = map;
}

/// Bytes free to an unprivileged writer on the file system holding `dir`
/// (`statvfs`: available blocks times the fragment size), or `None` where
/// that cannot be asked.
#[must_use]
pub fn free_space(dir: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        // SAFETY: `statvfs` only writes the struct it is given; zeroed is a
        // valid value of that plain C struct.
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        // SAFETY: `c` is a NUL-terminated path, `st` a valid out-pointer.
        if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
            return None;
        }
        #[allow(clippy::unnecessary_cast)] // the field types differ by platform
        Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
}

/// Allocate the first `len` bytes of `file` on disk (Linux
/// `posix_fallocate`), so that writing them later cannot run out of space.
/// File systems that cannot preallocate are not an error (the writes then
/// report a full disk themselves); a full disk is
/// (`ErrorKind::StorageFull`).
pub fn preallocate(file: &File, len: u64) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let Ok(len) = libc::off_t::try_from(len) else {
            return Err(std::io::Error::from_raw_os_error(libc::EFBIG));
        };
        // SAFETY: a plain call on an open descriptor; no memory is passed.
        let rc = unsafe { libc::posix_fallocate(file.as_raw_fd(), 0, len) };
        match rc {
            0 | libc::EOPNOTSUPP | libc::EINVAL | libc::ENOSYS => Ok(()),
            e => Err(std::io::Error::from_raw_os_error(e)),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (file, len);
        Ok(())
    }
}

/// The memory of this process as `/proc/self/status` reports it, in bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Memory {
    /// Resident set size now (`VmRSS`): anonymous, file-backed and shared.
    pub rss: u64,
    /// Its anonymous part (`RssAnon`): heap and stacks, not file pages.
    pub anon: u64,
    /// Its file-backed part (`RssFile`): mapped files, the binary.
    pub file: u64,
    /// The peak resident set size so far (`VmHWM`).
    pub peak_rss: u64,
}

impl Memory {
    /// This process's memory now, or `None` without `/proc`.
    #[must_use]
    pub fn now() -> Option<Memory> {
        Memory::parse(&std::fs::read_to_string("/proc/self/status").ok()?)
    }

    /// The figures of a `/proc/PID/status` text (`None` if it has no `VmRSS`).
    #[must_use]
    pub fn parse(status: &str) -> Option<Memory> {
        let field = |name: &str| -> Option<u64> {
            let line = status.lines().find(|l| l.starts_with(name))?;
            let kb: u64 = line[name.len()..].trim().trim_end_matches("kB").trim().parse().ok()?;
            Some(kb * 1024)
        };
        Some(Memory {
            rss: field("VmRSS:")?,
            anon: field("RssAnon:").unwrap_or(0),
            file: field("RssFile:").unwrap_or(0),
            peak_rss: field("VmHWM:").unwrap_or(0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_parses() {
        let s = "Name:\tx\nVmHWM:\t  2048 kB\nVmRSS:\t  1024 kB\nRssAnon:\t 512 kB\nRssFile:\t 256 kB\n";
        let m = Memory::parse(s).unwrap();
        assert_eq!(m, Memory { rss: 1 << 20, anon: 512 << 10, file: 256 << 10, peak_rss: 2 << 20 });
        assert!(Memory::parse("Name: x\n").is_none());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn this_process_and_this_disk() {
        let m = Memory::now().unwrap();
        assert!(m.rss > 0 && m.anon > 0 && m.peak_rss >= m.rss, "{m:?}");
        assert!(free_space(&std::env::temp_dir()).is_some_and(|f| f > 0));
        assert!(free_space(Path::new("/no/such/dir")).is_none());
    }
}
