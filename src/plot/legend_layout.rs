//! Where a time series' legend puts its items (`time_series::draw_row_legend`): one line per layer, the
//! layer's name in a column as wide as the widest name, its channels after it, wrapped to the width
//! allowed (indented to the name column). Six series ("x measured" ... "z gyro-propagated") take two lines
//! instead of plotters' six, which covered half of a plot at phone width.

/// One layer's widths, device px: its name (0: none) and each channel's entry (line sample, text, gap).
#[derive(Debug, Clone, PartialEq)]
pub struct RowWidths {
    pub name: f64,
    pub entries: Vec<f64>,
}

/// The legend laid out: per layer the name's and each entry's (line, x), x in device px from the box's
/// left edge; the lines used and the width reached (device px, the left `pad` included).
#[derive(Debug, Clone, PartialEq)]
pub struct LegendLayout {
    pub names: Vec<(usize, f64)>,
    pub entries: Vec<Vec<(usize, f64)>>,
    pub lines: usize,
    pub width: f64,
}

/// Lays `rows` out from `pad` (device px) within `limit` (device px from the box's left edge). An entry
/// wider than the room left goes to the next line, unless it is the first of its line.
pub fn layout(rows: &[RowWidths], pad: f64, limit: f64) -> LegendLayout {
    let first = pad + rows.iter().map(|r| r.name).fold(0.0, f64::max);
    let mut out = LegendLayout {
        names: Vec::with_capacity(rows.len()),
        entries: Vec::with_capacity(rows.len()),
        lines: 0,
        width: pad,
    };
    let mut line = 0usize;
    for (r, row) in rows.iter().enumerate() {
        if r > 0 {
            line += 1;
        }
        out.names.push((line, pad));
        out.width = out.width.max(pad + row.name);
        let mut x = first;
        let mut placed = Vec::with_capacity(row.entries.len());
        for &w in &row.entries {
            if x + w > limit && x > first {
                line += 1;
                x = first;
            }
            placed.push((line, x));
            x += w;
            out.width = out.width.max(x);
        }
        out.entries.push(placed);
    }
    out.lines = if rows.is_empty() { 0 } else { line + 1 };
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_layers() -> Vec<RowWidths> {
        vec![
            RowWidths {
                name: 100.0,
                entries: vec![30.0; 3],
            },
            RowWidths {
                name: 140.0,
                entries: vec![30.0; 3],
            },
        ]
    }

    /// Two layers of three channels: two lines, the channels in a column after the wider name.
    #[test]
    fn one_line_per_layer_channels_after_the_name_column() {
        let l = layout(&two_layers(), 6.0, 400.0);
        assert_eq!(l.lines, 2);
        assert_eq!(l.names, vec![(0, 6.0), (1, 6.0)]);
        assert_eq!(l.entries[0], vec![(0, 146.0), (0, 176.0), (0, 206.0)]);
        assert_eq!(l.entries[1], vec![(1, 146.0), (1, 176.0), (1, 206.0)]);
        assert_eq!(l.width, 236.0);
    }

    /// Narrower than a layer's line: its last channel wraps, indented to the name column, and the next
    /// layer starts on a line of its own.
    #[test]
    fn a_narrow_plot_wraps_the_channels_under_the_first() {
        let l = layout(&two_layers(), 6.0, 220.0);
        assert_eq!(l.entries[0], vec![(0, 146.0), (0, 176.0), (1, 146.0)]);
        assert_eq!(l.entries[1], vec![(2, 146.0), (2, 176.0), (3, 146.0)]);
        assert_eq!(l.lines, 4);
        assert!(l.width <= 220.0, "{}", l.width);
        // Too narrow even for one entry: each still gets a line, none is lost.
        let l = layout(&two_layers(), 6.0, 10.0);
        assert_eq!(l.lines, 6);
        assert_eq!(l.entries.iter().map(Vec::len).sum::<usize>(), 6);
    }

    /// One unnamed layer (a single set of x, y, z): one line, starting at the pad.
    #[test]
    fn an_unnamed_layer_starts_at_the_pad() {
        let rows = [RowWidths {
            name: 0.0,
            entries: vec![20.0, 20.0, 20.0],
        }];
        let l = layout(&rows, 6.0, 300.0);
        assert_eq!(l.lines, 1);
        assert_eq!(l.entries[0], vec![(0, 6.0), (0, 26.0), (0, 46.0)]);
        assert_eq!(layout(&[], 6.0, 300.0).lines, 0);
    }
}
