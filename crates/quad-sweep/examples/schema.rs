//! Writes the JSON Schemas of scenario and sweep files (`schemas/`) and
//! the reference page `docs/scenario-format.md`, from the serde
//! structs: `cargo run -p quad-sweep --example schema`. quad-sweep's tests fail
//! while the committed files differ from what this writes.

use std::path::Path;

use quad_sweep::json_schema;

fn main() -> std::io::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = json_schema::scenario();
    let sweep = json_schema::sweep();
    std::fs::create_dir_all(root.join("schemas"))?;
    for (file, schema) in [
        (json_schema::SCENARIO_FILE, &scenario),
        (json_schema::SWEEP_FILE, &sweep),
    ] {
        let path = root.join("schemas").join(file);
        std::fs::write(
            &path,
            json_schema::to_text(&json_schema::for_editors(schema)),
        )?;
        println!("{}", path.display());
    }
    let page = root.join("docs/scenario-format.md");
    std::fs::write(&page, json_schema::reference(&scenario, &sweep))?;
    println!("{}", page.display());
    // docs/vehicles.md: the presets' values and sources, between its marks.
    let page = root.join("docs/vehicles.md");
    let text = std::fs::read_to_string(&page)?;
    let new = quad_scenario::vehicles::with_generated_part(&text).ok_or_else(|| {
        std::io::Error::other("docs/vehicles.md lacks the marks of its generated part")
    })?;
    std::fs::write(&page, new)?;
    println!("{}", page.display());
    Ok(())
}
