//! Request parameters of the JSON API: from a query string
//! (`x=1&y=2&theta=0.5`, percent-decoded) or from a JSON object body
//! (`{"x": 1, "y": 2, "theta": 0.5}`), checked into typed values with errors
//! that name the parameter.

use super::reply::ApiError;
use serde_json::Value;

/// At most this many parameters in one request.
pub const MAX_PARAMS: usize = 32;

/// The parameters of one request, in the order given (each name at most once).
#[derive(Debug, Default, PartialEq)]
pub struct Params {
    pairs: Vec<(String, String)>,
}

impl Params {
    /// Parse a query string (the part of the target after `?`): `name=value`
    /// pairs joined by `&`, `+` for a space, `%XX` escapes, UTF-8. Empty
    /// pieces (`a=1&&b=2`) are skipped; a name without `=` has the empty value.
    pub fn from_query(query: &str) -> Result<Params, ApiError> {
        let mut params = Params::default();
        for piece in query.split('&').filter(|p| !p.is_empty()) {
            let (name, value) = piece.split_once('=').unwrap_or((piece, ""));
            params.push(decode(name)?, decode(value)?)?;
        }
        Ok(params)
    }

    /// Parse a JSON body: one object whose values are numbers or strings.
    pub fn from_json(body: &[u8]) -> Result<Params, ApiError> {
        let v: Value = serde_json::from_slice(body)
            .map_err(|e| ApiError::bad(format!("the body is not valid JSON: {e}")))?;
        let Value::Object(map) = v else {
            return Err(ApiError::bad(
                "the body must be a JSON object of parameters, e.g. {\"x\": 1, \"y\": 2, \"theta\": 0.5}",
            ));
        };
        let mut params = Params::default();
        for (name, value) in map {
            let text = match value {
                // `{}` prints the shortest string that parses back to the same f64.
                Value::Number(n) => match n.as_f64() {
                    Some(f) => format!("{f}"),
                    None => {
                        return Err(ApiError::bad(format!("parameter '{name}' is out of range")))
                    }
                },
                Value::String(s) => s,
                _ => {
                    return Err(ApiError::bad(format!(
                        "parameter '{name}' must be a number or a string"
                    )))
                }
            };
            params.push(name, text)?;
        }
        Ok(params)
    }

    fn push(&mut self, name: String, value: String) -> Result<(), ApiError> {
        if self.pairs.len() >= MAX_PARAMS {
            return Err(ApiError::bad(format!("too many parameters (at most {MAX_PARAMS})")));
        }
        if self.pairs.iter().any(|(n, _)| *n == name) {
            return Err(ApiError::bad(format!("parameter '{}' is given twice", shown(&name))));
        }
        self.pairs.push((name, value));
        Ok(())
    }

    /// Fail on a parameter not in `known` (a typo would otherwise be ignored silently).
    pub fn check_known(&self, known: &[&str]) -> Result<(), ApiError> {
        match self.pairs.iter().find(|(n, _)| !known.contains(&n.as_str())) {
            None => Ok(()),
            Some((n, _)) if known.is_empty() => Err(ApiError::bad(format!(
                "unknown parameter '{}' (this endpoint takes none)",
                shown(n)
            ))),
            Some((n, _)) => Err(ApiError::bad(format!(
                "unknown parameter '{}' (known: {})",
                shown(n),
                known.join(", ")
            ))),
        }
    }

    /// The raw text of parameter `name`, if given.
    #[must_use]
    pub fn text(&self, name: &str) -> Option<&str> {
        self.pairs.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    /// Parameter `name` as a finite number, if given.
    pub fn number(&self, name: &str) -> Result<Option<f64>, ApiError> {
        let Some(text) = self.text(name) else { return Ok(None) };
        let t = text.trim();
        if t.is_empty() {
            return Err(ApiError::bad(format!("parameter '{name}' is empty (expected a number)")));
        }
        let v: f64 = t.parse().map_err(|_| {
            ApiError::bad(format!("parameter '{name}' is not a number ('{}')", shown(t)))
        })?;
        if !v.is_finite() {
            return Err(ApiError::bad(format!("parameter '{name}' is not a finite number ({v})")));
        }
        Ok(Some(v))
    }

    /// Parameter `name` as a non-negative integer, if given.
    pub fn integer(&self, name: &str) -> Result<Option<u32>, ApiError> {
        let Some(text) = self.text(name) else { return Ok(None) };
        let t = text.trim();
        if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
            return Err(ApiError::bad(format!(
                "parameter '{name}' is not a non-negative integer ('{}')",
                shown(t)
            )));
        }
        t.parse().map(Some).map_err(|_| ApiError::bad(format!("parameter '{name}' is too large")))
    }
}

/// At most this many characters of a client's text are repeated in a message.
const SHOWN_CHARS: usize = 40;

/// `s` cut to [`SHOWN_CHARS`] characters, for error messages.
fn shown(s: &str) -> String {
    let mut out: String = s.chars().take(SHOWN_CHARS).collect();
    if s.chars().count() > SHOWN_CHARS {
        out.push('…');
    }
    out
}

/// Percent-decode one query component (`+` is a space) into UTF-8 text.
fn decode(s: &str) -> Result<String, ApiError> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' => {
                let hex = |b: u8| (b as char).to_digit(16);
                let (Some(hi), Some(lo)) = (
                    bytes.get(i + 1).copied().and_then(hex),
                    bytes.get(i + 2).copied().and_then(hex),
                ) else {
                    return Err(ApiError::bad(
                        "malformed percent escape in the query (expected %XX with two hex digits)",
                    ));
                };
                out.push((hi * 16 + lo) as u8);
                i += 2;
            }
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8(out).map_err(|_| ApiError::bad("the query is not UTF-8 text once decoded"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_strings() {
        let p = Params::from_query("x=1.5&y=-2&&theta=%2B0.5&units=model&name+x=a+b").unwrap();
        assert_eq!(p.number("x").unwrap(), Some(1.5));
        assert_eq!(p.number("y").unwrap(), Some(-2.0));
        assert_eq!(p.number("theta").unwrap(), Some(0.5));
        assert_eq!(p.text("units"), Some("model"));
        assert_eq!(p.text("name x"), Some("a b"));
        assert_eq!(p.number("absent").unwrap(), None);
        assert!(Params::from_query("x=1&x=2").unwrap_err().message.contains("twice"));
        assert!(Params::from_query("x=%zz").unwrap_err().message.contains("percent"));
        assert!(Params::from_query("x=%4").unwrap_err().message.contains("percent"));
        assert!(Params::from_query("x=%ff").unwrap_err().message.contains("UTF-8"));
        let many: Vec<String> = (0..=MAX_PARAMS).map(|k| format!("p{k}=1")).collect();
        assert!(Params::from_query(&many.join("&")).unwrap_err().message.contains("too many"));
    }

    #[test]
    fn numbers_and_integers() {
        let p = Params::from_query("a=nan&b=inf&c=1e999&d=&e=abc&n=12&m=1.5&k=-1&big=99999999999")
            .unwrap();
        for name in ["a", "b", "c"] {
            assert!(p.number(name).unwrap_err().message.contains("finite"), "{name}");
        }
        assert!(p.number("d").unwrap_err().message.contains("empty"));
        assert!(p.number("e").unwrap_err().message.contains("not a number"));
        assert_eq!(p.integer("n").unwrap(), Some(12));
        assert!(p.integer("m").is_err());
        assert!(p.integer("k").is_err());
        assert!(p.integer("big").unwrap_err().message.contains("too large"));
    }

    #[test]
    fn json_bodies() {
        let p = Params::from_json(br#"{"x": 0.1, "y": -2, "units": "model"}"#).unwrap();
        assert_eq!(p.number("x").unwrap(), Some(0.1));
        assert_eq!(p.number("y").unwrap(), Some(-2.0));
        assert_eq!(p.text("units"), Some("model"));
        assert!(Params::from_json(b"[1, 2]").unwrap_err().message.contains("object"));
        assert!(Params::from_json(b"{\"x\": [1]}")
            .unwrap_err()
            .message
            .contains("number or a string"));
        assert!(Params::from_json(b"{\"x\": 1e400}").unwrap_err().message.contains("JSON"));
        assert!(Params::from_json(b"\xff").unwrap_err().message.contains("JSON"));
        let deep = "[".repeat(100_000);
        assert!(Params::from_json(deep.as_bytes()).is_err());
    }

    #[test]
    fn unknown_names() {
        let p = Params::from_query("x=1&zz=2").unwrap();
        assert!(p.check_known(&["x", "y"]).unwrap_err().message.contains("'zz'"));
        assert!(p.check_known(&[]).unwrap_err().message.contains("takes none"));
        assert!(Params::default().check_known(&[]).is_ok());
        let long = format!("{}=1", "n".repeat(1000));
        let msg = Params::from_query(&long).unwrap().check_known(&["x"]).unwrap_err().message;
        assert!(msg.len() < 200, "{msg}");
    }
}
