//! The integration tests of `bucklebot-microbot`, one module per file, built as one binary: a binary per
//! file would link the dependencies and build their generic code once for each
//! (docs/PERFORMANCE.md, "Building the tests"). Run one file's tests with
//! `cargo test -p bucklebot-microbot --test suite <module>::`.

mod circle;
mod inertial;
mod msd;
mod properties;
mod reproducibility;
