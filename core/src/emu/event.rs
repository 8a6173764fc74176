//! The input the console samples, as ALE's `Event` table: the environment layer writes
//! values (switches, joystick directions, fire buttons, paddle resistances), the RIOT and
//! TIA read them when the game polls SWCHA, SWCHB and INPT0-5.

/// One input line, named as in ALE's `Event::Type`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum EventType {
    ConsoleColor,
    ConsoleBlackWhite,
    ConsoleLeftDifficultyA,
    ConsoleLeftDifficultyB,
    ConsoleRightDifficultyA,
    ConsoleRightDifficultyB,
    ConsoleSelect,
    ConsoleReset,
    JoystickZeroUp,
    JoystickZeroDown,
    JoystickZeroLeft,
    JoystickZeroRight,
    JoystickZeroFire,
    JoystickOneUp,
    JoystickOneDown,
    JoystickOneLeft,
    JoystickOneRight,
    JoystickOneFire,
    PaddleZeroResistance,
    PaddleZeroFire,
    PaddleOneResistance,
    PaddleOneFire,
    PaddleTwoResistance,
    PaddleTwoFire,
    PaddleThreeResistance,
    PaddleThreeFire,
}

impl EventType {
    /// Number of event types.
    pub const COUNT: usize = EventType::PaddleThreeFire as usize + 1;
}

/// The current value of every input line (0 = released for buttons and switches).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Events {
    values: [i32; EventType::COUNT],
}

impl Default for Events {
    fn default() -> Self {
        Self::new()
    }
}

impl Events {
    /// All lines at 0.
    pub const fn new() -> Self {
        Events {
            values: [0; EventType::COUNT],
        }
    }

    /// The value of one line.
    #[inline]
    pub fn get(&self, t: EventType) -> i32 {
        self.values[t as usize]
    }

    /// Sets one line.
    #[inline]
    pub fn set(&mut self, t: EventType, value: i32) {
        self.values[t as usize] = value;
    }

    /// Every line back to 0.
    pub fn clear(&mut self) {
        self.values = [0; EventType::COUNT];
    }
}
