//! The build script of both firmware images (firmware/Cargo.toml and
//! firmware/pil/Cargo.toml point `build` here): puts the package's own
//! memory.x, next to its Cargo.toml, where the linker (cortex-m-rt's
//! link.x) finds it. Cargo runs a build script in its package's folder,
//! so each image gets its board's memory map.

use std::{env, fs, path::PathBuf};

// NOTE: `pub`: firmware/pil's build script calls it as a module.
pub fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR is set by cargo"));
    fs::copy("memory.x", out.join("memory.x")).expect("memory.x is next to Cargo.toml");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
}
