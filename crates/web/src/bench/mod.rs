//! The bench of a lab page (every lab with `experiment` blocks, the bench page `bench.html`
//! among them): connect to the rig or to the virtual bench, arm, run the experiments, record,
//! export, and analyse.
//!
//! - [`session`] is the host side of the protocol without I/O (tested natively against the
//!   virtual bench);
//! - [`experiment`] turns a run into commands, [`recording`] keeps and fits the samples;
//!   [`procedure`] runs a lab's `experiment` blocks on a session (the runs, a sweep's
//!   frequencies one after the other, the analysis into named measurements);
//! - [`flasher`] is what the bar's firmware installer decides (the board, the shipped
//!   firmware, the offer) and the bootloader conversation behind one type;
//! - `lab` wires them to the page's bench bar and experiment sections (a free-form block's
//!   form read through `loopbook_labs::free_form`), to a serial port (`crate::serial`) or to an
//!   in-page `loopbook_virtual_bench::VirtualBench` behind the same byte-level link (`link`),
//!   to the heartbeat worker and to the charts (`crate::view`); `port` finds the port this
//!   origin may already use and holds the tab's lock on it.
//!
//! Nothing is lost: a pulled cable (a failed read) interrupts the recording but keeps every
//! sample received, and export keeps working; corrupt frames are counted and shown.

mod bar;
pub mod experiment;
pub mod export;
pub mod flasher;
mod lab;
pub mod library;
pub(crate) mod link;
mod lock;
pub mod procedure;
pub mod recording;
pub mod session;

pub use lab::{
    fragment as lab_fragment, import as lab_import, mount as mount_lab, show as lab_show,
};
