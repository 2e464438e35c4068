//! The integration tests of `bucklebot-sim`, one module per file, built as one binary: a binary per
//! file would link the dependencies and build their generic code once for each
//! (docs/PERFORMANCE.md, "Building the tests"). Run one file's tests with
//! `cargo test -p bucklebot-sim --test suite <module>::`.

mod contact;
mod control;
mod discs;
mod dynamics;
mod paths;
mod stability;
mod stress;
mod walls;
