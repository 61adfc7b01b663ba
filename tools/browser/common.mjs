// Shared by the headless-Chromium checks: a static file server on 127.0.0.1 and Debian's
// chromium launched with every host but 127.0.0.1 unresolvable (no request leaves the machine).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css',
  '.png': 'image/png', '.svg': 'image/svg+xml', '.woff': 'font/woff', '.woff2': 'font/woff2',
  '.json': 'application/json', '.ttf': 'font/ttf', '.gif': 'image/gif', '.ico': 'image/x-icon' };

/** Chromium flags: no sandbox (root), no GPU, no network but 127.0.0.1, and shared memory in
 *  /tmp instead of /dev/shm (a container's /dev/shm is often 64 MB, too small for the
 *  JupyterLab page Voilà serves: the renderer then dies and the page "has been closed"). */
export const CHROMIUM_ARGS = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-dev-shm-usage',
  '--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1'];

/** Launch Debian's chromium (or $CHROMIUM) through playwright-core.  With DEBUG=pw:browser
 *  playwright prints what Chromium writes to stderr and how its process ended. */
export function launchChromium() {
  return chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: CHROMIUM_ARGS });
}

/** Exit code of every browser script when Chromium itself failed (a renderer crash, the browser
 *  gone), as opposed to the page under test failing: the Python callers run such a check once more. */
export const CHROMIUM_FAILED = 4;

/** True for playwright's errors that mean Chromium failed: the scripts never close a page or the
 *  browser before they are done with it, so "closed" or "crashed" is Chromium's doing. */
export function isChromiumFailure(err) {
  return /has been closed|Target crashed|Page crashed|Browser closed|browser has disconnected/i
    .test(String((err && err.message) || err));
}

/** Serve the folder `root` on 127.0.0.1 (free port); resolves to { server, base }. */
export async function serveStatic(root) {
  const top = path.resolve(root);
  const server = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://127.0.0.1');
    let file = path.join(top, decodeURIComponent(url.pathname));
    if (!file.startsWith(top)) { res.writeHead(403); res.end(); return; }
    if (fs.existsSync(file) && fs.statSync(file).isDirectory()) file = path.join(file, 'index.html');
    fs.readFile(file, (err, data) => {
      if (err) { res.writeHead(404); res.end('not found'); return; }
      res.writeHead(200, { 'content-type': TYPES[path.extname(file)] || 'application/octet-stream' });
      res.end(data);
    });
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return { server, base: `http://127.0.0.1:${server.address().port}` };
}

/** True when a request URL goes to a host other than 127.0.0.1 (http, https, ws, wss). */
export function isExternal(u) {
  const url = new URL(u);
  return /^(https?|wss?):$/.test(url.protocol) && url.hostname !== '127.0.0.1';
}
