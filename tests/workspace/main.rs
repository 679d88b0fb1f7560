//! The workspace as ARCHITECTURE.md draws it: its crates in layers, each
//! depending only on the layers below, read from `cargo metadata`; and its
//! tracked files free of paths of one machine.

mod layers;
mod paths;
