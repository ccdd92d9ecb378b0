//! What the three bootloader sessions share: the steps still to do, the bytes waiting to be
//! sent, the progress counted in units (flash pages, or SAM-BA blocks) written then verified,
//! and how the session ended. Each protocol keeps its own steps, answers and retries.

use std::collections::VecDeque;

use crate::stk500v1::{FlashError, Phase, Status};

/// A step of a session: what it is part of.
pub(crate) trait Step {
    fn phase(&self) -> Phase;
}

/// The shared state of a session.
#[derive(Debug, Clone)]
pub(crate) struct Core<S> {
    /// What is still to do, the current step first.
    pub steps: VecDeque<S>,
    /// Bytes waiting to be sent.
    pub out: Vec<u8>,
    /// The bootloader answered the sync (or the sign-on): the steps have begun.
    pub ready: bool,
    /// Units to write (and then to verify).
    pub units: usize,
    pub written: usize,
    pub verified: usize,
    /// Done, or failed and why.
    pub ended: Option<Status>,
}

impl<S: Step> Core<S> {
    /// A session with `steps` to do after the sync, `first` (the sync) ready to send.
    pub fn new(steps: VecDeque<S>, first: Vec<u8>, units: usize) -> Core<S> {
        Core { steps, out: first, ready: false, units, written: 0, verified: 0, ended: None }
    }

    /// The bytes to write to the port now (empty when there is nothing to send).
    pub fn transmit(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.out)
    }

    /// Where the session is.
    pub fn status(&self) -> Status {
        if let Some(s) = &self.ended {
            return s.clone();
        }
        let phase = if self.ready {
            self.steps.front().map_or(Phase::Finishing, Step::phase)
        } else {
            Phase::Syncing
        };
        Status::Working { phase, done: self.written + self.verified, total: 2 * self.units }
    }

    /// Stops the session: nothing more is sent.
    pub fn fail(&mut self, e: FlashError) {
        self.ended = Some(Status::Failed(e));
        self.steps.clear();
        self.out.clear();
    }

    /// The current step, or the end of the session when none is left (then `None`).
    pub fn next_step(&mut self) -> Option<&mut S> {
        if self.steps.is_empty() {
            self.ended = Some(Status::Done);
        }
        self.steps.front_mut()
    }

    /// Whether the session has ended.
    pub fn over(&self) -> bool {
        self.ended.is_some()
    }
}
