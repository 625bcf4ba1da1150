//! Synthesis tables: grid, file format, builder and lookup.
