//! An append-only CSV that survives being killed: the results file of a sweep.
//!
//! Unlike every other output (written to a temporary file and renamed), a sweep's CSV is written
//! as it goes so that an interrupted sweep keeps what it finished. Each row is one `write` of a
//! complete line followed by a flush; a process killed mid-write can leave at most one partial
//! last line, which [`Journal::open`] cuts off before appending. Reopening the same file with the
//! same header resumes: the first column (the point number) of every complete row is reported as
//! done.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

pub struct Journal {
    path: PathBuf,
    file: File,
    /// Values of the first column already in the file.
    pub done: HashSet<String>,
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

impl Journal {
    /// Opens `path` for appending rows under `header`: creates it (header first) when absent or
    /// when `fresh`, else resumes it — refusing a file whose header differs.
    pub fn open(path: &Path, header: &[String], fresh: bool) -> Result<Journal, Error> {
        let head = header.join(",");
        let mut done = HashSet::new();
        let exists = path.exists() && !fresh;
        let file = if exists {
            let mut f = OpenOptions::new()
                .read(true)
                .append(true)
                .open(path)
                .map_err(|e| io_err(path, e))?;
            let mut text = String::new();
            f.read_to_string(&mut text).map_err(|e| io_err(path, e))?;
            let complete = text.rfind('\n').map_or(0, |i| i + 1);
            let mut lines = text[..complete].lines();
            match lines.next() {
                Some(h) if h == head => {}
                Some(h) => {
                    return Err(InputError::new(
                        "--csv",
                        format!(
                            "'{}' holds another sweep (header '{h}', expected '{head}')",
                            path.display()
                        ),
                    )
                    .hint("use another file, or --force to start this sweep afresh")
                    .into());
                }
                None => {}
            }
            for line in lines {
                if let Some(first) = line.split(',').next() {
                    done.insert(first.to_string());
                }
            }
            if complete < text.len() {
                // A row cut by a kill: drop it (it will be computed again).
                f.set_len(complete as u64).map_err(|e| io_err(path, e))?;
                f.seek(std::io::SeekFrom::End(0))
                    .map_err(|e| io_err(path, e))?;
            }
            if complete == 0 {
                f.write_all(format!("{head}\n").as_bytes())
                    .map_err(|e| io_err(path, e))?;
            }
            f
        } else {
            let mut f = File::create(path).map_err(|e| io_err(path, e))?;
            f.write_all(format!("{head}\n").as_bytes())
                .map_err(|e| io_err(path, e))?;
            f
        };
        Ok(Journal {
            path: path.to_path_buf(),
            file,
            done,
        })
    }

    /// Appends one row (fields are written as given: no commas or newlines inside).
    pub fn append(&mut self, fields: &[String]) -> Result<(), Error> {
        let line = format!("{}\n", fields.join(","));
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| io_err(&self.path, e))
    }
}
