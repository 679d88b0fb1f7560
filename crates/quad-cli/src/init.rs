//! `quad init`: writes the commented starter scenario
//! (`scenarios/starter.toml`, embedded) under a new name.

use std::io;
use std::path::PathBuf;

use quad_sim::controller::ControllerKind;

use crate::Verdict;
use crate::cli::InitArgs;
use crate::error::CliError;
use crate::template::Template;

/// The starter scenario; its `name = "starter"` line is replaced, and its
/// `[controller]` section (up to `[initial]`) for another `--controller`.
pub const TEMPLATE: &str = include_str!("../../../scenarios/starter.toml");

/// The `[controller]` section of `kind`: every key, commented out, at its
/// default value; `None` for `"smc"`, whose section the starter holds. Each
/// kind's spec holds its own (quad-scenario's `STARTER`, generated from the
/// one controller list), so a new kind brings its section with it.
fn controller_section(kind: ControllerKind) -> Option<&'static str> {
    quad_scenario::controller::starter_section(kind)
}

/// Where the starter's `[controller]` section begins and ends.
const CONTROLLER_START: &str = "[controller]\n";
const CONTROLLER_END: &str = "[initial]\n";

const NAME_LINE: &str = "name = \"starter\"";

/// `quad init`.
///
/// # Errors
///
/// [`CliError::InitExists`] when the file exists and `--force` is not given,
/// [`CliError::InitName`] for a name that cannot name the output folder,
/// [`CliError::InitWrite`] when the file cannot be written.
pub fn init(args: &InitArgs) -> Result<Verdict, CliError> {
    if args.list {
        let mut text = String::from("quad init NAME --template TEMPLATE [--controller KIND]:\n");
        for t in Template::ALL {
            text.push_str(&format!("  {:<11} {}\n", t.name(), t.about()));
        }
        crate::stdout::print(&text)?;
        return Ok(Verdict::Success);
    }
    let (path, name) = target(&args.name)?;
    let text = args.template.apply(&starter_for(&name, args.controller));
    // `--template sweep`: NAME-sweep.toml beside NAME.toml, over it.
    let sweep = args
        .template
        .sweep(&format!("{name}-sweep"), &format!("{name}.toml"));
    let sweep_path = path.with_file_name(format!("{name}-sweep.toml"));
    let existed = std::fs::symlink_metadata(&path).is_ok();
    if existed && !args.force {
        return Err(CliError::InitExists { path });
    }
    if sweep.is_some() && std::fs::symlink_metadata(&sweep_path).is_ok() && !args.force {
        return Err(CliError::InitExists { path: sweep_path });
    }
    if let Some(sweep) = &sweep {
        write(&sweep_path, sweep)?;
    }
    // NOTE: written to a temporary file and renamed into place (removed by
    // the signal handler if interrupted), so the file is never half
    // written; and removed again when the message saying so cannot be
    // written (`quad init NAME >/dev/full` is exit 2 and leaves nothing).
    write(&path, &text)?;
    let said = crate::stdout::print(&match &sweep {
        None => format!(
            "wrote {0}\nnext: quad check {0} && quad run {0}\n",
            path.display()
        ),
        Some(_) => format!(
            "wrote {0} and {1}\nnext: quad run {0} && quad sweep {1}\n",
            path.display(),
            sweep_path.display()
        ),
    });
    if said.is_err() && !existed {
        let _ = std::fs::remove_file(&path);
        if sweep.is_some() {
            let _ = std::fs::remove_file(&sweep_path);
        }
    }
    said?;
    Ok(Verdict::Success)
}

/// Writes `text` to `path`, atomically.
fn write(path: &std::path::Path, text: &str) -> Result<(), CliError> {
    quad_output::atomic::write_atomically_with(path, |w| w.write_all(text.as_bytes())).map_err(
        |e| match e {
            quad_output::OutputError::Io { source, .. } => CliError::InitWrite {
                path: path.to_owned(),
                source,
            },
            other => CliError::InitWrite {
                path: path.to_owned(),
                source: io::Error::other(other.to_string()),
            },
        },
    )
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

/// The template with `name` substituted (quoted as a TOML string) and the
/// `[controller]` section of `kind`.
pub fn starter_for(name: &str, kind: ControllerKind) -> String {
    let quoted = toml::Value::String(name.to_string()).to_string();
    let text = TEMPLATE.replacen(NAME_LINE, &format!("name = {quoted}"), 1);
    let Some(section) = controller_section(kind) else {
        return text;
    };
    let start = text
        .find(CONTROLLER_START)
        .expect("the starter has [controller]");
    let end = text
        .find(CONTROLLER_END)
        .expect("the starter has [initial]");
    format!("{}{section}\n{}", &text[..start], &text[end..])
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
            let table: toml::Table =
                toml::from_str(&starter_for(name, ControllerKind::Smc)).unwrap();
            assert_eq!(table["name"].as_str(), Some(name));
        }
    }

    #[test]
    fn each_kind_gets_its_own_controller_section_and_nothing_else_changes() {
        let smc = starter_for("x", ControllerKind::Smc);
        for kind in ControllerKind::ALL {
            let text = starter_for("x", kind);
            let table: toml::Table = toml::from_str(&text).unwrap();
            let controller = table["controller"].as_table().unwrap();
            let written = controller.get("kind").and_then(|k| k.as_str());
            assert_eq!(written.unwrap_or("smc"), kind.name());
            // The sections outside [controller] are the starter's.
            let tail = |t: &str| t[t.find(CONTROLLER_END).unwrap()..].to_string();
            assert_eq!(tail(&text), tail(&smc));
            assert_eq!(
                text[..text.find(CONTROLLER_START).unwrap()],
                smc[..smc.find(CONTROLLER_START).unwrap()]
            );
        }
    }

    /// `text` with every commented `# key = value` line of its
    /// `[controller]` sections uncommented.
    fn uncommented(text: &str) -> String {
        let start = text.find(CONTROLLER_START).unwrap();
        let end = text.find(CONTROLLER_END).unwrap();
        let section: Vec<String> = text[start..end]
            .lines()
            .map(|l| match l.strip_prefix("# ") {
                Some(rest)
                    if rest.split_once(" = ").is_some_and(|(k, _)| {
                        k.chars().all(|c| c.is_ascii_lowercase() || c == '_')
                    }) =>
                {
                    rest.to_string()
                }
                _ => l.to_string(),
            })
            .collect();
        format!("{}{}\n{}", &text[..start], section.join("\n"), &text[end..])
    }

    #[test]
    fn the_commented_values_of_each_controller_section_are_its_defaults() {
        use quad_scenario::Document;
        for kind in ControllerKind::ALL {
            if controller_section(kind).is_none() {
                continue; // the starter's own section (tested with it)
            }
            let text = starter_for("x", kind);
            let on = uncommented(&text);
            assert!(on.lines().count() == text.lines().count() && on != text);
            let plan = |t: &str| Document::parse(t, "x.toml").and_then(|d| d.plan()).unwrap();
            // The model's keys are the plant's values: only they may differ.
            let (a, b) = (plan(&text).setup.controller, plan(&on).setup.controller);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{}", kind.name());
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
