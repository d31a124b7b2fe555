//! The ui's HTTP/1.1 server: a fixed set of worker threads, a bounded queue
//! of accepted connections, deadlines on every read and write, one request
//! per connection. It owns the sockets and the wire format (request heads
//! parsed by `httparse`); it knows nothing of routes, tokens or files: a
//! [`Handler`] decides what a request may do and answers it.
//!
//! The bounds are what a local web app needs to stay up when another local
//! user floods its port: no thread is started per connection, a connection
//! beyond the queue is answered 503 and closed at once, a client that
//! sends nothing or half a head holds a worker at most [`HEAD_DEADLINE`],
//! and a refused request's body is never read.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Longest a client may take to send a request's head (line and headers).
/// Generous, because a browser opens connections ahead of its requests and
/// may be slow to use them on a loaded machine; a connection that sent
/// nothing by then is closed without an answer (as a browser expects of an
/// idle one), one that sent part of a head is answered 408.
pub const HEAD_DEADLINE: Duration = Duration::from_secs(10);
/// Longest a client may take to send a request's body once its head came.
pub const BODY_DEADLINE: Duration = Duration::from_secs(30);
/// Longest a reply may take to be written.
pub const WRITE_DEADLINE: Duration = Duration::from_secs(10);
/// Largest request head (line and headers).
pub const MAX_HEAD: usize = 16 << 10;
/// Most headers a request may have.
pub const MAX_HEADERS: usize = 64;

/// A request's method, as far as the routes care.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// `GET` (and `HEAD`, answered as a `GET`).
    Get,
    /// `POST`.
    Post,
    /// Anything else.
    Other,
}

/// A request's line and headers, before its body is read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Head {
    /// The method.
    pub method: Method,
    /// The path, before any `?`, not decoded.
    pub path: String,
    /// The query's pairs, percent-decoded.
    pub query: Vec<(String, String)>,
    /// The headers, names in lower case, values as sent (lossy UTF-8).
    pub headers: Vec<(String, String)>,
    /// The body's length (`Content-Length`; 0 without one).
    pub content_length: u64,
}

impl Head {
    /// The first header named `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The first query value of `key`.
    pub fn query(&self, key: &str) -> Option<&str> {
        self.query
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// An answer: status, content type and body. Every reply closes its
/// connection and is never cached.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reply {
    /// The HTTP status.
    pub status: u16,
    /// The `Content-Type`.
    pub kind: &'static str,
    /// The body.
    pub body: Vec<u8>,
}

impl Reply {
    /// A reply of `status` with `body` of type `kind`.
    pub fn new(status: u16, kind: &'static str, body: impl Into<Vec<u8>>) -> Reply {
        Reply {
            status,
            kind,
            body: body.into(),
        }
    }

    /// Plain text.
    pub fn text(status: u16, body: impl Into<Vec<u8>>) -> Reply {
        Reply::new(status, "text/plain; charset=utf-8", body)
    }

    /// The bytes on the wire.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = format!(
            "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
            self.status,
            reason(self.status),
            self.kind,
            self.body.len()
        )
        .into_bytes();
        out.extend_from_slice(&self.body);
        out
    }
}

/// What the server asks of the routes.
pub trait Handler: Send + Sync + 'static {
    /// Called once the head is read: `Some(reply)` refuses the request
    /// without reading its body (a missing token, a body too large).
    fn admit(&self, head: &Head) -> Option<Reply>;
    /// Answers an admitted request with its whole body.
    fn answer(&self, head: Head, body: Vec<u8>) -> Reply;
}

/// Why a head could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum HeadError {
    /// Not HTTP/1.x, or malformed (400).
    Malformed(String),
    /// Longer than [`MAX_HEAD`] or with more than [`MAX_HEADERS`] (431).
    TooLarge,
    /// A body sent chunked: only `Content-Length` is taken (411).
    Chunked,
}

impl HeadError {
    fn reply(&self) -> Reply {
        match self {
            HeadError::Malformed(m) => Reply::text(400, format!("bad request: {m}\n")),
            HeadError::TooLarge => Reply::text(
                431,
                format!("request head larger than {MAX_HEAD} bytes or {MAX_HEADERS} headers\n"),
            ),
            HeadError::Chunked => {
                Reply::text(411, "send the body with a Content-Length, not chunked\n")
            }
        }
    }
}

/// Reads a head from the start of `buf`: `Ok(None)` while it is incomplete,
/// else the head and the number of bytes it took. Total on any bytes.
pub fn parse_head(buf: &[u8]) -> Result<Option<(Head, usize)>, HeadError> {
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut req = httparse::Request::new(&mut headers);
    let len = match req.parse(buf) {
        Ok(httparse::Status::Complete(n)) => n,
        Ok(httparse::Status::Partial) if buf.len() > MAX_HEAD => return Err(HeadError::TooLarge),
        Ok(httparse::Status::Partial) => return Ok(None),
        Err(httparse::Error::TooManyHeaders) => return Err(HeadError::TooLarge),
        Err(e) => return Err(HeadError::Malformed(e.to_string())),
    };
    if len > MAX_HEAD {
        return Err(HeadError::TooLarge);
    }
    let method = match req.method {
        Some("GET") | Some("HEAD") => Method::Get,
        Some("POST") => Method::Post,
        _ => Method::Other,
    };
    let target = req.path.unwrap_or("/");
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    let headers: Vec<(String, String)> = req
        .headers
        .iter()
        .map(|h| {
            (
                h.name.to_ascii_lowercase(),
                String::from_utf8_lossy(h.value).trim().to_string(),
            )
        })
        .collect();
    let mut content_length = None;
    for (k, v) in &headers {
        match k.as_str() {
            "transfer-encoding" => return Err(HeadError::Chunked),
            "content-length" => {
                let n: u64 = v
                    .parse()
                    .map_err(|_| HeadError::Malformed(format!("Content-Length `{v}`")))?;
                if content_length.is_some_and(|m| m != n) {
                    return Err(HeadError::Malformed("two Content-Lengths".into()));
                }
                content_length = Some(n);
            }
            _ => {}
        }
    }
    Ok(Some((
        Head {
            method,
            path: path.to_string(),
            query: parse_query(query),
            headers,
            content_length: content_length.unwrap_or(0),
        },
        len,
    )))
}

/// Serves `listener` with `workers` threads and `waiting` queued
/// connections until `stop` is set (checked every 50 ms). Returns once the
/// listener is closed; a worker in the middle of a request finishes it
/// within the deadlines.
pub fn serve<H: Handler>(
    listener: &TcpListener,
    handler: Arc<H>,
    workers: usize,
    waiting: usize,
    stop: &AtomicBool,
) -> std::io::Result<()> {
    listener.set_nonblocking(true)?;
    let (tx, rx): (SyncSender<TcpStream>, Receiver<TcpStream>) =
        std::sync::mpsc::sync_channel(waiting);
    let rx = Arc::new(Mutex::new(rx));
    for k in 0..workers {
        let (handler, rx) = (Arc::clone(&handler), Arc::clone(&rx));
        std::thread::Builder::new()
            .name(format!("essaim-ui-{k}"))
            .spawn(move || {
                loop {
                    // The lock is held only to take a connection.
                    let next = rx.lock().unwrap_or_else(|e| e.into_inner()).recv();
                    match next {
                        Ok(stream) => connection(&*handler, stream),
                        Err(_) => return, // the server stopped
                    }
                }
            })?;
    }
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, _)) => {
                if let Err(TrySendError::Full(s)) = tx.try_send(stream) {
                    refuse(s);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(20))
            }
            // Out of file descriptors, a connection reset before it was
            // taken: the next accept may work, the listener stays.
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    Ok(())
}

/// The queue is full: 503 without reading, written only if the socket
/// takes it at once.
fn refuse(mut s: TcpStream) {
    let _ = s.set_nonblocking(true);
    let _ = s.write_all(&Reply::text(503, "essaim ui: busy, try again\n").to_bytes());
    let _ = s.shutdown(std::net::Shutdown::Both);
}

/// One request on one connection, then the connection is closed.
fn connection<H: Handler>(handler: &H, mut s: TcpStream) {
    let _ = s.set_nonblocking(false);
    let _ = s.set_write_timeout(Some(WRITE_DEADLINE));
    let reply = match read_request(handler, &mut s) {
        Ok(r) | Err(Some(r)) => r,
        Err(None) => return, // the client left or was too slow to send a head
    };
    let _ = s.write_all(&reply.to_bytes());
    let _ = s.flush();
    let _ = s.shutdown(std::net::Shutdown::Write);
}

/// The reply to the request on `s`; `Err(Some)` a refusal, `Err(None)` no
/// reply at all.
fn read_request<H: Handler>(handler: &H, s: &mut TcpStream) -> Result<Reply, Option<Reply>> {
    let start = Instant::now();
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 4096];
    let (head, used) = loop {
        match parse_head(&buf) {
            Ok(Some(h)) => break h,
            Ok(None) => {}
            Err(e) => return Err(Some(e.reply())),
        }
        let n = read_by(s, &mut chunk, start + HEAD_DEADLINE).ok_or_else(|| {
            if buf.is_empty() {
                return None;
            }
            Some(Reply::text(
                408,
                format!(
                    "no whole request head within {} s\n",
                    HEAD_DEADLINE.as_secs()
                ),
            ))
        })?;
        if n == 0 {
            return Err(None);
        }
        buf.extend_from_slice(&chunk[..n]);
    };
    if let Some(refused) = handler.admit(&head) {
        return Err(Some(refused));
    }
    let want = head.content_length as usize;
    let mut body = buf.split_off(used);
    body.truncate(want);
    let deadline = Instant::now() + BODY_DEADLINE;
    while body.len() < want {
        let room = (want - body.len()).min(chunk.len());
        match read_by(s, &mut chunk[..room], deadline) {
            Some(0) | None => {
                return Err(Some(Reply::text(
                    408,
                    format!(
                        "the body ended after {} of {want} bytes or took longer than {} s\n",
                        body.len(),
                        BODY_DEADLINE.as_secs()
                    ),
                )));
            }
            Some(n) => body.extend_from_slice(&chunk[..n]),
        }
    }
    Ok(handler.answer(head, body))
}

/// One read that ends by `deadline`: `None` once it passed or on an error.
fn read_by(s: &mut TcpStream, buf: &mut [u8], deadline: Instant) -> Option<usize> {
    loop {
        let left = deadline.checked_duration_since(Instant::now())?;
        if left.is_zero() {
            return None;
        }
        let _ = s.set_read_timeout(Some(left));
        match s.read(buf) {
            Ok(n) => return Some(n),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => return None,
        }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        204 => "No Content",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        408 => "Request Timeout",
        409 => "Conflict",
        411 => "Length Required",
        413 => "Payload Too Large",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        _ => "Internal Server Error",
    }
}

/// `a=1&b=x%20y` as pairs, percent-decoded.
pub fn parse_query(q: &str) -> Vec<(String, String)> {
    q.split('&')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let (k, v) = p.split_once('=').unwrap_or((p, ""));
            (decode(k), decode(v))
        })
        .collect()
}

fn decode(s: &str) -> String {
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < b.len() => match (hex(b[i + 1]), hex(b[i + 2])) {
                (Some(h), Some(l)) => {
                    out.push(h * 16 + l);
                    i += 2;
                }
                _ => out.push(b'%'),
            },
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_are_decoded() {
        assert_eq!(
            parse_query("path=maps%2Fa%20b.map&count=3&x"),
            vec![
                ("path".to_string(), "maps/a b.map".to_string()),
                ("count".to_string(), "3".to_string()),
                ("x".to_string(), String::new()),
            ]
        );
        assert_eq!(decode("100%"), "100%");
        assert_eq!(decode("%4"), "%4");
        assert_eq!(decode("%zz"), "%zz");
        assert_eq!(decode("%41%42"), "AB");
    }

    #[test]
    fn heads_are_read_whole_and_bounded() {
        let req = b"POST /api/save?to=a%20b.ron HTTP/1.1\r\nHost: x\r\nX-Essaim-Token: t\r\nContent-Length: 3\r\n\r\nabc";
        let (head, used) = parse_head(req).unwrap().unwrap();
        assert_eq!(used, req.len() - 3);
        assert_eq!(head.method, Method::Post);
        assert_eq!(head.path, "/api/save");
        assert_eq!(head.query("to"), Some("a b.ron"));
        assert_eq!(head.header("x-essaim-token"), Some("t"));
        assert_eq!(head.content_length, 3);
        for cut in 0..used {
            assert_eq!(parse_head(&req[..cut]), Ok(None), "cut at {cut}");
        }
        let long = format!("GET / HTTP/1.1\r\nX: {}\r\n", "a".repeat(MAX_HEAD));
        assert_eq!(parse_head(long.as_bytes()), Err(HeadError::TooLarge));
        let many: String = (0..=MAX_HEADERS).map(|k| format!("H{k}: v\r\n")).collect();
        assert_eq!(
            parse_head(format!("GET / HTTP/1.1\r\n{many}\r\n").as_bytes()),
            Err(HeadError::TooLarge)
        );
        assert_eq!(
            parse_head(b"POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n"),
            Err(HeadError::Chunked)
        );
        assert!(matches!(
            parse_head(b"POST / HTTP/1.1\r\nContent-Length: -1\r\n\r\n"),
            Err(HeadError::Malformed(_))
        ));
        assert!(matches!(
            parse_head(b"POST / HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n"),
            Err(HeadError::Malformed(_))
        ));
        assert!(matches!(
            parse_head(b"\x16\x03\x01 junk\r\n\r\n"),
            Err(HeadError::Malformed(_))
        ));
    }
}
