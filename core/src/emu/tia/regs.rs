//! The TIA's registers by their hardware names.
//!
//! The TIA decodes six address lines for writes (A0-A5: 45 registers at $00-$2C, the rest
//! ignored) and four for reads (A0-A3: 14 registers at $00-$0D). Reads drive only data
//! bits 7 and 6; the collision registers report two latches each, in those bits.

// ---- write registers (address & $3F) ----------------------------------------------------

/// Vertical sync: bit 1 starts it; clearing it ends the frame.
pub const VSYNC: usize = 0x00;
/// Vertical blank: bit 1 blanks the picture, bit 7 grounds the paddle capacitors.
pub const VBLANK: usize = 0x01;
/// Wait for the end of the line: halts the CPU until the next line starts.
pub const WSYNC: usize = 0x02;
/// Resets the horizontal sync counter (not emulated by ALE).
pub const RSYNC: usize = 0x03;
/// Number and size of player 0 and missile 0 copies.
pub const NUSIZ0: usize = 0x04;
/// Number and size of player 1 and missile 1 copies.
pub const NUSIZ1: usize = 0x05;
/// Colour of player 0 and missile 0.
pub const COLUP0: usize = 0x06;
/// Colour of player 1 and missile 1.
pub const COLUP1: usize = 0x07;
/// Colour of the playfield and the ball.
pub const COLUPF: usize = 0x08;
/// Colour of the background.
pub const COLUBK: usize = 0x09;
/// Playfield control: reflection, score mode, priority, ball size.
pub const CTRLPF: usize = 0x0a;
/// Reflects player 0 (bit 3).
pub const REFP0: usize = 0x0b;
/// Reflects player 1 (bit 3).
pub const REFP1: usize = 0x0c;
/// Playfield bits 0-3 (register bits 4-7).
pub const PF0: usize = 0x0d;
/// Playfield bits 4-11.
pub const PF1: usize = 0x0e;
/// Playfield bits 12-19.
pub const PF2: usize = 0x0f;
/// Moves player 0 to the beam's position.
pub const RESP0: usize = 0x10;
/// Moves player 1 to the beam's position.
pub const RESP1: usize = 0x11;
/// Moves missile 0 to the beam's position.
pub const RESM0: usize = 0x12;
/// Moves missile 1 to the beam's position.
pub const RESM1: usize = 0x13;
/// Moves the ball to the beam's position.
pub const RESBL: usize = 0x14;
/// Audio control, channel 0 (accepted, not emulated).
pub const AUDC0: usize = 0x15;
/// Audio control, channel 1.
pub const AUDC1: usize = 0x16;
/// Audio frequency, channel 0.
pub const AUDF0: usize = 0x17;
/// Audio frequency, channel 1.
pub const AUDF1: usize = 0x18;
/// Audio volume, channel 0.
pub const AUDV0: usize = 0x19;
/// Audio volume, channel 1.
pub const AUDV1: usize = 0x1a;
/// Player 0 graphics; also latches GRP1 into its delayed copy.
pub const GRP0: usize = 0x1b;
/// Player 1 graphics; also latches GRP0 and ENABL into their delayed copies.
pub const GRP1: usize = 0x1c;
/// Enables missile 0 (bit 1).
pub const ENAM0: usize = 0x1d;
/// Enables missile 1 (bit 1).
pub const ENAM1: usize = 0x1e;
/// Enables the ball (bit 1).
pub const ENABL: usize = 0x1f;
/// Horizontal motion of player 0 (upper nibble), applied by HMOVE.
pub const HMP0: usize = 0x20;
/// Horizontal motion of player 1.
pub const HMP1: usize = 0x21;
/// Horizontal motion of missile 0.
pub const HMM0: usize = 0x22;
/// Horizontal motion of missile 1.
pub const HMM1: usize = 0x23;
/// Horizontal motion of the ball.
pub const HMBL: usize = 0x24;
/// Player 0 shows its delayed graphics (bit 0).
pub const VDELP0: usize = 0x25;
/// Player 1 shows its delayed graphics (bit 0).
pub const VDELP1: usize = 0x26;
/// The ball shows its delayed enable (bit 0).
pub const VDELBL: usize = 0x27;
/// Locks missile 0 to the centre of player 0 and hides it (bit 1).
pub const RESMP0: usize = 0x28;
/// Locks missile 1 to the centre of player 1 and hides it (bit 1).
pub const RESMP1: usize = 0x29;
/// Applies the HMxx motions.
pub const HMOVE: usize = 0x2a;
/// Clears every HMxx motion.
pub const HMCLR: usize = 0x2b;
/// Clears every collision latch.
pub const CXCLR: usize = 0x2c;

// ---- read registers (address & $0F) ----------------------------------------------------

/// Missile 0 with player 1 (bit 7) and player 0 (bit 6).
pub const CXM0P: usize = 0x00;
/// Missile 1 with player 0 and player 1.
pub const CXM1P: usize = 0x01;
/// Player 0 with playfield and ball.
pub const CXP0FB: usize = 0x02;
/// Player 1 with playfield and ball.
pub const CXP1FB: usize = 0x03;
/// Missile 0 with playfield and ball.
pub const CXM0FB: usize = 0x04;
/// Missile 1 with playfield and ball.
pub const CXM1FB: usize = 0x05;
/// Ball with playfield (bit 7 only).
pub const CXBLPF: usize = 0x06;
/// Player 0 with player 1, missile 0 with missile 1.
pub const CXPPMM: usize = 0x07;
/// Paddle 0 (left jack, pin 9): bit 7 once its capacitor has charged.
pub const INPT0: usize = 0x08;
/// Paddle 1 (left jack, pin 5).
pub const INPT1: usize = 0x09;
/// Paddle 2 (right jack, pin 9).
pub const INPT2: usize = 0x0a;
/// Paddle 3 (right jack, pin 5).
pub const INPT3: usize = 0x0b;
/// Left fire button (pin 6): bit 7 clear while pressed.
pub const INPT4: usize = 0x0c;
/// Right fire button (pin 6).
pub const INPT5: usize = 0x0d;
