// The sot run report's page: the verdict, the 3D replay (three.js) and the plots (uPlot),
// synchronised on one time. The data section is written by `sotc report`.
"use strict";

const DATA = JSON.parse(document.getElementById("sot-data").textContent);
const SCENE = DATA.scene;
const NB = SCENE.bodies.length;
const NF = SCENE.t.length;
const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
  "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939"];
const BANDS = ["rgba(66,133,244,0.08)", "rgba(251,188,5,0.10)"];
/** Newtons drawn as one metre of arrow. */
const FORCE_SCALE = 1 / 800;

const state = { frame: 0, time: 0, playing: false, speed: 1, last: null };

// Script errors are written into the page, so a headless browser's DOM dump shows them.
const errors = [];
window.addEventListener("error", (e) => {
  errors.push(String(e.message));
  document.body.dataset.errors = errors.join(" | ");
});

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function fmt(x, digits) {
  return typeof x === "number" ? x.toFixed(digits) : "–";
}

// ---- the verdict ----
function verdict() {
  const s = DATA.summary;
  const header = document.getElementById("verdict");
  const title = el("h1");
  title.append(`${DATA.robot}: `);
  const result = s.fell
    ? el("span", { class: "fell" }, `fell at ${fmt(s.fall.t, 3)} s (${s.fall.how})`)
    : el("span", { class: "ok" }, s.interrupted ? "no fall (interrupted)" : "no fall");
  title.append(result);
  header.append(title);
  const table = el("table");
  const rows = [
    ["ran", `${fmt(s.duration, 3)} s, ${s.cycles} cycles of ${DATA.period * 1e3} ms`],
    ["min ZMP margin to the support polygon",
      s.min_zmp_margin === null ? "–" : `${fmt(s.min_zmp_margin * 1e3, 1)} mm`],
    ["torque saturations", `${s.torque_saturations}`],
    ["solve time", `median ${fmt(s.solve_median_us, 0)} µs, p99 ${fmt(s.solve_p99_us, 0)} µs, max ${fmt(s.solve_max_us, 0)} µs`],
    ["real-time factor", fmt(s.real_time_factor, 2)],
    ["cycles with an infeasible level", `${s.infeasible_cycles} (top level: ${s.top_infeasible_cycles})`],
  ];
  for (const task of s.tasks) {
    rows.push([`task \`${task.name}\``,
      `RMS error ${task.rms.toExponential(2)}, max ${task.max.toExponential(2)} (${task.cycles} cycles)`]);
  }
  for (const [kind, n] of s.faults) rows.push([`backend fault \`${kind}\``, `${n}`]);
  const problems = SCENE.mesh_problems || [];
  if (problems.length > 0) {
    rows.push(["meshes drawn as boxes",
      `${problems.length}: \`${problems[0].uri}\`: ${problems[0].problem}`]);
  }
  for (const [k, v] of rows) {
    const tr = el("tr");
    tr.append(el("td", {}, k), el("td", {}, v));
    table.append(tr);
  }
  header.append(table);
  if (DATA.events.length > 0) {
    const list = el("ul", { id: "events" });
    for (const event of DATA.events) {
      const li = el("li");
      const a = el("a", { href: `#t=${event.t}` }, `t = ${fmt(event.t, 3)} s`);
      a.addEventListener("click", (e) => { e.preventDefault(); pause(); seek(event.t); });
      li.append(a, `: ${event.text}`);
      list.append(li);
    }
    header.append(list);
  }
}

// ---- the 3D replay ----
const view = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.append(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xe8edf2);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 0.9));
const sun = new THREE.DirectionalLight(0xffffff, 0.6);
sun.position.set(2, -3, 5);
scene.add(sun);

const ground = new THREE.Mesh(new THREE.PlaneGeometry(8, 8),
  new THREE.MeshLambertMaterial({ color: 0xd7dde3 }));
scene.add(ground);
const grid = new THREE.GridHelper(8, 40, 0xaab4be, 0xc3ccd4);
grid.rotation.x = Math.PI / 2;
grid.position.z = 0.0005;
scene.add(grid);

const robotMaterial = new THREE.MeshLambertMaterial({ color: 0x3f6fc4 });
// STL meshes: double-sided, since exporters do not all keep one winding.
const stlMaterial = new THREE.MeshLambertMaterial({ color: 0x8fa3c4, side: THREE.DoubleSide });
const meshMaterial = new THREE.MeshLambertMaterial({ color: 0x7f9fd8, transparent: true, opacity: 0.7 });
const bodies = SCENE.bodies.map(() => { const g = new THREE.Group(); scene.add(g); return g; });
// The STL meshes, one geometry each (shared by the shapes that draw it).
const meshGeometries = (SCENE.meshes || []).map((m) => {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(m.positions, 3));
  g.setIndex(m.indices);
  g.computeVertexNormals();
  return g;
});
for (const shape of SCENE.shapes) {
  let geometry;
  const s = shape.size;
  const drawn = shape.kind === "mesh" && shape.geometry !== undefined;
  if (drawn) {
    geometry = meshGeometries[shape.geometry];
  } else if (shape.kind === "box" || shape.kind === "mesh") {
    geometry = new THREE.BoxGeometry(s[0], s[1], s[2]);
  } else if (shape.kind === "cylinder") {
    geometry = new THREE.CylinderGeometry(s[0], s[0], s[1], 24).rotateX(Math.PI / 2);
  } else if (shape.kind === "capsule") {
    geometry = new THREE.CapsuleGeometry(s[0], s[1], 6, 16).rotateX(Math.PI / 2);
  } else {
    geometry = new THREE.SphereGeometry(s[0], 24, 16);
  }
  const mesh = new THREE.Mesh(geometry,
    drawn ? stlMaterial : shape.kind === "mesh" ? meshMaterial : robotMaterial);
  const p = shape.pose;
  mesh.position.set(p[0], p[1], p[2]);
  mesh.quaternion.set(p[3], p[4], p[5], p[6]);
  if (drawn && shape.scale) mesh.scale.set(shape.scale[0], shape.scale[1], shape.scale[2]);
  bodies[shape.body].add(mesh);
}

function marker(color, radius) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12),
    new THREE.MeshBasicMaterial({ color, depthTest: false }));
  m.renderOrder = 2;
  scene.add(m);
  return m;
}
const zmpMarker = marker(0xd32f2f, 0.015);
const comMarker = marker(0x1565c0, 0.02);
const comGround = new THREE.Mesh(new THREE.RingGeometry(0.012, 0.022, 24),
  new THREE.MeshBasicMaterial({ color: 0x1565c0, depthTest: false }));
comGround.renderOrder = 2;
scene.add(comGround);
const supportGeometry = new THREE.BufferGeometry();
supportGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * 64), 3));
const supportLine = new THREE.LineLoop(supportGeometry,
  new THREE.LineBasicMaterial({ color: 0x43a047, depthTest: false }));
supportLine.renderOrder = 1;
scene.add(supportLine);
const arrows = [];
const targets = [];

/** The convex hull of points [x, y, x, y, …], counter-clockwise (Andrew's monotone chain). */
function hull(flat) {
  const pts = [];
  for (let i = 0; i + 1 < flat.length; i += 2) pts.push([flat[i], flat[i + 1]]);
  if (pts.length < 3) return pts;
  pts.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [];
  for (const p of pts) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], p) <= 0) lower.pop();
    lower.push(p);
  }
  const upper = [];
  for (const p of pts.slice().reverse()) {
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], p) <= 0) upper.pop();
    upper.push(p);
  }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

function showFrame(f) {
  if (NF === 0) return;
  const base = f * NB * 7;
  for (let b = 0; b < NB; b++) {
    const o = base + 7 * b;
    bodies[b].position.set(SCENE.poses[o], SCENE.poses[o + 1], SCENE.poses[o + 2]);
    bodies[b].quaternion.set(SCENE.poses[o + 3], SCENE.poses[o + 4], SCENE.poses[o + 5], SCENE.poses[o + 6]);
  }
  const c = SCENE.com;
  comMarker.position.set(c[3 * f], c[3 * f + 1], c[3 * f + 2]);
  comGround.position.set(c[3 * f], c[3 * f + 1], 0.001);
  const zmp = SCENE.zmp[f];
  zmpMarker.visible = zmp !== null;
  if (zmp !== null) zmpMarker.position.set(zmp[0], zmp[1], 0.001);
  const polygon = hull(SCENE.support[f]);
  const position = supportGeometry.attributes.position;
  for (let k = 0; k < polygon.length && k < 64; k++) position.setXYZ(k, polygon[k][0], polygon[k][1], 0.002);
  position.needsUpdate = true;
  supportGeometry.setDrawRange(0, Math.min(polygon.length, 64));
  const forces = SCENE.forces[f];
  while (arrows.length < forces.length) {
    const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xff9800, 0.04, 0.025);
    scene.add(a);
    arrows.push(a);
  }
  arrows.forEach((a, k) => {
    const w = forces[k];
    const length = w ? Math.hypot(w[3], w[4], w[5]) * FORCE_SCALE : 0;
    a.visible = length > 1e-3;
    if (a.visible) {
      a.position.set(w[0], w[1], w[2]);
      a.setDirection(new THREE.Vector3(w[3], w[4], w[5]).normalize());
      a.setLength(length, Math.min(0.04, 0.5 * length), 0.025);
    }
  });
  const aims = SCENE.targets[f];
  while (targets.length < aims.length) targets.push(marker(0x8e24aa, 0.012));
  targets.forEach((m, k) => {
    m.visible = k < aims.length;
    if (m.visible) m.position.set(aims[k][0], aims[k][1], aims[k][2]);
  });
}

// The orbit camera: drag to turn, wheel to zoom, shift-drag or right-drag to pan.
const orbit = { radius: 3.2, theta: -Math.PI / 3, phi: 1.2, target: new THREE.Vector3(0, 0, 0.7) };
if (NF > 0) orbit.target.set(SCENE.com[0], SCENE.com[1], Math.max(0.3, 0.8 * SCENE.com[2]));
function placeCamera() {
  const { radius, theta, phi, target } = orbit;
  camera.position.set(
    target.x + radius * Math.sin(phi) * Math.cos(theta),
    target.y + radius * Math.sin(phi) * Math.sin(theta),
    target.z + radius * Math.cos(phi));
  camera.lookAt(target);
}
let drag = null;
renderer.domElement.addEventListener("contextmenu", (e) => e.preventDefault());
renderer.domElement.addEventListener("pointerdown", (e) => {
  drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
  renderer.domElement.setPointerCapture(e.pointerId);
});
renderer.domElement.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX; drag.y = e.clientY;
  if (drag.pan) {
    const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
    const scale = orbit.radius / view.clientHeight;
    orbit.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
  } else {
    orbit.theta -= dx * 0.008;
    orbit.phi = Math.min(Math.PI - 0.05, Math.max(0.05, orbit.phi - dy * 0.008));
  }
  placeCamera();
  render();
});
renderer.domElement.addEventListener("pointerup", () => { drag = null; });
renderer.domElement.addEventListener("wheel", (e) => {
  e.preventDefault();
  orbit.radius = Math.min(20, Math.max(0.3, orbit.radius * Math.exp(e.deltaY * 0.001)));
  placeCamera();
  render();
}, { passive: false });

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  render();
}

function render() {
  renderer.render(scene, camera);
}

// ---- the plots ----
const plots = [];
const phaseStarts = DATA.phases.map((p) => p.start);

function bandsHook(u) {
  const ctx = u.ctx;
  ctx.save();
  DATA.phases.forEach((phase, k) => {
    const x0 = u.valToPos(phase.start, "x", true);
    const x1 = u.valToPos(phase.end, "x", true);
    ctx.fillStyle = BANDS[k % 2];
    ctx.fillRect(x0, u.bbox.top, x1 - x0, u.bbox.height);
  });
  ctx.restore();
}

function buildPlots() {
  const host = document.getElementById("plots");
  const width = Math.max(480, host.clientWidth - 12);
  DATA.plots.forEach((plot, index) => {
    const box = el("div", { class: "plot", id: `plot-${index}` });
    box.append(el("h2", {}, `${plot.title} [${plot.unit}]`));
    host.append(box);
    const series = [{ label: "t (s)", value: (u, v) => (v === null ? "–" : v.toFixed(3)) }];
    plot.curves.forEach((curve, k) => {
      series.push({
        label: curve.label,
        stroke: PALETTE[k % PALETTE.length],
        width: 1.5,
        dash: curve.dashed ? [6, 4] : undefined,
        spanGaps: false,
        value: (u, v) => (v === null || v === undefined ? "–" : v.toPrecision(4)),
      });
    });
    const options = {
      width, height: 220, series,
      cursor: { sync: { key: "sot" }, drag: { x: true, y: false } },
      scales: { x: { time: false } },
      axes: [{ label: "t (s)" }, { label: plot.unit }],
      hooks: { drawClear: [bandsHook] },
    };
    const u = new uPlot(options, [plot.x, ...plot.curves.map((c) => c.values)], box);
    const line = el("div", { class: "now" });
    line.style.cssText = "position:absolute;top:0;bottom:0;width:0;border-left:2px solid #d32f2f;pointer-events:none";
    u.over.append(line);
    let down = null;
    u.over.addEventListener("mousedown", (e) => { down = e.clientX; });
    u.over.addEventListener("mouseup", (e) => {
      if (down !== null && Math.abs(e.clientX - down) < 3) {
        pause();
        seek(u.posToVal(e.offsetX, "x"));
      }
      down = null;
    });
    // Wheel zooms the time axis about the pointer; shift-wheel pans it.
    u.over.addEventListener("wheel", (e) => {
      e.preventDefault();
      const { min, max } = u.scales.x;
      const at = u.posToVal(e.offsetX, "x");
      if (e.shiftKey) {
        const shift = (max - min) * 0.1 * Math.sign(e.deltaY);
        u.setScale("x", { min: min + shift, max: max + shift });
      } else {
        const k = Math.exp(e.deltaY * 0.002);
        u.setScale("x", { min: at - (at - min) * k, max: at + (max - at) * k });
      }
    }, { passive: false });
    u.hooks.setScale = [() => moveCursorLines()];
    plots.push({ u, line });
  });
}

function moveCursorLines() {
  for (const { u, line } of plots) {
    const x = u.valToPos(state.time, "x");
    line.style.display = x >= 0 && x <= u.over.clientWidth ? "block" : "none";
    line.style.left = `${x}px`;
  }
}

// ---- time ----
const scrub = document.getElementById("scrub");
const clock = document.getElementById("clock");
const playButton = document.getElementById("play");
scrub.max = String(Math.max(NF - 1, 0));

function frameAt(t) {
  let lo = 0, hi = NF - 1;
  if (hi < 0) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (SCENE.t[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

function phaseAt(t) {
  let k = 0;
  while (k + 1 < phaseStarts.length && phaseStarts[k + 1] <= t) k++;
  return DATA.phases[k];
}

function seek(t) {
  const end = NF > 0 ? SCENE.t[NF - 1] : 0;
  state.time = Math.min(Math.max(t, NF > 0 ? SCENE.t[0] : 0), end);
  state.frame = frameAt(state.time);
  scrub.value = String(state.frame);
  const phase = phaseAt(state.time);
  clock.textContent = `${state.time.toFixed(3)} s` + (phase ? ` · ${phase.label}` : "");
  showFrame(state.frame);
  render();
  moveCursorLines();
  document.body.dataset.time = state.time.toFixed(3);
}

function pause() {
  state.playing = false;
  playButton.textContent = "play";
}

function tick(now) {
  if (!state.playing) return;
  if (state.last !== null) {
    const t = state.time + ((now - state.last) / 1000) * state.speed;
    if (NF === 0 || t >= SCENE.t[NF - 1]) {
      seek(NF > 0 ? SCENE.t[NF - 1] : 0);
      pause();
      return;
    }
    seek(t);
  }
  state.last = now;
  requestAnimationFrame(tick);
}

playButton.addEventListener("click", () => {
  if (state.playing) {
    pause();
    return;
  }
  if (NF > 0 && state.time >= SCENE.t[NF - 1]) seek(SCENE.t[0]);
  state.playing = true;
  state.last = null;
  playButton.textContent = "pause";
  requestAnimationFrame(tick);
});
scrub.addEventListener("input", () => {
  pause();
  seek(SCENE.t[Number(scrub.value)] || 0);
});
document.getElementById("speed").addEventListener("change", (e) => {
  state.speed = Number(e.target.value);
});
window.addEventListener("resize", resize);

/** Pixels of `canvas` that differ from its corner pixel (the background), counted on a copy. */
function drawnPixels(canvas) {
  const copy = document.createElement("canvas");
  copy.width = canvas.width;
  copy.height = canvas.height;
  const ctx = copy.getContext("2d");
  ctx.drawImage(canvas, 0, 0);
  const px = ctx.getImageData(0, 0, copy.width, copy.height).data;
  let n = 0;
  for (let i = 0; i < px.length; i += 4) {
    if (Math.abs(px[i] - px[0]) + Math.abs(px[i + 1] - px[1]) + Math.abs(px[i + 2] - px[2]) > 24) n++;
  }
  return n;
}

/** Writes what was drawn into the page: the pixels that are not background in the 3D view
 * and in each plot, for the headless-browser test and for anyone checking a report. */
function selfCheck() {
  const body = document.body.dataset;
  body.viewPixels = String(drawnPixels(renderer.domElement));
  body.plotPixels = plots.map(({ u }) => drawnPixels(u.ctx.canvas)).join(",");
  body.frames = String(NF);
  body.plots = String(plots.length);
}

try {
  verdict();
  buildPlots();
  placeCamera();
  resize();
  const start = /#t=([0-9.eE+-]+)/.exec(window.location.hash);
  seek(start ? Number(start[1]) : 0);
  // uPlot draws in a microtask after each change: count the pixels in a later task, when every
  // plot has drawn.
  setTimeout(() => {
    try {
      // Milliseconds from the start of navigation to every view drawn (this timeout's 50 ms
      // included): how long the page takes to open, as the report's benchmark reads it.
      document.body.dataset.drawnMs = performance.now().toFixed(0);
      selfCheck();
      document.body.dataset.ready = "true";
    } catch (e) {
      errors.push(String(e && e.stack ? e.stack : e));
      document.body.dataset.errors = errors.join(" | ");
    }
  }, 50);
} catch (e) {
  errors.push(String(e && e.stack ? e.stack : e));
  document.body.dataset.errors = errors.join(" | ");
}
