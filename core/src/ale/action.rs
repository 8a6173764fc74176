//! The 18 player-A actions, with ALE's ids (`Action` in `common/Constants.h`) and the
//! names ale-py's `Action` enum gives them.
//!
//! Every action is a joystick direction (or none) plus the fire button (or not). On
//! paddle games the horizontal component turns the paddle and the button is the paddle's
//! fire button; the vertical component is ignored.

use core::fmt;

/// One of ALE's 18 single-player actions; the discriminant is ALE's id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Action {
    Noop = 0,
    Fire = 1,
    Up = 2,
    Right = 3,
    Left = 4,
    Down = 5,
    UpRight = 6,
    UpLeft = 7,
    DownRight = 8,
    DownLeft = 9,
    UpFire = 10,
    RightFire = 11,
    LeftFire = 12,
    DownFire = 13,
    UpRightFire = 14,
    UpLeftFire = 15,
    DownRightFire = 16,
    DownLeftFire = 17,
}

/// An action id that names no action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ActionError {
    /// The id is not in 0..=17.
    OutOfRange(u8),
}

impl fmt::Display for ActionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ActionError::OutOfRange(id) => {
                write!(f, "action id {id} is not an ALE action (0..=17)")
            }
        }
    }
}

impl core::error::Error for ActionError {}

// Direction and button of every action, indexed by id: (up, down, left, right, fire).
// Built so that each action's events are read off its name, as ALE's switch does.
const PARTS: [(bool, bool, bool, bool, bool); Action::COUNT] = [
    (false, false, false, false, false), // NOOP
    (false, false, false, false, true),  // FIRE
    (true, false, false, false, false),  // UP
    (false, false, false, true, false),  // RIGHT
    (false, false, true, false, false),  // LEFT
    (false, true, false, false, false),  // DOWN
    (true, false, false, true, false),   // UPRIGHT
    (true, false, true, false, false),   // UPLEFT
    (false, true, false, true, false),   // DOWNRIGHT
    (false, true, true, false, false),   // DOWNLEFT
    (true, false, false, false, true),   // UPFIRE
    (false, false, false, true, true),   // RIGHTFIRE
    (false, false, true, false, true),   // LEFTFIRE
    (false, true, false, false, true),   // DOWNFIRE
    (true, false, false, true, true),    // UPRIGHTFIRE
    (true, false, true, false, true),    // UPLEFTFIRE
    (false, true, false, true, true),    // DOWNRIGHTFIRE
    (false, true, true, false, true),    // DOWNLEFTFIRE
];

const NAMES: [&str; Action::COUNT] = [
    "NOOP",
    "FIRE",
    "UP",
    "RIGHT",
    "LEFT",
    "DOWN",
    "UPRIGHT",
    "UPLEFT",
    "DOWNRIGHT",
    "DOWNLEFT",
    "UPFIRE",
    "RIGHTFIRE",
    "LEFTFIRE",
    "DOWNFIRE",
    "UPRIGHTFIRE",
    "UPLEFTFIRE",
    "DOWNRIGHTFIRE",
    "DOWNLEFTFIRE",
];

impl Action {
    /// Number of actions (ALE's `PLAYER_A_MAX`).
    pub const COUNT: usize = 18;

    /// Every action in id order: ALE's legal action set (`getLegalActionSet`).
    pub const ALL: [Action; Action::COUNT] = [
        Action::Noop,
        Action::Fire,
        Action::Up,
        Action::Right,
        Action::Left,
        Action::Down,
        Action::UpRight,
        Action::UpLeft,
        Action::DownRight,
        Action::DownLeft,
        Action::UpFire,
        Action::RightFire,
        Action::LeftFire,
        Action::DownFire,
        Action::UpRightFire,
        Action::UpLeftFire,
        Action::DownRightFire,
        Action::DownLeftFire,
    ];

    /// The action with ALE id `id`.
    pub fn from_id(id: u8) -> Result<Action, ActionError> {
        Action::ALL
            .get(usize::from(id))
            .copied()
            .ok_or(ActionError::OutOfRange(id))
    }

    /// ALE's id, 0..=17.
    #[inline]
    pub const fn id(self) -> u8 {
        self as u8
    }

    /// ale-py's name (`"NOOP"`, `"UPRIGHTFIRE"`, ...); ALE's C++ name is this with a
    /// `PLAYER_A_` prefix.
    pub const fn name(self) -> &'static str {
        NAMES[self as usize]
    }

    /// Pushes the stick up.
    #[inline]
    pub const fn up(self) -> bool {
        PARTS[self as usize].0
    }

    /// Pushes the stick down.
    #[inline]
    pub const fn down(self) -> bool {
        PARTS[self as usize].1
    }

    /// Pushes the stick left (turns a paddle towards its maximum resistance).
    #[inline]
    pub const fn left(self) -> bool {
        PARTS[self as usize].2
    }

    /// Pushes the stick right (turns a paddle towards its minimum resistance).
    #[inline]
    pub const fn right(self) -> bool {
        PARTS[self as usize].3
    }

    /// Presses the fire button.
    #[inline]
    pub const fn fire(self) -> bool {
        PARTS[self as usize].4
    }
}

impl TryFrom<u8> for Action {
    type Error = ActionError;

    fn try_from(id: u8) -> Result<Action, ActionError> {
        Action::from_id(id)
    }
}

impl From<Action> for u8 {
    fn from(a: Action) -> u8 {
        a.id()
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_and_match_ale() {
        for (i, a) in Action::ALL.iter().enumerate() {
            assert_eq!(usize::from(a.id()), i);
            assert_eq!(Action::from_id(i as u8), Ok(*a));
        }
        // Spot values from ALE's Constants.h / ale_py.Action.
        assert_eq!(Action::Noop.id(), 0);
        assert_eq!(Action::UpRight.id(), 6);
        assert_eq!(Action::RightFire.id(), 11);
        assert_eq!(Action::DownLeftFire.id(), 17);
    }

    #[test]
    fn out_of_range_ids_are_errors() {
        for id in 18..=255u8 {
            assert_eq!(Action::from_id(id), Err(ActionError::OutOfRange(id)));
        }
        assert_eq!(
            ActionError::OutOfRange(18).to_string(),
            "action id 18 is not an ALE action (0..=17)"
        );
    }

    #[test]
    fn names_follow_ale_py() {
        // `[(a.name, a.value) for a in ale_py.Action]` in ale-py 0.12.1.
        let expected = [
            "NOOP",
            "FIRE",
            "UP",
            "RIGHT",
            "LEFT",
            "DOWN",
            "UPRIGHT",
            "UPLEFT",
            "DOWNRIGHT",
            "DOWNLEFT",
            "UPFIRE",
            "RIGHTFIRE",
            "LEFTFIRE",
            "DOWNFIRE",
            "UPRIGHTFIRE",
            "UPLEFTFIRE",
            "DOWNRIGHTFIRE",
            "DOWNLEFTFIRE",
        ];
        for (a, name) in Action::ALL.iter().zip(expected) {
            assert_eq!(a.name(), name);
            assert_eq!(a.to_string(), name);
        }
    }

    #[test]
    fn parts_agree_with_names() {
        for a in Action::ALL {
            let n = a.name();
            assert_eq!(a.up(), n.contains("UP"), "{n}");
            assert_eq!(a.down(), n.contains("DOWN"), "{n}");
            assert_eq!(a.left(), n.contains("LEFT"), "{n}");
            assert_eq!(a.right(), n.contains("RIGHT"), "{n}");
            assert_eq!(a.fire(), n.contains("FIRE"), "{n}");
        }
    }
}
