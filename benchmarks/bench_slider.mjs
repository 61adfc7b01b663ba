// Slider latency of the live dashboard in headless Chromium (called by benchmarks/bench_slider.py).
//
//   node benchmarks/bench_slider.mjs <url> <out-dir> [moves]
//
// Opens the Voilà page <url> in Debian's headless Chromium (tools/browser/common.mjs: every host but
// 127.0.0.1 unresolvable), waits for the dashboard, then for each of the correction-time slider
// (.gspnav-t-correction) and the magnitude slider (.gspnav-magnitude) focuses its handle and presses
// an arrow key <moves> times (default 20), one move at a time: after each key press it waits until
// the figure <img class="gspnav-figure"> shows a new image and the kernel has answered every message
// (the table updated), then pauses briefly.  Latency of a move = from the key release (keyup event,
// page clock) to the new image decoded (img.decode() resolved after its src changed, page clock);
// also recorded: to the src change (the message arrived) and to the next animation frame after the
// decode (painted).  Prints `RESULT <json>` with every latency in ms.  Exit 0 on success, 1 otherwise.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium } from '../tools/browser/common.mjs';

const [url, outDir, movesArg] = process.argv.slice(2);
if (!url || !outDir) {
  console.error('usage: node bench_slider.mjs <url> <out-dir> [moves]');
  process.exit(2);
}
const MOVES = +(movesArg || 20);
const LOAD_MS = 240000;
const MOVE_MS = 20000;
fs.mkdirSync(outDir, { recursive: true });

// The sliders and the key sequence of each: the correction time walks left from 295.5 s, the
// magnitude (step 0.25 in [-3, 3], from 1) goes up to 3 and then down, so every move changes it.
const SLIDERS = {
  t_correction: { css: '.gspnav-t-correction', keys: Array(MOVES).fill('ArrowLeft') },
  magnitude: { css: '.gspnav-magnitude',
    keys: Array.from({ length: MOVES }, (_, i) => (i < 8 ? 'ArrowRight' : 'ArrowLeft')) },
};

const result = { url, moves: MOVES, stage: 'launch', sliders: {} };
const browser = await launchChromium();
async function finish(code, message) {
  result.message = message;
  console.log(`${code === 0 ? 'ok  ' : 'FAIL'} slider benchmark: ${message}`);
  console.log('RESULT ' + JSON.stringify(result));
  await browser.close().catch(() => {});
  process.exit(code);
}

try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  result.stage = 'load';
  await page.goto(url, { waitUntil: 'commit', timeout: LOAD_MS });
  const t0 = Date.now();
  let ready = false;
  while (Date.now() - t0 < LOAD_MS) {
    ready = await page.evaluate(() => {
      const img = document.querySelector('img.gspnav-figure');
      const table = document.querySelector('.gspnav-table');
      return !!(img && img.complete && img.naturalWidth > 0 && table && table.innerText.includes('compensated') &&
        document.querySelector('.gspnav-t-correction .noUi-handle') &&
        document.querySelector('.gspnav-magnitude .noUi-handle'));
    }).catch(() => false);
    if (ready) break;
    await page.waitForTimeout(500);
  }
  if (!ready) {
    await page.screenshot({ path: path.join(outDir, 'not-loaded.png'), fullPage: true });
    await finish(1, `the dashboard did not appear within ${LOAD_MS / 1000} s`);
  }
  result.load_s = (Date.now() - t0) / 1000;
  await page.waitForTimeout(1500);             // let the widget manager settle

  // In-page probes: the time of the last keyup, and for every src change of the figure the
  // times of the change, of the decoded image and of the next animation frame.
  await page.evaluate(() => {
    const img = document.querySelector('img.gspnav-figure');
    window.__bench = { keyup: null, frames: [] };
    document.addEventListener('keyup', () => { window.__bench.keyup = performance.now(); }, true);
    new MutationObserver(() => {
      const rec = { src: img.src, changed: performance.now(), keyup: window.__bench.keyup };
      window.__bench.frames.push(rec);
      img.decode().then(() => {
        rec.decoded = performance.now();
        requestAnimationFrame(() => { rec.painted = performance.now(); });
      }).catch(() => { rec.failed = true; });
    }).observe(img, { attributes: true, attributeFilter: ['src'] });
  });

  for (const [name, spec] of Object.entries(SLIDERS)) {
    result.stage = `move ${name}`;
    const handle = page.locator(`${spec.css} .noUi-handle`).first();
    await handle.scrollIntoViewIfNeeded();
    await handle.focus();
    const runs = [];
    for (const key of spec.keys) {
      const before = await page.evaluate(() => ({ n: window.__bench.frames.length,
        table: document.querySelector('.gspnav-table').innerText }));
      await page.keyboard.press(key);
      const tw = Date.now();
      let rec = null;
      while (Date.now() - tw < MOVE_MS) {
        rec = await page.evaluate((b) => {
          const f = window.__bench.frames;
          const last = f.length > b.n ? f[f.length - 1] : null;
          const table = document.querySelector('.gspnav-table').innerText;
          return last && last.painted && table !== b.table ? last : null;
        }, before);
        if (rec) break;
        await page.waitForTimeout(5);
      }
      if (!rec) {
        await page.screenshot({ path: path.join(outDir, `no-update-${name}.png`), fullPage: true });
        await finish(1, `${name}: no new figure within ${MOVE_MS / 1000} s after ${key}`);
      }
      const readout = await page.locator(`${spec.css} .widget-readout`).first().innerText().catch(() => '');
      runs.push({ key, readout: readout.trim(), changed_ms: rec.changed - rec.keyup,
        decoded_ms: rec.decoded - rec.keyup, painted_ms: rec.painted - rec.keyup });
      await page.waitForTimeout(250);          // the kernel idle again before the next move
    }
    result.sliders[name] = runs;
  }
  await page.screenshot({ path: path.join(outDir, 'after.png'), fullPage: true });
  await finish(0, `${Object.keys(SLIDERS).length} sliders x ${MOVES} moves (dashboard loaded in ` +
    `${result.load_s.toFixed(1)} s)`);
} catch (err) {
  await finish(1, `error at stage ${result.stage}: ${err && err.message ? err.message.split('\n')[0] : err}`);
}
