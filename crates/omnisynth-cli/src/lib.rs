//! The pictures behind `omnisynth plot`, as a library for the binary and its
//! tests: the optimal path as SVG ([`plot::path_svg`]) and the synthesis map
//! as PNG ([`plot::map_png`]).
//!
//! The command-line reference is this crate's `README.md` (every subcommand,
//! flag, JSON output and exit status) and, in short, `omnisynth --help`.
#![deny(missing_docs)]

pub mod plot;
