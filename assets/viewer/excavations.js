// The viewer's excavations: caverns and tunnels drawn in their own colour
// group, listed with their own toggles, described on pick (name, kind, size
// or section, chainage range), and kept visible through the faults by an
// "x-ray faults" toggle that makes every fault translucent. Kept apart from
// viewer.js, which hands over the excavations' meshes and the faults'
// materials; the facts shown come from the page's excavation cards
// (<script id="excavations">, written by src/emit/html.rs).

/** Faults' opacity with x-ray on: enough to see their shapes, and what
 * lies behind them. */
const XRAY_OPACITY = 0.22;

/**
 * Sets up the excavations' part of the side panel.
 *   meshes: the excavations' meshes (userData.name is the excavation's);
 *   faultMaterials(): every material a fault part may be drawn with;
 *   render(): asks for a frame.
 * Returns { describe(mesh) -> html or null, prefer(hits) -> hit, set(name,
 * visible), xray(on), names }.
 */
export function excavations({ meshes, faultMaterials, render }) {
  const $ = (id) => document.getElementById(id);
  const cards = new Map(JSON.parse($("excavations").textContent).map((c) => [c.name, c]));
  const list = $("excavation-list");
  const byName = new Map();
  for (const m of meshes) {
    // Drawn over the faults' translucent faces, and never clipped by their
    // depth: opaque meshes draw first in three.js, so x-ray faults blend
    // over them.
    m.renderOrder = 2;
    m.userData.excavation = cards.get(m.userData.name) || { name: m.userData.name };
    byName.set(m.userData.name, m);
  }
  $("excavations-panel").hidden = meshes.length === 0;

  function set(name, visible) {
    const m = byName.get(name);
    if (!m) return;
    m.visible = visible;
    const box = list.querySelector(`input[data-excavation="${CSS.escape(name)}"]`);
    if (box) box.checked = visible;
    render();
  }

  for (const [name, m] of byName) {
    const row = document.createElement("label");
    row.className = "fault";
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = true;
    box.dataset.excavation = name;
    box.addEventListener("change", () => set(name, box.checked));
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = "#" + m.userData.shaded.color.getHexString();
    const card = m.userData.excavation;
    row.title = card.label || name;
    row.append(box, swatch, document.createTextNode(`${name} (${card.kind || "excavation"})`));
    list.append(row);
  }
  $("excavations-all").addEventListener("click", () => byName.forEach((_, n) => set(n, true)));
  $("excavations-none").addEventListener("click", () => byName.forEach((_, n) => set(n, false)));

  const state = { xray: false };
  function xray(on) {
    state.xray = on;
    $("xray").checked = on;
    for (const mat of faultMaterials()) {
      mat.transparent = on;
      mat.opacity = on ? XRAY_OPACITY : 1;
      // A translucent fault hides nothing behind it, not even other faults.
      mat.depthWrite = !on;
      mat.needsUpdate = true;
    }
    render();
  }
  $("xray").addEventListener("change", () => xray($("xray").checked));

  const num = (x) => (Number.isFinite(x) ? +x.toFixed(3) : x);
  const chainage = (c) => {
    const whole = Math.floor(c / 1000);
    const rest = (c - 1000 * whole).toFixed(1).padStart(5, "0");
    return `${whole}+${rest}`;
  };
  const escape = (s) =>
    String(s).replace(/[&<>"]/g, (ch) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[ch]);

  /** The pick panel's text for an excavation's mesh, or null for a fault's. */
  function describe(mesh, units) {
    const c = mesh.userData.excavation;
    if (!c) return null;
    const rows = [];
    if (c.label) rows.push(escape(c.label));
    if (c.kind === "cavern") {
      rows.push(`size ${c.size.map(num).join(" x ")} ${units} (length x width x height), azimuth ${num(c.azimuth)}°`);
    } else if (c.section) {
      rows.push(`section ${escape(c.section)}, axis of ${c.points} points`);
    }
    if (c.length !== undefined) {
      rows.push(`chainage ${chainage(0)} to ${chainage(c.length)} (length ${num(c.length)} ${units})`);
    }
    return (
      `<b class="pname">${escape(c.name)}</b><br>${escape(c.kind || "excavation")}` +
      `<ul>${rows.map((r) => `<li>${r}</li>`).join("")}</ul>`
    );
  }

  /** With x-ray on, a click picks the excavation behind a fault's face. */
  function prefer(hits) {
    if (state.xray) {
      const e = hits.find((h) => h.object.userData.excavation);
      if (e) return e;
    }
    return hits[0];
  }

  return { describe, prefer, set, xray, names: [...byName.keys()] };
}
