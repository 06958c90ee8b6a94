//! # motus-studio
//!
//! The interactive platform of Multon et al. 1997 in a browser: `motus studio` serves a page
//! with a 3D view of the model (three.js), an order box speaking the language of `motus say`,
//! live plots of any channel of the state database (uPlot), and runs and results from a
//! workspace folder. Each browser tab is a [`connection`] with its own session.
//!
//! | route | what |
//! |---|---|
//! | `GET /` and `/assets/…` | the page and its scripts, embedded in the binary |
//! | `GET /api/files` | the workspace's models, experiments, motions and reports |
//! | `GET /files/…` | a file of the workspace (nothing outside it) |
//! | `GET /api/report?dir=…` | writes the HTML report of a results folder and opens it |
//! | `GET /ws` | the tab's WebSocket (see [`connection`]) |
//!
//! The server listens on 127.0.0.1 unless another host is asked for explicitly.

pub mod assets;
pub mod connection;
pub mod scene;
pub mod workspace;

use axum::extract::{Path as UrlPath, Query, State, WebSocketUpgrade};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::get;
use axum::{Json, Router};
use std::net::SocketAddr;
use workspace::Workspace;

/// Largest WebSocket message accepted from a page (bytes).
pub const MAX_MESSAGE: usize = 64 * 1024;

/// What the server was started with, shown in the page.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The workspace folder.
    pub workspace: Workspace,
    /// Whether the server listens beyond this machine (the page says so).
    pub exposed: bool,
}

/// The application: routes over `settings`.
pub fn router(settings: Settings) -> Router {
    Router::new()
        .route("/", get(index))
        .route("/assets/{*path}", get(asset))
        .route("/api/files", get(files))
        .route("/api/info", get(info))
        .route("/api/report", get(report))
        .route("/files/{*path}", get(workspace_file))
        .route("/ws", get(socket))
        .with_state(settings)
}

async fn index() -> Response {
    asset(UrlPath("index.html".to_string())).await
}

async fn asset(UrlPath(path): UrlPath<String>) -> Response {
    match assets::get(&path) {
        Some((bytes, mime)) => ([(header::CONTENT_TYPE, mime), (header::CACHE_CONTROL, "no-cache")], bytes).into_response(),
        None => (StatusCode::NOT_FOUND, format!("no asset '{path}'")).into_response(),
    }
}

async fn files(State(s): State<Settings>) -> Json<serde_json::Value> {
    Json(serde_json::json!({"files": s.workspace.list()}))
}

async fn info(State(s): State<Settings>) -> Json<serde_json::Value> {
    Json(serde_json::json!({"workspace": s.workspace.root().display().to_string(), "exposed": s.exposed, "builtins": motus_core::models::BUILTIN.iter().map(|(n, about)| serde_json::json!({"name": format!("builtin:{n}"), "about": about})).collect::<Vec<_>>()}))
}

fn mime_of(path: &std::path::Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "svg" => "image/svg+xml",
        "json" => "application/json",
        "csv" => "text/csv; charset=utf-8",
        _ => "text/plain; charset=utf-8",
    }
}

async fn workspace_file(State(s): State<Settings>, UrlPath(path): UrlPath<String>) -> Response {
    match s.workspace.resolve(&path) {
        Ok(p) if p.is_file() => match tokio::fs::read(&p).await {
            Ok(bytes) => ([(header::CONTENT_TYPE, mime_of(&p))], bytes).into_response(),
            Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, format!("{path}: {e}")).into_response(),
        },
        Ok(_) => (StatusCode::NOT_FOUND, format!("'{path}' is a folder")).into_response(),
        Err(e) => (StatusCode::FORBIDDEN, e.to_string()).into_response(),
    }
}

#[derive(serde::Deserialize)]
struct ReportQuery {
    dir: String,
}

async fn report(State(s): State<Settings>, Query(q): Query<ReportQuery>) -> Response {
    let dir = match s.workspace.resolve(&q.dir) {
        Ok(d) => d,
        Err(e) => return (StatusCode::FORBIDDEN, e.to_string()).into_response(),
    };
    match tokio::task::spawn_blocking(move || motus_sim::report::write_report(&dir, None)).await {
        Ok(Ok(_)) => Redirect::to(&format!("/files/{}/report.html", q.dir.trim_end_matches('/'))).into_response(),
        Ok(Err(e)) => (StatusCode::UNPROCESSABLE_ENTITY, format!("{e:#}")).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}

async fn socket(State(s): State<Settings>, ws: WebSocketUpgrade) -> Response {
    ws.max_message_size(MAX_MESSAGE).max_frame_size(MAX_MESSAGE).on_upgrade(move |socket| connection::serve_tab(socket, s.workspace))
}

/// Serves the studio on `addr` until the process ends; `ready` hears the bound address.
pub async fn serve(settings: Settings, addr: SocketAddr, ready: impl FnOnce(SocketAddr)) -> anyhow::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await.map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
    ready(listener.local_addr()?);
    axum::serve(listener, router(settings)).await?;
    Ok(())
}

/// [`serve`] on a runtime of its own, for a synchronous caller (the CLI).
pub fn serve_blocking(settings: Settings, addr: SocketAddr, ready: impl FnOnce(SocketAddr)) -> anyhow::Result<()> {
    tokio::runtime::Builder::new_multi_thread().enable_all().build()?.block_on(serve(settings, addr, ready))
}
