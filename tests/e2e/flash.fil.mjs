// The page's firmware installer against the real bootloaders: simavr (firmware/sim/fil.c
// --bootloader) runs a blank ATmega2560 or ATmega328P whose flash holds only the bootloader
// Debian's Arduino packages ship. The page's Web Serial port is a fake whose bytes go to and
// from the simulated chip's UART (its pseudo-terminal), and whose DTR line resets it: the page
// connects, hears nothing, offers the installer, resets the board through DTR, writes the
// book's firmware (dist/firmware/, hash checked), reads every page back, and connects again to
// the firmware it wrote, whose DeviceHello carries the version the book ships.
//
// Run by `cargo xtask firmware` (and so by `cargo xtask test`) once the harness is built; not
// part of the plain browser suite, which has no harness.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import tty from 'node:tty';
import { useSite, DIST } from './helpers.mjs';

const ROOT = path.join(import.meta.dirname, '..', '..');
const HARNESS = process.env.LOOPBOOK_FIL_HARNESS || path.join(ROOT, 'firmware', 'build', 'sim', 'loopbook-fil');
const BOOTLOADERS = '/usr/share/arduino/hardware/arduino/avr/bootloaders';
const MEGA_BOOT = path.join(BOOTLOADERS, 'stk500v2', 'stk500boot_v2_mega2560.hex');
const ATMEGABOOT = path.join(BOOTLOADERS, 'atmega', 'ATmegaBOOT_168_atmega328.hex');
const SHIPPED = JSON.parse(fs.readFileSync(path.join(DIST, 'firmware', 'firmware.json'), 'utf8'));

const site = useSite();

/// A blank board under simavr: its UART's pseudo-terminal, and its reset line.
async function simBoard(boot, mcu, baud) {
  const child = spawn(HARNESS, ['--bootloader', boot, '--speed', '1', '--baud', String(baud), '--mcu', mcu], {
    stdio: ['pipe', 'pipe', 'inherit'],
  });
  const log = [];
  const pty = await new Promise((resolve, reject) => {
    let buf = '';
    child.stdout.on('data', (d) => {
      buf += d;
      let nl;
      while ((nl = buf.indexOf('\n')) >= 0) {
        const line = buf.slice(0, nl);
        buf = buf.slice(nl + 1);
        log.push(line);
        if (line.startsWith('pty ')) resolve(line.slice(4).trim());
      }
    });
    child.on('exit', (code) => reject(new Error(`the harness ended (${code}): ${log.join(' | ')}`)));
  });
  const rfd = fs.openSync(pty, fs.constants.O_RDWR | fs.constants.O_NOCTTY);
  const wfd = fs.openSync(pty, fs.constants.O_RDWR | fs.constants.O_NOCTTY);
  const input = new tty.ReadStream(rfd);
  input.setRawMode(true);
  const output = new tty.WriteStream(wfd);
  let onBytes = () => {};
  input.on('data', (chunk) => onBytes(chunk));
  input.on('error', () => {});
  output.on('error', () => {});
  return {
    log,
    set onBytes(f) {
      onBytes = f;
    },
    write: (bytes) => output.write(Buffer.from(bytes)),
    reset: () => child.stdin.write('reset\n'),
    async close() {
      child.stdin.write('quit\n');
      await new Promise((r) => {
        const timer = setTimeout(() => child.kill('SIGKILL'), 3000);
        child.on('exit', () => {
          clearTimeout(timer);
          r();
        });
      });
      input.destroy();
      output.destroy();
    },
  };
}

/// The page's navigator.serial: one port, wired to the simulated board through the test.
function installBridgedSerial(usb) {
  const fake = { opens: [], signals: [], busy: false, unplugged: false };
  let controller = null;
  const port = {
    readable: null,
    writable: null,
    addEventListener() {},
    removeEventListener() {},
    getInfo: () => usb,
    async open(options) {
      if (fake.busy) throw new DOMException('Failed to open serial port.', 'NetworkError');
      if (port.readable) throw new DOMException('The port is already open.', 'InvalidStateError');
      fake.opens.push(options.baudRate);
      port.readable = new ReadableStream({
        start(c) {
          controller = c;
        },
      });
      port.writable = new WritableStream({
        write(chunk) {
          if (fake.unplugged) throw new DOMException('The device has been lost.', 'NetworkError');
          window.__toBoard(Array.from(chunk));
        },
      });
      // Opening raises DTR, which resets an Arduino.
      await window.__dtr(true, true);
    },
    async setSignals(s) {
      fake.signals.push(s.dataTerminalReady);
      await window.__dtr(Boolean(s.dataTerminalReady), false);
    },
    async close() {
      controller = null;
      port.readable = null;
      port.writable = null;
      await window.__dtr(false, false);
    },
    async forget() {},
  };
  window.__fromBoard = (bytes) => {
    if (controller && !fake.unplugged) controller.enqueue(new Uint8Array(bytes));
  };
  fake.unplug = () => {
    fake.unplugged = true;
    controller?.error(new DOMException('The device has been lost.', 'NetworkError'));
  };
  fake.replug = () => {
    fake.unplugged = false;
    controller = null;
    port.readable = null;
    port.writable = null;
  };
  const serial = {
    addEventListener() {},
    removeEventListener() {},
    async getPorts() {
      return [port];
    },
    async requestPort() {
      return port;
    },
  };
  Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
  window.__fake = fake;
}

/// The bench page with its serial port bridged to `board`.
async function benchPage(t, board, usb) {
  const page = await site.browser.context.newPage();
  const problems = [];
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  let dtr = false;
  // DTR going on is the reset (the board's reset line is coupled to it through a capacitor).
  await page.exposeFunction('__dtr', (on, opening) => {
    if (on && (!dtr || opening)) board.reset();
    dtr = on;
  });
  await page.exposeFunction('__toBoard', (bytes) => {
    board.write(bytes);
  });
  // The board's bytes go to the page in order.
  let queue = Promise.resolve();
  board.onBytes = (chunk) => {
    const bytes = Array.from(chunk);
    queue = queue.then(() => page.evaluate((b) => window.__fromBoard?.(b), bytes)).catch(() => {});
  };
  await page.addInitScript(installBridgedSerial, usb);
  await page.goto(site.server.url + 'bench.html');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  t.after(() => page.close());
  return { page, problems };
}

async function connectSilent(page) {
  await page.click('[data-bench-connect="serial"]:not([data-choose])');
  await page.waitForSelector('.lb-flash:not([hidden])', { timeout: 20000 });
  // A board with no firmware says nothing; after the usual patience the bar offers the installer.
  await page.waitForSelector('.lb-flash[data-offer="silent"]', { timeout: 20000 });
  await page.click('.lb-flash-open');
  await page.waitForSelector('.lb-flash-panel:not([hidden])');
}

/// Presses Install and waits for the end, keeping every status line shown meanwhile (the
/// click itself sets the state to working, so an end seen afterwards is this one's).
async function installAndWait(page, timeout) {
  await page.click('.lb-flash-go');
  const lines = [];
  const deadline = Date.now() + timeout;
  while (Date.now() < deadline) {
    const [state, text] = await page.evaluate(() => [
      document.querySelector('.lb-flash').dataset.state,
      document.querySelector('.lb-flash-status').textContent,
    ]);
    if (lines.at(-1) !== text) lines.push(text);
    if (state === 'done' || state === 'failed') return state;
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`no end within ${timeout} ms; the status said: ${lines.join(' | ')}`);
}

test('a blank Mega 2560: the wrong board named, then the book firmware through its stk500v2 bootloader', async (t) => {
  const board = await simBoard(MEGA_BOOT, 'atmega2560', 115200);
  t.after(() => board.close());
  const { page, problems } = await benchPage(t, board, { usbVendorId: 0x2341, usbProductId: 0x0042 });
  await connectSilent(page);
  // The USB ids name the board.
  assert.equal(await page.inputValue('.lb-flash-board'), 'mega');
  assert.equal(await page.inputValue('.lb-flash-source'), 'book');
  assert.match(await page.textContent('.lb-flash-help'), new RegExp(`firmware ${SHIPPED.version.replaceAll('.', '\\.')}`));

  // Named an Uno, the board's bootloader does not answer STK500v1: a clear refusal, no harm done.
  await page.selectOption('.lb-flash-board', 'uno');
  assert.equal(await installAndWait(page, 60000), 'failed');
  assert.match(await page.textContent('.lb-flash-status'), /did not answer as an Arduino bootloader/);

  await page.selectOption('.lb-flash-board', 'mega');
  const started = Date.now();
  assert.equal(await installAndWait(page, 180000), 'done', await page.textContent('.lb-flash-status'));
  t.diagnostic(`Mega: written and verified in ${((Date.now() - started) / 1000).toFixed(1)} s`);
  assert.equal(Number(await page.getAttribute('.lb-flash-progress', 'value')), 1);
  // The new firmware answers on the same port at the bench's rate, and it is the book's (the
  // Mega's bootloader leaves for it only after 3 s of silence in simulated time, which on a busy
  // machine is longer in wall time: the page's silences grow until it does).
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 90000 });
  await page.waitForSelector('.lb-flash[data-offer="current"]', { timeout: 10000 });
  assert.match(await page.textContent('.lb-flash-line'), new RegExp(`Firmware ${SHIPPED.version.replaceAll('.', '\\.')} installed and running`));
  assert.match(await page.textContent('.lb-bench-device'), new RegExp(`firmware ${SHIPPED.version.replaceAll('.', '\\.')}`));
  assert.equal(await page.getAttribute('.lb-bench-about-list', 'data-board'), 'Mega');
  const fake = await page.evaluate(() => ({ opens: window.__fake.opens, signals: window.__fake.signals }));
  // Each install opened the bootloader's rate and pulsed DTR off then on.
  assert.deepEqual(fake.signals.slice(-2), [false, true]);
  assert.ok(fake.opens.every((b) => b === 115200), `opened at ${fake.opens}`);
  assert.deepEqual(problems, []);
});

test('an old Nano (ATmegaBOOT, 57600 baud): a held port, a cable pulled mid-write, then installed', async (t) => {
  const board = await simBoard(ATMEGABOOT, 'atmega328p', 57600);
  t.after(() => board.close());
  // A clone's USB chip (CH340) says nothing about the board: the student names it.
  const { page, problems } = await benchPage(t, board, { usbVendorId: 0x1a86, usbProductId: 0x7523 });
  await connectSilent(page);
  await page.selectOption('.lb-flash-board', 'duemilanove');

  // Another program holds the port.
  await page.evaluate(() => (window.__fake.busy = true));
  assert.equal(await installAndWait(page, 30000), 'failed');
  assert.match(await page.textContent('.lb-flash-status'), /another program .* close that program/);
  await page.evaluate(() => (window.__fake.busy = false));

  // The cable is pulled while pages are being written.
  await page.click('.lb-flash-go');
  await page.waitForFunction(() => /Writing page (\d+)/.exec(document.querySelector('.lb-flash-status').textContent)?.[1] >= 20, null, { timeout: 60000 });
  await page.evaluate(() => window.__fake.unplug());
  await page.waitForSelector('.lb-flash[data-state="failed"]', { timeout: 10000 });
  assert.match(await page.textContent('.lb-flash-status'), /broke while installing .* install again/);

  // Plugged in again: the bootloader is untouched, so the same button installs the firmware.
  await page.evaluate(() => window.__fake.replug());
  assert.equal(await installAndWait(page, 180000), 'done', await page.textContent('.lb-flash-status'));
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 30000 });
  await page.waitForSelector('.lb-flash[data-offer="current"]', { timeout: 10000 });
  assert.equal(await page.getAttribute('.lb-bench-about-list', 'data-board'), 'Uno');
  const opens = await page.evaluate(() => window.__fake.opens);
  assert.ok(opens.includes(57600), `the bootloader's rate: ${opens}`);
  assert.deepEqual(problems, []);
});

after(() => {});
