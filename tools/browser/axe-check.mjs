// Accessibility audit of the built book: the check `axe` of tools/browser/run-checks.mjs
// (tools/check_accessibility.py makes its jobs and judges the report).
//
//   args { root, pages, tags }: serves <root> on 127.0.0.1 and opens each of <pages> in headless
//   Chromium, 1400 px wide, with every other host unresolvable; once MathJax has typeset the page
//   and its images have settled, runs axe-core (tools/browser/node_modules/axe-core, pinned in
//   package-lock.json) restricted to the rules tagged <tags> (WCAG 2.0 and 2.1, levels A and AA).
//
// The result's `report` is { page: { violations: [{ id, impact, help, nodes, targets }] } }, one
// entry per rule that fails on the page (`nodes` its count of failing elements, `targets` the CSS
// selectors of the first few).  Code 0 when every page was audited (the judge decides which
// impacts fail), 1 when a page could not be.  Pages load side by side, each in one of the runner's
// slots (common.mjs runJobs), each in a tab done with an earlier page of the list.
import { createRequire } from 'node:module';
import { forget } from './common.mjs';

const require = createRequire(import.meta.url);
/** axe-core's browser bundle, injected into every page. */
export const AXE_SOURCE = require.resolve('axe-core/axe.min.js');
/** The rules audited: WCAG 2.0 and 2.1, levels A and AA (axe-core's tags). */
export const WCAG_TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'];
/** The window of the audit: the render check's (a reader's desktop). */
const VIEWPORT = { width: 1400, height: 900 };
/** Time allowed to load and audit one page, ms. */
const TIMEOUT_MS = 120000;
/** Selectors kept per rule and page. */
const TARGETS = 4;

/** Runs in the page: wait for MathJax's typesetting and the images, as a reader's page settles. */
async function settle() {
  for (let i = 0; document.querySelector('.math') && i < 200 && !(window.MathJax && MathJax.startup
    && MathJax.startup.promise); i++) await new Promise((r) => setTimeout(r, 50));
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) await MathJax.startup.promise;
  await Promise.all([...document.images].map((im) => im.complete ? 0
    : new Promise((r) => { im.onload = im.onerror = r; })));
}

/** Runs in the page: axe-core over the document; the violations, condensed. */
async function audit({ tags, keep }) {
  const res = await window.axe.run(document, { runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'] });
  return res.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.length,
    targets: v.nodes.slice(0, keep).map((n) => n.target.join(' ')) }));
}

/** axe-core over `page`, loaded and settled (the render check's pages too): its violations. */
export async function auditLoaded(page, tags) {
  await page.addScriptTag({ path: AXE_SOURCE });
  return page.evaluate(audit, { tags, keep: TARGETS });
}

async function auditPage(ctx, base, p, tags, tabs) {
  const tab = tabs.pop() || await ctx.openPage(VIEWPORT);
  const { page, seen } = tab;
  const t0 = Date.now();
  forget(seen);
  page.setDefaultTimeout(TIMEOUT_MS);
  await page.goto(`${base}/${p}`, { waitUntil: 'load' });
  await page.evaluate(settle);
  const t1 = Date.now();
  const violations = await auditLoaded(page, tags);
  const t2 = Date.now();
  tabs.push(tab);
  const worst = violations.map((v) => `${v.id} (${v.impact}) ×${v.nodes}`);
  ctx.log(`${p} (load ${(t1 - t0) / 1000} s, audit ${(t2 - t1) / 1000} s): ` +
    `${worst.length ? worst.join(', ') : 'no violation'}`);
  return { violations };
}

/** The check: every page of `pages` under `root` audited; code 1 when a page could not be. */
export default async function axeCheck(ctx, { root, pages, tags = WCAG_TAGS }) {
  const base = await ctx.serve(root);
  const tabs = [];
  const report = {};
  const failed = [];
  await Promise.all(pages.map((p) => ctx.slot(async () => {
    try {
      report[p] = await auditPage(ctx, base, p, tags, tabs);
    } catch (err) {
      if (/has been closed|crashed|disconnected/i.test(String(err && err.message))) throw err;
      failed.push(`${p}: ${String((err && err.message) || err).split('\n')[0]}`);
    }
  })));
  const missed = failed.length ? `; not audited: ${failed.join('; ')}` : '';
  return { code: failed.length ? 1 : 0, message: `${pages.length} pages audited${missed}`, report };
}
