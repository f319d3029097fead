//! The little of HTTP/1.1 (RFC 9112) the viewer's server needs: the request line and headers of
//! a `GET` or `HEAD` request, a path split from its query, `%XX` escapes decoded; and responses
//! with a length, a type and `Connection: close`. Anything else is refused with a status code.

use std::io::{self, BufRead, Write};

/// The largest request head accepted, in bytes.
pub const MAX_HEAD: usize = 16 * 1024;

/// A parsed request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    /// `GET` or `HEAD`.
    pub method: String,
    /// The path, `%XX` decoded (`/api/files`).
    pub path: String,
    /// The query's `name=value` pairs, decoded, in order.
    pub query: Vec<(String, String)>,
    /// The `Host` header, if any.
    pub host: Option<String>,
}

impl Request {
    /// The value of query parameter `name`.
    pub fn param(&self, name: &str) -> Option<&str> {
        self.query
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Why a request was refused: the status code and a reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal(pub u16, pub &'static str);

/// Decodes `%XX` escapes (and `+` as a space in queries when `plus`); `None` for a bad escape
/// or bytes that are not UTF-8.
pub fn percent_decode(s: &str, plus: bool) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'%' => {
                let hex = b.get(i + 1..i + 3)?;
                let v = u8::from_str_radix(std::str::from_utf8(hex).ok()?, 16).ok()?;
                out.push(v);
                i += 3;
            }
            b'+' if plus => {
                out.push(b' ');
                i += 1;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// Parses a request head (the request line and headers, without the final blank line).
pub fn parse_head(head: &str) -> Result<Request, Refusal> {
    let mut lines = head.split("\r\n");
    let line = lines.next().unwrap_or("");
    let mut parts = line.split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(Refusal(400, "bad request line"));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(Refusal(505, "HTTP/1.x only"));
    }
    if method != "GET" && method != "HEAD" {
        return Err(Refusal(405, "GET and HEAD only"));
    }
    if !target.starts_with('/') {
        return Err(Refusal(400, "the target must be a path"));
    }
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    let path = percent_decode(path, false).ok_or(Refusal(400, "bad escape in the path"))?;
    let mut pairs = Vec::new();
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        let k = percent_decode(k, true).ok_or(Refusal(400, "bad escape in the query"))?;
        let v = percent_decode(v, true).ok_or(Refusal(400, "bad escape in the query"))?;
        pairs.push((k, v));
    }
    let mut host = None;
    for h in lines {
        let Some((name, value)) = h.split_once(':') else {
            if h.is_empty() {
                continue;
            }
            return Err(Refusal(400, "bad header line"));
        };
        if name.eq_ignore_ascii_case("host") {
            host = Some(value.trim().to_string());
        }
    }
    Ok(Request {
        method: method.to_string(),
        path,
        query: pairs,
        host,
    })
}

/// Reads a request head from `r` (up to the blank line) and parses it.
pub fn read_request<R: BufRead>(r: &mut R) -> Result<Request, Refusal> {
    let mut head = Vec::new();
    loop {
        let mut line = Vec::new();
        let limit = (MAX_HEAD + 1 - head.len().min(MAX_HEAD)) as u64;
        let n = std::io::Read::take(&mut *r, limit)
            .read_until(b'\n', &mut line)
            .map_err(|_| Refusal(400, "could not read the request"))?;
        if n == 0 {
            return Err(Refusal(400, "the request ended early"));
        }
        if line == b"\r\n" || line == b"\n" {
            break;
        }
        head.extend_from_slice(&line);
        if head.len() > MAX_HEAD {
            return Err(Refusal(431, "request head too large"));
        }
    }
    let head = String::from_utf8(head).map_err(|_| Refusal(400, "the request is not UTF-8"))?;
    parse_head(head.trim_end_matches(['\r', '\n']))
}

/// The reason phrase of `code`.
pub fn reason(code: u16) -> &'static str {
    match code {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Error",
    }
}

/// Writes a whole response (the body left out for `HEAD`).
pub fn respond(
    w: &mut impl Write,
    code: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) -> io::Result<()> {
    write!(
        w,
        "HTTP/1.1 {code} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        reason(code),
        body.len()
    )?;
    if !head_only {
        w.write_all(body)?;
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn parses_path_query_and_host() {
        let r = parse_head(
            "GET /api/node%201?channel=_radiosity&x=a+b HTTP/1.1\r\nHost: 127.0.0.1:80\r\nAccept: */*",
        )
        .unwrap();
        assert_eq!(r.path, "/api/node 1");
        assert_eq!(r.param("channel"), Some("_radiosity"));
        assert_eq!(r.param("x"), Some("a b"));
        assert_eq!(r.host.as_deref(), Some("127.0.0.1:80"));
        assert_eq!(parse_head("POST / HTTP/1.1").unwrap_err().0, 405);
        assert_eq!(parse_head("GET http://x/ HTTP/1.1").unwrap_err().0, 400);
        assert_eq!(parse_head("GET /%zz HTTP/1.1").unwrap_err().0, 400);
        assert_eq!(parse_head("GET / SPDY/3").unwrap_err().0, 505);
        let mut big = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(MAX_HEAD));
        assert_eq!(read_request(&mut big.as_bytes()).unwrap_err().0, 431);
        big = "GET /a HTTP/1.1\r\nHost: h\r\n\r\nrest".into();
        assert_eq!(read_request(&mut big.as_bytes()).unwrap().path, "/a");
    }

    proptest! {
        #[test]
        fn any_bytes_parse_or_are_refused(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let mut r: &[u8] = &bytes;
            let _ = read_request(&mut r);
        }

        #[test]
        fn escaped_paths_decode_back(s in "[ -~]{0,40}") {
            let enc: String = s.bytes().map(|b| format!("%{b:02X}")).collect();
            prop_assert_eq!(percent_decode(&enc, false), Some(s));
        }
    }
}
