//! The workspace as ARCHITECTURE.md draws it: its crates in layers, each
//! depending only on the layers below, read from `cargo metadata`; its
//! tracked files free of paths of one machine; and the pages generated
//! from its code (docs/control-law.md's gains tables).

mod features;
mod layers;
mod paths;
mod smc_gains;
