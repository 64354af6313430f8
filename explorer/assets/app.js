// The explorer's page: sends the inputs to the server's API (which runs the library's models),
// draws the returned time histories with uPlot (the paper's values over them), the comparison
// and modal tables, and animates the machine from the returned trajectory. No other network
// access: every file is served by the explorer itself.
"use strict";

// What the page drew last, for the browser test (tests/browser/explorer.test.mjs) and for
// anyone who wants to check a frame against the trajectory.
const state = {
  pp: { run: null, time: 0, playing: false, plots: [], drawn: null, view: null, seq: 0, busy: false },
  bl: { run: null, time: 0, playing: false, plots: [], drawn: null, view: null, seq: 0, busy: false },
};
window.explorer = state;

const $ = (id) => document.getElementById(id);
const PILE_COLOUR = "rgb(214, 40, 40)";
const BASKET_COLOUR = "rgb(30, 110, 200)";

// ---------------------------------------------------------------- formatting
function fmt(v) {
  if (v === null || v === undefined) return "—";
  if (typeof v !== "number" || !isFinite(v)) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e6 || a < 1e-3)) return v.toExponential(4);
  if (a >= 1e4) return v.toFixed(0);
  return v.toPrecision(5);
}

// Linear interpolation of series y at time t on the (sorted) times ts.
function interp(ts, y, t) {
  const n = ts.length;
  if (n === 0) return NaN;
  if (t <= ts[0]) return y[0];
  if (t >= ts[n - 1]) return y[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid; }
  const f = (t - ts[lo]) / (ts[hi] - ts[lo]);
  return y[lo] + f * (y[hi] - y[lo]);
}
window.explorerInterp = interp;

// ---------------------------------------------------------------- inputs
function pairInputs(prefix) {
  for (const extra of document.querySelectorAll(`#${prefix}-controls input.extra`)) {
    extra.addEventListener("change", () => schedule(prefix));
  }
  for (const num of document.querySelectorAll(`#${prefix}-controls input[type=number][data-for]`)) {
    const range = $(num.dataset.for);
    range.addEventListener("input", () => { num.value = range.value; });
    range.addEventListener("change", () => schedule(prefix));
    num.addEventListener("change", () => { range.value = num.value; schedule(prefix); });
  }
  for (const sel of document.querySelectorAll(`#${prefix}-controls select`)) {
    sel.addEventListener("change", () => schedule(prefix));
  }
}

function setInput(id, v) {
  const el = $(id);
  el.value = v;
  const num = $(id + "-num");
  if (num) num.value = v;
}

// The value a control sends: the number box's text as typed (so that a value outside the
// slider's range reaches the server's validation), else the slider's.
function valueOf(id) {
  const num = $(id + "-num");
  const raw = num ? num.value : $(id).value;
  const v = Number(raw);
  return raw.trim() === "" || !isFinite(v) ? raw : v;
}

let timers = {};
function schedule(prefix) {
  clearTimeout(timers[prefix]);
  timers[prefix] = setTimeout(() => run(prefix), 150);
}

function request(prefix) {
  if (prefix === "pp") {
    const body = { params: {}, scenario: {}, shaper: $("pp-shaper").value };
    for (const el of document.querySelectorAll("#pp-controls input[type=range]")) {
      body[el.dataset.group][el.dataset.key] = valueOf(el.id);
    }
    for (const el of document.querySelectorAll("#pp-controls input.extra")) {
      body[el.dataset.group][el.dataset.key] = valueOf(el.id);
    }
    return body;
  }
  const body = { cylinder: $("bl-cylinder").value };
  for (const el of document.querySelectorAll("#bl-controls input[type=range]")) {
    body[el.dataset.key] = valueOf(el.id);
  }
  return body;
}

// ---------------------------------------------------------------- running
async function run(prefix) {
  const s = state[prefix];
  const seq = ++s.seq;
  const body = request(prefix);
  s.busy = true;
  $(prefix + "-status").textContent = "running the model on the server…";
  document.body.dataset[prefix + "Busy"] = "1";
  let res, json;
  try {
    res = await fetch(`/api/${prefix === "pp" ? "pile_press" : "boom_lift"}/run`, {
      method: "POST",
      headers: { "content-type": "application/json" },
      body: JSON.stringify(body),
    });
    json = await res.json();
  } catch (e) {
    json = { ok: false, error: { message: `no answer from the server: ${e}` } };
  }
  if (seq !== s.seq) return; // a newer request is on its way
  s.busy = false;
  delete document.body.dataset[prefix + "Busy"];
  show(prefix, res ? res.status : 0, json);
}

function show(prefix, status, json) {
  const s = state[prefix];
  const err = $(prefix + "-error");
  if (json.error) {
    const e = json.error;
    let text = e.message;
    if (e.parameter && !text.includes(e.expected)) text += `\n(parameter ${e.parameter}; valid: ${e.expected})`;
    if (json.t && json.t.length) {
      text += `\nThe run stopped at t = ${fmt(json.t[json.t.length - 1])} s: the curves and the animation show what was computed up to there.`;
    }
    err.textContent = text;
    err.hidden = false;
    err.dataset.status = String(status);
  } else {
    err.hidden = true;
    err.textContent = "";
  }
  const statusLine = $(prefix + "-status");
  $(prefix).classList.toggle("stale", !json.t);
  if (json.t) {
    s.run = json;
    const st = json.stats || {};
    statusLine.textContent = `${json.ok ? "done" : "failed"}: ${st.samples ?? "?"} samples computed` +
      (st.accepted !== undefined ? `, ${st.accepted} steps` : "") +
      (json.solver ? `, ${json.solver}` : "") +
      (st.elapsed_ms !== undefined ? `, ${st.elapsed_ms.toFixed(0)} ms on the server` : "") +
      `; ${json.t.length} drawn.`;
    const slider = $(prefix + "-time");
    slider.max = String(json.t[json.t.length - 1] ?? json.t_end);
    if (s.time > Number(slider.max)) s.time = Number(slider.max);
    drawPlots(prefix);
    tables(prefix, json);
    if (prefix === "pp") shaping(json);
    setTime(prefix, s.time);
  } else {
    statusLine.textContent = `refused (HTTP ${status}): nothing was run; the curves, views and tables (dimmed) are still those of the last run.`;
  }
  document.body.dataset[prefix + "Done"] = String(s.seq);
}

// ---------------------------------------------------------------- tables
function tables(prefix, json) {
  const body = document.querySelector(`#${prefix}-comparison tbody`);
  body.replaceChildren();
  for (const r of json.comparison || []) {
    const tr = document.createElement("tr");
    tr.dataset.quantity = r.quantity;
    const cells = [
      [r.quantity, false], [fmt(r.paper), true], [fmt(r.model) + " " + (r.unit || ""), true],
      [r.difference, true], [r.reason + (r.source ? ` (${r.source})` : ""), false],
    ];
    cells.forEach(([text, num], i) => {
      const td = document.createElement("td");
      td.textContent = text;
      if (num) td.className = "num";
      if (i === 2) { td.dataset.value = String(r.model); td.classList.add("model"); }
      tr.appendChild(td);
    });
    body.appendChild(tr);
  }
  $(prefix + "-comparison-note").textContent = json.comparison_for_defaults === false
    ? "These parameters are not the paper's: the reasons were written for the paper's defaults."
    : json.ok ? "The paper's defaults: each difference with its reason." : "";
  const modes = document.querySelector(`#${prefix}-modes tbody`);
  modes.replaceChildren();
  for (const m of json.modes || []) {
    const tr = document.createElement("tr");
    for (const [v, num] of [[m.kind, false], [fmt(m.frequency_hz), true], [fmt(m.damping_ratio), true],
      [fmt(m.damped_frequency_hz), true], [m.dominant_name, false]]) {
      const td = document.createElement("td");
      td.textContent = v;
      if (num) td.className = "num";
      tr.appendChild(td);
    }
    modes.appendChild(tr);
  }
}

function shaping(json) {
  const box = $("pp-shaping");
  const sh = json.shaping;
  if (!sh) { box.hidden = true; box.textContent = ""; return; }
  box.hidden = false;
  box.replaceChildren();
  const lines = [
    `${sh.shaper.toUpperCase()} shaper, ${sh.passes} passes on the slewing start and stop (designed at the rope length ${fmt(sh.rope_length_at_slew_stop_m)} m at the stop).`,
    `Residual sway ${fmt(sh.residual_window_s[0])}–${fmt(sh.residual_window_s[1])} s after the slewing stop:`,
  ];
  for (const l of lines) { const p = document.createElement("div"); p.textContent = l; box.appendChild(p); }
  const p = document.createElement("div");
  p.innerHTML = `unshaped <b id="pp-residual-unshaped"></b> rad → shaped <b id="pp-residual-shaped"></b> rad (<span id="pp-residual-reduction"></span> less).`;
  box.appendChild(p);
  $("pp-residual-unshaped").textContent = fmt(sh.residual_sway_unshaped_rad);
  $("pp-residual-unshaped").dataset.value = String(sh.residual_sway_unshaped_rad);
  $("pp-residual-shaped").textContent = fmt(sh.residual_sway_shaped_rad);
  $("pp-residual-shaped").dataset.value = String(sh.residual_sway_shaped_rad);
  $("pp-residual-reduction").textContent = `${sh.reduction_percent.toFixed(1)} %`;
}

// ---------------------------------------------------------------- plots
const PLOTS = {
  pp: [
    { title: "Force in one rope fall (Figs. 16, 20, 21)", unit: "N", paper: "rope_force",
      series: [["rope_fall_force", "S₁·Δl", "#1f77b4"], ["rope_fall_force_damped", "S₁·Δl + K·Δl̇", "#aec7e8"]] },
    { title: "Pile sways (Figs. 8, 10)", unit: "rad", paper: "sway",
      series: [["q3", "q₃ in the boom plane", "#2ca02c"], ["q4", "q₄ across it", "#d62728"],
        ["unshaped.q3", "q₃ unshaped", "#98df8a", true], ["unshaped.q4", "q₄ unshaped", "#ff9896", true]] },
    { title: "Slewing speeds (Figs. 13, 15)", unit: "rad/s", paper: "slew_speed",
      series: [["qd5", "q̇₅ slewing motor", "#9467bd"], ["qd6", "q̇₆ slew (right axis)", "#8c564b", false, "right"]] },
    { title: "Hoist-motor speed (Fig. 5)", unit: "rad/s", paper: "hoist",
      series: [["qd1", "q̇₁ hoist motor", "#17becf"]] },
    { title: "Pile lift and speed (Figs. 6, 7)", unit: "m", paper: "lift",
      series: [["q2", "q₂ lift", "#bcbd22"], ["qd2", "q̇₂ speed [m/s] (right axis)", "#7f7f7f", false, "right"]] },
  ],
  bl: [
    { title: "Flow of HM1 (Fig. 4)", unit: "m³/s", paper: "flow", series: [["flow", "q_HM1", "#1f77b4"]] },
    { title: "Wheel forces F_y (Figs. 5, 7)", unit: "N", paper: "wheels",
      series: [["front_clamp_fy", "front clamp F_y", "#d62728"], ["front_fy", "front wheels F_y", "#ff9896"], ["rear_fy", "rear wheels F_y", "#2ca02c"]] },
    { title: "Front T_z (Fig. 6)", unit: "N·m", paper: "front_tz",
      series: [["front_clamp_tz", "front clamp T_z", "#9467bd"], ["front_tz", "at the axle", "#c5b0d5"]] },
    { title: "Cylinder force (Fig. 15)", unit: "N", series: [["cylinder_force", "F_cyl", "#8c564b"]] },
    { title: "Platform speed v_y (Fig. 20)", unit: "m/s", paper: "platform_v",
      series: [["platform_vy", "v_y", "#17becf"], ["platform_vy_rigid", "rigid hydraulics", "#7f7f7f", true]] },
    { title: "Basket accelerations (Fig. 21)", unit: "m/s²",
      series: [["platform_ay", "a_y", "#e377c2"], ["platform_ax", "a_x", "#bcbd22"]] },
  ],
};

function seriesData(json, key) {
  if (key.startsWith("unshaped.")) {
    const u = json.unshaped;
    if (!u) return null;
    // Resampled on the run's times (the unshaped run covers the same extended span).
    const k = key.slice(9);
    return json.t.map((t) => interp(u.t, u[k], t));
  }
  return json.series[key];
}

function paperPlugin(prefix, refs) {
  return {
    hooks: {
      draw: [(u) => {
        const ctx = u.ctx;
        ctx.save();
        for (const r of refs) {
          const scale = r.axis === "right" ? "y2" : "y";
          if (!(scale in u.scales) || u.scales[scale].min === undefined) continue;
          ctx.strokeStyle = "#000";
          ctx.fillStyle = "#000";
          ctx.lineWidth = 1.5 * devicePixelRatio;
          if (r.y !== undefined) {
            const x0 = u.valToPos(r.x ? r.x[0] : u.scales.x.min, "x", true);
            const x1 = u.valToPos(r.x ? r.x[1] : u.scales.x.max, "x", true);
            const y = u.valToPos(r.y, scale, true);
            ctx.setLineDash([6 * devicePixelRatio, 4 * devicePixelRatio]);
            ctx.beginPath(); ctx.moveTo(x0, y); ctx.lineTo(x1, y); ctx.stroke();
          }
          if (r.points) {
            ctx.setLineDash([]);
            for (const [px, py] of r.points) {
              const x = u.valToPos(px, "x", true), y = u.valToPos(py, scale, true);
              const d = 5 * devicePixelRatio;
              ctx.beginPath(); ctx.moveTo(x, y - d); ctx.lineTo(x + d, y); ctx.lineTo(x, y + d); ctx.lineTo(x - d, y); ctx.closePath(); ctx.fill();
            }
          }
        }
        // The time cursor shared with the animation.
        const t = state[prefix].time;
        const x = u.valToPos(t, "x", true);
        ctx.setLineDash([]);
        ctx.strokeStyle = "rgba(220, 0, 0, 0.8)";
        ctx.lineWidth = 1 * devicePixelRatio;
        ctx.beginPath(); ctx.moveTo(x, u.bbox.top); ctx.lineTo(x, u.bbox.top + u.bbox.height); ctx.stroke();
        ctx.restore();
      }],
    },
  };
}

// A y range that holds the data and the paper's values on that axis.
function rangeWith(refs, axis) {
  return (u, min, max) => {
    for (const r of refs) {
      if ((r.axis === "right" ? "right" : "left") !== axis) continue;
      const ys = r.y !== undefined ? [r.y] : (r.points || []).map((p) => p[1]);
      for (const y of ys) { min = Math.min(min, y); max = Math.max(max, y); }
    }
    if (!isFinite(min) || !isFinite(max)) return [0, 1];
    if (min === max) { const d = Math.abs(min) * 0.05 || 1; return [min - d, max + d]; }
    const pad = (max - min) * 0.06;
    return [min - pad, max + pad];
  };
}

function drawPlots(prefix) {
  const s = state[prefix];
  const json = s.run;
  const holder = $(prefix + "-plots");
  for (const p of s.plots) p.destroy();
  s.plots = [];
  holder.replaceChildren();
  const width = Math.max(380, Math.min(560, holder.clientWidth / 2 - 16));
  for (const def of PLOTS[prefix]) {
    const refs = (def.paper && json.paper && json.paper[def.paper]) || [];
    const box = document.createElement("div");
    box.className = "plot";
    holder.appendChild(box);
    const cols = [json.t];
    const series = [{ label: "t [s]" }];
    let right = false;
    for (const [key, label, colour, dashed, axis] of def.series) {
      const y = seriesData(json, key);
      if (!y) continue;
      cols.push(y);
      if (axis === "right") right = true;
      series.push({ label, stroke: colour, width: 1.5, dash: dashed ? [5, 4] : undefined,
        scale: axis === "right" ? "y2" : "y", points: { show: false } });
    }
    const ticks = (u, vals) => vals.map((v) => v === 0 ? "0"
      : Math.abs(v) < 0.01 || Math.abs(v) >= 1e6 ? v.toExponential(1) : String(+v.toPrecision(6)));
    const axes = [{ label: "t [s]" }, { label: def.unit, size: 64, values: ticks }];
    const scales = { x: { time: false }, y: { range: rangeWith(refs, "left") } };
    if (right) {
      axes.push({ side: 1, scale: "y2", grid: { show: false }, size: 60, values: ticks });
      scales.y2 = { range: rangeWith(refs, "right") };
    }
    const u = new uPlot({
      title: def.title, width, height: 230, series, axes, scales,
      cursor: { drag: { x: false, y: false } },
      legend: { live: false },
      plugins: [paperPlugin(prefix, refs)],
    }, cols, box);
    u.over.addEventListener("click", (e) => {
      setTime(prefix, u.posToVal(e.offsetX, "x"));
    });
    if (refs.length) {
      const legend = document.createElement("div");
      legend.className = "refs";
      for (const r of refs) {
        const sp = document.createElement("span");
        sp.textContent = (r.points ? "◆ " : "- - ") + r.label;
        legend.appendChild(sp);
      }
      box.appendChild(legend);
    }
    s.plots.push(u);
  }
}

// ---------------------------------------------------------------- time and animation
function setTime(prefix, t) {
  const s = state[prefix];
  if (!s.run) return;
  const ts = s.run.t;
  const end = ts[ts.length - 1] ?? 0;
  s.time = Math.min(Math.max(Number(t) || 0, 0), end);
  $(prefix + "-time").value = String(s.time);
  $(prefix + "-time-text").textContent = `t = ${s.time.toFixed(2)} s`;
  for (const u of s.plots) u.redraw(false, false);
  if (prefix === "pp") drawPilePress(); else drawBoomLift();
}
window.explorerSetTime = setTime;

function play(prefix) {
  const s = state[prefix];
  const button = $(prefix + "-play");
  if (s.playing) { s.playing = false; button.textContent = "Play"; return; }
  if (!s.run) return;
  const end = s.run.t[s.run.t.length - 1];
  if (s.time >= end) s.time = 0;
  s.playing = true;
  button.textContent = "Pause";
  let last = performance.now();
  const step = (now) => {
    if (!s.playing) return;
    const speed = Number($(prefix + "-speed").value);
    const t = s.time + (now - last) / 1000 * speed;
    last = now;
    setTime(prefix, t);
    if (s.time >= end) { s.playing = false; button.textContent = "Play"; return; }
    requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

// A world-to-canvas map fitting the box [x0, x1] × [y0, y1] with a margin, equal scales.
function view(canvas, x0, x1, y0, y1, margin = 24) {
  const sx = (canvas.width - 2 * margin) / (x1 - x0);
  const sy = (canvas.height - 2 * margin) / (y1 - y0);
  const k = Math.min(sx, sy);
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  return { k, cx, cy, w: canvas.width, h: canvas.height,
    px: (x) => canvas.width / 2 + (x - cx) * k, py: (y) => canvas.height / 2 - (y - cy) * k };
}

function line(ctx, v, a, b, colour, width) {
  ctx.strokeStyle = colour; ctx.lineWidth = width;
  ctx.beginPath(); ctx.moveTo(v.px(a[0]), v.py(a[1])); ctx.lineTo(v.px(b[0]), v.py(b[1])); ctx.stroke();
}

function disc(ctx, v, p, r, colour) {
  ctx.fillStyle = colour;
  ctx.beginPath(); ctx.arc(v.px(p[0]), v.py(p[1]), r, 0, 2 * Math.PI); ctx.fill();
}

function label(ctx, text, x, y) {
  ctx.fillStyle = "#333"; ctx.font = "12px system-ui, sans-serif"; ctx.fillText(text, x, y);
}

function drawPilePress() {
  const s = state.pp;
  const run = s.run;
  const g = run.geometry;
  const t = s.time;
  const at = (k) => interp(run.t, run.series[k], t);
  const q6 = at("q6"), psi = q6 + g.alpha;
  const pile = [at("pile_x"), at("pile_y"), at("pile_z")];
  const tip = [g.x0 + g.l * Math.cos(psi), g.l * Math.sin(psi)];
  const axis = [g.x0, 0];
  // Top view.
  const top = $("pp-top"), ctx = top.getContext("2d");
  ctx.clearRect(0, 0, top.width, top.height);
  const r = Math.max(g.l, g.l3) + 1.5;
  const v = view(top, g.x0 - r, g.x0 + r, -r, r);
  ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1;
  ctx.beginPath(); ctx.arc(v.px(axis[0]), v.py(0), g.l * v.k, 0, 2 * Math.PI); ctx.stroke();
  line(ctx, v, axis, [g.x0 - g.l3 * Math.cos(psi), -g.l3 * Math.sin(psi)], "#666", 6);
  line(ctx, v, axis, tip, "#f0a020", 4);
  disc(ctx, v, axis, 5, "#333");
  line(ctx, v, tip, pile, "#999", 1);
  disc(ctx, v, pile, 6, PILE_COLOUR);
  // Inset: the pile's offset from under the boom tip, magnified (the sway is centimetres to
  // decimetres on a boom of metres).
  const mag = 20, ic = [top.width - 62, top.height - 62];
  ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1;
  ctx.strokeRect(ic[0] - 56, ic[1] - 56, 112, 112);
  ctx.beginPath(); ctx.moveTo(ic[0] - 6, ic[1]); ctx.lineTo(ic[0] + 6, ic[1]); ctx.moveTo(ic[0], ic[1] - 6); ctx.lineTo(ic[0], ic[1] + 6); ctx.stroke();
  const off = [(pile[0] - tip[0]) * v.k * mag, (pile[1] - tip[1]) * v.k * mag];
  const clip = (d) => Math.max(-52, Math.min(52, d));
  ctx.fillStyle = "rgb(150, 30, 30)";
  ctx.beginPath(); ctx.arc(ic[0] + clip(off[0]), ic[1] - clip(off[1]), 4, 0, 2 * Math.PI); ctx.fill();
  label(ctx, `sway ×${mag}`, ic[0] - 54, ic[1] - 60);
  label(ctx, `slew q₆ = ${(q6 * 180 / Math.PI).toFixed(1)}°`, 8, 16);
  label(ctx, `sway q₃ = ${at("q3").toFixed(4)} rad, q₄ = ${at("q4").toFixed(4)} rad`, 8, 32);
  s.view = { top: { k: v.k, cx: v.cx, cy: v.cy, w: v.w, h: v.h } };
  // Side view in the boom's vertical plane: distance from the slewing axis against height.
  const side = $("pp-side"), c2 = side.getContext("2d");
  c2.clearRect(0, 0, side.width, side.height);
  const radial = (pile[0] - g.x0) * Math.cos(psi) + pile[1] * Math.sin(psi);
  const w = view(side, -g.l3 - 1, g.l + 3, -1, g.h + 1.5);
  line(c2, w, [-g.l3 - 1, 0], [g.l + 3, 0], "#8b6b3d", 2);
  line(c2, w, [0, 0], [0, g.h], "#666", 5);
  line(c2, w, [-g.l3, g.h], [g.l, g.h], "#f0a020", 4);
  line(c2, w, [g.l, g.h], [radial, pile[2]], "#555", 1.5);
  disc(c2, w, [radial, pile[2]], 6, PILE_COLOUR);
  label(c2, `rope f = ${at("rope_length").toFixed(3)} m, rope force ${at("rope_fall_force").toFixed(0)} N`, 8, 16);
  s.view.side = { k: w.k, cx: w.cx, cy: w.cy, w: w.w, h: w.h };
  s.drawn = { t, pile, tip, top_px: [v.px(pile[0]), v.py(pile[1])], side_px: [w.px(radial), w.py(pile[2])], radial };
}

function drawBoomLift() {
  const s = state.bl;
  const run = s.run;
  const g = run.geometry;
  const a = run.anim;
  const t = s.time;
  const at2 = (arr) => [interp(run.t, arr.map((p) => p[0]), t), interp(run.t, arr.map((p) => p[1]), t)];
  const theta = interp(run.t, run.series.theta, t);
  const phi = interp(run.t, run.series.phi, t);
  const tip = at2(a.tip), rod = at2(a.rod_pin), cabin = at2(a.cabin), load = at2(a.load);
  const c = $("bl-side"), ctx = c.getContext("2d");
  ctx.clearRect(0, 0, c.width, c.height);
  // The extents of the whole run, so that the view stays still while playing.
  const xs = a.tip.map((p) => p[0]).concat(a.cabin.map((p) => p[0]), [g.rear_wheel_x - 3.2, g.front_wheel_x + 1]);
  const ys = a.tip.map((p) => p[1]).concat(a.cabin.map((p) => p[1]), [0]);
  const v = view(c, Math.min(...xs) - 1, Math.max(...xs) + 1.5, Math.min(...ys) - 0.5, Math.max(...ys) + 1.5);
  const e = [Math.cos(theta), Math.sin(theta)];
  const on = (d) => [g.pivot[0] + e[0] * d, g.pivot[1] + e[1] * d];
  line(ctx, v, [v.cx - 100, 0], [v.cx + 100, 0], "#8b6b3d", 2);
  // Chassis, wheels, turntable, counterweight.
  ctx.fillStyle = "#bbb";
  ctx.fillRect(v.px(g.rear_wheel_x - 0.6), v.py(1.2), (g.front_wheel_x - g.rear_wheel_x + 1.2) * v.k, 0.6 * v.k);
  for (const x of [g.front_wheel_x, g.rear_wheel_x]) {
    ctx.strokeStyle = "#222"; ctx.lineWidth = 3;
    ctx.beginPath(); ctx.arc(v.px(x), v.py(g.wheel_radius), g.wheel_radius * v.k, 0, 2 * Math.PI); ctx.stroke();
  }
  ctx.fillStyle = "#999";
  ctx.fillRect(v.px(-2.0), v.py(g.pivot[1] + 0.2), 2.4 * v.k, (g.pivot[1] + 0.2 - 1.2) * v.k);
  ctx.fillStyle = "#555";
  ctx.fillRect(v.px(g.counterweight[0] - 0.5), v.py(g.counterweight[1] + 0.45), 1.0 * v.k, 0.9 * v.k);
  // Cylinder, boom base, telescope.
  line(ctx, v, g.base_pin, rod, "#444", 7);
  line(ctx, v, on(0), on(g.boom_length), "#f0a020", 9);
  line(ctx, v, on(g.tip_at_rest - g.telescope_length), tip, "#c77d00", 5);
  disc(ctx, v, g.pivot, 4, "#222");
  // Basket: a 1.2 m × 1.0 m box about the cabin's centre, tilted by φ.
  ctx.save();
  ctx.translate(v.px(cabin[0]), v.py(cabin[1]));
  ctx.rotate(-phi);
  ctx.strokeStyle = BASKET_COLOUR; ctx.lineWidth = 3;
  ctx.strokeRect(-0.6 * v.k, -0.5 * v.k, 1.2 * v.k, 1.0 * v.k);
  ctx.restore();
  disc(ctx, v, load, 5, BASKET_COLOUR);
  line(ctx, v, tip, cabin, "#c77d00", 2);
  label(ctx, `θ = ${(theta * 180 / Math.PI).toFixed(2)}°, φ = ${(phi * 1000).toFixed(2)} mrad, basket y = ${interp(run.t, run.series.platform_y, t).toFixed(3)} m`, 8, 16);
  s.view = { k: v.k, cx: v.cx, cy: v.cy, w: v.w, h: v.h };
  s.drawn = { t, tip, cabin, load, rod, theta, phi, load_px: [v.px(load[0]), v.py(load[1])] };
}

// ---------------------------------------------------------------- start
async function defaults(prefix) {
  const res = await fetch(`/api/${prefix === "pp" ? "pile_press" : "boom_lift"}/defaults`);
  return res.json();
}

async function reset(prefix) {
  const d = await defaults(prefix);
  if (prefix === "pp") {
    for (const el of document.querySelectorAll("#pp-controls input[type=range]")) {
      setInput(el.id, d[el.dataset.group][el.dataset.key]);
    }
    for (const el of document.querySelectorAll("#pp-controls input.extra")) {
      el.value = d[el.dataset.group][el.dataset.key];
    }
    $("pp-shaper").value = d.shaper;
  } else {
    setInput("bl-flow_ramp", d.flow_ramp);
    setInput("bl-payload", d.payload);
    $("bl-cylinder").value = d.cylinder;
  }
  await run(prefix);
}

function tabs() {
  for (const b of document.querySelectorAll("nav .tab")) {
    b.addEventListener("click", () => {
      for (const o of document.querySelectorAll("nav .tab")) o.classList.toggle("active", o === b);
      for (const m of ["pp", "bl"]) $(m).hidden = m !== b.dataset.tab;
      const s = state[b.dataset.tab];
      if (s.run) drawPlots(b.dataset.tab), setTime(b.dataset.tab, s.time);
    });
  }
}

for (const prefix of ["pp", "bl"]) {
  pairInputs(prefix);
  $(prefix + "-reset").addEventListener("click", () => reset(prefix));
  $(prefix + "-play").addEventListener("click", () => play(prefix));
  $(prefix + "-time").addEventListener("input", (e) => setTime(prefix, e.target.value));
}
tabs();
reset("pp");
reset("bl");
