//! The CLI's integration tests, in one binary (one link instead of four):
//! the subcommands end to end, the table subcommands, bad input and faults,
//! and the pinned pictures. (`cli_gpu` has its own harness.)

mod cli;
mod cli_table;
mod commands;
mod explore;
mod hardening;
mod lattice;
mod plot;
