// The JSON API of `omnisynth explore` (documented in crates/omnisynth-cli/README.md).

/** An API answer that is not a result: the HTTP status and the server's message. */
export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

const BUSY = 503;
const RETRIES = 6;
const RETRY_MS = 120;

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/**
 * GET `path` with the query `params` (an object; undefined values left out)
 * and return the parsed JSON. A 503 (busy) is retried a few times unless
 * `once` is set; any other non-200 answer throws an ApiError with the
 * server's `error` message.
 */
export async function getJSON(path, params = {}, { once = false } = {}) {
  const query = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) {
    if (v !== undefined && v !== null && v !== "") query.set(k, String(v));
  }
  const url = query.toString() ? `${path}?${query}` : path;
  for (let attempt = 0; ; attempt++) {
    const res = await fetch(url, { headers: { Accept: "application/json" } });
    if (res.status === BUSY && !once && attempt < RETRIES) {
      await sleep(RETRY_MS * (attempt + 1));
      continue;
    }
    let body = null;
    try {
      body = await res.json();
    } catch {
      body = null;
    }
    if (!res.ok) {
      const msg = body && typeof body.error === "string" ? body.error : `HTTP ${res.status}`;
      throw new ApiError(res.status, msg);
    }
    return body;
  }
}

/** `/api/info`: table, units, layouts, colours and limits. */
export const info = () => getJSON("/api/info");

/** `/api/solve`: the exact optimal trajectory from `start` to `goal` ([x, y, theta] each). */
export function solve(start, goal, units, opts) {
  return getJSON(
    "/api/solve",
    { x: goal[0], y: goal[1], theta: goal[2], x0: start[0], y0: start[1], theta0: start[2], units },
    opts,
  );
}

/** `/api/map`: the synthesis map at goal heading `theta` around `start`. */
export function map(start, theta, size, extent, units) {
  return getJSON("/api/map", {
    theta, size, extent, x0: start[0], y0: start[1], theta0: start[2], units,
  });
}
