//! LZF decompression (the codec of `binary_compressed` PCD files), bounds-checked.
//!
//! The stream is a sequence of runs. A control byte `c < 32` is followed by `c + 1` literal
//! bytes. Otherwise `len = c >> 5` (7 means "add the next byte"), and the run copies `len + 2`
//! bytes from `((c & 31) << 8) + next byte + 1` bytes back in the output.

/// Decompresses `input` into exactly `expected` bytes.
///
/// # Errors
/// A message when a run reads past the input, refers before the start of the output, or the
/// output would not be `expected` bytes long.
pub fn decompress(input: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let mut ip = 0usize;
    let byte = |at: usize| {
        input
            .get(at)
            .copied()
            .ok_or_else(|| format!("the input ends in a run at byte {at}"))
    };
    while ip < input.len() {
        let ctrl = usize::from(input[ip]);
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let literal = input.get(ip..ip + len).ok_or_else(|| {
                format!("a literal run of {len} bytes at byte {ip} passes the end")
            })?;
            if out.len() + len > expected {
                return Err(format!("the output passes the expected {expected} bytes"));
            }
            out.extend_from_slice(literal);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += usize::from(byte(ip)?);
                ip += 1;
            }
            len += 2;
            let back = ((ctrl & 31) << 8) + usize::from(byte(ip)?) + 1;
            ip += 1;
            if back > out.len() {
                return Err(format!(
                    "a back reference of {back} bytes at output byte {} reaches before the start",
                    out.len()
                ));
            }
            if out.len() + len > expected {
                return Err(format!("the output passes the expected {expected} bytes"));
            }
            let start = out.len() - back;
            // Byte by byte: the source may overlap what is being written.
            for n in 0..len {
                let b = out[start + n];
                out.push(b);
            }
        }
    }
    if out.len() != expected {
        return Err(format!(
            "decompressed to {} bytes, the header says {expected}",
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::decompress;

    #[test]
    fn literals_and_overlapping_references() {
        // "abc" literal, then copy 5 from 3 back -> "abcabcab".
        let input = [2, b'a', b'b', b'c', 3 << 5, 2];
        assert_eq!(decompress(&input, 8).expect("valid"), b"abcabcab");
        assert!(decompress(&input, 9).is_err());
        assert!(
            decompress(&[(1 << 5), 5], 3).is_err(),
            "reference before the start"
        );
        assert!(decompress(&[4, b'a'], 5).is_err(), "literal past the end");
    }
}
