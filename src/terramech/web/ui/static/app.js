/* terramech browser pages: a little vanilla JavaScript over the JSON API (/api). */
"use strict";
const $ = (sel, root) => (root || document).querySelector(sel);
const $$ = (sel, root) => Array.from((root || document).querySelectorAll(sel));
const TOKEN_KEY = "terramech-token";
const store = {
  get(k) { try { return JSON.parse(localStorage.getItem("tm." + k)); } catch (e) { return null; } },
  set(k, v) { localStorage.setItem("tm." + k, JSON.stringify(v)); },
};

/* ------------------------------------------------------------------ API and token */
function askToken() {
  const form = $("#token-form");
  form.hidden = false;
  $("#token-input").focus();
  return new Promise((resolve) => {
    form.onsubmit = (ev) => {
      ev.preventDefault();
      sessionStorage.setItem(TOKEN_KEY, $("#token-input").value.trim());
      form.hidden = true;
      resolve();
    };
  });
}

async function api(method, path, body, retry) {
  const headers = { Accept: "application/json" };
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (token) headers.Authorization = "Bearer " + token;
  if (body !== undefined) headers["Content-Type"] = "application/json";
  let res;
  try {
    res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  } catch (e) {
    return { ok: false, status: 0, data: { detail: "the server does not answer (is terramech serve still running?)" } };
  }
  if (res.status === 401 && retry !== false) {
    await askToken();
    return api(method, path, body, false);
  }
  let data = null;
  try { data = await res.json(); } catch (e) { data = { detail: res.statusText }; }
  return { ok: res.ok, status: res.status, data, headers: res.headers };
}

function status(text) { const s = $("#status"); if (s) s.textContent = text || ""; }

/* errors of a 422 next to their field; the whole message under the form */
function clearErrors(root) {
  $$(".err", root).forEach((e) => (e.textContent = ""));
  $$(".invalid", root).forEach((e) => e.classList.remove("invalid"));
  const fe = $("#form-error"); if (fe) fe.textContent = "";
}
function fieldBox(root, name) {
  if (!name) return null;
  const parts = name.split(".");
  for (let i = 0; i < parts.length; i++) {
    const f = parts.slice(i).join(".");
    const box = $(`[data-field="${CSS.escape(f)}"]`, root) || $(`[data-field="${CSS.escape(parts[i])}"]`, root);
    if (box) return box;
  }
  return null;
}
function showErrors(res, root) {
  root = root || document;
  clearErrors(root);
  const data = res.data || {};
  let placed = false;
  for (const e of data.errors || []) {
    const box = fieldBox(root, e.field);
    if (box) { box.classList.add("invalid"); $(".err", box).textContent = e.message; placed = true; }
  }
  if (!placed && typeof data.detail === "string") {
    // a library message starts with the parameter it names ("slip must be <= 1 ...")
    const first = data.detail.split(/[\s:=]/)[0];
    const box = fieldBox(root, first);
    if (box) { box.classList.add("invalid"); $(".err", box).textContent = data.detail; }
  }
  const fe = $("#form-error");
  const detail = typeof data.detail === "string" ? data.detail : JSON.stringify(data.detail);
  if (fe) fe.textContent = `Not computed (${res.status}): ${detail}`;
  status("");
}

/* the Robot and Ballast pages list the newest KIND_RUNS runs of their kind; the rest are
   found on the Results page (search, pages) */
const KIND_RUNS = 20;
function moreRuns(w, r, kind) {
  const total = Number(r.headers.get("X-Total-Count") || r.data.length);
  if (total > r.data.length)
    w.append(el("p", { class: "hint" }, `The newest ${r.data.length} of ${total} saved ${kind} runs; `,
      el("a", { href: "/results", text: "the Results page" }), " searches and pages them all."));
}
/* the request body, saved as a run when `save` says so (default: the "Save as a run"
   checkbox), with the optional name of the run it saves (run_name) */
function withSave(body, save) {
  const check = $("#save-check");
  if (!(save ?? (check !== null && check.checked))) return body;
  const name = ($("#run-name") || { value: "" }).value.trim();
  return name ? { ...body, save: true, run_name: name } : { ...body, save: true };
}
function initSaveName() {
  const check = $("#save-check"), name = $("#run-name");
  if (!check || !name) return;
  const show = () => { name.hidden = !check.checked; };
  check.addEventListener("change", () => { show(); if (check.checked) name.focus(); });
  show();
}
async function busy(button, work) {
  button.disabled = true;
  try { return await work(); } finally { button.disabled = false; }
}

/* ------------------------------------------------------------------ values, tables, downloads */
const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;
function parseValue(text) {
  const t = String(text).trim();
  if (t === "") return undefined;
  return NUMBER.test(t) ? Number(t) : t;
}
function fmt(v) {
  if (v === null || v === undefined) return "";
  if (typeof v === "number") {
    if (!isFinite(v)) return String(v);
    if (v !== 0 && (Math.abs(v) >= 1e6 || Math.abs(v) < 1e-3)) return v.toExponential(4);
    return String(Number(v.toPrecision(6)));
  }
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (typeof v === "object") return JSON.stringify(v);
  return String(v);
}
function el(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v; else if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v); else e.setAttribute(k, v);
  }
  for (const k of kids) if (k !== null && k !== undefined) e.append(k);
  return e;
}
/* a table of rows (objects); columns: [[key, label, unit]] */
function table(rows, columns, opts) {
  opts = opts || {};
  const head = el("tr", {}, ...columns.map(([k, label, unit]) =>
    el("th", { class: opts.text && opts.text.includes(k) ? "text" : "" }, label, unit ? el("span", { class: "u", text: unit }) : null)));
  const body = rows.map((r, i) => el("tr", {}, ...columns.map(([k]) => {
    if (opts.cell) { const c = opts.cell(r, k, i); if (c) return c; }
    return el("td", { class: opts.text && opts.text.includes(k) ? "text" : "", text: fmt(r[k]) });
  })));
  return el("table", {}, el("thead", {}, head), el("tbody", {}, ...body));
}
/* columns of equal shape (1D or 2D) -> rows */
function flatten(values) { return Array.isArray(values) ? values.flat(Infinity) : [values]; }
function dataRows(data) {
  const keys = Object.keys(data);
  const cols = keys.map((k) => flatten(data[k]));
  const n = Math.max(0, ...cols.map((c) => c.length));
  const rows = [];
  for (let i = 0; i < n; i++) { const r = {}; keys.forEach((k, j) => (r[k] = cols[j][i])); rows.push(r); }
  return rows;
}
function download(name, text, type) {
  const a = el("a", { href: URL.createObjectURL(new Blob([text], { type })), download: name });
  document.body.append(a); a.click(); a.remove();
}
function toCSV(data, units) {
  const keys = Object.keys(data);
  const rows = dataRows(data);
  const head = keys.map((k) => (units && units[k] ? `${k} [${units[k]}]` : k)).join(",");
  return [head, ...rows.map((r) => keys.map((k) => r[k]).join(","))].join("\n") + "\n";
}
function pngButton(button, div, name) {
  button.addEventListener("click", () => {
    if (!div.data) { status("Plot something first."); return; }
    Plotly.downloadImage(div, { format: "png", filename: name, width: 1200, height: 700 });
  });
}

/* the result of a run kept for the Results and Graphs sheets */
function resultTable(result) {
  if (!result) return null;
  if (result.kind === "sweep") return { data: result.response.sweep.data, units: result.response.sweep.units, x: "drawbar_force" };
  const curve = result.response.curve || result.response;
  return { data: curve.data, units: curve.units, x: "slip" };
}
const ENDPOINTS = { curve: "/api/curve", sweep: "/api/tractor/sweep" };

/* ------------------------------------------------------------------ plots */
const LABELS = { slip: "slip", net_traction: "net traction", gross_traction: "gross traction", motion_resistance: "motion resistance",
  tractive_efficiency: "tractive efficiency", sinkage: "sinkage", torque: "torque", drawbar_force: "drawbar force",
  drawbar_power: "drawbar power", rear_slip: "rear slip", front_slip: "front slip", speed: "speed", fuel_rate: "fuel rate" };
const label = (k, units) => (LABELS[k] || k.replace(/_/g, " ")) + (units && units[k] ? ` [${units[k]}]` : "");

const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];
/* one panel per variable, shared horizontal axis; several loads: one line each */
function plotPanels(div, data, units, x, ys, title) {
  const traces = [];
  const twoD = Array.isArray(data[x]) && Array.isArray(data[x][0]);
  ys.forEach((y, i) => {
    const axis = i === 0 ? "" : String(i + 1);
    const lines = twoD ? data[x].map((_, j) => [data[x][j], data[y][j], data.load ? `${fmt(data.load[j][0])} N` : `#${j + 1}`])
                       : [[data[x], data[y], ""]];
    lines.forEach(([xs, vs, name], j) => traces.push({
      x: xs, y: vs, mode: "lines+markers", name: name ? `load ${name}` : LABELS[y] || y,
      xaxis: "x" + axis, yaxis: "y" + axis, legendgroup: name || y,
      line: { width: 2, color: PALETTE[(twoD ? j : i) % PALETTE.length] }, marker: { size: 5, color: PALETTE[(twoD ? j : i) % PALETTE.length] },
      showlegend: twoD ? i === 0 : false,
      hovertemplate: `${label(x, units)} %{x}<br>${label(y, units)} %{y}<extra>${name}</extra>`,
    }));
  });
  const n = ys.length;
  const layout = { title: { text: title || "", font: { size: 16 } }, margin: { l: 80, r: 20, t: (title ? 50 : 20) + (twoD ? 30 : 0), b: 60 },
    height: Math.max(380, 260 * n), showlegend: twoD, legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" },
    grid: { rows: n, columns: 1, pattern: "independent", roworder: "top to bottom" } };
  ys.forEach((y, i) => {
    const a = i === 0 ? "" : String(i + 1);
    layout["yaxis" + a] = { title: { text: label(y, units) }, zeroline: true };
    layout["xaxis" + a] = { title: { text: i === n - 1 ? label(x, units) : "" }, matches: i ? "x" : undefined };
  });
  Plotly.react(div, traces, layout, { responsive: true, displaylogo: false });
}

/* ------------------------------------------------------------------ schema-driven forms */
let OPENAPI = null;
async function schemaOf(name) {
  if (!OPENAPI) { const r = await fetch("/openapi.json"); OPENAPI = await r.json(); }
  return OPENAPI.components.schemas[name];
}
function unitOf(desc) { const m = /\[([^\]]+)\]/.exec(desc || ""); return m ? m[1] : ""; }
function describe(prop) {
  const variants = prop.anyOf || [prop];
  const types = variants.map((v) => v.type || (v.$ref ? "object" : ""));
  const en = variants.find((v) => v.enum);
  return { types, enum: en ? en.enum : null, complex: types.every((t) => ["object", "array", "null"].includes(t)) };
}
function buildForm(form, schema) {
  form.innerHTML = "";
  const required = new Set(schema.required || []);
  const entries = Object.entries(schema.properties);
  entries.sort(([a], [b]) => (b === "name") - (a === "name"));  // the name first
  for (const [key, prop] of entries) {
    const d = describe(prop);
    const unit = unitOf(prop.description);
    let input;
    if (d.enum) {
      input = el("select", { name: key }, el("option", { value: "", text: "(default)" }), ...d.enum.map((v) => el("option", { value: v, text: v })));
    } else if (d.complex) {
      input = el("textarea", { name: key, rows: "3", spellcheck: "false", "data-json": "1" });
    } else if (d.types.includes("boolean")) {
      input = el("select", { name: key }, el("option", { value: "", text: "(default)" }), el("option", { value: "true", text: "yes" }), el("option", { value: "false", text: "no" }));
    } else {
      input = el("input", { name: key, inputmode: d.types.includes("string") && !d.types.includes("number") ? "text" : "decimal", autocomplete: "off" });
      if (prop.default !== undefined && prop.default !== null) input.placeholder = `default ${fmt(prop.default)}`;  // what a blank field takes
    }
    const nice = key.replace(/_/g, " ");
    const box = el("label", { "data-field": key, class: d.complex ? "wide" : "", title: prop.description || "" },
      nice + (required.has(key) ? " *" : ""),
      unit && !d.complex ? el("span", { class: "in" }, input, el("span", { class: "unit", text: unit, title: unit })) : input,
      el("span", { class: "desc", text: (prop.description || "").replace(/\s*\[[^\]]+\]/, "") }),
      el("span", { class: "err" }));
    form.append(box);
  }
}
function fillForm(form, data) {
  for (const input of $$("[name]", form)) {
    const v = data ? data[input.name] : undefined;
    if (input.dataset.json) input.value = v === undefined || v === null ? "" : JSON.stringify(v);
    else {
      if (input.tagName === "SELECT" && v !== undefined && v !== null && !$$("option", input).some((o) => o.value === String(v)))
        input.append(el("option", { value: String(v), text: String(v) }));
      input.value = v === undefined || v === null ? "" : String(v);
    }
  }
}
function readForm(form) {
  const out = {};
  for (const input of $$("[name]", form)) {
    const t = input.value.trim();
    if (t === "") continue;
    if (input.dataset.json) {
      try { out[input.name] = JSON.parse(t); } catch (e) { throw { field: input.name, message: `${input.name}: not valid JSON (${e.message})` }; }
    } else if (input.tagName === "SELECT" && (t === "true" || t === "false")) out[input.name] = t === "true";
    else out[input.name] = input.tagName === "SELECT" ? t : parseValue(t);
  }
  return out;
}
function localError(err) {
  if (!err || !err.field) throw err;
  showErrors({ status: "input", data: { detail: err.message, errors: [err] } });
}

/* ------------------------------------------------------------------ Soils, Tyres, Tractor */
async function initLibrary(section) {
  const kind = section.dataset.library, noun = section.dataset.noun;
  const form = $("#editor");
  buildForm(form, await schemaOf(section.dataset.schema));
  if (kind === "tractors") await tyreSelects(form, ["front_tyre", "rear_tyre"], "(choose a tyre)");
  let current = null;
  const catalogue = await api("GET", `/api/catalogue/${kind}`);
  if (!catalogue.ok) { showErrors(catalogue); return; }
  const sel = $("#catalogue-select");
  for (const c of catalogue.data) sel.append(el("option", { value: c.id, text: `${c.name || c.id} (${c.id})` }));
  const showSource = () => { const c = catalogue.data.find((x) => x.id === sel.value); $("#catalogue-source").textContent = c && c.source ? "Source: " + c.source : ""; };
  sel.addEventListener("change", showSource); showSource();

  function open(rec) {
    current = rec; clearErrors(form);
    fillForm(form, rec ? rec.data : null);
    $("#editor-title").textContent = rec ? `Edit ${noun}: ${rec.name || rec.id}` : `New ${noun}`;
    $("#delete-button").hidden = !rec;
    $$("#records tr").forEach((tr) => tr.classList.toggle("selected", !!rec && tr.dataset.id === rec.id));
    if (rec) store.set(noun, rec.id);
  }
  async function list(selectId) {
    const r = await api("GET", `/api/${kind}`);
    if (!r.ok) { showErrors(r); return; }
    const wrap = $("#records"); wrap.innerHTML = "";
    if (!r.data.length) { wrap.append(el("p", { class: "hint", text: `No ${kind} saved yet: copy one from the catalogue or make a new one.` })); open(null); return; }
    const t = table(r.data, [["name", "name"], ["updated_at", "saved"], ["open", ""]], {
      text: ["name"],
      cell: (rec, k) => (k === "open" ? el("td", {}, el("button", { type: "button", class: "secondary", text: "Edit", onclick: () => open(rec) }))
        : k === "updated_at" ? el("td", { class: "text", text: rec.updated_at.slice(0, 16).replace("T", " ") }) : null),
    });
    $$("tbody tr", t).forEach((tr, i) => (tr.dataset.id = r.data[i].id));
    wrap.append(t);
    const pick = r.data.find((x) => x.id === (selectId || (current && current.id) || store.get(noun)));
    open(pick || null);
  }
  $("#copy-button").addEventListener("click", (ev) => busy(ev.target, async () => {
    const r = await api("POST", `/api/${kind}?copy_from=${encodeURIComponent(sel.value)}`);
    if (!r.ok) { showErrors(r); return; }
    await list(r.data.id);
    status(`Copied ${sel.value} into your ${kind}: edit it below and save.`);
  }));
  $("#new-button").addEventListener("click", () => open(null));
  $("#save-button").addEventListener("click", (ev) => busy(ev.target, async () => {
    let body; try { body = readForm(form); } catch (e) { localError(e); return; }
    const r = current ? await api("PUT", `/api/${kind}/${current.id}`, body) : await api("POST", `/api/${kind}`, body);
    if (!r.ok) { showErrors(r, form); return; }
    clearErrors(form);
    await list(r.data.id);
    status(`Saved ${noun} ${body.name || ""}.`);
  }));
  $("#delete-button").addEventListener("click", (ev) => busy(ev.target, async () => {
    if (!current || !confirm(`Delete ${current.name || current.id}?`)) return;
    const r = await api("DELETE", `/api/${kind}/${current.id}`);
    if (!r.ok) { showErrors(r); return; }
    current = null; await list(); status("Deleted.");
  }));
  await list();
}

/* ------------------------------------------------------------------ shared pickers */
/* a tractor's tyres: my tyres ("user:<id>") and the catalogue's, as selects in place of inputs */
async function tyreSelects(root, names, blank) {
  const groups = [["My tyres", (await mine("tyres")).map(([id, text]) => ["user:" + id, text])], ["Catalogue tyres", await cat("tyres")]];
  for (const name of names) {
    let sel = $(`[name=${name}]`, root);
    if (!sel) continue;
    if (sel.tagName !== "SELECT") { const s2 = el("select", { name }); sel.replaceWith(s2); sel = s2; }
    sel.innerHTML = "";
    if (blank !== undefined) sel.append(el("option", { value: "", text: blank }));
    for (const [title, items] of groups) {
      if (!items.length) continue;
      const g = el("optgroup", { label: title });
      for (const [value, text] of items) g.append(el("option", { value, text }));
      sel.append(g);
    }
  }
}
async function fillPicker(sel, groups, keep) {
  sel.innerHTML = "";
  for (const [title, items] of groups) {
    if (!items.length) continue;
    const g = el("optgroup", { label: title });
    for (const [value, text] of items) g.append(el("option", { value, text }));
    sel.append(g);
  }
  if (keep && $$("option", sel).some((o) => o.value === keep)) sel.value = keep;
}
async function mine(kind) { const r = await api("GET", `/api/${kind}`); return r.ok ? r.data.map((x) => [x.id, `${x.name || "(no name)"} (mine)`]) : []; }
async function cat(kind) { const r = await api("GET", `/api/catalogue/${kind}`); return r.ok ? r.data.map((x) => [x.id, x.name || x.id]) : []; }

/* ------------------------------------------------------------------ Prediction (drawbar sweep) */
async function initPrediction() {
  const sel = $("#tractor-select");
  await fillPicker(sel, [["My tractors", await mine("tractors")], ["Catalogue", await cat("tractors")]], store.get("tractor"));
  const form = $("#sweep-form");
  await tyreSelects(form, ["front_tyre", "rear_tyre"], "(the tractor's)");
  const last = store.get("result");
  if (last && last.kind === "sweep") fillForm(form, last.request);
  if (last && last.kind === "sweep" && last.request.tractor_id) sel.value = last.request.tractor_id;
  $("#run-sweep").addEventListener("click", (ev) => busy(ev.target, async () => {
    const body = readForm(form);
    status("Computing the drawbar sweep…");
    const r = await api("POST", "/api/tractor/sweep", body);
    if (!r.ok) { showErrors(r, form); return; }
    clearErrors(form);
    store.set("result", { kind: "sweep", request: body, response: r.data });
    store.set("sweep-case", body);
    showSweepSummary(r.data);
    status(`Done: ${flatten(r.data.sweep.data.drawbar_force).length} drawbar forces. See them on the Results and Graphs sheets.`);
  }));
  if (last && last.kind === "sweep") showSweepSummary(last.response);
}
const LIMIT_UNITS = { slip_limit: "-", available_axle_power: "W", min_front_load: "N", max_drawbar_force: "N", rear_slip_at_max: "-" };
function showSweepSummary(res) {
  $("#summary-card").hidden = false;
  const rows = [...(res.tyres ? [["tyres", `front ${res.tyres.front}, rear ${res.tyres.rear}`]] : []), ["stopped by", res.stop_reason], ["why", res.stop_detail], ["cone index (front)", fmt(res.cone_index) + " Pa"],
    ["cone index (rear)", fmt(res.rear_cone_index) + " Pa"], ...Object.entries(res.limits || {}).map(([k, v]) => [k.replace(/_/g, " "), fmt(v) + (LIMIT_UNITS[k] ? " " + LIMIT_UNITS[k] : "")])];
  const w = $("#summary"); w.innerHTML = "";
  w.append(table(rows.map(([a, b]) => ({ a, b })), [["a", "quantity"], ["b", "value"]], { text: ["a", "b"] }));
  if (res.assumptions) w.append(el("ul", { class: "hint" }, ...[].concat(res.assumptions).map((t) => el("li", { text: typeof t === "string" ? t : JSON.stringify(t) }))));
}

/* ------------------------------------------------------------------ Results */
const INPUT_UNITS = { load: "N", slip: "-", cone_index: "Pa", rear_cone_index: "Pa", start: "N", step: "N", max_force: "N", adjustment_factor: "-" };
function initResults() {
  const form = $("#inputs");
  let result = store.get("result");
  function render() {
    form.innerHTML = ""; $("#data-table").innerHTML = "";
    ["#rerun", "#save-run", "#download-csv", "#download-json"].forEach((b) => ($(b).hidden = !result));
    if (!result) {
      $("#result-kind").textContent = "";
      $("#data-table").append(el("p", { class: "hint", text: "No result yet: run a prediction on the Prediction or Curve sheet, or open a saved run below." }));
      return;
    }
    $("#result-kind").textContent = result.kind === "sweep" ? "(drawbar sweep)" : `(${result.request.model} curve)`;
    for (const [k, v] of Object.entries(result.request)) {
      if (k === "save" || k === "measurement_id") continue;  // a saved run's inputs hold save
      const complex = typeof v === "object" && v !== null;
      const input = complex ? el("textarea", { name: k, rows: "2", "data-json": "1", spellcheck: "false" }) : el("input", { name: k, autocomplete: "off" });
      input.value = complex ? JSON.stringify(v) : String(v);
      const unit = INPUT_UNITS[k];
      form.append(el("label", { "data-field": k, class: complex ? "wide" : "" }, k.replace(/_/g, " "),
        unit && !complex ? el("span", { class: "in" }, input, el("span", { class: "unit", text: unit })) : input, el("span", { class: "err" })));
    }
    const t = resultTable(result);
    const rows = dataRows(t.data);
    const cols = Object.keys(t.data).map((k) => [k, k.replace(/_/g, " "), t.units[k] || ""]);
    const editable = result.kind === "curve" && !(Array.isArray(t.data.slip[0]));
    const tab = table(rows, cols, {
      cell: (r, k, i) => (editable && k === "slip" ? el("td", {}, el("input", { class: "slip-cell", value: String(r.slip), inputmode: "decimal", "aria-label": `slip ${i + 1}` })) : null),
    });
    $("#data-table").append(editable ? el("p", { class: "hint", text: "The slip column is editable: change a slip and re-run." }) : "", tab);
    $("#save-run").hidden = $("#run-name").hidden = result.kind !== "curve";
  }
  async function rerun(save) {
    let body; try { body = readForm(form); } catch (e) { localError(e); return; }
    const cells = $$(".slip-cell");
    if (cells.length) {
      const slips = cells.map((c) => parseValue(c.value));
      const orig = flatten(resultTable(result).data.slip);
      if (slips.some((s, i) => s !== orig[i])) body.slip = slips.filter((s) => s !== undefined);
    }
    status("Computing…");
    const r = await api("POST", ENDPOINTS[result.kind], withSave(body, save));
    if (!r.ok) { showErrors(r, form); return; }
    result = { kind: result.kind, request: body, response: r.data };
    store.set("result", result); render();
    const rid = r.headers.get("X-Run-Id");
    status(rid ? `Re-run and saved as run ${rid}.` : "Re-run: the table below is the new result.");
    if (rid) listRuns();
  }
  $("#rerun").addEventListener("click", (ev) => busy(ev.target, () => rerun(false)));
  $("#save-run").addEventListener("click", (ev) => busy(ev.target, () => rerun(true)));
  $("#download-csv").addEventListener("click", () => { const t = resultTable(result); if (t) download("terramech-result.csv", toCSV(t.data, t.units), "text/csv"); });
  $("#download-json").addEventListener("click", () => { if (result) download("terramech-result.json", JSON.stringify(result, null, 2), "application/json"); });
  /* the saved runs: searched by name, filtered by kind, PAGE at a time, renamed in place */
  const PAGE = 10;
  let offset = 0, searchTimer = null;
  const q = $("#runs-q"), kindSel = $("#runs-kind");
  q.addEventListener("input", () => { clearTimeout(searchTimer); searchTimer = setTimeout(() => { offset = 0; listRuns(); }, 300); });
  q.addEventListener("keydown", (ev) => { if (ev.key === "Enter") { ev.preventDefault(); clearTimeout(searchTimer); offset = 0; listRuns(); } });
  kindSel.addEventListener("change", () => { offset = 0; listRuns(); });
  $("#runs-prev").addEventListener("click", () => { offset = Math.max(0, offset - PAGE); listRuns(); });
  $("#runs-next").addEventListener("click", () => { offset += PAGE; listRuns(); });
  async function listRuns() {
    const params = new URLSearchParams({ limit: String(PAGE), offset: String(offset) });
    if (q.value.trim()) params.set("q", q.value.trim());
    if (kindSel.value) params.set("kind", kindSel.value);
    const r = await api("GET", `/api/runs?${params}`);
    const w = $("#runs"); w.innerHTML = "";
    if (!r.ok) { showErrors(r); return; }
    const total = Number(r.headers.get("X-Total-Count") || r.data.length);
    if (!r.data.length && total && offset) { offset = Math.max(0, (Math.ceil(total / PAGE) - 1) * PAGE); return listRuns(); }  // the last page emptied
    const pages = Math.max(1, Math.ceil(total / PAGE)), pageNo = Math.floor(offset / PAGE) + 1;
    $("#runs-prev").disabled = offset === 0;
    $("#runs-next").disabled = offset + PAGE >= total;
    $("#runs-page").textContent = total ? `Page ${pageNo} of ${pages} · runs ${offset + 1}-${offset + r.data.length} of ${total}` : "";
    if (!r.data.length) {
      w.append(el("p", { class: "hint", text: q.value.trim() || kindSel.value ? "No saved run matches this search." : "No saved runs yet (tick 'Save as a run' on the Curve sheet, or 'Save as a run' above)." }));
      return;
    }
    w.append(table(r.data, [["name", "name"], ["created_at", "saved (UTC)"], ["kind", "kind"], ["model", "model"], ["open", ""]], {
      text: ["name", "created_at", "kind", "model"],
      cell: (run, k) => (k === "open" ? el("td", { class: "text" },
          el("button", { type: "button", class: "secondary", text: "Open", "data-act": "open", onclick: () => openRun(run.id) }), " ",
          el("button", { type: "button", class: "secondary", text: "Rename", "data-act": "rename", onclick: (ev) => renameRun(run, ev.target.closest("tr")) }))
        : k === "name" ? el("td", { class: "text run-name" }, el("b", { text: run.name || "(no name)" }), run.note ? el("span", { class: "desc", text: run.note }) : null)
        : k === "model" ? el("td", { class: "text", text: (run.inputs && (run.inputs.model || run.inputs.models || (run.inputs.case && run.inputs.case.model))) || "" })
        : k === "created_at" ? el("td", { class: "text", text: run.created_at.slice(0, 19).replace("T", " ") }) : null),
    }));
  }
  function renameRun(run, tr) {
    const td = $(".run-name", tr);
    const name = el("input", { name: "name", value: run.name || "", maxlength: "200", autocomplete: "off", "aria-label": "new name of the run" });
    const note = el("input", { name: "note", value: run.note || "", maxlength: "10000", autocomplete: "off", placeholder: "note (optional)", "aria-label": "note on the run" });
    const err = el("span", { class: "err" });
    const save = async () => {
      const r = await api("PATCH", `/api/runs/${run.id}`, { name: name.value, note: note.value });
      if (!r.ok) {
        const e = (r.data.errors || [])[0];
        err.textContent = e ? e.message.replace(/^name = '\s*'.*/, "the name must not be empty") : r.data.detail;
        name.classList.add("invalid"); name.focus(); return;
      }
      status(`Renamed the run to “${r.data.name}”.`); listRuns();
    };
    for (const input of [name, note]) input.addEventListener("keydown", (ev) => { if (ev.key === "Enter") { ev.preventDefault(); save(); } else if (ev.key === "Escape") listRuns(); });
    td.replaceChildren(el("span", { class: "rename" }, name, note,
      el("span", { class: "row" }, el("button", { type: "button", text: "Save the name", "data-act": "save-name", onclick: (ev) => busy(ev.target, save) }),
        el("button", { type: "button", class: "secondary", text: "Cancel", onclick: () => listRuns() })), err));
    name.focus(); name.select();
  }
  async function openRun(id) {
    const r = await api("GET", `/api/runs/${id}`);
    if (!r.ok) { showErrors(r); return; }
    if (r.data.kind === "ballast" || r.data.kind === "robot") { location.href = `/${r.data.kind}?run=${encodeURIComponent(id)}`; return; }
    if (r.data.kind !== "curve") {
      const where = { simulate: "the Jobs page", uncertainty: "the Jobs page", sweep: "the Jobs page" }[r.data.kind];
      status(`A ${r.data.kind} run: ${where ? "open it on " + where : "download it as JSON from the API"} (/api/runs/${id}).`); return;
    }
    result = { kind: "curve", request: r.data.inputs, response: r.data.result };
    store.set("result", result); render(); status(`Opened run ${id} (terramech ${r.data.terramech_version}).`);
  }
  render(); listRuns();
}

/* ------------------------------------------------------------------ Graphs */
function initGraphs() {
  const result = store.get("result");
  const t = resultTable(result);
  const div = $("#plot");
  pngButton($("#download-png"), div, "terramech-graph");
  if (!t) { $("#form-error").textContent = "No result yet: run a prediction on the Prediction or Curve sheet first."; return; }
  const keys = Object.keys(t.data).filter((k) => typeof flatten(t.data[k])[0] === "number");
  const xs = $("#x-select"), ys = $("#y-select");
  for (const k of keys) { xs.append(el("option", { value: k, text: label(k, t.units) })); ys.append(el("option", { value: k, text: label(k, t.units) })); }
  xs.value = t.x;
  const chosen = store.get("graph-y") || (result.kind === "sweep" ? ["rear_slip", "tractive_efficiency"] : ["net_traction", "tractive_efficiency"]);
  $$("option", ys).forEach((o) => (o.selected = chosen.includes(o.value)));
  if (!$$("option", ys).some((o) => o.selected) && ys.options.length > 1) ys.options[1].selected = true;
  const draw = () => {
    const y = $$("option", ys).filter((o) => o.selected).map((o) => o.value);
    if (!y.length) { $("#form-error").textContent = "Choose at least one variable for the vertical axis."; return; }
    $("#form-error").textContent = ""; store.set("graph-y", y);
    plotPanels(div, t.data, t.units, xs.value, y, result.kind === "sweep" ? `Drawbar sweep: ${result.request.tractor_id || ""}` : `${result.request.model}`);
  };
  $("#plot-button").addEventListener("click", draw);
  draw();
}

/* ------------------------------------------------------------------ Curve */
const DEFAULT_CASE = { model: "wong_reece", soil_id: "shibly2005-dry-sand", gear: { kind: "rigid_wheel", radius: 0.5, width: 0.3 }, load: 4000, slip: "-0.2:0.8:0.05", options: {} };
function curveBody(form) {
  const f = readForm(form);
  const body = { model: f.model, soil_id: f.soil_id, options: f.options || {} };
  if (f.gear_id) body.gear_id = f.gear_id; else body.gear = { kind: "rigid_wheel", radius: f.radius, width: f.width };
  const loads = String($("[name=load]", form).value).split(",").map(parseValue).filter((v) => v !== undefined);
  body.load = loads.length === 1 ? loads[0] : loads;
  body.slip = `${f.slip_from}:${f.slip_to}:${f.slip_step}`;
  return body;
}
async function initCurve() {
  const form = $("#curve-form");
  const last = store.get("curve-case") || DEFAULT_CASE;
  const models = await api("GET", "/api/models");
  if (!models.ok) { showErrors(models); return; }
  const msel = $("#model-select");
  for (const m of models.data) msel.append(el("option", { value: m.name, text: `${m.name} (${m.family})` }));
  await fillPicker($("#soil-select"), [["My soils", await mine("soils")], ["Catalogue soils", await cat("soils")],
    ["Catalogue rigid surfaces (rigid_on_rigid, flexible_on_rigid)", (await cat("surfaces")).map(([id, t]) => [id, `${t} (${id})`])]], last.soil_id);
  await fillPicker($("#gear-select"), [["Rigid wheel", [["", "rigid wheel: radius and width below"]]], ["My tyres", await mine("tyres")],
    ["Catalogue tyres", await cat("tyres")], ["Catalogue wheels", await cat("wheels")]], last.gear_id || "");
  msel.value = last.model;
  const gear = last.gear || {};
  $("[name=radius]").value = gear.radius !== undefined ? gear.radius : 0.5;
  $("[name=width]").value = gear.width !== undefined ? gear.width : 0.3;
  $("[name=load]").value = [].concat(last.load).join(", ");
  if (typeof last.slip === "string") { const [a, b, c] = last.slip.split(":"); $("[name=slip_from]").value = a; $("[name=slip_to]").value = b; $("[name=slip_step]").value = c; }
  $("[name=options]").value = JSON.stringify(last.options || {});
  const note = () => {
    const m = models.data.find((x) => x.name === msel.value);
    const opts = Object.entries(m.options || {}).filter(([, v]) => v !== null).map(([k, v]) => `${k} = ${JSON.stringify(v)}`).join(", ");
    $("#model-note").textContent = `${m.summary ? m.summary + "." : ""}${opts ? " Options and their defaults: " + opts + "." : ""}${m.reference ? " Reference: " + m.reference : ""}`;
  };
  const rigid = () => $$(".rigid", form).forEach((l) => (l.hidden = $("#gear-select").value !== ""));
  msel.addEventListener("change", () => { $("[name=options]").value = "{}"; note(); });
  $("#gear-select").addEventListener("change", rigid);
  note(); rigid();
  const div = $("#plot"), ysel = $("#y-select");
  pngButton($("#download-png"), div, "terramech-curve");
  let curve = null;
  const draw = () => {
    if (!curve) return;
    const y = $$("option", ysel).filter((o) => o.selected).map((o) => o.value);
    store.set("curve-y", y);
    plotPanels(div, curve.data, curve.units, "slip", y.length ? y : ["net_traction"], `${curve.model}: ${curve.parameters.soil.name || curve.parameters.soil.id || "soil"}`);
  };
  ysel.addEventListener("change", draw);
  function show(c) {
    curve = c; ysel.innerHTML = "";
    const chosen = store.get("curve-y") || ["net_traction", "tractive_efficiency", "sinkage"];
    const order = ["net_traction", "tractive_efficiency", "sinkage", "torque", "gross_traction", "motion_resistance"];
    const keys = Object.keys(c.data).sort((a, b) => (order.indexOf(a) + 1 || 99) - (order.indexOf(b) + 1 || 99));
    for (const k of keys) if (k !== "slip" && typeof flatten(c.data[k])[0] === "number")
      ysel.append(el("option", { value: k, text: label(k, c.units), selected: chosen.includes(k) ? "" : undefined }));
    $$("option", ysel).forEach((o) => (o.selected = chosen.includes(o.value)));
    $("#notes").innerHTML = ""; (c.notes || []).forEach((t) => $("#notes").append(el("li", { text: t })));
    draw();
  }
  $("#download-csv").addEventListener("click", () => curve && download(`${curve.model}-curve.csv`, toCSV(curve.data, curve.units), "text/csv"));
  $("#download-json").addEventListener("click", () => curve && download(`${curve.model}-curve.json`, JSON.stringify(curve, null, 2), "application/json"));
  $("#run-curve").addEventListener("click", (ev) => busy(ev.target, async () => {
    let body; try { body = curveBody(form); } catch (e) { localError(e); return; }
    status(`Computing ${body.model}…`);
    const r = await api("POST", "/api/curve", withSave(body));
    if (!r.ok) { showErrors(r, form); return; }
    clearErrors(form);
    store.set("curve-case", body);
    store.set("result", { kind: "curve", request: body, response: r.data });
    const rid = r.headers.get("X-Run-Id");
    status(`Computed ${flatten(r.data.data.slip).length} points` + (rid ? `; saved as run ${rid}.` : "."));
    show(r.data);
  }));
  const prev = store.get("result");
  if (prev && prev.kind === "curve" && !prev.response.curve) show(prev.response);
}

/* ------------------------------------------------------------------ Test */
function parseCSV(text, need) {
  need = need || ["slip"];
  const lines = text.split(/\r?\n/).map((l) => l.trim()).filter((l) => l && !l.startsWith("#"));
  if (lines.length < 2) throw { field: "csv", message: "the CSV needs a header row and at least one row of numbers" };
  const sep = lines[0].includes(";") && !lines[0].includes(",") ? ";" : lines[0].includes("\t") ? "\t" : ",";
  const head = lines[0].split(sep).map((h) => h.trim().replace(/^"|"$/g, ""));
  const units = {};
  const names = head.map((h) => { const m = /^(.*?)\s*\[(.+)\]$/.exec(h); if (m) { units[m[1]] = m[2]; return m[1]; } return h; });
  const columns = Object.fromEntries(names.map((n) => [n, []]));
  lines.slice(1).forEach((line, i) => {
    const cells = line.split(sep);
    if (cells.length !== names.length) throw { field: "csv", message: `row ${i + 2} has ${cells.length} values, the header ${names.length}` };
    cells.forEach((c, j) => {
      const v = c.trim() === "" ? null : Number(c);
      if (v !== null && !isFinite(v)) throw { field: "csv", message: `row ${i + 2}, column ${names[j]}: ${JSON.stringify(c)} is not a number` };
      columns[names[j]].push(v);
    });
  });
  for (const n of need) if (!columns[n]) throw { field: "csv", message: `the CSV needs a '${n}' column (it has: ${names.join(", ")})` };
  return { columns, units };
}
const DEFAULT_SWEEP = { tractor_id: "mf5290-bias", cone_index: "1.2MPa", step: 500 };
function initTest() {
  const kase = store.get("curve-case") || DEFAULT_CASE;
  const sweepCase = store.get("sweep-case") || DEFAULT_SWEEP;
  const gear = kase.gear_id || `rigid wheel ${kase.gear.radius} m × ${kase.gear.width} m`;
  const mode = $("#compare-with");
  const note = () => {
    $("#prediction-note").textContent = mode.value === "sweep"
      ? `Prediction: the drawbar sweep of tractor ${sweepCase.tractor_id || "(given)"} at cone index ${sweepCase.cone_index}${sweepCase.rear_tyre || sweepCase.front_tyre ? ", with the tyres chosen there" : ""} (set on the Prediction sheet).`
      : `Prediction: ${kase.model} on ${kase.soil_id}, ${gear}, load ${[].concat(kase.load).map((v) => (typeof v === "number" ? `${v} N` : v)).join(", ")} (set on the Curve sheet).`;
  };
  mode.addEventListener("change", note);
  if (store.get("test-mode")) mode.value = store.get("test-mode");
  note();
  $("#csv-file").addEventListener("change", async (ev) => { const f = ev.target.files[0]; if (f) $("#csv-text").value = await f.text(); });
  let last = null;
  $("#download-json").addEventListener("click", () => last && download("terramech-test.json", JSON.stringify(last, null, 2), "application/json"));
  $("#compare-button").addEventListener("click", (ev) => busy(ev.target, async () => {
    clearErrors();
    const tractor = mode.value === "sweep";
    store.set("test-mode", mode.value);
    let parsed; try { parsed = parseCSV($("#csv-text").value, tractor ? ["rear_slip", "drawbar_force"] : ["slip"]); } catch (e) { if (e.field) { $("#form-error").textContent = "The CSV: " + e.message; return; } throw e; }
    const saved = await api("POST", "/api/measurements", { name: $("#measure-name").value || "measured", columns: parsed.columns, units: parsed.units });
    if (!saved.ok) { showErrors(saved); return; }
    if (tractor) {
      status("Computing the drawbar sweep and the statistics…");
      const r = await api("POST", "/api/tractor/sweep", { ...sweepCase, measurement_id: saved.data.id });
      if (!r.ok) { showErrors(r); return; }
      last = r.data; status(`Compared ${r.data.measured.n} measured points with the drawbar sweep of ${r.data.tractor}.`);
      showTractorStats(r.data);
      return;
    }
    const slips = parsed.columns.slip.filter((s) => s !== null);
    const lo = Math.min(...slips), hi = Math.max(...slips);
    const n = 41, slip = Array.from({ length: n }, (_, i) => lo + ((hi - lo) * i) / (n - 1));
    const body = { ...kase, slip, measurement_id: saved.data.id };
    if (parsed.columns.load) body.load = Array.from(new Set(parsed.columns.load.filter((v) => v !== null))).sort((a, b) => a - b);
    status("Computing the prediction and the statistics…");
    const r = await api("POST", "/api/curve", body);
    if (!r.ok) { showErrors(r); return; }
    last = r.data; status(`Compared ${slips.length} measured points with ${kase.model}.`);
    showStats(r.data);
  }));
}
function showStats(res) {
  $("#stats-card").hidden = false;
  const rows = Object.entries(res.measured).map(([q, m]) => ({
    quantity: `${q} [${m.unit}]`, unit: m.unit, n: m.n, mre: m.comparison.mean_relative_error, bias: m.comparison.mean_error, rmse: m.comparison.rmse,
    r2: m.comparison.r2, verdict: m.identity_test ? m.identity_test.verdict : m.note || "",
  }));
  const w = $("#stats"); w.innerHTML = "";
  w.append(table(rows, [["quantity", "quantity"], ["n", "points"], ["mre", "MRE", "-"], ["bias", "bias (mean error)", "quantity's unit"], ["rmse", "RMSE", "quantity's unit"],
    ["r2", "R²", "-"], ["verdict", "Leite & Oliveira identity test"]], { text: ["quantity", "verdict"] }));
  const traces = [];
  Object.entries(res.measured).forEach(([q, m], i) => {
    const axis = i ? String(i + 1) : "";
    traces.push({ x: m.slip, y: m.observed, mode: "markers", name: `${q} measured`, xaxis: "x" + axis, yaxis: "y" + axis, marker: { size: 9 } });
    traces.push({ x: m.slip, y: m.predicted, mode: "lines+markers", name: `${q} predicted`, xaxis: "x" + axis, yaxis: "y" + axis });
  });
  const n = Object.keys(res.measured).length;
  const layout = { height: Math.max(380, 300 * n), margin: { l: 80, r: 20, t: 50, b: 60 }, grid: { rows: n, columns: 1, pattern: "independent" }, legend: { orientation: "h", x: 0, y: 1.02, yanchor: "bottom" } };
  Object.entries(res.measured).forEach(([q, m], i) => { const a = i ? String(i + 1) : ""; layout["yaxis" + a] = { title: { text: `${q.replace(/_/g, " ")} [${m.unit}]` } }; layout["xaxis" + a] = { title: { text: "slip [-]" } }; });
  Plotly.react($("#plot"), traces, layout, { responsive: true, displaylogo: false });
}

function showTractorStats(res) {
  $("#stats-card").hidden = false;
  const m = res.measured, c = m.comparison, t = m.identity_test, k = m.calibrated_k;
  const w = $("#stats"); w.innerHTML = "";
  w.append(table([{ quantity: "drawbar_force [N]", n: m.n, mre: c.mean_relative_error, bias: c.mean_error, rmse: c.rmse, r2: c.r2, verdict: t.verdict }],
    [["quantity", "quantity"], ["n", "points"], ["mre", "MRE", "-"], ["bias", "bias (mean error)", "N"], ["rmse", "RMSE", "N"], ["r2", "R²", "-"], ["verdict", "Leite & Oliveira identity test"]],
    { text: ["quantity", "verdict"] }));
  w.append(el("p", { class: "hint", text: `Adjustment factor K fitted to these data: ${fmt(k.estimate)} ± ${fmt(k.std_error)} (95 %: ${fmt(k.ci95[0])} to ${fmt(k.ci95[1])}), RMSE ${fmt(k.rmse)} N; the prediction used K = ${fmt(res.adjustment_factor)}.${m.note ? " " + m.note + "." : ""}` }));
  const sw = res.sweep.data;
  Plotly.react($("#plot"), [
    { x: sw.rear_slip, y: sw.drawbar_force.map((v) => v / 1e3), mode: "lines", name: "drawbar sweep (predicted)", line: { color: "#1f77b4" } },
    { x: m.rear_slip, y: m.predicted.map((v) => v / 1e3), mode: "markers", name: "predicted at the measured slips", marker: { size: 8, symbol: "x", color: "#1f77b4" } },
    { x: m.rear_slip, y: m.observed.map((v) => v / 1e3), mode: "markers", name: "measured", marker: { size: 10, color: "#d62728" } },
  ], { height: 440, margin: { l: 80, r: 20, t: 50, b: 60 }, legend: { orientation: "h", x: 0, y: 1.02, yanchor: "bottom" },
    xaxis: { title: { text: "rear slip [-]" } }, yaxis: { title: { text: "drawbar force [kN]" } } }, { responsive: true, displaylogo: false });
}

/* ------------------------------------------------------------------ Compare */
async function casePickers(form, last) {
  await fillPicker($("#soil-select", form), [["My soils", await mine("soils")], ["Catalogue soils", await cat("soils")]], last.soil_id);
  await fillPicker($("#gear-select", form), [["Rigid wheel", [["", "rigid wheel: radius and width below"]]], ["My tyres", await mine("tyres")],
    ["Catalogue tyres", await cat("tyres")], ["Catalogue wheels", await cat("wheels")]], last.gear_id || "");
  const rigid = () => $$(".rigid", form).forEach((l) => (l.hidden = $("#gear-select", form).value !== ""));
  $("#gear-select", form).addEventListener("change", rigid); rigid();
}
function caseBody(form) {
  const f = readForm(form);
  const body = { soil_id: f.soil_id };
  if (f.gear_id) body.gear_id = f.gear_id; else body.gear = { kind: "rigid_wheel", radius: f.radius, width: f.width };
  if (f.load !== undefined) body.load = f.load;
  if (f.slip_from !== undefined) body.slip = `${f.slip_from}:${f.slip_to}:${f.slip_step}`;
  return body;
}
async function initCompare() {
  const form = $("#compare-form");
  const last = store.get("curve-case") || DEFAULT_CASE;
  const models = await api("GET", "/api/models");
  if (!models.ok) { showErrors(models); return; }
  for (const m of models.data) if (m.name !== "continuum") $("#models-select").append(el("option", { value: m.name, text: `${m.name} (${m.family})` }));
  await casePickers(form, last);
  const div = $("#plot"), ysel = $("#y-select");
  pngButton($("#download-png"), div, "terramech-compare");
  let res = null;
  $("#download-json").addEventListener("click", () => res && download("terramech-compare.json", JSON.stringify(res, null, 2), "application/json"));
  const draw = () => {
    const y = ysel.value;
    const traces = Object.entries(res.models).map(([name, c], i) => ({ x: flatten(c.data.slip), y: flatten(c.data[y]), mode: "lines+markers", name,
      line: { width: 2, color: PALETTE[i % PALETTE.length] }, marker: { size: 5, color: PALETTE[i % PALETTE.length] } }));
    const first = Object.values(res.models)[0];
    Plotly.react(div, traces, { title: { text: `${label(y, first.units)} of ${traces.length} model(s)`, font: { size: 16 } }, height: 460,
      margin: { l: 80, r: 20, t: 80, b: 60 }, legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" },
      xaxis: { title: { text: label("slip", first.units) } }, yaxis: { title: { text: label(y, first.units) } } }, { responsive: true, displaylogo: false });
  };
  ysel.addEventListener("change", draw);
  $("#run-compare").addEventListener("click", (ev) => busy(ev.target, async () => {
    let body; try { body = caseBody(form); } catch (e) { localError(e); return; }
    const chosen = $$("#models-select option:checked").map((o) => o.value);
    if (chosen.length) body.models = chosen;
    status("Computing the models…");
    const r = await api("POST", "/api/compare", body);
    if (!r.ok) { showErrors(r, form); return; }
    clearErrors(form); res = r.data;
    $("#plot-card").hidden = false;
    const keys = new Set();
    Object.values(res.models).forEach((c) => Object.keys(c.data).forEach((k) => { if (k !== "slip" && typeof flatten(c.data[k])[0] === "number") keys.add(k); }));
    const keep = ysel.value || "net_traction";
    ysel.innerHTML = "";
    const first = Object.values(res.models)[0];
    for (const k of keys) ysel.append(el("option", { value: k, text: label(k, first.units) }));
    ysel.value = keys.has(keep) ? keep : [...keys][0];
    const sk = Object.entries(res.skipped || {});
    $("#skipped").innerHTML = "";
    if (sk.length) $("#skipped").append(el("h2", { text: "Skipped" }), table(sk.map(([m, why]) => ({ m, why })), [["m", "model"], ["why", "why"]], { text: ["m", "why"] }));
    status(`Compared ${Object.keys(res.models).length} model(s)` + (sk.length ? `; ${sk.length} skipped (see below).` : "."));
    draw();
  }));
}

/* ------------------------------------------------------------------ Identify */
const IDENTIFY_SI = { plate_width: "m", sinkage: "m", pressure: "Pa", normal_stress: "Pa", displacement: "m", shear_stress: "Pa",
  depth: "m", force: "N", cone_index: "Pa", insertion: "-" };
const IDENTIFY_AXES = { bevameter: ["sinkage", "pressure", "plate_width"], shear: ["displacement", "shear_stress", "normal_stress"], cone: ["depth", null, "insertion"] };
async function initIdentify() {
  const form = $("#identify-form");
  await fillPicker($("#base-select"), [["None", [["", "(none: the test's fields only)"]]], ["My soils", await mine("soils")], ["Catalogue soils", await cat("soils")]], "");
  $("#csv-file").addEventListener("change", async (ev) => { const f = ev.target.files[0]; if (f) $("#csv-text").value = await f.text(); });
  let res = null, req = null;
  const div = $("#plot");
  $("#download-json").addEventListener("click", () => res && download("terramech-identify.json", JSON.stringify(res, null, 2), "application/json"));
  function read() {
    const f = readForm(form);
    const lines = $("#csv-text").value;
    const parsed = parseCSV(lines, []);
    for (const [k, u] of Object.entries(parsed.units)) if (IDENTIFY_SI[k] && u !== IDENTIFY_SI[k] && !(u === "-" && IDENTIFY_SI[k] === "-"))
      throw { field: "csv", message: `give ${k} in SI units [${IDENTIFY_SI[k]}], not [${u}]` };
    const data = {};
    for (const [k, v] of Object.entries(parsed.columns)) data[k] = v;
    return { kind: f.kind, coverage: f.coverage, data };
  }
  async function run(extra) {
    clearErrors(form);
    let body; try { body = { ...read(), ...(extra || {}) }; } catch (e) { if (e.field) { $("#form-error").textContent = "The CSV: " + e.message; return null; } throw e; }
    const r = await api("POST", "/api/identify", body);
    if (!r.ok) { showErrors(r, form); return null; }
    req = body; res = r.data; return r;
  }
  $("#run-identify").addEventListener("click", (ev) => busy(ev.target, async () => {
    status("Fitting…");
    const r = await run();
    if (!r) return;
    show();
    status(`Identified ${res.parameters.join(", ")} from ${res.points} readings.`);
  }));
  $("#save-soil").addEventListener("click", (ev) => busy(ev.target, async () => {
    const extra = { save_as: $("#save-name").value.trim() };
    if ($("#base-select").value) extra.base_soil_id = $("#base-select").value;
    const r = await run(extra);
    if (!r) return;
    status(`Saved soil "${extra.save_as}" to my soils (id ${res.soil_id}): it is on the Soils sheet and in every soil picker.`);
    await fillPicker($("#base-select"), [["None", [["", "(none: the test's fields only)"]]], ["My soils", await mine("soils")], ["Catalogue soils", await cat("soils")]], $("#base-select").value);
  }));
  function show() {
    $("#estimates-card").hidden = false;
    $("#save-row").hidden = res.kind === "cone";
    const rows = Object.entries(res.estimates).map(([k, e]) => ({ k, v: e.estimate, lo: e.interval ? e.interval[0] : null, hi: e.interval ? e.interval[1] : null, se: e.standard_error, u: e.unit }));
    const w = $("#estimates"); w.innerHTML = "";
    w.append(table(rows, [["k", "parameter"], ["v", "estimate"], ["lo", `${Math.round(res.coverage * 100)} % interval from`], ["hi", "to"], ["se", "standard error"], ["u", "unit"]], { text: ["k", "u"] }));
    if (res.notes && res.notes.length) w.append(el("ul", { class: "hint" }, ...res.notes.map((t) => el("li", { text: t }))));
    $("#method").textContent = `Method: ${res.method}. RMSE of the fit ${fmt(res.rmse)} Pa over ${res.points} readings.`;
    const [xk, yk0, gk] = IDENTIFY_AXES[res.kind];
    const d = res.data;
    const yk = yk0 || (d.cone_index ? "cone_index" : "force");
    const groups = d[gk] ? [...new Set(d[gk])] : [null];
    const traces = [];
    groups.forEach((g, i) => {
      const idx = d[xk].map((_, j) => j).filter((j) => g === null || d[gk][j] === g).sort((a, b) => d[xk][a] - d[xk][b]);
      const color = PALETTE[i % PALETTE.length];
      const name = g === null ? "" : `${gk.replace(/_/g, " ")} ${fmt(g)} ${IDENTIFY_SI[gk] === "-" ? "" : IDENTIFY_SI[gk]}`;
      traces.push({ x: idx.map((j) => d[xk][j]), y: idx.map((j) => d[yk][j]), mode: "markers", name: `${name} measured`.trim(), marker: { size: 8, color } });
      if (res.kind !== "cone" && res.fitted && res.fitted.length === d[xk].length)
        traces.push({ x: idx.map((j) => d[xk][j]), y: idx.map((j) => res.fitted[j]), mode: "lines", name: `${name} fitted`.trim(), line: { color, width: 2 } });
    });
    const title = { bevameter: "Plate sinkage: Bekker's law fitted", shear: "Shear: Janosi-Hanamoto curve fitted", cone: "Cone penetrometer readings" }[res.kind];
    Plotly.react(div, traces, { title: { text: title, font: { size: 16 } }, height: 440, margin: { l: 80, r: 20, t: 80, b: 60 },
      legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" },
      xaxis: { title: { text: `${xk.replace(/_/g, " ")} [${IDENTIFY_SI[xk]}]` } }, yaxis: { title: { text: `${yk.replace(/_/g, " ")} [${IDENTIFY_SI[yk]}]` } } },
      { responsive: true, displaylogo: false });
  }
}

/* ------------------------------------------------------------------ Calibrate */
async function initCalibrate() {
  const form = $("#calibrate-form");
  const last = store.get("curve-case") || DEFAULT_CASE;
  const models = await api("GET", "/api/models");
  if (!models.ok) { showErrors(models); return; }
  for (const m of models.data) if (m.name !== "continuum") $("#model-select").append(el("option", { value: m.name, text: `${m.name} (${m.family})` }));
  $("#model-select").value = last.model || "bekker";
  await casePickers(form, last);
  await fillPicker($("#measure-select"), [["None", [["", "(the CSV pasted below)"]]], ["My measurement sets", await mine("measurements")]], "");
  let res = null;
  $("#download-json").addEventListener("click", () => res && download("terramech-calibration.json", JSON.stringify(res, null, 2), "application/json"));
  $("#run-calibrate").addEventListener("click", (ev) => busy(ev.target, async () => {
    clearErrors(form);
    let body; try { body = caseBody(form); } catch (e) { localError(e); return; }
    const f = readForm(form);
    body.model = f.model;
    body.fit = String(f.fit || "").split(",").map((x) => x.trim()).filter(Boolean);
    let measured = null;
    if (f.measurement_id) body.measurement_id = f.measurement_id;
    else {
      try { measured = parseCSV($("#csv-text").value, ["slip"]); } catch (e) { if (e.field) { $("#form-error").textContent = "The CSV: " + e.message; return; } throw e; }
      body.measured = { columns: measured.columns, units: measured.units };
    }
    if (body.measured && body.measured.columns.load) delete body.load;
    status(`Calibrating ${body.fit.join(", ")} of ${body.model}…`);
    const r = await api("POST", "/api/calibrate", body);
    if (!r.ok) { showErrors(r, form); return; }
    res = r.data;
    $("#result-card").hidden = false;
    const rows = Object.entries(res.parameters).map(([k, p]) => ({ k, start: p.start, v: p.estimate, lo: p.interval[0], hi: p.interval[1], se: p.std_error, u: p.unit }));
    const w = $("#estimates"); w.innerHTML = "";
    w.append(table(rows, [["k", "fitted"], ["start", "start"], ["v", "estimate"], ["lo", `${Math.round(res.confidence * 100)} % interval from`], ["hi", "to"], ["se", "standard error"], ["u", "unit"]], { text: ["k", "u"] }));
    const fits = Object.values(res.fit || {});
    w.append(table(fits.map((q) => ({ q: `${q.quantity} [${q.unit}]`, n: q.n, mre: q.comparison.mean_relative_error, rmse: q.comparison.rmse, r2: q.comparison.r2, verdict: q.identity_test ? q.identity_test.verdict : "" })),
      [["q", "quantity"], ["n", "points"], ["mre", "MRE", "-"], ["rmse", "RMSE"], ["r2", "R²", "-"], ["verdict", "Leite & Oliveira identity test"]], { text: ["q", "verdict"] }));
    $("#notes").innerHTML = ""; (res.notes || []).forEach((t) => $("#notes").append(el("li", { text: t })));
    status(`Calibrated on ${res.n} points in ${res.model_evaluations} model evaluations.`);
    // the calibrated model over the measured slips, beside the data
    const cols = measured ? measured.columns : null;
    if (cols && cols.net_traction) {
      const { notes, ...soil } = res.soil;
      const slips = cols.slip.filter((v) => v !== null); const lo = Math.min(...slips), hi = Math.max(...slips);
      const cb = { model: body.model, soil, load: body.load, slip: Array.from({ length: 31 }, (_, i) => lo + ((hi - lo) * i) / 30) };
      if (body.gear_id) cb.gear_id = body.gear_id; else cb.gear = body.gear;
      if (!cols.load && cb.load !== undefined) {
        const c = await api("POST", "/api/curve", cb);
        if (c.ok) {
          const scale = measured.units.net_traction === "kN" ? 1e-3 : 1;
          Plotly.react($("#plot"), [{ x: cols.slip, y: cols.net_traction, mode: "markers", name: "measured", marker: { size: 9, color: "#d62728" } },
            { x: c.data.data.slip, y: c.data.data.net_traction.map((v) => v * scale), mode: "lines", name: `${body.model}, calibrated`, line: { color: "#1f77b4", width: 2 } }],
            { height: 420, margin: { l: 80, r: 20, t: 50, b: 60 }, legend: { orientation: "h", x: 0, y: 1.02, yanchor: "bottom" },
              xaxis: { title: { text: "slip [-]" } }, yaxis: { title: { text: `net traction [${measured.units.net_traction || "N"}]` } } }, { responsive: true, displaylogo: false });
        }
      }
    }
  }));
}

/* ------------------------------------------------------------------ Jobs */
const JOB_EXAMPLES = {
  uncertainty: { kind: "uncertainty", model: "wong_reece", soil_id: "shibly2005-dry-sand", gear: { kind: "rigid_wheel", radius: 0.5, width: 0.3 },
    load: 4000, slip: "0:0.6:0.05", spread: { k_phi: ["lognormal", 0.2], friction_angle: ["normal", 0.05] }, samples: 64, seed: 1 },
  sweep: { kind: "sweep", case: { title: "Two rigid wheels on two soils", model: "bekker", soil: ["shibly2005-dry-sand", "shibly2005-sandy-loam"],
    wheel: [{ radius: "0.5m", width: "0.3m" }, { radius: "0.3m", width: "0.15m" }], load: "2kN:6kN:1kN", slip: "0:0.6:0.05" } },
};
const ACTIVE = ["queued", "running"];
/* the simulation form's start: a small wheel on a coarse grid (about 1,500 particles, 1,100 steps) */
const SIM_EXAMPLE = { material: "norfolk-sandy-loam", load: "500N", slip: 0.2, soil_model: "drucker-prager", beta_policy: "raw", radius: "150mm", width: "200mm",
  speed: "0.5m/s", dx: "30mm", roll_distance: "0.3m", settle_time: 0.05, load_time: 0.1, speed_time: 0.05 };
async function simForm(form) {
  const s = JSON.parse(JSON.stringify(await schemaOf("SimulateJob")));
  delete s.properties.kind; delete s.properties.bed;
  s.properties.bed_length = { type: "string", description: "soil bin length [m]; blank: long enough that the roll ends one wheel radius short of the far wall" };
  s.properties.bed_depth = { type: "string", description: "soil bin depth [m]; blank: 0.5 m (give both or neither)" };
  s.required = ["load", "slip"];
  buildForm(form, s);
  const mats = await cat("materials");
  const m = $("[name=material]", form);
  const sel = el("select", { name: "material" }, ...mats.map(([id, text]) => el("option", { value: id, text: `${text} (${id})` })));
  m.replaceWith(sel);
  fillForm(form, SIM_EXAMPLE);
}
function simBody(form) {
  const { bed_length, bed_depth, ...f } = readForm(form);
  const body = { kind: "simulate", ...f };
  if (bed_length !== undefined || bed_depth !== undefined) {
    if (bed_length === undefined || bed_depth === undefined) throw { field: bed_length === undefined ? "bed_length" : "bed_depth", message: "give the bed's length and depth, or neither" };
    body.bed = [bed_length, bed_depth];
  }
  return body;
}
/* the robot sweep form: a saved robot or a robot case's fields, catalogue terrains, and the
   operating axes (one value, a list "0, 10, 20" or a range "0:20:5" in the unit shown) */
const ROBOT_SWEEP_EXAMPLE = { slope: "0:20:5", mass: "20, 30" };
async function robotSweepForm(form) {
  const pick = $("#robot-pick", form);
  await fillPicker(pick, [["My robots", await mine("robots")], ["Enter one", [["", "the robot case below"]]]]);
  pick.value = "";
  const showCase = () => { $("#robot-case-box").hidden = pick.value !== ""; };
  pick.addEventListener("change", showCase); showCase();
  await fillPicker($("#robot-terrain", form), [["Soils (catalogue)", await cat("soils")], ["Rigid surfaces (catalogue)", await cat("surfaces")]]);
  $("#robot-terrain", form).value = "";
  fillForm(form, { robot: "", ...ROBOT_SWEEP_EXAMPLE });
}
function robotSweepBody(form) {
  const c = { model: "robot" };
  const pick = $("#robot-pick", form).value;
  if (pick) c.robot = pick;
  else {
    try { c.robot = JSON.parse($("#robot-case").value); } catch (e) { throw { field: "robot_case", message: `the robot case is not valid JSON (${e.message})` }; }
  }
  const title = $("[name=title]", form).value.trim();
  if (title) c.title = title;
  const terrains = $$("#robot-terrain option", form).filter((o) => o.selected).map((o) => o.value);
  if (terrains.length) c.terrain = terrains;
  for (const input of $$(".in input", form)) {
    const t = input.value.trim();
    if (!t) continue;
    c[input.name] = t.includes(":") ? t : t.includes(",") ? t.split(",").map(parseValue).filter((v) => v !== undefined) : parseValue(t);
  }
  return { kind: "sweep", case: c };
}
/* a robot sweep's run: the traction margin and the motor power against the first axis the
   sweep varied, a line per value of the others */
const ROBOT_AXES = ["slope", "speed", "mass", "acceleration", "gravity", "air_density", "max_slip", "internal_resistance", "step_friction"];
function plotRobotSweep(run, div) {
  const c = run.inputs.case || {}, cols = run.result.columns || {};
  const col = (a) => Object.keys(cols).find((k) => k === a || k.startsWith(a + " ["));
  const varies = (v) => (Array.isArray(v) && v.length > 1) || (typeof v === "string" && v.includes(":"));
  const varied = ROBOT_AXES.filter((a) => varies(c[a])).map(col).filter(Boolean);
  if (Array.isArray(c.terrain) && c.terrain.length > 1) varied.push("terrain");
  const ys = ["margin [N]", "motor_power [W]"].filter((k) => cols[k]);
  if (!varied.length || !ys.length || varied[0] === "terrain") { Plotly.purge(div); return; }
  const x = varied[0], by = varied.slice(1);
  const nice = (k) => k.split(" [")[0].replace(/_/g, " ");
  const groups = new Map();
  cols[x].forEach((_, i) => {
    const key = by.map((k) => `${nice(k)} ${fmt(cols[k][i])}${unitOf(k) ? " " + unitOf(k) : ""}`).join(", ");
    if (!groups.has(key)) groups.set(key, []);
    groups.get(key).push(i);
  });
  const traces = [];
  ys.forEach((y, j) => {
    const a = j === 0 ? "" : String(j + 1);
    [...groups].forEach(([key, idx], g) => traces.push({
      x: idx.map((i) => cols[x][i]), y: idx.map((i) => cols[y][i]), mode: "lines+markers", name: key || nice(y),
      xaxis: "x" + a, yaxis: "y" + a, legendgroup: key, showlegend: j === 0 && !!key,
      line: { width: 2, color: PALETTE[g % PALETTE.length] }, marker: { size: 6, color: PALETTE[g % PALETTE.length] },
      hovertemplate: `${nice(x)} %{x} ${unitOf(x)}<br>${nice(y)} %{y:.4g} ${unitOf(y)}<extra>${key}</extra>`,
    }));
  });
  const layout = { title: { text: `${c.title || "Robot sweep"}: traction margin and motor power against ${nice(x)}`, font: { size: 16 } },
    height: 640, margin: { l: 80, r: 20, t: 90, b: 60 }, legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" },
    grid: { rows: ys.length, columns: 1, pattern: "independent", roworder: "top to bottom" },
    shapes: [{ type: "line", xref: "x domain", yref: "y", x0: 0, x1: 1, y0: 0, y1: 0, line: { color: "#b3261e", dash: "dash", width: 1.5 } }] };
  ys.forEach((y, j) => {
    const a = j === 0 ? "" : String(j + 1);
    layout["yaxis" + a] = { title: { text: y === "margin [N]" ? "traction margin [N] (> 0: it moves)" : `${nice(y)} [${unitOf(y)}]` } };
    layout["xaxis" + a] = { title: { text: j === ys.length - 1 ? `${nice(x)} [${unitOf(x)}]` : "" }, matches: j ? "x" : undefined };
  });
  Plotly.react(div, traces, layout, { responsive: true, displaylogo: false });
}
async function initJobs() {
  const kind = $("#job-kind"), box = $("#job-json"), sform = $("#sim-form"), rform = $("#robot-sweep-form");
  await simForm(sform);
  await robotSweepForm(rform);
  const fill = () => {
    const sim = kind.value === "simulate", rob = kind.value === "robot";
    $("#sim-box").hidden = !sim; $("#robot-box").hidden = !rob; $("#job-json-box").hidden = sim || rob;
    if (!sim && !rob) box.value = JSON.stringify(JOB_EXAMPLES[kind.value], null, 2);
  };
  kind.addEventListener("change", fill); fill();
  let timer = null, run = null;
  $("#download-json").addEventListener("click", () => run && download(`terramech-run-${run.id}.json`, JSON.stringify(run, null, 2), "application/json"));
  async function list() {
    const r = await api("GET", "/api/jobs");
    const w = $("#jobs"); w.innerHTML = "";
    if (!r.ok) { showErrors(r); return; }
    if (!r.data.length) { w.append(el("p", { class: "hint", text: "No jobs yet." })); return; }
    w.append(table(r.data, [["created_at", "started"], ["kind", "kind"], ["status", "status"], ["progress", "progress"], ["act", ""]], {
      text: ["created_at", "kind", "status"],
      cell: (j, k) => k === "created_at" ? el("td", { class: "text", text: j.created_at.slice(0, 19).replace("T", " ") })
        : k === "status" ? el("td", { class: "text", text: j.status + (j.error && j.status !== "cancelled" ? `: ${j.error}` : "") })
        : k === "progress" ? el("td", {}, el("progress", { max: "1", value: String(j.progress || 0), "aria-label": `progress of job ${j.id}` }), ` ${j.done || 0} / ${j.total || "?"}`)
        : k === "act" ? el("td", {}, ACTIVE.includes(j.status) ? el("button", { type: "button", class: "danger", text: "Cancel", onclick: () => cancel(j.id) })
            : j.run_id ? el("button", { type: "button", class: "secondary", text: "Open the run", onclick: () => openRun(j.run_id) }) : "")
        : null,
    }));
    $$("#jobs tbody tr").forEach((tr, i) => { tr.dataset.id = r.data[i].id; tr.dataset.status = r.data[i].status; });
    const busyJobs = r.data.some((j) => ACTIVE.includes(j.status));
    clearTimeout(timer);
    if (busyJobs) timer = setTimeout(list, 500);
  }
  async function cancel(id) {
    const r = await api("DELETE", `/api/jobs/${id}`);
    if (!r.ok) { showErrors(r); return; }
    status(r.data.cancelled ? `Cancelled job ${id}.` : `Job ${id} had already ended (${r.data.status}).`);
    await list();
  }
  async function openRun(id) {
    const r = await api("GET", `/api/runs/${id}`);
    if (!r.ok) { showErrors(r); return; }
    run = r.data;
    $("#run-card").hidden = false;
    $("#run-title").textContent = `Run ${id}: ${run.kind} (terramech ${run.terramech_version})`;
    const w = $("#run-summary"); w.innerHTML = "";
    const div = $("#plot");
    $("#run-notes").innerHTML = "";
    if (run.kind === "simulate") { showSimulation(run, w, div); status(`Opened run ${id}.`); return; }
    if (run.kind === "uncertainty") {
      const b = run.result, q = b.data.net_traction ? "net_traction" : Object.keys(b.data)[0], d = b.data[q];
      const lo = `p${b.percentiles[0]}`.replace(".0", ""), hi = `p${b.percentiles[b.percentiles.length - 1]}`.replace(".0", "");
      w.append(table([{ m: b.model, s: b.evaluated, f: b.failed, p: b.percentiles.join(", ") }], [["m", "model"], ["s", "samples evaluated"], ["f", "failed"], ["p", "percentiles", "%"]], { text: ["m", "p"] }));
      const x = flatten(b.slip), u = b.units[q] || "";
      Plotly.react(div, [
        { x, y: flatten(d[hi]), mode: "lines", line: { width: 0 }, name: `${hi.slice(1)} %`, showlegend: false, hoverinfo: "x+y" },
        { x, y: flatten(d[lo]), mode: "lines", line: { width: 0 }, fill: "tonexty", fillcolor: "rgba(31,119,180,0.25)", name: `${lo.slice(1)}-${hi.slice(1)} % band` },
        { x, y: flatten(d.median), mode: "lines", name: "median", line: { color: "#1f77b4", width: 2 } },
        { x, y: flatten(d.deterministic), mode: "lines", name: "nominal inputs", line: { color: "#333", dash: "dash" } },
      ], { title: { text: `${b.model}: ${label(q, b.units)} with its uncertainty band`, font: { size: 16 } }, height: 440, margin: { l: 80, r: 20, t: 80, b: 60 },
        legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" }, xaxis: { title: { text: "slip [-]" } }, yaxis: { title: { text: label(q, { [q]: u }) } } },
        { responsive: true, displaylogo: false });
    } else {
      const cols = run.result.columns || {};
      const keys = Object.keys(cols);
      const n = keys.length ? cols[keys[0]].length : 0;
      w.append(el("p", { class: "hint", text: `${n} operating points; the first ${Math.min(n, 50)} below (Download JSON for all).` }));
      const rows = []; for (let i = 0; i < Math.min(n, 50); i++) { const r0 = {}; keys.forEach((k) => (r0[k] = cols[k][i])); rows.push(r0); }
      w.classList.add("tall");
      w.append(table(rows, keys.map((k) => [k, k.replace(/_/g, " ")])));
      if (run.inputs.case && run.inputs.case.model === "robot") plotRobotSweep(run, div); else Plotly.purge(div);
    }
    status(`Opened run ${id}.`);
  }
  $("#start-job").addEventListener("click", (ev) => busy(ev.target, async () => {
    let body;
    if (kind.value === "simulate") { try { body = simBody(sform); } catch (e) { localError(e); return; } }
    else if (kind.value === "robot") { try { body = robotSweepBody(rform); } catch (e) { localError(e); return; } }
    else { try { body = JSON.parse(box.value); } catch (e) { localError({ field: "job", message: `the job is not valid JSON (${e.message})` }); return; } }
    const r = await api("POST", "/api/jobs", body);
    if (!r.ok) {
      showErrors(r, kind.value === "simulate" ? sform : kind.value === "robot" ? $("#robot-box") : document);
      // the library's words name the field: "radius must be > 0 m", "bed: the bed (0.2 m) is too short"
      const first = String((r.data && r.data.detail) || "").split(/[\s:=]/)[0];
      const box2 = kind.value === "simulate" && (first === "bed" ? $("[data-field=bed_length]", sform) : $(`[data-field="${CSS.escape(first)}"]`, sform));
      if (box2) { box2.classList.add("invalid"); $(".err", box2).textContent = r.data.detail; }
      return;
    }
    clearErrors(); status(`Started job ${r.data.id}.`);
    await list();
  }));
  await list();
}

/* a continuum simulation's run: the steady means, what ran, its warnings, the histories */
const STEADY_LABELS = { net_traction: "net traction NT", gross_traction: "gross traction T/R", torque: "axle torque T", sinkage: "sinkage", vertical_force: "vertical force",
  friction_driving: "friction-driving", soil_strength_driving: "soil-strength-driving", contact_motion_resistance: "motion resistance (contact)", contact_length: "contact length",
  net_traction_ratio: "NT / load" };
function showSimulation(run, w, div) {
  const r = run.result, p = r.parameters, inp = run.inputs;
  w.classList.remove("tall");
  w.append(table([{ m: `${p.material}, ${p.kind}, beta policy ${r.beta_policy}`, wh: `R ${fmt(p.radius * 1000)} mm, b ${fmt(p.width * 1000)} mm`, l: p.load, s: r.slip,
    g: `dx ${fmt(p.dx * 1000)} mm, ${p.particles} particles, ${p.steps} steps, ${p.solver}`, st: r.steady_state_reached ? "yes" : "no" }],
    [["m", "material"], ["wh", "wheel"], ["l", "load", "N"], ["s", "slip", "-"], ["g", "grid"], ["st", "steady state reached"]], { text: ["m", "wh", "g", "st"] }));
  const rows = Object.entries(r.steady_state).map(([k, v]) => ({ k: STEADY_LABELS[k] || k.replace(/_/g, " "), mean: v.mean, sem: v.sem, u: v.unit }));
  w.append(table(rows, [["k", "steady state (whole wheel)"], ["mean", "mean"], ["sem", "standard error"], ["u", "unit"]], { text: ["k", "u"] }));
  (r.warnings || []).forEach((x) => $("#run-notes").append(el("li", { text: `${x.category}: ${x.message}` })));
  const h = r.history, win = r.window || [null, null];
  const shade = win[0] === null ? [] : [1, 2, 3].map((i) => ({ type: "rect", xref: "x", yref: `y${i === 1 ? "" : i} domain`, x0: win[0], x1: win[1], y0: 0, y1: 1, fillcolor: "#e6e6e6", line: { width: 0 }, layer: "below" }));
  const mr = h.normal_backward && h.tangential_backward ? h.normal_backward.map((v, i) => v + h.tangential_backward[i]) : null;
  const traces = [
    { x: h.time, y: h.net_traction, name: "net traction", line: { color: PALETTE[0], width: 2 } },
    ...(h.tangential_forward ? [{ x: h.time, y: h.tangential_forward, name: "friction-driving", line: { color: PALETTE[1], width: 1 } }] : []),
    ...(h.normal_forward ? [{ x: h.time, y: h.normal_forward, name: "soil-strength-driving", line: { color: PALETTE[2], width: 1 } }] : []),
    ...(mr ? [{ x: h.time, y: mr, name: "motion resistance (contact)", line: { color: PALETTE[3], width: 1 } }] : []),
    { x: h.time, y: h.vertical_force, name: "vertical force", xaxis: "x2", yaxis: "y2", line: { color: PALETTE[4], width: 2 } },
    { x: h.time, y: h.load, name: "load", xaxis: "x2", yaxis: "y2", line: { color: "#333", dash: "dash", width: 1 } },
    { x: h.time, y: h.sinkage.map((v) => v * 1000), name: "sinkage", xaxis: "x3", yaxis: "y3", line: { color: PALETTE[5], width: 2 } },
  ].map((t) => ({ mode: "lines", ...t }));
  Plotly.react(div, traces, { title: { text: `Time histories: ${inp.material}, load ${fmt(p.load)} N, slip ${fmt(r.slip)} (shaded: the averaging window${r.steady_state_reached ? "" : ", NOT steady"})`, font: { size: 15 } },
    height: 760, margin: { l: 80, r: 20, t: 110, b: 60 }, grid: { rows: 3, columns: 1, pattern: "independent", roworder: "top to bottom" }, shapes: shade,
    legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" },
    yaxis: { title: { text: "force [N]" } }, yaxis2: { title: { text: "force [N]" } }, yaxis3: { title: { text: "sinkage [mm]" } },
    xaxis: { matches: "x3" }, xaxis2: { matches: "x3" }, xaxis3: { title: { text: "time [s]" } } }, { responsive: true, displaylogo: false });
}

/* ------------------------------------------------------------------ Robot */
/* list fields of a robot case: typed as "a, b, c" (or "start:stop:step" for a range) */
const ROBOT_LISTS = { robot: ["axle_positions", "driven_axles"], sweep: ["diameters", "widths", "grouser_heights"] };
const ROBOT_BOOLS = ["driven_axles"];
function listText(v) {
  if (!Array.isArray(v)) return v === undefined || v === null ? "" : String(v);
  return v.map((x) => (typeof x === "boolean" ? (x ? "yes" : "no") : String(x))).join(", ");
}
function readList(text, name, bool) {
  if (!bool && !text.includes(",") && text.split(":").length === 3) return text;  // start:stop:step
  return text.split(",").map((s) => s.trim()).filter(Boolean).map((s) => {
    if (!bool) return parseValue(s);
    if (/^(yes|true)$/i.test(s)) return true;
    if (/^(no|false)$/i.test(s)) return false;
    throw { field: name, message: `${name}: '${s}' is not yes or no (one per axle, separated by commas)` };
  });
}
/* a schema of its section: list fields typed as text, some keys left out, and the keys a case
   file requires (the schema's x-required-in-file) marked */
async function sectionSchema(name, drop) {
  const s = JSON.parse(JSON.stringify(await schemaOf(name)));
  for (const k of drop || []) delete s.properties[k];
  for (const [k, p] of Object.entries(s.properties)) {
    if (Object.values(ROBOT_LISTS).flat().includes(k)) s.properties[k] = { type: "string", description: p.description + "; a list separated by commas" };
  }
  s.required = s["x-required-in-file"] || [];
  return s;
}
function readSection(form) {
  const out = readForm(form);
  for (const k of ROBOT_LISTS[form.dataset.section] || []) {
    const input = $(`[name=${k}]`, form);
    const t = input ? input.value.trim() : "";
    if (t) out[k] = readList(t, k, ROBOT_BOOLS.includes(k));
  }
  return out;
}
function fillSection(form, data) {
  fillForm(form, data || {});
  for (const k of ROBOT_LISTS[form.dataset.section] || []) {
    const input = $(`[name=${k}]`, form);
    if (input) input.value = listText(data ? data[k] : undefined);
  }
}
const BUDGET_UNITS = { required_traction: "N", total_available: "N", margin: "N", wheel_power: "W", motor_power: "W", drivetrain_loss: "W",
  gradeability: "deg", tip_over_slope: "deg", side_tip_slope: "deg", max_step_height: "m", slope: "deg", speed: "m/s", acceleration: "m/s²",
  operating_slip: "-", gravity: "m/s²", wheel_loads: "N", wheel_resistance: "N", available_traction: "N", wheel_torque: "N m", wheel_sinkage: "m" };
const AXLE_KEYS = ["wheel_loads", "wheel_resistance", "available_traction", "wheel_torque", "wheel_sinkage"];
function budgetRows(b) {
  return Object.entries(b).filter(([k, v]) => !["case", "components", "notes", ...AXLE_KEYS].includes(k) && (typeof v !== "object" || v === null))
    .map(([k, v]) => ({ k: k.replace(/_/g, " "), v, u: BUDGET_UNITS[k] || "" }));
}
async function initRobot() {
  const forms = { case: $("#case-form"), robot: $("#robot-form"), wheel: $("#wheel-form"), operation: $("#operation-form"), options: $("#options-form"), sweep: $("#sweep-form") };
  buildForm(forms.robot, await sectionSchema("RobotFields"));
  buildForm(forms.wheel, await sectionSchema("RobotWheel", ["id", "name", "inflation_pressure"]));
  buildForm(forms.operation, await sectionSchema("Operation"));
  buildForm(forms.sweep, await sectionSchema("WheelDesignSweepFields"));
  const example = JSON.parse($("#robot-example").textContent);
  const wsel = $("#wheel-select"), tsel = $("#terrain-select"), rsel = $("#robot-select");
  const wheels = await api("GET", "/api/catalogue/wheels");
  const catWheels = wheels.ok ? wheels.data : [];
  const given = {};  // a tyre or soil table of an opened case that is none of the lists' ("given:...")
  async function pickers() {
    await fillPicker(wsel, [["Rigid wheel", [["rigid", "a rigid wheel: the fields below"]]],
      ["Catalogue robot wheels", catWheels.map((w) => ["wheel:" + w.id, `${w.name || w.id} (${w.id})`])],
      ["My tyres", (await mine("tyres")).map(([id, t]) => ["mytyre:" + id, t])],
      ["Catalogue tyres", (await cat("tyres")).map(([id, t]) => ["tyre:" + id, t])]], wsel.value);
    await fillPicker(tsel, [["My soils", (await mine("soils")).map(([id, t]) => ["mysoil:" + id, t])],
      ["Catalogue soils", (await cat("soils")).map(([id, t]) => ["soil:" + id, `${t} (${id})`])],
      ["Catalogue rigid surfaces", (await cat("surfaces")).map(([id, t]) => ["surface:" + id, `${t} (${id})`])]], tsel.value);
  }
  await pickers();
  await fillPicker(rsel, [["My robots", await mine("robots")]]);
  const addOption = (sel, value, text) => { if (!$$("option", sel).some((o) => o.value === value)) sel.append(el("option", { value, text })); sel.value = value; };
  function wheelNote() {
    const v = wsel.value;
    const tyre = v.startsWith("mytyre:") || v.startsWith("tyre:") || v.startsWith("given:tyre");
    forms.wheel.hidden = tyre;
    const w = catWheels.find((x) => "wheel:" + x.id === v);
    $$("input", forms.wheel).forEach((i) => (i.placeholder = w && w[i.name] !== undefined && w[i.name] !== null ? `${fmt(w[i.name])} (the catalogue's)` : ""));
    $("#wheel-note").textContent = tyre ? "A pneumatic tyre (the Flexible-on-soft or -rigid case): its fields are the tyre's, from the Tyres sheet or the catalogue."
      : w ? `${w.name || w.id}${w.source ? " (" + w.source + ")" : ""}: blank fields keep the catalogue's values; a value typed replaces it.`
      : "A rigid wheel: radius and width are needed; grousers optional. The number of wheels is the robot's axles x wheels per axle.";
  }
  wsel.addEventListener("change", wheelNote);
  function show(c) {
    fillForm(forms.case, { title: c.title });
    fillSection(forms.robot, c.robot);
    fillSection(forms.operation, c.operation);
    fillSection(forms.options, c.options);
    $("#sweep-check").checked = !!c.sweep; fillSection(forms.sweep, c.sweep); forms.sweep.hidden = !c.sweep;
    const w = c.wheel || {};
    if (c.tyre) {
      const keys = Object.keys(c.tyre);
      if (keys.length === 1 && keys[0] === "id") addOption(wsel, "tyre:" + c.tyre.id, c.tyre.id);
      else { given.tyre = c.tyre; addOption(wsel, "given:tyre", `the tyre of this case: ${c.tyre.name || c.tyre.size || c.tyre.id || ""}`); }
      fillSection(forms.wheel, {});
    } else {
      wsel.value = w.id ? "wheel:" + w.id : "rigid";
      const { id, ...fields } = w; fillSection(forms.wheel, fields);
    }
    const t = c.terrain || {};
    if (typeof t.soil === "string") addOption(tsel, "soil:" + t.soil, t.soil);
    else if (t.soil) { given.soil = t.soil; addOption(tsel, "given:soil", `the soil of this case: ${t.soil.name || t.soil.id || "(no name)"}`); }
    else if (typeof t.surface === "string") addOption(tsel, "surface:" + t.surface, `rigid surface ${t.surface}`);
    else if (t.surface) { given.surface = t.surface; addOption(tsel, "given:surface", `the rigid surface of this case: ${t.surface.name || ""}`); }
    wheelNote(); clearErrors();
  }
  async function readCase() {
    const c = {};
    const head = readForm(forms.case); if (head.title) c.title = head.title;
    c.robot = readSection(forms.robot);
    const v = wsel.value;
    if (v.startsWith("mytyre:")) {
      const r = await api("GET", `/api/tyres/${v.slice(7)}`);
      if (!r.ok) throw { field: "wheel", message: `the saved tyre ${v.slice(7)} could not be read (${r.status})` };
      c.tyre = r.data.data;
    } else if (v.startsWith("tyre:")) c.tyre = { id: v.slice(5) };
    else if (v === "given:tyre") c.tyre = given.tyre;
    else { c.wheel = readSection(forms.wheel); if (v.startsWith("wheel:")) c.wheel.id = v.slice(6); }
    const t = tsel.value;
    if (t.startsWith("mysoil:")) {
      const r = await api("GET", `/api/soils/${t.slice(7)}`);
      if (!r.ok) throw { field: "terrain", message: `the saved soil ${t.slice(7)} could not be read (${r.status})` };
      c.terrain = { soil: r.data.data };
    } else if (t.startsWith("soil:")) c.terrain = { soil: t.slice(5) };
    else if (t.startsWith("surface:")) c.terrain = { surface: t.slice(8) };
    else if (t === "given:soil") c.terrain = { soil: given.soil };
    else if (t === "given:surface") c.terrain = { surface: given.surface };
    const op = readSection(forms.operation); if (Object.keys(op).length) c.operation = op;
    const opt = readSection(forms.options); if (Object.keys(opt).length) c.options = opt;
    if ($("#sweep-check").checked) c.sweep = readSection(forms.sweep);
    return c;
  }
  $("#sweep-check").addEventListener("change", () => (forms.sweep.hidden = !$("#sweep-check").checked));
  const start = store.get("robot-case");
  show(start || example);
  let current = null;  // the saved robot opened (Save robot replaces it)
  $("#example-robot").addEventListener("click", () => { current = null; show(example); status("The example case of the robot case format."); });
  $("#load-robot").addEventListener("click", async () => {
    if (!rsel.value) { status("No saved robot yet: fill the form and press Save robot."); return; }
    const r = await api("GET", `/api/robots/${rsel.value}`);
    if (!r.ok) { showErrors(r); return; }
    current = r.data; show(r.data.data); status(`Opened robot ${r.data.name || r.data.id}.`);
  });
  $("#save-robot").addEventListener("click", (ev) => busy(ev.target, async () => {
    let c; try { c = await readCase(); } catch (e) { localError(e); return; }
    const r = current ? await api("PUT", `/api/robots/${current.id}`, c) : await api("POST", "/api/robots", c);
    if (!r.ok) { showRobotErrors(r); return; }
    clearErrors(); current = { id: r.data.id, data: c };
    await fillPicker(rsel, [["My robots", await mine("robots")]], r.data.id);
    status(`Saved robot ${c.title || c.robot.name || r.data.id}.`);
  }));
  /* a 422 next to its field: "robot.robot.mass" (validation) or the library's words,
     "robot: wheel radius must be > 0 m", "widths in [sweep]: ...", "slope must be < 90 deg" */
  function showRobotErrors(res) {
    showErrors(res, document);
    const data = res.data || {};
    const place = (section, name, text) => {
      const root = section && forms[section] ? forms[section] : document;
      const box = (name && $(`[data-field="${CSS.escape(name)}"]`, root)) || (section && $(`[data-field="${CSS.escape(section)}"]`));
      if (box) { box.classList.add("invalid"); $(".err", box).textContent = text; }
    };
    for (const e of data.errors || []) {
      const parts = String(e.field || "").split(".").slice(1);  // after the body's "robot"
      if (parts.length) place(parts.length > 1 ? parts[parts.length - 2] : null, parts[parts.length - 1], e.message);
    }
    if (data.errors && data.errors.length) return;
    const t = String(data.detail || "").replace(/^(saved )?robot[^:]*:\s*/, "");
    let m;
    if ((m = /^([a-z_]+) in \[(\w+)\]/.exec(t))) place(m[2], m[1], data.detail);
    else if ((m = /^(robot|wheel) ([a-z_]+) /.exec(t))) place(m[1], m[2], data.detail);
    else if ((m = /^([a-z_]+) /.exec(t))) place(null, m[1], data.detail);
  }
  let last = null;
  const div = $("#plot"), sdiv = $("#sweep-plot");
  pngButton($("#download-png"), div, "terramech-robot-budget");
  pngButton($("#download-sweep-png"), sdiv, "terramech-robot-wheel-designs");
  $("#download-json").addEventListener("click", () => last && download("terramech-robot-budget.json", JSON.stringify(last, null, 2), "application/json"));
  $("#download-csv").addEventListener("click", () => {
    if (!last) return;
    const b = last.result.budget;
    const lines = ["quantity,value,unit", ...budgetRows(b).map((r) => `${r.k.replace(/ /g, "_")},${r.v},${r.u}`)];
    (b.wheel_loads || []).forEach((_, i) => AXLE_KEYS.forEach((k) => b[k] && lines.push(`axle_${i + 1}_${k},${b[k][i]},${BUDGET_UNITS[k]}`)));
    Object.entries(b.components || {}).forEach(([k, v]) => lines.push(`resistance_${k},${v},N`));
    download("terramech-robot-budget.csv", lines.join("\n") + "\n", "text/csv");
  });
  $("#download-sweep-csv").addEventListener("click", () => {
    const s = last && last.result.sweep; if (!s) return;
    const lines = ["diameter [m],width [m],grouser_height [m],gradeability [deg],motor_power [W],margin [N],feasible"];
    s.diameters.forEach((d, i) => s.widths.forEach((w, j) => s.grouser_heights.forEach((h, k) =>
      lines.push([d, w, h, s.gradeability[i][j][k], s.motor_power[i][j][k], s.margin[i][j][k], s.feasible[i][j][k]].join(",")))));
    download("terramech-robot-wheel-designs.csv", lines.join("\n") + "\n", "text/csv");
  });
  function showResult(res, inputs) {
    last = { inputs, result: res };
    const b = res.budget;
    $("#budget-card").hidden = false;
    $("#budget-title").textContent = `Budget: ${res.title || res.robot || "the robot"}`;
    const w = $("#budget"); w.innerHTML = "";
    w.append(table(budgetRows(b), [["k", "quantity"], ["v", "value"], ["u", "unit"]], { text: ["k", "u"] }));
    const aw = $("#wheels"); aw.innerHTML = "";
    // one row per quantity of a wheel, one column per axle (rear first)
    const n = (b.wheel_loads || []).length;
    const axleRows = AXLE_KEYS.filter((k) => b[k]).map((k) => { const r = { k: k.replace(/^wheel_/, "").replace(/_/g, " "), u: BUDGET_UNITS[k] }; b[k].forEach((v, i) => (r["a" + i] = v)); return r; });
    aw.append(table(axleRows, [["k", "a wheel of each axle"], ...Array.from({ length: n }, (_, i) => ["a" + i, i === 0 ? "axle 1 (rear)" : `axle ${i + 1}`]), ["u", "unit"]], { text: ["k", "u"] }));
    $("#notes").innerHTML = ""; (b.notes || []).forEach((t) => $("#notes").append(el("li", { text: t })));
    const comp = Object.entries(b.components || {});
    Plotly.react(div, [{ type: "bar", x: comp.map(([k]) => k), y: comp.map(([, v]) => v), name: "resistance (sum: required traction)", marker: { color: "#1f6f43" },
      hovertemplate: "%{x}: %{y:.4g} N<extra></extra>" },
      { type: "scatter", mode: "lines", x: [comp[0][0], comp[comp.length - 1][0]], y: [b.total_available, b.total_available], name: `available traction ${fmt(b.total_available)} N`, line: { dash: "dash", color: "#b3261e", width: 2 } },
      { type: "scatter", mode: "lines", x: [comp[0][0], comp[comp.length - 1][0]], y: [b.required_traction, b.required_traction], name: `required traction ${fmt(b.required_traction)} N`, line: { dash: "dot", color: "#333", width: 2 } }],
      { title: { text: `Resistance components at slope ${fmt(b.slope)} deg, ${fmt(b.speed)} m/s`, font: { size: 16 } }, yaxis: { title: { text: "force [N]" } },
        xaxis: { title: { text: "resistance component" } }, margin: { l: 70, r: 20, t: 90, b: 60 }, height: 420, legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" } },
      { responsive: true, displaylogo: false });
    showSweep(res.sweep);
  }
  const gsel = $("#grouser-select");
  function showSweep(s) {
    $("#sweep-card").hidden = !s;
    if (!s) { Plotly.purge(sdiv); return; }
    const mm = (v) => `${fmt(v * 1000)} mm`;
    const rows = [["designs", `${s.designs} (${s.diameters.length} diameters x ${s.widths.length} widths x ${s.grouser_heights.length} grouser heights)`],
      ["feasible", `${s.feasible_designs} reach ${fmt(s.target_gradeability)} deg, move at the operating point and are carried by the soil`]];
    if (s.best) rows.push(["least motor power (feasible)", `D ${mm(s.best.diameter)}, b ${mm(s.best.width)}, grousers ${mm(s.best.grouser_height)}: ${fmt(s.best.motor_power)} W, gradeability ${fmt(s.best.gradeability)} deg`]);
    else rows.push(["least motor power (feasible)", "no design of the grid is feasible"]);
    const st = s.steepest;
    rows.push(["steepest climber", `D ${mm(st.diameter)}, b ${mm(st.width)}, grousers ${mm(st.grouser_height)}: gradeability ${fmt(st.gradeability)} deg, ${fmt(st.motor_power)} W, margin ${fmt(st.margin)} N`]);
    const w = $("#sweep-summary"); w.innerHTML = "";
    w.append(table(rows.map(([a, b]) => ({ a, b })), [["a", "wheel design"], ["b", "result"]], { text: ["a", "b"] }));
    gsel.innerHTML = "";
    s.grouser_heights.forEach((h, k) => gsel.append(el("option", { value: String(k), text: mm(h) })));
    const best = s.best ? s.grouser_heights.findIndex((h) => Math.abs(h - s.best.grouser_height) < 1e-12) : 0;
    gsel.value = String(Math.max(0, best));
    $("#grouser-box").hidden = s.grouser_heights.length < 2;
    drawSweep(s);
  }
  function drawSweep(s) {
    const k = Number(gsel.value);
    // Plotly's z is [row = width][column = diameter]
    const grid = (a, f) => s.widths.map((_, j) => s.diameters.map((_, i) => f(a[i][j][k], i, j)));
    const all = grid(s.motor_power, (v) => v);
    const feas = grid(s.motor_power, (v, i, j) => (s.feasible[i][j][k] ? v : null));
    const flat = all.flat().filter((v) => v !== null && isFinite(v));
    const zmin = Math.min(...flat), zmax = Math.max(...flat);
    const common = { type: "heatmap", x: s.diameters, y: s.widths, colorscale: "Viridis", zmin, zmax, xgap: 1, ygap: 1 };
    const anyFeasible = feas.flat().some((v) => v !== null);
    const traces = [
      { ...common, z: all, opacity: 0.35, showscale: !anyFeasible, name: "infeasible (pale)", colorbar: { title: { text: "motor power [W]", side: "right" } },
        hovertemplate: "D %{x} m, b %{y} m<br>motor power %{z:.4g} W<extra>infeasible</extra>" },
    ];
    if (anyFeasible) traces.push({ ...common, z: feas, showscale: true, name: "feasible", colorbar: { title: { text: "motor power [W]", side: "right" } },
      hovertemplate: "D %{x} m, b %{y} m<br>motor power %{z:.4g} W<extra>feasible</extra>" });
    if (s.diameters.length > 1 && s.widths.length > 1)
      traces.push({ type: "contour", x: s.diameters, y: s.widths, z: grid(s.gradeability, (v) => v), showscale: false, name: `gradeability ${fmt(s.target_gradeability)} deg`,
        contours: { start: s.target_gradeability, end: s.target_gradeability, size: 1, coloring: "none", showlabels: true }, line: { color: "#d62728", width: 3 },
        showlegend: true, hoverinfo: "skip" });
    if (s.best && Math.abs(s.best.grouser_height - s.grouser_heights[k]) < 1e-12)
      traces.push({ type: "scatter", mode: "markers", x: [s.best.diameter], y: [s.best.width], name: `least power (${fmt(s.best.motor_power)} W)`,
        marker: { symbol: "star", size: 18, color: "#d62728", line: { color: "#000", width: 1 } } });
    traces.push({ type: "scatter", mode: "markers", x: [null], y: [null], name: "solid: feasible, pale: not", marker: { symbol: "square", size: 12, color: "#21918c" }, hoverinfo: "skip" });
    Plotly.react(sdiv, traces, { title: { text: `Wheel design map: motor power over diameter x width, grousers ${fmt(s.grouser_heights[k] * 1000)} mm`, font: { size: 16 } },
      height: 520, margin: { l: 80, r: 30, t: 60, b: 130 }, xaxis: { title: { text: "wheel diameter [m]" } }, yaxis: { title: { text: "wheel width [m]" } },
      legend: { orientation: "h", x: 0, y: -0.18, yanchor: "top" } }, { responsive: true, displaylogo: false });
  }
  gsel.addEventListener("change", () => last && last.result.sweep && drawSweep(last.result.sweep));
  $("#run-budget").addEventListener("click", (ev) => busy(ev.target, async () => {
    let c; try { c = await readCase(); } catch (e) { localError(e); return; }
    const body = withSave({ robot: c });
    status(c.sweep ? "Computing the budget and the wheel design sweep…" : "Computing the budget…");
    const r = await api("POST", "/api/robot/budget", body);
    if (!r.ok) { showRobotErrors(r); return; }
    clearErrors(); store.set("robot-case", c);
    showResult(r.data, c);
    const rid = r.headers.get("X-Run-Id");
    status(rid ? `Computed and saved as run ${rid}.` : "Computed the budget" + (r.data.sweep ? " and the wheel design sweep." : "."));
    if (rid) listRuns();
  }));
  async function listRuns() {
    const r = await api("GET", `/api/runs?kind=robot&limit=${KIND_RUNS}`);
    const w = $("#runs"); w.innerHTML = "";
    if (!r.ok) { showErrors(r); return; }
    const runs = r.data;
    if (!runs.length) { w.append(el("p", { class: "hint", text: "No saved robot runs yet (tick 'Save as a run' and compute)." })); return; }
    w.append(table(runs, [["name", "name"], ["created_at", "saved (UTC)"], ["title", "robot"], ["open", ""]], {
      text: ["name", "created_at", "title"],
      cell: (run, k) => (k === "open" ? el("td", {}, el("button", { type: "button", class: "secondary", text: "Open", onclick: () => openRun(run.id) }))
        : k === "name" ? el("td", { class: "text", text: run.name || "" })
        : k === "title" ? el("td", { class: "text", text: (run.inputs && run.inputs.robot && (run.inputs.robot.title || (run.inputs.robot.robot || {}).name)) || run.id })
        : k === "created_at" ? el("td", { class: "text", text: run.created_at.slice(0, 19).replace("T", " ") }) : null),
    }));
    moreRuns(w, r, "robot");
  }
  async function openRun(id) {
    const r = await api("GET", `/api/runs/${id}`);
    if (!r.ok) { showErrors(r); return; }
    current = null;
    let kase = r.data.inputs.robot;
    if (!kase && r.data.inputs.robot_id) {  // a run of a saved robot (POST /api/robot/budget with robot_id)
      const rec = await api("GET", `/api/robots/${r.data.inputs.robot_id}`);
      if (!rec.ok) { status(`Run ${id} was of the saved robot ${r.data.inputs.robot_id}, which is gone (${rec.status}).`); return; }
      kase = rec.data.data;
    }
    show(kase); showResult(r.data.result, kase);
    status(`Opened run ${id} (terramech ${r.data.terramech_version}).`);
  }
  await listRuns();
  const wanted = new URLSearchParams(location.search).get("run");  // Open on the Results sheet
  if (wanted) await openRun(wanted);
}

/* ------------------------------------------------------------------ Ballast */
/* the advice's tables as one CSV: a '# title' line, a header with units and the rows of each */
const BALLAST_TABLES = [
  ["summary", null, [["drawbar_force", "N"], ["slip_now", "-"], ["band_low", "-"], ["band_high", "-"], ["max_drawbar_force", "N"], ["shortfall", "N"], ["max_ballast", "kg"], ["verdict", ""]]],
  ["ballast placements", "options", [["placement", ""], ["ballast", "kg"], ["rear_slip", "-"], ["front_load", "N"], ["ballast_to_reach", "kg"], ["max_drawbar_force", "N"]]],
  ["pressure settings", "pressures", [["setting", ""], ["front", "Pa"], ["rear", "Pa"], ["rear_slip", "-"], ["front_slip", "-"], ["tractive_efficiency", "-"], ["fuel_rate", "L/h"], ["speed", "m/s"], ["max_drawbar_force", "N"]]],
  ["tyre sets", "tyre_sets", [["tractor", ""], ["setting", ""], ["front_tyre", ""], ["rear_tyre", ""], ["max_drawbar_force", "N"], ["rear_slip", "-"], ["reaches", ""]]],
];
function csvCell(v) {
  if (v === null || v === undefined) return "";
  const t = typeof v === "object" ? JSON.stringify(v) : String(v);
  return /[",\n]/.test(t) ? `"${t.replace(/"/g, '""')}"` : t;
}
function ballastCSV(a) {
  const out = [];
  for (const [title, key, cols] of BALLAST_TABLES) {
    const rows = key ? a[key] || [] : [{ ...a, band_low: a.band[0], band_high: a.band[1] }];
    if (!rows.length) continue;
    if (out.length) out.push("");
    out.push(`# ${title}`, cols.map(([k, u]) => (u ? `${k} [${u}]` : k)).join(","));
    rows.forEach((r) => out.push(cols.map(([k]) => csvCell(r[k])).join(",")));
  }
  return out.join("\n") + "\n";
}
async function initBallast() {
  const form = $("#ballast-form");
  const sel = $("#tractor-select");
  await fillPicker(sel, [["My tractors", await mine("tractors")], ["Catalogue", await cat("tractors")]], store.get("tractor"));
  await tyreSelects(form, ["front_tyre", "rear_tyre"], "(the tractor's)");
  const last = store.get("ballast-case");
  if (last) { fillForm(form, last); if (last.band) { $("[name=band_low]").value = last.band[0]; $("[name=band_high]").value = last.band[1]; } }
  let res = null;
  $("#download-json").addEventListener("click", () => res && download("terramech-ballast.json", JSON.stringify(res, null, 2), "application/json"));
  $("#download-csv").addEventListener("click", () => res && download("terramech-ballast.csv", ballastCSV(res), "text/csv"));
  const div = $("#plot");
  pngButton($("#download-png"), div, "terramech-ballast");
  $("#run-ballast").addEventListener("click", (ev) => busy(ev.target, async () => {
    let f; try { f = readForm(form); } catch (e) { localError(e); return; }
    const { band_low, band_high, ...body } = f;
    if (band_low !== undefined || band_high !== undefined) body.band = [band_low, band_high];
    status("Working out the ballast…");
    const r = await api("POST", "/api/tractor/ballast", withSave(body));
    if (!r.ok) {
      showErrors(r, form);
      // the band is two inputs here: its refusal goes next to the first
      const words = [...((r.data && r.data.errors) || []).map((e) => [e.field, e.message]), [String((r.data && r.data.detail) || "").split(/[\s:=]/)[0], r.data && r.data.detail]];
      for (const [f, text] of words) if (String(f).startsWith("band")) { const b = $("[data-field=band_low]", form); b.classList.add("invalid"); $(".err", b).textContent = text; }
      return;
    }
    clearErrors(form); store.set("ballast-case", body);
    res = r.data; showBallast(res);
    const rid = r.headers.get("X-Run-Id");
    status((rid ? `Saved as run ${rid}. ` : "") + "Done: " + res.verdict);
    if (rid) listRuns();
  }));
  async function listRuns() {
    const r = await api("GET", `/api/runs?kind=ballast&limit=${KIND_RUNS}`);
    const w = $("#runs"); w.innerHTML = "";
    if (!r.ok) { showErrors(r); return; }
    const runs = r.data;
    if (!runs.length) { w.append(el("p", { class: "hint", text: "No saved ballast runs yet (tick 'Save as a run' and advise)." })); return; }
    w.append(table(runs, [["name", "name"], ["created_at", "saved (UTC)"], ["tractor", "tractor"], ["drawbar", "drawbar force"], ["open", ""]], {
      text: ["name", "created_at", "tractor", "drawbar"],
      cell: (run, k) => (k === "open" ? el("td", {}, el("button", { type: "button", class: "secondary", text: "Open", onclick: () => openRun(run.id) }))
        : k === "name" ? el("td", { class: "text", text: run.name || "" })
        : k === "tractor" ? el("td", { class: "text", text: (run.inputs && run.inputs.tractor_id) || "" })
        : k === "drawbar" ? el("td", { class: "text", text: fmt(run.inputs && run.inputs.drawbar) })
        : k === "created_at" ? el("td", { class: "text", text: run.created_at.slice(0, 19).replace("T", " ") }) : null),
    }));
    moreRuns(w, r, "ballast");
  }
  async function openRun(id) {
    const r = await api("GET", `/api/runs/${id}`);
    if (!r.ok) { showErrors(r); return; }
    const { save, band, ...inputs } = r.data.inputs;
    fillForm(form, inputs);
    if (band) { $("[name=band_low]").value = band[0]; $("[name=band_high]").value = band[1]; }
    clearErrors(form); res = r.data.result; showBallast(res);
    status(`Opened run ${id} (terramech ${r.data.terramech_version}): ${res.verdict}`);
  }
  const wanted = new URLSearchParams(location.search).get("run");
  await listRuns();
  if (wanted) await openRun(wanted);
  function showBallast(a) {
    $("#result-card").hidden = false;
    $("#verdict").textContent = a.verdict;
    const w = $("#summary"); w.innerHTML = "";
    w.append(table([{ a: "working drawbar force", b: a.drawbar_force, u: "N" }, { a: "rear slip now (no ballast added)", b: a.slip_now, u: "-" },
      { a: "target rear-slip band", b: `${fmt(a.band[0])} to ${fmt(a.band[1])}`, u: "-" }, { a: "traction limit as it is", b: a.max_drawbar_force, u: "N" },
      { a: "shortfall", b: a.shortfall, u: "N" }, { a: "most ballast tried", b: a.max_ballast, u: "kg" }],
      [["a", "quantity"], ["b", "value"], ["u", "unit"]], { text: ["a", "u"] }));
    const o = $("#options"); o.innerHTML = "";
    o.append(table(a.options, [["placement", "ballast placed"], ["ballast", "least ballast into the band", "kg"], ["rear_slip", "rear slip there", "-"],
      ["front_load", "front axle load", "N"], ["ballast_to_reach", "least ballast to pull at all", "kg"], ["max_drawbar_force", "traction limit with the most ballast", "N"]], { text: ["placement"] }));
    const p = $("#pressures"); p.innerHTML = "";
    p.append(table(a.pressures, [["setting", "pressure setting"], ["front", "front", "Pa"], ["rear", "rear", "Pa"], ["rear_slip", "rear slip", "-"], ["front_slip", "front slip", "-"],
      ["tractive_efficiency", "tractive efficiency", "-"], ["fuel_rate", "fuel", "L/h"], ["speed", "speed", "m/s"], ["max_drawbar_force", "traction limit", "N"]], { text: ["setting"] }));
    const t = $("#tyre-sets"); t.innerHTML = "";
    $("#tyre-card").hidden = !(a.tyre_sets && a.tyre_sets.length);
    if (a.tyre_sets && a.tyre_sets.length)
      t.append(table(a.tyre_sets, [["tractor", "tyres of"], ["setting", "setting"], ["front_tyre", "front tyre"], ["rear_tyre", "rear tyre"], ["max_drawbar_force", "traction limit", "N"],
        ["rear_slip", "rear slip at the working force", "-"], ["reaches", "reaches the force"]], { text: ["tractor", "setting", "front_tyre", "rear_tyre"] }));
    $("#notes").innerHTML = ""; (a.notes || []).forEach((x) => $("#notes").append(el("li", { text: x })));
    // the traction limit of each way (as it is, each ballast placement, each pressure) against the working force
    const bars = [["as it is", a.max_drawbar_force], ...a.options.map((x) => [`${x.placement} ballast ${fmt(a.max_ballast)} kg`, x.max_drawbar_force]),
      ...a.pressures.map((x) => [`pressures: ${x.setting}`, x.max_drawbar_force])];
    Plotly.react(div, [{ type: "bar", orientation: "h", y: bars.map((b) => b[0]), x: bars.map((b) => b[1]), name: "traction limit", marker: { color: "#1f6f43" },
      hovertemplate: "%{y}: %{x:.4g} N<extra></extra>" },
      { type: "scatter", mode: "lines", x: [a.drawbar_force, a.drawbar_force], y: [bars[0][0], bars[bars.length - 1][0]], name: `working drawbar force ${fmt(a.drawbar_force)} N`,
        line: { color: "#b3261e", dash: "dash", width: 2 } }],
      { title: { text: "Traction limit of the tractor each way, and the working force", font: { size: 16 } }, height: Math.max(320, 60 + 46 * bars.length),
        margin: { l: 230, r: 30, t: 90, b: 60 }, xaxis: { title: { text: "drawbar force [N]" }, rangemode: "tozero" }, yaxis: { automargin: true, autorange: "reversed" },
        legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom" } }, { responsive: true, displaylogo: false });
  }
}

/* ------------------------------------------------------------------ start */
document.addEventListener("DOMContentLoaded", () => {
  const page = document.body.dataset.page;
  const lib = $("[data-library]");
  const init = lib ? () => initLibrary(lib) : { prediction: initPrediction, results: initResults, graphs: initGraphs, test: initTest, curve: initCurve, robot: initRobot, ballast: initBallast,
    compare: initCompare, identify: initIdentify, calibrate: initCalibrate, jobs: initJobs }[page];
  initSaveName();
  Promise.resolve(init ? init() : null)
    .catch((e) => { const fe = $("#form-error"); if (fe) fe.textContent = "Error on this page: " + (e && e.message ? e.message : e); console.error(e); })
    .finally(() => { document.body.dataset.ready = "1"; });  // the page has what it needs (tests wait for it)
});
