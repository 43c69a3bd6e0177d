//! Moving AI Lab benchmark files (`.map` grids and `.scen` scenarios), for tests and benchmarks.
//!
//! `.map`: a header `type octile`, `height H`, `width W`, `map`, then H lines of W characters; `.`, `G` and
//! `S` are passable, everything else (`@`, `O`, `T`, `W`) is not. `.scen`: a `version 1` line, then one
//! scenario per line: bucket, map name, map width, map height, start x, start y, goal x, goal y, optimal
//! length; x is the column and y the row.

use crate::CoreError;

/// A Moving AI map: `free[row * width + col]` is true where the cell is passable.
#[derive(Debug, Clone)]
pub struct MovingAiMap {
    pub height: usize,
    pub width: usize,
    pub free: Vec<bool>,
}

/// One `.scen` query, cells as `[row, col]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub bucket: usize,
    pub start: [usize; 2],
    pub goal: [usize; 2],
    /// The stored optimal length; 0 for an unreachable query.
    pub optimal: f64,
}

fn bad(what: &str, line: usize, msg: impl std::fmt::Display) -> CoreError {
    CoreError::InvalidInput(format!("{what} line {line}: {msg}"))
}

/// Parses the text of a `.map` file.
pub fn parse_map(text: &str) -> Result<MovingAiMap, CoreError> {
    let mut lines = text.lines().enumerate();
    let (mut height, mut width) = (None, None);
    for (no, line) in lines.by_ref() {
        let mut it = line.split_whitespace();
        match (it.next(), it.next()) {
            (Some("type"), _) => {}
            (Some("height"), Some(v)) => height = Some(v.parse::<usize>().map_err(|e| bad("map", no + 1, e))?),
            (Some("width"), Some(v)) => width = Some(v.parse::<usize>().map_err(|e| bad("map", no + 1, e))?),
            (Some("map"), None) => break,
            _ => return Err(bad("map", no + 1, format!("unexpected header line {line:?}"))),
        }
    }
    let (height, width) = match (height, width) {
        (Some(h), Some(w)) => (h, w),
        _ => return Err(CoreError::InvalidInput("map header lacks height or width".into())),
    };
    let mut free = Vec::with_capacity(height * width);
    let mut rows = 0;
    for (no, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.is_empty() && rows == height {
            continue;
        }
        if line.len() != width {
            return Err(bad("map", no + 1, format!("{} characters, expected {width}", line.len())));
        }
        free.extend(line.bytes().map(|b| matches!(b, b'.' | b'G' | b'S')));
        rows += 1;
    }
    if rows != height {
        return Err(CoreError::InvalidInput(format!("map has {rows} rows, its header says {height}")));
    }
    Ok(MovingAiMap { height, width, free })
}

/// Parses the text of a `.scen` file.
pub fn parse_scen(text: &str) -> Result<Vec<Scenario>, CoreError> {
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with("version") {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 9 {
            return Err(bad("scen", no + 1, format!("{} fields, expected 9", f.len())));
        }
        let num = |i: usize| f[i].parse::<usize>().map_err(|e| bad("scen", no + 1, e));
        out.push(Scenario {
            bucket: num(0)?,
            start: [num(5)?, num(4)?],
            goal: [num(7)?, num(6)?],
            optimal: f[8].parse::<f64>().map_err(|e| bad("scen", no + 1, e))?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::search::grid_astar;
    use rayon::prelude::*;
    use std::path::PathBuf;

    /// The repository's copy of the Moving AI files (tests/data/movingai, sources in tests/data/README.md).
    fn movingai_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join("movingai")
    }

    fn load(name: &str) -> (MovingAiMap, Vec<Scenario>) {
        let dir = movingai_dir();
        let map = parse_map(&std::fs::read_to_string(dir.join(format!("{name}.map"))).unwrap()).unwrap();
        let scen = parse_scen(&std::fs::read_to_string(dir.join(format!("{name}.map.scen"))).unwrap()).unwrap();
        (map, scen)
    }

    fn check_all(name: &str, min_count: usize) {
        check_every(name, min_count, 1);
    }

    /// Every `stride`-th scenario of the file (all of them at 1), spread over the cores.
    fn check_every(name: &str, min_count: usize, stride: usize) {
        let (map, scen) = load(name);
        assert!(scen.len() >= min_count, "{name}: only {} scenarios", scen.len());
        scen.par_iter().enumerate().step_by(stride).for_each(|(i, s)| {
            let got = grid_astar(&map.free, map.height, map.width, s.start, s.goal).unwrap();
            if s.optimal == 0.0 && s.start != s.goal {
                assert_eq!(got, None, "{name} #{i}: expected no path");
                return;
            }
            let p = got.unwrap_or_else(|| panic!("{name} #{i}: no path, expected {}", s.optimal));
            let rel = (p.length - s.optimal).abs() / s.optimal.max(1.0);
            assert!(rel <= 1e-4, "{name} #{i}: length {} vs optimal {}", p.length, s.optimal);
        });
    }

    #[test]
    fn astar_matches_arena() {
        check_all("arena", 100);
    }

    #[test]
    fn astar_matches_lak507d() {
        check_all("lak507d", 100);
    }

    #[test]
    fn astar_matches_maze512_32_9() {
        // the repository's subset has one scenario of each of the 801 length buckets (0 to 3202 cells); every
        // fourth bucket still spans every length in steps of 16 cells, at a quarter of the suite's longest test
        check_every("maze512-32-9", 801, 4);
    }

    #[test]
    fn rmtst01_unreachable_queries_have_no_path() {
        let (_, scen) = load("rmtst01");
        let unreachable: Vec<&Scenario> = scen.iter().filter(|s| s.optimal == 0.0).collect();
        assert_eq!(unreachable.len(), 2);
        check_all("rmtst01", 100);
    }

    #[test]
    fn malformed_files_are_errors() {
        assert!(parse_map("type octile\nheight 2\nwidth 2\nmap\n..\n").is_err());
        assert!(parse_map("type octile\nheight 1\nwidth 2\nmap\n...\n").is_err());
        assert!(parse_map("height x\n").is_err());
        assert!(parse_scen("version 1\n0 m 1 1 0 0 0\n").is_err());
        let m = parse_map("type octile\nheight 1\nwidth 3\nmap\n.@G\n").unwrap();
        assert_eq!(m.free, vec![true, false, true]);
    }
}
