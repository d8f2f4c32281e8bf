//! Reading receiver positions from CSV (`x,y,z` per line, optional header,
//! `#` comments) and from `x,y,z` strings, with errors naming file and line.
//! Every coordinate must be finite and within [`COORDINATE`]; the `_in`
//! variants also check each position against a scene
//! ([`Scene::check_position`]), naming the line at fault.

use crate::error::{ChannelError, Result};
use crate::geometry::Vec3;
use crate::limits::{COORDINATE, MAX_POSITIONS_FILE_BYTES};
use crate::scene::Scene;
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
        if let Err(m) = COORDINATE.check(v[i]) {
            return Err(bad(format!("coordinate {}: {m}", ["x", "y", "z"][i])));
        }
    }
    Ok(Vec3::from(v))
}

/// [`parse_position`], then [`Scene::check_position`] against `scene`.
pub fn parse_position_in(text: &str, origin: &str, scene: &Scene) -> Result<Vec3> {
    let p = parse_position(text, origin)?;
    scene.check_position(p).map_err(|e| ChannelError::Format {
        path: origin.to_string(),
        message: format!("`{}`: {e}", text.trim()),
    })?;
    Ok(p)
}

/// Parse positions CSV text.
pub fn parse_positions_csv(text: &str, origin: &str) -> Result<Vec<Vec3>> {
    parse_csv(text, origin, parse_position)
}

/// Parse positions CSV text, checking each position against `scene`.
pub fn parse_positions_csv_in(text: &str, origin: &str, scene: &Scene) -> Result<Vec<Vec3>> {
    parse_csv(text, origin, |l, o| parse_position_in(l, o, scene))
}

fn parse_csv(
    text: &str,
    origin: &str,
    parse: impl Fn(&str, &str) -> Result<Vec3>,
) -> Result<Vec<Vec3>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        if out.is_empty() && l.to_ascii_lowercase().replace(' ', "") == "x,y,z" {
            continue;
        }
        out.push(parse(l, &format!("{origin}:{}", i + 1))?);
    }
    if out.is_empty() {
        return Err(ChannelError::Format {
            path: origin.to_string(),
            message: "no positions found (expected lines `x,y,z`)".into(),
        });
    }
    Ok(out)
}

fn read_text(path: &Path) -> Result<String> {
    crate::limits::read_capped_text(path, MAX_POSITIONS_FILE_BYTES, "positions file").map_err(
        |error| ChannelError::Io {
            path: path.to_path_buf(),
            error,
        },
    )
}

/// Read a positions CSV file (of at most [`MAX_POSITIONS_FILE_BYTES`]).
pub fn read_positions_csv(path: &Path) -> Result<Vec<Vec3>> {
    parse_positions_csv(&read_text(path)?, &path.display().to_string())
}

/// Read a positions CSV file, checking each position against `scene`.
pub fn read_positions_csv_in(path: &Path, scene: &Scene) -> Result<Vec<Vec3>> {
    parse_positions_csv_in(&read_text(path)?, &path.display().to_string(), scene)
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

    #[test]
    fn io_errors_state_their_cause_once() {
        // Regression: "stream did not contain valid UTF-8: stream did not
        // contain valid UTF-8" (the cause was both in the message and chained).
        let p = std::env::temp_dir().join(format!("aoba-utf8-{}.csv", std::process::id()));
        std::fs::write(&p, b"1,2,3\n\xff\xfe\n").unwrap();
        let e = read_positions_csv(&p).unwrap_err();
        let text = e.to_string();
        assert_eq!(text.matches("valid UTF-8").count(), 1, "{text}");
        assert!(text.contains("aoba-utf8-"), "{text}");
        assert!(std::error::Error::source(&e).is_none());
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn huge_or_far_positions_are_errors_naming_the_line() {
        // Regression: `--at 1e300,1e300,1e300` traced to an infinite delay.
        let e = parse_position("1e300,1e300,1e300", "--at")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--at") && e.contains("1e300"), "{e}");
        assert!(e.contains("allowed range"), "{e}");
        let scene = Scene::preset("o1").unwrap();
        let e = parse_positions_csv_in("250,400,2\n5e5,400,2\n", "f.csv", &scene)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.csv:2") && e.contains("outside the scene"),
            "{e}"
        );
        let e = parse_positions_csv_in("250,400,2\n200,320,2\n", "f.csv", &scene)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.csv:2") && e.contains("inside building `S1`"),
            "{e}"
        );
        assert_eq!(
            parse_positions_csv_in("250,400,2\n", "f.csv", &scene).unwrap(),
            vec![Vec3::new(250.0, 400.0, 2.0)]
        );
    }
}
