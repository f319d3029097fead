//! The interactive viewer's HTTP server: std's TCP listener on `127.0.0.1` only, a thread per
//! connection (at most [`MAX_CONNECTIONS`] at once; browsers open idle connections ahead of
//! need, which must not hold up the others), one request per connection. It answers what
//! [`crate::api`] lists and nothing else; requests whose `Host` is not the loopback address (a
//! web page elsewhere rebinding a name to 127.0.0.1) and peers that are not loopback are
//! refused. Ctrl-C ends the process, and with it the server.

use crate::api::{Served, ServedFile};
use crate::error::ViewerError;
use crate::http::{read_request, respond, Refusal};
use crate::lod::{LodSettings, Octree};
use crate::settings::ViewSettings;
use std::io::{BufReader, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::Duration;
use umbra_pointcloud::{CloudStats, PointCloud};

/// Connections served at once; more are answered `503` at once.
pub const MAX_CONNECTIONS: usize = 256;

/// How long a connection may take to send its request.
pub const READ_TIMEOUT: Duration = Duration::from_secs(10);

/// A running server.
#[derive(Debug)]
pub struct ServerHandle {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    accept: Option<thread::JoinHandle<()>>,
}

impl ServerHandle {
    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Stops accepting and waits for the accepting thread.
    pub fn stop(mut self) {
        self.stop.store(true, Ordering::SeqCst);
        let _ = TcpStream::connect(self.addr);
        if let Some(t) = self.accept.take() {
            let _ = t.join();
        }
    }
}

/// The files with their octrees, for serving; a file that could not be read keeps its error.
pub fn prepare(
    names: Vec<String>,
    clouds: Vec<Result<PointCloud, String>>,
    settings: ViewSettings,
) -> Served {
    let lod = LodSettings::default();
    let files = names
        .into_iter()
        .zip(clouds)
        .map(|(name, cloud)| ServedFile {
            name,
            cloud: cloud.map(|c| {
                let t = Octree::build(&c, &lod);
                let s = CloudStats::compute(&c);
                (c, t, s)
            }),
        })
        .collect();
    Served { files, settings }
}

fn host_ok(host: Option<&str>, port: u16) -> bool {
    let Some(h) = host else { return true };
    let Some((name, p)) = h.rsplit_once(':') else {
        return matches!(h, "127.0.0.1" | "localhost") && port == 80;
    };
    matches!(name, "127.0.0.1" | "localhost") && p.parse() == Ok(port)
}

fn answer(served: &Served, stream: TcpStream, port: u16) {
    let _ = stream.set_read_timeout(Some(READ_TIMEOUT));
    let _ = stream.set_write_timeout(Some(READ_TIMEOUT));
    let loopback = stream.peer_addr().map(|a| a.ip().is_loopback()).unwrap_or(false);
    let Ok(read) = stream.try_clone() else { return };
    let mut w = std::io::BufWriter::new(stream);
    let text = "text/plain; charset=utf-8";
    let req = read_request(&mut BufReader::new(read));
    let _ = match req {
        _ if !loopback => respond(&mut w, 403, text, b"loopback only\n", false),
        Err(Refusal(code, why)) => respond(&mut w, code, text, format!("{why}\n").as_bytes(), false),
        Ok(r) if !host_ok(r.host.as_deref(), port) => respond(&mut w, 403, text, b"bad Host\n", false),
        Ok(r) => {
            let (code, ty, body) = served.reply(&r.path, &r.query);
            respond(&mut w, code, ty, &body, r.method == "HEAD")
        }
    };
    let _ = w.flush();
}

/// Starts serving `served` on `127.0.0.1:port` (0: a free port).
pub fn start(served: Served, port: u16) -> Result<ServerHandle, ViewerError> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, port))
        .map_err(|e| ViewerError::Server(format!("cannot listen on 127.0.0.1:{port}: {e}")))?;
    let addr = listener
        .local_addr()
        .map_err(|e| ViewerError::Server(format!("no local address: {e}")))?;
    let served = Arc::new(served);
    let open = Arc::new(AtomicUsize::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let stopping = stop.clone();
    let accept = thread::spawn(move || {
        for stream in listener.incoming() {
            if stopping.load(Ordering::SeqCst) {
                return;
            }
            let Ok(mut s) = stream else { continue };
            if open.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
                open.fetch_sub(1, Ordering::SeqCst);
                let _ = respond(&mut s, 503, "text/plain", b"busy\n", false);
                continue;
            }
            let (served, done) = (served.clone(), open.clone());
            let spawned = thread::Builder::new().spawn(move || {
                answer(&served, s, addr.port());
                done.fetch_sub(1, Ordering::SeqCst);
            });
            if spawned.is_err() {
                open.fetch_sub(1, Ordering::SeqCst);
            }
        }
    });
    Ok(ServerHandle {
        addr,
        stop,
        accept: Some(accept),
    })
}

/// Serves until the process is stopped, printing the page's address.
pub fn serve_forever(served: Served, port: u16) -> Result<(), ViewerError> {
    let h = start(served, port)?;
    println!("ptviewer: open {} (Ctrl-C stops)", h.url());
    let _ = std::io::stdout().flush();
    loop {
        thread::park();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_header_must_name_loopback_and_the_port() {
        assert!(host_ok(Some("127.0.0.1:8000"), 8000));
        assert!(host_ok(Some("localhost:8000"), 8000));
        assert!(host_ok(None, 8000));
        assert!(!host_ok(Some("evil.example:8000"), 8000));
        assert!(!host_ok(Some("127.0.0.1:8001"), 8000));
    }
}
