//! The colour-blind-safe palette of Okabe and Ito ("Color Universal Design", 2008), in the order
//! series take them. Yellow comes last: it is weak on white.

/// A palette entry; series and annotations name colours by role, never by RGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colour {
    Blue,
    Vermillion,
    BluishGreen,
    Orange,
    ReddishPurple,
    SkyBlue,
    Black,
    Yellow,
    /// Mid grey for guides (asymptotes, bands).
    Grey,
}

impl Colour {
    /// Palette entries in the order successive series use them.
    pub const SERIES: [Colour; 8] = [
        Colour::Blue,
        Colour::Vermillion,
        Colour::BluishGreen,
        Colour::Orange,
        Colour::ReddishPurple,
        Colour::SkyBlue,
        Colour::Black,
        Colour::Yellow,
    ];

    /// The `i`-th series colour, wrapping around.
    pub fn nth(i: usize) -> Colour {
        Self::SERIES.get(i % Self::SERIES.len()).copied().unwrap_or(Colour::Black)
    }

    /// The RGB value.
    pub fn rgb(self) -> (u8, u8, u8) {
        match self {
            Colour::Blue => (0x00, 0x72, 0xB2),
            Colour::Vermillion => (0xD5, 0x5E, 0x00),
            Colour::BluishGreen => (0x00, 0x9E, 0x73),
            Colour::Orange => (0xE6, 0x9F, 0x00),
            Colour::ReddishPurple => (0xCC, 0x79, 0xA7),
            Colour::SkyBlue => (0x56, 0xB4, 0xE9),
            Colour::Black => (0x00, 0x00, 0x00),
            Colour::Yellow => (0xF0, 0xE4, 0x42),
            Colour::Grey => (0x77, 0x77, 0x77),
        }
    }

    /// `#rrggbb`, for CSS.
    pub fn hex(self) -> String {
        let (r, g, b) = self.rgb();
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}
