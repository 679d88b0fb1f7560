//! The vehicle library: one TOML file per preset under
//! `crates/quad-scenario/presets/`, embedded in the binary (and so in the
//! CLI and the Python wheel). Each file has a `[preset]` table (`name`,
//! `summary`), a `[vehicle]` table that sets every key of a scenario's
//! `[vehicle]` (`motor_time_constant_falling` only where the motors are
//! asymmetric), and a `[source]` table with the source of every one of
//! them. A file loads only if it is complete, every key has a source, and
//! its parameters pass quad-model's consistency checks (hover rotor speed
//! within the limits, thrust-to-weight above 1, the inertia's triangle
//! inequality, positive time constants). docs/vehicles.md lists the values
//! with their sources and the choices between sources.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use nalgebra::Vector3;
use quad_model::Params;
use serde::Deserialize;

use crate::schema::Vehicle;

/// The preset a scenario without `vehicle.preset` flies.
pub const DEFAULT: &str = "paper";

/// The shipped files, `(file name, text)`, in the order `quad presets`
/// lists them.
const FILES: [(&str, &str); 6] = [
    ("paper.toml", include_str!("../presets/paper.toml")),
    ("os4.toml", include_str!("../presets/os4.toml")),
    (
        "crazyflie-2.1.toml",
        include_str!("../presets/crazyflie-2.1.toml"),
    ),
    (
        "crazyflie-2.1-brushless.toml",
        include_str!("../presets/crazyflie-2.1-brushless.toml"),
    ),
    (
        "hummingbird.toml",
        include_str!("../presets/hummingbird.toml"),
    ),
    ("x500.toml", include_str!("../presets/x500.toml")),
];

/// Every key of `[vehicle]` but `preset`, in the schema's order; each
/// preset sets all of them but [`OPTIONAL_KEYS`].
pub const KEYS: [&str; 22] = [
    "mass",
    "gravity",
    "arm_length",
    "inertia",
    "rotor_inertia",
    "thrust_coefficient",
    "torque_coefficient",
    "rotor_speed_min",
    "rotor_speed_max",
    "motor_time_constant",
    "motor_time_constant_falling",
    "drag_coefficient",
    "drag_area",
    "air_density",
    "rotor_radius",
    "ground_effect",
    "ground_effect_max_gain",
    "rotor_drag_coefficient",
    "rotor_inflow_coefficient",
    "translational_lift_coefficient",
    "flapping_coefficient",
    "parasitic_drag",
];

/// The keys a preset may leave out: absent, the falling motor time constant
/// is the rising one.
pub const OPTIONAL_KEYS: [&str; 1] = ["motor_time_constant_falling"];

/// One vehicle of the library.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// Its name, `vehicle.preset = "NAME"`.
    pub name: String,
    /// One line: what it is and where its numbers come from.
    pub summary: String,
    /// The file's `[vehicle]` table.
    pub vehicle: Vehicle,
    /// The plant's parameters, validated.
    pub params: Params,
    /// `(key, source)` for every key the file sets, in [`KEYS`]' order.
    pub sources: Vec<(&'static str, String)>,
}

impl Preset {
    /// Thrust-to-weight ratio, `4 b ω_max² / (m g)`.
    pub fn thrust_to_weight(&self) -> f64 {
        let p = &self.params;
        4.0 * p.thrust_coefficient * p.rotor_speed_max * p.rotor_speed_max / (p.mass * p.gravity)
    }

    /// The value of `key` as the file sets it, numbers in their shortest
    /// form (`3.13e-5`, `0.65`).
    pub fn value(&self, key: &str) -> Option<String> {
        let table = toml::Table::try_from(&self.vehicle).ok()?;
        table.get(key).map(show)
    }
}

/// A TOML value for the docs: floats below 1e-3 in exponent form.
fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) if *x != 0.0 && x.abs() < 1e-3 => format!("{x:e}"),
        toml::Value::Float(x) => format!("{x:?}"),
        toml::Value::Array(a) => format!("[{}]", a.iter().map(show).collect::<Vec<_>>().join(", ")),
        other => other.to_string(),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    preset: Meta,
    vehicle: toml::Table,
    source: BTreeMap<String, String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    name: String,
    summary: String,
}

/// Reads one preset file (`file` names it in the messages).
///
/// # Errors
///
/// What is wrong, naming the file and the key: a TOML or schema error, a
/// key without a source (or a source without a key), a missing key, or a
/// consistency check the parameters fail.
pub fn parse(file: &str, text: &str) -> Result<Preset, String> {
    let f: File = toml::from_str(text).map_err(|e| format!("preset file {file}: {e}"))?;
    let name = f.preset.name;
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '.')
    {
        return Err(format!(
            "preset file {file}: `preset.name` = {name:?} must be lowercase letters, digits, `-` and `.`"
        ));
    }
    if f.vehicle.contains_key("preset") {
        return Err(format!(
            "preset file {file}: `vehicle.preset` is not allowed in a preset (a preset names no other)"
        ));
    }
    let vehicle: Vehicle = f
        .vehicle
        .clone()
        .try_into()
        .map_err(|e| format!("preset file {file}: [vehicle]: {e}"))?;
    let mut sources = Vec::new();
    for key in KEYS {
        let set = f.vehicle.contains_key(key);
        if !set && !OPTIONAL_KEYS.contains(&key) {
            return Err(format!(
                "preset file {file}: `vehicle.{key}` is missing: a preset sets every key of [vehicle]"
            ));
        }
        match (set, f.source.get(key)) {
            (true, Some(s)) if !s.trim().is_empty() => sources.push((key, s.clone())),
            (true, _) => {
                return Err(format!(
                    "preset file {file}: `vehicle.{key}` has no source: add `{key} = \"...\"` to [source] (repo and path, or a citation)"
                ));
            }
            (false, Some(_)) => {
                return Err(format!(
                    "preset file {file}: `source.{key}` names a key the preset does not set"
                ));
            }
            (false, None) => {}
        }
    }
    if let Some(k) = f.source.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(format!(
            "preset file {file}: `source.{k}` is not a key of [vehicle]"
        ));
    }
    let mut params = Params::paper();
    apply(&mut params, &vehicle);
    params.validate().map_err(|e| {
        let (field, _) = param_field(&e);
        format!(
            "preset file {file} is inconsistent: `vehicle.{}`: {e}",
            toml_field(field)
        )
    })?;
    Ok(Preset {
        name,
        summary: f.preset.summary,
        vehicle,
        params,
        sources,
    })
}

/// Sets the fields of `p` that `v` sets. `motor_time_constant` alone
/// makes the motors symmetric; `motor_time_constant_falling` then sets the
/// falling one.
pub fn apply(p: &mut Params, v: &Vehicle) {
    macro_rules! set {
        ($($field:ident),*) => { $( if let Some(x) = v.$field { p.$field = x.into(); } )* };
    }
    set!(
        mass,
        gravity,
        arm_length,
        rotor_inertia,
        thrust_coefficient,
        torque_coefficient,
        rotor_speed_min,
        rotor_speed_max,
        drag_area,
        air_density,
        rotor_radius,
        ground_effect,
        ground_effect_max_gain,
        rotor_drag_coefficient,
        rotor_inflow_coefficient,
        translational_lift_coefficient,
        flapping_coefficient
    );
    if let Some(t) = v.motor_time_constant {
        p.motor_time_constant = t;
        p.motor_time_constant_falling = None;
    }
    if let Some(t) = v.motor_time_constant_falling {
        p.motor_time_constant_falling = Some(t);
    }
    if let Some(i) = v.inertia {
        p.inertia = Vector3::from(i);
    }
    if let Some(c) = v.drag_coefficient {
        p.drag_coefficient = Vector3::from(c);
    }
    if let Some(c) = v.parasitic_drag {
        p.parasitic_drag = Vector3::from(c);
    }
}

/// The field a [`ParamError`] names and its value.
pub(crate) fn param_field(e: &quad_model::ParamError) -> (&'static str, f64) {
    use quad_model::ParamError;
    match *e {
        ParamError::NotFinite { field, value }
        | ParamError::OutOfRange { field, value, .. }
        | ParamError::Inconsistent { field, value, .. }
        | ParamError::InvalidState { field, value, .. } => (field, value),
        _ => ("", f64::NAN),
    }
}

/// Maps a library field name (`inertia.x`) to its TOML form (`inertia[0]`).
pub(crate) fn toml_field(field: &str) -> String {
    field
        .replace(".x", "[0]")
        .replace(".y", "[1]")
        .replace(".z", "[2]")
}

/// Every shipped file, read once: its file name and the preset or why it
/// was refused.
fn library() -> &'static [(&'static str, Result<Preset, String>)] {
    static LIBRARY: OnceLock<Vec<(&'static str, Result<Preset, String>)>> = OnceLock::new();
    LIBRARY.get_or_init(|| {
        FILES
            .iter()
            .map(|&(file, text)| {
                let preset = parse(file, text).and_then(|p| {
                    if format!("{}.toml", p.name) == file {
                        Ok(p)
                    } else {
                        Err(format!(
                            "preset file {file}: its name `{}` must be its file's name",
                            p.name
                        ))
                    }
                });
                (file, preset)
            })
            .collect()
    })
}

/// The presets of the library that load (every shipped one, as the tests
/// check), in `quad presets`' order.
pub fn presets() -> Vec<&'static Preset> {
    library()
        .iter()
        .filter_map(|(_, p)| p.as_ref().ok())
        .collect()
}

/// The names of the library's presets.
pub fn names() -> Vec<&'static str> {
    FILES
        .iter()
        .map(|(f, _)| f.trim_end_matches(".toml"))
        .collect()
}

/// The preset called `name`.
///
/// # Errors
///
/// An unknown name: the known ones, with the nearest as a did-you-mean; a
/// shipped file that does not load: why.
pub fn find(name: &str) -> Result<&'static Preset, String> {
    for (file, preset) in library() {
        if file.trim_end_matches(".toml") == name {
            return preset.as_ref().map_err(Clone::clone);
        }
    }
    let known: Vec<String> = names().iter().map(|n| n.to_string()).collect();
    let list = known
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let hint = crate::classify::nearest(name, &known)
        .map(|n| format!("did you mean `{n}`? "))
        .unwrap_or_default();
    Err(format!(
        "is not a vehicle of the library: {hint}the presets are {list} (`quad presets` lists them with their key figures)"
    ))
}

/// The unit of each of [`KEYS`], as docs/vehicles.md writes it.
pub fn unit(key: &str) -> &'static str {
    match key {
        "mass" => "kg",
        "gravity" => "m/s²",
        "arm_length" | "rotor_radius" => "m",
        "inertia" | "rotor_inertia" => "kg·m²",
        "thrust_coefficient" => "N·s²",
        "torque_coefficient" => "N·m·s²",
        "rotor_speed_min" | "rotor_speed_max" => "rad/s",
        "motor_time_constant" | "motor_time_constant_falling" => "s",
        "drag_area" => "m²",
        "air_density" => "kg/m³",
        "rotor_drag_coefficient" | "rotor_inflow_coefficient" => "N·s²/m",
        "translational_lift_coefficient" | "parasitic_drag" => "N·s²/m²",
        "flapping_coefficient" => "N·s²",
        _ => "—",
    }
}

/// The marks around the generated part of docs/vehicles.md.
pub const DOC_BEGIN: &str = "<!-- generated from crates/quad-scenario/presets/ by `cargo run -p quad-sweep --example schema`; do not edit by hand -->";
/// See [`DOC_BEGIN`].
pub const DOC_END: &str = "<!-- end of the generated part -->";

/// The generated part of docs/vehicles.md: per preset, its key figures
/// and every key with its value, unit and source, from the files.
pub fn markdown() -> String {
    let mut out = format!("{DOC_BEGIN}\n");
    for p in presets() {
        let q = &p.params;
        out.push_str(&format!(
            "\n### `{}`\n\n{}. Mass {} kg, thrust-to-weight {:.2}, hover rotor speed {:.1} rad/s \
             (`crates/quad-scenario/presets/{}.toml`).\n\n| key | value | unit | source |\n|---|---|---|---|\n",
            p.name,
            p.summary,
            q.mass,
            p.thrust_to_weight(),
            q.hover_rotor_speed(),
            p.name
        ));
        for (key, source) in &p.sources {
            let value = p.value(key).unwrap_or_default();
            out.push_str(&format!(
                "| `{key}` | {value} | {} | {} |\n",
                unit(key),
                source.replace('|', "\\|")
            ));
        }
    }
    out.push_str(&format!("\n{DOC_END}"));
    out
}

/// `text` (docs/vehicles.md) with its generated part replaced by
/// [`markdown`]; `None` when it lacks the marks.
pub fn with_generated_part(text: &str) -> Option<String> {
    let begin = text.find(DOC_BEGIN)?;
    let end = text.find(DOC_END)? + DOC_END.len();
    Some(format!("{}{}{}", &text[..begin], markdown(), &text[end..]))
}

/// `quad presets`' table: name, mass, thrust-to-weight, hover rotor speed,
/// top rotor speed, motor time constants, summary; one line per preset.
pub fn table() -> String {
    let mut out = format!(
        "{:<24} {:>9} {:>5} {:>12} {:>10} {:>14}  {}\n",
        "PRESET", "MASS kg", "T/W", "HOVER rad/s", "MAX rad/s", "MOTOR τ ms", "WHAT"
    );
    for p in presets() {
        let q = &p.params;
        let tau = if q.motor_time_constant == 0.0 {
            "ideal".to_string()
        } else if q.falling_time_constant() == q.motor_time_constant {
            format!("{}", q.motor_time_constant * 1e3)
        } else {
            format!(
                "{} up {} dn",
                q.motor_time_constant * 1e3,
                q.falling_time_constant() * 1e3
            )
        };
        out.push_str(&format!(
            "{:<24} {:>9.4} {:>5.2} {:>12.1} {:>10.1} {:>14}  {}\n",
            p.name,
            q.mass,
            p.thrust_to_weight(),
            q.hover_rotor_speed(),
            q.rotor_speed_max,
            tau,
            p.summary
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    //! Every shipped preset loads, with a source for every key; the files of
    //! `paper` and `os4` are quad-model's presets bit for bit; a file with a
    //! key without a source, a missing key, or inconsistent values is
    //! refused naming the key.

    use super::*;

    #[test]
    fn every_shipped_preset_loads_with_a_source_for_every_key() {
        for (file, preset) in library() {
            let p = preset.as_ref().unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(format!("{}.toml", p.name), *file);
            for key in KEYS {
                let has_value = p.value(key).is_some();
                let has_source = p.sources.iter().any(|(k, _)| *k == key);
                assert_eq!(has_value, has_source, "{file}: {key}");
                assert!(has_value || OPTIONAL_KEYS.contains(&key), "{file}: {key}");
            }
            assert!(p.thrust_to_weight() > 1.0, "{file}");
        }
        assert_eq!(presets().len(), FILES.len());
    }

    #[test]
    fn paper_and_os4_files_are_quad_models_presets_bit_for_bit() {
        assert_eq!(find("paper").unwrap().params, Params::paper());
        assert_eq!(find("os4").unwrap().params, Params::os4());
        assert_eq!(DEFAULT, "paper");
    }

    #[test]
    fn the_keys_are_the_schemas() {
        let schema = serde_json::to_value(schemars::schema_for!(Vehicle)).unwrap();
        let mut props: Vec<String> = schema["properties"]
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| *k != "preset")
            .cloned()
            .collect();
        let mut keys: Vec<String> = KEYS.iter().map(|k| k.to_string()).collect();
        props.sort();
        keys.sort();
        assert_eq!(props, keys);
    }

    /// The paper's file with one line changed.
    fn paper_with(from: &str, to: &str) -> String {
        let text = FILES[0].1;
        assert!(text.contains(from), "{from}");
        text.replacen(from, to, 1)
    }

    #[test]
    fn a_key_without_a_source_is_refused_by_name() {
        let text = paper_with("drag_area = \"assumption", "# drag_area = \"assumption");
        let e = parse("broken.toml", &text).unwrap_err();
        assert!(
            e.contains("`vehicle.drag_area` has no source") && e.contains("broken.toml"),
            "{e}"
        );
        let text = paper_with(
            "[source]\n",
            "[source]\nmotor_time_constant_falling = \"made up\"\n",
        );
        let e = parse("broken.toml", &text).unwrap_err();
        assert!(e.contains("`source.motor_time_constant_falling`"), "{e}");
        let text = paper_with("rotor_radius = 0.15 ", "# rotor_radius = 0.15 ");
        let e = parse("broken.toml", &text).unwrap_err();
        assert!(e.contains("`vehicle.rotor_radius` is missing"), "{e}");
    }

    #[test]
    fn an_inconsistent_preset_file_is_refused_naming_the_key() {
        for (from, to, key) in [
            (
                "rotor_speed_max = 400.0",
                "rotor_speed_max = 200.0",
                "rotor_speed_max",
            ),
            (
                "rotor_speed_min = 0.0",
                "rotor_speed_min = 300.0",
                "rotor_speed_min",
            ),
            (
                "inertia = [0.0075, 0.007, 0.013]",
                "inertia = [0.0075, 0.007, 0.03]",
                "inertia[2]",
            ),
            (
                "motor_time_constant = 0.0",
                "motor_time_constant = -0.01",
                "motor_time_constant",
            ),
        ] {
            let e = parse("broken.toml", &paper_with(from, to)).unwrap_err();
            assert!(
                e.contains("inconsistent") && e.contains(&format!("`vehicle.{key}`")),
                "{key}: {e}"
            );
        }
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones_with_a_did_you_mean() {
        let e = find("crazyflie2.1").unwrap_err();
        assert!(e.contains("did you mean `crazyflie-2.1`?"), "{e}");
        for n in names() {
            assert!(e.contains(&format!("`{n}`")), "{n}: {e}");
        }
        let e = find("zeppelin").unwrap_err();
        assert!(!e.contains("did you mean") && e.contains("`x500`"), "{e}");
    }

    /// docs/vehicles.md carries every preset's values and sources as the
    /// files give them (regenerated by `cargo run -p quad-sweep --example
    /// schema`).
    #[test]
    fn docs_vehicles_md_is_generated_from_the_files() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/vehicles.md");
        let text = std::fs::read_to_string(path).unwrap();
        let want =
            with_generated_part(&text).expect("docs/vehicles.md lacks the generated part's marks");
        assert!(
            text == want,
            "docs/vehicles.md is out of date: run `cargo run -p quad-sweep --example schema`"
        );
        for p in presets() {
            for (key, _) in &p.sources {
                assert!(text.contains(&format!("| `{key}` | {} |", p.value(key).unwrap())));
            }
        }
    }

    #[test]
    fn the_table_has_a_line_per_preset() {
        let t = table();
        for n in names() {
            assert!(t.lines().any(|l| l.starts_with(n)), "{n}: {t}");
        }
        assert!(t.contains("12.5 up 25 dn"), "{t}");
    }
}
