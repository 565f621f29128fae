/* bndsl viewer: every panel follows one time cursor.  No libraries, no network:
   the trace records are in the page (or arrive as server-sent events in live mode). */
(function () {
  "use strict";

  const DATA = JSON.parse(document.getElementById("bn-data").textContent);
  const $ = (id) => document.getElementById(id);
  const SVG = "http://www.w3.org/2000/svg";
  const COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                   "#7f7f7f", "#bcbd22", "#17becf"];
  const UNIT_X = 11, UNIT_Y = 15;   // one layout unit is one em of the 11 px labels
  const NONE = [];                  // no behavior ran beside the selected one

  function svg(tag, attrs, parent) {
    const el = document.createElementNS(SVG, tag);
    for (const k in attrs) el.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(el);
    return el;
  }
  function fixed(v, digits) { return typeof v === "number" ? v.toFixed(digits) : String(v); }
  function colour(i) { return COLOURS[i % COLOURS.length]; }

  /* ---- the trace model: records in, columns out ------------------------------------ */

  function Trace(name, layout) {
    this.name = name;
    this.layout = layout;
    this.header = null;
    this.ticks = [];          // raw tick records
    this.sel = [];            // selected behavior index per tick (-1: none)
    this.beside = [];         // rule ebn: per tick the indices running beside the selected one
    this.act = [];            // activations, flattened tick-major
    this.peak = 1;
    this.trees = new Map();   // decision -> tree record
    this.names = [];
    this.index = new Map();
  }
  Trace.prototype.add = function (record) {
    const kind = record.record || "tick";
    if (kind === "header") { this.setHeader(record); return; }
    if (kind === "tree") { this.trees.set(record.decision, record); return; }
    if (!this.header) this.setHeader(synthesized(record));
    const names = this.names;
    this.ticks.push(record);
    const s = record.selected;
    this.sel.push(s === null || s === undefined ? -1 : this.index.get(s));
    this.beside.push(record.running && record.running.length > 1 ? record.running.slice(1).map((n) => this.index.get(n)) : NONE);
    for (let b = 0; b < names.length; b++) {
      const v = record.activation[names[b]] || 0;
      this.act.push(v);
      if (v > this.peak) this.peak = v;
    }
  };
  Trace.prototype.setHeader = function (header) {
    this.header = header;
    this.names = header.network.behaviors.map((b) => b.name);
    this.names.forEach((n, i) => this.index.set(n, i));
  };
  Trace.prototype.activation = function (i, b) { return this.act[i * this.names.length + b]; };

  function synthesized(record) {
    /* a trace without a header: the behaviors are the activation keys */
    return { record: "header", synthesized: true, network: {
      network: "(no header)", behaviors: Object.keys(record.activation).map((n) => ({ name: n, pre: [], add: [], del: [] })),
      sensors: [], goals: [], links: [] }, run: {}, scene: null };
  }

  /* ---- state ------------------------------------------------------------------------ */

  const view = { trace: null, cursor: 0, playing: false, focus: null, follow: true, dirty: true,
                 lastDecision: undefined, frameTimes: [] };
  const traces = (DATA.traces || []).map((t) => {
    const trace = new Trace(t.name, t.layout);
    for (const r of t.records) trace.add(r);
    return trace;
  });

  /* ---- link graph ------------------------------------------------------------------- */

  const graph = { nodes: new Map(), links: [] };

  function buildGraph(trace) {
    const host = $("graph-svg");
    host.innerHTML = "";
    graph.nodes = new Map();
    graph.links = [];
    const layout = trace.layout;
    if (!layout) return;
    const W = (layout.width + 4) * UNIT_X, H = (layout.height + 4) * UNIT_Y;
    const root = svg("svg", { viewBox: `${-2 * UNIT_X} ${-2 * UNIT_Y} ${W} ${H}`, role: "img" }, host);
    const defs = svg("defs", {}, root);
    for (const [id, c] of [["arrow-blue", "#1f4e79"], ["arrow-grey", "#888"], ["arrow-green", "#2e7d32"]]) {
      const m = svg("marker", { id, viewBox: "0 0 8 8", refX: 7, refY: 4, markerWidth: 6, markerHeight: 6, orient: "auto" }, defs);
      svg("path", { d: "M0,0 L8,4 L0,8 z", fill: c }, m);
    }
    for (const id of ["tee-red"]) {
      const m = svg("marker", { id, viewBox: "0 0 4 10", refX: 3, refY: 5, markerWidth: 4, markerHeight: 8, orient: "auto" }, defs);
      svg("path", { d: "M2,0 L2,10", stroke: "#c00000", "stroke-width": 2 }, m);
    }
    const byId = new Map(layout.nodes.map((n) => [n.id, n]));
    const linkLayer = svg("g", {}, root);
    const nodeLayer = svg("g", {}, root);
    const net = trace.header.network;
    const marker = { predecessor: "arrow-blue", successor: "arrow-blue", sensor: "arrow-grey", goal: "arrow-green",
                     conflictor: "tee-red", protected_goal: "tee-red" };
    for (const link of net.links || []) {
      const kind = link.type;
      const from = (kind === "sensor" ? "s:" : kind === "goal" || kind === "protected_goal" ? "g:" : "b:") + link.from;
      const a = byId.get(from), b = byId.get("b:" + link.to);
      if (!a || !b) continue;
      let d;
      const ax = a.x * UNIT_X, ay = a.y * UNIT_Y, bx = b.x * UNIT_X, by = b.y * UNIT_Y;
      if (kind === "sensor") d = `M${ax},${ay + 9} L${bx},${by - 9}`;
      else if (kind === "goal" || kind === "protected_goal") d = `M${ax},${ay - 9} L${bx},${by + 9}`;
      else {
        const bend = kind === "conflictor" ? -0.25 : 0.35;
        const mx = (ax + bx) / 2 - (by - ay) * bend, my = (ay + by) / 2 + (bx - ax) * bend;
        d = `M${ax},${ay} Q${mx},${my} ${bx},${by}`;
      }
      const path = svg("path", { d, class: `link ${kind}`, "marker-end": `url(#${marker[kind]})` }, linkLayer);
      const title = svg("title", {}, path);
      title.textContent = `${kind}: ${link.from} → ${link.to} (via ${link.via})`;
      graph.links.push({ el: path, link, source: trace.index.get(link.from), target: trace.index.get(link.to) });
    }
    for (const n of layout.nodes) {
      const g = svg("g", { class: `node ${n.kind}`, transform: `translate(${n.x * UNIT_X},${n.y * UNIT_Y})`,
                           "data-name": n.name, "data-kind": n.kind }, nodeLayer);
      const w = n.w * UNIT_X, h = 18;
      const rect = svg("rect", { x: -w / 2, y: -h / 2, width: w, height: h, rx: n.kind === "sensor" ? 9 : n.kind === "goal" ? 2 : 4 }, g);
      const text = svg("text", { "text-anchor": "middle", "dominant-baseline": "central" }, g);
      text.textContent = n.name;
      if (n.kind === "behavior") {
        g.addEventListener("click", () => { view.focus = n.name; render(); });
      }
      graph.nodes.set(n.id, { g, rect, node: n });
    }
    $("graph-legend").innerHTML = isEbn(trace) ? ebnLegend() : [
      ["predecessor", "predecessor (solid): needs what the target adds"],
      ["successor", "successor (dashed): adds what the target needs"],
      ["conflictor", "conflictor (red): target deletes its precondition"],
      ["sensor", "sensor → behavior (precondition)"],
      ["goal", "goal → behavior (adds the goal)"],
      ["protected_goal", "protected goal (red dotted): undoes it"],
    ].map(([k, label]) => `<span><svg><line class="link active ${k}" x1="0" y1="5" x2="28" y2="5"/></svg>${label}</span>`).join("")
      + `<span>colour: activation · <b style="color:#d62728">red ring</b>: selected · yellow: true sensor · links drawn bold carry activation this tick</span>`;
  }

  function isEbn(trace) {
    const params = trace.header && trace.header.network.params;
    return !!params && params.rule === "ebn";
  }

  function ebnLegend() {
    /* rule ebn's link kinds (bndsl.linkgraph.EBN_LINK_MEANINGS; resources have no node here) */
    const meanings = DATA.ebn_links || {};
    return Object.keys(meanings).filter((k) => k !== "resource")
      .map((k) => `<span><svg><line class="link active ${k}" x1="0" y1="5" x2="28" y2="5"/></svg>${meanings[k]}</span>`).join("")
      + `<span>colour: activation · <b style="color:#d62728">red ring</b>: selected · <b style="color:#e67e00">orange ring</b>: ` +
        `runs beside it · yellow: truth above 0 · links drawn bold carry activation this tick</span>`;
  }

  function ebnLinkActive(kind, link, truths, exec) {
    /* Dorer's links (spec/semantics.md section 14) read from the trace: a sensor is true when
       its truth is above 0 (the trace's `true`), so a partly true precondition counts as true.
       A literal `not p` is true when p is not. */
    const negated = link.via.startsWith("not "), name = negated ? link.via.slice(4) : link.via;
    const holds = truths.has(name) !== negated;
    if (kind === "sensor") return holds || exec.has(link.to);      // an executable behavior has every truth > 0
    if (kind === "successor") return !holds;                        // γ · (1 − λ): the holder's literal is not yet true
    if (kind === "conflictor") return holds;                        // −δ · λ: the literal the target undoes is true
    return kind === "goal" || kind === "protected_goal";            // ι · r: the trace holds no relevance, drawn as carrying
  }

  function activationFill(v, peak) {
    const t = Math.max(0, Math.min(1, v / peak));
    const r = Math.round(240 - t * 200), g = Math.round(246 - t * 150), b = Math.round(255 - t * 80);
    return `rgb(${r},${g},${b})`;
  }

  function renderGraph(trace, i) {
    const rec = trace.ticks[i];
    if (!rec) return;
    const exec = new Set(rec.executable);
    const truths = rec.true ? new Set(rec.true) : null;
    const ebn = isEbn(trace), running = new Set(rec.running || []);
    for (const [id, item] of graph.nodes) {
      const n = item.node;
      if (n.kind === "behavior") {
        const b = trace.index.get(n.name);
        const v = b === undefined ? 0 : trace.activation(i, b);
        item.rect.setAttribute("fill", activationFill(v, trace.peak));
        item.g.classList.toggle("selected", rec.selected === n.name);
        item.g.classList.toggle("running", running.has(n.name) && rec.selected !== n.name);
        item.g.classList.toggle("executable", exec.has(n.name));
        item.rect.setAttribute("height", 18);
      } else if (n.kind === "sensor" && truths) {
        item.g.classList.toggle("true", truths.has(n.name));
      }
    }
    // with --terms the links between behaviors are drawn by what they carried (Δ3, all rounds)
    let carried = null, most = 0;
    if (rec.terms && !ebn) {
      carried = new Map();
      for (const [target, t] of Object.entries(rec.terms.behaviors))
        for (const d of t.delta3) {
          carried.set(`${d.type}|${d.from}|${target}`, Math.abs(d.all_rounds));
          most = Math.max(most, Math.abs(d.all_rounds));
        }
    }
    for (const l of graph.links) {
      const kind = l.link.type;
      let active = false, strength = 0;
      const between = kind === "predecessor" || kind === "successor" || kind === "conflictor";
      if (carried && between) {
        const amount = carried.get(`${kind}|${l.link.from}|${l.link.to}`) || 0;
        active = amount > 0;
        strength = most > 0 ? amount / most : 0;
      } else if (truths && ebn) {
        active = ebnLinkActive(kind, l.link, truths, exec);
        if (active && l.source !== undefined && (kind === "successor" || kind === "conflictor"))
          strength = Math.abs(trace.activation(i, l.source)) / trace.peak;
        else if (active) strength = 0.4;
      } else if (truths) {
        const via = truths.has(l.link.via);
        if (kind === "sensor") active = via;
        else if (kind === "goal" || kind === "protected_goal") active = !rec.goals || (rec.goals[l.link.from] || 0) > 0;
        else if (kind === "predecessor") active = !via;
        else if (kind === "successor") active = !via && exec.has(l.link.from);
        else if (kind === "conflictor") active = via;
        if (active && l.source !== undefined && (kind === "predecessor" || kind === "successor" || kind === "conflictor"))
          strength = trace.activation(i, l.source) / trace.peak;
        else if (active) strength = 0.4;
      }
      l.el.classList.toggle("active", active);
      l.el.setAttribute("stroke-width", active ? (1 + 4 * strength).toFixed(2) : "1");
    }
  }

  /* ---- time charts: drawn once to an offscreen canvas, the cursor on top ------------- */

  const charts = { act: null, seq: null, width: 0, drawn: {} };

  function sizeCanvas(canvas) {
    const w = Math.max(200, Math.floor(canvas.getBoundingClientRect().width || 600));
    const h = Number(canvas.getAttribute("height"));
    if (canvas.width !== w) canvas.width = w;
    return [w, h];
  }

  function buildCharts(trace) {
    const n = trace.ticks.length, B = trace.names.length;
    const [w, h] = sizeCanvas($("activations"));
    const [w2, h2] = sizeCanvas($("sequence"));
    const left = 34;
    charts.left = left;
    charts.width = w;
    const act = document.createElement("canvas");
    act.width = w; act.height = h;
    const c = act.getContext("2d");
    c.fillStyle = "#fff"; c.fillRect(0, 0, w, h);
    c.strokeStyle = "#ddd"; c.strokeRect(left, 2, w - left - 2, h - 16);
    c.fillStyle = "#666"; c.font = "10px sans-serif";
    c.fillText(fixed(trace.peak, 0), 2, 10); c.fillText("0", 2, h - 14);
    c.fillText("tick 1", left, h - 3); c.fillText(String(n ? trace.ticks[n - 1].tick : 0), w - 40, h - 3);
    const plotW = w - left - 2, plotH = h - 18;
    const columns = Math.max(1, Math.min(plotW, n));
    for (let b = 0; b < B; b++) {
      c.strokeStyle = colour(b); c.lineWidth = 1; c.beginPath();
      for (let col = 0; col < columns; col++) {
        const i0 = Math.floor(col * n / columns), i1 = Math.max(i0 + 1, Math.floor((col + 1) * n / columns));
        let lo = Infinity, hi = -Infinity;
        for (let i = i0; i < i1; i++) { const v = trace.act[i * B + b]; if (v < lo) lo = v; if (v > hi) hi = v; }
        const x = left + (columns === 1 ? 0 : col * plotW / (columns - 1));
        const yLo = 2 + plotH - lo / trace.peak * plotH, yHi = 2 + plotH - hi / trace.peak * plotH;
        if (col === 0) c.moveTo(x, yLo); else c.lineTo(x, yLo);
        if (yHi !== yLo) c.lineTo(x, yHi);
      }
      c.stroke();
    }
    charts.act = act;
    $("activation-legend").innerHTML = trace.names.map((name, b) =>
      `<span><svg><line x1="0" y1="5" x2="28" y2="5" stroke="${colour(b)}" stroke-width="2"/></svg>${name}</span>`).join("");

    const seq = document.createElement("canvas");
    seq.width = w2; seq.height = h2;
    const s = seq.getContext("2d");
    s.fillStyle = "#fff"; s.fillRect(0, 0, w2, h2);
    const rowH = (h2 - 14) / Math.max(1, B);
    s.font = "9px sans-serif";
    for (let b = 0; b < B; b++) {
      s.fillStyle = "#f3f4f6"; if (b % 2) s.fillRect(left, 2 + b * rowH, w2 - left - 2, rowH);
      s.fillStyle = "#555"; s.fillText(String(b + 1), 4, 2 + (b + 0.7) * rowH);
    }
    const seqW = w2 - left - 2;
    for (let i = 0; i < n; i++) {
      const b = trace.sel[i];
      if (b < 0) continue;
      const x = left + (n === 1 ? 0 : i * seqW / (n - 1));
      s.fillStyle = colour(b);
      s.fillRect(x, 2 + b * rowH + 1, Math.max(1, seqW / n), rowH - 2);
      if (!trace.beside[i].length) continue;
      s.globalAlpha = 0.45;     // the behaviors ebn ran beside it, paler
      for (const other of trace.beside[i]) {
        s.fillStyle = colour(other);
        s.fillRect(x, 2 + other * rowH + 1, Math.max(1, seqW / n), rowH - 2);
      }
      s.globalAlpha = 1;
    }
    s.fillStyle = "#666"; s.fillText("rows: behaviors in declaration order (1 = " + (trace.names[0] || "") + ")", left, h2 - 2);
    charts.seq = seq;
    charts.plotW = plotW; charts.seqW = seqW;
  }

  function renderCharts(trace, i) {
    /* the charts are drawn once (buildCharts); the cursor is an element on top, moved
       without repainting them */
    const n = trace.ticks.length;
    for (const [id, img, plot] of [["activations", charts.act, charts.plotW], ["sequence", charts.seq, charts.seqW]]) {
      const canvas = $(id);
      if (!img) continue;
      if (charts.drawn[id] !== img) { canvas.getContext("2d").drawImage(img, 0, 0); charts.drawn[id] = img; }
      const x = charts.left + (n <= 1 ? 0 : i * plot / (n - 1));
      const cursor = $(id + "-cursor");
      cursor.style.height = `${canvas.height - 12}px`;
      cursor.style.transform = `translateX(${x.toFixed(1)}px)`;
    }
  }

  /* ---- the world -------------------------------------------------------------------- */

  const world = { kind: null, arena: null, xs: null, ys: null };

  function buildWorld(trace) {
    const scene = trace.header.scene;
    const body = $("world-body");
    world.kind = scene ? (scene.grid ? "grid" : scene.kind) : null;
    $("world-title").textContent = "world" + (scene ? `: ${scene.env_id || scene.kind}${scene.layout ? " (" + scene.layout + ")" : ""}` +
      (scene.mission ? ` · “${scene.mission}”` : "") : "");
    $("world-legend").innerHTML = "";
    if (world.kind === "khepera") {
      body.innerHTML = `<canvas id="world-canvas" width="520" height="520"></canvas>
        <dl class="readout" id="pose-readout"></dl>`;
      const size = scene.size, px = 520;
      const k = px / (size + 20);
      world.map = (x, y) => [(x + 10) * k, px - (y + 10) * k];
      world.k = k;
      const arena = document.createElement("canvas");
      arena.width = px; arena.height = px;
      const c = arena.getContext("2d");
      c.fillStyle = "#fff"; c.fillRect(0, 0, px, px);
      const [ax0, ay0] = world.map(scene.area[0], scene.area[3]);
      c.fillStyle = "rgba(255,215,0,0.35)";
      c.fillRect(ax0, ay0, (scene.area[2] - scene.area[0]) * k, (scene.area[3] - scene.area[1]) * k);
      c.fillStyle = "#777";
      for (const o of scene.obstacles) {
        if (o.shape === "box") { const [x, y] = world.map(o.x0, o.y1); c.fillRect(x, y, (o.x1 - o.x0) * k, (o.y1 - o.y0) * k); }
        else { const [x, y] = world.map(o.x, o.y); c.beginPath(); c.arc(x, y, o.r * k, 0, 2 * Math.PI); c.fill(); }
      }
      c.strokeStyle = "#000"; c.lineWidth = 2;
      const [w0, h0] = world.map(0, size); c.strokeRect(w0, h0, size * k, size * k);
      const [lx, ly] = world.map(scene.light[0], scene.light[1]);
      if (scene.near_light) {
        c.setLineDash([2, 4]); c.strokeStyle = "orange"; c.lineWidth = 1.2;
        c.beginPath(); c.arc(lx, ly, scene.near_light * k, 0, 2 * Math.PI); c.stroke(); c.setLineDash([]);
      }
      c.fillStyle = "orange"; c.strokeStyle = "#000"; c.lineWidth = 1;
      star(c, lx, ly, 9);
      world.arena = arena;
      world.cache = null;
      world.xs = null;
      $("world-legend").innerHTML = `<span>■ <span style="color:#777">obstacle</span></span>
        <span><span style="color:#d4b000">■</span> recharge area</span><span><span style="color:orange">★</span> light</span>
        ${scene.near_light ? `<span><span style="color:orange">┈◯</span> light_dist &lt; ${scene.near_light} mm (near_recharge_area)</span>` : ""}
        <span><span style="color:#1f77b4">—</span> trajectory so far</span><span><span style="color:#d62728">—</span> IR rays (length: reading)</span>`;
    } else if (world.kind === "grid") {
      buildGrid(scene);
    } else if (world.kind === "symbolic") {
      body.innerHTML = `<div id="props"></div><p class="muted">state propositions: counts at the tick (yellow: true)</p>`;
    } else {
      body.innerHTML = `<div id="props"></div><pre id="world-state" class="muted"></pre>`;
    }
  }

  /* ---- a grid world (spec/worlds.md: a scene's ``grid``, e.g. MiniGrid) ------------- */

  const HEADINGS = ["east (+x)", "south (+y)", "west (−x)", "north (−y)"];

  function buildGrid(scene) {
    const g = scene.grid;
    const cell = Math.max(8, Math.floor(Math.min(520 / g.width, 420 / g.height)));
    $("world-body").innerHTML = `<canvas id="grid-canvas" width="${g.width * cell}" height="${g.height * cell}"
      data-cell="${cell}"></canvas><dl class="readout" id="grid-readout"></dl><div id="props"></div>`;
    const img = document.createElement("canvas");
    img.width = g.width * cell; img.height = g.height * cell;
    const c = img.getContext("2d");
    c.fillStyle = "#fafafa"; c.fillRect(0, 0, img.width, img.height);
    c.strokeStyle = "#e2e2e2"; c.lineWidth = 1;
    for (let x = 0; x <= g.width; x++) { c.beginPath(); c.moveTo(x * cell + 0.5, 0); c.lineTo(x * cell + 0.5, img.height); c.stroke(); }
    for (let y = 0; y <= g.height; y++) { c.beginPath(); c.moveTo(0, y * cell + 0.5); c.lineTo(img.width, y * cell + 0.5); c.stroke(); }
    for (const it of g.cells) {
      c.fillStyle = it.type === "wall" ? "#6b6b6b" : it.type === "lava" ? "#ff8c00" : it.color || "#999";
      c.globalAlpha = it.type === "floor" ? 0.35 : 1;
      c.fillRect(it.x * cell, it.y * cell, cell, cell);
      c.globalAlpha = 1;
      if (it.type === "goal") { c.fillStyle = "#fff"; c.font = `${Math.floor(cell / 2)}px sans-serif`;
        c.textAlign = "center"; c.textBaseline = "middle"; c.fillText("G", (it.x + 0.5) * cell, (it.y + 0.5) * cell); }
    }
    world.grid = { cell, image: img, scene: g };
    $("world-legend").innerHTML = `<span>■ <span style="color:#6b6b6b">wall</span></span>
      <span><span style="color:green">■</span> goal</span><span>▮ door (filled: locked, outline: closed, open: a thin frame)</span>
      <span>⚷ key</span><span>● ball</span><span>⊠ box</span><span><span style="color:#d62728">▶</span> agent, facing</span>
      <span><span style="color:#d62728">┈</span> its cells so far (one point per tick)</span>`;
  }

  function drawGridObject(c, o, cell) {
    const x = o.x * cell, y = o.y * cell, m = cell / 2;
    c.fillStyle = o.color || "#999"; c.strokeStyle = o.color || "#999"; c.lineWidth = Math.max(2, cell / 12);
    if (o.type === "door") {
      if (o.state === "locked") { c.fillRect(x + 1, y + 1, cell - 2, cell - 2); c.strokeStyle = "#000"; c.lineWidth = 1;
        c.strokeRect(x + cell * 0.7, y + m - 2, cell * 0.15, 4); }
      else if (o.state === "closed") { c.strokeRect(x + 2, y + 2, cell - 4, cell - 4);
        c.beginPath(); c.moveTo(x + cell * 0.75, y + m); c.lineTo(x + cell * 0.9, y + m); c.stroke(); }
      else { c.strokeRect(x + 1, y + 1, cell - 2, cell * 0.15); }
    } else if (o.type === "key") {
      c.beginPath(); c.arc(x + m, y + cell * 0.32, cell * 0.16, 0, 2 * Math.PI); c.stroke();
      c.fillRect(x + m - cell * 0.05, y + cell * 0.45, cell * 0.1, cell * 0.4);
      c.fillRect(x + m, y + cell * 0.7, cell * 0.18, cell * 0.08);
    } else if (o.type === "ball") {
      c.beginPath(); c.arc(x + m, y + m, cell * 0.32, 0, 2 * Math.PI); c.fill();
    } else if (o.type === "box") {
      c.strokeRect(x + cell * 0.15, y + cell * 0.15, cell * 0.7, cell * 0.7);
      c.beginPath(); c.moveTo(x + cell * 0.15, y + m); c.lineTo(x + cell * 0.85, y + m); c.stroke();
    } else {
      c.globalAlpha = 0.6; c.fillRect(x + 3, y + 3, cell - 6, cell - 6); c.globalAlpha = 1;
    }
  }

  function renderGrid(trace, i, rec) {
    const { cell, image, scene } = world.grid;
    const canvas = $("grid-canvas"), c = canvas.getContext("2d");
    c.drawImage(image, 0, 0);
    const state = rec.world || {};
    for (const o of state.objects || scene.objects || []) drawGridObject(c, o, cell);
    // the agent's cells tick by tick (a skill may walk many cells in one tick)
    c.strokeStyle = "#d62728"; c.lineWidth = 1.5; c.setLineDash([3, 3]); c.beginPath();
    const start = scene.agent;
    if (start) c.moveTo((start[0] + 0.5) * cell, (start[1] + 0.5) * cell);
    for (let j = 0; j <= i; j++) {
      const a = trace.ticks[j].world && trace.ticks[j].world.agent;
      if (a) c.lineTo((a[0] + 0.5) * cell, (a[1] + 0.5) * cell);
    }
    c.stroke(); c.setLineDash([]);
    const a = state.agent || start;
    if (a) {
      const cx = (a[0] + 0.5) * cell, cy = (a[1] + 0.5) * cell, r = cell * 0.38;
      const angle = [0, Math.PI / 2, Math.PI, -Math.PI / 2][a[2]] || 0;
      c.save(); c.translate(cx, cy); c.rotate(angle);
      c.fillStyle = "#d62728"; c.strokeStyle = "#000"; c.lineWidth = 1;
      c.beginPath(); c.moveTo(r, 0); c.lineTo(-r * 0.8, -r * 0.75); c.lineTo(-r * 0.8, r * 0.75); c.closePath();
      c.fill(); c.stroke(); c.restore();
    }
    const rows = [["agent", "grid-agent", a ? `x ${a[0]}, y ${a[1]}, facing ${HEADINGS[a[2]] || a[2]}` : "(unknown)"],
                  ["carrying", "grid-carrying", state.carrying === undefined ? "–" : state.carrying || "nothing"]];
    for (const key of ["env_steps", "reward", "return"])
      if (state[key] !== undefined) rows.push([key.replace("_", " "), "grid-" + key, fixed(state[key], key === "env_steps" ? 0 : 4)]);
    $("grid-readout").innerHTML = rows.map(([k, id, v]) => `<dt>${k}</dt><dd id="${id}">${v}</dd>`).join("");
    $("props").innerHTML = (rec.true || []).map((n) => `<span class="true">${n}</span>`).join("") || "<span>(no sensor true)</span>";
  }

  const STRIDE = 1000;

  function trajectoryUpTo(block) {
    /* the arena with the trajectory of ticks 0 .. block * STRIDE, built from the previous block */
    if (!world.cache) world.cache = [world.arena];
    for (let k = world.cache.length; k <= block; k++) {
      const img = document.createElement("canvas");
      img.width = world.arena.width; img.height = world.arena.height;
      const c = img.getContext("2d");
      c.drawImage(world.cache[k - 1], 0, 0);
      trajectory(c, (k - 1) * STRIDE, k * STRIDE);
      world.cache.push(img);
    }
    return world.cache[block];
  }

  const NEAR = 1.5, GAP = 64;

  function trajectoryPoints() {
    /* screen points of every tick, and for each the next tick at least NEAR px away
       (at most GAP ticks on): a path through those looks the same at a third of the
       segments (the robot moves under a pixel a tick), which is what a frame costs */
    const n = world.xs.length;
    world.px = new Float64Array(n); world.py = new Float64Array(n); world.next = new Int32Array(n);
    for (let j = 0; j < n; j++) { const [x, y] = world.map(world.xs[j], world.ys[j]); world.px[j] = x; world.py[j] = y; }
    for (let j = 0; j < n; j++) {
      let m = j + 1;
      while (m < n && m < j + GAP && Math.hypot(world.px[m] - world.px[j], world.py[m] - world.py[j]) < NEAR) m++;
      world.next[j] = m;
    }
  }

  function trajectory(c, a, b) {
    /* the path of ticks a .. b */
    c.strokeStyle = "#1f77b4"; c.lineWidth = 1; c.beginPath();
    c.moveTo(world.px[a], world.py[a]);
    for (let j = world.next[a]; j < b; j = world.next[j]) c.lineTo(world.px[j], world.py[j]);
    if (b > a) c.lineTo(world.px[b], world.py[b]);
    c.stroke();
  }

  function star(c, x, y, r) {
    c.beginPath();
    for (let k = 0; k < 10; k++) {
      const a = -Math.PI / 2 + k * Math.PI / 5, rr = k % 2 ? r * 0.45 : r;
      c.lineTo(x + rr * Math.cos(a), y + rr * Math.sin(a));
    }
    c.closePath(); c.fill(); c.stroke();
  }

  function renderWorld(trace, i) {
    const rec = trace.ticks[i];
    if (!rec) return;
    if (world.kind === "khepera" && (!world.xs || world.xs.length !== trace.ticks.length)) {
      world.xs = trace.ticks.map((r) => r.world ? r.world.x : NaN);    // (live runs grow)
      world.ys = trace.ticks.map((r) => r.world ? r.world.y : NaN);
      trajectoryPoints();
      if (!DATA.live) trajectoryUpTo(Math.floor((world.xs.length - 1) / STRIDE));   // once, at load
    }
    const scene = trace.header.scene;
    if (world.kind === "khepera" && rec.world) {
      const canvas = $("world-canvas"), c = canvas.getContext("2d");
      // the trajectory up to the last multiple of STRIDE ticks comes from a cached
      // picture, so a frame draws at most STRIDE segments whatever the cursor
      const base = Math.floor(i / STRIDE);
      c.drawImage(trajectoryUpTo(base), 0, 0);
      trajectory(c, base * STRIDE, i);
      const st = rec.world, [x, y] = world.map(st.x, st.y), k = world.k;
      const cos = Math.cos(st.heading), sin = Math.sin(st.heading);
      c.strokeStyle = "#d62728"; c.lineWidth = 1.2;
      scene.ir_sensors.forEach((f, s) => {
        const mx = f[0], my = f[1], fx = f[2], fy = f[3];
        const px = st.x + cos * mx - sin * my, py = st.y + sin * mx + cos * my;
        const dx = cos * fx - sin * fy, dy = sin * fx + cos * fy;
        const reading = Math.max(0, Math.min(scene.ir_max, st.ir[s] || 0));
        const length = reading > 0 ? scene.ir_range * Math.sqrt(1 - reading / scene.ir_max) : scene.ir_range;
        const [x0, y0] = world.map(px, py), [x1, y1] = world.map(px + dx * length, py + dy * length);
        c.globalAlpha = 0.25 + 0.75 * Math.min(1, reading / 300);   // faint: nothing near
        c.beginPath(); c.moveTo(x0, y0); c.lineTo(x1, y1); c.stroke();
      });
      c.globalAlpha = 1;
      c.fillStyle = rec.selected ? colour(trace.index.get(rec.selected)) : "#999";
      c.strokeStyle = "#000";
      c.beginPath(); c.arc(x, y, scene.robot_radius * k, 0, 2 * Math.PI); c.fill(); c.stroke();
      c.beginPath(); c.moveTo(x, y); c.lineTo(x + cos * scene.robot_radius * k * 1.6, y - sin * scene.robot_radius * k * 1.6);
      c.lineWidth = 2.5; c.stroke();
      $("pose-readout").innerHTML =
        `<dt>x (mm)</dt><dd id="insp-x">${fixed(st.x, 3)}</dd><dt>y (mm)</dt><dd id="insp-y">${fixed(st.y, 3)}</dd>` +
        `<dt>heading (°)</dt><dd id="insp-heading">${fixed(st.heading * 180 / Math.PI, 2)}</dd>` +
        `<dt>battery</dt><dd id="insp-battery">${fixed(st.battery, 3)}</dd>` +
        `<dt>light distance</dt><dd>${fixed(st.light_dist, 1)} mm${st.in_area ? " · in the recharge area" : ""}</dd>` +
        `<dt>IR</dt><dd>${st.ir.map((v) => fixed(v, 0)).join(" ")}</dd>`;
    } else if (world.kind === "grid") {
      renderGrid(trace, i, rec);
    } else if (world.kind === "symbolic" && rec.world) {
      const counts = rec.world.counts || {};
      $("props").innerHTML = Object.keys(counts).map((name) =>
        `<span class="${counts[name] > 0 ? "true" : ""}" data-name="${name}">${name}${counts[name] > 1 ? " ×" + counts[name] : ""}</span>`).join("");
    } else {
      const props = $("props");
      if (props) props.innerHTML = (rec.true || []).map((n) => `<span class="true">${n}</span>`).join("") ||
        (rec.true ? "<span>(no sensor true)</span>" : "<span class=muted>this trace has no world state</span>");
      const ws = $("world-state");
      // a world's own state(): its ``text`` (an ASCII rendering) as it is, anything else as JSON
      if (ws) ws.textContent = !rec.world ? "" : typeof rec.world.text === "string" ? rec.world.text : JSON.stringify(rec.world, null, 1);
    }
  }

  /* ---- inspector -------------------------------------------------------------------- */

  function renderInspector(trace, i) {
    const rec = trace.ticks[i];
    const host = $("inspector-body");
    if (!rec) { host.innerHTML = "<p class=muted>no tick yet</p>"; return; }
    const focus = view.focus && trace.index.has(view.focus) ? view.focus : (rec.selected || rec.winner || trace.names[0]);
    const outputs = Object.entries(rec.outputs || {}).map(([k, v]) => `${k}=${typeof v === "number" ? fixed(v, 3) : v}`).join(" ");
    let html = `<dl class="readout">
      <dt>tick</dt><dd id="insp-tick">${rec.tick}</dd>
      <dt>selected</dt><dd id="insp-selected">${rec.selected === null ? "(none)" : rec.selected}</dd>` +
      (rec.running ? `<dt>running</dt><dd id="insp-running">${rec.running.join(" + ") || "(none)"}</dd>` : "") +
      (rec.winner !== undefined ? `<dt>network's winner</dt><dd id="insp-winner">${rec.winner === null ? "(none)" : rec.winner}</dd>` : "") +
      `<dt>θ</dt><dd id="insp-theta">${fixed(rec.theta, 4)}</dd>` +
      (rec.thresholds ? `<dt>resource thresholds</dt><dd id="insp-thresholds">${Object.entries(rec.thresholds)
        .map(([r, v]) => `${r} ${fixed(v, 4)}`).join(", ")}</dd>` : "") + `
      <dt>rounds</dt><dd id="insp-rounds">${rec.rounds}</dd>
      <dt>executable</dt><dd>${rec.executable.join(", ") || "(none)"}</dd>
      <dt>outputs</dt><dd>${outputs || "(none)"}</dd>
      <dt>activation of ${focus}</dt><dd id="insp-activation">${fixed(rec.activation[focus], 4)}</dd></dl>`;
    const terms = rec.terms && rec.terms.behaviors[focus];
    if (terms) {
      const rows = [];
      for (const [s, v] of Object.entries(terms.delta1)) rows.push(["Δ1 state", s, v, v]);
      for (const [g, v] of Object.entries(terms.delta2)) rows.push(["Δ2 goal", g, v, v]);
      for (const d of terms.delta3) rows.push([`Δ3 ${d.type}`, d.from, d.first_round, d.all_rounds]);
      html += `<table class="terms" id="insp-terms"><tr><th>term</th><th>source</th><th>round 1</th><th>all ${rec.rounds} rounds</th></tr>` +
        rows.map((r) => `<tr><td>${r[0]}</td><td>${r[1]}</td><td class="num">${fixed(r[2], 4)}</td><td class="num">${fixed(r[3], 4)}</td></tr>`).join("") +
        `</table><p class="muted">Δ1, Δ2 are added in every round; ${focus}: ${fixed(terms.start, 3)} before the tick, ` +
        `after each round ${terms.after_rounds.map((v) => fixed(v, 2)).join(" → ")}; θ per round ` +
        `${rec.terms.theta_rounds.map((v) => fixed(v, 2)).join(" → ")}. Click a behavior in the graph to inspect it.</p>`;
    } else {
      html += `<p class="muted">Per-source Δ1/Δ2/Δ3 need a trace written with <code>bnc run --trace F --terms</code>.</p>`;
    }
    host.innerHTML = html;
  }

  /* ---- search tree ------------------------------------------------------------------ */

  function renderTree(trace, i) {
    const rec = trace.ticks[i];
    const decision = rec ? rec.decision : undefined;
    if (decision === view.lastDecision) return;
    view.lastDecision = decision;
    const host = $("tree-body");
    const tree = decision === undefined || decision === null ? null : trace.trees.get(decision);
    if (!tree) {
      host.innerHTML = `<p class="muted">${trace.trees.size ? "no decision yet" : "no planning in this run"}</p>`;
      return;
    }
    // leaves get consecutive columns, parents sit over their children; a big tree shows
    // the chosen path with its siblings, each sibling's subtree folded into a count
    const size = (node) => 1 + (node.children || []).reduce((sum, c) => sum + size(c), 0);
    const fold = tree.nodes > 40;
    const placed = [];
    let column = 0, deepest = 0;
    (function place(node, depth) {
      deepest = Math.max(deepest, depth);
      const open = !fold || node.chosen || node.behavior === null;
      const kids = open ? (node.children || []).map((c) => place(c, depth + 1)) : [];
      const pruned = (open ? node.pruned || [] : []).map((p) => {
        const item = { node: { behavior: p.behavior, activation: p.activation, stop: "pruned" }, depth: depth + 1, x: column++, kids: [], pruned: true };
        placed.push(item); deepest = Math.max(deepest, depth + 1); return item;
      });
      const all = kids.concat(pruned);
      const x = all.length ? (all[0].x + all[all.length - 1].x) / 2 : column++;
      const hidden = open ? 0 : size(node) - 1;
      const item = { node, depth, x, kids: all, hidden };
      placed.push(item);
      return item;
    })(tree.root, 0);
    // rule ebn: a node is named by its step, the running set (the behavior alone elsewhere)
    const stepName = (n) => (n.running && n.running.length > 1 ? n.running.join(" + ") : n.behavior);
    const longest = placed.reduce((most, it) => Math.max(most, it.node.behavior === null ? 0 : stepName(it.node).length), 0);
    const dx = Math.max(86, 6 * longest + 14), dy = 46, W = Math.max(1, column) * dx + 20, H = (deepest + 1) * dy + 20;
    // shrunk to the panel's width, to half size at most (then it scrolls)
    const root = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: "100%", style: `max-width:${W}px;min-width:${W / 2}px` });
    const pos = (it) => [10 + it.x * dx + dx / 2, 14 + it.depth * dy];
    for (const it of placed) for (const k of it.kids) {
      const [x0, y0] = pos(it), [x1, y1] = pos(k);
      svg("path", { d: `M${x0},${y0 + 9} L${x1},${y1 - 9}`, class: "tedge" + (k.node.chosen ? " chosen" : "") }, root);
    }
    for (const it of placed) {
      const [x, y] = pos(it);
      const n = it.node;
      const concurrent = n.running && n.running.length > 1;
      const cls = "tnode" + (n.chosen ? " chosen" : "") + (n.stop === "transposition" ? " transposition" : "") +
        (it.pruned ? " pruned" : "") + (concurrent ? " concurrent" : "");
      const g = svg("g", { class: cls, transform: `translate(${x},${y})` }, root);
      svg("rect", { x: -dx / 2 + 3, y: -11, width: dx - 6, height: 24, rx: 3 }, g);
      svg("title", {}, g).textContent = `${n.behavior === null ? "root" : n.behavior}: activation ${fixed(n.activation, 4)}` +
        (concurrent ? `, runs ${n.running.join(" + ")}` : "") +
        (n.goals_achieved !== undefined ? `, ${n.goals_achieved} goals achieved` : "") + (n.stop ? `, leaf (${n.stop})` : "") +
        (n.score !== undefined ? `, score ${[].concat(n.score).map((v) => fixed(v, 3)).join(", ")}` : "");
      const t1 = svg("text", { "text-anchor": "middle", y: -1 }, g);
      t1.textContent = n.behavior === null ? "root (tick " + tree.tick + ")" : stepName(n);
      const t2 = svg("text", { "text-anchor": "middle", y: 10, fill: "#555" }, g);
      t2.textContent = n.behavior === null ? `${tree.nodes} nodes` :
        `a=${fixed(n.activation, 1)}${n.stop ? " · " + (n.stop === "transposition" ? "duplicate" : n.stop) : ""}` +
        (it.hidden ? ` · +${it.hidden}` : "");
    }
    host.innerHTML = `<p class="muted" id="tree-caption">decision ${tree.decision} at tick ${tree.tick}: ` +
      `${tree.nodes} nodes, breadth ${tree.breadth}, depth ${tree.depth}, plan ` +
      `${(tree.running ? tree.running.map((set) => set.join(" + ")) : tree.sequence).join(" → ") || "(empty)"}. ` +
      `Blue: chosen path · dashed: duplicate state (not expanded) · dotted grey: pruned (beyond breadth)` +
      (tree.running ? " · orange: a step running several behaviors" : "") +
      (fold ? " · +N: nodes folded below an alternative" : "") + ".</p>";
    host.appendChild(root);
  }

  /* ---- cursor, controls --------------------------------------------------------------- */

  function setCursor(i) {
    const trace = view.trace;
    if (!trace) return;
    const n = trace.ticks.length;
    view.cursor = Math.max(0, Math.floor(Math.min(n - 1, i)));
    view.follow = view.cursor === n - 1;
    render();
  }

  function render() {
    const trace = view.trace;
    if (!trace || !trace.ticks.length) return;
    const started = performance.now();
    const i = view.cursor;
    $("scrubber").value = String(i);
    const running = trace.ticks[i].running;
    $("tick-label").textContent = `tick ${trace.ticks[i].tick} / ${trace.ticks[trace.ticks.length - 1].tick}` +
      (running && running.length > 1 ? ` · running ${running.join(" + ")}` : "");
    const parts = [renderGraph, renderCharts, renderWorld, renderInspector, renderTree];
    const spent = parts.map((draw) => { const t0 = performance.now(); draw(trace, i); return performance.now() - t0; });
    view.partTimes = spent;
    view.frameTimes.push(performance.now() - started);
    if (view.frameTimes.length > 1000) view.frameTimes.shift();
  }

  function select(trace) {
    view.trace = trace;
    view.lastDecision = undefined;
    const h = trace.header;
    $("title").textContent = `bndsl viewer: ${h.network.network}`;
    const run = h.run || {};
    $("meta").textContent = [trace.name, h.command ? "bnc " + h.command : null, run.world ? "world " + run.world : null,
      run.plan ? "with planning" : null, run.seed !== undefined ? "seed " + run.seed : null,
      h.synthesized ? "no header (an older trace): behaviors only" : null,
      h.network_sha256 ? "network sha256 " + h.network_sha256.slice(0, 12) : null].filter(Boolean).join(" · ");
    $("behavior-names").innerHTML = trace.names.map((n) => `<option value="${n}">`).join("");
    buildGraph(trace);
    buildWorld(trace);
    rebuild();
  }

  function rebuild() {
    const trace = view.trace;
    $("scrubber").max = String(Math.max(0, trace.ticks.length - 1));
    buildCharts(trace);
    if (trace.ticks.length) setCursor(view.follow && DATA.live ? trace.ticks.length - 1 : view.cursor);
  }

  function nextChange() {
    const t = view.trace, s = t.sel[view.cursor];
    for (let i = view.cursor + 1; i < t.ticks.length; i++) if (t.sel[i] !== s) return setCursor(i);
  }

  function search() {
    const t = view.trace, q = $("search").value.trim();
    if (!q) return;
    const n = t.ticks.length;
    let wanted = t.index.has(q) ? [t.index.get(q)] : t.names.map((x, b) => x.includes(q) ? b : -1).filter((b) => b >= 0);
    if (!wanted.length) { $("search").setCustomValidity("no such behavior"); $("search").reportValidity(); return; }
    $("search").setCustomValidity("");
    const set = new Set(wanted);
    for (let k = 1; k <= n; k++) {
      const i = (view.cursor + k) % n;
      if (set.has(t.sel[i]) || t.beside[i].some((b) => set.has(b))) return setCursor(i);
    }
  }

  function togglePlay() {
    view.playing = !view.playing;
    $("play").textContent = view.playing ? "❚❚ pause" : "▶ play";
    if (view.playing) requestAnimationFrame(step);
  }
  function step() {
    if (!view.playing) return;
    const t = view.trace;
    if (view.cursor >= t.ticks.length - 1) { if (!DATA.live) togglePlay(); else requestAnimationFrame(step); return; }
    setCursor(view.cursor + Number($("speed").value));
    requestAnimationFrame(step);
  }

  $("play").addEventListener("click", togglePlay);
  $("back100").addEventListener("click", () => setCursor(view.cursor - 100));
  $("back1").addEventListener("click", () => setCursor(view.cursor - 1));
  $("fwd1").addEventListener("click", () => setCursor(view.cursor + 1));
  $("fwd100").addEventListener("click", () => setCursor(view.cursor + 100));
  $("next-change").addEventListener("click", nextChange);
  $("scrubber").addEventListener("input", (e) => setCursor(Number(e.target.value)));
  $("search-next").addEventListener("click", search);
  $("search").addEventListener("keydown", (e) => { if (e.key === "Enter") { e.preventDefault(); search(); } e.stopPropagation(); });
  $("trace-select").addEventListener("change", (e) => select(traces[Number(e.target.value)]));
  document.addEventListener("keydown", (e) => {
    if (e.target && (e.target.tagName === "INPUT" && e.target.type !== "range" || e.target.tagName === "SELECT")) return;
    const big = e.shiftKey ? 100 : 1;
    const actions = {
      ArrowRight: () => setCursor(view.cursor + big), ArrowLeft: () => setCursor(view.cursor - big),
      PageDown: () => setCursor(view.cursor + 100), PageUp: () => setCursor(view.cursor - 100),
      Home: () => setCursor(0), End: () => setCursor(Infinity), " ": togglePlay, n: nextChange,
      "/": () => $("search").focus(),
    };
    const act = actions[e.key];
    if (act) { e.preventDefault(); act(); }
  });
  window.addEventListener("resize", () => { if (view.trace) { buildCharts(view.trace); render(); } });

  /* ---- live mode: server-sent events feed the same model ------------------------------ */

  if (DATA.live) {
    const trace = new Trace("live run", DATA.live.layout);
    traces.push(trace);
    let pending = false, ended = false;
    const status = $("live-status");
    status.textContent = "live: connecting";
    const source = new EventSource(DATA.live.events);
    source.onmessage = (e) => {
      const record = JSON.parse(e.data);
      trace.add(record);
      if (!view.trace && trace.header) select(trace);
      if (!pending) {
        pending = true;
        requestAnimationFrame(() => {
          pending = false;
          if (!view.trace) return;
          rebuild();
          status.textContent = `live: ${trace.ticks.length} ticks` + (ended ? " · run finished" : "");
        });
      }
    };
    source.addEventListener("end", () => { ended = true; status.textContent = `live: ${trace.ticks.length} ticks · run finished`; source.close(); });
    source.onerror = () => { if (!ended) status.textContent = `live: disconnected after ${trace.ticks.length} ticks`; };
    view.follow = true;
  }

  if (traces.length > 1) {
    const sel = $("trace-select");
    sel.hidden = false;
    sel.innerHTML = traces.map((t, k) => `<option value="${k}">${t.name}</option>`).join("");
  }
  if (traces.length && traces[0].header) select(traces[0]);

  /* for tests and benchmarks: the cursor, and the cost of scrubbing */
  window.bnView = {
    cursor: () => view.cursor,
    ticks: () => (view.trace ? view.trace.ticks.length : 0),
    setCursor,
    scrubTimes(count, jump) {
      /* ms per cursor move: ``count`` moves across the whole trace (as dragging the
         scrubber does), or by ``jump`` ticks modulo the length; per panel too */
      const t = view.trace, times = [], parts = [0, 0, 0, 0, 0];
      for (let k = 0; k < count; k++) {
        const started = performance.now();
        setCursor(jump ? (k * jump) % t.ticks.length : Math.floor(k * (t.ticks.length - 1) / Math.max(1, count - 1)));
        times.push(performance.now() - started);
        view.partTimes.forEach((v, p) => { parts[p] += v / count; });
      }
      return { times, parts: { graph: parts[0], charts: parts[1], world: parts[2], inspector: parts[3], tree: parts[4] } };
    },
    frameTimes(count, jump) {
      /* ms between painted frames while the cursor moves once per animation frame, as
         above: the whole frame (script, style, layout, paint), when the browser is not
         held to the display's rate (Chromium --disable-frame-rate-limit) */
      const t = view.trace, times = [];
      return new Promise((resolve) => {
        let k = 0, last = null;
        function frame(now) {
          if (last !== null) times.push(now - last);
          last = now;
          if (k === count) { resolve(times); return; }
          setCursor(jump ? (k * jump) % t.ticks.length : Math.floor(k * (t.ticks.length - 1) / Math.max(1, count - 1)));
          k++;
          requestAnimationFrame(frame);
        }
        requestAnimationFrame(frame);
      });
    },
  };
  document.body.dataset.ready = "1";
})();
