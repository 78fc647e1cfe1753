//! Text for messages: user input clipped, numbers printed compactly.

/// Shortens a user-supplied text for an error message: at most `max` characters.
pub fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let head: String = s.chars().take(max).collect();
        format!("{head}… ({} bytes)", s.len())
    }
}

/// A number for a message, compactly: `0.25`, `1e300`, `1e-9`, `inf`, `NaN` (never
/// hundreds of digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || v == 0.0 || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An enum of the library with a name for every variant: parsed (`FromStr`, any
/// case) and printed (`Display`) by those names, which the command line lists as
/// its values and the Python package takes as strings ([`named!`](crate::named)).
pub trait Named: Sized + 'static {
    /// Every variant's name and a line of help, in order.
    const NAMES: &'static [(&'static str, &'static str)];

    /// The names as a list for a message: `"a", "b" or "c"`.
    fn list() -> String {
        let names: Vec<String> = Self::NAMES
            .iter()
            .map(|(n, _)| format!("\"{n}\""))
            .collect();
        match names.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

/// Implements [`text::Named`](crate::text::Named), `FromStr` (any case; an error
/// names the parameter `$what` and lists the names) and `Display` for an enum:
/// `named!(Prefer, "prefer", { First => "first": "as found", … })`.
#[macro_export]
macro_rules! named {
    ($t:ident, $what:literal, { $($v:ident => $name:literal : $help:literal),* $(,)? }) => {
        impl $crate::text::Named for $t {
            const NAMES: &'static [(&'static str, &'static str)] = &[$(($name, $help)),*];
        }
        impl ::std::str::FromStr for $t {
            type Err = $crate::Error;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                $(
                    if s.eq_ignore_ascii_case($name) {
                        return Ok($t::$v);
                    }
                )*
                Err($crate::Error::param(
                    $what,
                    $crate::text::clip(s, 40),
                    format!("expected {}", <$t as $crate::text::Named>::list()),
                ))
            }
        }
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(match self {
                    $($t::$v => $name),*
                })
            }
        }
    };
}

/// A 64-bit FNV-1a hash of `bytes`, for fingerprints and cache keys (stable
/// across runs and builds).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
