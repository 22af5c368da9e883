// faultline's viewer: reads the glb inlined in the page (base64 in
// <script id="model">), draws each part in its fault's colour with three.js,
// and offers a fault list, picking, a section plane, vertical exaggeration
// and plan / section / perspective views. Everything it needs is in the page:
// it makes no network request.
import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls";
import { excavations } from "faultline/excavations";

const $ = (id) => document.getElementById(id);

/** The glb's JSON and binary chunks. */
function readGlb(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x46546c67) throw new Error("not a glb");
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binStart = 20 + jsonLength + 8;
  return { json, bin: bytes.subarray(binStart) };
}

/**
 * An accessor's data as a typed array over the glb's bytes, not a copy
 * (tightly packed on 4-byte boundaries, as faultline writes).
 */
function accessor(doc, bin, index) {
  const a = doc.accessors[index];
  const v = doc.bufferViews[a.bufferView];
  const width = { SCALAR: 1, VEC3: 3 }[a.type];
  const offset = bin.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0);
  const Type = a.componentType === 5126 ? Float32Array : Uint32Array;
  return new Type(bin.buffer, offset, a.count * width);
}

/**
 * The glb from the page's `<script class="model">` elements, each a slice
 * of its base64 (a multiple of 3 bytes, only the last padded): the
 * browser's own decoder where it has one, else atob.
 */
function decode(texts) {
  const size = (t) => (t.length / 4) * 3 - (t.endsWith("==") ? 2 : t.endsWith("=") ? 1 : 0);
  const out = new Uint8Array(texts.reduce((n, t) => n + size(t), 0));
  let at = 0;
  for (const text of texts) {
    if (Uint8Array.fromBase64) {
      out.set(Uint8Array.fromBase64(text), at);
    } else {
      const chunk = atob(text);
      for (let k = 0; k < chunk.length; k++) out[at + k] = chunk.charCodeAt(k);
    }
    at += size(text);
  }
  return out;
}

// When each stage of loading ended (ms from navigation), for the test.
const stages = { script: performance.now() };
const bytes = decode([...document.querySelectorAll("script.model")].map((s) => s.textContent.trim()));
const { json: doc, bin } = readGlb(bytes);
stages.decoded = performance.now();
const info = doc.scenes[0].extras;

const renderer = new THREE.WebGLRenderer({ canvas: $("view"), antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.localClippingEnabled = true;
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(0.4, -0.6, 1);
scene.add(sun);

// Model coordinates less the origin, z up (the glb's root turns z up into
// y up; here z stays up). `exaggerated` scales z.
const model = new THREE.Group();
const exaggerated = new THREE.Group();
exaggerated.add(model);
scene.add(exaggerated);

const clip = new THREE.Plane(new THREE.Vector3(0, -1, 0), 0);
const clipping = [];
const faults = new Map(); // fault name -> { color, meshes, visible }
const parts = [];
const excavationMeshes = []; // drawn and clipped like parts, listed apart
const flat = { on: false };

// The default scene's root holds the parts, the excavations and the
// relations' lines; the fault blocks are a scene of their own.
const top = doc.nodes[doc.scenes[0].nodes[0]];
const lineNodes = [];
for (const node of (top.children || []).map((i) => doc.nodes[i])) {
  if (node.mesh === undefined) continue;
  const mesh = doc.meshes[node.mesh];
  const extras = node.extras || {};
  if (extras.relation) {
    lineNodes.push(mesh.primitives[0]);
    continue;
  }
  const prim = mesh.primitives[0];
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(accessor(doc, bin, prim.attributes.POSITION), 3));
  g.setAttribute("normal", new THREE.BufferAttribute(accessor(doc, bin, prim.attributes.NORMAL), 3));
  g.setIndex(new THREE.BufferAttribute(accessor(doc, bin, prim.indices), 1));
  const m = doc.materials[prim.material];
  const [r, gr, b] = m.pbrMetallicRoughness.baseColorFactor;
  const color = new THREE.Color().setRGB(r, gr, b, THREE.LinearSRGBColorSpace);
  const side = m.doubleSided ? THREE.DoubleSide : THREE.FrontSide;
  const shaded = new THREE.MeshLambertMaterial({ color, side, clippingPlanes: clipping });
  const plain = new THREE.MeshBasicMaterial({ color, side, clippingPlanes: clipping });
  const part = new THREE.Mesh(g, shaded);
  const key = extras.fault;
  g.computeBoundingBox();
  part.userData = { name: node.name, fault: key, thickness: extras.thickness, shaded, plain, full: g };
  model.add(part);
  parts.push(part);
  if (extras.kind === "excavation") {
    excavationMeshes.push(part);
    continue;
  }
  if (!faults.has(key)) faults.set(key, { color, meshes: [], visible: true });
  faults.get(key).meshes.push(part);
}

// Every intersection line in one geometry: one draw call, however many.
if (lineNodes.length > 0) {
  const arrays = lineNodes.map((p) => [accessor(doc, bin, p.attributes.POSITION), accessor(doc, bin, p.indices)]);
  const positions = new Float32Array(arrays.reduce((n, [p]) => n + p.length, 0));
  const indices = new Uint32Array(arrays.reduce((n, [, i]) => n + i.length, 0));
  let vertices = 0;
  let at = 0;
  for (const [p, i] of arrays) {
    positions.set(p, 3 * vertices);
    for (let k = 0; k < i.length; k++) indices[at + k] = i[k] + vertices;
    vertices += p.length / 3;
    at += i.length;
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  const lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x000000, clippingPlanes: clipping }));
  lines.renderOrder = 1;
  model.add(lines);
}

stages.meshes = performance.now();

// The extent, for the camera and the section slider.
const box = new THREE.Box3();
const lo = info.bounds.min.map((c, k) => c - info.origin[k]);
const hi = info.bounds.max.map((c, k) => c - info.origin[k]);
box.set(new THREE.Vector3(...lo), new THREE.Vector3(...hi));
const size = box.getSize(new THREE.Vector3());
const radius = size.length() / 2 || 1;

const camera = new THREE.PerspectiveCamera(40, 1, radius / 100, radius * 20);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
controls.addEventListener("change", render);

// ---- a coarse copy of each part, drawn while the camera moves ---------------
// 1,000 generated faults are ~5 million triangles: a software renderer takes
// seconds a frame. While the mouse orbits, pans or zooms, each part is drawn
// from a copy whose vertices are clustered on a grid of 12 cells across its
// box (a triangle whose corners share a cell is dropped); when it stops, the
// full parts are drawn again. Picking always uses the full parts.
const CELLS = 12;

function coarse(g) {
  const pos = g.attributes.position.array;
  const nrm = g.attributes.normal.array;
  const index = g.index.array;
  const box = g.boundingBox;
  const cell = box.getSize(new THREE.Vector3()).length() / CELLS || 1;
  const ids = new Map();
  const remap = new Uint32Array(pos.length / 3);
  const positions = [];
  const normals = [];
  for (let v = 0; v < remap.length; v++) {
    const k = [0, 1, 2].map((c) => Math.floor((pos[3 * v + c] - box.min.getComponent(c)) / cell));
    const key = (k[0] * 64 + k[1]) * 64 + k[2];
    let id = ids.get(key);
    if (id === undefined) {
      id = ids.size;
      ids.set(key, id);
      for (let c = 0; c < 3; c++) {
        positions.push(pos[3 * v + c]);
        normals.push(nrm[3 * v + c]);
      }
    }
    remap[v] = id;
  }
  const kept = [];
  for (let t = 0; t < index.length; t += 3) {
    const [a, b, c] = [remap[index[t]], remap[index[t + 1]], remap[index[t + 2]]];
    if (a !== b && b !== c && a !== c) kept.push(a, b, c);
  }
  const out = new THREE.BufferGeometry();
  out.setAttribute("position", new THREE.BufferAttribute(new Float32Array(positions), 3));
  out.setAttribute("normal", new THREE.BufferAttribute(new Float32Array(normals), 3));
  out.setIndex(new THREE.BufferAttribute(new Uint32Array(kept), 1));
  return out;
}

/** Coarse copies for every part (made once, on the first move). */
function coarsen() {
  for (const p of parts) p.userData.coarse ??= coarse(p.userData.full);
}

function moving(on) {
  if (on) coarsen();
  for (const p of parts) p.geometry = on ? p.userData.coarse : p.userData.full;
  render();
}
controls.addEventListener("start", () => moving(true));
controls.addEventListener("end", () => moving(false));

function centre() {
  return box.getCenter(new THREE.Vector3()).multiply(exaggerated.scale);
}

/** Plan (from above, north up), section (from the south) or perspective. */
function look(kind) {
  const c = centre();
  const d = radius * 1.7;
  const at = {
    plan: [0, -1e-4, 1],
    section: [0, -1, 0],
    perspective: [0.8, -1.4, 0.9],
  }[kind];
  camera.position.set(c.x + at[0] * d, c.y + at[1] * d, c.z + at[2] * d);
  controls.target.copy(c);
  controls.update();
  render();
}

function resize() {
  const canvas = renderer.domElement;
  const w = canvas.clientWidth || 800;
  const h = canvas.clientHeight || 600;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}

let pending = false;
function render() {
  // One frame per change, however many events ask for it.
  if (pending) return;
  pending = true;
  requestAnimationFrame(() => {
    pending = false;
    renderer.render(scene, camera);
  });
}

/** Draws now (the test reads pixels right after). */
function renderNow() {
  renderer.render(scene, camera);
}

// ---- the fault list ---------------------------------------------------------
const list = $("faults");
for (const [name, f] of faults) {
  const row = document.createElement("label");
  row.className = "fault";
  const box = document.createElement("input");
  box.type = "checkbox";
  box.checked = true;
  box.dataset.fault = name;
  box.addEventListener("change", () => setFault(name, box.checked));
  const swatch = document.createElement("span");
  swatch.className = "swatch";
  swatch.style.background = "#" + f.color.getHexString();
  row.append(box, swatch, document.createTextNode(name));
  list.append(row);
}

function setFault(name, visible) {
  const f = faults.get(name);
  f.visible = visible;
  for (const m of f.meshes) m.visible = visible;
  render();
}

$("all").addEventListener("click", () => {
  for (const box of list.querySelectorAll("input")) {
    box.checked = true;
    setFault(box.dataset.fault, true);
  }
});
$("none").addEventListener("click", () => {
  for (const box of list.querySelectorAll("input")) {
    box.checked = false;
    setFault(box.dataset.fault, false);
  }
});

// The excavations' list, x-ray toggle and pick text (excavations.js).
const digs = excavations({
  meshes: excavationMeshes,
  faultMaterials: () => [...faults.values()].flatMap((f) => f.meshes.flatMap((m) => [m.userData.shaded, m.userData.plain])),
  render,
});

// ---- picking ----------------------------------------------------------------
const relations = info.relations || [];
const raycaster = new THREE.Raycaster();

/**
 * The part under canvas pixel (x, y), if any: the nearest triangle the ray
 * meets on the kept side of the section plane. Parts are tried in the order
 * the ray enters their bounding boxes, and the search stops at the first box
 * entered beyond the nearest hit, so a click tests a few parts' triangles,
 * not all of them.
 */
function pickAt(x, y) {
  const canvas = renderer.domElement;
  const ndc = new THREE.Vector2((x / canvas.clientWidth) * 2 - 1, -(y / canvas.clientHeight) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  // The ray in model coordinates: distances along it keep their order.
  model.updateWorldMatrix(true, false);
  const ray = raycaster.ray.clone().applyMatrix4(model.matrixWorld.clone().invert());
  const nearest = nearestPart(parts, ray);
  // With x-ray faults an excavation behind a fault is picked (excavations.js).
  const dig = nearestPart(excavationMeshes, ray);
  const hits = [nearest, dig].filter((h) => h.part).sort((a, b) => a.at - b.at);
  const hit = digs.prefer(hits.map((h) => ({ object: h.part, distance: h.at })));
  return hit ? hit.object : null;
}

/**
 * The visible part of `candidates` the ray meets first: parts are tested in
 * the order the ray enters their bounding boxes, and the search stops at the
 * first box beyond the nearest hit. Returns { part, at } (part null if none).
 */
function nearestPart(candidates, ray) {
  const entry = new THREE.Vector3();
  const boxes = [];
  for (const p of candidates) {
    const box = p.userData.full.boundingBox;
    if (!p.visible || !ray.intersectBox(box, entry)) continue;
    boxes.push({ part: p, at: box.containsPoint(ray.origin) ? 0 : entry.distanceTo(ray.origin) });
  }
  boxes.sort((a, b) => a.at - b.at);
  let best = null;
  let nearest = Infinity;
  for (const { part, at } of boxes) {
    if (at > nearest) break;
    const d = nearestTriangle(part.userData.full, ray);
    if (d < nearest) {
      nearest = d;
      best = part;
    }
  }
  return { part: best, at: nearest };
}

const triangle = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
const crossing = new THREE.Vector3();

/** The distance along `ray` to the nearest triangle of `g` it meets where the section plane keeps it. */
function nearestTriangle(g, ray) {
  const pos = g.attributes.position.array;
  const index = g.index.array;
  let nearest = Infinity;
  for (let t = 0; t < index.length; t += 3) {
    for (let k = 0; k < 3; k++) triangle[k].fromArray(pos, 3 * index[t + k]);
    if (!ray.intersectTriangle(triangle[0], triangle[1], triangle[2], false, crossing)) continue;
    const d = crossing.distanceTo(ray.origin);
    if (d < nearest && (clipping.length === 0 || clip.distanceToPoint(crossing) >= 0)) nearest = d;
  }
  return nearest;
}

function fmt(x) {
  return Number.isFinite(x) ? +x.toFixed(3) : x;
}

function showPick(part) {
  const out = $("pick");
  if (!part) {
    out.textContent = "nothing here";
    out.dataset.name = "";
    return;
  }
  const u = part.userData;
  out.dataset.name = u.name;
  const excavation = digs.describe(part, info.units);
  if (excavation) {
    out.innerHTML = excavation;
    return;
  }
  const mine = relations.filter((r) => r.younger === u.fault || r.older === u.fault);
  const rows = mine.map((r) => {
    const slip = r.slip ? ` slip (${r.slip.map(fmt).join(", ")})` : "";
    const mode = r.mode ? ` ${r.mode}` : "";
    return `<li>${r.relation}${mode}${slip}</li>`;
  });
  out.innerHTML =
    `<b class="pname"></b><br>fault <span class="pfault"></span>, thickness ${fmt(u.thickness)} ${info.units}` +
    `<ul>${rows.join("") || "<li>no relations</li>"}</ul>`;
  out.querySelector(".pname").textContent = u.name;
  out.querySelector(".pfault").textContent = u.fault;
}

let down = null;
renderer.domElement.addEventListener("pointerdown", (e) => (down = [e.offsetX, e.offsetY]));
renderer.domElement.addEventListener("pointerup", (e) => {
  // A click, not a drag of the camera.
  if (down && Math.hypot(e.offsetX - down[0], e.offsetY - down[1]) < 4) showPick(pickAt(e.offsetX, e.offsetY));
});

// ---- section plane, exaggeration, views, colours ---------------------------
function setSection() {
  const on = $("section-on").checked;
  const axis = $("section-axis").value;
  const t = $("section-at").value / 1000;
  const k = { x: 0, y: 1 }[axis];
  const normal = new THREE.Vector3();
  normal.setComponent(k, -1);
  const at = lo[k] + t * (hi[k] - lo[k]);
  clip.set(normal, at * exaggerated.scale.getComponent(k));
  clipping.length = 0;
  if (on) clipping.push(clip);
  for (const p of parts) {
    p.userData.shaded.clippingPlanes = clipping.slice();
    p.userData.plain.clippingPlanes = clipping.slice();
    p.material.needsUpdate = true;
  }
  model.traverse((o) => {
    if (o.isLineSegments) {
      o.material.clippingPlanes = clipping.slice();
      o.material.needsUpdate = true;
    }
  });
  $("section-value").textContent = `${fmt(at + info.origin[k])} ${info.units}`;
  render();
}
for (const id of ["section-on", "section-axis", "section-at"]) $(id).addEventListener("input", setSection);

$("exaggeration").addEventListener("input", () => {
  const v = +$("exaggeration").value;
  exaggerated.scale.set(1, 1, v);
  $("exaggeration-value").textContent = `× ${v}`;
  setSection();
  controls.target.copy(centre());
  controls.update();
  render();
});

for (const kind of ["plan", "section", "perspective"]) $(kind).addEventListener("click", () => look(kind));

$("flat").addEventListener("change", () => {
  flat.on = $("flat").checked;
  for (const p of parts) p.material = flat.on ? p.userData.plain : p.userData.shaded;
  render();
});
$("lines").addEventListener("change", () => {
  model.traverse((o) => {
    if (o.isLineSegments) o.visible = $("lines").checked;
  });
  render();
});

window.addEventListener("resize", resize);
$("title").textContent = info.name || "faultline";
resize();
look("perspective");
setSection();

// What the browser test drives: the same actions a user takes, named.
window.faultline = {
  faults: [...faults].map(([name, f]) => ({ name, color: "#" + f.color.getHexString(), parts: f.meshes.length })),
  setFault: (name, visible) => {
    const box = list.querySelector(`input[data-fault="${CSS.escape(name)}"]`);
    box.checked = visible;
    setFault(name, visible);
    renderNow();
  },
  flat: (on) => {
    $("flat").checked = on;
    $("flat").dispatchEvent(new Event("change"));
    renderNow();
  },
  look: (kind) => {
    look(kind);
    renderNow();
  },
  excavations: digs.names,
  setExcavation: (name, visible) => {
    digs.set(name, visible);
    renderNow();
  },
  xray: (on) => {
    digs.xray(on);
    renderNow();
  },
  /** Picks canvas pixel (x, y) as a click does; the pick panel's text. */
  pick: (x, y) => {
    showPick(pickAt(x, y));
    return $("pick").textContent;
  },
  /** Canvas pixel (CSS px) where a part of `name` is drawn, or null. */
  pixelOf: (name) => {
    const canvas = renderer.domElement;
    for (let y = 4; y < canvas.clientHeight; y += 6) {
      for (let x = 4; x < canvas.clientWidth; x += 6) {
        const p = pickAt(x, y);
        if (p && p.userData.name === name) return [x, y];
      }
    }
    return null;
  },
  /**
   * Orbits the camera `steps` times by `degrees` about the vertical through
   * the target, as a drag does (coarse parts while it moves), each frame
   * drawn to completion (a pixel read back); the milliseconds of each frame.
   */
  orbit: (steps, degrees) => {
    moving(true);
    const gl = renderer.getContext();
    const pixel = new Uint8Array(4);
    const z = new THREE.Vector3(0, 0, 1);
    const times = [];
    for (let i = 0; i < steps; i++) {
      const t = performance.now();
      const offset = camera.position.clone().sub(controls.target).applyAxisAngle(z, (degrees * Math.PI) / 180);
      camera.position.copy(controls.target).add(offset);
      controls.update();
      renderer.render(scene, camera);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      times.push(performance.now() - t);
    }
    window.faultline.drawn = renderer.info.render.triangles;
    moving(false);
    renderNow();
    return times;
  },
  /** Milliseconds from the page's navigation to the first frame. */
  loaded: 0,
  ready: false,
};
renderNow();
{
  const gl = renderer.getContext();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
}
window.faultline.loaded = performance.now();
window.faultline.stages = stages;
window.faultline.ready = true;
