//! The integration tests of `bucklebot-cli`, one module per file, built as one binary: a binary per
//! file would link the dependencies and build their generic code once for each
//! (docs/PERFORMANCE.md, "Building the tests"). Run one file's tests with
//! `cargo test -p bucklebot-cli --test suite <module>::`.

mod cli;
mod common;
mod maze;
mod release;
mod simulate;
mod stability;
mod view;
