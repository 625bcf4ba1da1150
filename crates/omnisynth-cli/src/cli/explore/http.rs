//! A small HTTP/1.1 server on `std::net`, with every resource bounded:
//! requests are parsed by `httparse` (hyper's parser), one request per
//! connection (`Connection: close`), at most [`Limits::max_connections`]
//! connections at once (more are answered 503 at once), the request head and
//! body capped in bytes ([`Limits::max_head_bytes`],
//! [`Limits::max_body_bytes`]; a larger declared `Content-Length` is refused
//! before any of the body is read), and the whole request read within
//! [`Limits::request_deadline`]. Each connection runs on its own thread.
//!
//! (tiny_http 0.12 was the first choice; a single request declaring a huge
//! `Content-Length` aborts a tiny_http server, which allocates the declared
//! remainder of an unread body when the request is dropped, and it bounds
//! neither the request head nor the number of connections.)

use super::reply::{status, Reply};
use super::route::{self, Request};
use super::{Limits, State};
use std::io::{self, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// At most this many header fields in a request.
pub const MAX_HEADERS: usize = 64;

/// How long to wait after an accept error (e.g. out of file descriptors)
/// before accepting again.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);

/// After answering, read (and drop) at most this much of what the client
/// still sends, for at most [`LINGER`], so that closing does not reset the
/// connection before the client has read the answer.
const LINGER_BYTES: usize = 64 * 1024;

/// See [`LINGER_BYTES`].
const LINGER: Duration = Duration::from_millis(200);

/// Serve connections from `listener` until the process ends.
pub fn serve(listener: TcpListener, state: Arc<State>) {
    let open = Arc::new(AtomicUsize::new(0));
    loop {
        let stream = match listener.accept() {
            Ok((s, _)) => s,
            Err(_) => {
                std::thread::sleep(ACCEPT_BACKOFF);
                continue;
            }
        };
        if open.fetch_add(1, Ordering::SeqCst) >= state.limits.max_connections {
            open.fetch_sub(1, Ordering::SeqCst);
            refuse(stream);
            continue;
        }
        let slot = Slot(Arc::clone(&open));
        let st = Arc::clone(&state);
        // A failed spawn drops the closure, and with it the slot and the stream.
        let _ = std::thread::Builder::new().name("explore-http".into()).spawn(move || {
            let _slot = slot;
            serve_connection(stream, &st);
        });
    }
}

/// One open connection, counted in the server's total while it lives.
struct Slot(Arc<AtomicUsize>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Answer a connection over the limit with a 503, without reading its request.
fn refuse(mut stream: TcpStream) {
    let _ = stream.set_write_timeout(Some(LINGER));
    let mut r =
        Reply::error(status::SERVICE_UNAVAILABLE, "busy: too many open connections; retry shortly");
    r.headers.push(("Retry-After", "1".into()));
    let _ = write_reply(&mut stream, &r, false);
    let _ = stream.shutdown(Shutdown::Both);
}

/// Read one request, answer it, close.
fn serve_connection(mut stream: TcpStream, state: &State) {
    let lim = &state.limits;
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(lim.io_timeout));
    let _ = stream.set_write_timeout(Some(lim.io_timeout));
    let (reply, head_only) = match read_request(&mut stream, lim) {
        Ok(Some(req)) => (route::respond(state, &req), req.method == "HEAD"),
        Ok(None) => return,
        Err(reply) => (reply, false),
    };
    if write_reply(&mut stream, &reply, head_only).is_ok() {
        let _ = stream.shutdown(Shutdown::Write);
        linger(&mut stream);
    }
}

/// Read what the client still sends (bounded in bytes and time) and drop it.
fn linger(stream: &mut TcpStream) {
    let _ = stream.set_read_timeout(Some(LINGER));
    let deadline = Instant::now() + LINGER;
    let mut buf = [0u8; 4096];
    let mut left = LINGER_BYTES;
    while left > 0 && Instant::now() < deadline {
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => left = left.saturating_sub(n),
        }
    }
}

/// An error reply for a request that could not be read.
fn refused(code: u16, message: &str) -> Reply {
    Reply::error(code, message)
}

/// Whether a request line that httparse refused for its version is
/// well-formed but for another HTTP version (`GET / HTTP/2.0`), rather than
/// malformed (a space or a non-ASCII byte in the target also ends up there).
fn names_other_version(buf: &[u8]) -> bool {
    let line = buf.split(|&b| b == b'\n').next().unwrap_or(&[]);
    let words: Vec<&[u8]> = line.split(|&b| b == b' ').filter(|w| !w.is_empty()).collect();
    match words[..] {
        [_, _, v] => {
            let v = v.strip_suffix(b"\r").unwrap_or(v);
            v.len() == 8
                && v.starts_with(b"HTTP/")
                && v[5].is_ascii_digit()
                && v[6] == b'.'
                && v[7].is_ascii_digit()
        }
        _ => false,
    }
}

/// The reply to a request head over [`Limits::max_head_bytes`].
fn head_too_large(lim: &Limits) -> Reply {
    refused(
        status::HEADERS_TOO_LARGE,
        &format!("the request line and headers are over {} bytes", lim.max_head_bytes),
    )
}

/// Read one request: its head (parsed by httparse) and its body.
/// `Ok(None)` when the client closed, or went quiet, before sending anything.
fn read_request(stream: &mut TcpStream, lim: &Limits) -> Result<Option<Request>, Reply> {
    let deadline = Instant::now() + lim.request_deadline;
    let mut buf: Vec<u8> = Vec::with_capacity(2048);
    let mut chunk = [0u8; 4096];
    let head_len = loop {
        if !buf.is_empty() {
            let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
            match httparse::Request::new(&mut headers).parse(&buf) {
                Ok(httparse::Status::Complete(n)) if n <= lim.max_head_bytes => break n,
                Ok(httparse::Status::Complete(_)) => return Err(head_too_large(lim)),
                Ok(httparse::Status::Partial) => {}
                Err(httparse::Error::TooManyHeaders) => {
                    return Err(refused(
                        status::HEADERS_TOO_LARGE,
                        &format!("more than {MAX_HEADERS} header fields"),
                    ))
                }
                Err(httparse::Error::Version) if names_other_version(&buf) => {
                    return Err(refused(
                        status::VERSION_NOT_SUPPORTED,
                        "only HTTP/1.0 and HTTP/1.1 are served",
                    ))
                }
                Err(e) => {
                    return Err(refused(status::BAD_REQUEST, &format!("malformed request: {e}")))
                }
            }
        }
        if buf.len() > lim.max_head_bytes {
            return Err(head_too_large(lim));
        }
        match read_some(stream, &mut chunk, deadline) {
            Ok(0) if buf.is_empty() => return Ok(None),
            Ok(0) => {
                return Err(refused(
                    status::BAD_REQUEST,
                    "the connection ended inside the request head",
                ))
            }
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
            Err(_) if buf.is_empty() => return Ok(None),
            Err(_) => {
                return Err(refused(
                    status::REQUEST_TIMEOUT,
                    "the request head did not arrive in time",
                ))
            }
        }
    };
    // Parse again to borrow the fields (the loop's parse borrowed a local array).
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut parsed = httparse::Request::new(&mut headers);
    if !matches!(parsed.parse(&buf[..head_len]), Ok(httparse::Status::Complete(_))) {
        return Err(refused(status::BAD_REQUEST, "malformed request"));
    }
    let method = parsed.method.unwrap_or("").to_string();
    let target = parsed.path.unwrap_or("").to_string();
    let mut length: Option<u64> = None;
    for h in parsed.headers.iter() {
        if h.name.eq_ignore_ascii_case("transfer-encoding") {
            return Err(refused(
                status::NOT_IMPLEMENTED,
                "Transfer-Encoding is not supported: send the body with a Content-Length",
            ));
        }
        if h.name.eq_ignore_ascii_case("content-length") {
            let text = std::str::from_utf8(h.value).unwrap_or("").trim();
            let n: u64 = if !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit()) {
                text.parse().unwrap_or(u64::MAX)
            } else {
                return Err(refused(status::BAD_REQUEST, "Content-Length is not a number"));
            };
            if length.is_some_and(|l| l != n) {
                return Err(refused(status::BAD_REQUEST, "conflicting Content-Length headers"));
            }
            length = Some(n);
        }
    }
    let length = length.unwrap_or(0);
    if length > lim.max_body_bytes as u64 {
        return Err(refused(
            status::PAYLOAD_TOO_LARGE,
            &format!("the body is {length} bytes (at most {})", lim.max_body_bytes),
        ));
    }
    let length = length as usize;
    let mut body: Vec<u8> = buf[head_len..].iter().copied().take(length).collect();
    while body.len() < length {
        let want = (length - body.len()).min(chunk.len());
        match read_some(stream, &mut chunk[..want], deadline) {
            Ok(0) => {
                return Err(refused(status::BAD_REQUEST, "the connection ended inside the body"))
            }
            Ok(n) => body.extend_from_slice(&chunk[..n]),
            Err(_) => {
                return Err(refused(status::REQUEST_TIMEOUT, "the body did not arrive in time"))
            }
        }
    }
    Ok(Some(Request { method, target, body }))
}

/// One read, failing with `TimedOut` once `deadline` has passed (each read
/// also has the socket's own timeout).
fn read_some(stream: &mut TcpStream, buf: &mut [u8], deadline: Instant) -> io::Result<usize> {
    if Instant::now() >= deadline {
        return Err(io::ErrorKind::TimedOut.into());
    }
    loop {
        match stream.read(buf) {
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            other => return other,
        }
    }
}

/// The security headers of every reply: no sniffing, and a page that may
/// load nothing but this server's own files.
const SECURITY_HEADERS: &str = "X-Content-Type-Options: nosniff\r\n\
Content-Security-Policy: default-src 'self'; img-src 'self' data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'\r\n\
Referrer-Policy: no-referrer\r\n";

/// Write `reply` (without its body for HEAD).
fn write_reply(stream: &mut TcpStream, reply: &Reply, head_only: bool) -> io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\nCache-Control: {}\r\n{SECURITY_HEADERS}",
        reply.status,
        status::reason(reply.status),
        reply.content_type,
        reply.body.len(),
        if reply.cacheable { "no-cache" } else { "no-store" },
    );
    for (name, value) in &reply.headers {
        head.push_str(name);
        head.push_str(": ");
        head.push_str(value);
        head.push_str("\r\n");
    }
    head.push_str("\r\n");
    let mut out = head.into_bytes();
    if !head_only {
        out.extend_from_slice(&reply.body);
    }
    stream.write_all(&out)?;
    stream.flush()
}
