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

// Installed in the page before its scripts run: every kernel message the page sends or receives
// over the kernel's websocket is logged in window.__ws with the page clock (performance.now(), at
// send / on arrival, before the page's own handler) and, for the kernel's messages, the kernel's
// own clock (header.date, converted to the page clock: same machine, same wall clock).  Both wire
// formats are read: the v1 websocket protocol (uint64 offsets, then channel, header, parent header,
// metadata, content, buffers) and the legacy one (uint32 count and offsets, then the whole message
// as JSON, then buffers).
function WS_PROBE() {
  const Native = window.WebSocket;
  const log = (window.__ws = []);
  const text = new TextDecoder();
  const toPage = (iso) => (iso ? Date.parse(iso) - performance.timeOrigin : null);
  function parse(data, protocol) {
    try {
      if (typeof data === 'string') return { json: JSON.parse(data), bytes: data.length };
      const buf = data instanceof ArrayBuffer ? data : data.buffer;
      const dv = new DataView(buf);
      if (protocol === 'v1.kernel.websocket.jupyter.org') {
        const n = Number(dv.getBigUint64(0, true));
        const off = [];
        for (let i = 0; i < n; i++) off.push(Number(dv.getBigUint64(8 * (i + 1), true)));
        const part = (i) => text.decode(new Uint8Array(buf, off[i], (i + 1 < n ? off[i + 1] : buf.byteLength) - off[i]));
        return { json: { channel: part(0), header: JSON.parse(part(1)), parent_header: JSON.parse(part(2)),
          content: JSON.parse(part(4)) }, bytes: buf.byteLength };
      }
      const n = dv.getUint32(0);
      const off = [];
      for (let i = 0; i < n; i++) off.push(dv.getUint32(4 * (i + 1)));
      return { json: JSON.parse(text.decode(new Uint8Array(buf, off[0], (n > 1 ? off[1] : buf.byteLength) - off[0]))),
        bytes: buf.byteLength };
    } catch (e) { return { json: null, bytes: 0 }; }
  }
  function record(dir, data, ws) {
    const t = performance.now();
    const { json: m, bytes } = parse(data, ws.protocol);
    if (!m || !m.header) return;
    const c = m.content || {};
    log.push({ dir, t, bytes, type: m.header.msg_type, id: m.header.msg_id,
      parent: m.parent_header && m.parent_header.msg_id, kernel: dir === 'in' ? toPage(m.header.date) : null,
      state: c.execution_state, method: c.data && c.data.method,
      keys: c.data && c.data.state ? Object.keys(c.data.state) : null, comm: c.comm_id });
  }
  window.WebSocket = class extends Native {
    constructor(...args) {
      super(...args);
      this.addEventListener('message', (ev) => record('in', ev.data, this));
    }
    send(data) { record('out', data, this); return super.send(data); }
  };
}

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
  await page.addInitScript(WS_PROBE);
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
  result.time_origin_ms = await page.evaluate(() => performance.timeOrigin);
  await page.waitForTimeout(1500);             // let the widget manager settle

  // In-page probes: the time of the last keyup, and for every src change of the figure the
  // times of the change, of the decoded image and of the next animation frame.
  await page.evaluate(() => {
    const img = document.querySelector('img.gspnav-figure');
    window.__bench = { keydown: null, keyup: null, frames: [] };
    document.addEventListener('keydown', () => { window.__bench.keydown = performance.now(); }, true);
    document.addEventListener('keyup', () => { window.__bench.keyup = performance.now(); }, true);
    new MutationObserver(() => {
      const rec = { src: img.src, changed: performance.now(), keyup: window.__bench.keyup,
        keydown: window.__bench.keydown };
      window.__bench.frames.push(rec);
      img.decode().then(() => {
        rec.decoded = performance.now();
        requestAnimationFrame(() => { rec.painted = performance.now(); });
      }).catch(() => { rec.failed = true; });
    }).observe(img, { attributes: true, attributeFilter: ['src'] });
  });

  // The messages of one move, as times from the key release (ms, page clock): the slider's
  // update sent (sent), the kernel starting on it (busy: kernel clock / arrival), the figure's
  // update sent by the kernel (figure: kernel clock / arrival, with its size), the kernel idle.
  function trace(rec, ws) {
    const k0 = rec.keyup;
    const rel = (t) => (t == null ? null : t - k0);
    const sent = ws.find((m) => m.dir === 'out' && m.type === 'comm_msg' && m.method === 'update');
    const mine = sent ? ws.filter((m) => m.dir === 'in' && m.parent === sent.id) : [];
    const busy = mine.find((m) => m.type === 'status' && m.state === 'busy');
    const idle = mine.find((m) => m.type === 'status' && m.state === 'idle');
    const updates = mine.filter((m) => m.type === 'comm_msg');
    const fig = updates.reduce((a, m) => (m.bytes > (a ? a.bytes : 0) ? m : a), null);
    return { keyup_page: k0, keydown: rel(rec.keydown), sent: sent && rel(sent.t), busy_kernel: busy && rel(busy.kernel),
      busy_arrived: busy && rel(busy.t), figure_kernel: fig && rel(fig.kernel), figure_arrived: fig && rel(fig.t),
      figure_bytes: fig && fig.bytes, idle_kernel: idle && rel(idle.kernel), idle_arrived: idle && rel(idle.t),
      changed: rel(rec.changed), decoded: rel(rec.decoded), painted: rel(rec.painted),
      messages: updates.map((m) => [m.method, (m.keys || []).join(','), m.bytes, rel(m.kernel), rel(m.t)]),
      sends: ws.filter((m) => m.dir === 'out').length };
  }

  for (const [name, spec] of Object.entries(SLIDERS)) {
    result.stage = `move ${name}`;
    const handle = page.locator(`${spec.css} .noUi-handle`).first();
    await handle.scrollIntoViewIfNeeded();
    await handle.focus();
    const runs = [];
    for (const key of spec.keys) {
      const before = await page.evaluate(() => ({ n: window.__bench.frames.length, ws: window.__ws.length,
        table: document.querySelector('.gspnav-table').innerText }));
      await page.keyboard.press(key);
      // polled by the page itself every 50 ms (the times are taken by the probes, not by this
      // wait: a tight loop of page.evaluate calls from here takes CPU from the kernel)
      const rec = await page.waitForFunction((b) => {
        const f = window.__bench.frames;
        const last = f.length > b.n ? f[f.length - 1] : null;
        const table = document.querySelector('.gspnav-table').innerText;
        return last && last.painted && table !== b.table ? last : null;
      }, before, { polling: 50, timeout: MOVE_MS }).then((h) => h.jsonValue()).catch(() => null);
      if (!rec) {
        await page.screenshot({ path: path.join(outDir, `no-update-${name}.png`), fullPage: true });
        await finish(1, `${name}: no new figure within ${MOVE_MS / 1000} s after ${key}`);
      }
      const readout = await page.locator(`${spec.css} .widget-readout`).first().innerText().catch(() => '');
      await page.waitForTimeout(150);          // the kernel's idle status after the last update
      const ws = await page.evaluate((b) => window.__ws.slice(b.ws), before);
      runs.push({ key, readout: readout.trim(), changed_ms: rec.changed - rec.keyup,
        decoded_ms: rec.decoded - rec.keyup, painted_ms: rec.painted - rec.keyup,
        trace: trace(rec, ws) });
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
