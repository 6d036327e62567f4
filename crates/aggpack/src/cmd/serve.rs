//! `aggpack serve [--port P] [--bind ADDR]`: a local web page for mix design, and the JSON API it calls.
//!
//! The page (`assets/web/`, embedded in the binary, so it works with no network) holds no model: every
//! number it shows comes from an API call, and each API response is the `--json` document of the CLI
//! command named below, built by the same function the command calls. Requests are `POST` with the
//! input file's text as the body (the same TOML or CSV the CLI reads) and the command's flags as query
//! parameters:
//!
//! | endpoint | body | response (the CLI's `--json` document) |
//! |---|---|---|
//! | `/api/gradation` | gradation TOML or CSV | `aggpack gradation FILE` |
//! | `/api/gradation/xlsx?sheet=` | workbook bytes | `aggpack gradation FILE.xlsx` |
//! | `/api/stockpile`, `/api/stockpile/xlsx` | as above | the parsed file: `name`, `sieves_mm`, `passing_pct`, gravity, unit weights |
//! | `/api/design` | Bailey design or blend TOML | the design as the page's form (method, parameters, stockpiles with roles) |
//! | `/api/blend?method=bailey\|mass` | Bailey design or blend TOML | `aggpack blend --bailey FILE` / `aggpack blend FILE` |
//! | `/api/volumetrics` | specimen TOML | `aggpack volumetrics FILE` |
//! | `/api/compaction?gmm=&final_gmb=&...` | height log CSV | `aggpack compaction LOG` |
//! | `/api/plot/blend?method=` | as `/api/blend` | SVG: `aggpack plot gradation` with the stockpiles overlaid |
//! | `/api/plot/zones` | Bailey design TOML | SVG: `aggpack plot zones` of the design's pair |
//! | `/api/plot/compaction?...` | as `/api/compaction` | SVG: `aggpack plot compaction` |
//!
//! Bad input answers 400 with `{"error": message, "field": name}`: `field` is the query parameter at
//! fault, or `body` when the library's message (which names the file's field) is about the body. A body
//! over [`MAX_BODY_BYTES`] answers 413. The server binds the loopback address unless `--bind` names
//! another and `--allow-remote` is given (the page has no authentication), and while bound to loopback
//! it answers only requests whose `Host` is a loopback name (a page on another site cannot reach it
//! through a DNS name pointed at 127.0.0.1).

use anyhow::{anyhow, bail, Context, Result};
use std::io::{Read, Write as _};
use std::net::IpAddr;

/// The largest request body accepted, in bytes (a gradation or a gyratory log is a few kB).
pub const MAX_BODY_BYTES: usize = 2 << 20;

const INDEX_HTML: &str = include_str!("../../assets/web/index.html");
const APP_JS: &str = include_str!("../../assets/web/app.js");
const STYLE_CSS: &str = include_str!("../../assets/web/style.css");

/// Example inputs the page offers to load (the files of `fixtures/examples/`).
const EXAMPLES: &[(&str, &str)] = &[
    ("vavrik_ca_medium.toml", include_str!("../../../../fixtures/examples/vavrik_ca_medium.toml")),
    ("vavrik_fa_medium.toml", include_str!("../../../../fixtures/examples/vavrik_fa_medium.toml")),
    ("vavrik_filler.toml", include_str!("../../../../fixtures/examples/vavrik_filler.toml")),
    ("bailey_block1_luw.toml", include_str!("../../../../fixtures/examples/bailey_block1_luw.toml")),
    ("specimen_example.toml", include_str!("../../../../fixtures/examples/specimen_example.toml")),
    ("sgc_log_example.csv", include_str!("../../../../fixtures/examples/sgc_log_example.csv")),
];

/// Options of `aggpack serve`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// TCP port (0: any free port; the address is printed on stdout).
    #[arg(long, default_value_t = 8480)]
    pub port: u16,
    /// Address to bind (default loopback: only this computer can open the page).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// Allow a non-loopback `--bind` (the page has no authentication: anyone who reaches it can use it).
    #[arg(long)]
    pub allow_remote: bool,
}

/// A response: status, content type and body.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    /// HTTP status code.
    pub status: u16,
    /// `Content-Type` header.
    pub content_type: &'static str,
    /// Body.
    pub body: Vec<u8>,
}

impl Reply {
    fn ok(content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Self { status: 200, content_type, body: body.into() }
    }

    fn json(v: &serde_json::Value) -> Self {
        Self::ok("application/json", serde_json::to_vec_pretty(v).unwrap_or_default())
    }

    /// An error document `{"error": message, "field": field}`.
    pub fn error(status: u16, field: &str, message: &str) -> Self {
        let v = serde_json::json!({ "error": message, "field": field });
        Self { status, content_type: "application/json", body: serde_json::to_vec_pretty(&v).unwrap_or_default() }
    }
}

/// An error of a request: the field at fault and the message.
struct Fault {
    field: String,
    message: String,
}

impl Fault {
    fn new(field: &str, e: impl std::fmt::Display) -> Self {
        Self { field: field.to_string(), message: e.to_string() }
    }
}

fn body_fault(e: anyhow::Error) -> Fault {
    Fault { field: "body".into(), message: crate::error_chain(&e) }
}

/// Query parameters of a URL, percent-decoded; a parameter not in `known` is refused.
struct Query(Vec<(String, String)>);

impl Query {
    fn parse(url: &str, known: &[&str]) -> Result<Self, Fault> {
        let q = url.split_once('?').map(|(_, q)| q).unwrap_or("");
        let mut out = Vec::new();
        for pair in q.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            let k = percent_decode(k).map_err(|e| Fault::new("query", e))?;
            let v = percent_decode(v).map_err(|e| Fault::new(&k, e))?;
            if !known.contains(&k.as_str()) {
                return Err(Fault::new(&k, format!("unknown parameter \"{k}\"; known: {}", known.join(", "))));
            }
            out.push((k, v));
        }
        Ok(Self(out))
    }

    fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, v)| k == key && !v.is_empty()).map(|(_, v)| v.as_str())
    }

    fn parse_opt<T: std::str::FromStr>(&self, key: &str) -> Result<Option<T>, Fault> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => {
                v.trim().parse().map(Some).map_err(|_| Fault::new(key, format!("{key} = \"{v}\" is not a number")))
            }
        }
    }

    fn parse_or<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T, Fault> {
        Ok(self.parse_opt(key)?.unwrap_or(default))
    }
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' => {
                let hex = b.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
                let v =
                    hex.and_then(|h| u8::from_str_radix(h, 16).ok()).ok_or_else(|| format!("bad escape in \"{s}\""))?;
                out.push(v);
                i += 2;
            }
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8(out).map_err(|_| format!("\"{s}\" is not UTF-8"))
}

fn text(body: &[u8]) -> Result<&str, Fault> {
    std::str::from_utf8(body).map_err(|_| Fault::new("body", "the body is not UTF-8 text"))
}

/// `file = "..."` references name files on the server's disk: the page sends gradations inline.
fn no_files(f: &str) -> Result<gradation::io::GradationFile, gradation::GradationError> {
    Err(gradation::GradationError::Parse {
        context: format!("file = \"{f}\""),
        message: "file references are not read by the web API; give the gradation inline".into(),
    })
}

fn report_json(f: gradation::io::GradationFile) -> Result<serde_json::Value, Fault> {
    let report = gradation::report::GradationReport::build(
        &f.gradation,
        f.name.clone(),
        &gradation::report::ReportOptions::default(),
    )
    .map_err(|e| body_fault(e.into()))?;
    crate::out::check_finite(&report).map_err(body_fault)?;
    serde_json::to_value(&report).map_err(|e| Fault::new("body", e))
}

/// A parsed gradation file as the page fills a stockpile card with it (sizes in mm, passing in %, unit
/// weights in kg/m3).
fn file_json(f: &gradation::io::GradationFile) -> serde_json::Value {
    serde_json::json!({
        "name": f.name,
        "sieves_mm": f.gradation.sieves_mm(),
        "passing_pct": f.gradation.percent_passing(),
        "bulk_specific_gravity": f.bulk_specific_gravity,
        "loose_unit_weight_kg_m3": f.loose_unit_weight_kg_m3,
        "rodded_unit_weight_kg_m3": f.rodded_unit_weight_kg_m3,
    })
}

fn parse_gradation(q: &Query, body: &[u8]) -> Result<gradation::io::GradationFile, Fault> {
    let s = text(body)?;
    let format = match q.get("format") {
        Some("csv") => "csv",
        Some("toml") => "toml",
        Some(other) => return Err(Fault::new("format", format!("format \"{other}\": use csv or toml"))),
        None if gradation::io::looks_like_csv(s) => "csv",
        None => "toml",
    };
    let name = format!("{}.{format}", q.get("name").unwrap_or("gradation"));
    gradation::io::from_str_by_name(s, &name).map_err(|e| body_fault(e.into()))
}

fn parse_xlsx(q: &Query, body: &[u8]) -> Result<gradation::io::GradationFile, Fault> {
    gradation::xlsx::from_xlsx_bytes(body, "workbook", q.get("sheet")).map_err(|e| body_fault(e.into()))
}

/// A design file (Bailey when it has `[[coarse]]` tables, else a mass blend) as the page's form: the
/// design's parameters (null for a mass blend) and each stockpile with its role, its volume share in its
/// group (Bailey) or its mass % (mass blend), null where it has none.
fn design(body: &[u8]) -> Result<serde_json::Value, Fault> {
    let s = text(body)?;
    let t: toml::Table = s.parse().map_err(|e: toml::de::Error| Fault::new("body", format!("design: {e}")))?;
    if t.contains_key("coarse") || t.contains_key("cuw_pct_of_luw") {
        let d = gradation::io::bailey_from_toml_str(s, "design", &mut no_files).map_err(|e| body_fault(e.into()))?;
        let mut stockpiles = Vec::new();
        for (role, list) in [("coarse", &d.coarse), ("fine", &d.fine)] {
            for (f, share) in list {
                stockpiles.push(serde_json::json!({
                    "role": role, "share_pct": share, "mass_pct": null, "file": file_json(f),
                }));
            }
        }
        if let Some((f, _)) = &d.filler {
            stockpiles.push(serde_json::json!({
                "role": "filler", "share_pct": null, "mass_pct": null, "file": file_json(f),
            }));
        }
        Ok(serde_json::json!({
            "method": "bailey",
            "cuw_pct_of_luw": d.cuw_pct_of_luw,
            "pcs_mm": d.pcs_mm,
            "correction": match d.correction {
                gradation::bailey::PcsCorrection::Ec044 => "ec044",
                gradation::bailey::PcsCorrection::None => "none",
            },
            "filler_pct": d.filler.as_ref().map(|(_, p)| *p),
            "stockpiles": stockpiles,
        }))
    } else {
        let comps = gradation::io::blend_from_toml_str(s, "blend", &mut no_files).map_err(|e| body_fault(e.into()))?;
        let stockpiles: Vec<serde_json::Value> = comps
            .iter()
            .map(|c| {
                serde_json::json!({
                    "role": "coarse", "share_pct": null, "mass_pct": c.mass_pct, "file": file_json(&c.stockpile),
                })
            })
            .collect();
        Ok(serde_json::json!({
            "method": "mass",
            "cuw_pct_of_luw": null,
            "pcs_mm": null,
            "correction": null,
            "filler_pct": null,
            "stockpiles": stockpiles,
        }))
    }
}

fn blended(q: &Query, body: &[u8]) -> Result<super::blend::Blended, Fault> {
    let s = text(body)?;
    match q.get("method").unwrap_or("bailey") {
        "bailey" => super::blend::bailey_from_str(s, "design", None, None).map_err(body_fault),
        "mass" => super::blend::mass_from_str(s, "blend", &mut no_files).map_err(body_fault),
        other => Err(Fault::new("method", format!("method \"{other}\": use bailey or mass"))),
    }
}

fn blend(q: &Query, body: &[u8]) -> Result<serde_json::Value, Fault> {
    let b = blended(q, body)?;
    let report =
        gradation::report::GradationReport::build(&b.gradation, None, &gradation::report::ReportOptions::default())
            .map_err(|e| body_fault(e.into()))?;
    let out = super::blend::blend_output(&b, report).map_err(body_fault)?;
    serde_json::to_value(&out).map_err(|e| Fault::new("body", e))
}

fn plot_blend(q: &Query, body: &[u8]) -> Result<String, Fault> {
    let b = blended(q, body)?;
    let opts = gradation::report::ReportOptions::default();
    let report =
        gradation::report::GradationReport::build(&b.gradation, None, &opts).map_err(|e| body_fault(e.into()))?;
    let mut overlays = Vec::new();
    if let Some(d) = &b.design {
        let all = d.coarse.iter().chain(&d.fine).map(|(g, _)| g).chain(d.filler.as_ref().map(|(g, _)| g));
        for (i, g) in all.enumerate() {
            overlays.push((g.name.clone().unwrap_or_else(|| format!("stockpile {}", i + 1)), g.gradation.clone()));
        }
    } else {
        let s = text(body)?;
        for (i, c) in gradation::io::blend_from_toml_str(s, "blend", &mut no_files)
            .map_err(|e| body_fault(e.into()))?
            .into_iter()
            .enumerate()
        {
            overlays.push((c.stockpile.name.unwrap_or_else(|| format!("stockpile {}", i + 1)), c.stockpile.gradation));
        }
    }
    let cp = report.control_points_nmas_mm.and_then(|n| opts.control_points.for_nmas(n).cloned());
    let zone = report
        .nmas_mm
        .and_then(|n| gradation::superpave::ControlPointTable::superpave_restricted_zone().for_nmas(n).cloned());
    let marks = super::plot::Marks { control: cp.as_ref(), restricted_zone: zone.as_ref() };
    let title = format!("Blend ({})", b.method);
    super::plot::chart_svg(&title, &b.gradation, &overlays, &report, marks).map_err(body_fault)
}

fn plot_zones(body: &[u8]) -> Result<String, Fault> {
    let b = super::blend::bailey_from_str(text(body)?, "design", None, None).map_err(body_fault)?;
    let (d, bb) = b.design.as_ref().zip(b.bailey.as_ref()).ok_or_else(|| Fault::new("body", "not a Bailey design"))?;
    let (r, pair, t) = super::zones::bailey_zones(d, bb).map_err(body_fault)?;
    super::zones::plot_svg(&pair, &t, r.mff_pct).map_err(body_fault)
}

fn volumetrics(body: &[u8]) -> Result<serde_json::Value, Fault> {
    let r = super::volumetrics::report_from_toml_str(text(body)?, "specimen").map_err(body_fault)?;
    serde_json::to_value(&r).map_err(|e| Fault::new("body", e))
}

const COMPACTION_PARAMS: &[&str] =
    &["gmm", "final_gmb", "mass", "diameter", "nini", "ndes", "nmax", "esals", "resolution", "lp_rule", "name"];

fn compaction_args(q: &Query) -> Result<super::compaction::AnalysisArgs, Fault> {
    let gmm = q.parse_opt("gmm")?.ok_or_else(|| Fault::new("gmm", "gmm (maximum specific gravity) is required"))?;
    Ok(super::compaction::AnalysisArgs {
        log: q.get("name").unwrap_or("log").to_string(),
        gmm,
        final_gmb: q.parse_opt("final_gmb")?,
        mass: q.parse_opt("mass")?,
        diameter: q.parse_or("diameter", 150.0)?,
        nini: q.parse_opt("nini")?,
        ndes: q.parse_opt("ndes")?,
        nmax: q.parse_opt("nmax")?,
        esals: q.parse_opt("esals")?,
        resolution: q.parse_or("resolution", 0.1)?,
        lp_rule: q.get("lp_rule").unwrap_or("2-1").to_string(),
        cei_baseline: 0.0,
        area: "trapezoid".into(),
        sheet: None,
    })
}

fn compaction(
    q: &Query,
    body: &[u8],
) -> Result<(mixdesign::compaction::CompactionCurve, mixdesign::compaction::CompactionReport, String), Fault> {
    let a = compaction_args(q)?;
    let (g, h) = super::compaction::log_from_csv_str(text(body)?, &a.log).map_err(body_fault)?;
    let (curve, r) = super::compaction::analyse_log(g, h, &a).map_err(body_fault)?;
    crate::out::check_finite(&r).map_err(body_fault)?;
    Ok((curve, r, a.log))
}

/// Answers one request (no I/O: the server loop and the tests call it).
pub fn handle(method: &str, url: &str, body: &[u8]) -> Reply {
    let path = url.split_once('?').map(|(p, _)| p).unwrap_or(url);
    if method == "GET" {
        return match path {
            "/" | "/index.html" => Reply::ok("text/html; charset=utf-8", INDEX_HTML),
            "/app.js" => Reply::ok("text/javascript; charset=utf-8", APP_JS),
            "/style.css" => Reply::ok("text/css; charset=utf-8", STYLE_CSS),
            p => match p.strip_prefix("/examples/").and_then(|n| EXAMPLES.iter().find(|e| e.0 == n)) {
                Some((_, t)) => Reply::ok("text/plain; charset=utf-8", *t),
                None if p.starts_with("/api/") => Reply::error(405, "method", "the API takes POST requests"),
                None => Reply::error(404, "path", &format!("no page at {p}")),
            },
        };
    }
    if method != "POST" {
        return Reply::error(405, "method", &format!("method {method} is not served"));
    }
    let svg = |r: Result<String, Fault>| r.map(|s| Reply::ok("image/svg+xml", s));
    let json = |r: Result<serde_json::Value, Fault>| r.map(|v| Reply::json(&v));
    let result = match path {
        "/api/gradation" => {
            Query::parse(url, &["format", "name"]).and_then(|q| json(parse_gradation(&q, body).and_then(report_json)))
        }
        "/api/gradation/xlsx" => {
            Query::parse(url, &["sheet"]).and_then(|q| json(parse_xlsx(&q, body).and_then(report_json)))
        }
        "/api/stockpile" => Query::parse(url, &["format", "name"])
            .and_then(|q| parse_gradation(&q, body).map(|f| Reply::json(&file_json(&f)))),
        "/api/stockpile/xlsx" => {
            Query::parse(url, &["sheet"]).and_then(|q| parse_xlsx(&q, body).map(|f| Reply::json(&file_json(&f))))
        }
        "/api/design" => Query::parse(url, &[]).and_then(|_| json(design(body))),
        "/api/blend" => Query::parse(url, &["method"]).and_then(|q| json(blend(&q, body))),
        "/api/volumetrics" => Query::parse(url, &[]).and_then(|_| json(volumetrics(body))),
        "/api/compaction" => Query::parse(url, COMPACTION_PARAMS).and_then(|q| {
            let (_, r, _) = compaction(&q, body)?;
            json(serde_json::to_value(&r).map_err(|e| Fault::new("body", e)))
        }),
        "/api/plot/blend" => Query::parse(url, &["method"]).and_then(|q| svg(plot_blend(&q, body))),
        "/api/plot/zones" => Query::parse(url, &[]).and_then(|_| svg(plot_zones(body))),
        "/api/plot/compaction" => Query::parse(url, COMPACTION_PARAMS).and_then(|q| {
            let (curve, r, name) = compaction(&q, body)?;
            svg(super::compaction::plot_svg(&name, &curve, &r).map_err(body_fault))
        }),
        p => return Reply::error(404, "path", &format!("no endpoint {p}")),
    };
    result.unwrap_or_else(|f| Reply::error(400, &f.field, &f.message))
}

/// Whether a `Host` header names this computer (`localhost`, `127.x.y.z`, `[::1]`, with or without a port).
pub fn is_loopback_host(host: &str) -> bool {
    let h = host.trim();
    let name = if let Some(rest) = h.strip_prefix('[') {
        rest.split_once(']').map(|(a, _)| a).unwrap_or(rest)
    } else {
        h.rsplit_once(':').map(|(a, _)| a).unwrap_or(h)
    };
    name.eq_ignore_ascii_case("localhost") || name.parse::<IpAddr>().is_ok_and(|a| a.is_loopback())
}

/// Reads a request body of at most [`MAX_BODY_BYTES`]; `None` when it is larger.
fn read_body(req: &mut tiny_http::Request) -> std::io::Result<Option<Vec<u8>>> {
    if req.body_length().is_some_and(|n| n > MAX_BODY_BYTES) {
        return Ok(None);
    }
    let mut buf = Vec::new();
    req.as_reader().take(MAX_BODY_BYTES as u64 + 1).read_to_end(&mut buf)?;
    Ok((buf.len() <= MAX_BODY_BYTES).then_some(buf))
}

fn serve_one(req: &mut tiny_http::Request, loopback_only: bool) -> Reply {
    if loopback_only {
        let host = req.headers().iter().find(|h| h.field.equiv("Host")).map(|h| h.value.as_str().to_string());
        if !host.as_deref().is_some_and(is_loopback_host) {
            return Reply::error(403, "Host", "this server answers only requests addressed to localhost");
        }
    }
    let body = match read_body(req) {
        Ok(Some(b)) => b,
        Ok(None) => {
            return Reply::error(413, "body", &format!("the request body is larger than {MAX_BODY_BYTES} bytes"))
        }
        Err(e) => return Reply::error(400, "body", &format!("reading the request body: {e}")),
    };
    handle(req.method().as_str(), req.url(), &body)
}

fn header(name: &str, value: &str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("static header is valid")
}

/// Runs `aggpack serve` until interrupted.
pub fn run(a: Args) -> Result<()> {
    if !a.bind.is_loopback() && !a.allow_remote {
        bail!(
            "--bind {}: not a loopback address; the page has no authentication, so serving other computers \
             needs --allow-remote as well",
            a.bind
        );
    }
    let server =
        tiny_http::Server::http((a.bind, a.port)).map_err(|e| anyhow!("--port {}: binding {}: {e}", a.port, a.bind))?;
    let addr = server.server_addr().to_ip().context("the server has no IP address")?;
    let shown = if addr.ip().is_loopback() { format!("localhost:{}", addr.port()) } else { addr.to_string() };
    println!("aggpack serve: open http://{shown}/ in a browser (Ctrl-C stops the server)");
    std::io::stdout().flush()?;
    let loopback_only = a.bind.is_loopback();
    for mut req in server.incoming_requests() {
        let reply = serve_one(&mut req, loopback_only);
        let response = tiny_http::Response::from_data(reply.body)
            .with_status_code(reply.status)
            .with_header(header("Content-Type", reply.content_type))
            .with_header(header("X-Content-Type-Options", "nosniff"))
            .with_header(header("Cache-Control", "no-store"))
            .with_header(header(
                "Content-Security-Policy",
                "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'",
            ));
        let _ = req.respond(response);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn json_of(r: &Reply) -> serde_json::Value {
        serde_json::from_slice(&r.body).unwrap()
    }

    #[test]
    fn loopback_hosts() {
        for h in ["localhost", "localhost:8480", "127.0.0.1:1", "[::1]:80", "LOCALHOST"] {
            assert!(is_loopback_host(h), "{h}");
        }
        for h in ["example.com", "attacker.localhost.example:80", "10.0.0.1:8480", "", "[::2]:80"] {
            assert!(!is_loopback_host(h), "{h}");
        }
    }

    #[test]
    fn query_parameters_are_decoded_and_unknown_ones_refused() {
        let q = Query::parse("/api/x?name=a%20b+c&gmm=2.5", &["name", "gmm"]).ok().unwrap();
        assert_eq!(q.get("name"), Some("a b c"));
        assert_eq!(q.parse_opt::<f64>("gmm").ok().unwrap(), Some(2.5));
        let e = Query::parse("/api/x?gmmm=2.5", &["gmm"]).err().unwrap();
        assert_eq!(e.field, "gmmm");
        let e = Query::parse("/api/x?gmm=%zz", &["gmm"]).err().unwrap();
        assert_eq!(e.field, "gmm");
    }

    #[test]
    fn a_file_reference_is_refused() {
        let r = handle("POST", "/api/blend?method=mass", b"[[stockpile]]\nfile = \"/etc/passwd\"\nmass_pct = 100\n");
        assert_eq!(r.status, 400);
        let v = json_of(&r);
        assert_eq!(v["field"], "body");
        assert!(v["error"].as_str().unwrap().contains("file references"), "{v}");
    }
}
