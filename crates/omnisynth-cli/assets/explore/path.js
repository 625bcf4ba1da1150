// The optimal trajectory on the map: the centre's path coloured by segment
// kind, the robot's footprint at the start, at the goal and (animated) at
// the current time, with its three wheels turning at their rim speeds.

/** The wheel's size, in wheel distances: width across, length along the drive direction. */
const WHEEL_W = 0.14;
const WHEEL_L = 0.44;
/** Spacing of the tread marks that show a wheel turning, in wheel distances. */
const TREAD = 0.11;
/** Length of a wheel's speed arrow at full speed, in wheel distances. */
const ARROW = 0.55;
/** The goal's outline: dark and dashed, to stand out on every family's colour. */
const GOAL_COLOUR = "#141414";

const TAU = 2 * Math.PI;

/** `a` moved by whole turns to within half a turn of `ref`. */
function near(a, ref) {
  return a - TAU * Math.round((a - ref) / TAU);
}

/** The heading wrapped to (-π, π]. */
export function wrap(a) {
  let w = a - TAU * Math.floor((a + Math.PI) / TAU);
  if (w <= -Math.PI) w += TAU;
  return w;
}

/** Index of the segment running at time `t` (the last one at and after its end). */
export function segmentAt(sol, t) {
  const segs = sol.segments;
  let k = 0;
  while (k + 1 < segs.length && t >= segs[k + 1].t0) k++;
  return k;
}

/**
 * The pose at time `t` (clamped to [0, time]): interpolated between the
 * segment's poses, which the server sampled evenly in time (spins and lines
 * are linear in time, arcs sampled every degree). At the end it is exactly
 * the trajectory's last pose.
 */
export function poseAt(sol, t) {
  const segs = sol.segments;
  if (!segs.length) return sol.start.slice();
  if (!(t < sol.time)) return segs[segs.length - 1].path.at(-1).slice();
  t = Math.max(0, t);
  const seg = segs[segmentAt(sol, t)];
  const path = seg.path;
  const u = seg.duration > 0 ? Math.min(1, Math.max(0, (t - seg.t0) / seg.duration)) : 1;
  const f = u * (path.length - 1);
  const i = Math.min(Math.floor(f), path.length - 2);
  const w = f - i;
  const p = path[i], q = path[i + 1];
  const th = near(q[2], p[2]);
  return [p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1]), p[2] + w * (th - p[2])];
}

/** How far each wheel's rim has rolled by time `t` (world units; V = rim speed). */
export function rimTravel(sol, t, rimSpeed) {
  const out = [0, 0, 0];
  for (const seg of sol.segments) {
    const dt = Math.max(0, Math.min(t, seg.t0 + seg.duration) - seg.t0);
    if (dt <= 0) break;
    for (let i = 0; i < 3; i++) out[i] += seg.controls[i] * rimSpeed * dt;
  }
  return out;
}

/** The controls running at time `t` (zeros outside the trajectory). */
export function controlsAt(sol, t) {
  if (!sol.segments.length || t < 0 || t >= sol.time) return [0, 0, 0];
  return sol.segments[segmentAt(sol, t)].controls;
}

/**
 * Draw the robot at `pose` with wheel distance `L`: the body circle, the
 * three wheels (tread marks offset by `rolled`, a speed arrow for `speeds`)
 * and a heading tick towards wheel 1.
 */
export function drawRobot(ctx, view, pose, L, wheelAngles, style) {
  const [cx, cy] = view.toCanvas(pose[0], pose[1]);
  const r = L * view.scale();
  ctx.save();
  ctx.translate(cx, cy);
  // Canvas y points down: a world rotation by θ is a canvas rotation by -θ.
  ctx.rotate(-pose[2]);
  ctx.strokeStyle = style.stroke;
  ctx.fillStyle = style.fill;
  ctx.lineWidth = style.width;
  if (style.dash) ctx.setLineDash(style.dash);
  ctx.beginPath();
  ctx.arc(0, 0, r, 0, TAU);
  if (style.fill !== "none") ctx.fill();
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.beginPath();
  ctx.moveTo(0.15 * r, 0);
  ctx.lineTo(0.8 * r, 0);
  ctx.stroke();
  wheelAngles.forEach((a, i) => {
    ctx.save();
    // Local frame: x along the centre → wheel ray, y (canvas, down) against the drive direction.
    ctx.rotate(-a);
    ctx.translate(r, 0);
    const w = WHEEL_W * r, l = WHEEL_L * r;
    ctx.fillStyle = style.wheel;
    ctx.fillRect(-w / 2, -l / 2, w, l);
    if (style.rolled) {
      // Tread marks move along the drive direction (canvas -y) as the rim rolls.
      const spacing = TREAD * r;
      const shift = (((style.rolled[i] / L) * r) % spacing + spacing) % spacing;
      ctx.strokeStyle = "rgba(255, 255, 255, 0.85)";
      ctx.lineWidth = Math.max(1, 0.02 * r);
      ctx.beginPath();
      for (let y = l / 2 - shift; y > -l / 2; y -= spacing) {
        ctx.moveTo(-w / 2, y);
        ctx.lineTo(w / 2, y);
      }
      ctx.stroke();
    }
    if (style.speeds && Math.abs(style.speeds[i]) > 1e-9) {
      const len = -ARROW * r * style.speeds[i];
      ctx.strokeStyle = style.arrow;
      ctx.fillStyle = style.arrow;
      ctx.lineWidth = Math.max(1.5, 0.03 * r);
      ctx.beginPath();
      ctx.moveTo(0, 0);
      ctx.lineTo(0, len);
      ctx.stroke();
      const head = Math.sign(len) * Math.min(0.12 * r, Math.abs(len));
      ctx.beginPath();
      ctx.moveTo(0, len);
      ctx.lineTo(-0.07 * r, len - head);
      ctx.lineTo(0.07 * r, len - head);
      ctx.closePath();
      ctx.fill();
    }
    ctx.restore();
  });
  ctx.restore();
}

/** Draw the centre's path, segment by segment, in the colour of its kind. */
export function drawPath(ctx, view, sol, kindColour) {
  ctx.save();
  ctx.lineCap = "round";
  ctx.lineJoin = "round";
  const trace = (seg) => {
    ctx.beginPath();
    if (seg.kind === "spin") {
      const [x, y] = view.toCanvas(seg.path[0][0], seg.path[0][1]);
      ctx.arc(x, y, 7, 0, TAU);
      return;
    }
    seg.path.forEach((p, i) => {
      const [x, y] = view.toCanvas(p[0], p[1]);
      if (i === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    });
  };
  // A white casing first, so the path stands out on every family's colour.
  ctx.strokeStyle = "#ffffff";
  for (const seg of sol.segments) {
    ctx.lineWidth = seg.kind === "spin" ? 5 : 6.5;
    trace(seg);
    ctx.stroke();
  }
  for (const seg of sol.segments) {
    ctx.strokeStyle = kindColour[seg.kind] || "#000";
    ctx.lineWidth = seg.kind === "spin" ? 2.5 : 3.5;
    trace(seg);
    ctx.stroke();
  }
  ctx.restore();
}

/** The overlay: the start robot, and with a solution its path, the goal robot and the robot at `t`. */
export function drawOverlay(ctx, view, scene) {
  const { css, dpr } = view;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, css, css);
  if (!view.map) return;
  const { L, wheelAngles, start, sol, t, kindColour, rimSpeed } = scene;
  drawRobot(ctx, view, start, L, wheelAngles, {
    stroke: "#141414", fill: "none", wheel: "#141414", width: 1.2,
  });
  if (!sol) return;
  drawRobot(ctx, view, sol.goal, L, wheelAngles, {
    stroke: GOAL_COLOUR, fill: "rgba(255, 255, 255, 0.35)", wheel: GOAL_COLOUR, width: 2, dash: [5, 4],
  });
  drawPath(ctx, view, sol, kindColour);
  drawRobot(ctx, view, poseAt(sol, t), L, wheelAngles, {
    stroke: "#141414",
    fill: "rgba(255, 255, 255, 0.55)",
    wheel: "#333333",
    width: 1.8,
    rolled: rimTravel(sol, t, rimSpeed),
    speeds: controlsAt(sol, t),
    arrow: "#b00020",
  });
}
