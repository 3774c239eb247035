//! P2: drag-modulated re-entry point targeting (Omar & Bevilacqua 2019): the onboard guidance
//! generation ([`guidance`]) on the propagator seam (docs/models.md#guidance-generation).

pub mod config;
pub mod flight;
pub mod guidance;
pub mod metrics;
pub mod recorder;
pub mod run;
pub mod start;
pub mod track;
pub mod tracker;
pub mod truth;

pub use guidance::{
    CbSegment, GuidanceGenerator, GuidanceMethod, GuidanceResult, GuidanceSettings, IterationLog,
    Target,
};
