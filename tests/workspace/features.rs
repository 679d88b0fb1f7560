//! The CLI and the Python module build the crates they share with one
//! feature set (issue 32, item 1), so that the wheel's build after the
//! CLI's reuses them: read from `cargo tree`, package by package. A
//! difference names the crate and both feature lists; the fix is the
//! missing features in crates/quad-workspace-hack/Cargo.toml.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// `{package version: "[features]"}` of `package`'s build graph (its normal
/// and build dependencies, host and target), for this host's target.
fn features(package: &str) -> BTreeMap<String, String> {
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
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let (p, f) = l.trim_end_matches(" (*)").split_once('|')?;
            let p = p.trim_end_matches(" (proc-macro)");
            Some((p.to_string(), f.trim_end_matches(" (*)").to_string()))
        })
        .collect()
}

#[test]
fn the_cli_and_the_python_module_build_their_shared_crates_alike() {
    let (cli, py) = (features("quad-cli"), features("quad-py"));
    let shared: Vec<&String> = cli.keys().filter(|p| py.contains_key(*p)).collect();
    assert!(shared.len() > 50, "{} shared crates", shared.len());
    let differ: Vec<String> = shared
        .iter()
        .filter(|p| cli[**p] != py[**p])
        .map(|p| format!("{p}: quad-cli [{}], quad-py [{}]", cli[*p], py[*p]))
        .collect();
    assert!(
        differ.is_empty(),
        "the two front ends build these shared crates with different features \
         (add the union to crates/quad-workspace-hack/Cargo.toml):\n{}",
        differ.join("\n")
    );
}
