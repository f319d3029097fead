// ptviewer's page: the clouds the server names, drawn with three.js as points, oriented disks
// or square facets, streamed as octree nodes coarse to fine within a point budget that adapts
// to the measured frame time. The world is RenderMan's (left-handed): it is drawn mirrored in
// z, with the camera mirrored too, so pictures match `ptviewer -png` for the same camera.
import * as THREE from 'three';
import { OrbitControls } from '/vendor/OrbitControls.js';
import { uniforms, updateUniforms, splats } from '/splats.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const num3 = (s) => (s ? s.split(',').map(Number) : null);

// Viridis at nine stops, as the PNG renderer has it (src/colormap.rs).
const VIRIDIS = [[0x44, 0x01, 0x54], [0x47, 0x2d, 0x7b], [0x3b, 0x52, 0x8b], [0x2c, 0x72, 0x8e],
  [0x21, 0x91, 0x8c], [0x28, 0xae, 0x80], [0x5e, 0xc9, 0x62], [0xad, 0xdc, 0x30], [0xfd, 0xe7, 0x25]];
function viridis(t, out, o) {
  t = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const x = t * 8, i = Math.min(7, Math.floor(x)), f = x - i;
  const a = VIRIDIS[i], b = VIRIDIS[i + 1];
  for (let k = 0; k < 3; k++) out[o + k] = (a[k] * (1 - f) + b[k] * f) / 255;
}
// Same directions and ups as the PNG renderer's named views (src/settings.rs).
const VIEWS = {
  front: [[0, 0, 1], [0, 1, 0]], back: [[0, 0, -1], [0, 1, 0]], left: [[1, 0, 0], [0, 1, 0]],
  right: [[-1, 0, 0], [0, 1, 0]], top: [[0, -1, 0], [0, 0, 1]], bottom: [[0, 1, 0], [0, 0, -1]],
  iso: [[1, -1, 1], [0, 1, 0]],
};
// The picture's size: the window's, or `size=W,H` from the address (for pictures of a fixed size).
const fixedSize = num3(params.get('size'));
const width = () => (fixedSize ? fixedSize[0] : window.innerWidth);
const height = () => (fixedSize ? fixedSize[1] : window.innerHeight);
const flip = (v) => new THREE.Vector3(v[0], v[1], -v[2]);

const state = {
  mode: 'disks', channel: 'white', multiply: 1, range: null, vectors: 'rgb', fov: 30,
  pointsize: 2, shade: false, crop: null, budget: 2000000, adapt: true, linelength: null,
  normals: false,
};
let files = [];            // {index, info, nodes, loaded: Map, pending: Set, children}
// Level of detail. The budget of an interactive frame follows the measured cost of a drawn
// point (the time of a draw until its pixels can be read back, so the real drawing, also in
// software WebGL): as many points as fit in `targetMs`. When the view rests, the page refines
// to what fits in `refineMs`. While nodes stream in, it draws at most every `drawEveryMs`.
const LOD = {
  targetMs: 100, refineMs: 1500, drawEveryMs: 300, restMs: 400, floor: 5000, cap: 8000000,
  minMeasured: 2000,
};
let costPerPoint = null;   // ms per drawn point, smoothed
let refineBudget = 0;      // the budget of a resting view (0: none yet)
let lastChange = -1e9;     // when the camera last moved
let lastDraw = -1e9;       // when the last frame was drawn
let lastDrawMs = 0;        // and what it cost
let pendingTotal = 0;
let dirty = true;
let readyAnnounced = false;

const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: false });
renderer.setPixelRatio(1);
renderer.setClearColor(0x000000, 1);
$('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
const world = new THREE.Group();
world.scale.set(1, 1, -1);
scene.add(world);
const camera = new THREE.PerspectiveCamera(30, 1, 0.01, 1000);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;
controls.screenSpacePanning = true;
let restTimer = null;
controls.addEventListener('change', () => {
  lastChange = performance.now();
  dirty = true;
  requestFrame();
  // Once the view rests, draw it again to refine it.
  clearTimeout(restTimer);
  restTimer = setTimeout(requestFrame, LOD.restMs + 20);
});
let scheduled = false;
function requestFrame() {
  if (!scheduled) { scheduled = true; requestAnimationFrame(frame); }
}
// While nodes arrive, draw at most a few times a second (software WebGL is slow to draw).
let kickTimer = null;
function kick() {
  if (kickTimer) return;
  const wait = Math.max(0, lastDraw + LOD.drawEveryMs - performance.now());
  kickTimer = setTimeout(() => { kickTimer = null; requestFrame(); }, wait);
}
const bench = { frames: Number(params.get('bench') || 0), times: [], start: 0 };

const lineMaterial = new THREE.LineBasicMaterial({ vertexColors: true });
const maxPointSize = renderer.getContext().getParameter(renderer.getContext().ALIASED_POINT_SIZE_RANGE)[1] || 64;

function showError(text) {
  const d = document.createElement('div');
  d.className = 'err';
  d.textContent = text;
  $('files').appendChild(d);
}

// The channel's description in file f, or null.
function channelOf(f, name) {
  return f.info.channels.find((c) => c.name === name) || null;
}
function channelType() {
  for (const f of files) {
    const c = channelOf(f, state.channel);
    if (c) return c.type;
  }
  return null;
}
function autoRange() {
  let lo = Infinity, hi = -Infinity;
  for (const f of files) {
    const c = channelOf(f, state.channel);
    if (c && c.type === 'float' && c.min[0] !== null) {
      lo = Math.min(lo, c.min[0] * state.multiply); hi = Math.max(hi, c.max[0] * state.multiply);
    }
  }
  if (!(lo <= hi)) return [0, 1];
  return hi > lo ? [lo, hi] : [lo - 0.5, lo + 0.5];
}
function range() { return state.range || autoRange(); }

function diag() {
  const b = bounds();
  return Math.hypot(b[1][0] - b[0][0], b[1][1] - b[0][1], b[1][2] - b[0][2]) || 1;
}

// Colours (and vector lines) of one loaded node.
function paint(f, node) {
  const n = node.count, col = new Float32Array(3 * n), ty = channelType();
  const c = channelOf(f, state.channel), v = node.values, comps = node.comps;
  const m = state.multiply;
  let lines = null;
  if (!c || ty === null || comps === 0) {
    col.fill(c ? 0.5 : (state.channel === 'white' ? Math.min(1, m) : 0.5));
  } else if (ty === 'float') {
    const [lo, hi] = range();
    for (let i = 0; i < n; i++) viridis((v[i] * m - lo) / (hi - lo), col, 3 * i);
  } else if (ty === 'color') {
    for (let i = 0; i < 3 * n; i++) col[i] = v[i] * m;
  } else {
    const rgb = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) {
      const x = v[3 * i], y = v[3 * i + 1], z = v[3 * i + 2], l = Math.hypot(x, y, z);
      for (let k = 0; k < 3; k++) rgb[3 * i + k] = l > 0 ? 0.5 + 0.5 * v[3 * i + k] / l : 0.5;
    }
    if (state.vectors === 'lines') {
      col.fill(0.5);
      lines = lineSegments(node, v);
    } else {
      col.set(rgb);
    }
  }
  if (!lines && state.normals) lines = lineSegments(node, node.nrm);
  return { col, lines };
}

// A line from each point of `node` along its vector in `v` (3 floats a point), coloured by
// the vector's direction (0.5 + 0.5·v̂), as the PNG renderer draws them.
function lineSegments(node, v) {
  const n = node.count, len = state.linelength || 0.03 * diag();
  const pos = new Float32Array(6 * n), lc = new Float32Array(6 * n);
  for (let i = 0; i < n; i++) {
    const x = v[3 * i], y = v[3 * i + 1], z = v[3 * i + 2], l = Math.hypot(x, y, z);
    for (let k = 0; k < 3; k++) {
      pos[6 * i + k] = node.pos[3 * i + k];
      pos[6 * i + 3 + k] = node.pos[3 * i + k] + (l > 0 ? v[3 * i + k] * len / l : 0);
      lc[6 * i + k] = lc[6 * i + 3 + k] = l > 0 ? 0.5 + 0.5 * v[3 * i + k] / l : 0.5;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(lc, 3));
  const lines = new THREE.LineSegments(g, lineMaterial);
  lines.frustumCulled = false;
  return lines;
}

function buildObject(f, node) {
  const { col, lines } = paint(f, node);
  const obj = new THREE.Group();
  obj.add(splats(node, col));
  if (lines) obj.add(lines);
  return obj;
}

function dispose(obj) {
  obj.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
  world.remove(obj);
}

// Rebuilds every loaded node's colours (after a change of channel values, range or style).
function repaint() {
  for (const f of files) {
    for (const node of f.loaded.values()) {
      const vis = node.obj.visible;
      dispose(node.obj);
      node.obj = buildObject(f, node);
      node.obj.visible = vis;
      world.add(node.obj);
    }
  }
  drawLegend();
  dirty = true;
  requestFrame();
}

async function loadNode(f, id) {
  f.pending.add(id);
  pendingTotal++;
  try {
    const ch = state.channel;
    const r = await fetch(`/api/node/${f.index}/${id}?channel=${encodeURIComponent(ch)}`);
    if (!r.ok) throw new Error(`node ${id}: HTTP ${r.status}`);
    const buf = await r.arrayBuffer();
    const head = new Uint32Array(buf, 0, 2), n = head[0], comps = head[1];
    let o = 8;
    const take = (k, T = Float32Array) => { const a = new T(buf, o, k); o += 4 * k; return a; };
    const node = { id, count: n, comps, channel: ch };
    node.pos = take(3 * n); node.nrm = take(3 * n); node.rad = take(n);
    node.idx = take(n, Uint32Array); node.values = take(comps * n);
    node.used = performance.now();
    if (ch !== state.channel) return;   // the channel changed meanwhile: fetch again later
    node.obj = buildObject(f, node);
    node.obj.visible = false;
    world.add(node.obj);
    f.loaded.set(id, node);
  } catch (e) {
    showError(`${f.info.name}: ${e.message}`);
  } finally {
    f.pending.delete(id);
    pendingTotal--;
    dirty = true;
    updateLod();   // ask for the next nodes at once; draw a little later
    kick();
  }
}

// The node's cube, in the drawn (mirrored) coordinates.
function nodeBox(f, id) {
  const L = f.nodes.level[id], side = f.info.octree.size / 2 ** L, o = f.info.octree.origin;
  const c = f.nodes.cell;
  const lo = [o[0] + c[3 * id] * side, o[1] + c[3 * id + 1] * side, o[2] + c[3 * id + 2] * side];
  return new THREE.Box3(new THREE.Vector3(lo[0], lo[1], -(lo[2] + side)),
    new THREE.Vector3(lo[0] + side, lo[1] + side, -lo[2]));
}

// The point budget now: the interactive one while the camera moves (and until the first
// complete view), the refining one when it rests.
function budgetNow() {
  const resting = readyAnnounced && !benchRunning() && performance.now() - lastChange > LOD.restMs;
  return state.adapt && resting ? Math.max(state.budget, refineBudget) : state.budget;
}

// Chooses the nodes to draw: from the roots down, larger on screen first, inside the view,
// until the point budget is spent; asks for the missing ones, most important first.
function updateLod() {
  camera.updateMatrixWorld();
  const frustum = new THREE.Frustum().setFromProjectionMatrix(
    new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse));
  const budget = budgetNow();
  const queue = [];
  const push = (f, id) => {
    const box = nodeBox(f, id);
    if (!frustum.intersectsBox(box)) return;
    const c = box.getCenter(new THREE.Vector3()), r = box.getSize(new THREE.Vector3()).length() / 2;
    const d = Math.max(c.distanceTo(camera.position) - r, 1e-6);
    queue.push({ f, id, pri: r / d });
  };
  for (const f of files) push(f, 0);
  let used = 0;
  const want = [];
  const visible = new Set();
  while (queue.length) {
    let best = 0;
    for (let i = 1; i < queue.length; i++) if (queue[i].pri > queue[best].pri) best = i;
    const q = queue[best];
    queue[best] = queue[queue.length - 1];
    queue.pop();
    const count = q.f.nodes.count[q.id];
    if (used + count > budget && used > 0) break;
    used += count;
    visible.add(q.f.index + ':' + q.id);
    const node = q.f.loaded.get(q.id);
    if (node) node.used = performance.now();
    else if (count > 0 && !q.f.pending.has(q.id)) want.push(q);
    for (const ch of q.f.children[q.id]) push(q.f, ch);
  }
  let drawn = 0, loadedPoints = 0;
  for (const f of files) {
    for (const [id, node] of f.loaded) {
      node.obj.visible = visible.has(f.index + ':' + id);
      if (node.obj.visible) drawn += node.count;
      loadedPoints += node.count;
    }
  }
  for (const q of want.slice(0, Math.max(0, 6 - pendingTotal))) loadNode(q.f, q.id);
  // Forget the longest unused nodes beyond twice the budget.
  const keep = Math.max(2 * budget, 2 * state.budget, 500000);
  if (loadedPoints > keep) {
    const all = [];
    for (const f of files) for (const [id, node] of f.loaded) if (!node.obj.visible) all.push([f, id, node]);
    all.sort((a, b) => a[2].used - b[2].used);
    for (const [f, id, node] of all) {
      if (loadedPoints <= keep) break;
      dispose(node.obj);
      f.loaded.delete(id);
      loadedPoints -= node.count;
    }
  }
  const ready = want.length === 0 && pendingTotal === 0;
  return { drawn, ready, budget };
}

function bounds() {
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const f of files) {
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], f.info.bounds[0][k]); hi[k] = Math.max(hi[k], f.info.bounds[1][k]);
    }
  }
  if (state.crop) {
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.max(lo[k], state.crop[0][k]); hi[k] = Math.min(hi[k], state.crop[1][k]);
    }
  }
  if (!(lo[0] <= hi[0])) return [[-1, -1, -1], [1, 1, 1]];
  return [lo, hi];
}

// Places the camera as the PNG renderer does (src/camera.rs): a named view framing the bounding
// sphere, or an eye, a target and an up vector.
function setCamera(view, eye, target, up) {
  const w = width(), h = height();
  camera.fov = state.fov;
  camera.aspect = w / h;
  const b = bounds();
  const c = [0, 1, 2].map((k) => 0.5 * (b[0][k] + b[1][k]));
  const R = Math.max(1e-6, 0.5 * Math.hypot(b[1][0] - b[0][0], b[1][1] - b[0][1], b[1][2] - b[0][2]));
  if (!eye) {
    const [dir, u] = VIEWS[view] || VIEWS.front;
    const l = Math.hypot(...dir);
    const hv = 0.5 * state.fov * Math.PI / 180;
    const hh = Math.atan(Math.tan(hv) * w / h);
    const dist = R / Math.sin(Math.min(hv, hh));
    eye = [0, 1, 2].map((k) => c[k] - dir[k] / l * dist);
    target = c;
    up = u;
  }
  const e = flip(eye), t = flip(target);
  camera.position.copy(e);
  camera.up.copy(flip(up)).normalize();
  const d = e.distanceTo(t) + 2 * R;
  camera.near = Math.max(d * 1e-5, R * 1e-4);
  camera.far = d * 4;
  camera.updateProjectionMatrix();
  controls.target.copy(t);
  camera.lookAt(t);
  controls.update();
  dirty = true;
  requestFrame();
}

function resize() {
  const w = width(), h = height();
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  uniforms.viewport.value.set(w, h);
  dirty = true;
}

function drawLegend() {
  const show = channelType() === 'float' && !document.body.classList.contains('noui');
  $('legend').style.display = show ? 'block' : 'none';
  if (!show) return;
  const cv = $('legend').querySelector('canvas'), g = cv.getContext('2d');
  const img = g.createImageData(1, 256), rgb = [0, 0, 0];
  for (let y = 0; y < 256; y++) {
    viridis(1 - y / 255, rgb, 0);
    img.data.set([rgb[0] * 255, rgb[1] * 255, rgb[2] * 255, 255], 4 * y);
  }
  g.putImageData(img, 0, 0);
  const [lo, hi] = range();
  $('lhi').textContent = hi.toPrecision(3);
  $('llo').textContent = lo.toPrecision(3);
  $('lo').value = lo; $('hi').value = hi;
}

// The front-most loaded, drawn point under pixel (x, y): within its projected radius (at least
// 3 pixels) of the pixel, nearest the eye.
function pickAt(x, y) {
  camera.updateMatrixWorld();
  const m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).elements;
  const w = width(), h = height();
  const fy = camera.projectionMatrix.elements[5] * h / 2;
  let best = null;
  for (const f of files) {
    for (const node of f.loaded.values()) {
      if (!node.obj.visible) continue;
      const p = node.pos;
      for (let i = 0; i < node.count; i++) {
        const X = p[3 * i], Y = p[3 * i + 1], Z = -p[3 * i + 2];
        const cw = m[3] * X + m[7] * Y + m[11] * Z + m[15];
        if (cw <= 0) continue;
        const sx = (0.5 + 0.5 * (m[0] * X + m[4] * Y + m[8] * Z + m[12]) / cw) * w;
        const sy = (0.5 - 0.5 * (m[1] * X + m[5] * Y + m[9] * Z + m[13]) / cw) * h;
        const rpx = Math.max(3, state.mode === 'points' ? state.pointsize : node.rad[i] * fy / cw);
        const dx = sx - x, dy = sy - y;
        if (dx * dx + dy * dy > rpx * rpx) continue;
        if (!best || cw < best.depth) best = { f, index: node.idx[i], depth: cw };
      }
    }
  }
  return best;
}

async function showPick(x, y) {
  const b = pickAt(x, y);
  if (!b) { $('pick').textContent = 'no point there'; $('pickjson').textContent = 'null'; return null; }
  const r = await fetch(`/api/point/${b.f.index}/${b.index}`);
  const p = await r.json();
  $('pickjson').textContent = JSON.stringify(p);
  const fmt = (a) => a.map((v) => (v === null ? 'nan' : Number(v).toPrecision(5))).join(' ');
  let t = `${p.file} point ${p.index}\nP ${fmt(p.P)}\nN ${fmt(p.N)}\nradius ${fmt([p.radius])}`;
  for (const c of p.channels) t += `\n${c.type} ${c.name} ${fmt(c.value)}`;
  $('pick').textContent = t;
  return p;
}
window.ptvPick = showPick;

const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// Learns the cost of a point from a drawn frame and sets the budgets from it (a change of less
// than a fifth is ignored, so the drawn set does not flicker).
function measure(ms, drawn) {
  if (drawn < LOD.minMeasured) return;
  const b = ms / drawn;
  costPerPoint = costPerPoint === null ? b : 0.5 * costPerPoint + 0.5 * b;
  if (!state.adapt) return;
  const want = Math.round(clamp(LOD.targetMs / costPerPoint, LOD.floor, LOD.cap));
  if (Math.abs(want - state.budget) > 0.2 * state.budget) state.budget = want;
  refineBudget = Math.round(clamp(LOD.refineMs / costPerPoint, state.budget, LOD.cap));
  $('budget').value = state.budget;
}

const benchRunning = () => bench.start > 0 && bench.times.length < bench.frames;
const pixel = new Uint8Array(4);

// Draws a frame: at once when the camera moves, at most every LOD.drawEveryMs while nodes
// stream in, once more when the view rests (refining it).
function frame(now) {
  scheduled = false;
  const { drawn, ready, budget } = updateLod();
  uniforms.mode.value = { points: 0, disks: 1, facets: 2 }[state.mode];
  uniforms.pointSize.value = state.pointsize;
  uniforms.shade.value = state.shade ? 1 : 0;
  updateUniforms(camera, width(), height(), maxPointSize);
  const t0 = performance.now();
  renderer.render(scene, camera);
  // Reading a pixel waits for the drawing to be done: the frame's real cost.
  const gl = renderer.getContext();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  const t1 = performance.now();
  lastDraw = t1;
  lastDrawMs = t1 - t0;
  measure(lastDrawMs, drawn);
  const refining = budget > state.budget;
  $('status').textContent = `${drawn.toLocaleString()} points drawn in ${lastDrawMs.toFixed(0)} ms` +
    ` · budget ${state.budget.toLocaleString()}` + (refining ? ' (refining)' : '') + (ready ? '' : ' · loading');
  const busy = !ready || dirty;
  dirty = false;
  if (ready && !readyAnnounced) {
    readyAnnounced = true;
    document.body.dataset.ready = '1';
    window.ptvReadyAt = performance.now();
    if (params.get('shot') === '1') {
      // The picture as a PNG data URL in the page, for headless checks without a debugger.
      renderer.render(scene, camera);
      $('shot').textContent = renderer.domElement.toDataURL('image/png');
    }
    const pick = num3(params.get('pick'));
    if (pick) showPick(pick[0], pick[1]).then(() => { document.title = 'ptviewer picked'; });
    else document.title = 'ptviewer ready';
    if (bench.frames) { bench.start = now; bench.drawn = drawn; }
    // Refine once the view has rested.
    setTimeout(requestFrame, LOD.restMs + 20);
  }
  const resting = performance.now() - lastChange > LOD.restMs;
  if (ready && resting && bench.reported && !bench.refined) {
    bench.refined = true;
    fetch('/api/report?text=' + encodeURIComponent(
      `refined view ${(performance.now() / 1000).toFixed(2)} s after the start: ${drawn} points drawn ` +
      `in ${lastDrawMs.toFixed(0)} ms`));
  }
  if (benchRunning()) {
    bench.times.push([now, lastDrawMs, drawn]);
    // Orbit a little each frame, so each frame is a new view of the same points.
    camera.position.sub(controls.target).applyAxisAngle(camera.up, 0.002).add(controls.target);
    camera.lookAt(controls.target);
    lastChange = performance.now();
    if (bench.times.length === bench.frames) {
      reportBench();
      setTimeout(requestFrame, LOD.restMs + 20);
    }
    requestFrame();
    return;
  }
  if (busy) kick();
}

// The load time (page start to the first complete view) and frame rate, sent to the server's
// log and written into the page.
function reportBench() {
  const t = bench.times, n = t.length;
  const fps = (n - 1) * 1000 / (t[n - 1][0] - t[0][0]);
  const render = t.reduce((a, b) => a + b[1], 0) / n;
  const drawn = Math.round(t.reduce((a, b) => a + b[2], 0) / n);
  const text = `load ${(window.ptvReadyAt / 1000).toFixed(2)} s, ${bench.drawn} points drawn, ` +
    `${fps.toFixed(2)} fps over ${n} frames orbiting (${drawn} points drawn a frame, ` +
    `draw ${render.toFixed(1)} ms; budget ${state.budget})`;
  bench.reported = true;
  document.title = 'ptviewer bench ' + text;
  fetch('/api/report?text=' + encodeURIComponent(text));
}

function fillControls() {
  const names = new Set();
  for (const f of files) for (const c of f.info.channels) if (c.type !== 'matrix') names.add(c.name);
  const sel = $('channel');
  for (const n of ['white', ...names]) {
    const o = document.createElement('option'); o.textContent = n; sel.appendChild(o);
  }
  sel.value = state.channel;
  $('mode').value = state.mode;
  $('multiply').value = state.multiply;
  $('vectors').value = state.vectors;
  $('shade').checked = state.shade;
  $('normals').checked = state.normals;
  $('pointsize').value = state.pointsize;
  $('budget').value = state.budget;
  const refetch = () => {
    for (const f of files) { for (const node of f.loaded.values()) dispose(node.obj); f.loaded.clear(); }
    readyAnnounced = false;
    drawLegend();
    dirty = true;
    requestFrame();
  };
  sel.onchange = () => { state.channel = sel.value; state.range = null; refetch(); };
  $('mode').onchange = () => { state.mode = $('mode').value; requestFrame(); };
  $('multiply').onchange = () => { state.multiply = Number($('multiply').value) || 0; repaint(); };
  $('vectors').onchange = () => { state.vectors = $('vectors').value; repaint(); };
  $('shade').onchange = () => { state.shade = $('shade').checked; requestFrame(); };
  $('normals').onchange = () => { state.normals = $('normals').checked; repaint(); };
  // N: normals as lines on or off.
  window.addEventListener('keydown', (e) => {
    if (e.key !== 'n' && e.key !== 'N') return;
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    $('normals').checked = state.normals = !state.normals;
    repaint();
  });
  $('pointsize').onchange = () => { state.pointsize = Math.max(1, Number($('pointsize').value) || 1); requestFrame(); };
  $('budget').onchange = () => {
    state.budget = Math.max(1000, Number($('budget').value) || 1000); state.adapt = false; requestFrame();
  };
  const setRange = () => {
    const lo = Number($('lo').value), hi = Number($('hi').value);
    if (Number.isFinite(lo) && Number.isFinite(hi) && lo < hi) { state.range = [lo, hi]; repaint(); }
  };
  $('lo').onchange = setRange; $('hi').onchange = setRange;
  $('auto').onclick = () => { state.range = null; repaint(); };
  for (const b of $('views').querySelectorAll('button')) b.onclick = () => setCamera(b.textContent);
  let down = null;
  renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('click', (e) => {
    if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) showPick(e.clientX, e.clientY);
  });
  renderer.domElement.addEventListener('dblclick', (e) => {
    const b = pickAt(e.clientX, e.clientY);
    if (!b) return;
    showPick(e.clientX, e.clientY).then((p) => {
      if (p) { controls.target.copy(flip(p.P)); controls.update(); requestFrame(); }
    });
  });
}

async function main() {
  if (params.get('ui') === '0') document.body.classList.add('noui');
  let info;
  try {
    const r = await fetch('/api/files');
    info = await r.json();
  } catch (e) {
    showError(`cannot reach the ptviewer server: ${e.message}`);
    return;
  }
  const s = info.settings;
  Object.assign(state, {
    mode: s.mode, channel: s.channel, multiply: s.multiply, range: s.range, vectors: s.vectors,
    fov: s.fov, pointsize: s.pointsize, shade: s.shade, crop: s.crop, linelength: s.linelength,
    normals: s.normals,
  });
  for (const k of ['mode', 'channel', 'vectors']) if (params.has(k)) state[k] = params.get(k);
  for (const k of ['multiply', 'fov', 'pointsize', 'budget', 'linelength']) {
    if (params.has(k)) state[k] = Number(params.get(k));
  }
  if (params.has('range')) state.range = num3(params.get('range'));
  if (params.has('shade')) state.shade = params.get('shade') === '1';
  if (params.has('normals')) state.normals = params.get('normals') === '1';
  if (params.get('adapt') === '0') state.adapt = false;
  if (state.crop) {
    uniforms.cropLo.value.set(...state.crop[0]);
    uniforms.cropHi.value.set(...state.crop[1]);
  }
  info.files.forEach((fi, index) => {
    const d = document.createElement('div');
    if (fi.error) { showError(fi.error); return; }
    d.textContent = `${fi.name}: ${fi.points.toLocaleString()} points`;
    $('files').appendChild(d);
    files.push({ index, info: fi, nodes: null, loaded: new Map(), pending: new Set(), children: [] });
  });
  await Promise.all(files.map(async (f) => {
    const r = await fetch(`/api/nodes/${f.index}`);
    f.nodes = await r.json();
    f.children = f.nodes.level.map(() => []);
    f.nodes.parent.forEach((p, i) => { if (p >= 0) f.children[p].push(i); });
  }));
  if (files.length === 0) { document.title = 'ptviewer: no cloud'; return; }
  resize();
  const view = params.get('view') || s.view || 'front';
  const eye = num3(params.get('eye')) || s.eye, target = num3(params.get('target')) || s.target;
  const up = num3(params.get('up')) || s.up || [0, 1, 0];
  setCamera(view, eye && target ? eye : null, target, up);
  fillControls();
  drawLegend();
  window.addEventListener('resize', () => { resize(); requestFrame(); });
  requestFrame();
}
main();
