//! The paper's hardware and the physical beams the figures choose: `bucklebot_experiments::paper`
//! (the figures read it as `crate::paper`).

pub use bucklebot_experiments::paper::*;
