//! Streaming, resumable table builds: [`TableBuilder::write_to`].
//!
//! A streaming build writes the table's records into its temporary file
//! (the *partial file*, [`partial`]) chunk by chunk as the backend computes
//! them ([`Backend::build_chunk`]), then runs the f64 neighbour sweep over
//! each grid's part on the mapped file ([`sweep`]; from every node, or,
//! for a backend whose chunks come swept within themselves
//! ([`Backend::sweeps_within_chunks`], the GPU's), from the nodes with a
//! neighbour in another chunk only), computes the payload
//! checksum by streaming through the records, writes the finished header
//! and renames the file over the target. Its memory does not grow with the
//! table: one chunk of records ([`CHUNK_NODES`] by default, 16 bytes each),
//! one sweep window's active nodes and improvements ([`WINDOW_NODES`]), and
//! buffers of a megabyte; the records themselves live in the file (and the
//! page cache).
//!
//! Progress is durable: after every chunk, and at least every
//! [`sweep::CHECKPOINT_SECS`] during a sweep, the records are synced and a
//! checkpoint written. A build killed at any point (a signal, a power loss,
//! a full disk) and started again with the same command and
//! [`TableBuilder::resume`] continues from its last checkpoint, and the
//! finished table is the same, byte for byte, as an uninterrupted build's.
//! Until the final rename the file starts with
//! [`PARTIAL_MAGIC`](super::format::PARTIAL_MAGIC), so no reader takes it
//! for a table ([`Error::IncompleteTable`]).

pub mod partial;
pub mod sweep;

use super::builder::{Backend, BuildReport, TableBuilder};
use super::format::{
    checksum, commit_temp, front_bytes, output, payload_offset, MAGIC, PARTIAL_MAGIC,
};
use super::header::{decode, Header, Provenance, MAX_HEADER_LEN};
use super::mapped::{read_at, read_front, verify_payload, VERIFY_BLOCK};
use super::record::NodeRecord;
use super::sys::{self, Memory};
use crate::error::{Error, Result};
use partial::{io_error, PartialFile, Phase, State, Totals};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Nodes per chunk of a streaming build unless the builder says otherwise
/// ([`TableBuilder::chunk_nodes`]): 4 MiB of records, written and
/// checkpointed at a time (seconds of work on a few cores).
pub const CHUNK_NODES: u64 = 1 << 18;
/// Nodes per window of the streaming sweep (1 MiB of records).
pub const WINDOW_NODES: u64 = 1 << 16;

/// What a streaming build did.
#[derive(Clone, Debug)]
pub struct Streamed {
    /// The finished table's header.
    pub header: Header,
    /// The build's report (over every run of a resumed build).
    pub report: BuildReport,
    /// Where the build resumed: the nodes already solved by earlier runs
    /// (`Some(0)` when it resumed in a later stage), `None` for a fresh build.
    pub resumed_from: Option<u64>,
    /// Partial files of interrupted builds of the same target that were
    /// removed (not resumed), with the nodes they had solved when known.
    pub removed: Vec<(PathBuf, Option<u64>)>,
    /// The largest anonymous memory (`RssAnon`) this process had at the
    /// build's checkpoints, in bytes (Linux), and its peak resident set
    /// size (`VmHWM`, which counts the mapped file's pages too).
    pub memory: Option<(u64, u64)>,
}

/// A stale temporary file of the target, as a resumed build sees it.
enum Found {
    /// A partial file of this build with a valid state.
    Resumable(PathBuf, State),
    /// A partial file of this build whose records are final and whose
    /// header is written (interrupted while finishing).
    Finishing(PathBuf),
    /// A finished table of this build not yet renamed into place.
    Complete(PathBuf),
    /// Anything else (another build's, damaged, not a table).
    Other(PathBuf, Option<u64>),
}

/// The header of a file (partial or not), if its prelude and header read.
fn header_of(file: &File) -> Option<(Header, u64)> {
    let mut p = [0u8; 32];
    read_at(file, &mut p, 0).ok()?;
    let version = u32::from_le_bytes(p[8..12].try_into().ok()?);
    let hlen = u64::from_le_bytes(p[16..24].try_into().ok()?);
    let hsum = u64::from_le_bytes(p[24..32].try_into().ok()?);
    if hlen == 0 || hlen > MAX_HEADER_LEN as u64 {
        return None;
    }
    let mut h = vec![0u8; hlen as usize];
    read_at(file, &mut h, 32).ok()?;
    if checksum(&h) != hsum {
        return None;
    }
    Some((decode(&h, version).ok()?, hlen))
}

/// True when `theirs` is the header of the same build as `ours` (a partial
/// header), up to what finishing fills in: the payload checksum, and a
/// backend text that the backend `name` completes.
fn same_build(theirs: &Header, ours: &Header, name: &str) -> bool {
    let mut t = theirs.clone();
    t.payload_checksum = ours.payload_checksum;
    if t.provenance.backend.starts_with(name) {
        t.provenance.backend.clone_from(&ours.provenance.backend);
    }
    t == *ours
}

/// What the stale temporary file `path` is to a build of `ours` (partial
/// front of `front_len` bytes) on backend `name` with state sizes `state`.
fn classify(path: PathBuf, ours: &Header, front_len: u64, name: &str, sizes: (u64, u64)) -> Found {
    let Ok(file) = File::open(&path) else { return Found::Other(path, None) };
    let Some(magic) = partial::magic_of(&path) else { return Found::Other(path, None) };
    let Some((theirs, hlen)) = header_of(&file) else { return Found::Other(path, None) };
    if !same_build(&theirs, ours, name) || payload_offset(hlen) != front_len {
        let solved = PartialFile::open(path.clone(), payload_offset(hlen), theirs.node_count)
            .ok()
            .and_then(|(_, s)| s)
            .map(|s| s.solved);
        return Found::Other(path, solved);
    }
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let end = front_len + ours.node_count * NodeRecord::SIZE as u64;
    if magic == MAGIC {
        return match read_front(&file, len) {
            Ok(_) if verify_table(&file, &theirs, front_len) => Found::Complete(path),
            _ => Found::Other(path, None),
        };
    }
    if !partial::is_partial_magic(&magic) {
        return Found::Other(path, None);
    }
    let Ok((pf, state)) = PartialFile::open(path.clone(), front_len, ours.node_count) else {
        return Found::Other(path, None);
    };
    drop(pf);
    match state {
        Some(s) if (s.chunk_nodes, s.window_nodes) == sizes => Found::Resumable(path, s),
        Some(s) => Found::Other(path, Some(s.solved)),
        None if len == end && verify_table(&file, &theirs, front_len) => Found::Finishing(path),
        None => Found::Other(path, None),
    }
}

/// True when the records of `file` (at `front_len`) are valid and match
/// the checksum of `header`.
fn verify_table(file: &File, header: &Header, front_len: u64) -> bool {
    verify_payload(file, front_len, header.node_count)
        .is_ok_and(|(sum, records)| records.is_ok() && sum == header.payload_checksum)
}

/// The anonymous memory of this process now and its peak RSS, if known.
fn memory_now() -> Option<(u64, u64)> {
    Memory::now().map(|m| (m.anon, m.peak_rss))
}

/// Fold a memory sample into the running maximum.
fn note_memory(peak: &mut Option<(u64, u64)>) {
    if let Some((a, p)) = memory_now() {
        let (pa, pp) = peak.unwrap_or((0, 0));
        *peak = Some((pa.max(a), pp.max(p)));
    }
}

impl TableBuilder<'_> {
    /// Build the table on `backend` straight into the file `path`, in
    /// bounded memory, resumably (see the module docs of `stream`): the
    /// records of chunk after chunk are written to a temporary file in
    /// `path`'s directory, the f64 neighbour sweep runs on that file, and
    /// the finished table is renamed over `path`. The table is the one
    /// [`TableBuilder::build`] and [`Built::write`](super::Built::write)
    /// would write, byte for byte (on the exact [`Cpu`](super::Cpu) backend;
    /// another backend's chunks are its own).
    ///
    /// With [`TableBuilder::resume`], a partial file of the same build that
    /// an interrupted run left is continued; without, it is removed like any
    /// dead writer's temporary file ([`Streamed::removed`] lists them).
    ///
    /// Errors: as [`TableBuilder::build`] and
    /// [`write_atomic`](super::write_atomic), and [`Error::NoSpace`] when
    /// the file does not fit in the free space of its file system (checked
    /// before the build starts, with the numbers) or the disk fills up
    /// during it — then, and after any other failure, the partial file is
    /// kept for a resumed run.
    pub fn write_to(&self, path: impl AsRef<Path>, backend: &dyn Backend) -> Result<Streamed> {
        let started = Instant::now();
        let path = path.as_ref();
        if cfg!(target_endian = "big") {
            return Err(Error::invalid("target", "streaming builds need a little-endian target"));
        }
        self.check_backend(backend)?;
        let grids = self.grids()?;
        let range = self.node_range()?;
        let n = range.end - range.start;
        let chunk = self.chunk_size().or(backend.chunk_nodes()).unwrap_or(CHUNK_NODES);
        if chunk == 0 {
            return Err(Error::invalid("chunk_nodes", "chunks must hold at least 1 node"));
        }
        let sizes = (chunk, WINDOW_NODES);
        // The header as the partial file holds it: what finishing fills in is zero.
        let provisional = BuildReport { nodes: n, ..BuildReport::default() };
        let mut header = Header::for_layout(
            grids,
            Provenance::new(backend.provenance(&provisional), self.command_text()),
            self.layout_of(),
        );
        header.provenance.created_unix = 0;
        header.first_node = range.start;
        header.node_count = n;
        header.validate()?;
        let front = front_bytes(&header, PARTIAL_MAGIC)?;
        let front_len = front.len() as u64;

        let (dir, name) = output::split_target(path)?;
        output::check_target(path)?;
        let mut removed = Vec::new();
        let mut found = None;
        for tmp in output::stale_temps(path) {
            let f = if self.resumes() {
                classify(tmp, &header, front_len, &backend.name(), sizes)
            } else {
                let solved = solved_of(&tmp);
                Found::Other(tmp, solved)
            };
            match f {
                Found::Other(p, solved) => {
                    if std::fs::remove_file(&p).is_ok() {
                        removed.push((p, solved));
                    }
                }
                f if found.is_none() => found = Some(f),
                Found::Resumable(p, s) => {
                    let _ = std::fs::remove_file(&p);
                    removed.push((p, Some(s.solved)));
                }
                Found::Finishing(p) | Found::Complete(p) => {
                    let _ = std::fs::remove_file(&p);
                    removed.push((p, Some(n)));
                }
            }
        }
        let mut memory = None;
        // Interrupted while finishing: only the last steps are left.
        match found {
            Some(Found::Complete(p)) => {
                let tmp = adopt(&dir, &name, &p)?;
                commit_temp(&tmp, path, &dir)?;
                return self.finished(path, header, Totals::default(), backend, Some(n), removed);
            }
            Some(Found::Finishing(p)) => {
                let tmp = adopt(&dir, &name, &p)?;
                let f = File::options().write(true).open(&tmp).map_err(|e| io_error(&tmp, e, 0))?;
                write_all_at(&f, &MAGIC, 0).map_err(|e| io_error(&tmp, e, 0))?;
                f.sync_all().map_err(|e| io_error(&tmp, e, 0))?;
                commit_temp(&tmp, path, &dir)?;
                return self.finished(path, header, Totals::default(), backend, Some(n), removed);
            }
            _ => {}
        }
        let (pf, mut state, resumed_from) = match found {
            Some(Found::Resumable(p, s)) => {
                let tmp = adopt(&dir, &name, &p)?;
                let (pf, _) = PartialFile::open(tmp, front_len, n)?;
                let from = s.solved;
                (pf, s, Some(from))
            }
            _ => {
                let state = State::new(chunk, WINDOW_NODES);
                let pf = PartialFile::create(path, &dir, &name, &front, n, &state)?;
                let state = pf.read_state().unwrap_or(state);
                (pf, state, None)
            }
        };
        let silent = |_: u64| {};
        let progress: &(dyn Fn(u64) + Sync) = self.progress_fn().unwrap_or(&silent);
        if state.solved > 0 {
            progress(state.solved.min(n));
        }
        let run_started = Instant::now();
        let base_wall = state.totals.wall_s;
        let mut precision = String::new();
        let mut adapter: Option<String> = None;
        // The backend's detail lines (one set per grid), kept when this run
        // built one chunk (the lines of many chunks would swamp a summary).
        let mut details: Vec<String> = Vec::new();
        let mut chunks_run = 0u64;

        // Solve, chunk after chunk.
        while state.phase == Phase::Solving && state.solved < n {
            let a = range.start + state.solved;
            let b = (a + chunk).min(range.end);
            for (_, spec, base, local) in grids.parts(&(a..b)) {
                let (recs, r) = self.build_part(backend, &spec, local.clone(), true, progress)?;
                if recs.len() as u64 != local.end - local.start {
                    return Err(Error::invalid(
                        "backend",
                        format!(
                            "backend {} returned {} records for {} nodes; please report this",
                            backend.name(),
                            recs.len(),
                            local.end - local.start
                        ),
                    ));
                }
                pf.write_records(base + local.start - range.start, &recs)?;
                if chunks_run == 0 {
                    details.extend(r.details.iter().cloned());
                }
                let t = &mut state.totals;
                t.device_s += r.device_s;
                t.cpu_stage_s += r.cpu_stage_s;
                t.resolved_on_cpu += r.resolved_on_cpu;
                t.sweeps = t.sweeps.max(r.sweeps);
                t.improved += r.improved;
                if precision.is_empty() {
                    precision = r.precision;
                }
                if adapter.is_none() {
                    adapter = r.adapter;
                }
            }
            chunks_run += 1;
            state.solved = b - range.start;
            state.totals.wall_s = base_wall + run_started.elapsed().as_secs_f64();
            pf.checkpoint(&mut state)?;
            note_memory(&mut memory);
        }
        if state.phase == Phase::Solving {
            state.phase = Phase::Sweeping;
            state.part = 0;
            state.sweep = 0;
            pf.checkpoint(&mut state)?;
        }

        // Sweep each grid's part on the file (the kiwi's: other layouts'
        // nodes are their solver's answers, with no sweep).
        let parts = if self.layout_of().is_kiwi() { grids.parts(&range) } else { Vec::new() };
        while state.phase == Phase::Sweeping {
            let Some((_, spec, base, local)) = parts.get(state.part as usize) else {
                state.phase = Phase::Done;
                pf.checkpoint(&mut state)?;
                break;
            };
            let at = base + local.start - range.start;
            let part = sweep::Part {
                file: &pf,
                spec: *spec,
                first: local.start,
                len: local.end - local.start,
                at,
                seams: backend.sweeps_within_chunks().then_some(chunk),
            };
            let t0 = Instant::now();
            let stats = sweep::sweep_part(&part, &mut state)?;
            let t = &mut state.totals;
            t.cpu_stage_s += t0.elapsed().as_secs_f64();
            t.sweeps = t.sweeps.max(stats.sweeps);
            t.improved += stats.improved;
            t.replacements += stats.replacements;
            t.wall_s = base_wall + run_started.elapsed().as_secs_f64();
            state.part += 1;
            state.sweep = 0;
            state.cursor = 0;
            state.journal.clear();
            state.applying = false;
            state.active_seen = false;
            pf.checkpoint(&mut state)?;
            note_memory(&mut memory);
        }

        // Finish: checksum, the final header, the rename.
        let (sum, records) =
            verify_payload(pf.file(), front_len, n).map_err(|e| e.with_path(&pf.path))?;
        records.map_err(|e| e.with_path(&pf.path))?;
        let mut fin = header.clone();
        fin.provenance.backend = backend.provenance(&self.report_of(&state.totals, n));
        fin.payload_checksum = sum;
        let final_front = front_bytes(&fin, MAGIC)?;
        if final_front.len() as u64 == front_len {
            pf.finish_in_place(&final_front)?;
            commit_temp(&pf.path, path, &dir)?;
        } else {
            copy_finished(&pf, &final_front, &dir, &name, path)?;
            let _ = std::fs::remove_file(&pf.path);
        }
        note_memory(&mut memory);
        let mut totals = state.totals;
        totals.wall_s = base_wall + started.elapsed().as_secs_f64();
        let mut out = self.finished(path, fin, totals, backend, resumed_from, removed)?;
        out.report.precision = precision;
        out.report.adapter = adapter;
        if chunks_run == 1 {
            out.report.details = details;
        }
        out.memory = memory;
        Ok(out)
    }

    /// The report of a build with these totals.
    fn report_of(&self, t: &Totals, nodes: u64) -> BuildReport {
        BuildReport {
            nodes,
            wall_s: t.wall_s,
            device_s: t.device_s,
            cpu_stage_s: t.cpu_stage_s,
            resolved_on_cpu: t.resolved_on_cpu,
            sweeps: t.sweeps,
            improved: t.improved,
            ..BuildReport::default()
        }
    }

    /// What a finished build returns (the header as written).
    fn finished(
        &self,
        path: &Path,
        header: Header,
        totals: Totals,
        backend: &dyn Backend,
        resumed_from: Option<u64>,
        removed: Vec<(PathBuf, Option<u64>)>,
    ) -> Result<Streamed> {
        let header = match File::open(path).ok().and_then(|f| header_of(&f)) {
            Some((h, _)) => h,
            None => header,
        };
        let _ = backend;
        Ok(Streamed {
            report: self.report_of(&totals, header.node_count),
            header,
            resumed_from,
            removed,
            memory: None,
        })
    }
}

/// Write a table whose records are the concatenation of `parts` (mapped
/// shards, say) atomically to `path`, streaming: what
/// [`write_atomic`](super::write_atomic) writes for the concatenated
/// records, without holding them in memory. `header`'s `node_count` and
/// `payload_checksum` are filled in; the rest is as `write_atomic`'s.
pub fn write_concat(
    path: impl AsRef<Path>,
    header: &Header,
    parts: &[&[NodeRecord]],
) -> Result<()> {
    let path = path.as_ref();
    if cfg!(target_endian = "big") {
        let all: Vec<NodeRecord> = parts.iter().flat_map(|p| p.iter().copied()).collect();
        return super::format::write_atomic(path, header, &all);
    }
    let mut h = header.clone();
    h.node_count = parts.iter().map(|p| p.len() as u64).sum();
    let mut sum = super::format::Checksum::new();
    let mut at = 0u64;
    for p in parts {
        for (i, r) in p.iter().enumerate() {
            r.validate(at + i as u64)?;
        }
        sum.update(bytemuck::cast_slice(p));
        at += p.len() as u64;
    }
    h.payload_checksum = sum.finish();
    h.validate()?;
    let front = front_bytes(&h, MAGIC)?;
    let (dir, name) = output::split_target(path)?;
    output::check_target(path)?;
    output::remove_stale_temps(path);
    let need = front.len() as u64 + h.node_count * NodeRecord::SIZE as u64;
    check_space(path, &dir, need)?;
    let (tmp, file) = output::create_temp(&dir, &name)?;
    let written = (|| -> std::io::Result<()> {
        use std::io::Write;
        let mut w = std::io::BufWriter::with_capacity(VERIFY_BLOCK, file);
        w.write_all(&front)?;
        for p in parts {
            w.write_all(bytemuck::cast_slice(p))?;
        }
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_error(&tmp, e, need));
    }
    if let Err(e) = commit_temp(&tmp, path, &dir) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    Ok(())
}

/// The nodes a partial file had solved, if it is one with a valid state.
fn solved_of(path: &Path) -> Option<u64> {
    let file = File::open(path).ok()?;
    let (h, hlen) = header_of(&file)?;
    let (_, s) = PartialFile::open(path.to_path_buf(), payload_offset(hlen), h.node_count).ok()?;
    s.map(|s| s.solved)
}

/// Take over the stale file `p` as this process's temporary file of the
/// target `dir/name` (renamed, so that no other build takes it too).
fn adopt(dir: &Path, name: &std::ffi::OsStr, p: &Path) -> Result<PathBuf> {
    let (tmp, f) = output::create_temp(dir, name)?;
    drop(f);
    std::fs::rename(p, &tmp).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_error(p, e, 0)
    })?;
    Ok(tmp)
}

/// [`Error::NoSpace`] when the file system of `dir` has less than `need`
/// bytes free (nothing is checked where that cannot be asked).
fn check_space(path: &Path, dir: &Path, need: u64) -> Result<()> {
    match sys::free_space(dir) {
        Some(free) if free < need => {
            Err(Error::NoSpace { path: path.display().to_string(), needed: need, available: free })
        }
        _ => Ok(()),
    }
}

/// Positioned write of all of `bytes`.
fn write_all_at(f: &File, bytes: &[u8], offset: u64) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::os::unix::fs::FileExt::write_all_at(f, bytes, offset)
    }
    #[cfg(windows)]
    {
        let mut done = 0;
        while done < bytes.len() {
            done +=
                std::os::windows::fs::FileExt::seek_write(f, &bytes[done..], offset + done as u64)?;
        }
        Ok(())
    }
}

/// Finish a table whose final front has another length than the partial
/// one (a backend text that grew past a 64-byte boundary): write the final
/// front and copy the records into a new temporary file, renamed over the
/// target; the partial file stays until then.
fn copy_finished(
    pf: &PartialFile,
    front: &[u8],
    dir: &Path,
    name: &std::ffi::OsStr,
    path: &Path,
) -> Result<()> {
    let bytes = pf.nodes * NodeRecord::SIZE as u64;
    check_space(path, dir, front.len() as u64 + bytes)?;
    let (tmp, f) = output::create_temp(dir, name)?;
    let copied = (|| {
        write_all_at(&f, front, 0).map_err(|e| io_error(&tmp, e, bytes))?;
        let mut buf = vec![0u8; VERIFY_BLOCK];
        let mut done = 0;
        while done < bytes {
            let take = ((bytes - done) as usize).min(buf.len());
            read_at(pf.file(), &mut buf[..take], pf.payload_offset + done)
                .map_err(|e| pf.err(e))?;
            write_all_at(&f, &buf[..take], front.len() as u64 + done)
                .map_err(|e| io_error(&tmp, e, bytes - done))?;
            done += take as u64;
        }
        f.sync_all().map_err(|e| io_error(&tmp, e, 0))?;
        commit_temp(&tmp, path, dir)
    })();
    if copied.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    copied
}
