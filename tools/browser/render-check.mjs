// Offline rendering check of the built book: the check `render` of tools/browser/run-checks.mjs
// (tools/check_offline_render.py makes its jobs and judges the report).
//
//   args { root, pages, out, screenshots, axe, fonts }: serves <root> on 127.0.0.1 and opens each of
//   <pages> in headless Chromium, 1400 px wide, with every other host unresolvable; <screenshots>
//   'all' pages, only the pages with a problem or a fault ('faults'), or 'none', into <out>.
//   With <axe> (axe-core's rule tags), the accessibility audit of axe-check.mjs then runs on the
//   same loaded page (the page's entry gets its `violations`): one load of each page serves both
//   checks (tools/check_accessibility.py judges the audit).
//
// Hard problems (the page fails, code 1):
//   * MathJax did not finish or left math untypeset (raw TeX) or reported errors;
//   * an <img> did not load (naturalWidth 0);
//   * a request went to a host other than 127.0.0.1.
//
// Faults a reader sees, counted per page (the result's `report`; tools/check_offline_render.py
// compares the counts with the ceilings of tools/render_baseline.json):
//   wide_math          a display equation wider than its column (MathJax container);
//   wide_output        a text output wider than its column: a <pre> or a notebook output block
//                      whose content overflows its box or the column (a table that scrolls inside
//                      its own container is fine: only the box the reader sees is measured);
//   page_overflow      the page itself scrolls horizontally (1 or 0);
//   pipe_paragraph     a <p> whose text starts with "| " or "|-" (a Markdown table rendered as a
//                      paragraph; "|cos| is …" is an absolute value, not a table);
//   doubled_number     a heading numbered twice ("4.1. 1. The measurement model");
//   uncaptioned_image  (chapter pages, notebooks/*) an image of the content that is not inside a
//                      <figure> with a <figcaption> carrying a figure number ("Fig. 3");
//   wide_code          a code cell's source wider than its box (it scrolls sideways; a folded
//                      cell is opened to be measured);
//   harness_word       (chapter pages) a visible "nbval", "self-test", "make test",
//                      "byte for byte" / "byte-for-byte" or "assert" (folded or hidden cells do
//                      not count: only rendered text is read);
//   small_font         a figure whose smallest text is shown under the least size its record allows
//                      (<fonts>: the figure registry's record by figure label, from
//                      data/figures/text_sizes.json: smallest size in points, the dpi of its PNG):
//                      size_pt × dpi / 72 × the scale at which the page shows the image (its width
//                      on the page over its natural width); also a recorded figure whose PNG is
//                      far wider than the figure at that dpi (the record would not hold), whose kind
//                      (slider frames or a PNG) is not what the page shows, slider frames shown
//                      narrower than the record's min_frame_width_px, and, on a chapter
//                      page, a figure with an image and no record (it could not be measured).
// Pages load side by side, each in one of the runner's slots (common.mjs runJobs), each in a tab
// that is done with an earlier page of the list (a reader clicking through the book).
import fs from 'node:fs';
import path from 'node:path';
import { auditLoaded } from './axe-check.mjs';
import { forget, isChromiumFailure } from './common.mjs';

/** Width of the page in the check: a reader's desktop window. */
export const VIEWPORT = { width: 1400, height: 900 };
/** Screenshots are cut at this height (px). */
const SHOT_MAX_PX = 12000;
/** Time allowed to load, measure and photograph one page, ms. */
const TIMEOUT_MS = 120000;

/** Runs in the page: the counts of every fault kind, with a few examples of each. */
function measure({ chapter, fonts }) {
  const EXAMPLES = 5;
  const article = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
  const counts = { wide_math: 0, wide_output: 0, page_overflow: 0, pipe_paragraph: 0,
    doubled_number: 0, uncaptioned_image: 0, harness_word: 0, wide_code: 0, small_font: 0 };
  const examples = Object.fromEntries(Object.keys(counts).map((k) => [k, []]));
  const add = (kind, what) => {
    counts[kind] += 1;
    if (examples[kind].length < EXAMPLES) examples[kind].push(String(what).replace(/\s+/g, ' ').trim().slice(0, 120));
  };
  const right = (el) => el.getBoundingClientRect().right;
  const colRect = article.getBoundingClientRect();
  const colStyle = getComputedStyle(article);
  const colRight = colRect.right - parseFloat(colStyle.paddingRight || '0');
  const SLACK = 2;   // px: rounding of sub-pixel layouts

  // display equations: the typeset math against the box of its container
  for (const c of article.querySelectorAll('mjx-container[display="true"]')) {
    const math = c.querySelector('mjx-math');
    const width = Math.max(c.scrollWidth, math ? math.getBoundingClientRect().width : 0);
    if (width > c.clientWidth + SLACK || right(c) > colRight + SLACK) {
      let tex = '';
      try { tex = MathJax.startup.document.getMathItemsWithin(c)[0].math; } catch (e) { tex = ''; }
      add('wide_math', `${Math.round(width)} px in ${c.clientWidth} px ${tex}`);
    }
  }

  // text outputs: each notebook output block once, then every other <pre> (not code input)
  const overflows = (el) => el.scrollWidth > el.clientWidth + SLACK || right(el) > colRight + SLACK;
  const seen = new Set();
  for (const out of article.querySelectorAll('.cell_output')) {
    const boxes = [out, ...out.querySelectorAll('.output, pre')];
    const bad = boxes.find((b) => b.clientWidth > 0 && overflows(b));
    out.querySelectorAll('pre').forEach((p) => seen.add(p));
    if (bad) add('wide_output', `${bad.scrollWidth} px in ${bad.clientWidth} px: ${bad.textContent.slice(0, 80)}`);
  }
  for (const pre of article.querySelectorAll('pre')) {
    if (seen.has(pre) || pre.closest('.cell_input') || pre.clientWidth === 0) continue;
    if (overflows(pre)) add('wide_output', `${pre.scrollWidth} px in ${pre.clientWidth} px: ${pre.textContent.slice(0, 80)}`);
  }
  // code cells that scroll sideways: a line of the cell's source wider than its box (folded cells
  // count as well: a reader who opens one sees the same box)
  for (const pre of article.querySelectorAll('.cell_input pre')) {
    const hidden = pre.clientWidth === 0;
    const details = hidden ? pre.closest('details') : null;
    if (details) details.open = true;
    if (pre.clientWidth > 0 && pre.scrollWidth > pre.clientWidth + SLACK) {
      const longest = pre.textContent.split('\n').reduce((a, b) => (b.length > a.length ? b : a), '');
      add('wide_code', `${pre.scrollWidth} px in ${pre.clientWidth} px: ${longest.length} characters: ${longest.slice(0, 60)}`);
    }
    if (details) details.open = false;
  }
  // a table (or anything else) that is not inside a scrolling box and sticks out of the column
  for (const t of article.querySelectorAll('table')) {
    if (t.closest('.cell_output')) continue;          // counted with its output block
    let scroller = null;
    for (let p = t.parentElement; p && p !== article; p = p.parentElement) {
      if (/(auto|scroll)/.test(getComputedStyle(p).overflowX)) { scroller = p; break; }
    }
    if (!scroller && right(t) > colRight + SLACK) add('wide_output', `table ${Math.round(t.getBoundingClientRect().width)} px: ${t.textContent.slice(0, 80)}`);
  }
  const doc = document.scrollingElement || document.documentElement;
  if (doc.scrollWidth > window.innerWidth + SLACK) add('page_overflow', `${doc.scrollWidth} px in a ${window.innerWidth} px window`);

  // Markdown tables left as paragraphs
  for (const p of article.querySelectorAll('p')) {
    // "| a | b |" or "|---|": a table row; not "|cos| between …" (an absolute value)
    if (/^\|[\s:-]/.test(p.textContent.trimStart())) add('pipe_paragraph', p.textContent);
  }

  // headings numbered twice: the section number of the book, then one written in the title
  for (const h of article.querySelectorAll('h1, h2, h3, h4, h5, h6')) {
    const text = [...h.childNodes].filter((n) => !(n.nodeType === 1 && n.classList.contains('headerlink')))
      .map((n) => n.textContent).join('');
    if (/^\s*\d+(?:\.\d+)*\.?\s+\d+(?:\.\d+)*[.)]\s+\S/.test(text)) add('doubled_number', text);
  }

  let images = 0;
  let captioned = 0;
  if (chapter) {
    for (const img of article.querySelectorAll('img')) {
      images += 1;
      const fig = img.closest('figure');
      const cap = fig && fig.querySelector('figcaption');
      const num = cap && cap.querySelector('.caption-number');
      if (num && /(Fig|\d)/.test(num.textContent)) captioned += 1;
      else add('uncaptioned_image', img.getAttribute('alt') || img.getAttribute('src').slice(0, 80));
    }
    const words = /nbval|self-test|make test|byte[ -]for[ -]byte|\bassert\b/gi;
    for (const line of article.innerText.split('\n')) {
      for (const m of line.matchAll(words)) add('harness_word', `${m[0]}: ${line}`);
    }
  }
  // the smallest text of each figure as shown: its record (points, dpi) times the image's scale
  const shown = [];
  // A PNG cropped to its content (the chapters': bbox "tight") can be a little wider than its
  // figure, where a label sticks out; one drawn at another dpi than the record's is far wider.
  const WIDER = 1.25;
  const records = (fonts && fonts.figures) || {};
  for (const fig of article.querySelectorAll('figure')) {
    const frame = fig.querySelector('img.gspnav-static-figure');
    const img = frame || fig.querySelector('img');
    if (!img) continue;
    const id = fig.id || (fig.closest('[id]') || {}).id || '';
    const rec = records[fig.id];
    if (!rec) {
      if (chapter) add('small_font', `${id || img.getAttribute('alt')}: no text-size record (not measured)`);
      continue;
    }
    const least = fonts.min_text_px[rec.kind];
    if ((rec.kind === 'frames') !== !!frame) {
      add('small_font', `${fig.id}: recorded as ${rec.kind}, the page shows ${frame ? 'slider frames' : 'a PNG'}`);
      continue;
    }
    if (img.naturalWidth > WIDER * rec.width_px) {
      add('small_font', `${fig.id}: its PNG is ${img.naturalWidth} px wide, the figure ${rec.width_px} px at `
        + `${rec.dpi} dpi (drawn at another dpi?)`);
      continue;
    }
    const width = img.getBoundingClientRect().width;
    const scale = width / img.naturalWidth;
    if (frame && width < fonts.min_frame_width_px - SLACK) {
      add('small_font', `${fig.id}: slider frames shown ${Math.round(width)} px wide < ${fonts.min_frame_width_px} px`);
    }
    const px = rec.smallest_pt * rec.dpi / 72 * scale;
    shown.push([fig.id, Math.round(px * 100) / 100]);
    if (px < least - 0.005) {
      add('small_font', `${fig.id}: ${rec.smallest_pt} pt shown at ${px.toFixed(1)} px (scale ${scale.toFixed(2)}) < ${least} px`);
    }
  }
  return { counts, examples, images, captioned, fonts: shown };
}

/** Runs in the page after its load: MathJax finished, every image settled; what they did. */
async function typeset() {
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
}

/** One page, in a tab of `tabs` that is done with its earlier page (or a new one): load,
 *  typeset, measure, maybe photograph; its entry of the report. */
async function checkPage(ctx, base, p, out, screenshots, tabs, axe, fonts) {
  const tab = tabs.pop() || await ctx.openPage(VIEWPORT);
  const { page, seen } = tab;
  forget(seen);
  page.setDefaultTimeout(TIMEOUT_MS);   // a loaded two-core machine needs more than the default 30 s
  const t0 = Date.now();
  await page.goto(`${base}/${p}`, { waitUntil: 'load' });
  const result = await page.evaluate(typeset);
  const t1 = Date.now();
  const faults = await page.evaluate(measure, { chapter: p.startsWith('notebooks/'), fonts });
  const problems = [];
  if (result.maths > 0 && !result.hasMathJax) problems.push('MathJax did not load');
  if (result.untypeset > 0) problems.push(`${result.untypeset} math element(s) not typeset`);
  if (result.merrors > 0) problems.push(`${result.merrors} MathJax error(s)`);
  if (result.brokenImages.length) problems.push(`images not loaded: ${result.brokenImages.join(', ')}`);
  if (seen.external.size) problems.push(`requests off the machine: ${[...seen.external].join(', ')}`);
  const shot = path.join(out, p.replace(/[\/]/g, '_').replace(/\.html$/, '.png'));
  // A full-page screenshot, at most SHOT_MAX_PX tall (Chromium cannot capture the whole API page).
  let shotNote = '';
  const faulty = problems.length > 0 || Object.values(faults.counts).some((n) => n > 0);
  if (screenshots === 'all' || (screenshots === 'faults' && faulty)) {
    const height = await page.evaluate(() => document.documentElement.scrollHeight);
    const clip = { x: 0, y: 0, width: VIEWPORT.width, height: Math.min(height, SHOT_MAX_PX) };
    try {
      await page.screenshot({ path: shot, fullPage: true, clip });
      shotNote = ` (screenshot ${shot}${height > SHOT_MAX_PX ? `, first ${SHOT_MAX_PX} px` : ''})`;
    } catch (err) {
      if (isChromiumFailure(err)) throw err;
      shotNote = ` (no screenshot: ${String(err.message || err).split('\n')[0]})`;
    }
  }
  const t2 = Date.now();
  const audited = axe ? { violations: await auditLoaded(page, axe) } : {};
  const seconds = [t1 - t0, t2 - t1, Date.now() - t2].map((ms) => (ms / 1000).toFixed(1));
  tabs.push(tab);
  const nonzero = Object.entries(faults.counts).filter(([, n]) => n > 0).map(([k, n]) => `${k} ${n}`);
  ctx.log(`${problems.length ? 'FAIL' : 'ok  '} ${p}: ${result.maths} math, ${result.mjx} typeset, ` +
    `${result.images} images, ${result.citations} citation links, ${result.eqrefs} equation links` +
    `${problems.length ? ' — ' + problems.join('; ') : ''}; faults: ${nonzero.join(', ') || 'none'}` +
    shotNote + ` (load ${seconds[0]} s, measure ${seconds[1]} s${axe ? `, audit ${seconds[2]} s` : ''})`);
  return { problems, ...faults, math: result.maths, citations: result.citations, eqrefs: result.eqrefs,
    ...audited };
}

/** The check: every page of `pages` under `root`; code 1 when a page has a hard problem. */
export default async function renderCheck(ctx, { root, pages, out, screenshots = 'faults', axe = null,
  fonts = null }) {
  const base = await ctx.serve(root);
  fs.mkdirSync(out, { recursive: true });
  const tabs = [];
  const entries = await Promise.all(pages.map((p) => ctx.slot(() => checkPage(ctx, base, p, out, screenshots, tabs,
    axe, fonts))));
  const report = Object.fromEntries(pages.map((p, i) => [p, entries[i]]));
  const failed = entries.filter((e) => e.problems.length).length;
  return { code: failed ? 1 : 0, message: `${pages.length} pages, ${failed} with a hard problem`, report };
}
