//! The bad-input table (`fixtures/examples/bad/cases.csv`): each malformed input gives its
//! clear error (naming the field/sieve and the value), never a panic. The same table is run
//! through the CLI by the aggpack crate's tests.

use gradation::io::{self, GradationFile};
use gradation::GradationError;
use std::path::{Path, PathBuf};

fn bad_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/examples/bad")
}

fn load_rel(base: &Path) -> impl FnMut(&str) -> Result<GradationFile, GradationError> + '_ {
    move |f: &str| {
        let p = base.join(f);
        let s = std::fs::read_to_string(&p)
            .map_err(|e| GradationError::Parse { context: f.into(), message: e.to_string() })?;
        io::from_str_by_name(&s, f)
    }
}

fn run_case(file: &str, command: &str) -> Result<(), GradationError> {
    let dir = bad_dir();
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    match command {
        "gradation" => io::from_str_by_name(&text, file).map(|_| ()),
        "blend" => {
            let mut load = load_rel(&dir);
            let comps = io::blend_from_toml_str(&text, file, &mut load)?;
            let parts: Vec<_> = comps.iter().map(|c| (&c.stockpile.gradation, c.mass_pct)).collect();
            gradation::blend(&parts).map(|_| ())
        }
        other => panic!("unknown command {other} in cases.csv"),
    }
}

#[test]
fn every_bad_input_gives_its_error() {
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_path(bad_dir().join("cases.csv")).unwrap();
    let mut n = 0;
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let (file, command, expect) = (&rec[0], &rec[1], &rec[2]);
        let err = run_case(file, command).expect_err(file).to_string();
        assert!(err.contains(expect), "{file}: message {err:?} lacks {expect:?}");
        n += 1;
    }
    assert!(n >= 10, "only {n} cases");
}

#[test]
fn library_constructors_refuse_bad_values() {
    use gradation::Gradation;
    let cases: Vec<(Vec<f64>, Vec<f64>, &str)> = vec![
        (vec![12.5, 9.5], vec![100.0, f64::INFINITY], "finite"),
        (vec![12.5, f64::NAN], vec![100.0, 50.0], "sieve_mm[1] (zero-based)"),
        (vec![12.5, 0.0], vec![100.0, 50.0], "must be > 0, got 0"),
        (vec![12.5, -1.0], vec![100.0, 50.0], "must be > 0, got -1"),
        (vec![], vec![], "empty"),
    ];
    for (s, p, expect) in cases {
        let e = Gradation::new(s, p).unwrap_err().to_string();
        assert!(e.contains(expect), "{e}");
    }
    let g = Gradation::new(vec![12.5, 9.5, 4.75], vec![100.0, 90.0, 10.0]).unwrap();
    assert!(gradation::blend(&[(&g, 50.0), (&g, 50.04)]).is_ok(), "within the 0.05 tolerance");
    assert!(gradation::blend(&[(&g, 50.0), (&g, 50.06)]).is_err());
    assert!(gradation::blend(&[(&g, -5.0), (&g, 105.0)]).unwrap_err().to_string().contains("-5"));
    assert!(g.passing_at(2.0).unwrap_err().to_string().contains("outside the sieves"));
}
