//! `[output]` to the [`OutputPlan`]: which files, which CSV columns (by the
//! run's [`Layout`], the controller's telemetry included), the MCAP rate,
//! the metrics window.

use super::OutputPlan;
use super::check::Context;
use crate::error::ScenarioError;
use crate::format::{Format, Formats};
use crate::schema::{OutputSpec, Sim};
use quad_sim::channels::{Layout, T};
use quad_sim::controller::ControllerConfig;

/// The outputs of a run of `controller`.
pub(super) fn output(
    cx: &Context,
    o: &OutputSpec,
    sim: &Sim,
    controller: &ControllerConfig,
) -> Result<OutputPlan, ScenarioError> {
    let layout = Layout::new(controller.telemetry_channels());
    let columns = match &o.channels {
        None => layout.file_order().collect(),
        Some(names) => {
            let mut cols = vec![T];
            for (i, name) in names.iter().enumerate() {
                let index = layout.index_of(name).ok_or_else(|| {
                    let all: Vec<String> = layout.names().into_iter().map(str::to_string).collect();
                    let hint = crate::classify::nearest(name, &all)
                        .map(|n| format!("did you mean `{n}`? "))
                        .unwrap_or_default();
                    cx.invalid(
                        format!("output.channels[{i}]"),
                        format!("{name:?}"),
                        format!("is not a channel; {hint}channels: {}", all.join(", ")),
                    )
                })?;
                if !cols.contains(&index) {
                    cols.push(index);
                }
            }
            cols
        }
    };
    let mcap_rate = cx.positive("output.mcap_rate", o.mcap_rate)?;
    let log_rate = 1.0 / (sim.plant_dt * f64::from(o.decimation.max(1)));
    let mcap_decimation = (log_rate / mcap_rate).round().max(1.0) as usize;
    let formats: Formats = Format::ALL.into_iter().filter(|f| o.flag(*f)).collect();
    Ok(OutputPlan {
        formats,
        columns,
        metrics_from: cx.non_negative("output.metrics_from", o.metrics_from)?,
        mcap_decimation,
        mcap_encoding: o.mcap_encoding,
    })
}

#[cfg(test)]
mod tests {
    //! Channels are the run's; rates and windows are positive.

    use super::super::testing::{accepted, plan, refused};
    use crate::format::Format;
    use quad_sim::channels::{CORE_COUNT, T, Z};

    #[test]
    fn channels_are_the_runs_including_the_controllers() {
        let p = plan(&["output.channels=[\"z\", \"s_z\", \"z\"]"]);
        // t first, duplicates once; s_z is the SMC's fourth telemetry channel.
        assert_eq!(p.output.columns, vec![T, Z, CORE_COUNT + 3]);
        let e = refused(
            &["output.channels=[\"z\", \"zz\"]"],
            "output.channels[1]",
            "is not a channel",
        );
        assert!(e.to_string().contains("did you mean `z`?"), "{e}");
    }

    #[test]
    fn every_format_has_its_output_flag() {
        // The `[output]` flags are the formats' names, each on by default
        // and each turning its format off.
        let spec = toml::Table::try_from(crate::schema::OutputSpec::default()).unwrap();
        for format in Format::ALL {
            assert_eq!(
                spec.get(format.name()).and_then(toml::Value::as_bool),
                Some(true),
                "{format}"
            );
            let off = plan(&[&format!("output.{}=false", format.name())])
                .output
                .formats;
            assert!(
                !off.contains(format)
                    && Format::ALL.iter().filter(|f| off.contains(**f)).count()
                        == Format::ALL.len() - 1
            );
        }
    }

    #[test]
    fn rates_windows_and_formats() {
        refused(&["output.mcap_rate=0"], "output.mcap_rate", "positive");
        refused(&["output.metrics_from=-1"], "output.metrics_from", "≥ 0");
        let p = plan(&["output.mcap_rate=50", "output.mcap=false"]);
        assert_eq!(p.output.mcap_decimation, 20);
        assert!(p.output.formats.contains(Format::Csv) && !p.output.formats.contains(Format::Mcap));
        // A rate above the log's gives every row.
        assert_eq!(plan(&["output.mcap_rate=1e6"]).output.mcap_decimation, 1);
        accepted(&["output.metrics_from=2.0"]);
    }

    #[test]
    fn the_mcap_encoding_is_protobuf_unless_json_is_asked_for() {
        use crate::format::McapEncoding;
        assert_eq!(plan(&[]).output.mcap_encoding, McapEncoding::Protobuf);
        let json = plan(&["output.mcap_encoding=\"json\""]);
        assert_eq!(json.output.mcap_encoding, McapEncoding::Json);
        refused(
            &["output.mcap_encoding=\"cbor\""],
            "output.mcap_encoding",
            "protobuf",
        );
    }
}
