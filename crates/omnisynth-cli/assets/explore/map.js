// The synthesis map: the grids of /api/map drawn on a canvas, coloured by
// family, with the cost-to-go as iso-time contours (marching squares) or as
// shading, a coordinate grid, and the start marked.

/** Grey of goals the table does not cover (the CLI's `plot map` uses the same). */
export const NONE_RGB = [160, 160, 160];

/** `#rrggbb` as [r, g, b]. */
export function rgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
}

/** A "nice" step (1, 2 or 5 times a power of ten) giving about `target` intervals over `span`. */
export function niceStep(span, target) {
  if (!(span > 0) || !Number.isFinite(span)) return 1;
  const raw = span / Math.max(target, 1);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3.5 ? 2 : norm < 7.5 ? 5 : 10) * mag;
}

/** Decimals enough to print multiples of `step`. */
export function decimalsFor(step) {
  return Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
}

// Marching squares: for each corner case (bits: top-left 8, top-right 4,
// bottom-right 2, bottom-left 1 above the level) the pairs of cell edges
// (0 top, 1 right, 2 bottom, 3 left) that a contour joins.
const CASES = [
  [], [[3, 2]], [[2, 1]], [[3, 1]], [[0, 1]], [[0, 3], [1, 2]], [[0, 2]], [[0, 3]],
  [[0, 3]], [[0, 2]], [[0, 1], [2, 3]], [[0, 1]], [[3, 1]], [[1, 2]], [[3, 2]], [],
];

/** The map canvas and the world ↔ canvas transform of the map it shows. */
export class MapView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.css = canvas.clientWidth || canvas.width;
    this.map = null;
    this.colours = [];
    this.contourStep = null;
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(this.css * dpr);
    canvas.height = Math.round(this.css * dpr);
    this.dpr = dpr;
  }

  /** Show `map` (an /api/map answer) with the family colours `colours` (hex, by index). */
  setMap(map, colours) {
    this.map = map;
    this.colours = colours.map(rgb);
  }

  /** World (x, y) of a canvas point in CSS pixels. */
  toWorld(px, py) {
    const m = this.map;
    const s = (m.x[1] - m.x[0]) / this.css;
    return [m.x[0] + px * s, m.y[1] - py * s];
  }

  /** Canvas point (CSS pixels) of a world point. */
  toCanvas(x, y) {
    const m = this.map;
    const s = this.css / (m.x[1] - m.x[0]);
    return [(x - m.x[0]) * s, (m.y[1] - y) * s];
  }

  /** CSS pixels per world unit. */
  scale() {
    return this.css / (this.map.x[1] - this.map.x[0]);
  }

  /** The map's values at world (x, y): {family, time, bound}, or null off the map. */
  sample(x, y) {
    const m = this.map;
    if (!m) return null;
    const n = m.size;
    const i = Math.floor(((x - m.x[0]) / (m.x[1] - m.x[0])) * n);
    const j = Math.floor(((m.y[1] - y) / (m.y[1] - m.y[0])) * n);
    if (i < 0 || j < 0 || i >= n || j >= n) return null;
    const k = j * n + i;
    const f = m.family[k];
    return { family: f >= 0 ? m.families[f] : null, time: m.time[k], bound: m.bound[k] };
  }

  /** Draw the map; `mode` is "contours", "shading", "both" or "none". */
  draw(mode) {
    const { ctx, map: m, dpr, css } = this;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, css, css);
    if (!m) return;
    const n = m.size;
    const shade = mode === "shading" || mode === "both";
    const range = m.time_range || [0, 1];
    const span = Math.max(range[1], 1e-12);
    const img = new ImageData(n, n);
    for (let k = 0; k < n * n; k++) {
      const f = m.family[k];
      let c = f >= 0 ? this.colours[f] : NONE_RGB;
      if (f >= 0 && shade) {
        const w = 1 - 0.6 * Math.min(1, Math.max(0, m.time[k] / span));
        c = [c[0] * w, c[1] * w, c[2] * w];
      }
      img.data[4 * k] = c[0];
      img.data[4 * k + 1] = c[1];
      img.data[4 * k + 2] = c[2];
      img.data[4 * k + 3] = 255;
    }
    const off = document.createElement("canvas");
    off.width = n;
    off.height = n;
    off.getContext("2d").putImageData(img, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(off, 0, 0, css, css);
    this.contourStep = null;
    if ((mode === "contours" || mode === "both") && m.time_range) {
      this.contourStep = niceStep(range[1], 10);
      this.drawContours(this.contourStep);
    }
    this.drawGrid();
  }

  /** Iso-time lines every `step` by marching squares over the time grid. */
  drawContours(step) {
    const { ctx, map: m } = this;
    const n = m.size;
    const cell = this.css / n;
    const t = m.time;
    ctx.save();
    ctx.strokeStyle = "rgba(0, 0, 0, 0.55)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    // Corner (i, j) is the centre of map pixel (i, j).
    const at = (i, j) => [(i + 0.5) * cell, (j + 0.5) * cell];
    for (let j = 0; j + 1 < n; j++) {
      for (let i = 0; i + 1 < n; i++) {
        const a = t[j * n + i], b = t[j * n + i + 1];
        const c = t[(j + 1) * n + i + 1], d = t[(j + 1) * n + i];
        if (a === null || b === null || c === null || d === null) continue;
        const lo = Math.min(a, b, c, d), hi = Math.max(a, b, c, d);
        for (let level = Math.ceil(lo / step) * step; level < hi; level += step) {
          if (level <= 0) continue;
          const idx = (a > level ? 8 : 0) | (b > level ? 4 : 0) | (c > level ? 2 : 0) | (d > level ? 1 : 0);
          const frac = (p, q) => (p === q ? 0.5 : (level - p) / (q - p));
          const edge = (e) => {
            switch (e) {
              case 0: { const [x, y] = at(i + frac(a, b), j); return [x, y]; }
              case 1: { const [x, y] = at(i + 1, j + frac(b, c)); return [x, y]; }
              case 2: { const [x, y] = at(i + frac(d, c), j + 1); return [x, y]; }
              default: { const [x, y] = at(i, j + frac(a, d)); return [x, y]; }
            }
          };
          for (const [e0, e1] of CASES[idx]) {
            const p0 = edge(e0), p1 = edge(e1);
            ctx.moveTo(p0[0], p0[1]);
            ctx.lineTo(p1[0], p1[1]);
          }
        }
      }
    }
    ctx.stroke();
    ctx.restore();
  }

  /** Light grid lines with coordinate labels, and a cross at the start. */
  drawGrid() {
    const { ctx, map: m, css } = this;
    const step = niceStep(m.x[1] - m.x[0], 6);
    const dec = decimalsFor(step);
    ctx.save();
    ctx.strokeStyle = "rgba(255, 255, 255, 0.45)";
    ctx.lineWidth = 1;
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillStyle = "#141414";
    ctx.beginPath();
    const labels = [];
    for (let v = Math.ceil(m.x[0] / step) * step; v <= m.x[1] + 1e-9; v += step) {
      const [px] = this.toCanvas(v, 0);
      ctx.moveTo(Math.round(px) + 0.5, 0);
      ctx.lineTo(Math.round(px) + 0.5, css);
      labels.push([(Math.abs(v) < step / 1e6 ? 0 : v).toFixed(dec), px + 2, css - 4]);
    }
    for (let v = Math.ceil(m.y[0] / step) * step; v <= m.y[1] + 1e-9; v += step) {
      const [, py] = this.toCanvas(0, v);
      ctx.moveTo(0, Math.round(py) + 0.5);
      ctx.lineTo(css, Math.round(py) + 0.5);
      labels.push([(Math.abs(v) < step / 1e6 ? 0 : v).toFixed(dec), 3, py - 3]);
    }
    ctx.stroke();
    ctx.lineWidth = 3;
    ctx.strokeStyle = "rgba(255, 255, 255, 0.8)";
    for (const [text, x, y] of labels) {
      ctx.strokeText(text, x, y);
      ctx.fillText(text, x, y);
    }
    const [sx, sy] = this.toCanvas(m.start[0], m.start[1]);
    ctx.strokeStyle = "#141414";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(sx - 6, sy);
    ctx.lineTo(sx + 6, sy);
    ctx.moveTo(sx, sy - 6);
    ctx.lineTo(sx, sy + 6);
    ctx.stroke();
    ctx.restore();
  }
}
