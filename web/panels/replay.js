// Replay: a finished run's recording played in the 3D view (the live juggler waits meanwhile), with
// play/pause, speed and a scrub bar under the view; a drop is one click away, its reason shown.
import { getJSON, postJSON, esc } from "../api.js";

export function createReplay(root, bar, studio) {
  root.innerHTML = `
    <div class="hint">Every finished run is recorded (arm joints and balls at 50 Hz). Open one here or from its result in Runs;
      the 3D view then shows the recording and the controls appear under it.</div>
    <div class="err" id="replay-error"></div>
    <div id="replay-info"></div>
    <table class="list" id="replay-list"><tbody></tbody></table>`;
  bar.innerHTML = `<button type="button" id="rp-play">Pause</button>
    <label>speed <select id="rp-speed"><option>0.1</option><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option><option>4</option></select></label>
    <input type="range" id="rp-scrub" min="0" max="1" step="0.02" value="0" aria-label="time in the recording">
    <span id="rp-time">0.00 s</span> <span id="rp-catches"></span>
    <span id="rp-drops"></span>
    <button type="button" id="rp-live">Back to live</button>
    <div id="rp-why" class="why"></div>`;
  bar.style.flexWrap = "wrap";
  const $ = (id) => bar.querySelector("#" + id) || root.querySelector("#" + id);
  let state = null, scrubbing = false, lastList = 0, sending = null;

  const control = async (body) => {
    try { await postJSON("/api/live/replay", body); $("replay-error").textContent = ""; } catch (e) { $("replay-error").textContent = e.message; studio.juggle.showError(e.message); }
    studio.refresh();
  };

  async function open(runId, drop) {
    const body = { run_id: runId, playing: true };
    if (drop !== null && drop !== undefined) body.drop = drop;
    await control(body);
    try {
      const info = await getJSON(`/api/runs/${encodeURIComponent(runId)}/replay`);
      $("replay-info").innerHTML = `<div class="result">Run <b>${esc(runId)}</b> (${esc(info.label)}): ${info.frames} frames at ${Math.round(1 / info.frame_s)} Hz,
        ${info.duration_s.toFixed(1)} s, ${info.catches} catches, ${info.drops.length} drop(s); recording ${(info.bytes / 1024).toFixed(0)} kB</div>`;
    } catch (e) { $("replay-error").textContent = e.message; }
  }

  $("rp-play").addEventListener("click", () => control({ playing: !(state?.playing) }));
  $("rp-speed").addEventListener("change", (e) => control({ speed: Number(e.target.value) }));
  $("rp-live").addEventListener("click", () => control({ stop: true }));
  const scrub = $("rp-scrub");
  scrub.addEventListener("input", () => {
    scrubbing = true;
    $("rp-time").textContent = Number(scrub.value).toFixed(2) + " s";
    clearTimeout(sending);
    sending = setTimeout(() => control({ t: Number(scrub.value) }), 60);
  });
  // On release the pending input request is dropped: sent after a status poll had reset the bar,
  // it would jump the replay back to where it was before the scrub.
  scrub.addEventListener("change", () => {
    clearTimeout(sending);
    sending = null;
    scrubbing = false;
    control({ t: Number(scrub.value) });
  });

  async function listRuns() {
    try {
      const answer = await getJSON("/api/runs?status=done&limit=20");
      root.querySelector("#replay-list tbody").replaceChildren(...answer.runs.map((r) => {
        const tr = document.createElement("tr");
        const label = r.config.kind === "walk" ? `walk, ${r.config.balls} balls, seed ${r.config.seed}` : `${r.config.kind} ${r.config.patterns.join(" ")}`;
        tr.innerHTML = `<td>${esc(label)} <span class="hint">${esc(r.id)}</span></td><td><button type="button" class="primary">Play</button></td>`;
        tr.querySelector("button").addEventListener("click", () => open(r.id, null));
        return tr;
      }));
    } catch (e) { $("replay-error").textContent = e.message; }
  }

  return {
    open,
    update(s) {
      state = s.replay;
      bar.hidden = !state;
      if (studio.isShown("replay") && Date.now() - lastList > 3000) { lastList = Date.now(); listRuns(); }
      if (!state) return;
      $("rp-play").textContent = state.playing ? "Pause" : state.t >= state.duration_s ? "Play again" : "Play";
      if (state.t >= state.duration_s && !state.playing) $("rp-play").onclick = () => control({ t: state.start_s || 0, playing: true });
      else $("rp-play").onclick = null;
      scrub.min = state.start_s || 0;
      scrub.max = state.duration_s;
      if (!scrubbing) { scrub.value = state.t; $("rp-time").textContent = `${state.t.toFixed(2)} / ${state.duration_s.toFixed(2)} s`; }
      $("rp-catches").textContent = `· ${state.catches_so_far} catches`;
      const sp = $("rp-speed");
      if (document.activeElement !== sp && Number(sp.value) !== state.speed) sp.value = String(state.speed);
      const drops = state.drops || [];
      const dropsEl = $("rp-drops");
      const key = state.run_id + ":" + drops.length;
      if (dropsEl.dataset.key !== key) {
        dropsEl.dataset.key = key;
        dropsEl.replaceChildren(...drops.map((d, i) => {
          const b = document.createElement("button");
          b.type = "button"; b.className = "primary jump-drop"; b.dataset.drop = i;
          b.textContent = `Jump to drop ${drops.length > 1 ? i + 1 : ""} (t = ${d.time.toFixed(2)} s)`;
          b.addEventListener("click", () => control({ drop: i }));
          return b;
        }));
      }
      const f = state.focus;
      $("rp-why").innerHTML = f ? `Drop at t = ${f.time.toFixed(2)} s (beat ${f.beat}): the ${f.throw} thrown at beat ${f.thrown_beat} to the ${esc(f.hand)} hand: ${esc(f.reason)}` : "";
    },
    shown() { listRuns(); },
  };
}
