// mottle view: the page. Talks only to its own server (/api/*, /files/*); draws the image on
// canvases and the spectra as SVG.
"use strict";

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const SELECTED = "#ffd54a";
const PIN_COLOURS = ["#4fc3f7", "#ff8a65", "#81c784", "#ce93d8"];
const DASHES = ["", "6 4", "2 3", "8 3 2 3"];

const state = {
  info: null,
  display: "preview",   // "preview" or "band"
  product: null,        // cube whose band is shown
  band: 0,
  selected: null,       // {col, row, data}
  pins: [],             // [{col, row, data, colour}]
  overlay: "none",
  bandRequest: 0,
};

function el(tag, attrs = {}, text) {
  const e = tag.startsWith("svg:") ? document.createElementNS(SVG, tag.slice(4))
    : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

async function getJSON(url) {
  const r = await fetch(url);
  const body = await r.json();
  if (!r.ok) throw new Error(body.error || r.statusText);
  return body;
}

function fmt(v, digits = 4) {
  if (v === null || v === undefined) return "–";
  if (typeof v !== "number") return String(v);
  if (Number.isInteger(v)) return String(v);
  return Math.abs(v) >= 1000 || Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(3)
    : v.toPrecision(digits).replace(/\.?0+$/, "");
}

const product = (name) => state.info.products.find((p) => p.name === name);
const spectra = () => state.info.products.filter((p) => p.kind === "spectrum");
const labels = () => state.info.products.filter((p) => p.kind === "label");
const ignored = (p, v) => v === null || !Number.isFinite(v) ||
  (p.data_ignore_value !== null && v === p.data_ignore_value);

// ---- image -------------------------------------------------------------------------------

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error("cannot load " + url));
    img.src = url;
  });
}

function stretchParam() {
  const s = $("stretch").value;
  return s === "range" ? `range:${$("lo").value}:${$("hi").value}` : s;
}

async function drawBase() {
  const canvas = $("image");
  const ctx = canvas.getContext("2d");
  const n = ++state.bandRequest;
  if (state.display === "preview" && state.info.files["preview.png"]) {
    const img = await loadImage("/files/preview.png");
    if (n !== state.bandRequest) return;
    ctx.drawImage(img, 0, 0, canvas.width, canvas.height);
    $("limits").textContent = "";
    $("image").dataset.shown = "preview";
  } else if (state.product) {
    const url = `/api/band/${state.band}.png?product=${encodeURIComponent(state.product)}` +
      `&stretch=${encodeURIComponent(stretchParam())}`;
    const r = await fetch(url);
    if (!r.ok) { status((await r.json()).error); return; }
    const limits = r.headers.get("X-Stretch-Limits");
    const img = await loadImage(URL.createObjectURL(await r.blob()));
    if (n !== state.bandRequest) return;
    ctx.drawImage(img, 0, 0, canvas.width, canvas.height);
    URL.revokeObjectURL(img.src);
    $("limits").textContent = limits ? "grey 0–255 = " + limits.split(",").map((v) => fmt(+v)).join(" – ") : "no valid values";
    $("image").dataset.shown = `${state.product}:${state.band}`;
  }
  status("");
  drawPlot();
}

async function drawOverlay() {
  const canvas = $("overlay-canvas");
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  canvas.style.opacity = $("opacity").value / 100;
  const legend = $("legend");
  legend.replaceChildren();
  if (state.overlay === "material") {
    const img = await loadImage("/files/material.png");
    ctx.drawImage(img, 0, 0);
  }
  if (state.overlay === "material" || state.overlay === "none") {
    for (const m of state.info.materials || []) {
      if (!m.pixels && m.value !== 0) continue;
      const item = el("span", { class: "legend-item", "data-value": m.value });
      const sw = el("span", { class: "swatch" });
      sw.style.background = `rgb(${m.colour.join(",")})`;
      item.append(sw, `${m.name} `, el("span", { class: "muted" }, `${m.pixels.toLocaleString()} px`));
      legend.append(item);
    }
  } else if (state.overlay !== "none") {
    // A label product's first band, stretched min–max and coloured with a blue–yellow ramp.
    const r = await fetch(`/api/band/0.png?product=${encodeURIComponent(state.overlay)}&stretch=minmax`);
    if (!r.ok) return;
    const limits = (r.headers.get("X-Stretch-Limits") || "").split(",").map(Number);
    const img = await loadImage(URL.createObjectURL(await r.blob()));
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, canvas.width, canvas.height);
    for (let i = 0; i < px.data.length; i += 4) {
      const [cr, cg, cb] = ramp(px.data[i] / 255);
      px.data[i] = cr; px.data[i + 1] = cg; px.data[i + 2] = cb;
    }
    ctx.putImageData(px, 0, 0);
    const bar = el("span", { class: "colourbar" });
    bar.style.background = `linear-gradient(to right, ${[0, .25, .5, .75, 1].map((t) => `rgb(${ramp(t)})`).join(",")})`;
    legend.append(el("span", {}, state.overlay + " "), el("span", { class: "mono" }, fmt(limits[0]) + " "),
      bar, el("span", { class: "mono" }, " " + fmt(limits[1])));
  }
  highlightLegend();
}

// A perceptually ordered dark-blue → teal → yellow ramp (close to viridis), t in [0, 1].
function ramp(t) {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2);
  const f = x - i;
  return stops[i].map((a, k) => Math.round(a + f * (stops[i + 1][k] - a)));
}

function drawMarks() {
  const svg = $("marks");
  svg.replaceChildren();
  const mark = (p, colour, width) => {
    const r = Math.max(2, state.info.width / 80);
    svg.append(el("svg:rect", { x: p.col - r + .5, y: p.row - r + .5, width: 2 * r, height: 2 * r,
      fill: "none", stroke: colour, "stroke-width": width, "vector-effect": "non-scaling-stroke" }));
    svg.append(el("svg:rect", { x: p.col, y: p.row, width: 1, height: 1, fill: colour }));
  };
  state.pins.forEach((p) => mark(p, p.colour, 2));
  if (state.selected) mark(state.selected, SELECTED, 2.5);
}

// ---- pixels --------------------------------------------------------------------------------

async function select(col, row) {
  const { width, height } = state.info;
  col = Math.min(Math.max(col, 0), width - 1);
  row = Math.min(Math.max(row, 0), height - 1);
  try {
    const data = await getJSON(`/api/pixel?col=${col}&row=${row}`);
    state.selected = { col, row, data };
  } catch (e) { status(e.message); return; }
  drawMarks();
  drawPlot();
  showPixel();
  highlightLegend();
}

function showPixel() {
  const t = $("pixel-info");
  t.replaceChildren();
  const s = state.selected;
  if (!s) return;
  $("pixel-name").textContent = `col ${s.col}, row ${s.row}`;
  const rowOf = (k, v) => { const tr = el("tr"); tr.append(el("td", {}, k), v); t.append(tr); };
  if (s.data.material) {
    const td = el("td");
    const m = (state.info.materials || []).find((x) => x.value === s.data.material.value);
    if (m) { const sw = el("span", { class: "swatch" }); sw.style.background = `rgb(${m.colour.join(",")})`; td.append(sw); }
    td.append(`${s.data.material.name ?? "?"} (${s.data.material.value})`);
    rowOf("material", td);
  }
  for (const p of labels()) {
    const v = s.data[p.name];
    if (v !== null && typeof v === "object") {
      const td = el("td");
      v.bands.forEach((b, i) => {
        const line = el("div");
        const bar = el("span", { class: "bar" });
        bar.style.width = `${Math.max(0, Math.min(1, v.values[i])) * 60}px`;
        line.append(bar, `${b} ${fmt(v.values[i])}`);
        td.append(line);
      });
      rowOf(p.name, td);
    } else {
      rowOf(p.name, el("td", { class: "mono" }, ignored(p, v) ? `${fmt(v)} (no data)` : fmt(v)));
    }
  }
  const main = state.info.primary && product(state.info.primary);
  if (main && main.kind === "spectrum") {
    const v = s.data[main.name][state.band];
    rowOf(`${main.name} at ${fmt(main.wavelength[state.band])} µm`,
      el("td", { class: "mono" }, ignored(main, v) ? "no data" : fmt(v, 5)));
  }
}

function pin() {
  const s = state.selected;
  if (!s || state.pins.some((p) => p.col === s.col && p.row === s.row)) return;
  if (state.pins.length >= 4) state.pins.shift();
  const used = state.pins.map((p) => p.colour);
  const colour = PIN_COLOURS.find((c) => !used.includes(c));
  state.pins.push({ ...s, colour });
  showPins();
}

function showPins() {
  const box = $("pins");
  box.replaceChildren();
  state.pins.forEach((p, i) => {
    const row = el("div", { class: "pin" });
    const sw = el("span", { class: "swatch" });
    sw.style.background = p.colour;
    const name = p.data.material ? p.data.material.name : "";
    const rm = el("button", { title: "remove" }, "×");
    rm.onclick = () => { state.pins.splice(i, 1); showPins(); };
    row.append(sw, el("span", { class: "mono" }, `(${p.col}, ${p.row})`), el("span", {}, name ?? ""), rm);
    row.onclick = (e) => { if (e.target !== rm) select(p.col, p.row); };
    box.append(row);
  });
  drawMarks();
  drawPlot();
}

function highlightLegend() {
  const v = state.selected && state.selected.data.material && state.selected.data.material.value;
  for (const item of document.querySelectorAll(".legend-item")) {
    item.classList.toggle("current", Number(item.dataset.value) === v);
  }
}

// ---- spectrum plot -------------------------------------------------------------------------

function niceTicks(lo, hi, n) {
  const span = hi - lo || 1;
  const step0 = span / n;
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= step0);
  const ticks = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push(+t.toFixed(10));
  return ticks;
}

function drawPlot() {
  const svg = $("plot");
  svg.replaceChildren();
  const W = 640, H = 360, L = 56, R = 12, T = 14, B = 40;
  const series = [];
  const add = (pixel, colour, who) => {
    spectra().forEach((p, k) => {
      const values = pixel.data[p.name];
      if (values) series.push({ p, values, colour, dash: DASHES[k % DASHES.length], who, pixel });
    });
  };
  state.pins.forEach((p) => add(p, p.colour, `(${p.col}, ${p.row})`));
  if (state.selected) add(state.selected, SELECTED, "selected");
  if (!spectra().length) {
    svg.append(el("svg:text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, "no spectral cube in this folder"));
    return;
  }
  let wl = spectra().flatMap((p) => p.wavelength);
  const x0 = Math.min(...wl), x1 = Math.max(...wl);
  let y1 = 0, y0 = 0;
  for (const s of series) for (const v of s.values) if (!ignored(s.p, v)) { y1 = Math.max(y1, v); y0 = Math.min(y0, v); }
  if (y1 <= y0) y1 = y0 + 1;
  y1 *= 1.05;
  const X = (w) => L + (w - x0) / (x1 - x0 || 1) * (W - L - R);
  const Y = (v) => H - B - (v - y0) / (y1 - y0) * (H - T - B);
  for (const t of niceTicks(x0, x1, 8)) {
    svg.append(el("svg:line", { x1: X(t), x2: X(t), y1: T, y2: H - B, class: "grid" }));
    svg.append(el("svg:text", { x: X(t), y: H - B + 14, "text-anchor": "middle" }, fmt(t)));
  }
  for (const t of niceTicks(y0, y1, 6)) {
    svg.append(el("svg:line", { x1: L, x2: W - R, y1: Y(t), y2: Y(t), class: "grid" }));
    svg.append(el("svg:text", { x: L - 6, y: Y(t) + 4, "text-anchor": "end" }, fmt(t)));
  }
  svg.append(el("svg:rect", { x: L, y: T, width: W - L - R, height: H - T - B, fill: "none", class: "axis" }));
  svg.append(el("svg:text", { x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle" }, "wavelength (µm)"));
  svg.append(el("svg:text", { x: 14, y: (T + H - B) / 2, "text-anchor": "middle",
    transform: `rotate(-90 14 ${(T + H - B) / 2})` }, "value"));
  const main = product(state.info.primary);
  if (main && main.wavelength) {
    const w = main.wavelength[state.band];
    svg.append(el("svg:line", { x1: X(w), x2: X(w), y1: T, y2: H - B, class: "band-marker" }));
  }
  for (const s of series) {
    // One path; ignore values break the line.
    let d = "", pen = false;
    s.values.forEach((v, i) => {
      if (ignored(s.p, v)) { pen = false; return; }
      d += `${pen ? "L" : "M"}${X(s.p.wavelength[i]).toFixed(2)},${Y(v).toFixed(2)}`;
      pen = true;
    });
    const path = el("svg:path", { d: d || "M0,0", fill: "none", stroke: s.colour, "stroke-width": s.who === "selected" ? 2 : 1.5,
      "stroke-dasharray": s.dash, "data-product": s.p.name, "data-pixel": `${s.pixel.col},${s.pixel.row}` });
    path.dataset.values = JSON.stringify(s.values);
    svg.append(path);
  }
  // Legend: line styles = products, colours = pixels.
  let lx = L + 10;
  spectra().forEach((p, k) => {
    svg.append(el("svg:line", { x1: lx, x2: lx + 22, y1: T + 12, y2: T + 12, stroke: "#dfe3ea", "stroke-dasharray": DASHES[k % DASHES.length] }));
    svg.append(el("svg:text", { x: lx + 26, y: T + 16 }, p.name));
    lx += 40 + 7 * p.name.length;
  });
  if (state.selected) {
    const s = state.selected;
    svg.dataset.col = s.col;
    svg.dataset.row = s.row;
    if (main && s.data[main.name]) svg.dataset.values = JSON.stringify(s.data[main.name]);
    svg.dataset.product = main ? main.name : "";
  }
}

// ---- report --------------------------------------------------------------------------------

async function showReport() {
  if (!state.info.files["report.json"]) return;
  const rep = await getJSON("/files/report.json");
  const dl = el("dl");
  const scalar = (v) => v === null || ["string", "number", "boolean"].includes(typeof v);
  const text = (v) => typeof v === "number" ? fmt(v) : String(v);
  for (const [k, v] of Object.entries(rep)) {
    let shown;
    if (scalar(v)) shown = text(v);
    else if (Array.isArray(v) && v.every(scalar)) shown = v.length <= 6 ? v.map(text).join(", ") : `${v.length} values`;
    else if (Array.isArray(v)) shown = `${v.length} ${v.length === 1 ? "entry" : "entries"}` +
      (v.every((x) => x && x.name) ? ": " + v.map((x) => x.name).join(", ") : "");
    else if (typeof v === "object") shown = Object.entries(v).filter(([, x]) => scalar(x))
      .map(([a, x]) => `${a} ${text(x)}`).join(" · ");
    if (!shown) continue;
    dl.append(el("dt", {}, k.replace(/_/g, " ")), el("dd", {}, shown));
  }
  $("report").classList.remove("muted");
  $("report").replaceChildren(dl);
}

// ---- controls ------------------------------------------------------------------------------

function status(msg) { $("status").textContent = msg || ""; }

function setBand(k) {
  const p = product(state.product);
  if (!p) return;
  state.band = Math.min(Math.max(k, 0), p.bands - 1);
  $("band").value = state.band;
  const what = p.wavelength ? `${fmt(p.wavelength[state.band])} µm` : p.band_names[state.band];
  $("band-label").textContent = `band ${state.band + 1}/${p.bands} · ${what}`;
  setDisplay("band");
  showPixel();
}

function setDisplay(d) {
  state.display = d === "preview" && state.info.files["preview.png"] ? "preview" : "band";
  $("show-preview").checked = state.display === "preview";
  $("show-band").checked = state.display === "band";
  drawBase();
}

function setOverlay(name) {
  state.overlay = name;
  $("overlay").value = name;
  drawOverlay();
}

function wire() {
  $("show-preview").onchange = () => setDisplay("preview");
  $("show-band").onchange = () => setDisplay("band");
  $("band").oninput = () => setBand(+$("band").value);
  $("product").onchange = () => {
    state.product = $("product").value;
    const p = product(state.product);
    $("band").max = p.bands - 1;
    setBand(Math.min(state.band, p.bands - 1));
  };
  $("stretch").onchange = () => {
    const fixed = $("stretch").value === "range";
    $("lo").classList.toggle("hidden", !fixed);
    $("hi").classList.toggle("hidden", !fixed);
    setDisplay("band");
  };
  $("lo").onchange = $("hi").onchange = () => setDisplay("band");
  $("overlay").onchange = () => setOverlay($("overlay").value);
  $("opacity").oninput = () => { $("overlay-canvas").style.opacity = $("opacity").value / 100; };
  $("pin").onclick = pin;
  $("clear-pins").onclick = () => { state.pins = []; showPins(); };
  $("stage").addEventListener("click", (e) => {
    const r = $("image").getBoundingClientRect();
    const col = Math.floor((e.clientX - r.left) / r.width * state.info.width);
    const row = Math.floor((e.clientY - r.top) / r.height * state.info.height);
    select(col, row);
  });
  document.addEventListener("keydown", (e) => {
    // Form controls keep their own keys (arrows move a slider).
    if (["INPUT", "SELECT", "BUTTON"].includes(e.target.tagName) && !["[", "]"].includes(e.key)) return;
    const step = e.shiftKey ? 10 : 1;
    const s = state.selected || { col: state.info.width >> 1, row: state.info.height >> 1 };
    const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
    if (moves[e.key]) { select(s.col + moves[e.key][0], s.row + moves[e.key][1]); }
    else if (e.key === "[") setBand(state.band - 1);
    else if (e.key === "]") setBand(state.band + 1);
    else if (e.key === "p" || e.key === "P") pin();
    else if (e.key === "c" || e.key === "C") { state.pins = []; showPins(); }
    else if (e.key === "t" || e.key === "T") setDisplay(state.display === "preview" ? "band" : "preview");
    else if (e.key === "o" || e.key === "O") {
      const opts = [...$("overlay").options].map((o) => o.value);
      setOverlay(opts[(opts.indexOf(state.overlay) + 1) % opts.length]);
    } else return;
    e.preventDefault();
  });
}

async function main() {
  const info = await getJSON("/api/info");
  state.info = info;
  const main = product(info.primary);
  $("title").textContent = `${info.folder} · ${info.width}×${info.height} px` +
    (main ? ` · ${main.bands} bands` : "") +
    (main && main.wavelength ? ` · ${fmt(Math.min(...main.wavelength))}–${fmt(Math.max(...main.wavelength))} µm` : "");
  if (info.skipped.length) status("not shown: " + info.skipped.map((s) => `${s.file} (${s.reason})`).join("; "));
  for (const c of [$("image"), $("overlay-canvas")]) { c.width = info.width; c.height = info.height; }
  // The whole image fits the window's height (below the controls).
  $("stage").style.maxWidth = `calc((100vh - 200px) * ${info.width / info.height})`;
  $("marks").setAttribute("viewBox", `0 0 ${info.width} ${info.height}`);
  for (const p of info.products) $("product").append(el("option", { value: p.name }, p.name));
  $("overlay").append(el("option", { value: "none" }, "none"));
  if (info.files["material.png"] && info.materials) $("overlay").append(el("option", { value: "material" }, "material"));
  for (const p of labels()) $("overlay").append(el("option", { value: p.name }, p.name));
  $("show-preview").disabled = !info.files["preview.png"];
  wire();
  if (main) {
    state.product = main.name;
    $("product").value = main.name;
    $("band").max = main.bands - 1;
    // Start at the band nearest 0.86 µm (near infrared: vegetation bright, water dark).
    const start = main.wavelength ? main.wavelength.reduce((b, w, i, a) =>
      Math.abs(w - 0.86) < Math.abs(a[b] - 0.86) ? i : b, 0) : 0;
    setBand(start);
  }
  setDisplay("preview");
  setOverlay("none");
  showReport();
  await select(info.width >> 1, info.height >> 1);
  document.body.dataset.ready = "1";
}

main().catch((e) => status("error: " + e.message));
