//! The sizing job behind `damper design`: the tuner (which knows nothing of the simulation), the
//! design variants it explores, the job in four steps and its outcome.
pub mod coupled;
pub mod error;
pub mod job;
pub mod outcome;
pub mod pictures;
pub mod tune;
pub mod variants;
