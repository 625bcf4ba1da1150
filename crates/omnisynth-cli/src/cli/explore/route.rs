//! Routing: a parsed request to a [`Reply`]. The page and its scripts come
//! from the assets embedded in the binary (exact paths only: nothing on disk
//! is ever served), `/api/*` from [`super::api`]. [`respond`] never panics:
//! a handler that does is answered with a 500 and the server goes on.

use super::api;
use super::assets;
use super::params::Params;
use super::reply::{status, ApiError, Reply};
use super::State;
use std::borrow::Cow;
use std::panic::{self, AssertUnwindSafe};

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
