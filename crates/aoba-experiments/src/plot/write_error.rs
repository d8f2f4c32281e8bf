//! A drawing error turned into words: the file that could not be written and
//! the I/O error under plotters' layers (`No space left on device (os error
//! 28)`), with what to do, instead of plotters' nested debug structures.

use std::error::Error;
use std::io;
use std::path::Path;

/// The message for drawing error `e` (a plotters `DrawingAreaErrorKind`)
/// while writing `file`.
pub(crate) fn drawing_error(file: &Path, e: impl Error + 'static) -> anyhow::Error {
    let (cause, kind) = io_cause(&e);
    let remedy = match kind {
        Some(io::ErrorKind::StorageFull) => "free space or choose another --out",
        Some(io::ErrorKind::ReadOnlyFilesystem | io::ErrorKind::PermissionDenied) => {
            "choose a folder you can write to with --out"
        }
        _ => "choose another --out",
    };
    anyhow::anyhow!("{}: {cause}: {remedy}", file.display())
}

/// The I/O error under drawing error `e`, in words, and its kind: found on
/// `e`'s source chain, else read from its debug form, since plotters' error
/// layers (and the bitmap backend's error) name no source and display only
/// as their debug form.
fn io_cause(e: &(dyn Error + 'static)) -> (String, Option<io::ErrorKind>) {
    let mut at = Some(e);
    while let Some(err) = at {
        if let Some(io) = err.downcast_ref::<io::Error>() {
            return (io.to_string(), Some(io.kind()));
        }
        at = err.source();
    }
    let debug = format!("{e:?}");
    if let Some(code) = after(&debug, "code: ").and_then(|s| digits(s).parse().ok()) {
        let io = io::Error::from_raw_os_error(code);
        return (io.to_string(), Some(io.kind()));
    }
    let kind = after(&debug, "kind: ").map(|s| {
        let name: String = s.chars().take_while(char::is_ascii_alphanumeric).collect();
        match name.as_str() {
            "StorageFull" => io::ErrorKind::StorageFull,
            "ReadOnlyFilesystem" => io::ErrorKind::ReadOnlyFilesystem,
            "PermissionDenied" => io::ErrorKind::PermissionDenied,
            _ => io::ErrorKind::Other,
        }
    });
    let quoted = after(&debug, "error: \"").and_then(|s| s.split('"').next());
    match (quoted, kind) {
        // An encoder's wrapping of an OS error: `Custom { kind: Other, error:
        // "No space left on device (os error 28)" }`.
        (Some(q), _) => {
            let os = after(q, "(os error ").and_then(|s| digits(s).parse().ok());
            let kind = os.map(|c| io::Error::from_raw_os_error(c).kind()).or(kind);
            (q.to_string(), kind)
        }
        (None, Some(k)) if k != io::ErrorKind::Other => (io::Error::from(k).to_string(), kind),
        _ => (format!("the picture could not be drawn ({debug})"), kind),
    }
}

fn after<'a>(s: &'a str, key: &str) -> Option<&'a str> {
    s.find(key).map(|i| &s[i + key.len()..])
}

fn digits(s: &str) -> &str {
    let end = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    &s[..end]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// As the bitmap backend's error: no source, displayed as its debug form.
    #[derive(Debug)]
    struct Bitmap(#[allow(dead_code)] io::Error);
    impl std::fmt::Display for Bitmap {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{self:?}")
        }
    }
    impl Error for Bitmap {}

    #[test]
    fn the_io_error_is_found_in_words_through_the_source_chain_or_the_debug_form() {
        let full = io::Error::from_raw_os_error(28);
        let (text, kind) = io_cause(&full);
        assert_eq!(text, "No space left on device (os error 28)");
        assert_eq!(kind, Some(io::ErrorKind::StorageFull));
        let (text, kind) = io_cause(&Bitmap(io::Error::from_raw_os_error(30)));
        assert_eq!(text, "Read-only file system (os error 30)");
        assert_eq!(kind, Some(io::ErrorKind::ReadOnlyFilesystem));
        let custom = io::Error::new(io::ErrorKind::StorageFull, "No space left on device");
        let (text, kind) = io_cause(&Bitmap(custom));
        assert_eq!(text, "No space left on device");
        assert_eq!(kind, Some(io::ErrorKind::StorageFull));
        let wrapped = io::Error::other(io::Error::from_raw_os_error(28).to_string());
        let (text, kind) = io_cause(&Bitmap(wrapped));
        assert_eq!(text, "No space left on device (os error 28)");
        assert_eq!(kind, Some(io::ErrorKind::StorageFull));
        let e = drawing_error(
            Path::new("D/bpd_cdf.png"),
            Bitmap(io::Error::from_raw_os_error(28)),
        );
        assert_eq!(
            e.to_string(),
            "D/bpd_cdf.png: No space left on device (os error 28): free space or choose another --out"
        );
    }
}
