// The aggpack mix-design page. It holds no model: it turns the form into the TOML and CSV files the CLI
// reads, posts them to the local API (`aggpack serve`), and shows the JSON documents and SVG charts it
// gets back. Unit conversion of the inputs is left to the files' `unit_weight_unit` key.

const $ = (sel, root = document) => root.querySelector(sel);
const $$ = (sel, root = document) => [...root.querySelectorAll(sel)];

const LB_FT3_IN_KG_M3 = 16.018463373960138; // 0.45359237 kg / 0.028316846592 m3 (display conversion only)
const MM_PER_IN = 25.4;

const state = {
  blend: null, // blend JSON document
  blendToml: null,
  method: null,
  blendSvg: null,
  zonesSvg: null,
  volumetrics: null,
  compaction: null,
  compactionSvg: null,
  log: null,
  logName: null,
};

// ---------- API ----------

class ApiError extends Error {
  constructor(message, field, status) {
    super(message);
    this.field = field;
    this.status = status;
  }
}

async function api(path, body, contentType = "text/plain; charset=utf-8") {
  let r;
  try {
    r = await fetch(path, { method: "POST", body, headers: { "Content-Type": contentType } });
  } catch (e) {
    throw new ApiError(`the aggpack server did not answer (${e.message}); is \`aggpack serve\` still running?`, "body", 0);
  }
  const ct = r.headers.get("Content-Type") || "";
  if (!r.ok) {
    let e = { error: `HTTP ${r.status}`, field: "body" };
    try {
      e = await r.json();
    } catch (_) {
      /* keep the status line */
    }
    throw new ApiError(e.error, e.field, r.status);
  }
  return ct.includes("json") ? r.json() : r.text();
}

function query(params) {
  const q = Object.entries(params)
    .filter(([, v]) => v !== undefined && v !== null && String(v).trim() !== "")
    .map(([k, v]) => `${encodeURIComponent(k)}=${encodeURIComponent(String(v).trim())}`)
    .join("&");
  return q ? `?${q}` : "";
}

// ---------- formatting ----------

const units = () => $("#units").value;

function num(v, digits = 4) {
  if (v === null || v === undefined) return "–";
  if (typeof v !== "number") return String(v);
  return v.toFixed(digits);
}

function size(mm) {
  if (mm === null || mm === undefined) return "–";
  return units() === "us" ? `${(mm / MM_PER_IN).toFixed(3)} in` : `${mm} mm`;
}

function cell(tag, text, attrs = {}) {
  const el = document.createElement(tag);
  el.textContent = text;
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  return el;
}

/// A table of rows [label, shown text, key, raw value, note]; the value cell carries data-key and, as
/// JSON, the exact value the API returned in data-value (null when it returned none).
function fillTable(table, rows, head) {
  table.replaceChildren();
  if (head) {
    const tr = document.createElement("tr");
    for (const h of head) tr.append(cell("th", h));
    table.append(tr);
  }
  for (const [label, shown, key, raw, note, noteClass] of rows) {
    const tr = document.createElement("tr");
    tr.append(cell("th", label, { scope: "row" }));
    const attrs = {};
    if (key) attrs["data-key"] = key;
    if (key) attrs["data-value"] = JSON.stringify(raw === undefined ? null : raw);
    tr.append(cell("td", shown, attrs));
    if (note !== undefined) tr.append(cell("td", note, { class: noteClass ? `note ${noteClass}` : "note" }));
    table.append(tr);
  }
}

function showSvg(container, svg) {
  const url = URL.createObjectURL(new Blob([svg], { type: "image/svg+xml" }));
  const img = document.createElement("img");
  img.src = url;
  img.alt = "chart";
  container.replaceChildren(img);
}

function download(name, mime, data) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([data], { type: mime }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
}

async function downloadPng(name, svg) {
  const img = new Image();
  img.src = URL.createObjectURL(new Blob([svg], { type: "image/svg+xml" }));
  await img.decode();
  const c = document.createElement("canvas");
  c.width = img.naturalWidth;
  c.height = img.naturalHeight;
  const g = c.getContext("2d");
  g.fillStyle = "white";
  g.fillRect(0, 0, c.width, c.height);
  g.drawImage(img, 0, 0);
  c.toBlob((b) => download(name, "image/png", b), "image/png");
}

function csvOf(rows) {
  return rows.map((r) => r.map((v) => (/[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : v)).join(",")).join("\n") + "\n";
}

// ---------- TOML building (the CLI's file formats) ----------

/// A value typed in a field as a TOML token: a number as a number, anything else as a string (the
/// library then names the field that is not a number).
function tomlValue(raw) {
  const t = String(raw).trim();
  if (/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) && Number.isFinite(Number(t))) return String(Number(t));
  return JSON.stringify(t);
}

function tomlLine(key, raw) {
  return raw === undefined || raw === null || String(raw).trim() === "" ? "" : `${key} = ${tomlValue(raw)}\n`;
}

/// The gradation text of a card as the CLI's CSV (`sieve_mm,percent_passing`), or TOML when it is TOML.
function gradationFile(text) {
  if (/^\s*[A-Za-z_]+\s*=/m.test(text)) return { body: text, format: "toml" };
  // `#4` is a sieve; `# text` is a comment.
  const lines = text.split(/\r?\n/).map((l) => l.trim()).filter((l) => l && !/^#(?!\d)/.test(l));
  const out = ["sieve_mm,percent_passing"];
  lines.forEach((l, i) => {
    let cells;
    if (l.includes("\t")) cells = l.split("\t");
    else if (/[;,]/.test(l)) cells = l.split(/[;,]/);
    else {
      const m = l.match(/^(.*\S)\s+(\S+)$/);
      cells = m ? [m[1], m[2]] : [l];
    }
    cells = cells.map((c) => c.trim()).filter((c) => c !== "");
    const header = i === 0 && cells.length >= 2 && !/\d/.test(cells[cells.length - 1]);
    if (!header) out.push(cells.map((c) => (c.includes(",") ? `"${c}"` : c)).join(","));
  });
  return { body: out.join("\n") + "\n", format: "csv" };
}

// ---------- stockpile cards ----------

function cards() {
  return $$("#stockpiles .stockpile");
}

function addCard(values = {}) {
  const node = $("#stockpile-template").content.firstElementChild.cloneNode(true);
  const n = cards().length;
  $(".sp-name", node).value = values.name ?? `Stockpile ${n + 1}`;
  $(".sp-role", node).value = values.role ?? ["coarse", "fine", "filler"][Math.min(n, 2)];
  for (const [cls, key] of [[".sp-gsb", "gsb"], [".sp-luw", "luw"], [".sp-ruw", "ruw"], [".sp-share", "share"]]) {
    if (values[key] !== undefined && values[key] !== null) $(cls, node).value = values[key];
  }
  if (values.mass != null) {
    $(".sp-mass", node).value = values.mass;
    $(".sp-mass-slider", node).value = values.mass;
  }
  if (values.gradation) $(".sp-gradation", node).value = values.gradation;
  node.parsed = null;
  $("#stockpiles").append(node);
  wireCard(node);
  refreshCardModes();
  if (values.gradation) validateCard(node);
  return node;
}

function wireCard(node) {
  let timer = null;
  $(".sp-gradation", node).addEventListener("input", () => {
    clearTimeout(timer);
    timer = setTimeout(() => validateCard(node), 350);
  });
  $(".sp-role", node).addEventListener("change", refreshCardModes);
  $(".sp-remove", node).addEventListener("click", () => {
    node.remove();
    refreshCardModes();
  });
  const mass = $(".sp-mass", node);
  const slider = $(".sp-mass-slider", node);
  mass.addEventListener("input", () => {
    slider.value = mass.value;
    if (state.method === "mass" && state.blend) runBlend();
  });
  slider.addEventListener("input", () => {
    mass.value = slider.value;
    if (state.method === "mass" && state.blend) runBlend();
  });
  $(".sp-file", node).addEventListener("change", async (ev) => {
    const f = ev.target.files[0];
    if (f) await uploadInto(node, f);
  });
}

function refreshCardModes() {
  const method = $('input[name="method"]:checked').value;
  $("#bailey-options").hidden = method !== "bailey";
  $("#mass-hint").hidden = method !== "mass";
  for (const node of cards()) {
    const role = $(".sp-role", node).value;
    node.dataset.role = role;
    node.dataset.method = method;
  }
}

function cardError(node, message) {
  const e = $(".sp-error", node);
  e.textContent = message || "";
  node.classList.toggle("has-error", Boolean(message));
}

/// Checks a card's gradation with the library (`/api/stockpile`, then its `aggpack gradation` report).
async function validateCard(node) {
  const text = $(".sp-gradation", node).value;
  node.parsed = null;
  if (!text.trim()) {
    cardError(node, "");
    $(".sp-info", node).textContent = "";
    return null;
  }
  const f = gradationFile(text);
  const q = query({ format: f.format, name: $(".sp-name", node).value || "stockpile" });
  try {
    const parsed = await api(`/api/stockpile${q}`, f.body);
    const report = await api(`/api/gradation${q}`, f.body);
    node.parsed = parsed;
    cardError(node, "");
    $(".sp-info", node).textContent =
      `${parsed.sieves_mm.length} sieves; NMAS ${size(report.nmas_mm)}, maximum size ${size(report.max_size_mm)}`;
    return parsed;
  } catch (e) {
    cardError(node, e.message);
    $(".sp-info", node).textContent = "";
    return null;
  }
}

function gradationRows(p) {
  return p.sieves_mm.map((s, i) => `${s}\t${p.passing_pct[i]}`).join("\n");
}

function uwShown(kgm3) {
  if (kgm3 === null || kgm3 === undefined) return "";
  return units() === "us" ? String(Number((kgm3 / LB_FT3_IN_KG_M3).toFixed(3))) : String(kgm3);
}

function fillCard(node, p) {
  if (p.name) $(".sp-name", node).value = p.name;
  if (p.bulk_specific_gravity != null) $(".sp-gsb", node).value = p.bulk_specific_gravity;
  if (p.loose_unit_weight_kg_m3 != null) $(".sp-luw", node).value = uwShown(p.loose_unit_weight_kg_m3);
  if (p.rodded_unit_weight_kg_m3 != null) $(".sp-ruw", node).value = uwShown(p.rodded_unit_weight_kg_m3);
  $(".sp-gradation", node).value = gradationRows(p);
}

async function uploadInto(node, file) {
  try {
    let parsed;
    const name = file.name.replace(/\.[^.]*$/, "");
    if (/\.(xlsx|xlsm|xls|ods)$/i.test(file.name)) {
      parsed = await api(`/api/stockpile/xlsx`, await file.arrayBuffer(), "application/octet-stream");
    } else {
      const text = await file.text();
      const format = /\.csv$/i.test(file.name) ? "csv" : /\.toml$/i.test(file.name) ? "toml" : undefined;
      parsed = await api(`/api/stockpile${query({ format, name })}`, text);
    }
    if (!parsed.name) parsed.name = name;
    fillCard(node, parsed);
    await validateCard(node);
  } catch (e) {
    cardError(node, `${file.name}: ${e.message}`);
  }
}

// ---------- blend ----------

function method() {
  return $('input[name="method"]:checked').value;
}

function stockpileToml(node, parsed, extra) {
  let s = tomlLine("name", $(".sp-name", node).value);
  s += extra;
  s += `sieves = [${parsed.sieves_mm.join(", ")}]\n`;
  s += `percent_passing = [${parsed.passing_pct.join(", ")}]\n`;
  s += tomlLine("bulk_specific_gravity", $(".sp-gsb", node).value);
  return s;
}

/// The current design as the CLI's file: a Bailey design (`aggpack blend --bailey`) or a mass blend.
async function designToml() {
  const list = cards();
  if (!list.length) throw new ApiError("add a stockpile first", "stockpiles", 400);
  for (const node of list) {
    if (!node.parsed) await validateCard(node);
    if (!node.parsed) {
      throw new ApiError(
        `stockpile "${$(".sp-name", node).value}": fix its gradation first (${$(".sp-error", node).textContent || "empty"})`,
        "stockpiles",
        400,
      );
    }
  }
  const uwUnit = units() === "us" ? 'unit_weight_unit = "lb/ft3"\n' : "";
  if (method() === "mass") {
    let s = "# Mass blend (aggpack blend FILE), written by the aggpack page.\n";
    for (const node of list) {
      s += `\n[[stockpile]]\n${stockpileToml(node, node.parsed, tomlLine("mass_pct", $(".sp-mass", node).value))}`;
    }
    return s;
  }
  let s = "# Bailey design (aggpack blend --bailey FILE), written by the aggpack page.\n";
  s += tomlLine("cuw_pct_of_luw", $("#cuw").value);
  s += tomlLine("pcs_mm", $("#pcs").value);
  s += `correction = "${$("#correction").value}"\n`;
  const fillers = list.filter((n) => $(".sp-role", n).value === "filler");
  if (fillers.length > 1) throw new ApiError("a Bailey design takes one filler stockpile", "stockpiles", 400);
  for (const role of ["coarse", "fine"]) {
    for (const node of list.filter((n) => $(".sp-role", n).value === role)) {
      let extra = tomlLine("share_pct", $(".sp-share", node).value) + uwUnit;
      if (role === "coarse") extra += tomlLine("loose_unit_weight_kg_m3", $(".sp-luw", node).value);
      else extra += tomlLine("rodded_unit_weight_kg_m3", $(".sp-ruw", node).value);
      s += `\n[[${role}]]\n${stockpileToml(node, node.parsed, extra)}`;
    }
  }
  const filler = Number($("#filler").value || 0);
  if (fillers.length === 1) {
    s += `\n[filler]\n${stockpileToml(fillers[0], fillers[0].parsed, tomlLine("mass_pct", $("#filler").value || "0"))}`;
  } else if (filler > 0) {
    throw new ApiError("a filler % is set but no stockpile has the role filler", "filler", 400);
  }
  return s;
}

function blendError(e) {
  $("#blend-error").textContent = e ? e.message : "";
  for (const node of cards()) node.classList.remove("blend-fault");
  if (!e) return;
  const m = /(coarse|fine)\[(\d+)\]/.exec(e.message);
  if (m) {
    const group = cards().filter((n) => $(".sp-role", n).value === m[1]);
    const node = group[Number(m[2])];
    if (node) {
      node.classList.add("blend-fault");
      cardError(node, e.message);
    }
  } else if (/\bfiller\b/.test(e.message) && e.field !== "body") {
    $("#filler").classList.add("invalid");
  }
}

let blendRun = 0;

async function runBlend() {
  // Live updates may overlap: only the latest run shows its answer.
  const run = ++blendRun;
  let toml;
  try {
    toml = await designToml();
    const m = method();
    const q = query({ method: m });
    const doc = await api(`/api/blend${q}`, toml);
    const svg = await api(`/api/plot/blend${q}`, toml);
    const zonesSvg = m === "bailey" ? await api(`/api/plot/zones`, toml) : null;
    if (run !== blendRun) return;
    blendError(null);
    $("#filler").classList.remove("invalid");
    Object.assign(state, { blend: doc, blendToml: toml, method: m, blendSvg: svg, zonesSvg });
    renderBlend(doc);
    showSvg($("#blend-chart"), svg);
    renderZones();
  } catch (e) {
    if (run === blendRun) blendError(e);
  }
}

/// The note of a Bailey ratio: its recommended range (the report's `recommended_ranges`) and whether the
/// ratio lies in it.
function rangeNote(bailey, key) {
  const r = bailey.recommended_ranges && bailey.recommended_ranges[key];
  const v = bailey[key];
  if (!r) return ["no recommended range for this NMAS", ""];
  const inside = typeof v === "number" && v >= r.min && v <= r.max;
  return [`recommended ${r.min.toFixed(2)} to ${r.max.toFixed(2)} (coarse-graded, E-C044)${inside ? "" : ": outside"}`, inside ? "pass" : "fail"];
}

function renderBlend(doc) {
  $("#blend-results").hidden = false;
  const r = doc.report;
  const prop = doc.proportions.map((p, i) => [p.name, `${num(p.mass_pct, 2)} %`, `proportions.${i}.mass_pct`, p.mass_pct]);
  if (doc.bailey) {
    const b = doc.bailey;
    prop.push(
      ["coarse aggregate", `${num(b.coarse_pct, 2)} %`, "bailey.coarse_pct", b.coarse_pct],
      ["  before the PCS correction", `${num(b.coarse_pct_uncorrected, 2)} %`, "bailey.coarse_pct_uncorrected", b.coarse_pct_uncorrected],
      ["fine aggregate", `${num(b.fine_pct, 2)} %`, "bailey.fine_pct", b.fine_pct],
      ["filler", `${num(b.filler_pct, 2)} %`, "bailey.filler_pct", b.filler_pct],
      ["coarse packing density", num(b.coarse_packing_density), "bailey.coarse_packing_density", b.coarse_packing_density],
      ["voids in the coarse aggregate", num(b.voids_in_coarse), "bailey.voids_in_coarse", b.voids_in_coarse],
      ["fine packing density", num(b.fine_packing_density), "bailey.fine_packing_density", b.fine_packing_density],
    );
  }
  fillTable($("#proportions"), prop);
  const bl = r.bailey || {};
  const fg = bl.fine_graded || {};
  const rr = r.rrsb || {};
  const cls = r.m323_classification;
  const rows = [
    ["NMAS (Superpave, 10 %)", size(r.nmas_mm), "report.nmas_mm", r.nmas_mm],
    ["maximum size", size(r.max_size_mm), "report.max_size_mm", r.max_size_mm],
    ["M 323 classification", cls ? `${cls.class} (${num(cls.passing_pct, 1)} % passing ${size(cls.pcs_mm)}; limit ${cls.limit_pct} %)` : "–", "report.m323_classification.class", cls ? cls.class : null],
    ["restricted zone", r.restricted_zone_inside_mm === null ? "no zone for this NMAS" : r.restricted_zone_inside_mm.length ? `inside at ${r.restricted_zone_inside_mm.map(size).join(", ")}` : "clear", "report.restricted_zone_inside_mm", r.restricted_zone_inside_mm],
    ["Bailey NMAS (15 %)", size(bl.nmas_mm), "report.bailey.nmas_mm", bl.nmas_mm],
    ["Bailey sieves HCS / PCS / SCS / TCS", [bl.hcs_mm, bl.pcs_mm, bl.scs_mm, bl.tcs_mm].map(size).join(" / "), "report.bailey.pcs_mm", bl.pcs_mm],
    ["CA ratio", num(bl.ca_ratio, 3), "report.bailey.ca_ratio", bl.ca_ratio, ...rangeNote(bl, "ca_ratio")],
    ["FAc ratio", num(bl.fac_ratio, 3), "report.bailey.fac_ratio", bl.fac_ratio, ...rangeNote(bl, "fac_ratio")],
    ["FAf ratio", num(bl.faf_ratio, 3), "report.bailey.faf_ratio", bl.faf_ratio, ...rangeNote(bl, "faf_ratio")],
    ["fine-graded CA / FAc / FAf", [fg.ca_ratio, fg.fac_ratio, fg.faf_ratio].map((v) => num(v, 3)).join(" / "), "report.bailey.fine_graded.ca_ratio", fg.ca_ratio],
    ["RRSB d_r", rr.dr_mm === undefined ? "–" : `${num(rr.dr_mm, 3)} mm`, "report.rrsb.dr_mm", rr.dr_mm],
    ["RRSB n", num(rr.n, 4), "report.rrsb.n", rr.n],
    ["RRSB RMS residual", rr.rms_residual_pct === undefined ? "–" : `${num(rr.rms_residual_pct, 2)} points (${rr.n_points} sieves)`, "report.rrsb.rms_residual_pct", rr.rms_residual_pct],
    ["RDPI", num(r.rdpi, 2), "report.rdpi", r.rdpi],
  ];
  fillTable($("#summary"), rows);
  const st = $("#sieve-table");
  st.replaceChildren();
  const h = document.createElement("tr");
  for (const t of ["sieve", "% passing", "% retained", "max. density line", "M 323 min", "M 323 max", "control"]) h.append(cell("th", t));
  st.append(h);
  for (const s of r.sieves) {
    const tr = document.createElement("tr");
    tr.append(cell("th", units() === "us" ? s.label : `${s.sieve_mm} mm (${s.label.replace(/ \(.*\)$/, "")})`, { scope: "row" }));
    tr.append(cell("td", num(s.passing_pct, 1)), cell("td", num(s.retained_pct, 1)), cell("td", num(s.mdl_passing_pct, 1)));
    tr.append(cell("td", num(s.control_min_pct, 0)), cell("td", num(s.control_max_pct, 0)));
    tr.append(cell("td", s.control_pass === null ? "" : s.control_pass ? "pass" : "FAIL", { class: s.control_pass === false ? "fail" : "" }));
    st.append(tr);
  }
  const notes = $("#blend-notes");
  notes.replaceChildren(...r.notes.map((n) => cell("li", n)));
}

function renderZones() {
  const doc = state.blend;
  const z = doc && doc.zone;
  $("#zones-empty").hidden = Boolean(z);
  $("#zones-results").hidden = !z;
  if (!z) return;
  const [dc, df] = [z.coarse_representative_mm, z.fine_representative_mm];
  fillTable($("#zones-table"), [
    ["zone of the blend", z.zone, "zone.zone", z.zone, ({ CP: "coarse pack", CDP: "coarse-dense pack", FDP: "fine-dense pack", FP: "fine pack" })[z.zone]],
    ["mass of fine fraction", `${num(z.mff_pct, 2)} %`, "zone.mff_pct", z.mff_pct, "fine aggregate + filler"],
    ["MFF at CDT", `${num(z.mff_cdt_pct, 2)} %`, "zone.mff_cdt_pct", z.mff_cdt_pct, "CP up to here"],
    ["MFF at DFT(k=1)", `${num(z.mff_dft_k1_pct, 2)} %`, "zone.mff_dft_k1_pct", z.mff_dft_k1_pct, "CDP up to here"],
    ["MFF at DFT(k=2)", `${num(z.mff_dft_k2_pct, 2)} %`, "zone.mff_dft_k2_pct", z.mff_dft_k2_pct, "FDP up to here, FP beyond"],
    ["k of the blend's DFT", num(z.k_at_mff, 3), "zone.k_at_mff", z.k_at_mff],
    ["representative sizes D_c / D_f", `${num(dc, 3)} / ${num(df, 3)} mm`, "zone.coarse_representative_mm", dc],
    ["size ratio D_f / D_c", num(z.size_ratio, 4), "zone.size_ratio", z.size_ratio],
    ["void ratios e_c / e_f", `${num(z.coarse_void_ratio, 3)} / ${num(z.fine_void_ratio, 3)}`, "zone.coarse_void_ratio", z.coarse_void_ratio],
    ["coordination number CN_c", num(z.cn_c, 2), "zone.cn_c", z.cn_c],
    ["SRF", num(z.srf, 4), "zone.srf", z.srf, z.srf_clamped ? "clamped to 0: size ratio below 0.0671" : ""],
  ]);
  const c = doc.compactability && doc.compactability.prediction;
  if (c) {
    fillTable($("#compactability-table"), [
      ["normalised initial density, no filler (Table 4.10)", num(c.id_norm_no_filler, 3), "compactability.prediction.id_norm_no_filler", c.id_norm_no_filler],
      ["normalised compaction slope, no filler (Table 4.10)", num(c.cs_norm_no_filler, 3), "compactability.prediction.cs_norm_no_filler", c.cs_norm_no_filler],
      ["normalised initial density, with filler (Table 4.13)", num(c.id_norm_with_filler, 3), "compactability.prediction.id_norm_with_filler", c.id_norm_with_filler],
      ["normalised compaction slope, with filler (Table 4.13)", num(c.cs_norm_with_filler, 3), "compactability.prediction.cs_norm_with_filler", c.cs_norm_with_filler],
      ["Eq 4.14 balance CS_norm − ID_norm", num(c.eq_4_14_balance, 3), "compactability.prediction.eq_4_14_balance", c.eq_4_14_balance, c.eq_4_14_balance > 0 ? "skeleton-dominated: stronger structure, harder to compact" : "packing-dominated: compacts easily, weaker skeleton"],
    ]);
    const w = $("#compactability-warning");
    w.hidden = !c.extrapolated;
    w.textContent = c.extrapolated
      ? "Outside the range the models were fitted on (dissertation Table 4.8): an extrapolation. 0 to 1 spans the dissertation's 15 mixtures."
      : "";
  } else {
    fillTable($("#compactability-table"), [["predicted compactability", "undefined (no RDPI or RRSB fit)", "compactability", null]]);
  }
  if (state.zonesSvg) showSvg($("#zones-chart"), state.zonesSvg);
}

// ---------- volumetrics ----------

function formError(form, errorBox, e) {
  for (const el of $$(".input-error", form)) el.remove();
  for (const el of $$(".invalid", form)) el.classList.remove("invalid");
  errorBox.textContent = e ? e.message : "";
  if (!e) return;
  const names = $$("input[name], select[name]", form).map((i) => i.name);
  const field = names.includes(e.field) ? e.field : names.find((n) => new RegExp(`\\b${n}\\b`).test(e.message));
  const input = field && $(`[name="${field}"]`, form);
  if (input) {
    input.classList.add("invalid");
    input.closest("label").after(cell("div", e.message, { class: "input-error field-error", role: "alert" }));
  }
}

/// The volumetrics form as a specimen file (`aggpack volumetrics FILE`).
function specimenToml() {
  let toml = "# Specimen (aggpack volumetrics FILE), written by the aggpack page.\n";
  for (const i of $$("#volumetrics-form input[name]")) toml += tomlLine(i.name, i.value);
  return toml;
}

/// Fills the volumetrics form from a specimen file's `key = value` lines (the library checks the values).
function fillSpecimen(text) {
  for (const i of $$("#volumetrics-form input[name]")) i.value = "";
  for (const line of text.split(/\r?\n/)) {
    const m = /^\s*([a-z0-9_]+)\s*=\s*([^#]+)/.exec(line);
    const i = m && $(`#volumetrics-form [name="${m[1]}"]`);
    if (i) i.value = m[2].trim().replace(/^"(.*)"$/, "$1");
  }
}

async function runVolumetrics() {
  const form = $("#volumetrics-form");
  const toml = specimenToml();
  try {
    const doc = await api("/api/volumetrics", toml);
    state.volumetrics = doc;
    formError(form, $("#volumetrics-error"), null);
    renderVolumetrics(doc);
  } catch (e) {
    formError(form, $("#volumetrics-error"), e);
  }
}

function renderVolumetrics(v) {
  $("#volumetrics-results").hidden = false;
  const rows = [
    ["Va, air voids", `${num(v.va_pct, 2)} %`, "va_pct", v.va_pct],
    ["%Gmm", num(v.pct_gmm, 2), "pct_gmm", v.pct_gmm],
    ["VMA", `${num(v.vma_pct, 2)} %`, "vma_pct", v.vma_pct],
    ["VFA", `${num(v.vfa_pct, 2)} %`, "vfa_pct", v.vfa_pct],
    ["Gse", num(v.gse, 4), "gse", v.gse],
    ["Pba, absorbed binder (% of aggregate)", `${num(v.pba_pct, 3)} %`, "pba_pct", v.pba_pct],
    ["Pbe, effective binder (% of mix)", `${num(v.pbe_pct, 3)} %`, "pbe_pct", v.pbe_pct],
  ];
  if (v.dust_proportion !== null) rows.push(["dust proportion", num(v.dust_proportion, 3), "dust_proportion", v.dust_proportion]);
  fillTable($("#volumetrics-table"), rows);
  const ct = $("#checks-table");
  ct.replaceChildren();
  if (v.spec) {
    const h = document.createElement("tr");
    for (const t of ["check", "value", "limits", "result", "margin"]) h.append(cell("th", t));
    ct.append(h);
    for (const c of v.spec.checks) {
      const tr = document.createElement("tr");
      const lim = c.min != null && c.max != null ? `${c.min} to ${c.max}` : c.min != null ? `≥ ${c.min}` : c.max != null ? `≤ ${c.max}` : "";
      tr.append(cell("th", c.name, { scope: "row" }), cell("td", num(c.value, 3)), cell("td", lim));
      tr.append(cell("td", c.pass ? "PASS" : "FAIL", { class: c.pass ? "pass" : "fail" }), cell("td", (c.margin >= 0 ? "+" : "") + num(c.margin, 3)));
      ct.append(tr);
    }
  } else {
    ct.append(cell("caption", "Give the NMAS to check against AASHTO M 323."));
  }
  $("#volumetrics-notes").replaceChildren(...(v.warnings || []).map((w) => cell("li", w)));
}

// ---------- compaction ----------

function compactionParams() {
  const p = {};
  for (const i of $$("#compaction-form [name]")) p[i.name] = i.value;
  p.name = state.logName || "log";
  return p;
}

async function runCompaction() {
  const form = $("#compaction-form");
  if (!state.log) {
    formError(form, $("#compaction-error"), new ApiError("choose a gyratory log file first", "log", 400));
    return;
  }
  const q = query(compactionParams());
  try {
    const doc = await api(`/api/compaction${q}`, state.log);
    const svg = await api(`/api/plot/compaction${q}`, state.log);
    Object.assign(state, { compaction: doc, compactionSvg: svg });
    formError(form, $("#compaction-error"), null);
    renderCompaction(doc);
    showSvg($("#compaction-chart"), svg);
  } catch (e) {
    formError(form, $("#compaction-error"), e.field === "body" ? Object.assign(e, { message: `${state.logName}: ${e.message}` }) : e);
  }
}

function renderCompaction(r) {
  $("#compaction-results").hidden = false;
  const lp = r.locking_points || {};
  const f = (v) => (v === null || v === undefined ? "–" : String(v));
  fillTable($("#compaction-table"), [
    [`initial density at Nini = ${r.nini}`, `${num(r.initial_density_pct_gmm, 2)} %Gmm`, "initial_density_pct_gmm", r.initial_density_pct_gmm],
    [`%Gmm at Ndes = ${r.ndes}`, num(r.pct_gmm_at_ndes, 2), "pct_gmm_at_ndes", r.pct_gmm_at_ndes],
    ["%Gmm at Nmax", num(r.pct_gmm_at_nmax, 2), "pct_gmm_at_nmax", r.pct_gmm_at_nmax],
    ["compaction slope (per log10 N, Nini to Ndes)", num(r.compaction_slope, 3), "compaction_slope", r.compaction_slope, `R² ${num(r.compaction_slope_r2, 4)}, ${r.compaction_slope_points} points`],
    [`locking point (${r.locking_point_rule})`, f(r.locking_point), "locking_point", r.locking_point, `height resolution ${r.height_resolution_mm} mm`],
    ["locking points: original / 3-2-2 / 2-1 / 2-2 / 2-3", [lp.original, lp.original_3_2_2, lp.lp_2_1, lp.lp_2_2, lp.lp_2_3].map(f).join(" / "), "locking_points", r.locking_points],
    ["CEI", num(r.cei, 2), "cei", r.cei, `Nini to ${r.cei_limit_pct_gmm} %Gmm`],
    ["TDI", num(r.tdi, 2), "tdi", r.tdi, `${r.cei_limit_pct_gmm} to ${r.tdi_limit_pct_gmm} %Gmm`],
    ["T 312 correction factor", num(r.correction_factor, 4), "correction_factor", r.correction_factor],
  ]);
  $("#compaction-notes").replaceChildren(...(r.warnings || []).map((w) => cell("li", w)));
}

// ---------- design files ----------

async function openDesign(text, name) {
  try {
    const d = await api(`/api/design`, text);
    $("#stockpiles").replaceChildren();
    $(`input[name="method"][value="${d.method}"]`).checked = true;
    if (d.method === "bailey") {
      $("#cuw").value = d.cuw_pct_of_luw;
      $("#pcs").value = d.pcs_mm ?? "";
      $("#correction").value = d.correction;
      $("#filler").value = d.filler_pct ?? 0;
    }
    for (const s of d.stockpiles) {
      const node = addCard({ name: s.file.name, role: s.role, share: s.share_pct, mass: s.mass_pct });
      fillCard(node, s.file);
    }
    refreshCardModes();
    await Promise.all(cards().map(validateCard));
    blendError(null);
  } catch (e) {
    blendError(Object.assign(e, { message: `${name}: ${e.message}` }));
  }
}

// ---------- wiring ----------

function showView(name) {
  for (const b of $$("#tabs button")) b.setAttribute("aria-selected", String(b.dataset.view === name));
  for (const v of $$(".view")) v.hidden = v.id !== `view-${name}`;
}

const downloads = {
  "blend-json": () => download("blend.json", "application/json", JSON.stringify(state.blend, null, 2)),
  "sieves-csv": () =>
    download(
      "blend_sieves.csv",
      "text/csv",
      csvOf([
        ["sieve_mm", "passing_pct", "retained_pct", "mdl_passing_pct", "control_min_pct", "control_max_pct", "control_pass"],
        ...state.blend.report.sieves.map((s) => [s.sieve_mm, s.passing_pct, s.retained_pct, s.mdl_passing_pct ?? "", s.control_min_pct ?? "", s.control_max_pct ?? "", s.control_pass ?? ""]),
      ]),
    ),
  "blend-svg": () => download("blend.svg", "image/svg+xml", state.blendSvg),
  "blend-png": () => downloadPng("blend.png", state.blendSvg),
  "zones-json": () => download("zone.json", "application/json", JSON.stringify({ zone: state.blend.zone, compactability: state.blend.compactability }, null, 2)),
  "zones-svg": () => download("zone.svg", "image/svg+xml", state.zonesSvg),
  "zones-png": () => downloadPng("zone.png", state.zonesSvg),
  "volumetrics-json": () => download("volumetrics.json", "application/json", JSON.stringify(state.volumetrics, null, 2)),
  "volumetrics-csv": () =>
    download("volumetrics_checks.csv", "text/csv", csvOf([["check", "value", "min", "max", "pass", "margin"], ...((state.volumetrics.spec || {}).checks || []).map((c) => [c.name, c.value, c.min ?? "", c.max ?? "", c.pass, c.margin])])),
  "compaction-json": () => download("compaction.json", "application/json", JSON.stringify(state.compaction, null, 2)),
  "compaction-svg": () => download("compaction.svg", "image/svg+xml", state.compactionSvg),
  "compaction-png": () => downloadPng("compaction.png", state.compactionSvg),
};

function convertUnitWeights(from, to) {
  if (from === to) return;
  for (const node of cards()) {
    for (const cls of [".sp-luw", ".sp-ruw"]) {
      const i = $(cls, node);
      const v = Number(i.value);
      if (i.value.trim() !== "" && Number.isFinite(v)) {
        i.value = String(Number((to === "us" ? v / LB_FT3_IN_KG_M3 : v * LB_FT3_IN_KG_M3).toFixed(3)));
      }
    }
  }
}

function init() {
  let shownUnits = units();
  $("#units").addEventListener("change", () => {
    convertUnitWeights(shownUnits, units());
    shownUnits = units();
    for (const u of $$(".uw-unit")) u.textContent = units() === "us" ? "lb/ft³" : "kg/m³";
    if (state.blend) renderBlend(state.blend);
  });
  for (const b of $$("#tabs button")) b.addEventListener("click", () => showView(b.dataset.view));
  $("#add-stockpile").addEventListener("click", () => addCard());
  for (const r of $$('input[name="method"]')) r.addEventListener("change", refreshCardModes);
  $("#design").addEventListener("click", runBlend);
  // Once blended, the chart follows the design's inputs live.
  let again = null;
  for (const id of ["#cuw", "#filler", "#pcs", "#correction"]) {
    $(id).addEventListener("input", () => {
      clearTimeout(again);
      if (state.blend && method() === "bailey") again = setTimeout(runBlend, 400);
    });
  }
  $("#save-design").addEventListener("click", async () => {
    try {
      download(method() === "bailey" ? "bailey_design.toml" : "blend.toml", "application/toml", await designToml());
    } catch (e) {
      blendError(e);
    }
  });
  $("#open-design").addEventListener("change", async (ev) => {
    const f = ev.target.files[0];
    if (f) await openDesign(await f.text(), f.name);
  });
  $("#load-example").addEventListener("click", async () => {
    const r = await fetch("/examples/bailey_block1_luw.toml");
    await openDesign(await r.text(), "bailey_block1_luw.toml");
  });
  $("#volumetrics-run").addEventListener("click", runVolumetrics);
  $("#volumetrics-example").addEventListener("click", async () => {
    fillSpecimen(await (await fetch("/examples/specimen_example.toml")).text());
  });
  $("#open-specimen").addEventListener("change", async (ev) => {
    const f = ev.target.files[0];
    if (f) fillSpecimen(await f.text());
  });
  $("#save-specimen").addEventListener("click", () => download("specimen.toml", "application/toml", specimenToml()));
  $("#log-file").addEventListener("change", async (ev) => {
    const f = ev.target.files[0];
    if (!f) return;
    state.log = await f.text();
    state.logName = f.name;
    $("#log-name").textContent = f.name;
  });
  $("#log-example").addEventListener("click", async () => {
    state.log = await (await fetch("/examples/sgc_log_example.csv")).text();
    state.logName = "sgc_log_example.csv";
    $("#log-name").textContent = state.logName;
    const set = (n, v) => ($(`#compaction-form [name="${n}"]`).value = v);
    set("gmm", "2.500");
    set("final_gmb", "2.428");
    set("mass", "4700");
  });
  $("#compaction-run").addEventListener("click", runCompaction);
  for (const b of $$("[data-download]")) b.addEventListener("click", () => downloads[b.dataset.download]());
  addCard();
  refreshCardModes();
  document.body.dataset.ready = "true";
}

init();
