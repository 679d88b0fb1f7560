//! The CLI and the Python module build the crates they share with one
//! feature set (issue 32, item 1), so that the wheel's build after the
//! CLI's reuses them: read from `cargo tree`, package by package. A
//! difference names the crate and both feature lists; the fix is the
//! missing features in crates/quad-workspace-hack/Cargo.toml.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// `{package version: {feature lists}}` of `package`'s build graph (its
/// normal and build dependencies for this host's target): a package built
/// for the host (a build script's or a proc-macro's dependency) and for the
/// target with different features has two lists.
fn features(package: &str) -> BTreeMap<String, BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["tree", "--quiet", "--offline", "--locked", "-p", package])
        .args(["-e", "normal,build", "--prefix", "none", "-f", "{p}|{f}"])
        .current_dir(&root)
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Some((p, f)) = line.trim_end_matches(" (*)").split_once('|') else {
            continue;
        };
        let p = p.trim_end_matches(" (proc-macro)").to_string();
        map.entry(p).or_default().insert(f.to_string());
    }
    map
}

#[test]
fn the_cli_and_the_python_module_build_their_shared_crates_alike() {
    let (cli, py) = (features("quad-cli"), features("quad-py"));
    let shared: Vec<&String> = cli.keys().filter(|p| py.contains_key(*p)).collect();
    assert!(shared.len() > 50, "{} shared crates", shared.len());
    let differ: Vec<String> = shared
        .iter()
        .filter(|p| cli[**p] != py[**p])
        .map(|p| format!("{p}: quad-cli {:?}, quad-py {:?}", cli[*p], py[*p]))
        .collect();
    assert!(
        differ.is_empty(),
        "the two front ends build these shared crates with different features \
         (add the union to crates/quad-workspace-hack/Cargo.toml):\n{}",
        differ.join("\n")
    );
}
