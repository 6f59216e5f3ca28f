//! The numerical limits of the model: how fine a contact must be resolved, how far a contact
//! may compress, and the limits that stop a run.

/// Fewest steps per contact accepted for an explicit `dt`: coarser runs are unstable or
/// badly wrong in the restitution.
pub const MIN_STEPS_PER_CONTACT: f64 = 20.0;

/// Overlap ratio at which the contact geometry itself breaks (a grain passes through a wall or
/// two centres meet): no limit may be set above it.
pub const MAX_OVERLAP_GEOMETRIC: f64 = 1.9;

/// Default stop on compression, as a fraction of the smaller radius: the range where the Hertz
/// law still describes the contact (README "The model"; the paper study's "within the model's
/// range"). Outputs warn from 0.1; a scene that means to go further (the paper's soft grains)
/// states its own `run.max_overlap`, up to [`MAX_OVERLAP_GEOMETRIC`].
pub const HERTZ_OVERLAP_LIMIT: f64 = 0.3;

/// Limits beyond which a run stops with an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest compression as a fraction of the smaller radius. The core's own default is 1.0
    /// (a centre reaches its partner's surface or the wall plane), a guard for code that builds
    /// scenes directly; designs default to [`HERTZ_OVERLAP_LIMIT`] (`run.max_overlap`). Beyond
    /// [`MAX_OVERLAP_GEOMETRIC`] even the contact geometry is meaningless.
    pub max_overlap_ratio: f64,
    /// Steps between energy-ledger checks (default 1000).
    pub ledger_window: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_overlap_ratio: 1.0,
            ledger_window: 1000,
        }
    }
}
