//! Reading `.npz` archives (numpy's zip of `.npy` members) without trusting
//! them: before anything is allocated for a member, the sizes its zip entry
//! and its npy header claim are checked against the bytes the file really
//! holds, so a corrupt or hostile file is an error naming the file and the
//! member, never an abort on a huge allocation. A member's npy header is
//! read first; the member is then read to exactly the length its shape and
//! dtype promise (at most [`MAX_MEMBER_BYTES`]) and refused when its stream
//! is longer, so a deflate stream inflating far beyond what it claims is cut
//! off after that length. Used by the DeepMIMO import and by the data-set
//! reader.

use crate::error::{ChannelError, Result};
use ndarray::ArrayD;
use ndarray_npy::npy::header::Header;
use ndarray_npy::{ReadNpyExt, ReadableElement};
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Deflate expands at most about 1032:1; allow a little more.
const MAX_EXPANSION: u64 = 1100;
/// Longest npy header accepted (numpy itself refuses more than 10000 bytes).
const MAX_HEADER_BYTES: usize = 10_000;
/// Deepest bracket nesting accepted in an npy header.
const MAX_HEADER_DEPTH: usize = 16;
/// Most bytes of one `.npz` member (its npy header and data): 16 GiB.
pub const MAX_MEMBER_BYTES: u64 = 16 << 30;

/// An open `.npz` file.
pub struct NpzFile {
    path: PathBuf,
    file_len: u64,
    zip: zip::ZipArchive<File>,
}

fn format_err(path: &Path, member: Option<&str>, message: impl Into<String>) -> ChannelError {
    let path = match member {
        Some(m) => format!("{} (member `{m}`)", path.display()),
        None => path.display().to_string(),
    };
    ChannelError::Format {
        path,
        message: message.into(),
    }
}

impl NpzFile {
    /// Open `path` and read the zip directory.
    pub fn open(path: &Path) -> Result<Self> {
        let f = File::open(path).map_err(|error| ChannelError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        let file_len = f
            .metadata()
            .map_err(|error| ChannelError::Io {
                path: path.to_path_buf(),
                error,
            })?
            .len();
        let zip = zip::ZipArchive::new(f)
            .map_err(|e| format_err(path, None, format!("not an npz (zip) file: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            file_len,
            zip,
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Member names, in archive order, with one `.npy` suffix stripped.
    pub fn names(&self) -> Vec<String> {
        (0..self.zip.len())
            .filter_map(|i| self.zip.name_for_index(i))
            .map(|n| n.strip_suffix(".npy").unwrap_or(n).to_string())
            .collect()
    }

    /// Read member `name` (or `name.npy`) as an array of `T`.
    pub fn read<T: ReadableElement>(&mut self, name: &str) -> Result<ArrayD<T>> {
        let bytes = self.member_bytes(name)?;
        let fail = |m: String| format_err(&self.path, Some(name), m);
        check_npy_header(&bytes).map_err(fail)?;
        // ndarray_npy allocates the array's data infallibly (an abort when it
        // does not fit): reserve a probe of its size first and free it, so a
        // member too big for the memory left is an error naming it.
        let mut probe: Vec<u8> = Vec::new();
        probe.try_reserve_exact(bytes.len()).map_err(|e| {
            fail(format!(
                "its array needs {} bytes besides the {} read from the file, which do not \
                 fit in the memory available now ({e}): free memory or raise the memory \
                 limit (ulimit -v)",
                bytes.len(),
                bytes.len()
            ))
        })?;
        drop(probe);
        ArrayD::<T>::read_npy(bytes.as_slice()).map_err(|e| fail(format!("{e}")))
    }

    /// The raw bytes of a member, after checking its claimed size.
    fn member_bytes(&mut self, name: &str) -> Result<Vec<u8>> {
        let path = self.path.clone();
        let fail = |m: String| format_err(&path, Some(name), m);
        let index = self
            .zip
            .index_for_name(name)
            .or_else(|| self.zip.index_for_name(&format!("{name}.npy")))
            .ok_or_else(|| fail("no such array in the file".into()))?;
        let file_len = self.file_len;
        let entry = self
            .zip
            .by_index(index)
            .map_err(|e| fail(format!("corrupt zip entry: {e}")))?;
        let (size, packed) = (entry.size(), entry.compressed_size());
        if packed > file_len || size > packed.saturating_mul(MAX_EXPANSION).saturating_add(4096) {
            return Err(fail(format!(
                "corrupt zip entry: claims {size} bytes from {packed} compressed bytes in a file of {file_len} bytes"
            )));
        }
        let read_err = |e: std::io::Error| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => {
                fail("the member ends inside its npy header".to_string())
            }
            std::io::ErrorKind::OutOfMemory => fail(format!(
                "the member does not fit in the memory available now ({e}): free memory or \
                 raise the memory limit"
            )),
            _ => fail(format!("corrupt zip entry: {e}")),
        };
        // The preamble and header first: they say how long the member is.
        let mut entry = entry;
        let mut head = vec![0u8; 10];
        entry.read_exact(&mut head).map_err(read_err)?;
        if &head[..6] != b"\x93NUMPY" {
            return Err(fail("not an npy array (bad magic string)".into()));
        }
        let (start, header_len) = match head[6] {
            1 => (10, u16::from_le_bytes([head[8], head[9]]) as usize),
            2 | 3 => {
                head.resize(12, 0);
                entry.read_exact(&mut head[10..]).map_err(read_err)?;
                let b = &head[8..12];
                (12, u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            }
            v => return Err(fail(format!("unsupported npy version {v}"))),
        };
        if header_len > MAX_HEADER_BYTES {
            return Err(fail(format!(
                "npy header of {header_len} bytes (at most {MAX_HEADER_BYTES})"
            )));
        }
        head.resize(start + header_len, 0);
        entry.read_exact(&mut head[start..]).map_err(read_err)?;
        let promise = promised_data(&head[start..]).map_err(&fail)?;
        let total = (head.len() as u64).saturating_add(promise.bytes);
        if total > MAX_MEMBER_BYTES {
            return Err(fail(format!(
                "npy header claims shape {:?} ({} elements, {total} bytes), more than the \
                 limit of {MAX_MEMBER_BYTES} bytes for one array",
                promise.shape, promise.elements
            )));
        }
        if size != total {
            return Err(fail(format!(
                "corrupt zip entry: claims {size} bytes, its npy header's shape and dtype make {total}"
            )));
        }
        // Read no more than the header promises (one byte more shows a
        // longer stream); the buffer is reserved fallibly, so a member too
        // big for the memory there is is an error, not an abort.
        let mut bytes = Vec::new();
        bytes.try_reserve_exact(total as usize + 1).map_err(|e| {
            fail(format!(
                "the member's {total} bytes do not fit in the memory available now ({e}): \
                     free memory or raise the memory limit"
            ))
        })?;
        bytes.extend_from_slice(&head);
        entry
            .take(total - head.len() as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(read_err)?;
        let got = bytes.len() as u64;
        if got > total {
            return Err(fail(format!(
                "corrupt zip entry: its npy header promises {total} bytes, the stream inflates \
                 to more: refused"
            )));
        }
        if got < total {
            return Err(fail(format!(
                "corrupt zip entry: its npy header promises {total} bytes, the stream holds {got}"
            )));
        }
        Ok(bytes)
    }
}

/// What an npy header promises: its shape, the elements and the data bytes.
#[derive(Debug, PartialEq)]
struct Promise {
    shape: Vec<usize>,
    elements: u64,
    bytes: u64,
}

/// The data an npy header (the dictionary text after the preamble)
/// promises: the product of its shape, times the size of its dtype.
fn promised_data(dict: &[u8]) -> std::result::Result<Promise, String> {
    check_depth(dict)?;
    let mut framed = b"\x93NUMPY\x01\x00".to_vec();
    framed.extend((dict.len() as u16).to_le_bytes());
    framed.extend(dict);
    let header =
        Header::from_reader(&mut framed.as_slice()).map_err(|e| format!("npy header: {e}"))?;
    let item = item_size(&header.type_descriptor.to_string())?;
    let too_many = || {
        format!(
            "npy header claims shape {:?}: too many elements",
            header.shape
        )
    };
    let mut elements: u64 = 1;
    for &d in &header.shape {
        elements = elements.checked_mul(d as u64).ok_or_else(too_many)?;
    }
    let bytes = elements.checked_mul(item).ok_or_else(too_many)?;
    Ok(Promise {
        shape: header.shape,
        elements,
        bytes,
    })
}

/// Bytes per element of a simple npy dtype (`'<f8'`, `'|u1'`, `'<c16'`,
/// `'<U10'`, `'<M8[ns]'`), given as the Python literal of the header;
/// structured dtypes are refused.
fn item_size(descr: &str) -> std::result::Result<u64, String> {
    let quoted = |q: char| descr.len() >= 2 && descr.starts_with(q) && descr.ends_with(q);
    if !(quoted('\'') || quoted('"')) {
        return Err(format!(
            "unsupported npy dtype {descr}: only simple dtypes are read"
        ));
    }
    let d = &descr[1..descr.len() - 1];
    let body = d.trim_start_matches(['<', '>', '|', '=']);
    let mut chars = body.chars();
    let kind = chars
        .next()
        .ok_or_else(|| format!("npy dtype `{d}` names no type"))?;
    let digits: String = chars.take_while(char::is_ascii_digit).collect();
    let n: u64 = digits
        .parse()
        .map_err(|_| format!("npy dtype `{d}` has no size"))?;
    match kind {
        'b' | 'i' | 'u' | 'f' | 'c' | 'S' | 'V' | 'M' | 'm' if n > 0 => Ok(n),
        'U' if n > 0 => n
            .checked_mul(4)
            .ok_or_else(|| format!("npy dtype `{d}` is too wide")),
        _ => Err(format!("unsupported npy dtype `{d}`")),
    }
}

/// Refuses an npy header nesting brackets deeper than [`MAX_HEADER_DEPTH`].
fn check_depth(dict: &[u8]) -> std::result::Result<(), String> {
    let mut depth = 0usize;
    for &b in dict {
        match b {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if depth > MAX_HEADER_DEPTH {
            return Err("npy header nests too deeply".into());
        }
    }
    Ok(())
}

/// Check an npy member's preamble and header against its length: the
/// header fits, is short and shallow, and the shape claims no more
/// elements than there are data bytes (every element takes at least one).
fn check_npy_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not an npy array (bad magic string)".into());
    }
    let (start, len) = match bytes[6] {
        1 => (10, u16::from_le_bytes([bytes[8], bytes[9]]) as usize),
        2 | 3 if bytes.len() >= 12 => (
            12,
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
        ),
        v => return Err(format!("unsupported npy version {v}")),
    };
    if len > MAX_HEADER_BYTES || start + len > bytes.len() {
        return Err(format!(
            "npy header of {len} bytes does not fit (at most {MAX_HEADER_BYTES}, member of {} bytes)",
            bytes.len()
        ));
    }
    check_depth(&bytes[start..start + len])?;
    let header = Header::from_reader(&mut &bytes[..]).map_err(|e| format!("npy header: {e}"))?;
    let data = (bytes.len() - start - len) as u64;
    let mut elements: u64 = 1;
    for &d in &header.shape {
        elements = elements.saturating_mul(d as u64);
    }
    if elements > data {
        return Err(format!(
            "npy header claims shape {:?} ({elements} elements) but the member holds {data} data bytes",
            header.shape
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(shape: &str, data: &[u8]) -> Vec<u8> {
        let dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
        let mut h = dict.into_bytes();
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(b' ');
        }
        h.push(b'\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend((h.len() as u16).to_le_bytes());
        out.extend(h);
        out.extend(data);
        out
    }

    #[test]
    fn header_claims_are_checked_against_the_data() {
        let ok = npy("(2,)", &[0u8; 16]);
        assert!(check_npy_header(&ok).is_ok());
        // Regression: a header claiming 1e11 elements aborted on allocation.
        let huge = npy("(100000000000,)", &[0u8; 16]);
        let e = check_npy_header(&huge).unwrap_err();
        assert!(
            e.contains("100000000000 elements") && e.contains("16 data bytes"),
            "{e}"
        );
        let overflow = npy("(4294967296, 4294967296, 4294967296)", &[0u8; 16]);
        assert!(check_npy_header(&overflow).is_err());
        let mut long = ok.clone();
        long[8] = 0xff;
        long[9] = 0xff;
        assert!(check_npy_header(&long)
            .unwrap_err()
            .contains("does not fit"));
        assert!(check_npy_header(b"\x93NUMPY").is_err());
        assert!(check_npy_header(b"garbage-bytes").is_err());
    }

    #[test]
    fn item_sizes_of_simple_dtypes() {
        assert_eq!(item_size("'<f8'"), Ok(8));
        assert_eq!(item_size("'|u1'"), Ok(1));
        assert_eq!(item_size("'<c16'"), Ok(16));
        assert_eq!(item_size("'<U10'"), Ok(40));
        assert_eq!(item_size("'<M8[ns]'"), Ok(8));
        assert!(item_size("'<O'").is_err());
        assert!(item_size("'<f0'").is_err());
        assert!(item_size("[('a', '<f8')]")
            .unwrap_err()
            .contains("only simple dtypes"));
        let dict = b"{'descr': '<f4', 'fortran_order': False, 'shape': (3, 5), }\n";
        assert_eq!(promised_data(dict).unwrap().bytes, 60);
        let dict = b"{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 4294967296), }\n";
        assert!(promised_data(dict)
            .unwrap_err()
            .contains("too many elements"));
    }
}
