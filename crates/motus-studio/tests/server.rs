//! The studio server over real sockets: HTTP routes, the WebSocket protocol (frames at 25
//! or more per second of model time, monotone, every channel present), two tabs that do not
//! see each other, cancel on disconnect, the workspace boundary, and bad messages.

use futures_util::{SinkExt, StreamExt};
use motus_studio::{router, workspace::Workspace, Settings};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::Duration;
use tokio_tungstenite::tungstenite::Message;

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn start(root: &std::path::Path) -> SocketAddr {
    let settings = Settings { workspace: Workspace::new(root).expect("workspace"), exposed: false };
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.expect("bind");
    let addr = listener.local_addr().expect("address");
    tokio::spawn(async move { axum::serve(listener, router(settings)).await.expect("serve") });
    addr
}

fn repo() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository")
}

async fn connect(addr: SocketAddr) -> Socket {
    tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.expect("websocket").0
}

async fn send(ws: &mut Socket, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.expect("send");
}

/// The next message of `kind` (others are collected into `seen`).
async fn until(ws: &mut Socket, kind: &str, seen: &mut Vec<Value>) -> Value {
    loop {
        let m = tokio::time::timeout(Duration::from_secs(30), ws.next()).await.expect("a message in time").expect("open").expect("message");
        let Message::Text(t) = m else { continue };
        let v: Value = serde_json::from_str(&t).expect("JSON");
        if v["type"] == kind {
            return v;
        }
        seen.push(v);
    }
}

async fn get(addr: SocketAddr, path: &str) -> (u16, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.expect("connect");
    s.write_all(format!("GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").as_bytes()).await.expect("request");
    let mut out = String::new();
    s.read_to_string(&mut out).await.expect("response");
    let code = out.split_whitespace().nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    (code, out)
}

#[tokio::test]
async fn pages_assets_and_the_workspace_boundary() {
    let dir = tempfile::tempdir().expect("temp");
    std::fs::create_dir_all(dir.path().join("ws/results")).expect("dirs");
    std::fs::write(dir.path().join("ws/results/states.sto"), "x").expect("file");
    std::fs::write(dir.path().join("secret.txt"), "outside").expect("file");
    std::os::unix::fs::symlink(dir.path().join("secret.txt"), dir.path().join("ws/link.txt")).expect("symlink");
    let addr = start(&dir.path().join("ws")).await;
    let (code, body) = get(addr, "/").await;
    assert_eq!(code, 200);
    assert!(body.contains("importmap") && body.contains("/assets/vendor/three-0.171.0/three.module.min.js"), "vendored, no network");
    assert!(!body.contains("https://"), "nothing fetched from the internet");
    assert_eq!(get(addr, "/assets/studio.js").await.0, 200);
    assert_eq!(get(addr, "/assets/vendor/uplot-1.6.31/uPlot.esm.js").await.0, 200);
    assert_eq!(get(addr, "/assets/nope.js").await.0, 404);
    assert_eq!(get(addr, "/files/results/states.sto").await.0, 200);
    for bad in ["/files/../secret.txt", "/files/%2e%2e/secret.txt", "/files/%2E%2E%2Fsecret.txt", "/files/results/%2e%2e/%2e%2e/secret.txt", "/files//etc/passwd", "/files/%2Fetc%2Fpasswd", "/files/link.txt"] {
        let (code, body) = get(addr, bad).await;
        assert!(code == 403 || code == 404 || code == 400, "{bad}: {code}");
        assert!(!body.contains("outside") && !body.contains("root:"), "{bad} leaked a file");
    }
    let (code, body) = get(addr, "/api/files").await;
    assert_eq!(code, 200);
    assert!(body.contains("results/states.sto") && !body.contains("secret"), "{body}");
}

#[tokio::test]
async fn an_order_streams_every_channel_at_25_frames_per_second_of_model_time() {
    let addr = start(&repo()).await;
    let mut ws = connect(addr).await;
    let mut seen = vec![];
    send(&mut ws, json!({"type": "load", "model": "builtin:arm5"})).await;
    let model = until(&mut ws, "model", &mut seen).await;
    let channels = model["channels"].as_array().expect("channels").len();
    assert!(channels >= 20 && model["shape"]["bodies"].as_array().expect("bodies").len() == 3, "{model}");
    send(&mut ws, json!({"type": "say", "text": "flex the elbow to 90 degrees", "speed": 0})).await;
    let plan = until(&mut ws, "plan", &mut seen).await;
    assert!(plan["steps"][0]["plan"][0].as_str().expect("plan").contains("elbow_flexion 0.0° → 90.0°"), "{plan}");
    let mut frames = vec![];
    let done = until(&mut ws, "done", &mut frames).await;
    assert_eq!(done["complete"], true);
    let times: Vec<f64> = frames.iter().filter(|f| f["type"] == "frame").map(|f| f["t"].as_f64().expect("t")).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]), "monotone times");
    let rate = (times.len() - 1) as f64 / (times[times.len() - 1] - times[0]);
    assert!(rate >= 25.0, "{rate} frames per second of model time");
    for f in frames.iter().filter(|f| f["type"] == "frame") {
        assert_eq!(f["values"].as_array().expect("values").len(), channels, "every channel in every frame");
        assert_eq!(f["pose"]["bodies"].as_array().expect("poses").len(), 3);
    }
    let last = frames.iter().rev().find(|f| f["type"] == "frame").expect("a frame");
    let names: Vec<&str> = model["channels"].as_array().expect("channels").iter().map(|c| c["name"].as_str().expect("name")).collect();
    let k = names.iter().position(|n| *n == "elbow_flexion").expect("elbow channel");
    assert!((last["values"][k].as_f64().expect("value") - 90.0).abs() < 0.05);
}

#[tokio::test]
async fn two_tabs_keep_their_own_state_and_a_closed_tab_cancels_its_run() {
    let addr = start(&repo()).await;
    let (mut a, mut b) = (connect(addr).await, connect(addr).await);
    let mut seen = vec![];
    send(&mut a, json!({"type": "load", "model": "builtin:arm2"})).await;
    send(&mut b, json!({"type": "load", "model": "builtin:arm5"})).await;
    assert_eq!(until(&mut a, "model", &mut seen).await["name"], "arm2");
    assert_eq!(until(&mut b, "model", &mut seen).await["name"], "arm5");
    send(&mut a, json!({"type": "say", "text": "flex the elbow to 60 degrees", "speed": 0})).await;
    let done = until(&mut a, "done", &mut seen).await;
    assert!(done["state"].as_str().expect("state").contains("elbow_flexion 60.0°"));
    send(&mut b, json!({"type": "say", "text": "what is the elbow angle?", "speed": 0})).await;
    let plan = until(&mut b, "plan", &mut seen).await;
    assert!(plan["answers"][0].as_str().expect("answer").contains("elbow_flexion 0.0°"), "tab b does not see tab a's motion: {plan}");
    // A real-time playback of a long order, then the tab closes mid-stream; the server goes
    // on serving the other tab.
    send(&mut b, json!({"type": "say", "text": "raise the arm very slowly", "speed": 1})).await;
    until(&mut b, "frame", &mut seen).await;
    drop(b);
    tokio::time::sleep(Duration::from_millis(200)).await;
    send(&mut a, json!({"type": "say", "text": "extend the elbow by 10 degrees", "speed": 0})).await;
    let done = until(&mut a, "done", &mut seen).await;
    assert!(done["state"].as_str().expect("state").contains("elbow_flexion 50.0°"), "{done}");
    // A cancel stops a playing motion at once.
    send(&mut a, json!({"type": "say", "text": "raise the arm very slowly", "speed": 1})).await;
    let first = until(&mut a, "frame", &mut seen).await["t"].as_f64().expect("t");
    send(&mut a, json!({"type": "cancel"})).await;
    let cancelled = until(&mut a, "cancelled", &mut seen).await;
    assert!(cancelled["t"].as_f64().expect("t") - first < 1.0, "stopped within a second of model time: {cancelled}, first frame at {first}");
}

#[tokio::test]
async fn bad_messages_get_errors_and_the_server_stays_up() {
    let addr = start(&repo()).await;
    let mut ws = connect(addr).await;
    let mut seen = vec![];
    for bad in ["not json", "{\"type\": \"explode\"}", "{\"type\": \"say\"}", "{\"type\": \"load\", \"model\": \"../../etc/passwd\"}", "{\"type\": \"load\", \"model\": \"nope.osim\"}"] {
        ws.send(Message::Text(bad.to_string().into())).await.expect("send");
        let e = until(&mut ws, "error", &mut seen).await;
        assert!(!e["message"].as_str().expect("message").is_empty(), "{bad}");
    }
    send(&mut ws, json!({"type": "say", "text": "flex the elbow"})).await;
    assert!(until(&mut ws, "error", &mut seen).await["message"].as_str().expect("message").contains("load a model first"));
    send(&mut ws, json!({"type": "load", "model": "builtin:arm5"})).await;
    until(&mut ws, "model", &mut seen).await;
    send(&mut ws, json!({"type": "say", "text": "flex the elbw"})).await;
    let e = until(&mut ws, "error", &mut seen).await;
    assert!(e["message"].as_str().expect("message").contains("did you mean 'elbow'") && e["detail"].as_str().expect("detail").contains('^'), "{e}");
    send(&mut ws, json!({"type": "run", "experiment": "/etc/passwd"})).await;
    assert!(until(&mut ws, "error", &mut seen).await["message"].as_str().expect("message").contains("inside the workspace"));
    let huge = "x".repeat(200_000);
    let _ = ws.send(Message::Text(huge.into())).await;
    let mut fresh = connect(addr).await;
    send(&mut fresh, json!({"type": "load", "model": "builtin:arm2"})).await;
    assert_eq!(until(&mut fresh, "model", &mut seen).await["name"], "arm2", "an oversized message closes only its own tab");
    for _ in 0..120 {
        let _ = fresh.send(Message::Text(json!({"type": "list"}).to_string().into())).await;
    }
    let limited = until(&mut fresh, "error", &mut seen).await;
    assert!(limited["message"].as_str().expect("message").contains("messages per second"), "{limited}");
}

#[tokio::test]
async fn an_experiment_runs_with_progress_and_plays() {
    let addr = start(&repo()).await;
    let mut ws = connect(addr).await;
    let mut seen = vec![];
    send(&mut ws, json!({"type": "run", "experiment": "examples/experiments/reach_computed_torque.toml", "speed": 0})).await;
    let model = until(&mut ws, "model", &mut seen).await;
    assert_eq!(model["name"], "arm2");
    assert!(seen.iter().any(|m| m["type"] == "progress"), "progress before the result");
    let done = until(&mut ws, "done", &mut seen).await;
    assert!(done["reply"].as_str().expect("reply").contains("computed torque") && done["results"].as_str().expect("folder").contains("reach_computed_torque"), "{done}");
    let (code, _) = get(addr, &format!("/api/report?dir={}", done["results"].as_str().expect("folder"))).await;
    assert!(code == 303 || code == 302 || code == 307, "the report is written and opened: {code}");
}

#[tokio::test]
async fn opensim_meshes_are_sent_where_their_files_are_found() {
    let addr = start(&repo()).await;
    let mut ws = connect(addr).await;
    let mut seen = vec![];
    send(&mut ws, json!({"type": "load", "model": "tests/models/opensim/arm26.osim"})).await;
    let model = until(&mut ws, "model", &mut seen).await;
    let meshes = model["shape"]["meshes"].as_array().expect("meshes");
    assert_eq!(meshes.len(), 4, "humerus, ulna, radius and clavicle are in tests/models/opensim/Geometry");
    assert_eq!(model["shape"]["missing_meshes"].as_array().expect("missing").len(), 32, "the other 32 are named as missing");
    let names: Vec<&str> = model["shape"]["bodies"].as_array().expect("bodies").iter().map(|b| b["name"].as_str().expect("name")).collect();
    let humerus = names.iter().position(|n| *n == "r_humerus").expect("humerus");
    assert!(meshes.iter().any(|m| m["body"] == humerus && m["triangles"].as_array().expect("triangles").len() % 3 == 0));
}

#[tokio::test]
async fn an_optimal_control_problem_is_solved_and_plays_with_its_contact_forces() {
    let addr = start(&repo()).await;
    let mut ws = connect(addr).await;
    let mut seen = vec![];
    send(&mut ws, json!({"type": "run", "experiment": "examples/ocp/block_on_platform.toml", "speed": 0})).await;
    let model = until(&mut ws, "model", &mut seen).await;
    assert_eq!(model["name"], "block_on_platform");
    let done = until(&mut ws, "done", &mut seen).await;
    assert!(done["reply"].as_str().expect("reply").contains("optimal solution found") && done["results"].as_str().expect("folder").contains("ocp_block_on_platform"), "{done}");
    let frames: Vec<&Value> = seen.iter().filter(|m| m["type"] == "frame").collect();
    assert!(frames.len() > 10, "the motion plays");
    // the block's contact force holds up its weight (1 kg) while the platform carries it
    let vertical: Vec<f64> = frames.iter().filter_map(|f| f["loads"][0][4].as_f64()).collect();
    assert!(!vertical.is_empty() && vertical.iter().all(|&fy| fy > 0.0), "{vertical:?}");
}
