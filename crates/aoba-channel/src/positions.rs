//! Reading receiver positions from CSV (`x,y,z` per line, optional header,
//! `#` comments) and from `x,y,z` strings, with errors naming file and line.

use crate::error::{ChannelError, Result};
use crate::geometry::Vec3;
use std::path::Path;

/// Parse one `x,y,z` triple; `origin` names the source in errors.
pub fn parse_position(text: &str, origin: &str) -> Result<Vec3> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = |why: String| ChannelError::Format {
        path: origin.to_string(),
        message: format!(
            "expected `x,y,z` (three numbers), got `{}`: {why}",
            text.trim()
        ),
    };
    if parts.len() != 3 {
        return Err(bad(format!("{} fields", parts.len())));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f64>()
            .map_err(|_| bad(format!("`{p}` is not a number")))?;
        if !v[i].is_finite() {
            return Err(bad(format!("`{p}` is not finite")));
        }
    }
    Ok(Vec3::from(v))
}

/// Parse positions CSV text.
pub fn parse_positions_csv(text: &str, origin: &str) -> Result<Vec<Vec3>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        if out.is_empty() && l.to_ascii_lowercase().replace(' ', "") == "x,y,z" {
            continue;
        }
        out.push(parse_position(l, &format!("{origin}:{}", i + 1))?);
    }
    if out.is_empty() {
        return Err(ChannelError::Format {
            path: origin.to_string(),
            message: "no positions found (expected lines `x,y,z`)".into(),
        });
    }
    Ok(out)
}

/// Read a positions CSV file.
pub fn read_positions_csv(path: &Path) -> Result<Vec<Vec3>> {
    let text = std::fs::read_to_string(path).map_err(|source| ChannelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_positions_csv(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_reports_line() {
        let p = parse_positions_csv("x,y,z\n# c\n1,2,3\n\n4, 5 ,6\n", "f.csv").unwrap();
        assert_eq!(p, vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)]);
        let e = parse_positions_csv("1,2,3\n1,2\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.csv:2"), "{e}");
        let e = parse_positions_csv("1,abc,3\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`abc` is not a number"), "{e}");
        assert!(parse_positions_csv("\n", "f.csv").is_err());
    }
}
