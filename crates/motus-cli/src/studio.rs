//! `motus studio`: the interactive platform in a browser (`motus_studio`).

use anyhow::{bail, Result};
use clap::Args;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;

/// Arguments of `motus studio`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus studio --open                 # then type \"abduct the arm rapidly, and flex the elbow\"\n  motus studio --workspace examples --port 8765\n\n\
The page shows the model in 3D (orbit with the left button, pan with the right, zoom with the\n\
wheel), an order box that speaks the language of `motus say`, live plots of any channel, and the\n\
workspace's experiments (click to run), motions (click to play on the current model) and reports.\n\
Each browser tab has its own session; closing a tab cancels its runs. The server listens on\n\
127.0.0.1 only, unless --host says otherwise (the page then warns).")]
pub struct StudioArgs {
    /// Port (0: any free port; the address is printed).
    #[arg(long, default_value_t = 8765)]
    port: u16,
    /// Address to listen on; anything but a loopback address exposes the studio to the network.
    #[arg(long)]
    host: Option<IpAddr>,
    /// The folder whose models, experiments and results the page may open.
    #[arg(long, default_value = ".")]
    workspace: PathBuf,
    /// Another folder of OpenSim display geometry (.vtp meshes), e.g. OpenSim's Geometry;
    /// a model's own Geometry folder and the workspace's are searched first.
    #[arg(long)]
    geometry: Vec<PathBuf>,
    /// Open the page in the default browser.
    #[arg(long)]
    open: bool,
}

/// Runs `motus studio`.
pub fn run(args: StudioArgs) -> Result<()> {
    let host = args.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    let workspace = motus_studio::workspace::Workspace::new(&args.workspace)?.with_geometry(args.geometry.clone());
    let settings = motus_studio::Settings { workspace, exposed: !host.is_loopback() };
    if settings.exposed {
        eprintln!("warning: listening on {host}: anyone who can reach this machine can use the studio and read the workspace");
    }
    let open = args.open;
    motus_studio::serve_blocking(settings, SocketAddr::new(host, args.port), move |addr| {
        let url = format!("http://{addr}/");
        println!("Motus Studio on {url} (workspace: {}); Ctrl-C to stop", args.workspace.display());
        if open {
            let _ = std::process::Command::new("xdg-open").arg(&url).spawn();
        }
    })
    .or_else(|e| bail!("{e:#}"))
}
