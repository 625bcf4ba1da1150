//! The library's integration tests, in one binary (one link instead of ten).
//! Each module is one subject; `common` holds their shared helpers.

mod common;

mod atlas;
mod commands;
mod compare;
mod degenerate;
mod facts;
mod layouts;
mod lean;
mod oracle;
mod properties;
mod robot;
mod rotations;
mod table_build;
mod table_cells;
mod table_format;
mod table_layouts;
mod table_lookup;
mod table_stream;
mod tiny_goals;
