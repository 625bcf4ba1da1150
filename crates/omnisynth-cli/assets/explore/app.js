// omnisynth explore: the page's state and wiring.
import * as api from "./api.js";
import { MapView, decimalsFor } from "./map.js";
import { drawOverlay, poseAt, segmentAt, wrap } from "./path.js";

const $ = (id) => document.getElementById(id);
const HOVER_SOLVE_MS = 120;
const SCRUB_STEPS = 1000;

const state = {
  info: null,
  units: "model",
  start: [0, 0, 0],
  theta: 0,
  size: 200,
  extent: null,
  shade: "contours",
  sol: null,
  t: 0,
  playing: false,
  speed: 1,
  solveSeq: 0,
  mapWanted: null,
  mapBusy: false,
  mapVersion: 0,
  hoverSeq: 0,
  hoverTimer: 0,
};

/** Timings (milliseconds since navigation start, and durations) for tests and the curious. */
const timings = { mapReady: null, clickToPath: null, lastSolveMs: null, lastMapMs: null };
const mapView = new MapView($("map"));
window.explore = { state, timings, map: () => mapView.map };
const overlay = $("overlay");
const octx = overlay.getContext("2d");
overlay.width = mapView.canvas.width;
overlay.height = mapView.canvas.height;

function status(text, error = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", error);
}

const fmt = (v, d) => (Number.isFinite(v) ? (v + 0).toFixed(d) : "–");
const signed = (v) => (v >= 0 ? "+" : "") + (v + 0).toFixed(6);

/** The robot in the current units: wheel distance and rim speed. */
function robot() {
  const r = state.info.robot;
  return state.units === "SI" && r ? { L: r.wheel_distance, V: r.rim_speed } : { L: 1, V: 1 };
}

function unitNames() {
  return state.units === "SI" ? { len: " m", time: " s" } : { len: "", time: "" };
}

function poseText(p, d = 3) {
  const u = unitNames();
  return `(${fmt(p[0], d)}${u.len}, ${fmt(p[1], d)}${u.len}, ${fmt(p[2], d)} rad)`;
}

function redraw() {
  const { L, V } = robot();
  const kindColour = Object.fromEntries(state.info.kinds.map((k) => [k.name, k.colour]));
  drawOverlay(octx, mapView, {
    L,
    rimSpeed: V,
    wheelAngles: state.info.wheel_angles,
    start: state.start,
    sol: state.sol,
    t: state.t,
    kindColour,
  });
  showRobotPose();
}

function showRobotPose() {
  const el = $("robot-pose");
  if (!state.sol) return;
  const p = poseAt(state.sol, state.t);
  const w = [p[0], p[1], wrap(p[2])];
  $("robot-pose-text").textContent = poseText(w, 6);
  el.dataset.x = String(w[0]);
  el.dataset.y = String(w[1]);
  el.dataset.theta = String(w[2]);
  el.dataset.t = String(state.t);
  const u = unitNames();
  $("t-now").textContent = `t = ${fmt(state.t, 3)}${u.time}`;
  $("scrub").value = String(state.sol.time > 0 ? Math.round((state.t / state.sol.time) * SCRUB_STEPS) : 0);
  const active = state.sol.segments.length ? segmentAt(state.sol, state.t) : -1;
  document.querySelectorAll("#segments tbody tr").forEach((tr, i) => {
    tr.classList.toggle("active", i === active && state.t < state.sol.time);
  });
}

// ---- the map ----------------------------------------------------------

/** Ask for the map of the current slice; requests are coalesced (one in flight). */
function requestMap() {
  state.mapWanted = {
    start: state.start.slice(), theta: state.theta, size: state.size, extent: state.extent, units: state.units,
  };
  if (!state.mapBusy) fetchMap();
}

async function fetchMap() {
  const want = state.mapWanted;
  state.mapWanted = null;
  state.mapBusy = true;
  status("computing the map…");
  const t0 = performance.now();
  try {
    const m = await api.map(want.start, want.theta, want.size, want.extent, want.units);
    timings.lastMapMs = performance.now() - t0;
    mapView.setMap(m, state.info.families.map((f) => f.colour));
    mapView.draw(state.shade);
    state.mapVersion += 1;
    const c = mapView.canvas;
    c.dataset.theta = String(m.theta);
    c.dataset.version = String(state.mapVersion);
    showContourStep();
    redraw();
    status(`map: ${m.size}×${m.size} goals at θ = ${fmt(m.theta, 3)} rad in ${Math.round(timings.lastMapMs)} ms`);
    if (timings.mapReady === null) {
      timings.mapReady = performance.now();
      document.body.dataset.ready = "1";
    }
  } catch (e) {
    status(`map: ${e.message}`, true);
  } finally {
    state.mapBusy = false;
    if (state.mapWanted) fetchMap();
  }
}

function showContourStep() {
  const el = $("legend-contour");
  if (!el) return;
  const step = mapView.contourStep;
  el.hidden = !step;
  if (step) el.lastChild.textContent = `iso-time every ${step.toFixed(decimalsFor(step))}${unitNames().time}`;
}

function buildLegend() {
  const box = $("legend");
  box.replaceChildren();
  const item = (colour, text, line = false) => {
    const span = document.createElement("span");
    span.className = "item";
    const sw = document.createElement("span");
    sw.className = line ? "swatch line" : "swatch";
    if (line) sw.style.borderTopColor = colour;
    else sw.style.background = colour;
    span.append(sw, document.createTextNode(text));
    box.append(span);
    return span;
  };
  const group = (text) => {
    const g = document.createElement("span");
    g.className = "group";
    g.textContent = text;
    box.append(g);
  };
  group("family:");
  for (const f of state.info.families) item(f.colour, f.name);
  item("#a0a0a0", "outside the table");
  group("path:");
  for (const k of state.info.kinds) item(k.colour, `${k.name} (${k.symbol})`, true);
  const c = item("rgba(0,0,0,0.55)", "iso-time", true);
  c.id = "legend-contour";
}

// ---- solving ----------------------------------------------------------

async function solveGoal(goal, clickedAt) {
  const seq = ++state.solveSeq;
  status("solving…");
  const t0 = performance.now();
  let sol;
  try {
    sol = await api.solve(state.start, goal, state.units);
  } catch (e) {
    if (seq === state.solveSeq) status(`solve: ${e.message}`, true);
    return;
  }
  if (seq !== state.solveSeq) return;
  timings.lastSolveMs = performance.now() - t0;
  state.sol = sol;
  state.t = 0;
  setPlaying(false);
  showSolution(sol);
  redraw();
  status(`solved in ${Math.round(timings.lastSolveMs)} ms`);
  // The path is on the canvas; the next frame shows it.
  requestAnimationFrame(() => {
    if (clickedAt !== undefined) timings.clickToPath = performance.now() - clickedAt;
    document.body.dataset.path = String(seq);
  });
}

function showSolution(sol) {
  const u = unitNames();
  $("result").hidden = false;
  const time = $("path-time");
  time.textContent = `${sol.time.toFixed(9)}${u.time}`;
  time.dataset.time = String(sol.time);
  $("path-family").textContent = sol.family;
  $("path-structure").textContent = sol.structure || "(no motion)";
  $("path-bound").textContent = sol.bound === null ? "–" : `${sol.bound.toFixed(9)}${u.time}`;
  $("path-end").textContent = poseText(sol.end, 6);
  $("gx").value = String(sol.goal[0]);
  $("gy").value = String(sol.goal[1]);
  $("gtheta").value = String(sol.goal[2]);
  const kindColour = Object.fromEntries(state.info.kinds.map((k) => [k.name, k.colour]));
  const symbol = Object.fromEntries(state.info.kinds.map((k) => [k.name, k.symbol]));
  const body = $("segments").querySelector("tbody");
  body.replaceChildren();
  sol.segments.forEach((s, i) => {
    const tr = document.createElement("tr");
    const cells = [
      String(i + 1), null, signed(s.controls[0]), signed(s.controls[1]), signed(s.controls[2]),
      s.duration.toFixed(9), s.t0.toFixed(6),
    ];
    cells.forEach((text, k) => {
      const td = document.createElement("td");
      if (k === 1) {
        const sw = document.createElement("span");
        sw.className = "swatch";
        sw.style.background = kindColour[s.kind];
        td.append(sw, document.createTextNode(`${symbol[s.kind]} ${s.kind}`));
      } else {
        td.textContent = text;
      }
      tr.append(td);
    });
    body.append(tr);
  });
}

// ---- playback ---------------------------------------------------------

let lastFrame = 0;

function setPlaying(on) {
  state.playing = on;
  const b = $("play");
  b.textContent = on ? "Pause" : "Play";
  b.dataset.state = on ? "playing" : state.sol && state.t >= state.sol.time ? "ended" : "paused";
  if (on) {
    lastFrame = performance.now();
    requestAnimationFrame(frame);
  }
}

function frame(now) {
  if (!state.playing || !state.sol) return;
  const dt = Math.max(0, (now - lastFrame) / 1000);
  lastFrame = now;
  state.t = Math.min(state.sol.time, state.t + dt * state.speed);
  redraw();
  if (state.t >= state.sol.time) {
    setPlaying(false);
    return;
  }
  requestAnimationFrame(frame);
}

// ---- hover ------------------------------------------------------------

function canvasPoint(ev) {
  const r = overlay.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

function onHover(ev) {
  if (!mapView.map) return;
  const [x, y] = mapView.toWorld(...canvasPoint(ev));
  const goal = [x, y, state.theta];
  const s = mapView.sample(x, y);
  const u = unitNames();
  $("hover-goal").textContent = poseText(goal);
  $("hover-family").textContent = s && s.family ? s.family : "outside the table";
  $("hover-time").textContent = s && s.time !== null ? `≈ ${s.time.toFixed(4)}${u.time} (table)` : "–";
  $("hover-bound").textContent = s && s.bound !== null ? `≥ ${s.bound.toFixed(4)}${u.time}` : "–";
  const seq = ++state.hoverSeq;
  clearTimeout(state.hoverTimer);
  state.hoverTimer = setTimeout(async () => {
    try {
      const sol = await api.solve(state.start, goal, state.units, { once: true });
      if (seq !== state.hoverSeq) return;
      $("hover-time").textContent = `${sol.time.toFixed(6)}${u.time} (exact, ${sol.structure || "none"})`;
      $("hover-family").textContent = sol.family;
      if (sol.bound !== null) $("hover-bound").textContent = `≥ ${sol.bound.toFixed(6)}${u.time}`;
    } catch {
      // Busy or out of range: the table's values stay shown.
    }
  }, HOVER_SOLVE_MS);
}

// ---- controls ---------------------------------------------------------

function setTheta(theta) {
  state.theta = theta;
  $("theta").value = String(theta);
  $("theta-value").textContent = `${fmt(theta, 3)} rad (${fmt((theta * 180) / Math.PI, 1)}°)`;
}

function numberIn(id, name) {
  const v = Number($(id).value);
  if ($(id).value.trim() === "" || !Number.isFinite(v)) throw new Error(`${name} must be a number`);
  return v;
}

function wire() {
  $("theta").addEventListener("input", () => {
    setTheta(Number($("theta").value));
    $("gtheta").value = String(state.theta);
    requestMap();
  });
  $("shade").addEventListener("change", () => {
    state.shade = $("shade").value;
    mapView.draw(state.shade);
    showContourStep();
  });
  $("resolution").addEventListener("change", () => {
    state.size = Number($("resolution").value);
    requestMap();
  });
  $("extent").addEventListener("change", () => {
    const v = Number($("extent").value);
    if (Number.isFinite(v) && v > 0) {
      state.extent = v;
      requestMap();
    } else {
      status("the half-width must be a positive number", true);
    }
  });
  $("start-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    try {
      state.start = [numberIn("x0", "x₀"), numberIn("y0", "y₀"), numberIn("theta0", "θ₀")];
    } catch (e) {
      status(e.message, true);
      return;
    }
    requestMap();
    if (state.sol) solveGoal(state.sol.goal);
    else redraw();
  });
  $("goal-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    let goal;
    try {
      goal = [numberIn("gx", "x"), numberIn("gy", "y"), numberIn("gtheta", "θ")];
    } catch (e) {
      status(e.message, true);
      return;
    }
    if (goal[2] !== state.theta) {
      setTheta(goal[2]);
      requestMap();
    }
    solveGoal(goal, performance.now());
  });
  overlay.addEventListener("click", (ev) => {
    if (!mapView.map) return;
    const clickedAt = performance.now();
    const [x, y] = mapView.toWorld(...canvasPoint(ev));
    solveGoal([x, y, state.theta], clickedAt);
  });
  overlay.addEventListener("mousemove", onHover);
  overlay.addEventListener("mouseleave", () => {
    state.hoverSeq++;
    clearTimeout(state.hoverTimer);
  });
  $("play").addEventListener("click", () => {
    if (!state.sol) return;
    if (state.playing) {
      setPlaying(false);
      return;
    }
    if (state.t >= state.sol.time) state.t = 0;
    setPlaying(true);
  });
  $("scrub").addEventListener("input", () => {
    if (!state.sol) return;
    setPlaying(false);
    state.t = (Number($("scrub").value) / SCRUB_STEPS) * state.sol.time;
    redraw();
    setPlaying(false);
  });
  $("speed").addEventListener("change", () => {
    state.speed = Number($("speed").value);
  });
  $("units").addEventListener("change", () => {
    state.units = $("units").value;
    applyUnits();
  });
}

/** Units changed (or first set): the start, the view and the path start over in them. */
function applyUnits() {
  const names = { model: "model (L = 1, V = 1)", SI: "metres, seconds" };
  const r = state.info.robot;
  $("units-text").textContent =
    state.units === "SI" && r ? `${names.SI} (L = ${r.wheel_distance} m, V = ${r.rim_speed} m/s)` : names.model;
  state.start = [0, 0, 0];
  ["x0", "y0", "theta0"].forEach((id) => { $(id).value = "0"; });
  state.extent = state.info.table.extent * robot().L;
  $("extent").value = String(state.extent);
  state.sol = null;
  state.t = 0;
  $("result").hidden = true;
  requestMap();
}

async function main() {
  try {
    state.info = await api.info();
  } catch (e) {
    status(`cannot reach the server: ${e.message}`, true);
    return;
  }
  const info = state.info;
  $("layout").textContent = info.layout;
  if (info.layouts.length > 1) {
    const pick = $("layout-picker");
    pick.hidden = false;
    for (const l of info.layouts) pick.append(new Option(l, l, l === info.layout, l === info.layout));
  }
  const t = info.table;
  $("table-name").textContent = `table ${t.name} (extent ${t.extent}, ${t.nodes.toLocaleString("en")} nodes)`;
  state.units = info.units;
  if (info.unit_choices.length > 1) {
    const sel = $("units");
    sel.hidden = false;
    for (const u of info.unit_choices) sel.append(new Option(u === "SI" ? "metres, seconds" : "model", u, false, u === state.units));
  }
  state.size = info.map_defaults.size;
  $("resolution").value = String(state.size);
  buildLegend();
  setTheta(0);
  wire();
  applyUnits();
}

main();
