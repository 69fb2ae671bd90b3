// The serpentail web viewer's page: controls, requests to the server, the panel.
//
// Every change starts here: the page POSTs the whole command (or target) and draws the
// answer, one rendered frame per answer. At most one request is in flight; changes made
// meanwhile are merged, and the newest value is sent when the answer arrives.
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import * as THREE from 'three';
import { TailView } from './scene.js';

const $ = (id) => document.getElementById(id);
const timings = [];  // per answer: the page's timestamps [ms, performance.now()]
let info = null;     // GET /api/state's answer (design, sliders, menu)
let view = null;
let sliders = { beta: [], gamma: [], offsets: [] };
let last = null;     // the last answer drawn
let lastInput = null;
let gizmo = null, gizmoObject = null;
let shownBar = '';
let options = null;  // the renderer's options (renderOptions())

// ---------------------------------------------------------------- requests
let inflight = false, next = null;

async function postJSON(path, body) {
  const response = await fetch(path, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  });
  const answer = await response.json();
  if (!response.ok) throw new Error(answer.error || `${response.status} ${response.statusText}`);
  return answer;
}

// make() -> [path, body], read when the request is sent (so it has the newest values)
function request(make) {
  next = make;
  if (!inflight) pump();
}

async function pump() {
  while (next !== null) {
    const make = next;
    next = null;
    inflight = true;
    const rec = { t_input: lastInput ?? performance.now() };
    lastInput = null;
    const [path, body] = make();
    rec.t_sent = performance.now();
    try {
      const response = await fetch(path, {
        method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
      });
      rec.t_response = performance.now();
      const answer = await response.json();
      rec.t_json = performance.now();
      if (!response.ok) throw new Error(answer.error || `${response.status}`);
      showError('');
      draw(answer, rec);
    } catch (err) {
      showError(`request failed: ${err.message}`);
    }
    inflight = false;
  }
}

function showError(text) {
  $('error').hidden = !text;
  $('error').textContent = text;
}

// ---------------------------------------------------------------- drawing
let answers = 0;
const painted = new Map();  // elementtiming identifier -> its answer's timings record
if (typeof PerformanceObserver !== 'undefined'
    && (PerformanceObserver.supportedEntryTypes || []).includes('element')) {
  new PerformanceObserver((list) => {
    for (const entry of list.getEntries()) {
      const rec = painted.get(entry.identifier);
      if (!rec) continue;
      painted.delete(entry.identifier);
      rec.t_present = entry.presentationTime || entry.renderTime || null;
      rec.t_paint = entry.paintTime || null;
    }
  }).observe({ type: 'element', buffered: true });
}
function colorbar(bar) {
  const n = bar.stops.length - 1;
  const stops = bar.stops.map((c, k) => `rgb(${c[0]},${c[1]},${c[2]}) ${(100 * k / n).toFixed(1)}%`);
  const ticks = bar.ticks.map((v, k) =>
    `<span style="left:${50 * k}%;transform:translateX(-${50 * k}%)">${+v.toPrecision(6)}</span>`);
  return `<div>cable tension [N]</div><div class="bar" style="background:linear-gradient(to right, ${stops.join(', ')})"></div>`
    + `<div class="ticks">${ticks.join('')}</div>`
    + '<div class="legend">slack cables: grey, dashed · ghost: kinematic uniform bend · '
    + 'red joints: on a stop</div>';
}

function draw(answer, rec = {}) {
  last = answer;
  view.update(answer.scene);
  const t = answer.target;
  view.setMarkers(t ? t.target_m : null, t && t.nearest_m ? t.nearest_m : null);
  // the panel in a new element each answer: the browser's Element Timing entry of its
  // text gives the time the frame that carries it (and the new scene) was presented
  // (the attribute on each paragraph: a text's entry names its block, not the box)
  const box = document.createElement('div');
  const id = `answer-${++answers}`;
  box.innerHTML = answer.panel;
  for (const el of box.children) el.setAttribute('elementtiming', id);
  $('result').replaceChildren(box);
  painted.set(id, rec);
  if (painted.size > 100) painted.delete(painted.keys().next().value);  // never painted
  const bar = colorbar(answer.colorbar);
  if (bar !== shownBar) { $('colorbar').innerHTML = bar; shownBar = bar; }
  $('nearest').hidden = answer.mode !== 'command' || !answer.scene.nearest_offsets_mm;
  rec.t_applied = performance.now();
  view.render();
  rec.t_rendered = performance.now();
  rec.server_ms = answer.server_ms;
  // the next animation frame (the one with the new scene), and the one after it, which
  // a busy (software) renderer delays until that frame is done
  requestAnimationFrame(() => {
    rec.t_frame = performance.now();
    requestAnimationFrame(() => {
      rec.t_frame2 = performance.now();
      timings.push(rec);
      if (timings.length > 1000) timings.shift();
    });
  });
}

// ---------------------------------------------------------------- controls
function snap(value, input, up = false) {
  const step = Number(input.step);
  const k = up ? Math.ceil(value / step - 1e-9) : Math.round(value / step);
  return Math.min(Number(input.max), Math.max(Number(input.min), k * step));
}

function format(v) { return String(+Number(v).toFixed(4)); }

function addSlider(parent, label, reach, step, list) {
  const row = document.createElement('div');
  row.className = 'slider';
  const name = document.createElement('span');
  name.textContent = label;
  const range = document.createElement('input');
  Object.assign(range, { type: 'range', min: -reach, max: reach, step, value: 0 });
  range.setAttribute('aria-label', label);
  if (list) range.setAttribute('list', list);
  const number = document.createElement('input');
  Object.assign(number, { type: 'number', min: -reach, max: reach, step, value: 0 });
  number.setAttribute('aria-label', `${label} value`);
  range.addEventListener('input', () => {
    number.value = format(range.value);
    lastInput = performance.now();
    sendCommand();
  });
  number.addEventListener('change', () => {
    const v = Number(number.value);
    if (!Number.isFinite(v)) { number.value = format(range.value); return; }
    range.value = v;
    number.value = format(range.value);
    lastInput = performance.now();
    sendCommand();
  });
  row.append(name, range, number);
  parent.appendChild(row);
  const slider = { row, range, number };
  slider.set = (v) => { range.value = v; number.value = format(range.value); };
  return slider;
}

function buildSliders() {
  const box = $('sliders');
  box.replaceChildren();
  const s = info.sliders, d = info.design;
  const limit = d.joint_limit_deg;
  const marks = document.createElement('datalist');
  marks.id = 'angle-marks';
  for (const v of [-limit, 0, limit]) marks.appendChild(Object.assign(document.createElement('option'), { value: v }));
  box.appendChild(marks);
  sliders = { beta: [], gamma: [], offsets: [] };
  for (let j = 0; j < d.n_segments; j++) {
    sliders.beta.push(addSlider(box, `β${j + 1} [deg]`, s.angle_reach_deg, s.angle_step_deg, 'angle-marks'));
    sliders.gamma.push(addSlider(box, `γ${j + 1} [deg]`, s.angle_reach_deg, s.angle_step_deg, 'angle-marks'));
  }
  for (const name of d.cable_names) {
    sliders.offsets.push(addSlider(box, `cable ${name} [mm]`, s.offset_span_mm, s.offset_step_mm, null));
  }
  showDirect(false);
}

function showDirect(direct) {
  $('direct').checked = direct;
  for (const s of [...sliders.beta, ...sliders.gamma]) s.row.hidden = direct;
  for (const s of sliders.offsets) s.row.hidden = !direct;
}

function command() {
  return {
    mode: $('direct').checked ? 'lengths' : 'bend',
    beta_deg: sliders.beta.map((s) => Number(s.range.value)),
    gamma_deg: sliders.gamma.map((s) => Number(s.range.value)),
    offsets_mm: sliders.offsets.map((s) => Number(s.range.value)),
  };
}

function sendCommand() { request(() => ['/api/command', command()]); }

function setDirect(direct) {
  if (direct && last && last.mode === 'command' && last.scene.command_offsets_mm) {
    last.scene.command_offsets_mm.forEach((v, c) => sliders.offsets[c].set(snap(v, sliders.offsets[c].range)));
  }
  showDirect(direct);
  lastInput = performance.now();
  sendCommand();
}

function applyNearest() {
  const near = last && last.scene.nearest_offsets_mm;
  if (!near) return;
  near.forEach((v, c) => sliders.offsets[c].set(snap(v, sliders.offsets[c].range, true)));
  showDirect(true);
  sendCommand();
}

function straight() {
  for (const s of [...sliders.beta, ...sliders.gamma, ...sliders.offsets]) s.set(0);
  sendCommand();
}

// ---------------------------------------------------------------- target mode
function enterTarget() {
  $('command-section').hidden = $('direct-row').hidden = $('straight').hidden = true;
  $('nearest').hidden = true;
  $('kind-row').hidden = false;
  $('result').innerHTML = '<p><b>target mode</b>: solving ...</p>';
  startTarget();
}

function startTarget() {
  request(() => ['/api/target/start', { kind: $('kind').value }]);
  whenIdle().then(() => { if (last && last.target) placeGizmo(last.target.target_m); });
}

function placeGizmo(position) {
  if (!gizmo) {
    gizmoObject = new THREE.Object3D();
    view.scene.add(gizmoObject);
    gizmo = new TransformControls(view.camera, view.canvas);
    gizmo.setMode('translate');
    gizmo.setSize(0.8);
    gizmo.attach(gizmoObject);
    view.scene.add(gizmo.getHelper());
    gizmo.addEventListener('change', () => view.requestRender());
    gizmo.addEventListener('dragging-changed', (e) => { view.controls.enabled = !e.value; });
    gizmo.addEventListener('objectChange', () => {
      lastInput = performance.now();
      sendTarget(gizmoObject.position.toArray());
    });
  }
  gizmoObject.position.fromArray(position);
  gizmoObject.updateMatrixWorld();
  view.requestRender();
}

function sendTarget(position) {
  const target = [...position];
  request(() => ['/api/target', { kind: $('kind').value, target_m: target }]);
}

function leaveTarget(resend = true) {
  if (gizmo) {
    gizmo.detach();
    view.scene.remove(gizmo.getHelper(), gizmoObject);
    gizmo.dispose();
    gizmo = gizmoObject = null;
  }
  $('mode').value = 'command';
  $('command-section').hidden = $('direct-row').hidden = $('straight').hidden = false;
  $('kind-row').hidden = true;
  view.controls.enabled = true;
  if (resend) sendCommand();
}

// resolves when no request is in flight or queued
function whenIdle() {
  return new Promise((resolve) => {
    const check = () => (inflight || next !== null ? setTimeout(check, 10) : resolve());
    check();
  });
}

// The WebGL renderer's name (WEBGL_debug_renderer_info), from a throwaway context, and
// whether it draws in software (SwiftShader, llvmpipe): there the page turns
// antialiasing off unless the URL asks for it, since the multisampled canvas is what a
// software compositor takes longest over (docs/performance.md, "When the frame with the
// new scene is done").
function webglRenderer() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return { name: '', software: false };
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  const lose = gl.getExtension('WEBGL_lose_context');
  if (lose) lose.loseContext();
  return { name, software: /swiftshader|llvmpipe|softpipe|software/i.test(name) };
}

// URL options of the renderer (docs/viewer.md, "Two clients"): ?antialias=0|1,
// ?pixelRatio=0.5, ?alpha=1, ?desynchronized=1, ?preserveDrawingBuffer=1,
// ?powerPreference=low-power
function renderOptions() {
  const params = new URLSearchParams(location.search);
  const gpu = webglRenderer();
  const options = { renderer: gpu.name, software: gpu.software };
  if (gpu.software) options.antialias = false;
  for (const name of ['antialias', 'alpha', 'desynchronized', 'preserveDrawingBuffer']) {
    if (params.has(name)) options[name] = params.get(name) !== '0';
  }
  if (params.has('pixelRatio')) options.pixelRatio = Number(params.get('pixelRatio'));
  if (params.has('powerPreference')) options.powerPreference = params.get('powerPreference');
  return options;
}

// ---------------------------------------------------------------- design and export
function setupDesign(state, keepNote = false) {
  info = state;
  const menu = $('design');
  const chosen = menu.value;
  menu.replaceChildren(...state.designs.map((name) => Object.assign(document.createElement('option'), { value: name, textContent: name })));
  if (state.designs.includes(chosen)) menu.value = chosen;
  $('title-name').textContent = state.design.name;
  $('mode-row').hidden = !state.target_mode;
  if (!keepNote) $('design-note').innerHTML = '';
  if (view) view.build(state.design);
  else view = new TailView($('view'), $('labels'), state.design, (options = renderOptions()));
  buildSliders();
  draw(state.answer);
}

async function loadDesign(body) {
  await whenIdle();
  try {
    const state = await postJSON('/api/design', body);
    if (state.loaded) {
      if (gizmo) leaveTarget(false);
      setupDesign(state, true);
    }
    $('design-note').innerHTML = state.note;
  } catch (err) {
    $('design-note').textContent = `not loaded: ${err.message}`;
  }
}

async function writeJSON() {
  await whenIdle();
  try {
    const out = await postJSON('/api/json', { path: $('json-path').value });
    $('json-note').innerHTML = out.note;
    if (out.text) {
      const link = document.createElement('a');
      link.href = URL.createObjectURL(new Blob([out.text], { type: 'application/json' }));
      link.download = out.name;
      link.click();
      setTimeout(() => URL.revokeObjectURL(link.href), 1000);
    }
  } catch (err) {
    $('json-note').textContent = `not written: ${err.message}`;
  }
}

// ---------------------------------------------------------------- start
async function main() {
  const state = await (await fetch('/api/state')).json();
  $('json-path').value = state.json_path;
  setupDesign(state);
  $('direct').addEventListener('change', () => setDirect($('direct').checked));
  $('straight').addEventListener('click', straight);
  $('reset-view').addEventListener('click', () => view.resetView());
  $('nearest').addEventListener('click', applyNearest);
  $('mode').addEventListener('change', () => ($('mode').value === 'target' ? enterTarget() : leaveTarget()));
  $('kind').addEventListener('change', startTarget);
  $('design').addEventListener('change', () => loadDesign({ choice: $('design').value }));
  $('load').addEventListener('click', () => loadDesign({ path: $('design-path').value }));
  $('write-json').addEventListener('click', writeJSON);
  document.body.dataset.ready = 'true';
}

// For tests and scripts: the page's timings and a target set as a drag does.
window.serpentail = {
  timings,
  whenIdle,
  setTarget(position) { placeGizmo(position); lastInput = performance.now(); sendTarget(position); },
  last: () => last,
  options: () => options,
  // the page position [CSS px] of a point [m] of the base frame, as the camera sees it
  screenOf(point) {
    view.camera.updateMatrixWorld();
    const p = new THREE.Vector3(...point).project(view.camera);
    const box = view.canvas.getBoundingClientRect();
    return [box.left + (p.x + 1) / 2 * box.width, box.top + (1 - p.y) / 2 * box.height];
  },
};

main().catch((err) => showError(`start-up failed: ${err.message}`));
