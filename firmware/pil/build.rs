//! The board image's build script: firmware/support's (the package's
//! memory.x for the linker), and the linker's build id: `--build-id=sha1`
//! hashes the linked file into a GNU note, which memory.x keeps in flash.
//! The board reports it in its hello, and the host refuses an image whose
//! content no longer hashes to it (issue 28, item 12; quad-pil-host's
//! `image` module).

#[path = "../support/build_memory_x.rs"]
mod memory_x;

fn main() {
    memory_x::main();
    println!("cargo:rustc-link-arg-bins=--build-id=sha1");
}
