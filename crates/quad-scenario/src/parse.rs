//! The entry points from text: a scenario (through a [`Document`]) and the
//! other documents read with the same error reporting (sweep files).

use serde::de::DeserializeOwned;

use super::classify::{classify, syntax};
use super::document::Document;
use super::error::ScenarioError;
use super::overrides::Override;
use super::schema::Scenario;
use super::spans::Spans;

/// Parses scenario text. `origin` names it in errors (a path or
/// `<string>`). `overrides` are `KEY=VALUE` strings with dotted keys
/// (`vehicle.mass=0.8`, `mission[1].altitude=2`), set in order on the
/// parsed document.
///
/// # Errors
///
/// The first [`ScenarioError`]: syntax, a malformed override, an unknown
/// key, a mistyped value.
pub fn parse(source: &str, origin: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let mut doc = Document::parse(source, origin)?;
    doc.apply(&Override::parse_all(overrides)?)?;
    doc.scenario()
}

/// Parses a document of type `D` (a sweep file) with the same error
/// reporting as scenarios: line, column and dotted key.
///
/// # Errors
///
/// The first [`ScenarioError`].
pub fn parse_document<D: DeserializeOwned>(source: &str, origin: &str) -> Result<D, ScenarioError> {
    let de = toml::Deserializer::parse(source).map_err(|e| syntax(origin, source, &e))?;
    let spans = Spans::of(source);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        classify(origin, Some(&spans), &path, e.into_inner().message())
    })
}

#[cfg(test)]
mod tests {
    //! Errors point at the file, line and column, and name the key; a file
    //! and the same file with a no-op override are refused alike.

    use super::*;

    const HOVER: &str = "name = \"a\"\n[sim]\nduration = 3.0\n\
                         [[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n\
                         [[mission]]\ntype = \"hover\"\nduration = 1.0\n";

    fn refused(source: &str, overrides: &[&str]) -> ScenarioError {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        parse(source, "s.toml", &o).unwrap_err()
    }

    #[test]
    fn unknown_key_names_path_and_nearest() {
        let e = refused("name = \"a\"\n[vehicle]\nmasss = 1.0\n", &[]);
        match &e {
            ScenarioError::UnknownKey {
                key,
                suggestion,
                at,
                ..
            } => {
                assert_eq!(key, "vehicle.masss");
                assert_eq!(suggestion.as_deref(), Some("vehicle.mass"));
                let at = at.as_ref().unwrap();
                assert_eq!((at.line, at.column), (3, 1));
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .starts_with("s.toml:3:1: unknown key `vehicle.masss`"),
            "{e}"
        );
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let e = refused("name = \"a\"\n[sim]\nduration = 1.0.0\n", &[]);
        assert!(
            matches!(&e, ScenarioError::Syntax { at: Some(l), .. } if l.line == 3),
            "{e:?}"
        );
    }

    #[test]
    fn overrides_set_nested_and_indexed_keys() {
        let src = "name = \"a\"\n[[mission]]\ntype = \"takeoff\"\naltitude = 1.0\n";
        let s = parse(
            src,
            "s.toml",
            &[
                "vehicle.mass=0.8".into(),
                "mission[0].altitude=2".into(),
                "sim.seed=7".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.vehicle.mass, Some(0.8));
        match &s.mission[0] {
            crate::schema::SegmentSpec::Takeoff(t) => assert_eq!(t.altitude, 2.0),
            other => panic!("{other:?}"),
        }
        assert_eq!(s.sim.seed, 7);
    }

    #[test]
    fn override_of_unknown_key_is_an_unknown_key_error() {
        let e = refused("name = \"a\"\n", &["vehicle.mas=0.8"]);
        assert!(
            matches!(&e, ScenarioError::UnknownKey { key, at: None, .. } if key == "vehicle.mas"),
            "{e:?}"
        );
    }

    #[test]
    fn malformed_override_is_rejected() {
        let e = refused("name = \"a\"\n", &["vehicle.mass"]);
        assert!(matches!(e, ScenarioError::Override { .. }));
    }

    #[test]
    fn a_segment_lists_only_its_kinds_keys_at_the_key() {
        let e = refused(
            &HOVER.replace("altitude = 1.0", "altitude = 1.0\nduration = 2.0"),
            &[],
        );
        match &e {
            ScenarioError::UnknownKey {
                key, allowed, at, ..
            } => {
                assert_eq!(key, "mission[0].duration");
                assert_eq!(allowed[0], "type");
                assert!(allowed.contains(&"settle_time".to_string()));
                assert!(!allowed.contains(&"duration".to_string()), "{allowed:?}");
                assert_eq!(at.as_ref().map(|l| l.line), Some(7));
            }
            other => panic!("{other:?}"),
        }
        let e = refused(&HOVER.replace("type = \"hover\"", "type = \"hovr\""), &[]);
        assert_eq!(e.key(), Some("mission[1].type"), "{e}");
        assert!(e.to_string().contains("unknown variant `hovr`"), "{e}");
        let e = refused(
            &HOVER.replace("duration = 1.0\n", "duration = \"long\"\n"),
            &[],
        );
        assert_eq!(e.key(), Some("mission[1].duration"), "{e}");
        assert_eq!(e.location().map(|l| l.line), Some(9), "{e}");
        let e = refused(&HOVER.replace("altitude = 1.0\n", ""), &[]);
        assert_eq!(e.key(), Some("mission[0].altitude"), "{e}");
        assert!(
            e.to_string().contains("required for a `takeoff` segment"),
            "{e}"
        );
        let e = refused(&HOVER.replace("type = \"takeoff\"\n", ""), &[]);
        assert_eq!(e.key(), Some("mission[0].type"), "{e}");
    }

    #[test]
    fn a_file_and_the_file_with_a_no_op_set_give_the_same_answer() {
        for bad in [
            // An array longer than its key's.
            HOVER.replace(
                "[sim]\n",
                "[wind]\nmean = [3.0, 0.0, 0.0, \"junk\"]\n[sim]\n",
            ),
            // An integer beyond TOML's range.
            HOVER.replace(
                "duration = 3.0",
                "duration = 3.0\nseed = 18446744073709551615",
            ),
            HOVER.replace("type = \"hover\"", "type = \"hoverr\""),
            HOVER.replace("[sim]\n", "[controller]\nkind = \"lqr\"\n[sim]\n"),
        ] {
            let alone = refused(&bad, &[]).to_string();
            let with_set = refused(&bad, &["sim.duration=3.0"]).to_string();
            assert_eq!(alone, with_set);
            assert!(alone.starts_with("s.toml:"), "{alone}");
        }
        // And a good file is accepted both ways.
        assert_eq!(
            parse(HOVER, "s.toml", &[]).unwrap(),
            parse(HOVER, "s.toml", &["sim.duration=3.0".into()]).unwrap()
        );
    }

    #[test]
    fn the_controller_is_chosen_by_kind() {
        let s = parse(
            &HOVER.replace(
                "[sim]\n",
                "[controller]\nkind = \"smc\"\npreset = \"paper\"\n[sim]\n",
            ),
            "s.toml",
            &[],
        )
        .unwrap();
        assert_eq!(
            s.controller.kind(),
            quad_sim::controller::ControllerKind::Smc
        );
        let e = refused(
            &HOVER.replace("[sim]\n", "[controller]\nkind = \"lqr\"\n[sim]\n"),
            &[],
        );
        assert_eq!(e.key(), Some("controller.kind"), "{e}");
        assert!(
            e.to_string()
                .contains("expected one of `smc`, `pid`, `se3`"),
            "{e}"
        );
        let e = refused(
            &HOVER.replace("[sim]\n", "[controller]\npresett = \"paper\"\n[sim]\n"),
            &[],
        );
        assert!(
            matches!(&e, ScenarioError::UnknownKey { allowed, suggestion: Some(s), .. }
                if allowed[0] == "kind" && s == "controller.preset"),
            "{e:?}"
        );
    }
}
