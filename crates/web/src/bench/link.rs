//! The byte link between a page's [`Session`] and a bench: a serial port, or the virtual bench
//! run in the page, behind one type; and the page's clocks (the heartbeat worker, the virtual
//! bench's pump). Shared by the bench page and the lab pages' bench bar.

use loopbook_virtual_bench::VirtualBench;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::{MessageEvent, Worker};

use super::session::{LinkState, Session, board_name};
use crate::dom::{self, Res};
use crate::serial::{LinkEvent, SerialLink};

/// The virtual bench follows the wall clock, but never simulates more than this in one go
/// (after a sleeping laptop, say), ms.
pub const VIRTUAL_CATCH_UP_MS: f64 = 1000.0;
/// How often the virtual bench is run and read, ms.
pub const PUMP_MS: i32 = 20;

/// A link to a bench.
pub enum Link {
    Serial(SerialLink),
    Virtual(Box<VirtualLink>),
}

/// The virtual bench and its clock.
pub struct VirtualLink {
    pub bench: VirtualBench,
    pub sim_ms: f64,
    pub last_ms: f64,
}

impl Link {
    /// A fresh virtual HexaMotor whose clock starts now.
    pub fn new_virtual() -> Link {
        Link::Virtual(Box::new(VirtualLink {
            bench: VirtualBench::hexamotor(),
            sim_ms: 0.0,
            last_ms: dom::now_ms(),
        }))
    }

    /// Sends bytes to the bench.
    pub fn write(&mut self, bytes: &[u8]) {
        match self {
            Link::Serial(link) => link.write(bytes),
            Link::Virtual(v) => v.bench.write(bytes),
        }
    }

    /// Runs the virtual bench up to now and hands its bytes to `session`. Returns whether
    /// anything arrived (always false for a serial port, whose bytes come as events).
    pub fn pump(&mut self, session: &mut Session) -> bool {
        let Link::Virtual(v) = self else { return false };
        let now = dom::now_ms();
        v.sim_ms += (now - v.last_ms).clamp(0.0, VIRTUAL_CATCH_UP_MS);
        v.last_ms = now;
        v.bench.advance_to((v.sim_ms * 1000.0) as u64);
        let bytes = v.bench.read();
        if bytes.is_empty() {
            return false;
        }
        session.on_bytes(&bytes);
        true
    }

    /// Closes a serial port (the virtual bench just goes).
    pub fn close(self) {
        if let Link::Serial(link) = self {
            link.close();
        }
    }
}

/// Hands the queued link events of link `link_id` to `session`, in order (those of an earlier
/// link are dropped); a lost or closed port leaves `link` empty. Returns whether any applied.
pub fn apply_events(
    inbox: &std::cell::RefCell<std::collections::VecDeque<(u32, LinkEvent)>>,
    link_id: u32,
    session: &mut Session,
    link: &mut Option<Link>,
) -> bool {
    let mut changed = false;
    loop {
        let next = inbox.borrow_mut().pop_front();
        let Some((id, ev)) = next else { break };
        if id != link_id {
            continue;
        }
        changed = true;
        match ev {
            LinkEvent::Bytes(bytes) => session.on_bytes(&bytes),
            LinkEvent::Lost(why) => {
                session.link_lost(&why);
                *link = None;
            }
            LinkEvent::Closed => *link = None,
        }
    }
    changed
}

/// The link's state for the page: a `data-state` value and the words shown.
pub fn describe(session: &Session, connecting: bool) -> (&'static str, String) {
    match session.state() {
        LinkState::Idle if connecting => ("waiting", "opening the port…".to_string()),
        LinkState::Idle => ("idle", "not connected".to_string()),
        LinkState::Waiting { .. } => ("waiting", "waiting for the device to answer…".to_string()),
        LinkState::Ready => (
            "ready",
            format!(
                "connected to the {}",
                session.hello().map_or("device", |h| board_name(h.board))
            ),
        ),
        LinkState::Lost(why) => ("lost", format!("lost ({why})")),
    }
}

/// Starts the heartbeat tick (every 100 ms from `heartbeat-worker.js`, also in a hidden tab;
/// a page timer if no worker starts) and the virtual bench's pump (every [`PUMP_MS`]).
pub fn start_clocks(tick: impl FnMut() + 'static, pump: impl FnMut() + 'static) -> Res<()> {
    let window = dom::window()?;
    let mut tick = tick;
    let tick = Closure::<dyn FnMut(MessageEvent)>::new(move |_| tick());
    match Worker::new("heartbeat-worker.js") {
        Ok(worker) => {
            worker.set_onmessage(Some(tick.as_ref().unchecked_ref()));
            tick.forget();
            // The worker lives as long as the page.
            std::mem::forget(worker);
        }
        Err(_) => {
            web_sys::console::warn_1(
                &"bench: no heartbeat worker; using a page timer (slowed down in a hidden tab)"
                    .into(),
            );
            window.set_interval_with_callback_and_timeout_and_arguments_0(
                tick.as_ref().unchecked_ref(),
                100,
            )?;
            tick.forget();
        }
    }
    let pump = Closure::<dyn FnMut()>::new(pump);
    window.set_interval_with_callback_and_timeout_and_arguments_0(
        pump.as_ref().unchecked_ref(),
        PUMP_MS,
    )?;
    pump.forget();
    Ok(())
}

/// A random session nonce (never 0).
pub fn random_nonce() -> u32 {
    let x = (js_sys::Math::random() * 4_294_967_295.0) as u32;
    x.max(1)
}
