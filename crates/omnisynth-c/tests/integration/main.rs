//! The C ABI's Rust-side tests, in one binary: the ABI called as C would
//! call it, and the committed header against cbindgen's.

mod abi;
mod header;
