//! The compactor export (`peer_io::compactor`): the deck against its reviewed golden copy (rewrite with
//! `AGGPACK_BLESS=1 cargo test -p peer-io --test compactor` after a deliberate change, and review the diff), the
//! mould's angular velocity in the deck against the compactor's kinematics, the mould mesh, the refusals, and the
//! import of a real LIGGGHTS run of the CI-size specimen (`fixtures/peers/export/runs/tiny.compactor.liggghts`,
//! `mpirun -np 2`, its dumps cut to their last frame).

use dem_core::law::LinearCoulomb;
use peer_io::compactor::{check_compactor, export_compactor, import, parse_ram_log, CompactorRun, RUN_FILE};
use peer_io::{ExportOptions, Peer, PeerError};
use sgc_sim::compactor::Gyrator;
use sgc_sim::measure::CentralZone;
use sgc_sim::SgcSpec;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tiny() -> SgcSpec {
    SgcSpec::load(&root().join("fixtures/examples/sgc/tiny.toml")).unwrap()
}

/// A small evaluator of LAMMPS equal-style expressions as the deck writes them: numbers, `v_t`, `+ - * /`,
/// `< >=`, unary minus, parentheses, `sin` and `cos`.
struct Expr<'a> {
    s: &'a [u8],
    at: usize,
    t: f64,
}

impl Expr<'_> {
    fn peek(&self) -> Option<u8> {
        self.s.get(self.at).copied()
    }
    fn eat(&mut self, w: &str) -> bool {
        if self.s[self.at..].starts_with(w.as_bytes()) {
            self.at += w.len();
            true
        } else {
            false
        }
    }
    fn compare(&mut self) -> f64 {
        let a = self.sum();
        if self.eat(">=") {
            f64::from(u8::from(a >= self.sum()))
        } else if self.eat("<") {
            f64::from(u8::from(a < self.sum()))
        } else if self.eat(">") {
            f64::from(u8::from(a > self.sum()))
        } else {
            a
        }
    }
    fn sum(&mut self) -> f64 {
        let mut a = self.product();
        loop {
            if self.eat("+") {
                a += self.product();
            } else if self.peek() == Some(b'-') {
                self.at += 1;
                a -= self.product();
            } else {
                return a;
            }
        }
    }
    fn product(&mut self) -> f64 {
        let mut a = self.unary();
        loop {
            if self.eat("*") {
                a *= self.unary();
            } else if self.eat("/") {
                a /= self.unary();
            } else {
                return a;
            }
        }
    }
    fn unary(&mut self) -> f64 {
        if self.eat("-") {
            return -self.unary();
        }
        if self.eat("(") {
            let v = self.compare();
            assert!(self.eat(")"), "unclosed parenthesis at {}", self.at);
            return v;
        }
        if self.eat("v_t") {
            return self.t;
        }
        for (name, f) in [("cos(", f64::cos as fn(f64) -> f64), ("sin(", f64::sin)] {
            if self.eat(name) {
                let v = self.compare();
                assert!(self.eat(")"));
                return f(v);
            }
        }
        let start = self.at;
        while let Some(c) = self.peek() {
            let exp_sign = (c == b'-' || c == b'+') && self.at > start && self.s[self.at - 1] == b'e';
            if c.is_ascii_digit() || c == b'.' || c == b'e' || exp_sign {
                self.at += 1;
            } else {
                break;
            }
        }
        std::str::from_utf8(&self.s[start..self.at]).unwrap().parse().unwrap_or_else(|_| panic!("number at {start}"))
    }
}

fn eval(expr: &str, t: f64) -> f64 {
    let mut e = Expr { s: expr.as_bytes(), at: 0, t };
    let v = e.compare();
    assert_eq!(e.at, expr.len(), "{expr}: stopped at {}", e.at);
    v
}

fn variable<'a>(deck: &'a str, name: &str) -> &'a str {
    let line = deck.lines().find(|l| l.starts_with(&format!("variable {name} equal "))).unwrap();
    line.split_once(" equal ").unwrap().1.trim_matches('"')
}

#[test]
fn the_compactor_deck_matches_its_golden_copy_and_the_compactors_motion() {
    let spec = tiny();
    let g = Gyrator::<LinearCoulomb>::prepare(&spec, &mut sgc_sim::Silent).unwrap();
    let (deck, run) = export_compactor(&spec, &g, &ExportOptions { peer: Peer::Liggghts, dump_every: 12777 }).unwrap();
    let golden = root().join("fixtures/peers/export/tiny.compactor.liggghts.in");
    if std::env::var_os("AGGPACK_BLESS").is_some() {
        std::fs::write(&golden, &deck.input).unwrap();
    } else {
        let want = std::fs::read_to_string(&golden).unwrap();
        assert_eq!(deck.input, want, "{} differs from the export (AGGPACK_BLESS=1 rewrites it)", golden.display());
    }
    // The run file round-trips.
    let text = &deck.extra.iter().find(|(n, _)| n == RUN_FILE).unwrap().1;
    let back: CompactorRun = toml::from_str(text).unwrap();
    assert_eq!(back, run);
    assert_eq!(run.spheres, g.scene().spheres().len());
    // Omega(t) of the three movers is the compactor's no-spin angular velocity, through the ramp and gyrations.
    let kin = g.kinematics();
    let w: Vec<&str> = ["wx", "wy", "wz"].iter().map(|n| variable(&deck.input, n)).collect();
    let period = kin.period_s();
    for k in 0..200 {
        let t = kin.tilt_ramp_s() * 1.5 * k as f64 / 40.0 + if k > 40 { 0.37 * period * (k - 40) as f64 } else { 0.0 };
        let want = kin.state(t).angular_velocity_rad_s;
        let scale = kin.angular_frequency_rad_s() * kin.internal_angle_rad();
        for c in 0..3 {
            let got = eval(w[c], t);
            assert!((got - want[c]).abs() <= 1e-9 * scale, "t = {t}: component {c} {got} against {}", want[c]);
        }
    }
    // The mould mesh: `facets` flat facets whose polygon has the circle's area, normals towards the axis.
    let stl = &deck.extra.iter().find(|(n, _)| n == "mould.stl").unwrap().1;
    let facets = stl.matches("facet normal").count();
    assert_eq!(facets, 2 * run.mould_facets);
    let area = 0.5
        * run.mould_facets as f64
        * run.mould_vertex_radius_m.powi(2)
        * (2.0 * std::f64::consts::PI / run.mould_facets as f64).sin();
    assert!((area / run.area_m2 - 1.0).abs() < 1e-12, "{area} against {}", run.area_m2);
    for line in stl.lines().filter(|l| l.trim_start().starts_with("vertex")) {
        let v: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        assert!(((v[0] * v[0] + v[1] * v[1]).sqrt() / run.mould_vertex_radius_m - 1.0).abs() < 1e-12);
    }
    // The data file holds the scene's spheres to the bit.
    let sp = g.scene().spheres();
    let atoms = deck.data.split("\nAtoms\n\n").nth(1).unwrap().split("\n\n").next().unwrap();
    for (i, line) in atoms.lines().enumerate() {
        let v: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0] as usize, i + 1);
        assert_eq!(v[2].to_bits(), (2.0 * sp.radius[i]).to_bits());
        for c in 0..3 {
            assert_eq!(v[4 + c].to_bits(), sp.pos[i][c].to_bits());
        }
    }
}

#[test]
fn what_the_peer_cannot_run_is_refused_naming_it() {
    let spec = tiny();
    let named = |r: Result<_, PeerError>, what: &str| match r {
        Err(PeerError::Unsupported { what: w, .. }) => assert!(w.contains(what), "{w}"),
        other => panic!("{what}: {other:?}"),
    };
    named(check_compactor(&spec, Peer::Lammps), "compactor specimen");
    let mut s = spec.clone();
    s.material.contact = sgc_sim::spec::ContactModel::Burgers;
    named(check_compactor(&s, Peer::Liggghts), "material.contact");
    let mut s = spec.clone();
    s.material.cundall_damping = 0.1;
    named(check_compactor(&s, Peer::Liggghts), "material.cundall_damping");
    let s = SgcSpec::load(&root().join("fixtures/examples/sgc/burgers-tiny.toml")).unwrap();
    assert!(check_compactor(&s, Peer::Liggghts).is_err());
    assert!(check_compactor(&spec, Peer::Liggghts).is_ok());
}

#[test]
fn a_real_liggghts_run_reads_back_as_the_compactors_report() {
    let dir = root().join("fixtures/peers/export/runs/tiny.compactor.liggghts");
    let r = import(&dir).unwrap();
    let run = &r.run;
    assert_eq!(r.gyrations.len() as u32, run.gyrations);
    // Each gyration takes the first ram-log line at or after its end, and %Gmm from that height.
    let log = parse_ram_log(&std::fs::read_to_string(dir.join("ram.txt")).unwrap(), "ram.txt").unwrap();
    for g in &r.gyrations {
        let t_end = run.tilt_ramp_s + f64::from(g.gyration) * run.period_s;
        let k = log.iter().position(|l| l[0] >= t_end - 0.5 * run.dt_s).unwrap();
        assert_eq!(g.time_s, log[k][0]);
        assert!(k == 0 || log[k - 1][0] < t_end);
        assert_eq!(g.height_mm, log[k][1] * 1e3);
        let gmm = 100.0 * run.solid_volume_m3 * run.internal_angle_rad.cos() / (run.area_m2 * log[k][1]);
        assert!((g.pct_gmm - gmm).abs() < 1e-12);
        // The peer's servo held the load: within 1 % of F_t at the end of each gyration.
        assert!((g.ram_force_n / run.target_force_n - 1.0).abs() < 0.01, "{g:?}");
    }
    // The final measures against the generic frame analysis of the same dumps (another code path).
    let frames = peer_io::read_dump(&dir.join("atoms.dump")).unwrap();
    let atoms = peer_io::dump::Atoms::from_frame(frames.last().unwrap(), "atoms.dump").unwrap();
    let h = log.last().unwrap()[1];
    let opts = peer_io::report::ImportOptions {
        zone: Some(CentralZone::dissertation([0.0, 0.0], run.mould_radius_m, 0.0, h).unwrap()),
        coarse_min_radius_m: run.coarse_min_radius_m,
        rdf_rel_tol: 0.02,
        ..Default::default()
    };
    let a = peer_io::report::analyse(&atoms, None, &opts).unwrap();
    let z = a.zone.unwrap();
    assert_eq!(r.measures.zone_solid_fraction, z.solid_fraction.solid_fraction);
    assert_eq!(r.measures.cn_c, z.coarse_coordination.map(|c| c.cn_c));
    assert!(r.force_pdf.is_some(), "{:?}", r.force_pdf_note);
}

#[test]
fn a_cut_or_malformed_ram_log_is_refused_with_its_line() {
    let line_of = |text: &str| match parse_ram_log(text, "ram.txt") {
        Err(PeerError::Dump { line, .. }) => line,
        other => panic!("{text:?}: {other:?}"),
    };
    assert_eq!(line_of("# t z f\n0.1 0.005 30\n0.2 0.005\n"), 3);
    assert_eq!(line_of("# t z f\n0.1 0.005 30\n0.1 0.005 30\n"), 3);
    assert_eq!(line_of("0.1 0.005 x\n"), 1);
    assert_eq!(line_of("0.1 nan 3\n"), 1);
    assert_eq!(parse_ram_log("# only a title\n", "ram.txt").unwrap().len(), 0);
    match import(Path::new("/nonexistent-compactor-export")) {
        Err(PeerError::Io { path, .. }) => assert!(path.ends_with(RUN_FILE), "{path}"),
        other => panic!("{other:?}"),
    }
}
