// The explorer in a real browser: Debian's Chromium driven by playwright-core. Run by
// tests/browser/run.sh, which starts the server and sets EXPLORER_URL and ARTEFACTS (the folder
// for the screenshots, under target/).
//
// Each check compares what the page shows or drew with the library's own values, fetched by the
// test from the API with the same inputs (the API is tested against the library itself in
// tests/api.rs).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdirSync, mkdtempSync, rmSync } from "node:fs";
import { join } from "node:path";
import { chromium } from "playwright-core";

const URL = process.env.EXPLORER_URL;
const OUT = process.env.ARTEFACTS || "target/explorer-browser";
assert.ok(URL, "EXPLORER_URL must be set (tests/browser/run.sh does)");
mkdirSync(OUT, { recursive: true });

let context, page, profileDir;
const consoleErrors = [];

before(async () => {
  // A fresh profile each run (Playwright passes it as --user-data-dir).
  profileDir = mkdtempSync(join(OUT, "profile-"));
  context = await chromium.launchPersistentContext(profileDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
    viewport: { width: 1400, height: 1000 },
  });
  // The page must work offline: any request off the server fails the test.
  await context.route("**/*", (route) => {
    const u = new globalThis.URL(route.request().url());
    if (u.origin === new globalThis.URL(URL).origin) return route.continue();
    consoleErrors.push(`request off the server: ${u}`);
    return route.abort();
  });
  page = context.pages()[0] || await context.newPage();
  page.on("pageerror", (e) => consoleErrors.push(`page error: ${e.message}`));
  // Chromium logs every 4xx answer as an error; the refused requests are the test's own.
  page.on("console", (m) => {
    if (m.type() === "error" && !/status of (400|422) /.test(m.text())) consoleErrors.push(`console: ${m.text()}`);
  });
  await page.goto(URL);
});

after(async () => {
  await context?.close();
  rmSync(profileDir, { recursive: true, force: true });
});

async function api(machine, body) {
  const res = await fetch(new globalThis.URL(`/api/${machine}/run`, URL), {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body),
  });
  return { status: res.status, json: await res.json() };
}

const seq = (prefix) => page.evaluate((p) => window.explorer[p].seq, prefix);

// Waits until the page has sent a request for `prefix` after its request number `after` and
// shown the answer to its latest one.
async function settled(prefix, after = 0) {
  await page.waitForFunction(([p, n]) => {
    const s = window.explorer[p];
    return s.seq > n && !s.busy && document.body.dataset[p + "Done"] === String(s.seq);
  }, [prefix, after], { timeout: 90_000 });
}

function interp(ts, y, t) {
  let i = 1;
  while (i < ts.length - 1 && ts[i] < t) i++;
  const f = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return y[i - 1] + Math.min(Math.max(f, 0), 1) * (y[i] - y[i - 1]);
}

const K_BRAKE = "Table 2: k, slewing braked";
const kCell = () => page.locator(`#pp-comparison tr[data-quantity="${K_BRAKE}"] td.model`);

test("the page loads offline with the paper's defaults and both tables", async () => {
  await settled("pp");
  assert.equal(await page.locator("#pp-slew_brake_torque").inputValue(), "400");
  assert.ok(await page.locator("#pp-comparison tbody tr").count() >= 10);
  assert.ok(await page.locator("#pp-modes tbody tr").count() >= 4);
  assert.equal(await page.locator("#pp-plots .uplot").count(), 5);
  const { json } = await api("pile_press", {});
  const k = json.comparison.find((r) => r.quantity === K_BRAKE).model;
  assert.equal(await kCell().getAttribute("data-value"), String(k));
  await page.screenshot({ path: join(OUT, "pile_press.png"), fullPage: true });
  // The picture of docs/explorer.png: the inputs, the views and the first plots.
  await page.screenshot({ path: join(OUT, "docs_explorer.png"), clip: { x: 0, y: 0, width: 1400, height: 860 } });
});

test("moving the brake-torque slider gives the library's k_brake for that torque", async () => {
  const before = Number(await kCell().getAttribute("data-value"));
  const slider = page.locator("#pp-slew_brake_torque");
  const n = await seq("pp");
  await slider.focus();
  for (let i = 0; i < 8; i++) await page.keyboard.press("ArrowRight");
  const torque = Number(await slider.inputValue());
  assert.equal(torque, 800);
  await settled("pp", n);
  const { json } = await api("pile_press", { params: { slew_brake_torque: torque } });
  const k = json.comparison.find((r) => r.quantity === K_BRAKE).model;
  const shown = await kCell().textContent();
  assert.equal(await kCell().getAttribute("data-value"), String(k));
  assert.ok(Math.abs(parseFloat(shown) - k) <= 5e-5 * k, `${shown} vs ${k}`);
  assert.notEqual(k, before, "k_brake depends on the brake torque");
  console.log(`k_brake: ${before} at 400 N·m -> ${k} at ${torque} N·m (shown "${shown.trim()}")`);
});

test("switching a shaper on makes the residual sway fall", async () => {
  const n = await seq("pp");
  await page.selectOption("#pp-shaper", "zvd");
  await settled("pp", n);
  const unshaped = Number(await page.locator("#pp-residual-unshaped").getAttribute("data-value"));
  const shaped = Number(await page.locator("#pp-residual-shaped").getAttribute("data-value"));
  const { json } = await api("pile_press", { params: { slew_brake_torque: 800 }, shaper: "zvd" });
  assert.equal(shaped, json.shaping.residual_sway_shaped_rad);
  assert.equal(unshaped, json.shaping.residual_sway_unshaped_rad);
  assert.ok(shaped < 0.5 * unshaped, `${shaped} vs ${unshaped}`);
  console.log(`residual sway: ${unshaped} rad unshaped -> ${shaped} rad with ZVD`);
  await page.screenshot({ path: join(OUT, "pile_press_zvd.png"), fullPage: true });
});

test("the animation plays, and the pile is drawn where the trajectory puts it", async () => {
  const t0 = await page.evaluate(() => window.explorer.pp.time);
  await page.click("#pp-play");
  await page.waitForTimeout(1500);
  await page.click("#pp-play");
  const t1 = await page.evaluate(() => window.explorer.pp.time);
  assert.ok(t1 > t0 + 0.5, `time ran from ${t0} to ${t1} s`);
  // A chosen time, set on the shared time slider as a user drags it.
  const chosen = 27.0;
  await page.locator("#pp-time").evaluate((el, t) => {
    el.value = String(t);
    el.dispatchEvent(new Event("input", { bubbles: true }));
  }, chosen);
  const drawn = await page.evaluate(() => ({ d: window.explorer.pp.drawn, v: window.explorer.pp.view }));
  assert.equal(drawn.d.t, chosen);
  const { json } = await api("pile_press", { params: { slew_brake_torque: 800 }, shaper: "zvd" });
  const want = ["pile_x", "pile_y", "pile_z"].map((k) => interp(json.t, json.series[k], chosen));
  for (let i = 0; i < 3; i++) {
    assert.ok(Math.abs(drawn.d.pile[i] - want[i]) < 1e-9, `pile[${i}] ${drawn.d.pile[i]} vs ${want[i]}`);
  }
  // The pile's colour is on the canvas at the pixel of that position in the top view.
  const v = drawn.v.top;
  const px = Math.round(v.w / 2 + (want[0] - v.cx) * v.k);
  const py = Math.round(v.h / 2 - (want[1] - v.cy) * v.k);
  const rgb = await page.locator("#pp-top").evaluate((c, [x, y]) =>
    Array.from(c.getContext("2d").getImageData(x, y, 1, 1).data), [px, py]);
  assert.ok(rgb[0] > 180 && rgb[1] < 90 && rgb[2] < 90, `pixel (${px}, ${py}) is ${rgb}`);
  const text = await page.locator("#pp-time-text").textContent();
  assert.equal(text, "t = 27.00 s");
  await page.locator("#pp-top").screenshot({ path: join(OUT, "pile_press_top_27s.png") });
  // A click on a plot moves the shared cursor: the time under the click, on the slider too.
  const over = page.locator("#pp-plots .u-over").first();
  const box = await over.boundingBox();
  await over.click({ position: { x: box.width / 2, y: box.height / 2 } });
  const clicked = await page.evaluate(() => {
    const u = window.explorer.pp.plots[0];
    return { t: window.explorer.pp.time, want: u.posToVal(u.over.clientWidth / 2, "x"),
      perPixel: (u.scales.x.max - u.scales.x.min) / u.over.clientWidth,
      slider: Number(document.getElementById("pp-time").value) };
  });
  // Within two pixels of the plot's middle (the click lands on a whole pixel).
  assert.ok(Math.abs(clicked.t - clicked.want) < 2 * clicked.perPixel, `${clicked.t} vs ${clicked.want}`);
  assert.ok(Math.abs(clicked.slider - clicked.t) < 0.011, `${clicked.slider} vs ${clicked.t}`);
  assert.equal((await page.evaluate(() => window.explorer.pp.drawn.t)), clicked.t);
});

test("a hostile value is refused with the library's message naming it", async () => {
  const box = page.locator("#pp-f_q-num");
  const n = await seq("pp");
  await box.fill("-3");
  await box.press("Enter");
  await box.blur();
  await settled("pp", n);
  const err = page.locator("#pp-error");
  await err.waitFor({ state: "visible" });
  const text = await err.textContent();
  const { status, json } = await api("pile_press", { params: { slew_brake_torque: 800, f_q: -3 }, shaper: "zvd" });
  assert.equal(status, 400);
  assert.ok(text.includes(json.error.message), text);
  assert.ok(text.includes("`f_q`") && text.includes(json.error.expected), text);
  assert.equal(await err.getAttribute("data-status"), "400");
  // The last run's curves stay, dimmed and said to be the last run's.
  assert.ok(await page.locator("#pp.stale").count() === 1);
  assert.match(await page.locator("#pp-status").textContent(), /nothing was run/);
  await page.screenshot({ path: join(OUT, "pile_press_error.png"), fullPage: true });
  const m = await seq("pp");
  await page.click("#pp-reset");
  await settled("pp", m);
  assert.ok(await err.isHidden());
  assert.ok(await page.locator("#pp.stale").count() === 0);
});

test("a run that fails mid-way shows the library's error and the partial trajectory", async () => {
  // Hoisting at 10⁵ rad/s for 120 s: the library accepts the speed (finite) and Dopri5 runs
  // out of steps at about 60 s (tests/api.rs checks the same answer against the API).
  await page.click("text=More inputs");
  const n = await seq("pp");
  await page.locator("#pp-t_end").fill("120");
  await page.locator("#pp-hoist_speed").fill("100000");
  await page.locator("#pp-hoist_speed").press("Enter");
  await page.locator("#pp-hoist_speed").blur();
  await settled("pp", n);
  const body = { params: { slew_brake_torque: 400, f_q: 12 }, scenario: { hoist_ramp: 0.05, slew_ramp: 0.12, t_end: 120, hoist_speed: 100000 }, shaper: "none" };
  const mine = await page.evaluate(() => window.explorer.pp.run);
  const { status, json } = await api("pile_press", body);
  assert.equal(status, 422);
  assert.equal(mine.error.message, json.error.message);
  const err = await page.locator("#pp-error").textContent();
  assert.ok(err.includes(json.error.message), err);
  assert.match(err, /stopped at t = /);
  const reached = json.t[json.t.length - 1];
  assert.ok(reached > 1 && reached < 120, `reached ${reached} s`);
  assert.equal(mine.t[mine.t.length - 1], reached);
  assert.equal(await page.locator("#pp-plots .uplot").count(), 5);
  assert.equal(Number(await page.locator("#pp-time").getAttribute("max")), reached);
  await page.screenshot({ path: join(OUT, "pile_press_failed_run.png"), fullPage: true });
  const m = await seq("pp");
  await page.click("#pp-reset");
  await settled("pp", m);
  assert.ok(await page.locator("#pp-error").isHidden());
});

test("the boom lift: its tables, plots and the basket drawn on the trajectory", async () => {
  await page.click("#tab-bl");
  await settled("bl");
  assert.ok(await page.locator("#bl-comparison tbody tr").count() >= 5);
  assert.equal(await page.locator("#bl-plots .uplot").count(), 6);
  const n = await seq("bl");
  await page.selectOption("#bl-cylinder", "compliant");
  await settled("bl", n);
  const chosen = 1.0;
  await page.locator("#bl-time").evaluate((el, t) => {
    el.value = String(t);
    el.dispatchEvent(new Event("input", { bubbles: true }));
  }, chosen);
  const drawn = await page.evaluate(() => window.explorer.bl.drawn);
  const { json } = await api("boom_lift", { cylinder: "compliant", flow_ramp: 0, payload: 454 });
  const row = json.comparison[0];
  const shown = await page.locator(`#bl-comparison tr[data-quantity="${row.quantity}"] td.model`).getAttribute("data-value");
  assert.equal(shown, String(row.model));
  const want = [0, 1].map((i) => interp(json.t, json.anim.load.map((p) => p[i]), chosen));
  for (let i = 0; i < 2; i++) assert.ok(Math.abs(drawn.load[i] - want[i]) < 1e-9, `load ${drawn.load} vs ${want}`);
  await page.screenshot({ path: join(OUT, "boom_lift.png"), fullPage: true });
  await page.locator("#bl-time").evaluate((el) => {
    el.value = el.max;
    el.dispatchEvent(new Event("input", { bubbles: true }));
  });
  await page.locator("#bl-side").screenshot({ path: join(OUT, "boom_lift_side_end.png") });
});

test("no request left the server and the page logged no error", () => {
  assert.deepEqual(consoleErrors, []);
});
