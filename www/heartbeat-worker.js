// The bench page's heartbeat clock. Timers of a hidden tab's page are throttled to 1 Hz or
// slower; a dedicated worker's are not, so the page sends its Heartbeat frame on each tick
// from here. The device's own watchdog stays the real guarantee.
setInterval(() => postMessage(0), 100);
