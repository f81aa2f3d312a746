// The ladder diagram of the live juggle: time runs right, the right hand's rail above, the left's
// below; each throw an arc from its beat and hand to the beat and hand it lands in (`lands`, `to`, as
// the studio says: odd throws and sync crossing evens "4x" cross, the others return to the same hand),
// coloured as its ball in the 3D view. In sync both hands throw on the same beat, every other beat.
// The physics' verdict is marked: a dot where the ball was caught, a cross (and a red arc) where it was
// dropped. Dashed: the committed throws not yet made (the juggler plans two beats ahead).
import { getJSON, svgEl } from "../api.js";

const BALL_COLOURS = ["#e63946", "#1d78dc", "#2ea043", "#f5a000", "#8e44ad", "#00a8a8", "#dc5aa0", "#785a28", "#5a5a5a"];
const PAST = 24, AHEAD = 10, LEFT = 34, RIGHT = 8;

export function createLadder(svg, studio) {
  let busy = false, last = null, asked = 0;

  function draw(L) {
    const r = svg.getBoundingClientRect();
    const W = Math.max(200, r.width), H = Math.max(90, r.height);
    svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
    svg.replaceChildren();
    const yR = H * 0.32, yL = H * 0.70, start = L.now - PAST, span = PAST + AHEAD;
    const X = (beat) => LEFT + (beat - start) * (W - LEFT - RIGHT) / span;
    const Y = (hand) => (hand === "right" ? yR : yL);
    for (let b = Math.ceil(start); b <= L.now + AHEAD; b++) {
      svgEl("line", { x1: X(b), y1: yR - 4, x2: X(b), y2: yL + 4, class: "tick" }, svg);
    }
    svgEl("line", { x1: LEFT, y1: yR, x2: W - RIGHT, y2: yR, class: "rail" }, svg);
    svgEl("line", { x1: LEFT, y1: yL, x2: W - RIGHT, y2: yL, class: "rail" }, svg);
    svgEl("text", { x: 2, y: yR + 4, class: "axis" }, svg).textContent = "right";
    svgEl("text", { x: 2, y: yL + 4, class: "axis" }, svg).textContent = "left";
    for (let s = 0; s <= PAST * L.beat_s; s += 1) {  // seconds back from now
      const x = X(L.now - s / L.beat_s);
      if (x > LEFT + 10) svgEl("text", { x: x - 8, y: (yR + yL) / 2 + 4, class: "axis" }, svg).textContent = s ? `-${s} s` : "";
    }
    const arc = (t, cls, colour) => {
      if (t.throw === 0) {  // an empty hand: no ball, no arc; the 0 is written on the rail
        svgEl("text", { x: X(t.beat) - 3, y: Y(t.hand) + (t.hand === "right" ? -5 : 13), class: "num" }, svg).textContent = "0";
        return { x1: X(t.beat), y1: Y(t.hand) };
      }
      const land = t.lands, h0 = t.hand, h1 = t.to;
      const x0 = X(t.beat), x1 = X(land), y0 = Y(h0), y1 = Y(h1);
      let d, mx, my;
      if (h0 === h1) {  // back to the same hand: a bump outwards, higher for higher throws
        const lift = Math.min(8 + 3 * (land - t.beat), H * 0.21);
        my = h0 === "right" ? y0 - lift : y0 + lift;
        mx = (x0 + x1) / 2;
        d = `M${x0},${y0} Q${mx},${2 * my - y0} ${x1},${y1}`;
      } else {  // to the other hand: a straight rung across
        mx = (x0 + x1) / 2; my = (y0 + y1) / 2;
        d = `M${x0},${y0} L${x1},${y1}`;
      }
      const p = svgEl("path", { d, class: "arc " + cls, stroke: colour, "data-beat": t.beat, "data-hand": h0,
                                "data-throw": t.throw, "data-lands": land, "data-to": h1 }, svg);
      svgEl("title", {}, p).textContent = `${t.throw} thrown at beat ${t.beat} by the ${h0} hand, due at beat ${land} in the ${h1}` +
        (t.end === "caught" ? ": caught" : t.end === "dropped" ? `: dropped (${t.reason})` : "");
      const tx = h0 === h1 ? mx : x0 + (x1 - x0) * 0.3, ty = (h0 === h1 ? my : y0 + (y1 - y0) * 0.3) + 4;
      svgEl("text", { x: tx - 3, y: ty, class: "num" }, svg).textContent = String(t.throw);
      return { x1, y1 };
    };
    for (const t of L.throws) {
      if (t.lands < start) continue;
      const colour = t.end === "dropped" ? "#d32f2f" : BALL_COLOURS[(t.ball ?? 0) % BALL_COLOURS.length];
      const end = arc(t, t.end === "dropped" ? "dropped" : "made", colour);
      if (t.end === "caught") svgEl("circle", { cx: end.x1, cy: end.y1, r: 3.6, class: "caught" }, svg);
      if (t.end === "dropped") {
        const x = X(t.at ?? t.lands), y = end.y1, s = 6;
        const g = svgEl("g", { class: "drop-mark" }, svg);
        svgEl("path", { d: `M${x - s},${y - s}L${x + s},${y + s}M${x - s},${y + s}L${x + s},${y - s}`, class: "drop" }, g);
        svgEl("title", {}, g).textContent = `drop: ${t.reason}`;
      }
    }
    for (const t of L.committed) arc({ ...t, end: null }, "committed", "#777");
    for (const m of L.marks) {
      if (m.beat < start) continue;
      if (m.kind === "restart") {
        svgEl("line", { x1: X(m.beat), y1: 4, x2: X(m.beat), y2: H - 12, class: "restart" }, svg);
        svgEl("text", { x: X(m.beat) + 2, y: 11, class: "axis" }, svg).textContent = "restart";
      } else if (m.kind === "catch") {
        svgEl("circle", { cx: X(m.beat), cy: Y(m.hand), r: 3, class: "caught" }, svg);
      } else if (m.kind === "drop") {
        const x = X(m.beat), y = Y(m.hand), s = 6;
        const g = svgEl("g", { class: "drop-mark" }, svg);
        svgEl("path", { d: `M${x - s},${y - s}L${x + s},${y + s}M${x - s},${y + s}L${x + s},${y - s}`, class: "drop" }, g);
        svgEl("title", {}, g).textContent = `drop: ${m.reason}`;
      }
    }
    svgEl("line", { x1: X(L.now), y1: 2, x2: X(L.now), y2: H - 12, class: "now" }, svg);
    document.getElementById("ladder-title").textContent = L.replay ? `Ladder of the replay (run ${L.replay}): its last 6 s` : "Ladder";
    document.getElementById("ladder-hint").hidden = Boolean(L.replay);
    svg.dataset.throws = String(L.throws.length);
    svg.dataset.caught = String(L.throws.filter((t) => t.end === "caught").length);
    svg.dataset.dropped = String(L.throws.filter((t) => t.end === "dropped").length + L.marks.filter((m) => m.kind === "drop").length);
  }

  return {
    async update(s) {
      // (during a replay the studio answers the recording's ladder); twice a beat is smooth enough
      if (busy || !s.simulating || Date.now() - asked < 450) return;
      asked = Date.now();
      busy = true;
      try {
        const L = await getJSON("/api/live/ladder");
        const key = JSON.stringify(L);
        if (key !== last) { last = key; draw(L); }  // paused: nothing to redraw
      } catch (e) { /* next poll */ } finally { busy = false; }
    },
  };
}
