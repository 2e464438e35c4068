//! Output files that survive an interruption.
//!
//! [`RowWriter`] gathers whole CSV records in memory (written by the `csv` crate: fields, quoting
//! where a field needs it, `\n` after each record) and hands each block to the file with one
//! `write_all` on an unbuffered [`File`], every [`FLUSH_ROWS`] rows or [`FLUSH_SECONDS`] of wall
//! time. A killed process therefore leaves a file whose complete lines are all valid rows
//! (the kernel writes a block of a regular file whole, so in practice even the last line is
//! complete). [`write_atomic`] writes small files (summary.json) through a temporary file and a
//! rename, so a reader sees the old or the new file, never half of one.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Rows gathered before a write.
pub const FLUSH_ROWS: usize = 256;
/// Longest wall time a row waits in memory, s.
pub const FLUSH_SECONDS: f64 = 0.25;

/// A CSV file written in blocks of whole lines.
#[derive(Debug)]
pub struct RowWriter {
    path: PathBuf,
    file: File,
    /// The pending records, as the csv crate writes them.
    block: csv::Writer<Vec<u8>>,
    pending: usize,
    last_write: Instant,
    /// Bytes on disk (the header included; pending rows excluded).
    written: u64,
    /// Rows written or pending (the header excluded).
    pub rows: usize,
}

impl RowWriter {
    /// Creates (truncates) `path` and writes the `header` record at once.
    pub fn create<I, F>(path: &Path, header: I) -> std::io::Result<Self>
    where
        I: IntoIterator<Item = F>,
        F: AsRef<[u8]>,
    {
        let mut file = File::create(path)?;
        let mut block = records();
        block.write_record(header).map_err(std::io::Error::other)?;
        let header = block.into_inner().map_err(|e| e.into_error())?;
        file.write_all(&header)?;
        Ok(Self::at(path, file, header.len() as u64, 0))
    }

    fn at(path: &Path, file: File, written: u64, rows: usize) -> Self {
        Self {
            path: path.to_path_buf(),
            file,
            block: records(),
            pending: 0,
            last_write: Instant::now(),
            written,
            rows,
        }
    }

    /// Opens `path` to go on where a checkpoint left it: cut back to its first `bytes` bytes
    /// (what was on disk at the checkpoint, [`RowWriter::flush_all`]) holding `rows` rows.
    /// Errors if the file is shorter than that (it is not the file the checkpoint saw).
    pub fn reopen(path: &Path, bytes: u64, rows: usize) -> std::io::Result<Self> {
        let file = std::fs::OpenOptions::new().write(true).open(path)?;
        let len = file.metadata()?.len();
        if len < bytes {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("it has {len} bytes, fewer than the {bytes} the checkpoint wrote"),
            ));
        }
        file.set_len(bytes)?;
        let mut file = file;
        std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0))?;
        Ok(Self::at(path, file, bytes, rows))
    }

    /// Writes the pending rows, syncs the file, and returns its length in bytes (for a
    /// checkpoint).
    pub fn flush_all(&mut self) -> std::io::Result<u64> {
        self.flush()?;
        self.file.sync_data()?;
        Ok(self.written)
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds one row (without its newline); writes the block when it is due.
    pub fn row<I, F>(&mut self, fields: I) -> std::io::Result<()>
    where
        I: IntoIterator<Item = F>,
        F: AsRef<[u8]>,
    {
        self.block.write_record(fields).map_err(std::io::Error::other)?;
        self.pending += 1;
        self.rows += 1;
        self.maybe_flush()
    }

    /// Writes the block if it is big or old enough.
    pub fn maybe_flush(&mut self) -> std::io::Result<()> {
        if self.pending >= FLUSH_ROWS
            || (self.pending > 0 && self.last_write.elapsed() >= Duration::from_secs_f64(FLUSH_SECONDS))
        {
            self.flush()
        } else {
            Ok(())
        }
    }

    /// Writes the pending rows now.
    pub fn flush(&mut self) -> std::io::Result<()> {
        if self.pending > 0 {
            let bytes =
                std::mem::replace(&mut self.block, records()).into_inner().map_err(|e| e.into_error())?;
            self.file.write_all(&bytes)?;
            self.written += bytes.len() as u64;
        }
        self.pending = 0;
        self.last_write = Instant::now();
        Ok(())
    }

    /// Writes the pending rows and syncs the file to disk.
    pub fn finish(mut self) -> std::io::Result<usize> {
        self.flush()?;
        self.file.sync_all()?;
        Ok(self.rows)
    }
}

/// A CSV writer into memory: no header handling of its own, `\n` after each record.
fn records() -> csv::Writer<Vec<u8>> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new())
}

/// The temporary file [`write_atomic`] writes `name` through.
pub fn temporary(name: &str) -> String {
    format!("{name}.tmp")
}

/// Shortest round-trip decimal, in exponent form when it would be very long.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Writes `contents` to `path` through `path.tmp` ([`temporary`]) and a rename.
pub fn write_atomic(path: &Path, contents: &str) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_os_string();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut file = File::create(&tmp)?;
        file.write_all(contents.as_bytes())?;
        file.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_reach_the_file_in_whole_blocks() {
        let dir = std::env::temp_dir().join(format!("bucklebot-output-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let path = dir.join("rows.csv");
        let mut w = match RowWriter::create(&path, ["a", "b"]) {
            Ok(w) => w,
            Err(e) => panic!("{e}"),
        };
        for k in 0..(FLUSH_ROWS + 3) {
            assert!(w.row([k.to_string(), (2 * k).to_string()]).is_ok());
        }
        // One full block is on disk, three rows wait in memory.
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(text.lines().count(), 1 + FLUSH_ROWS);
        assert!(text.ends_with('\n'));
        assert_eq!(w.finish().ok(), Some(FLUSH_ROWS + 3));
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(text.lines().count(), 1 + FLUSH_ROWS + 3);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
