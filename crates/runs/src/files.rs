//! Output files: every file is written under a temporary name beside its final one, flushed,
//! synced and renamed into place, so an interrupted run never leaves a half-written file that
//! looks whole. Every file the workspace writes goes through [`write_atomic`].

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::Error;

/// The temporary name `path` is written under before it is renamed into place.
pub(crate) fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `vmc train`'s learning curve, `trial,error,error_gross` and one row per trial: the
/// bytes the `csv` writer wrote from `to_string()` fields (no field needs quoting), through one
/// reused buffer. The floats go through `Display` itself: `ryu`'s shortest digits differ from it
/// where two shortest forms are equally close (`-1149636667324797.2` vs `.3`), so it would not keep
/// the bytes.
pub(crate) fn write_learning_curve(
    w: &mut impl Write,
    errors: &[f64],
    errors_gross: &[f64],
) -> io::Result<()> {
    w.write_all(b"trial,error,error_gross\n")?;
    let (mut line, mut ib) = (Vec::with_capacity(64), itoa::Buffer::new());
    for (t, (&e, &g)) in errors.iter().zip(errors_gross).enumerate() {
        line.clear();
        line.extend_from_slice(ib.format(t).as_bytes());
        line.push(b',');
        write!(line, "{e},{g}")?;
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

/// Writes a file through `write`, atomically (temporary file, flush, sync, rename).
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), Error> {
    let tmp = temporary_path(path);
    let io = |action, path: &Path| {
        let path = path.to_owned();
        move |source| Error::Io {
            action,
            path,
            source,
        }
    };
    let file = File::create(&tmp).map_err(io("create", &tmp))?;
    let mut w = BufWriter::new(file);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(io("write", &tmp))?;
    w.into_inner()
        .map_err(|e| e.into_error())
        .and_then(|f| f.sync_all())
        .map_err(io("write", &tmp))?;
    std::fs::rename(&tmp, path).map_err(io("move into place", path))
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Creates the directory `dir` and its parents, if missing.
pub fn create_dir(dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        action: "create",
        path: dir.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The learning-curve writer writes the bytes of the `csv` writer it replaced.
    #[test]
    fn learning_curve_bytes_are_the_csv_writers() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            match state % 4 {
                0 => f64::from_bits(state),
                1 => f64::NAN,
                _ => (state >> 11) as f64 / (1u64 << 53) as f64 * 0.1,
            }
        };
        let errors: Vec<f64> = (0..5000).map(|_| next()).collect();
        let gross: Vec<f64> = (0..5000).map(|_| next()).collect();
        let mut csv = csv::Writer::from_writer(Vec::new());
        csv.write_record(["trial", "error", "error_gross"]).unwrap();
        for (t, (e, g)) in errors.iter().zip(&gross).enumerate() {
            csv.write_record([t.to_string(), e.to_string(), g.to_string()])
                .unwrap();
        }
        let want = csv.into_inner().unwrap();
        let mut got = Vec::new();
        write_learning_curve(&mut got, &errors, &gross).unwrap();
        assert!(got == want);
    }

    #[test]
    fn writes_and_overwrites_without_leaving_the_temporary() {
        let dir = std::env::temp_dir().join(format!("vmc-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        write_bytes(&p, b"one").unwrap();
        write_bytes(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(!temporary_path(&p).exists());
        let failed = write_atomic(&p, |_| Err(io::Error::other("interrupted")));
        assert!(matches!(
            failed,
            Err(Error::Io {
                action: "write",
                ..
            })
        ));
        assert_eq!(
            std::fs::read(&p).unwrap(),
            b"two",
            "a failed write keeps the old file"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_the_temporary_file() {
        let dir = std::env::temp_dir().join(format!("vmc-output-missing-{}", std::process::id()));
        let e = write_bytes(&dir.join("fig1.svg"), b"<svg/>").unwrap_err();
        assert!(e.to_string().contains("fig1.svg.tmp"), "{e}");
        assert!(!dir.exists());
    }
}
