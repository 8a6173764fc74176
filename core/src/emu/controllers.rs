//! What the console reads its input from: the controllers in the two jacks (joysticks,
//! paddle pairs) and the console switches, as ALE 0.12.1's Stella wires them.
//!
//! The RIOT reads the jacks' digital pins One..Four on SWCHA and the switches on SWCHB;
//! the TIA reads the fire lines (pin Six, INPT4/INPT5) and the paddles' resistances
//! (pins Five and Nine, INPT0..INPT3). Every value comes from the [`Events`] table the
//! environment writes.

use crate::emu::event::{EventType, Events};

/// The resistance an unconnected analog pin reports (ALE's `maximumResistance`).
pub const MAX_RESISTANCE: i32 = i32::MAX;

/// A controller jack, or which player's events a controller reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Jack {
    Left,
    Right,
}

/// The digital pins of a controller jack (pins One..Four are on SWCHA, Six is the fire
/// line the TIA reads as INPT4/INPT5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DigitalPin {
    One,
    Two,
    Three,
    Four,
    Six,
}

/// The analog pins of a controller jack (Nine is INPT0/INPT2, Five is INPT1/INPT3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AnalogPin {
    Five,
    Nine,
}

/// What is plugged into a jack (ALE's `Controller.Left` / `Controller.Right` property).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    Joystick,
    Paddles,
}

/// One plugged-in controller: its kind, whose events it reads, and (for paddles) which
/// of the pair is on which pin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Controller {
    pub kind: ControllerKind,
    /// Which event set it reads: `Left` = joystick zero / paddles zero and one,
    /// `Right` = joystick one / paddles two and three.
    pub events: Jack,
    /// ALE's `Controller.SwapPaddles`: exchange the two paddles of the pair.
    pub swap_paddles: bool,
}

impl Controller {
    /// A digital pin, `true` = high (released, or not connected).
    pub fn digital(&self, pin: DigitalPin, events: &Events) -> bool {
        use EventType as E;
        let left = self.events == Jack::Left;
        let released = |t: EventType| events.get(t) == 0;
        match self.kind {
            ControllerKind::Joystick => match pin {
                DigitalPin::One => released(if left {
                    E::JoystickZeroUp
                } else {
                    E::JoystickOneUp
                }),
                DigitalPin::Two => released(if left {
                    E::JoystickZeroDown
                } else {
                    E::JoystickOneDown
                }),
                DigitalPin::Three => released(if left {
                    E::JoystickZeroLeft
                } else {
                    E::JoystickOneLeft
                }),
                DigitalPin::Four => released(if left {
                    E::JoystickZeroRight
                } else {
                    E::JoystickOneRight
                }),
                DigitalPin::Six => released(if left {
                    E::JoystickZeroFire
                } else {
                    E::JoystickOneFire
                }),
            },
            // A paddle pair puts its two fire buttons on pins Three and Four (so on
            // SWCHA); pins One, Two and Six float high.
            ControllerKind::Paddles => match pin {
                DigitalPin::Three => released(self.paddle_event(true, true)),
                DigitalPin::Four => released(self.paddle_event(false, true)),
                _ => true,
            },
        }
    }

    /// An analog pin's resistance (paddle position); [`MAX_RESISTANCE`] if unconnected.
    pub fn analog(&self, pin: AnalogPin, events: &Events) -> i32 {
        match self.kind {
            ControllerKind::Joystick => MAX_RESISTANCE,
            ControllerKind::Paddles => events.get(self.paddle_event(pin == AnalogPin::Five, false)),
        }
    }

    /// The event behind a paddle pin. Unswapped, the odd paddle of the pair (one, three)
    /// is on pins Three and Five and the even one (zero, two) on Four and Nine.
    fn paddle_event(&self, odd_pins: bool, fire: bool) -> EventType {
        use EventType as E;
        let odd = odd_pins != self.swap_paddles;
        match (self.events, odd, fire) {
            (Jack::Left, true, true) => E::PaddleOneFire,
            (Jack::Left, false, true) => E::PaddleZeroFire,
            (Jack::Left, true, false) => E::PaddleOneResistance,
            (Jack::Left, false, false) => E::PaddleZeroResistance,
            (Jack::Right, true, true) => E::PaddleThreeFire,
            (Jack::Right, false, true) => E::PaddleTwoFire,
            (Jack::Right, true, false) => E::PaddleThreeResistance,
            (Jack::Right, false, false) => E::PaddleTwoResistance,
        }
    }
}

/// The two controller jacks as the console sees them. The TIA reads pins Six, Five and
/// Nine through [`Ports::digital`] and [`Ports::analog`] for INPT0..INPT5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Ports {
    /// The left jack (SWCHA bits 7..4).
    pub left: Controller,
    /// The right jack (SWCHA bits 3..0).
    pub right: Controller,
}

impl Default for Ports {
    fn default() -> Self {
        Ports::new(
            ControllerKind::Joystick,
            ControllerKind::Joystick,
            false,
            false,
        )
    }
}

impl Ports {
    /// The ports from a game's properties: `Controller.Left`, `Controller.Right`,
    /// `Console.SwapPorts` and `Controller.SwapPaddles`. Swapping the ports plugs the
    /// right-hand controller (reading the right-hand events) into the left jack and vice
    /// versa, as ALE's console does.
    pub const fn new(
        left: ControllerKind,
        right: ControllerKind,
        swap_ports: bool,
        swap_paddles: bool,
    ) -> Self {
        let l = Controller {
            kind: left,
            events: Jack::Left,
            swap_paddles,
        };
        let r = Controller {
            kind: right,
            events: Jack::Right,
            swap_paddles,
        };
        if swap_ports {
            Ports { left: r, right: l }
        } else {
            Ports { left: l, right: r }
        }
    }

    /// The controller in a jack.
    pub fn jack(&self, jack: Jack) -> &Controller {
        match jack {
            Jack::Left => &self.left,
            Jack::Right => &self.right,
        }
    }

    /// A digital pin of a jack, `true` = high.
    pub fn digital(&self, jack: Jack, pin: DigitalPin, events: &Events) -> bool {
        self.jack(jack).digital(pin, events)
    }

    /// An analog pin of a jack.
    pub fn analog(&self, jack: Jack, pin: AnalogPin, events: &Events) -> i32 {
        self.jack(jack).analog(pin, events)
    }

    /// SWCHA: left jack pins One..Four on bits 4..7, right jack on bits 0..3.
    pub fn swcha(&self, events: &Events) -> u8 {
        const PINS: [DigitalPin; 4] = [
            DigitalPin::One,
            DigitalPin::Two,
            DigitalPin::Three,
            DigitalPin::Four,
        ];
        let mut value = 0u8;
        for (bit, pin) in PINS.into_iter().enumerate() {
            if self.left.digital(pin, events) {
                value |= 0x10 << bit;
            }
            if self.right.digital(pin, events) {
                value |= 0x01 << bit;
            }
        }
        value
    }
}

/// The console switches on port B. Colour and the difficulties are toggles: they keep
/// their position until an event moves them, and ALE only looks at the events when the
/// game reads SWCHB. Select and reset are momentary (low while pressed). Bits 2, 4 and 5
/// are unused and read 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Switches {
    bits: u8,
}

const SW_RESET: u8 = 0x01;
const SW_SELECT: u8 = 0x02;
const SW_COLOR: u8 = 0x08;
const SW_LEFT_A: u8 = 0x40;
const SW_RIGHT_A: u8 = 0x80;

impl Default for Switches {
    /// ALE's default properties: both difficulties B, colour TV ($3F).
    fn default() -> Self {
        Switches::new(false, false, true)
    }
}

impl Switches {
    /// The switches from the properties `Console.LeftDifficulty`/`RightDifficulty`
    /// (`true` = A) and `Console.TelevisionType` (`true` = COLOR).
    pub const fn new(left_a: bool, right_a: bool, color: bool) -> Self {
        let mut bits = !(SW_LEFT_A | SW_RIGHT_A | SW_COLOR);
        if left_a {
            bits |= SW_LEFT_A;
        }
        if right_a {
            bits |= SW_RIGHT_A;
        }
        if color {
            bits |= SW_COLOR;
        }
        Switches { bits }
    }

    /// SWCHB as the game reads it, updating the toggles from the events first. For each
    /// toggle the "on" event wins when both are held.
    pub fn read(&mut self, events: &Events) -> u8 {
        use EventType as E;
        let toggles = [
            (E::ConsoleColor, E::ConsoleBlackWhite, SW_COLOR),
            (
                E::ConsoleRightDifficultyA,
                E::ConsoleRightDifficultyB,
                SW_RIGHT_A,
            ),
            (
                E::ConsoleLeftDifficultyA,
                E::ConsoleLeftDifficultyB,
                SW_LEFT_A,
            ),
        ];
        for (on, off, bit) in toggles {
            if events.get(on) != 0 {
                self.bits |= bit;
            } else if events.get(off) != 0 {
                self.bits &= !bit;
            }
        }
        let momentary = [(E::ConsoleSelect, SW_SELECT), (E::ConsoleReset, SW_RESET)];
        for (event, bit) in momentary {
            if events.get(event) != 0 {
                self.bits &= !bit;
            } else {
                self.bits |= bit;
            }
        }
        self.bits
    }

    /// The stored bits, without looking at the events.
    pub fn bits(&self) -> u8 {
        self.bits
    }
}
