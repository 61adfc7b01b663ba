// Kernel-free slider check of the built book (called by tools/check_dashboard.py).
//
//   node static-slider-check.mjs <html-root> <page> <out-dir>
//
// Serves <html-root> on 127.0.0.1 (the same tiny static server as render-check.mjs), opens
// <page> in Debian's headless Chromium with every host other than 127.0.0.1 unresolvable and,
// for every block of precomputed frames (.gspnav-static, from gspnav.display.static_widgets), moves
// each of its two range sliders with the keyboard (focus + ArrowLeft/ArrowRight, which fires
// the slider's `input` event as a reader's drag does) and requires that
//   * the slider's value changed,
//   * the displayed image changed: its src is a different embedded PNG (data: URI compared
//     byte for byte) and the new image decoded (naturalWidth > 0),
//   * the table under it changed, and the value label too;
// and that no request left 127.0.0.1.  Screenshots before and after go to <out-dir>.
import fs from 'node:fs';
import path from 'node:path';
import { CHROMIUM_FAILED, isChromiumFailure, isExternal, launchChromium, serveStatic } from './common.mjs';

const [rootArg, pageArg, outDir] = process.argv.slice(2);
if (!rootArg || !pageArg || !outDir) {
  console.error('usage: node static-slider-check.mjs <html-root> <page> <out-dir>');
  process.exit(2);
}
const { server, base } = await serveStatic(rootArg);
const browser = await launchChromium();
fs.mkdirSync(outDir, { recursive: true });
const problems = [];
try {
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
const external = new Set();
page.on('request', (r) => { if (isExternal(r.url())) external.add(r.url()); });
const jsErrors = [];
// sphinx-thebe declares THEBE_JS_URL twice on every JB1 page: known and harmless
page.on('pageerror', (e) => { const m = String(e.message || e); if (!m.includes('THEBE_JS_URL')) jsErrors.push(m); });
await page.goto(`${base}/${pageArg}`, { waitUntil: 'load' });

const blocks = page.locator('.gspnav-static');
const n = await blocks.count();
if (n === 0) problems.push('no kernel-free slider block (.gspnav-static) on the page');
await page.screenshot({ path: path.join(outDir, 'static-before.png'), fullPage: true });

const state = (block) => block.evaluate(async (el) => {
  const img = el.querySelector('img.gspnav-static-figure');
  if (img && !img.complete) await new Promise((r) => { img.onload = img.onerror = r; });
  return {
    src: img ? img.getAttribute('src') : null, width: img ? img.naturalWidth : 0,
    table: (el.querySelector('pre.gspnav-static-table') || {}).textContent || null,
    t: el.querySelector('input.gspnav-static-t').value, k: el.querySelector('input.gspnav-static-k').value,
    tLabel: el.querySelector('.gspnav-static-t-value').textContent,
    kLabel: el.querySelector('.gspnav-static-k-value').textContent,
    frames: +el.dataset.frames, frame: el.dataset.frame,
  };
});

for (let b = 0; b < n; b++) {
  const block = blocks.nth(b);
  await block.scrollIntoViewIfNeeded();
  for (const [cls, key, label] of [['gspnav-static-t', 't', 'tLabel'], ['gspnav-static-k', 'k', 'kLabel']]) {
    const before = await state(block);
    const slider = block.locator(`input.${cls}`);
    const max = +(await slider.getAttribute('max'));
    // move towards the end that is further away
    const dir = +before[key] > max / 2 ? 'ArrowLeft' : 'ArrowRight';
    await slider.focus();
    await page.keyboard.press(dir);
    await page.keyboard.press(dir);
    await page.waitForTimeout(100);
    const after = await state(block);
    const what = `block ${b + 1}, slider ${cls} ${before[label]} → ${after[label]}`;
    const bad = [];
    if (after[key] === before[key]) bad.push('slider value did not change');
    if (!after.src || !after.src.startsWith('data:image/png;base64,')) bad.push('image is not an embedded PNG');
    if (after.src === before.src) bad.push('image did not change');
    if (!(after.width > 0)) bad.push('new image did not decode');
    if (after.table === before.table) bad.push('table did not change');
    if (after[label] === before[label]) bad.push('value label did not change');
    console.log(`${bad.length ? 'FAIL' : 'ok  '} ${pageArg}: ${what}: frame ${before.frame} → ${after.frame} ` +
      `of ${after.frames}, PNG ${before.src ? before.src.length : 0} → ${after.src ? after.src.length : 0} ` +
      `base64 chars${bad.length ? ' — ' + bad.join('; ') : ''}`);
    if (bad.length) problems.push(`${what}: ${bad.join('; ')}`);
  }
}
await page.screenshot({ path: path.join(outDir, 'static-after.png'), fullPage: true });
if (external.size) problems.push(`requests off the machine: ${[...external].join(', ')}`);
if (jsErrors.length) problems.push(`JavaScript errors: ${jsErrors.join(' | ')}`);
console.log(`${problems.length ? 'FAIL' : 'ok  '} ${pageArg}: ${n} kernel-free slider block(s)` +
  `${problems.length ? ' — ' + problems.join('; ') : ''} (screenshots in ${outDir})`);
} catch (err) {
  if (!isChromiumFailure(err)) throw err;
  console.log(`FAIL chromium: ${String(err.message || err).split('\n')[0]} (Chromium failed, not the page)`);
  process.exit(CHROMIUM_FAILED);
}
await browser.close();
server.close();
process.exit(problems.length ? 1 : 0);
