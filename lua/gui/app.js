// The nanostage GUI: renders the screens of gui-spec/screens (fetched from
// /api/spec at start) with one renderer per panel type. Screens, panels and
// forms are data; this file knows panel types, not screens or parameters.
"use strict";

const TOKEN = document.querySelector('meta[name="nanostage-token"]').content;
const PHASE_COLOURS = { rest: "#eeeeee", scan_accel: "#fde2c8", scan_work: "#d8ecd8", scan_decel: "#fde2c8",
  step: "#dcdcf5", settle: "#f5f0d0" };
const SERIES_COLOURS = ["#1f5fa8", "#c0392b", "#23753b", "#8e44ad"];

// --- the server ---------------------------------------------------------------
async function api(method, path, body) {
  const opt = { method, headers: { "X-Nanostage-Token": TOKEN } };
  if (body !== undefined) { opt.headers["Content-Type"] = "application/json"; opt.body = JSON.stringify(body); }
  const r = await fetch(path, opt);
  let data = null;
  try { data = await r.json(); } catch (e) { data = { error: "not JSON (" + r.status + ")" }; }
  return { status: r.status, data };
}
const withToken = (path) => path + (path.includes("?") ? "&" : "?") + "token=" + TOKEN;

// --- shared state between panels: set(key, v) calls every on(key, fn) ----------
const ctx = { values: {} };
const listeners = {};
function on(key, fn) { (listeners[key] = listeners[key] || []).push(fn); }
function set(key, v) { ctx[key] = v; (listeners[key] || []).forEach((fn) => fn(v)); }
const results = {};
async function result(id) {
  if (!results[id]) {
    const r = await api("GET", "/api/result?id=" + encodeURIComponent(id));
    if (r.status !== 200) return null;
    results[id] = r.data;
  }
  return results[id];
}

// --- small DOM helpers ------------------------------------------------------------
function h(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const k of kids.flat()) if (k !== null && k !== undefined) e.append(k instanceof Node ? k : String(k));
  return e;
}
function gridTable(header, rows, cellClass) {
  return h("table", { class: "grid" }, h("tr", {}, header.map((c) => h("th", {}, c))),
    rows.map((r) => h("tr", {}, r.map((c, j) => h("td", { class: cellClass ? cellClass(c, j) : null }, c)))));
}
const fmt = (x, d) => (x === undefined || x === null ? "-" : Number(x).toFixed(d));

// --- plots: uPlot with the phases shaded ---------------------------------------------
function phasePlugin(phases) {
  return { hooks: { drawClear: (u) => {
    const c = u.ctx;
    c.save();
    for (const [name, t0, t1] of phases) {
      const x0 = u.valToPos(t0, "x", true), x1 = u.valToPos(t1, "x", true);
      c.fillStyle = PHASE_COLOURS[name] || "#f4f4f4";
      c.fillRect(x0, u.bbox.top, x1 - x0, u.bbox.height);
    }
    c.restore();
  } } };
}
// the y axis as wide as its longest tick label (the unit label beside it, not over it)
function tickWidth(u, values) {
  const n = values ? Math.max(...values.map((v) => String(v).length)) : 6;
  return 18 + 7 * n;
}
function plot(el, title, data, labels, unit, phases) {
  const series = [{ label: "t [s]" }].concat(labels.map((l, i) => ({ label: l, stroke: SERIES_COLOURS[i % 4], width: 1, spanGaps: true })));
  const opts = { title, width: 520, height: 220, series, scales: { x: { time: false } },
    axes: [{ label: "t [s]" }, { label: unit, size: tickWidth, values: (u, vals) => vals.map((v) => +v.toPrecision(4)) }], plugins: phases ? [phasePlugin(phases)] : [],
    cursor: { drag: { x: true, y: false } } };
  return new uPlot(opts, data, el);
}
function floorNote(name, note) {
  return h("div", { class: "plot floor-note" }, h("div", { class: "floor-title" }, name), h("p", { class: "muted" }, note));
}
function phaseLegend() {
  return h("div", { class: "legend-phases" }, Object.entries(PHASE_COLOURS).map(([n, c]) => h("span", { style: "background:" + c }, n)));
}

// --- panel types ---------------------------------------------------------------------
const panels = {};

panels.tree = async (p, el) => {
  const r = await api("GET", "/api/library");
  const lib = r.data;
  ctx.library = lib;
  const list = h("div", { class: "tree" });
  for (const kind of p.kinds) {
    const entries = lib.kinds[kind] || [];
    list.append(h("details", { open: kind === "stage" }, h("summary", {}, kind + " (" + entries.length + ")"),
      entries.map((e) => h("a", { "data-kind": kind, "data-name": e.name, onclick: (ev) => {
        list.querySelectorAll("a.sel").forEach((a) => a.classList.remove("sel"));
        ev.currentTarget.classList.add("sel");
        set(p.selects, { kind, name: e.name });
      } }, e.name, e.user ? h("span", { class: "user" }, "user") : null))));
  }
  el.append(list, h("p", { class: "muted" }, "user library: " + lib.userdir));
};

panels.entry = (p, el) => {
  el.append(h("p", { class: "muted" }, "Pick an entry on the left."));
  on(p.binds, async (sel) => {
    const r = await api("GET", "/api/entry?kind=" + encodeURIComponent(sel.kind) + "&name=" + encodeURIComponent(sel.name));
    el.replaceChildren(h("h2", {}, p.title + ": " + sel.kind + " " + sel.name));
    if (r.status !== 200) { el.append(h("p", { class: "msg bad" }, r.data.error)); return; }
    const e = r.data;
    const parts = {
      base_chain: () => h("p", { class: "chain" }, h("b", {}, "base chain: "), e.base_chain.map((n) => h("span", {}, n))),
      problems: () => e.ok ? h("p", { class: "ok" }, "check: ok") :
        h("div", {}, h("p", { class: "bad" }, "check: " + e.problems.length + " problem(s)"), h("pre", {}, e.problems.join("\n"))),
      sources: () => e.sources ? h("div", {}, h("b", {}, "sources"), typeof e.sources === "string" ? h("p", {}, e.sources) :
        h("ul", {}, Object.entries(e.sources).map(([k, v]) => h("li", {}, h("b", {}, k + ": "), String(v))))) : null,
      yaml: () => h("div", {}, h("b", {}, e.file), h("pre", { class: "yaml" }, e.yaml)),
    };
    for (const s of p.shows) { const x = parts[s] && parts[s](); if (x) el.append(x); }
  });
};

panels["stage-picker"] = async (p, el) => {
  const lib = ctx.library || (await api("GET", "/api/library")).data;
  const sel = h("select", { id: "start-from" },
    h("optgroup", { label: "library stages" }, (lib.kinds.stage || []).map((s) => h("option", { value: "stage:" + s.name }, s.name))),
    h("optgroup", { label: "topology templates" }, p.templates.map((t) => h("option", { value: "template:" + t }, t))));
  const load = async () => {
    const [what, name] = sel.value.split(":");
    if (what === "stage") {
      const r = await api("GET", "/api/stage?name=" + encodeURIComponent(name));
      set(p.binds, { base: name, template: r.data.template, values: r.data.values, chain: r.data.base_chain });
    } else {
      set(p.binds, { template: name, values: {} });
    }
  };
  el.append(h("div", { class: "row" }, sel, h("button", { class: "act", id: "load-stage", onclick: load }, "Load")));
};

// the form of a template's schema (gui-spec/forms/<template>.json)
panels.form = (p, el) => {
  el.append(h("p", { class: "muted" }, "Load a stage or a template above."));
  let timer = null;
  const inputs = {};
  const check = async () => {
    const st = ctx.stage;
    const r = await api("POST", "/api/check", { name: ctx.saveName || "unsaved", base: st.base, template: st.template, changes: ctx.changes });
    for (const f of el.querySelectorAll(".field")) { f.classList.remove("has-error"); f.querySelector(".field-error").textContent = ""; }
    const general = [];
    for (const pr of r.data.problems || []) {
      const f = pr.path && el.querySelector('.field[data-path="' + CSS.escape(pr.path) + '"]');
      if (f) { f.classList.add("has-error"); f.querySelector(".field-error").textContent = pr.message; } else general.push(pr.message);
    }
    const box = el.querySelector(".general-problems");
    box.textContent = general.join("\n");
    set("checked", r.data);
  };
  const field = (key, s, value) => {
    const path = s["x-path"];
    const ctl = s.enum ? h("select", {}, h("option", { value: "" }, "(default " + (s.default || "none") + ")"), s.enum.map((v) => h("option", { value: v }, v)))
      : h("input", { type: "text", placeholder: s.default !== undefined ? s.default : (s.examples ? "e.g. " + s.examples[0] : ""), readonly: s.readOnly });
    ctl.value = value !== undefined ? value : "";
    ctl.dataset.path = path;
    ctl.addEventListener("input", () => {
      ctx.changes[path] = ctl.value;
      ctl.classList.add("changed");
      clearTimeout(timer);
      timer = setTimeout(check, 300);
    });
    inputs[path] = ctl;
    const r = s["x-range"], u = s["x-unit"] ? " " + s["x-unit"] : "";
    const range = !r ? "" : (r.lo !== undefined && r.hi !== undefined ? ` (${r.lo} to ${r.hi}${u})` :
      r.lo !== undefined ? ` (${r.open ? ">" : "≥"} ${r.lo}${u})` : ` (${r.open ? "<" : "≤"} ${r.hi}${u})`);
    return h("div", { class: "field", "data-path": path }, h("label", { title: path }, key), ctl,
      h("span", { class: "unit" }, s["x-unit"] ? "[" + s["x-unit"] + "]" : (s["x-ref"] ? s["x-ref"] : "")),
      h("span", { class: "doc" }, (s.description || "") + range), h("span", { class: "field-error" }));
  };
  const group = (key, s, values, top) => {
    const kids = Object.entries(s.properties || {}).map(([k, c]) => c.type === "object" ? group(k, c, values, false) : field(k, c, values[c["x-path"]]));
    if (top) return h("details", { class: "group", open: true }, h("summary", {}, key + (s.description ? " — " + s.description : "")), kids);
    return h("fieldset", {}, h("legend", {}, key + (s.description ? " — " + s.description : "")), kids);
  };
  on("stage", (st) => {
    ctx.changes = {};
    const form = ctx.spec.forms[st.template];
    el.replaceChildren(h("h2", {}, p.title + ": " + (st.base ? "stage " + st.base + " (template " + st.template + ")" : "template " + st.template)));
    if (!form) { el.append(h("p", { class: "bad" }, "no form for template " + st.template)); return; }
    el.append(h("p", { class: "muted" }, form.description || ""), h("pre", { class: "general-problems bad" }));
    for (const [k, s] of Object.entries(form.properties)) el.append(s.type === "object" ? group(k, s, st.values, true) : field(k, s, st.values[k]));
  });
};

panels.save = (p, el) => {
  const name = h("input", { type: "text", id: "save-name", placeholder: "new stage name" });
  const msg = h("p", { class: "msg" });
  const save = async (overwrite) => {
    ctx.saveName = name.value;
    const st = ctx.stage;
    if (!st) { msg.textContent = "load a stage first"; return; }
    const r = await api("POST", "/api/save", { name: name.value, base: st.base, template: st.template, changes: ctx.changes, overwrite });
    if (r.status === 409 && r.data.exists && !overwrite) {
      if (window.confirm(r.data.error + "?")) return save(true);
      msg.textContent = "not saved"; return;
    }
    if (r.data.ok) {
      msg.className = "msg ok"; msg.textContent = "saved " + r.data.name + " in " + r.data.file;
      ctx.library = (await api("GET", "/api/library")).data;
      set("saved", r.data.name);
    } else {
      msg.className = "msg bad";
      msg.textContent = r.data.error || (r.data.problems || []).map((x) => x.message).join("\n");
    }
  };
  el.append(h("p", { class: "muted" }, "into the " + p.target + "; the bundled library/ is never written"),
    h("div", { class: "row" }, name, h("button", { class: "act", id: "save", onclick: () => save(false) }, "Save as new stage")), msg);
};

// start a job (simulate, modes, study), follow it by server-sent events, cancel it
panels.job = async (p, el) => {
  const lib = ctx.library || (await api("GET", "/api/library")).data;
  const names = p.targets === "study" ? ctx.spec.studies : (lib.kinds.stage || []).map((s) => s.name);
  const sel = h("select", { class: "job-target" }, names.map((n) => h("option", { value: n }, n)));
  const refill = (chosen) => {
    const cur = chosen || sel.value;
    const list = p.targets === "study" ? ctx.spec.studies : (ctx.library.kinds.stage || []).map((s) => s.name);
    sel.replaceChildren(...list.map((n) => h("option", { value: n }, n)));
    sel.value = cur;
  };
  if (p.targets === "stage") on("saved", (n) => refill(n));
  const quick = p.quick ? h("label", {}, h("input", { type: "checkbox", class: "job-quick", checked: true }), " quick") : null;
  const status = h("span", { class: "progress" });
  const cancel = h("button", { class: "sec job-cancel", disabled: true }, "Cancel");
  const run = h("button", { class: "act job-run" }, "Run");
  run.addEventListener("click", async () => {
    run.disabled = true;
    const t0 = performance.now();
    const r = await api("POST", "/api/jobs", { kind: p.kind, target: sel.value, quick: quick ? quick.querySelector("input").checked : false });
    if (r.status !== 200) { status.textContent = r.data.error; run.disabled = false; return; }
    const id = r.data.id;
    cancel.disabled = false;
    cancel.onclick = () => api("POST", "/api/cancel", { id });
    const es = new EventSource(withToken("/api/events?id=" + encodeURIComponent(id)));
    const show = (ev) => {
      const v = JSON.parse(ev.data);
      const secs = ((performance.now() - t0) / 1000).toFixed(1);
      status.textContent = `${id}: ${v.state}${v.progress ? " (" + v.progress + ")" : ""}, ${secs} s`;
      return v;
    };
    es.addEventListener("progress", show);
    es.addEventListener("end", async (ev) => {
      es.close();
      const v = show(ev);
      run.disabled = false; cancel.disabled = true;
      status.dataset.state = v.state;
      if (v.state === "done") set(p.binds, id);
      else { status.classList.add("bad"); status.textContent = id + ": " + v.state + (v.message ? ": " + v.message : ""); }
      set("jobs", id);
    });
  });
  el.append(h("div", { class: "row" }, sel, quick, run, cancel, status));
  if (ctx.saved && p.targets === "stage") refill(ctx.saved);
};

panels["phase-table"] = (p, el) => {
  on(p.of, async (id) => {
    const r = await result(id);
    el.replaceChildren(h("h2", {}, p.title + ": " + r.stage + " (" + id + ")"),
      h("div", { class: "phase-table" }, gridTable(r.header, r.rows)), h("p", { class: "muted" }, r.line));
  });
};

panels.series = (p, el) => {
  on(p.of, async (id) => {
    const r = await result(id);
    const box = h("div", { class: "plots" });
    el.replaceChildren(h("h2", {}, p.title), phaseLegend(), box);
    for (const name of p.signals) {
      const s = r.series.signals.find((x) => x.name === name);
      if (!s) continue;
      // the figures' rule: a signal whose range is below the floor is a note, not a curve of round-off
      if (s.note) { box.append(floorNote(name, s.note)); continue; }
      const d = h("div", { class: "plot" });
      box.append(d);
      plot(d, name + " [" + s.unit + "]", [s.t, s.v], [name], s.unit, r.series.phases);
    }
  });
};

panels.equilibrium = (p, el) => {
  on(p.of, async (id) => {
    const eq = (await result(id)).equilibrium;
    el.replaceChildren(h("h2", {}, p.title),
      h("p", { class: "muted" }, "residual " + Number(eq.residual).toExponential(2) + ", " + eq.iterations + " iterations"),
      gridTable(["pad", "gap [µm]", "force [N]", "stiffness [N/µm]"],
        eq.pads.map((x) => [x.name, fmt(x.gap * 1e6, 4), fmt(x.force, 3), fmt(x.stiffness * 1e-6, 3)])));
  });
};

panels.downloads = (p, el) => {
  on(p.of, (id) => {
    el.replaceChildren(h("h2", {}, p.title), h("div", { class: "row" }, p.files.map((f) =>
      h("a", { class: "sec", href: withToken("/api/file?id=" + id + "&name=" + f + "&download=1"), download: f }, f))));
  });
};

panels["run-select"] = (p, el) => {
  const box = h("div", { class: "row" });
  const go = h("button", { class: "act", id: "compare-go" }, "Compare");
  let chosen = []; // in the order clicked: the first is the reference
  const order = h("span", { class: "muted" });
  const refresh = async () => {
    const jobs = (await api("GET", "/api/jobs")).data.jobs.filter((j) => j.kind === p.kind && j.state === "done");
    box.replaceChildren(...jobs.map((j) => h("label", {}, h("input", { type: "checkbox", value: j.id, checked: chosen.includes(j.id),
      onchange: (ev) => {
        chosen = chosen.filter((x) => x !== j.id);
        if (ev.currentTarget.checked) chosen.push(j.id);
        order.textContent = chosen.length ? "order: " + chosen.join(", ") : "";
      } }), " " + j.target + " (" + j.id + ")")));
  };
  go.addEventListener("click", () => {
    const ids = chosen.slice();
    if (ids.length < p.min || ids.length > p.max) { alert("choose " + p.min + " to " + p.max + " runs"); return; }
    set(p.binds, ids);
  });
  on("jobs", refresh);
  el.append(box, h("div", { class: "row" }, go, order));
  refresh();
};

panels["compare-table"] = (p, el) => {
  on(p.of, async (ids) => {
    const r = await api("GET", "/api/compare?ids=" + ids.map(encodeURIComponent).join(","));
    el.replaceChildren(h("h2", {}, p.title));
    if (r.status !== 200) { el.append(h("p", { class: "bad" }, r.data.error)); return; }
    ctx.compared = r.data;
    const ref = r.data.runs[0];
    el.append(h("h3", {}, "reference: " + ref.stage + " (" + ref.id + ")"), gridTable(ref.header, ref.rows));
    for (const d of r.data.diff) {
      el.append(h("h3", {}, "difference: " + d.stage + " (" + d.id + ") − " + ref.stage),
        h("div", { class: "diff-table" }, gridTable(ref.header, d.rows, (c, j) => j > 0 && Number(c) > 0 ? "pos" : (j > 0 && Number(c) < 0 ? "neg" : null))));
    }
    set("compareData", r.data);
  });
};

panels.overlay = (p, el) => {
  on("compareData", (c) => {
    const box = h("div", { class: "plots" });
    el.replaceChildren(h("h2", {}, p.title), phaseLegend(), box);
    for (const name of p.signals) {
      const ss = c.runs.map((r) => r.series.signals.find((x) => x.name === name)).filter(Boolean);
      if (ss.length !== c.runs.length) continue;
      if (ss.every((s) => s.note)) { box.append(floorNote(name, ss.map((s, i) => c.runs[i].id + ": " + s.note).join("; "))); continue; }
      const data = uPlot.join(ss.map((s) => [s.t, s.v]));
      const d = h("div", { class: "plot" });
      box.append(d);
      plot(d, name + " [" + ss[0].unit + "]", data, c.runs.map((r) => r.stage + " (" + r.id + ")"), ss[0].unit, c.runs[0].series.phases);
    }
  });
};

// a library entry of one kind, fetched from the panel's source
panels.picker = async (p, el) => {
  const lib = ctx.library || (await api("GET", "/api/library")).data;
  const sel = h("select", { class: "pick" }, (lib.kinds[p.kind] || []).map((e) => h("option", { value: e.name }, e.name)));
  const msg = h("span", { class: "msg" });
  const go = async () => {
    const [method, url] = p.source.split(" ");
    const r = await api(method, url + "?name=" + encodeURIComponent(sel.value));
    if (r.status !== 200) { msg.className = "msg bad"; msg.textContent = r.data.error; return; }
    msg.textContent = "";
    set(p.binds, r.data);
  };
  el.append(h("div", { class: "row" }, sel, h("button", { class: "act pick-show", onclick: go }, "Show"), msg));
};

panels["bearing-curves"] = (p, el) => {
  on(p.of, (b) => {
    const um = b.gap.map((g) => g * 1e6);
    const box = h("div", { class: "plots" });
    const pk = b.peak;
    const facts = [["model", b.model], ["valid range", b.valid ? b.valid.map((g) => fmt(g * 1e6, 2)).join(" to ") + " µm" : "(2 to 20 µm shown)"],
      ["touch-down gap", fmt(b.h_min * 1e6, 2) + " µm"], ["squeeze damping", fmt(b.damping, 1) + " N.s/m"],
      ["stiffness peak", fmt(pk.stiffness * 1e-6, 3) + " N/µm at " + fmt(pk.gap * 1e6, 3) + " µm (" + fmt(pk.load, 2) + " N)"]];
    if (b.rated) facts.push(["rated point", fmt(b.rated.gap * 1e6, 3) + " µm, " + fmt(b.rated.load, 2) + " N, " + fmt(b.rated.stiffness * 1e-6, 3) + " N/µm"]);
    el.replaceChildren(h("h2", {}, p.title + ": " + b.name), gridTable(["", b.name], facts), box);
    const mk = (title, ys, labels, unit) => {
      const d = h("div", { class: "plot" });
      box.append(d);
      new uPlot({ title, width: 520, height: 240, scales: { x: { time: false } },
        series: [{ label: "gap [µm]" }].concat(labels.map((l, i) => ({ label: l, stroke: SERIES_COLOURS[i], width: 1.5 }))),
        axes: [{ label: "gap [µm]" }, { label: unit, size: 60 }] }, [um].concat(ys), d);
    };
    mk("air load", [b.load].concat(b.fit && b.fit.load ? [b.fit.load] : []), ["load [N]"].concat(b.fit && b.fit.load ? ["Richards fit [N]"] : []), "N");
    mk("stiffness −dF/dh", [b.stiffness.map((k) => k * 1e-6)], ["stiffness [N/µm]"], "N/µm");
  });
};

panels["bearing-fit"] = (p, el) => {
  el.hidden = true;
  on(p.of, (b) => {
    el.hidden = !b.points;
    if (!b.points) return;
    if (b.fit.error) { el.replaceChildren(h("h2", {}, p.title), h("p", { class: "bad" }, b.fit.error)); return; }
    const f = b.fit;
    el.replaceChildren(h("h2", {}, p.title + ": " + b.name),
      h("p", {}, `a ${fmt(f.a, 2)} N, b ${fmt(f.b, 3)}, c ${fmt(f.c, 3)}, d ${fmt(f.d, 3)}; residual ${fmt(f.rms, 3)} N RMS, ${fmt(f.max, 3)} N max`),
      gridTable(["gap [µm]", "measured [N]", "residual [N]"], b.points.gap.map((g, i) => [fmt(g * 1e6, 2), fmt(b.points.load[i], 3), fmt(f.residual[i], 3)])));
  });
};

panels["text-block"] = (p, el) => {
  on(p.of, async (id) => {
    const r = await result(id);
    el.replaceChildren(h("h2", {}, p.title + ": " + (r.stage || "")), h("pre", {}, r[p.field]));
  });
};

panels.frf = (p, el) => {
  on(p.of, async (id) => {
    const r = await result(id);
    const box = h("div", { class: "plots" });
    el.replaceChildren(h("h2", {}, p.title), box);
    for (const f of r.frf) {
      const d = h("div", { class: "plot" });
      box.append(d);
      const outs = f.outputs.slice(0, 4);
      // log10 |H| on a linear axis: the outputs span tens of decades
      const data = [f.f].concat(outs.map((o) => o.mag.map((m) => (m > 0 ? Math.log10(m) : null))));
      new uPlot({ title: "log10 |H| from " + f.actuator, width: 520, height: 240,
        scales: { x: { time: false, distr: 3 } },
        series: [{ label: "f [Hz]" }].concat(outs.map((o, i) => ({ label: o.name + " [" + o.unit + "]", stroke: SERIES_COLOURS[i], width: 1 }))),
        axes: [{ label: "f [Hz]" }, { label: "log10 |H|", size: 60 }] }, data, d);
    }
  });
};

panels.report = (p, el) => {
  const md = window.markdownit({ html: false, linkify: false });
  on(p.of, async (id) => {
    const r = await result(id);
    const div = h("div", { class: "report" });
    div.innerHTML = md.render(r[p.field] || "(no report)");
    for (const img of div.querySelectorAll("img")) {
      const name = img.getAttribute("src");
      if (/^[\w-]+\.(png|svg)$/.test(name)) img.src = withToken("/api/file?id=" + encodeURIComponent(id) + "&name=" + encodeURIComponent(name));
      else img.remove();
    }
    el.replaceChildren(h("h2", {}, p.title + ": " + r.study), div);
  });
};

// --- screens ------------------------------------------------------------------------------
const built = {};
function show(id) {
  for (const b of document.querySelectorAll("#nav button")) b.classList.toggle("active", b.dataset.screen === id);
  for (const [sid, node] of Object.entries(built)) node.hidden = sid !== id;
  location.hash = id;
}
async function build(screen) {
  const node = h("div", { class: "screen", id: "screen-" + screen.id });
  node.append(h("p", { class: "screen-doc" }, screen.doc || ""));
  const wrap = screen.id === "library" ? h("div", { class: "cols" }) : node;
  if (wrap !== node) node.append(wrap);
  for (const p of screen.panels) {
    const el = h("section", { class: "panel panel-" + p.type }, h("h2", {}, p.title));
    wrap.append(el);
    if (panels[p.type]) await panels[p.type](p, el);
    else el.append(h("p", { class: "bad" }, "unknown panel type " + p.type));
  }
  return node;
}
async function main() {
  const spec = (await api("GET", "/api/spec")).data;
  ctx.spec = spec;
  const nav = document.getElementById("nav"), main = document.getElementById("screen");
  for (const s of spec.screens) {
    nav.append(h("button", { "data-screen": s.id, onclick: () => show(s.id) }, s.title));
    built[s.id] = await build(s);
    main.append(built[s.id]);
  }
  document.getElementById("status").textContent = "127.0.0.1 · " + spec.screens.length + " screens";
  show(location.hash.slice(1) || spec.screens[0].id);
  document.body.dataset.ready = "1";
}
main();
