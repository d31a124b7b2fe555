//! Where a pilot stands in the schedule of a round or a turn
//! (`schedule: rounds` and `schedule: turns`): what it has asked the engine
//! for and what it is doing in answer to a [`Phase`](super::Phase) call.
//!
//! Owns these flags only; the decisions and broadcasts they gate are in
//! `decide.rs`, `broadcast.rs` and `timers.rs`.

/// A pilot's state in the schedule's phases; all false (and no cause) under
/// `schedule: simultaneous` and `sequential`.
#[derive(Clone, Debug, Default)]
pub(super) struct PhaseState {
    /// `schedule: rounds`: an act put off to the end of the tick, and why.
    pub(super) round_cause: Option<&'static str>,
    /// `schedule: rounds`: the end of this tick has been asked for.
    pub(super) round_requested: bool,
    /// Acting now at the end of the tick (no further putting off).
    pub(super) in_round_end: bool,
    /// Broadcasting now at the end of the tick (under `schedule: rounds` a
    /// robot speaks only then, once all bodies have moved and sensed).
    pub(super) in_round_speak: bool,
    /// `schedule: turns`: its turn of the next tick has been asked for.
    pub(super) turn_requested: bool,
    /// `schedule: turns`: in its turn, the step not yet ordered (a turn of
    /// the body on the way is answered first).
    pub(super) turn_open: bool,
    /// `schedule: turns`: a call to speak once this turn's events are over
    /// has been asked for.
    pub(super) turn_speak_requested: bool,
    /// Broadcasting now, in its own turn after its step.
    pub(super) in_turn_speak: bool,
}
