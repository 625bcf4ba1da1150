//! The CLI's integration tests, in one binary (one link instead of four):
//! the subcommands end to end, the table subcommands, bad input and faults,
//! the boundaries of issue 28 (output paths, closed stdout, messages), and
//! the pinned pictures. (`cli_gpu` has its own harness.)

mod bounds;
mod cli;
mod cli_table;
mod commands;
mod common;
mod compare;
mod explore;
mod hardening;
mod lattice;
mod plot;
mod stream;
