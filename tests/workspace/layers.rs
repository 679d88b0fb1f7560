//! ARCHITECTURE.md's "Layers" list is the rule Cargo keeps: every normal or
//! build dependency of a workspace crate on another lies in a lower layer,
//! every workspace crate is in the list, and the RL env links no file
//! writer (mcap, zstd, lz4).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The layers of ARCHITECTURE.md, lowest first: the numbered lines between
/// its `<!-- layers: begin ... -->` and `<!-- layers: end -->` markers, each
/// `N. crate, crate, ...` (crate names in backticks).
fn documented_layers() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let begin = text
        .find("<!-- layers: begin")
        .expect("ARCHITECTURE.md has the layers");
    let end = text.find("<!-- layers: end -->").expect("the layers end");
    text[begin..end]
        .lines()
        .filter_map(|line| {
            let (number, rest) = line.trim().split_once(". ")?;
            number.parse::<usize>().ok()?;
            let names: Vec<String> = rest
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_owned)
                .collect();
            (!names.is_empty()).then_some(names)
        })
        .collect()
}

fn metadata() -> Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1"])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Each workspace package's name and its (name, kind) dependencies, kind
/// `None` for a normal one.
fn workspace_deps(meta: &Value) -> BTreeMap<String, Vec<(String, Option<String>)>> {
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| members.contains(p["id"].as_str().unwrap()))
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| {
                    (
                        d["name"].as_str().unwrap().to_owned(),
                        d["kind"].as_str().map(str::to_owned),
                    )
                })
                .collect();
            (p["name"].as_str().unwrap().to_owned(), deps)
        })
        .collect()
}

#[test]
fn no_crate_depends_on_a_layer_above_its_own() {
    let layers = documented_layers();
    assert!(layers.len() >= 5, "{layers:?}");
    let layer_of: BTreeMap<&str, usize> = layers
        .iter()
        .enumerate()
        .flat_map(|(i, names)| names.iter().map(move |n| (n.as_str(), i)))
        .collect();
    let meta = metadata();
    let deps = workspace_deps(&meta);
    let listed: BTreeSet<&str> = layer_of.keys().copied().collect();
    let members: BTreeSet<&str> = deps.keys().map(String::as_str).collect();
    assert_eq!(
        listed, members,
        "ARCHITECTURE.md's layers list every workspace crate, once"
    );
    let mut upward = Vec::new();
    for (name, list) in &deps {
        let own = layer_of[name.as_str()];
        for (dep, kind) in list {
            // Dev-dependencies only build a crate's own tests and benches.
            if kind.as_deref() == Some("dev") {
                continue;
            }
            if let Some(&theirs) = layer_of.get(dep.as_str()) {
                if theirs >= own {
                    upward.push(format!("{name} (layer {own}) -> {dep} (layer {theirs})"));
                }
            }
        }
    }
    assert!(
        upward.is_empty(),
        "dependencies that do not run downward:\n{}",
        upward.join("\n")
    );
}

/// The packages `package` links: its normal and build dependencies,
/// transitively, from the resolved graph.
fn linked(meta: &Value, package: &str) -> BTreeSet<String> {
    let name_of = |id: &str| -> String {
        meta["packages"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["id"] == id)
            .map(|p| p["name"].as_str().unwrap().to_owned())
            .unwrap()
    };
    let nodes = meta["resolve"]["nodes"].as_array().unwrap();
    let start = nodes
        .iter()
        .find(|n| name_of(n["id"].as_str().unwrap()) == package)
        .unwrap()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    let mut seen = BTreeSet::new();
    let mut todo = vec![start];
    while let Some(id) = todo.pop() {
        if !seen.insert(id.clone()) {
            continue;
        }
        let node = nodes.iter().find(|n| n["id"] == id.as_str()).unwrap();
        for dep in node["deps"].as_array().unwrap() {
            let normal = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].as_str() != Some("dev"));
            if normal {
                todo.push(dep["pkg"].as_str().unwrap().to_owned());
            }
        }
    }
    seen.iter().map(|id| name_of(id)).collect()
}

#[test]
fn the_rl_env_links_no_file_writer() {
    let meta = metadata();
    let linked = linked(&meta, "quad-env");
    assert!(linked.contains("quad-sim"), "{linked:?}");
    for writer in ["mcap", "zstd", "zstd-sys", "lz4", "lz4-sys", "quad-output"] {
        assert!(!linked.contains(writer), "quad-env links {writer}");
    }
}
