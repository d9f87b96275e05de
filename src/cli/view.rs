//! `mottle view DIR`: serve a local web page showing a folder mottle wrote.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::Global;
use mottle::Result;
use mottle::view::{SceneFolder, ViewServer};

/// Look at a rendered scene in the browser: a local web page for cubes, labels and truth.
///
/// Serves the folder a `render`, `demo` or `select` wrote on 127.0.0.1 only and prints the
/// address (`http://127.0.0.1:PORT/`) as the first line on stdout. The page shows the
/// true-colour preview or any band in grey with a contrast stretch, the material map and label
/// products as overlays with a legend, and the spectra and labels of a clicked pixel (pin up to
/// 4 to compare); arrows move the pixel, [ and ] step bands. Every ENVI cube in the folder
/// (*.hdr) is shown; cubes are memory-mapped, so even a multi-gigabyte cube opens at once.
/// Nothing is ever written. Runs until Ctrl-C.
///
/// Scripts can use the page's JSON API: /api/info, /api/pixel?col=C&row=R,
/// /api/band/K.png?stretch=percent:2 (see docs/view.md).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The folder to show.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,

    /// Port to listen on (0: any free port).
    #[arg(long, value_name = "P", default_value_t = 0)]
    pub port: u16,

    /// Do not open the page in a browser (otherwise `xdg-open` is tried).
    #[arg(long)]
    pub no_open: bool,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let folder = SceneFolder::open(&args.dir)?;
    for s in folder.skipped() {
        g.warn(format!("{}: not shown: {}", s.file, s.reason));
    }
    let server = ViewServer::bind(folder, args.port)?;
    let url = server.url();
    println!("{url}");
    // The address must reach a script reading our stdout through a pipe at once.
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    g.note(format!(
        "serving {} at {url} (Ctrl-C to stop)",
        args.dir.display()
    ));
    if !args.no_open {
        open_browser(&url);
    }
    let stop_flag = super::signals::stop_flag();
    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            while stop_flag.requested().is_none() {
                std::thread::sleep(Duration::from_millis(50));
            }
            stop.store(true, Ordering::Relaxed);
        });
        server.run(&stop);
    });
    // Ctrl-C is how a viewer ends: not a failure.
    g.note("viewer stopped");
    Ok(())
}

/// Try `xdg-open URL` in the background; a missing opener or browser is not an error (the
/// address is on stdout).
fn open_browser(url: &str) {
    let spawned = std::process::Command::new("xdg-open")
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Ok(mut child) = spawned {
        // Reap it when it ends, so it leaves no zombie.
        std::thread::spawn(move || child.wait());
    }
}
