//! The page, its scripts and its styles, embedded in the binary
//! (`crates/omnisynth-cli/assets/explore/`): plain HTML, CSS and JavaScript
//! modules, no build step, nothing fetched from elsewhere.

/// One embedded file, served at exactly one path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Asset {
    /// The URL path it is served at.
    pub path: &'static str,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// Its bytes.
    pub body: &'static [u8],
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";

/// Every file the server serves outside `/api/`.
pub const ASSETS: &[Asset] = &[
    Asset {
        path: "/",
        content_type: HTML,
        body: include_bytes!("../../../assets/explore/index.html"),
    },
    Asset {
        path: "/index.html",
        content_type: HTML,
        body: include_bytes!("../../../assets/explore/index.html"),
    },
    Asset {
        path: "/style.css",
        content_type: CSS,
        body: include_bytes!("../../../assets/explore/style.css"),
    },
    Asset {
        path: "/app.js",
        content_type: JS,
        body: include_bytes!("../../../assets/explore/app.js"),
    },
    Asset {
        path: "/api.js",
        content_type: JS,
        body: include_bytes!("../../../assets/explore/api.js"),
    },
    Asset {
        path: "/map.js",
        content_type: JS,
        body: include_bytes!("../../../assets/explore/map.js"),
    },
    Asset {
        path: "/path.js",
        content_type: JS,
        body: include_bytes!("../../../assets/explore/path.js"),
    },
];

/// The asset served at exactly `path` (no decoding, no normalisation: any
/// other spelling is not found).
#[must_use]
pub fn find(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_exact() {
        assert!(find("/").is_some());
        assert!(find("/app.js").is_some());
        for p in ["", "/app.js/", "/./app.js", "//app.js", "/%61pp.js", "/../Cargo.toml", "/APP.JS"]
        {
            assert!(find(p).is_none(), "{p}");
        }
        for a in ASSETS {
            assert!(!a.body.is_empty(), "{}", a.path);
        }
    }
}
