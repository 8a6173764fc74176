//! The console as the environment layer sees it.
//!
//! ALE's `StellaEnvironment` touches the emulator through a handful of calls on Stella's
//! `OSystem`: it resets the `System`, writes the `Event` table, runs `mediaSource().update()`
//! once per frame, peeks RIOT RAM after every frame (the per-game reward and terminal
//! rules, and `getRAM`), and copies the frame buffer (`getScreen`). [`Machine`] is exactly
//! that surface; the console implements it, and tests implement it with a mock.
//!
//! Nothing else crosses the boundary: the sticky-action random generator, frame counters,
//! paddle positions, mode and difficulty all belong to the environment ([`super::env`]),
//! while the power-on randomness (RAM contents, RIOT timer) belongs to the console.

use crate::emu::console::Console;
use crate::emu::event::Events;
pub use crate::emu::riot::RAM_SIZE;

/// The primitives ALE's environment layer needs from an Atari 2600.
pub trait Machine {
    /// ALE: `console().system().reset()`.
    ///
    /// Puts every device in its power-on state: cartridge bank, RIOT (its RAM contents
    /// and timer drawn from the system's own generator, seeded once when the console is
    /// built and never re-seeded, so every reset draws fresh values), TIA and CPU. The
    /// event table is *not* touched.
    fn system_reset(&mut self);

    /// ALE: `OSystem::event()`, the table the console samples when the game reads its
    /// switches, joysticks and paddles. The environment writes it before frames.
    fn events_mut(&mut self) -> &mut Events;

    /// ALE: `console().mediaSource().update()`: run the machine for one whole frame.
    ///
    /// Afterwards [`Machine::frame_buffer`] holds the frame just completed and
    /// [`Machine::ram`] the RAM as the game left it.
    fn emulate_frame(&mut self);

    /// [`Machine::emulate_frame`] for a frame whose picture nobody looks at: RAM, timing,
    /// collisions and everything else come out the same, but the frame buffer holds no
    /// meaningful picture until [`Machine::draw_last_frame`]. (No ALE call; what makes
    /// frame skip cheap.) By default the frame is drawn anyway.
    fn emulate_frame_undrawn(&mut self) {
        self.emulate_frame();
    }

    /// Gives the last frame its picture if [`Machine::emulate_frame_undrawn`] left it
    /// undrawn; the machine is then exactly as if [`Machine::emulate_frame`] had run it.
    fn draw_last_frame(&mut self) {}

    /// The 128 bytes of RIOT RAM, `ram()[i]` being the byte at 0x80 + i.
    ///
    /// ALE reads RAM with `System::peek(0x80 + (addr & 0x7F))` (`readRam` for the game
    /// rules, `processRAM` for `getRAM`). On the real system that peek also latches the
    /// data-bus state; it is harmless because the next frame begins with an opcode fetch
    /// that overwrites it before any TIA read can see it. So a plain view of the RAM is
    /// enough here.
    fn ram(&self) -> &[u8; RAM_SIZE];

    /// ALE: `mediaSource().currentFrameBuffer()`, the visible frame as palette indices,
    /// `Display.Height` rows (210 for most games, 250 for PAL ROMs) of 160 pixels,
    /// row-major, starting at the game's first displayed line (`Display.YStart`). With
    /// colour averaging off (ALE's default) this is exactly what `getScreen` returns.
    fn frame_buffer(&self) -> &[u8];

    /// The cartridge's extra RAM (Superchip), which ALE's `readMappedRam` can read; `None`
    /// for cartridges without.
    fn cart_ram(&self) -> Option<&[u8; 128]> {
        None
    }
}

impl Machine for Console<'_> {
    fn system_reset(&mut self) {
        Console::system_reset(self);
    }

    fn events_mut(&mut self) -> &mut Events {
        &mut self.system.events
    }

    fn emulate_frame(&mut self) {
        self.update();
    }

    fn emulate_frame_undrawn(&mut self) {
        self.update_undrawn();
    }

    fn draw_last_frame(&mut self) {
        Console::draw_last_frame(self);
    }

    fn ram(&self) -> &[u8; RAM_SIZE] {
        self.system.riot.ram()
    }

    fn frame_buffer(&self) -> &[u8] {
        self.system.tia.screen(&self.system.tv)
    }

    fn cart_ram(&self) -> Option<&[u8; 128]> {
        self.system.cart.ram()
    }
}
