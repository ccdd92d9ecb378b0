//! One live connection to a serial port per browser: a Web Lock held while this tab has the
//! port open (`navigator.locks.request(name, { ifAvailable: true }, …)`). A second tab asking
//! for the same lock is told at once that it is taken, and does not open the port, whose
//! bytes would otherwise be shared between two sessions that both believe they arm the motor.
//!
//! The lock is granted for as long as the promise returned to the browser's callback is
//! pending; [`Held::release`] resolves it. Closing the tab releases it too.

use std::cell::RefCell;
use std::rc::Rc;

use js_sys::{Function, Object, Promise, Reflect};
use wasm_bindgen::prelude::*;
use wasm_bindgen::{JsCast, JsValue};

/// The lock's name for a port: by its USB vendor and product ids when the browser gives them,
/// else one name for "the bench's serial port".
pub fn name(usb: Option<(u16, u16)>) -> String {
    match usb {
        Some((vendor, product)) => format!("loopbook-serial-{vendor:04x}-{product:04x}"),
        None => "loopbook-serial".to_string(),
    }
}

/// A lock this tab holds.
pub struct Held {
    release: Option<Function>,
}

impl Held {
    /// Gives the lock back (another tab may now connect).
    pub fn release(self) {
        if let Some(f) = self.release {
            let _ = f.call0(&JsValue::NULL);
        }
    }
}

/// What asking for the lock gave.
pub enum Granted {
    /// This tab holds it now.
    Yes(Held),
    /// Another tab holds it.
    Taken,
}

/// Asks for the lock `name` without waiting and reports to `done`, always later than this
/// call (callers ask from inside the bench's state, which `done` borrows again). A browser without Web
/// Locks cannot tell, so it grants (with nothing to release).
pub fn acquire(name: &str, done: Box<dyn FnOnce(Granted)>) {
    let locks = web_sys::window()
        .map(|w| w.navigator())
        .and_then(|n| Reflect::get(&n, &JsValue::from_str("locks")).ok())
        .filter(|l| l.is_object());
    let request = locks.as_ref().and_then(|l| {
        Reflect::get(l, &JsValue::from_str("request")).ok()?.dyn_into::<Function>().ok()
    });
    let (Some(locks), Some(request)) = (locks, request) else {
        // Later, as a browser's answer would come: callers ask from inside the bench's state.
        js_sys::futures::spawn_local(async move { done(Granted::Yes(Held { release: None })) });
        return;
    };
    let done = Rc::new(RefCell::new(Some(done)));
    let report = done.clone();
    let callback = Closure::once_into_js(move |lock: JsValue| -> JsValue {
        let Some(done) = report.borrow_mut().take() else { return JsValue::UNDEFINED };
        if lock.is_null() || lock.is_undefined() {
            done(Granted::Taken);
            return JsValue::UNDEFINED;
        }
        let mut release = None;
        let held = Promise::new(&mut |resolve, _reject| release = Some(resolve));
        done(Granted::Yes(Held { release }));
        held.into()
    });
    let options = Object::new();
    let _ = Reflect::set(&options, &JsValue::from_str("ifAvailable"), &JsValue::TRUE);
    let asked = request.call3(&locks, &JsValue::from_str(name), &options, &callback);
    match asked.ok().and_then(|p| p.dyn_into::<Promise>().ok()) {
        Some(p) => {
            // A failed request (an opaque origin, say) leaves nothing to enforce: grant.
            let failed = Closure::once(move |_e: JsValue| {
                if let Some(done) = done.borrow_mut().take() {
                    done(Granted::Yes(Held { release: None }));
                }
            });
            let _ = p.catch(&failed);
            failed.forget();
        }
        None => {
            if let Some(done) = done.borrow_mut().take() {
                js_sys::futures::spawn_local(
                    async move { done(Granted::Yes(Held { release: None })) },
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_port_is_locked_by_its_usb_ids() {
        assert_eq!(name(Some((0x2341, 0x0043))), "loopbook-serial-2341-0043");
        assert_eq!(name(None), "loopbook-serial");
    }
}
