//! `aggpack serve` on loopback: each endpoint answers the CLI's own `--json` document for the same file,
//! bad input answers 400 naming the field, a large body 413, a foreign `Host` 403, and the server binds
//! only the loopback address unless told otherwise.

use crate::common::{aggpack, fixture, run};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};
use std::time::Duration;

/// A running `aggpack serve --port 0`, stopped on drop.
struct Server {
    child: Child,
    port: u16,
}

impl Server {
    fn start() -> Server {
        let mut child = aggpack().args(["serve", "--port", "0"]).stdout(Stdio::piped()).spawn().expect("start serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let port = line
            .split("http://localhost:")
            .nth(1)
            .and_then(|r| r.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no address in {line:?}"));
        Server { child, port }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A response: status, content type, body.
struct Response {
    status: u16,
    content_type: String,
    body: Vec<u8>,
}

impl Response {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&self.body)))
    }
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

fn request_with(port: u16, method: &str, target: &str, host: &str, body: &[u8]) -> Response {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let head = format!(
        "{method} {target} HTTP/1.1\r\nHost: {host}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    // A refused body may be left unread: the write can fail once the server has answered.
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a response head");
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = head.split(' ').nth(1).and_then(|c| c.parse().ok()).expect("a status code");
    let content_type = head
        .lines()
        .find_map(|l| l.split_once(':').filter(|(k, _)| k.eq_ignore_ascii_case("content-type")).map(|(_, v)| v.trim()))
        .unwrap_or("")
        .to_string();
    Response { status, content_type, body: raw[split + 4..].to_vec() }
}

fn post(port: u16, target: &str, body: &[u8]) -> Response {
    request_with(port, "POST", target, &format!("localhost:{port}"), body)
}

fn file(relative: &str) -> Vec<u8> {
    std::fs::read(fixture(relative)).unwrap()
}

fn cli_json(args: &[&str]) -> Value {
    let (rc, out, err) = run(args);
    assert_eq!(rc, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn the_page_and_its_assets_are_served() {
    let s = Server::start();
    let r = request_with(s.port, "GET", "/", "localhost", b"");
    assert_eq!(r.status, 200);
    assert!(r.content_type.starts_with("text/html"), "{}", r.content_type);
    assert!(r.text().contains("aggpack mix design"));
    for (p, ct) in
        [("/app.js", "text/javascript"), ("/style.css", "text/css"), ("/examples/sgc_log_example.csv", "text/plain")]
    {
        let r = request_with(s.port, "GET", p, "localhost", b"");
        assert_eq!(r.status, 200, "{p}");
        assert!(r.content_type.starts_with(ct), "{p}: {}", r.content_type);
    }
    assert_eq!(request_with(s.port, "GET", "/nothing", "localhost", b"").status, 404);
    assert_eq!(request_with(s.port, "GET", "/api/blend", "localhost", b"").status, 405);
    assert_eq!(request_with(s.port, "DELETE", "/", "localhost", b"").status, 405);
}

#[test]
fn each_endpoint_answers_the_cli_json_document() {
    let s = Server::start();
    let p = s.port;
    let g = "fixtures/examples/gradation_block1_luw.csv";
    assert_eq!(post(p, "/api/gradation", &file(g)).json(), cli_json(&["gradation", g, "--json"]));
    let x = "fixtures/examples/gradation_block1_luw.xlsx";
    assert_eq!(post(p, "/api/gradation/xlsx", &file(x)).json(), cli_json(&["gradation", x, "--json"]));
    let t = "fixtures/examples/vavrik_fa_medium.toml";
    assert_eq!(post(p, "/api/gradation?format=toml", &file(t)).json(), cli_json(&["gradation", t, "--json"]));

    let b = "fixtures/examples/bailey_block1_luw.toml";
    let bailey = post(p, "/api/blend?method=bailey", &file(b)).json();
    assert_eq!(bailey, cli_json(&["blend", "--bailey", b, "--json"]));
    // The blend's zone and compactability are the demo's.
    let demo = cli_json(&["demo", "--json"]);
    assert_eq!(bailey["zone"], demo["zone"]);
    assert_eq!(bailey["compactability"], demo["compactability"]);
    assert_eq!(bailey["zone"]["zone"].as_str().map(|z| ["CP", "CDP", "FDP", "FP"].contains(&z)), Some(true));

    // A mass blend with inline gradations (the page sends no file references).
    let dir = std::env::temp_dir().join(format!("aggpack-serve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mass = "[[stockpile]]\nname = \"A\"\nmass_pct = 60\n\
                sieves = [12.5, 4.75, 0.075]\npercent_passing = [100, 40, 2]\n\n\
                [[stockpile]]\nname = \"B\"\nmass_pct = 40\n\
                sieves = [12.5, 4.75, 0.075]\npercent_passing = [100, 98, 10]\n";
    let mf = dir.join("mass.toml");
    std::fs::write(&mf, mass).unwrap();
    let mass_doc = post(p, "/api/blend?method=mass", mass.as_bytes()).json();
    assert_eq!(mass_doc, cli_json(&["blend", mf.to_str().unwrap(), "--json"]));
    assert_eq!(mass_doc["zone"], Value::Null);

    let v = "fixtures/examples/specimen_example.toml";
    assert_eq!(post(p, "/api/volumetrics", &file(v)).json(), cli_json(&["volumetrics", v, "--json"]));

    let log = "fixtures/examples/sgc_log_example.csv";
    let q = "gmm=2.500&final_gmb=2.428&mass=4700&name=sgc_log_example.csv";
    let doc = post(p, &format!("/api/compaction?{q}"), &file(log)).json();
    let cli = cli_json(&["compaction", log, "--gmm", "2.500", "--final-gmb", "2.428", "--mass", "4700", "--json"]);
    assert_eq!(doc, cli);
    let doc = post(p, &format!("/api/compaction?{q}&nini=7&ndes=75&lp_rule=3-2-2"), &file(log)).json();
    let cli = cli_json(&[
        "compaction",
        log,
        "--gmm",
        "2.500",
        "--final-gmb",
        "2.428",
        "--mass",
        "4700",
        "--nini",
        "7",
        "--ndes",
        "75",
        "--lp-rule",
        "3-2-2",
        "--json",
    ]);
    assert_eq!(doc, cli);

    for (target, body) in [
        ("/api/plot/blend?method=bailey", file(b)),
        ("/api/plot/blend?method=mass", mass.as_bytes().to_vec()),
        ("/api/plot/zones", file(b)),
        (&format!("/api/plot/compaction?{q}") as &str, file(log)),
    ] {
        let r = post(p, target, &body);
        assert_eq!(r.status, 200, "{target}: {}", r.text());
        assert_eq!(r.content_type, "image/svg+xml");
        assert!(r.text().contains("<svg"), "{target}");
    }

    // The parse helpers of the page: a stockpile file and a design as form values.
    let sp = post(p, "/api/stockpile?format=toml", &file("fixtures/examples/vavrik_ca_medium.toml")).json();
    assert_eq!(sp["name"], "CA medium");
    assert_eq!(sp["loose_unit_weight_kg_m3"], 1420.8);
    assert_eq!(sp["sieves_mm"].as_array().map(Vec::len), Some(9));
    assert_eq!(sp["passing_pct"].as_array().map(Vec::len), Some(9));
    let d = post(p, "/api/design", &file(b)).json();
    assert_eq!(d["method"], "bailey");
    assert_eq!(d["filler_pct"], 5.0);
    let roles: Vec<&str> = d["stockpiles"].as_array().unwrap().iter().map(|s| s["role"].as_str().unwrap()).collect();
    assert_eq!(roles, ["coarse", "fine", "filler"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_answers_400_naming_the_field() {
    let s = Server::start();
    let p = s.port;
    let bad = |target: &str, body: &[u8], field: &str, words: &[&str]| {
        let r = post(p, target, body);
        assert_eq!(r.status, 400, "{target}: {}", r.text());
        let v = r.json();
        assert_eq!(v["field"], field, "{target}: {v}");
        let msg = v["error"].as_str().unwrap();
        for w in words {
            assert!(msg.contains(w), "{target}: {msg:?} lacks {w:?}");
        }
    };
    bad("/api/gradation", &file("fixtures/examples/bad/over_100.toml"), "body", &["percent_passing"]);
    bad("/api/gradation?format=csv", b"sieve_mm,percent_passing\n12.5,100\n9.5,abc\n", "body", &["abc"]);
    bad("/api/gradation?format=xml", b"x", "format", &["xml"]);
    bad("/api/gradation?colour=red", b"x", "colour", &["unknown parameter"]);
    bad("/api/gradation/xlsx", b"not a workbook", "body", &["workbook"]);
    let design = String::from_utf8(file("fixtures/examples/bailey_block1_luw.toml")).unwrap();
    let no_gsb = design.replacen("bulk_specific_gravity = 2.692\n", "", 1);
    bad("/api/blend?method=bailey", no_gsb.as_bytes(), "body", &["coarse[0]", "bulk_specific_gravity"]);
    bad("/api/blend?method=blend", design.as_bytes(), "method", &["blend"]);
    bad(
        "/api/volumetrics",
        b"gmb = 2.442\ngmm = 2.535\npb_pct = \"five\"\ngsb = 2.7\ngb = 1.03\n",
        "body",
        &["pb_pct"],
    );
    let log = file("fixtures/examples/sgc_log_example.csv");
    bad("/api/compaction?final_gmb=2.428", &log, "gmm", &["gmm"]);
    bad("/api/compaction?gmm=2,5", &log, "gmm", &["2,5"]);
    bad("/api/compaction?gmm=2.5&nini=eight", &log, "nini", &["eight"]);
    bad("/api/compaction?gmm=2.5&final_gmb=2.4", b"gyration,height_mm\n1,abc\n", "body", &["height_mm", "abc"]);
    bad("/api/volumetrics", &[0xff, 0xfe, 0x00], "body", &["UTF-8"]);
}

#[test]
fn a_large_body_is_refused() {
    let s = Server::start();
    let big = vec![b'#'; 3 << 20];
    let r = post(s.port, "/api/gradation", &big);
    assert_eq!(r.status, 413, "{}", r.text());
    assert_eq!(r.json()["field"], "body");
    // The server still answers afterwards.
    assert_eq!(request_with(s.port, "GET", "/", "localhost", b"").status, 200);
}

#[test]
fn only_loopback_is_served_by_default() {
    let s = Server::start();
    // A request addressed to another host name (DNS rebinding) is refused.
    let r = request_with(s.port, "GET", "/", "attacker.example:80", b"");
    assert_eq!(r.status, 403);
    assert_eq!(r.json()["field"], "Host");
    // The listening socket is bound to 127.0.0.1 (Linux lists it in /proc/net/tcp as 0100007F:PORT
    // in state 0A, LISTEN); no other address is probed.
    if let Ok(table) = std::fs::read_to_string("/proc/net/tcp") {
        let port = format!(":{:04X}", s.port);
        let listening: Vec<&str> = table
            .lines()
            .skip(1)
            .filter_map(|l| {
                let cols: Vec<&str> = l.split_whitespace().collect();
                (cols.len() > 3 && cols[1].ends_with(&port) && cols[3] == "0A").then_some(cols[1])
            })
            .collect();
        assert_eq!(listening, [format!("0100007F{port}")], "the server listens on {listening:?}");
    }
    // Binding another address needs --allow-remote.
    let (rc, _, err) = run(&["serve", "--bind", "0.0.0.0", "--port", "0"]);
    assert_eq!(rc, 1);
    assert!(err.contains("--bind 0.0.0.0") && err.contains("--allow-remote"), "{err}");
}
