//! What the server answers: the HTTP status codes, a [`Reply`], and the
//! [`ApiError`] every handler and parameter check returns.

use serde::Serialize;
use std::borrow::Cow;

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

/// A request the API does not answer with a result: the HTTP status and a
/// one-line message (sent as `{"error": message}`).
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// The HTTP status: 400 bad parameter, 422 no trajectory, 503 busy.
    pub status: u16,
    /// What is wrong, naming the parameter.
    pub message: String,
}

impl ApiError {
    /// A bad parameter (400).
    pub fn bad(message: impl Into<String>) -> ApiError {
        ApiError { status: status::BAD_REQUEST, message: message.into() }
    }

    /// All permits of a computation are in use (503; the client retries).
    pub fn busy(what: &str, permits: usize) -> ApiError {
        ApiError {
            status: status::SERVICE_UNAVAILABLE,
            message: format!("busy: {permits} {what} are running already; retry shortly"),
        }
    }

    /// The answer as a reply: `{"error": message}` with the status.
    #[must_use]
    pub fn into_reply(self) -> Reply {
        let mut r = Reply::error(self.status, &self.message);
        if self.status == status::SERVICE_UNAVAILABLE {
            r.headers.push(("Retry-After", "1".into()));
        }
        r
    }
}
