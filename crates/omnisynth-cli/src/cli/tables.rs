//! Helpers shared by the table subcommands: loading tables with clear
//! messages, the command line as provenance, and describing grids.

use anyhow::{anyhow, bail, Result};
use omnisynth::internal::{fmt_num, table::format::output};
use omnisynth::table::{self, GridSpec, InnerGrid, Shard, Table, TableData, TableGrids};
use omnisynth::Error;
use std::ffi::OsString;
use std::ops::Deref;
use std::path::Path;

/// A table to query: the embedded default, or one loaded from a file.
pub enum TableRef {
    /// The table compiled into the library (`tables/default.omt`).
    Embedded(&'static Table),
    /// A table loaded with `--table FILE`.
    Loaded(Box<Table>, String),
}

impl Deref for TableRef {
    type Target = Table;
    fn deref(&self) -> &Table {
        match self {
            TableRef::Embedded(t) => t,
            TableRef::Loaded(t, _) => t,
        }
    }
}

impl TableRef {
    /// The embedded table, or the file `path`.
    pub fn open(path: Option<&Path>) -> Result<TableRef> {
        match path {
            None => Ok(TableRef::Embedded(Table::embedded())),
            Some(p) => Ok(TableRef::Loaded(Box::new(load_table(p)?), p.display().to_string())),
        }
    }

    /// How to name the table in output: the file name, or `embedded`.
    pub fn name(&self) -> &str {
        match self {
            TableRef::Embedded(_) => "embedded",
            TableRef::Loaded(_, name) => name,
        }
    }
}

/// Check that `path` is a non-empty regular file before handing it to the reader.
fn check_file(path: &Path, what: &str) -> Result<()> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| anyhow!("cannot read {what} {shown}: {e}"))?;
    if meta.is_dir() {
        bail!("cannot read {what} {shown}: it is a directory");
    }
    if meta.len() == 0 {
        bail!("{what} {shown} is empty (0 bytes); not an omnisynth table");
    }
    Ok(())
}

/// Turn a library error from reading `path` into a one-line message.
fn table_error(path: &Path, what: &str, e: Error) -> anyhow::Error {
    let shown = path.display().to_string();
    match e {
        Error::Io { source, .. } => anyhow!("cannot read {what} {shown}: {source}"),
        Error::InvalidTable { message, .. } => anyhow!("invalid {what} {shown}: {message}"),
        Error::UnsupportedVersion { found, supported, .. } => anyhow!(
            "invalid {what} {shown}: format version {found} not supported (this build reads {supported})"
        ),
        Error::IsShard { first_node, node_count, total } => anyhow!(
            "{what} {shown} is a shard (nodes {first_node}..{} of {total}): merge the shards with `omnisynth merge` before lookups",
            first_node + node_count
        ),
        other => anyhow!("invalid {what} {shown}: {other}"),
    }
}

/// Load and validate a whole table (every node of its grid).
pub fn load_table(path: &Path) -> Result<Table> {
    check_file(path, "table file")?;
    Table::load(path).map_err(|e| table_error(path, "table file", e))
}

/// Read and validate a table file without requiring it to be a whole table
/// (what `merge` reads its parts with).
pub fn read_data(path: &Path, what: &str) -> Result<TableData> {
    check_file(path, what)?;
    table::read(path).map_err(|e| table_error(path, what, e))
}

/// The command line, as recorded in a table's provenance: `omnisynth` and the
/// arguments, quoted for a POSIX shell where needed. The program path is not
/// recorded, so the same build run through `cargo run` or an installed binary
/// records the same command (and writes the same bytes).
#[must_use]
pub fn command_line() -> String {
    let mut out = String::from("omnisynth");
    for a in std::env::args_os().skip(1) {
        out.push(' ');
        out.push_str(&shell_quote(&a));
    }
    out
}

/// `arg` as a POSIX shell word.
#[must_use]
pub fn shell_quote(arg: &OsString) -> String {
    let s = arg.to_string_lossy();
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-./=:,+@%".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.into_owned()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// A grid in words: `extent 2, 4 xy cells, 6 heading cells (180 nodes)`.
#[must_use]
pub fn describe_spec(s: &GridSpec) -> String {
    format!(
        "extent {}, {} xy cells, {} heading cells ({} nodes)",
        fmt_num(s.extent),
        s.xy_cells,
        s.theta_cells,
        s.node_count()
    )
}

/// A table's grids in words: the main grid, and the inner grid if any.
#[must_use]
pub fn describe_grids(g: &TableGrids) -> String {
    match &g.inner {
        None => describe_spec(&g.outer),
        Some(inner) => format!(
            "{}; inner grid {} ({} nodes in all)",
            describe_spec(&g.outer),
            describe_spec(inner),
            g.node_count()
        ),
    }
}

/// Parse `--inner`: `auto`, `none`, or `R/N/M` (the library's [`InnerGrid`] syntax).
pub fn parse_inner(s: &str) -> std::result::Result<InnerGrid, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

/// Fail early (before a long computation) when `path` cannot be written:
/// its directory must exist, and `path` must be new or a writable regular
/// file, not a symbolic link (the library's policy for table files, which
/// every `--out` follows: `output::check_target`).
pub fn check_output_path(path: &Path, what: &str) -> Result<()> {
    let shown = path.display();
    if path.as_os_str().is_empty() {
        bail!("the {what} path is empty");
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => bail!("cannot write {what} {shown}: {} is not a directory", dir.display()),
        Err(e) => bail!("cannot write {what} {shown}: directory {}: {e}", dir.display()),
    }
    output::check_target(path).map_err(|e| write_error(path, what, e))?;
    Ok(())
}

/// [`check_output_path`] for a table file, and the removal of the temporary
/// files of earlier writes of it whose process is gone (a killed build's):
/// before the build, so that their space is free for it.
pub fn check_table_output(path: &Path) -> Result<()> {
    check_output_path(path, "table file")?;
    output::remove_stale_temps(path);
    Ok(())
}

/// Parse `K/N` (shard K of N, 0 ≤ K < N; the library's [`Shard`] syntax).
pub fn parse_shard(s: &str) -> std::result::Result<Shard, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

/// The `--shard K/N` recorded in a provenance command line, if any.
#[must_use]
pub fn shard_in_command(command: &str) -> Option<(u64, u64)> {
    let mut words = command.split_whitespace().map(|w| w.trim_matches('\''));
    while let Some(w) = words.next() {
        if w == "--shard" {
            return words.next().and_then(|v| parse_shard(v).ok()).map(|s| (s.index, s.count));
        }
        if let Some(v) = w.strip_prefix("--shard=") {
            return parse_shard(v).ok().map(|s| (s.index, s.count));
        }
    }
    None
}

/// A library error from writing `path` as one line: `cannot write WHAT PATH: CAUSE`.
pub fn write_error(path: &Path, what: &str, e: Error) -> anyhow::Error {
    match e {
        Error::Io { source, .. } => anyhow!("cannot write {what} {}: {source}", path.display()),
        Error::OutputRefused { kind, .. } => {
            anyhow!("cannot write {what} {}: {kind}", path.display())
        }
        other => anyhow!("cannot write {what} {}: {other}", path.display()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("0/1"), Ok(Shard { index: 0, count: 1 }));
        assert_eq!(parse_shard("3/4"), Ok(Shard { index: 3, count: 4 }));
        assert!(parse_shard("4/4").unwrap_err().contains("not below"));
        assert!(parse_shard("0/0").unwrap_err().contains("at least 1"));
        assert!(parse_shard("1").unwrap_err().contains("K/N"));
        assert!(parse_shard("a/2").unwrap_err().contains("'a'"));
        assert!(parse_shard("-1/2").is_err());
        assert_eq!(shard_in_command("omnisynth build --out x --shard 1/3 --quiet"), Some((1, 3)));
        assert_eq!(shard_in_command("omnisynth build --shard=2/3"), Some((2, 3)));
        assert_eq!(shard_in_command("omnisynth build --out x"), None);
    }

    #[test]
    fn quoting() {
        assert_eq!(shell_quote(&"--extent".into()), "--extent");
        assert_eq!(shell_quote(&"a b".into()), "'a b'");
        assert_eq!(shell_quote(&"it's".into()), "'it'\\''s'");
        assert_eq!(shell_quote(&"".into()), "''");
    }
}
