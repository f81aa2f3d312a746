// The siteswap box (with completions valid from the current state, in either notation: 423 or sync
// (6x,4)*, each with its balls, period, state and ground/excited, or the core's explanation of what is
// wrong), Juggle, play/pause, speed, preset, restart, and the line that says where the juggler is going
// and when it got there.
import { getJSON, postJSON, juggle, esc, setHTML } from "../api.js";
import { factsText } from "../sync.js";

const $ = (id) => document.getElementById(id);

export function createJuggle(studio) {
  const input = $("siteswap"), list = $("suggestions"), error = $("error"), goalLine = $("goal-line");
  let items = [], selected = -1, typedAt = 0, suggestSeq = 0, lastStatus = null, presetsLoaded = false, goalKey = null;

  function showError(text) { error.textContent = text ? "Not juggled: " + text : ""; }

  async function go(text) {
    text = text.trim();
    if (!text) return;
    closeList();
    const problem = await juggle({ pattern: text });
    showError(problem);
    if (!problem) input.value = text;
    studio.refresh();
  }

  function closeList() { list.hidden = true; input.setAttribute("aria-expanded", "false"); selected = -1; }

  function render(answer) {
    items = answer.suggestions || [];
    list.replaceChildren();
    if (answer.problem) {
      const li = document.createElement("li");
      li.className = "problem";
      li.textContent = answer.problem;
      list.append(li);
    }
    for (const [i, s] of items.entries()) {
      const li = document.createElement("li");
      li.setAttribute("role", "option");
      li.dataset.pattern = s.pattern;
      const via = s.restart ? esc(s.restart)
        : s.transition?.length ? `via ${esc(s.transition.join(" "))} from [${esc(answer.state)}]` : "no transition needed";
      li.innerHTML = `<span class="pat">${esc(s.pattern)}</span><span class="via">${factsText(s)}` +
        `${s.table_i ? " · Table I" : ""} · ${via}</span>`;
      li.addEventListener("mousedown", (e) => { e.preventDefault(); go(s.pattern); });
      list.append(li);
      if (i === selected) li.setAttribute("aria-selected", "true");
    }
    if (answer.more) {
      const li = document.createElement("li");
      li.className = "problem";
      li.style.color = "#666";
      li.textContent = `… and ${answer.more} more: type on`;
      list.append(li);
    }
    const open = list.children.length > 0 && document.activeElement === input;
    list.hidden = !open;
    input.setAttribute("aria-expanded", String(open));
  }

  async function suggest() {
    const seq = ++suggestSeq;
    try {
      const answer = await getJSON("/api/suggest?text=" + encodeURIComponent(input.value));
      if (seq === suggestSeq) render(answer);
    } catch (e) { /* the next keystroke asks again */ }
  }

  input.addEventListener("input", () => { typedAt = Date.now(); selected = -1; setTimeout(suggest, 120); });
  input.addEventListener("focus", () => { input.select(); suggest(); });
  input.addEventListener("blur", () => setTimeout(closeList, 100));
  input.addEventListener("keydown", (e) => {
    const options = [...list.querySelectorAll("li[role=option]")];
    if (e.key === "ArrowDown" || e.key === "ArrowUp") {
      if (!options.length) return;
      e.preventDefault();
      selected = (selected + (e.key === "ArrowDown" ? 1 : options.length - 1)) % options.length;
      options.forEach((li, i) => li.setAttribute("aria-selected", String(i === selected)));
      options[selected].scrollIntoView({ block: "nearest" });
    } else if (e.key === "Enter" && selected >= 0 && !list.hidden) {
      e.preventDefault();
      go(options[selected].dataset.pattern);
    } else if (e.key === "Escape") closeList();
  });
  $("juggle-form").addEventListener("submit", (e) => { e.preventDefault(); go(input.value); });

  const post = async (body) => {
    try { await postJSON("/api/live", body); showError(null); } catch (e) { showError(e.message); }
    studio.refresh();
  };
  $("play").addEventListener("click", () => post({ playing: !(lastStatus?.playing ?? true) }));
  $("restart").addEventListener("click", () => post({ restart: true }));
  const speed = $("speed");
  speed.addEventListener("input", () => { $("speed-out").textContent = speed.value + "x"; });
  speed.addEventListener("change", () => post({ speed: Number(speed.value) }));
  $("preset").addEventListener("change", (e) => post({ preset: e.target.value }));

  function loadPresets(names, current) {
    presetsLoaded = true;
    const sel = $("preset");
    for (const name of names) {
      const o = document.createElement("option");
      o.value = o.textContent = name;
      sel.append(o);
    }
    sel.value = current;
  }

  function goalText(s) {
    const g = s.goal;
    if (!g) return "";
    const t = g.transition;
    const done = t.thrown ?? 0;
    const throws = t.throws.map((a, i) =>
      `<span class="${i < done ? "done" : i === done && !g.reached ? "next" : ""}">${esc(a)}</span>`).join(" ");
    const to = g.kind === "state" ? `[${g.value}] (${g.loop})` : g.value;
    const parts = !t.throws.length && t.from === g.name ? [esc(g.name)] : [esc(t.from), throws, esc(to)].filter((x) => x);
    const line = `<span class="throws" id="transition-throws" title="from what was juggled, the transition's throws, into the loop">${parts.join(" → ")}</span>`;
    if (g.reached && !t.throws.length && t.from === g.name) return `<span class="reached" id="reached">Juggling ${esc(g.name)}</span>`;
    if (g.reached) {
      const after = g.reached_after_s != null ? ` ${g.reached_after_s.toFixed(1)} s after the request` : "";
      const where = g.kind === "state" ? `[${esc(g.value)}]` : esc(g.value);
      return `${line}<br><span class="reached" id="reached">Reached ${where}${after}: juggling ${esc(g.name)}</span>`;
    }
    const going = g.kind === "state" ? `flying to [${esc(g.value)}], then juggling ${esc(g.name)}` : `going to ${esc(g.value)}`;
    return `${line}<br><span id="going">${going} (${done} of ${t.throws.length} transition throws made)</span>`;
  }

  return {
    update(s) {
      lastStatus = s;
      $("play").textContent = s.playing ? "Pause" : "Play";
      if (document.activeElement !== speed && Math.abs(Number(speed.value) - s.speed) > 1e-9) {
        speed.value = s.speed;
        $("speed-out").textContent = s.speed + "x";
      }
      if (!presetsLoaded && s.presets) loadPresets(s.presets, s.preset);
      else if (s.preset && $("preset").value !== s.preset && document.activeElement !== $("preset")) $("preset").value = s.preset;
      // A pattern set elsewhere (another browser, REST) shows in the box, unless the person is typing.
      if (document.activeElement !== input && Date.now() - typedAt > 3000 && s.pattern && input.value !== s.pattern
          && s.goal?.kind === "pattern") input.value = s.pattern;
      const replay = s.replay ? `<span class="hint">The live juggler waits while run ${esc(s.replay.run_id)} is replayed.</span><br>` : "";
      const said = s.message && !/^reached /.test(s.message) ? `<br><span class="hint" id="message">${esc(s.message)}</span>` : "";
      setHTML(goalLine, replay + goalText(s) + said);
      const key = s.goal ? s.goal.kind + ":" + s.goal.value : null;
      if (goalKey !== null && key !== goalKey) showError(null);  // juggling something new: the old refusal is moot
      goalKey = key;
      if (s.error && !error.textContent) showError(s.error);
    },
    go,
    showError,
  };
}
