// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender view: the page's logic. Frames come from /api/render as raw RGBA8; the camera,
// transfer function and settings live here and go with every request as query parameters.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const clientId = Array.from(crypto.getRandomValues(new Uint8Array(8)),
                            (b) => b.toString(16).padStart(2, '0')).join('');
const $ = (id) => document.getElementById(id);

// What the test and a curious user can look at: window.tetViewer.
const viewer = {
  state: null,
  info: null,
  frames: 0,
  coarseFrames: 0,
  fullFrames: 0,
  lastFrame: null,
  frameTimes: {coarse: [], full: []},
  lastPixel: null,
  pixelRequests: 0,
};
window.tetViewer = viewer;

// ---------- small vector maths ----------
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const unit = (a) => scale(a, 1 / (norm(a) || 1));
// Rodrigues: v rotated by angle about the unit axis k.
function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

// ---------- requests ----------
function knotText(list) { return list.map((k) => k.join(',')).join(','); }

function viewParams(width, height) {
  const s = viewer.state;
  const p = new URLSearchParams({
    token, client: clientId,
    eye: s.eye.join(','), target: s.target.join(','), up: s.up.join(','),
    fov: String(s.fov), size: `${width}x${height}`,
    backend: s.backend, integrator: s.integrator, samples: String(s.samples),
    unit_distance: String(s.unit), termination: String(s.termination),
    legend: s.legend ? 'true' : 'false',
    color: knotText(s.color), opacity: knotText(s.opacity),
  });
  if (s.ortho > 0) p.set('ortho_height', String(s.ortho));
  return p;
}

function showError(text) {
  const e = $('error');
  e.hidden = !text;
  e.textContent = text || '';
}

// One frame in flight. A full frame replaces whatever is in flight (its request is
// aborted and the server cancels the render); coarse frames while dragging never queue:
// when one returns and the view has moved on, the next asks for the latest view only.
let inflight = null;        // {controller, coarse}
let coarseWanted = false;   // the view changed while a coarse frame was in flight
let fullTimer = null;

function requestFrame(coarse) {
  if (inflight) {
    if (coarse && inflight.coarse) { coarseWanted = true; return inflight.promise; }
    inflight.controller.abort();
  }
  const s = viewer.state;
  const f = coarse ? 4 : 1;
  const w = Math.max(1, Math.round(s.width / f)), h = Math.max(1, Math.round(s.height / f));
  const controller = new AbortController();
  const started = performance.now();
  const entry = {controller, coarse};
  entry.promise = (async () => {
    let res;
    try {
      res = await fetch('api/render?' + viewParams(w, h), {signal: controller.signal});
      if (res.status === 409) return;  // superseded on the server by a newer request
      if (!res.ok) { showError(`render: ${res.status} ${await res.text()}`); return; }
      const bytes = new Uint8ClampedArray(await res.arrayBuffer());
      if (controller.signal.aborted) return;
      draw(bytes, w, h);
      const frame = {
        coarse, width: w, height: h,
        clientMs: performance.now() - started,
        serverMs: +res.headers.get('X-Frame-Ms'),
        prepareMs: +res.headers.get('X-Prepare-Ms'),
        traceMs: +res.headers.get('X-Trace-Ms'),
        segments: +res.headers.get('X-Segments'),
        integrated: +res.headers.get('X-Segments-Integrated'),
        kept: +res.headers.get('X-Tets-Kept'),
        culledOpacity: +res.headers.get('X-Culled-Opacity'),
        culledView: +res.headers.get('X-Culled-View'),
        culledDegenerate: +res.headers.get('X-Culled-Degenerate'),
        backend: res.headers.get('X-Backend'),
      };
      viewer.lastFrame = frame;
      viewer.frames++;
      if (coarse) viewer.coarseFrames++; else viewer.fullFrames++;
      viewer.frameTimes[coarse ? 'coarse' : 'full'].push(frame.clientMs);
      showError('');
      updateOverlay();
    } catch (e) {
      if (e.name !== 'AbortError') showError(`render: ${e}`);
    } finally {
      if (inflight === entry) {
        inflight = null;
        if (coarseWanted) { coarseWanted = false; requestFrame(true); }
      }
    }
  })();
  inflight = entry;
  return entry.promise;
}

// A change while the user interacts: a coarse frame now, the full frame once still.
function changed(interacting) {
  if (fullTimer) clearTimeout(fullTimer);
  if (interacting) {
    requestFrame(true);
    fullTimer = setTimeout(() => { fullTimer = null; coarseWanted = false; requestFrame(false); }, 250);
  } else {
    coarseWanted = false;
    requestFrame(false);
  }
}

const scratch = document.createElement('canvas');
function draw(bytes, w, h) {
  const canvas = $('image');
  const ctx = canvas.getContext('2d');
  const s = viewer.state;
  if (canvas.width !== s.width || canvas.height !== s.height) {
    canvas.width = s.width;
    canvas.height = s.height;
  }
  const image = new ImageData(bytes, w, h);
  if (w === canvas.width && h === canvas.height) {
    ctx.putImageData(image, 0, 0);
    return;
  }
  scratch.width = w;
  scratch.height = h;
  scratch.getContext('2d').putImageData(image, 0, 0);
  ctx.imageSmoothingEnabled = true;
  ctx.drawImage(scratch, 0, 0, canvas.width, canvas.height);
}

function updateOverlay() {
  const f = viewer.lastFrame, info = viewer.info, c = info.check;
  const lines = [];
  if (f) {
    lines.push(`${f.coarse ? 'coarse' : 'full'} ${f.width}x${f.height}  ${f.backend}  ` +
               `${f.clientMs.toFixed(1)} ms (server ${f.serverMs.toFixed(1)}: prepare ` +
               `${f.prepareMs.toFixed(1)}, trace ${f.traceMs.toFixed(1)})`);
    lines.push(`segments ${f.segments} (integrated ${f.integrated})`);
    lines.push(`tets kept ${f.kept}, culled: opacity ${f.culledOpacity}, view ${f.culledView}, ` +
               `degenerate ${f.culledDegenerate}`);
  }
  lines.push(`${info.mesh}: ${info.vertices} vertices, ${info.tets} tets`);
  lines.push(`check: ${c.valid ? 'VALID' : 'INVALID, ' + c.defects + ' defects'}; ` +
             `dihedral ${c.min_dihedral_deg.toFixed(2)}°..${c.max_dihedral_deg.toFixed(2)}°, ` +
             `slivers ${c.slivers}, boundary ${c.boundary_closed ? 'closed' : 'open'}, ` +
             `components ${c.components}`);
  $('overlay').textContent = lines.join('\n');
}

// ---------- camera interaction ----------
function orbit(dx, dy) {
  const s = viewer.state;
  let offset = sub(s.eye, s.target);
  let up = unit(s.up);
  const yaw = -dx * 0.008, pitch = -dy * 0.008;
  offset = rotate(offset, up, yaw);
  const right = unit(cross(scale(offset, -1), up));
  offset = rotate(offset, right, pitch);
  up = unit(rotate(up, right, pitch));
  s.eye = add(s.target, offset);
  s.up = up;
}

function pan(dx, dy) {
  const s = viewer.state;
  const offset = sub(s.eye, s.target);
  const forward = unit(scale(offset, -1));
  const right = unit(cross(forward, s.up));
  const up = cross(right, forward);
  const canvas = $('image');
  const worldPerPixel = (s.ortho > 0 ? s.ortho : 2 * norm(offset) * Math.tan(s.fov * Math.PI / 360)) /
                        canvas.clientHeight;
  const move = add(scale(right, -dx * worldPerPixel), scale(up, dy * worldPerPixel));
  s.eye = add(s.eye, move);
  s.target = add(s.target, move);
}

function zoom(factor) {
  const s = viewer.state;
  if (s.ortho > 0) s.ortho *= factor;
  else s.eye = add(s.target, scale(sub(s.eye, s.target), factor));
}

function setView(name) {
  const s = viewer.state, c = viewer.info.camera;
  if (name === 'reset') {
    Object.assign(s, {eye: [...c.eye], target: [...c.target], up: [...c.up], fov: c.fov, ortho: c.ortho});
  } else {
    const dist = norm(sub(s.eye, s.target));
    const dirs = {'+x': [1, 0, 0], '-x': [-1, 0, 0], '+y': [0, 1, 0], '-y': [0, -1, 0],
                  '+z': [0, 0, 1], '-z': [0, 0, -1], 'iso': unit([1, 1, 1])};
    const d = dirs[name];
    s.eye = add(s.target, scale(d, dist));
    s.up = Math.abs(d[1]) > 0.9 ? [0, 0, -Math.sign(d[1])] : [0, 1, 0];
  }
  changed(false);
}

function pixelAt(event) {
  const canvas = $('image');
  const r = canvas.getBoundingClientRect();
  const x = Math.floor((event.clientX - r.left) * viewer.state.width / r.width);
  const y = Math.floor((event.clientY - r.top) * viewer.state.height / r.height);
  return [Math.min(Math.max(x, 0), viewer.state.width - 1), Math.min(Math.max(y, 0), viewer.state.height - 1)];
}

function installCameraControls() {
  const canvas = $('image');
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    drag = {x: e.clientX, y: e.clientY, startX: e.clientX, startY: e.clientY, moved: false,
            pan: e.button === 2 || e.button === 1 || e.shiftKey};
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (!drag.moved && Math.hypot(e.clientX - drag.startX, e.clientY - drag.startY) < 3) return;
    drag.moved = true;
    canvas.classList.add('dragging');
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) pan(dx, dy); else orbit(dx, dy);
    changed(true);
  });
  canvas.addEventListener('pointerup', (e) => {
    if (!drag) return;
    const wasDrag = drag.moved;
    drag = null;
    canvas.classList.remove('dragging');
    if (wasDrag) changed(false);
    else if (e.button === 0) inspectPixel(...pixelAt(e));
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    zoom(Math.exp(e.deltaY * 0.001));
    changed(true);
  }, {passive: false});
  for (const b of document.querySelectorAll('#views button'))
    b.addEventListener('click', () => setView(b.dataset.view));
}

// ---------- settings ----------
function installSettings() {
  const s = viewer.state, info = viewer.info;
  const backend = $('backend');
  for (const b of info.backends) {
    const o = document.createElement('option');
    o.value = b.name;
    o.textContent = b.available ? b.name : `${b.name} (unavailable)`;
    o.disabled = !b.available;
    backend.appendChild(o);
  }
  backend.value = s.backend;
  $('integrator').value = s.integrator;
  $('samples').value = s.samples;
  $('unit').value = s.unit;
  $('termination').value = s.termination;
  $('legend').checked = s.legend;
  $('legend').addEventListener('change', () => { s.legend = $('legend').checked; changed(false); });
  $('width').value = s.width;
  $('height').value = s.height;
  $('width').max = $('height').max = info.max_side;
  const bind = (id, key, parse) => $(id).addEventListener('change', () => {
    const v = parse($(id).value);
    if (v === null) { showError(`${id}: '${$(id).value}' is not valid`); return; }
    s[key] = v;
    changed(false);
  });
  const positive = (t) => (Number.isFinite(+t) && +t > 0 ? +t : null);
  const side = (t) => (Number.isInteger(+t) && +t >= 1 && +t <= info.max_side ? +t : null);
  bind('backend', 'backend', (t) => t);
  bind('integrator', 'integrator', (t) => t);
  const samples = info.settings.samples;
  bind('samples', 'samples',
       (t) => (Number.isInteger(+t) && +t >= samples.min && +t <= samples.max ? +t : null));
  bind('unit', 'unit', positive);
  bind('termination', 'termination', (t) => (t !== '' && +t >= 0 && +t <= 1 ? +t : null));
  bind('width', 'width', side);
  bind('height', 'height', side);
}

// ---------- transfer function editor ----------
const tfCanvas = () => $('tf');
const kStrip = 18;  // the colour strip at the bottom of the editor, px
function sRange() {
  const i = viewer.info;
  return i.scalar_max > i.scalar_min ? [i.scalar_min, i.scalar_max] : [i.scalar_min, i.scalar_min + 1];
}
function sToX(s) { const [a, b] = sRange(); return ((s - a) / (b - a)) * (tfCanvas().width - 1); }
function xToS(x) { const [a, b] = sRange(); return a + (x / (tfCanvas().width - 1)) * (b - a); }
function alphaToY(a) { return (1 - a) * (tfCanvas().height - kStrip - 8) + 4; }
function yToAlpha(y) { return Math.min(1, Math.max(0, 1 - (y - 4) / (tfCanvas().height - kStrip - 8))); }

function colorAt(s) {
  const k = viewer.state.color;
  if (s <= k[0][0]) return k[0].slice(1);
  for (let i = 1; i < k.length; ++i) {
    if (s <= k[i][0]) {
      const t = k[i][0] > k[i - 1][0] ? (s - k[i - 1][0]) / (k[i][0] - k[i - 1][0]) : 1;
      return [1, 2, 3].map((c) => k[i - 1][c] + t * (k[i][c] - k[i - 1][c]));
    }
  }
  return k[k.length - 1].slice(1);
}
const css = (rgb) => `rgb(${rgb.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255)).join(',')})`;
const hex = (rgb) => '#' + rgb.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, '0')).join('');

function drawTf() {
  const canvas = tfCanvas(), ctx = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height, s = viewer.state;
  ctx.clearRect(0, 0, W, H);
  const hist = viewer.info.histogram;
  const top = Math.max(...hist.map((c) => Math.log1p(c)), 1);
  ctx.fillStyle = '#3a3f47';
  const bw = W / hist.length;
  hist.forEach((c, i) => {
    const h = (Math.log1p(c) / top) * (H - kStrip - 8);
    ctx.fillRect(i * bw, H - kStrip - 4 - h, Math.max(1, bw - 1), h);
  });
  for (let x = 0; x < W; ++x) {
    ctx.fillStyle = css(colorAt(xToS(x)));
    ctx.fillRect(x, H - kStrip, 1, kStrip);
  }
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  s.opacity.forEach((k, i) => (i ? ctx.lineTo(sToX(k[0]), alphaToY(k[1])) : ctx.moveTo(sToX(k[0]), alphaToY(k[1]))));
  ctx.stroke();
  for (const k of s.opacity) {
    ctx.fillStyle = css(colorAt(k[0]));
    ctx.beginPath();
    ctx.arc(sToX(k[0]), alphaToY(k[1]), 4.5, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
  }
  for (const k of s.color) {
    ctx.fillStyle = css(k.slice(1));
    ctx.strokeStyle = '#fff';
    ctx.fillRect(sToX(k[0]) - 4, H - kStrip + 3, 8, kStrip - 6);
    ctx.strokeRect(sToX(k[0]) - 4, H - kStrip + 3, 8, kStrip - 6);
  }
  const [a, b] = sRange();
  $('tfrange').textContent = '';
  for (const v of [a, (a + b) / 2, b]) {
    const span = document.createElement('span');
    span.textContent = Number(v.toPrecision(5)).toString();
    $('tfrange').appendChild(span);
  }
}

function tfChanged(interacting) {
  drawTf();
  $('preset').value = viewer.state.presetName || '';
  changed(interacting);
}

function installTfEditor() {
  const canvas = tfCanvas();
  let drag = null;
  const pos = (e) => {
    const r = canvas.getBoundingClientRect();
    return [(e.clientX - r.left) * canvas.width / r.width, (e.clientY - r.top) * canvas.height / r.height];
  };
  const nearest = (list, x, y, useY) => {
    let best = -1, bestD = 8;
    list.forEach((k, i) => {
      const d = Math.hypot(sToX(k[0]) - x, useY ? alphaToY(k[1]) - y : 0);
      if (d < bestD) { best = i; bestD = d; }
    });
    return best;
  };
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    const s = viewer.state;
    const [x, y] = pos(e);
    const inStrip = y >= canvas.height - kStrip;
    const list = inStrip ? s.color : s.opacity;
    let i = nearest(list, x, y, !inStrip);
    if (e.button === 2) {  // delete
      if (i >= 0 && list.length > 1) { list.splice(i, 1); s.presetName = ''; tfChanged(false); }
      return;
    }
    if (i < 0 && !inStrip) {  // a new opacity knot where clicked
      const knot = [xToS(x), yToAlpha(y)];
      i = list.findIndex((k) => k[0] > knot[0]);
      if (i < 0) i = list.length;
      list.splice(i, 0, knot);
      tfChanged(true);
    }
    if (i < 0) return;
    canvas.setPointerCapture(e.pointerId);
    drag = {list, i, inStrip, x0: x, moved: false};
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const [x, y] = pos(e);
    if (!drag.moved && Math.abs(x - drag.x0) < 2 && drag.inStrip) return;
    drag.moved = true;
    const {list, i} = drag;
    const lo = i > 0 ? list[i - 1][0] : -Infinity, hi = i + 1 < list.length ? list[i + 1][0] : Infinity;
    const [a, b] = sRange();
    list[i][0] = Math.min(hi, Math.max(lo, Math.min(b, Math.max(a, xToS(x)))));
    if (!drag.inStrip) list[i][1] = yToAlpha(y);
    viewer.state.presetName = '';
    tfChanged(true);
  });
  canvas.addEventListener('pointerup', () => {
    if (!drag) return;
    const d = drag;
    drag = null;
    if (d.inStrip && !d.moved) {  // pick a colour for this knot
      const pick = $('colorpick');
      pick.value = hex(d.list[d.i].slice(1));
      pick.oninput = () => {
        const v = pick.value;
        d.list[d.i].splice(1, 3, ...[1, 3, 5].map((o) => parseInt(v.substr(o, 2), 16) / 255));
        viewer.state.presetName = '';
        tfChanged(false);
      };
      pick.click();
      return;
    }
    tfChanged(false);
  });
  canvas.addEventListener('dblclick', (e) => {
    const [x, y] = pos(e);
    if (y < canvas.height - kStrip) return;
    const s = viewer.state, sv = xToS(x);
    let i = s.color.findIndex((k) => k[0] > sv);
    if (i < 0) i = s.color.length;
    s.color.splice(i, 0, [sv, ...colorAt(sv)]);
    tfChanged(false);
  });
}

// ParaView preset JSON: one object or a one-element array; RGBPoints [s,r,g,b,...] and
// optional Points [s,a,midpoint,sharpness,...] (midpoint 0.5 and sharpness 0 only, as --tf).
function parsePreset(json, what) {
  const p = Array.isArray(json) ? json[0] : json;
  if (!p || !Array.isArray(p.RGBPoints) || p.RGBPoints.length < 4 || p.RGBPoints.length % 4)
    throw new Error(`${what}: no RGBPoints list of s,r,g,b`);
  const color = [];
  for (let i = 0; i < p.RGBPoints.length; i += 4) color.push(p.RGBPoints.slice(i, i + 4).map(Number));
  let opacity = null;
  if (p.Points) {
    if (!Array.isArray(p.Points) || p.Points.length < 4 || p.Points.length % 4)
      throw new Error(`${what}: Points is not a list of s,a,midpoint,sharpness`);
    opacity = [];
    for (let i = 0; i < p.Points.length; i += 4) {
      const [sv, a, mid, sharp] = p.Points.slice(i, i + 4).map(Number);
      if (mid !== 0.5 || sharp !== 0)
        throw new Error(`${what}: Points[${i / 4}] has midpoint ${mid}, sharpness ${sharp}; only 0.5, 0 (linear) are supported`);
      opacity.push([sv, a]);
    }
  }
  if ([...color.flat(), ...(opacity || []).flat()].some((v) => !Number.isFinite(v)))
    throw new Error(`${what}: a value is not a finite number`);
  return {name: p.Name || '', color, opacity};
}

function installPresets(presets) {
  const select = $('preset');
  presets.forEach((p, i) => {
    const o = document.createElement('option');
    o.value = p.Name;
    o.textContent = p.Name;
    o.dataset.index = i;
    select.appendChild(o);
  });
  // A built-in preset is rescaled to the field's range (as ParaView applies one); the
  // opacity knots stay as they are.
  select.addEventListener('change', () => {
    const p = presets.find((q) => q.Name === select.value);
    if (!p) return;
    const parsed = parsePreset(p, p.Name);
    const lo = parsed.color[0][0], hi = parsed.color[parsed.color.length - 1][0];
    const [a, b] = sRange();
    viewer.state.color = parsed.color.map((k) => [a + ((k[0] - lo) / (hi - lo || 1)) * (b - a), k[1], k[2], k[3]]);
    viewer.state.presetName = p.Name;
    tfChanged(false);
  });
  // A file is taken as it is: its values are scalars of this field (as --tf FILE.json).
  $('tfload').addEventListener('change', async () => {
    const file = $('tfload').files[0];
    if (!file) return;
    try {
      const parsed = parsePreset(JSON.parse(await file.text()), file.name);
      viewer.state.color = parsed.color;
      if (parsed.opacity) viewer.state.opacity = parsed.opacity;
      viewer.state.presetName = '';
      tfChanged(false);
    } catch (e) {
      showError(`load: ${e.message}`);
    }
    $('tfload').value = '';
  });
  $('tfsave').addEventListener('click', () => {
    download('tetrender-tf.json', JSON.stringify(tfPreset(), null, 1), 'application/json');
  });
}

function tfPreset() {
  const s = viewer.state;
  return [{Name: s.presetName || 'tetrender view', ColorSpace: 'RGB',
           RGBPoints: s.color.flat(), Points: s.opacity.flatMap((k) => [k[0], k[1], 0.5, 0])}];
}

function download(name, content, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(content instanceof Blob ? content : new Blob([content], {type}));
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// ---------- pixel inspector ----------
const fmt = (v, p = 6) => (Math.abs(v) >= 1e6 || (v !== 0 && Math.abs(v) < 1e-4) ? v.toExponential(p - 1) : v.toPrecision(p));

async function inspectPixel(x, y) {
  const s = viewer.state;
  const marker = $('marker');
  const canvas = $('image');
  marker.hidden = false;
  marker.style.left = `${((x + 0.5) * canvas.clientWidth) / s.width}px`;
  marker.style.top = `${((y + 0.5) * canvas.clientHeight) / s.height}px`;
  const p = viewParams(s.width, s.height);
  p.set('x', x);
  p.set('y', y);
  const box = $('inspector');
  box.dataset.state = 'loading';
  box.textContent = `pixel ${x},${y}: tracing with every backend…`;
  viewer.pixelRequests++;
  const res = await fetch('api/pixel?' + p);
  if (!res.ok) {
    box.dataset.state = 'error';
    box.textContent = `pixel ${x},${y}: ${res.status} ${await res.text()}`;
    return;
  }
  const j = await res.json();
  j.view = Object.fromEntries(p);
  viewer.lastPixel = j;
  renderInspector(j);
  box.dataset.state = 'done';
}

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}

function renderInspector(j) {
  const box = $('inspector');
  box.textContent = '';
  const disagreeing = new Map(j.disagreements.map((d) => [d.tet, d]));
  box.appendChild(el('h2', `pixel ${j.x},${j.y}`));
  box.appendChild(el('p', `ray origin ${j.ray_origin.map((v) => fmt(v, 9)).join(', ')}  dir ${j.ray_dir.map((v) => fmt(v, 9)).join(', ')}`, 'hint'));
  box.appendChild(el('p', (j.agree ? 'backends agree: ' : 'backends disagree: ') + j.summary, j.agree ? 'agree' : 'disagreeing'));
  for (const u of j.unavailable) box.appendChild(el('p', `skipped ${u}`, 'hint'));
  if (j.disagreements.length) {
    const t = el('table');
    const head = el('tr');
    for (const h of ['tet', 'class', 'found by', 'exact test', 'exact t_enter', 'exact t_exit', 'exact length']) head.appendChild(el('th', h));
    t.appendChild(head);
    for (const d of j.disagreements) {
      // "rounding": a decision at an edge or vertex within the rounding bound; "real": an error.
      const r = el('tr', undefined, d.class === 'real' ? 'disagree' : 'rounding');
      for (const v of [d.tet, d.class, d.found_by.join(', '), d.exact, fmt(d.exact_t_enter, 12), fmt(d.exact_t_exit, 12), fmt(d.exact_length)])
        r.appendChild(el('td', String(v)));
      t.appendChild(r);
    }
    box.appendChild(el('h2', 'disagreements, settled by the exact test'));
    box.appendChild(t);
  }
  for (const b of j.backends) {
    box.appendChild(el('h2', `${b.backend}: ${b.segments.length} segments, colour ${b.color.map((v) => fmt(v, 4)).join(', ')}, alpha ${fmt(b.alpha, 4)}`));
    const t = el('table');
    t.dataset.backend = b.backend;
    const head = el('tr');
    for (const h of ['tet', 't_enter', 't_exit', 's_enter', 's_exit', 'opacity', 'colour', 'T before', 'contributed RGB'])
      head.appendChild(el('th', h));
    t.appendChild(head);
    for (const c of b.segments) {
      const r = el('tr', undefined, disagreeing.has(c.tet) ? 'disagree' : c.composited ? '' : 'late');
      r.dataset.tet = c.tet;
      r.appendChild(el('td', String(c.tet)));
      for (const v of [c.t_enter, c.t_exit]) r.appendChild(el('td', fmt(v, 12)));
      for (const v of [c.s_enter, c.s_exit, c.opacity]) r.appendChild(el('td', fmt(v)));
      const sw = el('td');
      const span = el('span', undefined, 'swatch');
      const o = Math.max(c.opacity, 1e-9);
      span.style.background = css(c.color.map((v) => v / o));
      sw.appendChild(span);
      r.appendChild(sw);
      r.appendChild(el('td', fmt(c.transmittance_before, 4)));
      r.appendChild(el('td', c.contributed.map((v) => fmt(v, 3)).join(' ')));
      t.appendChild(r);
    }
    box.appendChild(t);
  }
}

// ---------- save ----------
function installSave() {
  $('saveimage').addEventListener('click', async () => {
    if (!viewer.lastFrame || viewer.lastFrame.coarse) await requestFrame(false);
    $('image').toBlob((blob) => download('tetrender-view.png', blob), 'image/png');
  });
  $('savescene').addEventListener('click', async () => {
    const res = await fetch('api/scene?' + viewParams(viewer.state.width, viewer.state.height));
    if (!res.ok) { showError(`scene: ${res.status} ${await res.text()}`); return; }
    const j = await res.json();
    $('scene').textContent = j.command + `\n(${j.transfer_function_file} is saved beside it)`;
    // The scene file (tetrender render --scene tetrender-scene.json reproduces the view).
    download('tetrender-scene.json', JSON.stringify(j.scene, null, 2), 'application/json');
    download(j.transfer_function_file, JSON.stringify(j.transfer_function, null, 1), 'application/json');
  });
}

// ---------- start ----------
async function start() {
  try {
    const [info, presets] = await Promise.all([
      fetch('api/info?token=' + encodeURIComponent(token)).then((r) => {
        if (!r.ok) throw new Error(`info: ${r.status}`);
        return r.json();
      }),
      fetch('presets.json?token=' + encodeURIComponent(token)).then((r) => r.json()),
    ]);
    viewer.info = info;
    const tf = parsePreset(info.transfer_function, 'scene');
    const c = info.camera;
    viewer.state = {
      eye: [...c.eye], target: [...c.target], up: [...c.up], fov: c.fov, ortho: c.ortho,
      width: c.width, height: c.height, backend: info.backend, integrator: info.integrator,
      samples: info.samples, unit: info.unit_distance, termination: info.termination,
      legend: !!info.legend, color: tf.color, opacity: tf.opacity, presetName: '',
    };
    document.title = `tetrender view: ${info.mesh}`;
    installSettings();
    installCameraControls();
    installPresets(presets);
    installTfEditor();
    installSave();
    viewer.requestFrame = requestFrame;
    viewer.orbit = orbit;
    drawTf();
    updateOverlay();
    await requestFrame(false);
  } catch (e) {
    showError(String(e));
  }
}

start();
