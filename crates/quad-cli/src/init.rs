//! `quad init`: writes the commented starter scenario
//! (`scenarios/starter.toml`, embedded) under a new name.

use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::PathBuf;

use crate::Verdict;
use crate::cli::InitArgs;
use crate::error::CliError;

/// The starter scenario; its `name = "starter"` line is replaced.
pub const TEMPLATE: &str = include_str!("../../../scenarios/starter.toml");

const NAME_LINE: &str = "name = \"starter\"";

/// `quad init`.
///
/// # Errors
///
/// [`CliError::InitExists`] when the file exists and `--force` is not given,
/// [`CliError::InitName`] for a name that cannot name the output folder,
/// [`CliError::InitWrite`] when the file cannot be written.
pub fn init(args: &InitArgs) -> Result<Verdict, CliError> {
    let (path, name) = target(&args.name)?;
    let text = starter(&name);
    let mut options = OpenOptions::new();
    options.write(true);
    if args.force {
        options.create(true).truncate(true);
    } else {
        options.create_new(true);
    }
    let write = |mut file: std::fs::File| {
        file.write_all(text.as_bytes())
            .and_then(|()| file.sync_all())
    };
    match options.open(&path).and_then(write) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            return Err(CliError::InitExists { path });
        }
        Err(source) => return Err(CliError::InitWrite { path, source }),
    }
    println!("wrote {}", path.display());
    println!("next: quad check {0} && quad run {0}", path.display());
    Ok(Verdict::Success)
}

/// The file to write and the scenario name: `hover` → `hover.toml`, `hover`;
/// `dir/hover.toml` → itself, `hover`.
fn target(arg: &str) -> Result<(PathBuf, String), CliError> {
    let bad = |reason| CliError::InitName {
        name: arg.to_string(),
        reason,
    };
    let path = if arg.ends_with(".toml") {
        PathBuf::from(arg)
    } else {
        PathBuf::from(format!("{arg}.toml"))
    };
    let file = path
        .file_name()
        .and_then(|s| s.to_str())
        .ok_or_else(|| bad("it has no file name"))?;
    let stem = file.strip_suffix(".toml").unwrap_or(file);
    if stem.trim().is_empty() || stem.ends_with('.') {
        return Err(bad("it has no file name"));
    }
    let name = stem.to_string();
    Ok((path, name))
}

/// The template with `name` substituted (quoted as a TOML string).
pub fn starter(name: &str) -> String {
    let quoted = toml::Value::String(name.to_string()).to_string();
    TEMPLATE.replacen(NAME_LINE, &format!("name = {quoted}"), 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_has_the_name_line() {
        assert!(
            TEMPLATE.lines().any(|l| l.starts_with(NAME_LINE)),
            "scenarios/starter.toml must have `{NAME_LINE}`"
        );
    }

    #[test]
    fn name_is_substituted_and_quoted() {
        for name in ["hover", "my \"hover\"", "it's"] {
            let table: toml::Table = toml::from_str(&starter(name)).unwrap();
            assert_eq!(table["name"].as_str(), Some(name));
        }
    }

    #[test]
    fn target_adds_the_extension_once() {
        assert_eq!(
            target("hover").unwrap(),
            (PathBuf::from("hover.toml"), "hover".into())
        );
        assert_eq!(
            target("d/hover.toml").unwrap(),
            (PathBuf::from("d/hover.toml"), "hover".into())
        );
        assert!(target(".toml").is_err());
    }
}
