//! CSV tables written atomically, through aoba-channel's one atomic writer
//! ([`aoba_channel::outdir::write_atomic`]: a synced temporary sibling renamed
//! onto the final name, then the folder synced).

use anyhow::Result;
use aoba_channel::outdir::write_atomic;
use std::path::Path;

/// Write a CSV table atomically: a header and rows of cells.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s += &r.join(",");
        s.push('\n');
    }
    Ok(write_atomic(path, s.as_bytes())?)
}
