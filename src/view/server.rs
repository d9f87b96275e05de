//! The HTTP server: `tiny_http` (small, maintained, no async runtime) bound to 127.0.0.1 only,
//! a few worker threads taking requests from it, each answered by [`route`].

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tiny_http::{Header, Response, Server};

use super::folder::SceneFolder;
use super::routes::{Body, Reply, route};
use crate::error::{Error, Result};

/// Requests answered at once (a page load asks for a few files and a band image together).
const WORKERS: usize = 4;
/// How often an idle worker looks at the stop flag.
const POLL: Duration = Duration::from_millis(100);

/// A viewer listening on `127.0.0.1:port`.
pub struct ViewServer {
    server: Arc<Server>,
    folder: Arc<SceneFolder>,
    port: u16,
}

impl ViewServer {
    /// Listen on `127.0.0.1:port` (0: a free port the system picks).
    pub fn bind(folder: SceneFolder, port: u16) -> Result<ViewServer> {
        let cannot = |e: &dyn std::fmt::Display| {
            Error::invalid(format!("cannot listen on 127.0.0.1:{port}: {e}"))
        };
        let listener = std::net::TcpListener::bind(("127.0.0.1", port)).map_err(|e| cannot(&e))?;
        set_nodelay(&listener);
        let server = Server::from_listener(listener, None).map_err(|e| cannot(&e))?;
        let port = server
            .server_addr()
            .to_ip()
            .map(|a| a.port())
            .ok_or_else(|| Error::invalid("the server has no IP address"))?;
        Ok(ViewServer {
            server: Arc::new(server),
            folder: Arc::new(folder),
            port,
        })
    }

    /// The port listened on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/", self.port)
    }

    /// Answer requests until `stop` is set.
    pub fn run(&self, stop: &AtomicBool) {
        std::thread::scope(|s| {
            for _ in 0..WORKERS {
                s.spawn(|| {
                    while !stop.load(Ordering::Relaxed) {
                        if let Ok(Some(req)) = self.server.recv_timeout(POLL) {
                            self.answer(req);
                        }
                    }
                });
            }
        });
    }

    /// Serve in a background thread; the returned handle stops it when dropped.
    pub fn spawn(self) -> RunningServer {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let port = self.port;
        let thread = std::thread::spawn(move || self.run(&flag));
        RunningServer {
            stop,
            port,
            thread: Some(thread),
        }
    }

    fn answer(&self, req: tiny_http::Request) {
        let host = req
            .headers()
            .iter()
            .find(|h| h.field.equiv("Host"))
            .map(|h| h.value.as_str().to_string());
        let method = req.method().as_str().to_string();
        let reply = route(&self.folder, &method, req.url(), host.as_deref(), self.port);
        let mut headers = vec![
            header("Content-Type", reply.content_type),
            header("Cache-Control", "no-store"),
            header("X-Content-Type-Options", "nosniff"),
        ];
        headers.extend(reply.headers.iter().map(|(k, v)| header(k, v)));
        let Reply { status, body, .. } = reply;
        // A client that went away is not an error of the server: the write result is dropped.
        let _ = match body {
            Body::Bytes(b) => {
                let len = b.len();
                req.respond(Response::new(
                    status.into(),
                    headers,
                    std::io::Cursor::new(b),
                    Some(len),
                    None,
                ))
            }
            Body::File(f) => {
                let len = f.metadata().ok().map(|m| m.len() as usize);
                req.respond(Response::new(status.into(), headers, f, len, None))
            }
        };
    }
}

/// Set `TCP_NODELAY` on the listening socket (Linux passes it on to accepted connections), so a
/// small JSON answer is not held back by Nagle's algorithm waiting for the client's delayed ACK
/// (a 40 ms stall per request otherwise). tiny_http has no option for it; a failure only costs
/// speed and is ignored.
fn set_nodelay(listener: &std::net::TcpListener) {
    use std::os::fd::AsRawFd;
    let one: libc::c_int = 1;
    // SAFETY: a valid socket descriptor, a pointer to a c_int and its size, as setsockopt wants.
    unsafe {
        libc::setsockopt(
            listener.as_raw_fd(),
            libc::IPPROTO_TCP,
            libc::TCP_NODELAY,
            (&one as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
    }
}

fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("ASCII header")
}

/// A server running in a background thread (see [`ViewServer::spawn`]).
pub struct RunningServer {
    stop: Arc<AtomicBool>,
    port: u16,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl RunningServer {
    pub fn port(&self) -> u16 {
        self.port
    }
}

impl Drop for RunningServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
