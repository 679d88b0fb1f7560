//! Python bindings of quadsim: the `quadsim._quadsim` extension module.
//!
//! A thin layer over the Rust crates: it converts Python values to the
//! scenario's TOML and to the plant's and controller's types, calls
//! quad-sim, quad-model and quad-smc, and converts their results to numpy
//! arrays and Python objects. There is no physics or control logic here.
//! The Python package (`python/quadsim`) re-exports this module and adds the
//! pure-Python plotting and environment helpers.

mod args;
mod controller;
mod convert;
mod env;
mod errors;
mod interrupt;
mod live;
mod plant;
mod pycontroller;
mod result;
mod run;
mod scenario;
mod sweep;
mod sweep_result;

use pyo3::prelude::*;

/// The native module, `quadsim._quadsim`.
#[pymodule]
fn _quadsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CHANNELS", smc_layout().names())?;
    errors::register(m)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<result::RunResult>()?;
    m.add_class::<plant::Plant>()?;
    m.add_class::<pycontroller::PySetpoint>()?;
    controller::add_classes(m)?;
    m.add_class::<env::NativeEnv>()?;
    m.add_class::<env::NativeVecEnv>()?;
    m.add_class::<sweep::Sweep>()?;
    m.add_class::<sweep_result::SweepResult>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(pycontroller::run_info, m)?)?;
    m.add_function(wrap_pyfunction!(result::restore_result, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::restore_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(channel_info, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::boundary, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_result::sweep_batch, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_result::sweep_concat, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::restore_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_result::restore_sweep_result, m)?)?;
    Ok(())
}

/// The columns of a run of the sliding-mode controller (the default
/// `controller.kind`).
fn smc_layout() -> quad_sim::channels::Layout {
    quad_sim::channels::Layout::new(&quad_smc::TELEMETRY)
}

/// `channel_info(kind="smc") -> list[tuple[str, str, str]]`: every logged
/// channel of a run of the controller `kind` (`controller.kind`; the
/// sliding-mode controller by default) as `(name, unit, meaning)`, in
/// column order: the core channels, then that controller's telemetry after
/// `wind_z`.
#[pyfunction]
#[pyo3(signature = (kind = None), text_signature = "(kind=\"smc\")")]
fn channel_info(
    kind: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(&'static str, &'static str, &'static str)>> {
    let kind = args::optional_string(kind, "kind")?;
    let kind = controller::kind_of(kind.as_deref().unwrap_or("smc"))?;
    Ok(quad_sim::channels::Layout::new(kind.telemetry_channels())
        .channels()
        .map(|c| (c.name, c.unit, c.doc))
        .collect())
}
