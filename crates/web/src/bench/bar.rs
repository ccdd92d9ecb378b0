//! What the bench bar shows about the link besides its state: the device's own description
//! (board, firmware, encoder, supply, loop rates, link, watchdog, limits) and the counters of
//! the link (samples, frames refused for a bad CRC or bad framing, gaps in the sequence,
//! batches lost, watchdog trips, overruns), each also in a `data-` attribute for tests.

use loopbook_protocol::DeviceHello;
use web_sys::Element;

use super::session::{Session, board_name};
use crate::dom::{self, Res};

/// Fills `dl` with the device's description, once per device.
pub fn show_device(dl: &Element, h: &DeviceHello) -> Res<()> {
    let key = format!(
        "{:?}/{}.{}.{}/{}",
        h.board, h.firmware.major, h.firmware.minor, h.firmware.patch, h.rate_hz
    );
    if dl.get_attribute("data-shown").is_some_and(|k| k == key) {
        return Ok(());
    }
    dl.set_inner_html("");
    let rates: Vec<String> = h.rates.iter().map(|r| r.to_string()).collect();
    let rows = [
        ("Board", board_name(h.board).to_string()),
        ("Firmware", format!("{}.{}.{}", h.firmware.major, h.firmware.minor, h.firmware.patch)),
        ("Protocol", format!("version {}", h.protocol)),
        ("Encoder", format!("{} counts per revolution", h.counts_per_rev)),
        ("Supply", format!("{} V (limit {} V)", h.supply_v, h.v_max)),
        ("Loop rate", format!("{} Hz (supports {} Hz)", h.rate_hz, rates.join(", "))),
        (
            "Link",
            if h.baud == 0 {
                "native USB / no baud limit".to_string()
            } else {
                format!("{} baud", h.baud)
            },
        ),
        (
            "Heartbeat",
            format!(
                "sent every 100 ms; {} ms without one disarms the motor",
                h.heartbeat_timeout_ms
            ),
        ),
        (
            "Limits",
            format!(
                "Kp ≤ {}, Ki ≤ {}, |reference| ≤ {} rad/s",
                h.kp_max, h.ki_max, h.vel_ref_max_rad_s
            ),
        ),
    ];
    for (k, v) in rows {
        dl.append_child(dom::text_el("dt", "", k)?.as_ref())?;
        dl.append_child(dom::text_el("dd", "", &v)?.as_ref())?;
    }
    dl.set_attribute("data-board", &format!("{:?}", h.board))?;
    dl.set_attribute("data-cpr", &format!("{}", h.counts_per_rev))?;
    dl.set_attribute("data-shown", &key)?;
    if let Some(details) = dl.parent_element() {
        dom::set_hidden(&details, false)?;
    }
    Ok(())
}

/// Writes the link's counters into `line`.
pub fn show_counters(line: &Element, s: &Session) {
    let c = s.counters();
    if !s.connected() && s.samples_received() == 0 {
        line.set_text_content(None);
        return;
    }
    let mut parts = vec![format!("{} samples", s.samples_received())];
    parts.push(format!("CRC errors {}", c.crc_errors));
    parts.push(format!("framing errors {}", c.framing_errors));
    parts.push(format!("sequence gaps {} ({} frames lost)", c.seq_gaps, c.lost_frames));
    parts.push(format!("batches lost {}", c.lost_batches));
    parts.push(format!("watchdog trips {}", c.watchdog_trips));
    parts.push(format!("overruns {}", c.overruns));
    if let Some(st) = s.status() {
        parts.push(format!("the device saw {} CRC errors", st.rx_crc_errors));
    }
    line.set_text_content(Some(&parts.join(" · ")));
    for (k, v) in [
        ("data-samples", s.samples_received().to_string()),
        ("data-crc", c.crc_errors.to_string()),
        ("data-framing", c.framing_errors.to_string()),
        ("data-gaps", c.seq_gaps.to_string()),
        ("data-lost-frames", c.lost_frames.to_string()),
        ("data-lost-batches", c.lost_batches.to_string()),
        ("data-watchdog", c.watchdog_trips.to_string()),
        ("data-overruns", c.overruns.to_string()),
    ] {
        let _ = line.set_attribute(k, &v);
    }
}
