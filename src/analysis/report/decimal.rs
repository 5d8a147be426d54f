//! Numbers of the large CSV files written fast and exactly as `format!("{x}")` writes them
//! (the shortest digits that read back to the same f64, in plain decimal notation, never
//! an exponent): the time-series files keep their bytes while the digits come from zmij
//! ([`CompactBuffer`], Schubfach, a few times faster than `core::fmt`), which gives the
//! same shortest digits in `{:?}` notation (`1e-7`, `1370.0`). Only the notation is
//! rewritten here.

use model_dsl::number_style::CompactBuffer;

/// Reusable buffers of [`DisplayBuffer::format`].
#[derive(Default)]
pub struct DisplayBuffer {
    compact: CompactBuffer,
    digits: Vec<u8>,
    text: Vec<u8>,
}

impl DisplayBuffer {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// `x` as `format!("{x}")` writes it, valid until the next call.
    pub fn format(&mut self, x: f64) -> &[u8] {
        self.text.clear();
        if x.is_nan() {
            self.text.extend_from_slice(b"NaN");
            return &self.text;
        }
        if x.is_sign_negative() {
            self.text.push(b'-');
        }
        if x.is_infinite() {
            self.text.extend_from_slice(b"inf");
            return &self.text;
        }
        let s = self.compact.format(x.abs()).as_bytes();
        let (mantissa, exponent) = match s.iter().position(|&b| b == b'e') {
            Some(i) => (&s[..i], parse_exponent(&s[i + 1..])),
            None => (s, 0),
        };
        let point = mantissa.iter().position(|&b| b == b'.');
        // Digits without the point; the point sits after `int_len` of them.
        self.digits.clear();
        self.digits
            .extend(mantissa.iter().copied().filter(|&b| b != b'.'));
        let mut int_len = point.unwrap_or(mantissa.len()) as i64 + exponent;
        let lead = self.digits.iter().take_while(|&&b| b == b'0').count();
        self.digits.drain(..lead);
        int_len -= lead as i64;
        while self.digits.last() == Some(&b'0') {
            self.digits.pop();
        }
        let d = &self.digits;
        let fraction = (d.len() as i64 - int_len).max(0);
        if is_midpoint(x, fraction) {
            // Two shortest forms, equally near: core::fmt and zmij break the tie apart.
            use std::io::Write;
            self.text.clear();
            let _ = write!(self.text, "{x}");
            return &self.text;
        }
        if d.is_empty() {
            self.text.push(b'0');
        } else if int_len <= 0 {
            self.text.extend_from_slice(b"0.");
            self.text
                .extend(std::iter::repeat_n(b'0', (-int_len) as usize));
            self.text.extend_from_slice(d);
        } else if int_len as usize >= d.len() {
            self.text.extend_from_slice(d);
            self.text
                .extend(std::iter::repeat_n(b'0', int_len as usize - d.len()));
        } else {
            let (a, b) = d.split_at(int_len as usize);
            self.text.extend_from_slice(a);
            self.text.push(b'.');
            self.text.extend_from_slice(b);
        }
        &self.text
    }
}

/// Whether x's exact value lies halfway between two decimals of `fraction` fractional
/// digits (a tie between two shortest forms), or x is an integer of 2⁵³ or more (whose
/// shortest form rounds integer digits away). x = m·2^−k with m odd has exactly k
/// fractional decimal digits, the last one a 5: a midpoint exactly when k = fraction + 1.
fn is_midpoint(x: f64, fraction: i64) -> bool {
    let bits = x.abs().to_bits();
    let field = (bits >> 52) as i64;
    let mantissa = bits & ((1 << 52) - 1);
    let (m, e) = if field == 0 {
        (mantissa, -1074)
    } else {
        (mantissa | (1 << 52), field - 1075)
    };
    if m == 0 {
        return false;
    }
    let k = -(e + i64::from(m.trailing_zeros()));
    if k <= 0 {
        return x.abs() >= 9_007_199_254_740_992.0;
    }
    k == fraction + 1
}

/// The integer after `e` (`-7`, `30`, `+30`).
fn parse_exponent(s: &[u8]) -> i64 {
    let (sign, digits) = match s.first() {
        Some(b'-') => (-1, &s[1..]),
        Some(b'+') => (1, &s[1..]),
        _ => (1, s),
    };
    sign * digits
        .iter()
        .fold(0i64, |acc, &b| acc * 10 + i64::from(b - b'0'))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(buf: &mut DisplayBuffer, x: f64) {
        let ours = String::from_utf8(buf.format(x).to_vec()).unwrap();
        assert_eq!(ours, format!("{x}"), "bits {:#x}", x.to_bits());
    }

    #[test]
    fn special_and_boundary_values_match_core_fmt() {
        let mut buf = DisplayBuffer::new();
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1370.0,
            1e-7,
            1.5e30,
            1e16,
            1e15,
            1e16 - 2.0,
            1e-4,
            0.00012345,
            123456789.125,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.3 - 0.1,
            // Ties between two shortest forms, which zmij and core::fmt break apart:
            // 1394865425023536.25, −954308723871.03125, 10000000.0009765625.
            5_579_461_700_094_145.0 / 4.0,
            -30_537_879_163_873.0 / 32.0,
            10_240_000_001.0 / 1024.0,
            2f64.powi(60),
        ] {
            same(&mut buf, x);
        }
    }

    #[test]
    fn random_bit_patterns_and_sample_times_match_core_fmt() {
        let mut buf = DisplayBuffer::new();
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        // 3 million passed once; 200 000 keep the debug test short.
        for _ in 0..200_000 {
            // xorshift64*: every exponent and mantissa pattern.
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            same(
                &mut buf,
                f64::from_bits(state.wrapping_mul(0x2545_f491_4f6c_dd1d)),
            );
        }
        for k in 0..20_001 {
            same(&mut buf, k as f64 / 1000.0);
            same(&mut buf, k as f64 * 1e-3);
            same(&mut buf, (k as f64 * 0.37).sin() * 1e-5);
        }
    }
}
