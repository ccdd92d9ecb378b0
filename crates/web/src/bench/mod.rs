//! The in-lab bench page (`www/bench.html`): connect to the rig or to the virtual bench, arm,
//! run an experiment, watch the scope, record, export, and identify a first-order model.
//!
//! - [`session`] is the host side of the protocol without I/O (tested natively against the
//!   virtual bench);
//! - [`experiment`] turns the form into commands, [`recording`] keeps, exports and fits the
//!   samples; [`procedure`] runs a lab's `experiment` blocks on a session (the runs, a sweep's
//!   frequencies one after the other, the analysis into named measurements);
//! - `page` wires them to the DOM, to a serial port (`crate::serial`) or to an in-page
//!   `loopbook_virtual_bench::VirtualBench` behind the same byte-level link, to the heartbeat
//!   worker and to the scope charts (`crate::view`).
//!
//! Nothing is lost: a pulled cable (a failed read) interrupts the recording but keeps every
//! sample received, and export keeps working; corrupt frames are counted and shown.

pub mod experiment;
pub mod export;
mod lab;
pub mod library;
pub(crate) mod link;
mod page;
pub mod procedure;
pub mod recording;
pub mod session;

pub use lab::{
    fragment as lab_fragment, import as lab_import, mount as mount_lab, show as lab_show,
};
pub use page::mount;
