//! The workspace as ARCHITECTURE.md draws it: its crates in layers, each
//! depending only on the layers below, read from `cargo metadata`.

mod layers;
