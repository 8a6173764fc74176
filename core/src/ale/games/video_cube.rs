//! Video Cube (Atari, 1982).
//! The cube's six faces are 9 bytes each from 0xA0; the reward is the change in the
//! number of single-coloured faces, -1 when the timer 0xDB goes from 255 to 0 (which ends
//! the game, as do six finished faces). Starting actions: 61 NOOPs, FIRE, 2 NOOPs. Modes
//! cube * 100 + variation (cubes 0..50, variations 0..2): the variation is chosen with
//! SELECT (the low five bits of 0xFB show 0, 2 or 8), then the cube with RIGHT until the
//! BCD byte 0x9F shows it (cube 0 keeps cube 1).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "video_cube",
    md5_hex: "3f540a30fdee0b20aed7288e4a5ea528",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 100, 101, 102, 200, 201, 202, 300, 301, 302, 400, 401, 402, 500, 501, 502, 600, 601, 602, 700, 701, 702, 800, 801, 802, 900, 901, 902, 1000, 1001, 1002, 1100, 1101, 1102, 1200, 1201, 1202, 1300, 1301, 1302, 1400, 1401, 1402, 1500, 1501, 1502, 1600, 1601, 1602, 1700, 1701, 1702, 1800, 1801, 1802, 1900, 1901, 1902, 2000, 2001, 2002, 2100, 2101, 2102, 2200, 2201, 2202, 2300, 2301, 2302, 2400, 2401, 2402, 2500, 2501, 2502, 2600, 2601, 2602, 2700, 2701, 2702, 2800, 2801, 2802, 2900, 2901, 2902, 3000, 3001, 3002, 3100, 3101, 3102, 3200, 3201, 3202, 3300, 3301, 3302, 3400, 3401, 3402, 3500, 3501, 3502, 3600, 3601, 3602, 3700, 3701, 3702, 3800, 3801, 3802, 3900, 3901, 3902, 4000, 4001, 4002, 4100, 4101, 4102, 4200, 4201, 4202, 4300, 4301, 4302, 4400, 4401, 4402, 4500, 4501, 4502, 4600, 4601, 4602, 4700, 4701, 4702, 4800, 4801, 4802, 4900, 4901, 4902, 5000, 5001, 5002],
    difficulties: &[0, 1],
    starting_actions: &[
        (Input::Player(Action::Noop), 61),
        (Input::Player(Action::Fire), 1),
        (Input::Player(Action::Noop), 2),
    ],
    initial: State { memo: [0, 1, 0, 0, 0, 0], ..State::lives(1) },
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

const FACES: usize = 0;
const CUBE: usize = 1;
const TIMER: usize = 2;
const TIMER_BEFORE: usize = 3;


fn step(s: &mut State, m: &Memory) {
    let faces = (0..6u8)
        .filter(|&f| {
            let first = m.byte(0xA0 + 9 * f);
            (1..9).all(|k| m.byte(0xA0 + 9 * f + k) == first)
        })
        .count() as i32;
    s.memo[TIMER_BEFORE] = s.memo[TIMER];
    s.memo[TIMER] = m.int(0xDB);
    let timed_out = s.memo[TIMER] == 0 && s.memo[TIMER_BEFORE] == 255;
    s.reward = if timed_out { -1 } else { faces - s.memo[FACES] };
    s.memo[FACES] = faces;
    s.terminal = timed_out || faces == 6;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    if mode >= 100 {
        env.state().memo[CUBE] = (mode / 100) as i32;
    }
    let shown = [0u8, 2, 8][(mode % 100) as usize];
    press_until(env, 2, |m| m.byte(0xFB) & 0x1F == shown)?;
    env.soft_reset();
    // ALE compares the cube through an unsigned char.
    let cube = env.state().memo[CUBE];
    while env.memory().bcd(0x9F) & 0xFF != cube {
        env.act(Action::Right)?;
    }
    Ok(())
}
