//! Developer aids of the omnisynth workspace, one binary each (run with
//! `cargo run --release -p omnisynth-tools --bin NAME -- ARGS`):
//!
//! * `diagnose_goal X Y THETA` — every candidate family's answer at one goal;
//! * `oracle_report [CSV]` — the solver against the reference goals;
//! * `family_extent` — how far from the start each family is optimal on the
//!   default table's nodes;
//! * `sweep`, `tiny_sweep` — seeded sweeps of goals (scale × heading) with
//!   their bounds, reversal and endpoint checks;
//! * `seeded_profile` — where `Table::solve`'s time goes, per family;
//! * `gen_atlas` — regenerates `tables/atlas.bin` (checked against a fresh
//!   build by the tests).
//!
//! They use the library's `internal` module, which is outside semver.
