// End-to-end test of the live dashboard served by Voilà (called by tools/check_dashboard.py).
//
//   node dashboard-test.mjs <url> <out-dir>
//
// Opens <url> in Debian's headless Chromium with every host other than 127.0.0.1
// unresolvable, waits for the dashboard (its figure <img class="gspnav-figure"> loaded and its
// table filled), records the figure's PNG bytes (a digest of the blob the Image widget shows)
// and the table text, drags the correction-time slider's handle to the left (falling back to
// ArrowLeft key presses), and waits until both the figure and the table have changed.
//
// Exit codes (tools/check_dashboard.py --self-test relies on them):
//   0  the figure and the table changed after the slider moved;
//   3  the dashboard loaded and the slider moved, but the figure or the table did not change
//      (a broken callback or a dead kernel);
//   4  Chromium itself failed: the page's renderer crashed or the browser went away
//      (tools/check_dashboard.py then prints Chromium's log, from DEBUG=pw:browser, and retries once);
//   1  anything else (page or dashboard did not load, slider not found or did not move, or a
//      request left the machine).
// The last line printed is `RESULT <json>`.  Screenshots go to <out-dir>.
import fs from 'node:fs';
import path from 'node:path';
import { CHROMIUM_FAILED, isChromiumFailure, isExternal, launchChromium } from './common.mjs';

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) {
  console.error('usage: node dashboard-test.mjs <url> <out-dir>');
  process.exit(2);
}
const LOAD_MS = +(process.env.DASHBOARD_LOAD_TIMEOUT_MS || 240000);
const CHANGE_MS = +(process.env.DASHBOARD_CHANGE_TIMEOUT_MS || 45000);
fs.mkdirSync(outDir, { recursive: true });

const result = { url, stage: 'launch' };
async function finish(code, message) {
  if (result.crashed || result.disconnected) {
    code = CHROMIUM_FAILED;
    message = `Chromium failed (${result.crashed ? 'renderer crashed' : 'browser disconnected'}) ` +
      `at stage ${result.stage}: ${message}`;
  } else if (code === 0 && result.external_requests && result.external_requests.size) {
    code = 1;
    message = `requests left the machine: ${[...result.external_requests].join(', ')} (${message})`;
  }
  result.message = message;
  result.external_requests = [...(result.external_requests || [])];
  console.log(`${code === 0 ? 'ok  ' : 'FAIL'} dashboard: ${message}`);
  console.log('RESULT ' + JSON.stringify(result));
  await browser.close().catch(() => {});
  process.exit(code);
}

const browser = await launchChromium();
browser.on('disconnected', () => { result.disconnected = true; });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  page.on('crash', () => { result.crashed = true; });
  const external = new Set();
  page.on('request', (r) => { if (isExternal(r.url())) external.add(r.url()); });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text().slice(0, 300)); });
  result.external_requests = external;
  result.console_errors = consoleErrors;

  result.stage = 'load';
  await page.goto(url, { waitUntil: 'commit', timeout: LOAD_MS });

  // The figure is the Image widget's <img>: its src is a blob: URL, new on every update even
  // for equal bytes, so the bytes themselves are compared (FNV-1a digest + length).
  const snapshot = () => page.evaluate(async () => {
    const img = document.querySelector('img.gspnav-figure');
    const table = document.querySelector('.gspnav-table');
    const readout = document.querySelector('.gspnav-t-correction .widget-readout');
    let digest = null;
    if (img && img.src && img.complete && img.naturalWidth > 0) {
      const buf = new Uint8Array(await (await fetch(img.src)).arrayBuffer());
      let h = 0x811c9dc5;
      for (let i = 0; i < buf.length; i++) { h ^= buf[i]; h = Math.imul(h, 0x01000193) >>> 0; }
      digest = `${buf.length}:${h.toString(16)}`;
    }
    return { digest, table: table ? table.innerText.trim() : null,
      readout: readout ? (readout.innerText || readout.value || '').trim() : null };
  });

  result.stage = 'dashboard';
  const t0 = Date.now();
  let before = null;
  while (Date.now() - t0 < LOAD_MS) {
    const s = await snapshot().catch(() => null);
    if (s && s.digest && s.table && s.table.includes('compensated') && s.readout &&
        await page.locator('.gspnav-t-correction .noUi-handle').count() > 0) { before = s; break; }
    await page.waitForTimeout(500);
  }
  if (!before) {
    await page.screenshot({ path: path.join(outDir, 'dashboard-not-loaded.png'), fullPage: true });
    await finish(1, `the dashboard did not appear within ${LOAD_MS / 1000} s`);
  }
  result.load_s = (Date.now() - t0) / 1000;
  result.before = { digest: before.digest, readout: before.readout, table: before.table };
  await page.waitForTimeout(1000);          // let the widget manager settle
  await page.screenshot({ path: path.join(outDir, 'dashboard-before.png'), fullPage: true });

  result.stage = 'move';
  const handle = page.locator('.gspnav-t-correction .noUi-handle').first();
  await handle.scrollIntoViewIfNeeded();
  const box = await handle.boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 - 90, box.y + box.height / 2, { steps: 12 });
  await page.mouse.up();
  result.moved_by = 'drag';
  let readout = (await snapshot()).readout;
  if (readout === before.readout) {
    await handle.focus();
    for (let i = 0; i < 20; i++) await page.keyboard.press('ArrowLeft');
    result.moved_by = 'keyboard';
    await page.waitForTimeout(300);
    readout = (await snapshot()).readout;
  }
  if (readout === before.readout) await finish(1, `the correction-time slider did not move (readout ${readout})`);
  result.readout_after = readout;

  result.stage = 'change';
  const t1 = Date.now();
  let after = null;
  while (Date.now() - t1 < CHANGE_MS) {
    const s = await snapshot().catch(() => null);
    if (s && s.digest && s.digest !== before.digest && s.table && s.table !== before.table) {
      after = s;
      break;
    }
    await page.waitForTimeout(250);
  }
  const last = after || await snapshot().catch(() => ({}));
  result.after = { digest: last.digest, readout: last.readout, table: last.table };
  await page.screenshot({ path: path.join(outDir, 'dashboard-after.png'), fullPage: true });
  if (!after) {
    const what = [last.digest === before.digest ? 'figure' : null,
      last.table === before.table ? 'table' : null].filter(Boolean).join(' and ');
    await finish(3, `slider moved ${before.readout} → ${readout} s but the ${what || 'outputs'} did not ` +
      `change within ${CHANGE_MS / 1000} s`);
  }
  result.update_s = (Date.now() - t1) / 1000;
  await finish(0, `slider ${before.readout} → ${readout} s (${result.moved_by}): figure ${before.digest} → ` +
    `${after.digest}, table changed, after ${result.update_s.toFixed(1)} s ` +
    `(dashboard loaded in ${result.load_s.toFixed(1)} s)`);
} catch (err) {
  const text = err && err.message ? err.message.split('\n')[0] : String(err);
  if (isChromiumFailure(err) && !result.crashed) result.disconnected = true;
  await finish(1, `error at stage ${result.stage}: ${text}`);
}
