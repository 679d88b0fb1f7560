//! No code: a dependency of quad-cli and quad-py that gives the crates
//! they share one feature set (see its Cargo.toml), so that building one
//! after the other compiles the shared crates once.
#![no_std]
