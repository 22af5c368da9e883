// The viewer page in a real headless Chromium (Debian's `chromium`, driven by
// playwright-core, pinned in package.json; no browser download):
//
//   node scripts/test-viewer.mjs PAGE.html [--screenshot OUT.png] [--faults N] [--timing-only]
//
// Fails unless: the page makes no network request and logs no console error;
// with flat colours, each fault's colour is on the canvas when it is shown
// alone (and at least N faults' colours, default all, with every fault
// shown); hiding a fault removes its colour; clicking a pixel of a fault's
// colour reports a part of that fault. CHROMIUM overrides /usr/bin/chromium.
//
// It also times what a user waits for and fails past generous bounds (a
// software renderer on a shared machine): the page loaded and drawn
// (< 60 s), a frame while orbiting (median of 10, < 2 s), hiding a fault
// (< 1 s) and a pick (< 1 s); `--timing-only` skips the colour checks (for
// 1,000 faults, whose build CI does not wait for).
import { chromium } from "playwright-core";
import { pathToFileURL } from "node:url";
import { resolve } from "node:path";

const args = process.argv.slice(2);
const page_path = args[0];
const flag = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : undefined;
};
if (!page_path) {
  console.error("usage: test-viewer.mjs PAGE.html [--screenshot OUT.png] [--faults N]");
  process.exit(2);
}
const url = pathToFileURL(resolve(page_path)).href;
let failed = 0;
const check = (ok, what) => {
  if (!ok) {
    failed += 1;
    console.log(`FAILED: ${what}`);
  }
};

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--headless", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"],
});
const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
const requests = [];
const errors = [];
page.on("request", (r) => {
  // The page itself and its data: URLs are not network requests.
  if (r.url() !== url && !r.url().startsWith("data:")) requests.push(r.url());
});
page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
page.on("pageerror", (e) => errors.push(String(e)));
await page.goto(url);
await page.waitForFunction(() => window.faultline && window.faultline.ready, null, { timeout: 120000 });

const faults = await page.evaluate(() => window.faultline.faults);

// Timings, with the page as loaded (shaded, perspective).
const timing = await page.evaluate(() => {
  const f = window.faultline;
  const frames = f.orbit(10, 3).sort((a, b) => a - b);
  let t = performance.now();
  f.setFault(f.faults[0].name, false);
  const toggle = performance.now() - t;
  f.setFault(f.faults[0].name, true);
  const canvas = document.getElementById("view");
  t = performance.now();
  f.pick(canvas.clientWidth / 2, canvas.clientHeight / 2);
  const pick = performance.now() - t;
  return { load: f.loaded, frame: frames[5], toggle, pick, triangles: f.drawn };
});
const ms = (x) => `${Math.round(x)} ms`;
console.log(
  `load ${ms(timing.load)}, orbit frame ${ms(timing.frame)} (median of 10, ${timing.triangles} triangles), ` +
    `hide a fault ${ms(timing.toggle)}, pick ${ms(timing.pick)}`,
);
check(timing.load < 60000, `loaded in ${ms(timing.load)} (want < 60 s)`);
check(timing.frame < 2000, `an orbit frame in ${ms(timing.frame)} (want < 2 s)`);
check(timing.toggle < 1000, `a fault hidden in ${ms(timing.toggle)} (want < 1 s)`);
check(timing.pick < 1000, `a pick in ${ms(timing.pick)} (want < 1 s)`);
if (args.includes("--timing-only")) {
  if (flag("--screenshot")) await page.screenshot({ path: flag("--screenshot") });
  check(errors.length === 0, `no console error (${errors.join(" | ")})`);
  await browser.close();
  console.log(`${page_path}: ${faults.length} faults; ${failed ? failed + " checks failed" : "all checks passed"}`);
  process.exit(failed ? 1 : 0);
}
await page.evaluate(() => {
  window.faultline.flat(true);
  window.faultline.look("plan");
});

/** Pixels of each fault's colour on the canvas now (within 3 per channel). */
const counts = () =>
  page.evaluate(() => {
    const gl = document.getElementById("view");
    const c = document.createElement("canvas");
    c.width = gl.width;
    c.height = gl.height;
    const ctx = c.getContext("2d");
    ctx.drawImage(gl, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    const scale = gl.clientWidth / gl.width;
    return window.faultline.faults.map((f) => {
      const want = [1, 3, 5].map((k) => parseInt(f.color.slice(k, k + 2), 16));
      const match = (i) =>
        i >= 0 && i < px.length && [0, 1, 2].every((k) => Math.abs(px[i + k] - want[k]) <= 3);
      const w = 4 * c.width;
      let n = 0;
      let at = null;
      for (let i = 0; i < px.length; i += 4) {
        if (!match(i)) continue;
        n += 1;
        // A pixel well inside the fault's colour: 4 px around it match too.
        const inside = [-16, 16, -4 * w, 4 * w].every((d) => match(i + d));
        if (!at && inside) at = [((i / 4) % c.width + 0.5) * scale, (Math.floor(i / 4 / c.width) + 0.5) * scale];
      }
      return { name: f.name, n, at };
    });
  });

// Colours shared by two faults (or within the match tolerance, twice 3 per
// channel) cannot tell them apart: those are skipped.
const rgb = (c) => [1, 3, 5].map((k) => parseInt(c.slice(k, k + 2), 16));
const near = (a, b) => rgb(a).every((x, k) => Math.abs(x - rgb(b)[k]) <= 6);
const shared = new Set(faults.filter((f, i) => faults.some((g, j) => i !== j && near(f.color, g.color))).map((f) => f.color));
const all = await counts();
const seen = all.filter((c) => c.n > 0).length;
const want = Number(flag("--faults") ?? faults.length);
check(seen >= want, `${seen} of ${faults.length} fault colours on the canvas with every fault shown (want ${want})`);

// Each fault alone: its colour is drawn.
const unique = faults.filter((f) => !shared.has(f.color));
for (const f of unique.slice(0, 12)) {
  await page.evaluate((name) => {
    for (const g of window.faultline.faults) window.faultline.setFault(g.name, g.name === name);
  }, f.name);
  const mine = (await counts()).find((c) => c.name === f.name);
  check(mine.n > 0, `fault ${f.name} drawn alone`);
}
await page.evaluate(() => window.faultline.faults.forEach((g) => window.faultline.setFault(g.name, true)));

// Toggling a visible fault removes its colour; picking one of its pixels
// names a part of it.
const visible = (await counts()).filter((c) => c.n > 0 && c.at && !shared.has(faults.find((f) => f.name === c.name).color));
if (unique.length > 0) {
  check(visible.length > 0, "some fault with a colour of its own is visible");
} else {
  // More faults than palette colours: every colour is shared, so a colour
  // names a group of faults. Picking a pixel of it names one of the group,
  // and hiding the whole group removes the colour.
  const c = (await counts()).find((c) => c.n > 0 && c.at);
  check(c !== undefined, "some fault colour is visible");
  if (c) {
    const colour = faults.find((f) => f.name === c.name).color;
    const group = faults.filter((f) => near(f.color, colour)).map((f) => f.name);
    const box = await page.locator("#view").boundingBox();
    await page.mouse.click(box.x + c.at[0], box.y + c.at[1]);
    const picked = await page.evaluate(() => document.querySelector("#pick .pfault")?.textContent);
    check(group.includes(picked), `clicking a pixel of ${colour} picks a fault of that colour (got ${picked})`);
    await page.evaluate((names) => names.forEach((n) => window.faultline.setFault(n, false)), group);
    const left = (await counts()).filter((x) => group.includes(x.name)).reduce((a, x) => a + x.n, 0);
    check(left === 0, `hiding the ${group.length} faults of ${colour} removes it (${left} pixels left)`);
    await page.evaluate((names) => names.forEach((n) => window.faultline.setFault(n, true)), group);
  }
}
for (const v of visible.slice(0, 6)) {
  const box = await page.locator("#view").boundingBox();
  await page.mouse.click(box.x + v.at[0], box.y + v.at[1]);
  const picked = await page.evaluate(() => document.querySelector("#pick .pfault")?.textContent);
  check(picked === v.name, `clicking a pixel of ${v.name}'s colour picks ${v.name} (got ${picked})`);
  await page.evaluate((name) => window.faultline.setFault(name, false), v.name);
  const after = (await counts()).find((c) => c.name === v.name);
  check(after.n === 0, `hiding ${v.name} removes its colour (${after.n} pixels left)`);
  await page.evaluate((name) => window.faultline.setFault(name, true), v.name);
}

const shot = flag("--screenshot");
if (shot) {
  await page.evaluate(() => {
    window.faultline.flat(false);
    window.faultline.look("perspective");
  });
  await page.screenshot({ path: shot });
}
check(requests.length === 0, `no network request (${requests.join(", ")})`);
check(errors.length === 0, `no console error (${errors.join(" | ")})`);
await browser.close();
console.log(`${page_path}: ${faults.length} faults, ${seen} colours seen; ${failed ? failed + " checks failed" : "all checks passed"}`);
process.exit(failed ? 1 : 0);
