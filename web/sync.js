// Sync siteswaps in the page: both hands throw at once, "(4,4)", "(6x,4)*", states "1100|1100" (left|right).
// The studio answers both notations everywhere; this module only tells them apart and words their facts,
// so that the box, the generator, the graph and the ladder say the same thing the same way.
import { esc } from "./api.js";

// Sync text starts with "(" (a throw pair), as the core tells them apart (siteswap.sync.is_sync_text).
export const isSyncText = (text) => String(text ?? "").trim().startsWith("(");

// A sync state has two rows, left|right.
export const isSyncState = (state) => String(state ?? "").includes("|");

// "5 balls · period 2 (throw pairs) · state [111|110] · ground": what a juggler asks of a pattern.
export function factsText(p) {
  const period = `period ${p.period}${p.sync ? (p.period === 1 ? " throw pair" : " throw pairs") : ""}`;
  const state = p.state ? ` · state [${esc(p.state)}]` : "";
  return `${p.balls} balls · ${period}${state} · ${p.ground ? "ground" : "excited"}`;
}

// The same in a tooltip's plain words.
export function factsTitle(p) {
  return `${p.pattern}: ${p.sync ? "sync (both hands at once), " : ""}${p.balls} balls, period ${p.period}` +
    `${p.sync ? " throw pairs" : ""}, highest throw ${p.max_throw}${p.state ? `, state [${p.state}]` : ""}` +
    `${p.ground ? ", ground state" : ", excited state"}${p.prime ? ", prime" : ""}${p.table_i ? ", in Table I" : ""}`;
}

// A graph's title: what its states and edges mean.
export function graphTitle(g) {
  if (g.sync) {
    return `${g.balls} balls, sync: throw pairs up to ${g.max_height} (states left|right, leftmost = now): ` +
      "ground state left, excited right";
  }
  return `${g.balls} balls, throws up to ${g.max_height} (no ${g.exclude.join(", ")}): ground state left, excited right`;
}
