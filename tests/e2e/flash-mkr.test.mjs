// The installer's MKR Zero path in the page: the board's sketch port says nothing, the student
// gives the .bin the Arduino IDE exported, the page restarts the board through the 1200-baud
// touch, the board comes back as its bootloader's port (another USB product id, not yet allowed
// to this site, so the student chooses it), and the page writes the image through SAM-BA. The
// bootloader is a model written here after Arduino's (ArduinoCore-samd,
// bootloaders/zero/sam_ba_monitor.c): binary mode, version with the Arduino extensions, erase,
// the SRAM buffer copied to flash, CRC-16/XMODEM of a range, the reset through AIRCR; flash
// bits only go from 1 to 0 until erased. The native tests of crates/flash/src/samba.rs check
// the session against a finer model (USB packets); this one checks the page around it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useSite } from './helpers.mjs';

const site = useSite();

function installMkr() {
  const SKETCH = 0x2000;
  const FLASH = 256 * 1024;
  const fake = { opens: [], touched: false, reset: false, commands: [], flash: new Uint8Array(FLASH).fill(0xff) };
  // The bootloader's own 8 KiB, which nothing may change.
  for (let i = 0; i < SKETCH; i++) fake.flash[i] = (i * 7 + 3) & 0xff;
  const sram = new Uint8Array(32 * 1024);
  const crc16 = (bytes) => {
    let c = 0;
    for (const b of bytes) {
      c ^= b << 8;
      for (let i = 0; i < 8; i++) c = c & 0x8000 ? ((c << 1) ^ 0x1021) & 0xffff : (c << 1) & 0xffff;
    }
    return c;
  };
  const hex8 = (v) => v.toString(16).toUpperCase().padStart(8, '0');
  const ports = [];
  const makePort = (usb, speak) => {
    let controller = null;
    const port = {
      readable: null,
      writable: null,
      addEventListener() {},
      removeEventListener() {},
      getInfo: () => usb,
      async open(options) {
        fake.opens.push([usb.usbProductId, options.baudRate]);
        port.baud = options.baudRate;
        port.readable = new ReadableStream({ start: (c) => (controller = c) });
        port.writable = new WritableStream({ write: (chunk) => speak(chunk, (bytes) => controller?.enqueue(new Uint8Array(bytes))) });
      },
      async setSignals() {},
      async close() {
        controller = null;
        port.readable = null;
        port.writable = null;
        // The 1200-baud touch: the sketch restarts the board into its bootloader, which comes
        // back as another USB device; the sketch's port is gone meanwhile.
        if (port.baud === 1200 && usb.usbProductId === 0x804f) {
          fake.touched = true;
          ports.splice(ports.indexOf(port), 1);
          fake.bootloader = makePort({ usbVendorId: 0x2341, usbProductId: 0x004f }, bootloader());
        }
      },
      async forget() {},
      lose() {
        controller?.error(new DOMException('The device has been lost.', 'NetworkError'));
      },
    };
    return port;
  };
  // The sketch on the board is not Loopbook's: it says nothing.
  ports.push(makePort({ usbVendorId: 0x2341, usbProductId: 0x804f }, () => {}));
  function bootloader() {
    let line = '';
    let data = null; // [address, remaining]
    let source = 0;
    return (chunk, answer) => {
      const say = (s) => answer([...s].map((c) => c.charCodeAt(0)));
      for (const b of chunk) {
        if (data) {
          sram[data[0] - 0x20000000] = b;
          data[0]++;
          if (--data[1] === 0) data = null;
          continue;
        }
        if (b === 0xff || b === 0x0a || b === 0x0d) continue;
        if (b !== 0x23) {
          line += String.fromCharCode(b);
          continue;
        }
        const cmd = line[0];
        const [a, n] = line.slice(1).split(',').map((x) => parseInt(x, 16));
        line = '';
        fake.commands.push(cmd);
        switch (cmd) {
          case 'N':
            say('\n\r');
            break;
          case 'V':
            say('v2.0 [Arduino:XYZ] Apr 11 2019 13:09:49\n\r');
            break;
          case 'X':
            fake.flash.fill(0xff, a);
            say('X\n\r');
            break;
          case 'S':
            data = [a, n];
            break;
          case 'Y':
            if (n === 0) source = a;
            else for (let i = 0; i < n; i++) fake.flash[a + i] &= sram[source - 0x20000000 + i];
            say('Y\n\r');
            break;
          case 'Z':
            say(`Z${hex8(crc16(fake.flash.subarray(a, a + n)))}#\n\r`);
            break;
          case 'W':
            if (a === 0xe000ed0c && n === 0x05fa0004) {
              fake.reset = true;
              fake.bootloader.lose();
            }
            break;
          default:
            break;
        }
      }
    };
  }
  const serial = {
    addEventListener() {},
    removeEventListener() {},
    // The bootloader's port was never allowed to this site: getPorts() does not list it.
    async getPorts() {
      return ports.slice();
    },
    async requestPort() {
      return fake.bootloader || ports[0];
    },
  };
  Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
  window.__mkr = fake;
}

/// A sketch as the Arduino IDE exports it for the MKR Zero: linked at 0x2000, its vector table
/// first (the initial stack pointer at the top of the 32 KiB SRAM, a Thumb reset vector).
function sketchBin(bytes) {
  const bin = Buffer.alloc(bytes);
  let x = 12345;
  for (let i = 0; i < bytes; i++) {
    x = (x * 1103515245 + 12345) >>> 0;
    bin[i] = x >>> 24;
  }
  bin.writeUInt32LE(0x20008000, 0);
  bin.writeUInt32LE(0x2000 + 0x1d5, 4);
  return bin;
}

test('MKR Zero: a .bin through the 1200-baud reset and the SAM-BA bootloader, its port chosen', async (t) => {
  const page = await site.browser.context.newPage();
  const problems = [];
  page.on('console', (m) => m.type() === 'error' && problems.push(m.text()));
  page.on('pageerror', (e) => problems.push(e.message));
  await page.addInitScript(installMkr);
  await page.goto(site.server.url + 'bench.html');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  t.after(() => page.close());

  await page.click('[data-bench-connect="serial"]:not([data-choose])');
  await page.waitForSelector('.lb-flash[data-offer="silent"]', { timeout: 20000 });
  await page.click('.lb-flash-open');
  // Its USB ids name the board; the book ships no image for it, so the file is the student's.
  assert.equal(await page.inputValue('.lb-flash-board'), 'mkrzero');
  assert.equal(await page.inputValue('.lb-flash-source'), 'file');
  assert.match(await page.textContent('.lb-flash-help'), /Export Compiled Binary/);
  // No file yet: nothing happens to the board.
  await page.click('.lb-flash-go');
  assert.match(await page.textContent('.lb-flash-status'), /Choose the \.bin file first/);
  assert.equal(await page.evaluate(() => window.__mkr.touched), false);

  const bin = sketchBin(40000);
  await page.setInputFiles('.lb-flash-file', { name: 'loopbook.ino.mkrzero.bin', mimeType: 'application/octet-stream', buffer: bin });
  await page.click('.lb-flash-go');
  // The bootloader's port is new to this site: the page asks the student to choose it.
  await page.waitForSelector('.lb-flash-boot-port:not([hidden])', { timeout: 10000 });
  assert.match(await page.textContent('.lb-flash-status'), /choose it/);
  await page.click('.lb-flash-boot-port');
  await page.waitForSelector('.lb-flash[data-state="done"], .lb-flash[data-state="failed"]', { timeout: 60000 });
  assert.equal(await page.getAttribute('.lb-flash', 'data-state'), 'done', await page.textContent('.lb-flash-status'));
  assert.match(await page.textContent('.lb-flash-status'), /Installed and verified.*connect the Arduino again/);

  const fake = await page.evaluate(() => ({
    opens: window.__mkr.opens,
    reset: window.__mkr.reset,
    commands: [...new Set(window.__mkr.commands)].join(''),
    sketch: Array.from(window.__mkr.flash.subarray(0x2000, 0x2000 + 40000)),
    boot: window.__mkr.flash.subarray(0, 0x2000).every((b, i) => b === ((i * 7 + 3) & 0xff)),
    after: window.__mkr.flash.subarray(0x2000 + 40000).every((b) => b === 0xff),
  }));
  // The sketch's port at the bench's rate, then at 1200 (the touch), then the bootloader's.
  assert.deepEqual(fake.opens.map(([pid, baud]) => `${pid.toString(16)}@${baud}`), ['804f@115200', '804f@1200', '4f@115200']);
  assert.equal(fake.commands, 'NVXSYZW');
  assert.ok(Buffer.from(fake.sketch).equals(bin), 'the flash holds the .bin from 0x2000');
  assert.ok(fake.boot, 'the bootloader is untouched');
  assert.ok(fake.after, 'nothing written past the image');
  assert.equal(fake.reset, true);
  assert.deepEqual(problems, []);
});
