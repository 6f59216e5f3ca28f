//! The sizing job behind `damper design`: the tuner and the job that places, confirms, tunes and
//! checks a damper.
pub mod job;
pub mod tune;
