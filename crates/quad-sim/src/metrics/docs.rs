//! The one description of every metric: what it measures, over which rows,
//! its unit and when it does not apply. docs/metrics.md's table is written
//! from [`DOCS`], and quad-sim's tests check that it lists exactly the keys
//! of summary.json's `metrics` object.

/// The description of one metric of [`super::Metrics`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricDoc {
    /// Its key in summary.json's `metrics` object, dotted; `<axis>` stands
    /// for x, y, z, roll, pitch, yaw and `<input>` for u1..u4.
    pub key: &'static str,
    /// Its unit ("axis": m for x, y, z, rad for the angles).
    pub unit: &'static str,
    /// The rows it covers.
    pub rows: &'static str,
    /// What it measures.
    pub meaning: &'static str,
    /// When it is `None` (`null`, `-`); empty when it always applies.
    pub none_when: &'static str,
}

const fn doc(
    key: &'static str,
    unit: &'static str,
    rows: &'static str,
    meaning: &'static str,
    none_when: &'static str,
) -> MetricDoc {
    MetricDoc {
        key,
        unit,
        rows,
        meaning,
        none_when,
    }
}

const WINDOW: &str = "window";
const AIRBORNE: &str = "airborne";
const TRACKED: &str = "tracked";
const COMMANDED: &str = "commanded, from the step on";
const NO_AIRBORNE: &str = "no airborne row in the window";

/// Every metric, in the order of summary.json.
pub const DOCS: &[MetricDoc] = &[
    doc(
        "t_from",
        "s",
        WINDOW,
        "time of the window's first row (`output.metrics_from`, or the first row)",
        "",
    ),
    doc("t_end", "s", WINDOW, "time of the window's last row", ""),
    doc("duration", "s", WINDOW, "`t_end - t_from`", ""),
    doc("samples", "1", WINDOW, "rows in the window", ""),
    doc(
        "airborne_samples",
        "1",
        AIRBORNE,
        "rows of the window with the vehicle airborne: the rows every metric below covers",
        "",
    ),
    doc(
        "airborne_duration",
        "s",
        AIRBORNE,
        "time airborne: the spans of consecutive airborne rows, summed",
        "",
    ),
    doc(
        "axes.<axis>.samples",
        "1",
        TRACKED,
        "rows that track the axis (airborne, the axis referenced)",
        "",
    ),
    doc(
        "axes.<axis>.rmse",
        "axis",
        TRACKED,
        "root mean square of the error `ref - y` (angles wrapped to (-π, π])",
        "the axis is never tracked",
    ),
    doc(
        "axes.<axis>.max_abs_error",
        "axis",
        TRACKED,
        "largest \\|ref - y\\|",
        "the axis is never tracked",
    ),
    doc(
        "axes.<axis>.steady_state_error",
        "axis",
        "commanded, last 5 % of the airborne span",
        "mean of `ref - y`, signed (positive: y below the reference)",
        "no row of the tail commands the axis, or its reference moves there by a smallest step or more (a ramp, a trajectory)",
    ),
    doc(
        "axes.<axis>.step",
        "",
        COMMANDED,
        "the response to the axis' last step (the fields below)",
        "no step: no jump of a commanded reference of at least 1 cm (x, y, z) or 1° (angles) standing out 10× from its neighbours, or \\|Δ\\| below that",
    ),
    doc(
        "axes.<axis>.step.t_step",
        "s",
        COMMANDED,
        "time of the step (the row where the reference jumped)",
        "",
    ),
    doc(
        "axes.<axis>.step.initial",
        "axis",
        COMMANDED,
        "measured value at the step, `y0`",
        "",
    ),
    doc(
        "axes.<axis>.step.target",
        "axis",
        COMMANDED,
        "final reference `r_f`, that of the last row commanding the axis",
        "",
    ),
    doc(
        "axes.<axis>.step.amplitude",
        "axis",
        COMMANDED,
        "`Δ = r_f - y0`, signed",
        "",
    ),
    doc(
        "axes.<axis>.step.rise_time",
        "s",
        COMMANDED,
        "from 10 % to 90 % of Δ",
        "90 % of Δ is never reached",
    ),
    doc(
        "axes.<axis>.step.overshoot_percent",
        "%",
        COMMANDED,
        "largest excursion beyond `r_f` in the direction of Δ, percent of \\|Δ\\| (0 if y never passes `r_f`)",
        "",
    ),
    doc(
        "axes.<axis>.step.settling_time",
        "s",
        COMMANDED,
        "from the step until y stays within 2 % of \\|Δ\\| of `r_f` to the last commanded row",
        "the last commanded row is outside the band",
    ),
    doc(
        "max_tilt",
        "rad",
        AIRBORNE,
        "largest angle between body z and world z, `acos(cos φ cos θ)`",
        NO_AIRBORNE,
    ),
    doc(
        "control_effort_rms",
        "",
        AIRBORNE,
        "RMS of each input (the fields below)",
        NO_AIRBORNE,
    ),
    doc(
        "control_effort_rms.<input>",
        "N (u1), N·m (u2..u4)",
        AIRBORNE,
        "RMS of the input: thrust u1, torques u2 (roll), u3 (pitch), u4 (yaw)",
        "",
    ),
    doc(
        "chattering",
        "",
        AIRBORNE,
        "total variation of each input per second airborne (the fields below)",
        "no airborne time (fewer than two consecutive airborne rows)",
    ),
    doc(
        "chattering.<input>",
        "N/s (u1), N·m/s (u2..u4)",
        AIRBORNE,
        "`Σ \\|u[k+1] - u[k]\\| / airborne_duration` over consecutive airborne rows",
        "",
    ),
    doc(
        "saturated_fraction",
        "1",
        AIRBORNE,
        "fraction of the rows whose `status` has bit 0 or 1 (thrust or rotor saturated)",
        NO_AIRBORNE,
    ),
];

/// The table of docs/metrics.md.
pub fn table() -> String {
    let mut out = String::from(
        "| key | unit | rows | what it measures | `null` (`-`) when |\n|---|---|---|---|---|\n",
    );
    for d in DOCS {
        let none = if d.none_when.is_empty() {
            "always applies"
        } else {
            d.none_when
        };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            d.key, d.unit, d.rows, d.meaning, none
        ));
    }
    out
}
