//! The safetensors format without allocation: an 8-byte little-endian header length, a
//! JSON header `{"name": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]},
//! "__metadata__": {..}}`, then the tensor bytes.
//!
//! [`SafeTensors::parse`] validates the framing; [`SafeTensors::tensor`] scans the header
//! for one name and checks its entry (known dtype, offsets inside the data, byte count
//! equal to the shape's). Any byte string gives a value or an [`Error`], never a panic.

use core::fmt;

use super::bf16::to_bf16;

/// Largest header accepted (the format's own limit is 100 MB).
pub const MAX_HEADER: usize = 100_000_000;
/// Largest tensor rank accepted.
pub const MAX_RANK: usize = 8;
/// JSON nesting accepted in skipped values (`__metadata__`).
const MAX_DEPTH: usize = 64;

/// What is wrong with a safetensors file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Error {
    /// Shorter than its 8-byte header length, or than the header it announces.
    Truncated,
    /// The announced header is larger than [`MAX_HEADER`].
    HeaderTooLarge(u64),
    /// The JSON header is malformed at this byte offset (within the header).
    BadHeader(usize),
    /// No tensor of this name.
    Missing(&'static str),
    /// A tensor whose dtype string is not one of the known ones.
    UnknownDtype,
    /// A tensor of this name has a dtype this operation does not read.
    WrongDtype(&'static str),
    /// A tensor of this name has the wrong shape.
    WrongShape(&'static str),
    /// A tensor's data offsets are reversed, out of the data, or disagree with its shape.
    BadOffsets,
    /// The output buffer is too small; this many bytes are needed.
    BufferTooSmall(usize),
    /// A tensor of this name holds a NaN or an infinity (as f32) at this element.
    NonFinite(&'static str, usize),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::Truncated => write!(f, "file is truncated"),
            Error::HeaderTooLarge(n) => write!(f, "header length {n} is implausibly large"),
            Error::BadHeader(at) => write!(f, "malformed JSON header at byte {at}"),
            Error::Missing(name) => write!(f, "tensor `{name}` is missing"),
            Error::UnknownDtype => write!(f, "a tensor has an unknown dtype"),
            Error::WrongDtype(name) => write!(f, "tensor `{name}` has an unsupported dtype"),
            Error::WrongShape(name) => write!(f, "tensor `{name}` has the wrong shape"),
            Error::BadOffsets => write!(
                f,
                "a tensor's data offsets do not fit its shape or the file"
            ),
            Error::BufferTooSmall(n) => write!(f, "output buffer too small ({n} bytes needed)"),
            Error::NonFinite(name, i) => write!(
                f,
                "tensor `{name}` holds a non-finite value (NaN or infinity) at element {i}"
            ),
        }
    }
}

impl core::error::Error for Error {}

/// Element types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    Bool,
    U8,
    I8,
    I16,
    U16,
    F16,
    BF16,
    I32,
    U32,
    F32,
    F64,
    I64,
    U64,
}

impl Dtype {
    /// Bytes per element.
    pub const fn size(self) -> usize {
        match self {
            Dtype::Bool | Dtype::U8 | Dtype::I8 => 1,
            Dtype::I16 | Dtype::U16 | Dtype::F16 | Dtype::BF16 => 2,
            Dtype::I32 | Dtype::U32 | Dtype::F32 => 4,
            Dtype::F64 | Dtype::I64 | Dtype::U64 => 8,
        }
    }

    fn from_name(s: &[u8]) -> Option<Dtype> {
        Some(match s {
            b"BOOL" => Dtype::Bool,
            b"U8" => Dtype::U8,
            b"I8" => Dtype::I8,
            b"I16" => Dtype::I16,
            b"U16" => Dtype::U16,
            b"F16" => Dtype::F16,
            b"BF16" => Dtype::BF16,
            b"I32" => Dtype::I32,
            b"U32" => Dtype::U32,
            b"F32" => Dtype::F32,
            b"F64" => Dtype::F64,
            b"I64" => Dtype::I64,
            b"U64" => Dtype::U64,
            _ => return None,
        })
    }
}

/// A parsed file: the header text and the data section, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct SafeTensors<'a> {
    header: &'a [u8],
    data: &'a [u8],
}

/// One tensor: dtype, shape and its bytes.
#[derive(Clone, Debug)]
pub struct TensorView<'a> {
    pub dtype: Dtype,
    shape: heapless::Vec<usize, MAX_RANK>,
    pub data: &'a [u8],
}

impl<'a> SafeTensors<'a> {
    /// Checks the framing and that the header is one well-formed JSON object.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, Error> {
        let len_bytes: [u8; 8] = match bytes.get(..8) {
            Some(b) => [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]],
            None => return Err(Error::Truncated),
        };
        let n = u64::from_le_bytes(len_bytes);
        if n > MAX_HEADER as u64 {
            return Err(Error::HeaderTooLarge(n));
        }
        let n = n as usize;
        let header = bytes.get(8..8 + n).ok_or(Error::Truncated)?;
        let data = &bytes[8 + n..];
        let st = SafeTensors { header, data };
        // Walk every entry once so that a malformed header fails here.
        let mut p = Parser::new(header);
        p.object_entries(|_, p| p.skip_value())?;
        p.ws();
        if p.i != header.len() {
            return Err(Error::BadHeader(p.i));
        }
        Ok(st)
    }

    /// The tensor called `name`, checked (known dtype, consistent offsets).
    pub fn tensor(&self, name: &'static str) -> Result<TensorView<'a>, Error> {
        self.find(name)?.ok_or(Error::Missing(name))
    }

    /// Like [`SafeTensors::tensor`] for any name; `Ok(None)` when absent.
    pub fn find(&self, name: &str) -> Result<Option<TensorView<'a>>, Error> {
        let mut p = Parser::new(self.header);
        let mut found = None;
        let data = self.data;
        p.object_entries(|key, p| {
            if found.is_none() && key == name.as_bytes() {
                found = Some(p.tensor_entry(data)?);
                Ok(())
            } else {
                p.skip_value()
            }
        })?;
        Ok(found)
    }
}

impl<'a> TensorView<'a> {
    /// The dimensions.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Number of elements.
    pub fn numel(&self) -> usize {
        self.data.len() / self.dtype.size()
    }

    /// Errors unless the dtype is F32, F16 or BF16.
    pub fn check_float(&self, name: &'static str) -> Result<(), Error> {
        match self.dtype {
            Dtype::F32 | Dtype::F16 | Dtype::BF16 => Ok(()),
            _ => Err(Error::WrongDtype(name)),
        }
    }

    /// The first element that is NaN or infinite as f32 (an F64 beyond f32's range
    /// counts), if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        // A float is infinite or NaN when its exponent bits are all set. Read from the
        // bits, so that a single-precision FPU (Cortex-M4F) does no f64 arithmetic.
        // (F32's and BF16's exponents are both bits 7-14 of the high 16 bits.)
        let high_half = |size: usize, mask: u16| {
            self.data
                .chunks_exact(size)
                .position(|c| u16::from_le_bytes([c[size - 2], c[size - 1]]) & mask == mask)
        };
        match self.dtype {
            Dtype::F32 => high_half(4, 0x7f80),
            Dtype::BF16 => high_half(2, 0x7f80),
            Dtype::F16 => high_half(2, 0x7c00),
            Dtype::F64 => (0..self.numel())
                .find(|&i| self.get_f64(i).is_some_and(|x| !(x as f32).is_finite())),
            // Every integer is finite as f32.
            _ => None,
        }
    }

    /// Converts F32, F16, BF16 (exactly) or F64 (rounded) elements into `dst`, which
    /// must hold exactly [`TensorView::numel`] values.
    pub fn read_f32(&self, dst: &mut [f32]) -> Result<(), Error> {
        if dst.len() != self.numel() {
            return Err(Error::BadOffsets);
        }
        let d = self.data;
        match self.dtype {
            Dtype::F32 => {
                for (x, c) in dst.iter_mut().zip(d.chunks_exact(4)) {
                    *x = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                }
            }
            Dtype::BF16 => {
                for (x, c) in dst.iter_mut().zip(d.chunks_exact(2)) {
                    *x = f32::from_bits(u32::from(u16::from_le_bytes([c[0], c[1]])) << 16);
                }
            }
            Dtype::F16 => {
                for (x, c) in dst.iter_mut().zip(d.chunks_exact(2)) {
                    *x = f16_to_f32(u16::from_le_bytes([c[0], c[1]]));
                }
            }
            Dtype::F64 => {
                for (x, c) in dst.iter_mut().zip(d.chunks_exact(8)) {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(c);
                    *x = f64::from_le_bytes(b) as f32;
                }
            }
            _ => return Err(Error::WrongDtype("?")),
        }
        Ok(())
    }

    /// Element `i` of a float or integer tensor as f64 (`None` past the end or for an
    /// unsupported dtype).
    pub fn get_f64(&self, i: usize) -> Option<f64> {
        let s = self.dtype.size();
        let start = i.checked_mul(s)?;
        let c = self.data.get(start..start.checked_add(s)?)?;
        let mut b = [0u8; 8];
        b[..s].copy_from_slice(c);
        Some(match self.dtype {
            Dtype::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Dtype::F64 => f64::from_le_bytes(b),
            Dtype::BF16 => f32::from_bits(u32::from(u16::from_le_bytes([b[0], b[1]])) << 16) as f64,
            Dtype::F16 => f16_to_f32(u16::from_le_bytes([b[0], b[1]])) as f64,
            Dtype::U8 | Dtype::Bool => b[0] as f64,
            Dtype::I8 => b[0] as i8 as f64,
            Dtype::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Dtype::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Dtype::I64 => i64::from_le_bytes(b) as f64,
            Dtype::U64 => u64::from_le_bytes(b) as f64,
            Dtype::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Dtype::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        })
    }
}

/// IEEE binary16 to binary32, exact.
fn f16_to_f32(h: u16) -> f32 {
    let sign = u32::from(h >> 15) << 31;
    let exp = u32::from((h >> 10) & 0x1f);
    let man = u32::from(h & 0x3ff);
    let bits = if exp == 0 {
        if man == 0 {
            sign
        } else {
            // Subnormal: value = man * 2^-24.
            let v = man as f32 * (1.0 / 16_777_216.0);
            return if sign != 0 { -v } else { v };
        }
    } else if exp == 0x1f {
        sign | 0x7f80_0000 | (man << 13)
    } else {
        sign | ((exp + 112) << 23) | (man << 13)
    };
    f32::from_bits(bits)
}

/// A minimal JSON reader over the header bytes: enough to walk objects, read strings
/// without escapes as keys, non-negative integers, and skip anything else.
struct Parser<'h> {
    s: &'h [u8],
    i: usize,
}

impl<'h> Parser<'h> {
    fn new(s: &'h [u8]) -> Self {
        Parser { s, i: 0 }
    }
    fn err<T>(&self) -> Result<T, Error> {
        Err(Error::BadHeader(self.i))
    }
    fn ws(&mut self) {
        while let Some(&c) = self.s.get(self.i) {
            if matches!(c, b' ' | b'\t' | b'\n' | b'\r') {
                self.i += 1;
            } else {
                break;
            }
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.i).copied()
    }
    fn expect(&mut self, c: u8) -> Result<(), Error> {
        if self.peek() == Some(c) {
            self.i += 1;
            Ok(())
        } else {
            self.err()
        }
    }
    /// A string; returns its raw bytes between the quotes (escapes left as they are).
    fn string(&mut self) -> Result<&'h [u8], Error> {
        self.expect(b'"')?;
        let start = self.i;
        loop {
            match self.s.get(self.i) {
                None => return self.err(),
                Some(b'"') => {
                    let v = &self.s[start..self.i];
                    self.i += 1;
                    return Ok(v);
                }
                Some(b'\\') => self.i += 2,
                Some(&c) if c < 0x20 => return self.err(),
                Some(_) => self.i += 1,
            }
        }
    }
    fn uint(&mut self) -> Result<usize, Error> {
        self.ws();
        let start = self.i;
        let mut v: usize = 0;
        while let Some(&c) = self.s.get(self.i) {
            if !c.is_ascii_digit() {
                break;
            }
            v = match v
                .checked_mul(10)
                .and_then(|v| v.checked_add(usize::from(c - b'0')))
            {
                Some(v) => v,
                None => return self.err(),
            };
            self.i += 1;
        }
        if self.i == start {
            return self.err();
        }
        Ok(v)
    }
    /// Calls `f(key, parser)` for each entry of an object; `f` must consume the value.
    fn object_entries(
        &mut self,
        mut f: impl FnMut(&'h [u8], &mut Self) -> Result<(), Error>,
    ) -> Result<(), Error> {
        self.expect(b'{')?;
        if self.peek() == Some(b'}') {
            self.i += 1;
            return Ok(());
        }
        loop {
            let key = self.string()?;
            self.expect(b':')?;
            f(key, self)?;
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b'}') => {
                    self.i += 1;
                    return Ok(());
                }
                _ => return self.err(),
            }
        }
    }
    /// An array of unsigned integers into `out`.
    fn uint_array<const N: usize>(
        &mut self,
        out: &mut heapless::Vec<usize, N>,
    ) -> Result<(), Error> {
        self.expect(b'[')?;
        if self.peek() == Some(b']') {
            self.i += 1;
            return Ok(());
        }
        loop {
            let v = self.uint()?;
            if out.push(v).is_err() {
                return self.err();
            }
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b']') => {
                    self.i += 1;
                    return Ok(());
                }
                _ => return self.err(),
            }
        }
    }
    /// Skips one value of any kind (iteratively; nesting bounded by MAX_DEPTH, the kind
    /// of each open container kept as one bit of `objects`).
    fn skip_value(&mut self) -> Result<(), Error> {
        let mut depth = 0usize;
        let mut objects = 0u64;
        loop {
            // One value.
            match self.peek() {
                Some(b'"') => {
                    self.string()?;
                }
                Some(open @ (b'{' | b'[')) => {
                    self.i += 1;
                    let close = if open == b'{' { b'}' } else { b']' };
                    if self.peek() == Some(close) {
                        self.i += 1;
                    } else {
                        if depth == MAX_DEPTH {
                            return self.err();
                        }
                        objects = (objects << 1) | u64::from(open == b'{');
                        depth += 1;
                        if open == b'{' {
                            self.string()?;
                            self.expect(b':')?;
                        }
                        continue;
                    }
                }
                Some(c) if c == b'-' || c.is_ascii_alphanumeric() => {
                    let start = self.i;
                    while let Some(&c) = self.s.get(self.i) {
                        if c == b'-' || c == b'+' || c == b'.' || c.is_ascii_alphanumeric() {
                            self.i += 1;
                        } else {
                            break;
                        }
                    }
                    let tok = &self.s[start..self.i];
                    let ok = matches!(tok, b"true" | b"false" | b"null")
                        || (tok[0] == b'-' || tok[0].is_ascii_digit())
                            && tok.iter().all(|c| b"-+.eE0123456789".contains(c));
                    if !ok {
                        return self.err();
                    }
                }
                _ => return self.err(),
            }
            // After a value: close containers, or go on to the next element.
            loop {
                if depth == 0 {
                    return Ok(());
                }
                let in_object = objects & 1 == 1;
                match self.peek() {
                    Some(b',') => {
                        self.i += 1;
                        if in_object {
                            self.string()?;
                            self.expect(b':')?;
                        }
                        break;
                    }
                    Some(b'}') if in_object => {}
                    Some(b']') if !in_object => {}
                    _ => return self.err(),
                }
                self.i += 1;
                depth -= 1;
                objects >>= 1;
            }
        }
    }
    /// A tensor entry `{"dtype": .., "shape": [..], "data_offsets": [b, e]}`.
    fn tensor_entry<'d>(&mut self, data: &'d [u8]) -> Result<TensorView<'d>, Error> {
        let mut dtype = None;
        let mut shape = heapless::Vec::<usize, MAX_RANK>::new();
        let mut offs = heapless::Vec::<usize, 2>::new();
        let (mut seen_shape, mut seen_offs) = (false, false);
        self.object_entries(|key, p| {
            match key {
                b"dtype" => {
                    let s = p.string()?;
                    dtype = Some(Dtype::from_name(s).ok_or(Error::UnknownDtype)?);
                }
                b"shape" => {
                    p.uint_array(&mut shape)?;
                    seen_shape = true;
                }
                b"data_offsets" => {
                    p.uint_array(&mut offs)?;
                    seen_offs = true;
                }
                _ => p.skip_value()?,
            }
            Ok(())
        })?;
        let dtype = match dtype {
            Some(d) if seen_shape && seen_offs && offs.len() == 2 => d,
            _ => return self.err(),
        };
        let (b, e) = (offs[0], offs[1]);
        let numel = shape
            .iter()
            .try_fold(1usize, |a, &d| a.checked_mul(d))
            .and_then(|n| n.checked_mul(dtype.size()))
            .ok_or(Error::BadOffsets)?;
        if b > e || e - b != numel {
            return Err(Error::BadOffsets);
        }
        if e > data.len() {
            return Err(Error::Truncated);
        }
        Ok(TensorView {
            dtype,
            shape,
            data: &data[b..e],
        })
    }
}

/// An f32 tensor to write.
#[derive(Clone, Copy, Debug)]
pub struct F32Tensor<'a> {
    pub name: &'a str,
    pub shape: [usize; 4],
    pub rank: usize,
    pub data: &'a [f32],
}

/// Writes to a byte slice, counting what would not fit.
struct Out<'o> {
    buf: &'o mut [u8],
    n: usize,
}

impl Out<'_> {
    fn put(&mut self, b: &[u8]) {
        if let Some(dst) = self.buf.get_mut(self.n..self.n + b.len()) {
            dst.copy_from_slice(b);
        }
        self.n += b.len();
    }
}

impl fmt::Write for Out<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.put(s.as_bytes());
        Ok(())
    }
}

/// How [`write()`] stores the elements of f32 tensors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Stored {
    /// As they are.
    F32,
    /// Rounded to the nearest bf16, ties to even ([`to_bf16`]): half the bytes, the
    /// same range.
    Bf16,
}

impl Stored {
    /// The safetensors dtype string.
    pub fn dtype(self) -> &'static str {
        match self {
            Stored::F32 => "F32",
            Stored::Bf16 => "BF16",
        }
    }

    fn size(self) -> usize {
        match self {
            Stored::F32 => 4,
            Stored::Bf16 => 2,
        }
    }
}

fn header(out: &mut Out<'_>, tensors: &[F32Tensor<'_>], stored: Stored) {
    use fmt::Write;
    let mut off = 0;
    let _ = out.write_str("{");
    for (i, t) in tensors.iter().enumerate() {
        if i > 0 {
            let _ = out.write_str(",");
        }
        let dtype = stored.dtype();
        let _ = write!(out, "\"{}\":{{\"dtype\":\"{dtype}\",\"shape\":[", t.name);
        for (j, d) in t.shape[..t.rank.min(4)].iter().enumerate() {
            let _ = write!(out, "{}{d}", if j > 0 { "," } else { "" });
        }
        let end = off + stored.size() * t.data.len();
        let _ = write!(out, "],\"data_offsets\":[{off},{end}]}}");
        off = end;
    }
    let _ = out.write_str("}");
}

/// Bytes [`write()`] produces for `tensors` stored as `stored`.
pub fn encoded_len(tensors: &[F32Tensor<'_>], stored: Stored) -> usize {
    let mut o = Out { buf: &mut [], n: 0 };
    header(&mut o, tensors, stored);
    let h = o.n.div_ceil(8) * 8;
    8 + h
        + tensors
            .iter()
            .map(|t| stored.size() * t.data.len())
            .sum::<usize>()
}

/// Writes a safetensors file of f32 tensors (names must need no JSON escaping) with
/// their elements stored as `stored`, the header padded with spaces to a multiple of 8
/// bytes as the reference writer does.
pub fn write(buf: &mut [u8], tensors: &[F32Tensor<'_>], stored: Stored) -> Result<usize, Error> {
    let need = encoded_len(tensors, stored);
    if buf.len() < need {
        return Err(Error::BufferTooSmall(need));
    }
    let mut o = Out { buf, n: 8 };
    header(&mut o, tensors, stored);
    let h = o.n - 8;
    let padded = h.div_ceil(8) * 8;
    for _ in h..padded {
        o.put(b" ");
    }
    o.buf[..8].copy_from_slice(&(padded as u64).to_le_bytes());
    for t in tensors {
        for x in t.data {
            match stored {
                Stored::F32 => o.put(&x.to_le_bytes()),
                Stored::Bf16 => o.put(&to_bf16(*x).to_le_bytes()),
            }
        }
    }
    Ok(o.n)
}
