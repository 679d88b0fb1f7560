//! Cross-crate tests of quadsim live in `closed_loop/`; this library is empty.
