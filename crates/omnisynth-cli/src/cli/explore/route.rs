//! Routing: a parsed request to a [`Reply`]. The page and its scripts come
//! from the assets embedded in the binary (exact paths only: nothing on disk
//! is ever served), `/api/*` from [`super::api`]. [`respond`] never panics:
//! a handler that does is answered with a 500 and the server goes on.

use super::api::{self, ApiError};
use super::assets;
use super::params::Params;
use super::State;
use serde::Serialize;
use std::borrow::Cow;
use std::panic::{self, AssertUnwindSafe};

/// The HTTP status codes the server sends.
pub mod status {
    /// Success.
    pub const OK: u16 = 200;
    /// A bad parameter, query, body or request.
    pub const BAD_REQUEST: u16 = 400;
    /// No such page or endpoint.
    pub const NOT_FOUND: u16 = 404;
    /// The path exists, but not for this method.
    pub const METHOD_NOT_ALLOWED: u16 = 405;
    /// The client was too slow sending its request.
    pub const REQUEST_TIMEOUT: u16 = 408;
    /// The body is over the limit.
    pub const PAYLOAD_TOO_LARGE: u16 = 413;
    /// The request target (path and query) is over the limit.
    pub const URI_TOO_LONG: u16 = 414;
    /// Valid parameters, but the solver found no trajectory.
    pub const UNPROCESSABLE: u16 = 422;
    /// The request's head (line and headers) is over the limit.
    pub const HEADERS_TOO_LARGE: u16 = 431;
    /// A handler failed (a bug): the request is answered, the server goes on.
    pub const INTERNAL_ERROR: u16 = 500;
    /// A request feature the server does not implement (chunked bodies).
    pub const NOT_IMPLEMENTED: u16 = 501;
    /// All permits of a computation, or all connections, are in use.
    pub const SERVICE_UNAVAILABLE: u16 = 503;
    /// Not HTTP/1.x.
    pub const VERSION_NOT_SUPPORTED: u16 = 505;

    /// The reason phrase of a status line.
    #[must_use]
    pub fn reason(code: u16) -> &'static str {
        match code {
            OK => "OK",
            BAD_REQUEST => "Bad Request",
            NOT_FOUND => "Not Found",
            METHOD_NOT_ALLOWED => "Method Not Allowed",
            REQUEST_TIMEOUT => "Request Timeout",
            PAYLOAD_TOO_LARGE => "Payload Too Large",
            URI_TOO_LONG => "URI Too Long",
            UNPROCESSABLE => "Unprocessable Content",
            HEADERS_TOO_LARGE => "Request Header Fields Too Large",
            INTERNAL_ERROR => "Internal Server Error",
            NOT_IMPLEMENTED => "Not Implemented",
            SERVICE_UNAVAILABLE => "Service Unavailable",
            VERSION_NOT_SUPPORTED => "HTTP Version Not Supported",
            _ => "Unknown",
        }
    }
}

/// A request as the router sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    /// The method, as sent (`GET`, `POST`, …).
    pub method: String,
    /// The request target: the path and, after `?`, the query.
    pub target: String,
    /// The body (empty without one).
    pub body: Vec<u8>,
}

/// An answer: status, content type, body and extra headers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reply {
    /// The HTTP status code.
    pub status: u16,
    /// The `Content-Type`.
    pub content_type: &'static str,
    /// The body.
    pub body: Cow<'static, [u8]>,
    /// Headers besides the ones every reply has.
    pub headers: Vec<(&'static str, String)>,
    /// Whether the body may be cached (the embedded assets, revalidated) or
    /// not (API answers and errors).
    pub cacheable: bool,
}

/// The content type of JSON replies.
pub const JSON: &str = "application/json";

impl Reply {
    /// `value` as a JSON body.
    #[must_use]
    pub fn json(status: u16, value: &impl Serialize) -> Reply {
        // Serialising a `Value` or a plain struct of numbers and strings cannot fail.
        let body = serde_json::to_vec(value).unwrap_or_else(|_| b"{}".to_vec());
        Reply {
            status,
            content_type: JSON,
            body: body.into(),
            headers: Vec::new(),
            cacheable: false,
        }
    }

    /// `{"error": message}` with `status`.
    #[must_use]
    pub fn error(status: u16, message: &str) -> Reply {
        Reply::json(status, &serde_json::json!({ "error": crate::cli::one_line(message) }))
    }

    /// 405 with the methods the path takes.
    #[must_use]
    pub fn method_not_allowed(method: &str, allow: &'static str) -> Reply {
        let shown: String = method.chars().take(20).collect();
        let mut r = Reply::error(
            status::METHOD_NOT_ALLOWED,
            &format!("method {shown} is not allowed here (allowed: {allow})"),
        );
        r.headers.push(("Allow", allow.into()));
        r
    }
}

/// Answer `req`; a panic in a handler becomes a 500 reply (the last line of
/// defence: handlers validate their input and return errors).
pub fn respond(state: &State, req: &Request) -> Reply {
    panic::catch_unwind(AssertUnwindSafe(|| route(state, req))).unwrap_or_else(|_| {
        Reply::error(
            status::INTERNAL_ERROR,
            "internal error: the handler failed on this request (a bug; please report the request)",
        )
    })
}

/// The methods of the API's computing endpoints.
const API_METHODS: &str = "GET, HEAD, POST";

/// The methods of the pages and `/api/info`.
const READ_METHODS: &str = "GET, HEAD";

fn route(state: &State, req: &Request) -> Reply {
    let max = state.limits.max_target_bytes;
    if req.target.len() > max {
        return Reply::error(
            status::URI_TOO_LONG,
            &format!("the request target is {} bytes (at most {max})", req.target.len()),
        );
    }
    let (path, query) = match req.target.split_once('?') {
        Some((p, q)) => (p, Some(q)),
        None => (req.target.as_str(), None),
    };
    let method = req.method.as_str();
    let read = matches!(method, "GET" | "HEAD");
    match path {
        "/api/info" => {
            if !read {
                return Reply::method_not_allowed(method, READ_METHODS);
            }
            match Params::from_query(query.unwrap_or("")).and_then(|p| p.check_known(&[])) {
                Ok(()) => api::info(state),
                Err(e) => e.into_reply(),
            }
        }
        "/api/solve" => call(state, req, query, api::solve),
        "/api/map" => call(state, req, query, api::map),
        p if p == "/api" || p.starts_with("/api/") => Reply::error(
            status::NOT_FOUND,
            "no such API endpoint (there are /api/info, /api/solve and /api/map)",
        ),
        p => match assets::find(p) {
            Some(_) if !read => Reply::method_not_allowed(method, READ_METHODS),
            Some(a) => Reply {
                status: status::OK,
                content_type: a.content_type,
                body: Cow::Borrowed(a.body),
                headers: Vec::new(),
                cacheable: true,
            },
            None => Reply {
                status: status::NOT_FOUND,
                content_type: "text/plain; charset=utf-8",
                body: Cow::Borrowed(b"not found\n"),
                headers: Vec::new(),
                cacheable: false,
            },
        },
    }
}

/// A computing endpoint: parameters from the query (GET, HEAD) or from a
/// JSON body (POST, with no query), then the handler.
fn call(
    state: &State,
    req: &Request,
    query: Option<&str>,
    handler: fn(&State, &Params) -> Result<Reply, ApiError>,
) -> Reply {
    let params = match req.method.as_str() {
        "GET" | "HEAD" => Params::from_query(query.unwrap_or("")),
        "POST" if query.is_some_and(|q| !q.is_empty()) => Err(ApiError::bad(
            "send the parameters either in the query (GET) or as a JSON body (POST), not both",
        )),
        "POST" => Params::from_json(&req.body),
        m => return Reply::method_not_allowed(m, API_METHODS),
    };
    match params.and_then(|p| handler(state, &p)) {
        Ok(r) => r,
        Err(e) => e.into_reply(),
    }
}
