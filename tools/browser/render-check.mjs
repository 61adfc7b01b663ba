// Offline rendering check of the built book (called by tools/check_offline_render.py).
//
//   node render-check.mjs <html-root> <out-dir> <page> [<page> ...]
//
// Serves <html-root> on 127.0.0.1, opens each page in Debian's headless Chromium with every
// other host unresolvable, and fails unless, on each page:
//   * MathJax finished and typeset every math element (no raw TeX left, no MathJax errors);
//   * every <img> loaded (naturalWidth > 0);
//   * no request was made to a host other than 127.0.0.1.
// A full-page screenshot of each page is written to <out-dir>.  Exit code 4 (CHROMIUM_FAILED):
// Chromium itself crashed; tools/check_offline_render.py then runs the check once more.
import fs from 'node:fs';
import path from 'node:path';
import { CHROMIUM_FAILED, isChromiumFailure, isExternal, launchChromium, serveStatic } from './common.mjs';

const [rootArg, outDir, ...pages] = process.argv.slice(2);
if (!rootArg || !outDir || pages.length === 0) {
  console.error('usage: node render-check.mjs <html-root> <out-dir> <page> [...]');
  process.exit(2);
}
const { server, base } = await serveStatic(rootArg);
const browser = await launchChromium();
fs.mkdirSync(outDir, { recursive: true });
let failures = 0;
try {
for (const p of pages) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const external = [];
  page.on('request', (r) => { if (isExternal(r.url())) external.push(r.url()); });
  await page.goto(`${base}/${p}`, { waitUntil: 'load' });
  const result = await page.evaluate(async () => {
    const wantsMathJax = document.querySelectorAll('.math').length > 0;
    for (let i = 0; wantsMathJax && i < 200 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++) {
      await new Promise((r) => setTimeout(r, 50));
    }
    const hasMathJax = !!(window.MathJax && MathJax.startup && MathJax.startup.promise);
    if (hasMathJax) await MathJax.startup.promise;
    const maths = [...document.querySelectorAll('.math')];
    const untypeset = maths.filter((m) => !m.querySelector('mjx-container')).length;
    const imgs = [...document.querySelectorAll('img')];
    await Promise.all(imgs.map((im) => im.complete ? 0 : new Promise((r) => { im.onload = im.onerror = r; })));
    return {
      hasMathJax, maths: maths.length, untypeset,
      mjx: document.querySelectorAll('mjx-container').length,
      merrors: document.querySelectorAll('mjx-merror').length,
      images: imgs.length, brokenImages: imgs.filter((im) => !(im.naturalWidth > 0)).map((im) => im.src),
      citations: document.querySelectorAll('a[href*="bibliography"]').length,
      eqrefs: document.querySelectorAll('a[href*="#equation-"]').length,
    };
  });
  const shot = path.join(outDir, p.replace(/[\/]/g, '_').replace(/\.html$/, '.png'));
  await page.screenshot({ path: shot, fullPage: true });
  const problems = [];
  if (result.maths > 0 && !result.hasMathJax) problems.push('MathJax did not load');
  if (result.untypeset > 0) problems.push(`${result.untypeset} math element(s) not typeset`);
  if (result.merrors > 0) problems.push(`${result.merrors} MathJax error(s)`);
  if (result.brokenImages.length) problems.push(`images not loaded: ${result.brokenImages.join(', ')}`);
  if (external.length) problems.push(`requests off the machine: ${[...new Set(external)].join(', ')}`);
  console.log(`${problems.length ? 'FAIL' : 'ok  '} ${p}: ${result.maths} math, ${result.mjx} typeset, ` +
    `${result.images} images, ${result.citations} citation links, ${result.eqrefs} equation links` +
    `${problems.length ? ' — ' + problems.join('; ') : ''} (screenshot ${shot})`);
  failures += problems.length ? 1 : 0;
  await page.close();
}
} catch (err) {
  if (!isChromiumFailure(err)) throw err;
  console.log(`FAIL chromium: ${String(err.message || err).split('\n')[0]} (Chromium failed, not the page)`);
  process.exit(CHROMIUM_FAILED);
}
await browser.close();
server.close();
process.exit(failures ? 1 : 0);
