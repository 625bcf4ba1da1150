//! Tables used in place from a read-only mapping of their file.
//!
//! [`read_mapped`] validates a table file as [`read`](super::format::read)
//! does — the prelude, the header, the padding, the payload checksum and
//! every record — but streams through the payload in blocks of
//! [`VERIFY_BLOCK`] bytes with positioned reads instead of reading it into
//! memory, then hands out the records from a read-only mapping of the file
//! ([`MappedRecords`]). Nothing of the payload is copied: the records' pages
//! are the page cache's, shared with every process that maps the file,
//! loaded when a lookup first touches them and dropped by the kernel under
//! memory pressure, so a table larger than the machine's memory opens and
//! answers queries. The format guarantees the alignment: the payload starts
//! at a multiple of 64 bytes and a mapping at a page boundary.
//!
//! **If the file changes underneath.** A table replaced by renaming another
//! file over it (what every omnisynth writer does, and `mv`) leaves the
//! mapping on the old file: the loaded table keeps answering from it, and
//! its disk space is freed when the table is dropped. A file changed *in
//! place* (`cp new.omt old.omt`, a truncation, a write into it) changes the
//! mapped records without a check — answers become meaningless — and a
//! truncation makes reading a page past the new end raise `SIGBUS`, which
//! kills the process. Replace mapped tables by renaming, never by copying
//! over them. `docs/format.md` ("Memory-mapped tables") says this for users.

use super::format::{
    check_padding, check_payload_checksum, parse_header, parse_prelude, table_err, Checksum,
    Records, TableData, PRELUDE_LEN,
};
use super::header::Header;
use super::record::NodeRecord;
use super::sys::{map_read_only, MappedRecords};
use crate::error::{Error, Result};
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

/// Bytes of payload read, checksummed and validated at a time while a
/// mapped table is verified (a multiple of the record size).
pub const VERIFY_BLOCK: usize = 1 << 20;

/// Positioned read of exactly `buf.len()` bytes at `offset`.
pub(crate) fn read_at(file: &File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
    }
    #[cfg(windows)]
    {
        let mut done = 0;
        while done < buf.len() {
            let n = std::os::windows::fs::FileExt::seek_read(
                file,
                &mut buf[done..],
                offset + done as u64,
            )?;
            if n == 0 {
                return Err(std::io::ErrorKind::UnexpectedEof.into());
            }
            done += n;
        }
        Ok(())
    }
}

/// The validated front of a table file of `file_len` bytes (prelude, header,
/// padding): the header, the header's length and the payload's offset.
/// Errors as [`read`](super::format::read)'s, without the path.
pub(crate) fn read_front(file: &File, file_len: u64) -> Result<(Header, u64, u64)> {
    let io = |e: std::io::Error| Error::table(format!("cannot read the header: {e}"));
    let mut prelude = [0u8; PRELUDE_LEN];
    let got = (file_len as usize).min(PRELUDE_LEN);
    read_at(file, &mut prelude[..got], 0).map_err(io)?;
    let (version, hlen, hsum) = parse_prelude(&prelude[..got], file_len)?;
    let mut hbytes = vec![0u8; hlen as usize]; // ≤ MAX_HEADER_LEN, within the file
    read_at(file, &mut hbytes, PRELUDE_LEN as u64).map_err(io)?;
    let (header, _) = parse_header(&hbytes, version, hsum, file_len)?;
    let hend = PRELUDE_LEN as u64 + hlen;
    let poff = super::format::payload_offset(hlen);
    let mut pad = vec![0u8; (poff - hend) as usize];
    read_at(file, &mut pad, hend).map_err(io)?;
    check_padding(&pad, hend)?;
    Ok((header, hlen, poff))
}

/// Checksum and validate `n` records of little-endian payload at `offset`
/// of `file`, [`VERIFY_BLOCK`] bytes at a time: the XXH64 of the bytes and
/// the first invalid record's error, if any (reported by the callers after
/// a checksum mismatch, as [`read`](super::format::read) does). Errors: the
/// file cannot be read.
pub(crate) fn verify_payload(file: &File, offset: u64, n: u64) -> Result<(u64, Result<()>)> {
    let mut invalid: Result<()> = Ok(());
    let mut sum = Checksum::new();
    let mut buf =
        vec![<NodeRecord as bytemuck::Zeroable>::zeroed(); VERIFY_BLOCK / NodeRecord::SIZE];
    let mut done = 0u64;
    while done < n {
        let take = ((n - done) as usize).min(buf.len());
        let block = &mut buf[..take];
        read_at(file, bytemuck::cast_slice_mut(block), offset + done * NodeRecord::SIZE as u64)
            .map_err(|e| table_err(format!("cannot read the records: {e}")))?;
        sum.update(bytemuck::cast_slice(block));
        if cfg!(target_endian = "big") {
            for r in block.iter_mut() {
                *r = NodeRecord::from_le_bytes(bytemuck::cast_ref(r));
            }
        }
        if invalid.is_ok() {
            invalid = block.iter().enumerate().try_for_each(|(i, r)| r.validate(done + i as u64));
        }
        done += take as u64;
    }
    Ok((sum.finish(), invalid))
}

/// Read and validate a table file and use its records in place from a
/// read-only mapping (see the module docs: what is checked, the memory it
/// takes, what happens if the file changes underneath). On big-endian
/// targets, where the little-endian records cannot be used in place, this is
/// [`read`](super::format::read). Errors: as [`read`](super::format::read).
pub fn read_mapped(path: impl AsRef<Path>) -> Result<TableData> {
    let path = path.as_ref();
    if cfg!(target_endian = "big") {
        return super::format::read(path);
    }
    let with_path = |e: Error| e.with_path(path);
    let io = |e| Error::Io { path: path.display().to_string(), source: e };
    let file = File::open(path).map_err(io)?;
    let flen = file.metadata().map_err(io)?.len();
    let (header, _, poff) = read_front(&file, flen).map_err(with_path)?;
    let n = header.node_count;
    let len = usize::try_from(n)
        .ok()
        .filter(|n| n.checked_mul(NodeRecord::SIZE).is_some_and(|b| b < isize::MAX as usize))
        .ok_or_else(|| with_path(table_err("table too large for this platform's address space")))?;
    // Map first, then verify: both see the same pages.
    let map = map_read_only(&file).map_err(io)?;
    if map.len() as u64 != flen {
        return Err(with_path(table_err("file changed size while being read")));
    }
    let (sum, records) = verify_payload(&file, poff, n).map_err(with_path)?;
    check_payload_checksum(&header, sum).map_err(with_path)?;
    records.map_err(with_path)?;
    let offset = poff as usize;
    if bytemuck::try_cast_slice::<u8, NodeRecord>(&map[offset..]).is_err() {
        return Err(with_path(table_err("mapped payload is not aligned (please report this)")));
    }
    // The side sections (format version 4) are small: decoded from the
    // mapping into memory, after their checksums.
    let cells = super::format::parse_sections(&header, &map[offset + len * NodeRecord::SIZE..])
        .map_err(with_path)?;
    let records = Records::Mapped(MappedRecords::new(Arc::new(map), offset, len));
    Ok(TableData { header, records, cells })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{Cpu, GridSpec, InnerGrid, TableBuilder};

    /// A mapped read gives the same header and records as a plain read,
    /// borrowed in place; every corruption a plain read refuses is refused
    /// with the same message.
    #[test]
    fn mapped_equals_read_and_refuses_alike() {
        let built = TableBuilder::new(GridSpec::new(2.0, 4, 6).unwrap())
            .inner(InnerGrid::None)
            .command("mapped test")
            .build(&Cpu)
            .unwrap();
        let dir = std::env::temp_dir().join(format!("omnisynth-mapped-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.omt");
        built.write(&p).unwrap();
        let plain = super::super::format::read(&p).unwrap();
        let mapped = read_mapped(&p).unwrap();
        assert!(mapped.records.is_mapped() && mapped.records.is_borrowed());
        assert_eq!(mapped, plain);
        let good = std::fs::read(&p).unwrap();
        let poff = good.len() - built.records.len() * NodeRecord::SIZE;
        let mut cases: Vec<Vec<u8>> = Vec::new();
        let mut b = good.clone();
        b[poff + 3] ^= 0x40; // a record's time: checksum
        cases.push(b);
        cases.push(good[..good.len() - 5].to_vec()); // truncated
        let mut b = good.clone();
        b.push(0); // trailing byte
        cases.push(b);
        let mut b = good.clone();
        b[40] ^= 1; // header checksum
        cases.push(b);
        let mut b = good.clone();
        b[..8].copy_from_slice(&super::super::format::PARTIAL_MAGIC);
        cases.push(b);
        cases.push(good[..10].to_vec());
        for bad in cases {
            std::fs::write(&p, &bad).unwrap();
            let a = super::super::format::read(&p).unwrap_err().to_string();
            let b = read_mapped(&p).unwrap_err().to_string();
            assert_eq!(a, b);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
