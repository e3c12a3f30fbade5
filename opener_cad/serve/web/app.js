// The live design page of opener-cad serve. It computes nothing: every number comes from the server
// (the closed forms while a slider moves, the exact build when it stops); the page lays them out and
// draws them. docs/serve.md describes the messages.
import { Viewer } from "./viewer.js";
import { drawMap, drawFurrow } from "./plots.js";

const PRIMARY = ["disk_diameter", "disk_angle", "convergence_angle", "depth", "seed_baffle_thickness"];
const PRETTY = { D: "D", phi: "φ", beta: "β", h: "h" };
const IDLE_MS = 350;  // a slider held still this long has stopped: the exact build starts

const $ = (id) => document.getElementById(id);
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));

const state = {
  ws: null, params: [], rows: {}, seq: 0, sent: {}, inFlight: false, pending: false, wantBuild: false,
  idle: null, map: { x: "disk_angle", y: "disk_diameter" }, mapData: null, colours: [], values: null,
  exactValues: null, latestBuild: 0, viewer: null, started: false,
};
// what the browser test and the benchmark read
window.openerLive = { closedMs: [], lastClosed: null, lastBuild: null, buildsDone: 0, mapsDrawn: 0, errors: [],
                      pixels: () => (state.viewer ? state.viewer.pixelStats() : null) };

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws = ws;
  ws.onopen = () => setState("connection", "connected", "good");
  ws.onclose = () => {
    setState("connection", "disconnected: the server stopped? (retrying)", "bad");
    state.inFlight = false;
    setTimeout(connect, 1500);
  };
  ws.onmessage = (event) => handle(JSON.parse(event.data));
}

function setState(id, text, kind) {
  const el = $(id);
  el.textContent = text;
  el.className = "state " + (kind || "");
}

function handle(msg) {
  if (msg.type === "hello") hello(msg);
  else if (msg.type === "closed") onClosed(msg);
  else if (msg.type === "map") onMap(msg);
  else if (msg.type === "build") onBuild(msg);
  else if (msg.type === "file") onFile(msg);
  else if (msg.type === "kernel") onKernel(msg.state, msg.info);
  else if (msg.type === "study") update(false);
  else if (msg.type === "error") showGlobalError(msg.error);
}

// ---------------------------------------------------------------- the parameters

function hello(msg) {
  state.colours = msg.colours;
  $("out-dir").textContent = msg.out_dir + "/";
  onKernel(msg.kernel, msg.kernel_info);
  if (!state.started) {
    state.params = msg.parameters;
    buildForm(msg.parameters);
    $("name").value = msg.design;
    fillAxes(msg.parameters, msg.map);
    state.started = true;
  }
  if (msg.study) $("study-panel").hidden = false;
  if (msg.watch) {
    $("file-line").hidden = false;
    $("file-line").textContent = `watching ${msg.watch}: saving it in an editor updates this page`;
  }
  if (msg.file_error) showGlobalError(msg.file_error);
  update(true);
}

function rangeText(p) {
  return `${p.unit} · default ${p.default} ${p.unit} · allowed ${p.allowed}`;
}

function buildForm(params) {
  const others = $("others");
  let group = null;
  for (const p of params) {
    const primary = PRIMARY.includes(p.key);
    const row = document.createElement("div");
    row.className = "param";
    row.dataset.key = p.key;
    const name = p.symbol ? `${PRETTY[p.symbol] || p.symbol} ` : "";
    row.innerHTML = `<label for="f-${p.key}">${esc(name)}<code>${esc(p.key)}</code></label>`
      + (primary ? `<input type="range" id="s-${p.key}" min="${p.slider[0]}" max="${p.slider[1]}" step="${p.step}" value="${p.value}">` : "")
      + `<input type="text" class="value" id="f-${p.key}" value="${esc(p.text)}" spellcheck="false">`
      + ` <span class="meta">${esc(rangeText(p))}</span><div class="error" hidden></div>`
      + `<p class="desc">${esc(p.description)}</p>`;
    if (primary) $("primary").appendChild(row);
    else {
      if (p.group !== group) {
        group = p.group;
        const h = document.createElement("h4");
        h.textContent = group.replace("_", " ");
        others.appendChild(h);
      }
      others.appendChild(row);
    }
    const field = row.querySelector("input.value");
    const slider = row.querySelector("input[type=range]");
    state.rows[p.key] = { row, field, slider, p };
    field.addEventListener("change", () => update(true));
    if (slider) {
      slider.addEventListener("input", () => {
        field.value = `${Number(slider.value)} ${p.unit}`;
        update(false);
        clearTimeout(state.idle);
        state.idle = setTimeout(() => update(true), IDLE_MS);
      });
      slider.addEventListener("change", () => { clearTimeout(state.idle); update(true); });
    }
  }
  $("name").addEventListener("change", () => update(true));
  $("save").addEventListener("click", save);
  $("build-folder").addEventListener("click", buildFolder);
}

function fillAxes(params, axes) {
  for (const which of ["x", "y"]) {
    const select = $(`map-${which}`);
    for (const p of params) {
      const option = document.createElement("option");
      option.value = p.key;
      option.textContent = p.key;
      select.appendChild(option);
    }
    select.value = axes[which];
    state.map[which] = axes[which];
    select.addEventListener("change", () => { state.map[which] = select.value; update(false); });
  }
}

function currentValues() {
  const values = {};
  for (const [key, r] of Object.entries(state.rows)) values[key] = r.field.value;
  return values;
}

// ---------------------------------------------------------------- the live channel

function update(build) {
  state.wantBuild = state.wantBuild || build;
  if (state.inFlight) { state.pending = true; return; }
  send();
}

function send() {
  if (!state.ws || state.ws.readyState !== WebSocket.OPEN) return;
  const seq = ++state.seq;
  state.sent[seq] = performance.now();
  state.inFlight = true;
  state.pending = false;
  const build = state.wantBuild;
  state.wantBuild = false;
  state.ws.send(JSON.stringify({ type: "design", seq, values: currentValues(), name: $("name").value,
                                 map: state.map, build }));
}

function onClosed(msg) {
  state.inFlight = false;
  const ms = performance.now() - (state.sent[msg.seq] || performance.now());
  delete state.sent[msg.seq];
  for (const r of Object.values(state.rows)) { r.row.classList.remove("bad"); r.row.querySelector(".error").hidden = true; }
  if (!msg.ok) {
    const r = state.rows[msg.parameter];
    if (r) {
      r.row.classList.add("bad");
      const box = r.row.querySelector(".error");
      box.textContent = msg.error;
      box.hidden = false;
      if (r.row.parentElement.id === "others") $("secondary").open = true;
    } else showGlobalError(msg.error);
    window.openerLive.errors.push(msg.error);
  } else {
    $("global-error").hidden = true;
    state.values = msg.values;
    $("design-name").textContent = msg.design;
    for (const [key, r] of Object.entries(state.rows)) {
      if (r.slider && document.activeElement !== r.slider) r.slider.value = msg.values[key];
    }
    showClosed(msg);
    if (state.mapData) redrawMap();
    markStale();
    window.openerLive.closedMs.push(ms);
    window.openerLive.lastClosed = { seq: msg.seq, ms, server_ms: msg.server_ms, figures: msg.figures,
                                     clearance: msg.clearance, rules: msg.rules, values: msg.values };
    $("latency").textContent = `closed forms in ${ms.toFixed(0)} ms (server ${msg.server_ms.toFixed(1)} ms)`;
  }
  if (state.pending) send();
}

function showGlobalError(text) {
  const box = $("global-error");
  box.textContent = text;
  box.hidden = false;
}

function showClosed(msg) {
  const rows = msg.figures.map((f) => `<tr data-key="${esc(f.key)}"><td>${esc(f.label)}</td><td class="num">${esc(f.text)}</td>`
    + `<td>${f.exact === false ? "a bound: a part the closed form leaves out may reach here" : ""}</td></tr>`);
  const c = msg.clearance;
  rows.push(`<tr><td>clearance method</td><td class="num">${esc(c.method)}</td><td>${c.method === "corner" || c.method === "rim"
    ? "exact" : "bounds " + esc(fmt(c.lower)) + " … " + esc(fmt(c.upper)) + " mm"}</td></tr>`);
  $("closed-table").innerHTML = `<thead><tr><th>figure</th><th>value</th><th></th></tr></thead><tbody>${rows.join("")}</tbody>`;
  $("closed-table").className = "figures";
  const rules = msg.rules.map((r) => `<tr class="${r.status}" data-rule="${esc(r.id)}" data-status="${r.status}">`
    + `<td><span class="badge ${r.status}">${r.status}</span></td><td><code>${esc(r.id)}</code></td>`
    + `<td>${esc(r.severity)}</td><td class="num">${r.value === null ? "–" : esc(fmt(r.value))}</td><td>${esc(r.limit)}</td></tr>`);
  $("closed-rules").innerHTML = `<thead><tr><th>status</th><th>rule</th><th>severity</th><th>value</th><th>limit</th></tr></thead>`
    + `<tbody>${rules.join("")}</tbody>`;
  $("after-build").textContent = msg.after_build.length
    ? `Decided by the exact build only: ${msg.after_build.map((r) => r.id).join(", ")}.` : "";
  if (msg.study) showStudy(msg.study);
}

function fmt(v) {
  if (v === null || v === undefined) return "–";
  return Math.abs(v) >= 100 ? v.toFixed(1) : Math.abs(v) >= 1 ? v.toFixed(3) : v.toPrecision(4);
}

// ---------------------------------------------------------------- the map

function onMap(msg) {
  if (!msg.ok) { $("map-note").textContent = msg.error; return; }
  state.mapData = msg;
  redrawMap();
}

function redrawMap() {
  const m = state.mapData;
  const point = state.values ? [state.values[m.x.key], state.values[m.y.key]] : m.point;
  drawMap($("map-canvas"), m, state.colours, point);
  window.openerLive.mapsDrawn += 1;
  const list = m.list ? `; boundary at ${m.list.key} ${m.list.value} mm` : "";
  $("map-note").textContent = `Seed-baffle clearance (colour, ${fmt(m.clearance.range_mm[0])} … ${fmt(m.clearance.range_mm[1])} mm)`
    + ` and rule ${m.rule} (white line, dark: fails) over ${m.x.key} and ${m.y.key}, every other parameter at`
    + ` the design's value${list}; feasible on ${(100 * m.feasible_fraction).toFixed(1)} % of the map. Red: this design.`;
}

// ---------------------------------------------------------------- the exact build

function onKernel(kernelState, info) {
  if (kernelState === "ready") setState("kernel", `kernel: warm (${info && info.helper ? "2 processes" : "1 process"})`, "good");
  else if (kernelState === "restarting") setState("kernel", "kernel: restarting after a failure", "bad");
  else setState("kernel", "kernel: warming up (importing CadQuery and OCP)", "busy");
}

function onBuild(msg) {
  if (msg.state === "running") {
    setState("build-state", `building… (${msg.stage})`, "busy");
    $("viewer-note").textContent = "building…";
  } else if (msg.state === "superseded") {
    // a newer change is being built: its own states follow
  } else if (msg.state === "failed") {
    setState("build-state", "build failed", "bad");
    $("exact-summary").innerHTML = `<div class="summary bad">${esc(msg.error)}</div>`;
    $("viewer-note").textContent = "the build failed";
  } else if (msg.state === "done" && msg.latest) {
    showExact(msg);
  }
}

function showExact(msg) {
  state.exactValues = msg.values;
  const s = msg.summary;
  setState("build-state", `exact build: ${msg.seconds.toFixed(2)} s`, "good");
  const failed = msg.rules.filter((r) => r.status === "fail");
  const summary = failed.length
    ? `<div class="summary bad" id="summary"><b>${failed.length} of ${msg.rules.length} rules fail</b> (${s.error_failures} of severity error)</div>`
    : `<div class="summary" id="summary"><b>All ${msg.rules.length - s.skip} rules that apply pass</b>${s.skip ? ` (${s.skip} skipped)` : ""}.</div>`;
  $("exact-summary").innerHTML = summary;
  $("rules").innerHTML = msg.rules_html;
  const f = msg.furrow;
  $("furrow-table").innerHTML = "<thead><tr><th>figure</th><th>value</th></tr></thead><tbody>"
    + `<tr><td>eq. 20: b</td><td class="num">${f.eq20_width_mm.toFixed(2)} mm</td></tr>`
    + `<tr data-key="surface"><td>mesh width at the soil surface (z = 0)</td><td class="num">${f.surface_width_mm.toFixed(2)} mm</td></tr>`
    + `<tr><td>ratio surface width / b</td><td class="num">${f.surface_to_eq20_ratio.toFixed(3)}</td></tr>`
    + `<tr data-key="bottom"><td>mesh width just above the bottom</td><td class="num">${f.bottom_width_mm.toFixed(2)} mm</td></tr>`
    + `<tr><td>cross-section area</td><td class="num">${f.area_mm2.toFixed(1)} mm²</td></tr></tbody>`;
  drawFurrow($("furrow-plot"), f);
  const parts = Object.entries(msg.parts).map(([name, p]) => {
    const [r, g, b] = p.colour.map((c) => Math.round(255 * c));
    return `<tr><td><span class="swatch" style="background: rgb(${r}, ${g}, ${b})"></span> ${esc(name)}</td>`
      + `<td class="num">${p.mass_kg.toFixed(3)} kg</td><td class="num">${p.triangles}</td><td>${p.mesh_valid ? "valid" : esc(p.mesh_problems.join(", "))}</td></tr>`;
  });
  $("parts-table").innerHTML = "<thead><tr><th>part</th><th>mass</th><th>triangles</th><th>mesh</th></tr></thead><tbody>"
    + parts.join("") + "</tbody>";
  window.openerLive.lastBuild = { seconds: msg.seconds, stages: msg.stages, rules: msg.rules, furrow: msg.furrow,
                                  values: msg.values, build_id: msg.build_id, received: performance.now() };
  markStale();
  loadModel(msg);
}

async function loadModel(msg) {
  try {
    if (!state.viewer) state.viewer = new Viewer($("model-canvas"));
    await state.viewer.load(msg.model, msg.markers);
    const seed = msg.markers.find((m) => m.rule === "seed_baffle.disk_clearance");
    $("viewer-note").textContent = seed
      ? `red: the seed-baffle clearance, ${fmt(seed.value)} mm between its two points (${seed.status})` : "";
    window.openerLive.buildsDone += 1;
    window.openerLive.modelBuild = msg.build_id;
  } catch (error) {
    $("viewer-note").textContent = `no 3-D view: ${error.message}`;
    window.openerLive.errors.push(String(error));
  }
}

function sameValues(a, b) {
  if (!a || !b) return false;
  return Object.keys(a).every((k) => Math.abs(a[k] - b[k]) <= 1e-9 * Math.max(1, Math.abs(a[k])));
}

function markStale() {
  const stale = !sameValues(state.values, state.exactValues);
  $("exact").classList.toggle("stale", stale);
  $("exact-for").textContent = state.exactValues ? (stale ? "(of the previous design; the new one follows)" : "(of this design)") : "";
}

// ---------------------------------------------------------------- the watched file, the study

function onFile(msg) {
  if (!msg.ok) { showGlobalError(msg.error); return; }
  for (const [key, text] of Object.entries(msg.texts)) if (state.rows[key]) state.rows[key].field.value = text;
  $("name").value = msg.design;
  $("file-line").textContent = `${msg.path} changed: the page took its values`;
  update(true);
}

function showStudy(study) {
  $("study-source").textContent = `${study.source}: the response surfaces of ${study.responses.join(", ")}`
    + (study.goals.length ? `; desirability for ${study.goals.join(", ")}` : "");
  const points = [["this design", study.current], ["paper's optimum", study.paper_optimum],
                  ["the study's optimum", study.study_optimum]].filter(([, p]) => p);
  const head = ["", ...study.factors.map((f) => `${f.label} (${f.unit})`), ...study.responses, "desirability"];
  const rows = points.map(([label, p]) => {
    if (p === "searching") return `<tr><td>${label}</td><td colspan="${head.length - 1}">searching…</td></tr>`;
    const note = p.inside ? "" : " <span class=\"note\">(outside the study's levels: extrapolated)</span>";
    return `<tr><td>${label}${note}</td>` + study.factors.map((f) => `<td class="num">${fmt(p.factors[f.key])}</td>`).join("")
      + study.responses.map((r) => `<td class="num">${p.predictions[r].toFixed(2)}</td>`).join("")
      + `<td class="num">${p.desirability === undefined ? "–" : p.desirability.toFixed(3)}</td></tr>`;
  });
  $("study-table").innerHTML = `<thead><tr>${head.map((h) => `<th>${esc(h)}</th>`).join("")}</tr></thead><tbody>${rows.join("")}</tbody>`;
}

// ---------------------------------------------------------------- Save and Build

async function post(url, body) {
  const response = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" },
                                      body: JSON.stringify(body) });
  const data = await response.json();
  return { ok: response.ok, data };
}

function request() {
  return { values: currentValues(), name: $("name").value, force: $("replace").checked };
}

async function save() {
  const { ok, data } = await post("/api/save", request());
  $("action-result").innerHTML = ok ? `<p id="saved">Saved <code>${esc(data.path)}</code>.</p>`
    : `<div class="error" id="action-error">${esc(data.error)}</div>`;
}

async function buildFolder() {
  const button = $("build-folder");
  button.disabled = true;
  $("action-result").innerHTML = "<p>writing the build folder (build, review, files)…</p>";
  try {
    const { ok, data } = await post("/api/build-folder", request());
    $("action-result").innerHTML = ok
      ? `<p id="built">Wrote <code>${esc(data.folder)}/</code> in ${data.seconds.toFixed(1)} s.</p><p class="links">`
        + `<a href="${data.step}">STEP assembly</a><a href="${data.stl_zip}">STL files (zip)</a>`
        + `<a href="${data.review}" target="_blank">review page</a><a href="${data.report}">report.json</a></p>`
      : `<div class="error" id="action-error">${esc(data.error)}</div>`;
  } finally {
    button.disabled = false;
  }
}

connect();
