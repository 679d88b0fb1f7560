//! No tracked file names a path of one machine: a venv or a file a doc or
//! a script names lives in the checkout (relative to it) or in a system
//! location, never under a user's or a workplace's own folders.

use std::path::Path;
use std::process::Command;

/// Top-level folders whose contents belong to one machine or one user
/// (named without their slashes, so this file names no such path itself).
const MACHINE_ROOTS: [&str; 5] = ["home", "root", "work", "Users", "mnt"];

#[test]
fn no_tracked_file_names_a_path_of_one_machine() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(&root)
        .output()
        .expect("git runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let roots: Vec<String> = MACHINE_ROOTS.iter().map(|r| format!("/{r}/")).collect();
    let mut found = Vec::new();
    for file in out.stdout.split(|&b| b == 0).filter(|f| !f.is_empty()) {
        let name = String::from_utf8_lossy(file);
        if name == "Cargo.lock" || name.ends_with("/Cargo.lock") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(root.join(&*name)) else {
            continue; // not text
        };
        for (n, line) in text.lines().enumerate() {
            for machine in &roots {
                let mut rest = line;
                while let Some(at) = rest.find(machine) {
                    // A path starts the line or follows a space, a quote,
                    // `(`, `=` or a backtick: `a/home/b` is not one.
                    let before = rest[..at].chars().next_back();
                    if before.is_none_or(|c| c.is_whitespace() || "\"'(=`".contains(c)) {
                        found.push(format!("{name}:{}: {}", n + 1, line.trim()));
                    }
                    rest = &rest[at + machine.len()..];
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "paths of one machine:\n{}",
        found.join("\n")
    );
}
