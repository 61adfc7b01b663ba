// The book's printable edition (`make pdf`): the single-page HTML build (jupyter-book's singlehtml
// builder) served on 127.0.0.1 and printed by Debian's Chromium through playwright-core, offline
// (common.mjs: every host but 127.0.0.1 unresolvable).  Before printing it waits for the page's
// images and for MathJax to typeset every equation; the print stylesheet _static/gspnav-print.css
// replaces the interactive elements by their default frame and a note and sets the text at 10 pt.
// Laid out at the text's width, a table wider than the page is scaled to fit it (to 70 % at the
// least), and the print fails if anything still sticks out or a box would cut its content off:
// Chromium would shrink every page of the book to fit its widest line.  A4, page numbers in the
// footer; a tagged PDF with its outline (bookmarks from the headings: Chromium writes the outline
// only into a tagged PDF), which tools/check_pdf.py reads.
//
//   node print-pdf.mjs <singlehtml folder> <output.pdf>
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, serveStatic, isExternal } from './common.mjs';

const [root, out] = process.argv.slice(2);
if (!root || !out) {
  console.error('usage: node print-pdf.mjs <singlehtml folder> <output.pdf>');
  process.exit(2);
}
if (!fs.existsSync(path.join(root, 'index.html'))) {
  console.error(`print-pdf: no index.html in ${root} (build it with jupyter-book --builder singlehtml)`);
  process.exit(2);
}

/** The paper and its margins (mm), and the width they leave for the text in CSS px (96 per inch). */
const PAPER = { format: 'A4', widthMm: 210, margin: { top: 18, bottom: 20, left: 16, right: 16 } };
const TEXT_WIDTH_PX = Math.floor((PAPER.widthMm - PAPER.margin.left - PAPER.margin.right) / 25.4 * 96);
/** Examples named when something is wider than the page. */
const EXAMPLES = 3;

/** The least scale of a table made to fit the page (85 % of the 10-pt text: 6 pt at the least). */
const TABLE_MIN_SCALE = 0.7;

/** Runs in the page, laid out for print at the text's width: every table wider than the page
 *  scaled (CSS zoom) to fit it, as a typesetter shrinks a wide table rather than the book, down to
 *  `least`; the scales applied. */
function fitTables({ width, least }) {
  const scales = [];
  for (const t of document.querySelectorAll('.bd-article table')) {
    const box = t.getBoundingClientRect();
    // its rows, not its box: a table held to the column (max-width) lets its rows stick out
    const right = Math.max(box.right, ...[...t.rows].map((r) => r.getBoundingClientRect().right));
    if (right <= width || box.width === 0) continue;
    const scale = Math.floor(((width - box.left) / (right - box.left)) * 1000) / 1000;
    if (scale < least) continue;              // left as it is: the overflow check names it
    t.style.zoom = String(scale);
    scales.push(scale);
  }
  return scales;
}

/** Runs in the page, laid out for print at the text's width: what sticks out of it.  Chromium
 *  shrinks the whole document to fit its widest line, so one wide line would print every page
 *  small; a box that scrolls on screen (overflow other than visible) would cut its text off. */
function overflow({ width, examples }) {
  const SLACK = 2;
  const name = (el) => `${el.tagName.toLowerCase()}${el.className ? '.' + String(el.className).split(' ')[0] : ''}`
    + ` "${el.textContent.replace(/\s+/g, ' ').trim().slice(0, 60)}"`;
  const wide = [];
  const cut = [];
  // in document order, each element after its parent: whether it lies inside a box that clips
  const inside = new Map([[document.body, false]]);
  // MathJax's own boxes (its extenders clip by design) are skipped: an equation is measured whole
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_ELEMENT, {
    acceptNode: (el) => (el.parentElement.tagName === 'MJX-CONTAINER' ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT),
  });
  for (let el = walker.nextNode(); el; el = walker.nextNode()) {
    const parent = el.parentElement;
    const clips = getComputedStyle(el).overflowX !== 'visible';
    const within = inside.get(parent);
    inside.set(el, within || clips);
    const box = el.getBoundingClientRect();
    if (box.width === 0) continue;
    if (clips && el.clientWidth > 0 && el.scrollWidth > el.clientWidth + SLACK) cut.push(name(el));
    if (!within && box.right > width + SLACK && parent.getBoundingClientRect().right <= width + SLACK) {
      wide.push(`${name(el)} to ${Math.round(box.right)} px`);
    }
  }
  return { wide: wide.length, wideExamples: wide.slice(0, examples), cut: cut.length, cutExamples: cut.slice(0, examples),
    scrollWidth: document.documentElement.scrollWidth };
}

const FOOTER = '<div style="width: 100%; font-size: 8px; color: #444; text-align: center;">'
  + '<span class="pageNumber"></span> / <span class="totalPages"></span></div>';

// The single page is the root document (book/intro.html; index.html only redirects to it), but
// Sphinx's singlehtml builder writes its links as if it lay at the top of the tree (_static/...,
// _images/...): it is served at the top, under its own file name.
const index = fs.readFileSync(path.join(root, 'index.html'), 'utf8');
const target = (index.match(/http-equiv="Refresh" content="0; url=([^"]+)"/) || [null, 'index.html'])[1];
const single = path.basename(target);
const t0 = Date.now();
const { server, base } = await serveStatic(root, { [single]: path.join(root, target) });
const browser = await launchChromium();
let code = 0;
try {
  const page = await browser.newPage();
  const external = new Set();
  page.on('request', (r) => { if (isExternal(r.url())) external.add(r.url()); });
  await page.emulateMedia({ media: 'print' });
  await page.goto(`${base}/${single}`, { waitUntil: 'load', timeout: 300000 });
  // MathJax 3 (sphinx-mathjax-offline): its startup promise resolves once the page is typeset
  const math = await page.evaluate(async () => {
    const mj = window.MathJax;
    if (!mj || !mj.startup || !mj.startup.promise) return { mathjax: false };
    await mj.startup.promise;
    if (mj.typesetPromise) await mj.typesetPromise();
    return { mathjax: true, typeset: document.querySelectorAll('mjx-container').length,
      raw: document.querySelectorAll('.math:not(:has(mjx-container))').length };
  });
  if (!math.mathjax) throw new Error('MathJax was not loaded: the equations would print as TeX source');
  if (math.raw > 0) throw new Error(`${math.raw} equations left untypeset by MathJax`);
  // every image decoded (the figures are files and inline PNGs)
  const broken = await page.evaluate(async () => {
    const imgs = [...document.images];
    await Promise.all(imgs.map((i) => (i.complete ? null : new Promise((ok) => { i.onload = ok; i.onerror = ok; }))));
    return imgs.filter((i) => !i.naturalWidth).map((i) => i.getAttribute('src').slice(0, 80));
  });
  if (broken.length) throw new Error(`${broken.length} images did not load: ${broken.slice(0, 3).join(', ')}`);
  if (external.size) throw new Error(`requests off the machine: ${[...external].slice(0, 3).join(', ')}`);
  // laid out at the text's width, nothing may stick out or be cut off (the PDF would print small)
  const t1 = Date.now();
  await page.setViewportSize({ width: TEXT_WIDTH_PX, height: 1000 });
  const scaled = await page.evaluate(fitTables, { width: TEXT_WIDTH_PX, least: TABLE_MIN_SCALE });
  const fit = await page.evaluate(overflow, { width: TEXT_WIDTH_PX, examples: EXAMPLES });
  if (fit.wide || fit.cut) {
    throw new Error(`${fit.wide} element(s) wider than the page's ${TEXT_WIDTH_PX} px (the document `
      + `${fit.scrollWidth} px: Chromium would shrink every page to fit): ${fit.wideExamples.join('; ')}; `
      + `${fit.cut} box(es) that would cut their content off: ${fit.cutExamples.join('; ')}`);
  }
  const t2 = Date.now();
  fs.mkdirSync(path.dirname(path.resolve(out)), { recursive: true });
  await page.pdf({
    path: out, format: PAPER.format, printBackground: true, tagged: true, outline: true, displayHeaderFooter: true,
    headerTemplate: '<div></div>', footerTemplate: FOOTER,
    margin: Object.fromEntries(Object.entries(PAPER.margin).map(([k, mm]) => [k, `${mm}mm`])),
  });
  const bytes = fs.statSync(out).size;
  const tables = scaled.length ? `, ${scaled.length} wide table(s) scaled to fit (the least to `
    + `${Math.round(Math.min(...scaled) * 100)} %)` : '';
  const s = (a, b) => ((b - a) / 1000).toFixed(1);
  console.log(`print-pdf: ${out} (${(bytes / 1e6).toFixed(1)} MB, ${math.typeset} equations typeset${tables}) `
    + `in ${s(t0, Date.now())} s: loaded and typeset ${s(t0, t1)} s, fitted ${s(t1, t2)} s, printed ${s(t2, Date.now())} s`);
} catch (err) {
  console.error(`print-pdf: ${String((err && err.message) || err).split('\n')[0]}`);
  code = 1;
} finally {
  await browser.close().catch(() => {});
  server.close();
}
process.exit(code);
