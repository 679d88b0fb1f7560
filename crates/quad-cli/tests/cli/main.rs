//! Integration tests of the `quad` binary: every test runs the real,
//! freshly built executable (assert_cmd) in a temporary folder; insta
//! snapshots pin the help texts, the CSV header and the error messages.

mod common;

mod commands;
mod divergence;
mod errors;
mod faults;
mod help;
mod outputs;
mod scenarios;
mod stdout;
mod sweep;
mod vehicles;
