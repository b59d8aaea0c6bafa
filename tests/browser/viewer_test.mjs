// SPDX-License-Identifier: AGPL-3.0-or-later
// The viewer in a real browser: starts `tetrender view` on a free port, drives Debian's
// Chromium (headless) with playwright-core, and checks what issue 12 asks for: the page
// loads and shows an image with structure; a drag changes the view (through coarse frames);
// a transfer-function edit changes the image; a click lists the pixel's segments, which
// match `tetrender render --pixel` for that pixel; no token: 403; a bad parameter: 400; a
// newer request cancels an older one. Saves a screenshot, and prints frame times.
//
//   node viewer_test.mjs --tetrender BIN --out DIR [--mesh FILE] [--frames N]
//
// Exit status 0 when every check passes; each failure prints one line.
import {spawn, execFileSync} from 'node:child_process';
import {mkdirSync, writeFileSync} from 'node:fs';
import {join} from 'node:path';
import {createRequire} from 'node:module';

const require = createRequire(import.meta.url);
let chromium;
try {
  ({chromium} = require('playwright-core'));
} catch (e) {
  console.error('viewer_test: playwright-core is not installed in tests/browser/node_modules ' +
                '(scripts/install-deps.sh runs npm ci there)');
  process.exit(1);
}

const argv = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = argv.indexOf('--' + name);
  return i >= 0 ? argv[i + 1] : fallback;
};
const tetrender = opt('tetrender');
const outDir = opt('out', '.');
const mesh = opt('mesh', '');
const frames = +opt('frames', '5');
const size = opt('size', '320x320');
const chromiumPath = opt('chromium', '/usr/bin/chromium');
if (!tetrender) {
  console.error('viewer_test: --tetrender BIN is required');
  process.exit(2);
}
mkdirSync(outDir, {recursive: true});

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length ? (s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2) : NaN;
};

// ---------- the server ----------
const viewArgs = ['view', ...(mesh ? [mesh] : []), '--size', size, '--port', '0'];
const server = spawn(tetrender, viewArgs, {stdio: ['ignore', 'pipe', 'pipe']});
let serverErr = '';
server.stderr.on('data', (d) => { serverErr += d; });
const exited = new Promise((resolve) => server.on('exit', (code, signal) => resolve({code, signal})));
const url = await new Promise((resolve, reject) => {
  let out = '';
  const timer = setTimeout(() => reject(new Error('no URL within 120 s; stderr: ' + serverErr)), 120000);
  server.stdout.on('data', (d) => {
    out += d;
    const line = out.split('\n').find((l) => l.startsWith('http://'));
    if (line) { clearTimeout(timer); resolve(line.trim()); }
  });
  server.on('exit', (code) => reject(new Error(`tetrender view exited (${code}): ${serverErr}`)));
});
const parsed = new URL(url);
const base = parsed.origin;
const token = parsed.searchParams.get('token');
check(parsed.hostname === '127.0.0.1' && /^[0-9a-f]{32,}$/.test(token),
      `URL on 127.0.0.1 with a random token: ${base}/?token=<${token.length} hex digits>`);

let browser;
try {
  // ---------- HTTP rules, without a browser ----------
  const status = async (path) => {
    const r = await fetch(base + path);
    return {status: r.status, text: (await r.text()).trim()};
  };
  for (const path of ['/', '/api/info', '/viewer.js', '/api/render?size=8x8', `/?token=${token}x`,
                      `/api/render?token=${token.slice(0, -1)}`]) {
    const r = await status(path);
    check(r.status === 403, `no or wrong token: ${path.replace(token, '<token>')} -> ${r.status}`);
  }
  for (const [query, word] of [['size=12x', 'size'], ['fov=abc', 'fov'], ['eye=1,2', 'eye'],
                               ['size=5000x5000', '4096'], ['backend=gpu', 'backend'],
                               ['nosuch=1', 'nosuch'], ['opacity=0,0.5,1', 'opacity'],
                               ['color=1,0,0,0,0,1,1,1', 'transfer function'],
                               ['eye=1,2,3&eye=1,2,4', 'twice']]) {
    const r = await status(`/api/render?token=${token}&${query}`);
    check(r.status === 400 && !r.text.includes('\n') && r.text.includes(word),
          `malformed ${query} -> ${r.status} "${r.text.slice(0, 120)}"`);
  }
  for (const [path, want] of [['/api/info', 403], [`/api/info?token=${token}`, 405]]) {
    const r = await fetch(base + path, {method: 'DELETE'});
    check(r.status === want, `DELETE ${path.replace(token, '<token>')} -> ${r.status} (want ${want})`);
  }
  for (const path of [`/?token=${token}&dir=/etc`, `/viewer.js?token=${token}&file=x`]) {
    const r = await status(path);
    check(r.status === 400, `page and assets take the token only: ${path.replace(token, '<token>')} -> ${r.status} "${r.text}"`);
  }
  const px = await status(`/api/pixel?token=${token}&x=100000&y=0`);
  check(px.status === 400, `pixel outside the image -> ${px.status} "${px.text}"`);
  const nf = await status(`/etc/passwd?token=${token}`);
  check(nf.status === 404, `no file browsing: /etc/passwd -> ${nf.status}`);

  // A newer request of the same client cancels the older one (the server stops its render).
  {
    const big = fetch(`${base}/api/render?token=${token}&client=canceltest&size=2048x2048`);
    await new Promise((r) => setTimeout(r, 300));
    const small = await fetch(`${base}/api/render?token=${token}&client=canceltest&size=32x32`);
    const first = await big;
    check(first.status === 409 && small.status === 200,
          `a newer request cancels the older one: older ${first.status}, newer ${small.status}`);
  }

  // ---------- the page in Chromium ----------
  browser = await chromium.launch({executablePath: chromiumPath, headless: true,
                                   args: ['--no-sandbox', '--disable-gpu']});
  // bypassCSP: playwright's waitForFunction evaluates strings, which the page's own
  // Content-Security-Policy (script-src 'self') rightly forbids.
  const context = await browser.newContext({viewport: {width: 1280, height: 900}, bypassCSP: true});
  const page = await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  await page.goto(url);
  await page.waitForFunction(() => window.tetViewer && window.tetViewer.fullFrames >= 1, null, {timeout: 60000});
  const pixels = () => page.evaluate(() => {
    const c = document.getElementById('image');
    return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
  });
  const full = async (n) => page.waitForFunction((k) => window.tetViewer.fullFrames >= k, n, {timeout: 60000});
  const first = await pixels();
  const [W, H] = size.split('x').map(Number);
  check(first.length === W * H * 4, `canvas is ${W}x${H}`);
  {
    let lit = 0, sum = 0, sum2 = 0;
    const colours = new Set();
    for (let i = 0; i < first.length; i += 4) {
      const l = first[i] + first[i + 1] + first[i + 2];
      lit += l > 0;
      sum += l;
      sum2 += l * l;
      colours.add((first[i] << 16) | (first[i + 1] << 8) | first[i + 2]);
    }
    const n = first.length / 4, sd = Math.sqrt(sum2 / n - (sum / n) ** 2);
    check(lit > 0.02 * n && lit < 0.98 * n && colours.size > 100 && sd > 10,
          `the image has structure: ${(100 * lit / n).toFixed(1)}% lit, ${colours.size} colours, sd ${sd.toFixed(1)}`);
  }
  const diff = (a, b) => {
    let d = 0;
    for (let i = 0; i < a.length; ++i) d += Math.abs(a[i] - b[i]);
    return d / a.length;
  };

  // Drag: orbit; coarse frames while moving, a full one after.
  const box = await page.locator('#image').boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const before = await page.evaluate(() => ({full: window.tetViewer.fullFrames, coarse: window.tetViewer.coarseFrames}));
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  for (let k = 1; k <= 8; ++k) {
    await page.mouse.move(cx + 10 * k, cy + 3 * k);
    await new Promise((r) => setTimeout(r, 40));
  }
  await page.mouse.up();
  await full(before.full + 1);
  await page.waitForFunction(() => !window.tetViewer.lastFrame.coarse);
  const afterDrag = await pixels();
  const coarseSeen = await page.evaluate(() => window.tetViewer.coarseFrames);
  check(diff(first, afterDrag) > 2, `a drag changes the view (mean |Δ| ${diff(first, afterDrag).toFixed(2)} levels)`);
  check(coarseSeen > before.coarse, `coarse frames while dragging: ${coarseSeen - before.coarse}`);

  // Transfer-function edit: the Grayscale preset; every pixel must then be grey (r = g = b).
  let n = await page.evaluate(() => window.tetViewer.fullFrames);
  await page.selectOption('#preset', 'Grayscale');
  await full(n + 1);
  const grey = await pixels();
  let notGrey = 0;
  for (let i = 0; i < grey.length; i += 4) notGrey += grey[i] !== grey[i + 1] || grey[i + 1] !== grey[i + 2];
  check(diff(afterDrag, grey) > 1 && notGrey === 0,
        `a transfer-function edit changes the image (mean |Δ| ${diff(afterDrag, grey).toFixed(2)}; non-grey pixels: ${notGrey})`);
  // An opacity knot dragged in the editor (the middle one, down to zero): the image changes.
  n = await page.evaluate(() => window.tetViewer.fullFrames);
  const tf = await page.locator('#tf').boundingBox();
  const knot = await page.evaluate(() => {
    const v = window.tetViewer, k = v.state.opacity[Math.floor(v.state.opacity.length / 2)];
    const c = document.getElementById('tf');
    const lo = v.info.scalar_min, hi = v.info.scalar_max;
    // The editor's own mapping (viewer.js sToX, alphaToY), in canvas pixels.
    return {x: ((k[0] - lo) / (hi - lo)) * (c.width - 1), y: (1 - k[1]) * (c.height - 18 - 8) + 4,
            bottom: c.height - 18 - 4, alpha: k[1]};
  });
  await page.mouse.move(tf.x + knot.x, tf.y + knot.y);
  await page.mouse.down();
  await page.mouse.move(tf.x + knot.x, tf.y + knot.bottom, {steps: 4});
  await page.mouse.up();
  await full(n + 1);
  await page.waitForFunction(() => !window.tetViewer.lastFrame.coarse);
  const knotDragged = await pixels();
  check(diff(grey, knotDragged) > 1, `dragging an opacity knot (alpha ${knot.alpha} -> 0) changes the image (mean |Δ| ${diff(grey, knotDragged).toFixed(2)})`);

  // The legend switch: the colour legend appears at the right edge and nothing else changes;
  // switched off, the frame is the one before.
  n = await page.evaluate(() => window.tetViewer.fullFrames);
  await page.check('#legend');
  await full(n + 1);
  const withLegend = await pixels();
  let changedLeft = 0, changedRight = 0;
  for (let i = 0; i < withLegend.length; i += 4) {
    if (withLegend[i] === knotDragged[i] && withLegend[i + 1] === knotDragged[i + 1] &&
        withLegend[i + 2] === knotDragged[i + 2]) continue;
    if ((i / 4) % W < W / 2) ++changedLeft; else ++changedRight;
  }
  check(changedRight > 1000 && changedLeft === 0,
        `the legend switch draws the legend at the right edge (${changedRight} pixels changed there, ${changedLeft} elsewhere)`);
  n = await page.evaluate(() => window.tetViewer.fullFrames);
  await page.uncheck('#legend');
  await full(n + 1);
  check(diff(await pixels(), knotDragged) === 0, 'the legend switched off gives the frame without it');

  // Pixel inspector: click the brightest pixel near the centre.
  let best = [W >> 1, H >> 1], bestL = -1;
  for (let y = H >> 2; y < (3 * H) >> 2; ++y)
    for (let x = W >> 2; x < (3 * W) >> 2; ++x) {
      const i = (y * W + x) * 4, l = knotDragged[i] + knotDragged[i + 1] + knotDragged[i + 2];
      if (l > bestL) { bestL = l; best = [x, y]; }
    }
  await page.mouse.click(box.x + (best[0] + 0.5) * box.width / W, box.y + (best[1] + 0.5) * box.height / H);
  await page.waitForFunction(() => document.getElementById('inspector').dataset.state === 'done', null, {timeout: 60000});
  const pick = await page.evaluate(() => window.tetViewer.lastPixel);
  check(pick.x === best[0] && pick.y === best[1], `the click inspects pixel ${best} (got ${pick.x},${pick.y})`);
  const walk = pick.backends.find((b) => b.backend === 'walk');
  check(walk && walk.segments.length > 0, `the inspector lists segments (walk: ${walk ? walk.segments.length : 0}; ` +
        pick.backends.map((b) => `${b.backend} ${b.segments.length}`).join(', ') + `; ${pick.summary})`);
  check(pick.backends.every((b) => JSON.stringify(b.crossings) === JSON.stringify(b.segments)),
        'the old key "crossings" is still written, the same as "segments" (one release)');
  const rows = await page.evaluate(() => Array.from(document.querySelectorAll('#inspector table[data-backend]'),
                                                    (t) => [t.dataset.backend, t.querySelectorAll('tr[data-tet]').length]));
  check(rows.length === pick.backends.length && rows.every(([b, k]) => k === pick.backends.find((q) => q.backend === b).segments.length),
        `one table row per segment, per backend: ${rows.map((r) => r.join(' ')).join(', ')}`);
  // The same pixel through `tetrender render --pixel`, with the command line "save scene" gives.
  const scene = await (await fetch(`${base}/api/scene?` + new URLSearchParams(
      Object.entries(pick.view).filter(([k]) => k !== 'x' && k !== 'y')))).json();
  writeFileSync(join(outDir, scene.transfer_function_file), JSON.stringify(scene.transfer_function));
  const text = execFileSync(tetrender, [...scene.args, '--pixel', `${pick.x},${pick.y}`], {cwd: outDir}).toString();
  const cli = text.split('\n').map((l) => l.trim().split(/\s+/)).filter((f) => f.length === 7 && /^\d+$/.test(f[0]))
      .map((f) => ({tet: +f[0], tEnter: +f[1], tExit: +f[2], sEnter: +f[3], sExit: +f[4]}));
  const same = cli.length === walk.segments.length && cli.every((c, i) => {
    const w = walk.segments[i];
    const close = (a, b) => Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(a));
    const closeS = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(1, Math.abs(a));
    return c.tet === w.tet && close(c.tEnter, w.t_enter) && close(c.tExit, w.t_exit) &&
           closeS(c.sEnter, w.s_enter) && closeS(c.sExit, w.s_exit);
  });
  check(same, `the segments match render --pixel ${pick.x},${pick.y}: ${cli.length} vs ${walk.segments.length}`);
  const colourLine = text.split('\n').find((l) => l.startsWith('colour'));
  const cliColour = colourLine ? colourLine.split(/\s+/).slice(1, 4).map(Number) : [];
  check(cliColour.length === 3 && cliColour.every((v, c) => Math.abs(v - walk.color[c]) < 1e-6),
        `the pixel's colour matches render --pixel: ${cliColour.join(' ')}`);

  // The screenshot (docs/viewer.png): a colour preset, and the inspector on the same pixel.
  n = await page.evaluate(() => window.tetViewer.fullFrames);
  await page.selectOption('#preset', 'Inferno (matplotlib)');
  await full(n + 1);
  await page.mouse.click(box.x + (best[0] + 0.5) * box.width / W, box.y + (best[1] + 0.5) * box.height / H);
  await page.waitForFunction((k) => window.tetViewer.pixelRequests > k &&
                             document.getElementById('inspector').dataset.state === 'done', 1);
  await page.screenshot({path: join(outDir, 'viewer.png')});
  console.log(`screenshot: ${join(outDir, 'viewer.png')}`);

  // Frame times: coarse (a quarter of the size each way) and full, after a small orbit.
  const times = await page.evaluate(async (count) => {
    const v = window.tetViewer, out = {coarse: [], full: []};
    for (let i = 0; i < count; ++i) {
      for (const coarse of [true, false]) {
        v.orbit(7, 2);
        const t0 = performance.now();
        await v.requestFrame(coarse);
        out[coarse ? 'coarse' : 'full'].push(performance.now() - t0);
      }
    }
    return out;
  }, frames);
  console.log(`frame times on ${mesh || 'the default scene'} (${size}, coarse ${Math.round(W / 4)}x${Math.round(H / 4)}), ` +
              `median of ${frames}: coarse ${median(times.coarse).toFixed(1)} ms, full ${median(times.full).toFixed(1)} ms`);
  check(pageErrors.length === 0, `no errors in the page${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
} catch (e) {
  check(false, `unexpected: ${e.stack || e}`);
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
  const end = await exited;
  check(end.code === 0 && /stopped/.test(serverErr), `SIGTERM stops the server cleanly (exit ${end.code})`);
}
console.log(failures ? `${failures} checks failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
