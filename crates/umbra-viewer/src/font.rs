//! A 3×5-pixel bitmap font for the legend's numbers: digits, `.`, `-`, `+` and `e`, each glyph
//! five rows of three bits (most significant bit on the left).

/// The rows of `c`'s glyph, or `None` for a character the font lacks.
pub fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        'e' => [0b000, 0b111, 0b111, 0b100, 0b111],
        ' ' => [0; 5],
        _ => return None,
    })
}

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels, by calling
/// `set(x, y)` for every lit pixel; characters the font lacks are left blank.
pub fn draw_text(text: &str, x: i64, y: i64, scale: i64, mut set: impl FnMut(i64, i64)) {
    for (k, c) in text.chars().enumerate() {
        let Some(rows) = glyph(c) else { continue };
        let x0 = x + k as i64 * 4 * scale;
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            set(x0 + col * scale + dx, y + r as i64 * scale + dy);
                        }
                    }
                }
            }
        }
    }
}

/// Width in pixels of `text` drawn at `scale`.
pub fn text_width(text: &str, scale: i64) -> i64 {
    (text.chars().count() as i64 * 4 - 1).max(0) * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_is_drawn_with_its_pixels() {
        let mut lit = Vec::new();
        draw_text("1", 0, 0, 1, |x, y| lit.push((x, y)));
        assert_eq!(lit.len(), 8);
        assert!(lit.contains(&(1, 0)) && lit.contains(&(0, 4)) && !lit.contains(&(0, 0)));
        assert_eq!(text_width("1.5", 2), 22);
        assert!(glyph('x').is_none());
    }
}
