//! `omnisynth solve --batch FILE` and `omnisynth lookup --batch FILE`: CSV goals in, JSON lines out.
//!
//! Input: lines `x,y,theta`; blank lines and `#` comments are skipped, and so
//! is a header line (three names such as `x,y,theta`) if it is the first line
//! with content. Lines are read by a reader thread, solved in parallel with
//! rayon in chunks of whatever has arrived (so a slow pipe still gets prompt
//! answers), and printed in input order, flushed after every chunk.

use super::goals::solve_many;
use super::json::{self, Units};
use super::output::{answer_stdout, write_failure};
use anyhow::{anyhow, Context, Result};
use omnisynth::Pose;
use rayon::prelude::*;
use std::ffi::{OsStr, OsString};
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::process::ExitCode;
use std::sync::mpsc;

/// Most lines solved in one parallel chunk.
const CHUNK: usize = 1024;

/// What one input line holds.
#[derive(Debug, PartialEq)]
pub enum Line {
    /// Blank or a `#` comment.
    Skip,
    /// Column names (only recognised on the first line with content).
    Header,
    /// A goal.
    Goal(Pose),
    /// Not a valid goal: the reason.
    Bad(String),
}

const NAMES: [&str; 3] = ["x", "y", "theta"];

/// Classify one line of input. `first` is true for the first line with content.
pub fn parse_line(text: &str, first: bool) -> Line {
    // A byte-order mark (spreadsheet exports) is not content.
    let t = text.trim_start_matches('\u{feff}').trim();
    if t.is_empty() || t.starts_with('#') {
        return Line::Skip;
    }
    let fields: Vec<&str> = t.split(',').map(str::trim).collect();
    if first && looks_like_header(&fields) {
        return Line::Header;
    }
    if fields.len() != 3 {
        return Line::Bad(format!(
            "expected 3 comma-separated fields x,y,theta, found {} in {}",
            fields.len(),
            quote(t)
        ));
    }
    let mut v = [0.0; 3];
    for (i, f) in fields.iter().enumerate() {
        let name = NAMES[i];
        if f.is_empty() {
            return Line::Bad(format!("field {} ({name}) is empty", i + 1));
        }
        match f.parse::<f64>() {
            Ok(x) if x.is_finite() => v[i] = x,
            Ok(x) => return Line::Bad(format!("{name} is not a finite number ({x})")),
            Err(_) => return Line::Bad(format!("{name}: cannot parse {} as a number", quote(f))),
        }
    }
    Line::Goal(Pose::new(v[0], v[1], v[2]))
}

/// A header: three fields, each a name (starts with a letter or `_`, possibly
/// quoted) and none a number (so `nan,0,0` or `inf,1,2` are data, not headers).
fn looks_like_header(fields: &[&str]) -> bool {
    fields.len() == 3
        && fields.iter().all(|f| {
            let f = f.trim_matches(|c| c == '"' || c == '\'');
            f.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
                && f.parse::<f64>().is_err()
        })
}

/// `text` in single quotes, shortened if long.
fn quote(text: &str) -> String {
    const MAX: usize = 60;
    if text.chars().count() > MAX {
        let head: String = text.chars().take(MAX).collect();
        format!("'{head}...'")
    } else {
        format!("'{text}'")
    }
}

enum Source {
    Stdin,
    File(File),
}

fn open(path: &OsStr) -> Result<Source> {
    if path == "-" {
        return Ok(Source::Stdin);
    }
    let shown = path.to_string_lossy();
    let meta =
        std::fs::metadata(path).with_context(|| format!("cannot read batch file {shown}"))?;
    if meta.is_dir() {
        return Err(anyhow!("cannot read batch file {shown}: it is a directory"));
    }
    let f = File::open(path).with_context(|| format!("cannot read batch file {shown}"))?;
    Ok(Source::File(f))
}

type Msg = io::Result<(usize, String)>;

/// Read lines (numbered from 1, newline and `\r` stripped, invalid UTF-8 replaced) into `tx`.
fn read_lines(source: Source, tx: mpsc::SyncSender<Msg>) {
    fn pump(mut r: impl BufRead, tx: &mpsc::SyncSender<Msg>) {
        let mut buf = Vec::new();
        let mut n = 0;
        loop {
            buf.clear();
            match r.read_until(b'\n', &mut buf) {
                Ok(0) => return,
                Ok(_) => {
                    n += 1;
                    while matches!(buf.last(), Some(b'\n' | b'\r')) {
                        buf.pop();
                    }
                    let text = String::from_utf8_lossy(&buf).into_owned();
                    if tx.send(Ok((n, text))).is_err() {
                        return;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    let _ = tx.send(Err(e));
                    return;
                }
            }
        }
    }
    match source {
        Source::Stdin => pump(io::stdin().lock(), &tx),
        Source::File(f) => pump(BufReader::new(f), &tx),
    }
}

/// Run a batch: every goal from `path` solved from `start`, each chunk with
/// the library's batch solver on all cores ([`solve_many`]).
pub fn run(path: &OsString, start: Pose, units: Units) -> Result<ExitCode> {
    run_chunked(path, |jobs| {
        let goals: Vec<Pose> = jobs.iter().map(|(_, g)| *g).collect();
        solve_many(&start, &goals, units)
            .into_iter()
            .zip(jobs)
            .map(|(r, (n, _))| r.map(|s| json::solution(&s, units, Some(*n))))
            .collect()
    })
}

/// Run a batch with any per-goal answer: `answer(line, goal)` gives the JSON
/// object printed for the goal on input line `line` (an error becomes
/// `{"error": "line N: ...", "line": N}` and makes the exit status 2).
pub fn run_each(
    path: &OsString,
    answer: impl Fn(usize, &Pose) -> Result<serde_json::Value> + Sync,
) -> Result<ExitCode> {
    run_chunked(path, |jobs| jobs.par_iter().map(|(n, g)| answer(*n, g)).collect())
}

/// Run a batch with a per-chunk answer: `answer(jobs)` gets the `(line, goal)`
/// pairs of a chunk and gives one JSON object (or error) per pair, in order.
pub fn run_chunked(
    path: &OsString,
    answer: impl Fn(&[(usize, Pose)]) -> Vec<Result<serde_json::Value>>,
) -> Result<ExitCode> {
    // Fail before reading anything when the answers cannot be written.
    let stdout = match answer_stdout() {
        Ok(s) => s,
        Err(e) => return write_failure(e),
    };
    let source = open(path)?;
    let shown = if path == "-" { "stdin".to_string() } else { path.to_string_lossy().into_owned() };
    let (tx, rx) = mpsc::sync_channel::<Msg>(4 * CHUNK);
    let reader = std::thread::spawn(move || read_lines(source, tx));

    let mut out = io::BufWriter::new(stdout);
    let mut any_failed = false;
    let mut seen_content = false;
    let mut read_error = None;
    let mut write_error = None;
    'outer: while let Ok(first) = rx.recv() {
        // Take the first line, then whatever else is already waiting.
        let mut chunk = Vec::with_capacity(CHUNK);
        let mut pending = Some(first);
        while let Some(msg) = pending.take() {
            match msg {
                Ok(l) => chunk.push(l),
                Err(e) => {
                    read_error = Some(e);
                    break;
                }
            }
            if chunk.len() < CHUNK {
                pending = rx.try_recv().ok();
            }
        }
        // Classify sequentially (the header rule depends on order), solve in parallel.
        let jobs: Vec<(usize, Line)> = chunk
            .into_iter()
            .filter_map(|(n, text)| {
                let line = parse_line(&text, !seen_content);
                match line {
                    Line::Skip => None,
                    Line::Header => {
                        seen_content = true;
                        None
                    }
                    other => {
                        seen_content = true;
                        Some((n, other))
                    }
                }
            })
            .collect();
        let goals: Vec<(usize, Pose)> = jobs
            .iter()
            .filter_map(|(n, line)| match line {
                Line::Goal(g) => Some((*n, *g)),
                _ => None,
            })
            .collect();
        let mut answers = answer(&goals).into_iter();
        let results: Vec<(bool, serde_json::Value)> = jobs
            .iter()
            .map(|(n, line)| match line {
                Line::Goal(_) => match answers.next() {
                    Some(Ok(v)) => (true, v),
                    Some(Err(e)) => (false, json::line_error(*n, &format!("{e:#}"))),
                    None => (false, json::line_error(*n, "no answer")),
                },
                Line::Bad(msg) => (false, json::line_error(*n, msg)),
                Line::Skip | Line::Header => unreachable!("filtered out above"),
            })
            .collect();
        for (ok, v) in &results {
            any_failed |= !ok;
            if let Err(e) = json::write_line(&mut out, v) {
                write_error = Some(e);
                break 'outer;
            }
        }
        if let Err(e) = out.flush() {
            write_error = Some(e);
            break;
        }
        if read_error.is_some() {
            break;
        }
    }
    drop(rx); // unblocks the reader if we stopped early
    if let Err(e) = out.flush() {
        write_error.get_or_insert(e);
    }
    // The reader may be blocked on an interactive stdin after a write error; only join it otherwise.
    if write_error.is_none() {
        let _ = reader.join();
    }
    if let Some(e) = read_error {
        return Err(anyhow!(e).context(format!("reading batch input {shown}")));
    }
    if let Some(e) = write_error {
        return write_failure(e);
    }
    Ok(if any_failed { ExitCode::from(2) } else { ExitCode::SUCCESS })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_goals_and_skips() {
        assert_eq!(parse_line(" 1, -2.5 ,3e-1 ", true), Line::Goal(Pose::new(1.0, -2.5, 0.3)));
        assert_eq!(parse_line("", true), Line::Skip);
        assert_eq!(parse_line("   ", false), Line::Skip);
        assert_eq!(parse_line("# comment", false), Line::Skip);
        assert_eq!(parse_line("x,y,theta", true), Line::Header);
        assert_eq!(parse_line("\u{feff}x, y [m], theta", true), Line::Header);
        assert_eq!(parse_line("\"x\",\"y\",\"theta\"", true), Line::Header);
        assert!(matches!(parse_line("x,y,theta", false), Line::Bad(_)));
    }

    #[test]
    fn bad_lines_say_why() {
        let bad = |s: &str| match parse_line(s, true) {
            Line::Bad(m) => m,
            other => panic!("{s:?} gave {other:?}"),
        };
        assert!(bad("nan,0,0").contains("not a finite"));
        assert!(bad("0,inf,0").contains("not a finite"));
        assert!(bad("0,0,-infinity").contains("theta"));
        assert!(bad("1,2").contains("found 2"));
        assert!(bad("1,2,3,4").contains("found 4"));
        assert!(bad("1,,3").contains("empty"));
        assert!(bad("garbage").contains("found 1"));
        assert!(bad("1,zz,3").contains("cannot parse"));
        assert!(bad(&"9".repeat(500)).len() < 200);
    }
}
