// Lighthouse (performance only) over the lab pages of a served build, on its mobile profile
// (a mid-range phone on a slow 4G link, CPU slowed 4×) and its desktop profile, printing each
// score against the goals of the book on a phone: mobile performance ≥ 0.9, total blocking
// time ≤ 200 ms, largest contentful paint ≤ 2.5 s; desktop ≥ 0.95. A measurement, not a test:
// the scores move with the machine's load. Run by `cargo xtask bench-web`, which serves the
// site (with its gzip copies) and passes its URL and the pages.
//
//   node run.mjs http://127.0.0.1:PORT/ hexamotor-velocity.html ball-beam.html …
import lighthouse from 'lighthouse';
import desktopConfig from 'lighthouse/core/config/desktop-config.js';
import * as chromeLauncher from 'chrome-launcher';

const [base, ...pages] = process.argv.slice(2);
if (!base || pages.length === 0) {
  console.error('usage: node run.mjs BASE_URL PAGE…');
  process.exit(2);
}

const chrome = await chromeLauncher.launch({
  chromePath: process.env.CHROMIUM || '/usr/bin/chromium',
  chromeFlags: [
    '--headless',
    '--no-sandbox',
    '--disable-gpu',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
  ],
});

const GOALS = {
  mobile: { score: 0.9, tbt: 200, lcp: 2500 },
  desktop: { score: 0.95 },
};
const mark = (ok) => (ok ? 'ok' : 'MISSES');
const rows = [];
try {
  for (const page of pages) {
    for (const profile of ['mobile', 'desktop']) {
      const flags = { port: chrome.port, output: 'json', logLevel: 'error', onlyCategories: ['performance'] };
      const config = profile === 'desktop' ? desktopConfig : undefined;
      const result = await lighthouse(base + page, flags, config);
      const lhr = result.lhr;
      const score = lhr.categories.performance.score;
      const tbt = lhr.audits['total-blocking-time'].numericValue;
      const lcp = lhr.audits['largest-contentful-paint'].numericValue;
      const tti = lhr.audits.interactive?.numericValue ?? NaN;
      const goal = GOALS[profile];
      const ok = score >= goal.score && (goal.tbt === undefined || tbt <= goal.tbt) && (goal.lcp === undefined || lcp <= goal.lcp);
      rows.push({ page, profile, score, tbt, lcp, tti, ok });
      console.log(
        `${page.padEnd(26)} ${profile.padEnd(8)} performance ${score.toFixed(2)} (goal ≥ ${goal.score})  ` +
          `TBT ${tbt.toFixed(0).padStart(5)} ms${goal.tbt ? ` (≤ ${goal.tbt})` : ''}  ` +
          `LCP ${(lcp / 1000).toFixed(2)} s${goal.lcp ? ` (≤ ${goal.lcp / 1000})` : ''}  ` +
          `interactive ${(tti / 1000).toFixed(2)} s  ${mark(ok)}`,
      );
    }
  }
} finally {
  await chrome.kill();
}
const missed = rows.filter((r) => !r.ok).length;
console.log(`\nlighthouse: ${rows.length - missed} of ${rows.length} runs meet their goals`);
