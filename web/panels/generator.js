// The generator: the siteswaps the robot can juggle for a number of balls, a max height and a
// period, filtered (prime, ground, excited), vanilla or sync (both hands at once, periods in throw
// pairs); each one a click away from being juggled (and put in the siteswap box).
import { getJSON, juggle, esc } from "../api.js";
import { factsTitle } from "../sync.js";

export function createGenerator(root, studio) {
  root.innerHTML = `
    <form class="form" id="gen-form">
      <label for="gen-balls">Balls</label><input id="gen-balls" type="number" min="1" max="9" value="3">
      <label for="gen-height">Max height</label><input id="gen-height" type="number" min="2" max="9" value="7">
      <label for="gen-period">Period up to</label><input id="gen-period" type="number" min="1" max="8" value="3">
      <span></span><button type="submit" class="primary">List</button>
      <div class="checks">
        <label><input id="gen-prime" type="checkbox"> prime</label>
        <label><input id="gen-ground" type="checkbox"> ground state</label>
        <label><input id="gen-excited" type="checkbox"> excited state</label>
        <label title="synchronous siteswaps: both hands throw at once, (4,4), (6x,4)*"><input id="gen-sync" type="checkbox"> sync</label>
      </div>
    </form>
    <div class="hint" id="gen-hint"></div>
    <div class="count" id="gen-count"></div>
    <div class="err" id="gen-error"></div>
    <div class="patterns" id="gen-list"></div>`;
  const $ = (id) => root.querySelector("#" + id);
  let loadedOnce = false, balls = null;
  const HINTS = {
    vanilla: "Patterns the robot can throw (0 and 2-9, no 1). Click one to juggle it; blue border: in the paper's Table I.",
    sync: "Sync patterns the robot can throw (both hands at once, even throws up to 8, x crosses; period in throw pairs). Click one to juggle it.",
  };
  const hint = () => { $("gen-hint").textContent = HINTS[$("gen-sync").checked ? "sync" : "vanilla"]; };
  hint();

  async function list() {
    const sync = $("gen-sync").checked;
    const q = new URLSearchParams({
      balls: $("gen-balls").value, max_height: $("gen-height").value, max_period: $("gen-period").value,
      prime: $("gen-prime").checked, ground: $("gen-ground").checked, excited: $("gen-excited").checked, sync,
    });
    $("gen-error").textContent = "";
    try {
      const answer = await getJSON("/api/generator?" + q);
      $("gen-count").textContent = `${answer.count} pattern${answer.count === 1 ? "" : "s"}` +
        (answer.shown < answer.count ? ` (the first ${answer.shown} shown)` : "");
      $("gen-list").replaceChildren(...answer.patterns.map((p) => {
        const b = document.createElement("button");
        b.type = "button";
        b.className = p.table_i ? "t1" : "";
        b.dataset.pattern = p.pattern;
        b.dataset.balls = p.balls;
        b.dataset.period = p.period;
        b.dataset.maxThrow = p.max_throw;
        b.title = `${factsTitle(p)}. Click to juggle it.`;
        b.innerHTML = `${esc(p.pattern)}${p.ground ? "" : '<span class="b">exc</span>'}`;
        b.addEventListener("click", async () => {
          const problem = await juggle({ pattern: p.pattern });
          studio.juggle.showError(problem);
          if (!problem) document.getElementById("siteswap").value = p.pattern;
          studio.refresh();
        });
        return b;
      }));
    } catch (e) {
      $("gen-error").textContent = e.message;
      $("gen-list").replaceChildren();
      $("gen-count").textContent = "";
    }
  }
  $("gen-form").addEventListener("submit", (e) => { e.preventDefault(); list(); });
  for (const id of ["gen-prime", "gen-ground", "gen-excited"]) $(id).addEventListener("change", list);
  // sync: the robot's sync throws are even, up to 8 (a vanilla 9 would be refused with the reason)
  $("gen-sync").addEventListener("change", () => {
    hint();
    if ($("gen-sync").checked && Number($("gen-height").value) > 8) $("gen-height").value = 8;
    list();
  });

  return {
    update(s) { if (balls === null && s.balls) { balls = s.balls; $("gen-balls").value = s.balls; } },
    shown() { if (!loadedOnce) { loadedOnce = true; list(); } },
  };
}
