//! File arguments as a Unix tool takes them: `-` reads stdin (inputs) or writes stdout (outputs),
//! an existing output file is kept unless `--force` is given, every file written is announced on
//! stderr (`wrote PATH`), and a missing output directory is reported by its path.

use anyhow::{anyhow, bail, Context, Result};
use std::io::{Read as _, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// `--force`: replace existing output files.
static FORCE: AtomicBool = AtomicBool::new(false);

/// Sets `--force` (main does, once, from the command line).
pub fn set_force(force: bool) {
    FORCE.store(force, Ordering::Relaxed);
}

/// Whether `--force` was given.
pub fn force() -> bool {
    FORCE.load(Ordering::Relaxed)
}

/// Whether a file argument means stdin or stdout.
pub fn is_std(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How messages name a file argument: `stdin` for `-`, else the path.
pub fn name(path: &Path) -> String {
    if is_std(path) {
        "stdin".into()
    } else {
        path.display().to_string()
    }
}

/// Reads an input file, or stdin for `-`; the error names the file.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    if is_std(path) {
        let mut b = Vec::new();
        std::io::stdin().lock().read_to_end(&mut b).context("reading stdin")?;
        return Ok(b);
    }
    std::fs::read(path).with_context(|| format!("reading {}", path.display()))
}

/// Reads a text input file, or stdin for `-`; the error names the file (and says when it is not UTF-8).
pub fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        anyhow!("{}: not a text file (invalid UTF-8 at byte {})", name(path), e.utf8_error().valid_up_to())
    })
}

/// Checks that an output file may be written: its directory exists (the error names it), and an
/// existing file is replaced only with `--force`. `-` (stdout) always may.
pub fn check_output(path: &Path) -> Result<()> {
    if is_std(path) {
        return Ok(());
    }
    if path.is_dir() {
        bail!("output {}: is a directory; give a file name", path.display());
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!("output {}: the directory {} does not exist (create it first)", path.display(), dir.display());
    }
    if path.exists() && !force() {
        bail!("output {}: the file exists; give --force to replace it", path.display());
    }
    Ok(())
}

/// Says on stderr that a file was written (nothing for stdout).
pub fn announce(path: &Path) {
    if !is_std(path) {
        eprintln!("wrote {}", path.display());
    }
}

/// Writes an output file (or stdout for `-`) with `write`, after [`check_output`], and announces it.
/// The file is written in full to a temporary name beside it and then renamed, so a failed write leaves
/// no partial file and an existing one untouched.
pub fn write_with(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    check_output(path)?;
    if is_std(path) {
        let mut o = std::io::stdout().lock();
        write(&mut o).map_err(|e| e.context("writing the output to stdout"))?;
        return o.flush().map_err(crate::out::stdout_error);
    }
    let tmp = temp_beside(path);
    let result = (|| -> Result<()> {
        let f = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        write(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.context(format!("writing {}", path.display())));
    }
    announce(path);
    Ok(())
}

/// Writes bytes to an output file (or stdout for `-`), as [`write_with`].
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, |w| Ok(w.write_all(bytes)?))
}

/// A temporary name in the directory of `path` (`.NAME.PID.tmp`).
fn temp_beside(path: &Path) -> PathBuf {
    let file = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{file}.{}.tmp", std::process::id()))
}

/// The format of a chart file: `-o -` writes SVG, else the extension decides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChartFormat {
    /// Scalable vector graphics.
    Svg,
    /// PNG bitmap.
    Png,
}

/// The chart format of an output path (`-`: SVG on stdout); other extensions are refused.
pub fn chart_format(output: &Path) -> Result<ChartFormat> {
    if is_std(output) {
        return Ok(ChartFormat::Svg);
    }
    let lower = output.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".svg") {
        Ok(ChartFormat::Svg)
    } else if lower.ends_with(".png") {
        Ok(ChartFormat::Png)
    } else {
        bail!("output {}: unknown chart format; use a .svg or .png file name, or - for SVG on stdout", output.display())
    }
}

/// Draws a chart to `output` (`.svg`, `.png`, or `-` for SVG on stdout), after [`check_output`], and
/// announces it. `svg` draws into an SVG string, `png` into a PNG file at the path it is given.
pub fn write_chart(
    output: &Path,
    svg: impl FnOnce(&mut String) -> Result<()>,
    png: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    let format = chart_format(output)?;
    check_output(output)?;
    match format {
        ChartFormat::Svg => {
            let mut s = String::new();
            svg(&mut s)?;
            write_bytes(output, s.as_bytes())
        }
        ChartFormat::Png => {
            let tmp = temp_beside(output).with_extension("png");
            let r = png(&tmp).and_then(|()| std::fs::rename(&tmp, output).map_err(Into::into));
            if let Err(e) = r {
                let _ = std::fs::remove_file(&tmp);
                return Err(e.context(format!("writing {}", output.display())));
            }
            announce(output);
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_directory_is_named() {
        let e = check_output(Path::new("/nonexistent-dir-aggpack/x.svg")).unwrap_err().to_string();
        assert!(e.contains("the directory /nonexistent-dir-aggpack does not exist"), "{e}");
    }

    #[test]
    fn stdout_needs_no_check_and_charts_on_it_are_svg() {
        assert!(check_output(Path::new("-")).is_ok());
        assert_eq!(chart_format(Path::new("-")).unwrap(), ChartFormat::Svg);
        assert_eq!(chart_format(Path::new("a.PNG")).unwrap(), ChartFormat::Png);
        assert!(chart_format(Path::new("a.pdf")).unwrap_err().to_string().contains("unknown chart format"));
        assert_eq!(name(Path::new("-")), "stdin");
    }
}
