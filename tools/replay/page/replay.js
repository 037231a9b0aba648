// The replay page (tools/replay): a run of the virtual SUPERball in 3D. The data and three.js are
// inlined by `superball replay`; three.js is loaded from its inlined text as blob modules, so the
// page works from file:// with no network. window.replay is the hook the browser test drives.
const started_ms = performance.now();
const $ = (id) => document.getElementById(id);

function fail(message) {
  const box = $('error');
  box.hidden = false;
  box.textContent = 'replay: ' + message;
  console.error('replay: ' + message);
}
window.addEventListener('error', (e) => fail(e.message));
window.addEventListener('unhandledrejection', (e) => fail(String(e.reason && e.reason.stack || e.reason)));

const data = JSON.parse($('replay-data').textContent);
const moduleUrl = (text) => URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
const coreUrl = moduleUrl($('three-core').textContent);
const threeUrl = moduleUrl($('three-module').textContent.replaceAll("'./three.core.js'", `'${coreUrl}'`));
const THREE = await import(threeUrl);
const { OrbitControls } = await import(
  moduleUrl($('three-controls').textContent.replaceAll("from 'three'", `from '${threeUrl}'`)));

// ---- data -------------------------------------------------------------------------------------
function bytes(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
  return out;
}
const typed = (b64, Type) => { const b = bytes(b64); return new Type(b.buffer, 0, b.byteLength / Type.BYTES_PER_ELEMENT); };

const NODES = 12, RODS = 6, CABLES = 24, BOARD_FIELDS = 6;
const rows = data.rows;
const times = Float64Array.from(typed(data.time_ms_i32, Int32Array), (ms) => ms / 1000);
const duration = times[rows - 1];
const nodes = new Float32Array(rows * NODES * 3);  // metres
{
  const first = typed(data.nodes.first_mm_i32, Int32Array);
  const steps = typed(data.nodes.steps_mm, data.nodes.step_type === 'i16' ? Int16Array : Int32Array);
  const width = NODES * 3;
  const acc = Int32Array.from(first);
  for (let r = 0; r < rows; ++r) {
    for (let k = 0; k < width; ++k) {
      if (r > 0) acc[k] += steps[(r - 1) * width + k];
      nodes[r * width + k] = acc[k] / 1000;
    }
  }
}
const tension = typed(data.tension_dN_u16, Uint16Array);  // 0.1 N
const contacts = typed(data.contacts_u16, Uint16Array);
const faceDown = typed(data.face_i8, Int8Array);
const boards = data.boards_i8 ? typed(data.boards_i8, Int8Array) : null;
const cables = data.cables;
const stallN = data.stall_tension_N;
const rodRadius = data.rod_radius_m;
const targets = data.targets_m;

// Centre of mass (equal rods: the mean of the nodes), and the target being rolled to.
const com = new Float32Array(rows * 3);
const targetIndex = new Int16Array(rows);
{
  let target = 0;
  for (let r = 0; r < rows; ++r) {
    for (let a = 0; a < 3; ++a) {
      let s = 0;
      for (let n = 0; n < NODES; ++n) s += nodes[(r * NODES + n) * 3 + a];
      com[r * 3 + a] = s / NODES;
    }
    while (target < targets.length &&
           Math.hypot(com[r * 3] - targets[target][0], com[r * 3 + 1] - targets[target][1]) <= data.reach_radius_m) {
      ++target;
    }
    targetIndex[r] = target;
  }
}

// ---- ground -----------------------------------------------------------------------------------
const terrain = data.terrain;
function groundHeight(x, y) {
  if (terrain.kind === 'incline') {
    const u = x * Math.cos(terrain.uphill_rad) + y * Math.sin(terrain.uphill_rad);
    return terrain.grade * u;
  }
  if (terrain.kind === 'hills') {
    const fx = (x - terrain.x0_m) / terrain.grid_m, fy = (y - terrain.y0_m) / terrain.grid_m;
    const i = Math.floor(fx), j = Math.floor(fy);
    if (i < 0 || j < 0 || i >= terrain.nx - 1 || j >= terrain.ny - 1) return 0;
    const h = (ii, jj) => terrain.heights_mm[jj * terrain.nx + ii] / 1000;
    const u = fx - i, v = fy - j;
    return (1 - u) * (1 - v) * h(i, j) + u * (1 - v) * h(i + 1, j) + (1 - u) * v * h(i, j + 1) + u * v * h(i + 1, j + 1);
  }
  return 0;
}

// ---- scene (z up, as the simulator) -----------------------------------------------------------
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const canvas = $('scene');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15191e);
scene.add(new THREE.HemisphereLight(0xffffff, 0x30343a, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-3, -5, 8);
scene.add(sun);

let bbox = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
for (let r = 0; r < rows; ++r) {
  for (let n = 0; n < NODES; ++n) {
    const x = nodes[(r * NODES + n) * 3], y = nodes[(r * NODES + n) * 3 + 1];
    bbox.x0 = Math.min(bbox.x0, x); bbox.x1 = Math.max(bbox.x1, x);
    bbox.y0 = Math.min(bbox.y0, y); bbox.y1 = Math.max(bbox.y1, y);
  }
}
for (const t of targets) {
  bbox.x0 = Math.min(bbox.x0, t[0]); bbox.x1 = Math.max(bbox.x1, t[0]);
  bbox.y0 = Math.min(bbox.y0, t[1]); bbox.y1 = Math.max(bbox.y1, t[1]);
}

{
  const cx = (bbox.x0 + bbox.x1) / 2, cy = (bbox.y0 + bbox.y1) / 2;
  const size = Math.ceil(Math.max(bbox.x1 - bbox.x0, bbox.y1 - bbox.y0) + 20);
  let ground;
  if (terrain.kind === 'hills') {
    const g = new THREE.PlaneGeometry((terrain.nx - 1) * terrain.grid_m, (terrain.ny - 1) * terrain.grid_m,
                                      terrain.nx - 1, terrain.ny - 1);
    const p = g.attributes.position;
    for (let k = 0; k < p.count; ++k) {
      const i = k % terrain.nx, j = terrain.ny - 1 - Math.floor(k / terrain.nx);  // the plane's rows run +y to -y
      p.setXYZ(k, terrain.x0_m + i * terrain.grid_m, terrain.y0_m + j * terrain.grid_m,
               terrain.heights_mm[j * terrain.nx + i] / 1000);
    }
    g.computeVertexNormals();
    ground = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0x3a4436 }));
  } else {
    const g = new THREE.PlaneGeometry(size, size, 1, 1);
    g.translate(cx, cy, 0);
    if (terrain.kind === 'incline') {
      const p = g.attributes.position;
      for (let k = 0; k < p.count; ++k) p.setZ(k, groundHeight(p.getX(k), p.getY(k)));
    }
    // Unlit: a plane has one shade, which keeps it apart from the rods in a screenshot; its grid
    // shows the slope.
    // Drawn first and leaving the depth buffer alone, so the grid on it never loses a depth test.
    ground = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: 0x262c33, depthWrite: false }));
    ground.renderOrder = -1;
  }
  scene.add(ground);
  if (terrain.kind !== 'hills') {
    // A 1 m grid drawn on the ground itself (flat or inclined), every fifth line brighter, in
    // 1 m segments: SwiftShader drops a whole line that reaches behind the camera.
    const x0 = Math.round(cx) - size / 2, y0 = Math.round(cy) - size / 2;
    const minor = [], major = [];
    const z = (x, y) => groundHeight(x, y) + 0.005;
    for (let k = 0; k <= size; ++k) {
      const lines = k % 5 === 0 ? major : minor;
      for (let m = 0; m < size; ++m) {
        lines.push(x0 + k, y0 + m, z(x0 + k, y0 + m), x0 + k, y0 + m + 1, z(x0 + k, y0 + m + 1));
        lines.push(x0 + m, y0 + k, z(x0 + m, y0 + k), x0 + m + 1, y0 + k, z(x0 + m + 1, y0 + k));
      }
    }
    for (const [points, color] of [[minor, 0x3a434d], [major, 0x4c5662]]) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
      scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color })));
    }
  }
}

const up = new THREE.Vector3(0, 1, 0);
function placeCylinder(mesh, a, b) {
  const dir = new THREE.Vector3().subVectors(b, a);
  const length = dir.length();
  mesh.position.addVectors(a, b).multiplyScalar(0.5);
  mesh.quaternion.setFromUnitVectors(up, dir.divideScalar(length || 1));
  mesh.scale.set(1, length, 1);
}

const rodGeometry = new THREE.CylinderGeometry(rodRadius, rodRadius, 1, 16);
const rodMaterial = new THREE.MeshLambertMaterial({ color: 0xe4e6e8 });
const rods = [];
for (let r = 0; r < RODS; ++r) { const m = new THREE.Mesh(rodGeometry, rodMaterial); scene.add(m); rods.push(m); }

const capGeometry = new THREE.SphereGeometry(rodRadius * 1.6, 16, 12);
const capOff = new THREE.MeshLambertMaterial({ color: 0x4a5058 });
const capOn = new THREE.MeshLambertMaterial({ color: 0xffffff, emissive: 0xfff2c0 });
const caps = [];
for (let n = 0; n < NODES; ++n) { const m = new THREE.Mesh(capGeometry, capOff); scene.add(m); caps.push(m); }

// Cables: unlit, so the colour on screen is the scale's colour.
const cableGeometry = new THREE.CylinderGeometry(0.012, 0.012, 1, 6);
const cableMeshes = cables.map(() => {
  const m = new THREE.Mesh(cableGeometry, new THREE.MeshBasicMaterial({ color: 0x3060ff }));
  scene.add(m);
  return m;
});

// Fixed scale: blue at 0 N through green and yellow to orange at 300 N; red above the stall.
const SCALE_N = 300;
function tensionColor(N, color) {
  if (N > stallN) return color.setRGB(1, 0, 0);
  const u = Math.min(Math.max(N / SCALE_N, 0), 1);
  return color.setHSL((220 - 190 * u) / 360, 1, 0.5);
}
{
  const ctx = $('legend').getContext('2d');
  const c = new THREE.Color();
  for (let x = 0; x < 200; ++x) {
    const N = x < 170 ? (x / 169) * SCALE_N : stallN + 1;
    ctx.fillStyle = '#' + tensionColor(N, c).getHexString();
    ctx.fillRect(x, 0, 1, 14);
  }
}

// Above the ground by this much: hills are drawn as triangles, the height here is bilinear.
const LIFT_M = terrain.kind === 'hills' ? 0.05 : 0.015;
for (const t of targets) {
  const z = groundHeight(t[0], t[1]);
  // The reach circle lies on the ground, hills included.
  const ringGeometry = new THREE.RingGeometry(data.reach_radius_m - 0.06, data.reach_radius_m, 64);
  const p = ringGeometry.attributes.position;
  for (let k = 0; k < p.count; ++k) {
    p.setXYZ(k, p.getX(k) + t[0], p.getY(k) + t[1], groundHeight(p.getX(k) + t[0], p.getY(k) + t[1]) + LIFT_M);
  }
  const ring = new THREE.Mesh(ringGeometry, new THREE.MeshBasicMaterial({ color: 0xd020d0, side: THREE.DoubleSide }));
  scene.add(ring);
  const pole = new THREE.Mesh(new THREE.CylinderGeometry(0.03, 0.03, 1.2, 8), new THREE.MeshBasicMaterial({ color: 0xd020d0 }));
  pole.rotation.x = Math.PI / 2;
  pole.position.set(t[0], t[1], z + 0.6);
  scene.add(pole);
}

// The path of the centre of mass so far, drawn on the ground.
const pathPositions = new Float32Array(rows * 3);
for (let r = 0; r < rows; ++r) {
  const x = com[r * 3], y = com[r * 3 + 1];
  pathPositions.set([x, y, groundHeight(x, y) + LIFT_M], r * 3);
}
const pathGeometry = new THREE.BufferGeometry();
pathGeometry.setAttribute('position', new THREE.BufferAttribute(pathPositions, 3));
const path = new THREE.Line(pathGeometry, new THREE.LineBasicMaterial({ color: 0xff4fa0 }));
scene.add(path);

// ---- camera -----------------------------------------------------------------------------------
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 1000);
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
let cameraMode = 'follow';
const followOffset = new THREE.Vector3(-3.2, -4.2, 2.6);
const lastFollow = new THREE.Vector3();

function setCamera(mode) {
  cameraMode = mode;
  for (const b of document.querySelectorAll('[data-camera]')) b.classList.toggle('on', b.dataset.camera === mode);
  const c = comAt(current_s);
  if (mode === 'follow') {
    controls.enabled = true;
    camera.position.copy(c).add(followOffset);
    controls.target.copy(c);
    lastFollow.copy(c);
  } else if (mode === 'top') {
    // Straight down on the whole run, +x to the right and +y up the screen.
    controls.enabled = false;
    const cx = (bbox.x0 + bbox.x1) / 2, cy = (bbox.y0 + bbox.y1) / 2;
    const span = Math.max(bbox.x1 - bbox.x0, (bbox.y1 - bbox.y0) * camera.aspect, 3) + 2;
    const h = span / 2 / Math.tan((camera.fov * Math.PI) / 360) / camera.aspect;
    camera.position.set(cx, cy, h);
    camera.up.set(0, 1, 0);
    camera.lookAt(cx, cy, 0);
  } else {
    controls.enabled = true;
  }
  if (mode !== 'top') { camera.up.set(0, 0, 1); controls.update(); }
  render();
}

// ---- state at a time --------------------------------------------------------------------------
function rowAt(t) {
  let lo = 0, hi = rows - 1;
  if (t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (times[mid] <= t) lo = mid; else hi = mid; }
  return lo;
}
function nodeAt(r, f, n, out) {
  const a = (r * NODES + n) * 3, b = (Math.min(r + 1, rows - 1) * NODES + n) * 3;
  return out.set(nodes[a] + f * (nodes[b] - nodes[a]), nodes[a + 1] + f * (nodes[b + 1] - nodes[a + 1]),
                 nodes[a + 2] + f * (nodes[b + 2] - nodes[a + 2]));
}
function fraction(r, t) { return r + 1 < rows ? Math.min(Math.max((t - times[r]) / (times[r + 1] - times[r]), 0), 1) : 0; }
function comAt(t) {
  const r = rowAt(t), f = fraction(r, t), b = Math.min(r + 1, rows - 1);
  return new THREE.Vector3(com[r * 3] + f * (com[b * 3] - com[r * 3]), com[r * 3 + 1] + f * (com[b * 3 + 1] - com[r * 3 + 1]),
                           com[r * 3 + 2] + f * (com[b * 3 + 2] - com[r * 3 + 2]));
}

const positions = Array.from({ length: NODES }, () => new THREE.Vector3());
const scratch = new THREE.Color();
let current_s = 0;

function faultText(word) {
  if (word === 0) return 'none';
  return data.fault_bits.filter((b) => word & b.mask).map((b) => b.name).join('; ');
}
const hex = (v) => '0x' + (v & 255).toString(16).padStart(2, '0');
const boardRows = [];
{
  const tbody = document.querySelector('#boards tbody');
  for (let b = 0; b < RODS; ++b) {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td>${b}</td><td></td><td></td><td class="fault"></td><td></td>`;
    tbody.appendChild(tr);
    boardRows.push(tr.children);
  }
}

// Only changed text is written: each write re-lays out the panel, which software GL pays for.
function setText(el, text) {
  const t = String(text);
  if (el.textContent !== t) el.textContent = t;
}
function updateOverlay(r) {
  setText($('s-time'), `${current_s.toFixed(2)} s of ${duration.toFixed(1)} s`);
  setText($('clock'), `${current_s.toFixed(2)} / ${duration.toFixed(1)} s`);
  const truth = faceDown[r];
  const named = new Set();
  const states = new Set();
  const faults = new Set();
  for (let b = 0; b < RODS; ++b) {
    const cells = boardRows[b];
    if (!boards) { for (let k = 1; k < 5; ++k) setText(cells[k], '-'); continue; }
    const o = (r * RODS + b) * BOARD_FIELDS;
    const alive = boards[o], face = boards[o + 1], state = boards[o + 2], fault = boards[o + 3] & 255;
    const recovery = boards[o + 4], gaveUp = boards[o + 5];
    if (cells[0].className !== (alive ? '' : 'dead')) cells[0].className = alive ? '' : 'dead';
    if (!alive) { setText(cells[1], 'silent'); for (let k = 2; k < 5; ++k) setText(cells[k], ''); continue; }
    setText(cells[1], face < 0 ? 'unknown' : face);
    setText(cells[2], state < 0 ? '-' : state);
    setText(cells[3], hex(fault));
    if (cells[3].title !== faultText(fault)) cells[3].title = faultText(fault);
    setText(cells[4], recovery ? data.recovery_names[recovery] + (gaveUp ? ' (gave up)' : '') : '');
    named.add(face < 0 ? 'unknown' : face);
    states.add(state < 0 ? '-' : state);
    if (fault) faults.add(fault);
  }
  setText($('s-face'), `${truth} on the ground` + (boards ? `, boards say ${[...named].join(', ') || '-'}` : ''));
  setText($('s-state'), boards ? [...states].join(', ') || '-' : 'no board columns in this run');
  setText($('faults'), [...faults].map((f) => `${hex(f)}: ${faultText(f)}`).join(' | '));
  const ti = targetIndex[r];
  if (targets.length === 0) setText($('s-target'), 'no targets recorded');
  else if (ti >= targets.length) setText($('s-target'), `all ${targets.length} reached`);
  else {
    const d = Math.hypot(com[r * 3] - targets[ti][0], com[r * 3 + 1] - targets[ti][1]);
    setText($('s-target'), `${d.toFixed(2)} m to target ${ti + 1} of ${targets.length}`);
  }
  const down = [];
  for (let n = 0; n < NODES; ++n) if (contacts[r] & (1 << n)) down.push(n);
  setText($('s-contacts'), down.length ? 'endcaps ' + down.join(' ') : 'none');
}

function render() { renderer.render(scene, camera); }

function showAt(t) {
  current_s = Math.min(Math.max(t, 0), duration);
  const r = rowAt(current_s), f = fraction(r, current_s);
  for (let n = 0; n < NODES; ++n) nodeAt(r, f, n, positions[n]);
  for (let k = 0; k < RODS; ++k) placeCylinder(rods[k], positions[2 * k], positions[2 * k + 1]);
  const word = contacts[r];
  for (let n = 0; n < NODES; ++n) {
    caps[n].position.copy(positions[n]);
    caps[n].material = word & (1 << n) ? capOn : capOff;
  }
  for (const [c, t_break] of data.broken_cables) cableMeshes[c].visible = current_s < t_break;
  for (let c = 0; c < CABLES; ++c) {
    placeCylinder(cableMeshes[c], positions[cables[c][0]], positions[cables[c][1]]);
    tensionColor(tension[r * CABLES + c] / 10, cableMeshes[c].material.color);
  }
  pathGeometry.setDrawRange(0, r + 1);
  if (cameraMode === 'follow') {
    const c = comAt(current_s);
    camera.position.add(new THREE.Vector3().subVectors(c, lastFollow));
    controls.target.copy(c);
    lastFollow.copy(c);
    controls.update();
  }
  $('scrub').value = current_s;
  updateOverlay(r);
  render();
}

// ---- timeline ---------------------------------------------------------------------------------
const KIND_COLOR = { flop: '#e8e8e8', recovery: '#ffa040', unknown: '#8a8a8a', board: '#ff6b6b', fault: '#ff3030' };
function drawMarks() {
  const c = $('marks');
  const w = c.clientWidth, h = c.clientHeight;
  c.width = w; c.height = h;
  const ctx = c.getContext('2d');
  ctx.clearRect(0, 0, w, h);
  const x = (t) => (duration > 0 ? (t / duration) * (w - 1) : 0);
  const lanes = { unknown: 0, recovery: 1, board: 2 };
  for (const m of data.markers) {
    ctx.fillStyle = KIND_COLOR[m.kind] || '#fff';
    if (m.end_s > m.start_s) ctx.fillRect(x(m.start_s), 2 + lanes[m.kind] * 4, Math.max(x(m.end_s) - x(m.start_s), 1), 3);
    else ctx.fillRect(x(m.start_s), m.kind === 'fault' ? 0 : 12, m.kind === 'fault' ? 3 : 1, m.kind === 'fault' ? h : 6);
  }
}
{
  const list = $('marker-list');
  for (const m of data.markers) {
    const li = document.createElement('li');
    li.className = 'k-' + m.kind;
    li.textContent = m.end_s > m.start_s ? `${m.start_s.toFixed(2)}–${m.end_s.toFixed(2)} s ${m.label}`
                                          : `${m.start_s.toFixed(2)} s ${m.label}`;
    li.addEventListener('click', () => showAt(m.start_s));
    list.appendChild(li);
  }
  if (data.markers.length === 0) list.innerHTML = '<li>none</li>';
}

let playing = false, speed = 1, lastFrame_ms = 0;
let frames = 0, fpsWindowStart_ms = performance.now(), fps = 0, playedFrames = 0, playedWork_ms = 0;
// While playing below 45 frames/s (software GL is bound by the pixels it fills), the scene is
// drawn at a lower resolution, down to half; paused, it is drawn sharp again.
const SMOOTH_FPS = 45, MIN_RENDER_SCALE = 0.5;
const baseRatio = window.devicePixelRatio || 1;
let renderScale = 1;
function setRenderScale(scale) {
  if (scale === renderScale) return;
  renderScale = scale;
  renderer.setPixelRatio(baseRatio * scale);
  renderer.setSize($('view').clientWidth, $('view').clientHeight, false);
}
function setPlaying(on) {
  playing = on;
  if (!on && renderScale !== 1) { setRenderScale(1); render(); }
  if (on && current_s >= duration) showAt(0);
  $('play').textContent = on ? 'pause' : 'play';
  lastFrame_ms = performance.now();
}
function frame(now_ms) {
  if (playing) {
    const begin_ms = performance.now();
    showAt(current_s + ((now_ms - lastFrame_ms) / 1000) * speed);
    playedWork_ms += performance.now() - begin_ms;
    ++playedFrames;
    if (current_s >= duration) setPlaying(false);
  }
  lastFrame_ms = now_ms;
  ++frames;
  if (now_ms - fpsWindowStart_ms >= 1000) {
    fps = (frames * 1000) / (now_ms - fpsWindowStart_ms);
    frames = 0;
    fpsWindowStart_ms = now_ms;
    if (playing && fps < SMOOTH_FPS && renderScale > MIN_RENDER_SCALE) {
      setRenderScale(Math.max(MIN_RENDER_SCALE, renderScale * 0.75));
    }
    $('fps').textContent = playing
      ? `${fps.toFixed(0)} frames/s` + (renderScale < 1 ? `, drawn at ${Math.round(renderScale * 100)} % resolution` : '')
      : '';
  }
  requestAnimationFrame(frame);
}

function resize() {
  const view = $('view');
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setPixelRatio(baseRatio * renderScale);
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  drawMarks();
  if (cameraMode === 'top') setCamera('top'); else render();
}

// Over the marks: the nearest one's label as a tooltip; a click seeks to it.
function markerNear(event) {
  const c = $('marks');
  const x = event.offsetX, w = c.clientWidth;
  let best = null, best_px = 6;
  for (const m of data.markers) {
    const x0 = (m.start_s / duration) * w, x1 = (m.end_s / duration) * w;
    const d = x < x0 ? x0 - x : x > x1 ? x - x1 : 0;
    if (d < best_px) { best = m; best_px = d; }
  }
  return best;
}
$('marks').addEventListener('mousemove', (e) => { const m = markerNear(e); $('marks').title = m ? m.label : ''; });
$('marks').addEventListener('click', (e) => { const m = markerNear(e); if (m) showAt(m.start_s); });
$('scrub').max = duration;
$('scrub').addEventListener('input', (e) => showAt(Number(e.target.value)));
$('play').addEventListener('click', () => setPlaying(!playing));
$('speed').addEventListener('change', (e) => { speed = Number(e.target.value); });
for (const b of document.querySelectorAll('[data-camera]')) b.addEventListener('click', () => setCamera(b.dataset.camera));
controls.addEventListener('change', () => { if (cameraMode === 'follow') lastFollow.copy(controls.target); render(); });
window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); } });
window.addEventListener('resize', resize);
document.title = `SUPERball replay: ${data.title}`;
$('title').textContent = data.title;
$('outcome').textContent = data.outcome;

showAt(0);
setCamera('follow');
resize();
requestAnimationFrame(frame);

// ---- the hook the browser test and the benchmarks use -------------------------------------------
function canvasRect() { const r = canvas.getBoundingClientRect(); return { x: r.left, y: r.top, width: r.width, height: r.height }; }
window.replay = {
  duration,
  rows,
  load_ms: performance.now() - started_ms,
  since_navigation_ms: performance.now(),
  seek(t) { setPlaying(false); showAt(t); return { t: current_s, com: comAt(current_s).toArray(), row: rowAt(current_s) }; },
  setCamera(mode) { setCamera(mode); },
  play(rate = 1) { speed = rate; setPlaying(true); },
  pause() { setPlaying(false); },
  canvasRect,
  // Frames drawn per second over ms of playback at 1x, and the page's own milliseconds per frame
  // (scene update, overlay, render calls; the rasterising happens in the GPU process).
  // The first second (and the resolution it settles at) is left out; full: from the first frame.
  measureFps(ms, { full = false } = {}) {
    return new Promise((resolve) => {
      this.play(1);
      const settle_ms = full ? 0 : Math.min(3000, ms / 2);
      setTimeout(() => {
        const n0 = playedFrames, w0 = playedWork_ms, t0 = performance.now();
        setTimeout(() => {
          const n = playedFrames - n0, s = (performance.now() - t0) / 1000;
          const scale = renderScale;
          this.pause();
          resolve({ fps: n / s, script_ms_per_frame: n ? (playedWork_ms - w0) / n : 0, render_scale: scale });
        }, ms - settle_ms);
      }, settle_ms);
    });
  },
};
console.log(`replay ready: ${rows} rows, ${duration.toFixed(1)} s, ${data.markers.length} markers, ` +
            `set up in ${window.replay.load_ms.toFixed(0)} ms`);
