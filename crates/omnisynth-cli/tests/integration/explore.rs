//! `omnisynth explore` over real HTTP, against the binary: the page and its
//! assets, the JSON API (whose times are the solver's, exactly), the errors
//! for bad requests (400 with a JSON error, 404 for any path outside the
//! embedded assets, 405, 408, 413, 414, 431, 501), the connection and
//! request bounds, and a seeded fuzz of methods, paths, query strings,
//! headers and bodies: the server never panics, never answers 500, answers
//! every request with a well-formed reply, and still answers afterwards.

use omnisynth::{Pose, Robot};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::common::BIN;

/// Client-side timeout of every read and write (the server's own are 5 s and 10 s).
const CLIENT_TIMEOUT: Duration = Duration::from_secs(30);

/// A running `omnisynth explore --port 0`, killed when dropped.
struct Server {
    child: Child,
    addr: SocketAddr,
    stderr: PathBuf,
}

impl Server {
    fn start(name: &str, extra: &[&str]) -> Server {
        let stderr = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("explore-{name}-{}.stderr", std::process::id()));
        let mut child = Command::new(BIN)
            .args(["explore", "--port", "0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&stderr).unwrap())
            .spawn()
            .expect("start omnisynth explore");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.trim();
        let addr = url
            .strip_prefix("http://")
            .and_then(|r| r.strip_suffix('/'))
            .unwrap_or_else(|| panic!("first stdout line is not a URL: {line:?}"))
            .parse()
            .unwrap();
        Server { child, addr, stderr }
    }

    fn get(&self, target: &str) -> Reply {
        self.raw(format!("GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").as_bytes())
    }

    fn post(&self, target: &str, body: &[u8]) -> Reply {
        let mut req =
            format!("POST {target} HTTP/1.1\r\nHost: x\r\nContent-Length: {}\r\n\r\n", body.len())
                .into_bytes();
        req.extend_from_slice(body);
        self.raw(&req)
    }

    /// Send `bytes` on a new connection and read the reply to the end.
    fn raw(&self, bytes: &[u8]) -> Reply {
        let mut s = TcpStream::connect(self.addr).expect("connect");
        s.set_read_timeout(Some(CLIENT_TIMEOUT)).unwrap();
        s.set_write_timeout(Some(CLIENT_TIMEOUT)).unwrap();
        // The server may answer (and close) before reading everything: a
        // failed write is not the test's concern, the reply is.
        let _ = s.write_all(bytes);
        let _ = s.shutdown(Shutdown::Write);
        let mut out = Vec::new();
        let _ = s.read_to_end(&mut out);
        Reply::parse(&out)
    }

    /// The server is still up and has printed no panic.
    fn check_healthy(&mut self) {
        assert!(self.child.try_wait().unwrap().is_none(), "the server exited");
        assert_eq!(self.get("/api/info").status, 200);
        let err = std::fs::read_to_string(&self.stderr).unwrap();
        assert!(!err.contains("panicked"), "server stderr: {err}");
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A parsed HTTP reply (status 0 and no headers when nothing came back).
#[derive(Debug)]
struct Reply {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
    raw_len: usize,
}

impl Reply {
    fn parse(raw: &[u8]) -> Reply {
        let Some(end) = raw.windows(4).position(|w| w == b"\r\n\r\n") else {
            return Reply { status: 0, headers: vec![], body: vec![], raw_len: raw.len() };
        };
        let head = std::str::from_utf8(&raw[..end]).expect("reply head is UTF-8");
        let mut lines = head.split("\r\n");
        let status_line = lines.next().unwrap();
        let mut parts = status_line.splitn(3, ' ');
        assert_eq!(parts.next(), Some("HTTP/1.1"), "{status_line}");
        let status = parts.next().unwrap().parse().unwrap();
        let headers = lines
            .map(|l| {
                let (n, v) = l.split_once(':').unwrap_or_else(|| panic!("bad header {l:?}"));
                (n.to_ascii_lowercase(), v.trim().to_string())
            })
            .collect();
        Reply { status, headers, body: raw[end + 4..].to_vec(), raw_len: raw.len() }
    }

    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }

    fn error(&self) -> String {
        self.json()["error"].as_str().expect("an error message").to_string()
    }
}

/// SplitMix64: a small seeded generator for the fuzz.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }
}

#[test]
fn serves_the_page_and_its_assets() {
    let mut s = Server::start("page", &[]);
    let page = s.get("/");
    assert_eq!(page.status, 200);
    assert_eq!(page.header("content-type"), Some("text/html; charset=utf-8"));
    let html = String::from_utf8(page.body.clone()).unwrap();
    assert!(html.contains("<canvas id=\"map\""));
    // Everything the page loads is served, and nothing from elsewhere is referenced.
    for (asset, kind) in [
        ("/style.css", "text/css"),
        ("/app.js", "text/javascript"),
        ("/api.js", "text/javascript"),
        ("/map.js", "text/javascript"),
        ("/path.js", "text/javascript"),
    ] {
        let r = s.get(asset);
        assert_eq!(r.status, 200, "{asset}");
        assert!(r.header("content-type").unwrap().starts_with(kind), "{asset}");
        assert_eq!(r.header("x-content-type-options"), Some("nosniff"));
        let text = String::from_utf8(r.body).unwrap();
        assert!(!text.contains("http://") && !text.contains("https://"), "{asset} refers off-site");
    }
    assert!(!html.contains("http://") && !html.contains("https://"));
    let head = s.raw(b"HEAD / HTTP/1.1\r\nHost: x\r\n\r\n");
    assert_eq!(head.status, 200);
    assert!(head.body.is_empty());
    assert_eq!(head.header("content-length").unwrap(), page.body.len().to_string());
    s.check_healthy();
}

#[test]
fn api_times_are_the_solvers() {
    let mut s = Server::start("api", &[]);
    let info = s.get("/api/info").json();
    assert_eq!(info["layout"], "kiwi");
    assert_eq!(info["units"], "model");
    let mut rng = Rng(0x5EED_0001);
    for _ in 0..40 {
        let start =
            Pose::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        let goal =
            Pose::new(rng.uniform(-9.0, 9.0), rng.uniform(-9.0, 9.0), rng.uniform(-3.2, 3.2));
        let q = format!(
            "/api/solve?x={:?}&y={:?}&theta={:?}&x0={:?}&y0={:?}&theta0={:?}",
            goal.x, goal.y, goal.theta, start.x, start.y, start.theta
        );
        let v = s.get(&q).json();
        let want = omnisynth::solve(&start, &goal).unwrap();
        assert_eq!(v["time"].as_f64().unwrap(), want.time(), "{q}");
        assert_eq!(v["family"], want.family().name(), "{q}");
        assert_eq!(v["structure"], want.structure(), "{q}");
        let segs = v["segments"].as_array().unwrap();
        assert_eq!(segs.len(), want.segments().len());
        for (a, b) in segs.iter().zip(want.segments()) {
            assert_eq!(a["duration"].as_f64().unwrap(), b.duration());
            let c: Vec<f64> =
                a["controls"].as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect();
            assert_eq!(c, b.controls().map(|c| c + 0.0).to_vec());
        }
        let end = v["end"].as_array().unwrap();
        assert!((end[0].as_f64().unwrap() - goal.x).abs() < 1e-6, "{q}");
        assert!((end[1].as_f64().unwrap() - goal.y).abs() < 1e-6, "{q}");
        // The sampled path ends where the trajectory does, and every
        // segment's samples join the next one's.
        let mut last: Option<Value> = None;
        for seg in segs {
            let path = seg["path"].as_array().unwrap();
            assert!(path.len() >= 2);
            if let Some(l) = &last {
                assert_eq!(&path[0], l);
            }
            last = path.last().cloned();
        }
        if let Some(l) = last {
            assert_eq!(l[0], end[0]);
            assert_eq!(l[1], end[1]);
        }
        assert!(v["bound"].as_f64().unwrap() <= want.time() + 1e-12, "{q}");
    }
    // The same over POST.
    let v = s.post("/api/solve", br#"{"x": 3, "y": 1, "theta": 0.5}"#).json();
    let want = omnisynth::solve(&Pose::IDENTITY, &Pose::new(3.0, 1.0, 0.5)).unwrap();
    assert_eq!(v["time"].as_f64().unwrap(), want.time());
    s.check_healthy();
}

#[test]
fn physical_units() {
    let mut s = Server::start("si", &["--wheel-distance", "0.2", "--rim-speed", "0.5"]);
    let info = s.get("/api/info").json();
    assert_eq!(info["units"], "SI");
    assert_eq!(info["unit_choices"], serde_json::json!(["model", "SI"]));
    assert_eq!(info["map_defaults"]["extent"].as_f64().unwrap(), 12.0 * 0.2);
    let robot = Robot::new(0.2, 0.5).unwrap();
    let goal = Pose::new(0.7, -1.2, 1.14);
    let v = s.get("/api/solve?x=0.7&y=-1.2&theta=1.14").json();
    assert_eq!(v["units"], "SI");
    assert_eq!(v["time"].as_f64().unwrap(), robot.solve(&Pose::IDENTITY, &goal).unwrap().time());
    let v = s.get("/api/solve?x=0.7&y=-1.2&theta=1.14&units=model").json();
    assert_eq!(v["units"], "model");
    assert_eq!(
        v["time"].as_f64().unwrap(),
        omnisynth::solve(&Pose::IDENTITY, &goal).unwrap().time()
    );
    let m = s.get("/api/map?theta=0.5&size=16").json();
    assert_eq!(m["extent"].as_f64().unwrap(), 12.0 * 0.2);
    assert_eq!(m["family"].as_array().unwrap().len(), 256);
    s.check_healthy();
}

#[test]
fn bad_requests_are_refused_clearly() {
    let mut s = Server::start("bad", &[]);
    for (target, code, needle) in [
        ("/api/solve?x=1&y=2", 400, "'theta' is missing"),
        ("/api/solve?x=1&y=2&theta=1e999", 400, "finite"),
        ("/api/solve?x=abc&y=2&theta=0", 400, "not a number"),
        ("/api/solve?x=500&y=2&theta=0", 400, "up to 100"),
        ("/api/solve?x=1&y=2&theta=0&x=3", 400, "twice"),
        ("/api/solve?x=%ZZ", 400, "percent"),
        ("/api/map?theta=0&size=100000", 400, "'size'"),
        ("/api/map?theta=0&extent=1e9", 400, "'extent'"),
        ("/api/map?theta=0&size=1.5", 400, "integer"),
        ("/api/nothing", 404, "no such API endpoint"),
    ] {
        let r = s.get(target);
        assert_eq!(r.status, code, "{target}");
        assert_eq!(r.header("content-type"), Some("application/json"), "{target}");
        assert!(r.error().contains(needle), "{target}: {}", r.error());
    }
    // Nothing outside the embedded assets, however the path is spelt.
    for target in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/..%2fCargo.toml",
        "/assets/explore/app.js",
        "/src/main.rs",
        "//etc/passwd",
        "/./app.js",
        "/app.js/../../Cargo.toml",
        "/app.js%00",
        "/APP.JS",
        "http://example.invalid/etc/passwd",
    ] {
        let r = s.get(target);
        assert_eq!(r.status, 404, "{target}");
        assert_eq!(r.body, b"not found\n", "{target}");
    }
    let r = s.raw(b"DELETE /api/solve HTTP/1.1\r\n\r\n");
    assert_eq!((r.status, r.header("allow")), (405, Some("GET, HEAD, POST")));
    assert_eq!(s.raw(b"PUT / HTTP/1.1\r\n\r\n").status, 405);
    assert_eq!(s.post("/api/solve", b"{not json").status, 400);
    assert_eq!(s.post("/api/solve?x=1", br#"{"y": 1}"#).status, 400);
    // A body over the limit, declared or sent, is refused unread, and a huge
    // declared length costs the server nothing.
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nContent-Length: 1000000000000000\r\n\r\n{}");
    assert_eq!(r.status, 413);
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nContent-Length: 18446744073709551615\r\n\r\n");
    assert_eq!(r.status, 413);
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nContent-Length: 99999999999999999999999\r\n\r\n");
    assert_eq!(r.status, 413);
    let big = vec![b' '; 16 * 1024 + 1];
    assert_eq!(s.post("/api/solve", &big).status, 413);
    let mut ok = vec![b' '; 16 * 1024 - 32];
    ok.extend_from_slice(br#"{"x":1,"y":2,"theta":0}"#);
    assert_eq!(s.post("/api/solve", &ok).status, 200);
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nContent-Length: 2\r\nContent-Length: 3\r\n\r\n{}");
    assert_eq!(r.status, 400);
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nContent-Length: -1\r\n\r\n");
    assert_eq!(r.status, 400);
    let r = s.raw(b"POST /api/solve HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n");
    assert_eq!(r.status, 501);
    let long = format!("/api/info?{}", "a".repeat(5000));
    assert_eq!(s.get(&long).status, 414);
    let huge_header = format!("GET / HTTP/1.1\r\nX-A: {}\r\n\r\n", "a".repeat(20_000));
    assert_eq!(s.raw(huge_header.as_bytes()).status, 431);
    let many: String = (0..100).map(|k| format!("X-{k}: 1\r\n")).collect();
    assert_eq!(s.raw(format!("GET / HTTP/1.1\r\n{many}\r\n").as_bytes()).status, 431);
    assert_eq!(s.raw(b"GET / HTTP/2.0\r\n\r\n").status, 505);
    assert_eq!(s.raw(b"GET /a b HTTP/1.1\r\n\r\n").status, 400);
    assert_eq!(s.raw("GET /é HTTP/1.1\r\n\r\n".as_bytes()).status, 404);
    assert_eq!(s.raw(b"\x00\x01\x02 garbage\r\n\r\n").status, 400);
    assert_eq!(s.raw(b"GET / HTTP/1.1\r\nBad Header\r\n\r\n").status, 400);
    // Closing before a whole request is sent gets an answer or nothing, never a hang.
    let r = s.raw(b"GET /api/info HTTP/1.1\r\nHost:");
    assert!(r.status == 400 || r.status == 0, "{r:?}");
    assert_eq!(s.raw(b"").raw_len, 0);
    s.check_healthy();
}

#[test]
fn slow_and_idle_clients_do_not_stall_it() {
    let mut s = Server::start("slow", &[]);
    // A client that sends half a head and waits is answered 408 after the
    // server's read timeout, and others are served meanwhile.
    let mut slow = TcpStream::connect(s.addr).unwrap();
    slow.set_read_timeout(Some(CLIENT_TIMEOUT)).unwrap();
    slow.write_all(b"GET /api/info HTTP/1.1\r\nHost: x\r\n").unwrap();
    let t = Instant::now();
    for _ in 0..5 {
        assert_eq!(s.get("/api/solve?x=1&y=1&theta=1").status, 200);
    }
    assert!(t.elapsed() < Duration::from_secs(4), "served behind a slow client: {:?}", t.elapsed());
    let mut out = Vec::new();
    let _ = slow.read_to_end(&mut out);
    assert_eq!(Reply::parse(&out).status, 408);
    assert!(t.elapsed() < Duration::from_secs(20));
    // Its connection closes (after the server's short linger) before the next part counts.
    drop(slow);
    std::thread::sleep(Duration::from_millis(500));

    // Idle connections up to the limit (64) are held; the next is refused
    // with a 503 at once, and once they close the server answers again.
    let idle: Vec<TcpStream> = (0..64).map(|_| TcpStream::connect(s.addr).unwrap()).collect();
    std::thread::sleep(Duration::from_millis(300));
    let r = s.get("/api/info");
    assert_eq!(r.status, 503, "{r:?}");
    assert_eq!(r.header("retry-after"), Some("1"));
    drop(idle);
    let t = Instant::now();
    while s.get("/api/info").status != 200 {
        assert!(t.elapsed() < Duration::from_secs(10), "still refused after the idle clients left");
        std::thread::sleep(Duration::from_millis(50));
    }

    // A burst of concurrent solves: each is answered, 200 or 503 (busy).
    let addr = s.addr;
    let threads: Vec<_> = (0..16)
        .map(|k| {
            std::thread::spawn(move || {
                let probe = Server::probe(addr);
                (0..8)
                    .map(|j| probe(&format!("/api/solve?x={}&y=3&theta={}", 1 + k, j)))
                    .collect::<Vec<u16>>()
            })
        })
        .collect();
    let codes: Vec<u16> = threads.into_iter().flat_map(|t| t.join().unwrap()).collect();
    assert!(codes.iter().all(|&c| c == 200 || c == 503), "{codes:?}");
    assert!(codes.iter().filter(|&&c| c == 200).count() >= 8, "{codes:?}");
    s.check_healthy();
}

impl Server {
    /// A GET-status function for another thread (no `Server` needed there).
    fn probe(addr: SocketAddr) -> impl Fn(&str) -> u16 {
        move |target: &str| {
            let mut s = TcpStream::connect(addr).unwrap();
            s.set_read_timeout(Some(CLIENT_TIMEOUT)).unwrap();
            s.write_all(format!("GET {target} HTTP/1.1\r\n\r\n").as_bytes()).unwrap();
            let mut out = Vec::new();
            let _ = s.read_to_end(&mut out);
            Reply::parse(&out).status
        }
    }
}

/// How many requests the fuzz sends: well-formed HTTP with random methods,
/// paths, queries, headers and bodies, then raw garbage.
const FUZZ_REQUESTS: usize = 2000;
const FUZZ_GARBAGE: usize = 300;

/// Statuses a fuzzed request may get (never 500).
const ALLOWED: [u16; 11] = [200, 400, 404, 405, 408, 413, 414, 431, 501, 503, 505];

/// Headers some fuzzed requests carry.
const EXTRA_HEADERS: [&str; 5] = [
    "Connection: keep-alive\r\n",
    "Expect: 100-continue\r\n",
    "Content-Type: application/json\r\n",
    "Accept: */*\r\n",
    "X-Long: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n",
];

const NAMES: [&str; 12] =
    ["x", "y", "theta", "x0", "y0", "theta0", "units", "size", "extent", "zz", "", "x y"];

fn fuzz_value(rng: &mut Rng) -> String {
    match rng.below(14) {
        0..=3 => format!("{}", rng.uniform(-12.0, 12.0)),
        4 => format!("{:e}", rng.uniform(-1.0, 1.0) * 10f64.powi(rng.below(700) as i32 - 350)),
        5 => rng
            .pick(&["nan", "inf", "-inf", "NaN", "+Infinity", "1e309", "-0", "0x10", "1_0"])
            .to_string(),
        6 => rng
            .pick(&["", " ", "+", "%", "%zz", "%ff%fe", "%00", "%E2%82%AC", "١٢", "é", "=", "&"])
            .to_string(),
        7 => format!("{}", rng.below(700)),
        8 => rng.pick(&["model", "si", "SI", "physical", "MODEL", "x"]).to_string(),
        9 => "9".repeat(rng.below(400)),
        10 => format!("{}", rng.next()),
        11 => (0..rng.below(30))
            .map(|_| (b'!' + rng.below(94) as u8) as char)
            .collect::<String>()
            .replace(['#', ' '], "_"),
        12 => format!("{}", rng.uniform(-300.0, 300.0)),
        _ => format!("{}", rng.below(64)),
    }
}

/// Parameters a request to `path` takes, with valid values (a third of the
/// fuzz's queries start from these, some with one value then spoiled).
fn valid_params(rng: &mut Rng, path: &str) -> Vec<(String, String)> {
    let num = |rng: &mut Rng, name: &str, lo: f64, hi: f64| {
        (name.to_string(), format!("{}", rng.uniform(lo, hi)))
    };
    let mut p: Vec<(String, String)> = Vec::new();
    if path.starts_with("/api/solve") {
        p.push(num(rng, "x", -20.0, 20.0));
        p.push(num(rng, "y", -20.0, 20.0));
        p.push(num(rng, "theta", -4.0, 4.0));
    } else if path.starts_with("/api/map") {
        p.push(num(rng, "theta", -4.0, 4.0));
        p.push(("size".into(), format!("{}", rng.below(40) + 1)));
        if rng.chance(0.5) {
            p.push(num(rng, "extent", 0.1, 30.0));
        }
    } else {
        return p;
    }
    if rng.chance(0.4) {
        p.push(num(rng, "x0", -5.0, 5.0));
        p.push(num(rng, "y0", -5.0, 5.0));
        p.push(num(rng, "theta0", -4.0, 4.0));
    }
    if rng.chance(0.1) {
        p.push(("units".into(), "model".into()));
    }
    p
}

fn fuzz_query(rng: &mut Rng, path: &str) -> String {
    if rng.chance(0.35) {
        let mut p = valid_params(rng, path);
        if !p.is_empty() && rng.chance(0.3) {
            let k = rng.below(p.len());
            p[k].1 = fuzz_value(rng);
        }
        return p.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join("&");
    }
    let n = rng.below(9);
    let mut parts: Vec<String> = (0..n)
        .map(|_| {
            let name = if rng.chance(0.9) { rng.pick(&NAMES).to_string() } else { fuzz_value(rng) };
            if rng.chance(0.05) {
                name
            } else {
                format!("{name}={}", fuzz_value(rng))
            }
        })
        .collect();
    // Keep map requests small most of the time (the fuzz is about the
    // server's answers, not its speed), but try the largest sizes too.
    if rng.chance(0.7) {
        parts.push(format!("size={}", rng.below(48) + 1));
    }
    parts.join(if rng.chance(0.95) { "&" } else { "&&" })
}

/// `s` with what cannot stand in a request target (spaces, `#`, control
/// and non-ASCII characters) percent-encoded; `%` sequences are left as they
/// are, valid or not.
fn target_safe(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_graphic() && c != '#' {
            out.push(c);
        } else {
            let mut b = [0u8; 4];
            for byte in c.encode_utf8(&mut b).bytes() {
                out.push_str(&format!("%{byte:02X}"));
            }
        }
    }
    out
}

fn fuzz_path(rng: &mut Rng) -> String {
    if rng.chance(0.6) {
        return rng.pick(&["/api/solve", "/api/solve", "/api/map", "/api/info"]).to_string();
    }
    let known = [
        "/api/solve",
        "/api/map",
        "/api/info",
        "/",
        "/index.html",
        "/app.js",
        "/style.css",
        "/api/",
        "/api",
        "/../../etc/passwd",
        "/%2e%2e/Cargo.toml",
        "//",
        "/app.js/..",
        "/favicon.ico",
        "/api/solve/",
        "/API/SOLVE",
        "/api/solve;x=1",
        "/api/map%3Ftheta=0",
        "*",
    ];
    let mut p = rng.pick(&known).to_string();
    if rng.chance(0.1) {
        let k = rng.below(p.len() + 1);
        let c = (b'!' + rng.below(94) as u8) as char;
        if c != '#' && p.is_char_boundary(k) {
            p.insert(k, c);
        }
    }
    p
}

fn fuzz_body(rng: &mut Rng) -> Vec<u8> {
    match rng.below(7) {
        0 => Vec::new(),
        1 | 2 => {
            let fields: Vec<String> = (0..rng.below(8))
                .map(|_| {
                    let v = fuzz_value(rng);
                    let v = if rng.chance(0.6) && v.parse::<f64>().is_ok_and(|f| f.is_finite()) {
                        v
                    } else {
                        serde_json::to_string(&v).unwrap()
                    };
                    format!("{}: {v}", serde_json::to_string(rng.pick(&NAMES)).unwrap())
                })
                .collect();
            format!("{{{}}}", fields.join(", ")).into_bytes()
        }
        3 => rng
            .pick(&[
                &b"[1,2,3]"[..],
                b"null",
                b"{\"x\": {\"y\": [1]}}",
                b"\"x\"",
                b"{",
                b"{}}",
                b"[[[[[[[[[[[[[[",
            ])
            .to_vec(),
        4 => (0..rng.below(300)).map(|_| rng.next() as u8).collect(),
        5 => vec![b'['; rng.below(20_000)],
        _ => vec![b' '; rng.below(17_000)],
    }
}

fn check_reply(r: &Reply, what: &str, head: bool) {
    assert!(
        ALLOWED.contains(&r.status),
        "{what}: status {} ({})",
        r.status,
        String::from_utf8_lossy(&r.body)
    );
    let len: usize = r.header("content-length").expect("Content-Length").parse().unwrap();
    if !head {
        assert_eq!(r.body.len(), len, "{what}");
    }
    if r.header("content-type") == Some("application/json") && !head {
        let v: Value =
            serde_json::from_slice(&r.body).unwrap_or_else(|e| panic!("{what}: not JSON: {e}"));
        if r.status >= 400 {
            let msg =
                v["error"].as_str().unwrap_or_else(|| panic!("{what}: no error message: {v}"));
            assert!(!msg.is_empty() && !msg.contains('\n'), "{what}: {msg:?}");
        } else if let Some(t) = v.get("time") {
            assert!(t.is_number() || v.get("size").is_some(), "{what}: {v}");
        }
    }
}

#[test]
fn fuzz_never_panics_the_server() {
    let mut s = Server::start("fuzz", &[]);
    let mut rng = Rng(0xF022_5EED);
    let methods = ["GET", "GET", "GET", "POST", "POST", "HEAD"];
    let odd_methods = ["PUT", "DELETE", "OPTIONS", "PATCH", "TRACE", "get", "FOO", "CONNECT"];
    let mut counts = std::collections::BTreeMap::<u16, usize>::new();
    for k in 0..FUZZ_REQUESTS {
        let method = if rng.chance(0.85) { *rng.pick(&methods) } else { *rng.pick(&odd_methods) };
        let mut target = fuzz_path(&mut rng);
        if rng.chance(0.85) {
            target = format!("{target}?{}", target_safe(&fuzz_query(&mut rng, &target)));
        }
        let body = if method == "POST" && rng.chance(0.4) {
            // A valid JSON body (the query then left off, as POST wants).
            target = target.split('?').next().unwrap().to_string();
            let p = valid_params(&mut rng, &target);
            let fields: Vec<String> = p.iter().map(|(n, v)| format!("\"{n}\": {v}")).collect();
            format!("{{{}}}", fields.join(", ")).into_bytes()
        } else if method == "POST" || rng.chance(0.1) {
            fuzz_body(&mut rng)
        } else {
            Vec::new()
        };
        let mut req = format!("{method} {target} HTTP/1.{}\r\nHost: x\r\n", rng.below(2));
        if rng.chance(0.3) {
            let extra = *rng.pick(&EXTRA_HEADERS);
            req.push_str(extra);
        }
        if !body.is_empty() || rng.chance(0.2) {
            req.push_str(&format!("Content-Length: {}\r\n", body.len()));
        }
        req.push_str("\r\n");
        let mut bytes = req.into_bytes();
        bytes.extend_from_slice(&body);
        let what =
            format!("request {k}: {method} {}", target.chars().take(120).collect::<String>());
        let r = s.raw(&bytes);
        check_reply(&r, &what, method == "HEAD");
        *counts.entry(r.status).or_default() += 1;
    }
    for k in 0..FUZZ_GARBAGE {
        let n = rng.below(200);
        let mut bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
        if rng.chance(0.5) {
            let mut prefix = b"GET /api/solve?".to_vec();
            prefix.append(&mut bytes);
            bytes = prefix;
        }
        if rng.chance(0.7) {
            bytes.extend_from_slice(b"\r\n\r\n");
        }
        let r = s.raw(&bytes);
        // Garbage gets a well-formed error (or, cut short, nothing), never a 500.
        if r.status != 0 {
            check_reply(&r, &format!("garbage {k}"), false);
        }
    }
    eprintln!(
        "fuzz: {FUZZ_REQUESTS} requests and {FUZZ_GARBAGE} garbage ones; statuses {counts:?}"
    );
    assert!(counts.get(&200).copied().unwrap_or(0) > 50, "too few successes: {counts:?}");
    assert!(counts.get(&400).copied().unwrap_or(0) > 50, "too few refusals: {counts:?}");
    s.check_healthy();
}

#[test]
fn startup_errors_are_one_line() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    for (args, code, needle) in [
        (vec!["explore", "--port", port.as_str()], 1, "cannot listen on 127.0.0.1:"),
        (
            vec!["explore", "--port", "0", "--table", "/nonexistent.omt"],
            1,
            "cannot read table file",
        ),
        (vec!["explore", "--bind", "nowhere"], 2, "--bind"),
        (vec!["explore", "--wheel-distance", "0", "--rim-speed", "1"], 1, "wheel distance"),
    ] {
        let o = Command::new(BIN).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}
