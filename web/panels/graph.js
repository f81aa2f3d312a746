// The state graph: zoom (wheel, buttons) and pan (drag); every state named on hover; the states that
// matter now (current, clicked target, transition flown, loop juggled) labelled where no label
// overlaps another; the loop and the transition named in the legend. Drawn in screen pixels (the
// layout's x, y in [0, 1] times the view), so text and nodes keep their size when zoomed.
// The graph is the notation juggled: the sync state graph (states left|right, edges throw pairs) while a
// sync pattern is juggled; the "sync" box shows the other one, and a click on its states starts over in it.
import { getJSON, juggle, esc, svgEl, setHTML } from "../api.js";
import { graphTitle } from "../sync.js";

const PAD = 28, CHAR_W = 7.3, LABEL_H = 15, MIN_K = 0.6, MAX_K = 12;

export function createGraph(svg, studio) {
  let graph = null, nodes = {}, edges = [], view = { k: 1, x: 0, y: 0 }, size = { w: 400, h: 300 };
  let last = null, balls = null, hovered = null, layers = null, highlightKey = "", loading = false;
  let shownSync = null, pinnedSync = null, juggledSync = null;  // pinned: the box's choice, until the notation juggled changes
  const syncBox = document.getElementById("graph-sync");

  // ----- geometry -----
  const base = (n) => [PAD + n.x * (size.w - 2 * PAD), PAD + n.y * (size.h - 2 * PAD)];
  const screen = (n) => { const [bx, by] = base(n); return [view.x + view.k * bx, view.y + view.k * by]; };
  const radius = () => Math.max(4.5, Math.min(11, 4.5 + 2.2 * Math.log2(view.k + 1)));

  function edgePath(e) {
    const [x1, y1] = screen(nodes[e.from]), [x2, y2] = screen(nodes[e.to]);
    if (e.from === e.to) {  // a self-loop (the ground state's b-throw): a small ring above the node
      const r = radius();
      return { d: `M${x1 - 4},${y1 - r} a 7 7 0 1 1 8 0`, mid: [x1, y1 - r - 13] };
    }
    // A slight bend tells the two directions of a pair of states apart.
    const mx = (x1 + x2) / 2 + (y2 - y1) * 0.12, my = (y1 + y2) / 2 - (x2 - x1) * 0.12;
    return { d: `M${x1},${y1} Q${mx},${my} ${x2},${y2}`, mid: [(x1 + 2 * mx + x2) / 4, (y1 + 2 * my + y2) / 4] };
  }

  // ----- building -----
  async function load(b, sync) {
    loading = true;
    try {
      graph = await getJSON("/api/live/graph?sync=" + sync);
    } finally {
      loading = false;
    }
    balls = b;
    shownSync = sync;
    syncBox.checked = sync;
    svg.dataset.sync = String(sync);
    nodes = {};
    for (const n of graph.nodes) nodes[n.state] = n;
    svg.replaceChildren();
    layers = { edges: svgEl("g", {}, svg), nodes: svgEl("g", {}, svg), labels: svgEl("g", {}, svg),
               hover: svgEl("g", {}, svg) };
    document.getElementById("graph-title").textContent = graphTitle(graph);
    edges = graph.edges.map((e) => {
      const el = svgEl("path", { class: "edge" }, layers.edges);
      svgEl("title", {}, el).textContent = `throw ${e.throw}: [${e.from}] → [${e.to}]`;
      return { ...e, el };
    });
    for (const n of graph.nodes) {
      n.el = svgEl("circle", { class: "node", "data-state": n.state }, layers.nodes);
      svgEl("title", {}, n.el).textContent = `[${n.state}]`;
      n.el.addEventListener("click", () => click(n.state));
      n.el.addEventListener("pointerenter", () => { hovered = n.state; drawHover(); });
      n.el.addEventListener("pointerleave", () => { if (hovered === n.state) { hovered = null; drawHover(); } });
    }
    highlightKey = "";
    fit();
  }

  async function click(state) {
    const problem = await juggle({ state });
    studio.juggle.showError(problem);
    studio.refresh();
  }

  function measure() {
    const r = svg.getBoundingClientRect();
    if (r.width > 10 && r.height > 10) size = { w: r.width, h: r.height };
  }

  function fit() { measure(); view = { k: 1, x: 0, y: 0 }; draw(); }

  function zoomAt(factor, cx, cy) {
    const k = Math.max(MIN_K, Math.min(MAX_K, view.k * factor));
    const f = k / view.k;
    view = { k, x: cx - (cx - view.x) * f, y: cy - (cy - view.y) * f };
    draw();
  }

  // ----- drawing -----
  function draw() {
    if (!graph) return;
    const r = radius();
    for (const n of graph.nodes) {
      const [x, y] = screen(n);
      n.el.setAttribute("cx", x.toFixed(1)); n.el.setAttribute("cy", y.toFixed(1)); n.el.setAttribute("r", r.toFixed(1));
    }
    for (const e of edges) { const p = edgePath(e); e.el.setAttribute("d", p.d); e.mid = p.mid; }
    svg.dataset.zoom = view.k.toFixed(3);
    drawLabels();
    drawHover();
  }

  function box(x, y, w, h) { return { x, y, w, h }; }
  const overlaps = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;

  // Labels of the states that matter now, placed greedily (most important first) at the first of
  // eight spots round the node that overlaps no placed label and no node; else left out (the hover
  // names every state, and the status line names the current one).
  function drawLabels() {
    layers.labels.replaceChildren();
    if (!last) return;
    const r = radius();
    const placed = [];
    const nodeBoxes = graph.nodes.map((n) => { const [x, y] = screen(n); return box(x - r, y - r, 2 * r, 2 * r); });
    const wanted = [];
    const add = (state, cls) => { if (state && nodes[state] && !wanted.some((w) => w.state === state)) wanted.push({ state, cls }); };
    add(last.state, "label-current");
    add(last.target_state, "label-target");
    for (const s of last.path || []) add(s, "label-path");
    for (const s of last.loop_states || []) add(s, "label-loop");
    for (const { state, cls } of wanted) {
      const [x, y] = screen(nodes[state]);
      if (x < -50 || y < -20 || x > size.w + 50 || y > size.h + 20) continue;
      const w = state.length * CHAR_W + 4, h = LABEL_H, g = r + 3;
      const spots = [[x + g, y - h / 2], [x - g - w, y - h / 2], [x - w / 2, y - g - h], [x - w / 2, y + g],
                     [x + g, y - g - h], [x + g, y + g], [x - g - w, y - g - h], [x - g - w, y + g]];
      const free = (b) => !placed.some((p) => overlaps(p, b)) && b.x >= 0 && b.y >= 0 && b.x + b.w <= size.w && b.y + b.h <= size.h;
      let spot = spots.map(([sx, sy]) => box(sx, sy, w, h)).find((b) => free(b) && !nodeBoxes.some((n) => overlaps(n, b)));
      spot = spot || spots.map(([sx, sy]) => box(sx, sy, w, h)).find(free);
      if (!spot) continue;
      placed.push(spot);
      const t = svgEl("text", { x: (spot.x + 2).toFixed(1), y: (spot.y + h - 3.5).toFixed(1), class: "label " + cls, "data-state": state }, layers.labels);
      t.textContent = state;
    }
    // the throw of each loop or transition edge, where it fits
    for (const e of edges) {
      const cls = e.el.getAttribute("class");
      if (cls === "edge" || !e.mid) continue;
      const w = String(e.throw).length * CHAR_W + 3;  // "4", or a throw pair "(4x,6)"
      const b = box(e.mid[0] - w / 2, e.mid[1] - 8, w, 15);
      if (placed.some((p) => overlaps(p, b))) continue;
      placed.push(b);
      const t = svgEl("text", { x: (b.x + 1.5).toFixed(1), y: (b.y + 11.5).toFixed(1), class: "throw-label" }, layers.labels);
      t.textContent = String(e.throw);
      t.style.fill = cls.includes("path") ? "#e65100" : "#0d47a1";
      t.style.fontWeight = "700";
    }
  }

  function drawHover() {
    layers?.hover.replaceChildren();
    for (const n of graph?.nodes || []) n.el.classList.toggle("hover", n.state === hovered);
    if (!hovered || !nodes[hovered]) return;
    const n = nodes[hovered];
    const [x, y] = screen(n);
    const lines = [`[${n.state}]`, `excitation ${n.excitation}${n.state === last?.state ? " · the juggler is here" : ""}`,
                   Boolean(graph.sync) === Boolean(last?.sync) ? "click: fly here, then a loop through it"
                     : `click: start over ${graph.sync ? "in sync" : "in vanilla"}, fly here, then a loop`];
    const w = Math.max(...lines.map((l) => l.length)) * 6.9 + 12, h = lines.length * 15 + 8;
    let bx = x + 12, by = y - h - 8;
    if (bx + w > size.w) bx = x - w - 12;
    if (by < 0) by = y + 12;
    svgEl("rect", { x: bx, y: by, width: w, height: h, rx: 4, class: "hover-box" }, layers.hover);
    lines.forEach((l, i) => {
      const t = svgEl("text", { x: bx + 6, y: by + 16 + i * 15, class: i ? "" : "hover-label", id: i ? "" : "graph-hover-label" }, layers.hover);
      t.textContent = l;
      if (i) t.style.fontSize = "11px";
    });
  }

  function highlight(s) {
    const loop = new Set(s.loop_states || []), path = new Set(s.path || []);
    for (const [state, n] of Object.entries(nodes)) {
      let cls = "node";
      if (loop.has(state)) cls += " loop";
      if (path.has(state)) cls += " path";
      if (state === s.target_state) cls += " target";
      if (state === s.state) cls += " current";
      if (state === hovered) cls += " hover";
      if (n.el.getAttribute("class") !== cls) n.el.setAttribute("class", cls);
    }
    const seq = s.path || [];
    const pathEdges = new Set(seq.slice(1).map((t, i) => seq[i] + ">" + t));
    const ls = s.loop_states || [];
    const loopEdges = new Set(ls.map((t, i) => t + ">" + ls[(i + 1) % ls.length]));
    for (const e of edges) {
      const k = e.from + ">" + e.to;
      const cls = pathEdges.has(k) ? "edge path" : loopEdges.has(k) ? "edge loop" : "edge";
      if (e.el.getAttribute("class") !== cls) {
        e.el.setAttribute("class", cls);
        if (cls !== "edge") layers.edges.append(e.el);  // drawn last: on top of the grey ones
      }
    }
    const key = [s.state, s.target_state, ...(s.path || []), "|", ...(s.loop_states || [])].join(",");
    if (key !== highlightKey) { highlightKey = key; drawLabels(); }
    const g = s.goal;
    const legend = document.getElementById("legend");
    const loopName = g ? (g.reached ? `juggling ${esc(g.name)}` : `then juggling ${esc(g.name)}`) : "";
    const flying = (s.path || []).length ? ` <span class="dot path"></span>transition: <b id="graph-transition">${esc(g?.transition?.text ?? "")}</b>` : "";
    setHTML(legend, `<span class="dot current"></span>now [${esc(s.state ?? "?")}]` +
      ` <span class="dot loop"></span>loop: <b id="graph-loop-name">${loopName}</b>${flying}` +
      (s.target_state ? ` <span class="dot target"></span>clicked [${esc(s.target_state)}]` : ""));
  }

  // ----- interaction -----
  svg.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = svg.getBoundingClientRect();
    zoomAt(Math.exp(-e.deltaY * 0.0015), e.clientX - r.left, e.clientY - r.top);
  }, { passive: false });
  let drag = null;
  svg.addEventListener("pointerdown", (e) => {
    if (e.target.classList?.contains("node")) return;  // a click on a state, not a pan
    drag = { x: e.clientX, y: e.clientY, vx: view.x, vy: view.y };
    svg.setPointerCapture(e.pointerId);
    svg.classList.add("panning");
  });
  svg.addEventListener("pointermove", (e) => {
    if (!drag) return;
    view.x = drag.vx + e.clientX - drag.x; view.y = drag.vy + e.clientY - drag.y;
    draw();
  });
  const endDrag = () => { drag = null; svg.classList.remove("panning"); };
  svg.addEventListener("pointerup", endDrag);
  svg.addEventListener("pointercancel", endDrag);
  const centre = () => [size.w / 2, size.h / 2];
  document.getElementById("zoom-in").addEventListener("click", () => zoomAt(1.5, ...centre()));
  document.getElementById("zoom-out").addEventListener("click", () => zoomAt(1 / 1.5, ...centre()));
  document.getElementById("zoom-fit").addEventListener("click", fit);
  syncBox.addEventListener("change", () => { pinnedSync = syncBox.checked; studio.refresh(); });
  new ResizeObserver(() => { const old = size; measure(); if (old.w !== size.w || old.h !== size.h) draw(); }).observe(svg);

  return {
    async update(s) {
      last = s;
      const sync = Boolean(s.sync);
      if (sync !== juggledSync) { juggledSync = sync; pinnedSync = null; }  // a new notation: the graph follows it
      const want = pinnedSync ?? sync;
      if (s.balls && (s.balls !== balls || want !== shownSync) && !loading) await load(s.balls, want);
      if (graph) highlight(s);
    },
    shown() { measure(); draw(); },
  };
}
