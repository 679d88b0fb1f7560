//! The reference pages made from the code above the sweeps: docs/metrics.md
//! (the metrics of summary.json and of a sweep's runs.csv).

mod metrics_page;
