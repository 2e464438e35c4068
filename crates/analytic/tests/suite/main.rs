//! The integration tests of `bucklebot-analytic`, one module per file, built as one binary: a binary per
//! file would link the dependencies and build their generic code once for each
//! (docs/PERFORMANCE.md, "Building the tests"). Run one file's tests with
//! `cargo test -p bucklebot-analytic --test suite <module>::`.

mod check_values;
mod fit;
mod properties;
