//! What both modules share at the boundary: the upload buffer JS writes files into, the
//! text of the last error, the ROM store, and the two cells that hold state between
//! calls. This is the crate's only `unsafe`: the module runs on one thread (JS calls one
//! export at a time and nothing is reentrant), which is what makes these cells sound.

use core::cell::{Cell, RefCell, UnsafeCell};
use core::fmt::{self, Write};

use dqn_core::ale::{LoadError, Rom};
use dqn_core::emu::cart::detect::MAX_ROM_SIZE;

#[cfg(target_feature = "atomics")]
compile_error!("the cells below assume one thread: build without the atomics feature");

/// A static handed out at most once, as `&'static mut` (cortex-m's `singleton!`): the
/// big buffers (parameters, workspace, replay memory) live here, zeroed in `.bss`.
pub struct Once<T> {
    taken: Cell<bool>,
    value: UnsafeCell<T>,
}

// SAFETY: one thread (see the module docs); `take` gives out the only reference.
unsafe impl<T> Sync for Once<T> {}

impl<T> Once<T> {
    pub const fn new(value: T) -> Self {
        Once {
            taken: Cell::new(false),
            value: UnsafeCell::new(value),
        }
    }

    /// The value, the first time; `None` after.
    #[allow(clippy::mut_from_ref)] // `taken` makes it the only reference, ever
    pub fn take(&'static self) -> Option<&'static mut T> {
        if self.taken.replace(true) {
            return None;
        }
        // SAFETY: `taken` was false, so no reference to the value exists, and none will
        // be made again.
        Some(unsafe { &mut *self.value.get() })
    }
}

/// State kept between calls, borrowed for the length of one.
pub struct Global<T>(RefCell<T>);

// SAFETY: one thread (see the module docs); the `RefCell` catches any reentrance.
unsafe impl<T> Sync for Global<T> {}

impl<T> Global<T> {
    pub const fn new(value: T) -> Self {
        Global(RefCell::new(value))
    }

    pub fn with<R>(&self, f: impl FnOnce(&mut T) -> R) -> R {
        f(&mut self.0.borrow_mut())
    }
}

/// Bytes JS writes a file into before a call that reads it (a ROM, weights, states):
/// large enough for the nips2013 network in f32 (2.7 MB) with room for its header.
pub const UPLOAD_CAPACITY: usize = 4 << 20;
pub static UPLOAD: Global<[u8; UPLOAD_CAPACITY]> = Global::new([0; UPLOAD_CAPACITY]);

/// Where JS writes; valid for the instance's life (the buffer never moves).
#[unsafe(no_mangle)]
pub extern "C" fn upload_ptr() -> *mut u8 {
    UPLOAD.with(|u| u.as_mut_ptr())
}

#[unsafe(no_mangle)]
pub extern "C" fn upload_capacity() -> usize {
    UPLOAD_CAPACITY
}

/// A file's name without extension (ALE identifies unknown MD5s by it).
pub const NAME_CAPACITY: usize = 64;
pub static NAME: Global<[u8; NAME_CAPACITY]> = Global::new([0; NAME_CAPACITY]);

#[unsafe(no_mangle)]
pub extern "C" fn name_ptr() -> *mut u8 {
    NAME.with(|n| n.as_mut_ptr())
}

/// The last error's text (UTF-8), for the page to show.
struct Text {
    bytes: [u8; 256],
    len: usize,
}

impl Write for Text {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.bytes.len() - self.len;
        let n = s.len().min(room);
        self.bytes[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

static ERROR: Global<Text> = Global::new(Text {
    bytes: [0; 256],
    len: 0,
});

/// Records `e` as the last error and returns -1 (what a failing export returns).
pub fn fail(e: impl fmt::Display) -> i32 {
    ERROR.with(|t| {
        t.len = 0;
        let _ = write!(t, "{e}");
    });
    -1
}

#[unsafe(no_mangle)]
pub extern "C" fn error_ptr() -> *const u8 {
    ERROR.with(|t| t.bytes.as_ptr())
}

#[unsafe(no_mangle)]
pub extern "C" fn error_len() -> usize {
    ERROR.with(|t| t.len)
}

/// The cartridge this instance plays, copied out of the upload buffer once.
static ROM_STORE: Once<[u8; MAX_ROM_SIZE]> = Once::new([0; MAX_ROM_SIZE]);

/// Catch, the project's own game (`fixtures/roms/catch.asm`).
pub const CATCH: &[u8] = include_bytes!("../../../fixtures/roms/catch.bin");

/// Why a ROM was not opened.
pub enum OpenError {
    /// The instance already has its ROM.
    Twice,
    TooLarge(usize),
    BadName,
    Load(LoadError),
}

impl fmt::Display for OpenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OpenError::Twice => f.write_str("this module instance already has a ROM"),
            OpenError::TooLarge(n) => write!(f, "{n} bytes is larger than any 2600 cartridge"),
            OpenError::BadName => f.write_str("the file name is not UTF-8"),
            OpenError::Load(e) => write!(f, "{e}"),
        }
    }
}

/// The ROM of this instance: Catch when `rom_len` is 0, else the `rom_len` uploaded
/// bytes, identified by MD5 or by the `name_len` bytes of [`name_ptr`].
pub fn open_rom(rom_len: usize, name_len: usize) -> Result<Rom<'static>, OpenError> {
    if rom_len == 0 {
        return Rom::identify(CATCH, "catch").map_err(OpenError::Load);
    }
    if rom_len > MAX_ROM_SIZE.min(UPLOAD_CAPACITY) {
        return Err(OpenError::TooLarge(rom_len));
    }
    let store = ROM_STORE.take().ok_or(OpenError::Twice)?;
    UPLOAD.with(|u| store[..rom_len].copy_from_slice(&u[..rom_len]));
    let rom: &'static [u8] = &store[..rom_len];
    let mut stem = [0u8; NAME_CAPACITY];
    let name_len = name_len.min(NAME_CAPACITY);
    NAME.with(|n| stem[..name_len].copy_from_slice(&n[..name_len]));
    let stem = core::str::from_utf8(&stem[..name_len]).map_err(|_| OpenError::BadName)?;
    Rom::identify(rom, stem).map_err(OpenError::Load)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    core::arch::wasm32::unreachable()
}
